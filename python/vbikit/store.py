"""A run's results as a Zarr (format 3) group on disk, written and read without a zarr library.

A store is a directory that xarray (``xarray.open_zarr(path, consolidated=False)``),
zarr-python, or any other Zarr 3 reader opens without vbikit. Every array of a run's table of
named arrays (see :meth:`vbikit.Result.from_dict`) is one Zarr array with its unit
(``attributes.units``) and its dimension names; histories are chunked along their time
dimension and can be written while the run goes (:class:`StreamedArray`).

Decisions:
- Uncompressed little-endian chunks (the ``bytes`` codec only): every reader supports it, a
  chunk's bytes depend only on its values (two runs with the same numbers give the same
  files), and a partial last chunk can be rewritten in place as rows arrive.
- Every file is written to a temporary name and renamed into place, so no file of a store is
  ever half-written under its own name; :func:`fsync_paths` makes a set of them durable.
- Names: ``vehicles[i].quantity`` is stored as ``vehicles_i.quantity`` (brackets are not
  portable in Zarr node names) and the per-vehicle dimension ``dof`` as ``vehicles_i.dof``
  (vehicles differ in their DOF count, and xarray needs one size per dimension name). The
  group attribute ``vbikit.names`` maps the stored names back.
- Text arrays (vehicle and DOF names, receiver names, energy terms) are group attributes
  (``vbikit.text``): Zarr 3 has no portable string type yet.
- Arrays with no element (histories not kept, twist without torsion) are not stored as Zarr
  arrays; ``vbikit.empty`` keeps their shapes and dimensions so :func:`read_table` gives back
  the same table.
"""

from __future__ import annotations

import json
import os
import re
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from . import _faults

__all__ = ["StreamedArray", "write_array", "write_group", "read_table", "read_column", "store_name", "table_name",
           "fsync_paths", "atomic_write", "FORMAT_VERSION"]

#: Layout version of vbikit's stores (the group attribute ``vbikit.format``).
FORMAT_VERSION = 1

_ZARR_TYPES = {np.dtype("float64"): ("float64", "NaN"), np.dtype("uint64"): ("uint64", 0),
               np.dtype("int64"): ("int64", 0), np.dtype("bool"): ("bool", False)}
_VEHICLE = re.compile(r"^vehicles\[(\d+)\]\.(.+)$")
_STORED_VEHICLE = re.compile(r"^vehicles_(\d+)\.(.+)$")


def store_name(name: str) -> str:
    """The Zarr node name of table array ``name`` (``vehicles[0].x`` -> ``vehicles_0.x``)."""
    m = _VEHICLE.match(name)
    return f"vehicles_{m.group(1)}.{m.group(2)}" if m else name


def table_name(stored: str) -> str:
    """Inverse of :func:`store_name`."""
    m = _STORED_VEHICLE.match(stored)
    return f"vehicles[{m.group(1)}].{m.group(2)}" if m else stored


def store_dims(name: str, dims: Sequence[str]) -> List[str]:
    """Dimension names as stored: a vehicle's ``dof`` becomes ``vehicles_i.dof``."""
    m = _VEHICLE.match(name)
    return [f"vehicles_{m.group(1)}.dof" if (m and d == "dof") else str(d) for d in dims]


