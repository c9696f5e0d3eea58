"""The paper's Figs. 3-10, drawn with matplotlib from the computed data.

Figures are built on :class:`matplotlib.figure.Figure` directly (no pyplot
state, no GUI backend: Agg for PNG, matplotlib's SVG writer for SVG) and saved
without a software stamp or date, and with a fixed SVG id salt, so the same
data gives the same bytes.  The panels sit at fixed places in inches rather
than by a layout engine: every text on them has a known size, and a layout
engine would measure them again on every save.  Legends sit outside the
panels, so no curve hides behind one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import LogLocator

from halfcar.catalogue import model
from halfcar.paper import analysis as an
from halfcar.paper.findings import Data

PANELS = (
    ("passive", "heave"),
    ("semi_active", "heave"),
    ("passive", "pitch"),
    ("semi_active", "pitch"),
)
SYSTEM_LABEL = {"passive": "passive", "semi_active": "semi-active"}
SYSTEM_STYLE = {"passive": "-", "semi_active": "--"}
LEVEL_COLOURS = {"light": "tab:blue", "typical": "tab:orange", "heavy": "tab:green"}
R_K_COLOURS = dict(zip(an.R_K, ("tab:blue", "tab:orange", "tab:green", "tab:red"), strict=True))
# Marker of the point where a curve reaches an output's limiting damping ratio.
LIMIT_MARKERS = {"front_deflection": "D", "rear_deflection": "s"}
FORMATS = ("png", "svg")
DPI = 110


@dataclass(frozen=True)
class FrequencyFigure:
    number: int
    output: str


@dataclass(frozen=True)
class RmsFigure:
    number: int
    x: str
    y: str
    combined: bool  # two panels (heave, pitch) with both systems, as the paper's Figs. 9-10


FREQUENCY_FIGURES = (
    FrequencyFigure(3, "heave_velocity"),
    FrequencyFigure(4, "pitch_velocity"),
    FrequencyFigure(5, "front_deflection"),
    FrequencyFigure(6, "rear_deflection"),
)
RMS_FIGURES = (
    RmsFigure(7, "heave_velocity", "pitch_velocity", False),
    RmsFigure(8, "front_deflection", "rear_deflection", False),
    RmsFigure(9, "front_deflection", "heave_velocity", True),
    RmsFigure(10, "front_deflection", "pitch_velocity", True),
)


@dataclass(frozen=True)
class Layout:
    """Figure size and the margins and gaps around a grid of panels [in]."""

    width: float
    height: float
    left: float
    right: float
    top: float
    bottom: float
    column_gap: float
    row_gap: float

    def panels(self, fig: Figure, rows: int, cols: int, **kwargs) -> np.ndarray:
        """A ``rows`` x ``cols`` array of axes placed by these margins."""
        panel_w = (self.width - self.left - self.right - (cols - 1) * self.column_gap) / cols
        panel_h = (self.height - self.top - self.bottom - (rows - 1) * self.row_gap) / rows
        grid = fig.add_gridspec(
            rows,
            cols,
            left=self.left / self.width,
            right=1 - self.right / self.width,
            bottom=self.bottom / self.height,
            top=1 - self.top / self.height,
            wspace=self.column_gap / panel_w,
            hspace=self.row_gap / panel_h,
        )
        return grid.subplots(squeeze=False, **kwargs)

    def below(self, inches: float) -> float:
        """Figure fraction ``inches`` above the figure's bottom edge."""
        return inches / self.height


FREQUENCY_LAYOUT = Layout(11, 9.0, 0.85, 0.3, 0.65, 1.5, 0.9, 0.4)
RMS_LAYOUT = Layout(11, 9.6, 0.85, 0.3, 1.15, 1.65, 0.9, 0.75)
COMBINED_LAYOUT = Layout(12, 6.6, 0.85, 0.3, 1.15, 1.4, 0.9, 0.0)
LEGEND_ROW = 0.27  # height of one legend line [in]


