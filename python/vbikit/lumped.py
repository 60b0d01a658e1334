"""Lumped-parameter mechanical systems (after the mechanical modelling lecture) and their
linear analysis.

A system is bodies (``{"type": "mass", "name", "mass"}`` [kg] or ``{"type": "rotor", "name",
"inertia"}`` [kg m^2]) and elements (``spring``, ``damper``, ``series_springs``,
``parallel_springs``, ``series_dampers``, ``parallel_dampers``, ``gear`` (ratio N1/N2),
``rack_pinion`` (J = m r^2), ``force``), exactly the core's JSON. An element end is a body
name or a point ``[[body, coefficient], ...]``; ``b`` omitted is ground; ``base_input`` on an
element to ground moves its ground end. Example, the lecture's two-mass drive::

    s = vb.drive_chain([0.02, 0.05], [800.0])
    s.natural_frequencies()          # [0, f_R1] Hz
    H = s.frequency_response(f)      # (n_f, p, m) complex
    t, y = s.step_response(0, 1e-4, 2000)

Invalid systems (an unconnected body, zero inertia, gear ratio <= 0, a mechanism where a
static solution is asked) raise :class:`vbikit.ConfigError` naming the element.
"""

from __future__ import annotations

import json
from typing import Dict, List, Optional, Sequence

import numpy as np

from .errors import ConfigError

__all__ = ["LumpedSystem", "drive_chain"]


def _core():
    from .solve import _core as c
    return c()


class LumpedSystem:
    """A lumped system; ``outputs`` (list of output dicts, e.g. ``{"type": "velocity", "of":
    "J1"}``; default: every coordinate's displacement) selects the state-space outputs."""

    def __init__(self, bodies: Sequence[dict], elements: Sequence[dict], inputs: Optional[Sequence[str]] = None,
                 wheels: Sequence[dict] = (), name: Optional[str] = None,
                 outputs: Optional[Sequence[dict]] = None):
        if not isinstance(bodies, (list, tuple)):  # at least one body: the core's rule
            raise ConfigError("bodies", bodies, "must be a list of body dicts")
        self.spec = {"bodies": list(bodies), "elements": list(elements), "wheels": list(wheels)}
        if inputs is not None:
            self.spec["inputs"] = list(inputs)
        if name is not None:
            self.spec["name"] = name
        self.outputs = None if outputs is None else list(outputs)

    def _json(self):
        return json.dumps(self.spec), (None if self.outputs is None else json.dumps(self.outputs))

    def analysis(self) -> Dict[str, object]:
        """{dof_names, input_names, output_names, mass, damping, stiffness, b0, b1 (input
        matrices of u and u'), a, b, c, d, frequencies_hz, mode_shapes, eigenvalues_re/_im,
        damped_frequencies_hz, damping_ratios}."""
        return _core().lumped_system(*self._json())

    def complex_modes(self):
        """(eigenvalues, shapes): the state matrix's eigenvalues (complex, sorted by |lambda|
        then imaginary part) and right eigenvectors as the columns of ``shapes`` (2n x 2n,
        states [q; q']), ``A @ shapes[:, k] = eigenvalues[k] * shapes[:, k]``. Normalised so
        the largest-magnitude displacement component is exactly 1 (the velocity part is then
        lambda times the displacement part)."""
        a = self.analysis()
        lam = np.asarray(a["eigenvalues_re"]) + 1j * np.asarray(a["eigenvalues_im"])
        return lam, np.asarray(a["complex_shapes_re"]) + 1j * np.asarray(a["complex_shapes_im"])

    def natural_frequencies(self) -> np.ndarray:
        """Undamped natural frequencies [Hz], ascending."""
        return np.asarray(self.analysis()["frequencies_hz"])

    def frequency_response(self, freqs_hz) -> np.ndarray:
        """H(j 2 pi f), shape (n_f, n_outputs, n_inputs)."""
        a = self.analysis()
        p, m = len(a["output_names"]), len(a["input_names"])
        re, im = _core().lumped_frequency_response(*self._json(), [float(f) for f in np.atleast_1d(freqs_hz)])
        return (np.asarray(re) + 1j * np.asarray(im)).reshape(-1, p, m)

    def transfer_function(self, output: int = 0, input: int = 0):
        """(num, den) polynomial coefficients, highest power first (numpy.polyval order).
        Denominator from the eigenvalues, numerator from the transmission zeros; verified
        against the direct H(j w) before return, ConfigError if the polynomial form is
        numerically unreliable (large systems, far outputs): use ``frequency_response``."""
        num, den = _core().lumped_transfer_polynomials(*self._json(), output, input)
        return np.asarray(num), np.asarray(den)

    def step_response(self, input: int, dt: float, n_t: int):
        """(t, y): unit step on ``input`` (exact ZOH stepping), y shape (n_t, n_outputs)."""
        y, _ = _core().lumped_time_response(*self._json(), input, dt, n_t, "step")
        return np.arange(n_t) * dt, np.asarray(y)

    def impulse_response(self, input: int, dt: float, n_t: int):
        """(t, y, direct_feedthrough): unit impulse on ``input``. ``y`` (n_t, n_outputs) is the
        regular part C e^{At} b (y[0] is the limit t -> 0+); ``direct_feedthrough`` (n_outputs,)
        is D[:, input], the weight of the Dirac delta(t) in each output, reported separately
        because a Dirac cannot be sampled."""
        y, d = _core().lumped_time_response(*self._json(), input, dt, n_t, "impulse")
        return np.arange(n_t) * dt, np.asarray(y), np.asarray(d)

    def static_response(self, inputs: Sequence[float]) -> np.ndarray:
        """K q = B0 u for constant inputs (refused for a mechanism)."""
        return np.asarray(_core().lumped_static_response(self._json()[0], [float(u) for u in inputs]))

    def vehicle_spec(self) -> dict:
        """The core's ``generic`` VehicleSpec dict of this system (declared ``wheels`` carry the
        tyres), to cross a bridge."""
        return json.loads(_core().lumped_vehicle(self._json()[0]))

    def bode(self, freqs_hz, output: int = 0, input: int = 0, path: Optional[str] = None):
        """Bode plot (magnitude in dB, phase in degrees) of one output/input pair; returns the
        matplotlib Figure (saved to ``path`` if given)."""
        from matplotlib.figure import Figure
        f = np.asarray(freqs_hz, dtype=float)
        h = self.frequency_response(f)[:, output, input]
        fig = Figure(figsize=(7, 6))
        ax1, ax2 = fig.subplots(2, 1, sharex=True)
        ax1.semilogx(f, 20 * np.log10(np.abs(h)))
        ax1.set_ylabel("magnitude [dB]")
        ax2.semilogx(f, np.degrees(np.unwrap(np.angle(h))))
        ax2.set_ylabel("phase [deg]")
        ax2.set_xlabel("frequency [Hz]")
        if path:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            FigureCanvasAgg(fig)
            fig.savefig(path)
        return fig

    def plot_step(self, input: int, dt: float, n_t: int, path: Optional[str] = None):
        """Step-response plot of every output; returns the Figure."""
        from matplotlib.figure import Figure
        t, y = self.step_response(input, dt, n_t)
        fig = Figure(figsize=(7, 4))
        ax = fig.subplots()
        ax.plot(t, y)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("step response")
        if path:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            FigureCanvasAgg(fig)
            fig.savefig(path)
        return fig


