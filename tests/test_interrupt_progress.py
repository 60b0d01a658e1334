"""Ctrl-C during preparation (issue 11 item 10) and progress on any long run (item 14)."""

import io
import os
import signal
import threading
import time

import pytest

import vbikit as vb
from vbikit import solve


def slow_road_run():
    # 1e6 samples x 2e4 harmonics: about 2e10 multiply-adds of synthesis (tens of seconds).
    road = vb.Iso8608(length=2000.0, class_="C", spacing=0.002, n_harmonics=20000)
    return vb.Simulation(None, [vb.VehicleRun(vb.QuarterCar1Dof(1e4, 1e4, 2e3), 10.0)], 1e-3, profiles=[road],
                         duration=1.0)


@pytest.mark.skipif(os.name != "posix", reason="sends SIGINT to itself")
@pytest.mark.parametrize("entry", ["validate", "simulate"])
def test_ctrl_c_during_profile_synthesis_takes_effect_promptly(entry):
    sim = slow_road_run()
    # Python's own Ctrl-C handler, whatever this process inherited: a shell running the
    # tests in the background starts them with SIGINT ignored, and Python then installs none.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    t0 = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            vb.validate(sim) if entry == "validate" else vb.simulate(sim, progress=False)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    # Seen within the core's check interval (50 ms) of a harmonic's pass, not after the
    # synthesis: a generous bound far below the synthesis time.
    assert time.monotonic() - t0 < 5.0


@pytest.mark.skipif(os.name != "posix", reason="sends SIGINT to itself")
@pytest.mark.parametrize("delay", [0.3, 0.9, 1.5])
def test_ctrl_c_during_a_fine_mesh_set_up_takes_effect_promptly(delay):
    # A 1e6-element beam: about 2-3 s of set-up (assembly, faer's AMD analysis and numeric
    # factorisation, the last two single library calls, and copies of the whole matrices).
    # The set-up runs on a helper thread while the calling thread watches for Ctrl-C
    # (interrupt::interruptible); the timer cannot fire while Python's json.dumps of the beam
    # holds the GIL, so that stretch is not measured here.
    beam = vb.Beam.uniform([100.0], 1_000_000, flexural_rigidity=156e9, mass_per_length=3000.0)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    sent = []
    timer = threading.Timer(delay, lambda: (sent.append(time.monotonic()), os.kill(os.getpid(), signal.SIGINT)))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            try:
                vb.modal_analysis(beam, 2)
            except vb.ConfigError:  # the set-up's end (too fine, below) came before the signal
                timer.cancel()
                pytest.skip(f"this machine set the mesh up in under {delay} s")
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    # Seen within a few check intervals (50 ms) plus the longest stretch without a poll,
    # not at the end of the set-up: a generous bound.
    assert time.monotonic() - sent[0] < 1.0


def test_a_mesh_too_fine_for_double_precision_is_refused_with_the_reason():
    # 2e5 elements on 100 m: (L/h)^4 = 1.6e21, beyond 1/eps = 4.5e15; the factorisation fails in
    # floating point (measured here: 5e4 elements still factor).
    beam = vb.Beam.uniform([100.0], 200_000, flexural_rigidity=156e9, mass_per_length=3000.0)
    with pytest.raises(vb.ConfigError) as e:
        vb.modal_analysis(beam, 2)
    assert e.value.field == "beam.node_x"
    assert "double precision" in e.value.rule and "1.6e21" in e.value.rule


class Tty(io.StringIO):
    def isatty(self):
        return True


def test_progress_on_a_terminal_does_not_depend_on_the_step_count(monkeypatch):
    # Exactly 2e5 steps used to show nothing (the threshold was "more than 2e5 steps").
    tty = Tty()
    monkeypatch.setattr(solve.sys, "stderr", tty)
    monkeypatch.setattr(solve, "PROGRESS_DELAY", 0.0)
    sim = vb.Simulation(None, [vb.VehicleRun(vb.QuarterCar1Dof(1e4, 1e4, 2e3), 10.0)], 1e-3, duration=200.0)
    assert sim.estimated_steps() == 200_000
    vb.simulate(sim)
    assert "200000/200000" in tty.getvalue()


def test_the_bar_waits_for_its_delay():
    out = io.StringIO()
    bar = solve.ProgressBar(stream=out, delay=0.3)
    bar(10, 1000)
    bar(20, 1000)
    assert out.getvalue() == ""          # a short run prints nothing
    time.sleep(0.4)
    bar(30, 1000)
    assert "30/1000" in out.getvalue()
    bar.close()


def test_off_a_terminal_no_bar_unless_asked(monkeypatch):
    monkeypatch.setattr(solve.sys, "stderr", io.StringIO())
    assert solve._progress_bar(None) is None
    assert solve._progress_bar(False) is None
    assert solve._progress_bar(True).delay == 0.0
    monkeypatch.setattr(solve.sys, "stderr", Tty())
    assert solve._progress_bar(None).delay == solve.PROGRESS_DELAY
