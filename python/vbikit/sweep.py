"""Parameter studies: :func:`sweep` runs a case over a grid of parameters in parallel and
returns an ``xarray.Dataset``.

::

    ds = vb.sweep(sim, {"vehicles[0].speed": [10.0, 15.0, 20.0], "gj_ei_ratio": [0.002, 0.01]},
                  quantities=("ensemble_daf", "peak_midspan_displacement"), samples=20)
    ds["ensemble_daf"].sel(gj_ei_ratio=0.01)

Each grid axis is a dotted field path of the case or a named derived parameter
(:mod:`vbikit.sweep_params`: ``span``, ``gj_ei_ratio``, ``vehicle_mass``, your own
``Derived``). Grid points are the cartesian product of the axes; each point is the base case
with its overrides applied by :func:`vbikit.batch_plan.apply_overrides` (the batch's own
override logic) and validated by the core's rules (``validate``: every check of a run,
without stepping), every point before any computation, so a bad value is refused as a
ConfigError naming its field and the point.

Dataset: one dimension per axis (named as given: the dotted path or the derived name, with
``units`` and ``path`` attributes), plus ``sample`` with ``samples`` (realisations of every
random profile, as ``Model.run(sample=k)``). A per-run quantity is a variable over the axes
(and ``sample``); with samples also ``NAME_mean`` and ``NAME_std`` (sample standard
deviation, divisor n - 1) over the samples. An ensemble quantity (``ensemble_daf`` ...)
is one value per grid point from the core's statistics of the samples. Each variable has
``units`` and ``description`` attributes; the dataset's ``case`` attribute is the base case
as the core's JSON.

Parallelism: grid points go to ``workers`` threads (default: one per core; the core
releases the GIL while it steps), each point's samples run on one prepared model. With
fewer points than workers, the points run one after another and the core spreads the
samples over the threads instead. Every run is computed alone, so the numbers do not depend
on ``workers`` and equal the individual runs bit for bit.

Cost: asking for per-run and ensemble quantities together runs each point's samples twice
(``Model.run_many`` for the per-run values, ``Model.statistics`` for the ensemble, so the
ensemble numbers are the core's own); ask for one kind to halve it.

Resuming: by default the Dataset is built in memory and a killed sweep loses everything.
With ``out=DIR`` every grid point's values are written to ``DIR`` as soon as the point is
done (atomically: :mod:`vbikit.sweep_store`), and a rerun with the same ``out`` reads the
finished points instead of computing them again; the Dataset is the same, bit for bit, as an
uninterrupted sweep's. A directory holding another sweep is refused.
"""

from __future__ import annotations

import itertools
import json
import os
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from .batch_plan import apply_overrides, parse_path, parse_samples
from .errors import ConfigError
from .simulation import Simulation
from .spec import from_spec, to_json, to_spec
from .sweep_params import DERIVED, QUANTITIES, Derived, Quantity, parameter_units

__all__ = ["sweep", "sweep_points", "DEFAULT_QUANTITIES"]

DEFAULT_QUANTITIES = ("midspan_daf", "peak_midspan_displacement")

Key = Union[str, Derived]


def _key_name(key: Key) -> str:
    return key.name if isinstance(key, Derived) else key


def _axes(grid: Any) -> List[Tuple[Key, List[Any]]]:
    if not isinstance(grid, Mapping) or not grid:
        raise ConfigError("grid", grid, "must be a non-empty mapping of parameter -> list of values")
    axes: List[Tuple[Key, List[Any]]] = []
    names = set()
    for key, values in grid.items():
        if isinstance(key, Derived):
            name = key.name
        elif isinstance(key, str) and key in DERIVED:
            key, name = DERIVED[key], key
        else:
            parse_path(key)  # refuses what is not a dotted path, naming it
            name = key
        if name in names or name == "sample":
            raise ConfigError(f"grid.{name}", values, "names an axis twice (or is 'sample', the samples' axis)")
        names.add(name)
        if isinstance(values, np.ndarray):
            values = values.tolist()
        if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) or len(values) == 0:
            raise ConfigError(f"grid.{name}", values, "must be a non-empty list of values")
        values = [v.item() if isinstance(v, np.generic) else v for v in values]
        if len(set(map(_hashable, values))) != len(values):
            raise ConfigError(f"grid.{name}", values, "repeats a value (each value is one coordinate)")
        axes.append((key, list(values)))
    return axes


