"""Bridge FE against closed forms (Euler–Bernoulli beam theory)."""

import numpy as np
import pytest

import vbikit as vb
from conftest import SEED000_EI, SEED000_L, SEED000_RHOA


def test_simply_supported_first_five_frequencies(seed000_beam):
    # omega_n = (n pi / L)^2 sqrt(EI / rhoA) for a simply supported uniform beam.
    m = vb.modal_analysis(seed000_beam, 5)
    n = np.arange(1, 6)
    exact = (n * np.pi / SEED000_L) ** 2 * np.sqrt(SEED000_EI / SEED000_RHOA)
    assert np.max(np.abs(m.circular_frequencies / exact - 1.0)) < 1e-3


def test_two_span_continuous_first_frequency_equals_one_span():
    # The first mode of two equal continuous spans is antisymmetric: each span vibrates as a
    # simply supported one (zero moment at the middle support), so omega_1 = (pi/L)^2 sqrt(EI/rhoA).
    beam = vb.Beam.uniform([SEED000_L, SEED000_L], 20, flexural_rigidity=SEED000_EI, mass_per_length=SEED000_RHOA)
    w1 = vb.modal_analysis(beam, 1).circular_frequencies[0]
    exact = (np.pi / SEED000_L) ** 2 * np.sqrt(SEED000_EI / SEED000_RHOA)
    assert abs(w1 / exact - 1.0) < 1e-3


def test_central_point_load_deflection(seed000_beam):
    # w(L/2) = -P L^3 / (48 EI) for a downward point load P at midspan (Hermitian elements
    # are exact at the nodes for nodal loads).
    P = 100e3
    s = vb.static_deflection(seed000_beam, [(SEED000_L / 2, -P)])
    i = int(np.argmin(np.abs(s.node_x - SEED000_L / 2)))
    exact = -P * SEED000_L**3 / (48 * SEED000_EI)
    assert abs(s.displacement[i] / exact - 1.0) < 1e-9
