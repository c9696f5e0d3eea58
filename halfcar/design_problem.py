"""A design problem, checked and scaled: what :func:`halfcar.optimize` searches.

The design variables (each a box, tied names sharing one), the objective (an
RMS or a weighted sum of them), the limits (an RMS bound, or a fraction of a
tyre's derived static load) and the load case (the input and its density),
all checked against the model's declaration before anything is computed.
:class:`DesignProblem` maps the unit box ``u in [0, 1]^k`` to the scaled
objective and the margins ``1 - rms / bound``, with their exact gradients.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from halfcar import expressions
from halfcar import road as roads
from halfcar.catalogue import Model
from halfcar.catalogue import model as find_model
from halfcar.mean_square_gradient import point_gradient
from halfcar.problems import domain_rule


@dataclass(frozen=True)
class Variable:
    """One design variable: the parameters it sets (tied ones share it) and its box."""

    names: tuple[str, ...]
    low: float
    high: float

    @property
    def logarithmic(self) -> bool:
        """Scaled by its logarithm: positive bounds more than a decade apart."""
        return self.low > 0 and self.high / self.low > 10.0

    def value(self, u: float) -> float:
        """The parameter value at the scaled coordinate ``u`` in [0, 1]."""
        if self.logarithmic:
            return float(self.low * (self.high / self.low) ** u)
        return float(self.low + u * (self.high - self.low))

    def slope(self, u: float) -> float:
        """d(value)/du."""
        if self.logarithmic:
            return self.value(u) * float(np.log(self.high / self.low))
        return self.high - self.low

    def coordinate(self, value: float) -> float:
        """The scaled coordinate of ``value``, clipped to the box."""
        if self.logarithmic:
            u = np.log(value / self.low) / np.log(self.high / self.low)
        else:
            u = (value - self.low) / (self.high - self.low)
        return float(np.clip(u, 0.0, 1.0))

    @property
    def label(self) -> str:
        """Its names, tied ones joined: ``"c_on1 = c_off1"``."""
        return " = ".join(self.names)


@dataclass(frozen=True)
class Limit:
    """An RMS upper bound: absolute, or a ratio of a tyre's derived static load."""

    output: str
    value: float  # the bound [output unit], or the ratio of the static load
    static: str | None = None  # the static-load expression where it is a ratio

    def bound(self, params: Mapping[str, float]) -> float:
        """The RMS bound at ``params`` [output unit]."""
        if self.static is None:
            return self.value
        return self.value * float(expressions.evaluate(self.static, params))

    def bound_gradient(self, params: Mapping[str, float], names: Sequence[str]) -> np.ndarray:
        """d(bound)/d(name) for each of ``names``."""
        if self.static is None:
            return np.zeros(len(names))
        found = expressions.derivatives(self.static, params, names)
        return self.value * np.array([found[n] for n in names])

    def describe(self, unit: str) -> str:
        """The limit in words, ``unit`` being its output's."""
        if self.static is None:
            return f"RMS {self.output} <= {self.value:.6g} {unit}"
        return f"RMS {self.output} <= {self.value:.6g} x its static load"


def _check_domain(m: Model, name: str, value: float, what: str) -> None:
    """ValueError where ``value`` of parameter ``name`` is outside the model, by the
    rules the kernels give NaN by (:func:`halfcar.problems.domain_rule`)."""
    p = next(q for q in m.parameters if q.name == name)
    rule = domain_rule(m, name, value, p.domain)
    if rule is not None:
        raise ValueError(f"{name} ({p.description}, {p.unit}) {rule}; {what} is {value:g}")


def _check_fixed(m: Model, fixed: Mapping[str, float]) -> None:
    """ValueError for a fixed value that is not a real number inside the model."""
    for name, value in fixed.items():
        if np.ndim(value) != 0:
            raise TypeError(f"{name} must be one number (a design is one car), got {value!r}")
        _check_domain(m, name, number(name, value), "its value")


