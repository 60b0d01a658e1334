"""Resumable sweeps (``vb.sweep(..., out=DIR)``, ``vbikit sweep --out DIR``): a sweep killed
inside a point's write (SIGKILL of a subprocess at the fault point ``sweep-point-write``)
and rerun gives the Dataset of the uninterrupted sweep bit for bit, without recomputing the
points it had finished; a directory of another sweep is refused before any computation."""

import dataclasses
import importlib
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import vbikit as vb
from vbikit.cli import main
from vbikit.sweep_store import point_id

xr = pytest.importorskip("xarray")
sweep_module = importlib.import_module("vbikit.sweep")  # the module (vb.sweep is the function)

HERE = os.path.dirname(os.path.abspath(__file__))
GRID = {"vehicles[0].speed": [12.0, 20.0], "gj_ei_ratio": [0.002, 0.006, 0.01]}
QUANTITIES = ("midspan_daf", "ensemble_daf", "peak_mean_midspan_displacement")
SAMPLES = 3


def case():
    from test_sweep_api import case as short_case
    return short_case()


def assert_same_bits(a, b, dataset_attrs=True):
    """Every variable and coordinate of two Datasets has the same values to the bit (NaN
    payloads included), the same dims and attributes (and the Datasets the same attributes)."""
    assert set(a.variables) == set(b.variables)
    for name in a.variables:
        va, vb_ = a[name], b[name]
        assert va.dims == vb_.dims and va.attrs == vb_.attrs, name
        assert va.values.dtype == vb_.values.dtype and va.values.tobytes() == vb_.values.tobytes(), name
    if dataset_attrs:
        assert a.attrs == b.attrs


def point_files(out):
    """``{file name: (inode, mtime [ns], size)}`` of a sweep directory's point files (equal
    before and after a rerun when the rerun only read them)."""
    d = os.path.join(out, "points")
    return {n: (s.st_ino, s.st_mtime_ns, s.st_size) for n in os.listdir(d) for s in [os.stat(os.path.join(d, n))]}


def test_a_finished_sweep_reruns_from_its_points(tmp_path, monkeypatch):
    sim = case()
    memory = vb.sweep(sim, GRID, QUANTITIES, samples=SAMPLES, workers=2)
    out = str(tmp_path / "study")
    stored = vb.sweep(sim, GRID, QUANTITIES, samples=SAMPLES, workers=2, out=out)
    assert_same_bits(stored, memory)
    files = point_files(out)
    assert len(files) == 6 and all(n.endswith(".npz") for n in files)
    # Ids are the coordinates' hash: stable, independent of the grid's order.
    assert point_id([("vehicles[0].speed", 12.0), ("gj_ei_ratio", 0.01)]) == point_id([("gj_ei_ratio", 0.01), ("vehicles[0].speed", 12.0)])
    assert f"{point_id([('vehicles[0].speed', 20.0), ('gj_ei_ratio', 0.006)])}.npz" in files

    def no_runs(*args, **kw):
        raise AssertionError("a finished point was computed again")

    monkeypatch.setattr(sweep_module, "_run_point", no_runs)
    seen = []
    again = vb.sweep(sim, GRID, QUANTITIES, samples=SAMPLES, workers=2, out=out, progress=lambda d, n: seen.append((d, n)))
    assert_same_bits(again, memory)
    assert seen == [(k, 6) for k in range(1, 7)]
    assert point_files(out) == files  # read, not rewritten
    monkeypatch.undo()
    # A value added to an axis: only the new points run; the old ones are found by their id.
    bigger = {**GRID, "gj_ei_ratio": GRID["gj_ei_ratio"] + [0.02]}
    grown = vb.sweep(sim, bigger, QUANTITIES, samples=SAMPLES, workers=1, out=out)
    assert len(point_files(out)) == 8
    assert_same_bits(grown.sel(gj_ei_ratio=GRID["gj_ei_ratio"]), memory, dataset_attrs=False)


