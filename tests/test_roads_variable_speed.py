"""Seed 002 eq 16: under a speed history the vertical acceleration a wheel sees is
r'' v^2 + r' a. A mass rigidly following a rigid road feels exactly P = m (g + r'' v^2 + r' a),
so its contact force checks both terms (with x, v, a in closed form)."""

import numpy as np

import vbikit as vb


def test_contact_force_of_a_moving_mass_is_m_g_plus_m_r_tt():
    m = 1000.0
    prof = vb.Bump(start=5.0, length=30.0, height=0.05)
    run = vb.VehicleRun(vb.MovingMass(m), speed=vb.SpeedHistory([0.0, 4.0], [2.0, 14.0]))  # a = 3 m/s^2
    res = vb.simulate(vb.Simulation(None, [run], time_step=1e-3, duration=4.0, profiles=[prof]))
    t = res.time
    x = 2.0 * t + 1.5 * t**2
    v = 2.0 + 3.0 * t
    assert np.max(np.abs(res.wheel_position[:, 0] - x)) < 1e-9
    _, r1, r2 = vb.evaluate_profile(prof, x)
    expected = m * (9.81 + r2 * v**2 + r1 * 3.0)
    # at t = 0 the vehicle still stands; at t = 4 s the history ends and a jumps to 0 (the
    # right-hand value is used there)
    sel = (t > 0) & (t < 4.0 - 1e-9)
    P = res.contact_force[:, 0]
    assert np.max(np.abs(P[sel] - expected[sel])) < 1e-9 * m * 9.81
    # and the r' a term matters here: dropping it would be visible
    assert np.max(np.abs(m * r1 * 3.0)) > 1e-3 * m * 9.81
