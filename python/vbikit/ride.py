"""Ride comfort after the energy-harvesting suspension paper: its 7-DOF full car on its random
(filtered white noise) road or an ISO 8608 road
(``RideStudy(road=vb.Iso8608(class_="C", length=1.0), speed=20.0)``; both wheel paths, rear
delayed by the wheelbase, left/right coherence from the profile's ``track``).

Road per wheel path: ``q' = -2 pi f0 q + 2 pi sqrt(G0 v) w(t)`` (Pcg64Mcg white noise, seeded),
rear wheels delayed by the wheelbase over the speed, left/right coherence ``coherence``.
Outputs (in order): body vertical, roll and pitch (nose up) acceleration; suspension dynamic
deflection x_w - x_b at fl, fr, rl, rr [m]; dynamic wheel load over static load; damper
relative velocity v_b - v_w [m/s]; body-corner velocity [m/s]. Each result gives ``rms``,
``peak`` (time domain), ``weighted_rms`` (ISO 2631-1 Wk) and ``comfort``, and
``damper_power`` [W] (mean power dissipated in each damper: what an energy-harvesting damper
could recover). Undamped natural frequencies of the paper's car: 1.708, 1.876, 2.216 Hz (body),
8.882, 8.916 Hz (rear wheel hop), 14.528, 14.543 Hz (front wheel hop)::

    st = vb.RideStudy(duration=600)
    vb.ride_time_domain(st)["weighted_rms"], vb.ride_frequency_domain(st)["rms"]
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from .errors import ConfigError

__all__ = ["RideStudy", "ride_time_domain", "ride_frequency_domain", "skyhook", "PASSIVE", "comfort", "road_spec"]

PASSIVE = {"type": "passive"}


def skyhook(gain: float, semi_active: bool = True) -> dict:
    """Skyhook damper control u = gain * v_body_corner [N s/m] (semi-active: dissipative part only)."""
    return {"type": "skyhook", "gain": float(gain), "semi_active": bool(semi_active)}


@dataclass(frozen=True)
class RideStudy:
    """Speed [m/s] (20 km/h), G0 [m^3], f0 [Hz], coherence [0..1], duration [s], time step [s],
    RNG seed, controller dict, vehicle (a core FullCar dict; None = the paper's Table 1 car)."""
    speed: float = 20.0 / 3.6
    road_roughness: float = 6e-6
    cutoff_frequency: float = 0.06
    coherence: float = 0.0
    duration: float = 60.0
    time_step: float = 1e-3
    seed: int = 0
    controller: dict = field(default_factory=lambda: dict(PASSIVE))
    vehicle: Optional[dict] = None
    road: Any = None

    def __post_init__(self):
        # Types only (JSON carries no NaN): the rules are the core's (validate_ride).
        from . import _checks as ck
        for name in ("speed", "road_roughness", "cutoff_frequency", "coherence", "duration", "time_step"):
            object.__setattr__(self, name, ck.finite(name, getattr(self, name)))
        object.__setattr__(self, "seed", ck.integer("seed", self.seed, 0))
        if not isinstance(self.controller, dict):
            raise ConfigError("controller", self.controller, "must be a table {type = ...} (PASSIVE or skyhook(gain))")
        if self.vehicle is not None and not isinstance(self.vehicle, dict):
            raise ConfigError("vehicle", self.vehicle, "must be a table of the core's FullCar fields, or None")

    def to_json(self) -> str:
        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        if d["vehicle"] is None:
            d.pop("vehicle")
        d["road"] = road_spec(self.road)
        if d["road"] is None:
            d.pop("road")
        try:
            return json.dumps(d, allow_nan=False)
        except ValueError:
            raise ConfigError("study", "NaN or infinity", "every number must be finite") from None


def road_spec(road) -> Optional[dict]:
    """The core's ride road dict of ``road``: None (the paper's filtered noise), a dict (passed
    through), or a :class:`vbikit.Iso8608` profile, whose class/gd_n0, n0, waviness, band,
    n_harmonics, seed and sample are used (its length/x_start/spacing are not: the ride
    synthesises both wheel paths over the whole run, harmonic method); the left/right coherence
    is ``road.track["coherence"]`` if given, else independent."""
    if road is None or isinstance(road, dict):
        return road
    from .roads import Iso8608
    if not isinstance(road, Iso8608):
        raise ConfigError("road", type(road).__name__, "must be None, a dict or vbikit.Iso8608")
    if road.method != "harmonic":
        raise ConfigError("road.method", road.method, "the ride study synthesises ISO roads with the harmonic method")
    d = {"type": "iso8608", "n0": float(road.n0), "waviness": float(road.waviness),
         "n_harmonics": int(road.n_harmonics), "seed": int(road.seed), "sample": int(road.sample)}
    if road.gd_n0 is not None:
        d["gd_n0"] = float(road.gd_n0)
    else:
        d["class"] = str(road.class_)
    if road.n_min is not None:
        d["n_min"] = float(road.n_min)
    if road.n_max is not None:
        d["n_max"] = float(road.n_max)
    if road.track and "coherence" in road.track:
        d["coherence"] = road.track["coherence"]
    return d


def _core():
    from .solve import _core as c
    return c()


def ride_time_domain(study: RideStudy, record: bool = False) -> dict:
    """Exact discrete-time run; with ``record`` also time, outputs (n_t, p), road (n_t, 4),
    control (n_t, 4), and the energy balance (energy_input, energy_change, energy_dissipated) [J]."""
    return _core().ride_time(study.to_json(), record)


def ride_frequency_domain(study: RideStudy, freqs_hz=None) -> dict:
    """Response PSDs ``psd`` (n_f, p) [unit^2/Hz] from |H|^2 and the road PSD, and the RMS values
    that follow (default grid 1e-3..200 Hz, 4000 log-spaced points)."""
    f = np.geomspace(1e-3, 200.0, 4000) if freqs_hz is None else np.asarray(freqs_hz, dtype=float)
    d = _core().ride_frequency(study.to_json(), [float(x) for x in f])
    d["frequencies_hz"] = f
    return d


def comfort(a_w: float):
    """ISO 2631-1 Annex C: (label, reactions) for a weighted r.m.s. acceleration [m/s^2].
    ``reactions`` lists every range containing a_w (two in an overlap; ranges closed below,
    open above); ``label`` keeps the milder one, i.e. each label holds up to the upper end of
    its range (<0.315, <0.63, <1, <1.6, <2.5 m/s^2, then extremely uncomfortable)."""
    return _core().comfort(float(a_w))
