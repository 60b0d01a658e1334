"""Random road and rail profiles, wheel irregularities, contact patch.

Each class is a profile like those of :mod:`vbikit.profiles` (usable under any wheel path of
``vbikit.simulate``); the synthesis happens in the Rust core, a pure function of the
parameters and ``(seed, sample)``. PSD conventions (one-sided, m^3 per cycle/m; ISO class
Gd(n0) = geometric mean of the class bounds, 16e-6 * 4^k m^3 for A..H; FRA and German rail
spectra converted from rad/m) are documented in ``crates/vbikit-core/src/excitation/psd.rs``.

- ``Iso8608(class_="C" | gd_n0=..., length=..., spacing=...)``
- ``RailIrregularity(spectrum="fra"|"german_low"|"german_high", class_=4, ...)``
- ``DeckRoughness(s_omega0, h0, ...)``: non-homogeneous bridge-deck roughness after the
  semi-analytical eccentric flexible vehicle paper (its eq 12 random part + the parabolic mean
  of its eq A.2; add local defects with ``+``)
- ``FilteredWhiteNoise(g0=6e-6, speed=20/3.6, f0=0.06, dt, duration)`` (the time-domain road of
  the energy-harvesting suspension paper)
- ``WheelIrregularity(radius, orders, amplitudes, flats, profile=rail)`` (per-wheel profile)
- ``ContactPatch(profile, length)``, ``DippedJoint(position, depth, length)``
- ``track={"side": "right", "coherence": {"type": "constant", "value": 0.8}}`` for the second
  wheel path / rail.
- ``welch_psd(r, spacing)``, ``fit_iso8608_class(r, spacing)``, ``plot_profile``, ``plot_psd``.

Synthesis methods of the random roads (``method``):

- ``"harmonic"`` (default): the harmonic sum (midpoint frequencies, random phases) evaluated
  once on a grid of ``spacing`` [m] (default: 16 points per shortest wavelength 1/n_max, ending
  exactly at ``x_start + length``) and interpolated by the cubic spline. Same realisation as
  ``"harmonic_exact"`` to the spline's error (~6e-5 of the amplitude in r and 2.5e-3 in r' at
  n_max, less below; somewhat more within a few grid intervals of the road's ends); costs
  ``n_harmonics`` operations per grid point, once.
- ``"harmonic_exact"``: the same sum evaluated at every wheel position and step, with exact
  r' and r'' (no ``spacing``). ``n_harmonics`` sines per wheel per step: the main job on a
  130 m class C road took 1.30 s this way against 52 ms with the default (25x); use it as a
  reference or for very long roads crossed briefly.
- ``"fft"``: inverse FFT with random phases on the ``spacing`` grid (needs ``spacing``): same
  PSD, a different realisation; cheapest for very long profiles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Optional, Tuple

import numpy as np

from . import _checks as ck
from .errors import ConfigError
from .profiles import Profile, Smooth

__all__ = ["Iso8608", "RailIrregularity", "DeckRoughness", "FilteredWhiteNoise", "WheelIrregularity",
           "ContactPatch", "DippedJoint", "ISO_CLASSES", "iso_class_gd", "welch_psd", "fit_iso8608_class",
           "plot_profile", "plot_psd", "ROAD_TAGS"]

from .roadstats import (ISO_CLASSES, fit_iso8608_class, iso_class_bounds, iso_class_gd, plot_profile, plot_psd,  # noqa: F401,E501
                        welch_coherence, welch_csd, welch_psd)


class _Synthesized(Profile):
    """A profile synthesised by the core on a grid: ``samples()``, ``plot()``."""

    def positions(self) -> np.ndarray:
        """x [m] of the synthesis grid (``samples()[0]``)."""
        return self.samples()[0]

    def samples(self) -> Tuple[np.ndarray, np.ndarray]:
        """(x [m], r [m]) on the synthesis grid, from the core: the knots and values of the
        spline a run interpolates (the exact harmonic sum, which has no grid: its values on
        the default grid of ``method="harmonic"``)."""
        from .solve import _core
        from .spec import to_json
        x, r = _core().profile_samples(to_json(self))
        return np.asarray(x, dtype=float), np.asarray(r, dtype=float)

    def target_psd(self, n: np.ndarray) -> np.ndarray:
        """The one-sided PSD G(n) [m^3] the profile is synthesised from, at spatial
        frequencies ``n`` [cycle/m] (from the core, where every spectral convention lives)."""
        from .solve import _core
        from .spec import to_json
        n = np.asarray(n, dtype=float)
        g = _core().target_psd(to_json(self), np.ascontiguousarray(n.reshape(-1)).tolist())
        return np.asarray(g, dtype=float).reshape(n.shape)

    def plot(self, ax=None, path=None):
        """Profile (left) and its Welch PSD against the target (and the ISO 8608 class bounds for
        roads), log-log (right); saved to ``path`` if given. Returns the two axes."""
        import matplotlib.pyplot as plt
        if ax is None:
            fig, ax = plt.subplots(1, 2, figsize=(11, 4))
        else:
            fig = ax[0].figure
        plot_profile(self, ax=ax[0])
        plot_psd(self, ax=ax[1])
        if path is not None:
            fig.tight_layout()
            fig.savefig(path)
        return ax


class _Random(_Synthesized):
    """Shared by the random roads and rails.

    length: extent of the profile [m] from ``x_start`` [m] (the wheels must stay on
        [x_start, x_start + length]).
    n_min, n_max: band of spatial frequencies [cycle/m] (defaults per spectrum).
    n_harmonics: number of harmonics of the harmonic methods.
    spacing: synthesis grid [m] (None: the default grid of ``"harmonic"``; ``"fft"`` needs
        one, ``"harmonic_exact"`` takes none).
    seed, sample: the random stream; sample k of a seed is ensemble member k.
    method: ``"harmonic"`` (default), ``"harmonic_exact"`` or ``"fft"`` (see the module doc).
    track: ``{"side": "right", "coherence": {...}}`` for the second wheel path or rail.
    """


COHERENCE_TYPES = ("identical", "independent", "constant", "exponential")
METHODS = ("harmonic", "harmonic_exact", "fft")


def _track(obj) -> None:
    """Coerce ``track = {"side": "left"|"right", "coherence": {...}}`` (coherence: identical,
    independent (default), constant ``value``, exponential ``n_c``) to a plain copy: the
    table's keys and tags and the numbers' types. The ranges (a constant coherence in [0, 1],
    n_c > 0 [cycle/m], a coherence on the right track only) are the core's."""
    t = obj.track
    if t is None:
        return
    if not isinstance(t, dict):
        raise ConfigError("track", t, "must be a table {side, coherence}")
    for k in t:
        if k not in ("side", "coherence"):
            raise ConfigError(f"track.{k}", t[k], "unknown field of a track (known: coherence, side)")
    out = {"side": ck.text("track.side", t.get("side"), ("left", "right"))}
    if "coherence" in t:
        c = t["coherence"]
        if not isinstance(c, dict):
            raise ConfigError("track.coherence", c, "must be a table {type, ...}")
        kind = ck.text("track.coherence.type", c.get("type"), COHERENCE_TYPES)
        known = {"constant": ("value",), "exponential": ("n_c",)}.get(kind, ())
        for k in c:
            if k != "type" and k not in known:
                raise ConfigError(f"track.coherence.{k}", c[k], f"unknown field of a {kind} coherence")
        out["coherence"] = {"type": kind, **{k: ck.finite(f"track.coherence.{k}", c.get(k)) for k in known}}
    obj._set("track", out)