def _by_axle(values: dict[str, float]) -> dict[str, dict[str, float]]:
    """Damper values by axle, then by name without the axle: ``{"1": {"c_on": 2156, ...}}``.

    The dampers are the model's (:data:`analysis.DAMPERS`), each name ending in
    its axle's number.
    """
    axles: dict[str, dict[str, float]] = {}
    for name in an.DAMPERS:
        axles.setdefault(name[-1], {})[name[:-1]] = values[name]
    return axles


def _same_front_and_rear(values: dict[str, float]) -> bool:
    front, *others = _by_axle(values).values()
    return all(axle == front for axle in others)


def _case_label(system: str, level: str) -> str:
    """``light: c_s = 196 N s/m``, from the model's case (per axle where they differ)."""
    values = an.case_parameters(system, level)
    axles = _by_axle(values)
    if _same_front_and_rear(values):  # one label for every axle
        axles = {"": next(iter(axles.values()))}
    passive = all(len(set(v.values())) == 1 for v in axles.values())  # c_on = c_off = c_s
    parts = [
        f"c_s{a} = {next(iter(v.values())):g}"
        if passive
        else ", ".join(f"{kind}{a} = {x:g}" for kind, x in v.items())
        for a, v in axles.items()
    ]
    (unit,) = {an.unit(name) for name in values}
    return f"{level}: {', '.join(parts)} {unit}"


def _legend_title(system: str) -> str:
    same = all(_same_front_and_rear(an.case_parameters(system, lv)) for lv in an.LEVELS)
    return f"{SYSTEM_LABEL[system]} damping" + (", the same front and rear" if same else "")


def save(fig: Figure, path: Path) -> list[Path]:
    """Write ``fig`` as ``path`` with each of :data:`FORMATS` as suffix; return the paths."""
    written = []
    with matplotlib.rc_context({"svg.hashsalt": "halfcar-paper"}):
        for suffix in FORMATS:
            target = path.with_suffix(f".{suffix}")
            metadata = {"Software": None} if suffix == "png" else {"Date": None, "Creator": None}
            fig.savefig(target, dpi=DPI, metadata=metadata)
            written.append(target)
    return written


def frequency_plot(
    spec: FrequencyFigure,
    omega: np.ndarray,
    responses: dict[tuple[str, str, str], np.ndarray],
    natural: tuple[float, ...],
) -> Figure:
    """One of Figs. 3-6: |H| of one output, four panels, three damping cases each.

    Each column's damping cases are named once, in a legend under it.
    """
    out = an.declared_output(spec.output)
    layout = FREQUENCY_LAYOUT
    fig = Figure(figsize=(layout.width, layout.height))
    axes = layout.panels(fig, 2, 2, sharex=True)
    for letter, ax, (system, input_type) in zip("abcd", axes.flat, PANELS, strict=True):
        for level in an.LEVELS:
            ax.loglog(
                omega,
                responses[(system, input_type, level)],
                color=LEVEL_COLOURS[level],
                label=_case_label(system, level),
            )
        for w in natural:
            ax.axvline(w, color="0.6", linestyle=":", linewidth=1)
        ax.set_title(f"({letter}) {SYSTEM_LABEL[system]}, {input_type} input")
        ax.set_ylabel(f"|{out.symbol.replace('_', '')} / v_in| [{an.response_unit(out.name)}]")
        # Minor grid at 2 and 5 times each power of ten: enough to read a log
        # scale by, and a third of the ticks (matplotlib makes each at a cost).
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_minor_locator(LogLocator(subs=(2.0, 5.0)))
        ax.grid(True, which="both", alpha=0.3)
    for column, ax in enumerate(axes[1]):
        ax.set_xlabel("angular frequency ω [rad/s] (dotted: undamped natural frequencies)")
        box = ax.get_position()
        fig.legend(
            *ax.get_legend_handles_labels(),
            loc="upper center",
            bbox_to_anchor=((box.x0 + box.x1) / 2, layout.below(layout.bottom - 0.5)),
            fontsize=9,
            title=_legend_title(PANELS[column][0]),
            title_fontsize=9,
            frameon=False,
        )
    fig.suptitle(
        f"Fig. {spec.number}: transmissibility of {out.description} "
        f"({out.symbol.replace('_', '')}) per input velocity, Table 2's car"
    )
    return fig


