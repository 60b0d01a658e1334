"""The ``vbikit`` command (also ``python -m vbikit``).

    vbikit [--out DIR]                 the main job (built in): a 10 t half car at 10 m/s over
                                       a 100 m simply supported bridge; writes
                                       DIR/half_car_100m_bridge.npz and .png (DIR: vbikit-out)
    vbikit run CASE.toml [--out DIR]   one case: DIR/<name>.npz and .png, <name> the case's
                                       `name` (default: the file's stem)
        [--animate PATH [--fps F] [--exaggeration X] [--time-window T0 T1]]
                                       also an animation of the crossing (MP4 through ffmpeg,
                                       else GIF through Pillow); the nodal histories are
                                       recorded at about the frame rate for it
    vbikit batch BATCH.toml --out DIR [--workers N] [--dask ADDRESS]
                                       a batch description (a [base] case, a [grid] of
                                       overrides, [[runs]], samples): runs in parallel, each
                                       streamed into DIR/runs/<id>.zarr; DIR/summary.csv and
                                       .parquet grow as runs finish; killed at any moment, the
                                       same command resumes it
    vbikit batch DIR_OR_TOMLS... --out DIR [--plot]
                                       every case, one result file each (named by file stem),
                                       resumable; DIR/summary.csv: each run's peaks and DAF
    vbikit sweep CASE.toml [--out DIR] [--workers N] [--restart]
                                       a parameter study: the case's [sweep] table (grid over
                                       dotted paths or derived parameters, quantities, samples)
                                       run in parallel; writes DIR/<name>_sweep.nc (or .zarr,
                                       .npz) and DIR/<name>_sweep.png; `vbikit check` validates
                                       its every grid point, `vbikit run` runs its base case;
                                       finished points are kept in DIR/<name>_sweep.points, so
                                       a killed sweep resumes (--restart: start afresh)
    vbikit check CASE.toml [--json]    validate a case (simulation or ride) as the run would,
                                       without stepping; --json prints the JSON for the core;
                                       a batch TOML: every case of the batch
    vbikit ride CASE.toml [--out DIR]  ride-comfort study (7-DOF car on the filtered-noise or an
                                       ISO 8608 road): prints RMS and Wk-weighted body
                                       acceleration and the comfort label, writes
                                       DIR/<stem>_ride.json

An invalid configuration exits with code 2 and one line naming the file and the field; a
solver failure (or an allocation the machine cannot satisfy) with code 1; a batch with failed
cases with the largest of their codes, after running every other case.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import List, Optional

import numpy as np

from .errors import ConfigError, SolverError

__all__ = ["main", "report", "case_name"]


MAIN_JOB = "half_car_100m_bridge"


def report(result) -> str:
    """The numbers of a VBI run: peak deflection [mm] at each output position (by default the
    middle of every span; "midspan" for a single position at L/2), peak contact force per
    axle [kN], the DAF at each position (or why there is none), and the deck's overall peak
    with where and when it occurred when it is not at a reported position."""
    lines = []
    x = result.output_positions
    has_deck = bool(x.size and result.displacement.size)
    L = result.deck_length
    single_mid = has_deck and x.size == 1 and np.isfinite(L) and abs(x[0] - L / 2) <= 1e-9 * L
    if single_mid:
        lines.append(f"peak midspan deflection: {np.max(np.abs(result.displacement[:, 0])) * 1e3:.3f} mm")
    elif has_deck:
        for k, xk in enumerate(x):
            lines.append(f"peak deflection at x = {xk:g} m: {np.max(np.abs(result.displacement[:, k])) * 1e3:.3f} mm")
    peak = result.peak_contact_force
    if peak.size:
        lines.append("peak contact force per axle: " + ", ".join(f"{p / 1e3:.2f} kN" for p in peak))
    if single_mid:
        lines.append(f"DAF (midspan displacement): {result.daf_note(0)}")
    elif has_deck:
        for k, xk in enumerate(x):
            lines.append(f"DAF (displacement at x = {xk:g} m): {result.daf_note(k)}")
    if has_deck and np.isfinite(result.deck_peak_displacement) and not np.any(np.isclose(x, result.deck_peak_x)):
        lines.append(f"peak deck deflection: {abs(result.deck_peak_displacement) * 1e3:.3f} mm at x = "
                     f"{result.deck_peak_x:g} m, t = {result.deck_peak_time:.4g} s")
    lost = np.flatnonzero(result.contact_lost) if result.contact_lost.size else []
    for j in lost:
        lines.append(f"WARNING: wheel {j} lost contact at t = {result.first_loss_time[j]:.4g} s")
    return "\n".join(lines)


def case_name(path: str) -> str:
    """The output name of a TOML case: its top-level ``name`` (made safe for a file name), or
    the file's stem when it has none (or the file cannot be read: loading reports that)."""
    stem = os.path.splitext(os.path.basename(path))[0]
    try:
        from .case import tomllib
        with open(path, "rb") as f:
            name = tomllib.load(f).get("name")
    except Exception:  # the case loader names the problem
        return stem
    if not isinstance(name, str):
        return stem
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in name.strip()).strip("._")
    return safe or stem


