"""The kill -9 test of long-run batches, as a script (``python tests/batch_crash.py``) and for
``test_batch_crash.py``.

It writes a small batch (a quarter car on a random road, two speeds x six samples), runs it
once uninterrupted (the reference), then runs it again into another directory and SIGKILLs
``vbikit batch`` at many moments: random times drawn from a fixed seed, and inside the
critical sections of ``vbikit._faults`` ("checkpoint-write", "chunk-write", "summary-write",
"finalize"; the process signals it has reached the point, then is killed). After every kill
it checks that nothing half-written is named as complete (every ``runs/<id>.zarr`` holds
exactly the reference's bytes; ``summary.csv`` and ``summary.parquet`` are whole tables whose
rows are reference rows in batch order); then it resumes. At the end every file of the
output (stores, summary, plan) equals the reference byte for byte, and no ``*.partial`` or
temporary file is left.

An attempt that finishes the batch before its kill (the fault point was never reached) is
checked against the reference and the output is started afresh; such attempts do not count
as kills.
"""

from __future__ import annotations

import argparse
import csv
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from typing import Dict, List, Optional, Tuple

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from batch_cases import PYTHON, leftovers, tree, write_base, write_batch  # noqa: E402

FAULT_POINTS = ("checkpoint-write", "chunk-write", "summary-write", "finalize")
DURATION = 1200.0       # [s] of simulated time per run: about 0.2 s of computing
CHECKPOINT_INTERVAL = 0.05  # [s]: several checkpoints per run


def write_crash_batch(directory: str) -> str:
    base = write_base(directory, duration=DURATION)
    with open(base, "a", encoding="utf-8") as f:
        f.write("\n[outputs]\nhistory_every = 20\n")
    return write_batch(directory, f"""
        samples = {{ start = 0, stop = 6 }}
        [base]
        case = "{os.path.basename(base)}"
        [grid]
        "vehicles[0].speed" = [10.0, 14.0]
        """)


VBIKIT = [sys.executable, "-m", "vbikit"]


def _command(batch: str, out: str, workers: int, vbikit: Optional[List[str]] = None) -> List[str]:
    return (vbikit or VBIKIT) + ["batch", batch, "--out", out, "--workers", str(workers),
            "--checkpoint-interval", str(CHECKPOINT_INTERVAL), "--no-progress"]


def _env(extra: Optional[Dict[str, str]] = None) -> Dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("VBIKIT_FAULT_")}
    env["PYTHONPATH"] = PYTHON + os.pathsep + env.get("PYTHONPATH", "")
    env.update(extra or {})
    return env


def run_batch_process(batch: str, out: str, workers: int, vbikit: Optional[List[str]] = None) -> None:
    p = subprocess.run(_command(batch, out, workers, vbikit), env=_env(), capture_output=True, text=True, timeout=600)
    if p.returncode != 0:
        raise AssertionError(f"batch failed (rc {p.returncode}):\n{p.stderr}")


def schedule(seed: int, n_random: int, points: Tuple[str, ...]) -> List[Tuple[str, float]]:
    """The kill moments: ``("time", seconds)`` drawn from ``seed``, and ``(point, passes to
    let by)`` for each fault point twice, interleaved in a seeded order."""
    rng = random.Random(seed)
    moments: List[Tuple[str, float]] = [("time", round(rng.uniform(0.3, 1.6), 3)) for _ in range(n_random)]
    for name in points:
        moments += [(name, 0), (name, rng.randint(1, 3))]
    rng.shuffle(moments)
    return moments


def _csv_lines(path: str) -> List[str]:
    with open(path, encoding="utf-8", newline="") as f:
        text = f.read()
    assert text.endswith("\n"), f"{path} is not a whole table"
    list(csv.reader(text.splitlines()))  # parses
    return text.splitlines()


def _is_subsequence(part: List[str], whole: List[str]) -> bool:
    it = iter(whole)
    return all(any(x == y for y in it) for x in part)