def _curve(ax, x: np.ndarray, y: np.ndarray, colour: str, style: str) -> None:
    ax.plot(x, y, color=colour, linestyle=style)
    ax.plot(x[0], y[0], marker="o", markerfacecolor="white", color=colour)
    # An arrowhead two thirds of the way along (clear of the limit markers, which
    # sit lower): the direction of rising zeta_s.
    k = 2 * len(x) // 3
    ax.annotate(
        "",
        xy=(x[k + 1], y[k + 1]),
        xytext=(x[k], y[k]),
        arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 1.5},
    )


def _limit_text(zeta: np.ndarray) -> str:
    """One limiting zeta_s, or its range where it differs between the r_k."""
    found = zeta[np.isfinite(zeta)]
    if found.size == 0:
        return "none"
    low, high = found.min(), found.max()
    return f"{low:.4f}" if high - low < 5e-5 else f"{low:.4f}-{high:.4f}"


def _limited_outputs(spec: RmsFigure) -> tuple[str, ...]:
    """The figure's axes that are deflections: their limiting damping ratio is marked."""
    return tuple(y for y in (spec.x, spec.y) if y in an.DEFLECTIONS)


def _mark_limits(ax, spec: RmsFigure, system: str, input_type: str, marks: an.LimitMarks) -> None:
    xi, yi = an.SEED_OUTPUTS.index(spec.x), an.SEED_OUTPUTS.index(spec.y)
    for y in _limited_outputs(spec):
        at = marks.rms[system][input_type][y]
        for r, r_k in enumerate(an.R_K):
            if np.isfinite(marks.zeta[input_type][y][r]):
                ax.plot(
                    at[xi, r],
                    at[yi, r],
                    marker=LIMIT_MARKERS[y],
                    markersize=7,
                    color=R_K_COLOURS[r_k],
                    markeredgecolor="black",
                    zorder=3,
                )


def _legend_rows(spec: RmsFigure, marks: an.LimitMarks) -> list[list[tuple[Line2D, str]]]:
    """The legend of Figs. 7-10, one list per line: r_k, line styles, each limit marker."""
    r_k_row = [
        (
            Line2D([], [], color=R_K_COLOURS[r_k]),
            f"r_k = {r_k:g} (k_s = {an.spring_rate(r_k):.0f} {an.unit('k_s1')})",
        )
        for r_k in an.R_K
    ]
    style_row = [
        (Line2D([], [], color="black", linestyle=style), SYSTEM_LABEL[system])
        for system, style in SYSTEM_STYLE.items()
    ]
    limit_rows = []
    for y in _limited_outputs(spec):
        values = ", ".join(
            f"{_limit_text(marks.zeta[t][y])} ({t} input)" for t in model(an.MODEL).input_names
        )
        marker = Line2D(
            [], [], linestyle="", marker=LIMIT_MARKERS[y], color="0.7", markeredgecolor="black"
        )
        label = f"{y.replace('_', ' ')}: semi-active = passive at zeta_s = {values}"
        limit_rows.append([(marker, label)])
    return [r_k_row, style_row, *limit_rows]


def _legend(fig: Figure, rows: list[list[tuple[Line2D, str]]], layout: Layout) -> None:
    """Each row centred under the panels, the first ROW_HEIGHT under the axis labels."""
    for k, row in enumerate(rows):
        handles, labels = zip(*row, strict=True)
        fig.legend(
            handles,
            labels,
            loc="upper center",
            bbox_to_anchor=(0.5, layout.below(layout.bottom - 0.55 - k * LEGEND_ROW)),
            ncol=len(row),
            fontsize=9,
            frameon=False,
            borderpad=0.2,
        )


