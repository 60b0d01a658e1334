"""Plots of a Result in the style of seed 000's Fig. 1: input profile under the wheels,
vehicle response, contact forces, midspan displacement with its static counterpart, all
against time. Saving uses the Agg canvas directly, so no display is needed."""

from __future__ import annotations

import os
from typing import Optional, Sequence

import numpy as np


__all__ = ["plot_result"]


def plot_result(result, path: Optional[str] = None, positions: Optional[Sequence[float]] = None):
    """Draw ``result``; save to ``path`` (format from its extension) when given. The deck
    panel shows the recorded positions nearest ``positions`` [m] (default: all of them).
    Returns the matplotlib Figure."""
    if path is not None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        fig = Figure(figsize=(8, 9))
        FigureCanvasAgg(fig)
    else:
        import matplotlib.pyplot as plt
        fig = plt.figure(figsize=(8, 9))
    t = result.time
    has_deck = result.output_positions.size > 0 and result.displacement.size > 0
    n = 4 if has_deck else 3
    axes = fig.subplots(n, 1, sharex=True)
    labels = [f"wheel {j}" for j in range(result.n_wheels)]

    ax = axes[0]
    for j in range(result.n_wheels):
        ax.plot(t, result.road_input[:, j] * 1e3, label=labels[j])
    ax.set_ylabel("input profile r [mm]")
    ax.set_title("Road profile under the wheels")

    ax = axes[1]
    for v in result.vehicles:
        for k, dof in enumerate(v.dof_names):
            ax.plot(t, v.displacement[:, k] * 1e3, label=f"{v.name}: {dof}" if len(result.vehicles) > 1 else dof)
    ax.set_ylabel("vehicle DOF [mm, mrad]")
    ax.set_title("Vehicle response (from static equilibrium)")
    if any(v.dof_names for v in result.vehicles):
        ax.legend(fontsize="small", ncol=2)

    ax = axes[2]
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
        ax = axes[3]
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
