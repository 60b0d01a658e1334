"""Peak memory of one run against its length: 1e4, 1e5 and 1e6 steps of a 2-DOF quarter car
on an ISO 8608 road (every step kept in the histories), streamed to a store
(``vbikit.stream.run_to_store``) and in memory (``Model.run``), each in a fresh process
(peak resident set size, ``ru_maxrss``). Streamed, the peak should stay flat (one chunk of
history held at a time); in memory it grows with the run.

Run: ``python benches/python/batch_memory.py``. ``measure(steps, streamed)`` is also used by
tests/test_batch_memory.py.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
PYTHON = os.path.abspath(os.path.join(HERE, os.pardir, os.pardir, "python"))


def case(steps: int) -> dict:
    duration = steps * 1e-3
    return {
        "time_step": 1e-3, "duration": duration,
        "profiles": [{"type": "iso8608", "class": "C", "length": 10.0 * duration + 30.0, "x_start": -10.0,
                      "spacing": 0.05, "method": "fft", "seed": 5}],
        "vehicles": [{"speed": 10.0, "vehicle": {
            "type": "quarter_car_2", "sprung_mass": 195.5, "unsprung_mass": 25.35, "suspension_stiffness": 30000.0,
            "suspension_damping": 1000.0, "tyre_stiffness": 181000.0, "tyre_damping": 0.0}}],
    }


def _child(steps: int, streamed: bool) -> None:
    import vbikit as vb
    sim = vb.from_spec(case(steps))
    model = vb.prepare(sim)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    if streamed:
        from vbikit.stream import run_to_store
        with tempfile.TemporaryDirectory() as d:
            run_to_store(sim, os.path.join(d, "run.zarr"), model=model, checkpoint_interval=-1)
    else:
        model.run()
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({"steps": steps, "streamed": streamed, "peak_kib": after, "prepared_kib": before}))


def measure(steps: int, streamed: bool) -> dict:
    """Peak RSS [KiB] of a fresh process running one ``steps``-step run (and its peak once the
    model was prepared, before the run)."""
    env = dict(os.environ, PYTHONPATH=PYTHON + os.pathsep + os.environ.get("PYTHONPATH", ""))
    p = subprocess.run([sys.executable, os.path.abspath(__file__), "--child", str(steps), str(int(streamed))],
                       capture_output=True, text=True, env=env, timeout=600)
    if p.returncode != 0:
        raise RuntimeError(p.stderr)
    return json.loads(p.stdout.strip().splitlines()[-1])


def main() -> None:
    sys.path.insert(0, PYTHON)
    from vbikit.batch_runner import streaming_available
    modes = [False] + ([True] if streaming_available() else [])
    print("peak RSS of one run [MiB] (fresh process each):")
    print(f"{'steps':>10} " + " ".join(f"{'streamed' if m else 'in memory':>12}" for m in modes))
    for steps in (10_000, 100_000, 1_000_000):
        cells = [measure(steps, m)["peak_kib"] / 1024 for m in modes]
        print(f"{steps:>10} " + " ".join(f"{c:12.1f}" for c in cells))
    if not streaming_available():
        print("streamed: not measured (this build of the core cannot stream runs)")


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--child":
        _child(int(sys.argv[2]), bool(int(sys.argv[3])))
    else:
        main()
