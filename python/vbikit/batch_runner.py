"""Run a batch (a :class:`vbikit.batch_plan.BatchPlan`) in parallel into one output directory,
resumable at any moment.

Layout of ``out_dir``::

    plan.json               every run of the batch: id, label, overrides, sample
    .vbikit-batch.lock      held while a batch runs here (a second one is refused)
    runs/<id>.zarr          one finished run (a directory with that name is always complete);
    runs/<id>.zarr.partial  a run in flight (its checkpoint resumes it)
    failed/<id>.json        why a run failed: kind, field, value, rule, message
    summary.csv, .parquet   one row per finished run in batch order (vbikit.batch_summary)

Each run goes through :func:`vbikit.stream.run_to_store` (streamed histories, atomic
checkpoints, one rename when complete). Locally the runs go to a thread pool (the core
releases the GIL while stepping); the samples of one case share one prepared
:class:`vbikit.Model`. With a ``dask.distributed.Client`` each run is one task
(``client.submit``) doing the same ``run_to_store`` on a worker, which writes into the same
directory (it must be on a file system the workers share). Finished runs are never redone;
a rerun resumes the runs in flight from their checkpoints and retries the failed ones; the
summary table is rebuilt from the finished stores. Results do not depend on the number of
workers: each run is computed alone, and the table follows the batch order.
"""

from __future__ import annotations

import glob
import json
import os
import sys
import threading
import time as _time
import traceback
import uuid
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from typing import Any, Callable, Dict, List, Optional, Tuple

from .batch_plan import BatchPlan, BatchRun
from .batch_summary import summary_rows, write_summary_files
from .errors import ConfigError, SolverError
from .store import atomic_write

__all__ = ["run_plan", "BatchOutcome", "store_api", "prepare_for_store"]

RUNS_DIR = "runs"
FAILED_DIR = "failed"
PLAN_FILE = "plan.json"
STORE_SUFFIX = ".zarr"


def store_api() -> Tuple[Callable, Callable]:
    """``(run_to_store, read_summary)`` of :mod:`vbikit.stream` (one indirection, so a test
    can stand a failing store in)."""
    from .stream import read_summary, run_to_store
    return run_to_store, read_summary


def prepare_for_store(sim):
    """``sim`` prepared for a streamed run (``vb.prepare(sim, streamed=True)``: its whole
    recording is not claimed against the memory limit, a streamed run holds one chunk of it)."""
    from . import solve
    return solve.prepare(sim, streamed=True)


class BatchOutcome(dict):
    """``{run id: store path}`` of every finished run (now or before), in batch order, plus
    ``failed``: ``{run id: failure record}`` of the runs that failed in this batch, ``plan``
    and ``summary`` (the summary.csv path)."""

    def __init__(self, plan: BatchPlan, summary: str):
        super().__init__()
        self.plan = plan
        self.summary = summary
        self.failed: Dict[str, Dict[str, Any]] = {}

    @property
    def exit_code(self) -> int:
        """The CLI's code: 0, 2 when a run had an invalid configuration, else 1 for failures."""
        if not self.failed:
            return 0
        return max(2 if f["kind"] == "config" else 1 for f in self.failed.values())


# --- failures ----------------------------------------------------------------------------------

def failure_record(run: BatchRun, err: BaseException) -> Dict[str, Any]:
    """A JSON-ready record of why ``run`` failed."""
    rec: Dict[str, Any] = {**run.describe(), "kind": "error", "field": "", "value": "", "rule": "", "message": str(err)}
    if isinstance(err, ConfigError):
        rec.update(kind="config", field=err.field, value=_jsonable(err.value), rule=err.rule)
    elif isinstance(err, SolverError):
        rec.update(kind="solver", step=err.step, time=err.time if err.time == err.time else None)
    elif isinstance(err, MemoryError):
        rec.update(kind="memory", message=str(err) or "allocation failed")
    else:
        rec["message"] = f"{type(err).__name__}: {err}"
    return rec


