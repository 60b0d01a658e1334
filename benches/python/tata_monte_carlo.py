"""1000 Monte Carlo crossings of the TATA 3516C truck on the 20 m bending-torsion bridge through
Python: the eccentric flexible vehicle study's headline ensemble (goal: at most 10 s on a
2-core machine).

Case (the study's section 4.2, as in ``tests/test_sweep_trends.py``): the built-in flexible
TATA 3516C truck (5 elastic body modes) at 60 km/h, 1 m off the centre line, on the 20 m RC
T-beam bridge (m_b = 11150 kg/m, EI = 3.7e10 N m^2, GJ = 1.695e10 N m^2, I_b = m_b b^2 / 12
with the 8.6 m deck: not printed in the paper) with the "poor" deck (S(Omega0) = 16e-6 m^3,
the truck's whole approach covered), 2 % Rayleigh damping, dt = 2 ms, the response read at
midspan on the truck's path. The bridge is modal (4 bending + 3 torsion modes) by default;
``--fe`` runs the FE bending-torsion beam (20 elements, 3 DOFs a node) instead.

Measured: ``Model.statistics(N)`` (the core folds the runs: mean, std, peaks, ensemble DAF)
and ``Model.run_many(N)`` (every run's histories back to Python), each the median of
``--repeats`` on the prepared model (preparation excluded and printed apart), on every core
(rayon's default) and with ``--threads``. Checks that ``run_many`` on all cores equals serial
runs bit for bit on the first samples.

Run: ``python benches/python/tata_monte_carlo.py [--samples 1000] [--repeats 3] [--fe]
[--threads T]``.
"""

import argparse
import os
import statistics
import time

import numpy as np

import vbikit as vb

KMH60 = 60.0 / 3.6


def tata_case(fe=False, e=1.0):
    m_b, ei, span = 11150.0, 3.7e10, 20.0
    beam = vb.Beam.uniform([span], 20, ei, m_b, damping=vb.Rayleigh((1, 2), (0.02, 0.02)),
                           torsional_stiffness=1.695e10, polar_mass_per_length=m_b * 8.6 ** 2 / 12.0)
    truck = vb.FlexibleTruck.builtin("tata_3516c")
    deck = vb.DeckRoughness(length=span + 40.0, x_start=-20.0, s_omega0=16e-6, seed=1)
    form = vb.FE() if fe else vb.Modal(4, torsion_modes=3)
    return vb.Simulation(vb.Bridge(beam, form),
                         [vb.VehicleRun(truck, speed=KMH60, lateral_position=e, approach_length=12.0)],
                         profiles=[deck], time_step=2e-3,
                         outputs=vb.Outputs(positions=[span / 2], lateral_positions=[e]))


def timed(f, repeats):
    """Median wall time, the wall times, the median CPU time of the process (every thread: on
    a shared machine the CPU time is what the runs cost, the wall time what they waited) and
    the last output."""
    times, cpu, out = [], [], None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        out = f()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(times), times, statistics.median(cpu), out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=None, help="threads of the ensemble (default: one per core)")
    ap.add_argument("--fe", action="store_true", help="the FE bending-torsion beam instead of the modal bridge")
    args = ap.parse_args()
    n = args.samples
    threads = args.threads
    shown = threads if threads is not None else f"{os.cpu_count()} (one per core)"

    t0 = time.perf_counter()
    model = vb.prepare(tata_case(fe=args.fe))
    t_prep = time.perf_counter() - t0
    print(f"TATA 3516C, 20 m bending-torsion bridge ({'FE, 20 elements' if args.fe else 'modal 4 + 3'}), "
          f"'poor' deck, 60 km/h, e = 1 m: {model.n_steps} steps a run; preparation {1e3 * t_prep:.1f} ms")
    print(f"threads: {shown}; load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")

    t_stat, ts, c_stat, st = timed(lambda: model.statistics(n, threads=threads, progress=False), args.repeats)
    print(f"Model.statistics({n}): median {t_stat:.3f} s of {len(ts)} ({', '.join(f'{t:.3f}' for t in ts)}), "
          f"{1e3 * t_stat / n:.3f} ms a run, CPU {c_stat:.3f} s; ensemble DAF {float(st.daf[0]):.5f}, "
          f"peak CoV of the midspan displacement {float(st.peak_cov('displacement').ravel()[0]):.4f}")

    t_many, ts, c_many, runs = timed(lambda: model.run_many(n, threads=threads, progress=False), args.repeats)
    print(f"Model.run_many({n}):   median {t_many:.3f} s of {len(ts)} ({', '.join(f'{t:.3f}' for t in ts)}), "
          f"{1e3 * t_many / n:.3f} ms a run, CPU {c_many:.3f} s")

    k = min(n, 8)
    serial = model.run_many(k, threads=1, progress=False)
    same = all(np.array_equal(a.displacement, b.displacement) and np.array_equal(a.contact_force, b.contact_force)
               for a, b in zip(serial, runs[:k]))
    print(f"run_many on {shown} thread(s) == serial runs (first {k} samples, bit for bit): {same}")
    print(f"goal 10 s for {n} crossings: {'met' if max(t_stat, t_many) <= 10.0 else 'NOT met'} "
          f"(statistics {t_stat:.2f} s, run_many {t_many:.2f} s); load average after: "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
