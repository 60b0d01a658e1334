"""The reference track path's limits and a sampled ground's declared band limit through the
public Python API: ``Track.engine`` left out by default, ``engine="fast"`` refused on the
reference path naming ``track.engine``; a sampled ground's ``smoothing_time`` validated by the
core (naming the field) and, when declared, the receivers' source spacing checked against
``2 smoothing_time |v|`` as for the half-space."""

import pytest

import vbikit as vb

KELVIN = {"type": "kelvin_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.0,
          "foundation_stiffness": 5e7, "foundation_damping": 1.2e5}


def sampled(smoothing_time=None):
    d = {"type": "sampled", "distances": [0.0, 10.0, 30.0], "dt": 1e-3,
         "step": [0.0, 1e-10, 2e-10, 2e-10] + [0.0, 0.0, 5e-11, 1e-10] + [0.0, 0.0, 0.0, 2e-11]}
    if smoothing_time is not None:
        d["smoothing_time"] = smoothing_time
    return d


def run(track, speed=10.0, dt=2e-4, duration=0.04):
    r = vb.VehicleRun(vb.MovingForce(load=1e5), speed=speed)
    return vb.simulate(vb.Simulation(None, [r], time_step=dt, duration=duration,
                                     scheme=vb.CentralDifference(), track=track))


def test_the_reference_path_refuses_the_fast_engine():
    assert vb.Track(rail=KELVIN).engine is None
    run(vb.Track(rail=KELVIN, kernel_duration=0.03, method="reference"))
    run(vb.Track(rail=KELVIN, kernel_duration=0.03, method="reference", engine="direct"))
    with pytest.raises(vb.ConfigError) as e:
        run(vb.Track(rail=KELVIN, kernel_duration=0.03, method="reference", engine="fast"))
    assert e.value.field == "track.engine" and '"direct"' in e.value.rule


def test_a_sampled_ground_declares_its_band_limit():
    track = lambda spacing, sigma: vb.Track(rail=KELVIN, ground=sampled(sigma), receivers=[(0.5, 8.0)],
                                            kernel_duration=0.03, source_spacing=spacing, ground_duration=0.003)
    with pytest.raises(vb.ConfigError) as e:
        run(track(0.1, 0.0))
    assert e.value.field == "track.ground.smoothing_time"
    # Declared 5 ms at 10 m/s: the spacing may be at most 0.1 m.
    with pytest.raises(vb.ConfigError) as e:
        run(track(0.15, 5e-3))
    assert e.value.field == "track.source_spacing" and "2 sigma |v|" in e.value.rule
    run(track(0.1, 5e-3))
    run(track(0.15, None))      # undeclared: not checked
