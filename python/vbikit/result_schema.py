"""The arrays of a run's result: names, dimensions and units, as the core's table gives them.

The core hands a run over as one table of named arrays (``SimulationResult::into_table``;
``_core.simulate`` returns ``{name: value, "_units": {name: unit}, "_dims": {name: dims}}``).
:class:`vbikit.Result` takes every name, unit and dimension from that table, so an array the
core adds shows up in Python (attribute, npz, CSV, xarray, with its unit) without an edit here.

What stays fixed in Python, and why, is in this one module:

- :data:`KNOWN_FIELDS`: the table as the core wrote it when this version was made. It is used
  only where no table is at hand (answers and ``.npz`` files of earlier versions, hand-made
  dicts) and so that a result always has these attributes (empty when not recorded). The
  core's own ``_dims`` / ``_units`` win where they exist; tests/test_one_schema.py checks that
  this list agrees with the core's table, so it cannot drift silently.
- :data:`COORDINATES`: which 1-D array labels which dimension (CSV headers, xarray coordinates).
- :data:`CSV_COLUMN_ORDER` / :data:`CSV_ALIGNED_AXES`: the CSV's column groups.

Dimensions are named as in the core: ``time``, ``wheel`` (all vehicles' wheels in order),
``position`` (output positions), ``node``, ``nodal_time``, ``receiver``, ``receiver_time``,
``energy_term``, ``dof`` (one vehicle's DOFs; per-vehicle arrays are named
``vehicles[i].quantity``). Units are SI strings ("" for counts, flags, indices and ratios).
"""

from __future__ import annotations

from typing import Dict, List, NamedTuple, Tuple

import numpy as np

__all__ = ["Field", "KNOWN_FIELDS", "COORDINATES", "CSV_COLUMN_ORDER", "CSV_ALIGNED_AXES", "kind_of",
           "is_rotation", "dof_unit", "vehicle_key", "fields_with_dims", "doc_table"]


class Field(NamedTuple):
    """One array of the table: its dimensions (``()`` for a scalar) and its unit."""
    dims: Tuple[str, ...]
    unit: str


def _f(dims: str, unit: str) -> Field:
    return Field(tuple(d for d in dims.split(",") if d), unit)


# The core's table (SimulationResult::into_table) in its order, without the per-vehicle arrays
# (``vehicles[i].*``) and the reductions (``quantity.reducer``), whose names depend on the run.
KNOWN_FIELDS: Dict[str, Field] = {
    "time": _f("time", "s"),
    "wheel_vehicle": _f("wheel", ""),
    "static_wheel_load": _f("wheel", "N"),
    "contact_force": _f("time,wheel", "N"),
    "wheel_position": _f("time,wheel", "m"),
    "road_input": _f("time,wheel", "m"),
    "deflection_under_wheel": _f("time,wheel", "m"),
    "contact_lost": _f("wheel", ""),
    "first_loss_time": _f("wheel", "s"),
    "output_positions": _f("position", "m"),
    "displacement": _f("time,position", "m"),
    "velocity": _f("time,position", "m/s"),
    "acceleration": _f("time,position", "m/s^2"),
    "bending_moment": _f("time,position", "N m"),
    "static_displacement": _f("time,position", "m"),
    "static_bending_moment": _f("time,position", "N m"),
    "twist": _f("time,position", "rad"),
    "receiver_names": _f("receiver", ""),
    "receiver_time": _f("receiver_time", "s"),
    "receiver_x": _f("receiver", "m"),
    "receiver_y": _f("receiver", "m"),
    "receiver_displacement": _f("receiver_time,receiver", "m"),
    "receiver_velocity": _f("receiver_time,receiver", "m/s"),
    "receiver_acceleration": _f("receiver_time,receiver", "m/s^2"),
    "receiver_displacement_x": _f("receiver_time,receiver", "m"),
    "receiver_displacement_y": _f("receiver_time,receiver", "m"),
    "receiver_velocity_x": _f("receiver_time,receiver", "m/s"),
    "receiver_velocity_y": _f("receiver_time,receiver", "m/s"),
    "receiver_acceleration_x": _f("receiver_time,receiver", "m/s^2"),
    "receiver_acceleration_y": _f("receiver_time,receiver", "m/s^2"),
    "node_x": _f("node", "m"),
    "nodal_time": _f("nodal_time", "s"),
    "nodal_displacement": _f("nodal_time,node", "m"),
    "nodal_velocity": _f("nodal_time,node", "m/s"),
    "nodal_acceleration": _f("nodal_time,node", "m/s^2"),
    "nodal_rotation": _f("nodal_time,node", "rad"),
    "energy": _f("time,energy_term", "J"),
    "energy_terms": _f("energy_term", ""),
    "deck_peak.displacement": _f("", "m"),
    "deck_peak.x": _f("", "m"),
    "deck_peak.time": _f("", "s"),
    "daf_displacement": _f("position", ""),
    "daf_bending_moment": _f("position", ""),
    "n_steps": _f("", ""),
}

