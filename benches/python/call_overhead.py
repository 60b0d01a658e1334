"""The fixed cost of one ``vb.simulate`` call, split into its parts (medians of many calls).

    python benches/python/call_overhead.py [--calls 300] [--full-calls 15] [--json]

The case is compare.py's main job (the 10 t half car at 10 m/s over the 100 m, 20-element
beam, dt = 1e-3 s), run with 1 step (``duration = 1e-3``: the call's fixed cost) and with the
full crossing (10 350 steps), each with the default outputs and with the outputs the numpy
baseline computes (``compare.ASKED``). Parts, each timed on its own (medians of ``--calls``
calls, ``--full-calls`` for the full crossing):

- ``to_json``: ``vbikit.spec.to_json(sim)``, the string the call sends;
- ``core.prepare``: ``_core.prepare(json)``: parse, validate, assemble, modal analysis;
- ``core.run``: ``PreparedModel.run()``: the time loop, the result table and its conversion
  to numpy arrays;
- ``core.simulate``: ``_core.simulate(json)`` (the two above in one call);
- ``Result.from_dict``: the Python ``Result`` built from the core's table;
- ``vb.simulate``: the whole public call.

The core keeps the modal analysis of the beams it prepared last (``setup_cache.rs``), so a
repeated call on the same bridge (every row above after the first call) skips it; the last
row, a new beam each call, is the cost of a first call.

The core's own split (serde parse, ``prepare``, the run, ``into_table``) is in instruction
counts: ``valgrind --tool=callgrind target/release/examples/profile_step ensemble FILE 1`` on
the 1-step spec this script writes with ``--write-spec FILE``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare  # noqa: E402  (the case's numbers and ASKED)
import numpy as np  # noqa: E402


def simulation(duration=None, outputs=None, ei_ulps: int = 0):
    """compare.py's case as a vbikit.Simulation (``ei_ulps``: EI that many ulps above the
    case's, a beam the core has not kept the modal analysis of)."""
    import vbikit as vb
    c = compare
    car = vb.HalfCar(sprung_mass=c.MS, front_distance=c.D1, rear_distance=c.D2,
                     front_unsprung_mass=c.MU, rear_unsprung_mass=c.MU,
                     front_suspension_stiffness=c.KS, rear_suspension_stiffness=c.KS,
                     front_suspension_damping=c.CS, rear_suspension_damping=c.CS,
                     front_tyre_stiffness=c.KU, rear_tyre_stiffness=c.KU,
                     front_tyre_damping=0.0, rear_tyre_damping=0.0, pitch_inertia=c.MS * c.D1 * c.D2)
    ei = float(np.frombuffer((np.float64(c.EI).view(np.int64) + ei_ulps).tobytes(), dtype=np.float64)[0])
    bridge = vb.Bridge(vb.Beam.uniform(c.L, 20, flexural_rigidity=ei, mass_per_length=c.RHOA))
    extra = {"outputs": vb.Outputs(**outputs)} if outputs else {}
    return vb.Simulation(bridge, [vb.VehicleRun(car, speed=c.V)], time_step=c.DT, duration=duration, **extra)


def median_ms(fn, calls: int) -> float:
    fn()  # warm: imports, first-use caches, the thread pools
    times = []
    for _ in range(calls):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def cold_split(calls: int, outputs=None) -> dict:
    """The 1-step call on a beam whose modal analysis the core has not kept (a new EI each
    call, cycling through more beams than the core keeps): the set-up a first call pays."""
    import vbikit as vb
    from vbikit import _core
    from vbikit.spec import to_json
    sims = [simulation(1e-3, outputs, ei_ulps=k + 1) for k in range(3 * CORE_KEPT)]
    jsons = [to_json(s) for s in sims]
    it = {"prepare": 0, "simulate": 0, "vb": 0}

    def nxt(key, seq):
        it[key] = (it[key] + 1) % len(seq)
        return seq[it[key]]
    return {
        "to_json": float("nan"),
        "core.prepare": median_ms(lambda: _core.prepare(nxt("prepare", jsons), False), calls),
        "core.run": float("nan"),
        "core.simulate": median_ms(lambda: _core.simulate(nxt("simulate", jsons), None), calls),
        "Result.from_dict": float("nan"),
        "vb.simulate": median_ms(lambda: vb.simulate(nxt("vb", sims), progress=False), calls),
    }


#: Beams whose spectral modes the core keeps (``vbikit_core::setup_cache::CAPACITY``).
CORE_KEPT = 8


def split(sim, calls: int) -> dict:
    import vbikit as vb
    from vbikit import _core
    from vbikit.results import Result
    from vbikit.spec import to_json
    js = to_json(sim)
    model = _core.prepare(js, False)
    raw = model.run(None, None)
    deck = sim.bridge.length
    return {
        "to_json": median_ms(lambda: to_json(sim), calls),
        "core.prepare": median_ms(lambda: _core.prepare(js, False), calls),
        "core.run": median_ms(lambda: model.run(None, None), calls),
        "core.simulate": median_ms(lambda: _core.simulate(js, None), calls),
        "Result.from_dict": median_ms(lambda: Result.from_dict(raw, deck_length=deck), calls),
        "vb.simulate": median_ms(lambda: vb.simulate(sim, progress=False), calls),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=300, help="calls timed per part, 1-step case")
    ap.add_argument("--full-calls", type=int, default=15, help="calls timed per part, full crossing")
    ap.add_argument("--json", action="store_true", help="print the medians as one JSON object")
    ap.add_argument("--write-spec", metavar="FILE", help="write the 1-step spec (ASKED outputs) for profile_step and exit")
    args = ap.parse_args(argv)
    if args.write_spec:
        from vbikit.spec import to_json
        with open(args.write_spec, "w") as f:
            f.write(to_json(simulation(1e-3, compare.ASKED)))
        return 0
    out = {}
    for label, duration, calls in (("1 step", 1e-3, args.calls), ("10 350 steps", None, args.full_calls)):
        for outs_label, outs in (("default outputs", None), ("baseline's outputs", compare.ASKED)):
            key = f"{label}, {outs_label}"
            out[key] = split(simulation(duration, outs), calls)
    out["1 step, baseline's outputs, new beam"] = cold_split(args.calls, compare.ASKED)
    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float("nan")
    print(f"medians [ms], load {load:.2f}")
    parts = list(next(iter(out.values())))
    print(f"{'case':<38}" + "".join(f"{p:>17}" for p in parts))
    for key, row in out.items():
        print(f"{key:<38}" + "".join(f"{row[p]:>17.4f}" for p in parts))
    return 0


if __name__ == "__main__":
    sys.exit(main())
