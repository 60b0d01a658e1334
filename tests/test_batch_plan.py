"""Batch descriptions (vbikit.batch_plan): the TOML forms, the order of the runs, stable
run ids (the same run has the same id whatever the order of the grid), and bad overrides
reported with their dotted field through the case's own validation."""

import os

import pytest

import vbikit as vb
from vbikit.batch_plan import BatchPlan, apply_overrides, is_batch_file, load_batch
from batch_cases import EXAMPLES, write_base, write_batch

MOVING_FORCE = os.path.join(EXAMPLES, "moving_force.toml")


def test_grid_runs_and_samples_expand_in_batch_order(tmp_path):
    base = write_base(tmp_path)
    path = write_batch(tmp_path, f"""
        name = "study"
        samples = {{ start = 2, stop = 4 }}
        [base]
        case = "{os.path.basename(base)}"
        [grid]
        "vehicles[0].speed" = [10.0, 15.0]
        "profiles[0].class" = ["A", "C"]
        [[runs]]
        label = "light"
        "vehicles[0].vehicle.sprung_mass" = 150.0
        [[runs]]
        "vehicles[0].vehicle.sprung_mass" = 250.0
        """)
    assert is_batch_file(path) and not is_batch_file(base)
    plan = load_batch(path)
    assert plan.name == "study" and len(plan.runs) == 2 * 2 * 2 * 2
    assert plan.columns == ["vehicles[0].vehicle.sprung_mass", "vehicles[0].speed", "profiles[0].class"]
    first = plan.runs[:4]
    assert [(r.overrides["vehicles[0].speed"], r.overrides["profiles[0].class"], r.sample) for r in first] == [
        (10.0, "A", 2), (10.0, "A", 3), (10.0, "C", 2), (10.0, "C", 3)]  # last key fastest, samples innermost
    assert first[0].label == "light vehicles[0].speed=10 profiles[0].class=A sample=2"  # the label names its overrides
    assert plan.runs[8].label == "vehicles[0].vehicle.sprung_mass=250 vehicles[0].speed=10 profiles[0].class=A sample=2"
    assert [r.index for r in plan.runs] == list(range(16))
    assert len({r.id for r in plan.runs}) == 16
    assert first[0].case_key == first[1].case_key != first[2].case_key  # samples of a case share a model
    sim = plan.simulation(plan.runs[5])
    assert sim.vehicles[0].vehicle.sprung_mass == 150.0 and sim.vehicles[0].speed == 15.0
    assert sim.profiles[0].class_ == "A"


def test_ids_do_not_depend_on_the_order_of_the_grid(tmp_path):
    base = write_base(tmp_path)
    a = BatchPlan.from_dict({"base": {"case": base}, "grid": {"vehicles[0].speed": [10.0, 15.0], "profiles[0].seed": [1, 2]}})
    b = BatchPlan.from_dict({"base": {"case": base}, "grid": {"profiles[0].seed": [2, 1], "vehicles[0].speed": [15.0, 10.0]}})
    key = lambda r: (r.overrides["vehicles[0].speed"], r.overrides["profiles[0].seed"])  # noqa: E731
    assert {key(r): r.id for r in a.runs} == {key(r): r.id for r in b.runs}
    # The id is that of the case the run computes: 15 and 15.0 are the same speed.
    ints = BatchPlan.from_dict({"base": {"case": base}, "grid": {"vehicles[0].speed": [10, 15], "profiles[0].seed": [1, 2]}})
    assert [r.id for r in ints.runs] == [r.id for r in a.runs]
    # A changed grid keeps the ids of the runs it still contains.
    c = BatchPlan.from_dict({"base": {"case": base}, "grid": {"vehicles[0].speed": [10.0, 20.0], "profiles[0].seed": [1, 2]}})
    assert {r.id for r in a.runs} & {r.id for r in c.runs} == {r.id for r in a.runs if r.overrides["vehicles[0].speed"] == 10.0}
    # The same case inline, or with comments and keys in another order, is the same base.
    with open(base) as f:
        text = f.read()
    inline = write_batch(tmp_path, "# an inline base\n[base]\n" + text.replace("[[", "[[base.").replace("[vehicles", "[base.vehicles"),
                         name="inline.toml")
    d = load_batch(inline)
    assert [r.id for r in d.runs] == [BatchPlan.from_dict({"base": {"case": base}}).runs[0].id]
    # ... and another base case gives other ids.
    e = BatchPlan.from_dict({"base": {"case": MOVING_FORCE}, "grid": {"vehicles[0].speed": [10.0, 15.0]}})
    assert not {r.id for r in e.runs} & {r.id for r in a.runs}


