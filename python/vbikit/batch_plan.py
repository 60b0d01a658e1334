"""Batch descriptions: a base case, a grid or list of overrides and Monte Carlo samples,
expanded into runs with stable ids.

A batch TOML::

    name = "line_study"                       # optional
    samples = { start = 0, stop = 20 }        # optional: realisations 0..19 of every random
                                              #   profile, for every grid point
    [base]
    case = "tram_on_bridge.toml"              # relative to the batch file; or the case inline:
                                              #   [base] time_step = 1e-3, [base.bridge.beam] ...
    [grid]                                    # optional: the cartesian product of these lists
    "vehicles[0].speed" = [10.0, 15.0, 20.0]  # any field by its dotted path (quote the key)
    "profiles[0].class" = ["A", "B"]

    [[runs]]                                  # optional: explicit runs (each crossed with the grid)
    label = "heavy"                           # optional readable name (for the entry's overrides)
    "vehicles[0].vehicle.sprung_mass" = 12000.0

    [store]                                   # optional: what each run's store counts on the fly
    exceedance = { receiver_velocity = [1e-4, 3e-4], contact_force = [6e4] }
                                              # samples with |x| > threshold, per channel
                                              #   (see vbikit.stream.run_to_store)

A path is the dotted field path of the case as TOML/JSON (``vehicles[0].speed``,
``bridge.beam.flexural_rigidity``, ``outputs.history_every``); its value replaces the base's
(a table replaces the whole table). Paths into lists must name an existing entry; every other
rule is the case's own: the overridden case goes through :func:`vbikit.from_spec` and the
core's validation, so a bad override is refused as a ConfigError naming its dotted field.

Runs come in batch order: each ``[[runs]]`` entry (or one empty entry), then each grid point
(the last key varying fastest), then each sample. A run's id is a short hash of what it
computes: the canonical JSON of the base case with its overrides applied (the JSON the core
runs, so comments, key order, ``10`` against ``10.0`` and TOML conveniences do not matter,
and a profile file's samples do) and its sample. The same run has the same id in any batch,
whatever the order of the grid's keys and values, so a changed grid reuses the finished runs
it still contains. (A case its overrides make invalid is hashed from the base's content and
the overrides as a mapping; it fails when it runs.) A ``[store]`` table, when given, is part
of every run's id (its stores hold what it asks for).
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import os
import re
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from .case import read_toml, tomllib
from .errors import ConfigError
from .simulation import Simulation
from .spec import from_spec, to_spec

__all__ = ["BatchRun", "BatchPlan", "load_batch", "is_batch_file", "apply_overrides", "run_id", "case_key"]

PathLike = Union[str, "os.PathLike[str]"]

BATCH_KEYS = ("name", "description", "base", "grid", "runs", "samples", "store")
#: Keys of a batch's ``[store]`` table (the options of :func:`vbikit.stream.run_to_store`).
STORE_KEYS = ("exceedance",)
ID_LENGTH = 12  # hex digits of sha256: 48 bits, no collision in any realistic batch


@dataclass(frozen=True)
class BatchRun:
    """One run of a batch: ``overrides`` (dotted path -> value, in batch order) applied to
    the base case, profile realisation ``sample`` (None: as configured); ``id`` names its
    store (``runs/<id>.zarr``); ``case_key`` is shared by the samples of one case (they reuse
    one prepared model); ``index`` is its place in batch order."""
    id: str
    label: str
    overrides: Dict[str, Any]
    sample: Optional[int]
    case_key: str
    index: int

    def describe(self) -> Dict[str, Any]:
        """JSON-ready description (the plan file, failure records)."""
        return {"id": self.id, "label": self.label, "overrides": self.overrides, "sample": self.sample}


def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True, default=str)


def _hash(*parts: Any) -> str:
    return hashlib.sha256(_canonical(list(parts)).encode()).hexdigest()[:ID_LENGTH]


def run_id(case_key: str, sample: Optional[int], store: Optional[Mapping[str, Any]] = None) -> str:
    """The stable id of realisation ``sample`` of the case ``case_key`` (see the module doc),
    with the store options ``store`` when there are any."""
    return _hash(case_key, sample, dict(store)) if store else _hash(case_key, sample)


def _store_options(d: Any) -> Dict[str, Any]:
    """The ``[store]`` table, its values in canonical form (thresholds by the store's own rule)."""
    if d is None:
        return {}
    if not isinstance(d, Mapping):
        raise ConfigError("store", d, "must be a table (exceedance = {...})")
    for k in d:
        if k not in STORE_KEYS:
            raise ConfigError(f"store.{k}", d[k], f"unknown key of [store] (known: {', '.join(STORE_KEYS)})")
    from .stream import exceedance_thresholds
    try:
        return {"exceedance": exceedance_thresholds(d["exceedance"])} if "exceedance" in d else {}
    except ConfigError as err:
        raise ConfigError(f"store.{err.field}", err.value, err.rule) from None


def case_key(base: Mapping[str, Any], base_dir: Optional[str], overrides: Mapping[str, Any], base_content: Any) -> str:
    """The hash of the case ``base`` with ``overrides`` (see the module doc)."""
    try:
        spec = to_spec(from_spec(apply_overrides(base, overrides), base_dir=base_dir))
    except (ConfigError, TypeError, ValueError):
        return _hash("invalid", base_content, dict(overrides))
    return _hash("case", spec)


# --- dotted paths ------------------------------------------------------------------------------

_SEGMENT = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)$")


