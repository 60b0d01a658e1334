"""Result objects from a synthetic core answer: npz round trip, CSV columns and values,
convenience properties, plot and xarray export. No compiled core needed."""

import builtins
import io

import numpy as np
import pytest

import vbikit as vb
from vbikit.results import Result


def synthetic(n_t=51, all_nodes=True):
    """A dict shaped like ``_core.simulate``'s answer: two wheels of a half car, three output
    positions on a 100 m deck."""
    t = np.linspace(0.0, 5.0, n_t)
    rng = np.random.default_rng(1)
    n_w, n_p = 2, 3
    w_mid = -1e-3 * np.sin(np.pi * t / 5.0)
    disp = np.column_stack([0.7 * w_mid, w_mid, 0.7 * w_mid])
    static = 0.95 * disp
    nodal_t = t[::5] if all_nodes else np.zeros(0)
    node_x = np.linspace(0.0, 100.0, 21)
    return {
        "time": t,
        "vehicles": [{"name": "half_car", "dof_names": ["bounce", "pitch", "front_axle", "rear_axle"],
                      "displacement": rng.normal(size=(n_t, 4)), "velocity": rng.normal(size=(n_t, 4)),
                      "acceleration": rng.normal(size=(n_t, 4))}],
        "wheel_vehicle": [0, 0],
        "static_wheel_load": [49050.0, 49050.0],
        "contact_force": 49050.0 + 1e3 * rng.normal(size=(n_t, n_w)),
        "wheel_position": np.column_stack([10.0 * t, 10.0 * t - 3.5]),
        "road_input": np.zeros((n_t, n_w)),
        "deflection_under_wheel": rng.normal(size=(n_t, n_w)) * 1e-4,
        "contact_lost": [False, True],
        "first_loss_time": [np.nan, 2.5],
        "output_positions": [25.0, 49.0, 75.0],
        "displacement": disp,
        "velocity": np.gradient(disp, t, axis=0),
        "acceleration": rng.normal(size=(n_t, n_p)),
        "bending_moment": -disp * 1e9,
        "static_displacement": static,
        "static_bending_moment": -static * 1e9,
        "node_x": node_x,
        "nodal_time": nodal_t,
        "nodal_displacement": rng.normal(size=(nodal_t.size, node_x.size)),
        "nodal_velocity": rng.normal(size=(nodal_t.size, node_x.size)),
        "nodal_acceleration": rng.normal(size=(nodal_t.size, node_x.size)),
        "daf_displacement": np.max(np.abs(disp), axis=0) / np.max(np.abs(static), axis=0),
        "daf_bending_moment": [1.05, 1.05, 1.05],
        "energy": rng.normal(size=(n_t, 7)),
        "energy_terms": ["bridge_kinetic", "bridge_strain", "vehicle_kinetic", "suspension_strain",
                         "tyre_strain", "gravity_potential", "contact_work"],
        "n_steps": n_t - 1,
    }


