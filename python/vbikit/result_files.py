"""A :class:`vbikit.Result` to and from files: npz (self-describing), CSV, xarray.

Every export walks the result's arrays by their table name, dimensions and unit
(``Result.dims``, ``Result.units``), so an array the core adds is written with no edit here.
What is fixed (which array labels a dimension, the CSV's column groups) is in
:mod:`vbikit.result_schema`.
"""

from __future__ import annotations

import json
from typing import Any, Dict, List, Tuple

import numpy as np

from .result_schema import COORDINATES, CSV_ALIGNED_AXES, CSV_COLUMN_ORDER, dof_unit

# Column headers per dimension ({c}: the dimension's coordinate value, {j}: the column index).
_CSV_LABELS = {"wheel": "{name}_w{j}", "position": "{name}_x{c:g}m", "energy_term": "{name}.{c}",
               "receiver": "{name}_{c}"}
# Arrays a Result keeps as attributes of their own, written to npz in their own layout.
_OWN_LAYOUT = ("time", "n_steps", "deck_peak.displacement", "deck_peak.x", "deck_peak.time")
HISTORIES = ("displacement", "velocity", "acceleration")


def _dims_text(dims) -> str:
    return ",".join(dims)


def npz_arrays(r) -> Dict[str, np.ndarray]:
    """The arrays of ``r``'s npz file, each described in ``field_names`` / ``field_units`` /
    ``field_dims``."""
    out: Dict[str, np.ndarray] = {}
    units: Dict[str, str] = {}
    dims: Dict[str, str] = {}

    def put(name: str, value, unit: str = "", d=()) -> None:
        out[name], units[name], dims[name] = value, unit, _dims_text(d)

    put("time", r.time, r.units.get("time", "s"), ("time",))
    put("deck_length", np.array(r.deck_length), "m")
    put("n_steps", np.array(r.n_steps))
    put("deck_peak", np.array([r.deck_peak_displacement, r.deck_peak_x, r.deck_peak_time]),
        "m, m, s (displacement, x, t)", ("deck_peak",))
    for name, d in r.dims.items():
        if name in _OWN_LAYOUT or name not in r.fields:
            continue
        v = r.fields[name]
        put(name, np.array(v, dtype=str) if isinstance(v, (str, list)) else np.asarray(v), r.units.get(name, ""), d)
    for name, v in r.reductions.items():
        put(f"reduction:{name}", v, r.units.get(name, ""), r.dims.get(name, ()))
    put("wheel_labels", np.array(r.wheel_labels, dtype=str), "", ("wheel",))
    put("n_vehicles", np.array(len(r.vehicles)))
    for i, v in enumerate(r.vehicles):
        put(f"vehicle{i}_name", np.array(v.name, dtype=str))
        put(f"vehicle{i}_dof_names", np.array(v.dof_names, dtype=str), "", ("dof",))
        put(f"vehicle{i}_dof_units", np.array(v.dof_units, dtype=str), "", ("dof",))
        for order, k in enumerate(HISTORIES):
            put(f"vehicle{i}_{k}", getattr(v, k), "m or rad" + ("", " per s", " per s^2")[order] + " (see dof_units)",
                ("time", "dof"))
        for k, a in v.arrays.items():
            key = f"vehicles[{i}].{k}"
            put(f"vehicle{i}_{k}", np.asarray(a), r.units.get(key, ""), r.dims.get(key, ()))
    names = list(out) + ["field_names", "field_units", "field_dims"]
    for n in names[-3:]:
        units[n], dims[n] = "", "field"
    out["field_names"] = np.array(names, dtype=str)
    out["field_units"] = np.array([units[n] for n in names], dtype=str)
    out["field_dims"] = np.array([dims[n] for n in names], dtype=str)
    return out


