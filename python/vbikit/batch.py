"""Batches: ``run_batch`` dispatches a batch description (a base case with a grid of
overrides and samples, run in parallel and streamed: :mod:`vbikit.batch_plan`,
:mod:`vbikit.batch_runner`) or a list of cases (below).

Run many cases one after the other, each result saved as soon as it is done.

``run_cases(cases, out_dir)`` writes ``out_dir/<name>.npz`` per case through a temporary
file renamed into place, so an interrupted batch loses at most the run in flight, and skips
cases whose result file already exists (rerun the same command to resume). After each case it
rewrites ``out_dir/summary.csv``: one row per case (run now or before) with its peaks and DAF
(:meth:`vbikit.Result.summary_record`); ``plot=True`` also writes ``out_dir/<name>.png``.

A case that fails (invalid configuration, solver failure, not enough memory) does not stop
the batch: the failure is logged with the file, the field and the rule, written to
``out_dir/<name>.failed.txt`` (removed once the case succeeds), and the next case runs. A
rerun tries failed cases again. Temporaries ``<name>.npz.tmp-<pid>`` left by killed runs
(their process is gone) are removed when a batch starts.
"""

from __future__ import annotations

import csv
import glob
import os
import sys
import time as _time
from dataclasses import dataclass
from typing import Callable, Dict, List, Mapping, Optional, Tuple, Union

from .case import load_case
from .errors import ConfigError, SolverError
from .results import Result
from .simulation import Simulation

__all__ = ["run_batch", "run_cases", "collect_cases", "BatchResult", "CaseFailure", "clean_stale_temporaries"]


@dataclass(frozen=True)
class CaseFailure:
    """Why a case of a batch failed: ``kind`` is "config" (``field``, ``value``, ``rule`` of
    the ConfigError), "solver" or "memory" (``rule`` holds the message); ``file`` is the case
    file ("" for a Simulation object)."""
    name: str
    file: str
    kind: str
    field: str
    value: str
    rule: str

    @property
    def exit_code(self) -> int:
        """The CLI's code for it: 2 for an invalid configuration, 1 otherwise."""
        return 2 if self.kind == "config" else 1

    def line(self) -> str:
        where = f"{self.file}: " if self.file else ""
        if self.kind == "config":
            return f"{where}invalid configuration: {self.field} = {self.value}: {self.rule}"
        return f"{where}{'solver failed' if self.kind == 'solver' else 'out of memory'}: {self.rule}"


