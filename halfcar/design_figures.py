"""``halfcar design --pareto OUTPUT --plot DIR``: the Pareto front, drawn.

On a bare :class:`matplotlib.figure.Figure`, saved as PNG and SVG without a
date or software stamp (:func:`halfcar.ride_figures.save`): the front of the
two RMS objectives, the design the search started from, the optimum, and
each of the model's named cases (the seed's damping cases) under the same
road, so a reader sees how far each sits from the best trade.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from halfcar.catalogue import Model
from halfcar.ride_figures import save

MARKERS = ("s", "^", "v", "D", "P", "X", "*", "<", ">", "h")


def front_figure(
    m: Model,
    front,
    objectives: tuple[str, str],
    marks: list[tuple[str, float, float, bool]],
    title: str,
) -> Figure:
    """The front (first objective up, second across) with ``marks``: (label, x, y, whether
    the design keeps every limit); one that breaks a limit is drawn hollow: the front
    is the best within the limits, so such a design may lie beyond it."""
    first, second = objectives
    fig = Figure(figsize=(7.2, 5.0), layout="constrained")
    ax = fig.subplots()
    x, y = front[second].values, front[first].values
    limits = front.attrs.get("limits", [])
    label = "Pareto front within the limits" if limits else "Pareto front"
    ax.plot(x, y, "-o", color="tab:blue", markersize=3.5, label=label)
    unconfirmed = ~front["success"].values.astype(bool)
    if unconfirmed.any():
        ax.plot(x[unconfirmed], y[unconfirmed], "x", color="tab:red", label="not confirmed")
    for (label, mx, my, within), marker in zip(marks, MARKERS * 4, strict=False):
        if np.isfinite(mx) and np.isfinite(my):
            style = {} if within else {"markerfacecolor": "none"}
            text = label if within or not limits else f"{label} (breaks a limit)"
            ax.plot(mx, my, marker, markersize=7, linestyle="none", label=text, **style)
    ax.set_xlabel(f"RMS {second} [{_unit(m, second)}]")
    ax.set_ylabel(f"RMS {first} [{_unit(m, first)}]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.02, 0.5))
    fig.suptitle(title, fontsize=10)
    return fig


def _unit(m: Model, name: str) -> str:
    """The unit with its powers as mathtext (m/s$^2$)."""
    return m.units[name].replace("^2", "$^2$")


def write(fig: Figure, folder: Path) -> list[Path]:
    """The front figure into ``folder``; the paths written."""
    return save(fig, folder / "pareto_front")
