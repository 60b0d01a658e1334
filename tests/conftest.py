"""Shared fixtures: the seed 000 bridge and vehicles (parameters from seed 000's tables)."""

import glob
import os
import sys

import pytest

# Test the source tree when it holds a built extension (maturin develop, or the _core library
# unzipped from a wheel into python/vbikit), not a stale installed vbikit; otherwise use the
# installed package (a wheel installed in CI).
_SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "python")
_BUILT = [f for ext in ("so", "pyd") for f in glob.glob(os.path.join(_SRC, "vbikit", f"_core*.{ext}"))]  # not _core.pyi
if _BUILT and os.path.abspath(_SRC) not in map(os.path.abspath, sys.path):
    sys.path.insert(0, os.path.abspath(_SRC))

import vbikit as vb  # noqa: E402

# Seed 000, "Bridge" table: EI = 156 GN m^2, rhoA = 3000 kg/m, L = 100 m, 20 elements.
SEED000_EI = 156e9
SEED000_RHOA = 3000.0
SEED000_L = 100.0


@pytest.fixture
def seed000_beam():
    return vb.Beam.uniform([SEED000_L], 20, flexural_rigidity=SEED000_EI, mass_per_length=SEED000_RHOA)


def half_car_10t(suspension_damping=2000.0):
    """Seed 000 "Vehicle" table: ms = 9000 kg, mu = 500 kg, cs = 2000 kg/s, ks = 4500 N/m,
    ku = 60000 N/m, d1 = d2 = 1.75 m."""
    return vb.HalfCar(
        sprung_mass=9000.0, front_distance=1.75, rear_distance=1.75,
        front_unsprung_mass=500.0, rear_unsprung_mass=500.0,
        front_suspension_stiffness=4500.0, rear_suspension_stiffness=4500.0,
        front_suspension_damping=suspension_damping, rear_suspension_damping=suspension_damping,
        front_tyre_stiffness=60000.0, rear_tyre_stiffness=60000.0,
    )
