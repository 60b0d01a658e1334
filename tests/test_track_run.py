"""A track known by its Green's functions as the carrier, through the public Python API:
closed-form references (Hetenyi's static deflection under a slowly moving load, Boussinesq's
quasi-static free field beside the track), refusals naming the field, receiver outputs in
npz / xarray / plots, the example case."""

import os

import numpy as np
import pytest

import vbikit as vb

EI, M, K, C = 6.4e6, 60.0, 5e7, 1.2e5          # rail on a damped Kelvin foundation
G, NU, RHO = 4.5e7, 0.25, 2000.0                # half-space: c_s = 150 m/s
KELVIN = {"type": "kelvin_rail", "bending_stiffness": EI, "mass_per_length": M,
          "foundation_stiffness": K, "foundation_damping": C}
HALF_SPACE = {"type": "half_space", "shear_modulus": G, "poisson_ratio": NU, "density": RHO,
              "smoothing_time": 0.002}
EXAMPLE = os.path.join(os.path.dirname(__file__), os.pardir, "examples", "rail", "tram_40kmh.toml")


def moving_force_run(track, speed=5.0, dt=2e-4, duration=0.02, load=1e5):
    run = vb.VehicleRun(vb.MovingForce(load=load), speed=speed)
    return vb.Simulation(None, [run], time_step=dt, duration=duration,
                         scheme=vb.CentralDifference(), track=track)


def test_slow_load_deflection_is_hetenyi_static():
    track = vb.Track(rail=KELVIN, kernel_duration=0.03)
    res = vb.simulate(moving_force_run(track))
    lam = (K / (4 * EI)) ** 0.25
    static = 1e5 * lam / (2 * K)                      # Hetenyi: F lambda / (2k), downward
    w = -res.deflection_under_wheel[:, 0]
    assert abs(w[0] - static) < 1e-3 * static
    assert np.ptp(w) < 1e-9 * static                   # steady from the first step


def test_free_field_of_a_slow_load_is_boussinesq():
    # A 100 kN load at 5 m/s passing a receiver 8 m beside the track: quasi-static, so the
    # peak vertical displacement is Boussinesq's P (1 - nu) / (2 pi G r) at r = 8 m.
    track = vb.Track(rail=KELVIN, ground=HALF_SPACE, receivers=[vb.Receiver(1.0, 8.0, "near")],
                     kernel_duration=0.03, ground_duration=0.3, source_spacing=0.02)
    res = vb.simulate(moving_force_run(track, dt=5e-4, duration=0.4))
    u = res.receiver_displacement[:, 0]
    bouss = 1e5 * (1 - NU) / (2 * np.pi * G * 8.0)
    # Quasi-static reference along the path: x(t) = 5 t, r(t) = sqrt((1 - x)^2 + 8^2).
    x = res.wheel_position[:, 0]
    ref = -1e5 * (1 - NU) / (2 * np.pi * G * np.hypot(1.0 - x, 8.0))
    assert res.receiver_names == ["near"]
    assert abs(u.min() + bouss) < 1e-2 * bouss, (u.min(), bouss)
    assert np.max(np.abs(u - ref)) < 1e-2 * bouss
    # velocity and acceleration are the derivatives of the displacement history
    assert np.allclose(res.receiver_velocity[1:-1, 0], np.gradient(u, res.receiver_time)[1:-1], rtol=0, atol=1e-9 * bouss / 5e-4)


def test_without_a_source_spacing_the_run_takes_the_ripple_rule_limit():
    # 2 sigma v = 2 * 2 ms * 5 m/s = 0.02 m: the default is that limit (below the 0.25 m cap),
    # never refused, and the same run as 0.02 given, bit for bit.
    def run(**spacing):
        track = vb.Track(rail=KELVIN, ground=HALF_SPACE, receivers=[(1.0, 8.0)],
                         kernel_duration=0.03, ground_duration=0.3, **spacing)
        return vb.simulate(moving_force_run(track, dt=5e-4, duration=0.1))
    a, b = run(), run(source_spacing=0.02)
    assert vb.Track(rail=KELVIN).source_spacing is None
    assert np.array_equal(a.receiver_displacement, b.receiver_displacement)
    assert np.array_equal(a.contact_force, b.contact_force)


