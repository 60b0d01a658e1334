"""The ``vbikit`` command (also ``python -m vbikit``).

    vbikit [--out DIR]                 the main job (built in): a 10 t half car at 10 m/s over
                                       a 100 m simply supported bridge; writes
                                       DIR/half_car_100m_bridge.npz and .png (DIR: vbikit-out)
    vbikit run CASE.toml [--out DIR]   one case: DIR/<name>.npz and .png, <name> the case's
                                       `name` (default: the file's stem)
    vbikit batch DIR_OR_TOMLS... --out DIR [--plot]
                                       every case, one result file each (named by file stem),
                                       resumable; DIR/summary.csv: each run's peaks and DAF
    vbikit check CASE.toml [--json]    validate a case (no computation); print its JSON
    vbikit ride CASE.toml [--out DIR]  ride-comfort study (7-DOF car on the filtered-noise or an
                                       ISO 8608 road): prints RMS and Wk-weighted body
                                       acceleration and the comfort label, writes
                                       DIR/<stem>_ride.json

An invalid configuration exits with code 2 and one line naming the field; a solver
failure with code 1.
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
    """The three numbers of a VBI run: peak midspan deflection [mm], peak contact force per
    axle [kN] and the DAF of the midspan displacement."""
    lines = []
    if result.output_positions.size and result.displacement.size:
        w = result.midspan_displacement
        lines.append(f"peak midspan deflection: {np.max(np.abs(w)) * 1e3:.3f} mm")
    peak = result.peak_contact_force
    if peak.size:
        lines.append("peak contact force per axle: " + ", ".join(f"{p / 1e3:.2f} kN" for p in peak))
    if result.output_positions.size and result.displacement.size:
        lines.append(f"DAF (midspan displacement): {result.midspan_daf:.3f}")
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


def _run_one(sim, name: str, out: str, plot: bool, progress: Optional[bool]) -> None:
    from .batch import _save_atomic
    from .solve import simulate
    result = simulate(sim, progress=progress)
    os.makedirs(out, exist_ok=True)
    npz = os.path.join(out, f"{name}.npz")
    _save_atomic(result, npz)
    print(f"wrote {npz}")
    if plot:
        png = os.path.join(out, f"{name}.png")
        result.plot(png)
        print(f"wrote {png}")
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
    b = sub.add_parser("batch", help="run many TOML cases (directories or files), resumable; writes OUT/summary.csv "
                       "(each run's peak contact forces, peak midspan displacement and DAF)")
    b.add_argument("cases", nargs="+", help="TOML files or directories of them")
    b.add_argument("--out", required=True, help="output directory: <name>.npz per case (named by file stem), summary.csv")
    b.add_argument("--overwrite", action="store_true", help="rerun cases whose result exists")
    b.add_argument("--plot", action="store_true", help="also write OUT/<name>.png per case")
    rd = sub.add_parser("ride", help="run a ride-comfort TOML case (7-DOF car on a random road)")
    rd.add_argument("case", help="ride case file (.toml)")
    rd.add_argument("--out", default=None, help="output directory (default: vbikit-out)")
    c = sub.add_parser("check", help="validate a TOML case without running it")
    c.add_argument("case")
    c.add_argument("--json", action="store_true", help="print the JSON handed to the core")
    return p


def main(argv: Optional[List[str]] = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command is None:
            from .cases import half_car_100m_bridge
            _run_one(half_car_100m_bridge(), MAIN_JOB, args.out_top or "vbikit-out", args.plot_top, None)
        elif args.command == "run":
            from .case import load_case
            sim = load_case(args.case)
            name = case_name(args.case)
            _run_one(sim, name, args.out or args.out_top or "vbikit-out", args.plot and args.plot_top, args.progress)
        elif args.command == "batch":
            from .batch import run_batch
            run_batch(args.cases, args.out, overwrite=args.overwrite, plot=args.plot)
        elif args.command == "ride":
            from .ride_case import run_ride_case
            dest, lines = run_ride_case(args.case, args.out or args.out_top or "vbikit-out")
            print("\n".join(lines))
            print(f"wrote {dest}")
        elif args.command == "check":
            from .case import load_case
            from .spec import to_json
            sim = load_case(args.case)
            if args.json:
                print(to_json(sim, indent=2))
            else:
                print(f"{args.case}: valid ({sim.n_wheels} wheel(s), ~{sim.estimated_steps()} steps)")
    except ConfigError as err:
        print(f"vbikit: invalid configuration: {err}", file=sys.stderr)
        return 2
    except SolverError as err:
        print(f"vbikit: solver failed: {err}", file=sys.stderr)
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
