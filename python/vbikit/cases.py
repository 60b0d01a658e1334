"""Built-in cases, built in code (so they work without the repository's example files). Each
equals the matching ``examples/*.toml``.

The bridge and vehicles are those of the VBI lecture (vehicle-bridge interaction,
introduction, with its MATLAB samples): a 100 m simply supported Euler-Bernoulli bridge
(EI = 156e9 N m^2, rho A = 3000 kg/m, 20 elements) and a 10 t half car at 10 m/s, whose peak
contact force the lecture reports as about 50 kN per axle on a very smooth road.
"""

from __future__ import annotations

from .profiles import Smooth
from .simulation import Newmark, Simulation, VehicleRun
from .structure import Beam, Bridge
from .vehicles import HalfCar, MovingForce, QuarterCar1Dof, QuarterCar2Dof

__all__ = ["bridge_100m", "half_car_10t", "half_car_100m_bridge", "quarter_car_1dof", "quarter_car_2dof",
           "moving_force_bridge"]

GRAVITY = 9.81


def bridge_100m() -> Bridge:
    """The 100 m simply supported bridge: EI = 156e9 N m^2, rho A = 3000 kg/m, 20 beam
    elements, undamped."""
    return Bridge(Beam.uniform([100.0], 20, 156e9, 3000.0))


def half_car_10t() -> HalfCar:
    """The 10 t half car: body 9000 kg, 500 kg per axle, suspension 4500 N/m and 2000 N s/m,
    tyres 60000 N/m, axles 1.75 m in front of and behind the centre of gravity (pitch inertia:
    the core's default)."""
    return HalfCar(
        sprung_mass=9000.0, front_distance=1.75, rear_distance=1.75,
        front_unsprung_mass=500.0, rear_unsprung_mass=500.0,
        front_suspension_stiffness=4500.0, rear_suspension_stiffness=4500.0,
        front_suspension_damping=2000.0, rear_suspension_damping=2000.0,
        front_tyre_stiffness=60000.0, rear_tyre_stiffness=60000.0)


def half_car_100m_bridge() -> Simulation:
    """The main job (``vbikit`` without arguments): the 10 t half car at 10 m/s over the 100 m
    simply supported bridge on a smooth road, Newmark (1/2, 1/4), dt = 1e-3 s, until the rear
    axle has left the deck."""
    return Simulation(bridge_100m(), (VehicleRun(half_car_10t(), 10.0),), 1e-3,
                      profiles=(Smooth(),), scheme=Newmark(0.5, 0.25))


def quarter_car_1dof() -> Simulation:
    """A 1-DOF quarter car (m = 10000 kg, c = 2000 N s/m, k = 10000 N/m) at 10 m/s on a rigid
    road, dt = 1e-3 s, T = 60 s (smooth road: give a sampled profile for a response)."""
    return Simulation(None, (VehicleRun(QuarterCar1Dof(10000.0, 10000.0, 2000.0), 10.0),), 1e-3,
                      profiles=(Smooth(),), duration=60.0)


def quarter_car_2dof() -> Simulation:
    """A 2-DOF quarter car with one axle's share of the 10 t half car (sprung 4500 kg,
    unsprung 500 kg, suspension 4500 N/m and 2000 N s/m, tyre 60000 N/m), 10 m/s, rigid road,
    60 s."""
    car = QuarterCar2Dof(4500.0, 500.0, 4500.0, 2000.0, 60000.0, 0.0)
    return Simulation(None, (VehicleRun(car, 10.0),), 1e-3, profiles=(Smooth(),), duration=60.0)


def moving_force_bridge() -> Simulation:
    """The 10 t vehicle's weight (98.1 kN) as one moving force at 10 m/s over the 100 m
    bridge."""
    return Simulation(bridge_100m(), (VehicleRun(MovingForce(10000.0 * GRAVITY), 10.0),), 1e-3,
                      profiles=(Smooth(),))


_DEPRECATED = {
    "seed000_bridge": ("bridge_100m", bridge_100m),
    "seed000_half_car": ("half_car_10t", half_car_10t),
    "seed000_half_car_bridge": ("half_car_100m_bridge", half_car_100m_bridge),
    "seed000_quarter_car": ("quarter_car_1dof", quarter_car_1dof),
    "seed000_quarter_car_2dof": ("quarter_car_2dof", quarter_car_2dof),
}


def __getattr__(name: str):
    """Deprecated aliases (module attribute access warns, then returns the new function)."""
    from ._deprecated import resolve
    return resolve(__name__, name, _DEPRECATED)
