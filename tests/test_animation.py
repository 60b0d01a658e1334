"""Animation of a crossing: the frames carry the result's own values (the deck between the
nodes is the FE / modal solution itself, the vehicles sit at their kinematics), and the file is
written and reads back with the expected frame count (GIF through Pillow; without ffmpeg)."""

import os

import numpy as np
import pytest

import vbikit as vb
from vbikit.animation import Animation


def _short_bridge(n_el=8, length=20.0):
    return vb.Beam.uniform([length], n_el, flexural_rigidity=2e9, mass_per_length=2000.0,
                           damping=vb.Rayleigh(modes=(1, 2), ratios=(0.02, 0.02)))


def _half_car():
    return vb.HalfCar(9000, 1.75, 1.75, 500, 500, 4500, 4500, 2000, 2000, 60000, 60000)


def _run(bridge, vehicle, speed=10.0, approach=4.0, positions=None, every=1, profile=None, dt=2e-3):
    sim = vb.Simulation(bridge, [vb.VehicleRun(vehicle, speed=speed, approach_length=approach)], time_step=dt,
                        profiles=[profile or vb.Smooth()],
                        outputs=vb.Outputs(positions=positions, all_nodes=True, every=every))
    return vb.simulate(sim)


@pytest.mark.parametrize("form", ["fe", "modal"])
def test_deck_shape_between_nodes_is_the_recorded_solution(form):
    """w(x) rebuilt from nodal w and dw/dx by the core's Hermite shape functions equals the
    core's own history at points between the nodes (recorded through the structure's shape
    vector at x), for the FE and the modal bridge: the shape drawn is the solution."""
    beam = _short_bridge()
    bridge = vb.Bridge(beam) if form == "fe" else vb.Bridge(beam, vb.Modal(4))
    xs = [1.3, 7.77, 10.0, 14.2, 19.9]  # element interiors, a node, near the end
    res = _run(bridge, _half_car(), positions=xs)
    w = res.deck_shape(xs)  # all nodal rows: every = 1, so nodal_time == time
    np.testing.assert_array_equal(res.nodal_time, res.time)
    peak = np.max(np.abs(res.displacement))
    assert peak > 1e-4
    err = np.max(np.abs(w - res.displacement)) / peak
    assert err < 1e-12, err
    # At the nodes the rebuilt shape is the recorded nodal displacement, bit for bit.
    np.testing.assert_array_equal(res.deck_shape(res.node_x), res.nodal_displacement)


def test_frames_carry_the_recorded_values():
    """Each frame is at a recorded instant; its deck shape at the nodes is the nodal
    displacement at that instant, and the drawn deck line is that shape times the
    exaggeration; the frame rate decimates a long run (one frame per 0.1 s of run here)."""
    res = _run(vb.Bridge(_short_bridge()), _half_car(), every=5)
    an = Animation(res, fps=10.0)
    duration = res.nodal_time[-1] - res.nodal_time[0]
    assert an.n_frames == int(np.floor(duration / 0.1 + 1e-9)) + 1
    e = an.exaggeration
    for i in range(0, an.n_frames, 3):
        f = an.frame(i)
        assert f.time == res.nodal_time[f.nodal_index] == res.time[f.index]
        at_nodes = np.searchsorted(f.x, res.node_x)
        np.testing.assert_array_equal(f.x[at_nodes], res.node_x)
        np.testing.assert_array_equal(f.w[at_nodes], res.nodal_displacement[f.nodal_index])
        an.draw(i)
        xd, yd = an.artists["deck"].get_data()
        np.testing.assert_array_equal(np.asarray(yd)[at_nodes], e * res.nodal_displacement[f.nodal_index])
        np.testing.assert_array_equal(np.asarray(f.force), res.contact_force[f.index])
    # frames are 0.1 s apart in run time (each at the recorded instant nearest)
    times = np.array([an.frame(i).time for i in range(an.n_frames)])
    np.testing.assert_allclose(np.diff(times), 0.1, atol=1e-9)


