"""Reproducibility golden values of the random profiles (issue 3).

These numbers were produced by this implementation itself (the core's Pcg64Mcg generator
seeded by SplitMix64 of (seed, sample, stream), random.rs; harmonic sum, inverse real FFT,
exact Ornstein-Uhlenbeck steps) on x86_64 Linux, and printed with repr. They are not a
physical reference: they exist to catch platform or version drift (a change of the generator,
of the seeding, of the FFT library's output, of libm's sin/cos/exp/ln, of the summation order).
A deliberate change of the synthesis must regenerate them and say so in its commit.
Compared to 1e-15 relative.
"""

import numpy as np
import pytest

import vbikit as vb

IDX = [0, 1, 17, 250, 999, 1500, 2000]

GOLDEN = {
    "iso_b_harmonic": (
        vb.Iso8608(class_="B", length=200.0, spacing=0.1, method="harmonic", seed=42),
        [-0.001792759163644311, -0.001300608348549061, -0.006071308526134227, 0.010786467319442373,
         6.678745279975e-05, -0.0045080609208734985, -0.00465595741183056]),
    "iso_b_fft": (
        vb.Iso8608(class_="B", length=200.0, spacing=0.1, method="fft", seed=42),
        [-0.0037009339030078013, -0.0031894197345521697, -0.006159107916974547, 0.010438786690528005,
         0.002410420339831223, 0.0033846152607071105, -0.012966229748576027]),
    "iso_b_right_track_constant_0.6": (
        vb.Iso8608(class_="B", length=200.0, spacing=0.1, method="harmonic", seed=42,
                   track={"side": "right", "coherence": {"type": "constant", "value": 0.6}}),
        [-0.002789877746047121, -0.0025809896723974083, -0.0010342039126730537, 0.006318615387408737,
         -0.0032793795904487743, 0.0008081754730471143, 0.00021715081419271492]),
    "rail_fra4_harmonic": (
        vb.RailIrregularity(spectrum="fra", class_=4, length=500.0, spacing=0.25, method="harmonic", seed=3),
        [-0.005515863188342019, -0.006119339389524108, -0.010237732873481294, -0.002851612456911031,
         0.007926469490621275, 0.035718085946740384, -0.0056532215681384225]),
    "filtered_white_noise": (
        vb.FilteredWhiteNoise(g0=6e-6, speed=20 / 3.6, f0=0.06, dt=0.01, duration=25.0, seed=1),
        [0.0071367250376293025, 0.006641891749023412, 0.00758385276658592, -0.02611873125225592,
         -0.05611089076509375, -0.03565489182931297, 0.06494596774363587]),
}


def close(actual, golden):
    actual, golden = np.asarray(actual, dtype=float), np.asarray(golden, dtype=float)
    return np.all(np.abs(actual - golden) <= 1e-15 * np.abs(golden)), actual - golden


@pytest.mark.parametrize("name", list(GOLDEN))
def test_golden_samples(name):
    profile, golden = GOLDEN[name]
    r = profile.samples()[1]
    ok, diff = close(r[IDX], golden)
    assert ok, (name, diff)


def test_golden_analytic_harmonic_and_wheel():
    xs = np.array([0.0, 12.345, 199.9])
    road = vb.Iso8608(class_="B", length=200.0, method="harmonic_exact", seed=42)  # exact sum with r', r''
    r, dr, ddr = vb.evaluate_profile(road, xs)
    # r(0) is also sample 0 of the sampled profile above (same harmonics, same phases)
    assert close(r, [-0.001792759163644311, 0.006819854405056521, -0.0059092171854796816])[0], r
    assert close(dr, [0.0014794610528567423, -0.004622613318975697, 0.012107794922948148])[0], dr
    assert close(ddr, [0.06042929731460147, 0.03462722462521895, 0.0678517289443924])[0], ddr
    wheel = vb.WheelIrregularity(radius=0.46, orders=(1, 2, 8), amplitudes=(1e-4, 5e-5, 2e-5), seed=9)
    rw = vb.evaluate_profile(wheel, xs)[0]  # phases drawn from (seed 9, sample 0, wheel stream)
    assert close(rw, [-5.387584077561125e-05, -5.487686070863355e-05, -5.0608662904480265e-05])[0], rw
