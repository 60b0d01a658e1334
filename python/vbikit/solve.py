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
from .ensemble import Statistics
from .results import Result
from .simulation import Simulation
from .spec import to_json
from .structure import Beam
from .vehicles import VEHICLE_TYPES

__all__ = ["simulate", "prepare", "Model", "modal_analysis", "static_deflection", "newmark_beta", "vehicle_model",
           "evaluate_profile", "ModalAnalysis", "StaticDeflection", "ProgressBar"]

#: On a terminal the progress bar appears once a run has taken this long [s] (so any run
#: longer than a couple of seconds shows progress, whatever its step count, and short runs
#: print nothing).
PROGRESS_DELAY = 2.0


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
    stderr) and a widget in a Jupyter notebook, with rate and time left; nothing is drawn
    until ``delay`` [s] have passed (a run that ends before prints nothing)."""

    def __init__(self, label: str = "vbikit", stream=None, delay: float = 0.0):
        self.label, self.stream, self.delay = label, stream, float(delay)
        self._bar = None

    def __call__(self, step: int, n_steps: int) -> None:
        if self._bar is None:
            from tqdm.auto import tqdm
            self._bar = tqdm(total=max(int(n_steps), 0), desc=self.label, unit="step", file=self.stream,
                             mininterval=0.1, dynamic_ncols=True, delay=self.delay)
        self._bar.update(int(step) - self._bar.n)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _progress_bar(progress: Optional[bool]) -> Optional[ProgressBar]:
    """True: a bar from the start; False: none; None: on a terminal, a bar that appears after
    PROGRESS_DELAY seconds (the run's length is not guessed from its step count: the cost of
    a step varies by orders of magnitude with the bridge and the traffic)."""
    if progress is not None:
        return ProgressBar() if progress else None
    try:
        tty = sys.stderr.isatty()
    except (AttributeError, ValueError):
        tty = False
    return ProgressBar(delay=PROGRESS_DELAY) if tty else None


def simulate(sim: Simulation, progress: Optional[bool] = None) -> Result:
    """Run ``sim`` in the core and return its Result (``prepare(sim).run()``).

    progress: True shows a progress bar on stderr, False never; None (default) shows it when
    stderr is a terminal and the run takes more than PROGRESS_DELAY (2) seconds.
    Raises ConfigError (invalid input, before any step) or SolverError (numerical failure).
    """
    if not isinstance(sim, Simulation):
        raise ConfigError("simulation", sim, "must be a vbikit.Simulation")
    core = _core()
    bar = _progress_bar(progress)
    try:
        raw = core.simulate(to_json(sim), bar)
    finally:
        if bar is not None:
            bar.close()
    return _attach(Result.from_dict(raw, deck_length=_deck_length(sim)), sim)


def _attach(result: Result, sim: Simulation) -> Result:
    # The run's configuration rides along (not exported): animation and drive-by read the
    # vehicles' geometry and the road from it.
    result.simulation = sim
    return result


def _deck_length(sim: Simulation) -> float:
    return sim.bridge.length if sim.bridge is not None else float("nan")


class Model:
    """A simulation validated, assembled and factored once, to run many times (from
    :func:`prepare`). Shareable across threads; every run starts from the same prepared
    structure and vehicles.

    - ``run(sample=None)``: one run; ``sample=k`` draws realisation ``k`` of every random
      profile (its ``seed`` kept, its ``sample`` set to ``k``), ``None`` uses them as configured.
    - ``run_many(samples, threads=None)``: one run per sample, in parallel in the core (GIL
      released; ``threads=None`` uses every core), results in the order of ``samples`` and
      identical to serial runs.
    """

    def __init__(self, sim: Simulation, prepared) -> None:
        self.simulation = sim
        self._prepared = prepared

    @property
    def n_steps(self) -> int:
        """Time steps of one run."""
        return int(self._prepared.n_steps)

    def run(self, sample: Optional[int] = None, progress: Optional[bool] = None) -> Result:
        bar = _progress_bar(progress)
        try:
            raw = self._prepared.run(_sample_index(sample, "sample"), bar)
        finally:
            if bar is not None:
                bar.close()
        return _attach(Result.from_dict(raw, deck_length=_deck_length(self.simulation)), self.simulation)

    def run_streamed(self, sink, sample: Optional[int] = None, chunk_steps: int = 4096, resume: Optional[bytes] = None) -> dict:
        """One run streamed to ``sink`` in chunks of ``chunk_steps`` steps (only one chunk of
        history is held): ``sink.rows(step, rows) -> bool`` gets the new history rows (a dict
        like ``run``'s raw table, with ``_units`` and ``_dims``; False interrupts),
        ``sink.wants_checkpoint(step) -> bool`` and ``sink.checkpoint(step, state: bytes)``
        take the run's state after a chunk; ``resume``: such bytes, the run continues from
        their step, bit for bit. Returns the non-history part of the table (reductions, DAF,
        static arrays, ``n_steps``). An exception raised by the sink propagates unchanged."""
        if isinstance(chunk_steps, bool) or not isinstance(chunk_steps, (int, np.integer)) or chunk_steps < 0:
            raise ConfigError("chunk_steps", chunk_steps, "must be a non-negative int")  # >= 1: the core's rule
        if resume is not None and not isinstance(resume, (bytes, bytearray)):
            raise ConfigError("resume", type(resume).__name__, "must be the bytes of a checkpoint or None")
        return self._prepared.run_streamed(sink, _sample_index(sample, "sample"), int(chunk_steps), None if resume is None else bytes(resume))

    def run_many(self, samples, threads: Optional[int] = None, progress: Optional[bool] = None) -> list:
        """One Result per entry of ``samples`` (an int n means ``range(n)``)."""
        ks = self._samples(samples)
        threads = self._threads(threads)
        show = progress if progress is not None else _is_tty() and len(ks) > 1
        bar = ProgressBar("vbikit runs") if show else None
        deck = _deck_length(self.simulation)
        try:
            # Each Result is made while the later samples still run (the binding calls the
            # wrapper in input order as the runs finish).
            return self._prepared.run_many(ks, threads, bar, lambda raw: _attach(Result.from_dict(raw, deck_length=deck), self.simulation))
        finally:
            if bar is not None:
                bar.close()

    def statistics(self, samples, threads: Optional[int] = None, progress: Optional[bool] = None) -> Statistics:
        """Mean and standard deviation across ``samples`` (an int n means ``range(n)``) of
        every history and peak, and the ensemble DAF: a :class:`vbikit.Statistics`. The runs
        go in parallel in the core and are folded in sample order (Welford), so the numbers
        are the same for any ``threads``; only one chunk of runs is held at a time."""
        ks = self._samples(samples)
        threads = self._threads(threads)
        show = progress if progress is not None else _is_tty() and len(ks) > 1
        bar = ProgressBar("vbikit runs") if show else None
        try:
            raw = self._prepared.statistics(ks, threads, bar)
        finally:
            if bar is not None:
                bar.close()
        return Statistics(raw)

    @staticmethod
    def _samples(samples) -> list:
        if isinstance(samples, (int, np.integer)) and not isinstance(samples, bool):
            samples = range(int(samples))
        try:
            return [_sample_index(k, f"samples[{i}]") for i, k in enumerate(samples)]
        except TypeError:
            raise ConfigError("samples", samples, "must be an int or a sequence of non-negative ints") from None

    @staticmethod
    def _threads(threads):
        if threads is not None and (isinstance(threads, bool) or not isinstance(threads, (int, np.integer))):
            raise ConfigError("threads", threads, "must be a positive int or None")
        return None if threads is None else int(threads)


def _sample_index(k, field: str):
    if k is None:
        return None
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 0 or k >= 2**64:
        raise ConfigError(field, k, "must be a non-negative int below 2**64")
    return int(k)


def _is_tty() -> bool:
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


def prepare(sim: Simulation, streamed: bool = False) -> Model:
    """Validate ``sim`` and build it once (assembly, factorisation, vehicles, profiles) for
    :meth:`Model.run` and :meth:`Model.run_many`. Raises ConfigError before any computation.
    ``streamed=True``: for :meth:`Model.run_streamed`, the recording of the whole run is not
    claimed against the memory limit (a streamed run holds one chunk of it)."""
    if not isinstance(sim, Simulation):
        raise ConfigError("simulation", sim, "must be a vbikit.Simulation")
    return Model(sim, _core().prepare(to_json(sim), bool(streamed)))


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
    """The first ``n_modes`` bending modes of ``beam`` (1 <= n_modes <= free DOFs); on a beam
    with torsion the lowest modes of the whole beam, torsion modes included (a pure
    torsion mode's ``mode_shapes`` column, w at the nodes, is zero).

    Each returned mode's frequency is within about 1e-8 relative of the FE model's, on any
    mesh: the core checks an error bound per mode and raises ``SolverError`` naming a mode
    that fails it rather than returning it."""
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
    stiffness [n x n], gravity_load [n], wheels (dicts), static_wheel_loads [N], total_mass [kg]."""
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
