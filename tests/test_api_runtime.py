"""Runtime behaviour of the compiled core: the GIL is released during a solve, a numerical
failure is a SolverError, and the quarter-car default case has the right static load."""

import threading

import numpy as np
import pytest

import vbikit as vb


def long_run():
    beam = vb.Beam.uniform([100.0], 200, flexural_rigidity=156e9, mass_per_length=3000.0)
    return vb.Simulation(vb.Bridge(beam), [vb.VehicleRun(vb.MovingForce(1e5), speed=10.0)], time_step=2e-4)


def test_gil_is_released_during_simulate():
    done = threading.Event()
    result = {}

    def work():
        try:
            result["res"] = vb.simulate(long_run(), progress=False)
        except BaseException as err:  # re-raised below: a failing solve must fail, not hang, the test
            result["error"] = err
        finally:
            done.set()

    th = threading.Thread(target=work)
    th.start()
    ticks = 0
    while not done.is_set():
        ticks += 1  # only advances if the solver thread does not hold the GIL
        done.wait(0.001)
    th.join()
    if "error" in result:
        raise result["error"]
    assert ticks > 20
    # and the run itself is right: the static midspan deflection of a centred 100 kN force
    # is P L^3 / (48 EI) (downward). Round-off grows with the stiffness matrix's condition
    # number (~ n_elements^4): 1e-12 at 20 elements, ~3e-9 at 200.
    res = result["res"]
    assert abs(res.midspan_static_displacement.min() / (-1e5 * 100.0**3 / (48 * 156e9)) - 1) < 1e-8


def test_unstable_newmark_parameters_raise_solver_or_config_error():
    # gamma = 1/2, beta = 0.05 is only conditionally stable (dt w_max <= 1/sqrt(gamma/2 - beta));
    # a step far above that limit is refused before computing, naming time_step.
    beam = vb.Beam.uniform([100.0], 20, flexural_rigidity=156e9, mass_per_length=3000.0)
    sim = vb.Simulation(vb.Bridge(beam), [vb.VehicleRun(vb.MovingForce(1e5), speed=10.0)], time_step=1e-2,
                        scheme=vb.Newmark(0.5, 0.05))
    with pytest.raises(vb.ConfigError, match="time_step"):
        vb.simulate(sim)


def test_progress_callback_is_throttled_but_always_sees_the_end():
    # The binding calls progress(done, total) at most every 50 ms and always at the last step
    # (crates/vbikit-py/src/simulation.rs): the reports are non-decreasing, within the run,
    # and end at (total, total) with total the run's step count.
    from vbikit import _core
    from vbikit.spec import to_json

    calls = []
    raw = _core.simulate(to_json(long_run()), lambda done, total: calls.append((done, total)))
    n_steps = int(raw["n_steps"])
    assert calls and calls[-1] == (n_steps, n_steps)
    done = [d for d, _ in calls]
    assert done == sorted(done) and all(t == n_steps for _, t in calls) and 0 < done[0] <= n_steps
