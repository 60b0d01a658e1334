"""One run streamed into a store on disk, resumable to the step: :func:`run_to_store`.

The run writes ``PATH.partial/`` while it goes: its histories in chunks along time (a Zarr 3
group, see :mod:`vbikit.store`), and every ``checkpoint_interval`` seconds a checkpoint
(``checkpoint.bin``: the core's whole run state at that step and the row count of every
history). When the run ends, the static arrays, reductions and the group metadata are
written, and ``PATH.partial`` is renamed to ``PATH``. So:

- a directory named ``PATH`` is always a complete run (the rename is the last act);
- a run killed at any moment (kill -9, power loss) loses at most the steps since its last
  checkpoint: rerun the same call and it continues from there, and the store it leaves is
  byte for byte the one an uninterrupted run writes (the core restores its state bit for
  bit; chunks after the checkpoint are rewritten with the same bytes);
- memory stays flat in run length: one chunk of each history is held at a time.

Decisions:
- Order of durable writes at a checkpoint: the partial chunks and metadata of every history
  first (fsynced), then ``checkpoint.bin`` through a temporary file, fsynced and renamed. A
  checkpoint therefore never names rows that are not on disk.
- ``PATH.partial/zarr.json`` (the group metadata) is written only when every array is on
  disk; a ``PATH.partial`` that has it is complete and only waits for its rename.
- A checkpoint the core refuses (written by another version of vbikit, or for other
  parameters) is discarded and the run starts again from step 0, said on the log.
- The stored group attribute ``vbikit`` holds the run's configuration (``spec``, the JSON the
  core ran), ``sample``, ``deck_length``, and ``summary`` (the run's scalars,
  :meth:`vbikit.Result.summary_record`), so a store explains itself.
"""

from __future__ import annotations

import json
import os
import shutil
import struct
import sys
import time as _time
from typing import Any, Callable, Dict, List, Mapping, Optional

import numpy as np

from . import store as _store
from .errors import ConfigError, SolverError
from .results import Result
from .simulation import Simulation

__all__ = ["run_to_store", "read_summary", "read_run", "open_run", "exceedance_thresholds", "CHECKPOINT_FILE", "HISTORY_DIMS"]

CHECKPOINT_FILE = "checkpoint.bin"
#: Dimensions along which a run's arrays grow step by step (its histories).
HISTORY_DIMS = ("time", "receiver_time", "nodal_time")
_MAGIC = b"VBIKITRUN1\n"
#: Size of one history chunk on disk [bytes]: rows per chunk are the power of two that fills
#: it (at least 64 rows). Large enough that a long run writes few files (each file is fsynced
#: once), small enough that the partial chunks rewritten at a checkpoint cost little.
CHUNK_BYTES = 1 << 19


def _chunk_rows(trailing) -> int:
    width = max(1, int(np.prod(trailing, dtype=np.int64)))
    rows = 64
    while rows * 2 * width * 8 <= CHUNK_BYTES:
        rows *= 2
    return rows


def _width(a: "_store.StreamedArray") -> int:
    """Channels per row of a history (0: the run has none of it, e.g. receivers on a bridge)."""
    return int(np.prod(a.trailing, dtype=np.int64))


