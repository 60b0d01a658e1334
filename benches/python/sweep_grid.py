"""A parameter sweep of the eccentric flexible vehicle study's case: GJ/EI x speed, Monte Carlo
samples per point, through ``vb.sweep`` (threads over the grid points).

Case: the TATA 3516C truck (5 elastic body modes) 1 m off the centre line of the 20 m
bending-torsion bridge (4 bending + 3 torsion modes, dt = 2 ms) on the "poor" deck; the
quantity is the ensemble DAF (the core's statistics: one pass over the samples).

Run: ``python benches/python/sweep_grid.py [N_GJ N_SPEED SAMPLES]`` (default 10 10 100, the
study size of a design chart; ``4 4 20`` for a quick look).
"""

import os
import sys
import time

import numpy as np

import vbikit as vb

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir, "tests"))
from test_sweep_trends import paper_case  # noqa: E402


def main():
    n_gj, n_v, n_s = (int(a) for a in (sys.argv[1:4] if len(sys.argv) >= 4 else (10, 10, 100)))
    grid = {"gj_ei_ratio": np.linspace(0.002, 0.01, n_gj).tolist(), "vehicles[0].speed": np.linspace(10.0, 25.0, n_v).tolist()}
    for workers in (1, os.cpu_count() or 1):
        t0 = time.perf_counter()
        ds = vb.sweep(paper_case(), grid, quantities=("ensemble_daf",), samples=n_s, workers=workers)
        dt = time.perf_counter() - t0
        runs = n_gj * n_v * n_s
        print(f"{n_gj} x {n_v} grid x {n_s} samples = {runs} runs, {workers} worker(s): {dt:.2f} s "
              f"({1e3 * dt / runs:.2f} ms per run); DAF {float(ds['ensemble_daf'].min()):.3f}..{float(ds['ensemble_daf'].max()):.3f}")


if __name__ == "__main__":
    main()
