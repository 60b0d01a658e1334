"""Vehicles: the generic linear model and one class per built-in model of the core.

Every vehicle is ``M z'' + C z' + K z = F_g + sum_j e_dj P_j`` in the core (z upward [m, rad],
contact forces P_j compression positive [N]); the built-ins are constructors of that one model.
Wheels are ordered front to rear. Longitudinal offsets [m] are measured from the vehicle's
reference point (its centre of gravity), positive forward.

Units: mass [kg], inertia [kg m^2], stiffness [N/m], damping [N s/m], load [N], length [m].
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Optional, Tuple, Union

import numpy as np

from . import _checks as ck
from .errors import ConfigError

__all__ = [
    "Wheel", "GenericVehicle", "MovingForce", "MovingMass", "QuarterCar1Dof", "QuarterCar2Dof",
    "HalfCar", "FullCar", "RigidTruck", "FlexibleTruck", "Vehicle", "VEHICLE_TYPES",
]


def _check_fields(obj, names, optional: tuple = ()) -> None:
    """Coerce scalar fields to finite floats; ``None`` only for the ``optional`` fields (those
    the core gives a default). Their ranges (masses and stiffnesses > 0, dampings >= 0, ...)
    are the core's rules: every vehicle class ends with ``ck.core_check("vehicle", self)``."""
    for name in names:
        v = getattr(obj, name)
        if v is None and name in optional:
            continue
        obj._set(name, ck.finite(name, v))


class _Builtin(ck.Config):
    """Common helpers of the vehicle classes."""

    @property
    def n_wheels(self) -> int:
        return len(self.wheel_offsets)

    @property
    def wheel_offsets(self) -> Tuple[float, ...]:
        """Longitudinal offsets of the wheels [m], front to rear: the model's wheel geometry
        as the core builds it."""
        return ck.core_wheel_offsets(self)

    @property
    def wheelbase(self) -> float:
        """Distance from the front to the rear wheel [m]."""
        o = self.wheel_offsets
        return float(o[0] - o[-1])


# --- generic --------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Wheel(ck.Config):
    """One wheel (contact point) of a GenericVehicle.

    x_offset: longitudinal position from the vehicle reference point [m], positive forward.
    dof: the vehicle DOF the tyre acts on, or None for a contact carrying a prescribed load
        (``applied_load`` [N], downward) and/or a rigidly attached mass (``contact_mass`` [kg]).
    tyre_stiffness [N/m] (> 0 with a dof), tyre_damping [N s/m].
    y_offset: lateral position [m], positive to the left.
    Not exposed here yet: the core's per-wheel nonlinear Hertz law (its ``contact`` field);
    rail wheels get it through ``vb.Wagon(contact="nonlinear_hertz")``.
    """
    x_offset: float
    dof: Optional[int] = None
    tyre_stiffness: float = 0.0
    tyre_damping: float = 0.0
    y_offset: float = 0.0
    contact_mass: float = 0.0
    applied_load: float = 0.0

    def __post_init__(self):
        # Types only: which fields a wheel with or without a DOF takes, and their ranges, are
        # the core's rules (checked with the vehicle, fields ``wheels[j]...``).
        _check_fields(self, ("x_offset", "y_offset", "tyre_stiffness", "tyre_damping", "contact_mass", "applied_load"))
        if self.dof is not None:
            self._set("dof", ck.integer("dof", self.dof, 0))


def _matrix(field: str, v, n: Optional[int]) -> np.ndarray:
    if isinstance(v, (str, bytes, dict)) or v is None:
        raise ConfigError(field, v, "must be a square matrix of numbers")
    try:
        a = np.asarray(v, dtype=float) if not isinstance(v, np.ndarray) else v
    except (TypeError, ValueError, OverflowError):
        raise ConfigError(field, v, "must be a square matrix of numbers (rows of equal length)") from None
    if a.size == 0:
        a = np.zeros((0, 0))
    if a.ndim == 0 and n == 1:
        a = a.reshape(1, 1)
    # A 2-D array of finite numbers; its size (n x n) and symmetry are the core's rules.
    return ck.array(field, a, 2, "finite")


