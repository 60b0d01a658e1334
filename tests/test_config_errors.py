"""Every bad input a named ConfigError (issue 11 items 3-8): memory estimates instead of
aborts, input errors instead of panics, ConfigErrors instead of other exception types, field
paths for what the core's parser refuses, and `validate` (what `vbikit check` runs) refusing
whatever `simulate` refuses."""

import re

import numpy as np
import pytest

import vbikit as vb
from vbikit import cases
from vbikit.errors import ConfigError


def raises_at(field, match=None):
    return pytest.raises(ConfigError, match="^" + re.escape(field) + r" = " + (match or ""))


def road_run(profile, memory_limit=None, **kw):
    """A quarter car on a rigid road over ``profile`` (from x = 0)."""
    car = vb.QuarterCar1Dof(1e4, 1e4, 2e3)
    return vb.Simulation(None, [vb.VehicleRun(car, 10.0)], 1e-3, profiles=[profile], duration=1.0,
                         memory_limit=memory_limit, **kw)


# --- item 3: allocations estimated and refused, naming the field and the bytes ----------------

def test_iso_spacing_that_would_need_terabytes_is_refused_naming_spacing():
    road = vb.Iso8608(length=200, class_="C", x_start=-50, spacing=1e-9)
    with raises_at("profiles[0].spacing", r".*needs about [0-9.]+e\d+ bytes.*memory limit"):
        vb.validate(road_run(road))
    with raises_at("profile.spacing", r".*bytes"):
        vb.evaluate_profile(road, [0.0])


def test_filtered_noise_over_a_billion_seconds_is_refused_naming_duration():
    noise = vb.FilteredWhiteNoise(g0=6e-6, speed=10.0, f0=0.06, dt=1e-3, duration=1e9)
    with raises_at("profiles[0].duration", r".*1\.0000e12 samples.*bytes"):
        vb.simulate(road_run(noise))


def test_a_trillion_harmonics_are_refused_naming_n_harmonics():
    with raises_at("profiles[0].n_harmonics", r".*bytes"):
        vb.validate(road_run(vb.Iso8608(length=100.0, class_="C", n_harmonics=10 ** 12)))


def test_a_recording_over_the_limit_is_refused_by_check_and_run_alike():
    # 181 000 s at 1 ms: 1.8e8 steps, the recorder's histories alone are ~16 GB.
    sim = vb.Simulation(None, [vb.VehicleRun(vb.QuarterCar1Dof(1e4, 1e4, 2e3), 10.0)], 1e-3, duration=181000.0,
                        memory_limit=4 * 2 ** 30)
    with raises_at("duration", r".*recording 181000000 steps.*bytes"):
        vb.validate(sim)
    with raises_at("duration", r".*recording"):
        vb.simulate(sim, progress=False)


def test_the_limit_is_the_users_to_raise():
    road = vb.Iso8608(length=200.0, class_="C", spacing=0.05)
    with raises_at("profiles[0].spacing", r".*memory limit of 1\.0000e3 bytes"):
        vb.validate(road_run(road, memory_limit=1e3))
    info = vb.validate(road_run(road, memory_limit=1e9))
    assert info["n_steps"] == 1000 and 0 < info["estimated_bytes"] < 1e9 and info["memory_limit"] == 1e9
    assert vb.validate(road_run(road))["memory_limit"] == pytest.approx(vb.default_memory_limit())
    with raises_at("memory_limit"):  # the core's rule
        vb.validate(road_run(road, memory_limit=-1.0))


def test_an_allocation_the_machine_cannot_make_is_a_memory_error_not_an_abort():
    # The limit raised to 1e30 bytes: the estimate passes, the reservation of ~1e13 bytes fails.
    road = vb.Iso8608(length=200, class_="C", x_start=-50, spacing=1e-9)
    with pytest.raises(MemoryError):
        vb.validate(road_run(road, memory_limit=1e30))


def test_beam_uniform_refuses_absurd_element_counts_before_building():
    with raises_at("elements_per_span", r".*a beam of 2147483648 elements.*bytes"):
        vb.Beam.uniform([100.0], 2 ** 31, 156e9, 3000.0)
    beam = vb.Beam.uniform([40.0, 40.0], 3, 156e9, 3000.0)
    assert beam.node_x.tolist() == [0.0, 40 / 3, 80 / 3, 40.0, 40 + 40 / 3, 40 + 80 / 3, 80.0]
    assert [s.node for s in beam.supports] == [0, 3, 6]


# --- item 4: what used to panic is an input error ---------------------------------------------

def test_n_harmonics_two_to_the_63_is_a_config_error():
    with raises_at("profiles[0].n_harmonics"):
        vb.validate(road_run(vb.Iso8608(length=100.0, class_="C", n_harmonics=2 ** 63)))


def test_a_contact_patch_longer_than_its_profile_is_a_config_error():
    patch = vb.ContactPatch(vb.Iso8608(length=54, class_="F", x_start=-21), length=1e20)
    with raises_at("profiles[0].length", r".*too short for this patch"):
        vb.validate(road_run(patch))


# --- item 5: wrong types are ConfigErrors naming the field, the value and the rule ------------

CAR = dict(sprung_mass=9000, front_distance=1.75, rear_distance=1.75, front_unsprung_mass=500,
           rear_unsprung_mass=500, front_suspension_stiffness=4500, rear_suspension_stiffness=4500,
           front_suspension_damping=2000, rear_suspension_damping=2000, front_tyre_stiffness=60000,
           rear_tyre_stiffness=60000)


