"""Batches and the command line, with a stand-in for the compiled core (the glue is
tested here; the physics is tested against the real core elsewhere)."""

import json
import os
import subprocess
import sys
import types

import numpy as np
import pytest

import vbikit as vb
from vbikit import cases
from vbikit.cli import main
from vbikit.results import Result

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir)
EXAMPLES = os.path.join(ROOT, "examples")


def fake_answer(spec: dict) -> dict:
    """A dict shaped like _core.simulate's, consistent with the spec's sizes."""
    n_t = 11
    t = np.arange(n_t) * spec["time_step"]
    n_w = {"half_car": 2, "moving_force": 1, "quarter_car_1": 1, "quarter_car_2": 1}
    wheels = sum(n_w[v["vehicle"]["type"]] for v in spec["vehicles"])
    bridge = spec["bridge"]
    L = bridge["beam"]["node_x"][-1] if bridge else None
    pos = (spec["outputs"]["positions"] or [L / 2]) if bridge else []
    w = -1e-3 * np.sin(np.pi * t / t[-1])[:, None] * np.ones(len(pos))
    return {
        "time": t, "vehicles": [{"name": v["vehicle"]["type"], "dof_names": [], "displacement": np.zeros((n_t, 0)),
                                 "velocity": np.zeros((n_t, 0)), "acceleration": np.zeros((n_t, 0))}
                                for v in spec["vehicles"]],
        "wheel_vehicle": [0] * wheels, "static_wheel_load": [5e4] * wheels,
        "contact_force": np.full((n_t, wheels), 5e4), "wheel_position": np.zeros((n_t, wheels)),
        "road_input": np.zeros((n_t, wheels)), "deflection_under_wheel": np.zeros((n_t, wheels)),
        "contact_lost": [False] * wheels, "first_loss_time": [np.nan] * wheels,
        "output_positions": pos, "displacement": w, "velocity": w, "acceleration": w, "bending_moment": w,
        "static_displacement": w / 1.1, "static_bending_moment": w, "node_x": bridge["beam"]["node_x"] if bridge else [],
        "nodal_time": [], "nodal_displacement": [], "nodal_velocity": [], "nodal_acceleration": [],
        "daf_displacement": [1.1] * len(pos), "daf_bending_moment": [1.1] * len(pos),
    }


@pytest.fixture
def fake_core(monkeypatch):
    calls = []

    def simulate(spec_json, progress):
        spec = json.loads(spec_json)  # valid JSON, no NaN
        calls.append(spec)
        if progress is not None:
            for k in range(0, 11):
                progress(k, 10)
        return fake_answer(spec)

    core = types.ModuleType("vbikit._core")
    core.simulate = simulate
    monkeypatch.setitem(sys.modules, "vbikit._core", core)
    monkeypatch.setattr(vb, "_core", core, raising=False)
    return calls


def test_simulate_serialises_and_wraps(fake_core, capsys):
    res = vb.simulate(cases.half_car_100m_bridge(), progress=True)
    assert isinstance(res, Result) and res.deck_length == 100.0
    spec = fake_core[0]
    assert spec["vehicles"][0]["vehicle"]["type"] == "half_car" and spec["time_step"] == 1e-3
    assert res.midspan_daf == pytest.approx(1.1)
    err = capsys.readouterr().err
    assert "100%" in err and "10/10" in err  # the tqdm bar (vbikit.solve.ProgressBar)
    vb.simulate(cases.half_car_100m_bridge(), progress=False)
    assert capsys.readouterr().err == ""