def test_receiver_outputs_in_files_and_plots(tmp_path):
    pytest.importorskip("matplotlib")
    track = vb.Track(rail=KELVIN, ground=HALF_SPACE, receivers=[(0.0, 8.0), (0.0, -24.0)],
                     kernel_duration=0.03, ground_duration=0.3, source_spacing=0.02)
    res = vb.simulate(moving_force_run(track, dt=5e-4, duration=0.05))
    assert res.receiver_displacement.shape == (res.time.size, 2)
    p = tmp_path / "r.npz"
    res.to_npz(p)
    back = vb.Result.from_npz(p)
    assert back.receiver_names == ["r0", "r1"]
    np.testing.assert_array_equal(back.receiver_acceleration, res.receiver_acceleration)
    np.testing.assert_array_equal(back.receiver_y, [8.0, -24.0])
    res.to_csv(tmp_path / "r.csv")
    assert "receiver_displacement_r1 [m]" in open(tmp_path / "r.csv").readline()
    fig = res.plot_receivers(tmp_path / "r.png")
    assert (tmp_path / "r.png").stat().st_size > 0 and len(fig.axes) == 3
    xr = pytest.importorskip("xarray")
    ds = res.to_xarray()
    assert ds["receiver_velocity"].dims == ("receiver_time", "receiver") and list(ds["receiver"].values) == ["r0", "r1"]


def field_of(excinfo):
    return excinfo.value.field


def test_refusals_name_the_field():
    good = vb.Track(rail=KELVIN, ground=HALF_SPACE, receivers=[(0.0, 8.0)], kernel_duration=0.03, source_spacing=0.02)
    # a receiver on the track axis (the wheels run on y = 0)
    with pytest.raises(vb.ConfigError) as e:
        vb.simulate(moving_force_run(vb.Track(rail=KELVIN, ground=HALF_SPACE, receivers=[(0.0, 8.0), (3.0, 0.0)],
                                              kernel_duration=0.03, source_spacing=0.02)))
    assert field_of(e) == "track.receivers[1].y" and "singular" in e.value.rule
    # a source spacing above 2 sigma v (the ripple rule; the core's, named with its limit)
    with pytest.raises(vb.ConfigError) as e:
        vb.simulate(moving_force_run(vb.Track(rail=KELVIN, ground=HALF_SPACE, receivers=[(0.0, 8.0)],
                                              kernel_duration=0.03, source_spacing=0.05)))
    assert field_of(e) == "track.source_spacing" and e.value.value == "0.05"
    assert "at most 2 sigma |v| = 2.0000e-2 m" in e.value.rule and "ripple" in e.value.rule
    # a NaN and a non-causal sampled kernel
    d = np.array([0.0, 1.0, 2.0])
    step = np.tile(np.linspace(0.0, 1e-9, 50), (3, 1))
    bad = step.copy()
    bad[1, 7] = np.nan
    with pytest.raises(vb.ConfigError) as e:
        vb.simulate(moving_force_run(vb.Track(rail={"type": "sampled", "distances": d, "dt": 1e-3, "step": bad})))
    assert field_of(e).startswith("track.rail.step") and "finite" in e.value.rule
    bad = step + 1e-12
    with pytest.raises(vb.ConfigError) as e:
        vb.simulate(moving_force_run(vb.Track(rail={"type": "sampled", "distances": d, "dt": 1e-3, "step": bad})))
    assert field_of(e).startswith("track.rail.step") and "causal" in e.value.rule
    # a time step above the central-difference limit of the contact and the vehicle
    car = vb.QuarterCar2Dof(sprung_mass=4000.0, unsprung_mass=600.0, suspension_stiffness=4e5,
                            suspension_damping=1e4, tyre_stiffness=2e9)
    sim = vb.Simulation(None, [vb.VehicleRun(car, speed=10.0)], time_step=2e-3, duration=0.1,
                        scheme=vb.CentralDifference(), track=good)
    with pytest.raises(vb.ConfigError) as e:
        vb.simulate(sim)
    assert field_of(e) == "time_step" and "stability limit" in e.value.rule
    # receivers without a ground; a bridge and a track
    with pytest.raises(vb.ConfigError) as e:
        vb.Track(rail=KELVIN, receivers=[(0.0, 8.0)])
    assert field_of(e) == "receivers"
    with pytest.raises(vb.ConfigError) as e:  # the core's rule
        vb.validate(vb.Simulation(vb.Bridge(vb.Beam.uniform([20.0], 4, flexural_rigidity=1e9, mass_per_length=1e3)),
                                  [vb.VehicleRun(vb.MovingForce(load=1e4), speed=10.0)], time_step=1e-3, track=good))
    assert field_of(e) == "track"


