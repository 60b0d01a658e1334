"""Rail wagons and trains through the public Python API: built-ins by name, the core's rules
as ConfigErrors naming the field, a wagon on the FE bridge (from Python and from the TOML
example), left/right symmetry, a wheel out-of-roundness of order n at n v / (2 pi R) in the
contact force on the FE bridge, nonlinear Hertz loss of contact, a train of two wagons."""

import os

import numpy as np
import pytest

import vbikit as vb
from vbikit.spec import from_spec, to_spec

EXAMPLES = os.path.join(os.path.dirname(__file__), os.pardir, "examples")
G = 9.81


def bridge(length=30.0):
    return vb.Bridge(vb.Beam.uniform([length], 30, flexural_rigidity=5e10, mass_per_length=12000.0))


def share(w):
    return (w.body_mass / 8 + w.bogie_mass / 4 + w.wheelset_mass / 2) * G


def test_presets_by_name_and_overrides():
    names = vb.Wagon.presets()
    assert {"manchester_benchmark", "tram_105na", "stem_freight_loaded"} <= set(names)
    w = vb.Wagon.preset("manchester_benchmark")
    assert (w.body_mass, w.bogie_semi_spacing, w.axle_semi_spacing) == (32000.0, 9.5, 1.28)
    assert w.total_mass == 32000.0 + 2 * 2615.0 + 4 * 1813.0
    nl = vb.Wagon.preset("tram_105na", contact="nonlinear_hertz")
    assert nl.contact == "nonlinear_hertz" and nl.total_mass == pytest.approx(17000.0)
    with pytest.raises(vb.ConfigError) as e:
        vb.Wagon.preset("ice3")
    assert e.value.field == "preset" and "tram_105na" in e.value.rule
    with pytest.raises(vb.ConfigError) as e:
        vb.Wagon.preset("tram_105na", body_mas=1.0)
    assert e.value.field == "body_mas"


def test_the_cores_rules_name_the_field():
    w = vb.Wagon.preset("manchester_benchmark")
    import dataclasses
    with pytest.raises(vb.ConfigError) as e:
        dataclasses.replace(w, axle_semi_spacing=10.0)
    assert e.value.field == "axle_semi_spacing" and "bogie_semi_spacing" in e.value.rule
    with pytest.raises(vb.ConfigError) as e:
        dataclasses.replace(w, contact="hertz")
    assert e.value.field == "contact"
    with pytest.raises(vb.ConfigError) as e:
        dataclasses.replace(w, wheelset_mass=-1.0)
    assert e.value.field == "wheelset_mass"


def test_vehicle_model_weight_shares_and_dofs():
    w = vb.Wagon.preset("stem_passengers_heavy")
    m = vb.vehicle_model(w)
    assert len(m["dof_names"]) == 17 and m["dof_names"][9:11] == ["axle_1_left", "axle_1_right"]
    np.testing.assert_allclose(m["static_wheel_loads"], share(w), rtol=1e-12)
    y = [wh["y_offset"] for wh in m["wheels"]]
    assert y == [0.75, -0.75] * 4


def test_wagon_crosses_the_fe_bridge_from_python_and_from_toml():
    sim = vb.load_case(os.path.join(EXAMPLES, "rail", "tram_on_bridge.toml"))
    run = sim.vehicles[0]
    assert isinstance(run.vehicle, vb.Wagon) and run.vehicle.contact == "nonlinear_hertz"
    assert run.wheel_profiles == vb.Wagon.rail_profiles(0, 1)
    by_hand = vb.Simulation(
        bridge(), [vb.VehicleRun(vb.Wagon.preset("tram_105na", contact="nonlinear_hertz"), speed=11.111,
                                 approach_length=2.0, wheel_profiles=vb.Wagon.rail_profiles(0, 1))],
        time_step=2e-4, profiles=[vb.DippedJoint(12.0, 5e-4, 1.0), vb.DippedJoint(18.0, 5e-4, 1.0)])
    assert by_hand == sim
    assert from_spec(to_spec(sim)) == sim
    res = vb.simulate(sim)
    np.testing.assert_allclose(res.static_wheel_load, share(run.vehicle), rtol=1e-12)
    assert res.wheel_labels[:2] == ["axle 1 left", "axle 1 right"]
    assert not res.contact_lost.any()
    # The left joint (x = 12 m) is met first: the left front wheel's force departs from W first.
    f = res.contact_force[:, :2] - res.static_wheel_load[:2]
    first = [int(np.argmax(np.abs(f[:, k]) > 500.0)) for k in range(2)]
    assert 0 < first[0] < first[1]
    # Quasi-static-dominated crossing: the dynamic midspan peak is near its static one.
    assert 1.0 < res.daf_displacement[0] < 1.1


def test_symmetric_case_no_roll():
    w = vb.Wagon.preset("manchester_benchmark")
    sim = vb.Simulation(bridge(), [vb.VehicleRun(w, speed=20.0, approach_length=1.0)], time_step=1e-3,
                        profiles=[vb.Bump(5.0, 1.0, 0.005)])
    res = vb.simulate(sim)
    v = res.vehicles[0]
    names = list(v.dof_names)
    roll = v.displacement[:, [names.index(n) for n in names if n.endswith("roll")]]
    bounce = v.displacement[:, names.index("body_bounce")]
    assert np.abs(bounce).max() > 1e-4
    assert np.abs(roll).max() < 1e-12
    left = v.displacement[:, [names.index(f"axle_{k}_left") for k in range(1, 5)]]
    right = v.displacement[:, [names.index(f"axle_{k}_right") for k in range(1, 5)]]
    np.testing.assert_allclose(left, right, atol=1e-15)