def rms_plot(
    spec: RmsFigure, zeta: np.ndarray, sweeps: dict[str, np.ndarray], marks: an.LimitMarks
) -> Figure:
    """One of Figs. 7-10: one RMS against another as zeta_s runs, one curve per r_k.

    Where an axis is a suspension deflection, each curve carries a marker at
    that deflection's limiting damping ratio (semi-active RMS = passive RMS;
    beyond it semi-active is the worse).
    """
    m = model(an.MODEL)
    xi, yi = an.SEED_OUTPUTS.index(spec.x), an.SEED_OUTPUTS.index(spec.y)
    ox, oy = an.declared_output(spec.x), an.declared_output(spec.y)
    if spec.combined:
        layout = COMBINED_LAYOUT
        fig = Figure(figsize=(layout.width, layout.height))
        panels = [
            (ax, [("passive", t), ("semi_active", t)], f"{t} input")
            for ax, t in zip(layout.panels(fig, 1, 2).flat, m.input_names, strict=True)
        ]
    else:
        layout = RMS_LAYOUT
        fig = Figure(figsize=(layout.width, layout.height))
        panels = [
            (ax, [(s, t)], f"{SYSTEM_LABEL[s]}, {t} input")
            for ax, (s, t) in zip(layout.panels(fig, 2, 2).flat, PANELS, strict=True)
        ]
    for letter, (ax, curves, title) in zip("abcd", panels, strict=False):
        input_type = curves[0][1]
        i = m.input_names.index(input_type)
        for system, _ in curves:
            for r, r_k in enumerate(an.R_K):
                _curve(
                    ax,
                    sweeps[system][i, xi, r],
                    sweeps[system][i, yi, r],
                    R_K_COLOURS[r_k],
                    SYSTEM_STYLE[system],
                )
            _mark_limits(ax, spec, system, input_type, marks)
        ax.set_title(f"({letter}) {title}")
        ax.set_xlabel(f"RMS {ox.description} [{an.unit(spec.x)}]")
        ax.set_ylabel(f"RMS {oy.description} [{an.unit(spec.y)}]")
        ax.grid(True, alpha=0.3)
    _legend(fig, _legend_rows(spec, marks), layout)
    fig.suptitle(
        f"Fig. {spec.number}: RMS {oy.description} against RMS {ox.description}\n"
        f"zeta_s from {zeta[0]:g} (open circle) to {zeta[-1]:g}, arrows point to rising "
        f"zeta_s; Table 2's car with k_s = k_t / r_k; S0 = {an.S0:g} {an.unit('S0')}"
        + (
            "\nfilled markers: the limiting damping ratio, beyond which semi-active is the worse"
            if _limited_outputs(spec)
            else ""
        ),
    )
    return fig


# A figure to draw: the function that builds it, its arguments, and the path
# to save it as (without suffix).
Job = tuple[Callable[..., Figure], tuple, Path]


def jobs(d: Data, folder: Path) -> list[Job]:
    """Figs. 3-10 from ``d``, to be saved in ``folder`` as ``fig<number>``."""
    frequency = [
        (
            frequency_plot,
            (spec, d.omega, d.responses[spec.output], d.modes.undamped_rad_s),
            folder / f"fig{spec.number}",
        )
        for spec in FREQUENCY_FIGURES
    ]
    rms = [
        (rms_plot, (spec, d.zeta, d.sweeps, d.limits), folder / f"fig{spec.number}")
        for spec in RMS_FIGURES
    ]
    return frequency + rms


def _draw(job: Job) -> list[Path]:
    plot, args, path = job
    return save(plot(*args), path)


def draw(figures: list[Job]) -> list[Path]:
    """Draw and save ``figures`` in this process; return the paths written, in order.

    Serially, on purpose: drawing in forked processes saved about 2 s, but a
    fork taken while a native thread pool (OpenBLAS, used by numpy and scipy
    before the figures) holds a lock can leave the child waiting for ever, and
    a reproduction that may hang is worse than a slower one.
    """
    return [path for job in figures for path in _draw(job)]


def draw_all(d: Data, folder: Path) -> list[Path]:
    """Draw Figs. 3-10 of ``d`` into ``folder`` as PNG and SVG; return the paths, by figure.

    Every number comes from ``d``: the figures only draw (see :func:`draw`).
    """
    return draw(jobs(d, folder))
