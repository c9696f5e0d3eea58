"""``halfcar design``'s report: an optimum in an engineer's terms, as text or JSON.

Which outputs are comfort, road holding and travel is the declaration's
(:func:`halfcar.ride.roles`), never a name.
"""

from __future__ import annotations

import math

import numpy as np

from halfcar.catalogue import Model
from halfcar.comfort import verdict
from halfcar.design import DesignResult
from halfcar.ride import roles


def _number(value: float, unit: str = "") -> str:
    """Four significant digits, positional (10000, not 1e+04) where that is short."""
    if math.isfinite(value) and value != 0 and 1e-4 <= abs(value) < 1e7:
        text = np.format_float_positional(
            value, precision=4, unique=False, fractional=False, trim="-"
        )
    else:
        text = f"{value:.4g}"
    return f"{text} {unit}".rstrip()


def load_case(m: Model, result: DesignResult, road: str | None, speed: float | None) -> str:
    """The input and its density, in words."""
    where = f"an ISO 8608 class {road.upper()} road" if road else "white input velocity"
    at = f" at {speed:g} m/s" if speed is not None else ""
    return f"{where}{at} (input {result.input}, S0 = {result.S0:.4g} {m.units['S0']})"


def broken(result: DesignResult, output: str) -> bool:
    """Whether the design exceeds the limit on ``output``."""
    return result.rms[output] > result.limits[output] * (1 + 1e-8)


def _limit_words(m: Model, output: str, result: DesignResult, ratio: float | None) -> str:
    unit = m.units[output]
    if ratio is not None:
        bound = f"limit {ratio:g} x static"
    else:
        bound = f"limit {_number(result.limits[output], unit)}"
    if broken(result, output):
        bound += ", BROKEN"
    elif output in result.multipliers:
        bound += ", active"
    return bound


def outcome_lines(m: Model, result: DesignResult, ratios: dict[str, float]) -> list[str]:
    """Comfort with its ISO 2631-1 band, road holding against static load, travel."""
    r = roles(m)
    lines = []
    if r.comfort is not None:
        a_w = result.rms[r.comfort]
        lines.append(
            f"comfort: a_w = {_number(a_w, m.units[r.comfort])} at {r.comfort}: {verdict(a_w)}"
        )
    for name in r.rotational:
        lines.append(f"rotational comfort: {name} = {_number(result.rms[name], m.units[name])}")
    statics = m.static_loads(**result.params)
    for tyre, output in r.tyre_loads.items():
        load, static = result.rms[output], float(statics[tyre])
        line = (
            f"road holding, {tyre} tyre: {_number(load, 'N')} RMS = {load / static:.3f} x its "
            f"static load {_number(static, 'N')}"
        )
        if output in result.limits:
            line += f" ({_limit_words(m, output, result, ratios.get(output))})"
        lines.append(line)
    for damper, output in r.deflections.items():
        line = f"travel, {damper}: {output} {_number(result.rms[output], m.units[output])} RMS"
        if output in result.limits:
            line += f" ({_limit_words(m, output, result, ratios.get(output))})"
        lines.append(line)
    shown = {r.comfort, *r.rotational, *r.tyre_loads.values(), *r.deflections.values()}
    for output in result.limits:
        if output not in shown:
            value = _number(result.rms[output], m.units[output])
            lines.append(f"limited: {output} {value} RMS ({_limit_words(m, output, result, None)})")
    return lines


def _price_unit(m: Model, objective_unit: str, output: str, ratio: float | None) -> str:
    if ratio is not None:
        return f"{objective_unit} per unit of the ratio"
    return f"{objective_unit} per {m.units[output]}"


