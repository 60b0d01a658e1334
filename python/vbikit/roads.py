"""Random road and rail profiles, wheel irregularities, contact patch (issue 3).

Each class is a profile like those of :mod:`vbikit.profiles` (usable under any wheel path of
``vbikit.simulate``); the synthesis happens in the Rust core, a pure function of the
parameters and ``(seed, sample)``. PSD conventions (one-sided, m^3 per cycle/m; ISO class
Gd(n0) = geometric mean of the class bounds, 16e-6 * 4^k m^3 for A..H; FRA and German rail
spectra converted from rad/m) are documented in ``crates/vbikit-core/src/excitation/psd.rs``.

- ``Iso8608(class_="C" | gd_n0=..., length=..., spacing=...)``
- ``RailIrregularity(spectrum="fra"|"german_low"|"german_high", class_=4, ...)``
- ``Seed001Deck(s_omega0, h0, ...)`` (eq 12 + parabolic mean A.2; add defects with ``+``)
- ``FilteredWhiteNoise(g0=6e-6, speed=20/3.6, f0=0.06, dt, duration)`` (seed 004)
- ``WheelIrregularity(radius, orders, amplitudes, flats, profile=rail)`` (per-wheel profile)
- ``ContactPatch(profile, length)``, ``DippedJoint(position, depth, length)``
- ``track={"side": "right", "coherence": {"type": "constant", "value": 0.8}}`` for the second
  wheel path / rail.
- ``welch_psd(r, spacing)``, ``fit_iso8608_class(r, spacing)``, ``plot_profile``, ``plot_psd``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Optional, Tuple

import numpy as np

from . import _checks as ck
from .errors import ConfigError
from .profiles import Profile, Smooth

__all__ = ["Iso8608", "RailIrregularity", "Seed001Deck", "FilteredWhiteNoise", "WheelIrregularity",
           "ContactPatch", "DippedJoint", "ISO_CLASSES", "iso_class_gd", "welch_psd", "fit_iso8608_class",
           "plot_profile", "plot_psd", "ROAD_TAGS"]

ISO_CLASSES = "ABCDEFGH"


def iso_class_gd(cls: str) -> float:
    """Gd(n0) [m^3] of an ISO 8608 class: geometric mean of its bounds, 16e-6 * 4^k."""
    k = ISO_CLASSES.find(str(cls).upper()) if len(str(cls)) == 1 else -1
    if k < 0:
        raise ConfigError("class", cls, "unknown ISO 8608 class (expected one of A-H)")
    return 16e-6 * 4.0 ** k


def _band(obj, default):
    lo = default[0] if obj.n_min is None else ck.positive("n_min", obj.n_min)
    hi = default[1] if obj.n_max is None else ck.positive("n_max", obj.n_max)
    if lo >= hi:
        raise ConfigError("n_min", lo, f"must be < n_max ({hi})")
    if obj.spacing is not None:
        dx = ck.positive("spacing", obj.spacing)
        if 2.0 * hi * dx >= 1.0:
            raise ConfigError("spacing", dx, f"cannot resolve the band: needs spacing < 1/(2 n_max) = {0.5 / hi} m")
    ck.positive("length", obj.length)
    return lo, hi


class _Random(Profile):
    """Shared: grid [x_start, x_start + length] every ``spacing`` [m], band [n_min, n_max]
    [cycle/m], ``seed``/``sample``, ``method`` ("harmonic" or "fft"), optional ``track``."""

    def positions(self) -> np.ndarray:
        if self.spacing is None:
            return self.x_start + np.linspace(0.0, self.length, 4001)
        n = int(math.floor(self.length / self.spacing + 1e-9)) + 1
        return self.x_start + self.spacing * np.arange(n)

    def samples(self) -> Tuple[np.ndarray, np.ndarray]:
        """(x [m], r [m]) on the synthesis grid, from the core."""
        from .solve import evaluate_profile
        x = self.positions()
        return x, evaluate_profile(self, x)[0]

    def target_psd(self, n: np.ndarray) -> np.ndarray:  # pragma: no cover - overridden
        raise NotImplementedError

    def plot(self, ax=None):
        """Profile and its Welch PSD against the target (and ISO bands), log-log."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots(1, 2, figsize=(11, 4))
        plot_profile(self, ax=ax[0])
        plot_psd(self, ax=ax[1])
        return ax