class _StoreSink:
    """Receives the core's streamed rows and checkpoints and writes them into the store."""

    def __init__(self, root: str, n_steps: int, checkpoint_interval: float, progress, header: Dict[str, Any],
                 exceedance: Optional[Dict[str, List[float]]] = None):
        self.root = root
        #: history name -> thresholds; counts[name]: (n_thresholds, n_channels) samples with
        #: |value| > threshold so far (counted as rows arrive, so they need no history).
        self.exceedance = dict(exceedance or {})
        self.counts: Dict[str, np.ndarray] = {}
        self.n_steps = n_steps
        self.interval = float(checkpoint_interval)
        self.progress = progress
        self.header = header
        self.arrays: Dict[str, _store.StreamedArray] = {}
        self.order: List[str] = []
        self.last_checkpoint = _time.monotonic()
        self.checkpoints = 0

    def restore(self, described: List[Dict[str, Any]], counts: Optional[Dict[str, list]] = None) -> None:
        self.counts = {k: np.asarray(v, dtype=np.int64) for k, v in (counts or {}).items()}
        for d in described:
            a = _store.StreamedArray.from_description(self.root, d)
            self.arrays[a.name] = a
            self.order.append(a.name)

    # --- the core calls these -------------------------------------------------------------
    def rows(self, step: int, rows: Dict[str, Any]) -> bool:
        units, dims = rows.get("_units", {}), rows.get("_dims", {})
        for name, value in rows.items():
            if name.startswith("_"):
                continue
            a = self.arrays.get(name)
            if a is None:
                v = np.asarray(value)
                a = _store.StreamedArray(self.root, name, dims[name], units.get(name, ""), v.shape[1:],
                                         _store._dtype_of(v), _chunk_rows(v.shape[1:]))
                self.arrays[name] = a
                self.order.append(name)
            a.append(value)
            if name in self.exceedance and _width(a) > 0:
                self._count(name, np.asarray(value))
        if step == 0:
            for name in self.exceedance:
                if name not in self.arrays or _width(self.arrays[name]) == 0:
                    known = ", ".join(n for n in self.order if _width(self.arrays[n]) > 0)
                    raise ConfigError(f"exceedance.{name}", self.exceedance[name], f"not a history of this run (histories: {known})")
        if self.progress is not None:
            self.progress(step, self.n_steps)
        return True

    def _count(self, name: str, block: np.ndarray) -> None:
        thr = np.asarray(self.exceedance[name], dtype=float)
        if block.shape[0] == 0:
            return
        b = np.abs(block.reshape(block.shape[0], -1))
        c = (b[None, :, :] > thr[:, None, None]).sum(axis=1).astype(np.int64)
        self.counts[name] = self.counts[name] + c if name in self.counts else c

    def wants_checkpoint(self, step: int) -> bool:
        return self.interval >= 0 and _time.monotonic() - self.last_checkpoint >= self.interval

    def checkpoint(self, step: int, state: bytes) -> None:
        written: List[str] = []
        for name in self.order:
            a = self.arrays[name]
            a.flush()
            written += a.take_written()
        _store.fsync_paths(written)
        head = dict(self.header, step=int(step), arrays=[self.arrays[n].describe() for n in self.order],
                    counts={k: v.tolist() for k, v in self.counts.items()})
        hb = json.dumps(head, sort_keys=True).encode()
        blob = _MAGIC + struct.pack("<Q", len(hb)) + hb + bytes(state)
        path = _store.atomic_write(os.path.join(self.root, CHECKPOINT_FILE), blob, pause="checkpoint-write")
        _store.fsync_paths([path])
        self.last_checkpoint = _time.monotonic()
        self.checkpoints += 1


def _read_checkpoint(root: str):
    path = os.path.join(root, CHECKPOINT_FILE)
    try:
        with open(path, "rb") as f:
            blob = f.read()
    except FileNotFoundError:
        return None
    if not blob.startswith(_MAGIC) or len(blob) < len(_MAGIC) + 8:
        return None
    (n,) = struct.unpack_from("<Q", blob, len(_MAGIC))
    start = len(_MAGIC) + 8
    try:
        head = json.loads(blob[start:start + n].decode())
    except (UnicodeDecodeError, json.JSONDecodeError):
        return None
    return head, blob[start + n:]


def _is_text(v) -> bool:
    return isinstance(v, str) or (isinstance(v, list) and all(isinstance(s, str) for s in v))


