"""``run_many`` converts each result while the later samples run (the binding's ``wrap``
hook, called in input order): the list is the serial runs' in input order, and a failing
``wrap`` or ``progress`` stops the ensemble with its own exception."""

import numpy as np
import pytest

import vbikit as vb
from conftest import half_car_10t


def _model(beam):
    road = vb.Iso8608(length=130.0, class_="C", x_start=-10.0, spacing=0.05, method="fft", seed=3, sample=0)
    sim = vb.Simulation(vb.Bridge(beam), [vb.VehicleRun(half_car_10t(), speed=10.0)], profiles=[road], time_step=1e-3)
    return vb.prepare(sim)


def test_wrap_sees_every_result_in_input_order(seed000_beam):
    model = _model(seed000_beam)
    samples = [5, 0, 3, 1, 4, 2, 7, 6]
    seen = []

    def wrap(raw):
        seen.append(raw["contact_force"].copy())
        return len(seen) - 1

    out = model._prepared.run_many(samples, 2, None, wrap)
    assert out == list(range(len(samples)))  # wrap's return values, in input order
    for k, force in zip(samples, seen):
        np.testing.assert_array_equal(force, model.run(sample=k).contact_force)
    # Without wrap: the dicts themselves, the same arrays.
    raws = model._prepared.run_many(samples, None, None)
    for raw, force in zip(raws, seen):
        np.testing.assert_array_equal(raw["contact_force"], force)


def test_a_raising_wrap_stops_the_ensemble_with_its_exception(seed000_beam):
    model = _model(seed000_beam)
    calls = []

    def wrap(raw):
        calls.append(1)
        if len(calls) == 2:
            raise LookupError("from wrap")
        return raw

    with pytest.raises(LookupError, match="from wrap"):
        model._prepared.run_many(list(range(6)), 2, None, wrap)
    assert len(calls) == 2  # nothing is wrapped after the failing one


def test_a_raising_progress_interrupts_the_ensemble(seed000_beam):
    model = _model(seed000_beam)

    def progress(done, total):
        raise KeyError("from progress")

    with pytest.raises(KeyError, match="from progress"):
        model._prepared.run_many(list(range(4)), 2, progress, None)
    # The model is still usable afterwards.
    assert len(model.run_many(2)) == 2
