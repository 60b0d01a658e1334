"""Validation helpers shared by the configuration classes, and their frozen-dataclass base.

Every helper takes the field name (a path relative to the object being checked, e.g.
``flexural_rigidity[3]``) and raises :class:`~vbikit.errors.ConfigError` naming it. Objects
nested in a larger configuration are re-prefixed by their owner (see :func:`at`), so the user
sees the full path, as the Rust validators name it.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import numbers
import re
from typing import Any, Iterator, Optional, Tuple

import numpy as np

from .errors import ConfigError


@contextlib.contextmanager
def at(prefix: str) -> Iterator[None]:
    """Re-raise any ConfigError from the block with ``prefix`` in front of its field."""
    try:
        yield
    except ConfigError as err:
        raise err.with_prefix(prefix) from None


def _is_number(v: Any) -> bool:
    return isinstance(v, (numbers.Real, np.floating, np.integer)) and not isinstance(v, (bool, np.bool_))


def number(field: str, v: Any) -> float:
    if not _is_number(v):
        raise ConfigError(field, v, "must be a number")
    return float(v)


def finite(field: str, v: Any) -> float:
    x = number(field, v)
    if not math.isfinite(x):
        raise ConfigError(field, x, "must be finite")
    return x


def positive(field: str, v: Any) -> float:
    x = number(field, v)
    if not (math.isfinite(x) and x > 0.0):
        raise ConfigError(field, x, "must be finite and > 0")
    return x


def non_negative(field: str, v: Any) -> float:
    x = number(field, v)
    if not (math.isfinite(x) and x >= 0.0):
        raise ConfigError(field, x, "must be finite and >= 0")
    return x


#: The largest integer the core's fields hold (u64 / usize on 64-bit machines).
INT_MAX = 2 ** 64 - 1


def integer(field: str, v: Any, minimum: Optional[int] = None, maximum: int = INT_MAX) -> int:
    """An int (a float with an integral value is accepted), within the core's integer range."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (numbers.Integral, np.integer)):
        if _is_number(v) and math.isfinite(float(v)) and float(v).is_integer():
            v = int(v)
        else:
            raise ConfigError(field, v, "must be an integer")
    i = int(v)
    if minimum is not None and i < minimum:
        raise ConfigError(field, i, f"must be an integer >= {minimum}")
    if i > maximum:
        raise ConfigError(field, i, f"must be an integer <= {maximum}")
    return i


def boolean(field: str, v: Any) -> bool:
    """``True``/``False`` (numpy booleans too); anything else is refused, not coerced."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    raise ConfigError(field, v, "must be true or false")


def sequence(field: str, v: Any, what: str = "values") -> tuple:
    """A tuple of the items of a list, tuple or 1-D array (not a string, a mapping or a scalar)."""
    if isinstance(v, np.ndarray):
        if v.ndim != 1:
            raise ConfigError(field, f"array of shape {v.shape}", f"must be a list of {what}")
        return tuple(v.tolist())
    if isinstance(v, (list, tuple)):
        return tuple(v)
    raise ConfigError(field, v, f"must be a list of {what}")


def text(field: str, v: Any, choices: Optional[tuple] = None) -> str:
    """A string (one of ``choices`` if given)."""
    if not isinstance(v, str):
        raise ConfigError(field, v, "must be a string" if choices is None else f"must be one of: {', '.join(map(repr, choices))}")
    if choices is not None and v not in choices:
        raise ConfigError(field, v, f"must be one of: {', '.join(map(repr, choices))}")
    return v


def array(field: str, v: Any, ndim: int = 1, rule: str = "finite", min_len: int = 0) -> np.ndarray:
    """A read-only float64 copy of ``v`` with every element checked by ``rule``
    (``finite``, ``positive`` or ``non_negative``); elements are named ``field[i]`` / ``field[i][j]``."""
    if isinstance(v, (str, bytes, dict)) or v is None:
        raise ConfigError(field, v, f"must be a {ndim}-D array of numbers")
    try:
        a = np.array(v, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ConfigError(field, v, f"must be a {ndim}-D array of numbers (rows of equal length)") from None
    if ndim == 1 and a.ndim == 0:
        raise ConfigError(field, v, "must be a list of numbers")
    if a.ndim != ndim:
        raise ConfigError(field, f"array of shape {a.shape}", f"must be a {ndim}-D array")
    if a.shape[0] < min_len:
        raise ConfigError(field, f"{a.shape[0]} values", f"needs at least {min_len} values")
    check = {"finite": finite, "positive": positive, "non_negative": non_negative}[rule]
    bad = ~np.isfinite(a)
    if rule == "positive":
        bad |= a <= 0.0
    elif rule == "non_negative":
        bad |= a < 0.0
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        check(field + "".join(f"[{i}]" for i in idx), float(a[idx]))
    a.setflags(write=False)
    return a


def per_item(field: str, v: Any, n: int, rule: str = "positive", what: str = "element") -> np.ndarray:
    """A scalar broadcast to ``n`` values, or exactly ``n`` values; each checked by ``rule``."""
    if _is_number(v):
        {"finite": finite, "positive": positive, "non_negative": non_negative}[rule](field, v)
        a = np.full(n, float(v))
        a.setflags(write=False)
        return a
    a = array(field, v, 1, rule)
    if a.shape[0] != n:
        raise ConfigError(field, f"{a.shape[0]} values", f"needs one value per {what} ({n})")
    return a


def broadcast(field: str, v: Any, n: int) -> np.ndarray:
    """A scalar repeated ``n`` times, or a 1-D array as given: finite numbers only (what JSON
    carries). The count and the range are left to the core's rules (``per_item`` is the
    helper for objects the core does not check)."""
    if _is_number(v):
        a = np.full(max(n, 0), finite(field, v))
        a.setflags(write=False)
        return a
    return array(field, v, 1, "finite")


def same(a: Any, b: Any) -> bool:
    """Equality that understands numpy arrays and sequences of them."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        try:
            return np.array_equal(np.asarray(a), np.asarray(b))
        except Exception:
            return False
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b