@dataclass(frozen=True, eq=False)
class GenericVehicle(_Builtin):
    """A linear vehicle given by its matrices.

    mass, damping, stiffness: n x n symmetric [kg, N s/m, N/m] (suspension only: tyres are in
        the wheels); mass positive definite.
    gravity_load: n values [N, N m], upward positive (``-m g`` on a vertical DOF).
    wheels: Wheel objects, front to rear (x_offset non-increasing).
    """
    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    gravity_load: np.ndarray
    wheels: Tuple[Wheel, ...]
    name: Optional[str] = None
    dof_names: Optional[Tuple[str, ...]] = None

    def __post_init__(self):
        m = _matrix("mass", self.mass, None)
        n = m.shape[0]
        self._set("mass", m)
        self._set("damping", _matrix("damping", self.damping, n))
        self._set("stiffness", _matrix("stiffness", self.stiffness, n))
        g = self.gravity_load
        if ck._is_number(g):
            g = [g]
        g = ck.array("gravity_load", g, 1, "finite") if np.size(g) else np.zeros(0)
        self._set("gravity_load", g)
        wheels = (self.wheels,) if isinstance(self.wheels, Wheel) else ck.sequence("wheels", self.wheels, "vbikit.Wheel objects")
        for j, w in enumerate(wheels):
            if not isinstance(w, Wheel):
                raise ConfigError(f"wheels[{j}]", w, "must be a vbikit.Wheel")
        self._set("wheels", wheels)
        if self.name is not None:
            self._set("name", ck.text("name", self.name))
        if self.dof_names is not None:
            names = tuple(ck.text(f"dof_names[{k}]", s) for k, s in enumerate(ck.sequence("dof_names", self.dof_names, "names")))
            self._set("dof_names", names)
        # The model's rules (n x n symmetric matrices, mass positive definite, one gravity load
        # per DOF, at least one wheel, ordered front to rear, on a DOF or not, one name per
        # DOF) are the core's.
        ck.core_check("vehicle", self)

    @property
    def wheel_offsets(self) -> Tuple[float, ...]:
        return tuple(w.x_offset for w in self.wheels)


# --- built-ins ------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class MovingForce(_Builtin):
    """A constant downward force ``load`` [N] crossing the structure (no DOF)."""
    load: float

    def __post_init__(self):
        _check_fields(self, ("load",))
        ck.core_check("vehicle", self)


@dataclass(frozen=True, eq=False)
class MovingMass(_Builtin):
    """A mass ``mass`` [kg] rigidly following the contact point (its weight and inertia act
    on the structure)."""
    mass: float

    def __post_init__(self):
        _check_fields(self, ("mass",))
        ck.core_check("vehicle", self)


@dataclass(frozen=True, eq=False)
class QuarterCar1Dof(_Builtin):
    """1-DOF quarter car (the VBI lecture's first sample): ``m z'' + c z' + k z = c r' + k r``.

    mass: m [kg]; stiffness: k [N/m] and damping: c [N s/m] of the spring and damper between
    the mass and the road (or deck). DOF: the mass's vertical displacement [m].
    """
    mass: float
    stiffness: float
    damping: float = 0.0

    def __post_init__(self):
        _check_fields(self, ("mass", "stiffness", "damping"))
        ck.core_check("vehicle", self)


@dataclass(frozen=True, eq=False)
class QuarterCar2Dof(_Builtin):
    """2-DOF quarter car: a sprung mass on the suspension over an unsprung (wheel) mass on the
    tyre. DOFs: sprung, unsprung [m].

    sprung_mass, unsprung_mass [kg]; suspension_stiffness k_s [N/m], suspension_damping c_s
    [N s/m]; tyre_stiffness k_u [N/m], tyre_damping c_u [N s/m] (default 0).
    """
    sprung_mass: float
    unsprung_mass: float
    suspension_stiffness: float
    suspension_damping: float
    tyre_stiffness: float
    tyre_damping: float = 0.0

    def __post_init__(self):
        _check_fields(self, [f.name for f in fields(self)])
        ck.core_check("vehicle", self)


