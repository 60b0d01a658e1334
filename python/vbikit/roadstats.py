"""Spectral analysis and plots of road and rail profiles: Welch auto- and cross-PSD and
coherence (``scipy.signal``, with its window, detrending and averaging options), the ISO 8608
class fit and bounds, ``plot_profile`` and ``plot_psd``.

Conventions as in ``crates/vbikit-core/src/excitation/psd.rs``: one-sided PSD G(n) in m^3 of
the spatial frequency n [cycle/m], sigma^2 = int_0^inf G dn. ISO 8608 class k (A = 0) spans
Gd(n0) in [8e-6 4^k, 32e-6 4^k) m^3 at n0 = 0.1 cycle/m (geometric mean 16e-6 4^k).
"""

from __future__ import annotations

import math
from typing import Optional, Tuple

import numpy as np

from .errors import ConfigError

__all__ = ["ISO_CLASSES", "ISO_N0", "iso_class_gd", "iso_class_bounds", "welch_psd", "welch_csd",
           "welch_coherence", "fit_iso8608_class", "plot_profile", "plot_psd"]

ISO_CLASSES = "ABCDEFGH"
ISO_N0 = 0.1


def _core():
    from .solve import _core as core
    return core()


def iso_class_gd(cls: str) -> float:
    """Gd(n0) [m^3] of an ISO 8608 class: geometric mean of its bounds, 16e-6 * 4^k (the
    core's table, ``excitation::psd``; an unknown class is a ConfigError on ``class``)."""
    return float(_core().iso_class_gd(str(cls)))


def iso_class_bounds(cls: str) -> Tuple[float, float]:
    """[lower, upper) bounds of Gd(n0) [m^3] of an ISO 8608 class: 8e-6 4^k, 32e-6 4^k (the
    core's)."""
    iso_class_gd(cls)  # the core's refusal of an unknown class
    lo, hi = _core().iso_class_bounds(ISO_CLASSES.index(str(cls).upper()))
    return float(lo), float(hi)


def _welch_args(size: int, spacing: float, segment: int, window, detrend, average) -> dict:
    seg = int(min(int(segment), size))
    if seg < 2:
        raise ConfigError("segment", segment, f"needs at least 2 samples per segment (the record has {size})")
    return dict(fs=1.0 / float(spacing), window=window, nperseg=seg, noverlap=seg // 2, detrend=detrend,
                average=average)


def welch_psd(r, spacing: float, segment: int = 1 << 14, *, window="hann", detrend="constant",
              average="mean") -> Tuple[np.ndarray, np.ndarray]:
    """One-sided Welch PSD of a profile sampled every ``spacing`` [m]: (n [cycle/m], G [m^3]),
    sigma^2 = int G dn. ``scipy.signal.welch`` with segments of ``segment`` samples (at most the
    record), 50 % overlap, a periodic Hann window and the mean removed per segment by default;
    ``window``, ``detrend`` and ``average`` ("mean" or "median") are scipy's options."""
    from scipy import signal
    r = np.asarray(r, dtype=float)
    n, g = signal.welch(r, **_welch_args(r.size, spacing, segment, window, detrend, average))
    return n, g


def welch_csd(a, b, spacing: float, segment: int = 1 << 14, *, window="hann", detrend="constant",
              average="mean") -> Tuple[np.ndarray, np.ndarray]:
    """One-sided Welch cross-PSD G_ab = 2 E[A conj(B)] dx / U of two profiles on the same grid
    (``scipy.signal.csd``, same segments and options as :func:`welch_psd`, of which
    ``welch_csd(r, r)`` is the complex form): (n [cycle/m], complex G_ab [m^3])."""
    from scipy import signal
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ConfigError("b", f"{b.size} samples", f"needs as many samples as a ({a.size})")
    # scipy's csd(x, y) averages conj(X) Y: G_ab = E[A conj(B)] is csd(b, a).
    n, g = signal.csd(b, a, **_welch_args(a.size, spacing, segment, window, detrend, average))
    return n, g


