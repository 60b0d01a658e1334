"""A run streamed through the binding (``Model.run_streamed``): the rows handed to the sink,
concatenated, are ``model.run()``'s arrays bit for bit and the returned dict is the rest of its
table; a run resumed from a checkpoint's bytes gives the uninterrupted rows bit for bit; an
exception raised by the sink propagates unchanged; bad resume bytes are a ConfigError naming
``resume``."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import vbikit as vb
from conftest import half_car_10t

HISTORY_DIMS = ("time", "receiver_time", "nodal_time")


def _sim(beam, energy=True):
    road = vb.Iso8608(length=130.0, class_="C", x_start=-10.0, spacing=0.05, method="fft", seed=3)
    return vb.Simulation(vb.Bridge(beam), [vb.VehicleRun(half_car_10t(), speed=20.0)], profiles=[road],
                         time_step=1e-3, outputs=vb.Outputs(energy=energy, all_nodes=True, every=2))


class Keep:
    """Keeps the rows; checkpoints at the steps in ``at``."""

    def __init__(self, at=()):
        self.calls, self.at, self.checkpoints = [], set(at), {}

    def rows(self, step, rows):
        self.calls.append((step, rows))
        return True

    def wants_checkpoint(self, step):
        return step in self.at

    def checkpoint(self, step, state):
        assert isinstance(state, bytes)
        self.checkpoints[step] = state


def _concat(calls):
    first = calls[0][1]
    names = [k for k in first if not k.startswith("_")]
    out = {}
    for k in names:
        parts = [np.asarray(rows[k]) for _, rows in calls]
        out[k] = np.concatenate(parts, axis=0)
        assert all(rows["_dims"][k] == first["_dims"][k] and rows["_units"][k] == first["_units"][k] for _, rows in calls)
        assert first["_dims"][k][0] in HISTORY_DIMS
    return out


def _bitwise(a, b, name):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape and a.dtype == b.dtype, name
    if a.dtype == np.float64:
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), name
    else:
        assert np.array_equal(a, b), name


def _check(full, rows, rest):
    histories = {k for k, d in full["_dims"].items() if d and d[0] in HISTORY_DIMS}
    assert set(rows) == histories
    for k in histories:
        _bitwise(rows[k], full[k], k)
    for k in full:
        if k in histories or k.startswith("_"):
            continue
        if isinstance(full[k], np.ndarray):
            _bitwise(rest[k], full[k], k)
        else:
            assert rest[k] == full[k] or (full[k] != full[k] and rest[k] != rest[k]), k


def test_streamed_rows_are_the_run_and_a_resume_continues_bit_for_bit(seed000_beam):
    model = vb.prepare(_sim(seed000_beam))
    full = model._prepared.run(None, None)
    n, chunk = model.n_steps, 700
    sink = Keep(at={0, 1400, 2800})
    rest = model.run_streamed(sink, chunk_steps=chunk)
    assert [s for s, _ in sink.calls] == sorted({*range(0, n, chunk), n})
    _check(full, _concat(sink.calls), rest)
    # The public Result of the same run holds those arrays.
    res = model.run()
    np.testing.assert_array_equal(_concat(sink.calls)["contact_force"], res.contact_force)
    assert rest["n_steps"] == n and "displacement.peak" in rest and "time" not in rest
    assert set(sink.checkpoints) == {0, 1400, 2800}
    for s, state in sink.checkpoints.items():
        fresh = vb.prepare(_sim(seed000_beam))
        again = Keep()
        rest2 = fresh.run_streamed(again, chunk_steps=chunk, resume=state)
        assert again.calls[0][0] > s
        before = [c for c in sink.calls if c[0] <= s]
        _check(full, _concat(before + again.calls), rest2)


def test_a_sample_streams_its_own_realisation(seed000_beam):
    model = vb.prepare(_sim(seed000_beam, energy=False))
    sink = Keep(at={1000})
    model.run_streamed(sink, sample=2, chunk_steps=1000)
    np.testing.assert_array_equal(_concat(sink.calls)["contact_force"], model.run(sample=2).contact_force)
    with pytest.raises(vb.ConfigError) as e:
        model.run_streamed(Keep(), sample=3, resume=sink.checkpoints[1000])
    assert e.value.field == "resume"


class Boom(Exception):
    pass


@pytest.mark.parametrize("where", ["rows", "wants_checkpoint", "checkpoint"])
def test_a_sink_exception_propagates_unchanged(seed000_beam, where):
    model = vb.prepare(_sim(seed000_beam, energy=False))

    class Failing(Keep):
        def rows(self, step, rows):
            if where == "rows" and step >= 1000:
                raise Boom("rows")
            return super().rows(step, rows)

        def wants_checkpoint(self, step):
            if where == "wants_checkpoint" and step >= 1000:
                raise Boom("wants")
            return True

        def checkpoint(self, step, state):
            if where == "checkpoint" and step >= 1000:
                raise Boom("checkpoint")

    with pytest.raises(Boom):
        model.run_streamed(Failing(), chunk_steps=500)


def test_a_false_return_interrupts(seed000_beam):
    model = vb.prepare(_sim(seed000_beam, energy=False))

    class Stop(Keep):
        def rows(self, step, rows):
            return step < 1000

    with pytest.raises(vb.SolverError):
        model.run_streamed(Stop(), chunk_steps=500)


@pytest.mark.parametrize("bad", [b"", b"garbage", b"VBICKPT\0" + bytes(100), "a string", 42])
def test_bad_resume_bytes_are_refused_naming_resume(seed000_beam, bad):
    model = vb.prepare(_sim(seed000_beam, energy=False))
    with pytest.raises(vb.ConfigError) as e:
        model.run_streamed(Keep(), resume=bad)
    assert e.value.field == "resume"


def test_truncated_and_foreign_checkpoints_are_refused(seed000_beam):
    model = vb.prepare(_sim(seed000_beam, energy=False))
    sink = Keep(at={1000})
    model.run_streamed(sink, chunk_steps=1000)
    state = sink.checkpoints[1000]
    for cut in (10, len(state) // 2, len(state) - 1):
        with pytest.raises(vb.ConfigError) as e:
            model.run_streamed(Keep(), resume=state[:cut])
        assert e.value.field == "resume"
    other = vb.prepare(_sim(seed000_beam, energy=True))
    with pytest.raises(vb.ConfigError) as e:
        other.run_streamed(Keep(), resume=state)
    assert e.value.field == "resume" and "another model" in str(e.value)
    with pytest.raises(vb.ConfigError) as e:
        model.run_streamed(Keep(), chunk_steps=0)
    assert e.value.field == "chunk_steps"


@pytest.mark.skipif(os.name != "posix", reason="sends SIGINT to itself")
def test_ctrl_c_interrupts_a_streamed_run(seed000_beam):
    # 1e6 steps on the smooth road past the deck (about a second), chunks of 4096 steps.
    sim = vb.Simulation(vb.Bridge(seed000_beam), [vb.VehicleRun(half_car_10t(), speed=20.0)], time_step=1e-3,
                        duration=1000.0)
    model = vb.prepare(sim)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.2, lambda: os.kill(os.getpid(), signal.SIGINT))
    sink = Keep()
    t0 = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            model.run_streamed(sink)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert sink.calls[-1][0] < model.n_steps and time.monotonic() - t0 < 5.0


def test_a_streamed_model_does_not_claim_the_whole_recording(seed000_beam):
    # A memory limit below the recording of the whole run: refused in memory, streamed fine.
    sim = vb.Simulation(vb.Bridge(seed000_beam), [vb.VehicleRun(half_car_10t(), speed=20.0)], time_step=1e-3,
                        duration=50.0, memory_limit=1e6)
    with pytest.raises(vb.ConfigError) as e:
        vb.prepare(sim)
    assert e.value.field == "duration" and "recording" in str(e.value)
    model = vb.prepare(sim, streamed=True)
    sink = Keep()
    rest = model.run_streamed(sink)
    assert rest["n_steps"] == 50000 and sum(len(rows["time"]) for _, rows in sink.calls) == 50001