def atomic_write(path: str, data: bytes, pause: Optional[str] = None, fsync: bool = False) -> str:
    """Write ``data`` to ``path`` through ``path.tmp-<pid>`` renamed into place (removed if
    the write fails); returns the path. ``pause`` names a fault point hit halfway through
    writing the temporary file; ``fsync`` makes its bytes durable before the rename."""
    tmp = f"{path}.tmp-{os.getpid()}"
    try:
        with open(tmp, "wb") as f:
            if pause is not None:
                half = len(data) // 2
                f.write(data[:half])
                f.flush()
                _faults.pause_point(pause)
                f.write(data[half:])
            else:
                f.write(data)
            if fsync:
                f.flush()
                os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def fsync_paths(paths: Iterable[str]) -> None:
    """Make files (and the directories holding them, for their renames) durable."""
    dirs = set()
    for p in paths:
        try:
            fd = os.open(p, os.O_RDONLY)
        except FileNotFoundError:
            continue
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        dirs.add(os.path.dirname(p) or ".")
    for d in sorted(dirs):
        fd = os.open(d, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _metadata(shape: Sequence[int], chunks: Sequence[int], dtype: np.dtype, dims: Sequence[str], attrs: Dict[str, Any]) -> bytes:
    zt, fill = _ZARR_TYPES[np.dtype(dtype)]
    meta = {
        "zarr_format": 3,
        "node_type": "array",
        "shape": [int(s) for s in shape],
        "data_type": zt,
        "chunk_grid": {"name": "regular", "configuration": {"chunk_shape": [max(1, int(c)) for c in chunks]}},
        "chunk_key_encoding": {"name": "default", "configuration": {"separator": "/"}},
        "fill_value": fill,
        "codecs": [{"name": "bytes", "configuration": {"endian": "little"}}],
        "attributes": attrs,
        "dimension_names": list(dims),
    }
    return (json.dumps(meta, indent=2) + "\n").encode()


def _le(a: np.ndarray) -> bytes:
    a = np.ascontiguousarray(a)
    if a.dtype.byteorder == ">":
        a = a.byteswap().view(a.dtype.newbyteorder("<"))
    return a.tobytes()


def _dtype_of(a: np.ndarray) -> np.dtype:
    if a.dtype == np.bool_:
        return np.dtype("bool")
    if a.dtype.kind == "u":
        return np.dtype("uint64")
    if a.dtype.kind == "i":
        return np.dtype("int64")
    return np.dtype("float64")


def write_array(root: str, name: str, value, dims: Sequence[str], unit: str) -> List[str]:
    """Write a whole array (one chunk) as a Zarr array ``root/store_name(name)``; returns the
    files written."""
    a = np.asarray(value)
    a = a.astype(_dtype_of(a), copy=False)
    node = os.path.join(root, store_name(name))
    os.makedirs(node, exist_ok=True)
    files = [atomic_write(os.path.join(node, "zarr.json"), _metadata(a.shape, a.shape, a.dtype, store_dims(name, dims), {"units": unit}))]
    key = os.path.join(node, "c", *(["0"] * a.ndim)) if a.ndim else os.path.join(node, "c")
    os.makedirs(os.path.dirname(key), exist_ok=True)
    files.append(atomic_write(key, _le(a)))
    return files


class StreamedArray:
    """A history written row block by row block: full chunks of ``chunk_rows`` rows go to disk
    as they fill; :meth:`flush` also writes the partial last chunk (padded with the fill value,
    rewritten when more rows come) and the metadata with the rows so far."""

    def __init__(self, root: str, name: str, dims: Sequence[str], unit: str, trailing: Sequence[int], dtype, chunk_rows: int):
        self.root, self.name, self.unit = root, name, unit
        self.dims = list(dims)
        self.trailing = tuple(int(t) for t in trailing)
        self.dtype = np.dtype(dtype)
        self.chunk_rows = int(chunk_rows)
        self.rows = 0  # rows written to full chunks or buffered
        self.node = os.path.join(root, store_name(name))
        self._buffer: List[np.ndarray] = []
        self._buffered = 0
        self.written: List[str] = []  # files written since the last `take_written`

    @property
    def stored(self) -> bool:
        """Whether the array has any element (empty arrays are described, not stored)."""
        return self.rows > 0 and int(np.prod(self.trailing, dtype=np.int64)) > 0

    def _chunk_path(self, i: int) -> str:
        return os.path.join(self.node, "c", str(i), *(["0"] * len(self.trailing)))

    def append(self, block) -> None:
        b = np.asarray(block, dtype=self.dtype)
        if int(np.prod(self.trailing, dtype=np.int64)) == 0:  # no columns: only the row count
            self.rows += b.shape[0] if b.ndim else 0
            return
        b = b.reshape((-1,) + self.trailing)
        if b.shape[0] == 0:
            return
        self._buffer.append(b)
        self._buffered += b.shape[0]
        self.rows += b.shape[0]
        if self._buffered >= self.chunk_rows:
            data = np.concatenate(self._buffer, axis=0)
            first = (self.rows - self._buffered) // self.chunk_rows  # the buffer starts a chunk
            n_full = data.shape[0] // self.chunk_rows
            for k in range(n_full):
                self._write_chunk(first + k, data[k * self.chunk_rows:(k + 1) * self.chunk_rows])
            rest = data[n_full * self.chunk_rows:]
            self._buffer = [rest] if rest.shape[0] else []
            self._buffered = rest.shape[0]

    def _write_chunk(self, i: int, rows: np.ndarray) -> None:
        if int(np.prod(self.trailing, dtype=np.int64)) == 0:
            return
        if rows.shape[0] < self.chunk_rows:
            pad = np.full((self.chunk_rows - rows.shape[0],) + self.trailing, _ZARR_TYPES[self.dtype][1], dtype=self.dtype)
            rows = np.concatenate([rows, pad], axis=0)
        path = self._chunk_path(i)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        _faults.pause_point("chunk-write")
        self.written.append(atomic_write(path, _le(rows)))

    def _write_metadata(self) -> None:
        if not self.stored:
            return
        os.makedirs(self.node, exist_ok=True)
        meta = _metadata((self.rows,) + self.trailing, (self.chunk_rows,) + self.trailing, self.dtype,
                         store_dims(self.name, self.dims), {"units": self.unit})
        self.written.append(atomic_write(os.path.join(self.node, "zarr.json"), meta))

    def flush(self) -> None:
        """Write the partial last chunk and the metadata (rows so far)."""
        if self._buffered:
            self._write_chunk((self.rows - self._buffered) // self.chunk_rows, np.concatenate(self._buffer, axis=0))
        self._write_metadata()

    def take_written(self) -> List[str]:
        w, self.written = self.written, []
        return w

    def restore(self, rows: int) -> None:
        """Continue after ``rows`` rows (a checkpoint's count): the rows of the partial last
        chunk are read back from disk into the buffer; later chunks will be rewritten."""
        self.rows = int(rows)
        self._buffer, self._buffered = [], 0
        partial = self.rows % self.chunk_rows
        if partial and int(np.prod(self.trailing, dtype=np.int64)) > 0:
            raw = np.fromfile(self._chunk_path(self.rows // self.chunk_rows), dtype=self.dtype.newbyteorder("<"))
            block = raw.reshape((self.chunk_rows,) + self.trailing)[:partial].astype(self.dtype)
            self._buffer, self._buffered = [block], partial

    def describe(self) -> Dict[str, Any]:
        """What a checkpoint keeps to re-create this writer."""
        return {"name": self.name, "dims": self.dims, "unit": self.unit, "trailing": list(self.trailing),
                "dtype": self.dtype.str, "chunk_rows": self.chunk_rows, "rows": self.rows}

    @classmethod
    def from_description(cls, root: str, d: Dict[str, Any]) -> "StreamedArray":
        a = cls(root, d["name"], d["dims"], d["unit"], d["trailing"], np.dtype(d["dtype"]), d["chunk_rows"])
        a.restore(d["rows"])
        return a


def write_group(root: str, attrs: Dict[str, Any]) -> str:
    """Write the group's metadata (its attributes); returns the file."""
    meta = {"zarr_format": 3, "node_type": "group", "attributes": attrs}
    return atomic_write(os.path.join(root, "zarr.json"), (json.dumps(meta, indent=2, allow_nan=True) + "\n").encode())


def _read_array(node: str) -> Tuple[np.ndarray, Dict[str, Any]]:
    with open(os.path.join(node, "zarr.json"), encoding="utf-8") as f:
        meta = json.load(f)
    shape = tuple(meta["shape"])
    chunks = tuple(meta["chunk_grid"]["configuration"]["chunk_shape"])
    dtype = np.dtype(meta["data_type"]).newbyteorder("<")
    fill = meta["fill_value"]
    out = np.full(shape, np.nan if fill == "NaN" else fill, dtype=dtype)
    if not shape:
        out = np.fromfile(os.path.join(node, "c"), dtype=dtype).reshape(())
        return out.astype(dtype.newbyteorder("=")), meta
    grid = [-(-s // c) for s, c in zip(shape, chunks)]
    for idx in np.ndindex(*grid):
        path = os.path.join(node, "c", *map(str, idx))
        if not os.path.exists(path):
            continue
        block = np.fromfile(path, dtype=dtype).reshape(chunks)
        sl = tuple(slice(i * c, min((i + 1) * c, s)) for i, c, s in zip(idx, chunks, shape))
        out[sl] = block[tuple(slice(0, x.stop - x.start) for x in sl)]
    return out.astype(dtype.newbyteorder("=")), meta


def read_column(root: str, name: str, column: Optional[int]) -> np.ndarray:
    """Column ``column`` of the 2-D array ``name`` of a store (``None``: a 1-D array), read
    chunk by chunk (memory: the column and one chunk)."""
    node = os.path.join(root, store_name(name))
    with open(os.path.join(node, "zarr.json"), encoding="utf-8") as f:
        meta = json.load(f)
    shape = tuple(meta["shape"])
    chunks = tuple(meta["chunk_grid"]["configuration"]["chunk_shape"])
    dtype = np.dtype(meta["data_type"]).newbyteorder("<")
    out = np.empty(shape[0], dtype=float)
    for i in range(-(-shape[0] // chunks[0])):
        key = [str(i)] + (["0"] * (len(shape) - 1))
        block = np.fromfile(os.path.join(node, "c", *key), dtype=dtype).reshape(chunks)
        rows = slice(i * chunks[0], min((i + 1) * chunks[0], shape[0]))
        n = rows.stop - rows.start
        out[rows] = block[:n] if column is None else block[:n, column]
    return out


def read_table(root: str) -> Dict[str, Any]:
    """A store back as the run's table: ``{name: array, "_units": ..., "_dims": ...}`` (the
    form of ``vbikit._core`` results and :meth:`vbikit.Result.from_dict`), plus ``_attrs``,
    the group's ``vbikit`` attributes."""
    with open(os.path.join(root, "zarr.json"), encoding="utf-8") as f:
        attrs = json.load(f)["attributes"]["vbikit"]
    table: Dict[str, Any] = {}
    units: Dict[str, str] = {}
    dims: Dict[str, Tuple[str, ...]] = {}
    for name in attrs["arrays"]:
        unit, dd = attrs["units"][name], tuple(attrs["dims"][name])
        if name in attrs["text"]:
            value: Any = attrs["text"][name]
        elif name in attrs["empty"]:
            e = attrs["empty"][name]
            value = np.zeros(e["shape"], dtype=np.dtype(e["dtype"]))
        else:
            value, _ = _read_array(os.path.join(root, store_name(name)))
            if value.ndim == 0:
                value = value.item()
        table[name], units[name], dims[name] = value, unit, dd
    table["_units"], table["_dims"], table["_attrs"] = units, dims, attrs
    return table