def _hashable(v: Any) -> Any:
    return json.dumps(v, sort_keys=True, default=str)


def _quantities(quantities: Any, samples: Optional[List[int]]) -> List[Quantity]:
    if isinstance(quantities, (str, Quantity)):
        quantities = (quantities,)
    try:
        qs = list(quantities)
    except TypeError:
        raise ConfigError("quantities", quantities, "must be a list of quantity names") from None
    if not qs:
        raise ConfigError("quantities", qs, "must name at least one quantity")
    out: List[Quantity] = []
    for i, q in enumerate(qs):
        if isinstance(q, str):
            if q not in QUANTITIES:
                raise ConfigError(f"quantities[{i}]", q, f"unknown quantity (known: {', '.join(QUANTITIES)})")
            q = QUANTITIES[q]
        elif not isinstance(q, Quantity):
            raise ConfigError(f"quantities[{i}]", q, "must be a quantity name or a vbikit.sweep_params.Quantity")
        if not q.per_run and samples is None:
            raise ConfigError(f"quantities[{i}]", q.name, "is a statistic over Monte Carlo samples: give samples")
        if q.name in (o.name for o in out):
            raise ConfigError(f"quantities[{i}]", q.name, "is listed twice")
        out.append(q)
    return out


def _samples(samples: Any) -> Optional[List[int]]:
    if samples is None:
        return None
    if isinstance(samples, (int, np.integer)) and not isinstance(samples, bool):
        if samples < 1:
            raise ConfigError("samples", samples, "must be >= 1 (or a list of sample indices, or None)")
        return list(range(int(samples)))
    if isinstance(samples, Mapping):  # the case file's {start = 0, stop = n}
        return [int(k) for k in parse_samples(dict(samples))]
    try:
        ks = list(samples)
    except TypeError:
        raise ConfigError("samples", samples, "must be an int n (samples 0..n-1), a list of sample indices or None") from None
    if not ks:
        raise ConfigError("samples", ks, "must hold at least one sample")
    for i, k in enumerate(ks):
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 0:
            raise ConfigError(f"samples[{i}]", k, "must be a non-negative int")
    if len(set(ks)) != len(ks):
        raise ConfigError("samples", ks, "repeats a sample")
    return [int(k) for k in ks]


def _is_random(sim: Simulation) -> bool:
    # Every random profile has a `sample` field (its realisation); a sweep over samples of a
    # case without one would repeat one run.
    def random(p) -> bool:
        return hasattr(p, "sample") or any(random(getattr(p, f)) for f in ("profile",) if hasattr(p, f))
    runs_profiles = [getattr(r, "wheel_profiles", None) or () for r in sim.vehicles]
    return any(random(p) for p in sim.profiles) or any(random(p) for ps in runs_profiles for p in ps)


def sweep_points(sim: Simulation, grid: Mapping[Key, Sequence[Any]]):
    """``(axes, points)``: the axes ``[(name, values, key)]`` and, in grid order (the last axis
    varying fastest), each point's ``(index tuple, overrides, Simulation)``, every one
    validated in the core (a ConfigError naming the field of the first bad point)."""
    if not isinstance(sim, Simulation):
        raise ConfigError("simulation", sim, "must be a vbikit.Simulation")
    axes = _axes(grid)
    base = to_spec(sim)
    points = []
    for idx in itertools.product(*(range(len(v)) for _, v in axes)):
        overrides: Dict[str, Any] = {}
        owner: Dict[str, str] = {}  # which axis set each path: two axes must not set one field
        for (key, values), i in zip(axes, idx):
            if isinstance(key, Derived):
                try:
                    these = dict(key.overrides(values[i], base))
                except ConfigError:
                    raise
                except Exception as err:  # a user's Derived failing: name the parameter
                    raise ConfigError(key.name, values[i], f"derived parameter failed: {type(err).__name__}: {err}") from None
            else:
                these = {key: values[i]}
            for path, v in these.items():
                other = next((o for p, o in owner.items() if _overlap(p, path)), None)
                if other is not None:
                    raise ConfigError(f"grid.{_key_name(key)}", values[i], f"sets {path}, which axis {other} sets too")
                owner[path] = _key_name(key)
                overrides[path] = v
        point_sim = _point(base, overrides, axes, idx)
        points.append((idx, overrides, point_sim))
    return [(_key_name(k), v, k) for k, v in axes], points


