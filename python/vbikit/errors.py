"""The two failures a user can meet.

``ConfigError`` -- an invalid configuration, refused before any computation. ``field`` is the
dotted path of the offending value as the user wrote it (``vehicles[0].vehicle.sprung_mass``,
``bridge.beam.supports[2].node``), ``value`` the value, ``rule`` what it must satisfy. The Python
configuration objects and the Rust core (which re-validates) name fields the same way.

``SolverError`` -- a numerical failure during a run (instability, NaN), naming the time step.

Both are raised by the compiled module too: it imports them from here.
"""

from __future__ import annotations

__all__ = ["ConfigError", "SolverError"]


class ConfigError(ValueError):
    """Invalid configuration: ``ConfigError(field, value, rule)``.

    ``str(err)`` is ``"{field} = {value!r}: {rule}"``.
    """

    def __init__(self, field: str, value: object, rule: str):
        self.field = str(field)
        self.value = value
        self.rule = str(rule)
        super().__init__(f"{self.field} = {self.value!r}: {self.rule}")

    def __reduce__(self):
        return (type(self), (self.field, self.value, self.rule))

    def with_prefix(self, prefix: str) -> "ConfigError":
        """The same error with ``prefix`` put in front of the field path."""
        if not prefix:
            return self
        if not self.field:
            field = prefix
        elif self.field.startswith("["):
            field = prefix + self.field
        else:
            field = f"{prefix}.{self.field}"
        return type(self)(field, self.value, self.rule)


class SolverError(RuntimeError):
    """Numerical failure at time step ``step`` (time ``time`` [s]):
    ``SolverError(message, step, time)``."""

    def __init__(self, message: str, step: int = -1, time: float = float("nan")):
        self.message = str(message)
        self.step = int(step)
        self.time = float(time)
        super().__init__(self.message)

    def __reduce__(self):
        return (type(self), (self.message, self.step, self.time))
