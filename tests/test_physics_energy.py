"""Energy balance of an undamped crossing on a smooth road: the change of total mechanical
energy (kinetic, strain, tyre and suspension springs, gravity) equals the work of the moving
contacts, int sum_j P_j v w'(x_j) dt (the contact point slides along the sloped deck)."""

import numpy as np

import vbikit as vb
from conftest import half_car_10t


def balance(beam, dt):
    sim = vb.Simulation(vb.Bridge(beam), [vb.VehicleRun(half_car_10t(suspension_damping=0.0), speed=10.0)],
                        time_step=dt, outputs=vb.Outputs(energy=True))
    res = vb.simulate(sim)
    e = res.energy
    stored = e[:, :6].sum(axis=1)
    residual = (stored - stored[0]) - e[:, 6]
    excursion = np.max(e[:, :6].max(axis=0) - e[:, :6].min(axis=0))
    return np.max(np.abs(residual)), excursion


def test_energy_balance_and_its_convergence(seed000_beam):
    r1, ex1 = balance(seed000_beam, 1e-3)
    r2, _ = balance(seed000_beam, 5e-4)
    assert r1 < 1e-5 * ex1, (r1, ex1)
    assert r2 < r1
