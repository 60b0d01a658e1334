"""Welch PSD, CSD and coherence through scipy.signal (issue 11 item 15), checked against an
independent numpy implementation of the same estimator (the hand-written one they replace:
periodic Hann window, 50 % overlap, mean removed per segment, one-sided density), and the
progress bar through tqdm."""

import io

import numpy as np
import pytest

import vbikit as vb
from vbikit import roadstats
from vbikit.solve import ProgressBar


def reference_csd(a, b, spacing, seg):
    """G_ab = 2 E[A conj(B)] dx / U over Hann-windowed, mean-removed, half-overlapping
    segments (DC and Nyquist not doubled)."""
    seg = min(seg, a.size)
    w = np.hanning(seg + 1)[:-1]
    starts = range(0, a.size - seg + 1, seg // 2)
    acc = np.zeros(seg // 2 + 1, dtype=complex)
    for s in starts:
        x, y = a[s:s + seg], b[s:s + seg]
        acc += np.fft.rfft((x - x.mean()) * w) * np.conj(np.fft.rfft((y - y.mean()) * w))
    g = 2.0 * spacing * acc / (np.sum(w * w) * len(starts))
    g[0] /= 2.0
    if seg % 2 == 0:
        g[-1] /= 2.0
    return np.fft.rfftfreq(seg, spacing), g


@pytest.mark.parametrize("n,seg", [(100_000, 1 << 14), (5000, 1 << 12), (33_333, 1000), (777, 1 << 14)])
def test_scipy_welch_equals_the_reference_estimator(n, seg):
    rng = np.random.default_rng(n)
    a = rng.standard_normal(n)
    b = 0.6 * a + 0.8 * rng.standard_normal(n) + 3.0
    f_ref, g_aa = reference_csd(a, a, 0.05, seg)
    _, g_ab = reference_csd(a, b, 0.05, seg)
    _, g_bb = reference_csd(b, b, 0.05, seg)
    f, g = vb.welch_psd(a, 0.05, seg)
    np.testing.assert_allclose(f, f_ref, rtol=1e-15)
    assert np.max(np.abs(g - g_aa.real)) < 1e-13 * np.max(g_aa.real)
    f, g = vb.welch_csd(a, b, 0.05, seg)
    assert np.max(np.abs(g - g_ab)) < 1e-13 * np.max(np.abs(g_ab))   # same conjugation: E[A conj(B)]
    f, c = vb.welch_coherence(a, b, 0.05, seg)
    np.testing.assert_allclose(c, np.abs(g_ab) ** 2 / (g_aa.real * g_bb.real), rtol=1e-12, atol=1e-15)


def test_scipy_options_are_passed_through():
    rng = np.random.default_rng(3)
    r = rng.standard_normal(20_000) + np.linspace(0.0, 5.0, 20_000)
    _, g_const = vb.welch_psd(r, 0.1, 2048)
    _, g_lin = vb.welch_psd(r, 0.1, 2048, detrend="linear")
    _, g_med = vb.welch_psd(r, 0.1, 2048, average="median")
    _, g_box = vb.welch_psd(r, 0.1, 2048, window="boxcar")
    assert g_lin[1] < g_const[1]                 # a linear trend per segment is leakage at low n
    assert not np.allclose(g_med, g_const) and not np.allclose(g_box, g_const)


def test_fit_and_psd_keep_their_results():
    """An ISO class C record (FFT synthesis) is still fitted as class C within its bounds."""
    pytest.importorskip("vbikit._core")
    road = vb.Iso8608(class_="C", length=6000.0, spacing=0.05, method="fft", seed=5)
    x, r = road.samples()
    cls, gd = vb.fit_iso8608_class(r, 0.05)
    lo, hi = roadstats.iso_class_bounds("C")
    assert cls == "C" and lo <= gd < hi


def test_segment_of_one_sample_is_refused():
    with pytest.raises(vb.ConfigError) as e:
        vb.welch_psd(np.zeros(10), 0.1, 1)
    assert e.value.field == "segment"


def test_progress_bar_is_tqdm_and_ends_at_the_last_step():
    out = io.StringIO()
    bar = ProgressBar(stream=out)
    for k in (0, 3, 7, 10):
        bar(k, 10)
    bar.close()
    text = out.getvalue()
    assert "10/10" in text and "100%" in text
    assert type(bar._bar).__module__.startswith("tqdm")
