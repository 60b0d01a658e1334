"""Several vehicles, directions, entry times and speed histories: linearity, kinematics,
moving mass against a stiff sprung mass, bending moment influence line, nodal outputs."""

import numpy as np
import pytest

import vbikit as vb
from conftest import SEED000_EI, SEED000_L

P = 100e3


def test_two_forces_meeting_superpose(seed000_beam):
    # The coupled system is linear: two moving forces in opposite directions (the second
    # entering later) give the sum of the two single-force responses.
    bridge = vb.Bridge(seed000_beam)
    a = vb.VehicleRun(vb.MovingForce(P), speed=20.0)
    b = vb.VehicleRun(vb.MovingForce(0.6 * P), speed=15.0, direction=-1, entry_time=1.3)
    kw = dict(time_step=2e-3, duration=8.0)
    both = vb.simulate(vb.Simulation(bridge, [a, b], **kw)).midspan_displacement
    only_a = vb.simulate(vb.Simulation(bridge, [a], **kw)).midspan_displacement
    only_b = vb.simulate(vb.Simulation(bridge, [b], **kw)).midspan_displacement
    assert np.max(np.abs(both - (only_a + only_b))) < 1e-9 * np.max(np.abs(both))


def test_speed_history_positions(seed000_beam):
    # Uniform acceleration from 5 to 25 m/s over 4 s: x = x0 + 5 t + 2.5 t^2 (closed form).
    run = vb.VehicleRun(vb.MovingForce(P), speed=vb.SpeedHistory([0.0, 4.0], [5.0, 25.0]), approach_length=10.0)
    res = vb.simulate(vb.Simulation(vb.Bridge(seed000_beam), [run], time_step=1e-3, duration=4.0))
    t = res.time
    assert np.max(np.abs(res.wheel_position[:, 0] - (-10.0 + 5 * t + 2.5 * t**2))) < 1e-9


def test_moving_mass_equals_stiff_sprung_mass(seed000_beam):
    # A mass rigidly following the deck (moving-mass model, with its convective terms) and the
    # same mass on a very stiff, damped tyre describe the same motion: two different methods.
    m, v = 20000.0, 30.0
    bridge = vb.Bridge(seed000_beam)
    kw = dict(time_step=2e-4)
    rigid = vb.simulate(vb.Simulation(bridge, [vb.VehicleRun(vb.MovingMass(m), speed=v)], **kw))
    k = m * (2 * np.pi * 200.0) ** 2  # 200 Hz contact, far above the 1.1 Hz bridge
    sprung = vb.simulate(vb.Simulation(bridge, [vb.VehicleRun(vb.QuarterCar1Dof(m, k, 2 * 0.5 * np.sqrt(k * m)), speed=v)], **kw))
    ref = rigid.midspan_displacement
    assert np.max(np.abs(sprung.midspan_displacement - ref)) < 2e-3 * np.max(np.abs(ref))
    # Slow passage limit: the moving mass is heavier than nothing, its static deflection is m g.
    assert np.allclose(rigid.static_wheel_load, m * 9.81, rtol=1e-12)


def test_static_bending_moment_influence_line(seed000_beam):
    # Midspan moment of a unit force at x <= L/2 on a simply supported beam: P x / 2 (sagging).
    # Exact in the FE model while the force is outside the two elements next to midspan.
    res = vb.simulate(vb.Simulation(vb.Bridge(seed000_beam), [vb.VehicleRun(vb.MovingForce(P), speed=10.0)], time_step=0.01))
    x = res.wheel_position[:, 0]
    sel = (x >= 0) & (x <= SEED000_L / 2 - 5.0 - 1e-9)
    exact = P * x[sel] / 2
    assert np.max(np.abs(res.static_bending_moment[sel, 0] - exact)) < 1e-8 * np.max(exact)


def test_nodal_histories_match_point_output(seed000_beam):
    # Two output paths for the same quantity: the midspan node's nodal history (decimated)
    # and the midspan point history.
    res = vb.simulate(vb.Simulation(vb.Bridge(seed000_beam), [vb.VehicleRun(vb.MovingForce(P), speed=25.0)],
                                    time_step=1e-3, outputs=vb.Outputs(all_nodes=True, every=10)))
    i = int(np.argmin(np.abs(res.node_x - SEED000_L / 2)))
    assert np.allclose(res.nodal_time, res.time[::10])
    assert np.max(np.abs(res.nodal_displacement[:, i] - res.midspan_displacement[::10])) == 0.0
    assert np.all(res.nodal_displacement[:, 0] == 0.0)  # pinned support


def test_contact_loss_is_reported():
    # A light quarter car hitting a 5 cm, 0.5 m long bump at 20 m/s: the wheel's upward
    # acceleration exceeds g, the linear contact force goes negative, and that is flagged.
    car = vb.QuarterCar2Dof(sprung_mass=400.0, unsprung_mass=40.0, suspension_stiffness=2e4,
                         suspension_damping=1500.0, tyre_stiffness=2e5)
    sim = vb.Simulation(None, [vb.VehicleRun(car, speed=20.0, approach_length=5.0)], time_step=1e-4, duration=1.0,
                        profiles=[vb.Bump(start=0.0, length=0.5, height=0.05)])
    res = vb.simulate(sim)
    P_ = res.contact_force[:, 0]
    assert res.contact_lost[0]
    assert res.first_loss_time[0] == res.time[np.argmax(P_ < 0)]