def _jsonable(v: Any) -> Any:
    try:
        json.dumps(v, allow_nan=False)
        return v
    except (TypeError, ValueError):
        return repr(v)


def failure_line(f: Dict[str, Any]) -> str:
    if f["kind"] == "config":
        return f"invalid configuration: {f['field']} = {f['value']!r}: {f['rule']}"
    if f["kind"] == "solver":
        at = f" (step {f['step']}, t = {f['time']} s)" if f.get("step", -1) >= 0 else ""
        return f"solver failed: {f['message']}{at}"
    return ("out of memory: " if f["kind"] == "memory" else "error: ") + f["message"]


def _write_json_atomic(path: str, obj: Any) -> None:
    atomic_write(path, (json.dumps(obj, indent=1, default=repr) + "\n").encode(), fsync=True)


LOCK_FILE = ".vbikit-batch.lock"


def _lock(out: str):
    """Hold an exclusive lock on ``out`` while the batch runs (two batches in one directory
    would compute the same runs into the same stores); the system drops it when the process
    dies, even by kill -9. Returns the open lock file (None where there is no ``fcntl``)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover (Windows: no lock)
        return None
    f = open(os.path.join(out, LOCK_FILE), "a+b")
    try:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.close()
        raise ConfigError("out_dir", out, "another batch is running in this directory (wait for it, or use "
                          "another directory)") from None
    return f


def clean_stale(out: str) -> List[str]:
    """Remove the ``*.tmp-<pid>`` files of killed batches (their process is gone)."""
    from .batch import _remove_dead_temporaries
    return _remove_dead_temporaries(glob.glob(os.path.join(out, "*.tmp-*")) + glob.glob(os.path.join(out, FAILED_DIR, "*.tmp-*")))


# --- one progress display ----------------------------------------------------------------------

class BatchProgress:
    """One line for the whole batch: runs done / running / failed of the total, the fraction
    of the work done (runs in flight count by their steps) and the time left (from the rate
    since this batch started). ``show``: None draws it when stderr is a terminal; a callable
    is called ``show(done, running, failed, total)`` instead."""

    def __init__(self, total: int, done: int, show: Any, log, every: float = 0.5):
        self.total, self.done, self.failed = total, done, 0
        self._start_units = float(done)
        self._fractions: Dict[str, float] = {}
        self._lock = threading.Lock()
        self._t0 = _time.monotonic()
        self._last = 0.0
        self._every = every
        self._log = log
        self._callback = show if callable(show) else None
        tty = getattr(log, "isatty", lambda: False)()
        self._draw = self._callback is None and (show if show is not None else tty)
        self._drawn = False

    def start(self, run_id: str) -> None:
        with self._lock:
            self._fractions[run_id] = 0.0
        self.refresh(force=True)

    def step(self, run_id: str, steps: int, n_steps: int) -> None:
        with self._lock:
            if run_id in self._fractions and n_steps > 0:
                self._fractions[run_id] = min(1.0, steps / n_steps)
        self.refresh()

    def end(self, run_id: str) -> None:
        """``run_id`` is no longer running (its worker moves on; :meth:`finish` counts it)."""
        with self._lock:
            self._fractions.pop(run_id, None)

    def finish(self, run_id: str, ok: bool) -> None:
        with self._lock:
            self._fractions.pop(run_id, None)
            if ok:
                self.done += 1
            else:
                self.failed += 1
        self.refresh(force=True)

    def running_ids(self) -> List[str]:
        with self._lock:
            return list(self._fractions)

    def eta(self) -> Optional[float]:
        units = self.done + self.failed + sum(self._fractions.values())
        elapsed = _time.monotonic() - self._t0
        rate = (units - self._start_units) / elapsed if elapsed > 0 else 0.0
        return (self.total - units) / rate if rate > 0 else None

    def line(self) -> str:
        eta = self.eta()
        left = "?" if eta is None else _duration(eta)
        return (f"vbikit batch: {self.done}/{self.total} done, {len(self._fractions)} running, "
                f"{self.failed} failed, about {left} left")

    def refresh(self, force: bool = False) -> None:
        now = _time.monotonic()
        if not force and now - self._last < self._every:
            return
        self._last = now
        with self._lock:
            if self._callback is not None:
                self._callback(self.done, len(self._fractions), self.failed, self.total)
            elif self._draw:
                self._log.write("\r\x1b[2K" + self.line())
                self._log.flush()
                self._drawn = True

    def message(self, text: str) -> None:
        """A log line (above the progress line when one is drawn)."""
        with self._lock:
            self._log.write(("\r\x1b[2K" if self._drawn else "") + text + "\n")
            self._log.flush()
        if self._drawn:
            self.refresh(force=True)

    def close(self) -> None:
        if self._drawn:
            self._log.write("\r\x1b[2K" + self.line() + "\n")
            self._log.flush()


def _duration(s: float) -> str:
    s = int(round(s))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"


class _Stopped(Exception):
    """Raised inside a run's progress callback to end it when the batch is interrupted."""


