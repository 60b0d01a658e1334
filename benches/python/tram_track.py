"""End-to-end time of a tram crossing on a Green's-function track through Python: the
example case examples/rail/tram_40kmh.toml (8 wheels, 2 receivers, dt = 1e-4 s) run for
10 s (10^5 steps). Prints the preparation (kernel tabulation) and run times, median of
`--repeat` runs.

Run: python benches/python/tram_track.py [--repeat 3] [--duration 10] [--horizontal]
(``--horizontal``: the receivers record x, y and z, ``Track(receiver_components=("x", "y", "z"))``.)
"""

import argparse
import dataclasses
import os
import statistics
import time

import vbikit as vb

HERE = os.path.dirname(os.path.abspath(__file__))
CASE = os.path.join(HERE, os.pardir, os.pardir, "examples", "rail", "tram_40kmh.toml")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--duration", type=float, default=10.0)
    p.add_argument("--horizontal", action="store_true", help="record the horizontal components too")
    a = p.parse_args()
    sim = dataclasses.replace(vb.load_case(CASE), duration=a.duration)
    if a.horizontal:
        sim = dataclasses.replace(sim, track=dataclasses.replace(sim.track, receiver_components=("x", "y", "z")))
    prep, run, total = [], [], []
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        model = vb.prepare(sim)
        t1 = time.perf_counter()
        res = model.run()
        t2 = time.perf_counter()
        prep.append(t1 - t0)
        run.append(t2 - t1)
        total.append(t2 - t0)
    comps = "x, y, z" if a.horizontal else "z"
    print(f"tram crossing: {res.n_steps} steps, {res.n_wheels} wheels, {res.receiver_x.size} receivers ({comps})")
    print(f"median of {a.repeat}: prepare {statistics.median(prep):.2f} s, run {statistics.median(run):.2f} s, "
          f"total {statistics.median(total):.2f} s")


if __name__ == "__main__":
    main()