@dataclass(frozen=True, eq=False)
class HalfCar(_Builtin):
    """4-DOF half car (the VBI lecture's vehicle): bounce [m] and pitch [rad] of the body, and
    the vertical displacements [m] of the front and rear unsprung masses. Wheels: front, rear.

    sprung_mass: body mass [kg].
    front_distance, rear_distance: d1, d2 from the centre of gravity to the front / rear axle
        [m] (> 0; the static axle loads follow from them).
    front_unsprung_mass, rear_unsprung_mass: axle (wheel) masses [kg].
    front_suspension_stiffness, rear_suspension_stiffness [N/m]; front_suspension_damping,
        rear_suspension_damping [N s/m]: the suspension between body and axle.
    front_tyre_stiffness, rear_tyre_stiffness [N/m]; front_tyre_damping, rear_tyre_damping
        [N s/m] (default 0): the tyre between axle and road.
    pitch_inertia: body pitch inertia [kg m^2]; None lets the core choose its default
        (documented in ``crates/vbikit-core/src/vehicle/library.rs``).
    """
    sprung_mass: float
    front_distance: float
    rear_distance: float
    front_unsprung_mass: float
    rear_unsprung_mass: float
    front_suspension_stiffness: float
    rear_suspension_stiffness: float
    front_suspension_damping: float
    rear_suspension_damping: float
    front_tyre_stiffness: float
    rear_tyre_stiffness: float
    front_tyre_damping: float = 0.0
    rear_tyre_damping: float = 0.0
    pitch_inertia: Optional[float] = None

    def __post_init__(self):
        _check_fields(self, [f.name for f in fields(self)], optional=("pitch_inertia",))
        ck.core_check("vehicle", self)


@dataclass(frozen=True, eq=False)
class FullCar(_Builtin):
    """7-DOF full car (the energy-harvesting suspension paper's vehicle): bounce, roll, pitch of
    the body; four unsprung masses. Inertias [kg m^2], masses [kg], stiffnesses [N/m],
    dampings [N s/m].

    front_distance a, rear_distance b: centre of gravity to the front / rear axle [m];
    left_distance d, right_distance c: centre of gravity to the left / right wheels [m].
    body_mass: sprung (body) mass m_b [kg]. Wheels: front left, front right, rear left,
    rear right.
    """
    body_mass: float
    roll_inertia: float
    pitch_inertia: float
    front_distance: float
    rear_distance: float
    left_distance: float
    right_distance: float
    front_unsprung_mass: float
    rear_unsprung_mass: float
    front_suspension_stiffness: float
    rear_suspension_stiffness: float
    front_suspension_damping: float
    rear_suspension_damping: float
    front_tyre_stiffness: float
    rear_tyre_stiffness: float
    front_tyre_damping: float = 0.0
    rear_tyre_damping: float = 0.0

    def __post_init__(self):
        _check_fields(self, [f.name for f in fields(self)])
        ck.core_check("vehicle", self)


def _axle_lists(truck, positions: str) -> None:
    """Coerce a truck's axle positions (``positions``: a 1-D array of finite numbers) and its
    per-axle lists (the core's ``vehicle::axles``), each a 1-D array of finite numbers or a
    scalar used for every axle; an empty ``tyre_damping`` is the core's default, 0 on every
    axle. Counts and ranges are the core's rules."""
    pos = ck.array(positions, getattr(truck, positions), 1, "finite")
    truck._set(positions, pos)
    if not ck._is_number(truck.tyre_damping) and len(truck.tyre_damping) == 0:
        truck._set("tyre_damping", 0.0)
    for name in ("unsprung_masses", "suspension_stiffness", "suspension_damping", "tyre_stiffness", "tyre_damping"):
        truck._set(name, ck.broadcast(name, getattr(truck, name), pos.shape[0]))


