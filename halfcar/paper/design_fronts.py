"""The seed's question answered: how good are its damping cases and its 2.2/0.2 rule?

The seed compares a few damping cases; an engineer wants the best trade.
Here the seed's car (Table 2, the paper's heave input and S0) gets its
Pareto fronts (:func:`halfcar.pareto`) of two comfort measures against front
suspension travel:

- the seed's own outputs: heave velocity against front deflection;
- the ISO 2631-1 Wk-weighted heave acceleration (``a_w``) against front deflection;

each twice: passive (``c_on = c_off`` per axle) and linear skyhook (``c_on``
and ``c_off`` free), over the same box.  The seed's named cases and its rule
(``c_on = 2.2 c_s``, ``c_off = 0.2 c_s`` over the paper's ``zeta_s`` range,
and passive ``c_s`` beside it) are drawn against them, and for each case the
report gives the best comfort either front reaches at the case's travel.
Writes ``pareto_fronts.png``/``.svg``, ``pareto_fronts.csv``.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import LogLocator, NullFormatter, ScalarFormatter

from halfcar.catalogue import model
from halfcar.evaluate import rms
from halfcar.paper import analysis as an
from halfcar.paper import figures
from halfcar.parameterisation import OFF_RATIO, ON_RATIO, paper_parameters
from halfcar.pareto_front import pareto

INPUT = "heave"
TRAVEL = "front_deflection"
COMFORT = ("heave_velocity", "heave_acceleration_wk")
POINTS = 24
FRONTS = ("passive", "linear skyhook")
FILES = ("pareto_fronts.png", "pareto_fronts.svg", "pareto_fronts.csv")
# The rule's curves over the paper's damping-ratio range.
RULE_ZETA = np.geomspace(an.ZETA_RANGE[0], an.ZETA_RANGE[1], 40)


def box() -> tuple[float, float]:
    """Every damper coefficient's range [N s/m]: the rule's lowest c_off to its highest
    c_on over the paper's zeta_s range, on Table 2's car."""
    lowest = paper_parameters(an.TABLE2_R_K, an.ZETA_RANGE[0], "semi_active")
    highest = paper_parameters(an.TABLE2_R_K, an.ZETA_RANGE[1], "semi_active")
    low = min(float(lowest[name]) for name in an.DAMPERS)
    high = max(float(highest[name]) for name in an.DAMPERS)
    return low, high


def _boxes() -> dict[str, dict]:
    m = model(an.MODEL)
    limits = box()
    return {
        "passive": {(d.c_on, d.c_off): limits for d in m.dampers},
        "linear skyhook": {name: limits for d in m.dampers for name in (d.c_on, d.c_off)},
    }


def fronts() -> dict[str, object]:
    """Per comfort output, the passive and linear-skyhook fronts (an xarray Dataset)."""
    return {
        y: pareto(an.MODEL, (y, TRAVEL), over=_boxes(), points=POINTS, input=INPUT, S0=an.S0)
        for y in COMFORT
    }


def _rms(params: dict) -> dict[str, float]:
    m = model(an.MODEL)
    values = rms(m, INPUT, [*COMFORT, TRAVEL], an.S0, **{**m.defaults, **params})
    return dict(zip([*COMFORT, TRAVEL], map(float, values), strict=True))


def cases() -> dict[str, dict[str, float]]:
    """The RMS of each of the seed's named cases."""
    return {c.name: _rms(c.values) for c in model(an.MODEL).cases}


def rules() -> dict[str, list[dict[str, float]]]:
    """The seed's passive c_s and its 2.2/0.2 rule over the paper's zeta_s range."""
    return {
        system: [_rms(paper_parameters(an.TABLE2_R_K, z, system)) for z in RULE_ZETA]
        for system in an.SYSTEMS
    }


def best_at_travel(front, comfort: str, travel: float) -> float | None:
    """The front's best comfort at the given travel (linear between its points), or None
    where the travel is outside the front's range."""
    x, y = front[TRAVEL].values, front[comfort].values
    order = np.argsort(x)
    if not (x[order][0] <= travel <= x[order][-1]):
        return None
    return float(np.interp(travel, x[order], y[order]))


def summarise(found: dict, seed_cases: dict) -> dict:
    """``summary.json``'s ``pareto_fronts``: the box, the fronts and the cases against them."""
    lo, hi = box()
    per_case = {}
    for name, values in seed_cases.items():
        per_case[name] = {
            **values,
            **{
                f"best_{y}_{front.replace(' ', '_')}": best_at_travel(
                    found[y].sel(front=front), y, values[TRAVEL]
                )
                for y in COMFORT
                for front in FRONTS
            },
        }
    return {
        "input": INPUT,
        "S0": an.S0,
        "box_N_s_per_m": [lo, hi],
        "points": POINTS,
        "all_confirmed": bool(all(bool(f.success.all()) for f in found.values())),
        "cases": per_case,
    }