def test_spec_round_trip_and_example_case():
    sim = vb.load_case(EXAMPLE)
    assert sim.track is not None and len(sim.track.receivers) == 2 and sim.n_wheels == 8
    again = vb.from_spec(vb.to_spec(sim))
    assert vb.to_json(again) == vb.to_json(sim)
    assert {r.name for r in sim.track.receivers} == {"8m", "24m"}


def test_receivers_every_k_steps_agree_with_every_step():
    # The ground is band-limited (2 ms Gaussian): computing the receivers every 4 steps
    # (forces hat-filtered onto the coarse grid) changes the free field by far less than 1 %.
    car = vb.QuarterCar2Dof(sprung_mass=4000.0, unsprung_mass=600.0, suspension_stiffness=4e5,
                            suspension_damping=1e4, tyre_stiffness=1e9)
    out = []
    for every in (1, 4):
        track = vb.Track(rail=KELVIN, ground=HALF_SPACE, receivers=[(3.0, 8.0)], kernel_duration=0.03,
                         ground_duration=0.3, receiver_every=every, source_spacing=0.04)
        sim = vb.Simulation(None, [vb.VehicleRun(car, speed=10.0)], time_step=1e-4, duration=0.4,
                            profiles=[vb.Bump(start=1.0, length=0.3, height=-1e-3)],
                            scheme=vb.CentralDifference(), track=track)
        out.append(vb.simulate(sim))
    fine, coarse = out
    assert coarse.receiver_time.size == fine.receiver_time[::4].size
    u_f, u_c = fine.receiver_displacement[::4, 0], coarse.receiver_displacement[:, 0]
    v_f = np.interp(coarse.receiver_time, fine.receiver_time, fine.receiver_velocity[:, 0])
    amp_u, amp_v = np.abs(u_f).max(), np.abs(fine.receiver_velocity).max()
    assert np.abs(u_f - u_c).max() < 2e-3 * amp_u
    assert np.abs(v_f - coarse.receiver_velocity[:, 0]).max() < 2e-2 * amp_v


def test_nonlinear_hertz_wheels_on_a_track_lift_off_and_are_flagged():
    # The tram over a 4 mm deep, 0.3 m long dip in both rails at 40 km/h on the Kelvin rail:
    # the front bogie's wheels lift off (F = 0, flagged with their first time), left and right
    # together; the linearised contact pulls instead.
    def run(contact):
        w = vb.Wagon.preset("tram_105na", contact=contact)
        sim = vb.Simulation(None, [vb.VehicleRun(w, speed=40 / 3.6, approach_length=0.0)], time_step=1e-4,
                            duration=0.4, profiles=[vb.Bump(start=1.0, length=0.3, height=-4e-3)],
                            scheme=vb.CentralDifference(), track=vb.Track(rail=KELVIN, kernel_duration=0.05))
        return vb.simulate(sim)
    res = run("nonlinear_hertz")
    assert res.contact_lost[:4].all() and not res.contact_lost[4:].any()
    assert np.all(np.isfinite(res.first_loss_time[:4]))
    np.testing.assert_array_equal(res.first_loss_time[0::2], res.first_loss_time[1::2])
    assert np.all(res.contact_force >= 0.0) and (res.contact_force[:, 0] == 0.0).any()
    assert run("linearised_hertz").contact_force.min() < 0.0


def test_parallel_receiver_sums_are_bit_identical():
    # Three receivers split across threads or summed serially: the same numbers bit for bit.
    out = []
    for parallel in (False, True):
        track = vb.Track(rail=KELVIN, ground=HALF_SPACE, receivers=[(1.0, 8.0), (1.0, -12.0), (2.0, 20.0)],
                         kernel_duration=0.03, ground_duration=0.3, source_spacing=0.04, parallel_receivers=parallel)
        out.append(vb.simulate(moving_force_run(track, speed=10.0, dt=5e-4, duration=0.2)))
    np.testing.assert_array_equal(out[0].receiver_displacement, out[1].receiver_displacement)
    assert np.abs(out[0].receiver_displacement).max() > 0.0
    with pytest.raises(vb.ConfigError) as e:
        vb.Track(rail=KELVIN, parallel_receivers="yes")
    assert field_of(e) == "parallel_receivers"