def _parse_path(path: str) -> List[Union[str, int]]:
    if not isinstance(path, str) or not path:
        raise ConfigError("grid", path, "a field path must be a non-empty string such as 'vehicles[0].speed'")
    keys: List[Union[str, int]] = []
    for seg in path.split("."):
        m = _SEGMENT.match(seg)
        if not m:
            raise ConfigError(path, seg, "not a field path (names separated by '.', list entries as [i])")
        keys.append(m.group(1))
        keys += [int(i) for i in re.findall(r"\[(\d+)\]", m.group(2))]
    return keys


def _dotted(keys: Sequence[Union[str, int]]) -> str:
    s = ""
    for k in keys:
        s += f"[{k}]" if isinstance(k, int) else (f".{k}" if s else k)
    return s


def apply_overrides(data: Mapping[str, Any], overrides: Mapping[str, Any]) -> Dict[str, Any]:
    """A deep copy of the case dict ``data`` with each dotted path set to its value. A list
    entry must exist; missing tables on the way are created (the case's own validation then
    refuses a key it does not know)."""
    out = copy.deepcopy(dict(data))
    for path, value in overrides.items():
        keys = _parse_path(path)
        node: Any = out
        for depth, k in enumerate(keys):
            last = depth == len(keys) - 1
            where = _dotted(keys[:depth]) or "the case"
            if isinstance(k, int):
                if not isinstance(node, list):
                    raise ConfigError(path, value, f"{where} is not a list")
                if k >= len(node):
                    raise ConfigError(path, value, f"no entry [{k}]: {where} has {len(node)} entr{'y' if len(node) == 1 else 'ies'}")
            elif not isinstance(node, dict):
                raise ConfigError(path, value, f"{where} is not a table (it is {node!r})")
            if last:
                node[k] = copy.deepcopy(value)
            else:
                if isinstance(k, str) and k not in node:
                    node[k] = [] if isinstance(keys[depth + 1], int) else {}
                node = node[k]
    return out


# --- the plan ----------------------------------------------------------------------------------

def _label(overrides: Mapping[str, Any], sample: Optional[int], name: str = "") -> str:
    parts = [name] if name else []
    parts += [f"{k}={_short(v)}" for k, v in overrides.items()]
    if sample is not None:
        parts.append(f"sample={sample}")
    return " ".join(parts) or "base"


def _short(v: Any) -> str:
    return f"{v:g}" if isinstance(v, float) else (v if isinstance(v, str) else _canonical(v))