def assert_same(a: Result, b: Result):
    for name in ("time", "contact_force", "wheel_position", "road_input", "deflection_under_wheel",
                 "displacement", "velocity", "acceleration", "bending_moment", "static_displacement",
                 "static_bending_moment", "output_positions", "static_wheel_load", "contact_lost",
                 "first_loss_time", "wheel_vehicle", "daf_displacement", "daf_bending_moment", "node_x",
                 "nodal_time", "nodal_displacement", "nodal_velocity", "nodal_acceleration", "energy"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape, name
        np.testing.assert_array_equal(x, y, err_msg=name)
    assert (a.energy_terms, a.n_steps) == (b.energy_terms, b.n_steps)
    assert len(a.vehicles) == len(b.vehicles)
    for u, v in zip(a.vehicles, b.vehicles):
        assert (u.name, u.dof_names) == (v.name, v.dof_names)
        for k in ("displacement", "velocity", "acceleration"):
            np.testing.assert_array_equal(getattr(u, k), getattr(v, k))
    assert a.deck_length == b.deck_length or (np.isnan(a.deck_length) and np.isnan(b.deck_length))


def test_from_dict_shapes_and_conventions():
    d = synthetic()
    r = Result.from_dict(d, deck_length=100.0)
    assert r.contact_force.shape == (51, 2) and r.displacement.shape == (51, 3)
    assert r.contact_lost.dtype == bool and r.wheel_vehicle.dtype.kind == "i"
    assert r.vehicles[0].dof("pitch").shape == (51,)
    assert r.n_steps == 50 and r.energy.shape == (51, 7)
    assert Result.from_dict(dict(d, future_field=[1, 2])).extra == {"future_field": [1, 2]}
    # flat row-major lists (as a binding may hand them over) are reshaped per time row
    flat = dict(d, contact_force=np.asarray(d["contact_force"]).ravel().tolist())
    np.testing.assert_array_equal(Result.from_dict(flat).contact_force, d["contact_force"])


def test_midspan_is_the_column_nearest_half_the_deck():
    d = synthetic()
    r = Result.from_dict(d, deck_length=100.0)
    np.testing.assert_array_equal(r.midspan_displacement, d["displacement"][:, 1])
    np.testing.assert_array_equal(r.midspan_static_displacement, d["static_displacement"][:, 1])
    assert r.midspan_daf == pytest.approx(1 / 0.95)
    # without a deck length it is taken from the node coordinates
    assert Result.from_dict(d).deck_length == 100.0


def test_peak_contact_force_and_summary():
    d = synthetic()
    r = Result.from_dict(d, deck_length=100.0)
    np.testing.assert_array_equal(r.peak_contact_force, np.max(d["contact_force"], axis=0))
    text = r.summary()
    assert "wheel 1" in text and "CONTACT LOST at t = 2.5 s" in text and "DAF" in text
    assert "x = 49 m" in text


def test_npz_round_trip(tmp_path):
    r = Result.from_dict(synthetic(), deck_length=100.0)
    r.to_npz(tmp_path / "r.npz")
    assert_same(Result.from_npz(tmp_path / "r.npz"), r)
    buf = io.BytesIO()
    r.to_npz(buf)
    buf.seek(0)
    assert_same(Result.from_npz(buf), r)


def test_npz_round_trip_without_bridge_or_nodes(tmp_path):
    d = synthetic(all_nodes=False)
    for k in ("output_positions", "displacement", "velocity", "acceleration", "bending_moment",
              "static_displacement", "static_bending_moment", "node_x", "daf_displacement", "daf_bending_moment"):
        d[k] = []
    r = Result.from_dict(d)
    assert np.isnan(r.deck_length) and r.displacement.shape == (51, 0)
    r.to_npz(tmp_path / "r.npz")
    assert_same(Result.from_npz(tmp_path / "r.npz"), r)
    with pytest.raises(ValueError):
        _ = r.midspan_displacement


def test_csv_header_and_values(tmp_path):
    d = synthetic()
    r = Result.from_dict(d, deck_length=100.0)
    path = tmp_path / "r.csv"
    r.to_csv(path)
    header = path.read_text().splitlines()[0].split(",")
    assert header[0] == "time [s]"
    assert header[1:3] == ["contact_force_w0 [N]", "contact_force_w1 [N]"]
    assert "wheel_position_w1 [m]" in header and "deflection_under_wheel_w0 [m]" in header
    assert "displacement_x49m [m]" in header and "acceleration_x25m [m/s^2]" in header
    assert "bending_moment_x75m [N m]" in header and "static_displacement_x49m [m]" in header
    assert "vehicle0.pitch_displacement [rad]" in header and "vehicle0.bounce_acceleration [m/s^2]" in header
    assert header[-1] == "energy.contact_work [J]"
    assert len(header) == 1 + 4 * 2 + 6 * 3 + 3 * 4 + 7
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    assert table.shape == (51, len(header))
    col = {h: table[:, i] for i, h in enumerate(header)}
    np.testing.assert_allclose(col["time [s]"], d["time"], rtol=1e-9)
    np.testing.assert_allclose(col["contact_force_w1 [N]"], d["contact_force"][:, 1], rtol=1e-9)
    np.testing.assert_allclose(col["displacement_x49m [m]"], d["displacement"][:, 1], rtol=1e-9)
    np.testing.assert_allclose(col["vehicle0.rear_axle_velocity [m/s]"], d["vehicles"][0]["velocity"][:, 3], rtol=1e-9)
    np.testing.assert_allclose(col["energy.tyre_strain [J]"], d["energy"][:, 4], rtol=1e-9)


def test_plot_writes_a_png(tmp_path):
    r = Result.from_dict(synthetic(), deck_length=100.0)
    fig = r.plot(tmp_path / "r.png")
    assert (tmp_path / "r.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(fig.axes) == 3              # the synthetic road is smooth: no empty profile panel
    d = synthetic()
    d["road_input"] = d["road_input"] + 1e-3
    assert len(Result.from_dict(d, deck_length=100.0).plot().axes) == 4


def test_to_xarray_or_clear_import_error(monkeypatch):
    r = Result.from_dict(synthetic(), deck_length=100.0)
    try:
        import xarray  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pip install xarray"):
            r.to_xarray()
        return
    ds = r.to_xarray()
    np.testing.assert_array_equal(ds["contact_force"].values, r.contact_force)
    assert list(ds["vehicle0_dof"].values) == r.vehicles[0].dof_names
    real_import = builtins.__import__

    def no_xarray(name, *args, **kw):
        if name == "xarray":
            raise ImportError("no xarray")
        return real_import(name, *args, **kw)

    monkeypatch.setattr(builtins, "__import__", no_xarray)
    with pytest.raises(ImportError, match="pip install xarray"):
        r.to_xarray()


def test_importing_vbikit_does_not_need_the_core():
    assert "simulate" in vb.__all__ and callable(vb.simulate)
    assert all(hasattr(vb, name) for name in vb.__all__)
