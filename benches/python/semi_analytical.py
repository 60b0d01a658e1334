"""The semi-analytical solver against Newmark on the same case: time and error of each.

Cases:
1. The issue's case: the TATA 3516C flexible truck (5 elastic body modes) at 60 km/h, 1 m off
   the centre line of the eccentric flexible vehicle paper's 20 m bending-torsion bridge (4
   bending + 3 torsion modes, the torsion on the bridge, read by both solvers) on the "poor"
   deck (S(Omega0) = 16e-6 m^3, 1000 harmonics, 0.01-3 cycle/m). The deck is the exact
   harmonic sum (``method = "harmonic_exact"``): the semi-analytical solver integrates it in
   closed form (``roughness_integrals = "closed_form"``) or samples it at the step ends
   (``"first_order_hold"``); Newmark samples it at every step.
2. The TATA truck centred on the 20 m bridge (bending only) over a 10 mm cosine bump.
3. The validation case of the paper's section 4.1 (two-axle vehicle, 16.764 m bridge, EI as
   printed), smooth deck.

The error is the largest difference of the output displacement (midspan at the wheel path's
lateral position in case 1) from the converged answer (Newmark at 1/1000 of the largest
step in case 1, the semi-analytical run at a 16x finer step otherwise), relative to its peak.
Times are medians of repeats of ``Model.run`` on a prepared model (preparation excluded, one
core).

Run: ``python benches/python/semi_analytical.py [--issue]`` (``--issue``: case 1 only).
"""

import statistics
import sys
import time

import numpy as np

import vbikit as vb

KMH60 = 60.0 / 3.6


def issue_case(solver, dt):
    # "sampled:" + solver: the same deck realisation splined on a grid (the default
    # ``method = "harmonic"``, 16 points per shortest wavelength) instead of the exact sum.
    method = "harmonic_exact"
    if isinstance(solver, str) and solver.startswith("sampled:"):
        method, solver = "harmonic", solver[len("sampled:"):]
    L, m_b = 20.0, 11150.0
    # 80 elements: Newmark's modal form (FE modes, linear torsion elements) is then within
    # 3e-5 of the closed-form modes (with 20 elements the converged answers differ by 3e-4).
    beam = vb.Beam.uniform([L], 80, 3.7e10, m_b, damping=vb.Rayleigh((1, 2), (0.02, 0.02)),
                           torsional_stiffness=1.695e10, polar_mass_per_length=m_b * 8.6 ** 2 / 12.0)
    truck = vb.FlexibleTruck.builtin("tata_3516c")
    deck = vb.DeckRoughness(length=L + 40.0, x_start=-20.0, s_omega0=16e-6, seed=1, method=method)
    return vb.Simulation(vb.Bridge(beam, vb.Modal(4, torsion_modes=3)),
                         [vb.VehicleRun(truck, speed=KMH60, lateral_position=1.0, approach_length=12.0)],
                         profiles=[deck], time_step=dt, duration=2.6, solver=solver,
                         outputs=vb.Outputs(positions=[L / 2], lateral_positions=[1.0]))


def bump_case(solver, dt):
    beam = vb.Beam.uniform([20.0], 20, 3.7e10, 11150.0, damping=vb.Rayleigh((1, 2), (0.02, 0.02)))
    truck = vb.FlexibleTruck.builtin("tata_3516c")
    return vb.Simulation(vb.Bridge(beam, vb.Modal(4)), [vb.VehicleRun(truck, speed=KMH60, approach_length=1.0)],
                         profiles=[vb.Bump(5.0, 2.0, 0.01)], time_step=dt, duration=2.4, solver=solver)


def validation_case(solver, dt):
    beam = vb.Beam.uniform([16.764], 40, 2.48e12, 1.08e4, damping=vb.Rayleigh((1, 2), (0.02, 0.02)))
    truck = vb.FlexibleTruck.builtin("validation_two_axle")
    return vb.Simulation(vb.Bridge(beam, vb.Modal(6)), [vb.VehicleRun(truck, speed=15.0, approach_length=1.0)],
                         time_step=dt, duration=1.5, solver=solver)


def timed(model, repeats):
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = model.run()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), res


SOLVERS = {
    "newmark": "newmark",
    "semi, closed form": vb.SemiAnalytical(),
    "semi, first-order hold": vb.SemiAnalytical(roughness_integrals="first_order_hold"),
    "newmark, sampled deck": "sampled:newmark",
}


def table(name, case, dts, solvers, ref_solver, ref_dt, repeats):
    t0 = time.perf_counter()
    ref = vb.prepare(case(ref_solver, ref_dt)).run()
    peak = np.abs(ref.displacement[:, 0]).max()
    print(f"\n{name}: peak {peak:.4e} m (reference {ref_solver} at dt = {ref_dt:.2e} s, {time.perf_counter() - t0:.1f} s)")
    print(f"{'solver':>24} {'dt [s]':>9} {'steps':>6} {'time [ms]':>10} {'us/step':>8} {'error [% of peak]':>18}")
    for label in solvers:
        for dt in dts:
            model = vb.prepare(case(SOLVERS[label], dt))
            t, res = timed(model, repeats)
            stride = round(dt / ref_dt)
            err = np.abs(res.displacement[:, 0] - ref.displacement[::stride, 0]).max() / peak
            n = res.time.size - 1
            print(f"{label:>24} {dt:9.5f} {n:6d} {1e3 * t:10.2f} {1e6 * t / n:8.1f} {100 * err:18.4f}")


def main():
    quick = "--issue" in sys.argv
    dts = [0.01, 0.005, 0.0025, 0.00125]
    table("The issue's case: TATA 3516C 1 m off the centre line, 20 m bending-torsion bridge, 'poor' deck, 60 km/h",
          issue_case, dts, list(SOLVERS), "newmark", dts[0] / 1000, 3)
    if quick:
        return
    for name, case in (("TATA 3516C, 20 m bridge, bump", bump_case), ("validation case (section 4.1)", validation_case)):
        table(name, case, [0.005, 0.0025, 0.00125], ["newmark", "semi, closed form"], vb.SemiAnalytical(), 0.00125 / 16, 5)


if __name__ == "__main__":
    main()