# --- the runner --------------------------------------------------------------------------------

class _Models:
    """The prepared models of the cases in flight: one per case, prepared by the first of its
    runs to start, dropped when its last run of this batch is done."""

    def __init__(self, plan: BatchPlan, runs: List[BatchRun]):
        self._plan = plan
        self._lock = threading.Lock()
        self._case_locks: Dict[str, threading.Lock] = {}
        self._models: Dict[str, Any] = {}
        self._left: Dict[str, int] = {}
        for r in runs:
            self._left[r.case_key] = self._left.get(r.case_key, 0) + 1

    def get(self, run: BatchRun):
        with self._lock:
            lock = self._case_locks.setdefault(run.case_key, threading.Lock())
        with lock:
            if run.case_key not in self._models:
                sim = self._plan.simulation(run)
                self._models[run.case_key] = prepare_for_store(sim)
            return self._models[run.case_key]

    def done(self, run: BatchRun) -> None:
        with self._lock:
            self._left[run.case_key] -= 1
            if self._left[run.case_key] == 0:
                self._models.pop(run.case_key, None)
                self._plan.forget(run)


def run_plan(plan: BatchPlan, out_dir, workers: Optional[int] = None, client=None, progress: Any = None,
             log=None, checkpoint_interval: float = 5.0, chunk_steps: Optional[int] = None) -> BatchOutcome:
    """Run every run of ``plan`` not finished yet into ``out_dir`` (see the module doc), on
    ``workers`` threads (default: one per core) or on a Dask ``client``. Returns a
    :class:`BatchOutcome`. A failed run is recorded in ``failed/<id>.json`` and logged, and
    the batch goes on."""
    log = log or sys.stderr
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ConfigError("workers", workers, "must be a positive int or None (one per core)")
    out = os.path.abspath(os.fspath(out_dir))
    runs_dir, failed_dir = os.path.join(out, RUNS_DIR), os.path.join(out, FAILED_DIR)
    os.makedirs(runs_dir, exist_ok=True)
    os.makedirs(failed_dir, exist_ok=True)
    lock = _lock(out)
    try:
        return _run_locked(plan, out, workers, client, progress, log, checkpoint_interval, chunk_steps)
    finally:
        if lock is not None:
            lock.close()


