"""Peak memory of one run against its length: 1e4, 1e5 and 1e6 steps of a 2-DOF quarter car
on an ISO 8608 road (every step kept in the histories), streamed to a store
(``vbikit.stream.run_to_store``) and in memory (``Model.run``), each in a fresh process
(peak resident set size, ``VmHWM``, once the model is prepared and at the end). Streamed,
what the run adds should stay flat (one chunk of history held at a time); in memory it grows
with the run. The prepared model grows with the road's length (its profile samples).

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

import vbikit

# The vbikit this process imported (the source tree or an installed one) is the one measured.
PYTHON = os.path.dirname(os.path.dirname(os.path.abspath(vbikit.__file__)))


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


def peak_kib() -> int:
    """This process's peak resident set [KiB]: ``VmHWM`` of /proc/self/status (its own
    address space: ``ru_maxrss`` would include the parent's size at the fork that started
    it), else ``ru_maxrss``."""
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def _child(steps: int, streamed: bool) -> None:
    import vbikit as vb
    sim = vb.from_spec(case(steps))
    model = vb.prepare(sim, streamed=streamed)  # streamed: as a batch prepares it
    before = peak_kib()
    if streamed:
        from vbikit.stream import run_to_store
        with tempfile.TemporaryDirectory() as d:
            run_to_store(sim, os.path.join(d, "run.zarr"), model=model, checkpoint_interval=-1)
    else:
        model.run()
    after = peak_kib()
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
    modes = [False, True]
    print("peak RSS [MiB] of a fresh process: once the model is prepared / at the end of the run")
    print(f"{'steps':>10} " + " ".join(f"{'streamed' if m else 'in memory':>16}" for m in modes))
    for steps in (10_000, 100_000, 1_000_000):
        cells = [measure(steps, m) for m in modes]
        print(f"{steps:>10} " + " ".join(f"{c['prepared_kib'] / 1024:7.1f} / {c['peak_kib'] / 1024:6.1f}" for c in cells))


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--child":
        _child(int(sys.argv[2]), bool(int(sys.argv[3])))
    else:
        main()