def _seeds(obj) -> None:
    """``seed`` and ``sample``: integers in the core's range (u64); booleans refused."""
    for name in ("seed", "sample"):
        obj._set(name, ck.integer(name, getattr(obj, name), 0))


def _finite(obj, *names: str, optional: bool = False) -> None:
    """Coerce the named fields to finite floats (None kept where ``optional``)."""
    for name in names:
        v = getattr(obj, name)
        if not (optional and v is None):
            obj._set(name, ck.finite(name, v))


def _common(obj) -> None:
    """The synthesis fields of every random road, coerced; then every rule, in the core
    (band, grid, method, coherence; without synthesising)."""
    ck.text("method", obj.method, METHODS)
    _finite(obj, "length", "x_start")
    _finite(obj, "n_min", "n_max", "spacing", optional=True)
    obj._set("n_harmonics", ck.integer("n_harmonics", obj.n_harmonics, 0))
    _seeds(obj)
    _track(obj)
    ck.core_check("profile", obj, defer_non_finite=True)


@dataclass(frozen=True, eq=False)
class Iso8608(_Random):
    """ISO 8608 road, Gd(n) = Gd(n0) (n/n0)^-w [m^3] (one-sided, n in cycle/m).

    length: extent of the road [m] from ``x_start`` [m] (default 0).
    class_: ISO class "A".."H" (Gd(n0) = 16e-6 4^k m^3), or ``gd_n0`` [m^3] directly.
    n0: reference spatial frequency [cycle/m] (0.1); waviness: w (2).
    n_min, n_max: band [cycle/m] (0.011, 2.83: wavelengths 0.35 m to 91 m).
    The synthesis fields (spacing, n_harmonics, method, seed, sample, track) are those of
    every random road: see the module doc; the default method is the fast gridded harmonic
    sum.
    """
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
        # A class or gd_n0 >= 0, the class's letter, n0 > 0: the core's rules.
        _finite(self, "gd_n0", optional=True)
        if self.class_ is not None:
            ck.text("class", self.class_)
        _finite(self, "n0")
        self._set("waviness", ck.number("waviness", self.waviness))  # NaN: named by validate
        _common(self)

    @property
    def level(self) -> float:
        return float(self.gd_n0) if self.gd_n0 is not None else iso_class_gd(self.class_)


