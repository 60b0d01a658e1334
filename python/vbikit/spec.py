"""The one mapping between the Python configuration objects and the JSON the Rust core
accepts (``SimulationSpec`` and friends, serde enums tagged by ``"type"`` in snake_case).

``to_spec(obj)`` gives the JSON-ready dict of any configuration object, ``to_json(sim)`` the
string handed to ``_core.simulate``. ``from_spec(d)`` builds a Simulation back from such a
dict (it is also the reader of TOML cases, see :mod:`vbikit.case`), naming the dotted field
path of any invalid value. The field names of the Python classes are those of the Rust
structs; the ``type`` tags are in the tables below: adjust them here if the Rust names move.

Conveniences accepted by ``from_spec`` (TOML cases) beyond the core's JSON:
- ``speed = 10.0`` for ``{type = "constant", value = 10.0}``;
- a beam given as ``spans``, ``elements_per_span``, scalar ``flexural_rigidity`` and
  ``mass_per_length`` (``Beam.uniform``; ``supports`` then optional, default pinned at the
  span ends);
- a sampled profile given as ``file`` (one column with ``spacing``, default 0.2 m, or two
  columns x, r), relative to ``base_dir``;
- the road profiles of :mod:`vbikit.roads` under their core tags (``iso8608``,
  ``rail_irregularity``, ``deck_roughness`` (its former tag is still read), ``filtered_white_noise``, ``wheel``,
  ``contact_patch``, ``dipped_joint``) with the core's field names (``class``, not ``class_``;
  a nested ``profile`` table for ``wheel`` and ``contact_patch``; ``track`` and ``flats`` as
  tables);
- a built-in flexible truck by name, ``{type = "flexible_truck", builtin = "tata_3516c"}``, any
  of its fields given beside it replacing the built-in's;
- ``solver = "semi_analytical"`` for ``{type = "semi_analytical"}``;
- a rail wagon as ``{type = "rail_wagon", preset = "tram_105na"}`` (a built-in by name; any
  other field overrides it);
- ``[[trains]]`` tables (the fields of ``vbikit.Train``, its wagons as ``[[trains.wagons]]``
  with ``offset`` and a ``wagon`` table), read as their wagons' vehicle runs after
  ``[[vehicles]]`` (written back as vehicle runs);
- keys ``name`` and ``description`` at the top level are ignored.
"""

from __future__ import annotations

import dataclasses
import json
import os
from typing import Any, Dict, Optional

import numpy as np

from . import _checks as ck
from .errors import ConfigError
from .profiles import Bump, Ramp, Sampled, Smooth, Step, Sum, load_profile
from .roads import ROAD_TAGS, road_fields
from .simulation import CentralDifference, Newmark, Outputs, SemiAnalytical, Simulation, SpeedHistory, Torsion, VehicleRun
from .structure import (FE, Beam, Bridge, Fixed, Modal, Pinned, Rayleigh, RayleighCoefficients,
                        RotationalSpring, VerticalSpring)
from .vehicles import (FlexibleTruck, FullCar, GenericVehicle, HalfCar, MovingForce, MovingMass, QuarterCar1Dof,
                       QuarterCar2Dof, RigidTruck, Wheel)
from .rail import Wagon
from .train import Train

__all__ = ["to_spec", "to_json", "from_spec", "VEHICLE_TAGS", "PROFILE_TAGS", "SUPPORT_TAGS"]

VEHICLE_TAGS = {
    GenericVehicle: "generic", MovingForce: "moving_force", MovingMass: "moving_mass",
    QuarterCar1Dof: "quarter_car_1", QuarterCar2Dof: "quarter_car_2", HalfCar: "half_car",
    FullCar: "full_car", RigidTruck: "rigid_truck", FlexibleTruck: "flexible_truck", Wagon: "rail_wagon",
}
PROFILE_TAGS = {Smooth: "smooth", Sampled: "sampled", Ramp: "ramp", Step: "step", Bump: "bump", Sum: "sum"}
SUPPORT_TAGS = {Pinned: "pinned", Fixed: "fixed", VerticalSpring: "vertical_spring", RotationalSpring: "rotational_spring"}
DAMPING_TAGS = {Rayleigh: "rayleigh", RayleighCoefficients: "rayleigh_coefficients"}
FORM_TAGS = {FE: "fe", Modal: "modal"}
SCHEME_TAGS = {Newmark: "newmark", CentralDifference: "central_difference"}


