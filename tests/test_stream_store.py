"""One run streamed into a Zarr 3 store (``vbikit.stream.run_to_store``): the store holds
exactly the arrays of an in-memory run (bit for bit), other Zarr readers (zarr-python,
xarray) read it with units and dimension names, and a run interrupted at any point -- an
exception, or SIGKILL halfway through a checkpoint or chunk write -- resumes to a store byte
for byte the same as an uninterrupted run's, with nothing half-written under a final name."""

import dataclasses
import hashlib
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import vbikit as vb
from vbikit import store, stream
from conftest import half_car_10t


def _sim(beam, n_modes=None, duration=None, energy=False, every=1):
    road = vb.Iso8608(length=130.0, class_="C", x_start=-10.0, spacing=0.05, method="fft", seed=3)
    form = vb.Modal(n_modes) if n_modes else vb.FE()
    return vb.Simulation(vb.Bridge(beam, form=form), [vb.VehicleRun(half_car_10t(), speed=20.0)], profiles=[road],
                         time_step=1e-3, duration=duration, outputs=vb.Outputs(energy=energy, history_every=every))


def _files(root):
    """{relative path: sha256} of every file under root."""
    out = {}
    for d, _, files in os.walk(root):
        for f in files:
            p = os.path.join(d, f)
            with open(p, "rb") as fh:
                out[os.path.relpath(p, root)] = hashlib.sha256(fh.read()).hexdigest()
    return out


def _assert_table_equals_run(table, raw):
    for name, value in raw.items():
        if name.startswith("_"):
            continue
        got = table[name]
        if isinstance(value, (str, list)):
            assert got == value, name
        else:
            a, b = np.asarray(got), np.asarray(value)
            assert a.shape == b.shape, (name, a.shape, b.shape)
            np.testing.assert_array_equal(a, b, err_msg=name)
    assert table["_units"] == raw["_units"]
    assert {k: tuple(v) for k, v in table["_dims"].items()} == {k: tuple(v) for k, v in raw["_dims"].items()}


@pytest.mark.parametrize("n_modes", [None, 4])
def test_the_store_holds_the_in_memory_run_bit_for_bit(seed000_beam, tmp_path, n_modes):
    sim = _sim(seed000_beam, n_modes=n_modes, energy=True)
    model = vb.prepare(sim)
    raw = model._prepared.run(None, None)
    summary = stream.run_to_store(sim, tmp_path / "run.zarr", model=model, chunk_steps=700)
    assert not os.path.exists(tmp_path / "run.zarr.partial")
    _assert_table_equals_run(store.read_table(str(tmp_path / "run.zarr")), raw)
    res = stream.read_run(tmp_path / "run.zarr")
    np.testing.assert_array_equal(res.midspan_displacement, model.run().midspan_displacement)
    assert summary == stream.read_summary(tmp_path / "run.zarr") == vb.Result.from_dict(raw, deck_length=seed000_beam.length).summary_record()


def test_histories_off_and_decimated_histories_round_trip(seed000_beam, tmp_path):
    for k, outputs in enumerate([vb.Outputs(histories=False), vb.Outputs(history_every=7)]):
        sim = dataclasses.replace(_sim(seed000_beam), outputs=outputs)
        model = vb.prepare(sim)
        raw = model._prepared.run(None, None)
        stream.run_to_store(sim, tmp_path / f"r{k}.zarr", model=model, chunk_steps=333)
        _assert_table_equals_run(store.read_table(str(tmp_path / f"r{k}.zarr")), raw)


def test_other_zarr_readers_open_the_store(seed000_beam, tmp_path):
    zarr = pytest.importorskip("zarr")
    xr = pytest.importorskip("xarray")
    sim = _sim(seed000_beam, n_modes=4)
    model = vb.prepare(sim)
    raw = model._prepared.run(None, None)
    stream.run_to_store(sim, tmp_path / "run.zarr", model=model, chunk_steps=500)
    g = zarr.open_group(str(tmp_path / "run.zarr"), mode="r")
    np.testing.assert_array_equal(g["contact_force"][:], raw["contact_force"])
    np.testing.assert_array_equal(g["vehicles_0.acceleration"][:], raw["vehicles[0].acceleration"])
    ds = stream.open_run(tmp_path / "run.zarr")
    np.testing.assert_array_equal(ds["displacement"].values, raw["displacement"])
    assert ds["displacement"].dims == ("time", "position")
    assert ds["displacement"].attrs["units"] == "m"
    assert ds["vehicles_0.displacement"].dims == ("time", "vehicles_0.dof")
    np.testing.assert_array_equal(ds["time"].values, raw["time"])


