"""One schema (issue 9 item 5): the rules and formulas live in the core, Python reaches them
through `validate` and the core's checks, and keeps the dotted field names."""

import inspect
import math

import numpy as np
import pytest

import vbikit as vb
from vbikit import roads, simulation, structure, vehicles
from vbikit.errors import ConfigError


def test_python_keeps_no_copy_of_the_moved_rules():
    assert not hasattr(structure, "_check_not_mechanism")
    assert "cholesky" not in inspect.getsource(vehicles)
    assert "must not exceed the duration" not in inspect.getsource(simulation)
    assert "the number of beam DOFs" not in inspect.getsource(structure)
    src = inspect.getsource(roads)
    assert "0.8245" not in src and "4.032e-7" not in src  # the rail spectra's constants


def test_the_mechanism_rule_is_the_cores_and_still_names_supports():
    with pytest.raises(ConfigError, match=r"^supports = .*mechanism"):
        vb.Beam(np.linspace(0, 4, 5), 1e9, 1e3, [vb.Pinned(0)])
    with pytest.raises(ConfigError, match=r"^bridge\.beam\.supports = .*mechanism"):
        vb.from_spec({"time_step": 1e-3, "bridge": {"beam": {
            "node_x": [0.0, 1.0, 2.0], "flexural_rigidity": 1e9, "mass_per_length": 1e3,
            "supports": [{"node": 0, "type": "pinned"}]}},
            "vehicles": [{"speed": 10.0, "vehicle": {"type": "moving_force", "load": 1e3}}]})


def test_the_vehicle_models_rules_are_the_cores():
    wheel = vb.Wheel(0.0, dof=0, tyre_stiffness=1e6)
    with pytest.raises(ConfigError, match=r"^mass = .*positive definite"):
        vb.GenericVehicle([[0.0]], [[0.0]], [[0.0]], [0.0], (wheel,))


def test_target_psds_come_from_the_core_and_match_the_published_forms():
    n = np.array([0.02, 0.1, 0.5, 2.0])
    iso = vb.Iso8608(length=100.0, class_="D", waviness=2.5)
    # ISO 8608: Gd(n) = Gd(n0) (n / n0)^-w, class D Gd(n0) = 1024e-6 m^3.
    assert iso.target_psd(n) == pytest.approx(1024e-6 * (n / 0.1) ** -2.5, rel=1e-12)
    # FRA class 4 (A_v = 0.5376 cm^2 rad/m, Omega_c = 0.8245 rad/m, k = 0.25), cm^2/(rad/m)
    # one-sided in Omega = 2 pi n, to m^3: 2 pi 1e-4 S_v(2 pi n).
    rail = vb.RailIrregularity(length=100.0, class_=4)
    om = 2 * math.pi * n
    fra = 2 * math.pi * 1e-4 * 0.25 * 0.5376 * 0.8245 ** 2 / (om ** 2 * (om ** 2 + 0.8245 ** 2))
    assert rail.target_psd(n) == pytest.approx(fra, rel=1e-12)
    # German high disturbance: A_v = 1.080e-6, Omega_c = 0.8246, Omega_r = 0.0206 rad/m.
    ger = vb.RailIrregularity(length=100.0, spectrum="german_high")
    g = 2 * math.pi * 1.080e-6 * 0.8246 ** 2 / ((om ** 2 + 0.0206 ** 2) * (om ** 2 + 0.8246 ** 2))
    assert ger.target_psd(n) == pytest.approx(g, rel=1e-12)
    # Seed 004 noise as a spatial PSD: v * 2 g0 v / (f0^2 + (n v)^2).
    fwn = vb.FilteredWhiteNoise(g0=6e-6, speed=5.0, f0=0.06, dt=1e-2, duration=10.0)
    assert fwn.target_psd(n) == pytest.approx(5.0 * 2 * 6e-6 * 5.0 / (0.06 ** 2 + (n * 5.0) ** 2), rel=1e-12)


def test_the_default_duration_is_the_cores():
    # The half car at 10 m/s over 100 m: front axle 1.75 m ahead, rear 1.75 m behind the CG.
    sim = vb.cases.half_car_100m_bridge()
    assert sim.estimated_duration() == pytest.approx((100.0 + 3.5) / 10.0)
    assert sim.estimated_steps() == 10350