def _run_locked(plan, out, workers, client, progress, log, checkpoint_interval, chunk_steps) -> BatchOutcome:
    failed_dir = os.path.join(out, FAILED_DIR)
    for stale in clean_stale(out):
        log.write(f"removed stale temporary {stale}\n")
    _write_json_atomic(os.path.join(out, PLAN_FILE), plan.describe())
    run_to_store, read_summary = store_api()
    outcome = BatchOutcome(plan, os.path.join(out, "summary.csv"))
    records: Dict[str, Dict[str, Any]] = {}
    pending: List[BatchRun] = []
    for run in plan.runs:
        path = _store_path(out, run)
        if os.path.isdir(path):
            records[run.id] = read_summary(path)
            stale = os.path.join(failed_dir, f"{run.id}.json")
            if os.path.exists(stale):  # failed once, finished since (by another batch)
                os.remove(stale)
        else:
            pending.append(run)
    n = len(plan.runs)

    def write_summary() -> None:
        write_summary_files(out, summary_rows(plan.runs, plan.columns, records))

    write_summary()  # rebuilt from the finished stores
    bar = BatchProgress(n, n - len(pending), progress, log)
    if len(pending) < n:
        bar.message(f"vbikit batch: {n - len(pending)} of {n} run(s) already finished in {out}")

    def finished(run: BatchRun, rec: Optional[Dict[str, Any]], fail: Optional[Dict[str, Any]], seconds: float) -> None:
        failed_path = os.path.join(failed_dir, f"{run.id}.json")
        if fail is None:
            records[run.id] = rec
            write_summary()
            if os.path.exists(failed_path):
                os.remove(failed_path)
            bar.finish(run.id, True)
            bar.message(f"[{bar.done + bar.failed}/{n}] {run.id} {run.label}: done ({rec.get('n_steps', '?')} steps, "
                        f"{seconds:.1f} s)")
        else:
            outcome.failed[run.id] = fail
            _write_json_atomic(failed_path, fail)
            bar.finish(run.id, False)
            bar.message(f"[{bar.done + bar.failed}/{n}] {run.id} {run.label}: FAILED: {failure_line(fail)}")

    try:
        if client is not None:
            _run_dask(client, plan, pending, out, bar, finished, checkpoint_interval, chunk_steps)
        elif pending:
            _run_threads(plan, pending, out, workers, bar, finished, run_to_store, checkpoint_interval, chunk_steps)
    finally:
        bar.close()
    for run in plan.runs:
        if run.id in records:
            outcome[run.id] = _store_path(out, run)
    return outcome


def _cores() -> int:
    """The cores this process may run on (its affinity where the system tells it)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover (macOS, Windows)
        return os.cpu_count() or 1


def _store_path(out: str, run: BatchRun) -> str:
    return os.path.join(out, RUNS_DIR, run.id + STORE_SUFFIX)


def _run_threads(plan, pending, out, workers, bar, finished, run_to_store, checkpoint_interval, chunk_steps) -> None:
    workers = min(workers or _cores(), len(pending))
    models = _Models(plan, pending)
    stop = threading.Event()

    def one(run: BatchRun):
        if stop.is_set():
            raise _Stopped()
        bar.start(run.id)
        t0 = _time.monotonic()

        def steps(done: int, total: int) -> None:
            if stop.is_set():
                raise _Stopped()
            bar.step(run.id, done, total)

        try:
            model = models.get(run)
            rec = run_to_store(model.simulation, _store_path(out, run), run.sample, model=model,
                               checkpoint_interval=checkpoint_interval, chunk_steps=chunk_steps, progress=steps,
                               **plan.store)
            return run, rec, None, _time.monotonic() - t0
        except (ConfigError, SolverError, MemoryError) as err:
            return run, None, failure_record(run, err), _time.monotonic() - t0
        except _Stopped:
            raise
        except Exception as err:  # a bug or an I/O failure: record it with its traceback, go on
            fail = failure_record(run, err)
            fail["traceback"] = traceback.format_exc()
            return run, None, fail, _time.monotonic() - t0
        finally:
            bar.end(run.id)
            models.done(run)

    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="vbikit-batch")
    try:
        futures = [pool.submit(one, run) for run in pending]  # batch order: samples of a case together
        left = set(futures)
        while left:
            done, left = wait(left, timeout=1.0, return_when=FIRST_COMPLETED)
            for fut in sorted(done, key=futures.index):
                finished(*fut.result())
            bar.refresh()
    except BaseException:
        stop.set()
        for f in futures:
            f.cancel()
        raise
    finally:
        pool.shutdown(wait=True)


# --- Dask ----------------------------------------------------------------------------------------

_WORKER_MODELS: Dict[str, Any] = {}
_WORKER_LOCK = threading.Lock()
_WORKER_KEEP = 2  # prepared models a worker keeps (the samples of one case arrive together)


def _worker_model(case_key: str, spec_json: str):
    """This worker's prepared model of a case (prepared once, the last few kept)."""
    from .spec import from_spec
    with _WORKER_LOCK:
        model = _WORKER_MODELS.get(case_key)
    if model is None:
        model = prepare_for_store(from_spec(json.loads(spec_json)))
        with _WORKER_LOCK:
            _WORKER_MODELS[case_key] = model
            while len(_WORKER_MODELS) > _WORKER_KEEP:
                _WORKER_MODELS.pop(next(iter(_WORKER_MODELS)))
    return model