def read_npz(data: Dict[str, np.ndarray]) -> Tuple[np.ndarray, List[Dict[str, Any]], float, Dict[str, Any]]:
    """An npz file's arrays -> (time, vehicles as dicts, deck length, the keyword arguments of
    ``Result``). Files without ``field_dims`` (earlier versions) take the dimensions of
    ``vbikit.result_schema.KNOWN_FIELDS``; files without ``field_units`` its units too."""
    names = [str(s) for s in data.pop("field_names", np.array([], dtype=str)).reshape(-1)]
    units = dict(zip(names, (str(s) for s in data.pop("field_units", np.array([], dtype=str)).reshape(-1))))
    dims = {n: tuple(x for x in str(s).split(",") if x)
            for n, s in zip(names, data.pop("field_dims", np.array([], dtype=str)).reshape(-1))}
    if "vehicles_json" in data:  # files written before the self-describing layout
        meta = json.loads(str(data.pop("vehicles_json")))
    else:
        meta = [{"name": str(data.pop(f"vehicle{i}_name")),
                 "dof_names": [str(d) for d in data.pop(f"vehicle{i}_dof_names").reshape(-1)]}
                for i in range(int(data.pop("n_vehicles", 0)))]
    data.pop("wheel_labels", None)
    vehicles = []
    for i, m in enumerate(meta):
        data.pop(f"vehicle{i}_dof_units", None)
        hist = {k: data.pop(f"vehicle{i}_{k}") for k in HISTORIES}
        more = {k[len(f"vehicle{i}_"):]: data.pop(k) for k in [k for k in data if k.startswith(f"vehicle{i}_")]}
        for k in more:
            units[f"vehicles[{i}].{k}"] = units.pop(f"vehicle{i}_{k}", "")
            dims[f"vehicles[{i}].{k}"] = dims.pop(f"vehicle{i}_{k}", ())
        vehicles.append({"name": m["name"], "dof_names": list(m["dof_names"]), **hist, "arrays": more})
    reductions = {}
    for key in [k for k in data if k.startswith("reduction:")]:
        name = key[len("reduction:"):]
        reductions[name] = data.pop(key)
        if key in units:
            units[name] = units.pop(key)
        if key in dims:
            dims[name] = dims.pop(key)
    deck_length = float(data.pop("deck_length"))
    time = data.pop("time")
    if "n_steps" in data:
        data["n_steps"] = int(data["n_steps"])
    kwargs: Dict[str, Any] = dict(data)
    kwargs["reductions"] = reductions
    kwargs["units"] = {n: u for n, u in units.items()
                       if n != "deck_peak" and (n in data or n in reductions or n.startswith("vehicles["))}
    kwargs["dims"] = {n: d for n, d in dims.items() if n in data and n != "deck_peak"}
    return time, vehicles, deck_length, kwargs


def _coordinate(r, dim: str):
    """The values that label ``dim`` (an index coordinate's array), or None."""
    for name, (cname, d) in COORDINATES.items():
        if d == dim and cname == dim and name in r.fields:
            return r.fields[name]
    return None


def _axis_len(r, dim: str) -> int:
    sizes = [len(r.fields[n]) for n, (_, d) in COORDINATES.items() if d == dim and n in r.fields]
    return max(sizes, default=0)


def _labels(r, name: str, dim: str, n: int) -> List[str]:
    coord = _coordinate(r, dim)
    coord = list(coord) if coord is not None and len(coord) >= n else list(range(n))
    fmt = _CSV_LABELS.get(dim, "{name}_{c}" if _coordinate(r, dim) is not None else "{name}_" + dim + "{j}")
    return [fmt.format(name=name, c=coord[j], j=j) for j in range(n)]


def csv_blocks(r) -> Tuple[List[str], List[np.ndarray]]:
    """The CSV's column headers (``name [unit]``) and the matrices (``n_t`` rows) they label."""
    n_t = r.time.shape[0]
    groups = []  # (group, table order, headers, block)
    for order, (name, dims) in enumerate(r.dims.items()):
        if len(dims) != 2 or name not in r.fields:
            continue
        row, col = dims
        if row != "time" and not (row in CSV_ALIGNED_AXES and _axis_len(r, row) == n_t and _axis_len(r, col) > 0):
            continue
        m = r.fields[name]
        if not isinstance(m, np.ndarray) or m.ndim != 2 or m.shape[0] != n_t:
            continue
        unit = r.units.get(name, "") or "-"
        heads = [f"{h} [{unit}]" for h in _labels(r, name, col, m.shape[1])]
        group = CSV_COLUMN_ORDER.index(col) if col in CSV_COLUMN_ORDER else len(CSV_COLUMN_ORDER)
        groups.append((group, order, heads, m))
    dof_group = CSV_COLUMN_ORDER.index("dof")
    for i, v in enumerate(r.vehicles):
        for o, k in enumerate(HISTORIES):
            heads = [f"vehicle{i}.{d}_{k} [{u}]" for d, u in zip(v.dof_names, (dof_unit(d, o) for d in v.dof_names))]
            groups.append((dof_group, len(r.dims) + 3 * i + o, heads, getattr(v, k)))
    groups.sort(key=lambda g: g[:2])
    cols, blocks = ["time [s]"], [r.time[:, None]]
    for _, _, heads, m in groups:
        cols += heads
        m = np.asarray(m, dtype=float)
        blocks.append(m if m.ndim == 2 else m.reshape(n_t, -1))
    return cols, blocks