@dataclass(frozen=True, eq=False)
class RigidTruck(_Builtin):
    """A rigid body (bounce, pitch) on any number of axles, each an unsprung mass on its
    suspension and tyre. Per-axle fields take one value per axle (a scalar is used for all).

    axle_offsets: from the centre of gravity [m], positive forward, front to rear
        (strictly decreasing, at least two axles, the CG strictly between the first and the
        last). The core also refuses an axle that would carry no static load.
    """
    body_mass: float
    pitch_inertia: float
    axle_offsets: np.ndarray
    unsprung_masses: np.ndarray
    suspension_stiffness: np.ndarray
    suspension_damping: np.ndarray
    tyre_stiffness: np.ndarray
    tyre_damping: np.ndarray = 0.0  # type: ignore[assignment]

    def __post_init__(self):
        _check_fields(self, ("body_mass", "pitch_inertia"))
        _axle_lists(self, "axle_offsets")
        # At least two axles front to rear around the CG, one value per axle, the ranges, an
        # axle that would carry no static load: the core's rules.
        ck.core_check("vehicle", self)


@dataclass(frozen=True, eq=False)
class FlexibleTruck(_Builtin):
    """A truck whose body is a free-free Euler-Bernoulli beam: its two rigid modes (bounce,
    pitch) and ``n_modes`` elastic modes (mass-normalised, beta_n l = 4.730, 7.853, ...), on any
    number of axles, each an unsprung mass on its suspension (attached at a body point) and
    tyre. DOFs: ``bounce_mode, pitch_mode, elastic_mode_1.., axle_0_unsprung, ..`` (body modal
    coordinates in sqrt(kg) m; see ``crates/vbikit-core/src/vehicle/flexible_body.rs``).
    Per-axle fields take one value per axle (a scalar is used for all).

    length: body length l [m]; mass_per_length: m [kg/m] (uniform body, CG at mid-length).
    flexural_rigidity: body EI [N m^2], needed when n_modes > 0.
    n_modes: number of elastic body modes (0: the rigid truck).
    body_damping_ratio: modal damping of the elastic modes [-].
    axle_positions: distance of each axle from the body's front end [m], front to rear.

    The built-ins: ``FlexibleTruck.builtin("tata_3516c")`` (the eccentric flexible vehicle
    paper's TATA 3516C, section 4.2) and ``FlexibleTruck.builtin("validation_two_axle")`` (its
    section 4.1 vehicle); their unprinted parameters are documented in the core.
    """
    length: float
    mass_per_length: float
    n_modes: int
    axle_positions: np.ndarray
    unsprung_masses: np.ndarray
    suspension_stiffness: np.ndarray
    suspension_damping: np.ndarray
    tyre_stiffness: np.ndarray
    tyre_damping: np.ndarray = 0.0  # type: ignore[assignment]
    flexural_rigidity: Optional[float] = None
    body_damping_ratio: float = 0.0

    def __post_init__(self):
        _check_fields(self, ("length", "mass_per_length", "flexural_rigidity", "body_damping_ratio"),
                      optional=("flexural_rigidity",))
        self._set("n_modes", ck.integer("n_modes", self.n_modes, 0))
        _axle_lists(self, "axle_positions")
        # Axle count and order, one value per axle, the ranges, EI, static loads: the core's.
        ck.core_check("vehicle", self)

    @classmethod
    def builtin(cls, name: str) -> "FlexibleTruck":
        """A built-in truck by name: ``tata_3516c`` or ``validation_two_axle``."""
        import json
        from . import _core
        d = json.loads(_core.builtin_vehicle(str(name)))
        d.pop("type")
        return cls(**d)


# Rail wagons live in their own module (rail.py imports nothing of this one).
from .rail import Wagon  # noqa: E402

Vehicle = Union[GenericVehicle, MovingForce, MovingMass, QuarterCar1Dof, QuarterCar2Dof, HalfCar, FullCar, RigidTruck,
                FlexibleTruck, Wagon]
VEHICLE_TYPES = (GenericVehicle, MovingForce, MovingMass, QuarterCar1Dof, QuarterCar2Dof, HalfCar, FullCar, RigidTruck,
                 FlexibleTruck, Wagon)


_DEPRECATED = {"QuarterCar1": ("QuarterCar1Dof", QuarterCar1Dof), "QuarterCar2": ("QuarterCar2Dof", QuarterCar2Dof)}


def __getattr__(name: str):
    """Deprecated aliases (module attribute access warns, then returns the new class)."""
    from ._deprecated import resolve
    return resolve(__name__, name, _DEPRECATED)