def number(what: str, value: object) -> float:
    """``value`` as a float, or a TypeError naming ``what``: a real number, not a
    string, a boolean or None (which float() would take or garble)."""
    if isinstance(value, str | bytes | bool) or value is None or np.ndim(value) != 0:
        raise TypeError(f"{what} must be a real number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{what} must be a real number, got {value!r}") from None


def _variables(m: Model, over: Mapping) -> list[Variable]:
    if not over:
        raise ValueError("the design needs over: {parameter name (or a tuple tied): (low, high)}")
    if not isinstance(over, Mapping):
        raise TypeError(f"over must be {{name: (low, high)}}, got {over!r}")
    result, seen = [], set()
    for key, box in over.items():
        names = (key,) if isinstance(key, str) else tuple(key)
        for name in names:
            if name not in m.parameter_names:
                raise ValueError(
                    f"unknown parameter {name!r} in over for model {m.name!r}; "
                    f"valid parameters: {', '.join(m.parameter_names)}"
                )
            if name in seen:
                raise ValueError(f"{name} appears twice in over")
            seen.add(name)
        if not isinstance(box, tuple | list) or len(box) != 2:
            raise ValueError(f"over[{key!r}] must be (low, high), got {box!r}")
        low, high = (number(f"over[{key!r}]'s bounds", b) for b in box)
        if not (np.isfinite(low) and np.isfinite(high) and low < high):
            raise ValueError(f"over[{key!r}] = {box!r}: need finite low < high")
        for name in names:
            _check_domain(m, name, low, "the box's low end")
        units = {m.units[name] for name in names}
        if len(units) > 1:
            raise ValueError(
                f"over ties {', '.join(names)}, which have different units "
                f"({', '.join(sorted(units))})"
            )
        result.append(Variable(names, low, high))
    return result


def _objective(m: Model, minimize) -> dict[str, float]:
    if not isinstance(minimize, str | Mapping):
        raise TypeError(f"minimize must be an output name or {{output: weight}}, got {minimize!r}")
    weights = {minimize: 1.0} if isinstance(minimize, str) else dict(minimize)
    if not weights:
        raise ValueError("minimize needs an output name or {output: weight}")
    for name, w in weights.items():
        w = number(f"the weight of {name}", w)
        if name not in m.output_names:
            raise ValueError(
                f"unknown output {name!r} for model {m.name!r}; "
                f"valid outputs: {', '.join(m.output_names)}"
            )
        if not (np.isfinite(w) and w > 0):
            raise ValueError(f"the weight of {name} must be positive and finite, got {w!r}")
    return {name: float(w) for name, w in weights.items()}


def _limits(m: Model, subject_to) -> list[Limit]:
    result = []
    loads = {t.load: t.name for t in m.tyres}
    if subject_to is not None and not isinstance(subject_to, Mapping):
        raise TypeError(f"subject_to must be {{output: bound}}, got {subject_to!r}")
    for output, bound in (subject_to or {}).items():
        if output not in m.output_names:
            raise ValueError(
                f"unknown output {output!r} in subject_to for model {m.name!r}; "
                f"valid outputs: {', '.join(m.output_names)}"
            )
        if isinstance(bound, tuple | list):
            if len(bound) != 2 or bound[0] != "static":
                raise ValueError(
                    f"subject_to[{output!r}] = {bound!r}: give an RMS bound or ('static', ratio)"
                )
            if output not in loads:
                raise ValueError(
                    f"('static', ratio) bounds a tyre load; {output!r} is not one "
                    f"(model {m.name!r} has {', '.join(loads) or 'no tyres'})"
                )
            ratio = number(f"the static-load ratio of {output}", bound[1])
            if not (np.isfinite(ratio) and ratio > 0):
                raise ValueError(
                    f"the static-load ratio of {output} must be positive, got {bound[1]!r}"
                )
            result.append(Limit(output, ratio, m.statics["tyre_loads"][loads[output]]))
            continue
        value = number(f"the RMS bound of {output}", bound)
        if not (np.isfinite(value) and value > 0):
            raise ValueError(
                f"the RMS bound of {output} must be positive and finite, got {bound!r}"
            )
        result.append(Limit(output, value))
    return result


