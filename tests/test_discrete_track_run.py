"""A discretely supported track (``discrete_track``) as the carrier through the public Python
API: a slowly moving force sees the static deflection of the sleepered rail under it, computed
here independently (the same rail elements, pads and ballast in series under each sleeper,
assembled and solved with numpy), which is larger mid-bay than over a sleeper. The two-method
check against a direct coupled FE run is in ``crates/vbikit-core/tests/two_method_track.rs``."""

import numpy as np

import vbikit as vb

EI, M, D = 6.4e6, 60.3, 0.6                      # UIC60 rail, 0.6 m sleeper spacing
KP, CP, MS, KB, CB = 1.2e8, 5e4, 150.0, 5e7, 8e4  # pad, half sleeper, ballast (per rail)
N_SLEEPERS, NE = 60, 4
DISCRETE = {"type": "discrete_track", "bending_stiffness": EI, "mass_per_length": M,
            "pad_stiffness": KP, "pad_damping": CP, "sleeper_spacing": D, "sleeper_mass": MS,
            "ballast_stiffness": KB, "ballast_damping": CB, "n_sleepers": N_SLEEPERS,
            "elements_per_bay": NE, "positions_per_bay": NE}


def hermite(h, s):
    xi = s / h
    return np.array([1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3, h * (xi**3 - xi**2)])


def rail_flexibility():
    """Inverse of the rail's static stiffness matrix, pads and ballast in series under each
    sleeper (the sleeper condensed)."""
    h = D / NE
    n_nodes = (N_SLEEPERS - 1) * NE + 1
    k = np.zeros((2 * n_nodes, 2 * n_nodes))
    ke = EI / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                               [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    for e in range(n_nodes - 1):
        k[2 * e:2 * e + 4, 2 * e:2 * e + 4] += ke
    for s in range(N_SLEEPERS):
        k[2 * s * NE, 2 * s * NE] += KP * KB / (KP + KB)
    return np.linalg.inv(k)


def static_under_load(flex, x):
    """Static deflection [m/N] under a unit load at ``x`` (its place in the bay as in the
    provider: the model's middle bay)."""
    h = D / NE
    xm = (N_SLEEPERS - 1) // 2 * D + np.mod(x, D)
    e = int(xm // h)
    n = hermite(h, xm - e * h)
    return n @ flex[2 * e:2 * e + 4, 2 * e:2 * e + 4] @ n


def test_slow_force_sees_the_static_deflection_of_the_sleepered_rail():
    load, speed, dt = 1e5, 0.5, 1e-3
    run = vb.VehicleRun(vb.MovingForce(load=load), speed=speed)
    sim = vb.Simulation(None, [run], time_step=dt, duration=0.6, scheme=vb.CentralDifference(),
                        track=vb.Track(rail=DISCRETE, kernel_duration=0.2))
    res = vb.simulate(sim)
    x = res.wheel_position[:, 0]
    w = -res.deflection_under_wheel[:, 0]             # downward
    flex = rail_flexibility()
    ref = np.array([load * static_under_load(flex, xi) for xi in x])
    # Quasi-static at 0.5 m/s (the dashpots' lag is ~1e-4 of the deflection); the recurrence
    # interpolates between the 4 load positions of a bay (cubic). Measured: 5e-4 of the
    # deflection.
    assert np.max(np.abs(w - ref)) < 1e-3 * ref.max(), np.max(np.abs(w - ref)) / ref.max()
    # The wheel runs from a sleeper to mid-bay: the rail gives more between the sleepers
    # (0.8 % for this track).
    assert x[0] == 0.0 and abs(x[-1] - 0.3) < 1e-9
    assert w[-1] > 1.005 * w[0]
