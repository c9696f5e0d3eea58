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

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import scipy.optimize
import scipy.stats

from halfcar.catalogue import Model
from halfcar.design_problem import DesignProblem, build_problem, number
from halfcar.evaluate import mean_square
from halfcar.optimality import ACTIVE, FEASIBLE, assess, violation

# The number of starts (the given one, then a Halton sequence over the box).
STARTS = 4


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


def starting_points(problem: DesignProblem, start, count: int) -> list[np.ndarray]:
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
        value = number(f"start {name}", value)
        if not v.low <= value <= v.high:
            raise ValueError(f"start {name} = {value:g} is outside its box {v.low:g}..{v.high:g}")
        if result.get(v.names[0], value) != value:
            raise ValueError(
                f"start gives the tied {v.label} two values, {result[v.names[0]]:g} and {value:g}"
            )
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


def best_run(problem: DesignProblem, starts: list[np.ndarray]):
    """The best run over the starts: feasible first, then the lowest objective."""
    best = None
    for u0 in starts:
        run = _solve(problem, u0)
        run.x = np.clip(run.x, 0.0, 1.0)
        run = _polish(problem, run)
        score = (
            violation(problem, run.x) > FEASIBLE,
            problem.objective(run.x) if np.isfinite(problem.objective(run.x)) else np.inf,
        )
        if best is None or score < best[0]:
            best = (score, run)
    return best[1]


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
        axles) takes ``speed`` too.  Else ``S0`` [(m/s)^2 per rad/s]; one of
        the two is required (a comfort band or a static-load ratio means
        nothing at an arbitrary input size).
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
    if isinstance(starts, bool) or not isinstance(starts, int | np.integer) or starts < 1:
        raise ValueError(f"starts must be at least 1, got {starts!r}")
    return _run(problem, starting_points(problem, start, int(starts)))


def _run(problem: DesignProblem, starts: list[np.ndarray]) -> DesignResult:
    problem.scale_at(starts[0])
    run = best_run(problem, starts)
    return _result(problem, run, starts)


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
    exceeded, success = verdict.violation, verdict.success
    message = str(run.message)
    if success and not run.success:
        message = f"KKT conditions met (residual {verdict.residual:.1e}); SLSQP: {run.message}"
    rms_here, _ = problem.evaluate(u)
    if not (np.isfinite(objective) and np.all(np.isfinite(rms_here))):
        worst = float(np.nanmax(rms_here)) if not np.all(np.isnan(rms_here)) else np.nan
        why = "NaN: outside the model" if np.isnan(worst) else "+inf: not asymptotically stable"
        finite = [s for s in starts if np.all(np.isfinite(problem.evaluate(s)[0]))]
        advice = (
            "start elsewhere (start=, more starts) or narrow the box"
            if finite
            else f"none of the {len(starts)} starts is a finite design either: is every car "
            "in the box unstable?"
        )
        message = (
            f"the search ended where a response is {why} ({_where(problem, u)}); {advice}; "
            "see halfcar.problems"
        )
    elif exceeded > FEASIBLE:
        message = unreachable(problem, problem.margins(u), starts)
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


def unreachable(problem: DesignProblem, margins: np.ndarray, starts) -> str:
    """Which limit the box cannot meet, and the lowest RMS of it the box reaches."""
    worst = int(np.argmin(margins))
    limit = problem.limits[worst]
    alone = problem.variant({limit.output: 1.0}, [])
    alone.scale_at(starts[0])
    run = best_run(alone, starts)
    params = alone.params(run.x)
    unit = problem.m.units[limit.output]
    lowest = alone.objective(run.x)
    bound = limit.bound(params)
    return (
        f"the limit {limit.describe(unit)} cannot be met in the box: the lowest RMS "
        f"{limit.output} it reaches is {lowest:.6g} {unit}, against the bound {bound:.6g} {unit}"
    )
