"""A user-built lumped system crosses a bridge: it must give the same run as the built-in
model with the same parameters (two independent constructions of one vehicle)."""

import numpy as np

import vbikit as vb
from conftest import SEED000_EI, SEED000_RHOA


def test_hand_built_quarter_car_crosses_like_the_builtin():
    q = vb.LumpedSystem([{"type": "mass", "name": "body", "mass": 4500.0}, {"type": "mass", "name": "axle", "mass": 500.0}],
                        [{"type": "spring", "a": "body", "b": "axle", "stiffness": 4500.0},
                         {"type": "damper", "a": "body", "b": "axle", "damping": 2000.0}],
                        wheels=[{"body": "axle", "x_offset": 0.0, "tyre_stiffness": 60000.0}])
    v = q.vehicle_spec()
    generic = vb.GenericVehicle(mass=v["mass"], damping=v["damping"], stiffness=v["stiffness"], gravity_load=v["gravity_load"],
                                wheels=[vb.Wheel(x_offset=w["x_offset"], dof=w["dof"], tyre_stiffness=w["tyre_stiffness"],
                                                 tyre_damping=w.get("tyre_damping", 0.0)) for w in v["wheels"]])
    builtin = vb.QuarterCar2Dof(sprung_mass=4500.0, unsprung_mass=500.0, suspension_stiffness=4500.0,
                             suspension_damping=2000.0, tyre_stiffness=60000.0)
    beam = vb.Beam.uniform([100.0], 20, flexural_rigidity=SEED000_EI, mass_per_length=SEED000_RHOA)
    runs = [vb.simulate(vb.Simulation(vb.Bridge(beam), [vb.VehicleRun(veh, speed=15.0)], time_step=1e-3,
                                      profiles=[vb.Bump(start=30.0, length=2.0, height=0.01)]))
            for veh in (generic, builtin)]
    a, b = runs
    assert np.allclose(a.static_wheel_load, 5000 * 9.81, rtol=1e-12)
    assert np.max(np.abs(a.midspan_displacement - b.midspan_displacement)) < 1e-12 * np.max(np.abs(b.midspan_displacement))
    assert np.max(np.abs(a.contact_force - b.contact_force)) < 1e-9 * np.max(np.abs(b.contact_force))
