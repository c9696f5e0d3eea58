"""``halfcar ride --plot DIR``: comfort and road holding against speed, and the trade-off carpet.

Drawn as :mod:`halfcar.paper.figures` draws: on a bare
:class:`matplotlib.figure.Figure` (no pyplot state), saved as PNG and SVG
without a date or software stamp, with a fixed SVG id salt, so the same
numbers give the same bytes.

- ``comfort_vs_speed``: the Wk-weighted ``a_w`` at the model's comfort point
  over ISO 2631-1 Annex C's comfort bands, and each We-weighted rotational ``a_w``;
- ``road_holding_vs_speed`` (models with tyres): RMS dynamic over static tyre
  load per tyre, with the 1/3 line (a Gaussian load then leaves the tyre
  unloaded about 0.13 % of the time);
- ``comfort_psd``: the spectrum behind the comfort figure: the one-sided PSD
  of the comfort point's weighted acceleration at the carpet's speed, per car,
  with the ``a_w`` it integrates to;
- ``tradeoff_carpet``: comfort against road holding (the worse axle) at the
  chosen speed, over the damping ratio and the spring rate, for passive and
  semi-active damping, the points whose 3 sigma travel passes the travel
  limit marked.  Without tyres, road holding is replaced by the travel.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from halfcar import ride
from halfcar.catalogue import Model
from halfcar.comfort import BANDS
from halfcar.evaluate import rms
from halfcar.road import iso8608

FORMATS = ("png", "svg")
DPI = 110
STYLES = {"passive": "-", "semi_active": "--"}
COLOURS = {"passive": "tab:blue", "semi_active": "tab:red"}
# Per tyre, in the model's order: a model may have any number of tyres.
TYRE_COLOURS = ("tab:green", "tab:purple", "tab:olive", "tab:brown")
BAND_COLOURS = ("#e8f5e9", "#f1f8e9", "#fffde7", "#fff3e0", "#fbe9e7", "#fce4ec")
# The carpet's grid: damping ratios and spring-rate factors on the car's springs.
CARPET_ZETA = np.geomspace(0.05, 1.2, 24)
CARPET_SPRINGS = (0.5, 0.71, 1.0, 1.41, 2.0)
SPRING_ALPHA = (0.35, 0.55, 1.0, 0.75, 0.9)
# Speeds drawn when the report has one: this range, the chosen speed marked.
# Every 0.25 m/s: the wheelbase filter's notches make a half car's comfort
# oscillate with speed at a few m/s, which coarser sampling would zig-zag.
DEFAULT_SPEEDS = np.linspace(5.0, 40.0, 141)


def save(fig: Figure, path: Path) -> list[Path]:
    """Write ``fig`` as ``path`` with each of :data:`FORMATS` as suffix; return the paths."""
    written = []
    with matplotlib.rc_context({"svg.hashsalt": "halfcar-ride"}):
        for suffix in FORMATS:
            target = path.with_suffix(f".{suffix}")
            metadata = {"Software": None} if suffix == "png" else {"Date": None, "Creator": None}
            fig.savefig(target, dpi=DPI, metadata=metadata)
            written.append(target)
    return written


def _title(report: ride.Report, what: str) -> str:
    return f"{report.model.name} on an ISO 8608 class {report.road_class} road: {what}"


def _column_style(label: str) -> dict:
    system = "semi_active" if "semi" in label else "passive"
    return {"linestyle": STYLES[system], "color": COLOURS[system]}


def _speed_report(report: ride.Report, columns: list[tuple[str, dict]]) -> ride.Report:
    """The report over a range of speeds: its own if it has several, else DEFAULT_SPEEDS."""
    if len(report.speeds) > 1:
        return report
    speeds = np.union1d(DEFAULT_SPEEDS, report.speeds)
    return ride.evaluate(report.model, report.road_class, speeds, columns, report.travel_limit)


def comfort_figure(report: ride.Report, chosen: np.ndarray) -> Figure:
    """a_w against speed: the comfort point's (Wk) over Annex C's bands, each rotational (We)."""
    r = report.roles
    panels = [(True, r.comfort)] if r.comfort is not None else []
    panels += [(False, name) for name in r.rotational]
    # Constrained layout keeps every label inside the canvas, one panel or several.
    fig = Figure(figsize=(6.0 * len(panels), 4.6), layout="constrained")
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    for ax, (vertical, name) in zip(axes, panels, strict=True):
        top = 0.0
        for column in report.columns:
            values = column.comfort_a_w if vertical else column.rotational_a_w[name]
            ax.plot(report.speeds, values, label=column.label, **_column_style(column.label))
            top = max(top, float(np.nanmax(values)))
            marked = np.isin(report.speeds, chosen)
            ax.plot(report.speeds[marked], values[marked], "o", **_column_style(column.label))
        ax.set_ylim(0.0, 1.15 * top if top > 0 else 1.0)
        if vertical:
            _comfort_bands(ax)
            ax.set_ylabel("Wk-weighted a_w [m/s$^2$]")
        else:
            ax.set_ylabel("We-weighted a_w [rad/s$^2$]")
        ax.set_xlabel("speed [m/s]")
        ax.set_title(f"{name} (the comfort point)" if vertical else name, fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize=9)
    fig.suptitle(_title(report, "ride comfort (ISO 2631-1)"), fontsize=11)
    return fig


def _comfort_bands(ax) -> None:
    """Annex C's bands as shades, each named at its lower edge beside the axes, where no
    curve can cover it (the bands overlap in the standard)."""
    low_lim, high_lim = ax.get_ylim()
    for (low, high, words), colour in zip(BANDS, BAND_COLOURS, strict=True):
        if low >= high_lim:
            continue
        ax.axhspan(low, min(high, high_lim), color=colour, zorder=0, linewidth=0)
        ax.axhline(low, color="grey", linewidth=0.5, zorder=0)
        ax.text(
            1.01,
            low,
            f"{words}\n(from {low:g})",
            transform=ax.get_yaxis_transform(),
            ha="left",
            va="bottom",
            fontsize=7,
            color="dimgrey",
        )
    ax.set_ylim(low_lim, high_lim)


def road_holding_figure(report: ride.Report, chosen: np.ndarray) -> Figure:
    """RMS dynamic over static tyre load per axle against speed."""
    fig = Figure(figsize=(7.5, 4.8), layout="constrained")
    ax = fig.subplots()
    for column in report.columns:
        style = _column_style(column.label)
        for k, (tyre, values) in enumerate(column.road_holding.items()):
            colour = TYRE_COLOURS[k % len(TYRE_COLOURS)]
            ax.plot(
                report.speeds,
                values,
                linestyle=style["linestyle"],
                color=colour,
                label=f"{column.label}, {tyre}",
            )
            marked = np.isin(report.speeds, chosen)
            ax.plot(report.speeds[marked], values[marked], "o", color=colour)
    ax.axhline(1.0 / 3.0, color="black", linewidth=0.8, linestyle=":")
    ax.text(
        report.speeds[0],
        1.0 / 3.0,
        " 1/3: the tyre unloaded ~0.13 % of the time",
        va="bottom",
        fontsize=8,
    )
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("RMS dynamic tyre load / static load [-]")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside: no note hidden
    fig.suptitle(_title(report, "road holding"), fontsize=11)
    return fig


def carpet_figure(m: Model, report: ride.Report, speed: float, overrides: dict) -> Figure:
    """Comfort against road holding over damping ratio x spring rate, passive and semi-active."""
    r = report.roles
    springs = [c.damper.spring for c in ride.corners(m, overrides)]
    base = {**m.defaults, **overrides}
    scale = np.asarray(CARPET_SPRINGS)[None, :]
    zeta = CARPET_ZETA[:, None]
    fig = Figure(figsize=(9.5, 6.2), layout="constrained")
    ax = fig.subplots()
    tyres = bool(r.tyre_loads)
    exceeded = None
    labels = []  # (x, y, text, colour) of each constant-ratio line's end
    for system in ride.SYSTEMS:
        params = {**overrides, **{k: base[k] * scale for k in springs}}
        params |= ride.damping(m, zeta, system, params)
        label = ride.SYSTEM_LABELS[system]
        grid = ride.evaluate(m, report.road_class, speed, [(label, params)], report.travel_limit)
        column = grid.columns[0]
        y = column.comfort_a_w  # (damping ratios, spring factors)
        travel = np.max(np.stack(list(column.travel.values())), axis=0)
        x = np.max(np.stack(list(column.road_holding.values())), axis=0) if tyres else travel
        colour = COLOURS[system]
        for k, factor in enumerate(CARPET_SPRINGS):  # constant spring rate
            # Softer springs fainter, stiffer ones darker: each line its own style.
            style = {
                "color": colour,
                "linewidth": 2.2 if factor == 1.0 else 1.0,
                "linestyle": STYLES[system],
                "alpha": SPRING_ALPHA[k],
            }
            named = f"{label}, suspension springs x {factor:g}"
            ax.plot(x[:, k], y[:, k], label=named, **style)
        for i in range(0, len(CARPET_ZETA), 4):  # constant damping ratio
            ax.plot(x[i, :], y[i, :], color=colour, linewidth=0.6, alpha=0.6)
            labels.append((x[i, -1], y[i, -1], f"ζ={CARPET_ZETA[i]:.2g}", colour))
        if report.travel_limit is not None:
            bad = 3.0 * travel > report.travel_limit
            exceeded = ax.scatter(
                x[bad],
                y[bad],
                s=14,
                facecolors="none",
                edgecolors="black",
                linewidths=0.6,
                zorder=3,
            )
    if exceeded is not None:
        exceeded.set_label(f"3σ travel > {report.travel_limit:g} m")
    _label_apart(ax, labels)
    worst = ", worst tyre" if len(r.tyre_loads) > 1 else ""
    worst_travel = ", worst suspension" if len(r.deflections) > 1 else ""
    ax.set_xlabel(
        f"RMS dynamic / static tyre load{worst} [-]"
        if tyres
        else f"RMS suspension deflection{worst_travel} [m]"
    )
    ax.set_ylabel(f"Wk-weighted a_w, {r.comfort} [m/s$^2$]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    limit = f", travel limit {report.travel_limit:g} m" if report.travel_limit else ""
    fig.suptitle(
        _title(report, f"trade-off at {speed:g} m/s over damping ratio 0.05-1.2{limit}"),
        fontsize=10,
    )
    return fig


PSD_FREQUENCIES = np.geomspace(0.1, 100.0, 400)  # Hz: ISO 2631-1's weightings' band


def psd_figure(report: ride.Report, speed: float) -> Figure:
    """The comfort output's spectrum at ``speed`` [m/s]: one-sided PSD of the weighted
    acceleration against frequency, each car's, with the ``a_w`` it integrates to."""
    from halfcar import frequency_response

    m, r = report.model, report.roles
    road = ride.road_input(m)
    own = {} if (name := m.speed_parameter(road)) is None else {name: speed}
    S0 = float(iso8608(report.road_class, speed))
    fig = Figure(figsize=(7.5, 4.8), layout="constrained")
    ax = fig.subplots()
    omega = 2 * np.pi * PSD_FREQUENCIES
    unit = m.units[r.comfort]
    for column in report.columns:
        params = {k: float(np.asarray(v).flat[0]) for k, v in column.parameters.items()}
        two_sided = frequency_response.psd(m, road, r.comfort, omega, S0=S0, **own, **params)
        one_sided = 4 * np.pi * two_sided  # per Hz over f > 0: the same area
        a_w = float(rms(m, road, r.comfort, S0=S0, **own, **params))
        label = f"{column.label}: a_w = {a_w:.3g} {unit}"
        ax.loglog(PSD_FREQUENCIES, one_sided, label=label, **_column_style(column.label))
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"one-sided PSD of {r.comfort} [({unit})$^2$/Hz]".replace("^2)", "$^2$)"))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    fig.suptitle(
        _title(report, f"the comfort point's weighted spectrum at {speed:g} m/s"), fontsize=10
    )
    return fig


