"""Vibration metrics of a response history, as ground-borne vibration assessments use them
(computed by the core's ``stats::vibration``):

- ``amplitude_spectrum(x, dt)``: one-sided amplitude spectrum (a sine of amplitude A at a bin
  frequency gives A; no window);
- ``third_octave_levels(v, dt)``: one-third-octave band levels, IEC 61260-1 base-10 bands
  (exact centres ``1000 * 10^(x/10)`` Hz, edges ``f_m 10^(+-1/20)``), ideal band filters in the
  frequency domain (the band energies add up to the total), dB re 1e-9 m/s for a velocity;
- ``running_rms(v, dt)``: running RMS over 1 s, linear (rectangular trailing) window by
  default, or ``weighting="exponential"`` with time constant ``tau`` (ISO 2631-1 eq. 3,
  DIN 4150-2: 1 s "slow", 0.125 s "fast"); the signal is taken at rest before its first
  sample.

Plots: :mod:`vbikit.vibration_plots`. Units: the signal's own (m/s for velocity levels),
time [s], frequency [Hz].
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from . import _checks as ck
from .errors import ConfigError

__all__ = ["VELOCITY_REFERENCE", "ThirdOctaveBands", "amplitude_spectrum", "third_octave_levels", "running_rms",
           "max_running_rms"]

VELOCITY_REFERENCE = 1e-9
"""Reference velocity [m/s] of vibration velocity levels."""


def _signal(x) -> np.ndarray:
    a = np.ascontiguousarray(np.asarray(x, dtype=float))
    if a.ndim != 1:
        raise ConfigError("signal", f"array of shape {a.shape}", "must be one-dimensional (one history)")
    return a


@dataclass(frozen=True)
class ThirdOctaveBands:
    """One-third-octave band analysis: band numbers ``index`` (centre ``1000 * 10^(x/10)``
    Hz), exact ``centre``, ``lower`` and ``upper`` edges [Hz], ``mean_square`` [unit^2] and
    ``level`` [dB re ``reference``] per band (-inf for an empty band)."""
    index: np.ndarray
    centre: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    mean_square: np.ndarray
    level: np.ndarray
    reference: float

    @property
    def nominal(self) -> Tuple[str, ...]:
        """Nominal band labels (1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8 times a power of 10)."""
        base = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)
        out = []
        for x in self.index.tolist():
            v = base[x % 10] * 10.0 ** (x // 10 + 3)
            out.append(f"{v:g}")
        return tuple(out)

    @property
    def total_level(self) -> float:
        """Level of the sum of the band energies [dB re reference]."""
        return float(10.0 * np.log10(self.mean_square.sum() / self.reference ** 2))


def amplitude_spectrum(x, dt: float) -> Tuple[np.ndarray, np.ndarray]:
    """Frequencies [Hz] and one-sided amplitudes of ``x`` sampled every ``dt`` [s]."""
    from . import _core
    return _core.amplitude_spectrum(_signal(x), ck.number("dt", dt))  # dt > 0: the core's rule


def third_octave_levels(v, dt: float, f_min: float = 1.0, f_max: Optional[float] = None,
                        reference: float = VELOCITY_REFERENCE) -> ThirdOctaveBands:
    """One-third-octave levels of ``v`` (step ``dt`` [s]) in the bands whose centres lie in
    ``[f_min, f_max]`` Hz (default 1 Hz to the largest centre below the Nyquist frequency
    ``1/(2 dt)``, capped at 10 kHz)."""
    from . import _core
    # dt, f_min, reference > 0 and f_min <= f_max <= 1/(2 dt): the core's rules.
    dt = ck.number("dt", dt)
    if f_max is None:
        f_max = min(0.5 / dt, 1e4) if dt > 0 else 1e4
    d = _core.third_octave_levels(_signal(v), dt, ck.number("f_min", f_min), ck.number("f_max", f_max),
                                  ck.number("reference", reference))
    return ThirdOctaveBands(reference=float(reference), **d)


def running_rms(v, dt: float, window: float = 1.0, weighting: str = "linear",
                tau: Optional[float] = None) -> np.ndarray:
    """Running RMS of ``v`` (step ``dt`` [s]), one value per sample: a linear trailing window
    of ``window`` [s] (default 1 s), or ``weighting="exponential"`` with time constant ``tau``
    [s] (default ``window``)."""
    from . import _core
    kind = ck.text("weighting", weighting, ("linear", "exponential"))
    # dt, window, tau > 0 (and a window not longer than 1000 signals): the core's rules;
    # the core names the window ``weighting.window``, the argument here is ``window``.
    name = "window" if kind == "linear" else "tau"
    w = {"type": kind, name: ck.finite(name, window if tau is None or kind == "linear" else tau)}
    try:
        return _core.running_rms(_signal(v), ck.number("dt", dt), json.dumps(w))
    except ConfigError as err:
        if err.field.startswith("weighting."):
            raise ConfigError(err.field[len("weighting."):], err.value, err.rule) from None
        raise


def max_running_rms(v, dt: float, **kw) -> float:
    """The largest value of :func:`running_rms` (the quantity vibration limits are set on)."""
    return float(np.max(running_rms(v, dt, **kw)))
