"""A layered-soil ground (``track.ground = {type = "layered_soil", ...}``) through the public
Python API: numpy values in the nested layer tables are coerced, the core's rules name the
dotted field, and a slow load passing a receiver over identical layers gives Boussinesq's
quasi-static peak (the layered provider reproduces the half-space, see the Rust tests)."""

import numpy as np
import pytest

import vbikit as vb

KELVIN = {"type": "kelvin_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.0,
          "foundation_stiffness": 5e7, "foundation_damping": 1.2e5}
G, NU, RHO = 4.5e7, 0.25, 2000.0          # c_s = 150 m/s


def layered(**kw):
    layer = {"thickness": np.float64(2.0), "shear_wave_speed": 150.0, "poisson_ratio": NU, "density": RHO}
    d = {"type": "layered_soil", "smoothing_time": 0.005, "duration": 0.3, "max_distance": 12.0,
         "layers": [layer, dict(layer, thickness=3.0)],
         "base": {"type": "half_space", "shear_wave_speed": np.float32(150.0), "poisson_ratio": NU, "density": RHO}}
    d.update(kw)
    return d


def run(ground, duration=0.4):
    track = vb.Track(rail=KELVIN, ground=ground, receivers=[vb.Receiver(1.0, 8.0, "near")],
                     kernel_duration=0.03, ground_duration=0.3, source_spacing=0.05, receiver_every=5)
    veh = vb.VehicleRun(vb.MovingForce(load=1e5), speed=5.0)
    return vb.Simulation(None, [veh], time_step=5e-4, duration=duration, scheme=vb.CentralDifference(), track=track)


def test_numpy_values_in_layers_are_plain_in_the_spec():
    t = vb.Track(rail=KELVIN, ground=layered(), receivers=[(0.0, 8.0)])
    g = t.to_spec()["ground"]
    assert type(g["layers"][0]["thickness"]) is float and type(g["base"]["shear_wave_speed"]) is float


def test_refusals_name_the_dotted_field():
    bad = layered()
    bad["layers"][1]["poisson_ratio"] = 0.5
    with pytest.raises(vb.ConfigError) as e:
        vb.validate(run(bad))
    assert e.value.field == "track.ground.layers[1].poisson_ratio" and "0.49" in e.value.rule
    with pytest.raises(vb.ConfigError) as e:
        vb.validate(run(layered(time_step=0.004)))
    assert e.value.field == "track.ground.time_step"


def test_slow_load_over_identical_layers_is_boussinesq():
    # 100 kN at 5 m/s passing a receiver 8 m beside the track: quasi-static, so the peak is
    # Boussinesq's P (1 - nu) / (2 pi G r) at r = 8 m (as for the half-space provider; the
    # dynamic excess at 5 m/s is below 1e-2 of it there, see test_track_run.py).
    res = vb.simulate(run(layered()))
    u = res.receiver_displacement[:, 0]
    bouss = 1e5 * (1 - NU) / (2 * np.pi * G * 8.0)
    assert abs(u.min() + bouss) < 1e-2 * bouss, (u.min(), bouss)
