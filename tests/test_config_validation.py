"""Configuration objects refuse invalid values before any computation, naming the dotted
field path (as the Rust validators do), the value and the rule. The classes coerce types;
the rules that live in the core are reached through ``vb.validate`` (those tests need the
compiled core, as ``vb.validate`` does)."""

import math
import pickle
import re

import numpy as np
import pytest

import vbikit as vb
from vbikit import ConfigError
from vbikit.cases import half_car_10t, half_car_100m_bridge
from vbikit.spec import from_spec, to_spec


def half_car(**kw):
    base = dict(sprung_mass=9000.0, front_distance=1.75, rear_distance=1.75,
                front_unsprung_mass=500.0, rear_unsprung_mass=500.0,
                front_suspension_stiffness=4500.0, rear_suspension_stiffness=4500.0,
                front_suspension_damping=2000.0, rear_suspension_damping=2000.0,
                front_tyre_stiffness=60000.0, rear_tyre_stiffness=60000.0)
    base.update(kw)
    return vb.HalfCar(**base)


def case_dict():
    """The seed 000 case as the core's JSON dict (what TOML files hold)."""
    return to_spec(half_car_100m_bridge())


def raises_at(path):
    return pytest.raises(ConfigError, match="^" + re.escape(path) + " = ")


def on_the_bridge(*runs, **kw):
    """The seed case's bridge with these runs (dt 1 ms): a whole run for ``vb.validate``."""
    return vb.Simulation(half_car_100m_bridge().bridge, list(runs), kw.pop("time_step", 1e-3), **kw)


# --- the error itself --------------------------------------------------------------------------

def test_config_error_message_attributes_and_pickle():
    err = ConfigError("vehicles[0].vehicle.sprung_mass", -1.0, "must be finite and > 0")
    assert isinstance(err, ValueError)
    assert str(err) == "vehicles[0].vehicle.sprung_mass = -1.0: must be finite and > 0"
    assert (err.field, err.value, err.rule) == ("vehicles[0].vehicle.sprung_mass", -1.0, "must be finite and > 0")
    again = pickle.loads(pickle.dumps(err))
    assert str(again) == str(err) and again.field == err.field
    assert str(ConfigError("x", "-1", "r")) == "x = '-1': r"  # the core passes values as text
    assert err.with_prefix("a").field == "a.vehicles[0].vehicle.sprung_mass"
    assert ConfigError("[2].node", 3, "r").with_prefix("supports").field == "supports[2].node"


def test_solver_error_carries_step_and_time():
    err = vb.SolverError("state is NaN", 120, 0.12)
    assert isinstance(err, RuntimeError)
    assert (err.step, err.time) == (120, 0.12) and "NaN" in str(err)


# --- masses, stiffnesses, lengths, EI ------------------------------------------------------------

@pytest.mark.parametrize("bad", [0.0, -9000.0, math.nan, math.inf])
def test_sprung_mass_must_be_positive(bad):
    with raises_at("sprung_mass"):
        half_car(sprung_mass=bad)
    d = case_dict()
    d["vehicles"][0]["vehicle"]["sprung_mass"] = bad
    with raises_at("vehicles[0].vehicle.sprung_mass"):
        from_spec(d)


@pytest.mark.parametrize("cls,kw,field", [
    (vb.QuarterCar1Dof, dict(mass=0.0, stiffness=1e4), "mass"),
    (vb.QuarterCar1Dof, dict(mass=1e4, stiffness=-1.0), "stiffness"),
    (vb.QuarterCar2Dof, dict(sprung_mass=4500, unsprung_mass=math.nan, suspension_stiffness=1, suspension_damping=0,
                          tyre_stiffness=1), "unsprung_mass"),
    (vb.QuarterCar2Dof, dict(sprung_mass=4500, unsprung_mass=500, suspension_stiffness=0.0, suspension_damping=0,
                          tyre_stiffness=1), "suspension_stiffness"),
    (vb.QuarterCar2Dof, dict(sprung_mass=4500, unsprung_mass=500, suspension_stiffness=1, suspension_damping=-1,
                          tyre_stiffness=1), "suspension_damping"),
    (vb.MovingMass, dict(mass=-1.0), "mass"),
    (vb.MovingForce, dict(load=0.0), "load"),
    # a wheel's rules are the core's, checked with its vehicle
    (vb.GenericVehicle, dict(mass=[[1.0]], damping=[[0.0]], stiffness=[[0.0]], gravity_load=[-9.81],
                             wheels=[vb.Wheel(x_offset=0.0, dof=0, tyre_stiffness=0.0)]), "wheels[0].tyre_stiffness"),
])
def test_builtin_vehicle_parameters(cls, kw, field):
    with raises_at(field):
        cls(**kw)


