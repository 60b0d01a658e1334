"""Run many cases one after the other, each result saved as soon as it is done.

``run_batch(cases, out_dir)`` writes ``out_dir/<name>.npz`` per case through a temporary
file renamed into place, so an interrupted batch loses at most the run in flight, and skips
cases whose result file already exists (rerun the same command to resume). After each case it
rewrites ``out_dir/summary.csv``: one row per case (run now or before) with its peaks and DAF
(:meth:`vbikit.Result.summary_record`); ``plot=True`` also writes ``out_dir/<name>.png``.
"""

from __future__ import annotations

import csv
import glob
import os
import sys
import time as _time
from typing import Callable, Dict, List, Mapping, Optional, Tuple, Union

from .case import load_case
from .errors import ConfigError
from .results import Result
from .simulation import Simulation

__all__ = ["run_batch", "collect_cases"]

Case = Union[str, "os.PathLike[str]", Simulation]


def collect_cases(cases) -> List[Tuple[str, Case]]:
    """``(name, case)`` pairs from: a mapping name -> Simulation or TOML path; a sequence of
    TOML paths, directories (their ``*.toml``, sorted), Simulations (named ``case<i>``) or
    ``(name, case)`` pairs. A TOML case is named by its file stem."""
    if isinstance(cases, (str, os.PathLike, Simulation)):
        cases = [cases]
    items: List[Tuple[str, Case]] = []
    if isinstance(cases, Mapping):
        items = [(str(k), v) for k, v in cases.items()]
    else:
        for i, c in enumerate(cases):
            if isinstance(c, tuple) and len(c) == 2:
                items.append((str(c[0]), c[1]))
            elif isinstance(c, Simulation):
                items.append((f"case{i}", c))
            elif isinstance(c, (str, os.PathLike)):
                p = os.fspath(c)
                if os.path.isdir(p):
                    files = sorted(glob.glob(os.path.join(p, "*.toml")))
                    items += [(os.path.splitext(os.path.basename(f))[0], f) for f in files]
                else:
                    items.append((os.path.splitext(os.path.basename(p))[0], p))
            else:
                raise TypeError(f"cannot run {c!r} as a case (give a TOML path, a directory or a Simulation)")
    seen: Dict[str, int] = {}
    for name, _ in items:
        seen[name] = seen.get(name, 0) + 1
    dup = [n for n, k in seen.items() if k > 1]
    if dup:
        raise ConfigError("cases", dup, "case names must be unique (they name the result files)")
    return items


def _save_atomic(result: Result, path: str) -> None:
    tmp = f"{path}.tmp-{os.getpid()}"
    try:
        result.to_npz(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


SUMMARY_FILE = "summary.csv"


def write_summary(rows: List[Dict[str, object]], path: str) -> None:
    """Write the batch summary table (one row per case, header with units) atomically."""
    if not rows:
        return
    cols: List[str] = []
    for r in rows:
        cols += [k for k in r if k not in cols]
    tmp = f"{path}.tmp-{os.getpid()}"
    try:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            w = csv.DictWriter(f, fieldnames=cols, restval="")
            w.writeheader()
            w.writerows(rows)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def run_batch(cases, out_dir: Union[str, "os.PathLike[str]"], overwrite: bool = False,
              progress: Optional[bool] = None, log=None,
              runner: Optional[Callable[[Simulation], Result]] = None, plot: bool = False) -> Dict[str, str]:
    """Run ``cases`` (see :func:`collect_cases`) one by one; write ``out_dir/<name>.npz`` as
    each finishes (and ``<name>.png`` with ``plot``), and ``out_dir/summary.csv`` (each case's
    peaks and DAF, see :meth:`vbikit.Result.summary_record`). Existing results are skipped
    unless ``overwrite`` (their summary row is read from the file). ``progress`` is passed
    to :func:`vbikit.simulate` (per-run bar); ``log`` (default stderr) gets one line per case;
    ``runner`` replaces ``vbikit.simulate`` (for tests or custom post-processing).
    Returns ``{name: result path}`` for every case (run now or before)."""
    if runner is None:
        from .solve import simulate

        def runner(sim: Simulation) -> Result:
            return simulate(sim, progress=progress)
    log = log or sys.stderr
    out = os.fspath(out_dir)
    os.makedirs(out, exist_ok=True)
    items = collect_cases(cases)
    done: Dict[str, str] = {}
    rows: List[Dict[str, object]] = []
    summary = os.path.join(out, SUMMARY_FILE)
    n = len(items)
    for i, (name, case) in enumerate(items, 1):
        path = os.path.join(out, f"{name}.npz")
        if os.path.exists(path) and not overwrite:
            log.write(f"[{i}/{n}] {name}: skipped ({path} exists)\n")
            done[name] = path
            rows.append({"name": name, "result": os.path.basename(path), **Result.from_npz(path).summary_record()})
            write_summary(rows, summary)
            continue
        sim = case if isinstance(case, Simulation) else load_case(case)
        log.write(f"[{i}/{n}] {name}: running ({sim.estimated_steps()} steps)...\n")
        log.flush()
        t0 = _time.monotonic()
        result = runner(sim)
        _save_atomic(result, path)
        if plot:
            result.plot(os.path.join(out, f"{name}.png"))
        rows.append({"name": name, "result": os.path.basename(path), **result.summary_record()})
        write_summary(rows, summary)
        log.write(f"[{i}/{n}] {name}: done in {_time.monotonic() - t0:.1f} s -> {path}\n")
        log.flush()
        done[name] = path
    return done