def test_a_directory_of_another_sweep_is_refused(tmp_path):
    sim = case()
    out = str(tmp_path / "study")
    vb.sweep(sim, {"vehicles[0].speed": [12.0]}, ("midspan_daf",), samples=2, out=out)
    for kw, what in [(dict(quantities=("peak_midspan_displacement",), samples=2), "quantities"),
                     (dict(quantities=("midspan_daf",), samples=3), "samples")]:
        with pytest.raises(vb.ConfigError, match=what) as err:
            vb.sweep(sim, {"vehicles[0].speed": [12.0]}, out=out, **kw)
        assert err.value.field == "out"
    with pytest.raises(vb.ConfigError, match="case") as err:
        vb.sweep(dataclasses.replace(sim, time_step=5e-3), {"vehicles[0].speed": [12.0]}, ("midspan_daf",), samples=2, out=out)
    assert err.value.field == "out"
    (tmp_path / "file").write_text("x")
    with pytest.raises(vb.ConfigError) as err:
        vb.sweep(sim, {"vehicles[0].speed": [12.0]}, ("midspan_daf",), samples=2, out=str(tmp_path / "file"))
    assert err.value.field == "out"


_SCRIPT = textwrap.dedent("""
    import sys
    sys.path.insert(0, {tests!r})
    import conftest  # the vbikit under test
    import vbikit as vb
    from test_sweep_resume import GRID, QUANTITIES, SAMPLES, case
    vb.sweep(case(), GRID, QUANTITIES, samples=SAMPLES, workers=int(sys.argv[2]), out=sys.argv[1])
""")


@pytest.mark.parametrize("workers,skip", [(1, 2), (2, 3)])
def test_sigkill_inside_a_point_write_then_resume_gives_the_same_dataset(tmp_path, workers, skip):
    sim = case()
    memory = vb.sweep(sim, GRID, QUANTITIES, samples=SAMPLES, workers=workers)
    script = tmp_path / "run.py"
    script.write_text(_SCRIPT.format(tests=HERE))
    out, ready = str(tmp_path / "study"), tmp_path / "ready"
    env = dict(os.environ, VBIKIT_FAULT_PAUSE="sweep-point-write", VBIKIT_FAULT_READY=str(ready), VBIKIT_FAULT_SKIP=str(skip))
    proc = subprocess.Popen([sys.executable, str(script), out, str(workers)], env=env)
    deadline = time.monotonic() + 300
    while not ready.exists():
        assert proc.poll() is None, "the sweep ended before reaching the fault point"
        assert time.monotonic() < deadline
        time.sleep(0.02)
    if workers > 1:
        time.sleep(0.5)  # let the other worker finish (or pause in) its point
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    files = point_files(out)
    finished = {n: s for n, s in files.items() if n.endswith(".npz")}
    assert len(finished) >= skip and len(finished) < 6
    assert any(".tmp-" in n for n in files)  # the point being written when killed
    resumed = vb.sweep(sim, GRID, QUANTITIES, samples=SAMPLES, workers=workers, out=out)
    assert_same_bits(resumed, memory)
    after = point_files(out)
    assert len(after) == 6 and not any(".tmp-" in n for n in after)
    for n, s in finished.items():  # the finished points were read, not computed again
        assert after[n] == s, n


def test_cli_sweep_resumes_and_restarts(tmp_path):
    src = open(os.path.join(HERE, os.pardir, "examples", "studies", "eccentricity.toml"), encoding="utf-8").read()
    small = src.replace("samples = 20", "samples = 2").replace("eccentricity = [0.5, 1.0, 1.5]", "eccentricity = [0.5, 1.5]")
    small = small.replace("time_step = 2e-3", "time_step = 5e-3")
    path = tmp_path / "ecc.toml"
    path.write_text(small, encoding="utf-8")
    out = str(tmp_path / "out")
    assert main(["sweep", str(path), "--out", out, "--no-plot"]) == 0
    points = os.path.join(out, "eccentricity_sweep.points")
    first = point_files(points)
    assert len(first) == 2
    assert main(["sweep", str(path), "--out", out, "--no-plot"]) == 0
    assert point_files(points) == first  # resumed: nothing recomputed
    assert main(["sweep", str(path), "--out", out, "--no-plot", "--restart"]) == 0
    again = point_files(points)
    assert set(again) == set(first) and all(again[n] != first[n] for n in first)  # written anew
    # Another sweep in the same directory (other samples): refused, naming --out's directory.
    path.write_text(small.replace("samples = 2", "samples = 3"), encoding="utf-8")
    assert main(["sweep", str(path), "--out", out, "--no-plot"]) == 2
