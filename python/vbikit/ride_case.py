"""Ride studies as TOML files: ``vbikit ride CASE.toml [--out DIR]``.

The keys are the fields of :class:`vbikit.RideStudy` (speed [m/s], duration [s], time_step
[s], seed, road_roughness, cutoff_frequency, coherence, tables ``controller``, ``vehicle``
and ``road`` in the core's form, e.g. ``[road] type = "iso8608"; class = "C"``), plus an
optional ``name``. See ``examples/ride/ride_iso8608_class_c.toml``. The command runs the time
domain and, for a linear controller, the frequency domain; it prints the RMS body
acceleration, the ISO 2631-1 Wk-weighted RMS and the comfort label, and writes
``DIR/<stem>_ride.json`` (statistics of both runs). Unknown keys raise ConfigError.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import fields
from typing import List, Tuple

from .errors import ConfigError
from .ride import RideStudy, ride_frequency_domain, ride_time_domain

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["load_ride_case", "run_ride_case"]


def load_ride_case(path) -> RideStudy:
    """Read a ride TOML into a RideStudy (validated by the core when run)."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except OSError as err:
        raise ConfigError("file", path, f"cannot read the ride case ({err.strerror})") from None
    except tomllib.TOMLDecodeError as err:
        raise ConfigError("file", path, f"invalid TOML: {err}") from None
    except UnicodeDecodeError as err:
        raise ConfigError("file", path, f"invalid TOML: not UTF-8 text (byte {err.object[err.start]:#04x} at offset {err.start})") from None
    data.pop("name", None)
    known = {f.name for f in fields(RideStudy)}
    for k in data:
        if k not in known:
            raise ConfigError(k, data[k], f"unknown ride-case key (expected one of {sorted(known)})")
    return RideStudy(**data)


def run_ride_case(path, out: str) -> Tuple[str, List[str]]:
    """Run a ride case; returns (json path, report lines)."""
    study = load_ride_case(path)
    td = ride_time_domain(study)
    names = list(td["output_names"])
    i = names.index("body_acceleration")
    res = {"case": os.path.abspath(os.fspath(path)), "study": json.loads(study.to_json()),
           "time_domain": {k: td[k] for k in ("output_names", "rms", "peak", "weighted_rms", "comfort", "damper_power")}}
    lines = [f"RMS body acceleration: {td['rms'][i]:.4f} m/s^2 (time domain)",
             f"Wk-weighted RMS body acceleration: {td['weighted_rms']:.4f} m/s^2",
             f"comfort (ISO 2631-1 Annex C): {td['comfort']}"]
    ctrl = study.controller or {}
    if not (ctrl.get("type") == "skyhook" and ctrl.get("semi_active", True)):
        fd = ride_frequency_domain(study)
        res["frequency_domain"] = {k: fd[k] for k in ("output_names", "rms", "weighted_rms", "comfort", "damper_power")}
        lines.insert(1, f"RMS body acceleration: {fd['rms'][i]:.4f} m/s^2 (frequency domain)")
        lines.insert(3, f"Wk-weighted RMS (frequency domain): {fd['weighted_rms']:.4f} m/s^2")
    os.makedirs(out, exist_ok=True)
    stem = os.path.splitext(os.path.basename(os.fspath(path)))[0]
    dest = os.path.join(out, f"{stem}_ride.json")
    with open(dest, "w", encoding="utf-8") as f:
        json.dump(res, f, indent=2, default=float)
    return dest, lines
