"""The summary table of a batch: ``summary.csv`` and ``summary.parquet``, one row per
finished run in batch order.

Columns: ``run_id``, ``label``, one column per override path (lists and tables as JSON),
``sample`` (empty: as configured), then the run's scalars (its summary record: peaks, DAF,
``n_steps``, ...; keys carry units) in order of first appearance. The rows follow the batch
order, not the order runs finished in, so any number of workers writes the same bytes.

Both files are rewritten whole through a temporary file renamed into place (``os.replace``
is atomic on one file system), so a reader (or a batch killed at any moment) only ever sees a
complete table; a stale ``summary.*.tmp-<pid>`` of a killed batch is removed when a batch
starts. The Parquet file needs pyarrow (``vbikit[batch]``); without it only the CSV is
written.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence

from .store import atomic_write

__all__ = ["summary_rows", "write_summary_files", "SUMMARY_CSV", "SUMMARY_PARQUET", "have_pyarrow"]

SUMMARY_CSV = "summary.csv"
SUMMARY_PARQUET = "summary.parquet"


def have_pyarrow() -> bool:
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return False
    return True


def _cell(v: Any) -> Any:
    """A table cell: scalars as they are, lists/tables as canonical JSON, None as empty."""
    if v is None:
        return ""
    if isinstance(v, (list, tuple, dict)):
        return json.dumps(v, sort_keys=True, separators=(",", ":"))
    if hasattr(v, "item") and callable(v.item):  # numpy scalars
        return v.item()
    return v


def summary_rows(runs: Sequence[Any], columns: Sequence[str], records: Mapping[str, Mapping[str, Any]]) -> List[Dict[str, Any]]:
    """The table's rows: for every run of ``runs`` (batch order) with a record in
    ``records`` (run id -> its summary record), its id, label, override values, sample and
    record."""
    rows = []
    for run in runs:
        rec = records.get(run.id)
        if rec is None:
            continue
        row: Dict[str, Any] = {"run_id": run.id, "label": run.label}
        for c in columns:
            row[c] = _cell(run.overrides.get(c))
        row["sample"] = _cell(run.sample)
        for k, v in rec.items():
            if k not in row:
                row[k] = _cell(v)
        rows.append(row)
    return rows


def _header(rows: Iterable[Mapping[str, Any]]) -> List[str]:
    cols: List[str] = []
    seen = set()
    for r in rows:
        for k in r:
            if k not in seen:
                seen.add(k)
                cols.append(k)
    return cols


def _csv_text(rows: List[Dict[str, Any]], cols: List[str]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, restval="", lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def _write_atomic(path: str, data: bytes, pause: Optional[str] = None) -> None:
    """``data`` into ``path`` through ``path.tmp-<pid>`` (fsynced) and one rename; with
    ``pause``, the fault point of that name is passed halfway through the temp file."""
    atomic_write(path, data, pause=pause, fsync=True)


def _arrow_column(values: List[Any]):
    import pyarrow as pa
    present = [v for v in values if v != "" and v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return pa.array([None if v == "" else v for v in values], type=pa.bool_())
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return pa.array([None if v == "" else v for v in values], type=pa.int64())
    if present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return pa.array([None if v == "" else float(v) for v in values], type=pa.float64())
    return pa.array([None if v == "" else str(v) for v in values], type=pa.string())


def _parquet_bytes(rows: List[Dict[str, Any]], cols: List[str]) -> bytes:
    import pyarrow as pa
    import pyarrow.parquet as pq
    table = pa.table({c: _arrow_column([r.get(c, "") for r in rows]) for c in cols})
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return sink.getvalue().to_pybytes()


def write_summary_files(out_dir: str, rows: List[Dict[str, Any]], parquet: bool = True) -> None:
    """Rewrite ``out_dir/summary.csv`` (and ``summary.parquet`` when ``parquet`` and pyarrow
    is there) atomically with ``rows``. The fault point "summary-write" is passed halfway
    through the CSV's temporary file."""
    cols = _header(rows) or ["run_id", "label", "sample"]
    for r in rows:  # NaN has no CSV spelling the field agrees on: leave it empty
        for k, v in r.items():
            if isinstance(v, float) and math.isnan(v):
                r[k] = ""
    if parquet and have_pyarrow():
        _write_atomic(os.path.join(out_dir, SUMMARY_PARQUET), _parquet_bytes(rows, cols))
    _write_atomic(os.path.join(out_dir, SUMMARY_CSV), _csv_text(rows, cols).encode("utf-8"), pause="summary-write")