def test_modal_n_modes_bound_is_checked_once_in_the_core():
    beam = vb.Beam.uniform([10.0], 2, 1e9, 100.0)  # 3 nodes, pinned-pinned: 4 free DOFs
    bridge = vb.Bridge(beam, vb.Modal(5))          # accepted by the configuration class
    sim = vb.Simulation(bridge, [vb.VehicleRun(vb.MovingForce(1e3), 10.0)], 1e-3)
    with pytest.raises(ConfigError, match=r"^bridge\.form\.n_modes = '5': .*\(4\)"):
        vb.validate(sim)


# --- the result's arrays come from the core's table (names, dims, units) ----------------------

def _core_table():
    core = pytest.importorskip("vbikit._core")
    from vbikit.spec import to_json
    sim = vb.Simulation(vb.Bridge(vb.Beam.uniform([20.0], 8, 1e10, 1e4)),
                        [vb.VehicleRun(vb.cases.half_car_100m_bridge().vehicles[0].vehicle, 10.0)], 2e-3,
                        duration=0.2)
    return core.simulate(to_json(sim), None)


def test_known_fields_agree_with_the_cores_table():
    from vbikit.result_schema import KNOWN_FIELDS
    raw = _core_table()
    dims, units = raw["_dims"], raw["_units"]
    fields = {n for n in dims if not n.startswith("vehicles[") and
              not (n.rpartition(".")[0] in dims and n.rpartition(".")[0] != "deck_peak")}
    assert set(KNOWN_FIELDS) == fields
    for name, f in KNOWN_FIELDS.items():
        assert (f.dims, f.unit) == (tuple(dims[name]), units[name]), name


