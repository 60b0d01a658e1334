"""Issue 3 profiles in TOML cases and dict specs: every road/rail/wheel profile type written by
hand in TOML gives the same Simulation, the same core JSON and bitwise the same simulate()
result as the case built from Python objects (same seeds); save_case round trips; the shipped
ISO class C quarter-car example loads, runs and its road fits class C."""

import os

import numpy as np
import pytest

import vbikit as vb
from vbikit.spec import from_spec, to_json, to_spec

EXAMPLES = os.path.join(os.path.dirname(__file__), os.pardir, "examples")

ISO = dict(class_="C", length=260.0, x_start=-10.0, spacing=0.05, n_harmonics=200, seed=7)

CASE_TOML = '''
name = "all issue 3 profiles"
time_step = 2e-3
duration = 20.0

[[profiles]]                          # 0: left track
type = "iso8608"
class = "C"
length = 260.0
x_start = -10.0
spacing = 0.05
n_harmonics = 200
seed = 7

[[profiles]]                          # 1: right track, constant coherence
type = "iso8608"
class = "C"
length = 260.0
x_start = -10.0
spacing = 0.05
n_harmonics = 200
seed = 7
track = { side = "right", coherence = { type = "constant", value = 0.8 } }

[[profiles]]                          # 2: right track, exponential coherence (subtable form)
type = "iso8608"
class = "C"
length = 260.0
x_start = -10.0
spacing = 0.05
n_harmonics = 200
seed = 7
[profiles.track]
side = "right"
[profiles.track.coherence]
type = "exponential"
n_c = 0.2

[[profiles]]                          # 3: right track identical, fft
type = "iso8608"
gd_n0 = 1e-4
length = 260.0
x_start = -10.0
spacing = 0.05
method = "fft"
seed = 7
track = { side = "right", coherence = { type = "identical" } }

[[profiles]]                          # 4: right track independent (the default coherence)
type = "iso8608"
class = "C"
length = 260.0
x_start = -10.0
spacing = 0.05
n_harmonics = 200
seed = 7
track = { side = "right" }

[[profiles]]                          # 5: FRA class 4 rail
type = "rail_irregularity"
spectrum = "fra"
class = 4
length = 260.0
x_start = -10.0
spacing = 0.25
seed = 3
sample = 2

[[profiles]]                          # 6: seed 001 deck with its local defects
type = "sum"
[[profiles.parts]]
type = "deck_roughness"
s_omega0 = 16e-6
h0 = 0.01
length = 260.0
x_start = -10.0
spacing = 0.05
seed = 11
[[profiles.parts]]
type = "bump"
start = 50.0
length = 0.4
height = -0.02
[[profiles.parts]]
type = "step"
position = 120.0
height = 0.005
[[profiles.parts]]
type = "ramp"
start = 150.0
length = 3.0
height = -0.01
[[profiles.parts]]
type = "dipped_joint"
position = 80.0
depth = 0.002
length = 0.6

[[profiles]]                          # 7: seed 004 filtered white noise
type = "filtered_white_noise"
g0 = 6e-6
speed = 10.0
f0 = 0.06
dt = 0.005
duration = 26.0
x_start = -10.0
seed = 5

[[profiles]]                          # 8: wheel out-of-roundness + flat on a German rail
type = "wheel"
radius = 0.46
orders = [1, 3, 8]
amplitudes = [1e-4, 3e-5, 1e-5]
x_ref = -10.0
seed = 4
[[profiles.flats]]
length = 0.05
angle = 1.0
[profiles.profile]
type = "rail_irregularity"
spectrum = "german_high"
length = 260.0
x_start = -10.0
spacing = 0.1
seed = 9

[[profiles]]                          # 9: contact patch over an ISO road
type = "contact_patch"
length = 0.2
spacing = 0.01
[profiles.profile]
type = "iso8608"
class = "D"
length = 260.0
x_start = -10.0
spacing = 0.05
n_harmonics = 200
seed = 8

[[vehicles]]
speed = 10.0
wheel_profiles = [0]
vehicle = { type = "quarter_car_2", sprung_mass = 195.5, unsprung_mass = 25.35, suspension_stiffness = 30000.0, suspension_damping = 1000.0, tyre_stiffness = 181000.0 }

[[vehicles]]
speed = 10.0
wheel_profiles = [1]
vehicle = { type = "quarter_car_2", sprung_mass = 195.5, unsprung_mass = 25.35, suspension_stiffness = 30000.0, suspension_damping = 1000.0, tyre_stiffness = 181000.0 }

[[vehicles]]
speed = 10.0
wheel_profiles = [2]
vehicle = { type = "quarter_car_2", sprung_mass = 195.5, unsprung_mass = 25.35, suspension_stiffness = 30000.0, suspension_damping = 1000.0, tyre_stiffness = 181000.0 }

[[vehicles]]
speed = 10.0
wheel_profiles = [3]
vehicle = { type = "quarter_car_2", sprung_mass = 195.5, unsprung_mass = 25.35, suspension_stiffness = 30000.0, suspension_damping = 1000.0, tyre_stiffness = 181000.0 }

[[vehicles]]
speed = 10.0
wheel_profiles = [4]
vehicle = { type = "quarter_car_2", sprung_mass = 195.5, unsprung_mass = 25.35, suspension_stiffness = 30000.0, suspension_damping = 1000.0, tyre_stiffness = 181000.0 }

[[vehicles]]
speed = 10.0
wheel_profiles = [5]
vehicle = { type = "quarter_car_2", sprung_mass = 195.5, unsprung_mass = 25.35, suspension_stiffness = 30000.0, suspension_damping = 1000.0, tyre_stiffness = 181000.0 }

[[vehicles]]
speed = 10.0
wheel_profiles = [6]
vehicle = { type = "quarter_car_2", sprung_mass = 195.5, unsprung_mass = 25.35, suspension_stiffness = 30000.0, suspension_damping = 1000.0, tyre_stiffness = 181000.0 }

[[vehicles]]
speed = 10.0
wheel_profiles = [7]
vehicle = { type = "quarter_car_2", sprung_mass = 195.5, unsprung_mass = 25.35, suspension_stiffness = 30000.0, suspension_damping = 1000.0, tyre_stiffness = 181000.0 }

[[vehicles]]
speed = 10.0
wheel_profiles = [8]
vehicle = { type = "quarter_car_2", sprung_mass = 195.5, unsprung_mass = 25.35, suspension_stiffness = 30000.0, suspension_damping = 1000.0, tyre_stiffness = 181000.0 }

[[vehicles]]
speed = 10.0
wheel_profiles = [9]
vehicle = { type = "quarter_car_2", sprung_mass = 195.5, unsprung_mass = 25.35, suspension_stiffness = 30000.0, suspension_damping = 1000.0, tyre_stiffness = 181000.0 }
'''