def _overlap(a: str, b: str) -> bool:
    """Whether dotted paths ``a`` and ``b`` set the same field or one holds the other."""
    ka, kb = parse_path(a), parse_path(b)
    n = min(len(ka), len(kb))
    return ka[:n] == kb[:n]


def _point(base: Dict[str, Any], overrides: Dict[str, Any], axes, idx) -> Simulation:
    # from_spec coerces types; the rules are the core's: validate (every check and
    # preparation step of a run, without stepping) refuses here what the run would.
    from .validation import validate
    try:
        sim = from_spec(apply_overrides(base, overrides))
        validate(sim)
        return sim
    except ConfigError as err:
        where = ", ".join(f"{_key_name(k)} = {v[i]!r}" for (k, v), i in zip(axes, idx))
        raise ConfigError(err.field, err.value, f"{err.rule} (sweep point {where})") from None


def _midspan(sim: Simulation) -> int:
    """The output column nearest L/2 (Result's rule, for the statistics' arrays)."""
    pos = sim.outputs.positions
    x = np.asarray([sim.bridge.length / 2] if pos is None else pos, dtype=float)
    return int(np.argmin(np.abs(x - sim.bridge.length / 2)))


def _run_point(sim: Simulation, per_run: List[Quantity], ensemble: List[Quantity],
               samples: Optional[List[int]], threads: int) -> Tuple[np.ndarray, np.ndarray]:
    """Values of one grid point: per-run quantities ``(n_q, n_samples or 1)`` and ensemble
    quantities ``(n_e,)``."""
    from .solve import prepare
    model = prepare(sim)
    if samples is None:
        results = [model.run()] if per_run else []
    else:
        results = model.run_many(samples, threads=threads) if per_run else []
    runs = np.array([[q.fn(r) for r in results] for q in per_run], dtype=float).reshape(len(per_run), len(results))
    ens = np.full(len(ensemble), np.nan)
    if ensemble:
        st = model.statistics(samples, threads=threads)
        col = _midspan(sim)
        ens = np.array([q.fn(st, col) for q in ensemble], dtype=float)
    return runs, ens