def test_vehicle_drawn_at_its_kinematics():
    """Wheels at x = v t - approach (front) and 3.5 m behind (rear), as constant-speed
    kinematics give; the axles at their drawing height plus the unsprung DOF times the
    exaggeration; the body above each wheel at bounce +- 1.75 pitch (the half car's geometry);
    the tyre spring ends on the road plus the deck under the wheel; speed 10 m/s."""
    v, a = 10.0, 4.0
    road = vb.Bump(start=11.0, length=2.0, height=0.01)
    res = _run(vb.Bridge(_short_bridge()), _half_car(), speed=v, approach=a, every=10, profile=road)
    an = Animation(res, fps=25.0)
    e = an.exaggeration
    veh = res.vehicles[0]
    for i in range(0, an.n_frames, 4):
        f = an.frame(i)
        t = f.time
        np.testing.assert_allclose(f.wheel_x, [v * t - a, v * t - a - 3.5], atol=1e-9)
        np.testing.assert_allclose(f.speed, [v], rtol=1e-9)
        q = veh.displacement[f.index]
        bounce, pitch, zf, zr = q
        np.testing.assert_array_equal(f.axle, [zf, zr])
        np.testing.assert_allclose(f.body, [bounce + 1.75 * pitch, bounce - 1.75 * pitch], rtol=1e-12, atol=1e-15)
        an.draw(i)
        for g, tyre, susp, axle in an.artists["wheels"]:
            xa, ya = axle.get_data()
            assert xa[0] == f.wheel_x[g.j]
            assert ya[0] == pytest.approx(an.tyre_height + e * f.axle[g.j], rel=1e-14)
            ty = np.asarray(tyre.get_data()[1])
            assert ty[0] == pytest.approx(e * (res.deflection_under_wheel[f.index, g.j] + res.road_input[f.index, g.j]))
            assert ty[-1] == ya[0]
            sy = np.asarray(susp.get_data()[1])
            assert sy[-1] == pytest.approx(an.body_base(f.body[g.j]), rel=1e-14)
    # the road drawn is the profile: under each wheel it is the recorded road input
    r_at, _, _ = vb.evaluate_profile(road, res.wheel_position)
    np.testing.assert_allclose(r_at, res.road_input, atol=1e-12)


def test_gif_written_and_read_back_without_ffmpeg(tmp_path, monkeypatch):
    """An MP4 request on a machine without ffmpeg writes an animated GIF through Pillow (with
    a warning) holding exactly the animation's frames."""
    PIL = pytest.importorskip("PIL.Image")
    from matplotlib import animation
    monkeypatch.setattr(animation.writers, "is_available", lambda name: False if name == "ffmpeg" else True)
    res = _run(vb.Bridge(_short_bridge(n_el=6)), vb.QuarterCar2Dof(900, 100, 4e4, 1e3, 5e5), speed=20.0, every=10)
    an = Animation(res, fps=5.0)
    with pytest.warns(UserWarning, match="ffmpeg"):
        out = an.save(tmp_path / "crossing.mp4", dpi=40)
    assert out == os.fspath(tmp_path / "crossing.gif") and os.path.getsize(out) > 0
    with PIL.open(out) as im:
        assert im.n_frames == an.n_frames >= 5


def test_cli_run_animate(tmp_path):
    """``vbikit run CASE --animate PATH`` records the nodal histories at about the frame rate
    and writes the animation (a GIF: no ffmpeg here, or asked for by extension)."""
    PIL = pytest.importorskip("PIL.Image")
    from vbikit.cli import main
    case = tmp_path / "short.toml"
    case.write_text("""
name = "short"
time_step = 2e-3
[bridge.beam]
spans = [15.0]
elements_per_span = 6
flexural_rigidity = 2e9
mass_per_length = 2000.0
[[vehicles]]
speed = 15.0
[vehicles.vehicle]
type = "quarter_car_1"
mass = 1000.0
stiffness = 4e5
""")
    gif = tmp_path / "anim" / "short.gif"
    code = main(["run", str(case), "--out", str(tmp_path / "out"), "--no-plot", "--animate", str(gif), "--fps", "8"])
    assert code == 0
    res = vb.Result.from_npz(tmp_path / "out" / "short.npz")
    assert res.nodal_time.size > 1 and np.allclose(np.diff(res.nodal_time), 1 / 8 - (1 / 8) % 2e-3, atol=1e-9)
    with PIL.open(gif) as im:
        assert im.n_frames == Animation(res, fps=8.0).n_frames


def test_rigid_road_frames_follow_the_run_and_the_profile():
    """Without a bridge the frames are instants of ``time``; the 2-DOF quarter car's wheel is
    at v t - approach, its tyre on the profile, its body above the axle at the sprung DOF."""
    road = vb.Bump(start=3.0, length=2.0, height=0.02)
    car = vb.QuarterCar2Dof(900, 100, 4e4, 1e3, 5e5)
    sim = vb.Simulation(None, [vb.VehicleRun(car, speed=5.0, approach_length=2.0)], time_step=1e-3, profiles=[road],
                        duration=2.0)
    res = vb.simulate(sim)
    an = Animation(res, fps=10.0)
    assert an.n_frames == 21 and an.nodal_indices[0] == -1
    e = an.exaggeration
    for i in range(an.n_frames):
        f = an.frame(i)
        assert f.time == res.time[f.index] == pytest.approx(0.1 * i, abs=1e-12)
        assert f.wheel_x[0] == pytest.approx(5.0 * f.time - 2.0, abs=1e-9)
        r, _, _ = vb.evaluate_profile(road, f.wheel_x)
        assert f.contact[0] == pytest.approx(float(r[0]), abs=1e-15)
        sprung, unsprung = res.vehicles[0].displacement[f.index]
        assert (f.axle[0], f.body[0]) == (unsprung, pytest.approx(sprung, rel=1e-14, abs=1e-18))
    an.draw(12)
    g, tyre, susp, axle = an.artists["wheels"][0]
    f = an.frame(12)
    assert np.asarray(susp.get_data()[1])[-1] == pytest.approx(an.body_base(f.body[0]), rel=1e-14)
    assert np.asarray(axle.get_data()[1])[0] == pytest.approx(an.tyre_height + e * f.axle[0], rel=1e-14)