def _common_check(obj):
    if obj.method not in ("harmonic", "fft"):
        raise ConfigError("method", obj.method, "must be 'harmonic' or 'fft'")
    if obj.method == "fft" and obj.spacing is None:
        raise ConfigError("spacing", None, "the fft method needs a spacing")
    if int(obj.n_harmonics) < 1:
        raise ConfigError("n_harmonics", obj.n_harmonics, "must be >= 1")
    for name in ("seed", "sample"):
        v = getattr(obj, name)
        if not (isinstance(v, (int, np.integer)) and v >= 0):
            raise ConfigError(name, v, "must be an integer >= 0")
    ck.finite("x_start", obj.x_start)


@dataclass(frozen=True, eq=False)
class Iso8608(_Random):
    """ISO 8608 road, Gd(n) = Gd(n0) (n/n0)^-w [m^3]; ``class_`` A-H or ``gd_n0``."""
    length: float
    class_: Optional[str] = None
    gd_n0: Optional[float] = None
    n0: float = 0.1
    waviness: float = 2.0
    n_min: Optional[float] = None
    n_max: Optional[float] = None
    n_harmonics: int = 1000
    spacing: Optional[float] = None
    x_start: float = 0.0
    seed: int = 0
    sample: int = 0
    method: str = "harmonic"
    track: Optional[dict] = None

    def __post_init__(self):
        if self.gd_n0 is not None:
            g = ck.finite("gd_n0", self.gd_n0)
            if g < 0:
                raise ConfigError("gd_n0", g, "must be finite and >= 0")
        elif self.class_ is None:
            raise ConfigError("class", None, "give an ISO 8608 class (A-H) or gd_n0")
        else:
            iso_class_gd(self.class_)
        ck.positive("n0", self.n0)
        _band(self, (0.011, 2.83))
        _common_check(self)

    @property
    def level(self) -> float:
        return float(self.gd_n0) if self.gd_n0 is not None else iso_class_gd(self.class_)

    def target_psd(self, n):
        return self.level * (np.asarray(n) / self.n0) ** (-self.waviness)


@dataclass(frozen=True, eq=False)
class RailIrregularity(_Random):
    """Rail vertical profile: ``spectrum`` "fra" (with ``class_`` 1-6), "german_low", "german_high"."""
    length: float
    spectrum: str = "fra"
    class_: Optional[int] = None
    n_min: Optional[float] = None
    n_max: Optional[float] = None
    n_harmonics: int = 1000
    spacing: Optional[float] = None
    x_start: float = 0.0
    seed: int = 0
    sample: int = 0
    method: str = "harmonic"
    track: Optional[dict] = None

    def __post_init__(self):
        if self.spectrum not in ("fra", "german_low", "german_high"):
            raise ConfigError("spectrum", self.spectrum, "must be 'fra', 'german_low' or 'german_high'")
        if self.spectrum == "fra" and self.class_ not in (1, 2, 3, 4, 5, 6):
            raise ConfigError("class", self.class_, "unknown FRA class (expected 1..6)")
        band = (1 / 304.8, 1 / 1.524) if self.spectrum == "fra" else (1 / 80.0, 1.0)
        _band(self, band)
        _common_check(self)

    def target_psd(self, n):
        om = 2 * np.pi * np.asarray(n, dtype=float)
        if self.spectrum == "fra":  # RAIL_REFERENCE.md 3.1, cm^2/(rad/m) -> m^3
            av = (1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339)[self.class_ - 1]
            return 2 * np.pi * 1e-4 * 0.25 * av * 0.8245 ** 2 / (om ** 2 * (om ** 2 + 0.8245 ** 2))
        av = 4.032e-7 if self.spectrum == "german_low" else 1.080e-6  # RAIL_REFERENCE.md 3.2
        return 2 * np.pi * av * 0.8246 ** 2 / ((om ** 2 + 0.0206 ** 2) * (om ** 2 + 0.8246 ** 2))