def test_out_of_roundness_order_on_the_fe_bridge():
    # Axle 1's left wheel has a 10th-order polygonal wear of 30 um on R = 0.45 m; at 25 m/s it
    # excites 10 * 25 / (2 pi 0.45) = 88.4 Hz in that wheel's contact force on the bridge.
    n, v, radius = 10, 25.0, 0.45
    w = vb.Wagon.preset("manchester_benchmark")
    oor = vb.WheelIrregularity(radius=radius, orders=(n,), amplitudes=(3e-5,), phases=(0.0,))
    dt = 5e-4
    sim = vb.Simulation(bridge(60.0), [vb.VehicleRun(w, speed=v, approach_length=0.5,
                                                     wheel_profiles=(1, 0, 0, 0, 0, 0, 0, 0))],
                        time_step=dt, profiles=[vb.Smooth(), oor], duration=2.0)
    res = vb.simulate(sim)
    f = res.contact_force[200:, 0]
    freq, amp = vb.vibration.amplitude_spectrum(f - f.mean(), dt)
    expected = n * v / (2 * np.pi * radius)
    k = int(np.argmax(amp * (freq > 20.0)))  # above the bridge's and the body's modes
    assert abs(freq[k] - expected) <= freq[1], (freq[k], expected)


def test_nonlinear_hertz_loss_of_contact_is_flagged():
    # A 3 mm step down under the left rail at 30 m/s: the wheels fly off it one by one.
    w = vb.Wagon.preset("tram_105na", contact="nonlinear_hertz")
    sim = vb.Simulation(None, [vb.VehicleRun(w, speed=30.0, approach_length=1.0,
                                             wheel_profiles=vb.Wagon.rail_profiles(1, 0))],
                        time_step=2e-5, profiles=[vb.Smooth(), vb.Step(3.0, -3e-3)], duration=0.6)
    res = vb.simulate(sim)
    assert res.contact_lost.all()
    # Each left wheel lifts off as it reaches the step (the front wheel is at x = -1 m at
    # t = 0); its wheelset then rolls, and the right wheel of the same axle lifts later.
    t = res.first_loss_time[::2]
    x0 = np.array(w.wheel_offsets[::2])
    np.testing.assert_allclose(t, (3.0 + 1.0 - (x0 - x0[0])) / 30.0, atol=2 * 2e-5)
    assert np.all(res.first_loss_time[1::2] > t + 1e-3)
    assert np.all(res.contact_force >= 0.0)
    linear = vb.simulate(vb.Simulation(None, [vb.VehicleRun(vb.Wagon.preset("tram_105na"), speed=30.0,
                                                            approach_length=1.0, wheel_profiles=vb.Wagon.rail_profiles(1, 0))],
                                       time_step=2e-5, profiles=[vb.Smooth(), vb.Step(3.0, -3e-3)], duration=0.6))
    assert linear.contact_force.min() < 0.0  # the linearised contact pulls instead


def test_train_of_two_wagons():
    a, b = vb.Wagon.preset("tram_105na"), vb.Wagon.preset("stem_freight_loaded")
    train = vb.Train([(a, 0.0), (b, 16.0)], speed=15.0, approach_length=1.0)
    sim = vb.Simulation(bridge(), train, time_step=1e-3)
    assert len(sim.vehicles) == 2 and sim.vehicles[1].approach_length == 17.0
    res = vb.simulate(sim)
    assert res.n_wheels == 16
    np.testing.assert_allclose(res.wheel_position[:, 0] - res.wheel_position[:, 8], 16.0, atol=1e-9)
    np.testing.assert_allclose(res.static_wheel_load[:8], share(a), rtol=1e-12)
    np.testing.assert_allclose(res.static_wheel_load[8:], share(b), rtol=1e-12)
    with pytest.raises(vb.ConfigError) as e:
        vb.Train([(a, -1.0)], speed=15.0)
    assert e.value.field == "wagons[0].offset"


def test_train_from_toml():
    sim = vb.load_case(os.path.join(EXAMPLES, "rail", "two_wagon_train.toml"))
    a, b = vb.Wagon.preset("manchester_benchmark"), vb.Wagon.preset("stem_freight_loaded")
    expected = vb.Simulation(bridge(), vb.Train([(a, 0.0), (b, 25.0)], speed=20.0, approach_length=1.0),
                             time_step=5e-4)
    assert sim == expected
    assert [r.approach_length for r in sim.vehicles] == [1.0, 26.0]
    with pytest.raises(vb.ConfigError) as e:
        from_spec({"time_step": 1e-3, "trains": [{"speed": 10.0, "wagons": [{"offset": 1.0, "wagon": {"preset": "x"}}]}]})
    assert e.value.field == "trains[0].wagons[0].wagon.preset"


def test_total_mass_lives_in_the_core():
    # A wagon's total mass is its parts' (body, two bogies, four wheelsets), as the core's
    # built model says; a half car's is what its wheels carry: 9000 kg sprung + 2 x 500 kg.
    w = vb.Wagon.preset("stem_freight_loaded")
    assert vb.vehicle_model(w)["total_mass"] == w.total_mass == w.body_mass + 2 * w.bogie_mass + 4 * w.wheelset_mass
    assert vb.vehicle_model(vb.cases.half_car_10t())["total_mass"] == pytest.approx(10000.0, rel=1e-14)
