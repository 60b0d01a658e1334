"""The one-pass Result of the core's table (vbikit/result_table.py) against the generic
``Result.__init__`` on the same table: the same attributes in the same order, every array
equal with its dtype and shape, the same fields, dims, units, reductions, extra and vehicles,
on every kind of run (default outputs, the baseline's histories only, reductions only, nodal
histories, energy, several vehicles, a modal bridge, rigid ground, a track with receivers),
and the same exports. The fast path may only skip work, never change what a Result holds."""

import numpy as np
import pytest

import vbikit as vb
from vbikit import _core, result_table
from vbikit.results import Result
from vbikit.spec import to_json

CAR = dict(sprung_mass=9000.0, front_distance=1.75, rear_distance=1.75, front_unsprung_mass=500.0,
           rear_unsprung_mass=500.0, front_suspension_stiffness=4500.0, rear_suspension_stiffness=4500.0,
           front_suspension_damping=2000.0, rear_suspension_damping=2000.0, front_tyre_stiffness=60000.0,
           rear_tyre_stiffness=60000.0, pitch_inertia=9000.0 * 1.75 * 1.75)
KELVIN = {"type": "kelvin_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.0,
          "foundation_stiffness": 5e7, "foundation_damping": 1.2e5}
HALF_SPACE = {"type": "half_space", "shear_modulus": 4.5e7, "poisson_ratio": 0.25, "density": 2000.0,
              "smoothing_time": 0.002}


def _beam(form=None):
    beam = vb.Beam.uniform(20.0, 8, flexural_rigidity=2e9, mass_per_length=2000.0)
    return vb.Bridge(beam, form) if form is not None else vb.Bridge(beam)


def _sims():
    car = vb.HalfCar(**CAR)
    run = [vb.VehicleRun(car, speed=10.0)]
    yield "default", vb.Simulation(_beam(), run, time_step=2e-3, duration=0.3)
    yield "baseline's histories", vb.Simulation(_beam(), run, time_step=2e-3, duration=0.3,
                                                outputs=vb.Outputs(histories=["displacement", "contact_force"], reductions=[]))
    yield "reductions only", vb.Simulation(_beam(), run, time_step=2e-3, duration=0.3, outputs=vb.Outputs(histories=False))
    yield "nodal, energy", vb.Simulation(_beam(), run, time_step=2e-3, duration=0.3,
                                         outputs=vb.Outputs(all_nodes=True, every=3, energy=True))
    yield "two vehicles", vb.Simulation(_beam(), run + [vb.VehicleRun(vb.QuarterCar1Dof(mass=1000.0, stiffness=1e5), speed=8.0,
                                                                      entry_time=0.05)], time_step=2e-3, duration=0.3)
    yield "modal", vb.Simulation(_beam(vb.Modal(4)), run, time_step=2e-3, duration=0.3)
    yield "rigid ground", vb.Simulation(None, run, time_step=2e-3, duration=0.1)
    track = vb.Track(rail=KELVIN, ground=HALF_SPACE, receivers=[(1.0, 8.0)], kernel_duration=0.03,
                     ground_duration=0.04, source_spacing=0.02, receiver_every=2, receiver_components=("x", "y", "z"))
    yield "track", vb.Simulation(None, [vb.VehicleRun(vb.MovingForce(load=1e5), speed=5.0)], time_step=5e-4, duration=0.02,
                                 scheme=vb.CentralDifference(), track=track)


def _eager(raw, deck_length):
    """Result.__init__ on the table as from_dict hands it over (the generic path)."""
    d = dict(raw)
    units, dims = d.pop("_units"), d.pop("_dims")
    fast = Result.from_dict(raw, deck_length=deck_length)
    i = 0
    while f"vehicles[{i}].name" in d:
        key = f"vehicles[{i}]."
        for k in [k for k in d if k.startswith(key) and "." not in k[len(key):]]:
            del d[k]
        i += 1
    del d["time"]
    d.pop("deck_length", None)
    return Result(fast.time, fast.vehicles, deck_length, units=units, dims=dims, **d)


def _same(a, b, where):
    assert type(a) is type(b), where
    if isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b, equal_nan=True), where
    elif isinstance(a, dict):
        assert list(a) == list(b), where
        for k in a:
            _same(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b)):
            _same(x, y, f"{where}[{k}]")
    elif isinstance(a, float) and np.isnan(a):
        assert np.isnan(b), where
    elif isinstance(a, vb.results.VehicleResponse):
        _same(vars(a), vars(b), where)
    else:
        assert a == b, where


@pytest.mark.parametrize("label,sim", list(_sims()), ids=[s[0] for s in _sims()])
def test_the_one_pass_result_equals_the_generic_one(label, sim, tmp_path):
    raw = _core.simulate(to_json(sim), None)
    deck = sim.bridge.length if sim.bridge is not None else float("nan")
    fast, eager = Result.from_dict(raw, deck_length=deck), _eager(raw, deck)
    assert list(vars(fast)) == list(vars(eager))
    for name in vars(eager):
        _same(getattr(fast, name), getattr(eager, name), name)
    assert fast.summary() == eager.summary()
    assert fast.csv_columns() == eager.csv_columns()
    fast.to_npz(tmp_path / "fast.npz")
    eager.to_npz(tmp_path / "eager.npz")
    with np.load(tmp_path / "fast.npz") as f, np.load(tmp_path / "eager.npz") as e:
        assert f.files == e.files
        for k in f.files:
            nan = f[k].dtype.kind == "f"
            assert f[k].dtype == e[k].dtype and np.array_equal(f[k], e[k], equal_nan=nan), k


def test_the_plan_is_cached_and_a_hand_made_dict_takes_the_generic_path():
    sim = next(_sims())[1]
    raw = _core.simulate(to_json(sim), None)
    Result.from_dict(raw, deck_length=20.0)
    n = len(result_table._PLANS)
    Result.from_dict(raw, deck_length=20.0)
    assert len(result_table._PLANS) == n
    # A dict with reductions of its own, or without the core's dims, is read by __init__.
    r = Result.from_dict({"time": [0.0, 0.1], "contact_force": [[1.0], [2.0]], "reductions": {"contact_force.max": [2.0]}})
    assert r.reductions["contact_force.max"].tolist() == [2.0] and r.contact_force.shape == (2, 1)