def test_an_array_the_core_adds_appears_with_its_unit_everywhere(tmp_path):
    from vbikit.results import Result
    raw = dict(_core_table())
    n_t, n_w = raw["contact_force"].shape
    raw["tyre_deflection"] = np.arange(n_t * n_w, dtype=float).reshape(n_t, n_w) * 1e-6
    raw["axle_count"] = 2
    raw["_dims"] = dict(raw["_dims"], tyre_deflection=("time", "wheel"), axle_count=())
    raw["_units"] = dict(raw["_units"], tyre_deflection="m", axle_count="")
    r = Result.from_dict(raw)
    np.testing.assert_array_equal(r.tyre_deflection, raw["tyre_deflection"])
    assert r.units["tyre_deflection"] == "m" and r.dims["tyre_deflection"] == ("time", "wheel")
    assert r.axle_count == 2 and "tyre_deflection" not in r.extra
    assert "tyre_deflection_w1 [m]" in r.csv_columns()
    r.to_csv(tmp_path / "r.csv")
    header = (tmp_path / "r.csv").read_text().splitlines()[0].split(",")
    table = np.loadtxt(tmp_path / "r.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(table[:, header.index("tyre_deflection_w1 [m]")], raw["tyre_deflection"][:, 1])
    r.to_npz(tmp_path / "r.npz")
    with np.load(tmp_path / "r.npz") as z:
        meta = {str(n): (str(u), str(d)) for n, u, d in zip(z["field_names"], z["field_units"], z["field_dims"])}
    assert meta["tyre_deflection"] == ("m", "time,wheel")
    back = Result.from_npz(tmp_path / "r.npz")
    np.testing.assert_array_equal(back.tyre_deflection, r.tyre_deflection)
    assert back.units["tyre_deflection"] == "m" and back.dims["tyre_deflection"] == ("time", "wheel")
    assert back.axle_count == 2
    xr = pytest.importorskip("xarray")
    ds = r.to_xarray()
    assert isinstance(ds, xr.Dataset)
    assert ds["tyre_deflection"].dims == ("time", "wheel") and ds["tyre_deflection"].attrs["units"] == "m"


def test_results_module_keeps_no_hand_list_of_units():
    from vbikit import results
    src = inspect.getsource(results)
    assert '"contact_force": "N"' not in src and '"m/s^2"' not in src


# --- the run-level rules are the core's only --------------------------------------------------

def _bridge_run(*runs, **kw):
    return vb.Simulation(vb.cases.half_car_100m_bridge().bridge, list(runs), kw.pop("time_step", 1e-3), **kw)


def _car(**kw):
    return vb.VehicleRun(vb.cases.half_car_10t(), 10.0, **kw)


# (what is refused, a builder of it): each builds in Python (no copy of the rule there) and
# the core's validate refuses it naming the field.
CORE_RULES = [
    ("outputs.every", lambda: _bridge_run(_car(), outputs=vb.Outputs(every=0))),
    ("outputs.history_every", lambda: _bridge_run(_car(), outputs=vb.Outputs(history_every=0))),
    ("outputs.positions[1]", lambda: _bridge_run(_car(), outputs=vb.Outputs([50.0, 120.0]))),
    ("outputs.positions", lambda: vb.Simulation(None, [_car()], 1e-3, duration=1.0, outputs=vb.Outputs([5.0]))),
    ("vehicles[0].wheel_profiles", lambda: _bridge_run(_car(wheel_profiles=(0,)))),
    ("vehicles[0].wheel_profiles[1]", lambda: _bridge_run(_car(wheel_profiles=(0, 1)))),
    ("vehicles[0].direction", lambda: _bridge_run(_car(direction=2))),
    ("vehicles[0].entry_time", lambda: _bridge_run(_car(entry_time=-1.0))),
    ("vehicles[0].approach_length", lambda: _bridge_run(_car(approach_length=-1.0))),
    ("vehicles[0].speed.time[1]", lambda: _bridge_run(vb.VehicleRun(vb.cases.half_car_10t(),
                                                                    vb.SpeedHistory([0.0, 0.0], [10.0, 12.0])))),
    ("vehicles[0].speed.speed[0]", lambda: _bridge_run(vb.VehicleRun(vb.cases.half_car_10t(),
                                                                     vb.SpeedHistory([0.0, 1.0], [-1.0, 12.0])))),
    ("vehicles[0].speed.speed", lambda: _bridge_run(vb.VehicleRun(vb.cases.half_car_10t(),
                                                                  vb.SpeedHistory([0.0, 1.0], [0.0, 0.0])))),
    ("vehicles", lambda: _bridge_run()),
    ("scheme.gamma", lambda: _bridge_run(_car(), scheme=vb.Newmark(0.4, 0.25))),
    ("scheme.beta", lambda: _bridge_run(_car(), scheme=vb.Newmark(0.5, -0.1))),
    ("time_step", lambda: _bridge_run(_car(), time_step=0.0)),
    ("duration", lambda: _bridge_run(_car(), duration=-1.0)),
    ("duration", lambda: vb.Simulation(None, [vb.VehicleRun(vb.MovingForce(1e3), 10.0)], 1e-3)),
    ("memory_limit", lambda: _bridge_run(_car(), memory_limit=-1.0)),
    ("bridge.form.n_modes", lambda: vb.Simulation(vb.Bridge(vb.cases.half_car_100m_bridge().bridge.beam, vb.Modal(0)),
                                                  [_car()], 1e-3)),
]


@pytest.mark.parametrize("field,build", CORE_RULES, ids=[f for f, _ in CORE_RULES])
def test_run_rules_are_checked_once_in_the_core(field, build):
    sim = build()  # a Python copy of the rule would refuse here
    pytest.importorskip("vbikit._core")
    with pytest.raises(ConfigError) as e:
        vb.validate(sim)
    assert e.value.field == field and e.value.rule


def test_the_default_duration_on_a_rigid_road_is_the_cores():
    # No deck: the core runs until the vehicle has travelled its wheelbase (3.5 m at 10 m/s).
    pytest.importorskip("vbikit._core")
    sim = vb.Simulation(None, [_car()], 1e-3)
    assert sim.estimated_duration() == pytest.approx(0.35)


def test_simulation_module_keeps_no_copy_of_the_run_rules():
    src = inspect.getsource(simulation)
    for text in ("profile index out of range", "needs a duration", "no bridge to record", "must lie on the deck",
                 "must be +1 or -1", "must be strictly increasing", "a run has either a bridge or a track",
                 "needs at least one vehicle", "needs one profile index per wheel"):
        assert text not in src, text


# --- the parts' rules are the core's: with the core's part check switched off, nothing in
# Python refuses them (a copy put back would), and with it on, the core names the field ------

_HALF_CAR = dict(sprung_mass=9000.0, front_distance=1.75, rear_distance=1.75, front_unsprung_mass=500.0,
                 rear_unsprung_mass=500.0, front_suspension_stiffness=4500.0, rear_suspension_stiffness=4500.0,
                 front_suspension_damping=2000.0, rear_suspension_damping=2000.0, front_tyre_stiffness=6e4,
                 rear_tyre_stiffness=6e4)
_KELVIN = {"type": "kelvin_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.0,
           "foundation_stiffness": 2.5e7, "foundation_damping": 5e4}
_M, _Z = np.diag([1000.0, 100.0]), np.zeros((2, 2))
_W = vb.Wheel(0.0, dof=1, tyre_stiffness=1e5)
PART_RULES = [
    ("node_x[2]", lambda: vb.Beam([0.0, 1.0, 1.0, 2.0], 1e9, 1e3, [vb.Pinned(0), vb.Pinned(3)])),
    ("node_x[0]", lambda: vb.Beam([1.0, 2.0], 1e9, 1e3, [vb.Fixed(0)])),
    ("mass_per_length", lambda: vb.Beam([0.0, 1.0, 2.0], 1e9, [3000.0], [vb.Pinned(0), vb.Pinned(2)])),
    ("mass_per_length[1]", lambda: vb.Beam([0.0, 1.0, 2.0], 1e9, [3e3, -1.0], [vb.Pinned(0), vb.Pinned(2)])),
    ("supports[1].node", lambda: vb.Beam([0.0, 1.0, 2.0], 1e9, 1e3, [vb.Pinned(0), vb.Pinned(3)])),
    ("supports[1].stiffness", lambda: vb.Beam([0.0, 1.0, 2.0], 1e9, 1e3, [vb.Pinned(0), vb.VerticalSpring(2, -1.0)])),
    ("damping.modes[0]", lambda: vb.Beam.uniform([20.0], 4, 1e9, 1e3, damping=vb.Rayleigh((0, 2)))),
    ("damping.ratios[1]", lambda: vb.Beam.uniform([20.0], 4, 1e9, 1e3, damping=vb.Rayleigh((1, 2), (0.02, 1.5)))),
    ("damping.modes", lambda: vb.Beam.uniform([20.0], 4, 1e9, 1e3, damping=vb.Rayleigh((2, 2)))),
    ("damping.stiffness_coefficient",
     lambda: vb.Beam.uniform([20.0], 4, 1e9, 1e3, damping=vb.RayleighCoefficients(0.1, -1e-4))),
    ("stiffness", lambda: vb.GenericVehicle(_M, _Z, np.array([[1.0, 2.0], [0.0, 1.0]]), [0, 0], [_W])),
    ("damping", lambda: vb.GenericVehicle(_M, np.zeros((3, 3)), _Z, [0, 0], [_W])),
    ("gravity_load", lambda: vb.GenericVehicle(_M, _Z, _Z, [0.0], [_W])),
    ("wheels", lambda: vb.GenericVehicle(_M, _Z, _Z, [0, 0], [])),
    ("wheels[0].dof", lambda: vb.GenericVehicle(_M, _Z, _Z, [0, 0], [vb.Wheel(0.0, dof=2, tyre_stiffness=1e5)])),
    ("wheels[1].x_offset", lambda: vb.GenericVehicle(_M, _Z, _Z, [0, 0], [vb.Wheel(-1.0, dof=1, tyre_stiffness=1e5),
                                                                         vb.Wheel(1.0, dof=0, tyre_stiffness=1e5)])),
    ("wheels[0].tyre_stiffness", lambda: vb.GenericVehicle(_M, _Z, _Z, [0, 0], [vb.Wheel(0.0, dof=1)])),
    ("wheels[0].tyre_stiffness", lambda: vb.GenericVehicle(_M, _Z, _Z, [0, 0], [vb.Wheel(0.0, tyre_stiffness=1e5)])),
    ("dof_names", lambda: vb.GenericVehicle(_M, _Z, _Z, [0, 0], [_W], dof_names=("a",))),
    ("mass", lambda: vb.QuarterCar1Dof(0.0, 1e4)),
    ("tyre_damping", lambda: vb.QuarterCar2Dof(4500.0, 500.0, 1e5, 1e3, 1e6, -1.0)),
    ("sprung_mass", lambda: vb.HalfCar(**dict(_HALF_CAR, sprung_mass=-9000.0))),
    ("load", lambda: vb.MovingForce(0.0)),
    ("mass", lambda: vb.MovingMass(-1.0)),
    ("axle_offsets[1]", lambda: vb.RigidTruck(2e4, 1e5, [-2.0, 3.0], 500.0, 1e6, 1e4, 2e6)),
    ("unsprung_masses", lambda: vb.RigidTruck(2e4, 1e5, [3.0, -2.0], [500.0], 1e6, 1e4, 2e6)),
    # profiles, roads, the track, a constant speed ("profile", "track", "speed" part checks)
    ("elevation", lambda: vb.Sampled([0.0], spacing=0.2)),
    ("x", lambda: vb.Sampled([0.0, 1.0])),
    ("spacing", lambda: vb.Sampled([0.0, 1.0], x=[0.0, 1.0], spacing=0.2)),
    ("x", lambda: vb.Sampled([0.0, 1.0], x=[0.0, 1.0, 2.0])),
    ("x[1]", lambda: vb.Sampled([0.0, 1.0], x=[1.0, 0.5])),
    ("spacing", lambda: vb.Sampled([0.0, 1.0], spacing=-0.2)),
    ("length", lambda: vb.Ramp(0.0, 0.0, 0.01)),
    ("length", lambda: vb.Bump(0.0, -1.0, 0.01)),
    ("parts", lambda: vb.Sum(())),
    ("gd_n0", lambda: vb.Iso8608(100.0, gd_n0=-1e-6)),
    ("class", lambda: vb.Iso8608(100.0)),
    ("class", lambda: vb.Iso8608(100.0, class_="Z")),
    ("n0", lambda: vb.Iso8608(100.0, "C", n0=0.0)),
    ("n_min", lambda: vb.Iso8608(100.0, "C", n_min=2.0, n_max=1.0)),
    ("n_max", lambda: vb.Iso8608(100.0, "C", n_max=-1.0)),
    ("length", lambda: vb.Iso8608(-1.0, "C")),
    ("spacing", lambda: vb.Iso8608(100.0, "C", spacing=0.2)),
    ("spacing", lambda: vb.Iso8608(100.0, "C", method="fft")),
    ("spacing", lambda: vb.Iso8608(100.0, "C", spacing=0.05, method="harmonic_exact")),
    ("n_harmonics", lambda: vb.Iso8608(100.0, "C", n_harmonics=0)),
    ("track.coherence.value", lambda: vb.Iso8608(100.0, "C", track={"side": "right", "coherence": {"type": "constant", "value": 1.2}})),
    ("track.coherence.n_c", lambda: vb.Iso8608(100.0, "C", track={"side": "right", "coherence": {"type": "exponential", "n_c": 0.0}})),
    ("track.coherence", lambda: vb.Iso8608(100.0, "C", track={"side": "left", "coherence": {"type": "identical"}})),
    ("class", lambda: vb.RailIrregularity(100.0, class_=7)),
    ("class", lambda: vb.RailIrregularity(100.0)),
    ("class", lambda: vb.RailIrregularity(100.0, "german_low", class_=1)),
    ("s_omega0", lambda: vb.DeckRoughness(100.0, s_omega0=-1.0)),
    ("omega0", lambda: vb.DeckRoughness(100.0, omega0=0.0)),
    ("g0", lambda: vb.FilteredWhiteNoise(0.0, 5.0, 0.06, 0.01, 20.0)),
    ("dt", lambda: vb.FilteredWhiteNoise(6e-6, 5.0, 0.06, 1.0, 2.0)),
    ("depth", lambda: vb.DippedJoint(1.0, -1e-3, 1.0)),
    ("radius", lambda: vb.WheelIrregularity(-0.45)),
    ("orders[0]", lambda: vb.WheelIrregularity(0.45, orders=(0,), amplitudes=(1e-4,))),
    ("amplitudes", lambda: vb.WheelIrregularity(0.45, orders=(1, 2), amplitudes=(1e-4,))),
    ("phases", lambda: vb.WheelIrregularity(0.45, orders=(1,), amplitudes=(1e-4,), phases=(0.0, 1.0))),
    ("flats[0].length", lambda: vb.WheelIrregularity(0.45, flats=({"length": 3.0},))),
    ("flats[0].length", lambda: vb.WheelIrregularity(0.45, flats=({"length": -0.05},))),
    ("length", lambda: vb.ContactPatch(vb.Sampled([0.0, 0.0], spacing=1.0), -0.1)),
    ("spacing", lambda: vb.ContactPatch(vb.Sampled([0.0, 0.0], spacing=1.0), 0.1, spacing=0.05)),
    ("kernel_duration", lambda: vb.Track(rail=_KELVIN, kernel_duration=0.0)),
    ("source_spacing", lambda: vb.Track(rail=_KELVIN, source_spacing=-0.25)),
    ("receiver_every", lambda: vb.Track(rail=_KELVIN, receiver_every=0)),
    ("receivers", lambda: vb.Track(rail=_KELVIN, receivers=[(0.0, 8.0)])),
    ("speed", lambda: vb.VehicleRun(vb.MovingForce(1e3), 0.0)),
    ("speed", lambda: vb.VehicleRun(vb.MovingForce(1e3), -10.0)),
    ("wagons", lambda: vb.Train([], speed=10.0)),
    ("wagons[0].offset", lambda: vb.Train([(_wagon(), -1.0)], speed=10.0)),
    ("approach_length", lambda: vb.Train([(_wagon(), 0.0)], speed=10.0, approach_length=-1.0)),
]


def _wagon():
    return vb.Wagon.preset("manchester_benchmark")


@pytest.mark.parametrize("field,build", PART_RULES, ids=[f"{k}-{f}" for k, (f, _) in enumerate(PART_RULES)])
def test_part_rules_are_checked_once_in_the_core(field, build, monkeypatch):
    from vbikit import _checks
    with monkeypatch.context() as m:
        m.setattr(_checks, "core_check", lambda kind, obj, **kw: None)
        build()  # a Python copy of the rule would refuse here
    pytest.importorskip("vbikit._core")
    with pytest.raises(ConfigError) as e:
        build()
    assert e.value.field == field and e.value.rule


def test_the_wagons_ranges_are_the_cores(monkeypatch):
    import dataclasses
    from vbikit import _checks
    pytest.importorskip("vbikit._core")
    w = vb.Wagon.preset("manchester_benchmark")
    with monkeypatch.context() as m:
        m.setattr(_checks, "core_check", lambda kind, obj, **kw: None)
        dataclasses.replace(w, wheelset_mass=-1.0, primary_damping=-1.0)  # no copy in Python
    with pytest.raises(ConfigError) as e:
        dataclasses.replace(w, primary_damping=-1.0)
    assert e.value.field == "primary_damping"


def test_the_torsion_of_the_semi_analytical_solver_is_the_cores():
    t = vb.Torsion(1e10, 1e4, 0, damping_ratio=1.5)  # builds: the rules are the core's
    assert t.n_modes == 0
    src = inspect.getsource(simulation.Torsion)
    assert "positive" not in src and "non_negative" not in src


def test_the_profile_track_speed_train_and_vibration_modules_keep_no_range_rule():
    # Python coerces types there (numbers, finite values as JSON carries them, integers in the
    # core's ranges, tags); every range and consistency rule is the core's (PART_RULES above).
    from vbikit import profiles, track, train, vibration
    for module in (profiles, roads, track, simulation, train, vibration):
        src = inspect.getsource(module)
        for helper in ("ck.positive(", "ck.non_negative(", "per_item("):
            assert helper not in src, (module.__name__, helper)
    texts = {
        profiles: ("a sampled profile needs at least 2 samples", "exactly one of x and spacing", "must be strictly increasing",
                   "a sum needs at least one profile", "needs one value per sample"),
        roads: ("must be < n_max", "cannot resolve the band", "must be in [0, 1]", "applies to the right track only",
                "unknown FRA class", "the German spectra have no class", "fewer than 4 samples", "the fft method needs",
                "must be < the circumference", "needs one amplitude per order",
                "needs one phase per order", "must be <= length / 4", "give an ISO 8608 class"),
        track: ("receivers need a ground",),
        simulation: ("never moves",),
        train: ("a train needs at least one wagon",),
    }
    for module, rules in texts.items():
        src = inspect.getsource(module)
        for text in rules:
            assert text not in src, (module.__name__, text)


def test_a_random_road_is_checked_without_being_synthesised():
    # 2e11 samples: accepted when made (memory is the run's, against its own limit) ...
    road = vb.Iso8608(length=200.0, class_="C", x_start=-50.0, spacing=1e-9)
    pytest.importorskip("vbikit._core")
    # ... and refused by the run, naming the field.
    with pytest.raises(ConfigError) as e:
        vb.validate(vb.Simulation(None, [vb.VehicleRun(vb.QuarterCar1Dof(1e4, 1e4, 2e3), 10.0)], 1e-3,
                                  profiles=[road], duration=1.0))
    assert e.value.field == "profiles[0].spacing" and "bytes" in e.value.rule


def test_a_constant_speed_is_named_as_the_user_wrote_it():
    pytest.importorskip("vbikit._core")
    with pytest.raises(ConfigError) as e:
        vb.VehicleRun(vb.MovingForce(1e3), 0.0)
    assert (e.value.field, e.value.value, e.value.rule) == ("speed", 0.0, "must be finite and > 0")
    with pytest.raises(ConfigError) as e:
        vb.from_spec({"time_step": 1e-3, "duration": 1.0,
                      "vehicles": [{"speed": {"type": "constant", "value": -3.0},
                                    "vehicle": {"type": "moving_force", "load": 1e3}}]})
    assert e.value.field == "vehicles[0].speed"


def test_the_vibration_metrics_rules_are_the_cores_with_the_arguments_names():
    from vbikit import vibration as vib
    pytest.importorskip("vbikit._core")
    for call, field in ((lambda: vib.amplitude_spectrum([0.0, 1.0, 0.0], 0.0), "dt"),
                        (lambda: vib.third_octave_levels(np.ones(100), 1e-2, f_min=-1.0), "f_min"),
                        (lambda: vib.third_octave_levels(np.ones(100), 0.0), "dt"),
                        (lambda: vib.running_rms(np.ones(10), 1e-2, window=0.0), "window"),
                        (lambda: vib.running_rms(np.ones(10), 1e-2, weighting="exponential", tau=-1.0), "tau")):
        with pytest.raises(ConfigError) as e:
            call()
        assert e.value.field == field and "> 0" in e.value.rule


def test_the_iso_8608_class_table_is_the_cores():
    from vbikit import roadstats
    src = inspect.getsource(roadstats)
    assert "16e-6 * 4.0" not in src and "8e-6 * 4.0" not in src and "math.log(gd" not in src
    pytest.importorskip("vbikit._core")
    # ISO 8608: class k (A = 0) has Gd(n0) in [8e-6 4^k, 32e-6 4^k) m^3, geometric mean 16e-6 4^k.
    assert roadstats.iso_class_gd("C") == pytest.approx(256e-6, rel=1e-15)
    assert roadstats.iso_class_bounds("C") == pytest.approx((128e-6, 512e-6), rel=1e-15)
    with pytest.raises(ConfigError) as e:
        roadstats.iso_class_gd("Z")
    assert e.value.field == "class"
    r = vb.Iso8608(length=400.0, class_="D", spacing=0.05, seed=1).samples()[1]
    assert roadstats.fit_iso8608_class(r, 0.05)[0] == "D"


def test_a_lumped_systems_rules_are_the_cores():
    s = vb.LumpedSystem([], [])  # no copy of "at least one body" in Python
    pytest.importorskip("vbikit._core")
    with pytest.raises(ConfigError) as e:
        s.natural_frequencies()
    assert e.value.field == "bodies" and "at least one body" in e.value.rule
