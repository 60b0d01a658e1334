"""vb.sweep and `vbikit sweep`: a sweep equals the individual runs bit for bit, does not depend
on the number of workers, writes its Dataset and figure, and refuses a bad study naming the
field before it computes anything."""

import dataclasses
import os

import numpy as np
import pytest

import vbikit as vb
from vbikit.cli import main
from vbikit.sweep_params import Derived

xr = pytest.importorskip("xarray")

EXAMPLES = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "examples", "studies")


def case(rough=True, gj=1.695e10, e=1.0, n_modes=2, L=20.0):
    """A short version of the bending-torsion study case (coarse mesh and step)."""
    beam = vb.Beam.uniform([L], 10, 3.7e10, 11150.0, damping=vb.Rayleigh((1, 2), (0.02, 0.02)),
                           torsional_stiffness=gj, polar_mass_per_length=68721.2)
    truck = dataclasses.replace(vb.FlexibleTruck.builtin("tata_3516c"), n_modes=n_modes)
    profiles = [vb.DeckRoughness(length=L + 40.0, x_start=-20.0, s_omega0=16e-6, seed=3)] if rough else []
    return vb.Simulation(vb.Bridge(beam, vb.Modal(3, torsion_modes=2)),
                         [vb.VehicleRun(truck, speed=16.0, lateral_position=e, approach_length=12.0)],
                         profiles=profiles, time_step=4e-3, outputs=vb.Outputs(positions=[L / 2], lateral_positions=[e]))


def test_sweep_equals_the_individual_runs_bit_for_bit():
    sim = case(rough=False)
    grid = {"vehicles[0].speed": [12.0, 20.0], "gj_ei_ratio": [0.002, 0.01], "eccentricity": [0.5, 1.5]}
    ds = vb.sweep(sim, grid, quantities=("midspan_daf", "peak_midspan_displacement", "peak_contact_force"), workers=2)
    assert ds["midspan_daf"].dims == ("vehicles[0].speed", "gj_ei_ratio", "eccentricity")
    assert ds["peak_midspan_displacement"].attrs["units"] == "m" and ds["eccentricity"].attrs["units"] == "m"
    for v in (12.0, 20.0):
        for r in (0.002, 0.01):
            for e in (0.5, 1.5):
                beam = dataclasses.replace(sim.bridge.beam, torsional_stiffness=r * 3.7e10)
                one = dataclasses.replace(sim, bridge=dataclasses.replace(sim.bridge, beam=beam),
                                          vehicles=(dataclasses.replace(sim.vehicles[0], speed=v, lateral_position=e),),
                                          outputs=dataclasses.replace(sim.outputs, lateral_positions=(e,)))
                res = vb.simulate(one)
                at = ds.sel({"vehicles[0].speed": v, "gj_ei_ratio": r, "eccentricity": e})
                assert at["midspan_daf"].item() == res.midspan_daf
                assert at["peak_midspan_displacement"].item() == np.abs(res.midspan_displacement).max()
                assert at["peak_contact_force"].item() == res.peak_contact_force.max()


def test_samples_workers_and_the_ensemble():
    sim = case()
    grid = {"vehicles[0].speed": [12.0, 20.0], "span": [16.0, 24.0]}
    q = ("midspan_daf", "ensemble_daf", "peak_mean_midspan_displacement")
    one = vb.sweep(sim, grid, quantities=q, samples=4, workers=1)
    two = vb.sweep(sim, grid, quantities=q, samples=4, workers=2)
    xr.testing.assert_identical(one, two)
    assert one["midspan_daf"].dims == ("vehicles[0].speed", "span", "sample")
    assert one["midspan_daf_std"].dims == ("vehicles[0].speed", "span")
    # A point by hand: the span derived parameter is node_x, the midspan output and the
    # profile's length; the samples are Model.run_many's, the ensemble Model.statistics'.
    # (node_x scaled, not rebuilt by Beam.uniform: that rounds differently in the last bit,
    # and the modal solve's 1e-8 tolerance then shows in the 8th digit)
    beam = dataclasses.replace(sim.bridge.beam, node_x=sim.bridge.beam.node_x * (24.0 / 20.0))
    by_hand = dataclasses.replace(sim, bridge=dataclasses.replace(sim.bridge, beam=beam),
                                  vehicles=(dataclasses.replace(sim.vehicles[0], speed=20.0),),
                                  profiles=(dataclasses.replace(sim.profiles[0], length=64.0),),
                                  outputs=dataclasses.replace(sim.outputs, positions=(12.0,)))
    model = vb.prepare(by_hand)
    runs = model.run_many(4, threads=1)
    at = one.sel({"vehicles[0].speed": 20.0, "span": 24.0})
    np.testing.assert_array_equal(at["midspan_daf"].values, [r.midspan_daf for r in runs])
    daf = np.array([r.midspan_daf for r in runs])
    assert at["midspan_daf_mean"].item() == pytest.approx(daf.mean(), rel=1e-14)
    assert at["midspan_daf_std"].item() == pytest.approx(daf.std(ddof=1), rel=1e-12)
    st = model.statistics(4, threads=1)
    assert at["ensemble_daf"].item() == pytest.approx(float(st.daf[0]), rel=1e-12)
    assert at["peak_mean_midspan_displacement"].item() == pytest.approx(np.abs(st.mean("displacement")[:, 0]).max(), rel=1e-12)