@dataclass
class BatchPlan:
    """A batch expanded into runs (from :func:`load_batch` or :meth:`from_dict`).

    base: the base case as a dict (TOML/JSON schema); base_dir: where its relative profile
    files are; runs: the runs in batch order; columns: every override path, in order of first
    appearance (the summary table's parameter columns)."""
    base: Dict[str, Any]
    base_dir: Optional[str]
    runs: List[BatchRun]
    columns: List[str]
    name: str = "batch"
    source: str = ""
    #: the ``[store]`` options every run's store is written with (``exceedance``)
    store: Dict[str, Any] = field(default_factory=dict)
    _sims: Dict[str, Simulation] = field(default_factory=dict, repr=False)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], base_dir: Optional[str] = None, source: str = "") -> "BatchPlan":
        """A plan from a batch dict (the TOML's tables, see the module doc)."""
        if not isinstance(d, Mapping):
            raise ConfigError("batch", d, "must be a table")
        for k in d:
            if k not in BATCH_KEYS:
                raise ConfigError(k, d[k], f"unknown key of a batch (known: {', '.join(BATCH_KEYS)})")
        base, case_dir = _base(d.get("base"), base_dir)
        grid = d.get("grid", {})
        if not isinstance(grid, Mapping):
            raise ConfigError("grid", grid, "must be a table of field path = list of values")
        axes: List[Tuple[str, List[Any]]] = []
        for path, values in grid.items():
            _parse_path(path)
            if not isinstance(values, list) or not values:
                raise ConfigError(f"grid.{path}", values, "must be a non-empty list of values")
            axes.append((path, values))
        entries = d.get("runs", [{}])
        if not isinstance(entries, list) or not all(isinstance(e, Mapping) for e in entries) or not entries:
            raise ConfigError("runs", entries, "must be a non-empty list of tables ([[runs]])")
        samples = _samples(d.get("samples"))
        store = _store_options(d.get("store"))
        content = _base_content(base, case_dir)
        runs: List[BatchRun] = []
        seen = set()
        columns: List[str] = []
        for i, entry in enumerate(entries):
            entry = dict(entry)
            name = entry.pop("label", "")
            if not isinstance(name, str):
                raise ConfigError(f"runs[{i}].label", name, "must be a string")
            for path in entry:
                _parse_path(path)
                if path in grid:
                    raise ConfigError(f"runs[{i}].{path}", entry[path], "is also a grid axis: give it in one place")
            for point in itertools.product(*(values for _, values in axes)):
                overrides = {**entry, **{p: v for (p, _), v in zip(axes, point)}}
                columns += [p for p in overrides if p not in columns]
                key = case_key(base, case_dir, overrides, content)
                for sample in samples:
                    rid = run_id(key, sample, store)
                    if rid in seen:  # the same run listed twice: run it once
                        continue
                    seen.add(rid)
                    shown = {p: v for p, v in overrides.items() if p not in entry} if name else overrides
                    runs.append(BatchRun(rid, _label(shown, sample, name), overrides, sample, key, len(runs)))
        name = d.get("name", "batch")
        return cls(base, case_dir, runs, columns, name=str(name), source=source, store=store)

    def simulation(self, run: BatchRun) -> Simulation:
        """The run's case: the base with its overrides, validated (ConfigError naming the
        dotted field of a bad override). Built once per case (its samples share it)."""
        sim = self._sims.get(run.case_key)
        if sim is None:
            sim = from_spec(apply_overrides(self.base, run.overrides), base_dir=self.base_dir)
            self._sims[run.case_key] = sim
        return sim

    def check(self) -> Tuple[List[Tuple[BatchRun, ConfigError]], int]:
        """Validate every case of the batch in the core without running it, prepared as the
        batch will run it (streamed: :func:`vbikit.batch_runner.prepare_for_store`):
        ``([(first run of a bad case, its ConfigError), ...], total steps of the valid
        runs)``. A batch checked before the night finds its bad overrides before the night."""
        from .batch_runner import prepare_for_store

        def steps_of(sim) -> int:
            return prepare_for_store(sim).n_steps
        bad: List[Tuple[BatchRun, ConfigError]] = []
        steps = 0
        per_case: Dict[str, Optional[int]] = {}
        for run in self.runs:
            if run.case_key not in per_case:
                try:
                    per_case[run.case_key] = steps_of(self.simulation(run))
                except ConfigError as err:
                    per_case[run.case_key] = None
                    bad.append((run, err))
                self.forget(run)
            if per_case[run.case_key] is not None:
                steps += per_case[run.case_key]
        return bad, steps

    def forget(self, run: BatchRun) -> None:
        """Drop the cached Simulation of ``run``'s case (all its runs are done)."""
        self._sims.pop(run.case_key, None)

    def describe(self) -> Dict[str, Any]:
        """The JSON-ready plan (``plan.json`` of a batch's output directory)."""
        return {"name": self.name, "source": self.source, "columns": self.columns,
                "runs": [r.describe() for r in self.runs]}


