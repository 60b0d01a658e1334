"""Seed 000's VBI case: half car (ms 9000 kg, mu 500 kg, ks 4500 N/m, cs 2000 kg/s,
ku 60000 N/m, d1 = d2 = 1.75 m) at 10 m/s over the 100 m, 20-element beam on a smooth road."""

import re

import numpy as np
import pytest

import vbikit as vb
from conftest import half_car_10t

G = 9.81


def run(beam, **kw):
    form = kw.pop("form", vb.FE())
    sim = vb.Simulation(vb.Bridge(beam, form), [vb.VehicleRun(half_car_10t(), speed=10.0)], **kw)
    return vb.simulate(sim)


def test_static_axle_loads_and_peak_contact_force(seed000_beam):
    res = run(seed000_beam, time_step=1e-3)
    # Static share per axle: (ms d2/(d1+d2) + mu) g = (4500 + 500) 9.81 = 49.05 kN.
    assert np.allclose(res.static_wheel_load, 5000 * G, rtol=1e-12)
    # Seed 000: "maximum value of P_i of a 10 t vehicle is about 50 kN" on a very smooth road.
    peak = res.peak_contact_force
    assert np.all(np.abs(peak / 49.05e3 - 1.0) < 0.02), peak
    assert not res.contact_lost.any()


def test_fe_modal_and_central_difference_agree(seed000_beam):
    fe = run(seed000_beam, time_step=1e-3)
    modal = run(seed000_beam, time_step=1e-3, form=vb.Modal(10))
    # Central difference: find the stability limit from the refusal, then run below it.
    with pytest.raises(vb.ConfigError, match="time_step") as info:
        run(seed000_beam, time_step=1e-2, scheme=vb.CentralDifference())
    limit = float(re.search(r"dt <= ([0-9.eE+-]+)", str(info.value)).group(1))
    dt_cd = 1e-3 / np.ceil(1e-3 / (0.8 * limit))  # an exact divisor of 1 ms below the limit
    cd = run(seed000_beam, time_step=dt_cd, scheme=vb.CentralDifference())
    ref = fe.midspan_displacement
    peak = np.max(np.abs(ref))
    assert np.max(np.abs(modal.midspan_displacement - ref)) < 0.01 * peak
    stride = int(round(1e-3 / dt_cd))
    cd_on_grid = cd.midspan_displacement[::stride][: len(ref)]
    assert np.max(np.abs(cd_on_grid - ref)) < 0.01 * peak


def test_daf_near_one_on_smooth_road_at_low_speed(seed000_beam):
    # A 10 m/s crossing of a 1.1 Hz bridge (speed parameter ~0.04) is nearly quasi-static.
    res = run(seed000_beam, time_step=1e-3)
    assert 1.0 <= res.midspan_daf < 1.1
