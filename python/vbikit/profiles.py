"""Deterministic road profiles r(x) [m] (upward positive), functions of the global x [m].

``Smooth()``, ``Sampled(elevation, x=None, spacing=None, x_start=0)`` (not-a-knot cubic
spline through the samples, as MATLAB ``spline``), ``Ramp``, ``Step``, ``Bump`` (cosine bump;
negative height is a pothole), and sums (``a + b`` gives ``Sum((a, b))``).
``load_profile(path)`` reads a text file of samples.

Note: the VBI lecture's script shifts r so that r(0) = 0 under the wheel at the start; profiles here
are used as given (subtract ``elevation[0]`` yourself to reproduce that).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Optional, Tuple, Union

import numpy as np

from . import _checks as ck
from .errors import ConfigError

__all__ = ["Profile", "Smooth", "Sampled", "Ramp", "Step", "Bump", "Sum", "load_profile", "PROFILE_TYPES"]


class Profile(ck.Config):
    """Base of the profiles: supports ``+``."""

    def __add__(self, other: "Profile") -> "Sum":
        if not isinstance(other, Profile):
            return NotImplemented
        left = self.parts if isinstance(self, Sum) else (self,)
        right = other.parts if isinstance(other, Sum) else (other,)
        return Sum(tuple(left) + tuple(right))


@dataclass(frozen=True, eq=False)
class Smooth(Profile):
    """r(x) = 0."""


@dataclass(frozen=True, eq=False)
class Sampled(Profile):
    """Samples ``elevation`` [m] at ``x`` [m] (strictly increasing), or at
    ``x_start + i * spacing`` [m]; at least 2 samples, interpolated by a cubic spline.
    Every rule is the core's (checked when the profile is made, naming the field)."""
    elevation: np.ndarray
    x: Optional[np.ndarray] = None
    spacing: Optional[float] = None
    x_start: float = 0.0

    def __post_init__(self):
        # Types only; the rules (at least 2 samples, x or spacing but not both, one x per
        # sample, strictly increasing, spacing > 0) are the core's.
        self._set("elevation", ck.array("elevation", self.elevation, 1, "finite"))
        self._set("x_start", ck.finite("x_start", self.x_start))
        if self.x is not None:
            self._set("x", ck.array("x", self.x, 1, "finite"))
        if self.spacing is not None:
            self._set("spacing", ck.finite("spacing", self.spacing))
        ck.core_check("profile", self)

    @property
    def positions(self) -> np.ndarray:
        """Abscissae x_i [m] of the samples."""
        if self.x is not None:
            return self.x
        return self.x_start + self.spacing * np.arange(self.elevation.shape[0])


@dataclass(frozen=True, eq=False)
class Ramp(Profile):
    """Linear rise of ``height`` [m] over [start, start + length] [m]; constant after."""
    start: float
    length: float
    height: float

    def __post_init__(self):
        self._set("start", ck.finite("start", self.start))
        self._set("length", ck.finite("length", self.length))
        self._set("height", ck.finite("height", self.height))
        ck.core_check("profile", self)  # length > 0: the core's rule


@dataclass(frozen=True, eq=False)
class Step(Profile):
    """Jump of ``height`` [m] at ``position`` [m] (the jump's impulse is not modelled)."""
    position: float
    height: float

    def __post_init__(self):
        self._set("position", ck.finite("position", self.position))
        self._set("height", ck.finite("height", self.height))
        ck.core_check("profile", self)


@dataclass(frozen=True, eq=False)
class Bump(Profile):
    """Cosine bump r = h/2 (1 - cos(2 pi (x - start)/length)) on [start, start + length] [m];
    negative ``height`` [m] is a pothole."""
    start: float
    length: float
    height: float

    def __post_init__(self):
        self._set("start", ck.finite("start", self.start))
        self._set("length", ck.finite("length", self.length))
        self._set("height", ck.finite("height", self.height))
        ck.core_check("profile", self)  # length > 0: the core's rule


@dataclass(frozen=True, eq=False)
class Sum(Profile):
    """The sum of ``parts``."""
    parts: Tuple[Profile, ...]

    def __post_init__(self):
        parts = ck.sequence("parts", self.parts, "profiles")
        for i, p in enumerate(parts):
            if not isinstance(p, Profile):
                raise ConfigError(f"parts[{i}]", p, "must be a profile")
        self._set("parts", parts)
        ck.core_check("profile", self)  # at least one part: the core's rule


# Every vbikit profile is a Profile: these deterministic ones, and the random and per-wheel
# ones of roads.py (which builds on this module, so this one does not import it).
PROFILE_TYPES = (Profile,)


def load_profile(path: Union[str, os.PathLike], spacing: float = 0.2, x_start: float = 0.0) -> Sampled:
    """Read a profile from a text file (whitespace or comma separated; ``#`` comments).

    One column: elevations [m] every ``spacing`` [m] from ``x_start`` (the VBI lecture's
    profile-1.txt, dx = 0.20 m). Two columns: x [m], r [m].
    """
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read().replace(",", " ")
    except OSError as err:
        raise ConfigError("file", path, f"cannot read the profile file ({err.strerror})") from None
    rows = []
    for k, line in enumerate(text.splitlines()):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        try:
            rows.append([float(s) for s in line.split()])
        except ValueError:
            raise ConfigError("file", path, f"line {k + 1} is not numbers: {line[:40]!r}") from None
    if not rows:
        raise ConfigError("file", path, "the profile file holds no samples")
    width = len(rows[0])
    if width not in (1, 2) or any(len(r) != width for r in rows):
        raise ConfigError("file", path, "needs one column (elevation) or two columns (x, elevation) on every line")
    data = np.array(rows, dtype=float)
    if width == 1:
        return Sampled(data[:, 0], spacing=spacing, x_start=x_start)
    return Sampled(data[:, 1], x=data[:, 0])
