"""vbikit vs the plain numpy baseline (the VBI lecture's MATLAB approach), same case, one process.

    python benches/python/compare.py [--repeats 15] [--baseline-repeats 5] [--no-sweep]

1. The main job: the 10 t half car (m_s = 9000 kg, I = m_s d1 d2, m_u = 500 kg, c_s = 2000 N s/m,
   k_s = 4500 N/m, k_u = 60000 N/m, d1 = d2 = 1.75 m) at 10 m/s over a 100 m simply supported
   beam (EI = 156e9 N m^2, rho A = 3000 kg/m, 20 elements, no damping), smooth road,
   dt = 1e-3 s, front axle entering at x = 0, until the rear axle leaves (10 350 steps).
   Both codes run it several times, their runs interleaved (the machine's load changes from
   second to second); the script prints median wall times, the speed ratio and
   the agreement of the midspan displacement histories (max difference / peak) and of the
   contact forces. They integrate the same equations with the same Newmark (gamma = 1/2,
   beta = 1/4) step, so they must agree to round-off (<= 1e-6 is required; a larger
   difference means one of the two is wrong, and the script then runs the quasi-static
   check on both to say which).
   vbikit runs it twice over, interleaved: with the default outputs (every history and
   reduction, the deck-peak scan) and with outputs written only for what the numpy baseline
   computes (``Outputs(histories=["displacement", "contact_force"], reductions=[])``: the
   midspan displacement and contact-force histories), and the script prints both ratios;
   the second run's arrays must equal the first's bit for bit.
2. A bridge-size sweep (20 .. 2000 elements, same 100 m beam) timing vbikit per step over the
   full crossing, minus its fixed set-up cost (a 1-step run), to show the linear growth; and
   the dense baseline per step on short runs, to show its cubic growth.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

# Single-threaded BLAS by default (override by setting the variables): on a shared 2-core
# machine OpenBLAS's threads thrash on these small matrices (50 elements: 113 ms/step with
# threads vs 0.36 ms/step without, measured), which would make the baseline look dishonestly slow.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import baseline_numpy as bn  # noqa: E402

MS, D1, D2, MU, CS, KS, KU = 9000.0, 1.75, 1.75, 500.0, 2000.0, 4500.0, 60000.0
L, EI, RHOA, V, DT = 100.0, 156e9, 3000.0, 10.0, 1e-3


#: What the numpy baseline computes: the midspan displacement and contact-force histories.
ASKED = {"histories": ["displacement", "contact_force"], "reductions": []}


def vbikit_runner(n_el: int = 20, speed: float = V, dt: float = DT, duration=None, outputs=None, new_beam: bool = False):
    """A zero-argument function running the case in vbikit; returns (time, midspan, contact_force, n_steps).
    ``outputs``: keyword arguments of ``vb.Outputs`` (default: the default outputs).
    ``new_beam``: each call on a beam the core has not prepared lately (EI a few ulps apart,
    cycling through more beams than the core keeps the modal analysis of), so every call pays
    the whole set-up, as a first call does."""
    import vbikit as vb
    if new_beam:
        runs = [_runner_on(vb, n_el, speed, dt, duration, outputs, EI * (1.0 + (k + 1) * 2.0**-50)) for k in range(24)]
        turn = [0]

        def run_new():
            turn[0] = (turn[0] + 1) % len(runs)
            return runs[turn[0]]()
        return run_new
    if hasattr(vb, "simulate") and hasattr(vb, "HalfCar"):
        return _runner_on(vb, n_el, speed, dt, duration, outputs, EI)
    return _json_runner(n_el, speed, dt, duration, outputs)


def _runner_on(vb, n_el, speed, dt, duration, outputs, ei):
    """vbikit.simulate on the case with flexural rigidity ``ei`` [N m^2]."""
    car = vb.HalfCar(sprung_mass=MS, front_distance=D1, rear_distance=D2,
                     front_unsprung_mass=MU, rear_unsprung_mass=MU,
                     front_suspension_stiffness=KS, rear_suspension_stiffness=KS,
                     front_suspension_damping=CS, rear_suspension_damping=CS,
                     front_tyre_stiffness=KU, rear_tyre_stiffness=KU,
                     front_tyre_damping=0.0, rear_tyre_damping=0.0,
                     pitch_inertia=MS * D1 * D2)
    bridge = vb.Bridge(vb.Beam.uniform(L, n_el, flexural_rigidity=ei, mass_per_length=RHOA))
    extra = {"outputs": vb.Outputs(**outputs)} if outputs else {}
    sim = vb.Simulation(bridge, [vb.VehicleRun(car, speed=speed)], time_step=dt, duration=duration, **extra)

    def run():
        r = vb.simulate(sim, progress=False)
        return r.time, r.midspan_displacement, r.contact_force, int(r.n_steps)
    return run


def _json_runner(n_el, speed, dt, duration, outputs):
    """Fallback for builds without the Python classes: the core's SimulationSpec as JSON."""
    from vbikit import _core
    x = np.linspace(0.0, L, n_el + 1).tolist()
    spec = {
        "bridge": {"beam": {"node_x": x, "flexural_rigidity": [EI] * n_el, "mass_per_length": [RHOA] * n_el,
                            "supports": [{"node": 0, "type": "pinned"}, {"node": n_el, "type": "pinned"}]},
                   "form": {"type": "fe"}},
        "profiles": [{"type": "smooth"}],
        "vehicles": [{"vehicle": {"type": "half_car", "sprung_mass": MS, "pitch_inertia": MS * D1 * D2,
                                  "front_distance": D1, "rear_distance": D2,
                                  "front_unsprung_mass": MU, "rear_unsprung_mass": MU,
                                  "front_suspension_stiffness": KS, "rear_suspension_stiffness": KS,
                                  "front_suspension_damping": CS, "rear_suspension_damping": CS,
                                  "front_tyre_stiffness": KU, "rear_tyre_stiffness": KU},
                      "speed": {"type": "constant", "value": speed}}],
        "scheme": {"type": "newmark", "gamma": 0.5, "beta": 0.25},
        "time_step": dt,
        "duration": duration,
    }
    if outputs:
        spec["outputs"] = dict(outputs)
    js = json.dumps(spec)

    def run():
        d = _core.simulate(js, None)
        t = np.asarray(d["time"], dtype=float)
        disp = np.asarray(d["displacement"], dtype=float).reshape(t.size, -1)
        pos = np.asarray(d["output_positions"], dtype=float)
        mid = disp[:, int(np.argmin(np.abs(pos - 0.5 * L)))]
        return t, mid, np.asarray(d["contact_force"], dtype=float).reshape(t.size, -1), int(d["n_steps"])
    return run


