"""The structure: an Euler-Bernoulli beam (nodes, element properties, supports, damping) and
the form in which the solver uses it (every FE DOF, or the first modes).

Units: x [m], flexural rigidity EI [N m^2], mass per length rho A [kg/m], spring stiffness
[N/m] (vertical) or [N m/rad] (rotational). Node indices are 0-based. The deck runs from
x = 0 to x = L = ``node_x[-1]``.

Torsion: a beam given ``torsional_stiffness`` GJ [N m^2] and ``polar_mass_per_length`` I_b
[kg m^2/m] has a twist phi [rad] per node (rotation about +x; y is lateral, positive to the
left of +x, so a deck point at y moves up by w + y phi). Pinned and fixed supports are fork
supports (phi = 0). The beam's Rayleigh damping damps the twist too (fitted mode numbers
count bending modes). A wheel off the centre line (``VehicleRun(lateral_position=...)``)
twists such a beam.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Sequence, Tuple, Union

import numpy as np

from . import _checks as ck
from .errors import ConfigError

__all__ = [
    "Pinned", "Fixed", "VerticalSpring", "RotationalSpring", "Support",
    "Rayleigh", "RayleighCoefficients", "Damping",
    "Beam", "FE", "Modal", "Bridge",
]


# --- supports -------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Pinned(ck.Config):
    """w = 0 at ``node``, rotation free."""
    node: int

    def __post_init__(self):
        self._set("node", ck.integer("node", self.node, 0))


@dataclass(frozen=True, eq=False)
class Fixed(ck.Config):
    """w = 0 and theta = 0 at ``node`` (a clamped end)."""
    node: int

    def __post_init__(self):
        self._set("node", ck.integer("node", self.node, 0))


@dataclass(frozen=True, eq=False)
class VerticalSpring(ck.Config):
    """Vertical spring to ground at ``node``, ``stiffness`` [N/m] (an elastic bearing)."""
    node: int
    stiffness: float

    def __post_init__(self):
        self._set("node", ck.integer("node", self.node, 0))
        self._set("stiffness", ck.finite("stiffness", self.stiffness))  # > 0: the core's rule


@dataclass(frozen=True, eq=False)
class RotationalSpring(ck.Config):
    """Rotational spring to ground at ``node``, ``stiffness`` [N m/rad]."""
    node: int
    stiffness: float

    def __post_init__(self):
        self._set("node", ck.integer("node", self.node, 0))
        self._set("stiffness", ck.finite("stiffness", self.stiffness))  # > 0: the core's rule


Support = Union[Pinned, Fixed, VerticalSpring, RotationalSpring]
SUPPORT_TYPES = (Pinned, Fixed, VerticalSpring, RotationalSpring)


# --- damping --------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Rayleigh(ck.Config):
    """Rayleigh damping C = a M + b K fitted to two modal damping ratios:
    ``modes`` (two different 1-based mode numbers), ``ratios`` (two ratios in [0, 1)).

    ``Rayleigh((1, 2), (0.02, 0.02))`` is 2 % in the first two bending modes. (Mode numbers
    from 1, two different ones, ratios in [0, 1): the core's rules, checked with the beam.)"""
    modes: Tuple[int, int] = (1, 2)
    ratios: Tuple[float, float] = (0.02, 0.02)

    def __post_init__(self):
        if len(ck.sequence("modes", self.modes, "two mode numbers")) != 2:
            raise ConfigError("modes", self.modes, "needs two mode numbers")
        if len(ck.sequence("ratios", self.ratios, "two damping ratios")) != 2:
            raise ConfigError("ratios", self.ratios, "needs two damping ratios")
        modes = tuple(ck.integer(f"modes[{k}]", m, 0) for k, m in enumerate(self.modes))
        ratios = tuple(ck.finite(f"ratios[{k}]", r) for k, r in enumerate(self.ratios))
        self._set("modes", modes)
        self._set("ratios", ratios)


@dataclass(frozen=True, eq=False)
class RayleighCoefficients(ck.Config):
    """Rayleigh damping from its coefficients: C = mass_coefficient M [1/s] +
    stiffness_coefficient K [s]."""
    mass_coefficient: float = 0.0
    stiffness_coefficient: float = 0.0

    def __post_init__(self):
        # >= 0: the core's rule, checked with the beam.
        self._set("mass_coefficient", ck.finite("mass_coefficient", self.mass_coefficient))
        self._set("stiffness_coefficient", ck.finite("stiffness_coefficient", self.stiffness_coefficient))


Damping = Union[None, Rayleigh, RayleighCoefficients]


# --- beam -----------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Beam(ck.Config):
    """A (multi-span) Euler-Bernoulli beam of two-node Hermitian elements.

    node_x: node coordinates [m], strictly increasing, the first at x = 0.
    flexural_rigidity: EI [N m^2] per element (a scalar is used for every element).
    mass_per_length: rho A [kg/m] per element (a scalar is used for every element).
    supports: Pinned / Fixed / VerticalSpring / RotationalSpring at any node.
    damping: None, Rayleigh(modes, ratios) or RayleighCoefficients(a, b).
    torsional_stiffness: GJ [N m^2] per element (a scalar for every element); None: bending only.
    polar_mass_per_length: I_b [kg m^2/m] per element (with torsional_stiffness).
    """
    node_x: np.ndarray
    flexural_rigidity: np.ndarray
    mass_per_length: np.ndarray
    supports: Tuple[Support, ...]
    damping: Damping = None
    torsional_stiffness: Optional[np.ndarray] = None
    polar_mass_per_length: Optional[np.ndarray] = None

    def __post_init__(self):
        # Types here; the beam's rules (at least 2 nodes from x = 0, strictly increasing, one
        # positive value per element, supports on the beam, torsion both or neither, damping,
        # the mechanism check) are the core's, checked below.
        x = ck.array("node_x", self.node_x, 1, "finite")
        n_el = x.shape[0] - 1
        self._set("node_x", x)
        for name in ("flexural_rigidity", "mass_per_length", "torsional_stiffness", "polar_mass_per_length"):
            if getattr(self, name) is not None:
                self._set(name, ck.broadcast(name, getattr(self, name), n_el))
        if isinstance(self.supports, SUPPORT_TYPES):
            supports = (self.supports,)
        else:
            supports = ck.sequence("supports", self.supports, "supports (Pinned, Fixed, VerticalSpring, RotationalSpring)")
        for s, sup in enumerate(supports):
            if not isinstance(sup, SUPPORT_TYPES):
                raise ConfigError(f"supports[{s}]", sup, "must be Pinned, Fixed, VerticalSpring or RotationalSpring")
        self._set("supports", supports)
        if self.damping is not None and not isinstance(self.damping, (Rayleigh, RayleighCoefficients)):
            raise ConfigError("damping", self.damping, "must be None, Rayleigh or RayleighCoefficients")
        ck.core_check("beam", self)

    @classmethod
    def uniform(cls, spans: Union[float, Sequence[float]], elements_per_span: int,
                flexural_rigidity: float, mass_per_length: float, damping: Damping = None,
                memory_limit: Optional[float] = None, torsional_stiffness: Optional[float] = None,
                polar_mass_per_length: Optional[float] = None) -> "Beam":
        """A uniform beam over consecutive ``spans`` [m], ``elements_per_span`` elements each,
        pinned at every span end (simply supported, or continuous over several spans); with
        ``torsional_stiffness`` GJ [N m^2] and ``polar_mass_per_length`` I_b [kg m^2/m], a
        bending-torsion beam on fork supports.

        A mesh whose model would not fit in ``memory_limit`` [bytes] (default: half of the
        machine's memory) is refused with a ConfigError before it is built."""
        spans_a = ck.array("spans", [spans] if ck._is_number(spans) else spans, 1, "positive", min_len=1)
        n = ck.integer("elements_per_span", elements_per_span, 1)
        # Refused before anything of that size is built (the memory rule is the core's).
        try:
            from . import _core
            check = getattr(_core, "check_beam_size", None)
        except ImportError:  # configuration without the compiled core: numpy refuses absurd sizes
            check = None
        if check is not None:
            check("elements_per_span", float(n) * len(spans_a), memory_limit)
        # Node e of a span is x0 + span * e / n (in that order of operations: the deck's
        # coordinates do not depend on how they are computed here).
        x0 = np.concatenate(([0.0], np.cumsum(spans_a)[:-1]))
        e = np.arange(1, n + 1, dtype=float)
        x = np.concatenate(([0.0], (x0[:, None] + spans_a[:, None] * e[None, :] / n).reshape(-1)))
        supports = (Pinned(0),) + tuple(Pinned(n * (k + 1)) for k in range(len(spans_a)))
        return cls(x, flexural_rigidity, mass_per_length, supports, damping,
                   torsional_stiffness, polar_mass_per_length)

    @property
    def length(self) -> float:
        """Deck length L [m]."""
        return float(self.node_x[-1])

    @property
    def has_torsion(self) -> bool:
        """Whether the beam has a twist DOF per node (torsion properties given)."""
        return self.torsional_stiffness is not None or self.polar_mass_per_length is not None

    @property
    def n_nodes(self) -> int:
        return int(self.node_x.shape[0])

    @property
    def n_elements(self) -> int:
        return self.n_nodes - 1


# --- bridge ---------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class FE(ck.Config):
    """Use every free FE DOF of the beam (the reference form)."""


@dataclass(frozen=True, eq=False)
class Modal(ck.Config):
    """Use the first ``n_modes`` mass-normalised modes of the FE beam.

    On a beam with torsion, ``torsion_modes`` (>= 0) asks for ``n_modes`` bending modes
    plus ``torsion_modes`` torsion modes, each from its own eigen problem; without it,
    ``n_modes`` are the lowest modes of the whole beam (bending and torsion alike)."""
    n_modes: int
    torsion_modes: Optional[int] = None

    def __post_init__(self):
        # At least one mode, at most the free DOFs: the core's rules (``bridge.form.n_modes``).
        self._set("n_modes", ck.integer("n_modes", self.n_modes, 0))
        if self.torsion_modes is not None:
            self._set("torsion_modes", ck.integer("torsion_modes", self.torsion_modes, 0))


@dataclass(frozen=True, eq=False)
class Bridge(ck.Config):
    """The structure a vehicle crosses: ``beam`` and its ``form`` (FE() or Modal(n_modes)).

    ``convective_terms`` (default True): the contact follows the wheel over the deformed deck
    (the D/Dt terms ``V w'`` and ``V^2 w''``); False only to measure their effect.

    ``structure_step`` (default ``"auto"``): how Newmark steps an FE deck, ``"banded"`` (the
    FE DOFs with the banded factor) or ``"spectral"`` (all modal coordinates: the same step to
    round-off, cheaper on small bending decks); ``"auto"`` picks by the deck (the core's rule)."""
    beam: Beam
    form: Union[FE, Modal] = field(default_factory=FE)
    convective_terms: bool = True
    structure_step: str = "auto"

    def __post_init__(self):
        self._set("convective_terms", ck.boolean("convective_terms", self.convective_terms))
        # Which values are allowed, and where, is the core's rule (``bridge.structure_step``).
        self._set("structure_step", ck.text("structure_step", self.structure_step))
        if not isinstance(self.beam, Beam):
            raise ConfigError("beam", self.beam, "must be a vbikit.Beam")
        if not isinstance(self.form, (FE, Modal)):
            raise ConfigError("form", self.form, "must be FE() or Modal(n_modes)")

    @property
    def length(self) -> float:
        return self.beam.length