def drive_chain(inertias: Sequence[float], stiffnesses: Sequence[float], dampings: Sequence[float] = ()) -> LumpedSystem:
    """The mechanical modelling lecture's n-mass motor drive: rotors J1..Jn [kg m^2], shafts K [N m/rad] and dampers
    b [N m s/rad] between neighbours; inputs T (motor torque on J1) then T_L1..T_Ln (load
    torques, opposing). Outputs default to the angular velocities omega_1..omega_n."""
    n = len(inertias)
    if n == 0 or len(stiffnesses) != n - 1 or (len(dampings) not in (0, n - 1)):
        raise ConfigError("stiffnesses", list(stiffnesses), f"needs {max(n - 1, 0)} shaft values (dampings empty or the same)")
    names = [f"J{i + 1}" for i in range(n)]
    bodies = [{"type": "rotor", "name": names[i], "inertia": float(inertias[i])} for i in range(n)]
    elements: List[dict] = [{"type": "force", "a": names[0], "input": "T"}]
    elements += [{"type": "force", "a": [[names[i], -1.0]], "input": f"T_L{i + 1}"} for i in range(n)]
    for i in range(n - 1):
        elements.append({"type": "spring", "a": names[i], "b": names[i + 1], "stiffness": float(stiffnesses[i])})
        if dampings:
            elements.append({"type": "damper", "a": names[i], "b": names[i + 1], "damping": float(dampings[i])})
    return LumpedSystem(bodies, elements, name=f"{n}_mass_drive", outputs=[{"type": "velocity", "of": j} for j in names])
