"""Small batches for the batch tests (quick runs: a quarter car on a random road, a moving
force on the 100 m bridge) and helpers to compare output directories file by file."""

import hashlib
import os
import textwrap

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir)
EXAMPLES = os.path.join(ROOT, "examples")


def _package_dir() -> str:
    """The directory holding the vbikit under test (the source tree when it holds a built core,
    as conftest.py decides, else the installed package's), for subprocesses' PYTHONPATH."""
    import vbikit
    return os.path.dirname(os.path.dirname(os.path.abspath(vbikit.__file__)))


PYTHON = _package_dir()

# A 2-DOF quarter car on an ISO 8608 class C road (random: one realisation per sample).
QUARTER_CAR_ROAD = """\
time_step = 1e-3
duration = {duration}

[[profiles]]
type = "iso8608"
class = "C"
length = {length}
x_start = -10.0
spacing = 0.05
method = "fft"
seed = 7

[[vehicles]]
speed = 10.0
[vehicles.vehicle]
type = "quarter_car_2"
sprung_mass = 195.5
unsprung_mass = 25.35
suspension_stiffness = 30000.0
suspension_damping = 1000.0
tyre_stiffness = 181000.0
tyre_damping = 0.0
"""


def write_base(directory, duration=4.0, name="road.toml"):
    """The quarter-car case as a TOML file in ``directory``; returns its path."""
    length = 10.0 + 25.0 * duration + 20.0
    path = os.path.join(str(directory), name)
    with open(path, "w", encoding="utf-8") as f:
        f.write(QUARTER_CAR_ROAD.format(duration=duration, length=length))
    return path


def write_batch(directory, body, name="batch.toml"):
    path = os.path.join(str(directory), name)
    with open(path, "w", encoding="utf-8") as f:
        f.write(textwrap.dedent(body))
    return path


def tree(root, skip=()):
    """{relative path: sha256} of every file under ``root`` (names in ``skip`` left out)."""
    out = {}
    for d, _, files in os.walk(str(root)):
        for f in files:
            p = os.path.join(d, f)
            rel = os.path.relpath(p, str(root))
            if rel in skip:
                continue
            with open(p, "rb") as fh:
                out[rel] = hashlib.sha256(fh.read()).hexdigest()
    return out


def leftovers(root):
    """Paths under ``root`` that a finished batch must not leave: ``*.partial``, temporaries."""
    bad = []
    for d, dirs, files in os.walk(str(root)):
        for n in dirs + files:
            if n.endswith(".partial") or ".tmp-" in n:
                bad.append(os.path.join(d, n))
    return bad
