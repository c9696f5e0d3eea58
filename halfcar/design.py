"""The constrained optimum of a suspension: the best ride within travel and road-holding limits.

:func:`optimize` minimises the RMS of one output (or a weighted sum of RMS
values) over a box of parameters, subject to RMS upper bounds, with
scipy's SLSQP on the exact gradients of :func:`halfcar.gradient`.  The design
variables are scaled to the unit interval (logarithmically where a bound
spans more than a decade), the objective by its value at the start and each
limit by itself, so that a damper's gradient of 1e-4 per N s/m does not read
as a converged optimum.  Several starts, fixed for a given call, guard against
local minima.  At the optimum the limits' prices come from the KKT conditions.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.optimize
import scipy.stats

from halfcar import expressions
from halfcar import road as roads
from halfcar.catalogue import Model
from halfcar.catalogue import model as find_model
from halfcar.evaluate import mean_square
from halfcar.mean_square_gradient import point_gradient

# A constraint is active where it is within this fraction of its limit.
ACTIVE = 1e-6
# A design is feasible where no limit is exceeded by more than this fraction.
FEASIBLE = 1e-8
# The number of starts (the given one, then a Halton sequence over the box).
STARTS = 4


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


@dataclass(frozen=True)
class DesignResult:
    """The optimum :func:`optimize` found.

    Attributes
    ----------
    params
        Every parameter of the model at the optimum (the designed ones and
        the fixed ones), in the model's units.
    rms
        Every output's RMS at the optimum under the design's input.
    objective
        The minimised RMS (or weighted sum of RMS values) [its output's unit].
    active
        The limits at their bound (output names), and the design variables at
        a bound (``"c_on1 = c_off1 at its upper bound"``).
    multipliers
        Per active limit, its price: how much the objective falls per unit the
        limit is raised [objective unit per output unit; per unit of the
        ratio for a static-load limit].
    limits
        Every limit's bound at the optimum [output unit].
    nit
        SLSQP iterations of the best start.
    success
        Whether SLSQP converged to a design within every limit.
    message
        What happened, naming an unreachable limit and the best value reached.
    """

    params: dict[str, float]
    rms: dict[str, float]
    objective: float
    active: tuple[str, ...]
    multipliers: dict[str, float]
    limits: dict[str, float]
    nit: int
    success: bool
    message: str
    input: str
    S0: float
    speed: float | None = None
    starts: tuple[dict[str, float], ...] = field(default=(), repr=False)


def _variables(m: Model, over: Mapping) -> list[Variable]:
    if not over:
        raise ValueError("optimize needs over: {parameter name (or a tuple tied): (low, high)}")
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
        try:
            low, high = (float(b) for b in box)
        except (TypeError, ValueError):
            raise ValueError(f"over[{key!r}] must be (low, high), got {box!r}") from None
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


# What each declared domain admits (halfcar.problems: NaN outside it).
_DOMAINS = {"positive": (lambda x: x > 0, "> 0"), "nonnegative": (lambda x: x >= 0, ">= 0")}


def _check_domain(m: Model, name: str, value: float, what: str) -> None:
    """ValueError where ``value`` of parameter ``name`` is outside the model."""
    p = next(q for q in m.parameters if q.name == name)
    inside, words = _DOMAINS.get(p.domain, (lambda x: True, ""))
    if not np.isfinite(value) or not inside(value):
        rule = f"must be {words} {p.unit}" if words else "must be finite"
        raise ValueError(f"{name} ({p.description}) {rule}; {what} is {value:g}")


def _check_fixed(m: Model, fixed: Mapping[str, float]) -> None:
    """ValueError for a fixed value that is not a real number inside the model."""
    for name, value in fixed.items():
        if np.ndim(value) != 0:
            raise TypeError(f"{name} must be one number (a design is one car), got {value!r}")
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise TypeError(f"{name} must be a real number, got {value!r}") from None
        _check_domain(m, name, number, "its value")


def _objective(m: Model, minimize) -> dict[str, float]:
    weights = {minimize: 1.0} if isinstance(minimize, str) else dict(minimize)
    if not weights:
        raise ValueError("minimize needs an output name or {output: weight}")
    for name, w in weights.items():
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
            ratio = float(bound[1])
            if not (np.isfinite(ratio) and ratio > 0):
                raise ValueError(
                    f"the static-load ratio of {output} must be positive, got {bound[1]!r}"
                )
            result.append(Limit(output, ratio, m.statics["tyre_loads"][loads[output]]))
            continue
        value = float(bound)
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
    if speed is not None and not (np.isfinite(float(speed)) and float(speed) > 0):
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
    S0 = 1.0 if S0 is None else float(S0)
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
            ms = np.asarray(
                mean_square(
                    self.m, self.input, self.outputs, self.S0, errors="ignore", **params, **self.own
                )
            )
            values = np.array([params[name] for name in self.m.parameter_names])
            d_ms = point_gradient(
                self.m,
                self.input,
                self._output_indices,
                self._wanted,
                values,
                self.own,
                2.0 * np.pi * self.S0,
                ms,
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


def _starts(problem: DesignProblem, start, count: int) -> list[np.ndarray]:
    """The given start (else the fixed or default values inside the box, else the box's
    centre), then a Halton sequence over the box.

    Raises
    ------
    ValueError, TypeError
        A start naming no design variable, or outside its box.
    """
    start = _checked_start(problem, start)
    k = len(problem.variables)
    first = []
    for v in problem.variables:
        given = start.get(v.names[0], problem.fixed.get(v.names[0]))
        inside = given is not None and v.low <= given <= v.high
        first.append(v.coordinate(given) if inside else 0.5)
    starts = [np.array(first)]
    if count > 1:
        halton = scipy.stats.qmc.Halton(k, scramble=False).random(count)
        starts += [row for row in halton[1:count]]  # the first Halton point is the origin
    return starts


def _checked_start(problem: DesignProblem, start) -> dict[str, float]:
    """``start`` by each variable's first name, checked against the boxes."""
    if start is None:
        return {}
    if not isinstance(start, Mapping):
        raise TypeError(f"start must be {{name: value}}, got {start!r}")
    by_name = {name: v for v in problem.variables for name in v.names}
    result = {}
    for name, value in start.items():
        if name not in by_name:
            raise ValueError(
                f"start names {name!r}, which is not designed; design variables: "
                f"{', '.join(v.label for v in problem.variables)}"
            )
        v = by_name[name]
        value = float(value)
        if not v.low <= value <= v.high:
            raise ValueError(f"start {name} = {value:g} is outside its box {v.low:g}..{v.high:g}")
        result[v.names[0]] = value
    return result


def _solve(problem: DesignProblem, u0: np.ndarray, maxiter: int = 200):
    constraints = []
    if problem.limits:
        constraints = [{"type": "ineq", "fun": problem.margins, "jac": problem.margin_gradients}]
    return scipy.optimize.minimize(
        lambda u: problem.objective(u) / problem.scale,
        u0,
        jac=lambda u: problem.objective_gradient(u) / problem.scale,
        bounds=[(0.0, 1.0)] * len(u0),
        constraints=constraints,
        method="SLSQP",
        options={"maxiter": maxiter, "ftol": 1e-12},
    )


def _polish(problem: DesignProblem, run):
    """Where no limit binds, L-BFGS-B from SLSQP's point to a projected gradient of
    1e-13: SLSQP stops on the objective's change, which leaves a flat optimum
    (the comfort-optimal damper) uncertain in its fifth digit."""
    if problem.limits and np.min(problem.margins(run.x)) <= ACTIVE:
        return run
    polished = scipy.optimize.minimize(
        lambda u: problem.objective(u) / problem.scale,
        run.x,
        jac=lambda u: problem.objective_gradient(u) / problem.scale,
        bounds=[(0.0, 1.0)] * len(run.x),
        method="L-BFGS-B",
        options={"maxiter": 100, "ftol": 0.0, "gtol": 1e-13},
    )
    if problem.limits and np.min(problem.margins(polished.x)) < 0:
        return run
    if problem.objective(polished.x) <= problem.objective(run.x):
        run.x, run.nit = polished.x, run.nit + polished.nit
    return run


def _violation(problem: DesignProblem, u) -> float:
    """How far the worst limit is exceeded, as a fraction of it; inf where a limited
    output is NaN or +inf (no verdict is possible there)."""
    if not problem.limits:
        return 0.0
    margins = problem.margins(u)
    if not np.all(np.isfinite(margins)):
        return float("inf")
    return float(max(0.0, -np.min(margins)))


def _best(problem: DesignProblem, starts: list[np.ndarray]):
    """The best run over the starts: feasible first, then the lowest objective."""
    best = None
    for u0 in starts:
        run = _solve(problem, u0)
        run.x = np.clip(run.x, 0.0, 1.0)
        run = _polish(problem, run)
        score = (
            _violation(problem, run.x) > FEASIBLE,
            problem.objective(run.x) if np.isfinite(problem.objective(run.x)) else np.inf,
        )
        if best is None or score < best[0]:
            best = (score, run)
    return best[1]


# A design is stationary where the Lagrangian's gradient over the scaled
# variables is below this fraction of the objective (a unit of u is the box).
STATIONARY = 1e-6


def _kkt(problem: DesignProblem, u: np.ndarray, active: list[int]) -> tuple[np.ndarray, float]:
    """The active limits' prices and the KKT residual at ``u``.

    With ``h_j = rms_j - bound_j <= 0``, ``grad F + sum mu_j grad h_j = 0`` on the
    coordinates not at a bound is solved for ``mu >= 0`` by non-negative least
    squares; ``F`` falls by ``mu_j`` per unit bound ``j`` is raised.  The
    residual is what is left of the Lagrangian's gradient (on a coordinate at
    a bound, only the part pointing into the box), over ``F``.
    """
    params = problem.params(u)
    _, d = problem.evaluate(u)
    grad_f = problem.objective_gradient(u)
    if not (np.all(np.isfinite(grad_f)) and np.all(np.isfinite(d))):
        # NaN or +inf responses there: no derivatives, so no KKT verdict and no prices
        return np.full(len(active), np.nan), float("inf")
    columns = []
    for i in active:
        c = problem.limits[i]
        j = problem.outputs.index(c.output)
        columns.append(d[j] - problem.named_gradient(u, c.bound_gradient(params, problem.names)))
    free = (u > 1e-9) & (u < 1 - 1e-9)
    mu = np.zeros(len(active))
    if active and free.any():
        mu, _ = scipy.optimize.nnls(np.stack(columns, axis=1)[free], -grad_f[free])
    lagrangian = grad_f + (np.stack(columns, axis=1) @ mu if active else 0.0)
    # at u = 0 the box allows only increases: a positive slope there is stationary
    into_box = np.where(u <= 1e-9, np.minimum(lagrangian, 0.0), lagrangian)
    into_box = np.where(u >= 1 - 1e-9, np.maximum(into_box, 0.0), into_box)
    residual = float(np.max(np.abs(into_box)) / abs(problem.objective(u)))
    # per unit of the bound (for a ratio: of the ratio, the bound being ratio x load)
    prices = np.array(
        [
            mu[k] * problem.limits[i].bound(params) / problem.limits[i].value
            for k, i in enumerate(active)
        ]
    )
    if active and not free.any():
        prices = np.full(len(active), np.nan)
    return prices, residual


def optimize(
    model: str | Model,
    minimize: str | Mapping[str, float],
    *,
    over: Mapping[str | tuple[str, ...], tuple[float, float]],
    subject_to: Mapping[str, float | tuple[str, float]] | None = None,
    input: str | None = None,
    road: str | None = None,
    speed: float | None = None,
    S0: float | None = None,
    start: Mapping[str, float] | None = None,
    starts: int = STARTS,
    **fixed: float,
) -> DesignResult:
    """Minimise an RMS response over a box of parameters, within RMS limits.

    Parameters
    ----------
    model
        Model name (see :func:`halfcar.models`).
    minimize
        The output whose RMS to minimise, or ``{output: weight}`` for the
        weighted sum of RMS values.
    over
        ``{name: (low, high)}``: the design variables and their boxes, in the
        parameters' units; a tuple of names as a key ties them to one variable
        (a passive damper: ``("c_on1", "c_off1")``).
    subject_to
        ``{output: bound}``, RMS at most ``bound`` [output unit], or
        ``{tyre load output: ("static", ratio)}``: RMS dynamic load at most
        ``ratio`` times the tyre's derived static load.
    input
        The input type or delayed input; default the model's road where
        ``road`` or ``speed`` is given, else its first input type.
    road, speed, S0
        An ISO 8608 class and driving speed [m/s] give ``S0``
        (:func:`halfcar.road.iso8608`); a delayed input (the road under both
        axles) takes ``speed`` too.  Else ``S0`` [(m/s)^2 per rad/s], default 1.
    start
        Values of the design variables to start from (by the first name of
        each); default the fixed or default values inside the box, else its
        centre.
    starts
        How many starts: the first one, then points of a Halton sequence over
        the box.  The same call gives the same result.
    **fixed
        Values of the other parameters (defaults where omitted).

    Returns
    -------
    DesignResult

    Raises
    ------
    ValueError, TypeError
        Unknown names, empty or inverted boxes, non-positive limits or
        weights, a static-load ratio on an output that is not a tyre load, a
        designed parameter also given as fixed.
    """
    problem = build_problem(model, minimize, over, subject_to, input, road, speed, S0, fixed)
    if int(starts) < 1:
        raise ValueError(f"starts must be at least 1, got {starts!r}")
    return _run(problem, _starts(problem, start, int(starts)))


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


def _run(problem: DesignProblem, starts: list[np.ndarray]) -> DesignResult:
    first = problem.objective(starts[0])
    problem.scale = first if np.isfinite(first) and first > 0 else 1.0
    run = _best(problem, starts)
    return _result(problem, run, starts)


@dataclass(frozen=True)
class Assessment:
    """What a search's end point is: its binding limits, their prices, and whether it
    is an optimum (feasible, and SLSQP's verdict or the KKT conditions say so)."""

    active: list[int]
    prices: np.ndarray
    residual: float
    violation: float
    success: bool


def assess(problem: DesignProblem, run: scipy.optimize.OptimizeResult) -> Assessment:
    """The :class:`Assessment` of ``run`` (a scipy OptimizeResult) on ``problem``."""
    u = run.x
    margins = problem.margins(u) if problem.limits else np.zeros(0)
    violation = _violation(problem, u)
    # a limit exceeded is not "active", and an infeasible point has no prices
    active = [i for i, g in enumerate(margins) if abs(g) <= ACTIVE] if violation <= FEASIBLE else []
    prices, residual = _kkt(problem, u, active)
    # SLSQP's verdict, or where it stopped short of its own ("Positive directional
    # derivative for linesearch" at a converged point) the KKT conditions'
    stationary = residual <= STATIONARY
    finite = bool(np.isfinite(problem.objective(u)))
    success = bool((run.success or stationary) and violation <= FEASIBLE and finite)
    return Assessment(active, prices, residual, violation, success)


def _result(problem: DesignProblem, run, starts) -> DesignResult:
    u = run.x
    params = problem.params(u)
    m = problem.m
    everything = np.sqrt(
        np.asarray(
            mean_square(
                m, problem.input, None, problem.S0, errors="ignore", **params, **problem.own
            )
        )
    )
    rms = dict(zip(m.output_names, map(float, everything), strict=True))
    verdict = assess(problem, run)
    active_limits, prices = verdict.active, verdict.prices
    active = [problem.limits[i].output for i in active_limits]
    for v, x in zip(problem.variables, u, strict=True):
        if x <= 1e-9 or x >= 1 - 1e-9:
            active.append(f"{v.label} at its {'lower' if x <= 0.5 else 'upper'} bound")
    objective = problem.objective(u)
    violation, success = verdict.violation, verdict.success
    message = str(run.message)
    if success and not run.success:
        message = f"KKT conditions met (residual {verdict.residual:.1e}); SLSQP: {run.message}"
    rms_here, _ = problem.evaluate(u)
    if not (np.isfinite(objective) and np.all(np.isfinite(rms_here))):
        worst = float(np.nanmax(rms_here)) if not np.all(np.isnan(rms_here)) else np.nan
        why = "NaN: outside the model" if np.isnan(worst) else "+inf: not asymptotically stable"
        message = (
            f"the search ended where a response is {why} ({_where(problem, u)}); start "
            "elsewhere (start=, more starts) or narrow the box; see halfcar.problems"
        )
    elif violation > FEASIBLE:
        message = _unreachable(problem, problem.margins(u), starts)
    return DesignResult(
        params={k: float(v) for k, v in params.items()},
        rms=rms,
        objective=float(objective),
        active=tuple(active),
        multipliers={
            problem.limits[i].output: float(p) for i, p in zip(active_limits, prices, strict=True)
        },
        limits={c.output: c.bound(params) for c in problem.limits},
        nit=int(run.nit),
        success=success,
        message=message,
        input=problem.input,
        S0=problem.S0,
        speed=next(iter(problem.own.values()), None),
        starts=tuple(
            {v.label: v.value(x) for v, x in zip(problem.variables, s, strict=True)} for s in starts
        ),
    )


def _where(problem: DesignProblem, u: np.ndarray) -> str:
    return ", ".join(
        f"{v.label} = {v.value(float(x)):.4g}" for v, x in zip(problem.variables, u, strict=True)
    )


def _unreachable(problem: DesignProblem, margins: np.ndarray, starts) -> str:
    """Which limit the box cannot meet, and the lowest RMS of it the box reaches."""
    worst = int(np.argmin(margins))
    limit = problem.limits[worst]
    alone = problem.variant({limit.output: 1.0}, [])
    first = alone.objective(starts[0])
    alone.scale = first if np.isfinite(first) and first > 0 else 1.0
    run = _best(alone, starts)
    params = alone.params(run.x)
    unit = problem.m.units[limit.output]
    lowest = alone.objective(run.x)
    bound = limit.bound(params)
    return (
        f"the limit {limit.describe(unit)} cannot be met in the box: the lowest RMS "
        f"{limit.output} it reaches is {lowest:.6g} {unit}, against the bound {bound:.6g} {unit}"
    )