def python_case():
    right = lambda coh: dict(ISO, track={"side": "right", "coherence": coh})  # noqa: E731
    profiles = [
        vb.Iso8608(**ISO),
        vb.Iso8608(**right({"type": "constant", "value": 0.8})),
        vb.Iso8608(**right({"type": "exponential", "n_c": 0.2})),
        vb.Iso8608(gd_n0=1e-4, length=260.0, x_start=-10.0, spacing=0.05, method="fft", seed=7,
                   track={"side": "right", "coherence": {"type": "identical"}}),
        vb.Iso8608(**dict(ISO, track={"side": "right"})),
        vb.RailIrregularity(spectrum="fra", class_=4, length=260.0, x_start=-10.0, spacing=0.25, seed=3, sample=2),
        vb.DeckRoughness(s_omega0=16e-6, h0=0.01, length=260.0, x_start=-10.0, spacing=0.05, seed=11)
        + vb.Bump(50.0, 0.4, -0.02) + vb.Step(120.0, 0.005) + vb.Ramp(150.0, 3.0, -0.01)
        + vb.DippedJoint(80.0, 0.002, 0.6),
        vb.FilteredWhiteNoise(g0=6e-6, speed=10.0, f0=0.06, dt=0.005, duration=26.0, x_start=-10.0, seed=5),
        vb.WheelIrregularity(radius=0.46, orders=(1, 3, 8), amplitudes=(1e-4, 3e-5, 1e-5), x_ref=-10.0, seed=4,
                             flats=({"length": 0.05, "angle": 1.0},),
                             profile=vb.RailIrregularity(spectrum="german_high", length=260.0, x_start=-10.0,
                                                         spacing=0.1, seed=9)),
        vb.ContactPatch(vb.Iso8608(**dict(ISO, class_="D", seed=8)), length=0.2, spacing=0.01),
    ]
    car = vb.QuarterCar2Dof(195.5, 25.35, 30000.0, 1000.0, 181000.0)
    runs = [vb.VehicleRun(car, 10.0, wheel_profiles=(k,)) for k in range(len(profiles))]
    return vb.Simulation(None, runs, 2e-3, profiles=profiles, duration=20.0)