def _load_case(m: Model, input, road, speed, S0) -> tuple[str, float, dict[str, float]]:
    """The input, S0 and the input's own parameters (speed) of a design."""
    if input is None:
        input = m.road if (road is not None or speed is not None) and m.road else None
        input = input or (m.input_names[0] if m.input_names else m.road)
    names = (*m.input_names, *m.delayed_names)
    if input not in names:
        raise ValueError(
            f"unknown input {input!r} for model {m.name!r}; valid inputs: {', '.join(names)}"
        )
    delayed = m.delayed(input)
    own = {}
    if speed is not None:
        speed = number("speed", speed)
    if speed is not None and not (np.isfinite(speed) and speed > 0):
        raise ValueError(f"speed must be a finite speed > 0 in m/s, got {speed!r}")
    if delayed is not None:
        if speed is None:
            raise TypeError(f"the {input} input of model {m.name!r} needs speed [m/s]")
        own = {p.name: float(speed) for p in delayed.parameters}
    elif speed is not None and road is None:
        raise TypeError(
            f"speed is the delayed road input's (or, with road, sets S0); input {input!r} "
            "takes none"
        )
    if road is not None:
        if S0 is not None:
            raise TypeError("give road (an ISO 8608 class) or S0, not both")
        if speed is None:
            raise TypeError(f"road class {road!r} needs the driving speed [m/s]")
        S0 = roads.iso8608(road, float(speed))
    if S0 is None:
        raise TypeError(
            "give the input's size: road (an ISO 8608 class) and speed, or S0 (its velocity "
            "density, (m/s)^2 per rad/s); comfort bands and static-load ratios mean nothing "
            "without it"
        )
    S0 = number("S0", S0)
    if not (np.isfinite(S0) and S0 > 0):
        raise ValueError(f"S0 must be positive and finite, got {S0!r}")
    return input, S0, own