def _label_apart(ax, labels: list[tuple[float, float, str, str]]) -> None:
    """Write each label where it covers no earlier one: where the lines of constant damping
    ratio bunch up, a knot of overlapping labels says less than the few that can be read.
    Measured on the laid-out figure, with a margin for the layout's last adjustments."""
    fig = ax.figure
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw_without_rendering()
    placed = []
    for x, y, text, colour in labels:
        if not (np.isfinite(x) and np.isfinite(y)):
            continue
        label = ax.annotate(text, (x, y), fontsize=6, color=colour)
        box = label.get_window_extent(renderer).expanded(1.3, 1.6)
        if any(box.overlaps(other) for other in placed):
            label.remove()
        else:
            placed.append(box)


def carpet_speed(report: ride.Report, chosen: float | None = None) -> float:
    """The speed [m/s] the carpet is drawn at: ``chosen``, else the report's speed nearest
    the middle of its speeds (one the user asked for, never one between them)."""
    if chosen is not None:
        return float(chosen)
    middle = np.median(report.speeds)
    return float(report.speeds[np.argmin(np.abs(report.speeds - middle))])


def write(
    report: ride.Report,
    columns: list[tuple[str, dict]],
    overrides: dict,
    folder: Path,
    speed: float | None = None,
) -> list[Path]:
    """Every figure of the report into ``folder``, the carpet at ``speed`` [m/s] (default
    :func:`carpet_speed`'s); the paths written."""
    chosen = report.speeds
    over_speed = _speed_report(report, columns)
    written = []
    if report.roles.comfort is not None or report.roles.rotational:
        written += save(comfort_figure(over_speed, chosen), folder / "comfort_vs_speed")
    if report.roles.tyre_loads:
        written += save(road_holding_figure(over_speed, chosen), folder / "road_holding_vs_speed")
    speed = carpet_speed(report, speed)
    if report.roles.comfort is not None:
        written += save(psd_figure(report, speed), folder / "comfort_psd")
    try:
        ride.corners(report.model, overrides)
    except ValueError:  # no damping ratio defines its dampers: no carpet over it
        return written
    if report.roles.comfort is None or not report.roles.deflections:
        return written  # no comfort figure, or no travel to trade it against
    written += save(
        carpet_figure(report.model, report, speed, overrides), folder / "tradeoff_carpet"
    )
    return written
