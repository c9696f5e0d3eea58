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
    marks: list[tuple[str, float, float, tuple]],
    title: str,
) -> Figure:
    """The front (first objective up, second across) with ``marks``: (label, x, y, the
    limited outputs the design exceeds).

    A design that breaks a limit is drawn hollow and its legend names the limit:
    the front is the best within the limits, so such a design may lie beyond it.
    The axes frame the front and the designs near it; one far off is listed in
    the legend as off the axes rather than shrinking the front to a corner.
    """
    first, second = objectives
    fig = Figure(figsize=(10.5, 5.6), layout="constrained")
    ax = fig.subplots()
    x, y = front[second].values, front[first].values
    limits = front.attrs.get("limits", [])
    label = "Pareto front within the limits" if limits else "Pareto front"
    ax.plot(x, y, "-o", color="tab:blue", markersize=3.5, label=label)
    unconfirmed = ~front["success"].values.astype(bool)
    if unconfirmed.any():
        ax.plot(x[unconfirmed], y[unconfirmed], "x", color="tab:red", label="not confirmed")
    x_range, y_range = _frame(x), _frame(y)
    for (name, mx, my, exceeded), marker in zip(marks, MARKERS * 4, strict=False):
        if not (np.isfinite(mx) and np.isfinite(my)):
            continue
        broken = ", ".join(exceeded[:2]) + (f" +{len(exceeded) - 2}" if len(exceeded) > 2 else "")
        text = name if not exceeded else f"{name} (breaks {broken})"
        style = {"markerfacecolor": "none"} if exceeded else {}
        inside = x_range[0] <= mx <= x_range[1] and y_range[0] <= my <= y_range[1]
        if not inside:
            text += f", off the axes at ({mx:.3g}, {my:.3g})"
            mx, my = np.nan, np.nan  # listed, not drawn
        ax.plot(mx, my, marker, markersize=7, linestyle="none", label=text, **style)
    ax.set_xlim(*x_range)
    ax.set_ylim(*y_range)
    ax.set_xlabel(f"RMS {second} [{_unit(m, second)}]")
    ax.set_ylabel(f"RMS {first} [{_unit(m, first)}]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7.5, loc="center left", bbox_to_anchor=(1.02, 0.5))
    fig.suptitle(title, fontsize=10)
    return fig


def _frame(values: np.ndarray) -> tuple[float, float]:
    """The front's range on one axis, widened by its span on each side."""
    low, high = float(np.nanmin(values)), float(np.nanmax(values))
    span = max(high - low, 0.05 * abs(high))
    return low - span, high + span


def _unit(m: Model, name: str) -> str:
    """The unit with its powers as mathtext (m/s$^2$)."""
    return m.units[name].replace("^2", "$^2$")


def write(fig: Figure, folder: Path) -> list[Path]:
    """The front figure into ``folder``; the paths written."""
    return save(fig, folder / "pareto_front")
