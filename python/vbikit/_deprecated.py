"""Deprecated public names: module ``__getattr__`` hooks that warn and hand back the new
object, so ``vb.QuarterCar1(...)``, ``from vbikit import QuarterCar1`` and
``isinstance(x, vb.QuarterCar1)`` keep working (they are the same class as the new name) while
telling the user what to write instead."""

from __future__ import annotations

import warnings
from typing import Any, Dict, Tuple


def resolve(module: str, name: str, table: Dict[str, Tuple[str, Any]]) -> Any:
    """``table[name] = (new_name, obj)``: warn (DeprecationWarning, pointing at the caller)
    and return ``obj``; unknown names raise AttributeError as usual."""
    try:
        new, obj = table[name]
    except KeyError:
        raise AttributeError(f"module {module!r} has no attribute {name!r}") from None
    warnings.warn(f"{module}.{name} is deprecated; use {new} (same object, new name)", DeprecationWarning,
                  stacklevel=3)
    return obj
