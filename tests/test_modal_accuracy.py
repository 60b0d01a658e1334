"""Modal analysis on fine meshes through ``vb.modal_analysis`` and ``Modal(n)``: the lowest
modes against the closed form up to 10^5 DOFs, 50 modes of a 260-element beam against an
independent dense solve, and a ``Modal(10)`` crossing on a 5000-element mesh."""

import numpy as np

import vbikit as vb
from conftest import SEED000_EI, SEED000_L, SEED000_RHOA, half_car_10t


def closed_form(n):
    # omega_n = (n pi / L)^2 sqrt(EI / rhoA), simply supported (Clough & Penzien, eq. 18-12).
    return (np.asarray(n) * np.pi / SEED000_L) ** 2 * np.sqrt(SEED000_EI / SEED000_RHOA)


def beam(n_el):
    return vb.Beam.uniform([SEED000_L], n_el, flexural_rigidity=SEED000_EI, mass_per_length=SEED000_RHOA)


def test_first_five_frequencies_to_1e_8_up_to_100k_dofs():
    # Hermite elements' own error for these modes is below 1e-10 from 1000 elements on, so
    # the closed form is the reference. Before: 2.1e-3 off at 5000, 6.8e-2 at 20 000 and
    # about 4.8x at 50 000 elements (the assembled stiffness's rounding).
    for n_el in (1000, 5000, 20_000, 50_000):
        w = vb.modal_analysis(beam(n_el), 5).circular_frequencies
        err = np.abs(w / closed_form(np.arange(1, 6)) - 1.0)
        print(n_el, err)
        assert np.all(err < 1e-8), (n_el, err)


def fe_matrices(n_el):
    """Consistent M and K of the simply supported beam (w, theta per node, end w removed),
    assembled here from the textbook element matrices (Przemieniecki), in numpy."""
    h = SEED000_L / n_el
    ei, m = SEED000_EI, SEED000_RHOA
    ke = ei / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                               [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    me = m * h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                 [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    nd = 2 * (n_el + 1)
    K, M = np.zeros((nd, nd)), np.zeros((nd, nd))
    for e in range(n_el):
        s = slice(2 * e, 2 * e + 4)
        K[s, s] += ke
        M[s, s] += me
    free = [i for i in range(nd) if i not in (0, nd - 2)]
    return K[np.ix_(free, free)], M[np.ix_(free, free)]


def test_fifty_modes_of_a_260_element_beam_match_a_dense_solve():
    # Used to fail: "stiffness matrix is not positive definite (NonPositivePivot ...)".
    w = vb.modal_analysis(beam(260), 50).circular_frequencies
    K, M = fe_matrices(260)
    L = np.linalg.cholesky(M)
    A = np.linalg.solve(L, np.linalg.solve(L, K).T)  # L^-1 K L^-T (K symmetric)
    lam = np.linalg.eigvalsh(0.5 * (A + A.T))
    # This reduction is accurate to about n eps lam_max relative to lam_i (3e-8 for mode 1).
    tol = np.maximum(1e-10, len(lam) * np.finfo(float).eps * lam[-1] / lam[:50])
    err = np.abs(w**2 / lam[:50] - 1.0)
    print("worst relative difference in w^2:", err.max())
    assert np.all(err < tol), np.nonzero(err >= tol)


def test_modal_10_on_a_5000_element_mesh_matches_the_fe_run():
    # Seed 000's half car at 10 m/s; the FE run on the 20-element mesh is the README's case
    # (13.271 mm). Before, Modal(10) on fine meshes gave 0.93 or 15.15 mm. (Not the FE run on
    # the same 5000-element mesh: its time stepping uses the assembled stiffness, whose
    # rounding costs it 4e-3 of the static deflection there.)
    def run(b, form):
        sim = vb.Simulation(vb.Bridge(b, form), [vb.VehicleRun(half_car_10t(), speed=10.0)], time_step=1e-3)
        return vb.simulate(sim).midspan_displacement

    fe = run(beam(20), vb.FE())
    modal = run(beam(5000), vb.Modal(10))
    peak_fe, peak_modal = np.max(np.abs(fe)), np.max(np.abs(modal))
    print(f"peak midspan: FE (20 elements) {peak_fe * 1e3:.3f} mm, Modal(10) (5000) {peak_modal * 1e3:.3f} mm")
    assert abs(peak_fe * 1e3 - 13.271) < 5e-4
    assert abs(peak_modal / peak_fe - 1.0) < 1e-3
    assert np.max(np.abs(modal - fe)) < 2e-3 * peak_fe