def test_half_car_tyre_and_pitch_inertia():
    with raises_at("rear_tyre_stiffness"):
        half_car(rear_tyre_stiffness=0.0)
    with raises_at("pitch_inertia"):
        half_car(pitch_inertia=-5.0)
    assert half_car(pitch_inertia=None).pitch_inertia is None


def test_rigid_truck_per_axle_values():
    kw = dict(body_mass=2e4, pitch_inertia=1e5, axle_offsets=[3.0, -1.0, -2.3], unsprung_masses=800.0,
              suspension_stiffness=[1e6, 2e6, 2e6], suspension_damping=1e4, tyre_stiffness=3e6)
    truck = vb.RigidTruck(**kw)
    assert truck.n_wheels == 3 and truck.unsprung_masses.tolist() == [800.0] * 3
    with raises_at("suspension_stiffness[1]"):
        vb.RigidTruck(**{**kw, "suspension_stiffness": [1e6, 0.0, 2e6]})
    with raises_at("tyre_stiffness"):
        vb.RigidTruck(**{**kw, "tyre_stiffness": [1e6, 1e6]})
    with raises_at("axle_offsets[2]"):
        vb.RigidTruck(**{**kw, "axle_offsets": [3.0, -1.0, 0.5]})
    with raises_at("axle_offsets[1]"):
        vb.RigidTruck(**{**kw, "axle_offsets": [3.0, 3.0, -1.0]})
    with raises_at("axle_offsets"):
        vb.RigidTruck(**{**kw, "axle_offsets": [3.0, 2.0, 1.0]})      # CG behind the last axle
    with raises_at("axle_offsets"):
        vb.RigidTruck(**{**kw, "axle_offsets": [3.0]})
    with raises_at("body_mass"):
        vb.FullCar(0.0, 375.2, 768.8, 1.1161, 1.2319, 0.649, 0.628, 25.35, 68.8, 3e4, 3.25e4, 1e3, 1e3,
                   1.81e5, 1.81e5)


def test_generic_vehicle_matrices():
    m = np.diag([1000.0, 100.0])
    k = np.array([[1e4, -1e4], [-1e4, 1e4]])
    wheels = [vb.Wheel(0.0, dof=1, tyre_stiffness=1e5)]
    v = vb.GenericVehicle(m, np.zeros((2, 2)), k, [-9810.0, -981.0], wheels)
    assert v.n_wheels == 1
    with raises_at("mass"):
        vb.GenericVehicle(np.diag([1000.0, 0.0]), np.zeros((2, 2)), k, [0, 0], wheels)
    with raises_at("stiffness"):
        vb.GenericVehicle(m, np.zeros((2, 2)), np.array([[1.0, 2.0], [0.0, 1.0]]), [0, 0], wheels)
    with raises_at("damping"):
        vb.GenericVehicle(m, np.zeros((3, 3)), k, [0, 0], wheels)
    with raises_at("gravity_load"):
        vb.GenericVehicle(m, np.zeros((2, 2)), k, [0.0], wheels)
    with raises_at("wheels[0].dof"):
        vb.GenericVehicle(m, np.zeros((2, 2)), k, [0, 0], [vb.Wheel(0.0, dof=2, tyre_stiffness=1e5)])
    with raises_at("wheels"):
        vb.GenericVehicle(m, np.zeros((2, 2)), k, [0, 0], [])


def test_generic_wheels_must_be_ordered_front_to_rear():
    m = np.diag([1000.0, 100.0, 100.0])
    z = np.zeros((3, 3))
    wheels = [vb.Wheel(-1.0, dof=1, tyre_stiffness=1e5), vb.Wheel(1.0, dof=2, tyre_stiffness=1e5)]
    with raises_at("wheels[1].x_offset"):
        vb.GenericVehicle(m, z, z, [0, 0, 0], wheels)
    d = case_dict()
    d["vehicles"][0]["vehicle"] = {"type": "generic", "mass": m.tolist(), "damping": z.tolist(), "stiffness": z.tolist(),
                                   "gravity_load": [0, 0, 0],
                                   "wheels": [{"x_offset": -1.0, "dof": 1, "tyre_stiffness": 1e5},
                                              {"x_offset": 1.0, "dof": 2, "tyre_stiffness": 1e5}]}
    with raises_at("vehicles[0].vehicle.wheels[1].x_offset"):
        from_spec(d)


