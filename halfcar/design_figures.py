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
    marks: list[tuple[str, float, float]],
    title: str,
) -> Figure:
    """The front (first objective up, second across) with ``marks``: (label, x, y)."""
    first, second = objectives
    fig = Figure(figsize=(7.2, 5.0), layout="constrained")
    ax = fig.subplots()
    x, y = front[second].values, front[first].values
    ax.plot(x, y, "-o", color="tab:blue", markersize=3.5, label="Pareto front (optima)")
    unconfirmed = ~front["success"].values.astype(bool)
    if unconfirmed.any():
        ax.plot(x[unconfirmed], y[unconfirmed], "x", color="tab:red", label="not confirmed")
    for (label, mx, my), marker in zip(marks, MARKERS * 4, strict=False):
        if np.isfinite(mx) and np.isfinite(my):
            ax.plot(mx, my, marker, markersize=7, linestyle="none", label=label)
    ax.set_xlabel(f"RMS {second} [{m.units[second]}]")
    ax.set_ylabel(f"RMS {first} [{m.units[first]}]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.02, 0.5))
    fig.suptitle(title, fontsize=10)
    return fig


def write(fig: Figure, folder: Path) -> list[Path]:
    """The front figure into ``folder``; the paths written."""
    return save(fig, folder / "pareto_front")
