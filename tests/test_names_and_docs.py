"""The package explains itself: names a bridge engineer reads, no internal document numbers
("seed 000") in public names, docstrings, CLI help or example file names, former names kept as
deprecated aliases (issue 11 item 13, issue 9 item 8), no pointers to documents outside the
repository, and the README's "Using it" example runs and prints what it computes."""

import inspect
import os
import re
import subprocess
import sys
import warnings

import pytest

import vbikit as vb
from vbikit import cases, roads, vehicles
from vbikit.cli import _parser

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir)
JARGON = re.compile(r"seed[ _-]?0\d\d|DESIGN\.md|SEEDS\.md|RAIL_REFERENCE", re.IGNORECASE)

OLD_NAMES = [
    (vb, "QuarterCar1", vb.QuarterCar1Dof), (vb, "QuarterCar2", vb.QuarterCar2Dof),
    (vb, "Seed001Deck", vb.DeckRoughness),
    (vehicles, "QuarterCar1", vehicles.QuarterCar1Dof), (vehicles, "QuarterCar2", vehicles.QuarterCar2Dof),
    (roads, "Seed001Deck", roads.DeckRoughness),
    (cases, "seed000_bridge", cases.bridge_100m), (cases, "seed000_half_car", cases.half_car_10t),
    (cases, "seed000_half_car_bridge", cases.half_car_100m_bridge),
    (cases, "seed000_quarter_car", cases.quarter_car_1dof), (cases, "seed000_quarter_car_2dof", cases.quarter_car_2dof),
]


@pytest.mark.parametrize("module,old,new", OLD_NAMES, ids=[f"{m.__name__}.{o}" for m, o, _ in OLD_NAMES])
def test_old_names_are_deprecated_aliases_of_the_new(module, old, new):
    with pytest.warns(DeprecationWarning, match=f"{old} is deprecated; use {new.__name__}"):
        obj = getattr(module, old)
    assert obj is new
    assert old not in getattr(module, "__all__", ())


def test_deprecated_alias_still_builds_the_same_vehicle():
    with pytest.warns(DeprecationWarning):
        car = vb.QuarterCar1(10000.0, 10000.0, 2000.0)
    assert isinstance(car, vb.QuarterCar1Dof) and vb.to_spec(car) == vb.to_spec(vb.QuarterCar1Dof(10000.0, 10000.0, 2000.0))
    with pytest.warns(DeprecationWarning):
        from vbikit import Seed001Deck  # noqa: F401  (the import statement warns too)
    with pytest.raises(AttributeError):
        vb.NoSuchName  # noqa: B018


def test_new_names_do_not_warn_and_star_import_is_clean():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ns = {}
        exec("from vbikit import *", ns)
        for name in ("QuarterCar1Dof", "QuarterCar2Dof", "DeckRoughness", "welch_csd"):
            assert name in ns
        cases.half_car_100m_bridge()


def test_old_toml_tag_of_the_deck_is_read_with_a_warning():
    spec = {"type": "seed001_deck", "s_omega0": 16e-6, "length": 100.0, "spacing": 0.1}
    d = vb.to_spec(cases.quarter_car_2dof())
    d["profiles"] = [spec]
    with pytest.warns(DeprecationWarning, match="deck_roughness"):
        sim = vb.from_spec(d)
    assert isinstance(sim.profiles[0], vb.DeckRoughness)
    assert vb.to_spec(sim.profiles[0])["type"] == "deck_roughness"


def _public_objects():
    import importlib
    import pkgutil
    names = ["vbikit"] + [f"vbikit.{m.name}" for m in pkgutil.iter_modules(vb.__path__) if m.name not in ("_core", "__main__")]
    for mod_name in names:
        mod = importlib.import_module(mod_name)
        yield mod_name, mod
        for name in getattr(mod, "__all__", ()):
            obj = getattr(mod, name)
            yield f"{mod_name}.{name}", obj
            if inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    if not attr.startswith("_") and (inspect.isfunction(member) or isinstance(member, property)):
                        yield f"{mod_name}.{name}.{attr}", member


def test_no_internal_document_numbers_in_public_names_and_docstrings():
    bad = []
    for where, obj in _public_objects():
        if JARGON.search(where.rsplit(".", 1)[-1]):
            bad.append(where)
        doc = inspect.getdoc(obj) or ""
        if JARGON.search(doc):
            bad.append(f"{where}: {JARGON.search(doc).group(0)}")
    assert not bad, bad


def test_no_internal_document_numbers_in_cli_help_and_example_names():
    p = _parser()
    texts = [p.format_help()]
    for action in p._subparsers._group_actions:
        texts += [sub.format_help() for sub in action.choices.values()]
    for t in texts:
        assert not JARGON.search(t), JARGON.search(t).group(0)
    for dirpath, _, files in os.walk(os.path.join(ROOT, "examples")):
        for f in files:
            assert not JARGON.search(f), f
            with open(os.path.join(dirpath, f), encoding="utf-8") as fh:
                text = fh.read()
            assert not JARGON.search(text), (f, JARGON.search(text).group(0))


def test_readme_points_to_no_outside_document_and_names_the_sources_by_title():
    for name in ("README.md", "README_BENCH.md"):
        with open(os.path.join(ROOT, name), encoding="utf-8") as f:
            text = f.read()
        assert not JARGON.search(text), (name, JARGON.search(text).group(0))


def _readme_block(title):
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as f:
        text = f.read()
    section = text.split(f"## {title}", 1)[1]
    return section.split("```python", 1)[1].split("```", 1)[0]


def test_readme_using_it_example_runs_and_prints_what_it_computes(tmp_path):
    pytest.importorskip("vbikit._core")
    code = _readme_block("Using it")
    pkg_dir = os.path.dirname(os.path.dirname(os.path.abspath(vb.__file__)))  # the vbikit under test
    env = dict(os.environ, PYTHONPATH=pkg_dir + os.pathsep + os.environ.get("PYTHONPATH", ""), MPLBACKEND="Agg")
    p = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    # the same three numbers as the main job (README "Set up and run")
    assert "13.271 mm" in p.stdout and "49.08 kN" in p.stdout and "1.015" in p.stdout, p.stdout
    for f in ("vbi.png", "vbi.npz", "vbi.csv"):
        assert (tmp_path / f).stat().st_size > 0


def test_ride_road_tag_has_a_name_and_reads_the_former_one():
    pytest.importorskip("vbikit._core")
    new = vb.ride_frequency_domain(vb.RideStudy(road={"type": "filtered_white_noise"}))
    old = vb.ride_frequency_domain(vb.RideStudy(road={"type": "seed004"}))
    default = vb.ride_frequency_domain(vb.RideStudy())
    assert list(new["rms"]) == list(old["rms"]) == list(default["rms"])
