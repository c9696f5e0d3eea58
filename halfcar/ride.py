"""A car on a real road: comfort, road holding and suspension travel (``halfcar ride``).

For one model on an ISO 8608 road (:mod:`halfcar.road`) at one or more
speeds, under the input the model declares as its road (a half car's rear
axle meets the profile the front met a wheelbase earlier, exactly; a
quarter car's single input):

- **comfort**: the ISO 2631-1 frequency-weighted RMS acceleration ``a_w``
  at the model's comfort point (Wk, m/s^2: the seat, or the body where there
  is none), with Annex C's reaction (:func:`halfcar.comfort.reaction`), and
  every We-weighted rotational ``a_w`` (rad/s^2);
- **road holding**: per tyre, the RMS dynamic tyre load over its static
  load, derived from the equations with gravity on every declared mass; at
  1/3 a Gaussian load leaves the tyre unloaded about 0.13 % of the time;
- **suspension travel**: per damper the RMS deflection of its suspension,
  and ``3 sigma`` against a travel limit when one is given.

Which outputs answer which question is the declaration's (its ``comfort``,
``tyres`` and each damper's ``travel``), never a name.

Damping from a damping ratio follows the seed's conventions
(:mod:`halfcar.parameterisation`): per damper ``c_s = 2 zeta sqrt(k m)`` on
the spring beside it and the mass that spring carries at rest (Table 2's
axle shares on the seed's car); passive ``c_on = c_off = c_s``, semi-active
``c_on = 2.2 c_s``, ``c_off = 0.2 c_s``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from halfcar.catalogue import Damper, Model
from halfcar.evaluate import rms
from halfcar.parameterisation import OFF_RATIO, ON_RATIO
from halfcar.road import iso8608
from halfcar.units import S0_UNIT

SYSTEMS = ("passive", "semi_active")
SYSTEM_LABELS = {"passive": "passive", "semi_active": "semi-active"}


@dataclass(frozen=True)
class Roles:
    """The outputs of a model that answer each question, from its declared roles.

    Attributes
    ----------
    comfort
        The Wk-weighted output at the comfort point (the seat, or the body), or None.
    rotational
        The We-weighted (rotational) outputs, in the model's order.
    tyre_loads
        Tyre name -> the output of its dynamic load.
    deflections
        Damper name -> the output of its suspension's travel.
    """

    comfort: str | None
    rotational: tuple[str, ...]
    tyre_loads: dict[str, str]
    deflections: dict[str, str]

    @property
    def outputs(self) -> list[str]:
        """Every output the report needs, once each."""
        named = [self.comfort, *self.rotational, *self.tyre_loads.values()]
        named += self.deflections.values()
        return list(dict.fromkeys(name for name in named if name is not None))


def roles(m: Model) -> Roles:
    """Which of ``m``'s outputs give comfort, road holding and travel (its declaration says)."""
    rotational = tuple(y.name for y in m.outputs if y.weighting == "We")
    tyres = {t.name: t.load for t in m.tyres}
    deflections = {d.name: d.travel for d in m.dampers if d.travel is not None}
    return Roles(m.comfort, rotational, tyres, deflections)


def road_input(m: Model) -> str:
    """The name of the input ``m`` declares as its road (a delayed one, or an input type)."""
    if m.road is None:
        inputs = ", ".join((*m.input_names, *m.delayed_names))
        raise ValueError(f"model {m.name!r} declares no road input (its inputs: {inputs})")
    return m.road


@dataclass(frozen=True)
class Corner:
    """One damper of a model and what the seed's damping ratio is taken on."""

    damper: Damper
    spring_rate: np.ndarray  # of the spring beside it [N/m]
    mass: np.ndarray  # the mass its spring carries at rest [kg]