def remote_run(task: Dict[str, Any], spec_json: str) -> Tuple[str, Any, float]:
    """One run on a Dask worker (``spec_json``: its case as the core's JSON):
    ``("ok", record, seconds)`` or ``("failed", failure, seconds)`` (failures travel as
    records, so nothing but plain data crosses the network)."""
    from .batch_plan import BatchRun
    run = BatchRun(**task["run"])
    t0 = _time.monotonic()
    run_to_store, _ = store_api()
    try:
        model = _worker_model(run.case_key, spec_json)
        rec = run_to_store(model.simulation, task["path"], run.sample, model=model,
                           checkpoint_interval=task["checkpoint_interval"], chunk_steps=task["chunk_steps"],
                           **task.get("store", {}))
        return "ok", rec, _time.monotonic() - t0
    except (ConfigError, SolverError, MemoryError) as err:
        return "failed", failure_record(run, err), _time.monotonic() - t0
    except Exception as err:
        fail = failure_record(run, err)
        fail["traceback"] = traceback.format_exc()
        return "failed", fail, _time.monotonic() - t0


def _run_dask(client, plan, pending, out, bar, finished, checkpoint_interval, chunk_steps) -> None:
    from distributed import as_completed

    from .spec import to_json
    futures = {}
    nonce = uuid.uuid4().hex[:8]
    specs: Dict[str, Any] = {}  # case -> its JSON on the cluster (one copy, shared by its samples)
    for run in pending:
        if run.case_key not in specs:
            try:  # validated here: a bad case fails without reaching a worker
                spec = to_json(plan.simulation(run))
                specs[run.case_key] = client.scatter(spec, hash=False)
            except (ConfigError, SolverError, MemoryError) as err:
                specs[run.case_key] = err
            plan.forget(run)
        spec = specs[run.case_key]
        if isinstance(spec, BaseException):
            bar.start(run.id)
            finished(run, None, failure_record(run, spec), 0.0)
            continue
        task = {"run": {"id": run.id, "label": run.label, "overrides": run.overrides, "sample": run.sample,
                        "case_key": run.case_key, "index": run.index},
                "path": _store_path(out, run), "checkpoint_interval": checkpoint_interval, "chunk_steps": chunk_steps,
                "store": plan.store}
        fut = client.submit(remote_run, task, spec, key=f"vbikit-run-{run.id}-{nonce}", pure=False)
        futures[fut] = run
    # The scheduler starts tasks about in submission order: count as running the first as
    # many as the cluster has threads, and the next one each time one finishes.
    order = list(futures)
    try:
        slots = max(1, sum(client.nthreads().values()))
    except Exception:  # an unusual client: count every task in flight
        slots = len(order)
    counted = set()

    def top_up() -> None:
        for f in order:
            if len(bar.running_ids()) >= slots:
                break
            if f not in counted and not f.done():
                counted.add(f)
                bar.start(futures[f].id)

    top_up()
    try:
        for fut in as_completed(order):
            run = futures[fut]
            if fut not in counted:
                counted.add(fut)
                bar.start(run.id)
            try:
                status, payload, seconds = fut.result()
            except Exception as err:  # the task itself failed (a worker lost too often, ...)
                status, payload, seconds = "failed", failure_record(run, err), 0.0
            if status == "ok":
                finished(run, payload, None, seconds)
            else:
                finished(run, None, payload, seconds)
            top_up()
    except BaseException:
        client.cancel(list(futures))
        raise
