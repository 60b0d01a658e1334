"""Running batches (vbikit.run_batch with a batch description, ``vbikit batch BATCH.toml``):
a bad case in the middle is recorded with its field and rule while the others finish; the
stored results and the summary table are the same bytes for 1, 2 and 4 workers and on a
Dask cluster; finished runs are never redone; the summary follows the batch order."""

import csv
import io
import json
import os

import numpy as np
import pytest

import vbikit as vb
from vbikit import batch_runner
from vbikit.cli import main
from batch_cases import leftovers, tree, write_base, write_batch


def _batch(tmp_path, bad=True):
    base = write_base(tmp_path, duration=3.0)
    speeds = "[8.0, -4.0, 12.0]" if bad else "[8.0, 12.0]"
    return write_batch(tmp_path, f"""
        samples = {{ start = 0, stop = 3 }}
        [base]
        case = "{os.path.basename(base)}"
        [grid]
        "vehicles[0].speed" = {speeds}
        """)


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_a_bad_case_in_the_middle_is_recorded_and_the_others_finish(tmp_path):
    path = _batch(tmp_path)
    log = io.StringIO()
    out = vb.run_batch(path, tmp_path / "out", workers=2, log=log, progress=False)
    plan = out.plan
    bad = [r for r in plan.runs if r.overrides["vehicles[0].speed"] == -4.0]
    good = [r for r in plan.runs if r not in bad]
    assert set(out) == {r.id for r in good} and set(out.failed) == {r.id for r in bad}
    assert out.exit_code == 2
    for r in bad:
        rec = json.loads((tmp_path / "out" / "failed" / f"{r.id}.json").read_text())
        assert (rec["kind"], rec["field"], rec["value"], rec["rule"]) == ("config", "vehicles[0].speed", -4.0,
                                                                          "must be finite and > 0")
        assert rec["overrides"] == {"vehicles[0].speed": -4.0} and rec["sample"] == r.sample
        assert f"{r.id} vehicles[0].speed=-4 sample={r.sample}: FAILED: invalid configuration: vehicles[0].speed" in log.getvalue()
    rows = _rows(tmp_path / "out" / "summary.csv")
    assert [row["run_id"] for row in rows] == [r.id for r in good]  # batch order
    assert [row["sample"] for row in rows] == ["0", "1", "2"] * 2
    assert len({row["peak_contact_force [N]"] for row in rows}) == 6  # every sample its own road
    assert not leftovers(tmp_path / "out")
    # A rerun redoes nothing finished and tries the failed runs again.
    calls = []
    out2 = vb.run_batch(path, tmp_path / "out", workers=2, log=io.StringIO(), progress=lambda *a: calls.append(a))
    assert set(out2) == set(out) and set(out2.failed) == set(out.failed)
    assert calls[-1] == (6, 0, 3, 9)  # (done, running, failed, total)


def test_the_samples_of_a_case_share_one_prepared_model(tmp_path, monkeypatch):
    import vbikit.solve as solve
    prepared = []
    real = solve.prepare
    monkeypatch.setattr(solve, "prepare", lambda sim, **kw: prepared.append(sim) or real(sim, **kw))
    vb.run_batch(_batch(tmp_path, bad=False), tmp_path / "out", workers=2, log=io.StringIO(), progress=False)
    assert len(prepared) == 2  # two speeds, three samples each


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    d = tmp_path_factory.mktemp("ref")
    path = _batch(d)
    vb.run_batch(path, d / "out", workers=1, log=io.StringIO(), progress=False)
    return path, d / "out"


@pytest.mark.parametrize("workers", [2, 4])
def test_any_number_of_workers_writes_the_same_bytes(tmp_path, reference, workers):
    path, ref = reference
    vb.run_batch(path, tmp_path / "out", workers=workers, log=io.StringIO(), progress=False)
    want = tree(ref)
    assert sum(k.endswith(os.sep + "zarr.json") and k.count(os.sep) == 2 for k in want) == 6
    assert any(k.startswith("runs" + os.sep) for k in want) and "summary.csv" in want
    assert tree(tmp_path / "out") == want  # every file: stores, summary.csv/.parquet, plan, failures


