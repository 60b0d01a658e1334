"""Plots of a Result against time: the profile under the wheels (when the road is not
smooth), the vehicle response (when the vehicles have DOFs), the contact forces per wheel and
the midspan displacement with its static counterpart (when there is a bridge), in the layout
of the VBI lecture's figures. Saving uses the Agg canvas directly, so no display is needed."""

from __future__ import annotations

import os
from typing import Optional, Sequence

import numpy as np

import numpy as np

from .results import is_rotation

__all__ = ["plot_result"]


def plot_result(result, path: Optional[str] = None, positions: Optional[Sequence[float]] = None):
    """Draw ``result``; save to ``path`` (format from its extension) when given. Returns the
    matplotlib Figure. The deck panel shows the recorded positions nearest ``positions`` [m]
    (default: all of them) and the deck's overall peak. Panels without content are left out:
    the profile panel on a smooth road (every wheel's road input exactly 0), the vehicle panel
    when no vehicle has a DOF. Translations are drawn in mm, rotations (pitch, roll) in mrad."""
    t = result.time
    has_deck = result.output_positions.size > 0 and result.displacement.size > 0
    has_profile = result.road_input.size > 0 and bool(np.any(result.road_input != 0.0))
    has_dofs = any(v.dof_names for v in result.vehicles)
    n = int(has_profile) + int(has_dofs) + 1 + int(has_deck)
    if path is not None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        fig = Figure(figsize=(8, 2.25 * n + 0.5))
        FigureCanvasAgg(fig)
    else:
        import matplotlib.pyplot as plt
        fig = plt.figure(figsize=(8, 2.25 * n + 0.5))
    axes = np.atleast_1d(fig.subplots(n, 1, sharex=True))
    labels = result.wheel_labels
    panels = iter(axes)

    if has_profile:
        ax = next(panels)
        for j in range(result.n_wheels):
            ax.plot(t, result.road_input[:, j] * 1e3, label=labels[j])
        ax.set_ylabel("input profile r [mm]")
        ax.set_title("Road profile under the wheels")
        if result.n_wheels > 1:
            ax.legend(fontsize="small")

    if has_dofs:
        ax = next(panels)
        rotations = False
        for v in result.vehicles:
            for k, dof in enumerate(v.dof_names):
                rot = is_rotation(dof)
                rotations |= rot
                name = f"{v.name}: {dof}" if len(result.vehicles) > 1 else dof
                ax.plot(t, v.displacement[:, k] * 1e3, label=f"{name} [mrad]" if rot else name)
        ax.set_ylabel("vehicle DOF [mm, mrad]" if rotations else "vehicle DOF [mm]")
        ax.set_title("Vehicle response (from static equilibrium)")
        ax.legend(fontsize="small", ncol=2)

    ax = next(panels)
    for j in range(result.n_wheels):
        ax.plot(t, result.contact_force[:, j] / 1e3, label=labels[j])
    if result.static_wheel_load.size:
        for j, w in enumerate(result.static_wheel_load):
            ax.axhline(w / 1e3, color=f"C{j}", lw=0.6, ls=":")
    ax.set_ylabel("contact force P [kN]")
    ax.set_title("Contact forces (dotted: static wheel loads)")
    if result.n_wheels:
        ax.legend(fontsize="small")

    if has_deck:
        ax = next(panels)
        if positions is None:
            cols = list(range(result.output_positions.size))
        else:
            cols = list(dict.fromkeys(result.position_column(x) for x in np.atleast_1d(positions)))
        for c, k in enumerate(cols):
            x = result.output_positions[k]
            ax.plot(t, result.displacement[:, k] * 1e3, color=f"C{c}", label=f"x = {x:g} m")
            if result.static_displacement.size:
                ax.plot(t, result.static_displacement[:, k] * 1e3, "--", color=f"C{c}", lw=0.8)
        if np.isfinite(result.deck_peak_displacement):
            ax.plot([result.deck_peak_time], [result.deck_peak_displacement * 1e3], "kv", ms=5,
                    label=f"deck peak (x = {result.deck_peak_x:g} m)")
        ax.set_ylabel("deck w [mm]")
        where = ", ".join(f"{result.output_positions[k]:g}" for k in cols)
        ax.set_title(f"Bridge displacement at x = {where} m (dashed: quasi-static)")
        ax.legend(fontsize="small")
    axes[-1].set_xlabel("time t [s]")
    for ax in axes:
        ax.grid(True, lw=0.3)
    fig.tight_layout()
    if path is not None:
        fig.savefig(os.fspath(path), dpi=110)
    return fig
