"""A track known by its Green's functions as the carrier of the wheels (instead of a bridge),
with the ground and free-field receivers beside it.

``Track(rail=..., ground=..., receivers=[Receiver(x, y), ...])`` goes into
``Simulation(bridge=None, track=Track(...), ...)``. The rail and ground are Green's-function
providers in the core's form: a dict tagged by ``"type"`` (``kelvin_rail``,
``two_layer_rail``, ``half_space``, ``sampled``, ``discrete_track``, ``layered_soil``; field names
as the core's ``GreensSpec``), or any object with a ``to_spec()`` method returning that dict. Arrays in a
dict (a sampled step response) may be numpy arrays; a 2-D ``step`` is flattened
distance-major. A sampled ground may declare the band limit of its samples,
``smoothing_time`` (the standard deviation [s] of the Gaussian they were smoothed by): the
receivers' ``source_spacing`` is then checked against ``2 smoothing_time |v|`` as for the
half-space; without it no band limit is known, the spacing is not checked (default 0.25 m)
and a ripple at ``v / source_spacing`` in the receivers' velocity and acceleration is the
user's to rule out. Every rule is checked by the core when the Track is made (``vbikit.ConfigError``
naming the dotted field, ``rail.foundation_stiffness``; ``track.rail.foundation_stiffness`` in a
whole run).

Units: positions [m], times [s]; receivers' outputs vertical, upward positive: displacement
[m], velocity [m/s], acceleration [m/s^2]. The Green's functions give the vertical response
only, so there are no horizontal components.

What the core supports on a track (refused otherwise, naming the field): every vehicle at
one constant speed and direction from t = 0; no energy output. The rail may be continuously
supported (translation-invariant) or discretely supported (``discrete_track``: periodic in the
load position over a sleeper bay, one source per load position; checked against the direct
coupled FE run of the same track within 0.5% of the static load).

A layered ground: ``{"type": "layered_soil", "smoothing_time": 0.005, "duration": 0.6,
"max_distance": 55.0, "layers": [{"thickness": 2.0, "shear_wave_speed": 200.0,
"poisson_ratio": 0.25, "density": 2000.0, "damping_ratio": 0.0}, ...], "base": {"type":
"half_space", "shear_wave_speed": ..., "poisson_ratio": ..., "density": ...}}`` (or
``"base": {"type": "rigid"}``): computed once before the run (stiffness-matrix method), then
sampled like the half-space. Its ``duration`` should cover ``ground_duration`` (after it the
step response is held at its last value), and its ``max_distance`` must cover every
source-receiver distance of the run (a run that needs more is refused, naming the distance).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

from . import _checks as ck
from .errors import ConfigError

__all__ = ["Receiver", "Track", "QUADRATURES", "ENGINES", "METHODS", "plot_receivers"]

QUADRATURES = ("product_integration", "rectangle")
ENGINES = ("fast", "direct")
#: Recurrences of a track run (``Track.method``).
METHODS = ("toeplitz", "reference")


def _provider(field: str, p: Any) -> Dict[str, Any]:
    """The core's JSON dict of a Green's-function provider."""
    if hasattr(p, "to_spec"):
        p = p.to_spec()
    if not isinstance(p, dict) or "type" not in p:
        raise ConfigError(field, p, "must be a Green's-function provider: a dict with a 'type' "
                                    "(kelvin_rail, two_layer_rail, half_space, sampled, discrete_track, "
                                    "layered_soil)")
    out = {}
    for k, v in p.items():
        if isinstance(v, np.ndarray):
            v = v.reshape(-1).tolist() if k == "step" else v.tolist()
        else:
            v = _plain(v)
        out[str(k)] = v
    return out


def _plain(v: Any) -> Any:
    """numpy scalars and arrays inside nested tables and lists (a layered soil's ``layers``
    and ``base``) as plain Python values."""
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


@dataclass(frozen=True, eq=False)
class Receiver(ck.Config):
    """A point beside the track where the free field is recorded: ``x`` along the track [m]
    (the run's coordinate), ``y`` lateral [m] (positive to the left of +x; the rail lines
    are at the wheels' lateral positions), an optional ``name``."""
    x: float
    y: float
    name: Optional[str] = None

    def __post_init__(self):
        self._set("x", ck.finite("x", self.x))
        self._set("y", ck.finite("y", self.y))
        if self.name is not None and not isinstance(self.name, str):
            raise ConfigError("name", self.name, "must be a string")


@dataclass(frozen=True, eq=False)
class Track(ck.Config):
    """The track under the wheels (see the module doc).

    rail: the rail line's Green's function (one for every rail line; wheels at the same
        lateral position share a line).
    ground: the ground surface's Green's function, needed by receivers.
    receivers: Receiver objects (or (x, y) pairs).
    kernel_duration: length of the rail kernels [s]; the response under a moving wheel must
        settle within it (checked).
    distance_step: spacing [m] of the distances at which the rail is sampled.
    source_spacing: spacing [m] of the source points carrying the contact forces into the
        ground; receivers must be at least this far from every rail line. At most
        2 sigma v (sigma: the ground's smoothing time, v: the fastest speed; a coarser spacing,
        which shows as a ripple at v / source_spacing, is refused with a ConfigError naming the
        limit). None (default): that limit, at most 0.25 m.
    ground_duration: length of the ground kernels [s] (beyond the Rayleigh arrival from the
        farthest source point that matters).
    receiver_every: the receivers are computed every this many time steps (the ground's
        Green's functions sampled at that step, the contact forces hat-filtered onto it); their
        histories have their own time axis ``Result.receiver_time``.
    quadrature: "product_integration" (exact for piecewise-linear forces) or "rectangle"
        (the original recurrence's rule, for comparison).
    engine: "fast" (partitioned FFT convolution) or "direct" (the sum as written); the
        Toeplitz path's history engine. None (default): "fast" there; the reference path sums
        directly and refuses "fast" with a ConfigError naming ``track.engine``.
    method: "toeplitz" (the fast path: every vehicle at one constant speed from t = 0) or
        "reference" (the original recurrence as written: central differences, the direct sum
        over the actual moving distances; takes speed histories, entry times and several
        speeds; cost O(N K); needs ``scheme = central_difference``).
    parallel_receivers: split each step's receiver sums across threads (True / False); None
        (default) decides by the size of the work. Bit-identical results either way.
    receiver_components: the free-field components recorded: ("z",) (vertical, the default)
        or ("x", "y", "z") (also along the track, x, and across it, y: needs a half-space
        ground; the arrays ``receiver_velocity_x`` etc.; a second, longer kernel per source
        point, see README_BENCH.md for its cost). See :mod:`vbikit.receiver_field`.
    """
    rail: Any
    ground: Any = None
    receivers: Tuple[Receiver, ...] = ()
    kernel_duration: float = 0.5
    distance_step: float = 0.05
    source_spacing: Optional[float] = None
    ground_duration: float = 1.0
    receiver_every: int = 1
    quadrature: str = "product_integration"
    engine: Optional[str] = None
    method: str = "toeplitz"
    parallel_receivers: Optional[bool] = None
    receiver_components: Tuple[str, ...] = ("z",)

    def __post_init__(self):
        self._set("rail", _provider("rail", self.rail))
        if self.ground is not None:
            self._set("ground", _provider("ground", self.ground))
        recs = ck.sequence("receivers", self.receivers, "Receiver objects or (x, y) pairs")
        out = []
        for i, r in enumerate(recs):
            if not isinstance(r, Receiver):
                if isinstance(r, (tuple, list)) and len(r) == 2:
                    with ck.at(f"receivers[{i}]"):
                        r = Receiver(*r)
                else:
                    raise ConfigError(f"receivers[{i}]", r, "must be a vbikit.Receiver or an (x, y) pair")
            out.append(r)
        self._set("receivers", tuple(out))
        # Types only; the ranges (durations and spacings > 0, receiver_every >= 1, receivers
        # with a ground, the providers' own rules) are the core's.
        self._set("receiver_every", ck.integer("receiver_every", self.receiver_every, 0))
        for name in ("kernel_duration", "distance_step", "source_spacing", "ground_duration"):
            if name != "source_spacing" or self.source_spacing is not None:
                self._set(name, ck.finite(name, getattr(self, name)))
        ck.text("quadrature", self.quadrature, QUADRATURES)
        if self.engine is not None:
            ck.text("engine", self.engine, ENGINES)
        ck.text("method", self.method, METHODS)
        if self.parallel_receivers is not None and not isinstance(self.parallel_receivers, bool):
            raise ConfigError("parallel_receivers", self.parallel_receivers, "must be True, False or None")
        comps = (self.receiver_components,) if isinstance(self.receiver_components, str) else self.receiver_components
        comps = ck.sequence("receiver_components", comps, "component names ('x', 'y', 'z')")
        if not all(isinstance(c, str) for c in comps):
            raise ConfigError("receiver_components", self.receiver_components, "must be strings ('x', 'y', 'z')")
        self._set("receiver_components", tuple(comps))  # the allowed sets: the core's rule
        ck.core_check("track", self, spec=self.to_spec(), defer_non_finite=True)

    def to_spec(self) -> Dict[str, Any]:
        """The core's JSON dict (``SimulationSpec.track``)."""
        return {"rail": self.rail, "ground": self.ground,
                "receivers": [{"x": r.x, "y": r.y, "name": r.name} for r in self.receivers],
                "kernel_duration": self.kernel_duration, "distance_step": self.distance_step,
                "source_spacing": self.source_spacing, "ground_duration": self.ground_duration,
                "receiver_every": self.receiver_every, "quadrature": self.quadrature, "engine": self.engine,
                "method": self.method, "parallel_receivers": self.parallel_receivers,
                "receiver_components": list(self.receiver_components)}

    @classmethod
    def from_spec(cls, d: Any, path: str = "track") -> "Track":
        """From the dict of a TOML case or of ``to_spec`` (errors name ``path``)."""
        if not isinstance(d, dict):
            raise ConfigError(path, d, "must be a table (rail, ground, receivers, ...)")
        known = {"rail", "ground", "receivers", "kernel_duration", "distance_step", "source_spacing",
                 "ground_duration", "receiver_every", "quadrature", "engine", "method", "parallel_receivers",
                 "receiver_components"}
        for k in d:
            if k not in known:
                raise ConfigError(f"{path}.{k}", d[k], f"unknown field of a track (known: {', '.join(sorted(known))})")
        if "rail" not in d:
            raise ConfigError(f"{path}.rail", None, "required field of a track is missing")
        kw = dict(d)
        recs = kw.pop("receivers", []) or []
        if not isinstance(recs, list):
            raise ConfigError(f"{path}.receivers", recs, "must be a list of receiver tables")
        receivers = []
        for i, r in enumerate(recs):
            if not isinstance(r, dict) or "x" not in r or "y" not in r:
                raise ConfigError(f"{path}.receivers[{i}]", r, "needs x and y")
            with ck.at(f"{path}.receivers[{i}]"):
                receivers.append(Receiver(r["x"], r["y"], r.get("name")))
        with ck.at(path):
            return cls(receivers=tuple(receivers), **kw)


def plot_receivers(result, path=None, receivers: Optional[Sequence[int]] = None, component: str = "z"):
    """The free field at the receivers against time: vertical displacement [mm], velocity
    [mm/s] and acceleration [m/s^2], one line per receiver (``receivers``: indices, default
    all); ``component`` "x" (along the track) or "y" (across) for a run that recorded the
    horizontals. Saved to ``path`` (Agg backend) when given; returns the Figure."""
    import matplotlib
    if path is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    names = list(result.receiver_names) or [f"r{i}" for i in range(result.receiver_x.size)]
    if not names:
        raise ValueError("the result has no receivers (Track(receivers=...))")
    idx = list(range(len(names))) if receivers is None else list(receivers)
    fig, axes = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    from .receiver_field import receiver_history
    for ax, (key, scale, label) in zip(axes, (("displacement", 1e3, "displacement [mm]"),
                                              ("velocity", 1e3, "velocity [mm/s]"),
                                              ("acceleration", 1.0, "acceleration [m/s$^2$]"))):
        data = receiver_history(result, key, component)
        for i in idx:
            x, y = result.receiver_x[i], result.receiver_y[i]
            ax.plot(result.receiver_time, scale * data[:, i], lw=0.8, label=f"{names[i]} (x = {x:g} m, y = {y:g} m)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].set_title({"z": "free field beside the track (vertical, upward positive)",
                       "x": "free field beside the track (along the track, +x)",
                       "y": "free field beside the track (across the track, +y to the left)"}[component])
    axes[0].legend(fontsize=8, loc="best")
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig
