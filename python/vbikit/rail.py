"""Rail vehicles: ``Wagon``, a car body on two bogies on four rigid wheelsets, eight wheels on
the left and right rails (the core's ``vehicle::rail``, a constructor of the generic linear
vehicle; 17 DOFs).

DOFs: ``body_bounce, body_pitch, body_roll``, the same for ``front_bogie`` and ``rear_bogie``,
then ``axle_k_left, axle_k_right`` (k = 1..4 front to rear): each wheelset is a rigid axle
written in the vertical displacements of its two contact points. Wheels: front to rear, left
(``y = +contact_half_gauge``) before right on each axle, so wheel ``2(k-1)`` (from 0) is axle k's left
wheel. Pitch is nose up, roll left side up. Springs and dampers are per spring: primary per
axle box, secondary per side of a bogie.

Contact: Hertz with coefficient ``hertz_coefficient`` C_H [N/m^1.5], linearised at the static
wheel load (``contact="linearised_hertz"``, default: ``k_H = 3/2 C_H^(2/3) W^(1/3)``) or
nonlinear with loss of contact (``contact="nonlinear_hertz"``: ``F = C_H <d>^1.5``, a wheel
off its rail is flagged in ``Result.contact_lost`` with its first time).

Built-ins: ``Wagon.preset(name, **overrides)`` with ``name`` in ``Wagon.presets()``
(``manchester_benchmark``, the STEM presets ``stem_*``, ``tram_105na``); their sources and the
values that are assumed are listed in ``crates/vbikit-core/src/vehicle/rail.rs``.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from typing import Tuple

from . import _checks as ck
from .errors import ConfigError

__all__ = ["Wagon", "CONTACT_LAWS"]

CONTACT_LAWS = ("linearised_hertz", "nonlinear_hertz")


@dataclass(frozen=True, eq=False)
class Wagon(ck.Config):
    """A rail wagon (see the module doc). Masses [kg], inertias [kg m^2], stiffnesses [N/m],
    dampings [N s/m], lengths [m].

    bogie_semi_spacing: half the distance between the bogie centres; axle_semi_spacing: half
    the bogie wheelbase (smaller); primary_semi_spacing, secondary_semi_spacing: lateral
    semi-spacings of the springs (default 1.0 m, an assumed typical value);
    contact_half_gauge: half the distance between the wheel-rail contacts (0.75 m standard).
    """
    body_mass: float
    body_pitch_inertia: float
    body_roll_inertia: float
    bogie_mass: float
    bogie_pitch_inertia: float
    bogie_roll_inertia: float
    wheelset_mass: float
    wheelset_roll_inertia: float
    primary_stiffness: float
    primary_damping: float
    secondary_stiffness: float
    secondary_damping: float
    bogie_semi_spacing: float
    axle_semi_spacing: float
    primary_semi_spacing: float = 1.0
    secondary_semi_spacing: float = 1.0
    contact_half_gauge: float = 0.75
    hertz_coefficient: float = 8.606e10
    contact: str = "linearised_hertz"

    def __post_init__(self):
        for f in dataclasses.fields(self):
            if f.name == "contact":
                continue
            self._set(f.name, ck.finite(f.name, getattr(self, f.name)))
        self._set("contact", ck.text("contact", self.contact, CONTACT_LAWS))
        # The model's rules (masses, stiffnesses, spacings > 0, dampings >= 0, axles inside the
        # bogie spacing, ...) are the core's.
        ck.core_check("vehicle", self)

    @staticmethod
    def presets() -> Tuple[str, ...]:
        """Names of the built-in wagons."""
        from . import _core
        return tuple(_core.rail_wagon_presets())

    @classmethod
    def preset(cls, name: str, **overrides) -> "Wagon":
        """The built-in wagon ``name``, with any field replaced by ``overrides``
        (e.g. ``contact="nonlinear_hertz"``)."""
        name = ck.text("preset", name)
        try:
            from . import _core
            lookup = _core.rail_wagon_preset
        except (ImportError, AttributeError):
            raise ConfigError("preset", name, "the built-in wagons are the compiled core's (vbikit._core is missing)") from None
        fields = json.loads(lookup(name))
        known = {f.name for f in dataclasses.fields(cls)}
        for k in overrides:
            if k not in known:
                raise ConfigError(k, overrides[k], f"unknown field of Wagon (known: {', '.join(sorted(known))})")
        fields.update(overrides)
        return cls(**fields)

    @property
    def n_wheels(self) -> int:
        return 8

    @property
    def wheel_offsets(self) -> Tuple[float, ...]:
        """Longitudinal offsets of the wheels from the body's centre of gravity [m], front to
        rear (two per axle): the wagon's wheel geometry as the core builds it."""
        return ck.core_wheel_offsets(self)

    @property
    def wheelbase(self) -> float:
        o = self.wheel_offsets
        return float(o[0] - o[-1])

    @property
    def total_mass(self) -> float:
        """Total mass [kg]: body, two bogies and four wheelsets (the core's built model)."""
        return ck.core_total_mass(self)

    @staticmethod
    def rail_profiles(left: int, right: int) -> Tuple[int, ...]:
        """``wheel_profiles`` for a VehicleRun: profile ``left`` under the left wheels and
        ``right`` under the right ones."""
        return tuple(left if j % 2 == 0 else right for j in range(8))