def _base(b: Any, batch_dir: Optional[str]) -> Tuple[Dict[str, Any], Optional[str]]:
    if b is None:
        raise ConfigError("base", None, "a batch needs a [base] case (inline, or case = \"file.toml\")")
    if not isinstance(b, Mapping):
        raise ConfigError("base", b, "must be a table (the case inline, or case = \"file.toml\")")
    if "case" not in b:
        return dict(b), batch_dir
    if len(b) != 1:
        extra = [k for k in b if k != "case"]
        raise ConfigError(f"base.{extra[0]}", b[extra[0]], "give either base.case or the case inline, not both "
                          "(put changes in [grid] or [[runs]])")
    file = b["case"]
    if not isinstance(file, str):
        raise ConfigError("base.case", file, "must be the path of a case TOML file")
    path = file if os.path.isabs(file) or batch_dir is None else os.path.join(batch_dir, file)
    data = read_toml(path, "case file", field="base.case", value=file)
    return data, os.path.dirname(os.path.abspath(path))


def _base_content(base: Dict[str, Any], base_dir: Optional[str]) -> Any:
    """The base case's canonical content (for the ids of invalid cases): its JSON for the
    core, or the raw dict when the base alone is not a valid case."""
    try:
        return to_spec(from_spec(base, base_dir=base_dir))
    except (ConfigError, TypeError, ValueError):
        return {"raw": base}


def _samples(s: Any) -> List[Optional[int]]:
    if s is None:
        return [None]
    if isinstance(s, list):
        vals = s
    elif isinstance(s, Mapping):
        for k in s:
            if k not in ("start", "stop"):
                raise ConfigError(f"samples.{k}", s[k], "unknown key (samples = {start = 0, stop = n})")
        start, stop = s.get("start", 0), s.get("stop")
        for k, v in (("start", start), ("stop", stop)):
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ConfigError(f"samples.{k}", v, "must be a non-negative int")
        if stop <= start:
            raise ConfigError("samples.stop", stop, f"must be > samples.start ({start})")
        vals = list(range(start, stop))
    else:
        raise ConfigError("samples", s, "must be {start = 0, stop = n} or a list of sample indices")
    for i, v in enumerate(vals):
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            raise ConfigError(f"samples[{i}]", v, "must be a non-negative int")
    return list(dict.fromkeys(vals))


def is_batch_file(path: Any) -> bool:
    """True for a TOML file with a ``[base]`` table (a batch, not a case: cases have no such key)."""
    if not isinstance(path, (str, os.PathLike)):
        return False
    p = os.fspath(path)
    if not p.endswith(".toml") or not os.path.isfile(p):
        return False
    try:
        with open(p, "rb") as f:
            return "base" in tomllib.load(f)
    except (OSError, ValueError):
        return False


def load_batch(path: PathLike) -> BatchPlan:
    """Read a batch TOML (see the module doc) into a :class:`BatchPlan`."""
    path = os.fspath(path)
    data = read_toml(path, "batch file")
    d = os.path.dirname(os.path.abspath(path))
    return BatchPlan.from_dict(data, base_dir=d, source=os.path.basename(path))


# The parameter sweep (vbikit.sweep) shares these rules: its grid keys are the same dotted
# paths, its case files' samples the same {start, stop} tables.
parse_path = _parse_path
parse_samples = _samples
