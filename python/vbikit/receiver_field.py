"""The free field at the receivers beside a track, per component: ``x`` along the track (the
run's x), ``y`` across it (positive to the left of +x), ``z`` vertical (upward positive).

The vertical is always recorded; the horizontal components when the track asks for them,
``Track(receiver_components=("x", "y", "z"))``, on a ground provider that gives them (the
elastic half-space). Arrays of a result (``n_receiver_time x n_receivers``):
``receiver_displacement`` [m], ``receiver_velocity`` [m/s], ``receiver_acceleration``
[m/s^2] (z) and the same names with ``_x`` / ``_y``.

- :func:`receiver_history`: one quantity of one component;
- :func:`receiver_vibration`: per component, the velocity's amplitude spectrum, its
  one-third-octave levels [dB re 1e-9 m/s] and running RMS (1 s linear window, as
  :mod:`vbikit.vibration` computes them);
- :func:`plot_particle_velocity`: particle-velocity trajectories, the ``v_x``-``v_z`` and
  ``v_y``-``v_z`` planes per receiver (as the vehicle-track-soil paper's Figs. 3-5);
- :func:`plot_receiver_components`: velocity against time, one panel per component.
"""

from __future__ import annotations

from typing import Dict, Optional, Sequence

import numpy as np

from .errors import ConfigError

__all__ = ["COMPONENTS", "receiver_history", "receiver_vibration", "plot_particle_velocity",
           "plot_receiver_components"]

COMPONENTS = ("x", "y", "z")
"""The free-field components: along the track, across it, vertical."""

_QUANTITIES = {"displacement": "m", "velocity": "m/s", "acceleration": "m/s^2"}


def receiver_history(result, quantity: str = "velocity", component: str = "z") -> np.ndarray:
    """``n_receiver_time x n_receivers`` history of ``quantity`` ("displacement", "velocity",
    "acceleration") along ``component`` ("x", "y" or "z"). A horizontal component the run did
    not record is a ConfigError naming ``component``."""
    if quantity not in _QUANTITIES:
        raise ConfigError("quantity", quantity, f"must be one of {', '.join(_QUANTITIES)}")
    if component not in COMPONENTS:
        raise ConfigError("component", component, "must be 'x' (along the track), 'y' (across) or 'z' (vertical)")
    name = f"receiver_{quantity}" + ("" if component == "z" else f"_{component}")
    a = np.asarray(getattr(result, name, np.zeros((0, 0))))
    n_r = np.asarray(result.receiver_x).size
    if a.size == 0 or n_r == 0:
        raise ConfigError("component", component,
                          "not recorded in this run (horizontals need Track(receiver_components=('x', 'y', 'z')) "
                          "and a half-space ground)" if component != "z" else "the run has no receivers")
    return a.reshape(-1, n_r)


def _recorded(result) -> tuple:
    return tuple(c for c in COMPONENTS if c == "z" or np.asarray(getattr(result, f"receiver_velocity_{c}", [])).size)


def receiver_vibration(result, receiver: int = 0, components: Optional[Sequence[str]] = None,
                       window: float = 1.0) -> Dict[str, Dict[str, object]]:
    """The vibration metrics of one receiver's velocity per component (default: every
    component recorded): ``{"x": {"frequency": [Hz], "amplitude": [m/s], "third_octave":
    ThirdOctaveBands, "running_rms": [m/s] per sample, "max_running_rms": [m/s]}, ...}``."""
    from .vibration import amplitude_spectrum, running_rms, third_octave_levels
    t = np.asarray(result.receiver_time)
    if t.size < 2:
        raise ConfigError("receiver_time", t.size, "needs at least two receiver samples")
    dt = float(t[1] - t[0])
    out: Dict[str, Dict[str, object]] = {}
    for c in (components or _recorded(result)):
        v = receiver_history(result, "velocity", c)
        if not 0 <= receiver < v.shape[1]:
            raise ConfigError("receiver", receiver, f"must be an index below {v.shape[1]}")
        x = np.ascontiguousarray(v[:, receiver])
        f, amp = amplitude_spectrum(x, dt)
        rms = running_rms(x, dt, window=window)
        out[c] = {"frequency": f, "amplitude": amp, "third_octave": third_octave_levels(x, dt),
                  "running_rms": rms, "max_running_rms": float(np.max(rms))}
    return out