def test_refusals_name_the_field():
    sim = case()
    cases = [
        (dict(grid={"vehicles[0].sped": [10.0]}), "vehicles[0].sped"),
        (dict(grid={"vehicles[0].speed": [10.0, -1.0]}), "vehicles[0].speed"),
        (dict(grid={"vehicles[3].speed": [10.0]}), "vehicles[3].speed"),
        (dict(grid={"vehicles[0].speed": []}), "grid.vehicles[0].speed"),
        (dict(grid={"vehicles[0].speed": [10.0, 10.0]}), "grid.vehicles[0].speed"),
        (dict(grid={"gj_ei_ratio": [0.0]}), "gj_ei_ratio"),
        (dict(grid={"span": [20.0]}, quantities=("midspan_dafs",)), "quantities[0]"),
        (dict(grid={"span": [20.0]}, quantities=("ensemble_daf",)), "quantities[0]"),
        (dict(grid={"span": [20.0]}, samples=0), "samples"),
        (dict(grid={"span": [20.0]}, workers=0), "workers"),
        (dict(grid={"vehicles[0].vehicle.n_modes": [1.5]}), "vehicles[0].vehicle.n_modes"),
        (dict(grid={"time_step": [4e-3, -1.0]}), "time_step"),
        (dict(grid={"bridge.form.torsion_modes": [2, 0], "vehicles[0].speed": [0.0]}), "vehicles[0].speed"),
        (dict(grid={Derived("bad", "", lambda v, c: 1 / 0): [1.0]}), "bad"),
        (dict(grid={"vehicles[0].lateral_position": [0.5], "eccentricity": [1.0]}), "grid.eccentricity"),
        (dict(grid={"bridge.beam": [{}], "span": [25.0]}), "grid.span"),
    ]
    for kw, field in cases:
        with pytest.raises(vb.ConfigError) as err:
            vb.sweep(sim, **{"quantities": ("midspan_daf",), **kw})
        assert err.value.field == field, (kw, str(err.value))
    with pytest.raises(vb.ConfigError) as err:  # a deck without torsion has no GJ/EI
        plain = dataclasses.replace(sim, bridge=vb.Bridge(vb.Beam.uniform([20.0], 10, 3.7e10, 11150.0), vb.Modal(3)),
                                    outputs=vb.Outputs(positions=[10.0]))
        vb.sweep(plain, {"gj_ei_ratio": [0.01]})
    assert "polar_mass_per_length" in err.value.rule
    with pytest.raises(vb.ConfigError) as err:  # samples of a case with nothing random
        vb.sweep(case(rough=False), {"span": [20.0]}, samples=3)
    assert err.value.field == "samples"
    # A bad point anywhere in the grid is refused before the first run, with the point named.
    calls = []
    with pytest.raises(vb.ConfigError, match=r"sweep point vehicles\[0\]\.speed = -2\.0"):
        vb.sweep(sim, {"vehicles[0].speed": [10.0, -2.0]}, progress=lambda d, n: calls.append(d))
    assert calls == []


