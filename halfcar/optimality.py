"""Whether a search's end point is an optimum: feasibility, the KKT conditions, prices.

SLSQP's own verdict is not enough: it can stop at a converged point saying
"Positive directional derivative for linesearch", or call a point feasible
that exceeds a limit by its tolerance.  Here a point is assessed on its own:
how far it exceeds the worst limit, which limits bind, and the KKT residual
with each binding limit's multiplier, its price.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.optimize

from halfcar.design_problem import DesignProblem

# A constraint is active where it is within this fraction of its limit.
ACTIVE = 1e-6
# A design is feasible where no limit is exceeded by more than this fraction.
FEASIBLE = 1e-8
# A design is stationary where the Lagrangian's gradient over the scaled
# variables is below this fraction of the objective (a unit of u is the box).
STATIONARY = 1e-6


def violation(problem: DesignProblem, u) -> float:
    """How far the worst limit is exceeded, as a fraction of it; inf where a limited
    output is NaN or +inf (no verdict is possible there)."""
    if not problem.limits:
        return 0.0
    margins = problem.margins(u)
    if not np.all(np.isfinite(margins)):
        return float("inf")
    return float(max(0.0, -np.min(margins)))


def kkt(problem: DesignProblem, u: np.ndarray, active: list[int]) -> tuple[np.ndarray, float]:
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
    exceeded = violation(problem, u)
    # a limit exceeded is not "active", and an infeasible point has no prices
    active = [i for i, g in enumerate(margins) if abs(g) <= ACTIVE] if exceeded <= FEASIBLE else []
    prices, residual = kkt(problem, u, active)
    # SLSQP's verdict, or where it stopped short of its own ("Positive directional
    # derivative for linesearch" at a converged point) the KKT conditions'
    stationary = residual <= STATIONARY
    finite = bool(np.isfinite(problem.objective(u)))
    success = bool((run.success or stationary) and exceeded <= FEASIBLE and finite)
    return Assessment(active, prices, residual, exceeded, success)