def test_run_batch_writes_skips_and_resumes(tmp_path, fake_core):
    out = tmp_path / "out"
    log = open(tmp_path / "log.txt", "w")
    done = vb.run_batch([EXAMPLES], out, log=log)
    names = {"half_car_100m_bridge", "quarter_car_1dof", "quarter_car_2dof", "moving_force"}
    assert names <= set(done)
    assert sorted(os.listdir(out)) == sorted([f"{n}.npz" for n in done] + ["summary.csv"])
    assert len(fake_core) == len(done)
    r = Result.from_npz(out / "moving_force.npz")
    assert r.contact_force.shape == (11, 1)
    vb.run_batch([EXAMPLES], out, log=log)              # everything exists: nothing is rerun
    assert len(fake_core) == len(done)
    log.close()
    assert "skipped" in (tmp_path / "log.txt").read_text()


def test_interrupted_batch_keeps_finished_runs(tmp_path):
    sims = {"a": cases.moving_force_bridge(), "b": cases.half_car_100m_bridge(), "c": cases.moving_force_bridge()}
    seen = []

    def runner(sim):
        seen.append(sim)
        if len(seen) == 2:
            raise KeyboardInterrupt
        return Result.from_dict(fake_answer(vb.to_spec(sim)))

    with pytest.raises(KeyboardInterrupt):
        vb.run_batch(sims, tmp_path, runner=runner, log=open(os.devnull, "w"))
    assert sorted(os.listdir(tmp_path)) == ["a.npz", "summary.csv"]  # no partial or temporary file
    seen.clear()
    vb.run_batch(sims, tmp_path, runner=lambda s: Result.from_dict(fake_answer(vb.to_spec(s))),
                 log=open(os.devnull, "w"))
    assert sorted(os.listdir(tmp_path)) == ["a.npz", "b.npz", "c.npz", "summary.csv"]


def test_batch_names_must_be_unique(tmp_path):
    with pytest.raises(vb.ConfigError, match="^cases = "):
        vb.run_batch([("x", cases.moving_force_bridge()), ("x", cases.moving_force_bridge())], tmp_path)


def test_cli_default_run_writes_npz_png_and_report(tmp_path, fake_core, capsys):
    assert main(["--out", str(tmp_path)]) == 0
    assert (tmp_path / "half_car_100m_bridge.npz").exists() and (tmp_path / "half_car_100m_bridge.png").exists()
    out = capsys.readouterr().out
    assert "peak midspan deflection: 1.000 mm" in out
    assert "peak contact force per axle: 50.00 kN, 50.00 kN" in out and "DAF" in out
    assert fake_core[0] == vb.to_spec(cases.half_car_100m_bridge())


def test_cli_run_and_batch(tmp_path, fake_core):
    assert main(["run", os.path.join(EXAMPLES, "moving_force.toml"), "--out", str(tmp_path), "--no-plot"]) == 0
    assert os.listdir(tmp_path) == ["moving_force.npz"]
    assert main(["batch", os.path.join(EXAMPLES, "quarter_car_1dof.toml"), "--out", str(tmp_path / "b")]) == 0
    assert sorted(os.listdir(tmp_path / "b")) == ["quarter_car_1dof.npz", "summary.csv"]


def test_cli_config_error_exits_2_with_one_line(tmp_path):
    bad = tmp_path / "bad.toml"
    text = open(os.path.join(EXAMPLES, "half_car_100m_bridge.toml")).read()
    bad.write_text(text.replace("sprung_mass = 9000.0", "sprung_mass = -9000.0"))
    pkg_dir = os.path.dirname(os.path.dirname(os.path.abspath(vb.__file__)))  # the vbikit under test
    env = dict(os.environ, PYTHONPATH=pkg_dir + os.pathsep + os.environ.get("PYTHONPATH", ""))
    p = subprocess.run([sys.executable, "-m", "vbikit", "run", str(bad), "--out", str(tmp_path)],
                       capture_output=True, text=True, env=env)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr
    assert "vehicles[0].vehicle.sprung_mass = -9000.0: must be finite and > 0" in lines[0]


def test_cli_check(capsys):
    assert main(["check", os.path.join(EXAMPLES, "half_car_100m_bridge.toml"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == vb.to_spec(cases.half_car_100m_bridge())
