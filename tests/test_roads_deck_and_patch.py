"""Seed 001's deck random part against eq 12, and contact-patch smoothing of random profiles
against the closed-form moving-average attenuation.

Seed 001 conventions (read from the paper, recorded in psd.rs): eq 10 writes the harmonics as
cos(2 pi Omega_s x + theta_s), so Omega is in cycles/m despite its "rad/m" label, and eq 11's
amplitudes sqrt(2 S(Omega_s) dOmega) make S one-sided in that unit: sigma^2 = int S dOmega over
[Omega_L, Omega_U]. Eq 12: S(Omega) = S(Omega0) Omega0^2 / (Omega^2 + Omega_L^2), Omega0 =
1/(2 pi); S(Omega0) = 16e-6 m^3 is the roughness coefficient of seed 001 section 4.2. Its
integral is closed form: S0 Omega0^2 / Omega_L [atan(Omega_U/Omega_L) - atan(Omega_L/Omega_L)].
"""

import math

import numpy as np
import pytest

import vbikit as vb

S0 = 16e-6
OMEGA0 = 1 / (2 * math.pi)
OMEGA_L, OMEGA_U = 0.01, 3.0  # the deck's default band (cycle/m)


def eq12(n):
    return S0 * OMEGA0 ** 2 / (np.asarray(n) ** 2 + OMEGA_L ** 2)


def octave_db(r, dx, seg, lo, hi):
    n, g = vb.welch_psd(r, dx, seg)
    out = []
    while lo * 2 <= hi * 1.0001:
        m = (n >= lo) & (n < 2 * lo)
        out.append(10 * math.log10(g[m].sum() / eq12(n[m]).sum()))
        lo *= 2
    return np.array(out)


@pytest.mark.parametrize("method,length,nh", [
    ("harmonic", 20000.0, 1000),            # seed 001 eqs 10-11 as written
    ("fft", ((1 << 18) - 1) * 0.1, 1000),   # exactly one period of the FFT synthesis
])
def test_seed001_random_part_matches_eq12(method, length, nh):
    h0 = 0.01
    deck = vb.DeckRoughness(s_omega0=S0, h0=h0, length=length, spacing=0.1, method=method, n_harmonics=nh, seed=12)
    x, r = deck.samples()
    xi = x - x[0]
    random_part = r - 4 * h0 / length ** 2 * xi * (length - xi)  # eq A.2's parabolic mean removed
    flat = vb.DeckRoughness(s_omega0=S0, h0=0.0, length=length, spacing=0.1, method=method, n_harmonics=nh, seed=12)
    assert np.max(np.abs(random_part - flat.samples()[1])) < 1e-14  # the mean is added, nothing else moves
    np.testing.assert_allclose(deck.target_psd(np.array([0.01, 0.1, 1.0])), eq12([0.01, 0.1, 1.0]), rtol=1e-15)
    db = octave_db(random_part, 0.1, 1 << 15, OMEGA_L, OMEGA_U)
    print(method, "octave band errors [dB]:", np.round(db, 3))
    assert np.max(np.abs(db)) < 1.5, db
    var_target = S0 * OMEGA0 ** 2 / OMEGA_L * (math.atan(OMEGA_U / OMEGA_L) - math.atan(1.0))
    ratio = random_part.var() / var_target
    print(method, f"variance / int S dOmega = {ratio:.4f}")
    assert abs(ratio - 1) < 0.03


# --- contact patch ------------------------------------------------------------------------------

def sinc(u):
    return np.sin(u) / u


@pytest.mark.parametrize("a_over_lambda", [0.1, 0.25, 0.5, 0.8, 1.3])
def test_patch_attenuates_a_sinusoid_by_sinc(a_over_lambda):
    """A one-harmonic random profile (random phase, analytic r(x)) of wavelength lambda = 1/n1:
    the patch average must be sin(pi a/lambda)/(pi a/lambda) times it (signed: beyond
    a = lambda the average flips sign). The core integrates by the trapezoid rule on a grid
    h = a/m, whose factor for a sinusoid is exactly sinc(k a/2) (k h/2)/tan(k h/2), i.e. a
    relative error (k h)^2/12 = 1.3e-5 here (h <= 0.002 m, k = 2 pi), then splines the averages
    every h (error ~ (k h)^4/384): tolerance 1e-4."""
    n1 = 1.0  # the harmonic sits at n_min + dn/2 = 1.0 cycle/m
    road = vb.Iso8608(gd_n0=1e-6, n_min=0.99, n_max=1.01, n_harmonics=1, length=40.0, seed=3, method="harmonic_exact")
    a = a_over_lambda / n1
    patch = vb.ContactPatch(road, length=a, spacing=0.002)
    x = np.linspace(5.0, 35.0, 30001)
    raw = vb.evaluate_profile(road, x)[0]
    smooth = vb.evaluate_profile(patch, x)[0]
    factor = float(smooth @ raw / (raw @ raw))           # projection on the raw sinusoid
    residual = np.max(np.abs(smooth - factor * raw)) / np.max(np.abs(raw))
    expected = math.sin(math.pi * a_over_lambda) / (math.pi * a_over_lambda)
    print(f"a/lambda = {a_over_lambda}: factor {factor:.6f}, closed form {expected:.6f}")
    assert abs(factor - expected) < 1e-4
    assert residual < 1e-4  # still a pure sinusoid of the same phase


def test_patch_on_random_roads_filters_by_sinc_squared():
    """ISO 8608 class C (sampled) and seed 004's filtered noise under a 0.3 m patch: per octave,
    the Welch power ratio smoothed/raw equals the G-weighted mean of sinc^2(pi a n) over the
    same bins. Same realisation, so no statistical error: the tolerance (0.05 dB) covers the
    trapezoid (amplitude (k h)^2/12 <= 7e-4, i.e. 0.006 dB, at n = 2.83 for h = 5 mm) and the spline of the
    averages, the rest being window leakage (tens of dB below)."""
    a = 0.3
    roads = [vb.Iso8608(class_="C", length=3000.0, spacing=0.05, seed=4),
             vb.FilteredWhiteNoise(g0=6e-6, speed=20.0, f0=0.06, dt=0.0025, duration=150.0, seed=2)]
    for road in roads:
        patch = vb.ContactPatch(road, length=a)
        x = road.positions()
        x = x[(x > x[0] + a) & (x < x[-1] - a)]
        raw = vb.evaluate_profile(road, x)[0]
        smooth = vb.evaluate_profile(patch, x)[0]
        dx = x[1] - x[0]
        n, gr = vb.welch_psd(raw, dx, 1 << 14)
        _, gs = vb.welch_psd(smooth, dx, 1 << 14)
        lo, worst = 0.02, 0.0
        while lo * 2 <= 2.83:
            m = (n >= lo) & (n < 2 * lo)
            measured = 10 * math.log10(gs[m].sum() / gr[m].sum())
            expected = 10 * math.log10(np.sum(sinc(math.pi * a * n[m]) ** 2 * gr[m]) / gr[m].sum())
            worst = max(worst, abs(measured - expected))
            lo *= 2
        print(type(road).__name__, f"worst octave error {worst:.4f} dB")
        assert worst < 0.05