# --- beam ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("bad", [0.0, -156e9, math.nan])
def test_flexural_rigidity_must_be_positive(bad):
    # NaN is refused as a number JSON cannot carry; <= 0 by the core's rule, on element 0.
    with pytest.raises(ConfigError, match=r"^flexural_rigidity(\[0\])? = "):
        vb.Beam.uniform([100.0], 20, bad, 3000.0)
    d = case_dict()
    d["bridge"]["beam"]["flexural_rigidity"][3] = bad
    with raises_at("bridge.beam.flexural_rigidity[3]"):
        from_spec(d)


def test_mass_per_length_per_element():
    with raises_at("mass_per_length"):
        vb.Beam([0.0, 1.0, 2.0], 1e9, [3000.0], [vb.Pinned(0), vb.Pinned(2)])
    with raises_at("mass_per_length[1]"):
        vb.Beam([0.0, 1.0, 2.0], 1e9, [3000.0, -1.0], [vb.Pinned(0), vb.Pinned(2)])


def test_lengths_and_node_coordinates():
    with raises_at("spans[1]"):
        vb.Beam.uniform([20.0, 0.0], 4, 1e9, 1e3)
    with raises_at("node_x[2]"):
        vb.Beam([0.0, 1.0, 1.0, 2.0], 1e9, 1e3, [vb.Pinned(0), vb.Pinned(3)])
    with raises_at("node_x[0]"):
        vb.Beam([1.0, 2.0], 1e9, 1e3, [vb.Fixed(0)])
    with raises_at("length"):
        vb.Bump(start=10.0, length=0.0, height=0.01)
    with raises_at("vehicles[0].approach_length"):  # the core's rule
        vb.validate(on_the_bridge(vb.VehicleRun(half_car_10t(), 10.0, approach_length=-1.0)))


def test_zero_elements():
    with raises_at("elements_per_span"):
        vb.Beam.uniform([100.0], 0, 156e9, 3000.0)
    with raises_at("node_x"):
        vb.Beam([0.0], [], [], [vb.Fixed(0)])
    d = case_dict()
    d["bridge"]["beam"] = {"spans": [100.0], "elements_per_span": 0, "flexural_rigidity": 1e9, "mass_per_length": 1e3}
    with raises_at("bridge.beam.elements_per_span"):
        from_spec(d)


def test_supports_off_the_beam():
    with raises_at("supports[1].node"):
        vb.Beam([0.0, 1.0, 2.0], 1e9, 1e3, [vb.Pinned(0), vb.Pinned(3)])
    d = case_dict()
    d["bridge"]["beam"]["supports"].append({"node": 21, "type": "vertical_spring", "stiffness": 1e8})
    with raises_at("bridge.beam.supports[2].node"):
        from_spec(d)
    d["bridge"]["beam"]["supports"][2] = {"node": 10, "type": "vertical_spring", "stiffness": -1.0}
    with raises_at("bridge.beam.supports[2].stiffness"):
        from_spec(d)
    with raises_at("node"):
        vb.Pinned(-1)


@pytest.mark.parametrize("supports", [
    [],
    [lambda: vb.Pinned(0)],
    [lambda: vb.Pinned(2), lambda: vb.VerticalSpring(2, 1e6)],
    [lambda: vb.RotationalSpring(0, 1e6), lambda: vb.RotationalSpring(4, 1e6)],
])
def test_mechanism_is_refused(supports):
    with raises_at("supports"):
        vb.Beam(np.linspace(0, 4, 5), 1e9, 1e3, [s() for s in supports])


@pytest.mark.parametrize("supports", [
    [vb.Fixed(0)],                                      # cantilever
    [vb.Pinned(0), vb.RotationalSpring(0, 1e6)],        # pinned + rotational spring
    [vb.VerticalSpring(0, 1e6), vb.VerticalSpring(4, 1e6)],
    [vb.Pinned(1), vb.Pinned(3)],                       # overhangs
])
def test_stable_supports_are_accepted(supports):
    beam = vb.Beam(np.linspace(0, 4, 5), 1e9, 1e3, supports)
    assert beam.length == 4.0 and beam.n_elements == 4


def test_mechanism_named_in_a_case():
    d = case_dict()
    d["bridge"]["beam"]["supports"] = [{"node": 0, "type": "pinned"}]
    with pytest.raises(ConfigError, match=r"^bridge\.beam\.supports = .*mechanism"):
        from_spec(d)


