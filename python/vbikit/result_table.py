"""The core's table of named arrays to a :class:`vbikit.Result`, in one loop over a plan.

``Result.__init__`` reads any dict (the core's table, a hand-made dict, an ``.npz`` file of
an earlier version) and works out, name by name, which entries are arrays of the schema,
which are reductions, which become attributes, their dimensions and units. For the core's
table that work depends only on the table's names, dimensions and units, which are the same
for every run of a model (and of any model with the same outputs): it is done once here, as
a plan cached by those, and a run's Result is then one pass over its arrays.

The plan is that of ``Result.__init__`` step for step (same fields, same order, same
attributes, same types; tests/test_result_table.py compares the two on every kind of run),
so the two cannot drift apart without a failing test.
"""

from __future__ import annotations

import keyword
from typing import Any, Dict, List, NamedTuple, Optional, Tuple

import numpy as np

from .result_schema import KNOWN_FIELDS, Field, vehicle_key

__all__ = ["from_core_table"]

# Keys a dict handed to Result may carry that make it more than the core's table.
_NOT_CORE = ("reductions", "deck_peak", "units", "dims")
_DTYPES = {"b": np.dtype(bool), "i": np.dtype(np.int64), "f": np.dtype(np.float64)}
_KINDS_FIXED = {"wheel_vehicle": "i", "contact_lost": "b", "n_steps": "i", "receiver_names": "s", "energy_terms": "s"}


class _Entry(NamedTuple):
    name: str
    field: Field
    kind: Optional[str]  # fixed element type for the known arrays, None: from the value
    rows: Optional[str]  # the dimension giving a matrix its row count
    sets_rows: bool  # a 1-D array that sizes its own dimension (nodal_time, receiver_time)


class _Plan(NamedTuple):
    entries: List[_Entry]  # in the order Result.__init__ converts them
    early_reductions: List[str]  # quantity.reducer of a table array, in table order
    attributes: List[Tuple[str, str]]  # (attribute, table name), in schema order
    late_reductions: List[str]  # further dotted names
    extra: List[str]  # the rest, kept as they are
    n_steps_given: bool
    dims: Dict[str, Tuple[str, ...]]
    units: Dict[str, str]
    dims_in: Dict[str, Any]  # the table's own, as given (the plan's validity)
    units_in: Dict[str, str]


_PLANS: Dict[Tuple[str, ...], _Plan] = {}
_MAX_PLANS = 64


def _plan(names: Tuple[str, ...], dims_in: Dict[str, Any], units_in: Dict[str, str], blocked: frozenset) -> _Plan:
    """What Result.__init__ does with a table of these names, dims and units (see there)."""
    left = dict.fromkeys(names)
    early: List[str] = []
    schema: Dict[str, Field] = {}
    for name, dims in dims_in.items():
        if name not in left or name == "time" or name.startswith("vehicles["):
            continue
        base = name.rpartition(".")[0]
        if base and base in dims_in:
            early.append(name)
            del left[name]
        else:
            schema[name] = Field(tuple(dims), units_in.get(name, ""))
    for name, f in KNOWN_FIELDS.items():
        if name != "time" and name not in schema:
            schema[name] = Field(f.dims, units_in.get(name, f.unit))
    entries = []
    for name, f in sorted(schema.items(), key=lambda kv: len(kv[1].dims) >= 2):
        kind = _KINDS_FIXED.get(name, "f") if name in KNOWN_FIELDS else None
        entries.append(_Entry(name, f, kind, f.dims[0] if f.dims else None, f.dims == (name,)))
        left.pop(name, None)
    dims: Dict[str, Tuple[str, ...]] = {"time": ("time",)}
    units: Dict[str, str] = {"time": units_in.get("time", "s")}
    attributes = []
    for name, f in schema.items():
        dims[name], units[name] = f.dims, f.unit
        attr = name.replace(".", "_")
        if attr not in blocked and attr.isidentifier() and not keyword.iskeyword(attr):
            attributes.append((attr, name))
    late = [n for n in left if "." in n]
    for n in late:
        del left[n]
    for name in (*early, *late):
        d, u = dims_in.get(name), units_in.get(name)
        if d is None or u is None:
            base = name.rpartition(".")[0]
            d = ("dof",) if vehicle_key(base) else dims.get(base, ("",))[1:] if d is None else d
            u = ("s" if name.endswith(".peak_time") else units.get(base, "")) if u is None else u
        dims[name], units[name] = d if type(d) is tuple else tuple(d), u
    units = {**units_in, **units}
    dims = {**{k: v if type(v) is tuple else tuple(v) for k, v in dims_in.items()}, **dims}
    return _Plan(entries, early, attributes, late, list(left), "n_steps" in names, dims, units, dict(dims_in), dict(units_in))