def welch_coherence(a, b, spacing: float, segment: int = 1 << 12, *, window="hann",
                    detrend="constant") -> Tuple[np.ndarray, np.ndarray]:
    """Magnitude-squared coherence |G_ab|^2 / (G_aa G_bb) of two profiles on the same grid
    (``scipy.signal.coherence``, Welch estimates as :func:`welch_psd`; biased upwards by
    about (1 - C)^2 / K for K averaged segments): (n [cycle/m], C in [0, 1])."""
    from scipy import signal
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ConfigError("b", f"{b.size} samples", f"needs as many samples as a ({a.size})")
    args = _welch_args(a.size, spacing, segment, window, detrend, "mean")
    del args["average"]
    with np.errstate(invalid="ignore", divide="ignore"):
        return signal.coherence(a, b, **args)


def fit_iso8608_class(r, spacing: float, n_min: float = 0.011, n_max: float = 2.83, n0: float = ISO_N0,
                      waviness: float = 2.0) -> Tuple[str, float]:
    """ISO 8608 class of a measured profile.

    r: elevations [m] sampled every ``spacing`` [m]; n_min, n_max: the fitted band [cycle/m];
    n0: reference spatial frequency [cycle/m]; waviness: the exponent w of (n/n0)^-w.
    Returns (class letter "A".."H", Gd(n0) [m^3]): Gd(n0) = sum G_welch / sum (n/n0)^-w over
    the Welch bins in [n_min, n_max] (segments long enough for 16 bins below n_min), and the
    class whose bounds [8e-6 4^k, 32e-6 4^k) hold it (clipped to A..H)."""
    r = np.asarray(r, dtype=float)
    seg = 1 << int(math.ceil(math.log2(16.0 / (n_min * spacing))))
    seg = max(16, min(seg, 1 << int(math.floor(math.log2(r.size)))))
    n, g = welch_psd(r, spacing, seg)
    m = (n >= n_min) & (n <= n_max)
    gd = float(np.sum(g[m]) / np.sum((n[m] / n0) ** (-waviness)))
    return str(_core().iso_class_of(gd)), gd


def plot_profile(profile, ax=None):
    """r(x) [mm] of a synthesised profile on its grid (the line's data are x [m], 1e3 r)."""
    import matplotlib.pyplot as plt
    ax = ax or plt.gca()
    x, r = profile.samples()
    ax.plot(x, 1e3 * r, lw=0.6, gid="profile")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("r [mm]")
    return ax


def plot_psd(profile, ax=None, iso_bands: Optional[bool] = None, segment: Optional[int] = None):
    """Welch PSD of a synthesised profile (line ``gid="welch"``) against its target
    ``profile.target_psd`` (``gid="target"``, at the same n) on log-log axes, and the ISO 8608
    class boundaries Gd(n0) (n/n0)^-2 with Gd(n0) = 8e-6 4^k, k = 0..8 (``gid="iso_bound_k"``;
    class k lies between bounds k and k + 1), labelled by letter. ``iso_bands`` defaults to
    True for roads (ISO 8608, deck roughness), False for rail and time-domain profiles."""
    import matplotlib.pyplot as plt
    from .roads import DeckRoughness, Iso8608
    ax = ax or plt.gca()
    x, r = profile.samples()
    dx = x[1] - x[0]
    seg = segment or 1 << int(min(15, math.floor(math.log2(r.size))))
    n, g = welch_psd(r, dx, seg)
    m = n > 0
    n, g = n[m], g[m]
    ax.loglog(n, g, lw=0.6, label="Welch", gid="welch")
    ax.loglog(n, profile.target_psd(n), "k--", label="target", gid="target")
    if iso_bands is None:
        iso_bands = isinstance(profile, (Iso8608, DeckRoughness))
    if iso_bands:
        xb = np.array(sorted({n[0], n[-1]} | ({ISO_N0} if n[0] < ISO_N0 < n[-1] else set())))
        core = _core()
        for k in range(9):
            ax.loglog(xb, core.iso_class_bounds(k)[0] * (xb / ISO_N0) ** -2.0, color="0.8", lw=0.5, gid=f"iso_bound_{k}")
        for k, letter in enumerate(ISO_CLASSES):
            ax.text(xb[-1], core.iso_class_gd(letter) * (xb[-1] / ISO_N0) ** -2.0, letter, fontsize=7,
                    color="0.5", gid=f"iso_class_{letter}")
    ax.set_xlabel("n [cycle/m]")
    ax.set_ylabel("G(n) [m^3]")
    ax.legend()
    return ax
