"""Fuzzing the configuration classes and the TOML loader (Hypothesis).

Every outcome must be a finite result, a ConfigError naming a field, or a SolverError --
never another exception type, an abort (it would kill this process) or a hang. Runs are
kept small by a low ``memory_limit`` (which bounds the synthesised profiles, the mesh and the
recorded steps, hence the time of every example): a few hundred examples in well under two
minutes.
"""

import math
import os

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import vbikit as vb  # noqa: E402
from vbikit.case import dumps_toml  # noqa: E402
from vbikit.spec import to_spec  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir)
EXAMPLES = os.path.join(ROOT, "examples")

#: Small enough that no example allocates or runs for long (about 4e4 recorded steps).
LIMIT = 8e6

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
                derandomize=os.environ.get("VBIKIT_FUZZ_RANDOM") is None)

# Values that break things: wrong types, non-finite, out of range, absurd sizes.
WEIRD = st.sampled_from([
    None, True, False, "abc", "", 5, 0, -1, 1.5, -0.5, 2 ** 31, 2 ** 63, 2 ** 64, 10 ** 12, 1e20, -1e20,
    1e-9, 1e-300, math.nan, math.inf, -math.inf, [], [1.0], [1, 2], [[1, 2], [3]], {}, {"type": "x"},
    ("a", "b"), np.float64(2.0), np.int64(3), np.array([1.0, 2.0]),
])


def _fine(x) -> bool:
    return np.all(np.isfinite(np.asarray(x, dtype=float)))


def check_outcome(make, run=None):
    """``make()`` builds a configuration, ``run(obj)`` uses it; each may only raise a
    ConfigError that names a field, or a SolverError; what ``run`` returns must be finite."""
    try:
        obj = make()
    except vb.ConfigError as err:
        assert err.field, f"ConfigError without a field: {err}"
        return None
    if run is None:
        return obj
    try:
        out = run(obj)
    except vb.ConfigError as err:
        assert err.field, f"ConfigError without a field: {err}"
        return None
    except vb.SolverError:
        return None
    return out


def run_simulation(sim):
    sim = vb.Simulation(**{**{f: getattr(sim, f) for f in sim.__dataclass_fields__}, "memory_limit": LIMIT})
    vb.validate(sim)
    res = vb.simulate(sim, progress=False)
    assert _fine(res.time) and _fine(res.contact_force)
    if res.displacement.size:
        assert _fine(res.displacement)
    return res


def mutate(d: dict, path: list, value):
    """A copy of the nested dict/list ``d`` with the item at ``path`` replaced (or deleted
    when ``value`` is the DELETE marker)."""
    if not path:
        return value
    head, rest = path[0], path[1:]
    if isinstance(d, dict):
        out = dict(d)
        if rest or value is not DELETE:
            out[head] = mutate(d.get(head), rest, value) if head in d else value
        else:
            out.pop(head, None)
        return out
    if isinstance(d, list) and isinstance(head, int) and head < len(d):
        out = list(d)
        out[head] = mutate(d[head], rest, value)
        return out
    return d


DELETE = object()


def paths(d, prefix=()):
    """Every key path of a nested dict/list."""
    out = []
    if isinstance(d, dict):
        for k, v in d.items():
            out.append(prefix + (k,))
            out += paths(v, prefix + (k,))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            out.append(prefix + (i,))
            out += paths(v, prefix + (i,))
    return out


# --- the configuration classes ---------------------------------------------------------------

HALF_CAR = dict(sprung_mass=9000.0, front_distance=1.75, rear_distance=1.75, front_unsprung_mass=500.0,
                rear_unsprung_mass=500.0, front_suspension_stiffness=4500.0, rear_suspension_stiffness=4500.0,
                front_suspension_damping=2000.0, rear_suspension_damping=2000.0, front_tyre_stiffness=60000.0,
                rear_tyre_stiffness=60000.0)

CLASSES = {
    vb.HalfCar: HALF_CAR,
    vb.QuarterCar1Dof: dict(mass=1e4, stiffness=1e4, damping=2e3),
    vb.MovingForce: dict(load=1e5),
    vb.GenericVehicle: dict(mass=[[1000.0]], damping=[[0.0]], stiffness=[[0.0]], gravity_load=[-9810.0],
                            wheels=(vb.Wheel(0.0, dof=0, tyre_stiffness=1e6),)),
    vb.Iso8608: dict(length=200.0, class_="C", x_start=-50.0, spacing=0.1, n_harmonics=200),
    vb.RailIrregularity: dict(length=200.0, class_=4, x_start=-50.0, n_harmonics=200),
    vb.FilteredWhiteNoise: dict(g0=6e-6, speed=10.0, f0=0.06, dt=1e-2, duration=30.0, x_start=-50.0),
    vb.Bump: dict(start=30.0, length=2.0, height=0.01),
    vb.DippedJoint: dict(position=40.0, depth=0.005, length=1.0),
    vb.Outputs: dict(positions=[50.0], all_nodes=False, every=1, energy=False),
    vb.Rayleigh: dict(modes=(1, 2), ratios=(0.02, 0.02)),
    vb.Modal: dict(n_modes=4),
}