def core_check(kind: str, obj: Any, spec: Any = None, rename: Optional[dict] = None,
               defer_non_finite: bool = False) -> None:
    """Check ``obj`` (a part of ``kind``: "beam", "vehicle", "profile", "speed", "track")
    against the core's rules, which live only there (the mechanism check, the vehicle model's
    consistency, the profiles' and the track's ranges, a speed's); errors name fields
    relative to ``obj``. ``spec``: the core's JSON dict of the part when ``obj`` has no
    mapping in :mod:`vbikit.spec`; ``rename``: field paths of the core (relative) to those of
    ``obj`` where they differ. ``defer_non_finite``: a NaN or infinity left in a field whose
    rule is the core's (JSON cannot carry it to the check) is named when the run is
    validated, not here. Without the compiled core the check waits for
    ``vbikit.validate``/``simulate``."""
    try:
        from . import _core
    except ImportError:
        return
    check = getattr(_core, "check_part", None)
    if check is None:
        return
    import json
    from .spec import to_json
    try:
        text = to_json(obj) if spec is None else json.dumps(spec, allow_nan=False)
    except (ConfigError, ValueError):
        if defer_non_finite:
            return
        raise
    try:
        check(kind, text)
    except ConfigError as err:
        field = err.field[len(kind):].lstrip(".") if err.field.startswith(kind) else err.field
        if rename and field in rename:
            field = rename[field]
        raise ConfigError(field, _users_value(obj, field, err.value), err.rule) from None


def core_wheel_offsets(vehicle: Any) -> Tuple[float, ...]:
    """The wheels' longitudinal offsets [m] of ``vehicle`` (a vbikit vehicle) as the core
    builds its model, front to rear: every model's wheel geometry lives there once."""
    from . import _core
    from .spec import to_json
    return tuple(float(w["x_offset"]) for w in _core.vehicle_model(to_json(vehicle))["wheels"])


def core_total_mass(vehicle: Any) -> float:
    """The total mass [kg] of ``vehicle`` (a vbikit vehicle) as the core builds its model."""
    from . import _core
    from .spec import to_json
    return float(_core.vehicle_model(to_json(vehicle))["total_mass"])


def _users_value(obj: Any, field: str, text: Any) -> Any:
    """The core hands values over as text (``'-9000'``); where the field's path leads to a
    number of ``obj`` equal to it, that number, so the message shows the value as the user
    gave it (``-9000.0``)."""
    if not isinstance(text, str):
        return text
    try:
        wanted = float(text)
    except ValueError:
        return text
    v: Any = obj
    try:
        for name, index in re.findall(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]", field):
            v = getattr(v, name) if name else v[int(index)]
    except (AttributeError, IndexError, TypeError, KeyError):
        return text
    if _is_number(v) and (float(v) == wanted or (math.isnan(float(v)) and math.isnan(wanted))):
        return v.item() if isinstance(v, np.generic) else v
    return text


class Config:
    """Base of the frozen configuration dataclasses: equality that handles array fields."""

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return all(
            same(getattr(self, f.name), getattr(other, f.name)) for f in dataclasses.fields(self)  # type: ignore[arg-type]
        )

    __hash__ = None  # type: ignore[assignment]

    def _set(self, name: str, value: Any) -> None:
        object.__setattr__(self, name, value)