def _for_animation(sim, fps: float):
    """``sim`` recording the nodal histories (when it has a bridge) about once per frame."""
    import dataclasses
    if sim.bridge is None:
        return sim
    from . import _checks as ck
    from .validation import validate
    fps = ck.positive("fps", fps)
    validate(sim)  # the core's rules (time_step > 0, ...) before the frame spacing uses them
    every = max(1, int(np.floor(1.0 / (fps * sim.time_step) + 1e-9)))
    if sim.outputs.all_nodes:
        every = min(every, sim.outputs.every)
    return dataclasses.replace(sim, outputs=dataclasses.replace(sim.outputs, all_nodes=True, every=every))


def _run_one(sim, name: str, out: str, plot: bool, progress: Optional[bool], animate=None) -> None:
    from .batch import _save_atomic
    from .solve import simulate
    if animate is not None:
        sim = _for_animation(sim, animate["fps"])
    result = simulate(sim, progress=progress)
    os.makedirs(out, exist_ok=True)
    npz = os.path.join(out, f"{name}.npz")
    _save_atomic(result, npz)
    print(f"wrote {npz}")
    if plot:
        png = os.path.join(out, f"{name}.png")
        result.plot(png)
        print(f"wrote {png}")
        if result.receiver_x.size:
            png = os.path.join(out, f"{name}_receivers.png")
            result.plot_receivers(png)
            print(f"wrote {png}")
            if np.asarray(getattr(result, "receiver_velocity_x", [])).size:
                png = os.path.join(out, f"{name}_particle_velocity.png")
                result.plot_particle_velocity(png)
                print(f"wrote {png}")
    if animate is not None:
        path = result.animate(animate["path"], fps=animate["fps"], exaggeration=animate["exaggeration"],
                              time_window=animate["time_window"])
        print(f"wrote {path}")
    print(report(result))


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="vbikit", description="Vehicle-bridge interaction simulator. "
                                "Without a command: run the main job, a 10 t half car at 10 m/s over a "
                                "100 m simply supported bridge (after the VBI lecture).")
    p.add_argument("--out", dest="out_top", default=None, help="output directory (default: vbikit-out)")
    p.add_argument("--no-plot", dest="plot_top", action="store_false", help="do not write the PNG")
    sub = p.add_subparsers(dest="command")
    r = sub.add_parser("run", help="run one TOML case")
    r.add_argument("case", help="case file (.toml)")
    r.add_argument("--out", default=None, help="output directory (default: vbikit-out); the files are "
                   "named after the case's `name` (default: the file's stem)")
    r.add_argument("--no-plot", dest="plot", action="store_false", help="do not write the PNG")
    r.add_argument("--progress", dest="progress", action="store_true", default=None, help="always show progress")
    r.add_argument("--animate", metavar="PATH", default=None, help="also write an animation of the crossing: PATH.mp4 "
                   "through ffmpeg when installed, else an animated GIF through Pillow")
    r.add_argument("--fps", type=float, default=20.0, help="animation frames per second (default 20, real time)")
    r.add_argument("--exaggeration", type=float, default=None, help="vertical magnification of the animation "
                   "(default: automatic, written on the frames)")
    r.add_argument("--time-window", type=float, nargs=2, metavar=("T0", "T1"), default=None,
                   help="animate only t0 .. t1 [s]")
    b = sub.add_parser("batch", help="run a batch TOML (a base case, a grid of overrides, samples) in parallel, or "
                       "many TOML cases (directories or files); resumable; writes OUT/summary.csv (each run's peak "
                       "contact forces, peak midspan displacement and DAF)")
    b.add_argument("cases", nargs="+", help="a batch TOML (with a [base] case), or case TOML files or directories of them")
    b.add_argument("--out", required=True, help="output directory: runs/<id>.zarr per run of a batch TOML, or "
                   "<name>.npz per case (named by file stem); summary.csv")
    b.add_argument("--workers", type=int, default=None, help="runs in parallel (threads; default: one per core); "
                   "batch TOML only")
    b.add_argument("--dask", metavar="ADDRESS", default=None, help="run on a Dask cluster (scheduler address, "
                   "e.g. tcp://host:8786; needs vbikit[dask]); OUT must be on a file system the workers share")
    b.add_argument("--checkpoint-interval", type=float, default=5.0, metavar="SECONDS",
                   help="seconds between checkpoints of a run in flight (default 5); batch TOML only")
    b.add_argument("--no-progress", dest="progress", action="store_false", default=None,
                   help="no progress line (one log line per run still)")
    b.add_argument("--overwrite", action="store_true", help="rerun cases whose result exists")
    b.add_argument("--plot", action="store_true", help="also write OUT/<name>.png per case")
    rd = sub.add_parser("ride", help="run a ride-comfort TOML case (7-DOF car on a random road)")
    rd.add_argument("case", help="ride case file (.toml)")
    rd.add_argument("--out", default=None, help="output directory (default: vbikit-out)")
    sw = sub.add_parser("sweep", help="run a parameter study: a case with a [sweep] table (grid, quantities, "
                        "samples); writes OUT/<name>_sweep.nc and .png")
    sw.add_argument("case", help="case file (.toml) with a [sweep] table")
    sw.add_argument("--out", default=None, help="output directory (default: vbikit-out)")
    sw.add_argument("--workers", type=int, default=None, help="grid points in parallel (threads; default: one per core)")
    sw.add_argument("--no-plot", dest="plot", action="store_false", help="do not write the PNG")
    sw.add_argument("--restart", action="store_true", help="discard the grid points an earlier run of this case "
                    "kept in OUT/<name>_sweep.points (by default a rerun resumes from them)")
    c = sub.add_parser("check", help="validate a TOML case without running it")
    c.add_argument("case")
    c.add_argument("--json", action="store_true", help="print the JSON handed to the core")
    return p


