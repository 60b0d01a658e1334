"""What a run returns: :class:`Result`, numpy arrays as attributes, with file export.

Conventions (as in the core): displacements upward positive [m] (a sagging deck is
negative), contact forces compression positive [N] (negative = loss of contact), bending
moment EI w'' [N m] (sagging positive). Per-time matrices are ``n_t x n`` (one row per
recorded time): ``contact_force`` and friends have one column per wheel (all vehicles, in
order, each vehicle's wheels front to rear), ``displacement`` and friends one column per
output position.

Names, dimensions and units come from the core's table of named arrays (``_units``,
``_dims``; see :mod:`vbikit.result_schema`): an array the core adds becomes an attribute and
is exported to npz, CSV and xarray with its unit, with no edit here. ``Result.units`` and
``Result.dims`` hold them per array.

The ``.npz`` file (:meth:`Result.to_npz`) describes itself with plain arrays: ``field_names``,
``field_units`` (the unit of every stored array, "" for counts, flags and indices) and
``field_dims`` (its dimensions, comma-separated), ``wheel_labels``, and per vehicle
``vehicle<i>_name``, ``vehicle<i>_dof_names`` and ``vehicle<i>_dof_units``. (Files of earlier
versions, without ``field_dims`` or with a ``vehicles_json`` string, still load.)
"""

from __future__ import annotations

import io
import keyword
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import result_files, result_table
from .result_schema import (ROTATION_WORDS, KNOWN_FIELDS, Field, doc_table, dof_unit, fields_with_dims,  # noqa: F401
                            is_rotation, kind_of, vehicle_key)

__all__ = ["Result", "VehicleResponse"]

PathLike = Union[str, "os.PathLike[str]"]

# Views of vbikit.result_schema.KNOWN_FIELDS by dimension, kept for code that imported them.
WHEEL_FIELDS = {n: KNOWN_FIELDS[n].unit for n in fields_with_dims(("time", "wheel"))}
POSITION_FIELDS = {n: KNOWN_FIELDS[n].unit for n in fields_with_dims(("time", "position")) if n != "twist"}
NODAL_FIELDS = tuple(fields_with_dims(("nodal_time", "node")))
RECEIVER_FIELDS = {n: KNOWN_FIELDS[n].unit for n in fields_with_dims(("receiver_time", "receiver"))}
VECTOR_FIELDS = tuple(n for d in ("wheel", "position", "node", "nodal_time") for n in fields_with_dims((d,)))
FIELD_UNITS = {n: f.unit for n, f in KNOWN_FIELDS.items() if "." not in n}
# Wheel labels of the built-in vehicles with more than one wheel, front to rear.
WHEEL_LABELS = {"half_car": ("front", "rear"),
                "full_car": ("front left", "front right", "rear left", "rear right"),
                "rail_wagon": tuple(f"axle {k + 1} {side}" for k in range(4) for side in ("left", "right"))}
# A vehicle's DOF histories, in the order of the npz and the CSV.
VEHICLE_HISTORIES = ("displacement", "velocity", "acceleration")
_DTYPES = {"b": bool, "i": np.int64, "f": float}


_dof_unit = dof_unit


def _matrix(v: Any, n_rows: Optional[int], dtype=float) -> np.ndarray:
    a = np.asarray(v if v is not None else [], dtype=dtype)
    if n_rows is None:  # a row axis this version cannot size: as given
        return a.reshape(0, 0) if a.size == 0 and a.ndim < 2 else a
    if a.ndim == 2 and a.shape[0] == n_rows:
        return a
    if a.size == 0:
        # No columns (no output positions, no receivers): one empty row per time, so that
        # every per-time matrix shares the time axis (xarray, CSV).
        return np.zeros((n_rows, 0), dtype=dtype)
    if a.ndim == 2:
        return a
    if n_rows and a.size % n_rows == 0:
        return a.reshape(n_rows, -1)
    return a.reshape(-1, 1)


