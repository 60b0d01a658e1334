"""The horizontal free field at the receivers through the public Python API: the option and
its refusals (named fields), the quasi-static Boussinesq field of a slow load in x, y and z,
the symmetric case (receivers at +y and -y), the per-component metrics, the files (npz,
xarray) with units, and the particle-velocity plot."""

import os

import numpy as np
import pytest

import vbikit as vb
from vbikit.errors import ConfigError
from vbikit.receiver_field import receiver_history

EI, M, K, C = 6.4e6, 60.0, 5e7, 1.2e5          # rail on a damped Kelvin foundation
G, NU, RHO = 4.5e7, 0.25, 2000.0                # half-space: c_s = 150 m/s
KELVIN = {"type": "kelvin_rail", "bending_stiffness": EI, "mass_per_length": M,
          "foundation_stiffness": K, "foundation_damping": C}
HALF_SPACE = {"type": "half_space", "shear_modulus": G, "poisson_ratio": NU, "density": RHO,
              "smoothing_time": 0.002}
XYZ = ("x", "y", "z")


def moving_force_run(track, speed=5.0, dt=5e-4, duration=0.4, load=1e5):
    run = vb.VehicleRun(vb.MovingForce(load=load), speed=speed)
    return vb.Simulation(None, [run], time_step=dt, duration=duration,
                         scheme=vb.CentralDifference(), track=track)


def test_the_components_option_and_its_refusals():
    t = vb.Track(rail=KELVIN, ground=HALF_SPACE, receivers=[(1.0, 8.0)], receiver_components=["x", "y", "z"])
    assert t.receiver_components == XYZ
    assert vb.Track.from_spec(t.to_spec()).receiver_components == XYZ
    assert vb.Track(rail=KELVIN).receiver_components == ("z",)
    for bad in (("x", "z"), ("z", "w"), ()):
        with pytest.raises(ConfigError, match="receiver_components"):
            vb.Track(rail=KELVIN, ground=HALF_SPACE, receiver_components=bad)
    # A ground without a horizontal response (user-sampled) is refused when they are asked.
    sampled = {"type": "sampled", "distances": [0.0, 10.0, 100.0], "dt": 1e-3, "step": [0.0] * 150}
    track = vb.Track(rail=KELVIN, ground=sampled, receivers=[(1.0, 8.0)], kernel_duration=0.03,
                     ground_duration=0.04, receiver_components=XYZ)
    with pytest.raises(ConfigError) as e:
        vb.simulate(moving_force_run(track, duration=0.01))
    assert e.value.field == "track.receiver_components"


def test_slow_load_gives_the_boussinesq_field_in_x_y_z_and_the_symmetric_case():
    # A 100 kN load at 5 m/s passing receivers 8 m to either side of the track at x = 1 m:
    # quasi-static, so u_r = -(1 - 2 nu) P / (4 pi G d) toward the load, u_z down.
    track = vb.Track(rail=KELVIN, ground=HALF_SPACE, receivers=[vb.Receiver(1.0, 8.0, "left"), vb.Receiver(1.0, -8.0, "right")],
                     kernel_duration=0.03, ground_duration=2.0, source_spacing=0.02, receiver_every=10,
                     receiver_components=XYZ)
    res = vb.simulate(moving_force_run(track))
    x = res.wheel_position[::10, 0]
    dx, dy = 1.0 - x, 8.0
    d = np.hypot(dx, dy)
    radial = -1e5 * (1 - 2 * NU) / (4 * np.pi * G * d)
    scale = 1e5 * (1 - 2 * NU) / (4 * np.pi * G * 8.0)
    # Kernels of T = 2 s: the radial step response is (x3/2)(d/(c_s T))^2 = 4e-4 short of
    # static at their end (0.5 % with 0.6 s), and the moving load's field differs from the
    # static one by O((v/c_R)^2) (1.3e-3 at 5 m/s): 1.4e-3 and 1.2e-3 measured.
    ex = np.max(np.abs(res.receiver_displacement_x[:, 0] - radial * dx / d)) / scale
    ey = np.max(np.abs(res.receiver_displacement_y[:, 0] - radial * dy / d)) / scale
    assert ex < 2e-3 and ey < 2e-3, (ex, ey)
    # Symmetric about the track axis: equal vertical and along, opposite across.
    assert np.array_equal(res.receiver_velocity[:, 0], res.receiver_velocity[:, 1])
    assert np.array_equal(res.receiver_velocity_x[:, 0], res.receiver_velocity_x[:, 1])
    assert np.array_equal(res.receiver_velocity_y[:, 0], -res.receiver_velocity_y[:, 1])
    assert np.array_equal(receiver_history(res, "acceleration", "y")[:, 0], -res.receiver_acceleration_y[:, 1])


def test_metrics_files_and_plots(tmp_path):
    track = vb.Track(rail=KELVIN, ground=HALF_SPACE, receivers=[(1.0, 8.0)], kernel_duration=0.03,
                     ground_duration=0.3, source_spacing=0.02, receiver_components=XYZ)
    res = vb.simulate(moving_force_run(track, duration=0.2))
    m = res.receiver_vibration(0)
    assert set(m) == set(XYZ)
    for c in XYZ:
        assert m[c]["third_octave"].level.size > 0
        assert m[c]["max_running_rms"] > 0.0
        assert m[c]["frequency"].size == m[c]["amplitude"].size
    path = tmp_path / "run.npz"
    res.to_npz(path)
    back = vb.Result.from_npz(path) if hasattr(vb.Result, "from_npz") else vb.load_result(path)
    assert np.array_equal(back.receiver_velocity_y, res.receiver_velocity_y)
    xr = pytest.importorskip("xarray")
    ds = res.to_xarray()
    assert ds["receiver_velocity_x"].attrs.get("units") == "m/s"
    assert ds["receiver_displacement_y"].dims == ("receiver_time", "receiver")
    assert isinstance(ds, xr.Dataset)
    pytest.importorskip("matplotlib")
    png = tmp_path / "pv.png"
    res.plot_particle_velocity(str(png))
    assert os.path.getsize(png) > 1000
    res.plot_receivers(str(tmp_path / "y.png"), component="y")
    # A vertical-only run has no horizontals, and asking for their plot says so.
    z = vb.simulate(moving_force_run(vb.Track(rail=KELVIN, ground=HALF_SPACE, receivers=[(1.0, 8.0)], kernel_duration=0.03,
                                              ground_duration=0.3, source_spacing=0.02), duration=0.05))
    assert z.receiver_velocity_x.size == 0
    with pytest.raises(ConfigError, match="component"):
        z.plot_particle_velocity()
