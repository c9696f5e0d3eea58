"""A car on a real road: comfort, road holding and suspension travel (``halfcar ride``).

For one model on an ISO 8608 road (:mod:`halfcar.road`) at one or more
speeds, under the ``road`` input (the rear axle meets the profile the front
met a wheelbase earlier, exactly; a quarter car's single input):

- **comfort**: the ISO 2631-1 frequency-weighted RMS accelerations ``a_w``,
  Wk on heave (m/s^2) and We on pitch (rad/s^2), with Annex C's reaction to
  the vertical one (:func:`halfcar.comfort.reaction`);
- **road holding**: per axle with a tyre, the RMS dynamic tyre load over the
  static load (MODELS-RIDE.md: front ``g (m_s l_r/(l_f + l_r) + m_u1)``, rear
  ``g (m_s l_f/(l_f + l_r) + m_u2)``); at 1/3 a Gaussian load leaves the tyre
  unloaded about 0.13 % of the time;
- **suspension travel**: per axle the RMS deflection, and ``3 sigma``
  against a travel limit when one is given.

Which outputs answer which question follows from the declaration: the
weighted outputs by their weighting, the tyre loads and deflections by their
names (``front_``/``rear_`` per axle, or one of each on a quarter car).

Damping from a damping ratio follows the seed's conventions
(:mod:`halfcar.parameterisation`): per axle ``c_s = 2 zeta sqrt(k_s m_i)``
on the axle's static share ``m_i`` of the sprung mass; passive
``c_on = c_off = c_s``, semi-active ``c_on = 2.2 c_s``, ``c_off = 0.2 c_s``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from halfcar.catalogue import Model
from halfcar.evaluate import rms
from halfcar.parameterisation import OFF_RATIO, ON_RATIO, axle_masses
from halfcar.road import iso8608

GRAVITY = 9.81  # m/s^2 (MODELS-RIDE.md)
SYSTEMS = ("passive", "semi_active")
SYSTEM_LABELS = {"passive": "passive", "semi_active": "semi-active"}


@dataclass(frozen=True)
class Roles:
    """The outputs of a model that answer each question, by name.

    Attributes
    ----------
    heave, pitch
        The Wk-weighted vertical and We-weighted pitch acceleration, or None.
    tyre_loads, deflections
        Axle (``"front"``, ``"rear"``, or ``"axle"`` on a quarter car) -> output.
    """

    heave: str | None
    pitch: str | None
    tyre_loads: dict[str, str]
    deflections: dict[str, str]

    @property
    def outputs(self) -> list[str]:
        """Every output the report needs, once each."""
        named = [self.heave, self.pitch, *self.tyre_loads.values(), *self.deflections.values()]
        return list(dict.fromkeys(name for name in named if name is not None))


def _axle(name: str, kind: str) -> str | None:
    """The axle an output ``kind`` (``tyre_load``, ``deflection``) belongs to, from its name."""
    for axle in ("front", "rear"):
        if name == f"{axle}_{kind}":
            return axle
    if name in (kind, f"suspension_{kind}"):
        return "axle"
    return None


def roles(m: Model) -> Roles:
    """Which of ``m``'s outputs give comfort, road holding and travel."""
    heave = next((y.name for y in m.outputs if y.weighting == "Wk"), None)
    pitch = next(
        (y.name for y in m.outputs if y.weighting == "We" and y.name.startswith("pitch")), None
    )
    tyres, deflections = {}, {}
    for y in m.outputs:
        if y.weighting is not None:
            continue
        if (axle := _axle(y.name, "tyre_load")) is not None:
            tyres[axle] = y.name
        if (axle := _axle(y.name, "deflection")) is not None:
            deflections[axle] = y.name
    return Roles(heave, pitch, tyres, deflections)


def road_input(m: Model) -> str:
    """The name of ``m``'s road input: the half cars' delayed one, or a quarter car's only one."""
    if "road" in m.delayed_names or "road" in m.input_names:
        return "road"
    raise ValueError(f"model {m.name!r} has no road input (inputs: {', '.join(m.input_names)})")


def static_loads(m: Model, params: dict) -> dict[str, np.ndarray]:
    """Static tyre load per axle [N] (MODELS-RIDE.md), from the model's parameters and defaults."""
    values = {**m.defaults, **params}
    if "m_u1" in values:
        front, rear = axle_masses(values["m_s"], values["l_f"], values["l_r"])
        return {
            "front": GRAVITY * (front + np.asarray(values["m_u1"], dtype=float)),
            "rear": GRAVITY * (rear + np.asarray(values["m_u2"], dtype=float)),
        }
    if "m_u" in values:
        return {"axle": GRAVITY * np.asarray(values["m_s"] + values["m_u"], dtype=float)}
    return {}


@dataclass(frozen=True)
class Corner:
    """One damper position of a model: what the seed's damping ratio is taken on."""

    suffix: str  # of its dampers' names: "1", "2" or "" (c_on1, c_off1, ...)
    spring: str  # the spring's parameter name
    spring_rate: np.ndarray  # [N/m]
    mass: np.ndarray  # its static share of the sprung mass [kg]