def test_refusals_name_the_field():
    beam = _short_bridge(n_el=4)
    sim = vb.Simulation(vb.Bridge(beam), [vb.VehicleRun(vb.QuarterCar1Dof(1000, 4e5), speed=20.0)], time_step=5e-3)
    res = vb.simulate(sim)
    with pytest.raises(vb.ConfigError) as err:
        Animation(res)
    assert err.value.field == "outputs.all_nodes"
    res = _run(vb.Bridge(beam), vb.QuarterCar1Dof(1000, 4e5), speed=20.0, every=10)
    for kw, field in [({"fps": 0.0}, "fps"), ({"time_window": (5.0, 1.0)}, "time_window"),
                      ({"exaggeration": -1.0}, "exaggeration")]:
        with pytest.raises(vb.ConfigError) as err:
            Animation(res, **kw)
        assert err.value.field == field
    with pytest.raises(vb.ConfigError) as err:
        Animation(res, fps=2.0).save("crossing.avi")
    assert err.value.field == "path"


def test_rail_view_draws_the_track_run_values(tmp_path, monkeypatch):
    # A moving force on a Kelvin rail over a half-space with two receivers: every frame
    # carries the recorded rail deflection under the wheel and the receivers' velocity at the
    # recorded receiver time nearest the frame; the GIF is written without ffmpeg.
    pytest.importorskip("PIL")
    from matplotlib import animation as mpl_animation
    kelvin = {"type": "kelvin_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.0,
              "foundation_stiffness": 5e7, "foundation_damping": 1.2e5}
    ground = {"type": "half_space", "shear_modulus": 4.5e7, "poisson_ratio": 0.25, "density": 2000.0,
              "smoothing_time": 0.002}
    track = vb.Track(rail=kelvin, ground=ground, receivers=[vb.Receiver(1.0, 8.0, "near"), vb.Receiver(2.0, 24.0, "far")],
                     kernel_duration=0.03, ground_duration=0.3, source_spacing=0.04, receiver_every=3)
    sim = vb.Simulation(None, [vb.VehicleRun(vb.MovingForce(load=1e5), speed=10.0)], time_step=5e-4, duration=0.3,
                        scheme=vb.CentralDifference(), track=track)
    res = vb.simulate(sim)
    an = vb.animation.Animation(res, fps=20)
    assert an.has_track and an.n_frames == 7
    for i in range(an.n_frames):
        f = an.frame(i)
        np.testing.assert_array_equal(f.rail_deflection, res.deflection_under_wheel[f.index])
        k = f.receiver_index
        assert abs(res.receiver_time[k] - f.time) <= 0.5 * 3 * 5e-4 + 1e-12
        np.testing.assert_array_equal(f.receiver_velocity, res.receiver_velocity[k])
    an.draw(4)
    marks = an.artists["rail_marks"].get_ydata()
    np.testing.assert_allclose(marks, an.exaggeration * res.deflection_under_wheel[an.frame(4).index], rtol=1e-15)
    np.testing.assert_allclose(an.artists["receiver_marks"].get_ydata(), an.frame(4).receiver_velocity * 1e3, rtol=1e-15)
    monkeypatch.setattr(mpl_animation.writers, "is_available", lambda name: False)
    out = an.save(tmp_path / "rail.gif")
    from PIL import Image
    with Image.open(out) as im:
        assert im.n_frames == an.n_frames


def test_cli_animate_refuses_a_zero_time_step_as_a_config_error(tmp_path):
    # The frame spacing divides by the time step: the core's rule comes first (exit 2, the
    # field named), not a ZeroDivisionError.
    import subprocess
    import sys
    case = tmp_path / "zero_dt.toml"
    case.write_text(
        'time_step = 0.0\n[bridge.beam]\nnode_x = [0.0, 5.0, 10.0]\nflexural_rigidity = 1e9\n'
        'mass_per_length = 1000.0\nsupports = [{node = 0, type = "pinned"}, {node = 2, type = "pinned"}]\n'
        '[[vehicles]]\nspeed = 10.0\n[vehicles.vehicle]\ntype = "moving_force"\nload = 1e4\n')
    p = subprocess.run([sys.executable, "-m", "vbikit", "run", str(case), "--animate", str(tmp_path / "a.gif"),
                        "--out", str(tmp_path)], capture_output=True, text=True)
    assert p.returncode == 2, p.stderr
    assert "time_step" in p.stderr and "ZeroDivisionError" not in p.stderr