def text(
    m: Model,
    result: DesignResult,
    minimize: dict[str, float],
    boxes: dict[str, tuple[float, float]],
    ratios: dict[str, float],
    road: str | None,
    speed: float | None = None,
) -> str:
    """The report of one optimum."""
    units = {m.units[y] for y in minimize}
    # a weighted sum of outputs in different units is in the weights' units
    objective_unit = units.pop() if len(units) == 1 else "(weighted units)"
    if len(minimize) == 1 and next(iter(minimize.values())) == 1.0:
        what = f"RMS {next(iter(minimize))}"
    else:
        what = " + ".join(f"{w:g} x RMS {y}" for y, w in minimize.items())
    lines = [
        f"halfcar design {m.name} on {load_case(m, result, road, speed)}",
        f"minimise {what}: {_number(result.objective, objective_unit)}",
        f"{'optimum' if result.success else 'NOT an optimum'}: {result.message} "
        f"({result.nit} SLSQP iterations)",
        "",
    ]
    width = max(len(label) for label in boxes)
    for label, (low, high) in boxes.items():
        first = label.split(" = ")[0]
        unit = m.units[first]
        lines.append(
            f"  {label:<{width}}  {_number(result.params[first], unit):>16}   "
            f"(box {_number(low)} .. {_number(high)})"
        )
    lines += ["", *outcome_lines(m, result, ratios)]
    if result.multipliers:
        lines += ["", "active limits and their prices (the objective's fall per unit raised):"]
        for output, price in result.multipliers.items():
            ratio = ratios.get(output)
            bound = (
                f"{ratio:g} x static load"
                if ratio is not None
                else _number(result.limits[output], m.units[output])
            )
            price_text = "n/a" if not math.isfinite(price) else f"{price:.4g}"
            unit = _price_unit(m, objective_unit, output, ratio)
            lines.append(f"  {output} <= {bound}: {price_text} {unit}")
    bounds = [a for a in result.active if " at its " in a]
    if bounds:
        lines += ["", "at the box's edge: " + "; ".join(bounds)]
    return "\n".join(lines)


def front_text(m: Model, front, objectives: tuple[str, str], names: list[str]) -> str:
    """The Pareto front as a table, one row per point."""
    header = ["point", *(f"{y} [{m.units[y]}]" for y in objectives), *names]
    rows = [header]
    for k in range(front.sizes["point"]):
        point = front.isel(point=k)
        row = [str(k), *(f"{float(point[y]):.5g}" for y in objectives)]
        row += [f"{float(point[n]):.5g}" for n in names]
        if not bool(point["success"]):
            row[0] += "*"
        rows.append(row)
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    table = ["  ".join(cell.rjust(w) for cell, w in zip(r, widths, strict=True)) for r in rows]
    note = []
    if not bool(front["success"].all()):
        note = ["* the optimiser did not confirm this point (it may be off the front)"]
    return "\n".join([f"Pareto front: {objectives[0]} against {objectives[1]}", *table, *note])


def to_json(
    m: Model,
    result: DesignResult,
    road: str | None,
    front=None,
    objectives=None,
    problem: dict | None = None,
) -> dict:
    """The optimum (and the front) as JSON-ready data; NaN and inf as None.

    ``problem`` (the objective's weights, the boxes, the static-load ratios) is
    recorded beside it."""

    def clean(value):
        return value if math.isfinite(value) else None

    def cleaned(values: dict) -> dict:
        return {k: clean(v) for k, v in values.items()}

    data = {
        "model": m.name,
        "input": result.input,
        "road": road.upper() if road else None,
        "speed": result.speed,
        "objective": clean(result.objective),
        "success": result.success,
        "message": result.message,
        "nit": result.nit,
        "S0": clean(result.S0),
        "params": cleaned(result.params),
        "rms": cleaned(result.rms),
        "limits": cleaned(result.limits),
        "active": list(result.active),
        "multipliers": cleaned(result.multipliers),
        "units": {k: m.units[k] for k in [*result.params, *result.rms]},
        # a static-load limit's bound is in N, its multiplier per unit of the ratio
        "multiplier_units": {
            y: "objective unit per unit of the static-load ratio"
            if y in (problem or {}).get("ratios", {})
            else f"objective unit per {m.units[y]}"
            for y in result.multipliers
        },
        **(problem or {}),
    }
    if front is not None:
        names = [n for n in front.data_vars if n not in ("success",)]
        data["pareto"] = {
            "objectives": list(objectives),
            "points": [
                {
                    **{n: clean(float(front[n][k])) for n in names},
                    "success": bool(front["success"][k]),
                }
                for k in range(front.sizes["point"])
            ],
        }
    return data