# --- Python -> JSON ---------------------------------------------------------------------------

def _plain(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    if isinstance(v, (tuple, list)):
        return [_plain(x) for x in v]
    if dataclasses.is_dataclass(v):
        return to_spec(v)
    return v


def _fields(obj: Any, skip_none: bool = True) -> Dict[str, Any]:
    out = {}
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if v is None and skip_none:
            continue
        out[f.name] = _plain(v)
    return out


def _tagged(tag: str, obj: Any) -> Dict[str, Any]:
    return {"type": tag, **_fields(obj)}


def to_spec(obj: Any) -> Any:
    """The core's JSON (as plain dicts and lists) for any configuration object."""
    t = type(obj)
    if t in ROAD_TAGS:
        return {"type": ROAD_TAGS[t], **road_fields(obj)}
    if t in VEHICLE_TAGS:
        return _tagged(VEHICLE_TAGS[t], obj)
    if t in PROFILE_TAGS:
        return _tagged(PROFILE_TAGS[t], obj)
    if t in SUPPORT_TAGS:
        return {"node": obj.node, **_tagged(SUPPORT_TAGS[t], obj)}
    if t in DAMPING_TAGS:
        return _tagged(DAMPING_TAGS[t], obj)
    if t is Modal and obj.torsion_modes is not None:
        return {"type": "bending_torsion_modal", "bending_modes": obj.n_modes, "torsion_modes": obj.torsion_modes}
    if t in FORM_TAGS:
        return _tagged(FORM_TAGS[t], obj)
    if t in SCHEME_TAGS:
        return _tagged(SCHEME_TAGS[t], obj)
    if t is Wheel:
        return _fields(obj, skip_none=False)
    if t is Beam:
        d = _fields(obj)
        d["damping"] = {"type": "none"} if obj.damping is None else to_spec(obj.damping)
        return d
    if t is Bridge:
        d = {"beam": to_spec(obj.beam), "form": to_spec(obj.form)}
        if not obj.convective_terms:  # the core's default is on: absent keeps the JSON as before
            d["convective_terms"] = False
        if obj.structure_step != "auto":  # likewise the default
            d["structure_step"] = obj.structure_step
        return d
    if t is SpeedHistory:
        return {"type": "history", "time": obj.time.tolist(), "speed": obj.speed.tolist()}
    if t is VehicleRun:
        speed = to_spec(obj.speed) if isinstance(obj.speed, SpeedHistory) else {"type": "constant", "value": obj.speed}
        return {"vehicle": to_spec(obj.vehicle), "speed": speed, "entry_time": obj.entry_time,
                "direction": obj.direction, "approach_length": obj.approach_length,
                "lateral_position": obj.lateral_position,
                "wheel_profiles": None if obj.wheel_profiles is None else list(obj.wheel_profiles)}
    if t is Outputs:
        d = _fields(obj, skip_none=False)
        if d["lateral_positions"] is None:  # absent keeps the JSON as before
            del d["lateral_positions"]
        for k in ("vehicles", "reductions"):
            if d[k] == "all":  # the default: absent keeps the JSON as before
                del d[k]
        return d
    if t is Simulation:
        return {
            "bridge": None if obj.bridge is None else to_spec(obj.bridge),
            "profiles": [to_spec(p) for p in obj.profiles],
            "vehicles": [to_spec(r) for r in obj.vehicles],
            "scheme": to_spec(obj.scheme),
            "time_step": obj.time_step,
            "duration": obj.duration,
            "outputs": to_spec(obj.outputs),
            "memory_limit": obj.memory_limit,
            "solver": _solver_spec(obj.solver),
            "track": None if obj.track is None else obj.track.to_spec(),
        }
    raise TypeError(f"no JSON mapping for {t.__name__}")


def _solver_spec(solver: Any) -> Dict[str, Any]:
    if isinstance(solver, SemiAnalytical):
        return {"type": "semi_analytical",
                "torsion": None if solver.torsion is None else _fields(solver.torsion),
                "roughness_integrals": solver.roughness_integrals}
    return {"type": "newmark"}


def _solver(v: Any, path: str) -> Any:
    """``solver = "semi_analytical"`` or a table ``{type = "semi_analytical", torsion = {..}}``."""
    if isinstance(v, str):
        return v
    d = _table(v, path)
    tag = d.get("type")
    if tag == "newmark":
        return "newmark"
    if tag != "semi_analytical":
        raise ConfigError(f"{path}.type", tag, "must be one of: newmark, semi_analytical")
    kw = _kwargs(SemiAnalytical, d, path)
    if kw.get("torsion") is not None:
        kw["torsion"] = _build(Torsion, f"{path}.torsion", **_kwargs(Torsion, _table(kw["torsion"], f"{path}.torsion"), f"{path}.torsion"))
    return _build(SemiAnalytical, path, **kw)


def _non_finite(v: Any, path: str):
    """The (path, value) of the first NaN or infinity in a spec dict, or None."""
    if isinstance(v, float):
        return None if np.isfinite(v) else (path, v)
    if isinstance(v, dict):
        items = v.items()
        return next((hit for k, x in items if (hit := _non_finite(x, f"{path}.{k}" if path else str(k)))), None)
    if isinstance(v, (list, tuple)):
        return next((hit for i, x in enumerate(v) if (hit := _non_finite(x, f"{path}[{i}]"))), None)
    return None


# A Simulation keeps its JSON once made (``to_json`` is part of every ``vb.simulate`` call):
# only when everything in it is immutable (frozen dataclasses, tuples, read-only arrays,
# numbers and strings), so the string can never go stale. A tree holding a list or a dict
# (a track's rail given as a dict, say) is serialised on every call, as before.
_JSON_CACHE = "_vbikit_json"


def to_json(obj: Any, indent: Optional[int] = None) -> str:
    """The JSON string of ``to_spec(obj)``. JSON has no NaN or infinity: such a value (in a
    field whose rule is left to the core) is refused here, naming its field."""
    cacheable = indent is None and type(obj) is Simulation
    if cacheable:
        cached = obj.__dict__.get(_JSON_CACHE)
        if cached is not None:
            return cached
    d = to_spec(obj)
    try:
        text = json.dumps(d, allow_nan=False, indent=indent)
    except ValueError:
        hit = _non_finite(d, "")
        if hit is None:
            raise
        raise ConfigError(hit[0], hit[1], "must be finite") from None
    if cacheable and _immutable(obj):
        object.__setattr__(obj, _JSON_CACHE, text)
    return text


def _immutable(v: Any) -> bool:
    """Whether nothing reachable from ``v`` can change after construction."""
    if v is None or isinstance(v, (bool, int, float, str, np.generic)):
        return True
    if isinstance(v, np.ndarray):
        return not v.flags.writeable and v.dtype != object
    if type(v) in (tuple, frozenset):
        return all(_immutable(x) for x in v)
    if dataclasses.is_dataclass(v) and not isinstance(v, type) and v.__dataclass_params__.frozen:  # type: ignore[union-attr]
        return all(_immutable(getattr(v, f.name)) for f in dataclasses.fields(v))
    return False


# --- JSON / TOML -> Python ----------------------------------------------------------------------

def _table(d: Any, path: str) -> dict:
    if not isinstance(d, dict):
        raise ConfigError(path or "case", d, "must be a table (mapping)")
    return d


def _kwargs(cls, d: dict, path: str, skip=("type",), extra=()) -> dict:
    names = {f.name for f in dataclasses.fields(cls)}
    out = {}
    for k, v in d.items():
        if k in skip or k in extra:
            continue
        if k not in names:
            known = ", ".join(sorted(names | set(extra)))
            raise ConfigError(f"{path}.{k}" if path else k, v, f"unknown field of {cls.__name__} (known: {known})")
        out[k] = v
    return out


def _build(cls, path: str, **kw):
    with ck.at(path):
        try:
            return cls(**kw)
        except TypeError:  # a required field is missing
            missing = [f.name for f in dataclasses.fields(cls)
                       if f.name not in kw and f.default is dataclasses.MISSING
                       and f.default_factory is dataclasses.MISSING]  # type: ignore[misc]
            if missing:
                raise ConfigError(missing[0], None, f"required field of {cls.__name__} is missing") from None
            raise


# Former tags still read (with a DeprecationWarning), as the core's serde aliases.
TAG_ALIASES = {"seed001_deck": "deck_roughness"}


def _tag(d: dict, path: str, tags: dict, default: Optional[str] = None):
    by_name = {v: k for k, v in tags.items()}
    tag = d.get("type", default)
    if isinstance(tag, str) and tag in TAG_ALIASES:
        import warnings
        warnings.warn(f"{path}.type = {tag!r} is deprecated; write {TAG_ALIASES[tag]!r}", DeprecationWarning,
                      stacklevel=2)
        tag = TAG_ALIASES[tag]
    if not isinstance(tag, str) or tag not in by_name:
        raise ConfigError(f"{path}.type", tag, f"must be one of: {', '.join(by_name)}")
    return by_name[tag]


def _vehicle(d: Any, path: str):
    d = _table(d, path)
    cls = _tag(d, path, VEHICLE_TAGS)
    if cls is FlexibleTruck and "builtin" in d:
        # ``{type = "flexible_truck", builtin = "tata_3516c", n_modes = 3}``: a built-in by
        # name, with any of its fields replaced.
        d = dict(d)
        name = d.pop("builtin")
        if not isinstance(name, str):
            raise ConfigError(f"{path}.builtin", name, "must be the name of a built-in flexible truck")
        try:
            base = FlexibleTruck.builtin(name)
        except ConfigError as err:
            raise ConfigError(f"{path}.builtin", name, err.rule) from None
        kw = {f.name: getattr(base, f.name) for f in dataclasses.fields(FlexibleTruck)}
        kw.update(_kwargs(cls, d, path))
        return _build(cls, path, **kw)
    if cls is Wagon and "preset" in d:
        # A built-in wagon by name, any other field an override.
        kw = _kwargs(cls, d, path, extra=("preset",))
        with ck.at(path):
            return Wagon.preset(d["preset"], **kw)
    kw = _kwargs(cls, d, path)
    if cls is GenericVehicle and "wheels" in kw:
        wheels = kw["wheels"]
        if not isinstance(wheels, list):
            raise ConfigError(f"{path}.wheels", wheels, "must be a list of wheel tables")
        kw["wheels"] = tuple(
            _build(Wheel, f"{path}.wheels[{j}]", **_kwargs(Wheel, _table(w, f"{path}.wheels[{j}]"), f"{path}.wheels[{j}]"))
            for j, w in enumerate(wheels))
    return _build(cls, path, **kw)


ALL_PROFILE_TAGS = {**PROFILE_TAGS, **ROAD_TAGS}


def _road(cls, d: dict, path: str, base_dir: Optional[str]):
    """A road/rail/wheel profile (roads.py) from its table: ``class`` is the Python ``class_``,
    ``profile`` (wheel, contact patch) is a nested profile table, lists become tuples."""
    d = dict(d)
    if "class_" in d:
        raise ConfigError(f"{path}.class_", d["class_"], "write the field as class")
    if "class" in d:
        d["class_"] = d.pop("class")
    kw = _kwargs(cls, d, path)
    if "profile" in kw:
        kw["profile"] = _profile(kw["profile"], f"{path}.profile", base_dir)
    for k in ("orders", "amplitudes", "phases", "flats"):
        if k in kw:
            kw[k] = ck.sequence(f"{path}.{k}", kw[k])
    return _build(cls, path, **kw)


def _profile(d: Any, path: str, base_dir: Optional[str]):
    d = _table(d, path)
    cls = _tag(d, path, ALL_PROFILE_TAGS)
    if cls in ROAD_TAGS:
        return _road(cls, d, path, base_dir)
    if cls is Sampled and "file" in d:
        kw = _kwargs(Sampled, d, path, extra=("file",))
        if "elevation" in kw or "x" in kw:
            raise ConfigError(f"{path}.file", d["file"], "give either file or elevation, not both")
        file = os.path.join(base_dir or ".", os.path.expanduser(str(d["file"])))
        with ck.at(f"{path}"):
            return load_profile(file, spacing=kw.get("spacing", 0.2), x_start=kw.get("x_start", 0.0))
    if cls is Sum:
        parts = d.get("parts", [])
        if not isinstance(parts, list):
            raise ConfigError(f"{path}.parts", parts, "must be a list of profile tables")
        kw = _kwargs(Sum, d, path)
        kw["parts"] = tuple(_profile(p, f"{path}.parts[{k}]", base_dir) for k, p in enumerate(parts))
        return _build(Sum, path, **kw)
    return _build(cls, path, **_kwargs(cls, d, path))


def _beam(d: Any, path: str) -> Beam:
    d = _table(d, path)
    supports = None
    if "supports" in d:
        s = d["supports"]
        if not isinstance(s, list):
            raise ConfigError(f"{path}.supports", s, "must be a list of support tables")
        supports = []
        for k, sd in enumerate(s):
            p = f"{path}.supports[{k}]"
            sd = _table(sd, p)
            cls = _tag(sd, p, SUPPORT_TAGS)
            supports.append(_build(cls, p, **_kwargs(cls, sd, p)))
        supports = tuple(supports)
    damping = None
    if d.get("damping") is not None:
        dd = _table(d["damping"], f"{path}.damping")
        if dd.get("type") != "none":
            cls = _tag(dd, f"{path}.damping", DAMPING_TAGS)
            damping = _build(cls, f"{path}.damping", **_kwargs(cls, dd, f"{path}.damping"))
    if "spans" in d:
        uniform = ("spans", "elements_per_span", "flexural_rigidity", "mass_per_length", "supports", "damping",
                   "torsional_stiffness", "polar_mass_per_length")
        for k in d:
            if k not in uniform:
                raise ConfigError(f"{path}.{k}", d[k], f"unknown field of a uniform beam (known: {', '.join(uniform)})")
        for k in uniform[:4]:
            if k not in d:
                raise ConfigError(f"{path}.{k}", None, "required field of a uniform beam (spans, ...) is missing")
        with ck.at(path):
            beam = Beam.uniform(d["spans"], d["elements_per_span"], d["flexural_rigidity"], d["mass_per_length"], damping,
                                torsional_stiffness=d.get("torsional_stiffness"),
                                polar_mass_per_length=d.get("polar_mass_per_length"))
            if supports is not None:
                beam = dataclasses.replace(beam, supports=supports)
        return beam
    kw = _kwargs(Beam, d, path)
    kw["damping"] = damping
    if supports is not None:
        kw["supports"] = supports
    return _build(Beam, path, **kw)


def _bridge(d: Any, path: str) -> Bridge:
    d = _table(d, path)
    kw = _kwargs(Bridge, d, path)
    if "beam" not in kw:
        raise ConfigError(f"{path}.beam", None, "required field of Bridge is missing")
    kw["beam"] = _beam(kw["beam"], f"{path}.beam")
    if "form" in kw:
        fd = _table(kw["form"], f"{path}.form")
        if fd.get("type") == "bending_torsion_modal":
            fd = dict(fd)
            fd.pop("type")
            unknown = set(fd) - {"bending_modes", "torsion_modes"}
            if unknown:
                k = sorted(unknown)[0]
                raise ConfigError(f"{path}.form.{k}", fd[k], "unknown field of bending_torsion_modal (known: bending_modes, torsion_modes)")
            for k in ("bending_modes", "torsion_modes"):
                if k not in fd:
                    raise ConfigError(f"{path}.form.{k}", None, "required field of bending_torsion_modal is missing")
            kw["form"] = _build(Modal, f"{path}.form", n_modes=fd["bending_modes"], torsion_modes=fd["torsion_modes"])
        else:
            cls = _tag(fd, f"{path}.form", FORM_TAGS)
            kw["form"] = _build(cls, f"{path}.form", **_kwargs(cls, fd, f"{path}.form"))
    return _build(Bridge, path, **kw)


def _speed(v: Any, path: str):
    if isinstance(v, dict):
        if v.get("type", "history" if "time" in v else "constant") == "constant":
            for k in v:
                if k not in ("type", "value"):
                    raise ConfigError(f"{path}.{k}", v[k], "unknown field of a constant speed (known: value)")
            if "value" not in v:
                raise ConfigError(f"{path}.value", None, "required field of a constant speed is missing")
            return v["value"]
        if v.get("type", "history") != "history":
            raise ConfigError(f"{path}.type", v.get("type"), "must be one of: constant, history")
        return _build(SpeedHistory, path, **_kwargs(SpeedHistory, v, path))
    return v


def _run(d: Any, path: str) -> VehicleRun:
    d = _table(d, path)
    kw = _kwargs(VehicleRun, d, path)
    for k in ("vehicle", "speed"):
        if k not in kw:
            raise ConfigError(f"{path}.{k}", None, "required field of a vehicle run is missing")
    kw["vehicle"] = _vehicle(kw["vehicle"], f"{path}.vehicle")
    kw["speed"] = _speed(kw["speed"], f"{path}.speed")
    return _build(VehicleRun, path, **kw)


def _train(d: Any, path: str) -> Train:
    """A train table: the run fields of a vehicle run and ``[[trains.wagons]]`` tables, each
    with an ``offset`` [m] and a ``wagon`` table (a rail wagon; ``preset`` allowed)."""
    d = _table(d, path)
    kw = _kwargs(Train, d, path)
    for k in ("wagons", "speed"):
        if k not in kw:
            raise ConfigError(f"{path}.{k}", None, "required field of a train is missing")
    wagons = kw["wagons"]
    if not isinstance(wagons, list):
        raise ConfigError(f"{path}.wagons", wagons, "must be a list of wagon tables ([[trains.wagons]])")
    pairs = []
    for i, wd in enumerate(wagons):
        p = f"{path}.wagons[{i}]"
        wd = _table(wd, p)
        for k in wd:
            if k not in ("wagon", "offset"):
                raise ConfigError(f"{p}.{k}", wd[k], "unknown field of a train's wagon (known: offset, wagon)")
        if "wagon" not in wd:
            raise ConfigError(f"{p}.wagon", None, "required field of a train's wagon is missing")
        pairs.append((_vehicle({"type": "rail_wagon", **_table(wd["wagon"], f"{p}.wagon")}, f"{p}.wagon"), wd.get("offset", 0.0)))
    kw["wagons"] = tuple(pairs)
    kw["speed"] = _speed(kw["speed"], f"{path}.speed")
    return _build(Train, path, **kw)


def from_spec(d: Any, base_dir: Optional[str] = None) -> Simulation:
    """A Simulation from its JSON/TOML dict (see the module doc for the accepted forms);
    ``base_dir`` is where relative profile ``file`` paths are looked up."""
    d = dict(_table(d, ""))
    d.pop("name", None)
    d.pop("description", None)
    kw = _kwargs(Simulation, d, "", extra=("trains",))
    if "bridge" in kw:
        kw["bridge"] = None if kw["bridge"] is None else _bridge(kw["bridge"], "bridge")
    else:
        kw["bridge"] = None
    runs = kw.get("vehicles", [] if "trains" in d else None)
    if not isinstance(runs, list):
        raise ConfigError("vehicles", runs, "needs a list of vehicle runs ([[vehicles]] tables)")
    kw["vehicles"] = tuple(_run(r, f"vehicles[{i}]") for i, r in enumerate(runs))
    if "trains" in d:
        trains = d["trains"]
        if not isinstance(trains, list):
            raise ConfigError("trains", trains, "needs a list of trains ([[trains]] tables)")
        kw["vehicles"] += tuple(r for i, t in enumerate(trains) for r in _train(t, f"trains[{i}]").runs())
    if "profiles" in kw:
        if not isinstance(kw["profiles"], list):
            raise ConfigError("profiles", kw["profiles"], "must be a list of profile tables")
        kw["profiles"] = tuple(_profile(p, f"profiles[{k}]", base_dir) for k, p in enumerate(kw["profiles"]))
    if "scheme" in kw:
        sd = _table(kw["scheme"], "scheme")
        cls = _tag(sd, "scheme", SCHEME_TAGS)
        kw["scheme"] = _build(cls, "scheme", **_kwargs(cls, sd, "scheme"))
    if "solver" in kw:
        kw["solver"] = _solver(kw["solver"], "solver")
    if "outputs" in kw:
        kw["outputs"] = _build(Outputs, "outputs", **_kwargs(Outputs, _table(kw["outputs"], "outputs"), "outputs"))
    if kw.get("track") is not None:
        from .track import Track
        kw["track"] = Track.from_spec(kw["track"], "track")
    if "time_step" not in kw:
        raise ConfigError("time_step", None, "required field of a simulation is missing")
    return _build(Simulation, "", **kw)
