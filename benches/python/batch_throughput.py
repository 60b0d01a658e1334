"""Batch throughput: the same batch on 1 and 2 worker threads (parallel efficiency), and,
when the core streams runs, the cost of checkpointing and a long run streamed to disk
against the same run in memory.

1. Throughput: a batch of ``N`` runs (a 2-DOF quarter car on ISO 8608 class C roads, two
   speeds x N/2 samples, 600 s of travel each = 6e5 steps, every 10th step kept) through
   ``vb.run_batch(..., workers=w)`` into a fresh directory, ``w`` = 1 and 2; prints the
   median wall time of ``repeats`` batches each, runs per second, and the parallel
   efficiency ``t1 / (2 t2)`` (1.0: two workers twice as fast), and the process's CPU time
   over its wall time (about 2 with two workers when both cores are free: the core releases
   the GIL; a busy machine shows lower).
2. Checkpoints (streamed runs only): one 1e6-step run through ``run_to_store`` with a
   checkpoint every 0.5 s against none (``checkpoint_interval=-1``): the ratio of times.
3. Streamed against in memory (streamed runs only): the same 1e6-step run through
   ``run_to_store`` and through ``Model.run`` (whole history in memory).

Run: ``python benches/python/batch_throughput.py [N] [repeats]`` (defaults 16 and 3). The
machine should be otherwise idle: the ratio measures the cores, not the neighbours.
"""

from __future__ import annotations

import os
import resource
import shutil
import statistics
import sys
import tempfile
import time

import vbikit as vb
from vbikit.batch_plan import BatchPlan
from vbikit.batch_runner import store_api, streaming_available

CASE = {
    "time_step": 1e-3, "duration": 600.0,
    "profiles": [{"type": "iso8608", "class": "C", "length": 15030.0, "x_start": -10.0, "spacing": 0.05,
                  "method": "fft", "seed": 11}],
    "vehicles": [{"speed": 10.0, "vehicle": {
        "type": "quarter_car_2", "sprung_mass": 195.5, "unsprung_mass": 25.35, "suspension_stiffness": 30000.0,
        "suspension_damping": 1000.0, "tyre_stiffness": 181000.0, "tyre_damping": 0.0}}],
    "outputs": {"history_every": 10},
}


def plan(n: int) -> BatchPlan:
    return BatchPlan.from_dict({"base": CASE, "grid": {"vehicles[0].speed": [10.0, 20.0]},
                                "samples": {"start": 0, "stop": max(1, n // 2)}})


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def one_batch(n: int, workers: int, cpu: list) -> float:
    out = tempfile.mkdtemp(prefix="vbikit-bench-")
    try:
        with open(os.devnull, "w") as log:
            t0, c0 = time.perf_counter(), _cpu()
            res = vb.run_batch(plan(n), out, workers=workers, progress=False, log=log)
            seconds = time.perf_counter() - t0
            cpu.append((_cpu() - c0) / seconds)
        assert not res.failed, res.failed
        return seconds
    finally:
        shutil.rmtree(out, ignore_errors=True)


def timed_batches(n: int, repeats: int):
    """Medians of 1-worker and 2-worker batches, run alternately (a neighbour's load then
    weighs on both alike)."""
    t1, t2, c1, c2 = [], [], [], []
    for _ in range(repeats):
        t1.append(one_batch(n, 1, c1))
        t2.append(one_batch(n, 2, c2))
    return statistics.median(t1), statistics.median(t2), statistics.median(c1), statistics.median(c2)


def long_run(steps: int):
    sim = vb.from_spec({**CASE, "duration": steps * 1e-3, "outputs": {"history_every": 1},
                        "profiles": [{**CASE["profiles"][0], "length": 10.0 * steps * 1e-3 + 30.0}]})
    return sim, vb.prepare(sim)


def timed_store(sim, model, repeats: int, **kw) -> float:
    run_to_store, _ = store_api()
    times = []
    for _ in range(repeats):
        d = tempfile.mkdtemp(prefix="vbikit-bench-")
        try:
            t0 = time.perf_counter()
            run_to_store(sim, os.path.join(d, "run.zarr"), model=model, **kw)
            times.append(time.perf_counter() - t0)
        finally:
            shutil.rmtree(d, ignore_errors=True)
    return statistics.median(times)


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 16
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    p = plan(n)
    print(f"Batch throughput, {len(p.runs)} runs of {int(CASE['duration'] / CASE['time_step'])} steps "
          f"({'streamed' if streaming_available() else 'in-memory stand-in store'}), median of {repeats}:")
    t1, t2, c1, c2 = timed_batches(n, repeats)
    print(f"  1 worker : {t1:7.3f} s ({len(p.runs) / t1:.2f} runs/s, CPU time / wall time {c1:.2f})")
    print(f"  2 workers: {t2:7.3f} s ({len(p.runs) / t2:.2f} runs/s, CPU time / wall time {c2:.2f})")
    print(f"  speed-up {t1 / t2:.2f}x, parallel efficiency t1 / (2 t2) = {t1 / (2 * t2):.2f} "
          f"({os.cpu_count()} cores on this machine, load average {os.getloadavg()[0]:.1f})")
    if not streaming_available():
        print("Checkpoint cost and streamed vs in-memory: not measured (this build of the core cannot stream runs).")
        return
    sim, model = long_run(1_000_000)
    with_ckpt = timed_store(sim, model, repeats, checkpoint_interval=0.5)
    without = timed_store(sim, model, repeats, checkpoint_interval=-1)
    print(f"1e6-step run streamed: checkpoint every 0.5 s {with_ckpt:.3f} s, none {without:.3f} s, "
          f"cost {100 * (with_ckpt / without - 1):+.1f} %")
    mem = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        model.run()
        mem.append(time.perf_counter() - t0)
    print(f"1e6-step run in memory {statistics.median(mem):.3f} s, streamed (no checkpoints) {without:.3f} s, "
          f"ratio {without / statistics.median(mem):.2f}")


if __name__ == "__main__":
    main()
