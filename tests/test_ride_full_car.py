"""Issue 4: seed 004 ride comfort from Python."""

import numpy as np
import pytest

import vbikit as vb


def test_time_and_frequency_domain_agree():
    st = vb.RideStudy(duration=1500.0, time_step=2e-3, seed=5)
    td = vb.ride_time_domain(st)
    fd = vb.ride_frequency_domain(st)
    for i in range(11):
        assert abs(td["rms"][i] / fd["rms"][i] - 1) < 0.04, fd["output_names"][i]
    assert abs(td["weighted_rms"] / fd["weighted_rms"] - 1) < 0.04
    assert td["comfort"] in ("uncomfortable", "fairly uncomfortable", "very uncomfortable")
    assert fd["psd"].shape == (4000, 19)


def test_energy_balance_and_skyhook():
    st = vb.RideStudy(duration=30.0, time_step=5e-4, seed=1)
    r = vb.ride_time_domain(st, record=True)
    assert abs(r["energy_dissipated"] - (r["energy_input"] - r["energy_change"])) < 1e-3 * r["energy_dissipated"]
    assert abs(sum(r["damper_power"]) * 30.0 / r["energy_dissipated"] - 1) < 1e-12
    assert r["outputs"].shape == (60001, 19)
    sky = vb.ride_time_domain(vb.RideStudy(duration=300.0, time_step=2e-3, seed=1, controller=vb.skyhook(2500.0)))
    pas = vb.ride_time_domain(vb.RideStudy(duration=300.0, time_step=2e-3, seed=1))
    assert sky["rms"][0] < pas["rms"][0]


def test_bad_ride_input():
    with pytest.raises(vb.ConfigError, match="coherence"):
        vb.ride_time_domain(vb.RideStudy(coherence=2.0))