@dataclass(frozen=True, eq=False)
class Seed001Deck(_Random):
    """Seed 001 deck: S = s_omega0 omega0^2 / (n^2 + n_min^2) [m^3] + 4 h0 x (L - x) / L^2."""
    length: float
    s_omega0: float = 0.0
    omega0: float = 1 / (2 * math.pi)
    h0: float = 0.0
    n_min: Optional[float] = None
    n_max: Optional[float] = None
    n_harmonics: int = 1000
    spacing: Optional[float] = None
    x_start: float = 0.0
    seed: int = 0
    sample: int = 0
    method: str = "harmonic"
    track: Optional[dict] = None

    def __post_init__(self):
        if not (math.isfinite(self.s_omega0) and self.s_omega0 >= 0):
            raise ConfigError("s_omega0", self.s_omega0, "must be finite and >= 0")
        ck.finite("h0", self.h0)
        _band(self, (0.01, 3.0))
        _common_check(self)

    def target_psd(self, n):
        lo = 0.01 if self.n_min is None else self.n_min
        return self.s_omega0 * self.omega0 ** 2 / (np.asarray(n) ** 2 + lo ** 2)


@dataclass(frozen=True, eq=False)
class FilteredWhiteNoise(Profile):
    """Seed 004: q' = -2 pi f0 q + 2 pi sqrt(g0 v) w(t), every ``dt`` [s] over ``duration``,
    laid on x = x_start + v t (rear wheels see it delayed by wheelbase / v automatically)."""
    g0: float
    speed: float
    f0: float
    dt: float
    duration: float
    x_start: float = 0.0
    seed: int = 0
    sample: int = 0

    def __post_init__(self):
        for name in ("g0", "speed", "f0", "dt", "duration"):
            ck.positive(name, getattr(self, name))
        ck.finite("x_start", self.x_start)


@dataclass(frozen=True, eq=False)
class DippedJoint(Profile):
    """Dipped rail joint: V-shaped dip of ``depth`` [m] at ``position`` over ``length`` [m]."""
    position: float
    depth: float
    length: float

    def __post_init__(self):
        ck.finite("position", self.position)
        ck.non_negative("depth", self.depth)
        ck.positive("length", self.length)


@dataclass(frozen=True, eq=False)
class WheelIrregularity(Profile):
    """A wheel's own profile: ``profile`` (rail/road) + sum r_k sin(k (x - x_ref)/R + phi_k)
    + flats (``[{"length": L, "angle": a}]``, depth L^2 / (16 R)). Give each wheel its own
    profile index; order k excites k v / (2 pi R)."""
    radius: float
    orders: Tuple[int, ...] = ()
    amplitudes: Tuple[float, ...] = ()
    phases: Optional[Tuple[float, ...]] = None
    flats: Tuple[dict, ...] = ()
    profile: Profile = field(default_factory=Smooth)
    x_ref: float = 0.0
    seed: int = 0
    sample: int = 0

    def __post_init__(self):
        ck.positive("radius", self.radius)
        if len(self.orders) != len(self.amplitudes):
            raise ConfigError("amplitudes", len(self.amplitudes), f"needs one amplitude per order ({len(self.orders)})")
        self._set("orders", tuple(int(k) for k in self.orders))
        self._set("amplitudes", tuple(float(a) for a in self.amplitudes))
        self._set("flats", tuple(dict(f) for f in self.flats))


@dataclass(frozen=True, eq=False)
class ContactPatch(Profile):
    """Moving average of ``profile`` over a tyre contact patch of ``length`` [m]."""
    profile: Profile
    length: float
    spacing: float = 0.005

    def __post_init__(self):
        ck.positive("length", self.length)
        ck.positive("spacing", self.spacing)


