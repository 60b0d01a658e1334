"""Animation of a crossing: ``res.animate(path)`` and ``vbikit run CASE.toml --animate PATH``.

Each frame shows, in a side view, the deck's deflected shape along x, the road profile on it
and on the approaches, each vehicle at its position (body, axle masses, suspension and tyre
drawn as springs, a moving force or mass as an arrow), the time and each vehicle's speed, and
below it the contact forces against time with the frame's instant marked. Vertical motions
(deck, road, vehicles) are drawn magnified by the ``exaggeration`` written on the frame; the
vehicles' sizes are drawing sizes, not to scale.

What is drawn is the result's own values, not a re-computation:

- The deck between the nodes is the FE solution itself: ``nodal_displacement`` and
  ``nodal_rotation`` fix each element's cubic Hermite shape, evaluated by the core's shape
  functions (``Result.deck_shape``); a modal bridge's field is a sum of FE mode vectors, so
  the same holds for it. So the run needs its nodal histories: ``Outputs(all_nodes=True,
  every=k)`` (``vbikit run --animate`` sets them, ``k`` from the frame rate).
- Wheel x is ``wheel_position``; the tyre's foot is at the deck plus the road under it
  (``deflection_under_wheel + road_input``); an axle is at its drawing height plus its DOF's
  displacement; the body above a wheel at its drawing height plus the body's displacement at
  that wheel (bounce and pitch combined as the suspension sees them, from the vehicle's
  stiffness matrix).

A run on a Green's-function track (``vbikit.Track``) is drawn as a rail view: the rail at its
top irregularity (the "road" line) with its deflection under each wheel marked (the track's
Green's functions give it at the contacts, not between them, so no rail shape is invented
there), the receivers beside the track at their x with their distance y, and a third panel
with the free-field vertical velocity at each receiver against time (the instant marked at
the recorded receiver time nearest the frame).

Frames: one every ``playback / fps`` seconds of the run (``playback = 1``: real time), each
at the recorded instant nearest (no interpolation); a long run is decimated to the frame rate,
not rendered step by step.

Files: ``.mp4`` through ffmpeg when it is installed (``apt-get install ffmpeg``, ``conda
install ffmpeg``, or a static build on the PATH), else an animated ``.gif`` through Pillow
(``pip install pillow``) next to the requested path, with a warning. Neither is a dependency
of vbikit; matplotlib's animation writers do the encoding.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np

from .errors import ConfigError

__all__ = ["Animation", "Frame", "animate"]


@dataclass(frozen=True)
class Frame:
    """The values one frame draws (true values, before the exaggeration).

    time [s]; index into ``result.time``; nodal_index into ``result.nodal_time`` (-1 without
    a bridge); x [m] and w [m]: the deck's shape; road_x [m], road_r [m]: the road profile;
    wheel_x [m], contact [m] (deck + road under each wheel), axle [m] (the axle DOF's
    displacement, NaN for a wheel without one), body [m] (the body's displacement above the
    wheel, NaN without a suspension), force [N] per wheel; speed [m/s] per vehicle. On a track:
    rail_deflection [m] per wheel (the rail under the wheel), receiver_index into
    ``result.receiver_time`` (-1 without receivers) and receiver_velocity [m/s] per receiver
    at that time."""
    time: float
    index: int
    nodal_index: int
    x: np.ndarray
    w: np.ndarray
    road_x: np.ndarray
    road_r: np.ndarray
    wheel_x: np.ndarray
    contact: np.ndarray
    axle: np.ndarray
    body: np.ndarray
    force: np.ndarray
    speed: np.ndarray
    rail_deflection: np.ndarray = field(default_factory=lambda: np.zeros(0))
    receiver_index: int = -1
    receiver_velocity: np.ndarray = field(default_factory=lambda: np.zeros(0))


def _nice(v: float) -> float:
    """The 1-2-5 number at or below ``v``."""
    if not np.isfinite(v) or v <= 0:
        return 1.0
    e = np.floor(np.log10(v))
    m = v / 10 ** e
    return float((5 if m >= 5 else 2 if m >= 2 else 1) * 10 ** e)


def _spring(x: float, y0: float, y1: float, width: float, coils: int = 4) -> Tuple[np.ndarray, np.ndarray]:
    """A zigzag from (x, y0) to (x, y1): straight ends, ``coils`` zigzags between."""
    n = 2 * coils
    ys = np.concatenate([[y0], y0 + (y1 - y0) * (0.15 + 0.7 * np.arange(n + 1) / n), [y1]])
    xs = np.concatenate([[x], x + width * np.array([0.0] + [(-1) ** k for k in range(n - 1)] + [0.0]), [x]])
    return xs, ys


@dataclass(frozen=True)
class _WheelGeometry:
    j: int            # wheel index over the run
    dof: Optional[int]
    body: Optional[np.ndarray]  # body displacement above the wheel = body @ q (None: no suspension)


class Animation:
    """The frames of a crossing (see the module doc); ``save(path)`` writes them.

    fps: frames per second of the file; playback: run seconds per second of the file (1 =
    real time); time_window: (t0, t1) [s] of the run to show (default: all of it);
    exaggeration: vertical magnification (default: the 1-2-5 number that draws the largest
    deck deflection at 5% of the drawn length); simulation: the run's Simulation (default: the
    one ``vb.simulate`` attached; needed for the vehicles' geometry and the road between the
    wheels; without it the wheels are drawn at their contact points only); n_points: points
    along the deck (default: 8 per element, at least 200).
    """

    def __init__(self, result, fps: float = 20.0, time_window: Optional[Sequence[float]] = None,
                 exaggeration: Optional[float] = None, playback: float = 1.0, simulation=None,
                 n_points: Optional[int] = None):
        from . import _checks as ck
        self.result = result
        self.fps = ck.positive("fps", fps)
        self.playback = ck.positive("playback", playback)
        self.simulation = simulation if simulation is not None else getattr(result, "simulation", None)
        t = result.time
        if t.size < 1:
            raise ConfigError("result.time", "[]", "the result has no recorded time")
        self.has_deck = bool(np.isfinite(result.deck_length))
        if self.has_deck:
            if result.nodal_time.size == 0 or result.nodal_displacement.size == 0:
                raise ConfigError("outputs.all_nodes", False, "the animation draws the deck from the nodal histories: "
                                  "run with Outputs(all_nodes=True, every=k) (vbikit run --animate sets them)")
            if result.nodal_rotation.shape != result.nodal_displacement.shape:
                raise ConfigError("nodal_rotation", f"shape {result.nodal_rotation.shape}",
                                  "the deck's shape between the nodes needs the nodal rotations "
                                  "(recorded by this version of vbikit with Outputs(all_nodes=True))")
        times = result.nodal_time if self.has_deck else t
        t0, t1 = float(times[0]), float(times[-1])
        if time_window is not None:
            try:
                a, b = (float(v) for v in time_window)
            except (TypeError, ValueError):
                raise ConfigError("time_window", time_window, "must be a pair (t0, t1) [s]") from None
            if not (np.isfinite(a) and np.isfinite(b) and a < b):
                raise ConfigError("time_window", [a, b], "must be finite with t0 < t1")
            if b < t0 or a > t1:
                raise ConfigError("time_window", [a, b], f"must overlap the run, {t0:g} .. {t1:g} s")
            t0, t1 = max(a, t0), min(b, t1)
        # One frame every playback / fps seconds of the run, at the nearest recorded instant.
        step = self.playback / self.fps
        wanted = t0 + step * np.arange(int(np.floor((t1 - t0) / step + 1e-9)) + 1)
        r = np.clip(np.searchsorted(times, wanted), 0, times.size - 1)
        l_ = np.clip(r - 1, 0, times.size - 1)
        near = np.where(np.abs(times[l_] - wanted) <= np.abs(times[r] - wanted), l_, r)
        sel = np.unique(near[(times[near] >= t0 - 1e-12) & (times[near] <= t1 + 1e-12)])
        self.nodal_indices = sel if self.has_deck else np.full(sel.size, -1)
        self.indices = np.searchsorted(t, times[sel]) if self.has_deck else sel
        self.n_frames = int(sel.size)
        # A run on a Green's-function track: the rail view (see the module doc).
        self.has_track = bool(result.receiver_x.size) or getattr(self.simulation, "track", None) is not None
        rt = result.receiver_time
        if rt.size and result.receiver_velocity.size:
            frame_t = t[self.indices]
            r = np.clip(np.searchsorted(rt, frame_t), 0, rt.size - 1)
            l_ = np.clip(r - 1, 0, rt.size - 1)
            self.receiver_indices = np.where(np.abs(rt[l_] - frame_t) <= np.abs(rt[r] - frame_t), l_, r)
        else:
            self.receiver_indices = np.full(self.n_frames, -1)

        # The deck's shape at the frames, from the core's Hermite shape functions.
        if self.has_deck:
            n_el = max(result.node_x.size - 1, 1)
            n_x = int(n_points) if n_points is not None else max(200, 8 * n_el)
            x = np.union1d(np.linspace(result.node_x[0], result.node_x[-1], n_x), result.node_x)
            self.deck_x = x
            self.deck_w = result.deck_shape(x, rows=self.nodal_indices)
        else:
            self.deck_x = np.zeros(0)
            self.deck_w = np.zeros((self.n_frames, 0))

        wx = result.wheel_position[self.indices] if result.n_wheels else np.zeros((self.n_frames, 0))
        lo = min(0.0 if self.has_deck else np.inf, float(wx.min()) if wx.size else 0.0)
        hi = max(result.deck_length if self.has_deck else -np.inf, float(wx.max()) if wx.size else 1.0)
        if result.receiver_x.size:  # the receivers stay in view
            lo, hi = min(lo, float(result.receiver_x.min())), max(hi, float(result.receiver_x.max()))
        span = max(hi - lo, 1.0)
        self.x_range = (lo - 0.05 * span, hi + 0.05 * span)
        self._road()
        self._geometry()
        self._speeds()
        amp = max(float(np.max(np.abs(self.deck_w))) if self.deck_w.size else 0.0,
                  float(np.max(np.abs(self.road_r))) if self.road_r.size else 0.0,
                  self._rail_amplitude())
        if exaggeration is None:
            exaggeration = _nice(0.05 * span / amp) if amp > 0 else 1.0
        self.exaggeration = ck.positive("exaggeration", exaggeration)
        self._sizes(span)
        self._fig = None

    # --- data ------------------------------------------------------------------------------------

    def _rail_amplitude(self) -> float:
        d = self.result.deflection_under_wheel
        return float(np.max(np.abs(d[self.indices]))) if self.has_track and d.size else 0.0

    def _road(self) -> None:
        res, sim = self.result, self.simulation
        x = np.linspace(*self.x_range, 600)
        if sim is not None and sim.profiles:
            from .solve import evaluate_profile
            k = 0
            if sim.vehicles and sim.vehicles[0].wheel_profiles:
                k = sim.vehicles[0].wheel_profiles[0]
            self.road_x, self.road_r = x, evaluate_profile(sim.profiles[k], x)[0]
        else:  # without the profile: the road only where the wheels were
            if res.n_wheels:
                order = np.argsort(res.wheel_position[:, 0])
                self.road_x, self.road_r = res.wheel_position[order, 0], res.road_input[order, 0]
            else:
                self.road_x, self.road_r = x, np.zeros_like(x)

    def _geometry(self) -> None:
        res, sim = self.result, self.simulation
        self.vehicle_wheels: List[List[_WheelGeometry]] = []
        self.vehicle_offsets: List[np.ndarray] = []
        models = None
        if sim is not None and len(sim.vehicles) == len(res.vehicles):
            from .solve import vehicle_model
            models = [vehicle_model(r.vehicle) for r in sim.vehicles]
        for i in range(len(res.vehicles)):
            js = np.flatnonzero(res.wheel_vehicle == i)
            wheels = []
            offsets = np.zeros(js.size)
            for k, j in enumerate(js):
                if models is None:
                    wheels.append(_WheelGeometry(int(j), None, None))
                    continue
                w = models[i]["wheels"][k]
                offsets[k] = w["x_offset"]
                d = w["dof"]
                body = None
                if d is not None:
                    kd = np.asarray(models[i]["stiffness"], dtype=float)[d]
                    if kd[d] > 0:  # a suspension: the body point it pulls on, -sum_{i != d} K_di q_i / K_dd
                        body = -kd / kd[d]
                        body[d] = 0.0
                wheels.append(_WheelGeometry(int(j), d, body))
            self.vehicle_wheels.append(wheels)
            self.vehicle_offsets.append(offsets)

    def _speeds(self) -> None:
        res = self.result
        t = res.time
        self.speeds = np.zeros((self.n_frames, len(res.vehicles)))
        for i, wheels in enumerate(self.vehicle_wheels):
            if wheels and t.size > 1:
                v = np.abs(np.gradient(res.wheel_position[:, wheels[0].j], t))
                self.speeds[:, i] = v[self.indices]

    def frame(self, i: int) -> Frame:
        """The values frame ``i`` draws."""
        res = self.result
        k = int(self.indices[i])
        n_w = res.n_wheels
        axle = np.full(n_w, np.nan)
        body = np.full(n_w, np.nan)
        for v, wheels in enumerate(self.vehicle_wheels):
            q = res.vehicles[v].displacement[k] if res.vehicles[v].dof_names else np.zeros(0)
            for g in wheels:
                if g.dof is not None:
                    axle[g.j] = q[g.dof]
                if g.body is not None:
                    body[g.j] = float(g.body @ q)
        contact = (res.deflection_under_wheel[k] if res.deflection_under_wheel.size else 0.0) + res.road_input[k]
        rail = (res.deflection_under_wheel[k].copy() if self.has_track and res.deflection_under_wheel.size
                else np.full(n_w, np.nan))
        ri = int(self.receiver_indices[i])
        rv = res.receiver_velocity[ri].copy() if ri >= 0 else np.zeros(0)
        return Frame(float(res.time[k]), k, int(self.nodal_indices[i]), self.deck_x, self.deck_w[i],
                     self.road_x, self.road_r, res.wheel_position[k].copy(), np.asarray(contact, dtype=float),
                     axle, body, res.contact_force[k].copy(), self.speeds[i].copy(), rail, ri, rv)

    # --- drawing sizes -------------------------------------------------------------------------------

    def _sizes(self, span: float) -> None:
        """Drawing heights [m of the figure]: the tyre and suspension springs are long enough
        never to fold over at this exaggeration."""
        e = self.exaggeration
        amp = e * max(float(np.max(np.abs(self.deck_w))) if self.deck_w.size else 0.0,
                      float(np.max(np.abs(self.road_r))) if self.road_r.size else 0.0)
        u = max(amp, 0.012 * span)
        tyre, susp = 0.0, 0.0
        for f in (self.frame(i) for i in range(self.n_frames)):
            ok = np.isfinite(f.axle)
            if ok.any():
                tyre = max(tyre, float(np.max(np.abs(f.axle[ok] - f.contact[ok]))))
            ok2 = np.isfinite(f.body) & ok
            if ok2.any():
                susp = max(susp, float(np.max(np.abs(f.body[ok2] - f.axle[ok2]))))
        self.tyre_height = 1.5 * u + 2.0 * e * tyre
        self.suspension_height = 1.5 * u + 2.0 * e * susp
        self.body_height = 1.2 * u
        self.unit = u
        self.span = span
        # Room below the rail for the receivers' row.
        below = 2.5 * u if self.result.receiver_x.size else 0.5 * u
        self.y_range = (-amp - below, self.tyre_height + self.suspension_height + self.body_height + amp + 0.5 * u)

    def axle_height(self, displacement: float) -> float:
        """Drawn height [figure m] of an axle with DOF displacement ``displacement`` [m]."""
        return self.tyre_height + self.exaggeration * displacement

    def body_base(self, displacement: float) -> float:
        """Drawn height of the body's underside above a wheel, for body displacement [m]."""
        return self.tyre_height + self.suspension_height + self.exaggeration * displacement

    # --- the figure -----------------------------------------------------------------------------------

    def figure(self):
        """The Figure with every artist, showing frame 0 (created once)."""
        if self._fig is not None:
            return self._fig
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        res = self.result
        receivers = res.receiver_x.size > 0 and res.receiver_velocity.size > 0
        fig = Figure(figsize=(10, 7.4 if receivers else 5.6))
        FigureCanvasAgg(fig)
        if receivers:
            ax, axf, axr = fig.subplots(3, 1, gridspec_kw={"height_ratios": [2.2, 1, 1]})
        else:
            ax, axf = fig.subplots(2, 1, gridspec_kw={"height_ratios": [2.2, 1]})
        ax.set_xlim(*self.x_range)
        ax.set_ylim(*self.y_range)
        ax.set_xlabel("x [m]")
        ax.set_ylabel(f"vertical (motions x {self.exaggeration:g}) [m]")
        a: dict = {}
        e = self.exaggeration
        if self.has_deck:
            L = res.deck_length
            ax.plot([0, L], [0, 0], color="0.6", lw=0.6, ls=":")
            for xs in (0.0, L):
                ax.plot([xs], [-0.6 * self.unit], marker="^", color="0.3", ms=9)
            a["deck"], = ax.plot([], [], color="0.35", lw=3.0, label="deck")
        a["road"], = ax.plot([], [], color="k", lw=0.8, label="rail (its irregularity)" if self.has_track else "road")
        if self.has_track:
            a["rail_marks"], = ax.plot([], [], "v", color="C3", ms=6, zorder=5, label="rail deflection under the wheel")
            y_row = self.y_range[0] + 1.2 * self.unit
            for k, (xr, yr) in enumerate(zip(res.receiver_x, res.receiver_y)):
                name = res.receiver_names[k] if k < len(res.receiver_names) else f"r{k}"
                ax.plot([xr], [y_row], marker="s", color=f"C{4 + k % 6}", ms=6)
                ax.annotate(f"receiver {name}: y = {yr:g} m", (xr, y_row), textcoords="offset points",
                            xytext=(6, 2 - 9 * k), fontsize="x-small")
        a["wheels"] = []
        for wheels in self.vehicle_wheels:
            for g in wheels:
                tyre, = ax.plot([], [], color="C0", lw=1.0)
                susp, = ax.plot([], [], color="C2", lw=1.0)
                axle, = ax.plot([], [], "o", color="C0", ms=7)
                a["wheels"].append((g, tyre, susp, axle))
        a["bodies"] = [ax.fill([0], [0], color="C1", alpha=0.8)[0] for _ in self.vehicle_wheels]
        a["text"] = ax.text(0.01, 0.97, "", transform=ax.transAxes, va="top", fontsize="small", family="monospace")
        moving = "rail and vehicle" if self.has_track and not self.has_deck else "deck, road and vehicle"
        ax.text(0.99, 0.97, f"{moving} motions x {e:g}\nvehicle sizes not to scale",
                transform=ax.transAxes, va="top", ha="right", fontsize="small")
        ax.legend(loc="upper center", fontsize="x-small", ncol=2)
        t = res.time
        lo, hi = float(t[self.indices[0]]), float(t[self.indices[-1]])
        keep = (t >= lo) & (t <= hi)
        labels = res.wheel_labels
        for j in range(res.n_wheels):
            axf.plot(t[keep], res.contact_force[keep, j] / 1e3, lw=0.8, label=labels[j])
        a["cursor"] = axf.axvline(lo, color="k", lw=0.8)
        a["force_marks"], = axf.plot([], [], "ko", ms=3)
        axf.set_xlabel("time t [s]")
        axf.set_ylabel("contact force [kN]")
        if res.n_wheels:
            axf.legend(fontsize="x-small", ncol=4, loc="upper right")
        axf.grid(True, lw=0.3)
        if receivers:
            rt = res.receiver_time
            keep_r = (rt >= lo - 1e-12) & (rt <= hi + 1e-12)
            for k in range(res.receiver_x.size):
                name = res.receiver_names[k] if k < len(res.receiver_names) else f"r{k}"
                axr.plot(rt[keep_r], res.receiver_velocity[keep_r, k] * 1e3, lw=0.8, color=f"C{4 + k % 6}",
                         label=f"{name} (y = {res.receiver_y[k]:g} m)")
            a["receiver_cursor"] = axr.axvline(lo, color="k", lw=0.8)
            a["receiver_marks"], = axr.plot([], [], "ko", ms=3)
            axr.set_xlabel("time t [s]")
            axr.set_ylabel("free-field velocity [mm/s]")
            axr.legend(fontsize="x-small", loc="upper right")
            axr.grid(True, lw=0.3)
        fig.tight_layout()
        self._fig, self._artists = fig, a
        self.draw(0)
        return fig

    @property
    def artists(self) -> dict:
        """The figure's artists by name ("deck", "road", "wheels": (geometry, tyre, suspension,
        axle) per wheel, "bodies", "text", "cursor", "force_marks"; on a track "rail_marks",
        and with receivers "receiver_cursor", "receiver_marks")."""
        self.figure()
        return self._artists

    def draw(self, i: int):
        """Set every artist to frame ``i``; returns the changed artists."""
        self.figure()
        a, f, e = self._artists, self.frame(i), self.exaggeration
        res = self.result
        on = (f.road_x >= 0) & (f.road_x <= res.deck_length) if self.has_deck else np.zeros(f.road_x.size, bool)
        road_y = e * f.road_r.copy()
        if self.has_deck:
            road_y[on] += e * np.interp(f.road_x[on], f.x, f.w)
            a["deck"].set_data(f.x, e * f.w)
        a["road"].set_data(f.road_x, road_y)
        width = 0.004 * self.span
        for g, tyre, susp, axle in a["wheels"]:
            xj, cj = f.wheel_x[g.j], e * f.contact[g.j]
            if g.dof is None:  # a moving force or mass: an arrow down to the contact point
                tyre.set_data([xj, xj], [cj + self.tyre_height, cj])
                axle.set_data([xj], [cj])
                susp.set_data([], [])
                continue
            ya = self.axle_height(f.axle[g.j])
            tyre.set_data(*_spring(xj, cj, ya, width))
            axle.set_data([xj], [ya])
            if g.body is not None:
                susp.set_data(*_spring(xj, ya, self.body_base(f.body[g.j]), width))
            else:
                susp.set_data([], [])
        for v, wheels in enumerate(self.vehicle_wheels):
            poly = a["bodies"][v]
            if not wheels or all(g.dof is None for g in wheels):
                poly.set_xy(np.zeros((1, 2)))
                continue
            xs = np.array([f.wheel_x[g.j] for g in wheels])
            base = np.array([self.body_base(f.body[g.j]) if g.body is not None else self.axle_height(f.axle[g.j])
                             for g in wheels])
            order = np.argsort(xs)
            xs, base = xs[order], base[order]
            over = max(0.15 * (xs[-1] - xs[0]), 0.01 * self.span)
            if xs.size == 1:
                x0, x1, b0, b1 = xs[0] - over, xs[0] + over, base[0], base[0]
            else:  # the body's underside is the line through its points above the wheels
                slope = np.polyfit(xs, base, 1)[0]
                x0, x1 = xs[0] - over, xs[-1] + over
                b0 = base[0] - slope * over
                b1 = base[-1] + slope * over
            h = self.body_height
            poly.set_xy(np.array([[x0, b0], [x1, b1], [x1, b1 + h], [x0, b0 + h]]))
        lines = [f"t = {f.time:8.3f} s"]
        for v in range(len(res.vehicles)):
            lines.append(f"vehicle {v}: v = {f.speed[v]:.2f} m/s" if len(res.vehicles) > 1 else f"v = {f.speed[v]:.2f} m/s")
        a["text"].set_text("\n".join(lines))
        a["cursor"].set_xdata([f.time, f.time])
        a["force_marks"].set_data(np.full(res.n_wheels, f.time), f.force / 1e3)
        if "rail_marks" in a:
            a["rail_marks"].set_data(f.wheel_x, e * f.rail_deflection)
        if "receiver_marks" in a and f.receiver_index >= 0:
            tr = float(res.receiver_time[f.receiver_index])
            a["receiver_cursor"].set_xdata([tr, tr])
            a["receiver_marks"].set_data(np.full(f.receiver_velocity.size, tr), f.receiver_velocity * 1e3)
        return [a["road"], a["text"], a["cursor"], a["force_marks"]]

    # --- files --------------------------------------------------------------------------------------

    def save(self, path, dpi: int = 80) -> str:
        """Write the frames to ``path``: MP4 through ffmpeg (when installed, for ``.mp4`` or a
        path without extension), else an animated GIF through Pillow (``.gif``; an ``.mp4``
        request without ffmpeg writes ``<stem>.gif`` and warns). Returns the path written."""
        from matplotlib import animation
        path = os.fspath(path)
        stem, ext = os.path.splitext(path)
        ext = ext.lower()
        ffmpeg = animation.writers.is_available("ffmpeg")
        if ext in (".mp4", "") and ffmpeg:
            writer, out = animation.FFMpegWriter(fps=self.fps), path if ext else stem + ".mp4"
        elif ext in (".mp4", "", ".gif"):
            try:
                import PIL  # noqa: F401
            except ImportError:
                raise ImportError("writing an animation needs ffmpeg (for MP4: apt-get install ffmpeg) or Pillow "
                                  "(for GIF: pip install pillow)") from None
            out = stem + ".gif"
            if ext != ".gif":
                warnings.warn(f"ffmpeg is not installed: writing an animated GIF, {out} (install ffmpeg for MP4)",
                              stacklevel=3)
            writer = animation.PillowWriter(fps=self.fps)
        else:
            raise ConfigError("path", path, "the animation is written as .mp4 (ffmpeg) or .gif (Pillow)")
        fig = self.figure()
        d = os.path.dirname(out)
        if d:
            os.makedirs(d, exist_ok=True)
        with writer.saving(fig, out, dpi):
            for i in range(self.n_frames):
                self.draw(i)
                writer.grab_frame()
        return out


def animate(result, path, fps: float = 20.0, time_window: Optional[Sequence[float]] = None,
            exaggeration: Optional[float] = None, playback: float = 1.0, simulation=None, dpi: int = 80) -> str:
    """Write an animation of ``result`` to ``path`` (see :class:`Animation` and the module
    doc); returns the path written."""
    return Animation(result, fps=fps, time_window=time_window, exaggeration=exaggeration, playback=playback,
                     simulation=simulation).save(path, dpi=dpi)
