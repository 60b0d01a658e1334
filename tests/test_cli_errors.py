"""The command line on bad cases (issue 11 items 7-9): one line naming the file and the field,
exit code 2; `vbikit check` refusing what `run` refuses and accepting ride cases; batches that
record a failed case and go on, and clean the temporaries of killed runs."""

import os
import subprocess
import sys

import pytest

import vbikit as vb
from vbikit.cli import main

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir)
EXAMPLES = os.path.join(ROOT, "examples")
BRIDGE = os.path.join(EXAMPLES, "half_car_100m_bridge.toml")
ISO = os.path.join(EXAMPLES, "iso_class_c_quarter_car.toml")


def edited(tmp_path, src, old, new, name="case.toml"):
    with open(src, "rb") as f:
        raw = f.read()
    assert old in raw, old
    path = tmp_path / name
    path.write_bytes(raw.replace(old, new, 1))
    return str(path)


CASES = [
    (BRIDGE, b'type = "half_car"', b'type = ["moving_force"]', "vehicles[0].vehicle.type"),
    (BRIDGE, b"time_step", b"# caf\xe9\ntime_step", "file"),
    (ISO, b"n_harmonics = 1000", b"n_harmonics = inf", "profiles[0].n_harmonics"),
    (ISO, b"sprung_mass = 195.5", b'sprung_mass = "abc"', "vehicles[0].vehicle.sprung_mass"),
    (ISO, b"speed = 10.0", b"speed = 10.0\nwheel_profiles = 0", "vehicles[0].wheel_profiles"),
    (BRIDGE, b"[bridge.beam]", b'[bridge.beam]\ndamping = {type = "rayleigh", modes = 1}', "bridge.beam.damping.modes"),
]


@pytest.mark.parametrize("command", ["check", "run"])
@pytest.mark.parametrize("src, old, new, field", CASES)
def test_bad_cases_print_one_line_naming_file_and_field(tmp_path, capsys, command, src, old, new, field):
    path = edited(tmp_path, src, old, new)
    argv = [command, path] + (["--out", str(tmp_path / "out"), "--no-plot"] if command == "run" else [])
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err
    assert err.startswith(f"vbikit: {path}: invalid configuration: {field} = "), err


def test_no_traceback_from_the_installed_command(tmp_path):
    path = edited(tmp_path, BRIDGE, b'type = "half_car"', b'type = ["moving_force"]')
    p = subprocess.run([sys.executable, "-m", "vbikit", "check", path], capture_output=True, text=True)
    assert p.returncode == 2 and "Traceback" not in p.stderr and p.stderr.count("\n") == 1


@pytest.mark.parametrize("old, new, field, rule", [
    # The stability limit, the Rayleigh modes and the profile coverage are found by the
    # core's preparation, which check now runs.
    (b'type = "newmark"\ngamma = 0.5\nbeta = 0.25', b'type = "central_difference"', "time_step", "stability limit"),
    (b"[bridge.beam]", b'[bridge.beam]\ndamping = {type = "rayleigh", modes = [1, 50], ratios = [0.02, 0.02]}',
     "bridge.beam.damping", ""),
    (b'type = "smooth"', b'type = "sampled"\nelevation = [0.0, 0.01, 0.0]\nspacing = 1.0', "profiles[0]", "too short"),
])
def test_check_refuses_what_run_refuses(tmp_path, capsys, old, new, field, rule):
    if old.startswith(b'type = "newmark"'):
        path = edited(tmp_path, BRIDGE, b"time_step = 1e-3", b"time_step = 5e-2")
        path = edited(tmp_path, path, old, new, "cd.toml")
    else:
        path = edited(tmp_path, BRIDGE, old, new)
    assert main(["check", path]) == 2
    err = capsys.readouterr().err
    assert f"invalid configuration: {field}" in err and rule in err
    assert main(["run", path, "--out", str(tmp_path / "out"), "--no-plot"]) == 2
    assert f"invalid configuration: {field}" in capsys.readouterr().err


def test_check_accepts_a_ride_case_and_refuses_a_bad_one(tmp_path, capsys):
    ride = os.path.join(EXAMPLES, "ride", "ride_iso8608_class_c.toml")
    assert main(["check", ride]) == 0
    assert "valid ride case" in capsys.readouterr().out
    with open(ride, "rb") as f:
        raw = f.read()
    bad = tmp_path / "ride.toml"
    bad.write_bytes(b"coherence = 2.0\n" + raw)
    assert main(["check", str(bad)]) == 2
    assert "invalid configuration: coherence = '2': must be in [0, 1]" in capsys.readouterr().err


def test_check_prints_what_the_core_will_do(capsys):
    assert main(["check", BRIDGE]) == 0
    out = capsys.readouterr().out
    assert "10350 steps over 10.35 s" in out and "MiB" in out


# --- batches ----------------------------------------------------------------------------------

def test_a_batch_records_a_bad_case_and_goes_on(tmp_path, capsys):
    cases = tmp_path / "cases"
    cases.mkdir()
    edited(cases, BRIDGE, b'type = "half_car"', b'type = ["moving_force"]', "a_bad.toml")
    edited(cases, os.path.join(EXAMPLES, "moving_force.toml"), b"", b"", "b_good.toml")
    out = tmp_path / "out"
    log = open(tmp_path / "log.txt", "w+")
    done = vb.run_batch([str(cases)], str(out), log=log)
    assert list(done) == ["b_good"] and os.path.exists(out / "b_good.npz")
    assert set(done.failed) == {"a_bad"}
    f = done.failed["a_bad"]
    assert (f.kind, f.field, f.exit_code) == ("config", "vehicles[0].vehicle.type", 2)
    assert f.file.endswith("a_bad.toml")
    log.seek(0)
    text = log.read()
    assert "a_bad: FAILED: " in text and "a_bad.toml: invalid configuration: vehicles[0].vehicle.type" in text
    record = (out / "a_bad.failed.txt").read_text()
    assert "field: vehicles[0].vehicle.type" in record and "rule: must be one of" in record
    # The CLI goes on too, and exits with the failure's code; a rerun tries the bad case again.
    assert main(["batch", str(cases), "--out", str(out)]) == 2
    assert "1 case(s) failed" in capsys.readouterr().err
    # Fixed, the case runs and its failure record goes.
    edited(cases, BRIDGE, b"", b"", "a_bad.toml")
    done = vb.run_batch([str(cases)], str(out), log=log)
    assert not done.failed and os.path.exists(out / "a_bad.npz") and not os.path.exists(out / "a_bad.failed.txt")


def test_a_batch_cleans_the_temporaries_of_killed_runs(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = out / f"x.npz.tmp-{dead.pid}"
    stale.write_bytes(b"")
    mine = out / f"y.npz.tmp-{os.getpid()}"  # a live process's file is left alone
    mine.write_bytes(b"")
    log = open(tmp_path / "log.txt", "w+")
    vb.run_batch([], str(out), log=log)
    assert not stale.exists() and mine.exists()
    log.seek(0)
    assert "removed stale temporary" in log.read()
