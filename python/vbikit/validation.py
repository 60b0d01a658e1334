"""Validation through the core: ``validate(sim)`` runs every check and preparation step of
:func:`vbikit.simulate` without stepping (profiles synthesised, the bridge assembled and
factored, the stability limit, Rayleigh modes, profile coverage and the memory estimate
checked), so whatever ``simulate`` would refuse, ``validate`` refuses, with the same
:class:`~vbikit.ConfigError` naming the field.

The rules live once, in the Rust core; the configuration classes only coerce types.
"""

from __future__ import annotations

from typing import Any, Dict

from .errors import ConfigError

__all__ = ["validate", "validate_ride", "default_memory_limit"]


def _core():
    from .solve import _core as core
    return core()


def validate(sim) -> Dict[str, Any]:
    """Validate ``sim`` (a :class:`vbikit.Simulation`) in the core, without running it.

    Returns ``{"n_steps", "duration" [s], "estimated_bytes", "memory_limit" [bytes]}``.
    Raises ConfigError (naming the field), MemoryError, KeyboardInterrupt.
    """
    from .simulation import Simulation
    from .spec import to_json
    if not isinstance(sim, Simulation):
        raise ConfigError("simulation", sim, "must be a vbikit.Simulation")
    return dict(_core().validate(to_json(sim)))


def validate_ride(study) -> None:
    """Validate a :class:`vbikit.RideStudy` in the core (car, state space, road) without running it."""
    from .ride import RideStudy
    if not isinstance(study, RideStudy):
        raise ConfigError("study", study, "must be a vbikit.RideStudy")
    _core().validate_ride(study.to_json())


def default_memory_limit() -> float:
    """The memory limit [bytes] a run gets without ``memory_limit``: half of the machine's
    (or its container's) memory."""
    return float(_core().default_memory_limit())