def _vector(v: Any) -> np.ndarray:
    """A 1-D float64 array (the core's reductions already are: kept as they are)."""
    if type(v) is np.ndarray and v.dtype == np.float64 and v.ndim == 1:
        return v
    return np.asarray(v, dtype=float).reshape(-1)


def _value(name: str, f: Field, v: Any, n_rows: Optional[int] = None) -> Any:
    """One table entry in the type ``Result`` keeps it: a str or list of str for text, a
    Python number for a scalar, a 1-D array per entry of a dimension, a matrix per time row."""
    kind = kind_of(name, v)
    if type(v) is np.ndarray and kind != "s" and v.dtype == _DTYPES[kind]:
        # The core's arrays mostly come in the type kept: the same result as below, without
        # its conversions (the cost of a short run's Result was these calls).
        nd = len(f.dims)
        if nd == 2 and v.ndim == 2 and (n_rows is None or v.shape[0] == n_rows):
            return v
        if nd == 1 and v.ndim == 1:
            return v.copy()
    if kind == "s":
        a = np.asarray([] if v is None else v).reshape(-1)
        if not f.dims:
            return str(a[0]) if a.size else ""
        return [str(x) for x in a]
    if not f.dims:
        if v is None or np.size(v) == 0:
            return 0 if kind == "i" else float("nan")
        x = np.asarray(v).reshape(-1)[0]
        return int(x) if kind == "i" else bool(x) if kind == "b" else float(x)
    if len(f.dims) == 1:
        return np.asarray([] if v is None else v).astype(_DTYPES[kind]).reshape(-1)
    if len(f.dims) == 2:
        return _matrix(v, n_rows, _DTYPES[kind])
    return np.asarray([] if v is None else v, dtype=_DTYPES[kind])


@dataclass
class VehicleResponse:
    """One vehicle's DOF histories from static equilibrium (``n_t x n_dof``): displacement
    [m or rad], velocity [m/s or rad/s], acceleration [m/s^2 or rad/s^2], per DOF as
    ``dof_units`` says (rotations: pitch, roll). ``name`` is the core's model name
    (``half_car``, ...). ``arrays``: any further per-vehicle array of the core's table
    (``vehicles[i].quantity``), by quantity."""
    name: str
    dof_names: List[str]
    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    arrays: Dict[str, np.ndarray] = field(default_factory=dict)

    def dof(self, name: str) -> np.ndarray:
        """Displacement history of the DOF called ``name`` [m or rad]."""
        return self.displacement[:, self.dof_names.index(name)]

    @property
    def dof_units(self) -> List[str]:
        """Unit of each DOF's displacement: "rad" for rotations, "m" otherwise."""
        return [_dof_unit(d, 0) for d in self.dof_names]


_BLOCKED: Optional[frozenset] = None


def _not_attributes() -> frozenset:
    """Names a table array may not take as a Result attribute (methods, properties and the
    attributes of their own)."""
    global _BLOCKED
    if _BLOCKED is None:
        _BLOCKED = frozenset(dir(Result)) | {"vehicles", "reductions", "units", "dims", "fields", "extra",
                                             "simulation", "time", "deck_length"}
    return _BLOCKED