@dataclass(frozen=True, eq=False)
class RailIrregularity(_Random):
    """Rail vertical profile [m]: ``spectrum`` "fra" (US FRA classes, with ``class_`` 1-6),
    "german_low" or "german_high"; ``length`` [m] from ``x_start`` [m]. Default bands
    [cycle/m]: FRA 1/304.8 to 1/1.524, German 1/80 to 1. Synthesis fields as ``Iso8608``."""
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
        # FRA classes 1..6 (and none for the German spectra): the core's rules.
        ck.text("spectrum", self.spectrum, ("fra", "german_low", "german_high"))
        if self.class_ is not None:
            self._set("class_", ck.integer("class", self.class_, 0, 2 ** 32 - 1))
        _common(self)


@dataclass(frozen=True, eq=False)
class DeckRoughness(_Random):
    """Non-homogeneous bridge-deck roughness after the semi-analytical eccentric flexible
    vehicle paper: a random part with S(n) = s_omega0 omega0^2 / (n^2 + n_min^2) [m^3] (its
    eq 12, n in cycle/m) plus the parabolic mean 4 h0 xi (L - xi) / L^2 [m] (its eq A.2,
    xi = x - x_start, L = ``length``) over the deck.

    s_omega0: S(omega0) [m^3] (0: no random part); omega0: reference frequency [cycle/m]
        (1 / (2 pi)); h0: rise of the mean at mid-deck [m] (with ``method = "harmonic_exact"``
        kept beside the exact harmonic sum).
    Band default 0.01-3 cycle/m; synthesis fields as ``Iso8608``.
    """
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
        _finite(self, "s_omega0", "omega0", "h0")  # s_omega0 >= 0, omega0 > 0: the core's rules
        _common(self)


@dataclass(frozen=True, eq=False)
class FilteredWhiteNoise(_Synthesized):
    """Time-domain road of the energy-harvesting suspension paper: q' = -2 pi f0 q +
    2 pi sqrt(g0 v) w(t) with white noise w, sampled every ``dt`` [s] over ``duration`` [s] and
    laid on x = x_start + v t [m] (rear wheels see it delayed by wheelbase / v automatically).

    g0: road roughness coefficient [m^3] (the paper: 6e-6); speed: v [m/s] (the paper: 20 km/h);
    f0: lower cut-off frequency [Hz] (the paper: 0.06).
    """
    g0: float
    speed: float
    f0: float
    dt: float
    duration: float
    x_start: float = 0.0
    seed: int = 0
    sample: int = 0

    def __post_init__(self):
        # Each > 0, at least 4 samples over the duration: the core's rules.
        _finite(self, "g0", "speed", "f0", "dt", "duration", "x_start")
        _seeds(self)
        ck.core_check("profile", self)


