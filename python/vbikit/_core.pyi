"""Stubs of the compiled module ``vbikit._core`` (pyo3). All JSON arguments are the
serde form of the core's specs (see ``vbikit.spec``). Errors: ``vbikit.errors.ConfigError``
(invalid input) and ``vbikit.errors.SolverError`` (numerical failure); ``MemoryError`` when an
allocation the memory limit allows cannot be made; ``KeyboardInterrupt`` on Ctrl-C (during
preparation too)."""

from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

_F = NDArray[np.float64]

def simulate(spec_json: str, progress: Optional[Callable[[int, int], None]] = None) -> Dict[str, object]:
    """Run a SimulationSpec. Returns the core's table of named arrays: ``{name: value,
    "_units": {name: unit}, "_dims": {name: (dim, ...)}}`` (time, contact_force, displacement,
    ..., per vehicle ``vehicles[i].name`` / ``.dof_names`` / ``.displacement`` ..., the deck's
    peak ``deck_peak.displacement`` / ``.x`` / ``.time``, and the reductions
    ``QUANTITY.max`` / ``.min`` / ``.peak`` / ``.peak_time`` / ``.rms``). Arrays have their
    shape (``time x wheel`` ...); histories not kept have zero rows. ``twist`` [rad] is
    ``time x position`` on a beam with torsion (``time x 0`` without).
    A track's receivers: ``receiver_names``, ``receiver_x``, ``receiver_y``, ``receiver_time``,
    ``receiver_displacement`` / ``_velocity`` / ``_acceleration`` (``receiver_time x receiver``).
    ``progress(done, total)`` is called at most every 50 ms and at the end, when given."""
    ...

def validate(spec_json: str) -> None:
    """Raise the ConfigError ``simulate`` would raise before its first step, or return."""
    ...

class PreparedModel:
    """A SimulationSpec validated, assembled and factored once (from ``prepare``)."""
    @property
    def n_steps(self) -> int: ...
    def run(self, sample: Optional[int] = None, progress: Optional[Callable[[int, int], None]] = None) -> Dict[str, object]:
        """One run (keys as ``simulate``); ``sample=k`` draws realisation k of every random profile."""
        ...
    def run_streamed(self, sink: object, sample: Optional[int] = None, chunk_steps: int = 4096,
                     resume: Optional[bytes] = None) -> Dict[str, object]:
        """One run streamed to ``sink`` (``rows(step, rows: dict) -> bool``,
        ``wants_checkpoint(step) -> bool``, ``checkpoint(step, state: bytes) -> None``) in chunks
        of ``chunk_steps`` steps, resumable from a checkpoint's bytes; returns the non-history
        table (keys as ``run`` without the histories)."""
        ...
    def run_many(self, samples: Sequence[int], threads: Optional[int] = None,
                 progress: Optional[Callable[[int, int], None]] = None,
                 wrap: Optional[Callable[[Dict[str, object]], object]] = None) -> List[object]:
        """One run per sample, in parallel (GIL released), in input order; ``progress(runs_done, runs_total)``;
        ``wrap(dict)`` makes each entry (called in input order while later samples run; default: the dict)."""
        ...
    def statistics(self, samples: Sequence[int], threads: Optional[int] = None,
                   progress: Optional[Callable[[int, int], None]] = None) -> Dict[str, object]:
        """Welford mean and std across samples of every history (``NAME.mean``, ``NAME.std``)
        and peak (``NAME.peak_abs.mean``, ``.std``), ``daf_ensemble``, ``n_samples``, with
        ``_units`` and ``_dims``; folded in sample order (independent of ``threads``)."""
        ...

def prepare(spec_json: str, streamed: bool = False) -> PreparedModel:
    """Validate and prepare a SimulationSpec (``streamed``: the whole run's recording is not
    claimed against the memory limit, for ``run_streamed``)."""
    ...

def modal_analysis(beam_json: str, n_modes: int) -> Dict[str, _F]:
    """{circular_frequencies [rad/s], frequencies_hz, node_x [m], mode_shapes (n_nodes x
    n_modes, w at nodes, mass-normalised)}."""
    ...

def static_deflection(beam_json: str, loads: Sequence[Tuple[float, float]]) -> Dict[str, _F]:
    """{node_x, displacement, rotation} under point loads (x [m], force [N], upward positive)."""
    ...

def deck_shape(node_x: _F, nodal_displacement: _F, nodal_rotation: _F, x: _F) -> _F:
    """w(x, t) [m] (``n_t x len(x)``) from nodal w [m] and dw/dx [rad] histories (``n_t x
    n_nodes``) by the elements' Hermite shape functions."""
    ...

