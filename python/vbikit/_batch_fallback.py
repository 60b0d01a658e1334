"""A stand-in for :func:`vbikit.stream.run_to_store` while that module is not available (not
a public API; PARTIAL by design: no streaming, no checkpoints).

``run_to_store(sim, path, sample, model=...)`` runs the whole run in memory
(``Model.run``), writes every array of its result as ``<name>.npy`` plus ``summary.json``
into ``path + ".partial"/`` and renames that directory to ``path`` (a directory named
``path`` is always complete). It honours the same contract as the streamed store for the
batch runner: an existing ``path`` is returned without running, ConfigError / SolverError
leave ``path`` absent. A run killed in flight restarts from its beginning (there is no
checkpoint); the result is still identical, only the work is redone.
"""

from __future__ import annotations

import json
import os
import shutil
from typing import Any, Dict, Optional

import numpy as np

from . import _faults

SUMMARY_FILE = "summary.json"


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)


def read_summary(path: str) -> Dict[str, Any]:
    with open(os.path.join(os.fspath(path), SUMMARY_FILE), encoding="utf-8") as f:
        return json.load(f)


def run_to_store(sim, path, sample: Optional[int] = None, *, model=None, checkpoint_interval: float = 5.0,
                 chunk_steps: Optional[int] = None, progress=None) -> Dict[str, Any]:
    path = os.fspath(path)
    if os.path.isdir(path):
        return read_summary(path)
    if model is None:
        from .solve import prepare
        model = prepare(sim)
    result = model.run(sample, progress=False)
    partial = path + ".partial"
    if os.path.isdir(partial):
        shutil.rmtree(partial)
    os.makedirs(partial)
    arrays = result._arrays()
    for k, (name, a) in enumerate(sorted(arrays.items())):
        np.save(os.path.join(partial, _safe(name) + ".npy"), np.asarray(a), allow_pickle=False)
        if k == len(arrays) // 2:
            _faults.pause_point("chunk-write")
    record = {**result.summary_record(), "n_steps": int(result.n_steps)}
    with open(os.path.join(partial, SUMMARY_FILE), "w", encoding="utf-8") as f:
        json.dump(record, f)
    _faults.pause_point("finalize")
    os.replace(partial, path)
    if progress is not None:
        progress(result.n_steps, result.n_steps)
    return record
