"""A prepared model (``vb.prepare``): built once, run many times. Its runs equal fresh
``simulate`` calls bit for bit, a sample index draws that realisation of every random profile,
and a parallel ensemble equals serial runs whatever the thread count."""

import numpy as np
import pytest

import vbikit as vb
from conftest import half_car_10t


def _road(sample=0):
    # ISO 8608 class C over the approach and the deck, FFT synthesis on a 5 cm grid.
    return vb.Iso8608(length=130.0, class_="C", x_start=-10.0, spacing=0.05, method="fft", seed=11, sample=sample)


def _sim(beam, road=None, **run):
    profiles = [] if road is None else [road]
    return vb.Simulation(vb.Bridge(beam), [vb.VehicleRun(half_car_10t(), speed=10.0, **run)],
                         profiles=profiles, time_step=1e-3)


def _same(a, b):
    for name in ("midspan_displacement", "contact_force", "time"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_a_prepared_run_is_simulate(seed000_beam):
    sim = _sim(seed000_beam)
    model = vb.prepare(sim)
    assert model.n_steps == vb.simulate(sim).n_steps
    _same(model.run(), vb.simulate(sim))
    _same(model.run(), model.run())  # running does not change the model


def test_sample_k_is_the_road_drawn_as_sample_k(seed000_beam):
    model = vb.prepare(_sim(seed000_beam, _road(0)))
    for k in (0, 5):
        _same(model.run(sample=k), vb.simulate(_sim(seed000_beam, _road(k))))
    assert not np.array_equal(model.run(sample=1).contact_force, model.run(sample=2).contact_force)


def test_ensemble_equals_serial_runs_for_any_thread_count(seed000_beam):
    model = vb.prepare(_sim(seed000_beam, _road()))
    serial = [model.run(sample=k) for k in range(4)]
    for threads in (1, 2, None):
        many = model.run_many(4, threads=threads)
        assert len(many) == 4
        for a, b in zip(many, serial):
            _same(a, b)
    # An explicit list keeps its order.
    picked = model.run_many([3, 0], threads=2)
    _same(picked[0], serial[3])
    _same(picked[1], serial[0])


def test_a_bending_beam_ignores_the_lateral_position(seed000_beam):
    # Euler-Bernoulli bending alone has no torsion: an eccentric wheel path loads it as a
    # central one (a bending-torsion deck will not).
    _same(vb.simulate(_sim(seed000_beam, lateral_position=1.5)), vb.simulate(_sim(seed000_beam)))


@pytest.mark.parametrize("kwargs, field", [
    (dict(samples=-1), "samples[0]"), (dict(samples=[0, 1.5]), "samples[1]"), (dict(samples=[0, True]), "samples[1]"),
    (dict(samples=2, threads=0), "threads"), (dict(samples=2, threads=1.5), "threads"), (dict(samples=None), "samples"),
])
def test_bad_ensemble_arguments_are_config_errors(seed000_beam, kwargs, field):
    model = vb.prepare(_sim(seed000_beam))
    if kwargs.get("samples") == -1:
        kwargs["samples"] = [-1]
    with pytest.raises(vb.ConfigError) as err:
        model.run_many(**kwargs)
    assert err.value.field == field


def test_prepare_refuses_bad_input_before_running(seed000_beam):
    with pytest.raises(vb.ConfigError):
        vb.prepare("not a simulation")
    with pytest.raises(vb.ConfigError) as err:
        vb.prepare(_sim(seed000_beam, lateral_position=float("nan")))
    assert err.value.field == "lateral_position"