def _finish(root: str, sink: _StoreSink, final: Dict[str, Any], attrs: Dict[str, Any]) -> Dict[str, Any]:
    """Write the static arrays, the histories' last chunks and the group metadata."""
    units, dims = dict(final.get("_units", {})), dict(final.get("_dims", {}))
    written: List[str] = []
    text: Dict[str, Any] = {}
    empty: Dict[str, Any] = {}
    names: List[str] = []
    for name in sink.order:
        a = sink.arrays[name]
        a.flush()
        written += a.take_written()
        units[name], dims[name] = a.unit, tuple(a.dims)
        if not a.stored:
            empty[name] = {"shape": [a.rows, *a.trailing], "dtype": a.dtype.str}
        names.append(name)
    metrics = _receiver_metrics(sink, final)
    final = {**final, **metrics}
    for name in metrics:
        units[name], dims[name] = RECEIVER_METRICS[name.split(".", 1)[1]]
    for name, thr in sink.exceedance.items():  # counts of |x| > threshold over the whole run
        a = sink.arrays[name]
        channel = list(a.dims[1:]) or ["channel"]
        threshold_dim = f"{_store.store_name(name)}.threshold"
        final[f"{name}.exceedance_threshold"] = np.asarray(thr, dtype=float)
        units[f"{name}.exceedance_threshold"], dims[f"{name}.exceedance_threshold"] = a.unit, (threshold_dim,)
        counts = sink.counts.get(name, np.zeros((len(thr), int(np.prod(a.trailing, dtype=np.int64))), dtype=np.int64))
        final[f"{name}.exceedance_count"] = counts.astype(np.uint64).reshape((len(thr),) + a.trailing)
        units[f"{name}.exceedance_count"], dims[f"{name}.exceedance_count"] = "", (threshold_dim, *channel)
    for name, value in final.items():
        if name.startswith("_") or name in sink.arrays:
            continue
        names.append(name)
        if _is_text(value):
            text[name] = value
            continue
        v = np.asarray(value)
        if v.size == 0:
            empty[name] = {"shape": list(v.shape), "dtype": _store._dtype_of(v).str}
            continue
        written += _store.write_array(root, name, v, dims.get(name, ()), units.get(name, ""))
    _store.fsync_paths(written)
    table = {n: final[n] for n in final if not n.startswith("_") and n not in sink.arrays}
    for n in sink.order:  # histories for the Result: empty (the summary needs reductions only)
        a = sink.arrays[n]
        table[n] = np.zeros((0, *a.trailing))
    table["_units"], table["_dims"] = units, dims
    summary = _summary(table, attrs.get("deck_length"))
    for k, rname in enumerate(final.get("receiver_names", []) if metrics else []):
        summary[f"receiver {rname}: max running RMS fast [m/s]"] = float(metrics["receiver_velocity.max_running_rms_fast"][k])
        summary[f"receiver {rname}: max running RMS slow [m/s]"] = float(metrics["receiver_velocity.max_running_rms_slow"][k])
        summary[f"receiver {rname}: max one-third-octave level [dB]"] = float(np.max(metrics["receiver_velocity.third_octave_level"][k]))
    group = {"vbikit": dict(attrs, format=_store.FORMAT_VERSION, arrays=names, units={n: units.get(n, "") for n in names},
                            dims={n: list(dims.get(n, ())) for n in names}, text=text, empty=empty,
                            stored_names={_store.store_name(n): n for n in names}, summary=summary)}
    _store.fsync_paths([_store.write_group(root, group)])
    return summary


#: The vibration metrics of the receivers' velocity a store gets at the end of a run:
#: name suffix -> (unit, dimensions).
RECEIVER_METRICS = {
    "third_octave_band": ("Hz", ("band",)),
    "third_octave_level": ("dB", ("receiver", "band")),
    "max_running_rms_fast": ("m/s", ("receiver",)),
    "max_running_rms_slow": ("m/s", ("receiver",)),
}


def _receiver_metrics(sink: _StoreSink, final: Dict[str, Any]) -> Dict[str, np.ndarray]:
    """The vibration metrics of every receiver's free-field velocity, from the stored history
    (read one receiver at a time, after the run): one-third-octave levels [dB re 1e-9 m/s]
    in the bands from 1 Hz up (:func:`vbikit.vibration.third_octave_levels`), and the largest
    exponentially weighted running RMS, "fast" (0.125 s) and "slow" (1 s), of DIN 4150-2 /
    ISO 2631-1 (:func:`vbikit.vibration.max_running_rms`). Empty without receivers."""
    from .vibration import max_running_rms, third_octave_levels
    v, t = sink.arrays.get("receiver_velocity"), sink.arrays.get("receiver_time")
    if v is None or t is None or not v.stored or v.rows < 4:
        return {}
    times = _store.read_column(v.root, "receiver_time", None)
    dt = float(times[1] - times[0])
    levels, fast, slow, bands = [], [], [], None
    for k in range(v.trailing[0]):
        x = _store.read_column(v.root, "receiver_velocity", k)
        b = third_octave_levels(x, dt)
        bands = b.centre
        levels.append(b.level)
        fast.append(max_running_rms(x, dt, weighting="exponential", tau=0.125))
        slow.append(max_running_rms(x, dt, weighting="exponential", tau=1.0))
    return {"receiver_velocity.third_octave_band": np.asarray(bands), "receiver_velocity.third_octave_level": np.asarray(levels),
            "receiver_velocity.max_running_rms_fast": np.asarray(fast), "receiver_velocity.max_running_rms_slow": np.asarray(slow)}