def corners(m: Model, params: dict | None = None) -> list[Corner]:
    """Each damper of ``m`` with its spring's rate and the mass that spring carries at rest
    (Table 2's axle shares ``m_s l_r / (l_f + l_r)`` and ``m_s l_f / (l_f + l_r)`` on the
    seed's car), from ``params`` over the model's defaults.

    Raises
    ------
    ValueError
        Where ``m`` has no dampers, or a damper declares no spring beside it.
    """
    if not m.dampers:
        raise ValueError(f"model {m.name!r} declares no dampers")
    values = {**m.defaults, **(params or {})}
    needed = {d.spring for d in m.dampers if d.spring is not None}
    needed |= {w.parameter for w in m.masses}
    missing = sorted(needed - set(values))
    if missing:
        raise ValueError(
            f"model {m.name!r}: the damping ratio needs {', '.join(missing)}, which have no default"
        )
    carried = m.carried_masses(**values)
    found = []
    for damper in m.dampers:
        if damper.spring is None:
            raise ValueError(
                f"model {m.name!r}: damper {damper.name!r} declares no spring beside it, so no "
                "damping ratio defines its damping"
            )
        rate = np.asarray(values[damper.spring], dtype=float)
        found.append(Corner(damper, rate, carried[damper.name]))
    return found


def damping(m: Model, zeta, system: str, params: dict | None = None) -> dict[str, np.ndarray]:
    """``c_on``/``c_off`` of every damper of ``m`` from a damping ratio ``zeta`` [-].

    The seed's conventions: ``c_s = 2 zeta sqrt(k m)`` per damper on the rate
    ``k`` of the spring beside it and the mass ``m`` that spring carries at rest
    (:func:`corners`); ``system`` "passive" (``c_on = c_off = c_s``) or
    "semi_active" (2.2 ``c_s`` and 0.2 ``c_s``).  ``params`` overrides the
    model's defaults; ``zeta`` broadcasts against them.  Where ``k m < 0`` no
    damping ratio defines the damping: it is NaN there, without a warning
    (``halfcar ride`` refuses such a car for ``--zeta``).
    """
    if system not in SYSTEMS:
        raise ValueError(f"system must be one of {', '.join(SYSTEMS)}, got {system!r}")
    on, off = (1.0, 1.0) if system == "passive" else (ON_RATIO, OFF_RATIO)
    zeta = np.asarray(zeta, dtype=float)
    result = {}
    for corner in corners(m, params):
        with np.errstate(invalid="ignore"):
            c_s = 2.0 * zeta * np.sqrt(corner.spring_rate * corner.mass)
        result[corner.damper.c_on] = on * c_s
        result[corner.damper.c_off] = off * c_s
    return result


@dataclass
class Column:
    """One car's results over the speeds; every array has the speeds' shape."""

    label: str
    parameters: dict
    comfort_a_w: np.ndarray | None = None
    rotational_a_w: dict[str, np.ndarray] = field(default_factory=dict)
    static_loads: dict[str, np.ndarray] = field(default_factory=dict)  # [N], per tyre
    road_holding: dict[str, np.ndarray] = field(default_factory=dict)
    travel: dict[str, np.ndarray] = field(default_factory=dict)
    raw: np.ndarray | None = None  # RMS of roles.outputs, (outputs, speeds)


@dataclass
class Report:
    """``halfcar ride``'s numbers: a model on one ISO 8608 road at each speed."""

    model: Model
    road_class: str
    speeds: np.ndarray
    S0: np.ndarray
    roles: Roles
    columns: list[Column]
    travel_limit: float | None = None


def evaluate(
    m: Model,
    road_class: str,
    speeds,
    columns: list[tuple[str, dict]],
    travel_limit: float | None = None,
) -> Report:
    """The report's numbers for each ``(label, parameters)`` column at each speed [m/s]."""
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    S0 = np.asarray(iso8608(road_class, speeds), dtype=float)
    r = roles(m)
    road = road_input(m)
    speed = m.speed_parameter(road)
    own = {} if speed is None else {speed: speeds}
    report = Report(m, road_class.upper(), speeds, S0, r, [], travel_limit)
    for label, params in columns:
        raw = np.asarray(
            rms(m, road, r.outputs, S0=S0, errors="ignore", **own, **params), dtype=float
        )
        # Parameters may carry axes of their own (the carpet's grid): keep them.
        shape = np.broadcast_shapes(raw.shape[1:], speeds.shape)
        raw = np.broadcast_to(raw, (len(r.outputs), *shape))
        value = dict(zip(r.outputs, raw, strict=True))
        column = Column(label, dict(params), raw=raw)
        column.comfort_a_w = value.get(r.comfort)
        column.rotational_a_w = {y: value[y] for y in r.rotational}
        column.static_loads = m.static_loads(**params)
        with np.errstate(divide="ignore", invalid="ignore"):
            column.road_holding = {
                t: value[y] / column.static_loads[t] for t, y in r.tyre_loads.items()
            }
        column.travel = {a: value[y] for a, y in r.deflections.items()}
        report.columns.append(column)
    return report


