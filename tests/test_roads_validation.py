"""Issue 3 bad input: each must raise vbikit.ConfigError naming the field, from the Python
constructors and from TOML/dict specs (with the full path), and the core re-validates the same
JSON with the same field names (checked by handing it the JSON directly)."""

import json
import math

import numpy as np
import pytest

import vbikit as vb
from vbikit.spec import from_spec

ISO = {"type": "iso8608", "class": "C", "length": 100.0, "spacing": 0.1}
FRA = {"type": "rail_irregularity", "spectrum": "fra", "class": 4, "length": 100.0, "spacing": 0.25}
DECK = {"type": "deck_roughness", "s_omega0": 16e-6, "length": 100.0, "spacing": 0.1}
NOISE = {"type": "filtered_white_noise", "g0": 6e-6, "speed": 5.0, "f0": 0.06, "dt": 0.01, "duration": 20.0}
RIGHT = {"side": "right"}

# (profile table with one bad value, the field it must name); one per rule of the issue
CASES = [
    (dict(ISO, gd_n0=-1e-6), "gd_n0"),                                       # negative PSD level
    (dict(ISO, gd_n0=math.nan), "gd_n0"),                                    # NaN PSD level
    (dict(DECK, s_omega0=-1e-6), "s_omega0"),
    (dict(DECK, s_omega0=math.nan), "s_omega0"),
    (dict(NOISE, g0=-6e-6), "g0"),
    (dict(NOISE, g0=math.nan), "g0"),
    (dict(ISO, **{"class": "Z"}), "class"),                                  # unknown ISO class
    (dict(ISO, **{"class": "CD"}), "class"),
    (dict(FRA, **{"class": 7}), "class"),                                    # unknown FRA class
    (dict(FRA, **{"class": 0}), "class"),
    ({k: v for k, v in FRA.items() if k != "class"}, "class"),              # FRA without class
    (dict(FRA, **{"class": "4"}), "class"),                                  # a string is no FRA class
    (dict(FRA, **{"class": 4.5}), "class"),
    (dict(ISO, **{"class": 3}), "class"),                                    # ISO classes are letters
    (dict(FRA, spectrum="german_low"), "class"),                             # German spectra have none
    (dict(ISO, n_min=2.0, n_max=1.0), "n_min"),                              # n_min >= n_max
    (dict(ISO, n_min=1.0, n_max=1.0), "n_min"),
    (dict(FRA, n_min=0.5, n_max=0.1), "n_min"),
    (dict(ISO, spacing=0.2), "spacing"),                                     # 0.2 > 1/(2 * 2.83)
    (dict(ISO, n_max=1.0, spacing=0.6), "spacing"),                          # 0.6 > 1/(2 * 1)
    (dict(FRA, spacing=1.0), "spacing"),                                     # 1.0 > 1.524 / 2
    ({"type": "wheel", "radius": 0.0}, "radius"),                            # wheel radius <= 0
    ({"type": "wheel", "radius": -0.46}, "radius"),
    ({"type": "contact_patch", "profile": ISO, "length": -0.1}, "length"),  # negative patch length
    ({"type": "contact_patch", "profile": ISO, "length": 0.0}, "length"),
    (dict(ISO, track=dict(RIGHT, coherence={"type": "exponential", "n_c": 0.0})), "track.coherence.n_c"),
    (dict(ISO, track=dict(RIGHT, coherence={"type": "exponential", "n_c": -0.3})), "track.coherence.n_c"),
    (dict(ISO, track=dict(RIGHT, coherence={"type": "constant", "value": 1.2})), "track.coherence.value"),
    (dict(ISO, track=dict(RIGHT, coherence={"type": "partial"})), "track.coherence.type"),
    (dict(ISO, track={"side": "middle"}), "track.side"),
]

PY = {"iso8608": vb.Iso8608, "rail_irregularity": vb.RailIrregularity, "deck_roughness": vb.DeckRoughness,
      "filtered_white_noise": vb.FilteredWhiteNoise, "wheel": vb.WheelIrregularity, "contact_patch": vb.ContactPatch}