def _summary(table: Dict[str, Any], deck_length) -> Dict[str, Any]:
    r = Result.from_dict(table, deck_length=float("nan") if deck_length is None else deck_length)
    rec = r.summary_record()
    return {k: (float(v) if isinstance(v, (np.floating,)) else v) for k, v in rec.items()}


def _publish(partial: str, path: str) -> None:
    for junk in (CHECKPOINT_FILE,):
        try:
            os.remove(os.path.join(partial, junk))
        except FileNotFoundError:
            pass
    _remove_temporaries(partial)
    from . import _faults
    _faults.pause_point("finalize")
    os.replace(partial, path)
    _store.fsync_paths([path])


def _remove_temporaries(root: str) -> None:
    for d, _, files in os.walk(root):
        for f in files:
            if ".tmp-" in f:
                try:
                    os.remove(os.path.join(d, f))
                except FileNotFoundError:
                    pass


def read_summary(path) -> Dict[str, Any]:
    """The summary record (the run's scalars) of a finished store."""
    with open(os.path.join(os.fspath(path), "zarr.json"), encoding="utf-8") as f:
        return json.load(f)["attributes"]["vbikit"]["summary"]


def read_run(path) -> Result:
    """A finished store as a :class:`vbikit.Result` (every array read into memory)."""
    t = _store.read_table(os.fspath(path))
    attrs = t.pop("_attrs")
    dl = attrs.get("deck_length")
    return Result.from_dict(t, deck_length=float("nan") if dl is None else dl)


def open_run(path):
    """A finished store as an ``xarray.Dataset`` (lazy; needs xarray and zarr)."""
    try:
        import xarray as xr
    except ImportError:
        raise ImportError("open_run needs xarray and zarr: pip install 'vbikit[xarray]'") from None
    ds = xr.open_zarr(os.fspath(path), consolidated=False)
    attrs = ds.attrs.get("vbikit", {})
    text = attrs.get("text", {})
    # Label the dimensions: output positions and node coordinates [m], names where they exist.
    coords = {}
    for dim, source in (("position", "output_positions"), ("node", "node_x"), ("receiver_time", "receiver_time"),
                        ("nodal_time", "nodal_time")):
        if dim in ds.dims and source in ds and ds[source].dims == (dim,) and source != dim:
            coords[dim] = ds[source].values
    for dim, name in (("energy_term", "energy_terms"), ("receiver", "receiver_names")):
        if dim in ds.dims and name in text and len(text[name]) == ds.sizes[dim]:
            coords[dim] = list(text[name])
    for dim in ds.dims:
        key = f"{store_vehicle_dof(dim)}"
        if key and key in text and len(text[key]) == ds.sizes[dim]:
            coords[dim] = list(text[key])
    return ds.assign_coords(coords)


def store_vehicle_dof(dim: str) -> str:
    """``vehicles_i.dof`` (a stored dimension) -> ``vehicles[i].dof_names`` (its labels)."""
    name = _store.table_name(str(dim))
    return name[:-len(".dof")] + ".dof_names" if name.startswith("vehicles[") and name.endswith(".dof") else ""


def exceedance_thresholds(exceedance) -> Dict[str, List[float]]:
    """``{history name: sorted thresholds}``; refuses anything else naming the field."""
    if exceedance is None:
        return {}
    if not isinstance(exceedance, Mapping):
        raise ConfigError("exceedance", exceedance, "must be a table of history name = list of thresholds")
    out = {}
    for name, thr in exceedance.items():
        values = [thr] if isinstance(thr, (int, float)) and not isinstance(thr, bool) else thr
        try:
            values = [float(v) for v in values]
        except (TypeError, ValueError):
            raise ConfigError(f"exceedance.{name}", thr, "must be a list of thresholds (numbers)") from None
        if not values or not all(np.isfinite(v) and v >= 0 for v in values):
            raise ConfigError(f"exceedance.{name}", thr, "needs at least one threshold, each finite and >= 0 (in the history's unit)")
        out[str(name)] = sorted(values)
    return out


