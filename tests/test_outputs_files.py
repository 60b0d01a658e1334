"""What a run writes (issue 11 item 13): self-describing npz files (units and DOF names as
arrays), `vbikit run` naming its outputs after the case's `name`, `vbikit batch`'s summary
table and plots, and plots that label wheels front/rear, show mrad only for rotations and leave
out empty panels. Against the real core (skipped until it is built)."""

import csv
import io
import json
import os

import numpy as np
import pytest

pytest.importorskip("vbikit._core")

import vbikit as vb  # noqa: E402
from vbikit import cases  # noqa: E402
from vbikit.cli import main  # noqa: E402
from vbikit.results import Result  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir)
EXAMPLES = os.path.join(ROOT, "examples")


@pytest.fixture(scope="module")
def half_car():
    return vb.simulate(cases.half_car_100m_bridge())


def test_npz_carries_units_and_dof_names_as_plain_arrays(half_car, tmp_path):
    path = tmp_path / "r.npz"
    half_car.to_npz(path)
    with np.load(path, allow_pickle=False) as z:
        files = set(z.files)
        names = [str(s) for s in z["field_names"]]
        units = dict(zip(names, (str(u) for u in z["field_units"])))
        assert "vehicles_json" not in files
        assert set(names) == files                      # every array is described, nothing else
        assert units["time"] == "s" and units["contact_force"] == "N" and units["bending_moment"] == "N m"
        assert units["displacement"] == "m" and units["acceleration"] == "m/s^2"
        assert str(z["vehicle0_name"]) == "half_car"
        dofs = [str(s) for s in z["vehicle0_dof_names"]]
        assert dofs == half_car.vehicles[0].dof_names
        assert dict(zip(dofs, (str(u) for u in z["vehicle0_dof_units"])))["pitch"] == "rad"
        assert dict(zip(dofs, (str(u) for u in z["vehicle0_dof_units"])))["bounce"] == "m"
        assert [str(s) for s in z["wheel_labels"]] == ["front", "rear"]
    back = Result.from_npz(path)
    np.testing.assert_array_equal(back.contact_force, half_car.contact_force)
    assert back.vehicles[0].dof_names == half_car.vehicles[0].dof_names
    np.testing.assert_array_equal(back.vehicles[0].displacement, half_car.vehicles[0].displacement)
    assert back.summary() == half_car.summary()


def test_npz_of_the_former_layout_still_loads(half_car, tmp_path):
    arrays = half_car._arrays()
    for key in [k for k in arrays if k.startswith("vehicle0_") and not k.endswith(("displacement", "velocity", "acceleration"))]:
        del arrays[key]
    for key in ("field_names", "field_units", "wheel_labels", "n_vehicles"):
        del arrays[key]
    arrays["vehicles_json"] = np.array(json.dumps([{"name": "half_car", "dof_names": half_car.vehicles[0].dof_names}]))
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    buf.seek(0)
    back = Result.from_npz(buf)
    assert back.vehicles[0].name == "half_car"
    np.testing.assert_array_equal(back.midspan_displacement, half_car.midspan_displacement)


def test_run_names_outputs_after_the_case_name(tmp_path, capsys):
    case = tmp_path / "some file.toml"
    text = open(os.path.join(EXAMPLES, "moving_force.toml")).read()
    case.write_text(text.replace('name = "moving_force"', 'name = "Moving force, 98.1 kN"'))
    assert main(["run", str(case), "--out", str(tmp_path / "out")]) == 0
    assert sorted(os.listdir(tmp_path / "out")) == ["Moving_force__98.1_kN.npz", "Moving_force__98.1_kN.png"]
    nameless = tmp_path / "nameless.toml"
    nameless.write_text(text.replace('name = "moving_force"\n', ""))
    assert main(["run", str(nameless), "--out", str(tmp_path / "out2"), "--no-plot"]) == 0
    assert os.listdir(tmp_path / "out2") == ["nameless.npz"]
    capsys.readouterr()


