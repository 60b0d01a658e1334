"""Formulas and grids Python asks of the core instead of repeating them: a train's expansion
into vehicle runs, a synthesised profile's sample grid (the one a run interpolates), and the
run fields' schema (unknown or bad fields refused naming them)."""

import inspect
import json
import math

import numpy as np
import pytest

import vbikit as vb
from vbikit import ConfigError, roads, train

pytest.importorskip("vbikit._core")


def _wagon():
    return vb.Wagon.preset("manchester_benchmark")


def test_a_trains_runs_are_the_cores_expansion():
    offsets = [0.0, 24.75, 49.5]
    t = vb.Train([(_wagon(), off) for off in offsets], speed=30.0, entry_time=0.5, direction=-1,
                 approach_length=3.25, lateral_position=0.7, wheel_profiles=(0, 1) * 4)
    runs = t.runs()
    assert len(runs) == 3
    for r, off in zip(runs, offsets):
        # The wagon's front wheel is `offset` behind the train's: its approach is that much longer.
        assert r.approach_length == 3.25 + off
        assert (r.speed, r.entry_time, r.direction, r.lateral_position) == (30.0, 0.5, -1, 0.7)
        assert r.wheel_profiles == (0, 1) * 4
    # Python keeps no copy of the formula.
    src = inspect.getsource(train.Train.runs)
    assert "approach_length +" not in src and "+ off" not in src


def test_a_simulation_of_a_train_runs_the_cores_runs():
    t = vb.Train([(_wagon(), 0.0), (_wagon(), 25.0)], speed=20.0, approach_length=2.0)
    sim = vb.Simulation(bridge=None, vehicles=[t], time_step=1e-3, duration=0.05)
    assert [r.approach_length for r in sim.vehicles] == [2.0, 27.0]


@pytest.mark.parametrize("key,value,field", [
    ("approch_length", 1.0, "approch_length"),
    ("entry_time", "soon", "entry_time"),
    ("direction", 1.5, "direction"),
])
def test_unknown_or_bad_train_fields_are_named(key, value, field):
    from vbikit import _core
    d = vb.Train([(_wagon(), 0.0)], speed=20.0)._core_spec()
    d[key] = value
    for check in (lambda s: _core.check_part("train", s), _core.train_runs):
        with pytest.raises(ConfigError) as e:
            check(json.dumps(d))
        assert e.value.field == field and "cannot be read" in e.value.rule


@pytest.mark.parametrize("key,value", [("directon", 1), ("direction", 1.5), ("approach_length", "far")])
def test_unknown_or_bad_vehicle_run_fields_are_named(key, value):
    from vbikit import _core
    run = {"vehicle": {"type": "moving_force", "load": 1e4}, "speed": {"type": "constant", "value": 10.0}, key: value}
    with pytest.raises(ConfigError) as e:
        _core.validate(json.dumps({"vehicles": [run], "time_step": 0.01, "duration": 1.0}))
    assert e.value.field == f"vehicles[0].{key}"


def _default_grid(length, x_start, n_max):
    """The default grid of the gridded harmonic sum, written out here: 16 points per shortest
    wavelength 1/n_max, the largest spacing length/m (m whole) not above 1/(16 n_max)."""
    m = max(math.ceil(length * 16.0 * n_max), 3)
    dx = length / m
    return x_start + dx * np.arange(int(math.floor(length / dx + 1e-9)) + 1)


def test_samples_are_the_grid_and_values_a_run_uses():
    road = vb.Iso8608(class_="C", length=61.7, x_start=-3.0, n_harmonics=400, seed=5)  # default spacing
    x, r = road.samples()
    np.testing.assert_array_equal(x, _default_grid(61.7, -3.0, 2.83))
    np.testing.assert_array_equal(road.positions(), x)
    # The run's profile at the knots is the samples, to the bit ...
    assert np.array_equal(vb.evaluate_profile(road, x)[0], r)
    # ... and what a run records under a wheel is that profile.
    sim = vb.Simulation(bridge=None, vehicles=[vb.VehicleRun(vb.MovingForce(1e4), 12.0)],
                        profiles=[road], time_step=1e-3, duration=4.0)
    res = vb.simulate(sim)
    xw = np.asarray(res.wheel_position)[:, 0]
    assert np.array_equal(np.asarray(res.road_input)[:, 0], vb.evaluate_profile(road, xw)[0])


def test_the_exact_sum_and_the_noise_are_shown_on_the_cores_grid():
    kw = dict(class_="C", length=40.0, n_harmonics=300, seed=2)
    x, r = vb.Iso8608(method="harmonic_exact", **kw).samples()
    np.testing.assert_array_equal(x, vb.Iso8608(**kw).samples()[0])
    assert np.array_equal(r, vb.evaluate_profile(vb.Iso8608(method="harmonic_exact", **kw), x)[0])
    noise = vb.FilteredWhiteNoise(g0=6e-6, speed=20 / 3.6, f0=0.06, dt=0.01, duration=3.0, x_start=1.5, seed=1)
    x, r = noise.samples()
    np.testing.assert_array_equal(x, 1.5 + (20 / 3.6 * 0.01) * np.arange(301))
    # No grid formula is left in Python.
    assert "linspace" not in inspect.getsource(roads) and "np.arange" not in inspect.getsource(roads._Synthesized)
