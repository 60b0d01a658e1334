"""What a parameter study varies and what it measures: the named derived parameters and the
quantities of :func:`vbikit.sweep`.

A sweep axis is either a dotted field path of the case (``vehicles[0].speed``,
``bridge.beam.torsional_stiffness``, ``profiles[0].s_omega0``: set through
:func:`vbikit.batch_plan.apply_overrides`, the one home of the override logic) or a *derived
parameter*: a name for a value that is not one field, mapped to field overrides by a small
function. The built-in ones (``DERIVED``):

- ``span`` L [m]: the deck's node coordinates scaled to the new length (same element count;
  supports stay on their nodes, so a single span stays simply supported), the output
  positions scaled with them (midspan stays midspan), and every profile that has a
  ``length`` lengthened by the change so it still covers the crossing.
- ``gj_ei_ratio`` GJ/EI [-]: the torsional stiffness of each element set to the ratio times
  its flexural rigidity (the beam must have torsion: ``polar_mass_per_length``).
- ``eccentricity`` e [m]: every vehicle's ``lateral_position`` and the outputs'
  ``lateral_positions`` (the response is read on the vehicle's path, where the twist adds
  e phi to the deflection; on the centre line a twist does not show).
- ``vehicle_mass`` [kg]: the body mass of ``vehicles[0]``: a flexible truck's
  ``mass_per_length`` = M / length, else the vehicle's ``sprung_mass``, ``body_mass`` or
  ``mass`` field, whichever it has.
- ``vehicle_flexural_rigidity`` EI [N m^2]: ``vehicles[0].vehicle.flexural_rigidity``
  (an alias, so the studies read as the paper's figures).

Your own: ``Derived("name", "unit", lambda value, case: {"dotted.path": ...}, "doc")`` as a
grid key (``case`` is the base case as its JSON/TOML dict, read only).

Quantities (``QUANTITIES``): per run, from its :class:`vbikit.Result` (``midspan_daf``,
``peak_midspan_displacement`` ...), and per grid point over the Monte Carlo samples, from
the core's ensemble statistics (``ensemble_daf``: the paper's eqs 46-47, ``(Y_static +
max_t |mu + sigma|) / Y_static``; ``peak_mean_midspan_displacement``: max_t |mu|;
``peak_std_midspan_displacement``: max_t sigma). Midspan is the output position nearest L/2
(the first such, when a girder line and a kerb both sit at midspan).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Dict, Mapping

import numpy as np

from .errors import ConfigError

__all__ = ["Derived", "DERIVED", "Quantity", "QUANTITIES", "parameter_units"]


@dataclass(frozen=True)
class Derived:
    """A named sweep parameter that is not a single field: ``overrides(value, case)`` returns
    ``{dotted path: value}`` for the base case dict ``case``. ``units`` label the axis."""
    name: str
    units: str
    overrides: Callable[[Any, Mapping[str, Any]], Dict[str, Any]]
    doc: str = ""


def _number(name: str, value: Any, positive: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ConfigError(name, value, "must be a number")
    v = float(value)
    if not np.isfinite(v) or (positive and v <= 0):
        raise ConfigError(name, value, "must be finite and > 0")
    return v


def _beam(case: Mapping[str, Any], name: str, value: Any) -> Mapping[str, Any]:
    beam = (case.get("bridge") or {}).get("beam")
    if not isinstance(beam, Mapping):
        raise ConfigError(name, value, "needs a case with a bridge beam")
    return beam


def _span(value: Any, case: Mapping[str, Any]) -> Dict[str, Any]:
    L = _number("span", value)
    beam = _beam(case, "span", value)
    x = np.asarray(beam["node_x"], dtype=float)
    supports = beam.get("supports", [])
    if len(supports) != 2:
        raise ConfigError("span", value, f"scales a single-span beam (two supports); this beam has {len(supports)} "
                          "(sweep bridge.beam.node_x instead)")
    L0 = float(x[-1])
    out: Dict[str, Any] = {"bridge.beam.node_x": (x * (L / L0)).tolist()}
    outputs = case.get("outputs") or {}
    if outputs.get("positions") is not None:
        out["outputs.positions"] = [float(p) * (L / L0) for p in outputs["positions"]]
    for k, p in enumerate(case.get("profiles") or []):
        if isinstance(p, Mapping) and isinstance(p.get("length"), (int, float)):
            out[f"profiles[{k}].length"] = float(p["length"]) + (L - L0)
    return out


def _gj_ei(value: Any, case: Mapping[str, Any]) -> Dict[str, Any]:
    r = _number("gj_ei_ratio", value)
    beam = _beam(case, "gj_ei_ratio", value)
    if beam.get("polar_mass_per_length") is None:
        raise ConfigError("gj_ei_ratio", value, "needs a beam with torsion (bridge.beam.polar_mass_per_length)")
    ei = np.atleast_1d(np.asarray(beam["flexural_rigidity"], dtype=float))
    return {"bridge.beam.torsional_stiffness": (r * ei).tolist()}


def _vehicle(case: Mapping[str, Any], name: str, value: Any) -> Mapping[str, Any]:
    runs = case.get("vehicles") or []
    if not runs or not isinstance(runs[0], Mapping) or not isinstance(runs[0].get("vehicle"), Mapping):
        raise ConfigError(name, value, "needs a case with vehicles[0].vehicle")
    return runs[0]["vehicle"]


def _vehicle_mass(value: Any, case: Mapping[str, Any]) -> Dict[str, Any]:
    m = _number("vehicle_mass", value)
    v = _vehicle(case, "vehicle_mass", value)
    if v.get("type") == "flexible_truck":
        return {"vehicles[0].vehicle.mass_per_length": m / float(v["length"])}
    for key in ("sprung_mass", "body_mass", "mass"):
        if key in v:
            return {f"vehicles[0].vehicle.{key}": m}
    raise ConfigError("vehicle_mass", value, f"vehicles[0].vehicle ({v.get('type')}) has no body mass field "
                      "(sweep its field by its dotted path)")


def _eccentricity(value: Any, case: Mapping[str, Any]) -> Dict[str, Any]:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) or not np.isfinite(value):
        raise ConfigError("eccentricity", value, "must be a finite number [m]")
    runs = case.get("vehicles") or []
    if not runs:
        raise ConfigError("eccentricity", value, "needs a case with vehicles")
    out: Dict[str, Any] = {f"vehicles[{i}].lateral_position": float(value) for i in range(len(runs))}
    pos = (case.get("outputs") or {}).get("positions")
    n = 1 if pos is None else len(pos)
    out["outputs.lateral_positions"] = [float(value)] * n
    return out


def _vehicle_ei(value: Any, case: Mapping[str, Any]) -> Dict[str, Any]:
    _vehicle(case, "vehicle_flexural_rigidity", value)
    return {"vehicles[0].vehicle.flexural_rigidity": value}


DERIVED: Dict[str, Derived] = {d.name: d for d in (
    Derived("span", "m", _span, "deck length L: node coordinates and output positions scaled, profiles lengthened"),
    Derived("gj_ei_ratio", "1", _gj_ei, "GJ/EI of the bridge beam: torsional_stiffness = ratio x flexural_rigidity"),
    Derived("eccentricity", "m", _eccentricity, "lateral offset e of every vehicle's path, the outputs on that path"),
    Derived("vehicle_mass", "kg", _vehicle_mass, "body mass of vehicles[0]"),
    Derived("vehicle_flexural_rigidity", "N m^2", _vehicle_ei, "body EI of vehicles[0] (a flexible truck)"),
)}

# Units of the fields a study sweeps most, by their last name (the axis labels).
_FIELD_UNITS = {"speed": "m/s", "value": "m/s", "lateral_position": "m", "flexural_rigidity": "N m^2",
                "torsional_stiffness": "N m^2", "mass_per_length": "kg/m", "polar_mass_per_length": "kg m^2/m",
                "sprung_mass": "kg", "mass": "kg", "s_omega0": "m^3", "gd_n0": "m^3", "length": "m",
                "time_step": "s", "n_modes": "1", "torsion_modes": "1", "bending_modes": "1",
                "body_damping_ratio": "1", "h0": "m", "approach_length": "m"}


def parameter_units(key: Any) -> str:
    """The units of a sweep axis: a Derived's own, else by the field's last name ('' unknown)."""
    if isinstance(key, Derived):
        return key.units
    if key in DERIVED:
        return DERIVED[key].units
    last = str(key).rsplit(".", 1)[-1].split("[", 1)[0]
    return _FIELD_UNITS.get(last, "")


# --- quantities --------------------------------------------------------------------------------

@dataclass(frozen=True)
class Quantity:
    """What a sweep measures. ``per_run``: ``fn(result)`` -> float of one run; otherwise
    ``fn(statistics, column)`` -> float of a grid point's ensemble (needs samples), with
    ``column`` the midspan output column."""
    name: str
    units: str
    fn: Callable[..., float]
    per_run: bool = True
    doc: str = ""


def _peak(name: str) -> Callable[[Any], float]:
    def fn(res) -> float:
        h = getattr(res, name)
        return float(np.max(np.abs(h[:, res._midspan_column()]))) if h.size else float("nan")
    return fn


def _peak_contact(res) -> float:
    return float(np.max(res.peak_contact_force)) if res.contact_force.size else float("nan")


def _ens_daf(st, col: int) -> float:
    return float(st.daf[col])


def _ens_peak(kind: str) -> Callable[[Any, int], float]:
    def fn(st, col: int) -> float:
        a = (st.mean if kind == "mean" else st.std)("displacement")
        return float(np.max(np.abs(a[:, col]))) if a.size else float("nan")
    return fn


QUANTITIES: Dict[str, Quantity] = {q.name: q for q in (
    Quantity("midspan_daf", "1", lambda r: float(r.midspan_daf), doc="max|w| / max|w_static| at midspan (one run)"),
    Quantity("peak_midspan_displacement", "m", _peak("displacement"), doc="max_t |w| at midspan"),
    Quantity("peak_midspan_velocity", "m/s", _peak("velocity"), doc="max_t |dw/dt| at midspan"),
    Quantity("peak_midspan_acceleration", "m/s^2", _peak("acceleration"), doc="max_t |d2w/dt2| at midspan"),
    Quantity("peak_midspan_bending_moment", "N m", _peak("bending_moment"), doc="max_t |EI w''| at midspan"),
    Quantity("peak_midspan_static_displacement", "m", _peak("static_displacement"),
             doc="max_t |w_static| at midspan (the loads' most adverse position)"),
    Quantity("peak_midspan_twist", "rad", _peak("twist"), doc="max_t |phi| at midspan (beams with torsion)"),
    Quantity("peak_contact_force", "N", _peak_contact, doc="largest contact force of any wheel"),
    Quantity("ensemble_daf", "1", _ens_daf, per_run=False,
             doc="(Y_static + max_t |mu + sigma|) / Y_static at midspan over the samples"),
    Quantity("peak_mean_midspan_displacement", "m", _ens_peak("mean"), per_run=False,
             doc="max_t |mean over samples of w| at midspan"),
    Quantity("peak_std_midspan_displacement", "m", _ens_peak("std"), per_run=False,
             doc="max_t of the standard deviation over samples of w at midspan"),
)}
