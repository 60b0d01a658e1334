"""The reference path of a track run (``Track(method="reference")``: the original recurrence as
written) through the public Python API: an accelerating load on a Kelvin rail against the
steady moving-load deflection at low speed (Hetenyi's static value), the same numbers as the
fast path at constant speed, an entry time as a shift, and the refusals naming the field."""

import numpy as np
import pytest

import vbikit as vb

EI, M, K, C = 6.4e6, 60.0, 5e7, 1.2e5          # rail on a damped Kelvin foundation
KELVIN = {"type": "kelvin_rail", "bending_stiffness": EI, "mass_per_length": M,
          "foundation_stiffness": K, "foundation_damping": C}
LAM = (K / (4 * EI)) ** 0.25
HETENYI = 1e5 * LAM / (2 * K)                  # F lambda / (2k), downward [m]


def run(track, speed, dt=2e-4, duration=0.3, entry_time=0.0, scheme=None):
    r = vb.VehicleRun(vb.MovingForce(load=1e5), speed=speed, entry_time=entry_time)
    return vb.simulate(vb.Simulation(None, [r], time_step=dt, duration=duration,
                                     scheme=scheme or vb.CentralDifference(), track=track))


def field_of(e):
    return e.value.field


def test_accelerating_load_starts_static_and_stays_quasi_static():
    # 0 -> 12 m/s in 0.3 s: alpha = v / v_cr <= 0.016, so the steady moving-load deflection is
    # Hetenyi's within (1 - alpha^2)^-1/2 - 1 < 1.3e-4.
    track = vb.Track(rail=KELVIN, kernel_duration=0.03, method="reference")
    res = run(track, vb.SpeedHistory(time=[0.0, 0.3], speed=[0.0, 12.0]))
    w = -res.deflection_under_wheel[:, 0]
    assert abs(w[0] - HETENYI) < 1e-6 * HETENYI
    assert np.max(np.abs(w - HETENYI)) < 1e-3 * HETENYI
    x = res.wheel_position[:, 0]
    assert abs((x[-1] - x[0]) - 0.5 * 40.0 * 0.3 ** 2) < 1e-9      # s = a t^2 / 2, a = 40 m/s^2


def test_same_numbers_as_the_fast_path_at_constant_speed():
    a = run(vb.Track(rail=KELVIN, kernel_duration=0.03, method="reference"), 20.0, duration=0.05)
    b = run(vb.Track(rail=KELVIN, kernel_duration=0.03), 20.0, duration=0.05)
    assert np.max(np.abs(a.deflection_under_wheel - b.deflection_under_wheel)) < 1e-12 * HETENYI


def test_entry_time_is_a_shift_and_the_fast_path_names_the_option():
    track = vb.Track(rail=KELVIN, kernel_duration=0.03, method="reference")
    hist = vb.SpeedHistory(time=[0.0, 0.2], speed=[2.0, 10.0])
    a = run(track, hist, duration=0.2)
    b = run(track, hist, duration=0.24, entry_time=0.04)
    shift = 200
    assert np.max(np.abs(a.deflection_under_wheel[:, 0] - b.deflection_under_wheel[shift:, 0])) < 1e-12 * HETENYI
    with pytest.raises(vb.ConfigError) as e:
        run(vb.Track(rail=KELVIN, kernel_duration=0.03), 10.0, entry_time=0.04)
    assert field_of(e) == "vehicles[0].entry_time" and 'track.method = "reference"' in e.value.rule
    with pytest.raises(vb.ConfigError) as e:
        run(track, 10.0, scheme=vb.Newmark())
    assert field_of(e) == "scheme" and "central_difference" in e.value.rule
    with pytest.raises(vb.ConfigError) as e:
        vb.Track(rail=KELVIN, method="exact")
    assert field_of(e) == "method"


def test_braking_example_case_round_trips():
    import os
    path = os.path.join(os.path.dirname(__file__), os.pardir, "examples", "rail", "tram_braking.toml")
    sim = vb.load_case(path)
    assert sim.track.method == "reference" and sim.n_wheels == 8
    assert isinstance(sim.vehicles[0].speed, vb.SpeedHistory)
    again = vb.from_spec(vb.to_spec(sim))
    assert vb.to_json(again) == vb.to_json(sim)