def test_batch_writes_a_summary_table_and_plots_when_asked(tmp_path, half_car):
    out = tmp_path / "out"
    files = [os.path.join(EXAMPLES, f) for f in ("half_car_100m_bridge.toml", "moving_force.toml", "quarter_car_1dof.toml")]
    assert main(["batch", *files, "--out", str(out), "--plot"]) == 0
    assert sorted(os.listdir(out)) == ["half_car_100m_bridge.npz", "half_car_100m_bridge.png", "moving_force.npz",
                                       "moving_force.png", "quarter_car_1dof.npz", "quarter_car_1dof.png", "summary.csv"]
    with open(out / "summary.csv", newline="") as f:
        rows = {r["name"]: r for r in csv.DictReader(f)}
    assert set(rows) == {"half_car_100m_bridge", "moving_force", "quarter_car_1dof"}
    r = rows["half_car_100m_bridge"]
    assert r["result"] == "half_car_100m_bridge.npz"
    assert float(r["peak_midspan_displacement [m]"]) == pytest.approx(np.max(np.abs(half_car.midspan_displacement)), rel=1e-12)
    assert float(r["midspan_daf"]) == pytest.approx(half_car.midspan_daf, rel=1e-12)
    assert float(r["peak_contact_force [N]"]) == pytest.approx(np.max(half_car.peak_contact_force), rel=1e-12)
    assert [float(p) for p in r["peak_contact_force_per_wheel [N]"].split(";")] == pytest.approx(half_car.peak_contact_force, rel=1e-5)
    assert rows["quarter_car_1dof"]["midspan_daf"] == ""           # no bridge, no DAF
    # a rerun skips every case and writes the same table from the files
    before = (out / "summary.csv").read_text()
    assert main(["batch", *files, "--out", str(out)]) == 0
    assert (out / "summary.csv").read_text() == before


def _titles(fig):
    return [ax.get_title() for ax in fig.axes]


def test_plot_labels_wheels_and_units_and_omits_empty_panels(half_car):
    fig = half_car.plot()
    titles = _titles(fig)
    assert "Road profile under the wheels" not in titles            # smooth road: no empty panel
    forces = fig.axes[titles.index("Contact forces (dotted: static wheel loads)")]
    assert [t.get_text() for t in forces.get_legend().get_texts()] == ["front", "rear"]
    vehicle = fig.axes[titles.index("Vehicle response (from static equilibrium)")]
    assert vehicle.get_ylabel() == "vehicle DOF [mm, mrad]"          # the half car pitches
    assert "pitch [mrad]" in [t.get_text() for t in vehicle.get_legend().get_texts()]


def test_plot_of_a_vehicle_without_rotations_on_a_rough_road_says_mm():
    road = vb.Iso8608(class_="C", length=120.0, x_start=-10.0, seed=1)
    sim = vb.Simulation(None, [vb.VehicleRun(vb.QuarterCar2Dof(4500.0, 500.0, 4500.0, 2000.0, 60000.0), 10.0)],
                        1e-3, profiles=[road], duration=5.0)
    fig = vb.simulate(sim).plot()
    titles = _titles(fig)
    assert "Road profile under the wheels" in titles
    vehicle = fig.axes[titles.index("Vehicle response (from static equilibrium)")]
    assert vehicle.get_ylabel() == "vehicle DOF [mm]"
    assert len(fig.axes) == 3                                        # no bridge panel either


def test_moving_force_plot_has_only_the_panels_with_content(tmp_path):
    res = vb.simulate(cases.moving_force_bridge())
    fig = res.plot(tmp_path / "f.png")
    assert _titles(fig) == ["Contact forces (dotted: static wheel loads)", "Bridge displacement at x = 50 m (dashed: quasi-static)"]
    assert res.wheel_labels == ["moving force"]