def python_kwargs(table):
    kw = {k: v for k, v in table.items() if k != "type"}
    if "class" in kw:
        kw["class_"] = kw.pop("class")
    if "profile" in kw:
        kw["profile"] = vb.Iso8608(**python_kwargs(kw["profile"]))
    return kw


def ids(case):
    return f"{case[0]['type']}-{case[1]}"


@pytest.mark.parametrize("table,field", CASES, ids=[ids(c) for c in CASES])
def test_python_constructor_names_the_field(table, field):
    with pytest.raises(vb.ConfigError) as e:
        PY[table["type"]](**python_kwargs(table))
    assert e.value.field == field, str(e.value)
    assert str(e.value).startswith(f"{field} = ")


@pytest.mark.parametrize("table,field", CASES, ids=[ids(c) for c in CASES])
def test_dict_and_toml_spec_names_the_full_path(table, field, tmp_path):
    d = {"time_step": 1e-3, "duration": 1.0, "profiles": [{"type": "smooth"}, table],
         "vehicles": [{"speed": 10.0, "vehicle": {"type": "moving_mass", "mass": 1000.0}, "wheel_profiles": [1]}]}
    with pytest.raises(vb.ConfigError) as e:
        from_spec(d)
    assert e.value.field == f"profiles[1].{field}", str(e.value)
    if any(isinstance(v, float) and math.isnan(v) for v in table.values()):
        return  # TOML has nan, but the writer below would need it spelled; the dict path covers it
    lines = ["time_step = 1e-3", "duration = 1.0", "[[profiles]]", 'type = "smooth"', "[[profiles]]"]
    lines += [f"{k} = {toml_value(v)}" for k, v in table.items()]
    lines += ["[[vehicles]]", "speed = 10.0", "wheel_profiles = [1]", "[vehicles.vehicle]",
              'type = "moving_mass"', "mass = 1000.0"]
    (tmp_path / "bad.toml").write_text("\n".join(lines) + "\n")
    with pytest.raises(vb.ConfigError) as e:
        vb.load_case(tmp_path / "bad.toml")
    assert e.value.field == f"profiles[1].{field}", str(e.value)


def toml_value(v):
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    return json.dumps(v)


def schema_level(table):
    """A value the core's JSON schema (serde) refuses before any field validation: NaN (no
    JSON), an unknown enum tag, a wrongly typed class. The Python side names the field for it."""
    track = table.get("track", {})
    cls = table.get("class")
    return (any(isinstance(v, float) and math.isnan(v) for v in table.values())
            or track.get("side", "right") not in ("left", "right")
            or track.get("coherence", {}).get("type", "independent") not in vb.roads.COHERENCE_TYPES
            or (table["type"] == "rail_irregularity" and isinstance(cls, (str, float)))
            or (table["type"] == "iso8608" and cls is not None and not isinstance(cls, str)))


CORE_CASES = [c for c in CASES if not schema_level(c[0])]


@pytest.mark.parametrize("table,field", CORE_CASES, ids=[ids(c) for c in CORE_CASES])
def test_core_revalidates_with_the_same_field(table, field):
    from vbikit import _core
    with pytest.raises(vb.ConfigError) as e:
        _core.evaluate_profile(json.dumps(table), np.array([0.0]))
    assert e.value.field.split(".", 1)[-1] == field or e.value.field == field, str(e.value)


def test_fra_class_as_a_float_integer_is_an_int_in_the_json():
    d = {"time_step": 1e-3, "duration": 1.0, "profiles": [dict(FRA, **{"class": 4.0})],
         "vehicles": [{"speed": 10.0, "vehicle": {"type": "moving_mass", "mass": 1000.0}}]}
    sim = from_spec(d)
    assert sim.profiles[0].class_ == 4 and isinstance(sim.profiles[0].class_, int)
    assert '"class": 4}' in vb.to_json(sim.profiles[0]) or '"class": 4,' in vb.to_json(sim.profiles[0])