def xarray_dataset(r, xr):
    """An ``xarray.Dataset`` of ``r`` (``xr`` the xarray module): every array on its table
    dimensions with its unit; the labelling arrays as coordinates; arrays not recorded in a run
    (no entries against a dimension the run has) left out."""
    coords: Dict[str, Any] = {}
    sizes: Dict[str, int] = {}
    for name, (cname, dim) in COORDINATES.items():
        if name in r.fields:
            sizes[dim] = max(sizes.get(dim, 0), len(r.fields[name]))
    for name, (cname, dim) in COORDINATES.items():
        if name not in r.fields:
            continue
        v = r.fields[name]
        unit = {"units": r.units[name]} if r.units.get(name) else {}
        if len(v) == sizes[dim]:
            coords[cname] = (dim, np.asarray(v), unit) if cname != dim or unit else np.asarray(v)
        elif cname == dim:
            coords[cname] = np.arange(sizes[dim])
    variables = []  # (name, dims, value, unit)
    for name, dims in r.dims.items():
        v = r.fields.get(name)
        if name in COORDINATES or not dims or not isinstance(v, np.ndarray):
            continue
        variables.append((name, dims, v, r.units.get(name, "")))
    for name, v in r.reductions.items():
        d, vname = r.dims.get(name, ()), name
        vk = name.startswith("vehicles[") and name[len("vehicles["):].split("]")[0]
        if vk and vk.isdigit():
            vname = f"vehicle{vk}_" + name.split("].", 1)[1]
            d = tuple(f"vehicle{vk}_dof" if x == "dof" else x for x in d)
        variables.append((vname, d, v, r.units.get(name, "")))
    for i, veh in enumerate(r.vehicles):
        dim = f"vehicle{i}_dof"
        coords[dim] = veh.dof_names
        sizes[dim] = len(veh.dof_names)
        for k in HISTORIES:
            variables.append((f"vehicle{i}_{k}", ("time", dim), getattr(veh, k), ""))
        for k, a in veh.arrays.items():
            key = f"vehicles[{i}].{k}"
            d = tuple(dim if x == "dof" else x for x in r.dims.get(key, ()))
            variables.append((f"vehicle{i}_{k}", d, np.asarray(a), r.units.get(key, "")))
    for _, d, v, _ in variables:  # dimensions without a labelling array (wheel, ...)
        for k, x in enumerate(d):
            if x not in sizes and v.ndim == len(d):
                sizes[x] = v.shape[k]
            elif x in sizes and v.ndim == len(d) and x not in coords and x != "time":
                sizes[x] = max(sizes[x], v.shape[k])
    data = {}
    for name, d, v, unit in variables:
        if v.ndim != len(d) or any(v.shape[k] != sizes.get(x, v.shape[k]) for k, x in enumerate(d)):
            if v.size == 0:
                continue  # not recorded in this run (no torsion, no energy, no nodal histories)
        data[name] = (d, v, {"units": unit} if unit else {})
    for x in {x for _, (d, _, _) in data.items() for x in d}:
        if x not in coords and not any(c[0] == x for c in coords.values() if isinstance(c, tuple)):
            coords[x] = np.arange(sizes[x])
    attrs = {"deck_length": r.deck_length}
    for name, dims in r.dims.items():
        v = r.fields.get(name)
        if not dims and isinstance(v, (int, float)) and name != "time":
            attrs[name.replace(".", "_")] = v
    return xr.Dataset(data, coords=coords, attrs=attrs)