def run_to_store(sim: Simulation, path, sample: Optional[int] = None, *, model=None,
                 checkpoint_interval: float = 5.0, chunk_steps: Optional[int] = None,
                 progress: Optional[Callable[[int, int], None]] = None, log=None,
                 exceedance: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """Run ``sim`` (realisation ``sample`` of its random profiles; None: as configured) into
    the store ``path`` (a Zarr 3 group), streamed and resumable (see the module doc). Returns
    the run's summary record. If ``path`` already exists the run is not redone; if
    ``path.partial`` holds a checkpoint the run continues from it.

    model: a prepared :class:`vbikit.Model` of ``sim`` to reuse (runs of many samples of one
    case); checkpoint_interval: seconds between checkpoints (0: at every chunk; negative:
    never); chunk_steps: steps between the core's hand-overs of rows (default 4096);
    progress: called as ``progress(steps_done, n_steps)``; log: where notes go (stderr);
    exceedance: ``{history name: thresholds}`` (e.g. ``{"receiver_velocity": [1e-4],
    "contact_force": [6e4, 7e4]}``, in the history's unit): the samples of each channel with
    |value| > threshold are counted while the run goes and stored as
    ``NAME.exceedance_count`` (threshold x channel) with ``NAME.exceedance_threshold``.
    Raises ConfigError or SolverError like :func:`vbikit.simulate`; ``path`` is then absent.
    """
    from .solve import prepare

    path = os.fspath(path)
    log = log or sys.stderr
    if os.path.isdir(path):
        return read_summary(path)
    partial = path + ".partial"
    if os.path.exists(os.path.join(partial, "zarr.json")):  # complete, killed before its rename
        _publish(partial, path)
        return read_summary(path)
    if model is None:
        model = prepare(sim, streamed=True)
    if chunk_steps is None:
        chunk_steps = 4096
    # The core's rule (>= 1, stream.rs) repeated here on purpose: refused before the store's
    # directory (and a checkpoint in it) is touched.
    if isinstance(chunk_steps, bool) or not isinstance(chunk_steps, (int, np.integer)) or chunk_steps < 1:
        raise ConfigError("chunk_steps", chunk_steps, "must be a positive int")
    from .spec import to_json

    spec_json = to_json(sim)
    deck = sim.bridge.length if sim.bridge is not None else None
    thresholds = exceedance_thresholds(exceedance)
    header = {"sample": sample, "exceedance": thresholds}
    attrs = {"spec": spec_json, "sample": sample, "deck_length": deck, "n_steps": model.n_steps}
    os.makedirs(partial, exist_ok=True)
    _remove_temporaries(partial)
    sink = _StoreSink(partial, model.n_steps, checkpoint_interval, progress, header, thresholds)
    resume = None
    found = _read_checkpoint(partial)
    if found is not None:
        head, state = found
        if head.get("sample") == sample and head.get("exceedance", {}) == header["exceedance"]:
            sink.restore(head["arrays"], head.get("counts"))
            resume = state
    try:
        final = model.run_streamed(sink, sample=sample, chunk_steps=int(chunk_steps), resume=resume)
    except SolverError:
        shutil.rmtree(partial, ignore_errors=True)  # deterministic: a rerun fails the same way
        raise
    except ConfigError as err:
        if resume is None or err.field != "resume":
            shutil.rmtree(partial, ignore_errors=True)
            raise
        log.write(f"{path}: checkpoint not usable ({err.rule}); running again from step 0\n")
        shutil.rmtree(partial)
        return run_to_store(sim, path, sample, model=model, checkpoint_interval=checkpoint_interval,
                            chunk_steps=chunk_steps, progress=progress, log=log, exceedance=exceedance)
    summary = _finish(partial, sink, final, attrs)
    _publish(partial, path)
    return summary