def _is_ride_case(path: str) -> bool:
    """A ride case has the keys of a RideStudy and no ``vehicles`` (simulation cases need them)."""
    from dataclasses import fields

    from .ride import RideStudy
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except (OSError, ValueError):
        return False  # load_case reports it
    ride_keys = {f.name for f in fields(RideStudy)}
    return "vehicles" not in data and any(k in ride_keys for k in data)


def _check_batch(path: str) -> int:
    """Validate every case of a batch TOML through the core (without stepping), one line per
    bad case; exits 2 when there is one."""
    from .batch_plan import load_batch
    plan = load_batch(path)
    bad, steps = plan.check()
    n_cases = len({r.case_key for r in plan.runs})
    for run, err in bad:
        print(f"vbikit: {path}: run {run.id} ({run.label}): invalid configuration: {err}", file=sys.stderr)
    if bad:
        return 2
    print(f"{path}: valid batch: {len(plan.runs)} run(s) of {n_cases} case(s), {steps} steps in all")
    return 0


def _check(path: str, as_json: bool) -> str:
    """Validate a case through the core as the run would (without stepping)."""
    if _is_ride_case(path):
        from .ride_case import load_ride_case
        from .validation import validate_ride
        study = load_ride_case(path)
        validate_ride(study)
        if as_json:
            return study.to_json()
        return f"{path}: valid ride case ({study.duration} s at {study.speed} m/s)"
    from .sweep_case import check_sweep_case, is_sweep_file
    if is_sweep_file(path) and not as_json:
        return check_sweep_case(path)
    from .case import load_case
    from .spec import to_json
    from .validation import validate
    sim = load_sweep_case_or_case(path)
    info = validate(sim)
    if as_json:
        return to_json(sim, indent=2)
    return (f"{path}: valid ({sim.n_wheels} wheel(s), {info['n_steps']} steps over {info['duration']:.6g} s, "
            f"about {info['estimated_bytes'] / 2 ** 20:.1f} MiB of a {info['memory_limit'] / 2 ** 30:.1f} GiB limit)")


