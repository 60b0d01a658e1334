"""Mean and standard deviation histories of the bridge's midspan response over Monte Carlo
deck realisations at three speeds: the eccentric flexible vehicle study of Lalthlamuana and
Talukdar (2014), section 4.2.1 and its Figures 6-11 (the speeds are not printed there; 40, 60
and 80 km/h here), with the coefficient of variation of the peaks (the paper reports 0.11,
0.183 and 0.105 for displacement, velocity and acceleration).

Histories are not grid quantities of ``vbikit sweep`` (each speed has its own time axis), so
this study is a short script on the case of ``eccentricity.toml`` (its [sweep] table unused).

Run: ``python examples/studies/mean_std_histories.py [--samples N] [--out DIR]``
"""

import argparse
import dataclasses
import os

import numpy as np

import vbikit as vb
from vbikit.sweep_case import load_sweep_case

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--samples", type=int, default=50, help="deck realisations per speed (default 50)")
    p.add_argument("--out", default="vbikit-out")
    args = p.parse_args()
    base, _ = load_sweep_case(os.path.join(HERE, "eccentricity.toml"))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = (("displacement", "m"), ("velocity", "m/s"), ("acceleration", "m/s^2"))
    fig, axes = plt.subplots(len(names), 2, figsize=(11, 8), sharex=True)
    for kmh in (40.0, 60.0, 80.0):
        sim = dataclasses.replace(base, vehicles=(dataclasses.replace(base.vehicles[0], speed=kmh / 3.6),))
        st = vb.prepare(sim).statistics(args.samples)
        t = st.time
        covs = []
        for row, (name, unit) in enumerate(names):
            axes[row, 0].plot(t, st.mean(name)[:, 0], label=f"{kmh:g} km/h")
            axes[row, 1].plot(t, st.std(name)[:, 0], label=f"{kmh:g} km/h")
            axes[row, 0].set_ylabel(f"mean {name} [{unit}]")
            axes[row, 1].set_ylabel(f"std {name} [{unit}]")
            covs.append(float(st.peak_cov(name)[0]))
        print(f"{kmh:g} km/h, {args.samples} samples: CoV of the peak displacement, velocity, acceleration "
              f"{covs[0]:.3f}, {covs[1]:.3f}, {covs[2]:.3f}; ensemble DAF {float(st.daf[0]):.3f}")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize="small")
    fig.suptitle("midspan on the vehicle's path (e = 1 m), TATA 3516C on the 20 m bridge, poor deck")
    fig.tight_layout()
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "mean_std_histories.png")
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
