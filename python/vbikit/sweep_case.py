"""A parameter study from one TOML case file: ``vbikit sweep CASE.toml [--out DIR]``.

The case file is an ordinary case plus a ``[sweep]`` table::

    [sweep]
    quantities = ["ensemble_daf", "peak_midspan_displacement"]   # vbikit.sweep_params.QUANTITIES
    samples = 20                      # optional: Monte Carlo realisations 0..19 per grid point
                                      #   (or {start = 0, stop = 20}, or a list)
    plot = { x = "vehicles[0].speed", hue = "gj_ei_ratio" }      # optional figure layout
                                      #   (or { x = ..., y = ... }: a surface per quantity)
    [sweep.grid]                      # the axes: dotted field paths (quoted) or derived names
    "vehicles[0].speed" = [10.0, 15.0, 20.0]
    gj_ei_ratio = [0.002, 0.006, 0.01]

Outputs in DIR (default ``vbikit-out``), named after the case (its ``name``, else the file
stem): ``<name>_sweep.points/``, every grid point's values as soon as the point is done (a
rerun of a killed sweep computes only the rest; ``--restart`` discards them), ``<name>_sweep.nc`` (netCDF through xarray's engines; else ``.zarr``; else ``.npz``
with every variable and coordinate, units in ``<name>__units``) and ``<name>_sweep.png``: the
first quantity (its sample mean with a one-standard-deviation band when it has samples)
against ``plot.x`` (default: the first axis), one line per value of ``plot.hue`` (default:
the second axis); every quantity gets its own panel. With ``plot.y`` instead of ``hue``, each
panel is a surface over (x, y), the paper's DAF surfaces (colours, values written in the
cells). Other axes must have one value, or the figure is refused (the data file is still
written).
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np

from .case import read_toml, tomllib
from .errors import ConfigError
from .simulation import Simulation
from .spec import from_spec

__all__ = ["load_sweep_case", "run_sweep_case", "write_dataset", "plot_sweep", "is_sweep_file", "check_sweep_case"]

SWEEP_KEYS = ("grid", "quantities", "samples", "plot", "workers")


def load_sweep_case(path) -> Tuple[Simulation, Dict[str, Any]]:
    """``(simulation, sweep table)`` of a case file with a ``[sweep]`` table."""
    path = os.fspath(path)
    data = read_toml(path)
    table = data.pop("sweep", None)
    if table is None:
        raise ConfigError("sweep", None, "a sweep case needs a [sweep] table (grid, quantities)")
    if not isinstance(table, Mapping):
        raise ConfigError("sweep", table, "must be a table")
    for k in table:
        if k not in SWEEP_KEYS:
            raise ConfigError(f"sweep.{k}", table[k], f"unknown key (known: {', '.join(SWEEP_KEYS)})")
    if "grid" not in table:
        raise ConfigError("sweep.grid", None, "needs the grid: [sweep.grid] with parameter = [values]")
    sim = from_spec(data, base_dir=os.path.dirname(os.path.abspath(path)))
    plot = table.get("plot", {})
    if not isinstance(plot, Mapping):
        raise ConfigError("sweep.plot", plot, "must be a table {x = ..., hue = ...}")
    if "hue" in plot and "y" in plot:
        raise ConfigError("sweep.plot.y", plot["y"], "give hue (lines) or y (a surface), not both")
    for k in plot:
        if k not in ("x", "hue", "y"):
            raise ConfigError(f"sweep.plot.{k}", plot[k], "unknown key (known: x, hue, y)")
        if plot[k] not in table["grid"]:
            raise ConfigError(f"sweep.plot.{k}", plot[k], f"is not an axis of sweep.grid ({', '.join(table['grid'])})")
    return sim, dict(table)


def is_sweep_file(path) -> bool:
    """True for a TOML case file with a ``[sweep]`` table."""
    p = os.fspath(path)
    if not p.endswith(".toml") or not os.path.isfile(p):
        return False
    try:
        with open(p, "rb") as f:
            return isinstance(tomllib.load(f).get("sweep"), Mapping)
    except (OSError, ValueError):
        return False


def check_sweep_case(path) -> str:
    """Validate every grid point of a sweep case through the core (without stepping);
    a ConfigError names the first bad field and its point."""
    from .sweep import sweep_points
    from .validation import validate
    sim, table = load_sweep_case(path)
    axes, points = sweep_points(sim, table["grid"])  # each point validated in the core
    steps = sum(int(validate(point)["n_steps"]) for _, _, point in points)
    samples = table.get("samples")
    extra = "" if samples is None else f", samples = {samples}"
    return (f"{os.fspath(path)}: valid sweep ({len(points)} grid point(s) over {', '.join(a for a, _, _ in axes)}, "
            f"{steps} time steps per sample in all{extra})")


def write_dataset(ds, stem: str) -> str:
    """Write ``ds`` as ``stem.nc`` (netCDF: any engine xarray has), else ``stem.zarr``, else
    ``stem.npz``; returns the path written."""
    nc = stem + ".nc"
    try:
        ds.to_netcdf(nc)
        return nc
    except (ImportError, ValueError):  # no netCDF engine installed (xarray's ValueError names it)
        if os.path.exists(nc):
            os.remove(nc)
    try:
        import zarr  # noqa: F401
        path = stem + ".zarr"
        ds.to_zarr(path, mode="w")
        return path
    except ImportError:
        pass
    path = stem + ".npz"
    arrays = {str(k): np.asarray(v.values) for k, v in {**ds.coords, **ds.data_vars}.items()}
    arrays.update({f"{k}__units": np.asarray(v.attrs.get("units", "")) for k, v in {**ds.coords, **ds.data_vars}.items()})
    arrays.update({f"{k}__dims": np.asarray(list(v.dims), dtype=str) for k, v in ds.data_vars.items()})
    np.savez(path, **arrays)
    return path


def _label(ds, name: str) -> str:
    u = ds[name].attrs.get("units", "")
    return f"{name} [{u}]" if u and u != "1" else name


def plot_sweep(ds, path: str, x: Optional[str] = None, hue: Optional[str] = None, quantities: Optional[List[str]] = None,
               y: Optional[str] = None) -> str:
    """A figure of the sweep (see the module doc); returns ``path``."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    axes = [d for d in ds.dims if d != "sample"]
    x = x or axes[0]
    if hue is None and y is None and len(axes) > 1:
        hue = next(a for a in axes if a != x)
    for a in axes:
        if a not in (x, hue, y) and ds.sizes[a] > 1:
            raise ConfigError("sweep.plot", {"x": x, "hue": hue, "y": y}, f"axis {a} has {ds.sizes[a]} values: "
                              "name it as x, hue or y")
    names = quantities or [q for q in ds.attrs.get("quantities", "").split(",") if q] or list(ds.data_vars)
    fig, panels = plt.subplots(len(names), 1, figsize=(6.4, (4.2 if y else 3.2) * len(names)), squeeze=False)
    for ax, q in zip(panels[:, 0], names):
        if y is not None:
            _surface(fig, ax, ds, q, x, y)
            continue
        mean_name = f"{q}_mean" if f"{q}_mean" in ds else q
        da = ds[mean_name]
        std = ds.get(f"{q}_std")
        hues = [None] if hue is None else list(ds[hue].values)
        for h in hues:
            sel = {} if h is None else {hue: h}
            ys = np.atleast_1d(da.sel(sel).squeeze().values)
            xs = ds[x].values
            line, = ax.plot(xs, ys, marker="o", label=None if h is None else f"{hue} = {h:g}"
                            if isinstance(h, (float, np.floating)) else f"{hue} = {h}")
            if std is not None:
                s = np.atleast_1d(std.sel(sel).squeeze().values)
                ax.fill_between(xs, ys - s, ys + s, color=line.get_color(), alpha=0.2)
        ax.set_xlabel(_label(ds, x))
        ax.set_ylabel(_label(ds, q) + (" (mean +- std)" if std is not None else ""))
        ax.grid(True, alpha=0.3)
        if hue is not None:
            ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _surface(fig, ax, ds, q: str, x: str, y: str) -> None:
    """Quantity ``q`` (its sample mean when it has samples) over the (x, y) grid, cell by cell
    (the grid may be uneven: cells are drawn by index, labelled with the values)."""
    name = f"{q}_mean" if f"{q}_mean" in ds else q
    z = ds[name].squeeze().transpose(y, x).values
    mesh = ax.pcolormesh(np.arange(z.shape[1] + 1) - 0.5, np.arange(z.shape[0] + 1) - 0.5, z, shading="flat", cmap="viridis")
    for (i, j), v in np.ndenumerate(z):
        ax.text(j, i, f"{v:.3g}", ha="center", va="center", fontsize="x-small", color="w")
    ax.set_xticks(range(z.shape[1]), [f"{v:g}" if isinstance(v, (float, np.floating)) else str(v) for v in ds[x].values])
    ax.set_yticks(range(z.shape[0]), [f"{v:g}" if isinstance(v, (float, np.floating)) else str(v) for v in ds[y].values])
    ax.set_xlabel(_label(ds, x))
    ax.set_ylabel(_label(ds, y))
    fig.colorbar(mesh, ax=ax, label=_label(ds, q) + (" (sample mean)" if name != q else ""))


