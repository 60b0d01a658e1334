"""Issue 4: lumped systems from Python (seed 003 chains, gear, errors, Bode/step)."""

import numpy as np
import pytest

import vbikit as vb


def test_two_and_three_mass_resonances_match_seed003():
    # Seed 003: omega_R1 = sqrt(K12 (J1+J2) / (J1 J2)).
    j1, j2, k = 0.02, 0.05, 800.0
    f = vb.drive_chain([j1, j2], [k]).natural_frequencies()
    assert abs(f[1] * 2 * np.pi / np.sqrt(k * (j1 + j2) / (j1 * j2)) - 1) < 1e-10
    # Seed 003 three-mass: omega^2 = a/2 (1 -+ sqrt(1 - 4b/a^2)).
    j1, j2, j3, k12, k23 = 0.02, 0.01, 0.05, 800.0, 300.0
    a = (j3 * k12 * (j1 + j2) + j1 * k23 * (j2 + j3)) / (j1 * j2 * j3)
    b = k12 * k23 * (j1 + j2 + j3) / (j1 * j2 * j3)
    w = np.sqrt(a / 2 * (1 + np.array([-1, 1]) * np.sqrt(1 - 4 * b / a**2)))
    f = vb.drive_chain([j1, j2, j3], [k12, k23]).natural_frequencies()
    assert np.allclose(f[1:] * 2 * np.pi, w, rtol=1e-10)


def test_two_mass_drive_transfer_function():
    j1, j2, k, b = 0.02, 0.05, 800.0, 0.4
    s = vb.drive_chain([j1, j2], [k], [b])
    f = np.geomspace(0.1, 500, 100)
    h = s.frequency_response(f)[:, 0, 0]
    sj = 2j * np.pi * f
    seed = (j2 / k * sj**2 + b / k * sj + 1) / ((j1 + j2) * sj * (j1 * j2 / (k * (j1 + j2)) * sj**2 + b / k * sj + 1))
    assert np.max(np.abs(h - seed) / np.abs(seed)) < 1e-12
    num, den = s.transfer_function(0, 0)
    assert np.max(np.abs(np.polyval(num, sj) / np.polyval(den, sj) - seed) / np.abs(seed)) < 1e-9


def test_gear_reflected_inertia_and_errors():
    jm, jl, r = 0.01, 0.4, 0.25
    s = vb.LumpedSystem([{"type": "rotor", "name": "m", "inertia": jm}, {"type": "rotor", "name": "l", "inertia": jl}],
                        [{"type": "gear", "driver": "m", "driven": "l", "ratio": r}, {"type": "spring", "a": "l", "stiffness": 5.0}])
    assert abs(s.analysis()["mass"][0, 0] - (jm + jl * r * r)) < 1e-15
    bad = vb.LumpedSystem([{"type": "rotor", "name": "m", "inertia": jm}, {"type": "rotor", "name": "l", "inertia": jl}],
                          [{"type": "gear", "driver": "m", "driven": "l", "ratio": -1.0}])
    with pytest.raises(vb.ConfigError, match=r"elements\[0\].ratio"):
        bad.analysis()
    lonely = vb.LumpedSystem([{"type": "mass", "name": "a", "mass": 1.0}, {"type": "mass", "name": "b", "mass": 1.0}],
                             [{"type": "spring", "a": "a", "stiffness": 1.0}])
    with pytest.raises(vb.ConfigError, match=r"bodies\[1\]"):
        lonely.analysis()
    with pytest.raises(vb.ConfigError, match="mechanism"):
        vb.drive_chain([1.0, 2.0], [10.0]).static_response([1.0, 0.0, 0.0])
    zero = vb.LumpedSystem([{"type": "mass", "name": "a", "mass": 0.0}], [{"type": "spring", "a": "a", "stiffness": 1.0}])
    with pytest.raises(vb.ConfigError, match=r"bodies\[0\].mass"):
        zero.analysis()


def test_step_bode_and_vehicle(tmp_path):
    s = vb.LumpedSystem([{"type": "mass", "name": "y", "mass": 2.0}],
                        [{"type": "spring", "a": "y", "stiffness": 50.0, "base_input": "u"},
                         {"type": "damper", "a": "y", "damping": 3.0, "base_input": "u"}])
    t, y = s.step_response(0, 1e-3, 20001)
    assert abs(y[-1, 0] - 1) < 1e-6
    s.bode(np.geomspace(0.01, 100, 200), path=str(tmp_path / "bode.png"))
    s.plot_step(0, 1e-3, 2000, path=str(tmp_path / "step.png"))
    assert (tmp_path / "bode.png").exists() and (tmp_path / "step.png").exists()
    # A quarter car built by hand becomes a generic vehicle.
    q = vb.LumpedSystem([{"type": "mass", "name": "body", "mass": 9000.0}, {"type": "mass", "name": "axle", "mass": 500.0}],
                        [{"type": "spring", "a": "body", "b": "axle", "stiffness": 4500.0},
                         {"type": "damper", "a": "body", "b": "axle", "damping": 2000.0}],
                        wheels=[{"body": "axle", "x_offset": 0.0, "tyre_stiffness": 60000.0}])
    v = q.vehicle_spec()
    assert v["type"] == "generic" and v["wheels"][0]["dof"] == 1
    assert abs(v["gravity_load"][0] + 9000 * 9.81) < 1e-9