ROAD_TAGS = {Iso8608: "iso8608", RailIrregularity: "rail_irregularity", Seed001Deck: "seed001_deck",
             FilteredWhiteNoise: "filtered_white_noise", WheelIrregularity: "wheel",
             ContactPatch: "contact_patch", DippedJoint: "dipped_joint"}


def road_fields(obj: Any) -> dict:
    """JSON fields of a road object (``class_`` is ``class`` in the core)."""
    from .spec import _fields
    d = _fields(obj)
    if "class_" in d:
        d["class"] = d.pop("class_")
    return d


def welch_psd(r, spacing: float, segment: int = 1 << 14) -> Tuple[np.ndarray, np.ndarray]:
    """One-sided Welch PSD (Hann window, 50 % overlap, mean removed per segment):
    (n [cycle/m], G [m^3])."""
    r = np.asarray(r, dtype=float)
    seg = int(min(segment, r.size))
    w = np.hanning(seg + 1)[:-1]  # periodic Hann
    u = np.sum(w * w)
    starts = range(0, r.size - seg + 1, seg // 2)
    acc = np.zeros(seg // 2 + 1)
    for s in starts:
        x = r[s:s + seg]
        acc += np.abs(np.fft.rfft((x - x.mean()) * w)) ** 2
    g = 2.0 * spacing * acc / (u * len(starts))
    g[0] /= 2.0
    if seg % 2 == 0:
        g[-1] /= 2.0
    return np.fft.rfftfreq(seg, spacing), g


def fit_iso8608_class(r, spacing: float, n_min: float = 0.011, n_max: float = 2.83, n0: float = 0.1,
                      waviness: float = 2.0) -> Tuple[str, float]:
    """ISO 8608 class of a measured profile: Gd(n0) = sum G_welch / sum (n/n0)^-w over the
    Welch bins in [n_min, n_max]; the class whose bounds [8e-6 4^k, 32e-6 4^k) hold it."""
    r = np.asarray(r, dtype=float)
    seg = 1 << int(math.ceil(math.log2(16.0 / (n_min * spacing))))
    seg = max(16, min(seg, 1 << int(math.floor(math.log2(r.size)))))
    n, g = welch_psd(r, spacing, seg)
    m = (n >= n_min) & (n <= n_max)
    gd = float(np.sum(g[m]) / np.sum((n[m] / n0) ** (-waviness)))
    k = int(np.clip(math.floor(math.log(gd / 8e-6, 4)) if gd > 0 else 0, 0, 7))
    return ISO_CLASSES[k], gd


def plot_profile(profile, ax=None):
    """r(x) [mm] of a random profile on its grid."""
    import matplotlib.pyplot as plt
    ax = ax or plt.gca()
    x, r = profile.samples()
    ax.plot(x, 1e3 * r, lw=0.6)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("r [mm]")
    return ax


def plot_psd(profile, ax=None):
    """Welch PSD of a random profile against its target and the ISO 8608 class bands, log-log."""
    import matplotlib.pyplot as plt
    ax = ax or plt.gca()
    x, r = profile.samples()
    dx = x[1] - x[0]
    n, g = welch_psd(r, dx, 1 << int(min(15, math.floor(math.log2(r.size)))))
    m = n > 0
    ax.loglog(n[m], g[m], lw=0.6, label="Welch")
    ax.loglog(n[m], profile.target_psd(n[m]), "k--", label="target")
    for k in range(8):
        lo = 8e-6 * 4.0 ** k * (n[m] / 0.1) ** -2.0
        ax.loglog(n[m], lo, color="0.8", lw=0.5)
        ax.text(n[m][-1], 16e-6 * 4.0 ** k * (n[m][-1] / 0.1) ** -2.0, ISO_CLASSES[k], fontsize=7, color="0.5")
    ax.set_xlabel("n [cycle/m]")
    ax.set_ylabel("G(n) [m^3]")
    ax.legend()
    return ax