def test_samples_forms_and_a_run_listed_twice(tmp_path):
    base = write_base(tmp_path)
    p = BatchPlan.from_dict({"base": {"case": base}, "samples": [3, 1, 3]})
    assert [r.sample for r in p.runs] == [3, 1]
    q = BatchPlan.from_dict({"base": {"case": base}, "samples": {"stop": 2}})
    assert [r.sample for r in q.runs] == [0, 1] and q.runs[0].id != p.runs[0].id
    twice = BatchPlan.from_dict({"base": {"case": base}, "runs": [{"vehicles[0].speed": 12.0}, {"vehicles[0].speed": 12.0}]})
    assert len(twice.runs) == 1
    assert BatchPlan.from_dict({"base": {"case": base}}).runs[0].label == "base"


@pytest.mark.parametrize("batch, field, rule", [
    ({"grid": {"vehicles[0].speed": [10.0]}}, "base", "needs a [base] case"),
    ({"base": {"case": "missing.toml"}}, "base.case", "cannot read the case file"),
    ({"base": {"case": MOVING_FORCE, "time_step": 1e-3}}, "base.time_step", "either base.case or the case inline"),
    ({"base": {"case": MOVING_FORCE}, "grid": {"vehicles[0].speed": 10.0}}, "grid.vehicles[0].speed", "non-empty list"),
    ({"base": {"case": MOVING_FORCE}, "grid": {"vehicles[0]..speed": [1.0]}}, "vehicles[0]..speed", "not a field path"),
    ({"base": {"case": MOVING_FORCE}, "samples": {"start": 3, "stop": 3}}, "samples.stop", "must be > samples.start"),
    ({"base": {"case": MOVING_FORCE}, "samples": {"stop": -1}}, "samples.stop", "non-negative int"),
    ({"base": {"case": MOVING_FORCE}, "grids": {}}, "grids", "unknown key of a batch"),
    ({"base": {"case": MOVING_FORCE}, "grid": {"time_step": [1e-3]}, "runs": [{"time_step": 2e-3}]},
     "runs[0].time_step", "also a grid axis"),
])
def test_bad_batch_descriptions_name_the_field(batch, field, rule):
    with pytest.raises(vb.ConfigError) as err:
        BatchPlan.from_dict(batch)
    assert err.value.field == field and rule in err.value.rule


@pytest.mark.parametrize("path, value, field, rule", [
    ("vehicles[0].speed", -5.0, "vehicles[0].speed", "must be finite and > 0"),           # the case's rule
    ("vehicles[0].vehicle.sprung_mass", "heavy", "vehicles[0].vehicle.sprung_mass", ""),  # a bad type
    ("vehicles[0].vehicle.colour", "red", "vehicles[0].vehicle.colour", "unknown"),       # an unknown field
    ("outputs.histories_every", 2, "outputs.histories_every", "unknown"),                 # inside a new table
    ("vehicles[3].speed", 10.0, "vehicles[3].speed", "no entry [3]: vehicles has 1 entry"),
    ("time_step.x", 1.0, "time_step.x", "time_step is not a table"),
    ("time_step[0]", 1.0, "time_step[0]", "time_step is not a list"),
])
def test_bad_overrides_are_refused_naming_the_dotted_field(path, value, field, rule):
    plan = BatchPlan.from_dict({"base": {"case": MOVING_FORCE}, "runs": [{path: value}]})
    with pytest.raises(vb.ConfigError) as err:
        plan.simulation(plan.runs[0])
    assert err.value.field == field and rule in err.value.rule


def test_overrides_replace_values_and_tables_without_touching_the_base():
    base = {"vehicles": [{"speed": 10.0, "vehicle": {"type": "moving_force", "force": 1.0}}], "time_step": 1e-3}
    out = apply_overrides(base, {"vehicles[0].vehicle": {"type": "moving_force", "force": 2.0}, "outputs.every": 2})
    assert out["vehicles"][0]["vehicle"]["force"] == 2.0 and out["outputs"] == {"every": 2}
    assert base["vehicles"][0]["vehicle"]["force"] == 1.0 and "outputs" not in base


@pytest.mark.parametrize("name", sorted(f for f in os.listdir(os.path.join(EXAMPLES, "batch")) if f.endswith(".toml")))
def test_the_example_batches_are_valid(name, capsys):
    from vbikit.cli import main
    assert main(["check", os.path.join(EXAMPLES, "batch", name)]) == 0
    assert "valid batch" in capsys.readouterr().out