class BatchResult(dict):
    """``{name: result path}`` of every case done (now or before), plus ``failed``:
    ``{name: CaseFailure}`` of the cases that failed in this batch."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.failed: Dict[str, CaseFailure] = {}


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True  # exists (someone else's) or cannot tell: keep its file
    return True


def _remove_dead_temporaries(paths: List[str]) -> List[str]:
    """Remove each ``<file>.tmp-<pid>`` of ``paths`` whose process is gone (never this
    process's own); returns those removed. The one rule for every batch's temporaries."""
    removed = []
    for path in paths:
        pid = path.rsplit(".tmp-", 1)[-1]
        if pid.isdigit() and int(pid) != os.getpid() and not _alive(int(pid)):
            try:
                os.remove(path)
                removed.append(path)
            except OSError:
                pass
    return removed


def clean_stale_temporaries(out_dir: str) -> List[str]:
    """Remove ``*.npz.tmp-<pid>`` files in ``out_dir`` whose process is gone; returns them."""
    return _remove_dead_temporaries(glob.glob(os.path.join(os.fspath(out_dir), "*.npz.tmp-*")))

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


def run_batch(batch, out_dir: Union[str, "os.PathLike[str]"], workers: Optional[int] = None, client=None,
              progress=None, log=None, *, checkpoint_interval: float = 5.0, chunk_steps: Optional[int] = None,
              overwrite: bool = False, runner: Optional[Callable[[Simulation], Result]] = None, plot: bool = False):
    """Run a batch into ``out_dir``.

    ``batch`` is a batch description (a batch TOML path with a ``[base]`` table, a dict of
    one, or a :class:`vbikit.batch_plan.BatchPlan`): its runs go in parallel on ``workers``
    threads (default: one per core) or on a ``dask.distributed.Client`` ``client``, each
    streamed into ``out_dir/runs/<id>.zarr``, with ``out_dir/summary.csv`` and
    ``summary.parquet`` growing as runs finish (see :mod:`vbikit.batch_runner`); returns a
    :class:`vbikit.batch_runner.BatchOutcome`. ``progress``: None (a line on a terminal),
    True, False, or ``callable(done, running, failed, total)``. ``checkpoint_interval`` [s]
    and ``chunk_steps`` go to :func:`vbikit.stream.run_to_store`.

    Otherwise ``batch`` is a list of cases (the older form, :func:`run_cases`: one after the
    other, one ``<name>.npz`` each; ``overwrite``, ``runner`` and ``plot`` apply to it)."""
    from .batch_plan import BatchPlan, is_batch_file, load_batch
    plan = None
    if isinstance(batch, BatchPlan):
        plan = batch
    elif isinstance(batch, Mapping) and "base" in batch:
        plan = BatchPlan.from_dict(batch)
    elif is_batch_file(batch):
        plan = load_batch(batch)
    if plan is None:
        if workers is not None or client is not None:
            raise ConfigError("workers" if client is None else "client", workers if client is None else client,
                              "parallel runs need a batch description (a TOML with a [base] case)")
        return run_cases(batch, out_dir, overwrite=overwrite, progress=progress, log=log, runner=runner, plot=plot)
    if overwrite or runner is not None or plot:
        raise ConfigError("overwrite" if overwrite else "runner" if runner is not None else "plot", True,
                          "applies to a list of cases, not to a batch description")
    from .batch_runner import run_plan
    return run_plan(plan, out_dir, workers=workers, client=client, progress=progress, log=log,
                    checkpoint_interval=checkpoint_interval, chunk_steps=chunk_steps)


def run_cases(cases, out_dir: Union[str, "os.PathLike[str]"], overwrite: bool = False,
              progress: Optional[bool] = None, log=None,
              runner: Optional[Callable[[Simulation], Result]] = None, plot: bool = False) -> BatchResult:
    """Run ``cases`` (see :func:`collect_cases`) one by one; write ``out_dir/<name>.npz`` as
    each finishes (and ``<name>.png`` with ``plot``), and ``out_dir/summary.csv`` (each case's
    peaks and DAF, see :meth:`vbikit.Result.summary_record`). Existing results are skipped
    unless ``overwrite`` (their summary row is read from the file). ``progress`` is passed
    to :func:`vbikit.simulate` (per-run bar); ``log`` (default stderr) gets one line per case;
    ``runner`` replaces ``vbikit.simulate`` (for tests or custom post-processing).
    A failing case is logged and recorded (see the module doc) and the batch goes on.
    Returns a :class:`BatchResult`: ``{name: result path}`` for every case done (now or
    before), with ``.failed`` for the cases that failed."""
    if runner is None:
        from .solve import simulate

        def runner(sim: Simulation) -> Result:
            return simulate(sim, progress=progress)
    log = log or sys.stderr
    out = os.fspath(out_dir)
    os.makedirs(out, exist_ok=True)
    for stale in clean_stale_temporaries(out):
        log.write(f"removed stale temporary {stale}\n")
    items = collect_cases(cases)
    done = BatchResult()
    rows: List[Dict[str, object]] = []
    summary = os.path.join(out, SUMMARY_FILE)
    n = len(items)
    for i, (name, case) in enumerate(items, 1):
        path = os.path.join(out, f"{name}.npz")
        failed_path = os.path.join(out, f"{name}.failed.txt")
        if os.path.exists(path) and not overwrite:
            log.write(f"[{i}/{n}] {name}: skipped ({path} exists)\n")
            done[name] = path
            rows.append({"name": name, "result": os.path.basename(path), **Result.from_npz(path).summary_record()})
            write_summary(rows, summary)
            continue
        file = "" if isinstance(case, Simulation) else os.fspath(case)
        try:
            sim = case if isinstance(case, Simulation) else load_case(case)
            log.write(f"[{i}/{n}] {name}: running...\n")
            log.flush()
            t0 = _time.monotonic()
            result = runner(sim)
            _save_atomic(result, path)
        except ConfigError as err:
            failure = CaseFailure(name, file, "config", err.field, repr(err.value), err.rule)
        except SolverError as err:
            failure = CaseFailure(name, file, "solver", "", "", str(err) + (f" (step {err.step}, t = {err.time} s)" if err.step >= 0 else ""))
        except MemoryError as err:
            failure = CaseFailure(name, file, "memory", "", "", str(err) or "allocation failed")
        else:
            if plot:
                result.plot(os.path.join(out, f"{name}.png"))
            rows.append({"name": name, "result": os.path.basename(path), **result.summary_record()})
            write_summary(rows, summary)
            log.write(f"[{i}/{n}] {name}: done ({result.n_steps} steps) in {_time.monotonic() - t0:.1f} s -> {path}\n")
            log.flush()
            if os.path.exists(failed_path):
                os.remove(failed_path)
            done[name] = path
            continue
        done.failed[name] = failure
        log.write(f"[{i}/{n}] {name}: FAILED: {failure.line()}\n")
        log.flush()
        with open(failed_path, "w", encoding="utf-8") as f:
            f.write(f"file: {failure.file}\nkind: {failure.kind}\nfield: {failure.field}\n"
                    f"value: {failure.value}\nrule: {failure.rule}\n")
    return done