def speeds_from(text: str) -> np.ndarray:
    """``"20"`` -> [20.0]; ``"5:40:36"`` -> 36 speeds from 5 to 40 m/s (numpy.linspace).

    Raises ValueError for anything else, a count < 2 or a speed that is not > 0.
    """
    parts = text.split(":")
    try:
        if len(parts) == 1:
            values = np.array([float(parts[0])])
        elif len(parts) == 3:
            count = int(parts[2])
            if count < 2:
                raise ValueError
            values = np.linspace(float(parts[0]), float(parts[1]), count)
        else:
            raise ValueError
    except ValueError:
        raise ValueError(
            f"speed must be V or START:STOP:COUNT in m/s (COUNT >= 2), got {text!r}"
        ) from None
    if not np.all(np.isfinite(values)) or np.any(values <= 0):
        raise ValueError(f"speeds must be finite and > 0 m/s, got {text!r}")
    return values


def _quantities(report: Report) -> list[tuple[str, str, str, list[np.ndarray]]]:
    """(group, name, unit, one array per column) of every number the report shows."""
    r, cols = report.roles, report.columns
    units = report.model.units
    rows = []
    if r.comfort is not None:
        rows.append(
            ("comfort", f"a_w ({r.comfort})", units[r.comfort], [c.comfort_a_w for c in cols])
        )
    for name in r.rotational:
        rows.append(
            ("comfort", f"a_w ({name})", units[name], [c.rotational_a_w[name] for c in cols])
        )
    for tyre in r.tyre_loads:
        name = f"{tyre} RMS dynamic / static tyre load"
        rows.append(("road holding", name, "-", [c.road_holding[tyre] for c in cols]))
    for axle in r.deflections:
        rows.append(("travel", f"{axle} RMS deflection", "m", [c.travel[axle] for c in cols]))
        if report.travel_limit is not None:
            three = [3.0 * c.travel[axle] for c in cols]
            rows.append(("travel", f"{axle} 3 sigma deflection", "m", three))
    return rows


GROUP_TITLES = {
    "comfort": "comfort: ISO 2631-1 weighted RMS acceleration a_w",
    "road holding": "road holding: RMS dynamic tyre load over static load",
    "travel": "suspension travel",
}


def _delay_note(m: Model) -> str:
    """How the road input reaches the axles, for the report's first line."""
    road = m.delayed(m.road)
    return "" if road is None else f" ({road.description})"


def _static_lines(report: Report) -> list[str]:
    """Each column's static tyre loads [N] (derived with gravity on every declared mass)."""
    found = {}
    for column in report.columns:
        loads = ", ".join(
            f"{tyre} {float(load):.5g} N" if np.size(load) == 1 else f"{tyre} (varies)"
            for tyre, load in column.static_loads.items()
        )
        if loads:
            found.setdefault(loads, []).append(column.label)
    if len(found) == 1:  # the same for every car
        return [f"  static tyre load: {loads}" for loads in found]
    return [f"  static tyre load, {', '.join(labels)}: {loads}" for loads, labels in found.items()]


