"""Trains: several wagons at given offsets, each with its own parameters, running together.

A ``Train`` becomes one ``VehicleRun`` per wagon (``Train.runs()``; ``Simulation`` accepts a
Train among its vehicles and expands it): the wagons share the speed, entry time, direction
and lateral position, and wagon i runs at its offset, the distance [m] of its front wheel
behind the train's front wheel. The expansion is the core's (``TrainSpec::runs`` in
``crates/vbikit-core/src/train.rs``, reached through ``_core.train_runs``); Python only
coerces the fields. Why runs and not one vehicle: the wagons exchange no coupler forces in
this model, and the coupled step already solves every vehicle with a wheel on the structure
in one contact system.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple, Union

from . import _checks as ck
from .errors import ConfigError
from .rail import Wagon
from .simulation import SpeedHistory, VehicleRun

__all__ = ["Train"]


@dataclass(frozen=True, eq=False)
class Train(ck.Config):
    """wagons: ``(Wagon, offset)`` pairs, offset [m] >= 0 of each wagon's front wheel behind
    the train's front wheel (a bare Wagon is offset 0). The other fields are those of
    VehicleRun; ``wheel_profiles`` (8 indices) applies to every wagon."""
    wagons: Tuple[Tuple[Wagon, float], ...]
    speed: Union[float, SpeedHistory]
    entry_time: float = 0.0
    direction: int = 1
    approach_length: float = 0.0
    wheel_profiles: Optional[Tuple[int, ...]] = None
    lateral_position: float = 0.0

    def __post_init__(self):
        items = ck.sequence("wagons", self.wagons, "(Wagon, offset) pairs")
        pairs = []
        for i, item in enumerate(items):
            if isinstance(item, Wagon):
                item = (item, 0.0)
            if not (isinstance(item, (tuple, list)) and len(item) == 2 and isinstance(item[0], Wagon)):
                raise ConfigError(f"wagons[{i}]", item, "must be a (vbikit.Wagon, offset) pair")
            pairs.append((item[0], ck.finite(f"wagons[{i}].offset", item[1])))
        self._set("wagons", tuple(pairs))
        # At least one wagon, offsets >= 0, the approach length: the core's rules (TrainSpec).
        ck.core_check("train", self, spec=self._core_spec())
        if pairs:
            # The run fields are coerced (and the speed checked) as a VehicleRun's: the
            # train's own run, its front wagon at the train's front.
            VehicleRun(pairs[0][0], self.speed, entry_time=self.entry_time, direction=self.direction,
                       approach_length=self.approach_length, wheel_profiles=self.wheel_profiles,
                       lateral_position=self.lateral_position)

    def _core_spec(self) -> dict:
        """The core's JSON dict of the train (``TrainSpec``)."""
        from .spec import to_spec
        speed = (to_spec(self.speed) if isinstance(self.speed, SpeedHistory)
                 else {"type": "constant", "value": ck.finite("speed", self.speed)})
        wagons = [{"wagon": {k: v for k, v in to_spec(w).items() if k != "type"}, "offset": off} for w, off in self.wagons]
        return {"wagons": wagons, "speed": speed, "entry_time": ck.finite("entry_time", self.entry_time),
                "direction": ck.integer("direction", self.direction, -(2 ** 31), 2 ** 31 - 1),
                "approach_length": ck.finite("approach_length", self.approach_length),
                "lateral_position": ck.finite("lateral_position", self.lateral_position),
                "wheel_profiles": None if self.wheel_profiles is None else list(self.wheel_profiles)}

    def runs(self) -> Tuple[VehicleRun, ...]:
        """One VehicleRun per wagon, in train order: the core's expansion of the train
        (``TrainSpec::runs``), each run's fields as the core gives them."""
        import json
        from .solve import _core
        try:
            runs = json.loads(_core().train_runs(json.dumps(self._core_spec(), allow_nan=False)))
        except ConfigError as err:
            field = err.field[len("train"):].lstrip(".") if err.field.startswith("train") else err.field
            raise ConfigError(field, err.value, err.rule) from None
        return tuple(
            VehicleRun(w, self.speed, entry_time=r["entry_time"], direction=r["direction"],
                       approach_length=r["approach_length"],
                       wheel_profiles=None if r["wheel_profiles"] is None else tuple(r["wheel_profiles"]),
                       lateral_position=r["lateral_position"])
            for (w, _), r in zip(self.wagons, runs))

    @property
    def n_wheels(self) -> int:
        return 8 * len(self.wagons)