def timed(fn, repeats: int):
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times, out


def timed_interleaved(fast, fast_repeats: int, slow, slow_repeats: int):
    """Median wall times of `fast` and `slow`, their runs interleaved (a share of the fast
    runs before each slow run): on a shared machine the load changes from second to second,
    and timing one code after the other would put the two under different loads. `fast` may
    be a list of functions, run one after the other in each turn (then the medians, the
    times and the outputs of `fast` are lists too)."""
    fasts = fast if isinstance(fast, list) else [fast]
    fast_times, slow_times, fast_out, slow_out = [[] for _ in fasts], [], [None] * len(fasts), None
    per_slow = -(-fast_repeats // slow_repeats)  # ceil
    for _ in range(slow_repeats):
        for _ in range(per_slow):
            for k, f in enumerate(fasts):
                t0 = time.perf_counter()
                fast_out[k] = f()
                fast_times[k].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        slow_out = slow()
        slow_times.append(time.perf_counter() - t0)
    medians = [statistics.median(t) for t in fast_times]
    if not isinstance(fast, list):
        medians, fast_times, fast_out = medians[0], fast_times[0], fast_out[0]
    return (medians, fast_times, statistics.median(slow_times), slow_times, fast_out, slow_out)


def banner(msg: str):
    line = "!" * 78
    print(f"\n{line}\n!!! {msg}\n{line}\n")


def quasi_static_check():
    """Both codes at v = 0.1 m/s (dt = 1e-2 s) until the car is centred, against the static FE
    deflection under the two static axle loads (and the Euler-Bernoulli closed form)."""
    beam = bn.Beam()
    car = bn.HalfCar()
    W = car.static_wheel_loads()
    loads = [(0.5 * L - D2, W[1]), (0.5 * L + D1, W[0])]
    w_static = bn.static_midspan(beam, loads)
    w_cf = bn.closed_form_midspan(beam, loads)
    t_c = (0.5 * L + D1) / 0.1
    print(f"quasi-static check (v = 0.1 m/s, dt = 1e-2 s, car centred at t = {t_c:g} s):")
    print(f"  static FE {w_static:.9e} m, closed form {w_cf:.9e} m")
    r = bn.simulate_dense(car, beam, speed=0.1, dt=1e-2, t_end=t_c, record_every=10)
    print(f"  numpy baseline: {r['midspan'][-1]:.9e} m  (rel err {abs(r['midspan'][-1] / w_static - 1):.2e})")
    try:
        t, mid, P, _ = vbikit_runner(speed=0.1, dt=1e-2, duration=t_c)()
        print(f"  vbikit:         {mid[-1]:.9e} m  (rel err {abs(mid[-1] / w_static - 1):.2e}); "
              f"max |P - W| with both axles on = {np.abs(P[(t * 0.1 - D1 - D2) > 1.0] - W).max():.3g} N")
    except Exception as e:  # report, do not hide
        print(f"  vbikit failed: {type(e).__name__}: {e}")


def main_job(repeats: int, baseline_repeats: int) -> dict:
    print("=== main job: half car at 10 m/s over the 100 m, 20-element beam, dt = 1e-3 s ===")
    run_vb, run_asked, run_new = vbikit_runner(), vbikit_runner(outputs=ASKED), vbikit_runner(outputs=ASKED, new_beam=True)
    run_vb(), run_asked(), run_new()  # warm-up (import, first allocation)
    ((t_vb, t_asked, t_new), (all_vb, all_asked, all_new), t_np, all_np, ((tv, mid_vb, P_vb, n_steps), asked, _), r) = timed_interleaved(
        [run_vb, run_asked, run_new], repeats, bn.simulate_dense, baseline_repeats)
    print(f"steps: vbikit {n_steps}, numpy {r['n_steps']}  (runs interleaved, so both see the same machine load)")
    print(f"vbikit   median {t_vb * 1e3:9.2f} ms over {repeats} runs  ({t_vb / n_steps * 1e6:8.2f} us/step)  "
          f"[{', '.join(f'{x * 1e3:.1f}' for x in all_vb)}]")
    print(f"  asked  median {t_asked * 1e3:9.2f} ms over {repeats} runs  ({t_asked / n_steps * 1e6:8.2f} us/step)  "
          f"[{', '.join(f'{x * 1e3:.1f}' for x in all_asked)}]  (outputs: {ASKED})")
    print(f"  asked, new beam each run: median {t_new * 1e3:9.2f} ms  (the whole set-up every run, as a first call)")
    print(f"numpy    median {t_np * 1e3:9.2f} ms over {baseline_repeats} runs  ({t_np / r['n_steps'] * 1e6:8.2f} us/step)  "
          f"[{', '.join(f'{x * 1e3:.0f}' for x in all_np)}]")
    print(f"speed ratio numpy / vbikit = {t_np / t_vb:.1f}x (default outputs), "
          f"{t_np / t_asked:.1f}x (only what the baseline computes), {t_np / t_new:.1f}x (that, on a new beam each run)")
    same = all(np.array_equal(a, b) for a, b in zip((tv, mid_vb, P_vb), asked[:3]))
    print(f"asked-for arrays equal to the default run's bit for bit: {same}")
    if not same:
        banner("THE ASKED-FOR RUN DIFFERS FROM THE DEFAULT RUN")

    ok = True
    if tv.shape != r["time"].shape or np.abs(tv - r["time"]).max() > 1e-9:
        banner(f"TIME AXES DIFFER: vbikit {tv.shape} samples, numpy {r['time'].shape}")
        ok = False
        n = min(tv.size, r["time"].size)
    else:
        n = tv.size
    peak = np.abs(mid_vb[:n]).max()
    d_mid = np.abs(mid_vb[:n] - r["midspan"][:n]).max() / peak
    W = r["static_wheel_load"]
    d_P = np.abs(P_vb[:n] - r["contact_force"][:n]).max(axis=0)
    dyn = np.abs(r["contact_force"][:n] - W).max(axis=0)
    print(f"midspan: peak {peak:.6e} m (vbikit min {mid_vb.min():.6e} at t = {tv[np.argmin(mid_vb)]:.3f} s, "
          f"numpy min {r['midspan'].min():.6e} at t = {r['time'][np.argmin(r['midspan'])]:.3f} s)")
    print(f"agreement: max |w_vbikit - w_numpy| / peak = {d_mid:.2e}")
    print(f"contact forces: max |P_vbikit - P_numpy| = {d_P} N  (dynamic part max |P - W| = {dyn} N, "
          f"relative {d_P / np.maximum(dyn, 1e-300)})")
    if d_mid > 1e-6 or not ok:
        banner(f"vbikit AND THE NUMPY BASELINE DISAGREE: {d_mid:.2e} of the peak (> 1e-6). One of them is wrong.")
        quasi_static_check()
    else:
        print("OK: the two agree to round-off (<= 1e-6 of the peak).")
    return {"t_vb": t_vb, "t_np": t_np, "n_steps": n_steps, "agreement": d_mid}


def sweep(sizes, repeats: int = 3):
    print("\n=== bridge-size sweep, vbikit (full crossing, 10 350 steps; set-up = a 1-step run, subtracted) ===")
    print(f"{'elements':>9} {'DOFs':>7} {'run [ms]':>10} {'set-up [ms]':>12} {'per step [us]':>14} {'per step/DOF [ns]':>18}")
    rows = []
    for n_el in sizes:
        full = vbikit_runner(n_el)
        one = vbikit_runner(n_el, duration=DT)
        full()
        t_full, _, (_, _, _, n_steps) = timed(full, repeats)
        t_one, _, _ = timed(one, repeats)
        per = (t_full - t_one) / (n_steps - 1)
        n_dof = 2 * n_el
        rows.append((n_el, per))
        print(f"{n_el:>9} {n_dof:>7} {t_full * 1e3:>10.1f} {t_one * 1e3:>12.2f} {per * 1e6:>14.2f} {per / n_dof * 1e9:>18.1f}")
    if len(rows) >= 2:
        x = np.log([r[0] for r in rows[1:]])
        y = np.log([r[1] for r in rows[1:]])
        print(f"log-log slope of per-step cost vs elements (from {rows[1][0]} on): {np.polyfit(x, y, 1)[0]:.2f} (1 = linear)")

    print("\n=== dense numpy baseline per step (short runs of 300 steps; cost independent of the wheel positions) ===")
    print(f"{'elements':>9} {'DOFs':>7} {'per step [us]':>14}")
    for n_el in (20, 50, 100, 200):
        beam = bn.Beam(n_el=n_el)
        t, _, r = timed(lambda: bn.simulate_dense(beam=beam, t_end=0.3), 1)
        print(f"{n_el:>9} {beam.n_dof + 4:>7} {t / r['n_steps'] * 1e6:>14.1f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--baseline-repeats", type=int, default=5)
    ap.add_argument("--no-sweep", action="store_true")
    ap.add_argument("--check", action="store_true", help="also run the quasi-static check on both codes")
    a = ap.parse_args()
    main_job(a.repeats, a.baseline_repeats)
    if a.check:
        quasi_static_check()
    if not a.no_sweep:
        sweep([20, 50, 100, 200, 500, 1000, 2000])


if __name__ == "__main__":
    main()