def newmark_beta(m: _F, c: _F, k: _F, f: _F, dt: float,
                 x0: _F, gamma: float = 0.5, beta: float = 0.25) -> Tuple[_F, _F, _F, _F]:
    """The VBI lecture's Newmark listing for LTI systems: m, c, k are n x n, f is n_t x n, x0 is 3 x n
    (rows: x, dx, ddx); returns (t, x, dx, ddx), the last three n_t x n."""
    ...

def vehicle_model(vehicle_json: str) -> Dict[str, object]:
    """{name, dof_names, mass, damping, stiffness, gravity_load, wheels (list of dicts),
    static_wheel_loads, total_mass} of the generic model built from a VehicleSpec."""
    ...

def builtin_vehicle(name: str) -> str:
    """The JSON spec of a built-in flexible truck by name (tata_3516c, validation_two_axle)."""
    ...

def evaluate_profile(profile_json: str, x: _F) -> Tuple[_F, _F, _F]:
    """(r, dr/dx, d2r/dx2) of a ProfileSpec at x [m]."""
    ...

# Lumped systems and ride comfort (issue 4).
def lumped_system(system_json: str, outputs_json: Optional[str] = None) -> Dict[str, object]:
    """{dof_names, input_names, output_names, mass, damping, stiffness, b0, b1, a, b, c, d,
    frequencies_hz, mode_shapes, eigenvalues_re, eigenvalues_im, damped_frequencies_hz,
    damping_ratios, complex_shapes_re, complex_shapes_im (2n x 2n, column k for eigenvalue k)}."""
    ...

def lumped_frequency_response(system_json: str, outputs_json: Optional[str], freqs: Sequence[float]) -> Tuple[_F, _F]:
    """(re, im) of H(j 2 pi f), each n_f x (p*m)."""
    ...

def lumped_transfer_polynomials(system_json: str, outputs_json: Optional[str], output: int, input: int) -> Tuple[List[float], List[float]]: ...
def lumped_time_response(system_json: str, outputs_json: Optional[str], input: int, dt: float, n_t: int, kind: str) -> Tuple[_F, List[float]]:
    """(y n_t x p, direct_feedthrough = D[:, input])."""
    ...
def comfort(a_w: float) -> Tuple[str, List[str]]: ...
def lumped_static_response(system_json: str, inputs: Sequence[float]) -> List[float]: ...
def lumped_vehicle(system_json: str) -> str: ...
def ride_time(ride_json: str, record: bool = False) -> Dict[str, object]: ...
def ride_frequency(ride_json: str, freqs: Sequence[float]) -> Dict[str, object]: ...

def validate(spec_json: str) -> Dict[str, float]:
    """Every check and preparation step of ``simulate`` without stepping:
    {n_steps, duration [s], estimated_bytes, memory_limit [bytes]}."""
    ...
def validate_ride(ride_json: str) -> None: ...
def check_part(kind: str, json: str) -> None:
    """The core's rules for one part alone: kind "beam", "vehicle", "profile", "speed",
    "track" or "train" (fields start with kind; no memory claims)."""
    ...
def check_beam_size(field: str, n_elements: float, memory_limit: Optional[float] = None) -> None: ...
def default_memory_limit() -> float: ...
def train_runs(train_json: str) -> str:
    """The train's vehicle runs, one per wagon in train order: a JSON list of
    ``VehicleRunSpec`` (fields of errors start with ``train``)."""
    ...
def profile_samples(profile_json: str) -> Tuple[_F, _F]:
    """(x [m], r [m]): the grid and elevations of a synthesised profile, the spline's knots
    a run interpolates."""
    ...
def target_psd(profile_json: str, n: Sequence[float]) -> List[float]:
    """G(n) [m^3] of a random profile's spectrum at spatial frequencies n [cycle/m]."""
    ...
def iso_class_gd(cls: str) -> float:
    """Gd(n0) [m^3] of an ISO 8608 class letter A-H (ConfigError on ``class`` otherwise)."""
    ...
def iso_class_bounds(k: int) -> Tuple[float, float]:
    """[lower, upper) bounds of Gd(n0) [m^3] of ISO 8608 class index k (0 = A)."""
    ...
def iso_class_of(gd_n0: float) -> str:
    """The ISO 8608 class letter whose bounds hold Gd(n0) [m^3] (clipped to A..H)."""
    ...

# Rail vehicles and vibration metrics.
def rail_wagon_presets() -> List[str]: ...
def rail_wagon_preset(name: str) -> str:
    """The built-in wagon ``name`` as the spec's JSON (a ``rail_wagon`` without its tag)."""
    ...
def amplitude_spectrum(signal: _F, dt: float) -> Tuple[_F, _F]:
    """(frequency [Hz], one-sided amplitude)."""
    ...
def third_octave_levels(signal: _F, dt: float, f_min: float, f_max: float, reference: float) -> Dict[str, _F]:
    """{index, centre, lower, upper, mean_square, level} of the IEC 61260 base-10 bands."""
    ...
def running_rms(signal: _F, dt: float, weighting_json: str) -> _F: ...