@dataclass(frozen=True, eq=False)
class DippedJoint(Profile):
    """Dipped rail joint: V-shaped dip of ``depth`` [m] at ``position`` over ``length`` [m]."""
    position: float
    depth: float
    length: float

    def __post_init__(self):
        _finite(self, "position", "depth", "length")  # depth >= 0, length > 0: the core's rules
        ck.core_check("profile", self)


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
        # Types only; radius > 0, orders >= 1, one amplitude (and phase) per order, flats
        # shorter than the circumference: the core's rules.
        _finite(self, "radius", "x_ref")
        if not isinstance(self.profile, Profile):
            raise ConfigError("profile", self.profile, "must be a profile")
        orders = ck.sequence("orders", self.orders, "harmonic orders")
        self._set("orders", tuple(ck.integer(f"orders[{i}]", k, 0, 2 ** 32 - 1) for i, k in enumerate(orders)))
        amplitudes = ck.sequence("amplitudes", self.amplitudes, "amplitudes")
        self._set("amplitudes", tuple(ck.finite(f"amplitudes[{i}]", a) for i, a in enumerate(amplitudes)))
        if self.phases is not None:
            phases = ck.sequence("phases", self.phases, "phases")
            self._set("phases", tuple(ck.finite(f"phases[{i}]", a) for i, a in enumerate(phases)))
        flats = []
        for i, fl in enumerate(ck.sequence("flats", self.flats, "flats {length, angle}")):
            if not isinstance(fl, dict):
                raise ConfigError(f"flats[{i}]", fl, "must be a table {length, angle}")
            for k in fl:
                if k not in ("length", "angle"):
                    raise ConfigError(f"flats[{i}].{k}", fl[k], "unknown field of a flat (known: angle, length)")
            flats.append({"length": ck.finite(f"flats[{i}].length", fl.get("length")),
                          "angle": ck.finite(f"flats[{i}].angle", fl.get("angle", 0.0))})
        self._set("flats", tuple(flats))
        _seeds(self)
        ck.core_check("profile", self)


@dataclass(frozen=True, eq=False)
class ContactPatch(Profile):
    """Moving average r_a(x) = (1/a) int_{x-a/2}^{x+a/2} r of ``profile`` over a tyre contact
    patch of ``length`` a [m], resampled every ``spacing`` [m] (<= a/4). ``profile`` must have a
    finite extent: sampled, random (ISO 8608, rail, deck roughness, filtered noise; synthesised
    first, then averaged) or a sum with one. A sinusoid of wavelength lambda is scaled by
    |sin(pi a/lambda) / (pi a/lambda)|; the domain shrinks by a/2 at both ends."""
    profile: Profile
    length: float
    spacing: float = 0.005

    def __post_init__(self):
        if not isinstance(self.profile, Profile):
            raise ConfigError("profile", self.profile, "must be a profile")
        # length > 0, 0 < spacing <= length / 4 and the patch shorter than the profile's
        # extent (checked when the run is prepared): the core's rules.
        _finite(self, "length", "spacing")
        ck.core_check("profile", self)


ROAD_TAGS = {Iso8608: "iso8608", RailIrregularity: "rail_irregularity", DeckRoughness: "deck_roughness",
             FilteredWhiteNoise: "filtered_white_noise", WheelIrregularity: "wheel",
             ContactPatch: "contact_patch", DippedJoint: "dipped_joint"}


def road_fields(obj: Any) -> dict:
    """JSON fields of a road object (``class_`` is ``class`` in the core)."""
    from .spec import _fields
    d = _fields(obj)
    if "class_" in d:
        d["class"] = d.pop("class_")
    return d


_DEPRECATED = {"Seed001Deck": ("DeckRoughness", DeckRoughness)}


def __getattr__(name: str):
    """Deprecated aliases (module attribute access warns, then returns the new class)."""
    from ._deprecated import resolve
    return resolve(__name__, name, _DEPRECATED)