def test_cli_writes_the_dataset_and_the_figure(tmp_path, capsys):
    src = open(os.path.join(EXAMPLES, "eccentricity.toml"), encoding="utf-8").read()
    small = src.replace("samples = 20", "samples = 3").replace("eccentricity = [0.5, 1.0, 1.5]", "eccentricity = [0.5, 1.5]")
    small = small.replace("time_step = 2e-3", "time_step = 5e-3")
    path = tmp_path / "ecc.toml"
    path.write_text(small, encoding="utf-8")
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "2"]) == 0
    files = sorted(os.listdir(tmp_path / "out"))
    assert "eccentricity_sweep.png" in files
    data = [f for f in files if f.startswith("eccentricity_sweep.") and not f.endswith(".png")][0]
    if data.endswith(".npz"):
        got = np.load(tmp_path / "out" / data)
        assert got["peak_mean_midspan_displacement"].shape == (2,)
    else:
        ds = xr.open_dataset(tmp_path / "out" / data, engine="zarr" if data.endswith(".zarr") else None)
        assert ds["peak_mean_midspan_displacement"].attrs["units"] == "m"
        np.testing.assert_array_equal(ds["eccentricity"].values, [0.5, 1.5])
        ds.close()
    bad = tmp_path / "bad.toml"
    bad.write_text(small.replace('plot = { x = "eccentricity" }', 'plot = { x = "speed" }'), encoding="utf-8")
    assert main(["sweep", str(bad), "--out", str(tmp_path / "out")]) == 2
    # `vbikit check` validates every grid point in the core; `vbikit run` runs the base case.
    assert main(["check", str(path)]) == 0
    assert "valid sweep (2 grid point(s) over eccentricity" in capsys.readouterr().out
    bad.write_text(small.replace("eccentricity = [0.5, 1.5]", "eccentricity = [0.5, 1.5]\ntime_step = [-1.0]"),
                   encoding="utf-8")
    assert main(["check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "time_step = " in err and "sweep point eccentricity = 0.5, time_step = -1.0" in err
    assert main(["run", str(path), "--out", str(tmp_path / "base"), "--no-plot"]) == 0


def test_every_study_example_loads():
    from vbikit.sweep import sweep_points
    from vbikit.sweep_case import load_sweep_case
    names = sorted(f for f in os.listdir(EXAMPLES) if f.endswith(".toml"))
    assert len(names) >= 6
    for name in names:
        sim, table = load_sweep_case(os.path.join(EXAMPLES, name))
        axes, points = sweep_points(sim, table["grid"])  # every grid point validated
        assert len(points) == int(np.prod([len(v) for _, v, _ in axes]))


def test_npz_when_xarray_has_no_netcdf_or_zarr(tmp_path, monkeypatch):
    import sys

    from vbikit.sweep_case import write_dataset
    ds = vb.sweep(case(rough=False), {"vehicles[0].speed": [12.0, 20.0]}, quantities=("midspan_daf",))

    def no_engine(self, *a, **k):
        raise ValueError("cannot find an engine for netCDF")
    monkeypatch.setattr(xr.Dataset, "to_netcdf", no_engine)
    monkeypatch.setitem(sys.modules, "zarr", None)  # import zarr raises ImportError
    path = write_dataset(ds, str(tmp_path / "s"))
    assert path.endswith(".npz")
    got = np.load(path)
    np.testing.assert_array_equal(got["midspan_daf"], ds["midspan_daf"].values)
    assert str(got["vehicles[0].speed__units"]) == "m/s" and list(got["midspan_daf__dims"]) == ["vehicles[0].speed"]


def test_surface_and_line_figures(tmp_path):
    from vbikit.sweep_case import plot_sweep
    ds = vb.sweep(case(rough=False), {"vehicles[0].speed": [12.0, 20.0], "span": [16.0, 24.0]},
                  quantities=("midspan_daf", "peak_midspan_displacement"))
    for kw in ({"x": "vehicles[0].speed", "y": "span"}, {"x": "span", "hue": "vehicles[0].speed"}, {}):
        path = plot_sweep(ds, str(tmp_path / "f.png"), **kw)
        assert os.path.getsize(path) > 10000
    with pytest.raises(vb.ConfigError) as err:  # an axis of several values left out
        plot_sweep(ds.expand_dims(extra=[1.0, 2.0]), str(tmp_path / "g.png"), x="span", hue="vehicles[0].speed")
    assert err.value.field == "sweep.plot"