class Result:
    """The histories of one run (``vb.simulate`` returns it; ``Result.from_npz`` reads a saved
    one). Attributes (numpy arrays; ``n_t`` recorded times, one column per wheel or output
    position):

    - ``time`` [s] (``n_t``), ``n_steps`` (time steps run).
    - Per wheel (``n_t x n_wheels``, all vehicles in order, each front to rear; labels in
      ``wheel_labels``): ``contact_force`` [N] (compression positive), ``wheel_position`` [m]
      along the deck, ``road_input`` [m] (profile under the wheel), ``deflection_under_wheel``
      [m]; per wheel (``n_wheels``): ``static_wheel_load`` [N], ``contact_lost`` (bool),
      ``first_loss_time`` [s] (NaN if never), ``wheel_vehicle`` (vehicle index).
    - Per output position (``n_t x n_positions``, positions ``output_positions`` [m]):
      ``displacement`` [m], ``velocity`` [m/s], ``acceleration`` [m/s^2], ``bending_moment``
      [N m], and their quasi-static counterparts ``static_displacement`` [m],
      ``static_bending_moment`` [N m]; ``daf_displacement``, ``daf_bending_moment`` (per
      position, max |dynamic| / max |static|).
    - ``twist`` [rad] (``n_t x n_positions``) on a beam with torsion (empty otherwise): the
      cross-section's rotation about +x at the output positions.
    - Nodal histories (``Outputs(all_nodes=True)``): ``node_x`` [m], ``nodal_time`` [s],
      ``nodal_displacement`` [m], ``nodal_velocity`` [m/s], ``nodal_acceleration`` [m/s^2],
      ``nodal_rotation`` [rad] (dw/dx; with w it fixes the deck's shape between the nodes:
      ``deck_shape``).
    - ``vehicles``: one :class:`VehicleResponse` per vehicle (DOF histories).
    - ``energy`` [J] with ``energy_terms`` (``Outputs(energy=True)``).
    - ``deck_length`` [m] (NaN without a bridge), used for ``midspan_displacement``;
      ``deck_peak_displacement`` [m], ``deck_peak_x`` [m], ``deck_peak_time`` [s]: the deck's
      overall peak (signed, largest |w| over the nodes and the run), where and when.
    - Receivers beside a track (``vbikit.Track``): ``receiver_names``, ``receiver_x``,
      ``receiver_y`` [m], ``receiver_time`` [s], and ``n_rt x n_receivers`` vertical free-field
      ``receiver_displacement`` [m], ``receiver_velocity`` [m/s], ``receiver_acceleration``
      [m/s^2] (upward positive); ``plot_receivers()``. With
      ``Track(receiver_components=("x", "y", "z"))`` also ``receiver_displacement_x`` /
      ``_y``, ``receiver_velocity_x`` / ``_y``, ``receiver_acceleration_x`` / ``_y`` (along
      the track, across it: :mod:`vbikit.receiver_field`), ``plot_particle_velocity()``.
    - ``reductions``: online reductions over every step, kept with or without histories, by
      name ``quantity.reducer``: ``contact_force.max`` / ``.min`` / ``.peak`` (signed value of
      largest magnitude) / ``.peak_time`` [s] / ``.rms`` per wheel, the same for the per-position
      histories, and ``vehicles[i].displacement.rms`` ... per DOF.
    - ``units`` / ``dims``: the unit and the dimensions of every array, by table name;
      ``fields``: every array by table name (an array whose name is not a Python identifier,
      or would shadow a method, is reachable only there); ``extra``: anything the core
      returned without dimensions (kept, not exported).

    Conveniences: ``midspan_displacement``, ``midspan_daf``, ``peak_contact_force``,
    ``summary()``, ``summary_record()``, ``plot()``, ``to_npz()``, ``to_csv()``,
    ``to_xarray()``, ``deck_shape(x)``, ``animate(path)``.

    The arrays of this version's core table (more appear as the core adds them):

"""

    def __init__(self, time, vehicles: Sequence[VehicleResponse] = (), deck_length: float = float("nan"), **arrays):
        units_in: Dict[str, str] = dict(arrays.pop("units", None) or {})
        dims_in: Dict[str, Tuple[str, ...]] = dict(arrays.pop("dims", None) or {})
        reductions = dict(arrays.pop("reductions", None) or {})
        given = set(arrays)
        self.time = np.asarray(time, dtype=float).reshape(-1)
        n_t = self.time.shape[0]
        self.vehicles: List[VehicleResponse] = list(vehicles)
        self.deck_length = float(deck_length) if deck_length is not None else float("nan")
        peak = arrays.pop("deck_peak", None)  # the (displacement, x, time) triple of npz files
        if peak is not None:
            for k, v in zip(("displacement", "x", "time"), np.asarray(peak, dtype=float).reshape(-1)):
                arrays[f"deck_peak.{k}"] = v
        # The schema: the core's table where it came with one (its order, its units), then the
        # arrays every result has (vbikit.result_schema.KNOWN_FIELDS) that it lacked.
        schema: Dict[str, Field] = {}
        for name, dims in dims_in.items():
            if name not in arrays or name == "time" or name.startswith("vehicles["):
                continue
            base = name.rpartition(".")[0]
            if base and base in dims_in:  # quantity.reducer of one of the table's arrays
                reductions[name] = arrays.pop(name)
            else:
                schema[name] = Field(tuple(dims), units_in.get(name, ""))
        for name, f in KNOWN_FIELDS.items():
            if name != "time" and name not in schema:
                schema[name] = Field(f.dims, units_in.get(name, f.unit))
        #: every array of the result by table name (attributes are views of these)
        self.fields: Dict[str, Any] = {"time": self.time}
        #: the dimensions of every array by table name (``()`` for a scalar)
        self.dims: Dict[str, Tuple[str, ...]] = {"time": ("time",)}
        #: the unit of every array by table name ("" for counts, flags, indices and ratios)
        self.units: Dict[str, str] = {"time": units_in.get("time", "s")}
        # Vectors and scalars first: the time-like ones give the matrices their row count.
        rows = {"time": n_t}
        for name, f in sorted(schema.items(), key=lambda kv: len(kv[1].dims) >= 2):
            v = _value(name, f, arrays.pop(name, None), rows.get(f.dims[0]) if f.dims else None)
            if f.dims == (name,) and not isinstance(v, list):
                rows[name] = len(v)
            self.fields[name] = v
        blocked = _not_attributes()
        for name, f in schema.items():
            self.dims[name], self.units[name] = f.dims, f.unit
            attr = name.replace(".", "_")
            if attr not in blocked and attr.isidentifier() and not keyword.iskeyword(attr):
                setattr(self, attr, self.fields[name])
        if "n_steps" not in given:
            self.n_steps = self.fields["n_steps"] = max(n_t - 1, 0)
        # Anything else with a dot is a reduction (quantity.reducer) of a hand-made dict.
        for name in [n for n in arrays if "." in n]:
            reductions[name] = arrays.pop(name)
        self.reductions: Dict[str, np.ndarray] = {str(k): _vector(v) for k, v in reductions.items()}
        for name in self.reductions:
            d, u = dims_in.get(name), units_in.get(name)
            if d is None or u is None:  # a hand-made dict or an old file: from the reduced array
                base = name.rpartition(".")[0]
                d = ("dof",) if vehicle_key(base) else self.dims.get(base, ("",))[1:] if d is None else d
                u = ("s" if name.endswith(".peak_time") else self.units.get(base, "")) if u is None else u
            self.dims[name], self.units[name] = d if type(d) is tuple else tuple(d), u
        # The core's units and dims of the per-vehicle arrays too.
        self.units = {**units_in, **self.units}
        self.dims = {**{k: v if type(v) is tuple else tuple(v) for k, v in dims_in.items()}, **self.dims}
        #: anything else the core returned (kept, not exported)
        self.extra: Dict[str, Any] = arrays
        #: the run's Simulation when ``vb.simulate`` / ``Model.run`` made this result (not
        #: exported; animation and drive-by read the vehicles' geometry and the road from it)
        self.simulation = None

    # --- construction ---------------------------------------------------------------------------

    @classmethod
    def from_dict(cls, d: Dict[str, Any], deck_length: Optional[float] = None) -> "Result":
        """From the core's table of named arrays (``_core.simulate``): ``{name: array,
        "_units": {name: unit}, "_dims": {name: dims}}``; per-vehicle arrays are named
        ``vehicles[i].quantity``, reductions ``quantity.reducer``. (A dict without ``_dims``,
        as earlier versions returned, is read with the arrays of
        ``vbikit.result_schema.KNOWN_FIELDS``.)"""
        d = dict(d)
        units = d.pop("_units", None) or {}
        dims = d.pop("_dims", None) or {}
        time = np.asarray(d.pop("time"), dtype=float).reshape(-1)
        vehicles = []
        for v in d.pop("vehicles", None) or []:  # the nested layout of earlier versions
            vehicles.append(VehicleResponse(str(v["name"]), [str(x) for x in v["dof_names"]],
                                            *(_matrix(v[k], time.shape[0]) for k in VEHICLE_HISTORIES)))
        i = 0
        while f"vehicles[{i}].name" in d:
            key = f"vehicles[{i}]."
            name, dofs = str(d.pop(key + "name")), [str(s) for s in d.pop(key + "dof_names")]
            hist = [_matrix(d.pop(key + k), time.shape[0]) for k in VEHICLE_HISTORIES]
            more = {k[len(key):]: np.asarray(d.pop(k)) for k in [k for k in d if k.startswith(key)]
                    if "." not in k[len(key):]}  # further per-vehicle arrays, not their reductions
            vehicles.append(VehicleResponse(name, dofs, *hist, arrays=more))
            i += 1
        if deck_length is None:
            node_x = np.asarray(d["node_x"] if d.get("node_x") is not None else [], dtype=float).reshape(-1)
            deck_length = float(node_x[-1]) if node_x.size else float("nan")
        d.pop("deck_length", None)
        if dims:  # the core's table: one pass over a plan cached by its names (result_table.py)
            result = cls.__new__(cls)
            if result_table.from_core_table(result, time, vehicles, deck_length, d, units, dims, _not_attributes()):
                return result
        return cls(time, vehicles, deck_length, units=units, dims=dims, **d)

    # --- convenience ------------------------------------------------------------------------------

    @property
    def n_wheels(self) -> int:
        return self.static_wheel_load.size if self.static_wheel_load.size else self.contact_force.shape[1]

    def _midspan_column(self) -> int:
        x = self.output_positions
        if x.size == 0:
            raise ValueError("this result has no bridge output positions")
        if np.isfinite(self.deck_length):
            return int(np.argmin(np.abs(x - self.deck_length / 2)))
        if x.size == 1:
            return 0
        raise ValueError("deck length unknown: cannot tell which output position is midspan")

    @property
    def midspan_displacement(self) -> np.ndarray:
        """Displacement history [m] at the output position nearest L/2."""
        return self.displacement[:, self._midspan_column()]

    @property
    def midspan_static_displacement(self) -> np.ndarray:
        """Quasi-static counterpart [m] of ``midspan_displacement``."""
        return self.static_displacement[:, self._midspan_column()]

    @property
    def midspan_daf(self) -> float:
        """Dynamic amplification of the midspan displacement: max|dynamic| / max|static|."""
        k = self._midspan_column()
        if self.daf_displacement.size > k:
            return float(self.daf_displacement[k])
        s = np.max(np.abs(self.static_displacement[:, k]))
        return float(np.max(np.abs(self.displacement[:, k])) / s) if s > 0 else float("nan")

    def position_column(self, x: float) -> int:
        """The column of the output position nearest ``x`` [m]."""
        if self.output_positions.size == 0:
            raise ValueError("this result has no bridge output positions")
        return int(np.argmin(np.abs(self.output_positions - float(x))))

    def daf_note(self, k: int) -> str:
        """The DAF of output column ``k`` as text, or why there is none."""
        daf = float(self.daf_displacement[k]) if self.daf_displacement.size > k else float("nan")
        if np.isfinite(daf):
            return f"{daf:.3f}"
        return "n/a (the quasi-static response is zero there: a support or a point the loads never bend)"

    def deck_lines(self) -> List[str]:
        """One line per output position (peak |w|, its quasi-static counterpart, DAF) and
        the deck's overall peak with where and when it occurred."""
        lines = []
        if not self.output_positions.size:
            return lines
        for k, x in enumerate(self.output_positions):
            dyn, sta = self.peak_abs("displacement", k), self.peak_abs("static_displacement", k)
            lines.append(f"deck at x = {x:g} m: peak |displacement| {dyn * 1e3:.3f} mm "
                         f"(static {sta * 1e3:.3f} mm), DAF {self.daf_note(k)}")
        if np.isfinite(self.deck_peak_displacement):
            lines.append(f"deck peak: {abs(self.deck_peak_displacement) * 1e3:.3f} mm at x = {self.deck_peak_x:g} m, "
                         f"t = {self.deck_peak_time:.4g} s")
        return lines

    def peak_abs(self, quantity: str, k: int) -> float:
        """Largest |value| over the run of ``quantity`` (``displacement``, ``bending_moment``,
        ``static_displacement``, ...) at output column ``k``, from the history or, without
        one, from the run's reductions (NaN if neither has it)."""
        h = getattr(self, quantity, None)
        if h is not None and h.size:
            return float(np.max(np.abs(h[:, k])))
        r = self.reductions.get(f"{quantity}.peak")
        return float(abs(r[k])) if r is not None and r.size > k else float("nan")

    @property
    def peak_contact_force(self) -> np.ndarray:
        """Maximum contact force of each wheel over the run [N]."""
        if not self.contact_force.size and "contact_force.max" in self.reductions:
            return self.reductions["contact_force.max"]
        return self.contact_force.max(axis=0) if self.contact_force.size else np.zeros(self.n_wheels)

    @property
    def min_contact_force(self) -> np.ndarray:
        """Minimum contact force of each wheel [N] (negative: the wheel lost contact)."""
        if not self.contact_force.size and "contact_force.min" in self.reductions:
            return self.reductions["contact_force.min"]
        return self.contact_force.min(axis=0) if self.contact_force.size else np.zeros(self.n_wheels)

    @property
    def wheel_labels(self) -> List[str]:
        """A label per wheel: "front" / "rear" for a half car, "front left" ... for a full car,
        "axle k" for a truck, "wheel k" otherwise (k from 1, front to rear); prefixed with
        "vehicle i: " when the run has several vehicles."""
        n = self.n_wheels
        owner = self.wheel_vehicle if self.wheel_vehicle.size == n else np.zeros(n, dtype=int)
        labels = []
        for j in range(n):
            i = int(owner[j])
            k = int(np.sum(owner[:j] == i))
            n_i = int(np.sum(owner == i))
            name = self.vehicles[i].name if i < len(self.vehicles) else ""
            known = WHEEL_LABELS.get(name)
            if known is not None and len(known) == n_i:
                label = known[k]
            elif n_i == 1:
                label = name.replace("_", " ") if name else "wheel"
            else:
                label = f"{'axle' if name in ('rigid_truck', 'flexible_truck') else 'wheel'} {k + 1}"
            labels.append(f"vehicle {i}: {label}" if len(self.vehicles) > 1 else label)
        return labels

    def summary_record(self) -> Dict[str, Any]:
        """The run's peaks as one flat record (a row of ``vbikit batch``'s summary.csv; keys
        carry units): steps, peak and minimum contact force over all wheels [N], per-wheel peaks
        [N] (";"-separated, front to rear), whether any wheel lost contact, and at the output
        position nearest midspan its x [m], peak |displacement| [m], peak |static displacement|
        [m] and the DAF (empty without a bridge)."""
        peak, low = self.peak_contact_force, self.min_contact_force
        rec: Dict[str, Any] = {
            "n_steps": self.n_steps,
            "peak_contact_force [N]": float(np.max(peak)) if peak.size else "",
            "min_contact_force [N]": float(np.min(low)) if low.size else "",
            "peak_contact_force_per_wheel [N]": ";".join(f"{p:.6g}" for p in peak),
            "contact_lost": bool(self.contact_lost.any()) if self.contact_lost.size else False,
            "midspan_x [m]": "", "peak_midspan_displacement [m]": "", "peak_midspan_static_displacement [m]": "",
            "midspan_daf": "",
        }
        if self.output_positions.size and (self.displacement.size or "displacement.peak" in self.reductions):
            k = self._midspan_column()
            rec["midspan_x [m]"] = float(self.output_positions[k])
            rec["peak_midspan_displacement [m]"] = self.peak_abs("displacement", k)
            sta = self.peak_abs("static_displacement", k)
            rec["peak_midspan_static_displacement [m]"] = sta if np.isfinite(sta) else ""
            rec["midspan_daf"] = self.midspan_daf
        return rec

    def summary(self) -> str:
        """A short text report: run length, contact forces per wheel, the deck response at
        every output position (by default the middle of every span) and the deck's peak."""
        n_t = self.time.shape[0]
        lines = [f"{self.n_steps} time steps ({n_t} recorded), t = {self.time[0]:g} .. {self.time[-1]:g} s" if n_t
                 else f"{self.n_steps} time steps (histories not kept: reductions only)"]
        for i, v in enumerate(self.vehicles):
            lines.append(f"vehicle {i} ({v.name}): DOFs {', '.join(v.dof_names) or '-'}")
        peak, low = self.peak_contact_force, self.min_contact_force
        labels = self.wheel_labels
        for j in range(self.n_wheels):
            w = self.static_wheel_load[j] if self.static_wheel_load.size > j else float("nan")
            line = f"wheel {j} ({labels[j]}): static {w / 1e3:.2f} kN, contact force {low[j] / 1e3:.2f} .. {peak[j] / 1e3:.2f} kN"
            if self.contact_lost.size > j and self.contact_lost[j]:
                line += f", CONTACT LOST at t = {self.first_loss_time[j]:.4g} s"
            lines.append(line)
        lines += self.deck_lines()
        return "\n".join(lines)

    def __repr__(self) -> str:
        return (f"<vbikit.Result: {self.time.shape[0]} steps, {self.n_wheels} wheel(s), "
                f"{self.output_positions.size} output position(s), {len(self.vehicles)} vehicle(s)>")

    def plot_receivers(self, path: Optional[PathLike] = None, receivers: Optional[Sequence[int]] = None,
                       component: str = "z"):
        """The free field at the receivers beside a track against time (displacement,
        velocity, acceleration; ``component`` "z", or "x" / "y" when recorded); see
        :func:`vbikit.plot_receivers`."""
        from .track import plot_receivers
        return plot_receivers(self, path, receivers=receivers, component=component)

    def plot_particle_velocity(self, path: Optional[PathLike] = None, receivers: Optional[Sequence[int]] = None):
        """Particle-velocity trajectories at the receivers (v_x-v_z and v_y-v_z planes); see
        :func:`vbikit.receiver_field.plot_particle_velocity`."""
        from .receiver_field import plot_particle_velocity
        return plot_particle_velocity(self, path, receivers=receivers)

    def receiver_vibration(self, receiver: int = 0, components: Optional[Sequence[str]] = None):
        """Spectra, one-third-octave levels and running RMS of one receiver's velocity per
        component; see :func:`vbikit.receiver_field.receiver_vibration`."""
        from .receiver_field import receiver_vibration
        return receiver_vibration(self, receiver, components)

    def plot(self, path: Optional[PathLike] = None, positions: Optional[Sequence[float]] = None):
        """Against time: the profile under the wheels (omitted on a smooth road), the vehicle
        DOFs (omitted without any), the contact forces per wheel and the deck displacement
        (with its static counterpart) at ``positions`` [m] (the recorded positions nearest
        them; default: every recorded position). Saved to ``path`` (Agg backend, no display
        needed) when given; returns the Figure."""
        from .plotting import plot_result
        return plot_result(self, path, positions=positions)

    def deck_shape(self, x, rows=None) -> np.ndarray:
        """The deck's displacement w [m] at points ``x`` [m] (on the deck) at the nodal
        recording times ``nodal_time[rows]`` (default: all), ``len(rows) x len(x)``: each
        element's cubic Hermite shape from the nodal w and dw/dx, evaluated by the core's
        shape functions (the FE solution itself between the nodes; see ``vbikit.animation``).
        Needs the nodal histories (``Outputs(all_nodes=True)``)."""
        from .solve import _core
        if self.nodal_displacement.size == 0:
            raise ValueError("this result has no nodal histories: run with Outputs(all_nodes=True)")
        if self.nodal_rotation.shape != self.nodal_displacement.shape:
            raise ValueError("this result has no nodal rotations (recorded with Outputs(all_nodes=True) since "
                             "the deck's shape between the nodes was added)")
        w, th = self.nodal_displacement, self.nodal_rotation
        if rows is not None:
            rows = np.asarray(rows, dtype=int).reshape(-1)
            w, th = w[rows], th[rows]
        xs = np.ascontiguousarray(np.asarray(x, dtype=float).reshape(-1))
        return np.asarray(_core().deck_shape(np.ascontiguousarray(self.node_x, dtype=float), np.ascontiguousarray(w),
                                             np.ascontiguousarray(th), xs), dtype=float)

    def animate(self, path: PathLike, fps: float = 20.0, time_window: Optional[Sequence[float]] = None,
                exaggeration: Optional[float] = None, playback: float = 1.0, simulation=None, dpi: int = 80) -> str:
        """Write an animation of the crossing to ``path`` (MP4 through ffmpeg when installed,
        else an animated GIF through Pillow): the deck's deflected shape, the road, each
        vehicle with its springs, the contact forces, time and speed; vertical motions
        magnified by ``exaggeration`` (default: automatic, written on the frame). ``fps``
        frames per second, ``playback`` run seconds per second of video, ``time_window``
        (t0, t1) [s]. Needs the nodal histories when there is a bridge
        (``Outputs(all_nodes=True, every=k)``). Returns the path written; see
        ``vbikit.animation``."""
        from .animation import animate
        return animate(self, path, fps=fps, time_window=time_window, exaggeration=exaggeration, playback=playback,
                       simulation=simulation, dpi=dpi)
    # --- files -------------------------------------------------------------------------------------

    def _arrays(self) -> Dict[str, np.ndarray]:
        return result_files.npz_arrays(self)

    def to_npz(self, path: Union[PathLike, io.IOBase]) -> None:
        """Save every array to a ``.npz`` file (``from_npz`` reads it back), each described in
        ``field_names``, ``field_units`` and ``field_dims``."""
        if isinstance(path, (str, os.PathLike)):
            with open(os.fspath(path), "wb") as f:
                np.savez(f, **self._arrays())
        else:
            np.savez(path, **self._arrays())

    @classmethod
    def from_npz(cls, path: Union[PathLike, io.IOBase]) -> "Result":
        """Read a file of :meth:`to_npz` (of this or an earlier version)."""
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
        time, meta, deck_length, kwargs = result_files.read_npz(data)
        vehicles = [VehicleResponse(m["name"], m["dof_names"], *(m[k] for k in VEHICLE_HISTORIES), arrays=m["arrays"])
                    for m in meta]
        return cls(time, vehicles, deck_length, **kwargs)

    def csv_columns(self) -> List[str]:
        """The CSV column headers (name [unit])."""
        return result_files.csv_blocks(self)[0]

    def to_csv(self, path: PathLike) -> None:
        """One row per time step: time, per-wheel histories, deck histories at the output
        positions, vehicle DOF histories, energy, then any further per-time array of the core;
        headers carry units. (Nodal histories, on their own decimated time axis, are in the npz
        / xarray exports only, and so are receivers recorded on their own time axis,
        ``Track(receiver_every > 1)``.)"""
        cols, blocks = result_files.csv_blocks(self)
        np.savetxt(os.fspath(path), np.hstack(blocks), delimiter=",", header=",".join(cols), comments="", fmt="%.10g")

    def to_xarray(self):
        """An ``xarray.Dataset``: every array on the core's dimensions (time, wheel, position,
        node, nodal_time, receiver, ..., one DOF dim per vehicle) with its unit, reductions
        included. Needs xarray (``pip install xarray``)."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError("Result.to_xarray needs xarray: pip install xarray (or vbikit[xarray])") from None
        return result_files.xarray_dataset(self, xr)


Result.__doc__ = (Result.__doc__ or "") + doc_table() + "\n"