def sweep(sim: Simulation, grid: Mapping[Key, Sequence[Any]], quantities: Sequence[Union[str, Quantity]] = DEFAULT_QUANTITIES,
          samples: Any = None, workers: Optional[int] = None, progress: Any = None, out: Any = None):
    """Run ``sim`` at every point of ``grid`` and return an ``xarray.Dataset`` of
    ``quantities`` (see the module doc).

    grid: ``{axis: [values]}``, axis a dotted field path (``"vehicles[0].speed"``), a derived
        parameter's name (``"span"``, ``"gj_ei_ratio"``, ``"vehicle_mass"``) or a ``Derived``.
    quantities: names from :data:`vbikit.sweep_params.QUANTITIES` (or ``Quantity`` objects).
    samples: None (each point run once, its profiles as configured), an int n (realisations
        0..n-1) or a list of sample indices.
    workers: threads (default: one per core).
    progress: a callable ``progress(done, total)`` called after each grid point, or None.
    out: None (in memory), or a directory where each finished grid point is written and from
        which a rerun resumes (see the module doc and :mod:`vbikit.sweep_store`).
    """
    try:
        import xarray as xr
    except ImportError:
        raise ImportError("vbikit.sweep returns an xarray.Dataset: pip install 'vbikit[xarray]'") from None
    ks = _samples(samples)
    qs = _quantities(quantities, ks)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1):
        raise ConfigError("workers", workers, "must be a positive int or None (one per core)")
    axes, points = sweep_points(sim, grid)
    if ks is not None and not _is_random(points[0][2]):
        raise ConfigError("samples", samples, "the case has no random profile: every sample would be the same run "
                          "(add a random profile such as DeckRoughness, or give samples = None)")
    workers = int(workers or os.cpu_count() or 1)
    per_run = [q for q in qs if q.per_run]
    ensemble = [q for q in qs if not q.per_run]
    shape = tuple(len(v) for _, v, _ in axes)
    n_s = 1 if ks is None else len(ks)
    run_vals = np.full(shape + (len(per_run), n_s), np.nan)
    ens_vals = np.full(shape + (len(ensemble),), np.nan)
    store = None
    if out is not None:
        # Every point is validated (sweep_points) before the directory is touched.
        from .sweep_store import PointStore, point_id
        store = PointStore(out, {"case": to_json(sim), "axes": [name for name, _, _ in axes],
                                 "quantities": [q.name for q in qs], "samples": ks})
        coords = {p[0]: [(name, values[i]) for (name, values, _), i in zip(axes, p[0])] for p in points}
        ids = {idx: point_id(c) for idx, c in coords.items()}
    # Many points: one point per thread, its samples in series; few points: the core spreads
    # a point's samples over the threads. Either way each run is computed alone.
    outer = workers if len(points) >= workers else 1
    inner = 1 if outer > 1 else workers
    done = 0
    if store is not None:
        todo = []
        for p in points:
            found = store.load(ids[p[0]], coords[p[0]], (len(per_run), n_s if per_run else 0), len(ensemble))
            if found is None:
                todo.append(p)
                continue
            if per_run:
                run_vals[p[0]] = found[0]
            ens_vals[p[0]] = found[1]
            done += 1
            if callable(progress):
                progress(done, len(points))
        outer = outer if len(todo) >= outer else 1
        inner = 1 if outer > 1 else workers
    else:
        todo = points

    def one(p):
        values = _run_point(p[2], per_run, ensemble, ks, inner)
        if store is not None:
            # In the worker: a point is kept as soon as it is done, whatever the order.
            store.save(ids[p[0]], p[0], coords[p[0]], *values)
        return p[0], values

    if outer == 1:
        outcomes = map(one, todo)
        pool = None
    else:
        pool = ThreadPoolExecutor(max_workers=outer, thread_name_prefix="vbikit-sweep")
        outcomes = pool.map(one, todo)
    try:
        for idx, (runs, ens) in outcomes:
            if per_run:
                run_vals[idx] = runs
            ens_vals[idx] = ens
            done += 1
            if callable(progress):
                progress(done, len(points))
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)

    dims = [name for name, _, _ in axes]
    coords: Dict[str, Any] = {}
    for name, values, key in axes:
        path = f"derived: {key.doc}" if isinstance(key, Derived) else key
        coords[name] = xr.Variable((name,), _coord(values), attrs={"units": parameter_units(key), "path": path})
    data: Dict[str, Any] = {}
    for j, q in enumerate(per_run):
        attrs = {"units": q.units, "description": q.doc}
        if ks is None:
            data[q.name] = (dims, run_vals[..., j, 0], attrs)
        else:
            v = run_vals[..., j, :]
            data[q.name] = (dims + ["sample"], v, attrs)
            data[f"{q.name}_mean"] = (dims, v.mean(axis=-1), {**attrs, "description": f"mean over the samples of {q.name}"})
            std = v.std(axis=-1, ddof=1) if n_s > 1 else np.full(shape, np.nan)
            data[f"{q.name}_std"] = (dims, std, {**attrs, "description": f"standard deviation (n - 1) over the samples of {q.name}"})
    for j, q in enumerate(ensemble):
        data[q.name] = (dims, ens_vals[..., j], {"units": q.units, "description": q.doc})
    if ks is not None:
        coords["sample"] = xr.Variable(("sample",), np.asarray(ks, dtype=np.int64), attrs={"units": "1"})
    ds = xr.Dataset(data, coords=coords)
    ds.attrs["case"] = to_json(sim)
    ds.attrs["quantities"] = ",".join(q.name for q in qs)
    ds.attrs["n_samples"] = n_s if ks is not None else 0
    ds.attrs["n_points"] = len(points)
    return ds


def _coord(values: List[Any]) -> np.ndarray:
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return np.asarray(values, dtype=float if any(isinstance(v, float) for v in values) else np.int64)
    if all(isinstance(v, str) for v in values):
        return np.asarray(values, dtype=str)
    # Tables or lists as values: their JSON as the label.
    return np.asarray([json.dumps(v, sort_keys=True) for v in values], dtype=str)