# The element type of arrays that are not float64 when no value shows it (an empty list from
# a hand-made dict or an old file): "b" bool, "i" integer index, "s" text.
_KINDS = {"wheel_vehicle": "i", "contact_lost": "b", "n_steps": "i", "receiver_names": "s", "energy_terms": "s"}

# The 1-D array that labels each dimension: name -> (coordinate name, dimension). A coordinate
# named like its dimension is the dimension's index (xarray); the others ride along.
COORDINATES: Dict[str, Tuple[str, str]] = {
    "time": ("time", "time"),
    "output_positions": ("position", "position"),
    "node_x": ("node_x", "node"),
    "nodal_time": ("nodal_time", "nodal_time"),
    "receiver_time": ("receiver_time", "receiver_time"),
    "receiver_names": ("receiver", "receiver"),
    "receiver_x": ("receiver_x", "receiver"),
    "receiver_y": ("receiver_y", "receiver"),
    "energy_terms": ("energy_term", "energy_term"),
}

# CSV: one row per ``time``; columns grouped by their second dimension in this order (the
# vehicles' DOF histories come after the positions; unknown dimensions last, in table order).
CSV_COLUMN_ORDER = ("wheel", "position", "dof", "energy_term", "receiver")
# Row axes recorded on their own clock that join the CSV when they tick with ``time``
# (receivers with ``Track(receiver_every=1)``). Nodal histories are a field over the deck,
# not channels: npz and xarray only.
CSV_ALIGNED_AXES = ("receiver_time",)


def kind_of(name: str, value=None) -> str:
    """The element type of an array: "f" float, "b" bool, "i" integer, "s" text. Fixed for
    the arrays of :data:`KNOWN_FIELDS` (a hand-made dict may give positions as integers);
    from the value for the others."""
    if name in KNOWN_FIELDS or value is None:
        return _KINDS.get(name, "f")
    if isinstance(value, str):
        return "s"
    k = np.asarray(value).dtype.kind
    return "s" if k in "US" else "b" if k == "b" else "i" if k in "iu" else "f"


# A vehicle DOF is a rotation [rad] when its name says so; the core leaves the unit of the
# per-vehicle arrays "" because it follows from the DOF names.
ROTATION_WORDS = ("pitch", "roll", "theta", "phi", "rot", "yaw")


def is_rotation(dof: str) -> bool:
    """Whether a vehicle DOF name is a rotation [rad] (pitch, roll, ...) rather than a
    displacement [m]."""
    return any(w in dof.lower() for w in ROTATION_WORDS)


def dof_unit(dof: str, order: int) -> str:
    """The unit of a vehicle DOF's displacement (order 0), velocity (1) or acceleration (2)."""
    return ("rad" if is_rotation(dof) else "m") + ("", "/s", "/s^2")[order]


def vehicle_key(name: str):
    """``vehicles[i].rest`` -> (i, rest); ``None`` for other names."""
    if not name.startswith("vehicles["):
        return None
    head, _, rest = name.partition("].")
    try:
        return int(head[len("vehicles["):]), rest
    except ValueError:
        return None


def fields_with_dims(dims: Tuple[str, ...], fields: Dict[str, Field] = KNOWN_FIELDS) -> List[str]:
    """The names of ``fields`` with exactly these dimensions, in table order."""
    return [n for n, f in fields.items() if f.dims == tuple(dims)]


def doc_table(fields: Dict[str, Field] = KNOWN_FIELDS) -> str:
    """The arrays as a text table (name, dimensions, unit) for docstrings."""
    rows = [f"    {n:<24} {' x '.join(f.dims) or 'scalar':<26} {f.unit or '-'}" for n, f in fields.items()]
    return "\n".join(["    " + f"{'array':<24} {'dimensions':<26} unit", *rows])