class DesignProblem:
    """The scaled problem: u in [0, 1]^k -> objective / f0 and 1 - rms / bound >= 0."""

    def __init__(
        self,
        m: Model,
        variables: list[Variable],
        weights: dict[str, float],
        limits: list[Limit],
        input_name: str,
        S0: float,
        own: dict[str, float],
        fixed: Mapping[str, float],
    ):
        self.m, self.variables, self.weights, self.limits = m, variables, weights, limits
        self.input, self.S0, self.own = input_name, S0, own
        self.given = dict(fixed)
        self.fixed = {**m.defaults, **fixed}
        self.outputs = list(dict.fromkeys([*weights, *(c.output for c in limits)]))
        self.names = [n for v in variables for n in v.names]
        everything = [*m.parameter_names, *own]
        self._wanted = [everything.index(n) for n in self.names]
        self._output_indices = [m.output_names.index(y) for y in self.outputs]
        self.scale = 1.0
        self._cache: dict[bytes, tuple] = {}

    def variant(self, weights: dict[str, float], limits: list[Limit]) -> DesignProblem:
        """The same car, box and load case with another objective and limits."""
        return DesignProblem(
            self.m, self.variables, weights, limits, self.input, self.S0, self.own, self.given
        )

    def scale_at(self, u: np.ndarray) -> None:
        """Scale the objective by its value at ``u`` (1 where that is not a positive
        number), so the search sees an objective near 1."""
        value = self.objective(u)
        self.scale = value if np.isfinite(value) and value > 0 else 1.0

    def params(self, u: np.ndarray) -> dict[str, float]:
        values = dict(self.fixed)
        for v, x in zip(self.variables, u, strict=True):
            for name in v.names:
                values[name] = v.value(float(x))
        return values

    def evaluate(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """RMS of each output and its gradient over u: (outputs,), (outputs, k)."""
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        key = u.tobytes()
        if key not in self._cache:
            params = self.params(u)
            values = np.array([params[name] for name in self.m.parameter_names])
            ms, d_ms = point_gradient(
                self.m, self.input, self._output_indices, self._wanted, values, self.own, self.S0
            )
            rms = np.sqrt(ms)
            with np.errstate(divide="ignore", invalid="ignore"):
                d_rms = d_ms / (2.0 * rms[:, None])
            self._cache = {key: (params, rms, self._chain(d_rms, u))}
        _, rms, d_rms = self._cache[key]
        return rms, d_rms

    def _chain(self, d_named: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Derivatives over the parameter names -> over the scaled variables."""
        columns, k = [], 0
        for v, x in zip(self.variables, u, strict=True):
            width = len(v.names)
            columns.append(d_named[:, k : k + width].sum(axis=1) * v.slope(float(x)))
            k += width
        return np.stack(columns, axis=1)

    def named_gradient(self, u, values) -> np.ndarray:
        """d/du of a function given by its derivatives over the parameter names."""
        return self._chain(np.atleast_2d(values), u)[0]

    def objective(self, u) -> float:
        rms, _ = self.evaluate(u)
        return float(sum(w * rms[self.outputs.index(y)] for y, w in self.weights.items()))

    def objective_gradient(self, u) -> np.ndarray:
        _, d = self.evaluate(u)
        return sum(w * d[self.outputs.index(y)] for y, w in self.weights.items())

    def margins(self, u) -> np.ndarray:
        """1 - rms / bound per limit: >= 0 where it is met."""
        rms, _ = self.evaluate(u)
        params = self.params(np.clip(u, 0, 1))
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.array(
                [1.0 - rms[self.outputs.index(c.output)] / c.bound(params) for c in self.limits]
            )

    def margin_gradients(self, u) -> np.ndarray:
        """d(margin)/du per limit: (limits, variables)."""
        rms, d = self.evaluate(u)
        params = self.params(np.clip(u, 0, 1))
        rows = []
        with np.errstate(invalid="ignore", divide="ignore"):
            for c in self.limits:
                j, bound = self.outputs.index(c.output), c.bound(params)
                d_bound = self.named_gradient(u, c.bound_gradient(params, self.names))
                rows.append(-(d[j] * bound - rms[j] * d_bound) / bound**2)
        return np.array(rows).reshape(len(self.limits), len(self.variables))


def build_problem(
    model: str | Model,
    minimize: str | Mapping[str, float],
    over: Mapping,
    subject_to: Mapping | None,
    input: str | None,
    road: str | None,
    speed: float | None,
    S0: float | None,
    fixed: Mapping[str, float],
) -> DesignProblem:
    """The checked, scaled problem of an :func:`optimize` call (its arguments' meaning)."""
    m = find_model(model)
    variables = _variables(m, over)
    weights = _objective(m, minimize)
    limits = _limits(m, subject_to)
    designed = {n for v in variables for n in v.names}
    clash = sorted(set(fixed) & designed)
    if clash:
        raise TypeError(f"{', '.join(clash)} is designed (in over); do not also give it a value")
    unknown = sorted(set(fixed) - set(m.parameter_names))
    if unknown:
        raise TypeError(
            f"unknown parameter {', '.join(unknown)} for model {m.name!r}; "
            f"valid parameters: {', '.join(m.parameter_names)}"
        )
    _check_fixed(m, fixed)
    input_name, S0_value, own = _load_case(m, input, road, speed, S0)
    problem = DesignProblem(m, variables, weights, limits, input_name, S0_value, own, fixed)
    missing = [
        p.name for p in m.parameters if p.name not in problem.fixed and p.name not in designed
    ]
    if missing:
        raise TypeError(
            f"model {m.name!r} needs {', '.join(missing)}: give a value or design it (over)"
        )
    return problem
