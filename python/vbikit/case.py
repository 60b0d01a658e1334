"""Cases as TOML files: ``load_case(path) -> Simulation`` and ``save_case(sim, path)``.

The schema is the core's JSON (see :mod:`vbikit.spec`) written as TOML, with conveniences.
A complete example (the 10 t half car on the 100 m simply supported bridge)::

    name = "half_car_100m_bridge"      # optional; names the outputs of `vbikit run`
    time_step = 1e-3                   # dt [s]
    # duration = 12.0                  # [s]; default: until the last wheel has left the deck

    [bridge.beam]                      # or node_x, flexural_rigidity, mass_per_length lists
    spans = [100.0]                    # [m]; pinned at every span end
    elements_per_span = 20
    flexural_rigidity = 156e9          # EI [N m^2]
    mass_per_length = 3000.0           # rho A [kg/m]
    # damping = { type = "rayleigh", modes = [1, 2], ratios = [0.02, 0.02] }
    # supports = [{ node = 0, type = "fixed" }, { node = 20, type = "vertical_spring", stiffness = 1e9 }]

    [bridge.form]
    type = "fe"                        # or { type = "modal", n_modes = 10 }

    [[profiles]]                       # default: one smooth profile
    type = "smooth"                    # sampled (file = "profile-1.txt", spacing = 0.2), ramp, step, bump, sum

    [[profiles]]                       # the random/rail/wheel profiles of vbikit.roads, core field names
    type = "iso8608"                   # rail_irregularity, deck_roughness, filtered_white_noise, wheel,
    class = "C"                        #   contact_patch (nested [profiles.profile]), dipped_joint
    length = 1000.0
    spacing = 0.05
    seed = 1
    track = { side = "right", coherence = { type = "exponential", n_c = 0.2 } }

    [[vehicles]]
    speed = 10.0                       # [m/s], or { time = [...], speed = [...] }
    # entry_time = 0.0, direction = 1, approach_length = 0.0, wheel_profiles = [0, 0]
    [vehicles.vehicle]
    type = "half_car"                  # generic, moving_force, moving_mass, quarter_car_1, ...
    sprung_mass = 9000.0
    ...

    [scheme]
    type = "newmark"                   # or "central_difference"
    gamma = 0.5
    beta = 0.25

    [outputs]
    positions = [50.0]                 # [m]; default: midspan
    all_nodes = false
    every = 1

Profile ``file`` paths are relative to the TOML file. Any unknown key is refused, naming it.
"""

from __future__ import annotations

import json
import math
import os
import sys
from typing import Any, List, Union

from .errors import ConfigError
from .simulation import Simulation
from .spec import from_spec, to_spec

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["load_case", "save_case", "dumps_toml"]

PathLike = Union[str, "os.PathLike[str]"]


def read_toml(path: PathLike, what: str = "case file", field: str = "file", value=None) -> dict:
    """The table of a TOML file; an unreadable file or invalid TOML is a ConfigError on
    ``field`` (default ``file``) with ``value`` (default: the path); ``what`` says which kind
    of file it is."""
    path = os.fspath(path)
    value = path if value is None else value
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except OSError as err:
        raise ConfigError(field, value, f"cannot read the {what} ({err.strerror})") from None
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(field, value, f"invalid TOML: {err}") from None
    except UnicodeDecodeError as err:
        raise ConfigError(field, value, f"invalid TOML: not UTF-8 text (byte {err.object[err.start]:#04x} at offset {err.start})") from None


def load_case(path: PathLike) -> Simulation:
    """Read a TOML case file into a validated Simulation."""
    path = os.fspath(path)
    return from_spec(read_toml(path), base_dir=os.path.dirname(os.path.abspath(path)))


def save_case(sim: Simulation, path: PathLike, name: str = "") -> None:
    """Write ``sim`` as a TOML case file that ``load_case`` reads back to an equal Simulation
    (profile samples are written inline)."""
    d = to_spec(sim)
    if name:
        d = {"name": name, **d}
    with open(os.fspath(path), "w", encoding="utf-8") as f:
        f.write(dumps_toml(d))


# --- a small TOML writer for the spec dicts ------------------------------------------------------

def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write {v} to TOML")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items() if x is not None) + " }"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else json.dumps(k)


def _is_table_list(v: Any) -> bool:
    return isinstance(v, list) and len(v) > 0 and all(isinstance(x, dict) for x in v)


def _emit(d: dict, prefix: str, out: List[str]) -> None:
    for k, v in d.items():
        if v is None or isinstance(v, dict) or _is_table_list(v):
            continue
        out.append(f"{_key(k)} = {_value(v)}")
    for k, v in d.items():
        name = f"{prefix}.{_key(k)}" if prefix else _key(k)
        if isinstance(v, dict):
            has_values = any(not (x is None or isinstance(x, dict) or _is_table_list(x)) for x in v.values())
            if has_values or not v:
                out.append("")
                out.append(f"[{name}]")
            _emit(v, name, out)
        elif _is_table_list(v):
            for item in v:
                out.append("")
                out.append(f"[[{name}]]")
                _emit(item, name, out)


def dumps_toml(d: dict) -> str:
    """TOML text of a dict of scalars, lists and tables (None values are left out)."""
    out: List[str] = []
    _emit(d, "", out)
    return "\n".join(out).lstrip("\n") + "\n"