def _names(result):
    n = np.asarray(result.receiver_x).size
    names = list(getattr(result, "receiver_names", []) or [])
    return names if len(names) == n else [f"r{i}" for i in range(n)]


def plot_particle_velocity(result, path=None, receivers: Optional[Sequence[int]] = None, scale: float = 1e3,
                           unit: str = "mm/s"):
    """Particle-velocity trajectories at the receivers: ``v_z`` against ``v_x`` (top row) and
    against ``v_y`` (bottom row), one column per receiver (``receivers``: indices, default
    all), equal axes, in mm/s. Needs the horizontal components. Saved to ``path`` (Agg
    backend) when given; returns the Figure."""
    from .vibration_plots import _figure, _save
    vz = receiver_history(result, "velocity", "z")
    vx = receiver_history(result, "velocity", "x")
    vy = receiver_history(result, "velocity", "y")
    names = _names(result)
    idx = list(range(vz.shape[1])) if receivers is None else list(receivers)
    fig = _figure(path, size=(3.6 * len(idx) + 0.6, 7.2))
    axes = np.asarray(fig.subplots(2, len(idx), squeeze=False))
    for col, i in enumerate(idx):
        lim = 1.05 * scale * max(np.max(np.abs(a[:, i])) for a in (vx, vy, vz)) or 1.0
        for row, (h, label) in enumerate(((vx, "x (along the track)"), (vy, "y (across)"))):
            ax = axes[row, col]
            ax.plot(scale * h[:, i], scale * vz[:, i], lw=0.8, color=f"C{col % 10}")
            ax.set_xlim(-lim, lim)
            ax.set_ylim(-lim, lim)
            ax.set_aspect("equal")
            ax.grid(True, alpha=0.3)
            ax.set_xlabel(f"$v_{label[0]}$ [{unit}] {label[2:]}")
            ax.set_ylabel(f"$v_z$ [{unit}]")
            if row == 0:
                ax.set_title(f"{names[i]} (x = {result.receiver_x[i]:g} m, y = {result.receiver_y[i]:g} m)", fontsize=9)
    fig.suptitle("particle-velocity trajectories beside the track")
    return _save(fig, path)


def plot_receiver_components(result, path=None, receivers: Optional[Sequence[int]] = None, quantity: str = "velocity"):
    """``quantity`` at the receivers against time, one panel per recorded component (x, y, z),
    one line per receiver, in the style of :func:`vbikit.plot_receivers`. Returns the Figure."""
    from .vibration_plots import _figure, _save
    comps = _recorded(result)
    names = _names(result)
    scale, unit = {"displacement": (1e3, "mm"), "velocity": (1e3, "mm/s"), "acceleration": (1.0, "m/s$^2$")}[quantity] \
        if quantity in _QUANTITIES else (None, None)
    if scale is None:
        raise ConfigError("quantity", quantity, f"must be one of {', '.join(_QUANTITIES)}")
    fig = _figure(path, size=(9, 2.5 * len(comps) + 0.5))
    axes = np.atleast_1d(fig.subplots(len(comps), 1, sharex=True))
    t = np.asarray(result.receiver_time)
    for ax, c in zip(axes, comps):
        h = receiver_history(result, quantity, c)
        for i in (range(h.shape[1]) if receivers is None else receivers):
            ax.plot(t, scale * h[:, i], lw=0.8, label=f"{names[i]} (y = {result.receiver_y[i]:g} m)")
        ax.set_ylabel(f"{c}: {quantity} [{unit}]")
        ax.grid(True, alpha=0.3)
    axes[0].set_title("free field beside the track (x along, y across, z up)")
    axes[0].legend(fontsize=8, loc="best")
    axes[-1].set_xlabel("time [s]")
    return _save(fig, path)
