"""A whole run: the bridge (or none: a rigid road), the vehicles and how they travel, the
road profiles, the time integration scheme and what to record.

Units: time [s], speed [m/s], positions and lengths [m].

The classes coerce types (numbers, finite values as JSON can carry them, integers in the
core's unsigned range, booleans) and nothing else: the rules on ranges and on how fields
relate (speed histories, directions, Newmark's parameters, profile indices and counts, output
positions on the deck, the default duration, bridge or track) are the core's, reached through
:func:`vbikit.validate` (and ``simulate``), which names the dotted field, the value and the rule.
A constant speed (> 0) is checked by the core when the VehicleRun is made (``check_part``);
a speed history's rules (times from 0, strictly increasing, speeds >= 0 and not all 0) when
the run is validated.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Optional, Tuple, Union

import numpy as np

from . import _checks as ck
from .errors import ConfigError
from .profiles import PROFILE_TYPES, Profile, Smooth
from .structure import Bridge
from .track import Track
from .vehicles import VEHICLE_TYPES, Vehicle

__all__ = ["SpeedHistory", "VehicleRun", "Newmark", "CentralDifference", "Outputs", "Simulation"]


@dataclass(frozen=True, eq=False)
class SpeedHistory(ck.Config):
    """Speed [m/s] piecewise linear in time [s] since entry between the points; held
    constant after the last point (and at the first value before the first point)."""
    time: np.ndarray
    speed: np.ndarray

    def __post_init__(self):
        # Times from 0, strictly increasing, speeds >= 0 and not all 0, one per time: the
        # core's rules (checked when the run is validated).
        self._set("time", ck.array("time", self.time, 1, "finite"))
        self._set("speed", ck.array("speed", self.speed, 1, "finite"))


@dataclass(frozen=True, eq=False)
class VehicleRun(ck.Config):
    """One vehicle in the run.

    speed: constant speed [m/s] (> 0), or a SpeedHistory.
    entry_time: time [s] at which the vehicle starts moving (standing still before).
    direction: +1 travels toward +x entering at x = 0; -1 toward -x entering at x = L.
    approach_length: distance [m] from the front wheel to the deck entry at the start.
    wheel_profiles: index into ``Simulation.profiles`` under each wheel (default: all 0).
    lateral_position: lateral position [m] of the vehicle's centre line on the deck, positive
        to the left of +x (the eccentricity of its wheel path; wheels add their own offsets).

    Ranges and counts (entry_time, approach_length >= 0, direction +1 or -1, one profile index
    per wheel, each below the number of profiles) are the core's rules (see the module doc).
    """
    vehicle: Vehicle
    speed: Union[float, SpeedHistory]
    entry_time: float = 0.0
    direction: int = 1
    approach_length: float = 0.0
    wheel_profiles: Optional[Tuple[int, ...]] = None
    lateral_position: float = 0.0

    def __post_init__(self):
        if not isinstance(self.vehicle, VEHICLE_TYPES):
            raise ConfigError("vehicle", self.vehicle, "must be a vbikit vehicle (HalfCar, GenericVehicle, ...)")
        if not isinstance(self.speed, SpeedHistory):
            # > 0 is the core's rule; the field is ``speed`` here (``speed.value`` in the JSON).
            self._set("speed", ck.finite("speed", self.speed))
            ck.core_check("speed", self, spec={"type": "constant", "value": self.speed}, rename={"value": "speed"})
        self._set("entry_time", ck.finite("entry_time", self.entry_time))
        self._set("direction", ck.integer("direction", self.direction, -(2 ** 31), 2 ** 31 - 1))
        self._set("approach_length", ck.finite("approach_length", self.approach_length))
        self._set("lateral_position", ck.finite("lateral_position", self.lateral_position))
        if self.wheel_profiles is not None:
            wp = ck.sequence("wheel_profiles", self.wheel_profiles, "profile indices (one per wheel)")
            self._set("wheel_profiles", tuple(ck.integer(f"wheel_profiles[{j}]", i, 0) for j, i in enumerate(wp)))

    @property
    def min_speed(self) -> float:
        if isinstance(self.speed, SpeedHistory):
            return float(self.speed.speed[-1]) if self.speed.speed[-1] > 0 else float(self.speed.speed.max())
        return float(self.speed)


@dataclass(frozen=True, eq=False)
class Newmark(ck.Config):
    """Newmark-beta (``gamma = 1/2, beta = 1/4``: average acceleration, unconditionally
    stable for linear systems)."""
    gamma: float = 0.5
    beta: float = 0.25

    def __post_init__(self):
        # gamma >= 1/2 and beta >= 0 are the core's rules.
        self._set("gamma", ck.finite("gamma", self.gamma))
        self._set("beta", ck.finite("beta", self.beta))


@dataclass(frozen=True, eq=False)
class CentralDifference(ck.Config):
    """Explicit central difference; the core refuses dt above its critical step 2/omega_max."""


@dataclass(frozen=True, eq=False)
class Outputs(ck.Config):
    """What to record.

    positions: deck positions [m] for displacement / velocity / acceleration / bending
        moment histories (default: midspan).
    all_nodes: also record w, w', w'' of every node.
    every: record nodal histories every ``every``-th step.
    energy: record the energy terms [J] and the work of the moving contacts each step.
    histories: which per-step histories are kept (time, wheels, positions, vehicle DOFs,
        energy): ``True`` (default) every one; ``False`` none, only the reductions
        (``Result.reductions``: extremes with their times and RMS of every channel, and the
        DAF), so memory stays flat in run length; or a list of history names,
        ``contact_force``, ``wheel_position``, ``road_input``, ``deflection_under_wheel``,
        ``displacement``, ``velocity``, ``acceleration``, ``bending_moment``,
        ``static_displacement``, ``static_bending_moment``, ``twist``,
        ``vehicles.displacement``, ``vehicles.velocity``, ``vehicles.acceleration``, ``energy``
        (with ``energy=True``): only those, with the time axis; the others have no rows
        (``n_t x 0`` in the Result) and cost the run nothing. The reductions are asked for
        apart (``reductions``) and see every step either way.
    history_every: keep every ``history_every``-th step in the histories (decimation; the
        reductions still see every step).
    lateral_positions: lateral coordinate y [m] of each position (positive to the left of +x:
        a girder line, the kerb; default the centre line): displacement, velocity and
        acceleration are those of the deck point (x, y), w + y phi on a beam with torsion,
        whose twist phi [rad] at the positions is recorded too (``Result.twist``).
    vehicles: whose wheels and DOFs are recorded, ``"all"`` (default) or a list of vehicle
        indices: the wheel columns are then the listed vehicles' wheels (``wheel_vehicle``
        names each column's vehicle), the other vehicles have no histories or reductions,
        and a vehicle not listed is no longer integrated once it has left the deck (unless
        ``energy``). The deck's outputs see every vehicle on it.
    reductions: which reductions are computed, ``"all"`` (default) or a list of names:
        ``contact_force``, ``displacement``, ``velocity``, ``acceleration``,
        ``bending_moment``, ``static_displacement``, ``static_bending_moment``, ``twist``,
        ``vehicles.displacement``, ``vehicles.velocity``, ``vehicles.acceleration``, ``daf``,
        ``deck_peak`` (left-out ``daf`` and ``deck_peak`` are NaN). With ``histories=False``
        the run then does only the work asked for.
    """
    positions: Optional[np.ndarray] = None
    all_nodes: bool = False
    every: int = 1
    energy: bool = False
    histories: Union[bool, Tuple[str, ...]] = True
    history_every: int = 1
    lateral_positions: Optional[np.ndarray] = None
    vehicles: Union[str, Tuple[int, ...]] = "all"
    reductions: Union[str, Tuple[str, ...]] = "all"

    def __post_init__(self):
        if self.positions is not None:
            p = self.positions
            self._set("positions", ck.array("positions", [p] if ck._is_number(p) else p, 1, "finite", min_len=1))
        self._set("all_nodes", ck.boolean("all_nodes", self.all_nodes))
        # The range rules (>= 1) of every and history_every are the core's: coerce only.
        self._set("every", ck.integer("every", self.every, 0))
        self._set("energy", ck.boolean("energy", self.energy))
        # True, False or a list: the names' rules are the core's.
        if isinstance(self.histories, (bool, np.bool_)):
            self._set("histories", bool(self.histories))
        else:
            h = ck.sequence("histories", self.histories, "history names (or true / false)")
            self._set("histories", tuple(ck.text(f"histories[{k}]", n) for k, n in enumerate(h)))
        self._set("history_every", ck.integer("history_every", self.history_every))
        if self.lateral_positions is not None:
            y = self.lateral_positions
            self._set("lateral_positions", ck.array("lateral_positions", [y] if ck._is_number(y) else y, 1, "finite", min_len=1))
        # "all" or a list: the word and the indices' and names' rules are the core's.
        if not isinstance(self.vehicles, str):
            v = ck.sequence("vehicles", self.vehicles, "vehicle indices")
            self._set("vehicles", tuple(ck.integer(f"vehicles[{k}]", i, 0) for k, i in enumerate(v)))
        if not isinstance(self.reductions, str):
            r = ck.sequence("reductions", self.reductions, "reduction names")
            self._set("reductions", tuple(ck.text(f"reductions[{k}]", n) for k, n in enumerate(r)))


@dataclass(frozen=True, eq=False)
class Torsion(ck.Config):
    """Deprecated: give the torsion on the bridge instead (``Beam.uniform(...,
    torsional_stiffness=GJ, polar_mass_per_length=I_b)`` and ``Modal(n_b, torsion_modes=n_T)``),
    which both solvers read. Still accepted by ``SemiAnalytical(torsion=...)`` for a beam
    without torsion properties (refused beside them): closed-form modes ``sin(l pi x / L)``,
    frequencies ``(l pi / L) sqrt(GJ / I_b)``.

    torsional_rigidity: GJ [N m^2]; polar_inertia: I_b [kg m^2/m]; n_modes: n_T (>= 1);
    damping_ratio: modal damping of every torsion mode [-].
    """
    torsional_rigidity: float
    polar_inertia: float
    n_modes: int
    damping_ratio: float = 0.0

    def __post_init__(self):
        # GJ, I_b > 0, 1 <= n_modes <= the core's maximum, 0 <= damping_ratio < 1: the core's rules.
        self._set("torsional_rigidity", ck.finite("torsional_rigidity", self.torsional_rigidity))
        self._set("polar_inertia", ck.finite("polar_inertia", self.polar_inertia))
        self._set("n_modes", ck.integer("n_modes", self.n_modes, 0))
        self._set("damping_ratio", ck.finite("damping_ratio", self.damping_ratio))


ROUGHNESS_INTEGRALS = ("closed_form", "first_order_hold")


@dataclass(frozen=True, eq=False)
class SemiAnalytical(ck.Config):
    """The semi-analytical solver: the coupled modal system in first-order form, decoupled by
    its complex eigen decomposition and integrated exactly over each step (second order in the
    step where wheels are on the deck, exact while none is). Needs a ``Modal`` bridge that is
    one uniform simply supported span (or no bridge) and tyre contact (no moving masses). The
    bridge's torsion (the beam's GJ and I_b, ``Modal(n_b, torsion_modes=n_T)``) is read as the
    Newmark solver reads it.

    roughness_integrals: ``"closed_form"`` (default): a harmonic road (``method =
        "harmonic_exact"``) is integrated exactly over each step, whatever its wavelengths;
        other profiles by the first-order hold. ``"first_order_hold"``: every profile sampled at
        the step ends.
    torsion: deprecated (a ``DeprecationWarning``): ``Torsion(...)`` for a beam without
        torsion properties; give the torsion on the bridge instead.
    """
    torsion: Optional[Torsion] = None
    roughness_integrals: str = "closed_form"

    def __post_init__(self):
        if self.torsion is not None:
            if not isinstance(self.torsion, Torsion):
                raise ConfigError("torsion", self.torsion, "must be a vbikit.Torsion or None")
            warnings.warn("SemiAnalytical(torsion=...) is deprecated: give the torsion on the bridge "
                          "(Beam.uniform(..., torsional_stiffness=, polar_mass_per_length=), Modal(n, torsion_modes=))",
                          DeprecationWarning, stacklevel=3)
        if self.roughness_integrals not in ROUGHNESS_INTEGRALS:
            raise ConfigError("roughness_integrals", self.roughness_integrals, "must be 'closed_form' or 'first_order_hold'")


SOLVERS = ("newmark", "semi_analytical")


@dataclass(frozen=True, eq=False)
class Simulation(ck.Config):
    """A whole run.

    bridge: the structure, or None for vehicles on a rigid road.
    vehicles: VehicleRun objects (a single one is accepted).
    time_step: dt [s].
    profiles: road profiles (default: one Smooth profile).
    scheme: Newmark() or CentralDifference().
    duration: run length [s]; default (the core's rule, ``estimated_duration()``): until the
        last wheel of every vehicle has left the deck; without a deck (a rigid road, a track)
        until every vehicle has travelled its approach_length plus its wheelbase, so a
        single-wheel vehicle there is given a duration or an approach_length.
    outputs: Outputs().
    memory_limit: limit [bytes] for the buffers that grow with the input (synthesised
        profiles, the bridge model, the recorded histories); default: half of the machine's
        memory. A run whose estimate exceeds it is refused before computing, naming the field.
    solver: ``"newmark"`` (default: every case) or ``"semi_analytical"`` / ``SemiAnalytical(...)``
        (see :class:`SemiAnalytical`; the same case runs either way where both apply).
    track: a :class:`vbikit.Track` carrying the wheels instead of a bridge (``bridge=None``),
        with the ground and receivers beside it.
    """
    bridge: Optional[Bridge]
    vehicles: Tuple[VehicleRun, ...]
    time_step: float
    profiles: Tuple[Profile, ...] = ()
    scheme: Union[Newmark, CentralDifference] = field(default_factory=Newmark)
    duration: Optional[float] = None
    outputs: Outputs = field(default_factory=Outputs)
    memory_limit: Optional[float] = None
    solver: Union[str, SemiAnalytical] = "newmark"
    track: Optional[Track] = None

    def __post_init__(self):
        if _is_train(self.vehicles):
            self._set("vehicles", (self.vehicles,))
        if self.bridge is not None and not isinstance(self.bridge, Bridge):
            raise ConfigError("bridge", self.bridge, "must be a vbikit.Bridge or None")
        runs = (self.vehicles,) if isinstance(self.vehicles, VehicleRun) else ck.sequence("vehicles", self.vehicles, "vbikit.VehicleRun objects")
        # A train (vbikit.Train) is its wagons' runs.
        runs = tuple(x for r in runs for x in (r.runs() if _is_train(r) else (r,)))
        for i, r in enumerate(runs):
            if not isinstance(r, VehicleRun):
                raise ConfigError(f"vehicles[{i}]", r, "must be a vbikit.VehicleRun")
        self._set("vehicles", runs)
        self._set("time_step", ck.finite("time_step", self.time_step))
        profiles = (self.profiles,) if isinstance(self.profiles, Profile) else ck.sequence("profiles", self.profiles, "profiles")
        if not profiles:
            profiles = (Smooth(),)
        for k, p in enumerate(profiles):
            if not isinstance(p, PROFILE_TYPES):
                raise ConfigError(f"profiles[{k}]", p, "must be a profile (Smooth, Sampled, Ramp, Step, Bump, Sum)")
        self._set("profiles", profiles)
        if not isinstance(self.scheme, (Newmark, CentralDifference)):
            raise ConfigError("scheme", self.scheme, "must be Newmark(gamma, beta) or CentralDifference()")
        if self.track is not None and not isinstance(self.track, Track):
            raise ConfigError("track", self.track, "must be a vbikit.Track or None")
        if self.duration is not None:
            self._set("duration", ck.finite("duration", self.duration))
        if not isinstance(self.outputs, Outputs):
            raise ConfigError("outputs", self.outputs, "must be a vbikit.Outputs")
        if self.memory_limit is not None:
            self._set("memory_limit", ck.finite("memory_limit", self.memory_limit))
        if isinstance(self.solver, str) and self.solver in SOLVERS:
            if self.solver == "semi_analytical":
                self._set("solver", SemiAnalytical())
        elif not isinstance(self.solver, SemiAnalytical):
            raise ConfigError("solver", self.solver, "must be 'newmark', 'semi_analytical' or a vbikit.SemiAnalytical")

    @property
    def n_wheels(self) -> int:
        return sum(r.vehicle.n_wheels for r in self.vehicles)

    def estimated_duration(self) -> float:
        """The run length [s] as the core computes it (``duration``, or until the last wheel
        has left the deck): runs :func:`vbikit.validate` (every preparation step)."""
        from .validation import validate
        return float(validate(self)["duration"])

    def estimated_steps(self) -> int:
        """Number of time steps of the run, from the core (runs :func:`vbikit.validate`)."""
        from .validation import validate
        return int(validate(self)["n_steps"])


def _is_train(obj) -> bool:
    """A vbikit.Train (defined above this module: recognised by its ``runs`` method)."""
    return not isinstance(obj, VehicleRun) and callable(getattr(obj, "runs", None)) and hasattr(obj, "wagons")