def _batch(args) -> int:
    """``vbikit batch BATCH.toml``: the batch on threads or on a Dask cluster."""
    from .batch import run_batch
    if args.overwrite or args.plot:
        raise ConfigError("--overwrite" if args.overwrite else "--plot", True, "applies to case files, not to a batch TOML")
    client = None
    if args.dask is not None:
        try:
            from distributed import Client
        except ImportError:
            raise ImportError("--dask needs dask.distributed: pip install 'vbikit[dask]'") from None
        client = Client(args.dask)
    try:
        outcome = run_batch(args.cases[0], args.out, workers=args.workers, client=client, progress=args.progress,
                            checkpoint_interval=args.checkpoint_interval)
    finally:
        if client is not None:
            client.close()
    n = len(outcome.plan.runs)
    print(f"vbikit batch: {len(outcome)} of {n} run(s) finished in {args.out}; summary: {outcome.summary}")
    if outcome.failed:
        print(f"vbikit: {len(outcome.failed)} run(s) failed (see above and {args.out}/failed/*.json)", file=sys.stderr)
    return outcome.exit_code


def load_sweep_case_or_case(path: str):
    """The case of a TOML file; of a sweep case (a ``[sweep]`` table), its base case."""
    from .sweep_case import is_sweep_file, load_sweep_case
    if is_sweep_file(path):
        return load_sweep_case(path)[0]
    from .case import load_case
    return load_case(path)


def _sweep_progress():
    """On a terminal, one line ``grid point i/n`` redrawn as the sweep's points finish."""
    if not sys.stderr.isatty():
        return None

    def show(done: int, total: int) -> None:
        sys.stderr.write(f"\r\x1b[2Kvbikit sweep: grid point {done}/{total}" + ("\n" if done == total else ""))
        sys.stderr.flush()
    return show


def main(argv: Optional[List[str]] = None) -> int:
    args = _parser().parse_args(argv)
    where = getattr(args, "case", None)
    where = f"{where}: " if isinstance(where, str) else ""
    try:
        if args.command is None:
            from .cases import half_car_100m_bridge
            _run_one(half_car_100m_bridge(), MAIN_JOB, args.out_top or "vbikit-out", args.plot_top, None)
        elif args.command == "run":
            sim = load_sweep_case_or_case(args.case)
            name = case_name(args.case)
            anim = None
            if args.animate is not None:
                anim = {"path": args.animate, "fps": args.fps, "exaggeration": args.exaggeration,
                        "time_window": args.time_window}
            _run_one(sim, name, args.out or args.out_top or "vbikit-out", args.plot and args.plot_top, args.progress, anim)
        elif args.command == "batch":
            from .batch_plan import is_batch_file
            if len(args.cases) == 1 and is_batch_file(args.cases[0]):
                where = f"{args.cases[0]}: "
                return _batch(args)
            if args.workers is not None or args.dask is not None:
                raise ConfigError("--workers" if args.dask is None else "--dask", args.workers or args.dask,
                                  "needs one batch TOML (a file with a [base] case)")
            from .batch import run_batch
            failed = run_batch(args.cases, args.out, overwrite=args.overwrite, plot=args.plot).failed
            if failed:
                print(f"vbikit: {len(failed)} case(s) failed (see above and {args.out}/*.failed.txt)", file=sys.stderr)
                return max(f.exit_code for f in failed.values())
        elif args.command == "ride":
            from .ride_case import run_ride_case
            dest, lines = run_ride_case(args.case, args.out or args.out_top or "vbikit-out")
            print("\n".join(lines))
            print(f"wrote {dest}")
        elif args.command == "sweep":
            from .sweep_case import run_sweep_case
            ds, written = run_sweep_case(args.case, args.out or args.out_top or "vbikit-out", workers=args.workers,
                                         plot=args.plot, progress=_sweep_progress(), restart=args.restart)
            print(f"vbikit sweep: {ds.attrs['n_points']} grid point(s)"
                  + (f" x {ds.attrs['n_samples']} sample(s)" if ds.attrs["n_samples"] else ""))
            for w in written:
                print(f"wrote {w}")
        elif args.command == "check":
            from .batch_plan import is_batch_file
            if is_batch_file(args.case) and not args.json:
                return _check_batch(args.case)
            print(_check(args.case, args.json))
    except ConfigError as err:
        print(f"vbikit: {where}invalid configuration: {err}", file=sys.stderr)
        return 2
    except SolverError as err:
        print(f"vbikit: {where}solver failed: {err}", file=sys.stderr)
        return 1
    except MemoryError as err:
        print(f"vbikit: {where}out of memory: {err} (lower the case's size or memory_limit)", file=sys.stderr)
        return 1
    except ImportError as err:
        print(f"vbikit: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("vbikit: interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