def corners(m: Model, params: dict | None = None) -> list[Corner]:
    """Each damper position of ``m``: its spring rate and mass share (all of ``m_s`` on a
    quarter car; ``m_s l_r / (l_f + l_r)`` in front and ``m_s l_f / (l_f + l_r)`` behind on a
    half car), from ``params`` over the model's defaults."""
    values = {**m.defaults, **(params or {})}
    if "c_on1" in m.parameter_names:
        shares = axle_masses(values["m_s"], values["l_f"], values["l_r"])
        return [
            Corner(str(i + 1), f"k_s{i + 1}", np.asarray(values[f"k_s{i + 1}"], float), share)
            for i, share in enumerate(shares)
        ]
    return [Corner("", "k_s", np.asarray(values["k_s"], float), np.asarray(values["m_s"], float))]


def damping(m: Model, zeta, system: str, params: dict | None = None) -> dict[str, np.ndarray]:
    """``c_on``/``c_off`` of every damper of ``m`` from a damping ratio ``zeta`` [-].

    The seed's conventions: ``c_s = 2 zeta sqrt(k_s m_i)`` per axle on its static
    share ``m_i`` of the sprung mass (all of it on a quarter car, :func:`corners`);
    ``system`` "passive" (``c_on = c_off = c_s``) or "semi_active" (2.2 ``c_s`` and
    0.2 ``c_s``).  ``params`` overrides the model's defaults (``m_s``, ``k_s1``, ...);
    ``zeta`` broadcasts against them.  Where ``k_s m_i < 0`` no damping ratio
    defines the damping: it is NaN there, without a warning (``halfcar ride``
    refuses such a car for ``--zeta``).
    """
    if system not in SYSTEMS:
        raise ValueError(f"system must be one of {', '.join(SYSTEMS)}, got {system!r}")
    on, off = (1.0, 1.0) if system == "passive" else (ON_RATIO, OFF_RATIO)
    zeta = np.asarray(zeta, dtype=float)
    result = {}
    for corner in corners(m, params):
        with np.errstate(invalid="ignore"):
            c_s = 2.0 * zeta * np.sqrt(corner.spring_rate * corner.mass)
        result[f"c_on{corner.suffix}"] = on * c_s
        result[f"c_off{corner.suffix}"] = off * c_s
    return result


@dataclass
class Column:
    """One car's results over the speeds; every array has the speeds' shape."""

    label: str
    parameters: dict
    heave_a_w: np.ndarray | None = None
    pitch_a_w: np.ndarray | None = None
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
    own = {"speed": speeds} if road in m.delayed_names else {}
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
        column.heave_a_w = value.get(r.heave)
        column.pitch_a_w = value.get(r.pitch)
        loads = static_loads(m, params)
        column.road_holding = {a: value[y] / loads[a] for a, y in r.tyre_loads.items()}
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
    rows = []
    if r.heave is not None:
        rows.append(("comfort", f"heave a_w ({r.heave})", "m/s^2", [c.heave_a_w for c in cols]))
    if r.pitch is not None:
        rows.append(("comfort", f"pitch a_w ({r.pitch})", "rad/s^2", [c.pitch_a_w for c in cols]))
    for axle in r.tyre_loads:
        name = f"{axle} RMS dynamic / static tyre load"
        rows.append(("road holding", name, "-", [c.road_holding[axle] for c in cols]))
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


def text(report: Report) -> str:
    """The report as tables: per quantity, one row per speed and one column per car."""
    from halfcar.comfort import verdict

    m = report.model
    lines = [
        f"{m.name} on an ISO 8608 class {report.road_class} road, under its road input"
        + (" (the rear axle a wheelbase behind the front)" if "road" in m.delayed_names else ""),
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
            if kind == "comfort" and unit == "m/s^2":
                words = [verdict(float(v[k])) for v in values]
                extra = "  " + "; ".join(words)
            lines.append(f"    {speed:10.4g} {report.S0[k]:11.4g}{cells}{extra}")
    return "\n".join(lines)


def to_json(report: Report) -> dict:
    """The report as JSON-ready data (lists over the speeds; NaN and inf as null)."""
    from halfcar.comfort import verdict

    def listed(values) -> list:
        return [float(v) if np.isfinite(v) else None for v in np.asarray(values, dtype=float)]

    columns = {}
    for column in report.columns:
        entry = {"parameters": {k: float(v) for k, v in column.parameters.items()}}
        comfort = {}
        if column.heave_a_w is not None:
            comfort["heave_a_w"] = listed(column.heave_a_w)
            comfort["heave_reaction"] = [verdict(float(v)) for v in column.heave_a_w]
        if column.pitch_a_w is not None:
            comfort["pitch_a_w"] = listed(column.pitch_a_w)
        entry["comfort"] = comfort
        entry["road_holding"] = {a: listed(v) for a, v in column.road_holding.items()}
        travel = {}
        for axle, value in column.travel.items():
            travel[axle] = {"rms": listed(value), "three_sigma": listed(3.0 * value)}
            if report.travel_limit is not None:
                travel[axle]["within_limit"] = [bool(3.0 * v <= report.travel_limit) for v in value]
        entry["travel"] = travel
        columns[column.label] = entry
    r = report.roles
    return {
        "model": report.model.name,
        "road_class": report.road_class,
        "speeds": listed(report.speeds),
        "S0": listed(report.S0),
        "travel_limit": report.travel_limit,
        "outputs": {
            "heave": r.heave,
            "pitch": r.pitch,
            "tyre_loads": r.tyre_loads,
            "deflections": r.deflections,
        },
        "units": {
            "speeds": "m/s",
            "S0": "(m/s)^2 per rad/s",
            "heave_a_w": "m/s^2",
            "pitch_a_w": "rad/s^2",
            "road_holding": "-",
            "travel": "m",
        },
        "columns": columns,
    }
