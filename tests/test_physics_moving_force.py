"""A constant force crossing a simply supported beam against Fryba's closed-form modal series.

Fryba, Vibration of Solids and Structures under Moving Loads (1972), ch. 1: with modes
sin(n pi x / L), modal mass rhoA L / 2, an undamped beam at rest and a force P entering at
t = 0 with speed v, each modal coordinate obeys q'' + w_n^2 q = (2P / (rhoA L)) sin(W_n t),
W_n = n pi v / L, so q_n = 2P/(rhoA L) / (w_n^2 - W_n^2) (sin W_n t - (W_n/w_n) sin w_n t)
while the force is on the beam, and free vibration after it leaves.
"""

import numpy as np
import pytest

import vbikit as vb
from conftest import SEED000_EI, SEED000_L, SEED000_RHOA

P = 100e3


def fryba_midspan(t, v, n_modes=60):
    L, EI, rhoA = SEED000_L, SEED000_EI, SEED000_RHOA
    t_exit = L / v
    w = np.zeros_like(t)
    for n in range(1, n_modes + 1):
        wn = (n * np.pi / L) ** 2 * np.sqrt(EI / rhoA)
        Wn = n * np.pi * v / L
        a = 2 * P / (rhoA * L) / (wn**2 - Wn**2)
        on = t <= t_exit
        q = np.where(on, a * (np.sin(Wn * np.minimum(t, t_exit)) - Wn / wn * np.sin(wn * np.minimum(t, t_exit))), 0.0)
        # Free vibration after exit from the state at t_exit.
        te = t_exit
        q_e = a * (np.sin(Wn * te) - Wn / wn * np.sin(wn * te))
        qd_e = a * Wn * (np.cos(Wn * te) - np.cos(wn * te))
        tau = t - te
        q = np.where(on, q, q_e * np.cos(wn * tau) + qd_e / wn * np.sin(wn * tau))
        w += q * np.sin(n * np.pi * 0.5)
    return -w  # the force is downward; displacement is upward positive


@pytest.mark.parametrize("alpha", [0.1, 0.6])
def test_moving_force_matches_fryba(seed000_beam, alpha):
    w1 = (np.pi / SEED000_L) ** 2 * np.sqrt(SEED000_EI / SEED000_RHOA)
    v = alpha * SEED000_L * w1 / np.pi  # speed parameter alpha = pi v / (L w1)
    t_exit = SEED000_L / v
    sim = vb.Simulation(
        vb.Bridge(seed000_beam),
        [vb.VehicleRun(vb.MovingForce(P), speed=v)],
        time_step=t_exit / 4000,
        duration=1.5 * t_exit,
    )
    res = vb.simulate(sim)
    exact = fryba_midspan(res.time, v)
    err = np.max(np.abs(res.midspan_displacement - exact)) / np.max(np.abs(exact))
    assert err < 0.01, err


def test_moving_force_quasi_static_is_influence_line(seed000_beam):
    # The quasi-static midspan deflection of a force at x is the beam's influence line:
    # P x (3 L^2 - 4 x^2) / (48 EI) for x <= L/2 (downward).
    res = vb.simulate(vb.Simulation(vb.Bridge(seed000_beam), [vb.VehicleRun(vb.MovingForce(P), speed=10.0)], time_step=0.01))
    x = res.wheel_position[:, 0]
    sel = (x >= 0) & (x <= SEED000_L / 2)
    exact = -P * x[sel] * (3 * SEED000_L**2 - 4 * x[sel] ** 2) / (48 * SEED000_EI)
    assert np.max(np.abs(res.midspan_static_displacement[sel] - exact)) < 1e-9 * np.max(np.abs(exact))