def build_run(obj):
    """A small run around ``obj`` (a vehicle, a profile, outputs, damping or a form)."""
    beam_kw = {}
    form = vb.FE()
    vehicle = vb.QuarterCar1Dof(1e4, 1e4, 2e3)
    profiles = (vb.Smooth(),)
    outputs = vb.Outputs()
    if isinstance(obj, vb.Rayleigh):
        beam_kw["damping"] = obj
    elif isinstance(obj, vb.Modal):
        form = obj
    elif isinstance(obj, vb.Outputs):
        outputs = obj
    elif isinstance(obj, vb.profiles.Profile):
        profiles = (obj,)
    else:
        vehicle = obj
    beam = vb.Beam.uniform([100.0], 10, 156e9, 3000.0, **beam_kw)
    return vb.Simulation(vb.Bridge(beam, form), [vb.VehicleRun(vehicle, 20.0)], 2e-3, profiles=profiles,
                         outputs=outputs, duration=6.0, memory_limit=LIMIT)


@settings(max_examples=150, **SETTINGS)
@given(cls=st.sampled_from(sorted(CLASSES, key=lambda c: c.__name__)), data=st.data())
def test_fuzz_configuration_classes(cls, data):
    kw = dict(CLASSES[cls])
    names = sorted(cls.__dataclass_fields__)
    for _ in range(data.draw(st.integers(1, 2))):
        kw[data.draw(st.sampled_from(names))] = data.draw(WEIRD)
    check_outcome(lambda: build_run(cls(**kw)), run_simulation)


@settings(max_examples=40, **SETTINGS)
@given(data=st.data())
def test_fuzz_positional_and_container_fields(data):
    """Containers given as scalars and scalars as containers, as a user might."""
    bad = data.draw(WEIRD)
    which = data.draw(st.sampled_from(["beam_supports", "sim_profiles", "run_wheel_profiles", "sum", "wheel_orders",
                                       "generic_wheels", "beam_uniform_n"]))
    car = vb.HalfCar(**HALF_CAR)

    def make():
        if which == "beam_supports":
            return vb.Beam([0.0, 10.0], 1e9, 100.0, bad)
        if which == "sim_profiles":
            return vb.Simulation(None, [vb.VehicleRun(car, 10.0)], 1e-3, profiles=bad, duration=1.0)
        if which == "run_wheel_profiles":
            return vb.VehicleRun(car, 10.0, wheel_profiles=bad)
        if which == "sum":
            return vb.Sum(bad)
        if which == "wheel_orders":
            return vb.WheelIrregularity(0.45, orders=bad, amplitudes=bad)
        if which == "generic_wheels":
            return vb.GenericVehicle([[1.0]], [[0.0]], [[0.0]], [-9.81], bad)
        return vb.Beam.uniform([100.0], bad, 156e9, 3000.0)
    check_outcome(make)


# --- the TOML loader ---------------------------------------------------------------------------

def _example(name):
    return to_spec(vb.load_case(os.path.join(EXAMPLES, name)))


BASES = {name: _example(name) for name in ("half_car_100m_bridge.toml", "iso_class_c_quarter_car.toml")}
UNKNOWN = "unknown_key"


def _toml_value(v):
    if isinstance(v, float) and not math.isfinite(v):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    return None


@settings(max_examples=150, **SETTINGS)
@given(base=st.sampled_from(sorted(BASES)), data=st.data())
def test_fuzz_toml_cases(tmp_path_factory, base, data):
    d = BASES[base]
    for _ in range(data.draw(st.integers(1, 2))):
        choices = paths(d)
        path = list(data.draw(st.sampled_from(choices)))
        action = data.draw(st.sampled_from(["replace", "replace", "delete", "unknown"]))
        if action == "delete":
            d = mutate(d, path, DELETE)
        elif action == "unknown":
            d = mutate(d, path[:-1] + [UNKNOWN], 1.0)
        else:
            v = data.draw(WEIRD)
            v = v.tolist() if isinstance(v, np.ndarray) else v.item() if isinstance(v, np.generic) else v
            d = mutate(d, path, v)
    try:
        text = dumps_toml(d)
    except (TypeError, ValueError):
        return  # not representable in TOML (None, NaN written by hand below)
    tmp = tmp_path_factory.mktemp("fuzz") / "case.toml"
    tmp.write_text(text, encoding="utf-8")

    def run(sim):
        return run_simulation(sim)
    check_outcome(lambda: vb.load_case(tmp), run)


@settings(max_examples=30, **SETTINGS)
@given(data=st.data())
def test_fuzz_toml_bytes(tmp_path_factory, data):
    """Non-finite literals, wrong types and stray bytes in an otherwise valid case file."""
    with open(os.path.join(EXAMPLES, "half_car_100m_bridge.toml"), "rb") as f:
        raw = f.read()
    lines = raw.split(b"\n")
    k = data.draw(st.integers(0, len(lines) - 1))
    if b"=" in lines[k] and not lines[k].lstrip().startswith(b"#"):
        key = lines[k].split(b"=", 1)[0]
        lit = data.draw(st.sampled_from([b"nan", b"inf", b"-inf", b'"abc"', b"[]", b"[1, 2]", b"{}", b"true",
                                          b"18446744073709551616", b"1e400", b'["moving_force"]']))
        lines[k] = key + b"= " + lit
    else:
        lines[k] = lines[k] + b" # caf\xe9"
    tmp = tmp_path_factory.mktemp("fuzzb") / "case.toml"
    tmp.write_bytes(b"\n".join(lines))
    check_outcome(lambda: vb.load_case(tmp), run_simulation)
