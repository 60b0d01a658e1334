"""Resumable sweeps: the finished grid points of :func:`vbikit.sweep` kept in a directory
(``sweep(..., out=DIR)``, ``vbikit sweep CASE.toml --out DIR``).

Layout of ``DIR``::

    sweep.json                 what the sweep is: the base case (the core's JSON), the axes'
                               names, the quantities and the samples (written first, once)
    points/<id>.npz            one finished grid point: its per-run values, its ensemble
                               values and (``meta``) its id, index and coordinates

Decisions:
- A point's id is a hash of its coordinates (axis name -> value, canonical JSON), not of its
  position in the grid: a rerun with values added to an axis finds the points already done.
  The file name is the id alone; ``meta`` repeats the coordinates, checked when read.
- Each point file is written whole to a temporary name, made durable and renamed into place
  when the point is done (:func:`vbikit.store.atomic_write`): a kill leaves finished points
  and at most a temporary file per worker, never a half-written point under its own name.
  A rerun removes the temporaries, reads the finished points and computes the rest.
- The values are stored as ``.npy`` arrays (their float64 bits, NaN payloads included), so
  the Dataset of a resumed sweep equals the uninterrupted one bit for bit.
- A directory that holds another sweep (another case, quantities, samples or set of axes)
  is refused with a ConfigError on ``out``, before anything is computed: results of two
  sweeps are never mixed. One process writes a directory at a time.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .errors import ConfigError
from .store import atomic_write, fsync_paths

__all__ = ["PointStore", "point_id", "SWEEP_FORMAT"]

#: Layout version of a sweep directory (``sweep.json``'s ``format``).
SWEEP_FORMAT = 1

#: Fault point hit halfway through writing a point's temporary file (crash tests).
FAULT_POINT_WRITE = "sweep-point-write"


def _canonical(v: Any) -> str:
    return json.dumps(v, sort_keys=True, default=str, allow_nan=True)


def point_id(coords: Sequence[Tuple[str, Any]]) -> str:
    """The stable id of the grid point with coordinates ``[(axis name, value)]``: 20 hex digits
    of the SHA-256 of their canonical JSON (axis order does not matter)."""
    return hashlib.sha256(_canonical(dict(coords)).encode()).hexdigest()[:20]


class PointStore:
    """The finished points of one sweep in directory ``out`` (see the module doc)."""

    def __init__(self, out: Any, identity: Dict[str, Any]) -> None:
        try:
            self.root = os.path.abspath(os.fspath(out))
        except TypeError:
            raise ConfigError("out", out, "must be a directory path (str or os.PathLike) or None") from None
        self.points_dir = os.path.join(self.root, "points")
        self.identity = {"format": SWEEP_FORMAT, **identity}
        if os.path.exists(self.root) and not os.path.isdir(self.root):
            raise ConfigError("out", out, "is a file, not a directory")
        os.makedirs(self.points_dir, exist_ok=True)
        manifest = os.path.join(self.root, "sweep.json")
        text = _canonical(self.identity)
        if os.path.exists(manifest):
            with open(manifest, encoding="utf-8") as f:
                try:
                    found = json.load(f)
                except ValueError:
                    raise ConfigError("out", out, "holds a sweep.json that is not JSON: not a sweep directory") from None
            if _canonical(found) != text:
                diff = sorted(k for k in set(found) | set(self.identity) if _canonical(found.get(k)) != _canonical(self.identity.get(k)))
                raise ConfigError("out", out, f"holds another sweep (its {', '.join(diff)} differ): give a new directory "
                                  "or remove this one")
        else:
            atomic_write(manifest, text.encode(), fsync=True)
            fsync_paths([manifest])
        # Temporaries of a killed run: never a finished point, always safe to drop.
        for name in os.listdir(self.points_dir):
            if ".tmp-" in name:
                os.remove(os.path.join(self.points_dir, name))

    def _path(self, pid: str) -> str:
        return os.path.join(self.points_dir, f"{pid}.npz")

    def load(self, pid: str, coords: Sequence[Tuple[str, Any]], n_per_run: Tuple[int, int], n_ensemble: int
             ) -> Optional[Tuple[np.ndarray, np.ndarray]]:
        """The values ``(runs, ensemble)`` of a finished point, or None if it is not done."""
        path = self._path(pid)
        if not os.path.exists(path):
            return None
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"][()]))
            runs, ens = np.array(z["runs"]), np.array(z["ensemble"])
        if meta.get("id") != pid or _canonical(meta.get("coordinates")) != _canonical(dict(coords)):
            raise ConfigError("out", self.root, f"point file {os.path.basename(path)} holds another point "
                              f"({meta.get('coordinates')!r}, expected {dict(coords)!r})")
        if runs.shape != tuple(n_per_run) or ens.shape != (n_ensemble,):
            raise ConfigError("out", self.root, f"point file {os.path.basename(path)} has values of shape "
                              f"{runs.shape} / {ens.shape}, expected {tuple(n_per_run)} / {(n_ensemble,)}")
        return runs, ens

    def save(self, pid: str, index: Sequence[int], coords: Sequence[Tuple[str, Any]], runs: np.ndarray, ens: np.ndarray) -> str:
        """Write a finished point (atomically, durably); returns its path."""
        meta = {"id": pid, "index": [int(i) for i in index], "coordinates": dict(coords)}
        buf = io.BytesIO()
        np.savez(buf, runs=np.asarray(runs, dtype=np.float64), ensemble=np.asarray(ens, dtype=np.float64),
                 meta=np.array(_canonical(meta)))
        path = atomic_write(self._path(pid), buf.getvalue(), pause=FAULT_POINT_WRITE, fsync=True)
        fsync_paths([path])
        return path

    def finished(self) -> List[str]:
        """Ids of the points written so far."""
        return sorted(n[:-4] for n in os.listdir(self.points_dir) if n.endswith(".npz") and ".tmp-" not in n)
