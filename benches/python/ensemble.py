"""Prepared models, ensembles and traffic, measured in one process (medians of repeats).

1. Monte Carlo: N crossings of the 10 t half car over the 100 m bridge on ISO 8608 class C
   roads (one realisation per sample), through ``vb.simulate`` one by one (building every
   run from scratch) and through ``vb.prepare(sim).run_many(N)`` (built once, run on every
   core); prints both times and the ratio, and checks the results are identical. Then
   ``run_many(N)`` with every history and with reductions only (``Outputs(histories=False)``),
   the two alternated and nothing of earlier measurements alive (the reductions-only figure
   was once taken with the 2 N results of the measurements before it still held, about 4 GB:
   13 % slower than with histories, although a reductions-only sample costs fewer
   instructions in the core; README_BENCH.md, 2026-12-17 `record9`), with wall and process
   CPU times.
2. Traffic: the same crossing alone and with 9 or 39 more cars off the deck (half waiting to
   enter, half driving on a smooth approach 500 m away); prints the time per step of each,
   with every vehicle recorded and with only the first asked for (``Outputs(vehicles=[0])``).

Run: ``python benches/python/ensemble.py [N]`` (default N = 200).
"""

import statistics
import sys
import time

import numpy as np

import vbikit as vb
from vbikit import cases


def road(sample):
    return vb.Iso8608(length=130.0, class_="C", x_start=-10.0, spacing=0.05, method="fft", seed=1, sample=sample)


def crossing(sample=0, extra=0, outputs=None):
    car = cases.half_car_10t()
    runs = [vb.VehicleRun(car, speed=10.0)]
    for k in range(1, extra + 1):
        if k % 2:
            runs.append(vb.VehicleRun(car, speed=10.0, approach_length=500.0 + k, wheel_profiles=(1, 1)))
        else:
            runs.append(vb.VehicleRun(car, speed=10.0, approach_length=5.0, entry_time=100.0 + k, wheel_profiles=(1, 1)))
    kw = dict(duration=10.35) if extra else {}
    if outputs is not None:
        kw["outputs"] = outputs
    # The cars off the deck drive on a smooth road (profile 1).
    return vb.Simulation(cases.bridge_100m(), runs, profiles=[road(sample), vb.Smooth()], time_step=1e-3, **kw)


def timed(f, repeats=3):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    t_serial, serial = timed(lambda: [vb.simulate(crossing(k)) for k in range(n)], repeats=1)
    model = vb.prepare(crossing(0))
    t_many, many = timed(lambda: model.run_many(n), repeats=3)
    same = all(np.array_equal(a.contact_force, b.contact_force) for a, b in zip(serial, many))
    del serial, many  # ~2 MB of histories a result: not alive during the next measurements
    print(f"Monte Carlo, {n} ISO 8608 class C crossings ({model.n_steps} steps each):")
    print(f"  vb.simulate one by one : {t_serial:8.3f} s ({1e3 * t_serial / n:.2f} ms a run)")
    print(f"  prepare().run_many(n)  : {t_many:8.3f} s ({1e3 * t_many / n:.2f} ms a run), median of 3")
    print(f"  ratio {t_serial / t_many:.2f}x, results identical: {same}")
    model_reduced = vb.prepare(crossing(0, outputs=vb.Outputs(histories=False)))
    walls, cpus = {"histories": [], "reductions only": []}, {"histories": [], "reductions only": []}
    for _ in range(3):  # alternated, each result list dropped before the next run
        for label, m in (("histories", model), ("reductions only", model_reduced)):
            t0, c0 = time.perf_counter(), time.process_time()
            out = m.run_many(n)
            walls[label].append(time.perf_counter() - t0)
            cpus[label].append(time.process_time() - c0)
            del out
    for label in walls:
        print(f"  run_many(n), {label:15s}: {statistics.median(walls[label]):8.3f} s wall, "
              f"{statistics.median(cpus[label]):8.3f} s CPU (both threads), medians of 3 alternated")
    for label, outputs in (("every vehicle recorded", None), ("outputs.vehicles = [0]", vb.Outputs(vehicles=[0]))):
        print(f"Traffic, {label} (time per step, median of 5):")
        base = None
        for extra in (0, 9, 39):
            sim = crossing(0, extra, outputs)
            m = vb.prepare(sim)
            t, _ = timed(lambda: m.run(), repeats=5)
            per_step = t / m.n_steps
            base = base or per_step
            print(f"  {extra + 1:3d} vehicles: {1e6 * per_step:7.3f} us a step ({per_step / base:.2f}x one vehicle)")


if __name__ == "__main__":
    main()