def check_nothing_half_written(out: str, ref: str, want: Dict[str, str]) -> None:
    """What a killed batch leaves: complete stores only under final names, whole tables."""
    runs = os.path.join(out, "runs")
    for name in os.listdir(runs) if os.path.isdir(runs) else []:
        if name.endswith(".partial"):
            continue
        got = tree(os.path.join(runs, name))
        assert got == tree(os.path.join(ref, "runs", name)), f"runs/{name} is named complete but differs"
    csv_path = os.path.join(out, "summary.csv")
    if os.path.exists(csv_path):
        lines, full = _csv_lines(csv_path), _csv_lines(os.path.join(ref, "summary.csv"))
        assert lines[0] == full[0] or (len(lines) == 1 and lines[0] == "run_id,label,sample"), "summary header"
        assert _is_subsequence(lines[1:], full[1:]), "summary.csv rows are not reference rows in batch order"
    pq_path = os.path.join(out, "summary.parquet")
    if os.path.exists(pq_path):
        import pyarrow.parquet as pq
        got = pq.read_table(pq_path).to_pylist()
        full = pq.read_table(os.path.join(ref, "summary.parquet")).to_pylist()
        assert _is_subsequence([repr(r) for r in got], [repr(r) for r in full]), "summary.parquet rows"
    for rel in ("plan.json",):
        p = os.path.join(out, rel)
        if os.path.exists(p):
            assert tree(out, skip=())[rel] == want[rel], f"{rel} differs"
    failed = os.path.join(out, "failed")
    assert not (os.path.isdir(failed) and os.listdir(failed)), "a run was recorded as failed"


def crash_test(work: str, n_random: int = 8, seed: int = 20261216, workers: int = 2, log=None,
               points: Optional[Tuple[str, ...]] = None, vbikit: Optional[List[str]] = None) -> Dict[str, object]:
    """Run the whole test in ``work``; returns counts (kills, per moment kind, restarts).
    ``vbikit``: the command to run (default ``python -m vbikit``)."""
    log = log or (lambda s: None)
    os.makedirs(work, exist_ok=True)
    batch = write_crash_batch(work)
    ref, out = os.path.join(work, "ref"), os.path.join(work, "out")
    t0 = time.monotonic()
    run_batch_process(batch, ref, workers, vbikit)
    reference_seconds = time.monotonic() - t0
    want = tree(ref)
    if points is None:
        points = FAULT_POINTS
    moments = schedule(seed, n_random, points)
    stats: Dict[str, object] = {"kills": 0, "finished_before_kill": 0, "reference_seconds": round(reference_seconds, 2),
                                "points": {}, "moments": len(moments)}
    ready = os.path.join(work, "ready")
    for kind, arg in moments:
        if os.path.exists(ready):
            os.remove(ready)
        extra = {} if kind == "time" else {"VBIKIT_FAULT_PAUSE": kind, "VBIKIT_FAULT_READY": ready,
                                           "VBIKIT_FAULT_SKIP": str(int(arg))}
        proc = subprocess.Popen(_command(batch, out, workers, vbikit), env=_env(extra), stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, text=True)
        start = time.monotonic()
        while proc.poll() is None:
            if kind == "time" and time.monotonic() - start >= arg:
                break
            if kind != "time" and os.path.exists(ready):
                break
            if time.monotonic() - start > 300:
                proc.kill()
                raise AssertionError(f"{kind} {arg}: no progress in 300 s")
            time.sleep(0.005)
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
            proc.stderr.close()
            stats["kills"] += 1
            if kind != "time":
                stats["points"][kind] = stats["points"].get(kind, 0) + 1
            runs = os.path.join(out, "runs")  # a kill may come before the batch made it
            log(f"killed at {kind} {arg}: {len(os.listdir(runs)) if os.path.isdir(runs) else 0} entries in runs/")
            check_nothing_half_written(out, ref, want)
        else:
            err = proc.stderr.read()
            proc.stderr.close()
            assert proc.returncode == 0, err
            stats["finished_before_kill"] += 1
            log(f"{kind} {arg}: the batch finished before the kill; starting afresh")
            assert tree(out) == want and not leftovers(out)
            shutil.rmtree(out)
    run_batch_process(batch, out, workers, vbikit)  # the final resume
    got = tree(out)
    assert set(got) == set(want), sorted(set(got) ^ set(want))
    assert got == want, [k for k in want if got[k] != want[k]]
    assert not leftovers(out), leftovers(out)
    return stats


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--work", default="batch-crash-work", help="working directory (removed first)")
    ap.add_argument("--random", type=int, default=8, help="kills at random times (plus two per fault point)")
    ap.add_argument("--seed", type=int, default=20261216)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    shutil.rmtree(args.work, ignore_errors=True)
    stats = crash_test(args.work, args.random, args.seed, args.workers, log=print)
    print(stats)
    return 0


if __name__ == "__main__":
    sys.exit(main())
