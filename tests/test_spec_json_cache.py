"""``to_json`` of a Simulation is kept on the (immutable) object once made: the kept string
equals the former serialisation (``json.dumps(to_spec(sim))``) on every kind of run, and a
Simulation holding anything mutable (a dict, a list) is serialised afresh on every call."""

import json

import vbikit as vb
from vbikit.spec import _JSON_CACHE, _immutable, to_json, to_spec

from test_result_table import _sims


def test_the_kept_json_is_the_former_serialisation():
    for label, sim in _sims():
        before = json.dumps(to_spec(sim), allow_nan=False)
        assert to_json(sim) == before, label
        assert to_json(sim) == before, label
        assert (_JSON_CACHE in vars(sim)) == _immutable(sim), label
        assert to_json(sim, indent=2) == json.dumps(to_spec(sim), allow_nan=False, indent=2)
    # The bridge cases are immutable trees (frozen dataclasses, tuples, read-only arrays).
    sim = next(_sims())[1]
    to_json(sim)
    assert _JSON_CACHE in vars(sim)


def test_a_simulation_holding_a_list_is_serialised_each_time():
    sim = next(_sims())[1]
    profiles = [vb.Smooth()]
    object.__setattr__(sim, "profiles", profiles)  # a mutable list where a tuple belongs
    first = to_json(sim)
    assert _JSON_CACHE not in vars(sim)
    profiles.append(vb.Bump(start=5.0, length=1.0, height=0.01))
    assert to_json(sim) != first and to_json(sim) == json.dumps(to_spec(sim), allow_nan=False)


def test_equal_results_with_the_kept_json():
    sim = next(_sims())[1]
    a = vb.simulate(sim, progress=False)
    assert _JSON_CACHE in vars(sim)
    b = vb.simulate(sim, progress=False)
    for name, v in a.fields.items():
        assert type(v) is type(b.fields[name]), name
        if hasattr(v, "shape"):
            assert v.shape == b.fields[name].shape and (v.tobytes() == b.fields[name].tobytes()), name