@pytest.mark.parametrize("field, make", [
    ("supports", lambda: vb.Beam([0.0, 10.0], 1e9, 100.0, 5)),
    ("supports", lambda: vb.Beam([0.0, 10.0], 1e9, 100.0, None)),
    ("modes", lambda: vb.Rayleigh(modes=5)),
    ("profiles", lambda: vb.Simulation(None, [vb.VehicleRun(vb.HalfCar(**CAR), 10.0)], 1e-3, profiles=5,
                                       duration=1.0)),
    ("wheel_profiles", lambda: vb.VehicleRun(vb.HalfCar(**CAR), 10.0, wheel_profiles=0)),
    ("wheels", lambda: vb.GenericVehicle([[1.0]], [[0.0]], [[0.0]], [-9.81], wheels=5)),
    ("parts", lambda: vb.Sum(5)),
    ("orders", lambda: vb.WheelIrregularity(0.45, orders=5)),
    ("mass", lambda: vb.GenericVehicle("abc", [[0.0]], [[0.0]], [-9.81], (vb.Wheel(0.0, 0, 1e6),))),
    ("mass", lambda: vb.GenericVehicle([[1.0, 0.0], [0.0]], [[0.0]], [[0.0]], [-9.81], (vb.Wheel(0.0, 0, 1e6),))),
    ("n_harmonics", lambda: vb.Iso8608(length=100.0, class_="C", n_harmonics=float("nan"))),
    ("n_harmonics", lambda: vb.Iso8608(length=100.0, class_="C", n_harmonics=float("inf"))),
    ("n_harmonics", lambda: vb.Iso8608(length=100.0, class_="C", n_harmonics=None)),
    ("rear_distance", lambda: vb.HalfCar(**{**CAR, "rear_distance": None})),
    ("all_nodes", lambda: vb.Outputs(all_nodes="yes")),
    ("energy", lambda: vb.Outputs(energy=1)),
])
def test_wrong_types_are_named_config_errors(field, make):
    with raises_at(field):
        make()


def test_pitch_inertia_none_still_means_the_cores_default():
    assert vb.HalfCar(**CAR, pitch_inertia=None).pitch_inertia is None


# --- item 6: what the core's parser would refuse is named ---------------------------------------

@pytest.mark.parametrize("field, make", [
    ("n_harmonics", lambda: vb.Iso8608(length=100.0, class_="C", n_harmonics=1.5)),
    ("seed", lambda: vb.Iso8608(length=100.0, class_="C", seed=True)),
    ("seed", lambda: vb.Iso8608(length=100.0, class_="C", seed=2 ** 64)),
    ("sample", lambda: vb.FilteredWhiteNoise(6e-6, 10.0, 0.06, 1e-2, 10.0, sample=2 ** 64)),
    ("every", lambda: vb.Outputs(every=2 ** 64)),
])
def test_values_beyond_the_cores_types_are_refused_in_python_naming_the_field(field, make):
    with raises_at(field):
        make()


def test_the_cores_parser_names_the_path_of_what_it_cannot_read():
    core = pytest.importorskip("vbikit._core")
    spec = vb.to_spec(cases.half_car_100m_bridge())
    spec["outputs"]["every"] = 2 ** 64
    with raises_at("outputs.every", r"18446744073709551616: cannot be read: .*u64|.*usize"):
        core.validate(__import__("json").dumps(spec))
    spec = vb.to_spec(cases.half_car_100m_bridge())
    spec["time_step"] = "abc"
    with raises_at("time_step", r"'\"abc\"': cannot be read: invalid type"):
        core.validate(__import__("json").dumps(spec))


def test_modal_form_beyond_the_free_dofs_names_bridge_form_n_modes():
    beam = vb.Beam.uniform([10.0], 1, 1e9, 100.0)  # 2 nodes, pinned-pinned: 2 free DOFs
    sim = vb.Simulation(vb.Bridge(beam, vb.Modal(6)), [vb.VehicleRun(vb.MovingForce(1e3), 10.0)], 1e-3)
    with raises_at("bridge.form.n_modes", r".*free DOFs"):
        vb.validate(sim)


def test_nan_in_a_field_whose_rule_is_the_cores_is_named():
    road = vb.Iso8608(length=100.0, class_="C", waviness=float("nan"))
    with raises_at("profiles[0].waviness", "nan: must be finite"):
        vb.validate(road_run(road))


# --- item 8: validate refuses what simulate refuses ---------------------------------------------

def test_validate_refuses_the_stability_limit_rayleigh_modes_and_profile_coverage():
    base = cases.half_car_100m_bridge()
    cd = vb.Simulation(base.bridge, base.vehicles, 0.05, scheme=vb.CentralDifference())
    with raises_at("time_step", r".*stability limit"):
        vb.validate(cd)
    beam = vb.Beam.uniform([10.0], 1, 1e9, 100.0, damping=vb.Rayleigh((1, 5), (0.02, 0.02)))
    sim = vb.Simulation(vb.Bridge(beam), [vb.VehicleRun(vb.MovingForce(1e3), 10.0)], 1e-3)
    with pytest.raises(ConfigError, match=r"^bridge\.beam\.damping"):
        vb.validate(sim)
    short = vb.Sampled([0.0, 0.01, 0.0], spacing=1.0)
    with raises_at("profiles[0]", r".*too short"):
        vb.validate(road_run(short))
    info = vb.validate(base)
    assert info["n_steps"] == 10350 and info["duration"] == pytest.approx(10.35)