def test_toml_case_equals_python_objects_and_simulates_bitwise(tmp_path):
    path = tmp_path / "roads.toml"
    path.write_text(CASE_TOML)
    from_toml = vb.load_case(path)
    built = python_case()
    assert from_toml == built
    assert to_json(from_toml) == to_json(built)
    a, b = vb.simulate(from_toml), vb.simulate(built)
    arrays_a, arrays_b = a._arrays(), b._arrays()
    assert arrays_a.keys() == arrays_b.keys()
    for k in arrays_a:
        assert arrays_a[k].tobytes() == arrays_b[k].tobytes(), k
    # the runs did feel their roads: every profile moves its car (unsprung DOF), differently
    unsprung = [v.displacement[:, 1] for v in a.vehicles]
    assert all(np.std(u) > 1e-5 for u in unsprung)
    assert len({u.tobytes() for u in unsprung}) == len(unsprung)


def test_dict_spec_and_save_case_round_trip(tmp_path):
    sim = python_case()
    assert from_spec(to_spec(sim)) == sim
    path = tmp_path / "saved.toml"
    vb.save_case(sim, path)
    back = vb.load_case(path)
    assert back == sim and to_json(back) == to_json(sim)
    d = to_spec(sim)["profiles"]
    assert d[5]["class"] == 4 and "class_" not in d[5]
    assert d[8]["profile"]["type"] == "rail_irregularity" and d[8]["flats"] == [{"length": 0.05, "angle": 1.0}]
    assert d[2]["track"] == {"side": "right", "coherence": {"type": "exponential", "n_c": 0.2}}


def test_class_is_spelled_class_in_cases():
    d = to_spec(python_case())
    d["profiles"] = [dict(d["profiles"][0], class_="C")]
    d["profiles"][0].pop("class")
    d["vehicles"] = d["vehicles"][:1]
    with pytest.raises(vb.ConfigError) as e:
        from_spec(d)
    assert e.value.field == "profiles[0].class_"


def test_iso_class_c_example():
    sim = vb.load_case(os.path.join(EXAMPLES, "iso_class_c_quarter_car.toml"))
    road = vb.Iso8608(class_="C", length=1000.0, x_start=-10.0, spacing=0.05, n_harmonics=1000, seed=2024)
    car = vb.QuarterCar2Dof(195.5, 25.35, 30000.0, 1000.0, 181000.0, 0.0)
    assert sim == vb.Simulation(None, [vb.VehicleRun(car, 10.0)], 1e-3, profiles=[road], duration=60.0)
    cls, gd = vb.fit_iso8608_class(road.samples()[1], 0.05)
    assert cls == "C", gd
    res = vb.simulate(sim)
    # The tyre follows the road: contact force = k_t (unsprung - r) about the static load
    # (compression positive), and its static mean is the corner weight (m_s + m_u) g.
    x = res.wheel_position[:, 0]
    r = vb.evaluate_profile(road, x)[0]
    zu = res.vehicles[0].displacement[:, 1]
    p = res.contact_force[:, 0]
    g = (195.5 + 25.35) * 9.81
    np.testing.assert_allclose(p, g - 181000.0 * (zu - r), rtol=0, atol=1e-6 * g)
    assert abs(np.mean(p) / g - 1) < 0.01
    assert np.min(p) > 0  # the tyre keeps contact at 10 m/s