def run_sweep_case(path, out: str = "vbikit-out", workers: Optional[int] = None, plot: bool = True,
                   progress: Any = None, restart: bool = False) -> Tuple[Any, List[str]]:
    """Run the sweep of a case file; ``(dataset, paths written)``. Each finished grid point is
    kept in ``OUT/<name>_sweep.points`` (:mod:`vbikit.sweep_store`), so a rerun after a kill
    computes only the points not yet done; ``restart`` discards those of an earlier run."""
    import shutil

    from .cli import case_name
    from .sweep import sweep
    sim, table = load_sweep_case(path)
    workers = workers if workers is not None else table.get("workers")
    stem = os.path.join(out, f"{case_name(os.fspath(path))}_sweep")
    points = stem + ".points"
    if restart and os.path.isdir(points):
        shutil.rmtree(points)
    ds = sweep(sim, table["grid"], quantities=table.get("quantities", ("midspan_daf", "peak_midspan_displacement")),
               samples=table.get("samples"), workers=workers, progress=progress, out=points)
    os.makedirs(out, exist_ok=True)
    written = [write_dataset(ds, stem)]
    if plot:
        p = table.get("plot", {})
        written.append(plot_sweep(ds, stem + ".png", x=p.get("x"), hue=p.get("hue"), y=p.get("y")))
    return ds, written