class _Crash(Exception):
    pass


def test_a_run_interrupted_after_a_checkpoint_resumes_to_the_same_bytes(seed000_beam, tmp_path):
    sim = _sim(seed000_beam, energy=True)
    model = vb.prepare(sim)
    stream.run_to_store(sim, tmp_path / "whole.zarr", model=model, chunk_steps=250)
    reference = _files(tmp_path / "whole.zarr")
    for stop_at in (500, 1000, model.n_steps - 1):
        target = tmp_path / f"cut{stop_at}.zarr"

        def crash(done, total, stop_at=stop_at):
            if done >= stop_at:
                raise _Crash()

        with pytest.raises(_Crash):
            stream.run_to_store(sim, target, model=model, chunk_steps=250, checkpoint_interval=0, progress=crash)
        assert not os.path.exists(target) and os.path.exists(str(target) + ".partial/checkpoint.bin")
        seen = []
        stream.run_to_store(sim, target, model=model, chunk_steps=250, progress=lambda d, t: seen.append(d))
        # It continued from the last checkpoint (one chunk before the crash), not from step 0.
        first = min(-(-stop_at // 250) * 250, model.n_steps)
        assert [d for d in seen if d > 0][0] == first
        assert _files(target) == reference


_SCRIPT = textwrap.dedent("""
    import sys
    sys.path.insert(0, {tests!r})
    import conftest
    import vbikit as vb
    from vbikit import stream
    from test_stream_store import _sim
    beam = vb.Beam.uniform([conftest.SEED000_L], 20, flexural_rigidity=conftest.SEED000_EI, mass_per_length=conftest.SEED000_RHOA)
    sim = _sim(beam, energy=True)
    stream.run_to_store(sim, sys.argv[1], chunk_steps=200, checkpoint_interval=0)
""")


@pytest.mark.parametrize("point,skip", [("checkpoint-write", 3), ("chunk-write", 5), ("finalize", 0)])
def test_sigkill_inside_a_write_then_resume_gives_the_same_bytes(seed000_beam, tmp_path, point, skip):
    sim = _sim(seed000_beam, energy=True)
    stream.run_to_store(sim, tmp_path / "whole.zarr", chunk_steps=200, checkpoint_interval=0)
    reference = _files(tmp_path / "whole.zarr")
    script = tmp_path / "run.py"
    script.write_text(_SCRIPT.format(tests=os.path.dirname(__file__)))
    target = str(tmp_path / "killed.zarr")
    ready = tmp_path / "ready"
    env = dict(os.environ, VBIKIT_FAULT_PAUSE=point, VBIKIT_FAULT_READY=str(ready), VBIKIT_FAULT_SKIP=str(skip))
    proc = subprocess.Popen([sys.executable, str(script), target], env=env)
    deadline = time.monotonic() + 120
    while not ready.exists():
        assert proc.poll() is None, "the run ended before reaching the fault point"
        assert time.monotonic() < deadline
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not os.path.exists(target)  # never looks complete
    env.pop("VBIKIT_FAULT_PAUSE")
    subprocess.run([sys.executable, str(script), target], env=env, check=True)
    assert _files(target) == reference
    assert not os.path.exists(target + ".partial")


def test_a_track_run_store_carries_the_receivers_vibration_metrics(tmp_path):
    # The one-third-octave levels and the largest fast / slow running RMS of each receiver's
    # velocity, computed at the end of the streamed run from the stored history, equal the
    # vibration functions applied to the in-memory run's history (the same core routines on
    # the same numbers), and reach the summary record.
    from vbikit.vibration import max_running_rms, third_octave_levels
    kelvin = {"type": "kelvin_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.0,
              "foundation_stiffness": 5e7, "foundation_damping": 1.2e5}
    ground = {"type": "half_space", "shear_modulus": 4.5e7, "poisson_ratio": 0.25, "density": 2000.0,
              "smoothing_time": 0.002}
    track = vb.Track(rail=kelvin, ground=ground, receivers=[vb.Receiver(1.0, 8.0, "near"), vb.Receiver(1.0, 24.0, "far")],
                     kernel_duration=0.03, ground_duration=0.3, source_spacing=0.04, receiver_every=2)
    sim = vb.Simulation(None, [vb.VehicleRun(vb.MovingForce(load=1e5), speed=10.0)], time_step=5e-4, duration=0.6,
                        scheme=vb.CentralDifference(), track=track)
    model = vb.prepare(sim)
    res = model.run()
    summary = stream.run_to_store(sim, tmp_path / "t.zarr", model=model, chunk_steps=128)
    t = store.read_table(str(tmp_path / "t.zarr"))
    dt = res.receiver_time[1] - res.receiver_time[0]
    for k, name in enumerate(["near", "far"]):
        v = res.receiver_velocity[:, k]
        b = third_octave_levels(v, dt)
        np.testing.assert_array_equal(t["receiver_velocity.third_octave_band"], b.centre)
        np.testing.assert_array_equal(t["receiver_velocity.third_octave_level"][k], b.level)
        fast = max_running_rms(v, dt, weighting="exponential", tau=0.125)
        assert t["receiver_velocity.max_running_rms_fast"][k] == fast
        assert t["receiver_velocity.max_running_rms_slow"][k] == max_running_rms(v, dt, weighting="exponential", tau=1.0)
        assert summary[f"receiver {name}: max running RMS fast [m/s]"] == fast
    assert t["_units"]["receiver_velocity.third_octave_level"] == "dB"
    assert tuple(t["_dims"]["receiver_velocity.third_octave_level"]) == ("receiver", "band")


def test_exceedance_counts_are_counted_while_the_run_goes_and_survive_a_resume(seed000_beam, tmp_path):
    # Counts of |x| > threshold per channel, from the rows as they stream, equal the counts over
    # the in-memory run's whole history; a run interrupted after a checkpoint and resumed
    # counts the same (the counts ride in the checkpoint); a name that is no history of the
    # run is refused naming the field.
    sim = _sim(seed000_beam)
    model = vb.prepare(sim)
    res = model.run()
    thresholds = {"contact_force": [49_500.0, 50_500.0], "displacement": [0.005, 0.01]}
    stream.run_to_store(sim, tmp_path / "a.zarr", model=model, chunk_steps=300, exceedance=thresholds)
    t = store.read_table(str(tmp_path / "a.zarr"))
    for name, thr in thresholds.items():
        h = np.abs(getattr(res, name))
        want = np.array([(h > x).sum(axis=0) for x in thr])
        np.testing.assert_array_equal(t[f"{name}.exceedance_count"], want)
        np.testing.assert_array_equal(t[f"{name}.exceedance_threshold"], thr)
        assert want.min() > 0 and (want < h.shape[0]).all()  # the thresholds cut the histories

    def crash(done, total):
        if done >= 2400:
            raise _Crash()

    with pytest.raises(_Crash):
        stream.run_to_store(sim, tmp_path / "b.zarr", model=model, chunk_steps=300, checkpoint_interval=0,
                            progress=crash, exceedance=thresholds)
    stream.run_to_store(sim, tmp_path / "b.zarr", model=model, chunk_steps=300, exceedance=thresholds)
    assert _files(tmp_path / "b.zarr") == _files(tmp_path / "a.zarr")
    with pytest.raises(vb.ConfigError) as e:
        stream.run_to_store(sim, tmp_path / "c.zarr", model=model, exceedance={"receiver_velocity": [1e-4]})
    assert e.value.field == "exceedance.receiver_velocity"
    assert not os.path.exists(str(tmp_path / "c.zarr") + ".partial")
    with pytest.raises(vb.ConfigError) as e:
        stream.run_to_store(sim, tmp_path / "d.zarr", model=model, exceedance={"contact_force": [-1.0]})
    assert e.value.field == "exceedance.contact_force"