def test_rayleigh_damping():
    def beam(damping):  # the damping's rules are the core's, checked with the beam
        return vb.Beam.uniform([20.0], 4, 1e9, 1e3, damping=damping)
    with raises_at("damping.modes[0]"):
        beam(vb.Rayleigh((0, 2), (0.02, 0.02)))
    with raises_at("damping.ratios[1]"):
        beam(vb.Rayleigh((1, 2), (0.02, 1.5)))
    with raises_at("damping.modes"):
        beam(vb.Rayleigh((2, 2), (0.02, 0.02)))
    with raises_at("damping.stiffness_coefficient"):
        beam(vb.RayleighCoefficients(0.1, -1e-4))
    d = case_dict()
    d["bridge"]["beam"]["damping"] = {"type": "rayleigh", "modes": [1, 3], "ratios": [0.02, -0.1]}
    with raises_at("bridge.beam.damping.ratios[1]"):
        from_spec(d)


def test_modal_form():
    sim = half_car_100m_bridge()
    with raises_at("bridge.form.n_modes"):  # the core's rule
        vb.validate(vb.Simulation(vb.Bridge(sim.bridge.beam, vb.Modal(0)), sim.vehicles, 1e-3))
    d = case_dict()
    d["bridge"]["form"] = {"type": "modal", "n_modes": 0}
    with raises_at("bridge.form.n_modes"):
        vb.validate(from_spec(d))


# --- time step, run, outputs ---------------------------------------------------------------------

@pytest.mark.parametrize("bad", [0.0, -1e-3, math.nan])
def test_time_step_must_be_positive(bad):
    sim = half_car_100m_bridge()
    with raises_at("time_step"):  # NaN: not a number JSON carries; <= 0: the core's rule
        vb.validate(vb.Simulation(sim.bridge, sim.vehicles, bad))
    d = case_dict()
    d["time_step"] = bad
    with raises_at("time_step"):
        vb.validate(from_spec(d))


def test_duration_rules():
    run = vb.VehicleRun(vb.QuarterCar1Dof(1e4, 1e4, 2e3), 10.0)
    with raises_at("duration"):                    # rigid road, one wheel, no approach: how long?
        vb.validate(vb.Simulation(None, [run], 1e-3))
    with raises_at("duration"):
        vb.validate(vb.Simulation(None, [run], 1e-3, duration=-1.0))
    with raises_at("time_step"):  # the core's rule, reached through validate (and simulate)
        vb.validate(vb.Simulation(None, [run], 1.0, duration=0.5))
    with raises_at("time_step"):
        vb.simulate(vb.Simulation(None, [run], 1.0, duration=0.5))
    assert vb.Simulation(None, [run], 1e-3, duration=60.0).estimated_steps() == 60000


@pytest.mark.parametrize("bad", [0, 2, -2, 0.5, True])
def test_direction_must_be_plus_or_minus_one(bad):
    # 0.5 and True are not integers (refused when built); 0, 2, -2 by the core's rule.
    with pytest.raises(ConfigError, match=r"^(vehicles\[0\]\.)?direction = "):
        vb.validate(on_the_bridge(vb.VehicleRun(half_car_10t(), 10.0, direction=bad)))
    d = case_dict()
    d["vehicles"][0]["direction"] = bad
    with raises_at("vehicles[0].direction"):
        vb.validate(from_spec(d))


def test_speed():
    with raises_at("speed"):
        vb.VehicleRun(half_car_10t(), 0.0)
    with raises_at("vehicles[0].speed.time[1]"):  # the core's rules on a speed history
        vb.validate(on_the_bridge(vb.VehicleRun(half_car_10t(), vb.SpeedHistory([0.0, 0.0], [10.0, 12.0]))))
    with raises_at("vehicles[0].speed.speed[0]"):
        vb.validate(on_the_bridge(vb.VehicleRun(half_car_10t(), vb.SpeedHistory([0.0, 1.0], [-1.0, 12.0]))))
    d = case_dict()
    d["vehicles"][0]["speed"] = {"type": "history", "time": [0.0, 2.0], "speed": [10.0, math.nan]}
    with raises_at("vehicles[0].speed.speed[1]"):
        from_spec(d)
    d["vehicles"][0]["speed"] = -3.0
    with raises_at("vehicles[0].speed"):
        from_spec(d)