def text(report: Report) -> str:
    """The report as tables: per quantity, one row per speed and one column per car."""
    from halfcar.comfort import verdict

    m = report.model
    lines = [
        f"{m.name} on an ISO 8608 class {report.road_class} road, under its {m.road} input"
        + _delay_note(m),
    ]
    for column in report.columns:
        given = ", ".join(
            f"{k} = {v:g} {m.units.get(k, '')}".rstrip() for k, v in column.parameters.items()
        )
        lines.append(f"  {column.label}: {given}")
    labels = [c.label for c in report.columns]
    widths = [max(12, len(label)) for label in labels]
    group = None
    for kind, name, unit, values in _quantities(report):
        if kind != group:
            group = kind
            lines += ["", GROUP_TITLES[kind]]
            if kind == "road holding":
                lines += _static_lines(report)
        lines.append(f"  {name} [{unit}]")
        head = f"    {'speed m/s':>10s} {'S0':>11s}" + "".join(
            f" {label:>{w}s}" for label, w in zip(labels, widths, strict=True)
        )
        lines.append(head)
        for k, speed in enumerate(report.speeds):
            cells = "".join(f" {float(v[k]):>{w}.4g}" for v, w in zip(values, widths, strict=True))
            extra = ""
            if "3 sigma" in name:
                within = [float(v[k]) <= report.travel_limit for v in values]
                extra = "  vs limit {:g} m: {}".format(
                    report.travel_limit,
                    ", ".join("within" if w else "EXCEEDS" for w in within),
                )
            if kind == "comfort" and name == f"a_w ({report.roles.comfort})":
                words = [verdict(float(v[k])) for v in values]
                extra = "  " + "; ".join(words)
            lines.append(f"    {speed:10.4g} {report.S0[k]:11.4g}{cells}{extra}")
    return "\n".join(lines)


def _listed(values) -> list:
    """An array as a JSON list, NaN and inf as null."""
    return [float(v) if np.isfinite(v) else None for v in np.asarray(values, dtype=float).ravel()]


def _json_column(report: Report, column: Column) -> dict:
    from halfcar.comfort import verdict

    entry = {"parameters": {k: float(v) for k, v in column.parameters.items()}}
    comfort = {}
    if column.comfort_a_w is not None:
        comfort["a_w"] = _listed(column.comfort_a_w)
        comfort["reaction"] = [verdict(float(v)) for v in column.comfort_a_w]
    comfort["rotational_a_w"] = {y: _listed(v) for y, v in column.rotational_a_w.items()}
    entry["comfort"] = comfort
    entry["static_load"] = {
        t: (_listed(v)[0] if np.size(v) == 1 else _listed(v))
        for t, v in column.static_loads.items()
    }
    entry["road_holding"] = {t: _listed(v) for t, v in column.road_holding.items()}
    travel = {}
    for axle, value in column.travel.items():
        travel[axle] = {"rms": _listed(value), "three_sigma": _listed(3.0 * value)}
        if report.travel_limit is not None:
            travel[axle]["within_limit"] = [bool(3.0 * v <= report.travel_limit) for v in value]
    entry["travel"] = travel
    return entry


def to_json(report: Report) -> dict:
    """The report as JSON-ready data (lists over the speeds; NaN and inf as null)."""
    r = report.roles
    return {
        "model": report.model.name,
        "road_class": report.road_class,
        "road_input": report.model.road,
        "speeds": _listed(report.speeds),
        "S0": _listed(report.S0),
        "travel_limit": report.travel_limit,
        "outputs": {
            "comfort": r.comfort,
            "rotational": list(r.rotational),
            "tyre_loads": r.tyre_loads,
            "deflections": r.deflections,
        },
        "units": {
            "speeds": "m/s",
            "S0": "(m/s)^2 per rad/s",
            "a_w": "m/s^2",
            "rotational_a_w": "rad/s^2",
            "static_load": "N",
            "road_holding": "-",
            "travel": "m",
        },
        "columns": {column.label: _json_column(report, column) for column in report.columns},
    }


def to_csv(report: Report) -> str:
    """The report as CSV: one row per speed, a column per car and quantity, each headed
    with its unit (``passive: a_w (heave_acceleration_wk) [m/s^2]``); NaN and inf as
    ``nan`` and ``inf``."""
    import csv
    import io

    header = ["speed [m/s]", f"S0 [{S0_UNIT}]"]
    columns = [report.speeds, report.S0]
    quantities = _quantities(report)
    for k, column in enumerate(report.columns):
        for tyre, load in column.static_loads.items():
            header.append(f"{column.label}: {tyre} static tyre load [N]")
            columns.append(np.broadcast_to(load, report.speeds.shape))
        for _, name, unit, values in quantities:
            header.append(f"{column.label}: {name} [{unit}]")
            columns.append(values[k])
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for i in range(len(report.speeds)):
        writer.writerow([repr(float(np.asarray(c)[i])) for c in columns])
    return buffer.getvalue()
