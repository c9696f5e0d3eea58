"""The Pareto front of two RMS responses: what comfort costs in road holding, and back.

:func:`pareto` traces the front by the epsilon-constraint method: the two ends
are the optima of each objective alone (within the limits), and between them
each point minimises the first objective with the second held at most
``epsilon``, for ``epsilon`` evenly spaced between the ends, each warm-started
from its neighbour.  Every point is an optimum of :func:`halfcar.optimize`'s
problem, so the front is exact to the optimiser's tolerance, not a sample.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import scipy.optimize
import xarray as xr

from halfcar.design import STARTS, best_run, starting_points, unreachable
from halfcar.design_problem import DesignProblem, Limit, build_problem
from halfcar.optimality import FEASIBLE, assess, violation


def _alone(problem: DesignProblem, objective: str, starts):
    """The optimum of one objective within the limits: its problem and run."""
    alone = problem.variant({objective: 1.0}, problem.limits)
    alone.scale_at(starts[0])
    return alone, best_run(alone, starts)


def _lexicographic(
    problem: DesignProblem, first: str, second: str, two: DesignProblem, run
) -> scipy.optimize.OptimizeResult:
    """The second objective's end, then the first minimised with the second held
    within 1e-6 of that optimum: the second's optimum need not be unique in the
    first (a damper it barely feels), and the front's end is the best such design.
    The end keeps the second optimum's verdict: held at its minimum, the bound's
    gradient vanishes and the KKT conditions cannot confirm it."""
    low = two.objective(run.x)
    held = problem.variant({first: 1.0}, [*problem.limits, Limit(second, low * (1 + 1e-6))])
    held.scale_at(run.x)
    polished = best_run(held, [run.x])
    better = held.objective(polished.x) < held.objective(run.x)
    if better and violation(held, polished.x) <= FEASIBLE:
        run.x = polished.x  # the second optimum's SLSQP verdict kept
    return run


def _front(
    problem: DesignProblem, objectives: Sequence[str], points: int, start, starts: int
) -> dict:
    """The ends (each objective's optimum), then the epsilon-constrained optima between.

    The second objective's end is its own optimum, not the first's minimum
    with the second bounded by its minimum: there the bound's gradient
    vanishes and no multiplier exists (the KKT conditions fail by construction).
    """
    first, second = objectives
    starts = starting_points(problem, start, starts)
    one, run_first = _alone(problem, first, starts)
    if not np.isfinite(one.objective(run_first.x)):
        raise ValueError(
            f"no design the search found in the box gives a finite RMS {first} "
            f"(every one of {len(starts)} starts and where they led): is every car in the "
            "box unstable or outside the model?"
        )
    if violation(one, run_first.x) > FEASIBLE:
        raise ValueError(unreachable(one, one.margins(run_first.x), starts))
    two, run_second = _alone(problem, second, starts)
    run_second = _lexicographic(problem, first, second, two, run_second)
    high, low = two.objective(run_first.x), two.objective(run_second.x)
    epsilons = np.linspace(high, low, points) if high > low else np.full(points, low)
    tracked = problem.variant({first: 1.0, second: 1.0}, problem.limits)

    def row(u, epsilon, success) -> dict:
        rms, _ = tracked.evaluate(u)
        values = dict(zip(tracked.outputs, map(float, rms), strict=True))
        return {"u": u.copy(), "rms": values, "epsilon": float(epsilon), "success": success}

    rows = [row(run_first.x, epsilons[0], assess(one, run_first).success)]
    u = run_first.x
    for epsilon in epsilons[1:-1]:
        bounded = problem.variant({first: 1.0}, [*problem.limits, Limit(second, float(epsilon))])
        bounded.scale_at(u)
        run = best_run(bounded, [u])
        if np.min(bounded.margins(run.x)) < -1e-8:  # the warm start lost its way
            run = best_run(bounded, [run.x, run_second.x])
        u = run.x
        rows.append(row(u, epsilon, assess(bounded, run).success))
    rows.append(row(run_second.x, epsilons[-1], assess(two, run_second).success))
    return {"rows": rows, "problem": problem}


def _dataset(front: dict, objectives: Sequence[str]) -> xr.Dataset:
    problem: DesignProblem = front["problem"]
    rows = front["rows"]
    m = problem.m
    data = {}
    outputs = list(dict.fromkeys([*objectives, *(c.output for c in problem.limits)]))
    for y in outputs:
        values = [r["rms"][y] for r in rows]
        attrs = {"units": m.units[y], "long_name": f"RMS {y}"}
        data[y] = ("point", np.array(values), attrs)
    for v in problem.variables:
        for name in v.names:
            values = [problem.params(r["u"])[name] for r in rows]
            data[name] = ("point", np.array(values), {"units": m.units[name], "long_name": name})
    data["epsilon"] = (
        "point",
        np.array([r["epsilon"] for r in rows]),
        {"units": m.units[objectives[1]], "long_name": f"bound on RMS {objectives[1]}"},
    )
    data["success"] = ("point", np.array([r["success"] for r in rows]))
    return xr.Dataset(
        {k: xr.Variable(*v) for k, v in data.items()},
        coords={"point": np.arange(len(rows))},
        attrs={
            "model": m.name,
            "input": problem.input,
            "S0": problem.S0,
            "objectives": list(objectives),
            "limits": [
                f"{c.output} <= {c.value:g}" + (" x static" if c.static else "")
                for c in problem.limits
            ],
            **({"speed": next(iter(problem.own.values()))} if problem.own else {}),
        },
    )


def pareto(
    model,
    objectives: Sequence[str],
    *,
    over: Mapping,
    subject_to: Mapping | None = None,
    points: int = 30,
    input: str | None = None,
    road: str | None = None,
    speed: float | None = None,
    S0: float | None = None,
    start: Mapping[str, float] | None = None,
    starts: int = STARTS,
    **fixed: float,
) -> xr.Dataset:
    """The Pareto front of two RMS responses within the limits, by the epsilon-constraint method.

    Parameters
    ----------
    model
        Model name (see :func:`halfcar.models`).
    objectives
        Two output names, e.g. ``("heave_acceleration_wk", "front_tyre_load")``:
        comfort against road holding.
    over
        The design box, as for :func:`halfcar.optimize`.  A mapping of names
        to such boxes (``{"passive": {...}, "semi-active": {...}}``) gives one
        front each, side by side along a dimension ``front``.
    subject_to, input, road, speed, S0, start, starts, **fixed
        As for :func:`halfcar.optimize`; ``starts`` are the ends' (each point
        between starts from its neighbour).
    points
        Points on the front (>= 2), from the first objective's optimum to the
        second's.

    Raises
    ------
    ValueError
        As :func:`halfcar.optimize`, and where the box cannot meet the limits
        (naming the limit and the lowest RMS of it the box reaches).

    Returns
    -------
    xarray.Dataset
        Along ``point``: the RMS of both objectives and of every limited
        output, every designed parameter, ``epsilon`` (the second objective's
        bound at the point) and ``success``; units in each variable's
        ``attrs``; the model, input, S0, speed and limits in the Dataset's.
    """
    if (
        isinstance(objectives, str)
        or not isinstance(objectives, Sequence)
        or len(objectives) != 2
        or not all(isinstance(y, str) for y in objectives)
    ):
        raise ValueError(f"pareto needs two objectives (output names), got {objectives!r}")
    for what, value, least in (("points", points, 2), ("starts", starts, 1)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < least:
            raise ValueError(f"{what} must be an integer >= {least}, got {value!r}")
    first, second = objectives
    if first == second:
        raise ValueError(f"the two objectives are the same output, {first!r}")
    boxes = over if over and all(isinstance(b, Mapping) for b in over.values()) else None
    if boxes is None:
        problem = build_problem(model, first, over, subject_to, input, road, speed, S0, fixed)
        _check_objective(problem, second)
        return _dataset(_front(problem, objectives, int(points), start, int(starts)), objectives)
    fronts = []
    for box in boxes.values():
        problem = build_problem(model, first, box, subject_to, input, road, speed, S0, fixed)
        _check_objective(problem, second)
        fronts.append(
            _dataset(_front(problem, objectives, int(points), start, int(starts)), objectives)
        )
    combined = xr.concat(fronts, dim="front", join="outer", combine_attrs="override")
    return combined.assign_coords(front=list(boxes))


def _check_objective(problem: DesignProblem, name: str) -> None:
    if name not in problem.m.output_names:
        raise ValueError(
            f"unknown output {name!r} for model {problem.m.name!r}; "
            f"valid outputs: {', '.join(problem.m.output_names)}"
        )
