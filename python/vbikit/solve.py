"""Entry points that run the compiled core: ``simulate`` and the thin wrappers
``modal_analysis``, ``static_deflection``, ``newmark_beta``, ``vehicle_model`` and
``evaluate_profile``. The compiled module is imported on first use, so configuration and
results work without it."""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np

from .errors import ConfigError
from .profiles import PROFILE_TYPES
from .results import Result
from .simulation import Simulation
from .spec import to_json
from .structure import Beam
from .vehicles import VEHICLE_TYPES

__all__ = ["simulate", "modal_analysis", "static_deflection", "newmark_beta", "vehicle_model",
           "evaluate_profile", "ModalAnalysis", "StaticDeflection", "ProgressBar"]

LONG_RUN_STEPS = 200_000


def _core():
    try:
        from . import _core as core
    except ImportError as err:
        raise ImportError(
            "vbikit's compiled core (vbikit._core) is not built: run `maturin develop --release` "
            f"in the repository (or `pip install .`). ({err})") from None
    return core


class ProgressBar:
    """The run's progress bar, ``bar(step, n_steps)`` (the core calls it at most every 50 ms
    and at the last step): a ``tqdm.auto`` bar, i.e. text on a terminal (``stream``, default
    stderr) and a widget in a Jupyter notebook, with rate and time left."""

    def __init__(self, label: str = "vbikit", stream=None):
        self.label, self.stream = label, stream
        self._bar = None

    def __call__(self, step: int, n_steps: int) -> None:
        if self._bar is None:
            from tqdm.auto import tqdm
            self._bar = tqdm(total=max(int(n_steps), 0), desc=self.label, unit="step", file=self.stream,
                             mininterval=0.1, dynamic_ncols=True)
        self._bar.update(int(step) - self._bar.n)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _wants_progress(sim: Simulation, progress: Optional[bool]) -> bool:
    if progress is not None:
        return bool(progress)
    try:
        tty = sys.stderr.isatty()
    except (AttributeError, ValueError):
        tty = False
    return tty and sim.estimated_steps() > LONG_RUN_STEPS


def simulate(sim: Simulation, progress: Optional[bool] = None) -> Result:
    """Run ``sim`` in the core and return its Result.

    progress: True shows a progress bar on stderr, False never; None (default) shows it when
    stderr is a terminal and the run is long (> 2e5 steps).
    Raises ConfigError (invalid input, before any step) or SolverError (numerical failure).
    """
    if not isinstance(sim, Simulation):
        raise ConfigError("simulation", sim, "must be a vbikit.Simulation")
    core = _core()
    bar = ProgressBar() if _wants_progress(sim, progress) else None
    try:
        raw = core.simulate(to_json(sim), bar)
    finally:
        if bar is not None:
            bar.close()
    deck = sim.bridge.length if sim.bridge is not None else float("nan")
    return Result.from_dict(raw, deck_length=deck)


def _beam_json(beam: Beam) -> str:
    if not isinstance(beam, Beam):
        raise ConfigError("beam", beam, "must be a vbikit.Beam")
    return to_json(beam)


@dataclass(frozen=True)
class ModalAnalysis:
    """Modes of a beam: circular frequencies [rad/s], frequencies [Hz], node x [m] and
    mass-normalised mode shapes (w at the nodes, ``n_nodes x n_modes``)."""
    circular_frequencies: np.ndarray
    frequencies_hz: np.ndarray
    node_x: np.ndarray
    mode_shapes: np.ndarray


def modal_analysis(beam: Beam, n_modes: int) -> ModalAnalysis:
    """The first ``n_modes`` bending modes of ``beam``."""
    d = _core().modal_analysis(_beam_json(beam), int(n_modes))
    return ModalAnalysis(*(np.asarray(d[k], dtype=float) for k in
                           ("circular_frequencies", "frequencies_hz", "node_x", "mode_shapes")))


@dataclass(frozen=True)
class StaticDeflection:
    """Static deflection w [m] (upward positive) at the nodes x [m]."""
    node_x: np.ndarray
    displacement: np.ndarray


def static_deflection(beam: Beam, loads: Sequence[Tuple[float, float]]) -> StaticDeflection:
    """Static deflection of ``beam`` under point loads ``[(x [m], force [N]), ...]``; force
    upward positive (a wheel pressing down with W is ``(x, -W)``)."""
    pairs = [(float(x), float(f)) for x, f in loads]
    d = _core().static_deflection(_beam_json(beam), pairs)
    return StaticDeflection(np.asarray(d["node_x"], dtype=float), np.asarray(d["displacement"], dtype=float))


def newmark_beta(m, c, k, f, dt: float, x0=None, gamma: float = 0.5, beta: float = 0.25):
    """The VBI lecture's ``newmark_beta`` listing for a linear time-invariant system
    ``m x'' + c x' + k x = f(t)`` (acceleration form, ``A = m + dt gamma c + dt^2 beta k``).

    m, c, k: scalars or n x n arrays; f: ``n_t`` values (scalar system) or ``n_t x n``;
    x0: initial displacement, velocity, acceleration: shape (3,) for a scalar system, or
        (3, n) rows (as the core takes it); default zeros.
    Returns ``(t, x, dx, ddx)``, each ``n_t`` (scalar system) or ``n_t x n``.
    """
    scalar = np.ndim(m) == 0
    m2, c2, k2 = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (m, c, k))
    n = m2.shape[0]
    f2 = np.asarray(f, dtype=float)
    f2 = f2.reshape(-1, 1) if f2.ndim == 1 else f2
    x02 = np.zeros((3, n)) if x0 is None else np.asarray(x0, dtype=float).reshape(3, n)
    t, x, dx, ddx = _core().newmark_beta(m2, c2, k2, f2, float(dt), x02, float(gamma), float(beta))
    out = [np.asarray(a, dtype=float) for a in (x, dx, ddx)]
    if scalar:
        out = [a.reshape(-1) for a in out]
    return (np.asarray(t, dtype=float), *out)


def vehicle_model(vehicle) -> dict:
    """The generic model the core builds from ``vehicle``: name, dof_names, mass, damping,
    stiffness [n x n], gravity_load [n], wheels (dicts), static_wheel_loads [N]."""
    if not isinstance(vehicle, VEHICLE_TYPES):
        raise ConfigError("vehicle", vehicle, "must be a vbikit vehicle")
    d = dict(_core().vehicle_model(to_json(vehicle)))
    for key in ("mass", "damping", "stiffness", "gravity_load", "static_wheel_loads"):
        if key in d:
            d[key] = np.asarray(d[key], dtype=float)
    return d


def evaluate_profile(profile, x) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(r, dr/dx, d2r/dx2)`` of ``profile`` at positions ``x`` [m] as the core sees it."""
    if not isinstance(profile, PROFILE_TYPES):
        raise ConfigError("profile", profile, "must be a vbikit profile")
    xs = np.ascontiguousarray(np.asarray(x, dtype=float).reshape(-1))
    r, dr, ddr = _core().evaluate_profile(to_json(profile), xs)
    shape = np.shape(x)
    return tuple(np.asarray(a, dtype=float).reshape(shape) for a in (r, dr, ddr))  # type: ignore[return-value]