def figure(found: dict, seed_cases: dict, rule: dict) -> Figure:
    """Two panels: each comfort output against front deflection, both fronts, the rules
    and the cases."""
    fig = Figure(figsize=(11.0, 4.8), layout="constrained")
    axes = fig.subplots(1, len(COMFORT))
    styles = {"passive": ("tab:blue", "-"), "linear skyhook": ("tab:red", "-")}
    rule_styles = {"passive": ("tab:blue", ":"), "semi_active": ("tab:red", ":")}
    for ax, y in zip(axes, COMFORT, strict=True):
        for front in FRONTS:
            data = found[y].sel(front=front)
            colour, style = styles[front]
            ax.plot(data[TRAVEL], data[y], style, color=colour, label=f"{front} front")
        for system, points in rule.items():
            colour, style = rule_styles[system]
            label = (
                "passive c_s, zeta_s "
                if system == "passive"
                else f"rule {ON_RATIO:g}/{OFF_RATIO:g} c_s, zeta_s "
            ) + f"{an.ZETA_RANGE[0]:g}..{an.ZETA_RANGE[1]:g}"
            ax.plot(
                [p[TRAVEL] for p in points],
                [p[y] for p in points],
                style,
                color=colour,
                label=label,
            )
        for (name, values), marker in zip(seed_cases.items(), "osD^v<", strict=False):
            ax.plot(
                values[TRAVEL],
                values[y],
                marker,
                color="black" if "semi" in name else "grey",
                linestyle="none",
                markersize=6,
                label=name,
            )
        ax.set_xscale("log")
        ax.set_yscale("log")
        for axis in (ax.xaxis, ax.yaxis):  # labelled at 1, 2 and 5 per decade only
            axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            axis.set_major_formatter(ScalarFormatter())
            axis.set_minor_formatter(NullFormatter())
        ax.set_xlabel(f"RMS {TRAVEL} [{an.unit(TRAVEL)}]")
        ax.set_ylabel(f"RMS {y} [{an.unit(y)}]".replace("^2", "$^2$"))
        ax.grid(True, which="both", alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right center", fontsize=8)
    fig.suptitle(
        f"{an.MODEL}, Table 2's car, {INPUT} input, S0 = {an.S0:g} {an.unit('S0')}: "
        "the best comfort for each travel",
        fontsize=10,
    )
    return fig


def write_csv(path: Path, found: dict) -> None:
    m = model(an.MODEL)
    names = [n for d in m.dampers for n in (d.c_on, d.c_off)]
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["comfort_output", "front", "point", "comfort_rms", f"{TRAVEL}_rms", *names])
        for y, data in found.items():
            for front in FRONTS:
                part = data.sel(front=front)
                for k in range(part.sizes["point"]):
                    row = [y, front, k, f"{float(part[y][k]):.9g}", f"{float(part[TRAVEL][k]):.9g}"]
                    w.writerow(row + [f"{float(part[n][k]):.9g}" for n in names])


def write(folder: Path) -> tuple[dict, list[Path]]:
    """Compute, draw and tabulate into ``folder``: (summary entry, files written)."""
    found, seed_cases, rule = fronts(), cases(), rules()
    written = figures.save(figure(found, seed_cases, rule), folder / "pareto_fronts")
    write_csv(folder / "pareto_fronts.csv", found)
    return summarise(found, seed_cases), [*written, folder / "pareto_fronts.csv"]


def section(summary: dict) -> str:
    """The ``report.md`` section."""
    lo, hi = summary["box_N_s_per_m"]
    lines = [
        "## The best trade: Pareto fronts of comfort against travel",
        "",
        "The seed compares damping cases; the question behind them is the best comfort for "
        f"the travel spent. `halfcar.pareto` traces the fronts of Table 2's car ({INPUT} "
        f"input, S0 = {summary['S0']:g}) with every damper coefficient in {lo:.4g}..{hi:.4g} "
        f"N s/m (the rule's range over zeta_s {an.ZETA_RANGE[0]:g}..{an.ZETA_RANGE[1]:g}): "
        "passive (c_on = c_off per axle) and linear skyhook (both free), each point an "
        "optimum with exact gradients. Dotted: the seed's passive c_s and its "
        f"c_on = {ON_RATIO:g} c_s, c_off = {OFF_RATIO:g} c_s rule over that zeta_s range.",
        "",
        "![Pareto fronts](pareto_fronts.png)",
        "",
        "Data: `pareto_fronts.csv`. Per case, its RMS and the best each front reaches at the "
        "case's front deflection (blank: outside the front's range):",
        "",
        "| case | heave velocity [m/s] | best passive | best skyhook | Wk a_w [m/s^2] "
        "| best passive | best skyhook | front deflection [m] |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]

    def cell(value: float | None) -> str:
        return "" if value is None else f"{value:.4g}"

    for name, c in summary["cases"].items():
        lines.append(
            f"| {name} | {cell(c['heave_velocity'])} | {cell(c['best_heave_velocity_passive'])} "
            f"| {cell(c['best_heave_velocity_linear_skyhook'])} "
            f"| {cell(c['heave_acceleration_wk'])} "
            f"| {cell(c['best_heave_acceleration_wk_passive'])} "
            f"| {cell(c['best_heave_acceleration_wk_linear_skyhook'])} | {cell(c[TRAVEL])} |"
        )
    if not summary["all_confirmed"]:
        lines += ["", "Some front points were not confirmed as optima by the KKT conditions."]
    return "\n".join(lines)