def from_core_table(result: Any, time: np.ndarray, vehicles: list, deck_length: float, d: Dict[str, Any],
                    units_in: Dict[str, str], dims_in: Dict[str, Any], blocked: frozenset) -> bool:
    """Fill the fresh (``__new__``) ``result`` from the core's table ``d`` (time, vehicles,
    ``_units`` and ``_dims`` already taken out) as ``Result.__init__`` would; False, with
    ``result`` untouched, when ``d`` is not a plain core table (then ``__init__`` reads it)."""
    from .results import _value, _vector
    if "reductions" in d or "deck_peak" in d or "units" in d or "dims" in d:  # _NOT_CORE
        return False
    names = tuple(d)
    # Keyed by the names; a plan is used only for the very dims and units it was made from
    # (two dict comparisons in C: cheaper than hashing them into the key each call).
    plan = _PLANS.get(names)
    if plan is None or plan.dims_in != dims_in or plan.units_in != units_in:
        plan = _plan(names, dims_in, units_in, blocked)
        if len(_PLANS) >= _MAX_PLANS:
            _PLANS.clear()
        _PLANS[names] = plan
    result.time = time
    result.vehicles = list(vehicles)
    result.deck_length = float(deck_length) if deck_length is not None else float("nan")
    n_t = time.shape[0]
    reductions = {name: d[name] for name in plan.early_reductions}
    fields: Dict[str, Any] = {"time": time}
    rows = {"time": n_t}
    for e in plan.entries:
        v = d.get(e.name)
        if not e.field.dims and (e.kind == "f" and type(v) is float or e.kind == "i" and type(v) is int):
            fields[e.name] = v  # a scalar the core gives as the Python number kept
            continue
        if e.kind == "s" and e.field.dims and type(v) is list and all(type(x) is str for x in v):
            fields[e.name] = list(v)  # names (energy terms, receivers) as the core gives them
            continue
        if type(v) is np.ndarray and e.kind is not None and e.kind != "s" and v.dtype == _DTYPES[e.kind]:
            nd = len(e.field.dims)
            n_rows = rows.get(e.rows) if e.rows is not None else None
            if nd == 2 and v.ndim == 2 and (n_rows is None or v.shape[0] == n_rows):
                fields[e.name] = v
                continue
            if nd == 2 and v.ndim == 2 and v.size == 0 and n_rows is not None:
                fields[e.name] = np.zeros((n_rows, 0), dtype=v.dtype)  # not recorded: as _matrix
                continue
            if nd == 1 and v.ndim == 1:
                v = v.copy()
                fields[e.name] = v
                if e.sets_rows:
                    rows[e.name] = len(v)
                continue
        v = _value(e.name, e.field, v, rows.get(e.rows) if e.rows is not None else None)
        if e.sets_rows and not isinstance(v, list):
            rows[e.name] = len(v)
        fields[e.name] = v
    result.fields = fields
    result.dims = None  # set below; placed here to keep the attribute order of __init__
    result.units = None
    for attr, name in plan.attributes:
        setattr(result, attr, fields[name])
    if not plan.n_steps_given:
        result.n_steps = fields["n_steps"] = max(n_t - 1, 0)
    for name in plan.late_reductions:
        reductions[name] = d[name]
    result.reductions = {str(k): _vector(v) for k, v in reductions.items()}
    result.units = dict(plan.units)
    result.dims = dict(plan.dims)
    result.extra = {k: d[k] for k in plan.extra}
    result.simulation = None
    return True