def test_wheel_profiles_index_out_of_range():
    sim = half_car_100m_bridge()
    run = vb.VehicleRun(half_car_10t(), 10.0, wheel_profiles=(0, 1))
    with raises_at("vehicles[0].wheel_profiles[1]"):  # the core's rule
        vb.validate(vb.Simulation(sim.bridge, [run], 1e-3, profiles=[vb.Smooth()]))
    ok = vb.Simulation(sim.bridge, [run], 1e-3, profiles=[vb.Smooth(), vb.Bump(50.0, 1.0, 0.01)])
    assert ok.vehicles[0].wheel_profiles == (0, 1)
    with raises_at("vehicles[0].wheel_profiles"):                     # one per wheel
        vb.validate(on_the_bridge(vb.VehicleRun(half_car_10t(), 10.0, wheel_profiles=(0,))))
    with raises_at("wheel_profiles[0]"):
        vb.VehicleRun(half_car_10t(), 10.0, wheel_profiles=(-1, 0))
    d = case_dict()
    d["vehicles"][0]["wheel_profiles"] = [0, 3]
    with raises_at("vehicles[0].wheel_profiles[1]"):
        vb.validate(from_spec(d))


def test_outputs():
    sim = half_car_100m_bridge()
    with raises_at("outputs.positions[1]"):  # the core's rules
        vb.validate(vb.Simulation(sim.bridge, sim.vehicles, 1e-3, outputs=vb.Outputs([50.0, 120.0])))
    with raises_at("outputs.every"):
        vb.validate(vb.Simulation(sim.bridge, sim.vehicles, 1e-3, outputs=vb.Outputs(every=0)))
    d = case_dict()
    d["outputs"]["every"] = 0
    with raises_at("outputs.every"):
        vb.validate(from_spec(d))


def test_scheme():
    with raises_at("scheme.beta"):  # the core's rule
        vb.validate(on_the_bridge(*half_car_100m_bridge().vehicles, scheme=vb.Newmark(0.5, -0.1)))
    d = case_dict()
    d["scheme"] = {"type": "runge_kutta"}
    with raises_at("scheme.type"):
        from_spec(d)


# --- profiles ------------------------------------------------------------------------------------

def test_sampled_profile_nan_and_too_short():
    with raises_at("elevation[2]"):
        vb.Sampled([0.0, 0.001, math.nan, 0.0], spacing=0.2)
    with raises_at("elevation"):
        vb.Sampled([0.0], spacing=0.2)
    with raises_at("spacing"):
        vb.Sampled([0.0, 1.0], spacing=0.0)
    with raises_at("x[1]"):
        vb.Sampled([0.0, 1.0], x=[1.0, 1.0])
    with raises_at("spacing"):  # the core's rule: "give either x or spacing, not both"
        vb.Sampled([0.0, 1.0], x=[0.0, 1.0], spacing=0.2)
    with raises_at("x"):
        vb.Sampled([0.0, 1.0])
    d = case_dict()
    d["profiles"] = [{"type": "smooth"}, {"type": "sampled", "elevation": [0.0, math.nan], "spacing": 0.2}]
    with raises_at("profiles[1].elevation[1]"):
        from_spec(d)
    d["profiles"] = [{"type": "sum", "parts": [{"type": "ramp", "start": 0.0, "length": -1.0, "height": 0.01}]}]
    with raises_at("profiles[0].parts[0].length"):
        from_spec(d)


def test_profile_sum_operator():
    a, b, c = vb.Ramp(0.0, 1.0, 0.01), vb.Step(5.0, 0.01), vb.Bump(10.0, 1.0, -0.02)
    s = a + b + c
    assert isinstance(s, vb.Sum) and s.parts == (a, b, c)


# --- case files and unknown keys -----------------------------------------------------------------

def test_unknown_and_missing_keys_are_named():
    d = case_dict()
    d["vehicles"][0]["vehicle"]["sprung_mas"] = 9000.0
    with raises_at("vehicles[0].vehicle.sprung_mas"):
        from_spec(d)
    d = case_dict()
    del d["vehicles"][0]["vehicle"]["front_tyre_stiffness"]
    with raises_at("vehicles[0].vehicle.front_tyre_stiffness"):
        from_spec(d)
    d = case_dict()
    d["vehicles"][0]["vehicle"]["type"] = "tricycle"
    with raises_at("vehicles[0].vehicle.type"):
        from_spec(d)


def test_missing_case_file_and_bad_toml(tmp_path):
    with raises_at("file"):
        vb.load_case(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("time_step = = 1\n")
    with pytest.raises(ConfigError, match="invalid TOML"):
        vb.load_case(bad)
    f = tmp_path / "case.toml"
    f.write_text('time_step = 1e-3\n[[profiles]]\ntype = "sampled"\nfile = "missing.txt"\n'
                 '[[vehicles]]\nspeed = 10.0\n[vehicles.vehicle]\ntype = "moving_force"\nload = 1.0\n'
                 '[bridge.beam]\nspans = [10.0]\nelements_per_span = 2\nflexural_rigidity = 1e9\nmass_per_length = 1e3\n')
    with raises_at("profiles[0].file"):
        vb.load_case(f)
