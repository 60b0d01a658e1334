"""Outputs written only for what was asked: ``Outputs(vehicles=..., reductions=...)`` coerce
types only (the rules are the core's and come back as ``ConfigError`` naming the field, the
value and the rule); the selected vehicles' wheel columns are the full run's, bit for bit;
the default keeps the JSON as before. Against the real core (skipped until it is built)."""

import dataclasses
import json

import numpy as np
import pytest

pytest.importorskip("vbikit._core")

import vbikit as vb  # noqa: E402
from vbikit import cases  # noqa: E402


def two_cars(**outputs):
    car = cases.half_car_10t()
    runs = [vb.VehicleRun(car, speed=20.0), vb.VehicleRun(car, speed=20.0, approach_length=30.0)]
    return vb.Simulation(cases.bridge_100m(), runs, time_step=2e-3, outputs=vb.Outputs(**outputs))


@pytest.fixture(scope="module")
def full():
    return vb.simulate(two_cars())


def test_the_selected_cars_columns_are_the_full_runs(full):
    sel = vb.simulate(two_cars(vehicles=[1]))
    assert list(sel.wheel_vehicle) == [1, 1]
    cols = np.flatnonzero(full.wheel_vehicle == 1)
    np.testing.assert_array_equal(sel.contact_force, full.contact_force[:, cols])
    np.testing.assert_array_equal(sel.displacement, full.displacement)
    np.testing.assert_array_equal(sel.reductions["contact_force.peak"], full.reductions["contact_force.peak"][cols])
    assert "vehicles[0].displacement.peak" not in sel.reductions
    assert "vehicles[1].displacement.peak" in sel.reductions


def test_only_the_reductions_asked_for(full):
    lean = vb.simulate(two_cars(histories=False, reductions=["acceleration", "daf"]))
    assert sorted(lean.reductions) == sorted(f"acceleration.{s}" for s in ("max", "min", "peak", "peak_time", "rms"))
    for k, v in lean.reductions.items():
        np.testing.assert_array_equal(v, full.reductions[k])
    np.testing.assert_array_equal(lean.daf_displacement, full.daf_displacement)


@pytest.mark.parametrize("outputs, field, rule", [
    (dict(vehicles=[0, 2]), "outputs.vehicles[1]", "< 2"),
    (dict(vehicles=[1, 1]), "outputs.vehicles[1]", "twice"),
    (dict(vehicles="some"), "outputs.vehicles", '"all"'),
    (dict(reductions=["peak"]), "outputs.reductions[0]", "deck_peak"),
])
def test_the_cores_rules_name_field_value_and_rule(outputs, field, rule):
    with pytest.raises(vb.ConfigError) as e:
        vb.validate(two_cars(**outputs))
    assert e.value.field == field and rule in e.value.rule


def test_types_are_coerced_in_python():
    assert vb.Outputs(vehicles=np.array([0, 1])).vehicles == (0, 1)
    assert vb.Outputs(reductions=("daf",)).reductions == ("daf",)
    with pytest.raises(vb.ConfigError) as e:
        vb.Outputs(vehicles=[0, "x"])
    assert e.value.field.endswith("vehicles[1]")


def test_the_default_keeps_the_json_and_a_selection_round_trips():
    d = json.loads(vb.spec.to_json(two_cars()))
    assert "vehicles" not in d["outputs"] and "reductions" not in d["outputs"]
    sim = two_cars(vehicles=[1], reductions=["daf"])
    back = vb.spec.from_spec(json.loads(vb.spec.to_json(sim)))
    assert (back.outputs.vehicles, back.outputs.reductions) == ((1,), ("daf",))
    assert dataclasses.replace(sim.outputs).vehicles == (1,)


# --- histories by name (outputs.histories = true | false | [names]) ---------------------------

def test_only_the_histories_asked_for(full):
    asked = vb.simulate(two_cars(histories=["displacement", "contact_force", "vehicles.velocity"]))
    np.testing.assert_array_equal(asked.time, full.time)
    np.testing.assert_array_equal(asked.displacement, full.displacement)
    np.testing.assert_array_equal(asked.contact_force, full.contact_force)
    np.testing.assert_array_equal(asked.vehicles[1].velocity, full.vehicles[1].velocity)
    # Not asked for: no columns on the time axis (n_t x 0), as a run without those outputs.
    for name in ("velocity", "acceleration", "bending_moment", "static_displacement", "wheel_position", "road_input"):
        assert getattr(asked, name).shape == (full.time.size, 0), name
    assert asked.vehicles[1].displacement.shape == (full.time.size, 0)
    # The reductions, the DAF and the deck peak see every step as before.
    for k, v in asked.reductions.items():
        np.testing.assert_array_equal(v, full.reductions[k])
    np.testing.assert_array_equal(asked.daf_displacement, full.daf_displacement)
    assert asked.fields["deck_peak.displacement"] == full.fields["deck_peak.displacement"]


@pytest.mark.parametrize("histories, field, rule", [
    (["displacement", "moment"], "outputs.histories[1]", "must be one of"),
    (["twist", "twist"], "outputs.histories[1]", "twice"),
    (["energy"], "outputs.histories[0]", "outputs.energy"),
])
def test_bad_history_names_are_the_cores_refusals(histories, field, rule):
    with pytest.raises(vb.ConfigError) as e:
        vb.validate(two_cars(histories=histories))
    assert e.value.field == field and rule in e.value.rule


def test_histories_coerce_and_round_trip():
    assert vb.Outputs(histories=np.array(["displacement"])).histories == ("displacement",)
    assert vb.Outputs(histories=np.bool_(False)).histories is False
    with pytest.raises(vb.ConfigError) as e:
        vb.Outputs(histories="displacement")
    assert e.value.field.endswith("histories")
    with pytest.raises(vb.ConfigError) as e:
        vb.Outputs(histories=["displacement", 3])
    assert e.value.field.endswith("histories[1]")
    assert json.loads(vb.spec.to_json(two_cars()))["outputs"]["histories"] is True
    sim = two_cars(histories=["contact_force"])
    back = vb.spec.from_spec(json.loads(vb.spec.to_json(sim)))
    assert back.outputs.histories == ("contact_force",)