def test_a_changed_grid_reuses_the_finished_runs(tmp_path, reference):
    path, ref = reference
    out = tmp_path / "out"
    import shutil
    shutil.copytree(ref, out)
    with open(path) as f:
        text = f.read()
    write_base(tmp_path, duration=3.0)  # the same base case beside the changed batch
    grown = write_batch(tmp_path, text.replace("[8.0, -4.0, 12.0]", "[12.0, 16.0, 8.0]"), name="grown.toml")
    stamps = {p: os.stat(os.path.join(out, "runs", p)).st_mtime_ns for p in os.listdir(out / "runs")}
    log = io.StringIO()
    res = vb.run_batch(grown, out, workers=2, log=log, progress=False)
    assert len(res) == 9 and not res.failed
    assert "6 of 9 run(s) already finished" in log.getvalue() and log.getvalue().count(": done (") == 3
    assert all(os.stat(os.path.join(out, "runs", p)).st_mtime_ns == t for p, t in stamps.items())
    rows = _rows(out / "summary.csv")
    assert [r["vehicles[0].speed"] for r in rows] == ["12.0"] * 3 + ["16.0"] * 3 + ["8.0"] * 3  # the new batch order


def test_the_summary_is_rebuilt_from_the_finished_stores(tmp_path, reference):
    path, ref = reference
    import shutil
    shutil.copytree(ref, tmp_path / "out")
    os.remove(tmp_path / "out" / "summary.csv")
    os.remove(tmp_path / "out" / "summary.parquet")
    vb.run_batch(path, tmp_path / "out", workers=1, log=io.StringIO(), progress=False)
    assert tree(tmp_path / "out") == tree(ref)


def test_the_parquet_table_matches_the_csv(reference):
    pq = pytest.importorskip("pyarrow.parquet")
    _, ref = reference
    table = pq.read_table(ref / "summary.parquet").to_pylist()
    rows = _rows(ref / "summary.csv")
    assert [t["run_id"] for t in table] == [r["run_id"] for r in rows]
    assert [t["peak_contact_force [N]"] for t in table] == [float(r["peak_contact_force [N]"]) for r in rows]
    assert table[0]["vehicles[0].speed"] == 8.0 and table[0]["sample"] == 0 and table[0]["n_steps"] == 3000
    assert table[0]["midspan_daf"] is None  # no bridge: empty in the CSV, null in Parquet


def test_dask_local_cluster_writes_the_same_bytes(tmp_path, reference):
    distributed = pytest.importorskip("distributed")
    path, ref = reference
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            res = vb.run_batch(path, tmp_path / "out", client=client, log=io.StringIO(), progress=False)
            assert len(res) == 6 and len(res.failed) == 3
            assert tree(tmp_path / "out") == tree(ref)
            # A rerun on the cluster redoes nothing.
            log = io.StringIO()
            vb.run_batch(path, tmp_path / "out", client=client, log=log, progress=False)
            assert "6 of 9 run(s) already finished" in log.getvalue() and ": done (" not in log.getvalue()
        # The command line: vbikit batch BATCH.toml --dask ADDRESS.
        assert main(["batch", path, "--out", str(tmp_path / "cli"), "--dask", cluster.scheduler_address,
                     "--no-progress"]) == 2
        assert tree(tmp_path / "cli") == tree(ref)


def test_cli_batch_toml(tmp_path, reference, capsys):
    path, ref = reference
    assert main(["batch", path, "--out", str(tmp_path / "out"), "--workers", "2", "--no-progress"]) == 2
    captured = capsys.readouterr()
    assert "6 of 9 run(s) finished" in captured.out and "3 run(s) failed" in captured.err
    assert tree(tmp_path / "out") == tree(ref)
    good = _batch(tmp_path / "out", bad=False)  # noqa: F841 (a second batch file beside it)
    assert main(["batch", str(tmp_path / "out" / "batch.toml"), "--out", str(tmp_path / "out2")]) == 0
    with pytest.raises(SystemExit):
        main(["batch", path, "--out", str(tmp_path / "x"), "--workers", "two"])
    assert main(["batch", os.path.join(os.path.dirname(path), "road.toml"), "--out", str(tmp_path / "y"),
                 "--workers", "2"]) == 2
    assert "--workers = 2: needs one batch TOML" in capsys.readouterr().err


def test_the_progress_line_counts_runs_and_time_left():
    bar = batch_runner.BatchProgress(10, 4, True, io.StringIO())
    bar.start("a")
    bar.step("a", 50, 100)
    assert bar.line().startswith("vbikit batch: 4/10 done, 1 running, 0 failed, about ")
    bar.finish("a", False)
    assert "4/10 done, 0 running, 1 failed" in bar.line()
    assert batch_runner._duration(3725) == "1 h 02 min" and batch_runner._duration(75) == "1 min 15 s"


