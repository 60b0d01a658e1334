"""Built-in cases from the source documents, built in code (so they work without the
repository's example files). Each equals the matching ``examples/*.toml``."""

from __future__ import annotations

from .profiles import Smooth
from .simulation import Newmark, Simulation, VehicleRun
from .structure import Beam, Bridge
from .vehicles import HalfCar, MovingForce, QuarterCar1, QuarterCar2

__all__ = ["seed000_bridge", "seed000_half_car", "seed000_half_car_bridge", "seed000_quarter_car",
           "seed000_quarter_car_2dof", "moving_force_bridge"]

GRAVITY = 9.81


def seed000_bridge() -> Bridge:
    """Seed 000's bridge: EI = 156e9 N m^2, rho A = 3000 kg/m, L = 100 m, 20 elements,
    simply supported, undamped."""
    return Bridge(Beam.uniform([100.0], 20, 156e9, 3000.0))


def seed000_half_car() -> HalfCar:
    """Seed 000's half car: ms = 9000 kg, mu = 500 kg per axle, cs = 2000 kg/s, ks = 4500 N/m,
    ku = 60000 N/m, d1 = d2 = 1.75 m (pitch inertia: the core's default)."""
    return HalfCar(
        sprung_mass=9000.0, front_distance=1.75, rear_distance=1.75,
        front_unsprung_mass=500.0, rear_unsprung_mass=500.0,
        front_suspension_stiffness=4500.0, rear_suspension_stiffness=4500.0,
        front_suspension_damping=2000.0, rear_suspension_damping=2000.0,
        front_tyre_stiffness=60000.0, rear_tyre_stiffness=60000.0)


def seed000_half_car_bridge() -> Simulation:
    """Seed 000's VBI case: the half car at 10 m/s over the bridge on a smooth road,
    Newmark (1/2, 1/4), dt = 1e-3 s, until the rear axle has left the deck."""
    return Simulation(seed000_bridge(), (VehicleRun(seed000_half_car(), 10.0),), 1e-3,
                      profiles=(Smooth(),), scheme=Newmark(0.5, 0.25))


def seed000_quarter_car() -> Simulation:
    """Seed 000's 1-DOF quarter car (m = 10000 kg, c = 2000 kg/s, k = 10000 N/m) at 10 m/s on
    a rigid road, dt = 1e-3 s, T = 60 s (smooth road: give a sampled profile for a response)."""
    return Simulation(None, (VehicleRun(QuarterCar1(10000.0, 10000.0, 2000.0), 10.0),), 1e-3,
                      profiles=(Smooth(),), duration=60.0)


def seed000_quarter_car_2dof() -> Simulation:
    """Seed 000's 2-DOF quarter car with one axle of the seed half car (ms = 4500 kg,
    mu = 500 kg, cs = 2000 kg/s, ks = 4500 N/m, ku = 60000 N/m), 10 m/s, rigid road, 60 s."""
    car = QuarterCar2(4500.0, 500.0, 4500.0, 2000.0, 60000.0, 0.0)
    return Simulation(None, (VehicleRun(car, 10.0),), 1e-3, profiles=(Smooth(),), duration=60.0)


def moving_force_bridge() -> Simulation:
    """The 10 t weight of the seed 000 vehicle (98.1 kN) as one moving force at 10 m/s over
    the seed 000 bridge."""
    return Simulation(seed000_bridge(), (VehicleRun(MovingForce(10000.0 * GRAVITY), 10.0),), 1e-3,
                      profiles=(Smooth(),))