def test_a_second_batch_in_the_same_directory_is_refused(tmp_path):
    pytest.importorskip("fcntl")
    path = _batch(tmp_path, bad=False)
    out = tmp_path / "out"
    out.mkdir()
    held = batch_runner._lock(str(out))
    try:
        with pytest.raises(vb.ConfigError, match="another batch is running in this directory"):
            vb.run_batch(path, out, workers=1, log=io.StringIO(), progress=False)
    finally:
        held.close()
    assert len(vb.run_batch(path, out, workers=1, log=io.StringIO(), progress=False)) == 6


def test_a_solver_failure_is_recorded_with_step_and_time_and_retried(tmp_path, monkeypatch):
    path = _batch(tmp_path, bad=False)
    real_run, read = batch_runner.store_api()
    state = {"fail": True}

    def run_to_store(sim, store, sample=None, **kw):
        if state["fail"] and sample == 1 and sim.vehicles[0].speed == 12.0:
            raise vb.SolverError("the response is not finite", 1234, 1.234)
        return real_run(sim, store, sample, **kw)

    monkeypatch.setattr(batch_runner, "store_api", lambda: (run_to_store, read))
    out = vb.run_batch(path, tmp_path / "out", workers=2, log=io.StringIO(), progress=False)
    (rid, rec), = out.failed.items()
    assert (rec["kind"], rec["step"], rec["time"], rec["message"]) == ("solver", 1234, 1.234, "the response is not finite")
    assert out.exit_code == 1 and json.loads((tmp_path / "out" / "failed" / f"{rid}.json").read_text()) == rec
    assert len(_rows(tmp_path / "out" / "summary.csv")) == 5
    state["fail"] = False  # a rerun tries it again; done, its failure record goes
    out = vb.run_batch(path, tmp_path / "out", workers=2, log=io.StringIO(), progress=False)
    assert not out.failed and len(out) == 6 and not os.listdir(tmp_path / "out" / "failed")
    assert [r["run_id"] for r in _rows(tmp_path / "out" / "summary.csv")] == [r.id for r in out.plan.runs]


def test_check_a_batch_before_running_it(tmp_path, capsys):
    path = _batch(tmp_path)
    assert main(["check", path]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "vehicles[0].speed=-4 sample=0): invalid configuration: vehicles[0].speed = -4.0: " \
        "must be finite and > 0" in err[0]
    assert main(["check", _batch(tmp_path, bad=False)]) == 0
    assert "valid batch: 6 run(s) of 2 case(s), 18000 steps in all" in capsys.readouterr().out


def test_store_options_count_exceedances_in_every_run_and_enter_the_ids(tmp_path):
    # A [store] table: every run's store counts |x| > threshold per channel on the fly, the
    # counts equal the in-memory run's, the local and Dask runners write the same bytes, and
    # the options are part of the run ids (another threshold is another run).
    from vbikit import store
    from vbikit.batch_plan import load_batch
    base = write_base(tmp_path, duration=2.0)
    body = f"""
        samples = {{ start = 0, stop = 2 }}
        [base]
        case = "{os.path.basename(base)}"
        [store]
        exceedance = {{ contact_force = [2000.0, 2300.0] }}
        """
    path = write_batch(tmp_path, body)
    res = vb.run_batch(path, tmp_path / "out", log=io.StringIO(), progress=False)
    assert len(res) == 2 and not res.failed
    plan = load_batch(path)
    for run in plan.runs:
        t = store.read_table(str(tmp_path / "out" / "runs" / f"{run.id}.zarr"))
        r = vb.prepare(plan.simulation(run)).run(sample=run.sample)
        f = np.abs(r.contact_force)
        np.testing.assert_array_equal(t["contact_force.exceedance_count"], [(f > 2000.0).sum(axis=0), (f > 2300.0).sum(axis=0)])
    other = load_batch(write_batch(tmp_path, body.replace("2300.0", "2400.0"), name="other.toml"))
    assert {r.id for r in other.runs}.isdisjoint({r.id for r in plan.runs})
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            vb.run_batch(path, tmp_path / "dask", client=client, log=io.StringIO(), progress=False)
    assert tree(tmp_path / "dask") == tree(tmp_path / "out")
    with pytest.raises(vb.ConfigError) as e:
        load_batch(write_batch(tmp_path, body.replace("[2000.0, 2300.0]", "[-1.0]"), name="bad.toml"))
    assert e.value.field == "store.exceedance.contact_force"
