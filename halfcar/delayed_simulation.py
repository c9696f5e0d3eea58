"""Time-domain simulation under a delayed road: the rear axle a wheelbase behind the front.

On a real road the lagging physical inputs see the profile the leading ones
saw ``tau`` earlier (``docs/model.md``, "The wheelbase delay").  Sampled every
``dt = tau / m`` (the step is set so that the delay is a whole ``m`` steps),
the chain is exactly

    x_(k+1) = Phi x_k + f_k + r_(k-m),

where ``f_k`` (the leading inputs' increment) and ``r_k`` (the lagging
inputs', used ``m`` steps later) are the two parts of one interval of the
road noise: jointly Gaussian, their covariance one Van Loan exponential of
the doubled system ``blockdiag(A, A)`` driven by ``[b_f; b_r]``
(:mod:`halfcar.discretisation`).  The compiled loop keeps the ``m`` pending
``r`` in a ring (``csrc/simulate.c``, ``halfcar_simulate_delayed``).

Only the linear law: under the on-off law each step's increments depend on
the mode, and the mode ``m`` steps ahead is not known when ``r`` is drawn.
The chain starts from the undelayed system's stationary state with fresh
pending increments, so a burn-in of a few time constants plus ``tau`` comes
first by default.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from halfcar import discretisation as dz
from halfcar.catalogue import Model
from halfcar.compiled import ffi, lib
from halfcar.dispatch import available_cores, in_parts
from halfcar.expressions import evaluate
from halfcar.state_space import physical_inputs, state_space
from halfcar.weighting_states import augment, weighted_names


@dataclass(frozen=True)
class DelayedRoad:
    """Everything the compiled loop needs for one model, delayed input and point.

    Attributes
    ----------
    phi
        ``Phi = expm(A dt)`` (n x n).
    noise
        ``L`` (2n x r) with ``L L^T`` the joint covariance of one interval's
        leading increment (rows 0..n-1) and lagging one (rows n..2n-1).
    out_rows
        The simulated outputs' rows ``C`` (outputs x n).
    initial
        ``F`` with ``x_0 = F z``: the stationary covariance of the system with
        the road undelayed (the burn-in forgets the difference).
    delay_steps
        ``m = tau / dt``, a whole number of steps.
    time_constant
        The slowest time constant of ``A`` [s].
    """

    phi: np.ndarray
    noise: np.ndarray
    out_rows: np.ndarray
    initial: np.ndarray
    delay_steps: int
    time_constant: float


def delay(m: Model, input: str, values: np.ndarray, own: dict[str, float]) -> float:
    """The lag ``tau`` [s] of the delayed input's lagging physical inputs at the point.

    Raises
    ------
    ValueError
        Where the lagging inputs lag by different times, or by none.
    """
    road = m.delayed(input)
    point = {**dict(zip(m.parameter_names, values.tolist(), strict=True)), **own}
    lags = {float(evaluate(text, point)) for text in road.delay.values()}
    if len(lags) != 1 or not next(iter(lags)) > 0:
        raise ValueError(
            f"the {input} input of model {m.name!r} lags by {sorted(lags)} s: the simulator "
            "takes one delay > 0"
        )
    return lags.pop()


def delayed_road(
    m: Model,
    input: str,
    S0: float,
    dt: float,
    values: np.ndarray,
    own: dict[str, float],
    weighted: bool = False,
) -> tuple[DelayedRoad, float]:
    """The exact chain of ``input`` at the point, and the step it takes: ``tau / m``, the
    nearest to ``dt`` [s] that makes the delay a whole number ``m >= 1`` of steps."""
    road = m.delayed(input)
    tau = delay(m, input, values, own)
    steps = max(1, int(round(tau / dt)))
    dt = tau / steps
    s = state_space(m, values)
    car, B = s["A"], s["B"]
    if not dz.is_hurwitz(car):
        raise ValueError(
            "the model is not asymptotically stable at these parameters: no stationary "
            "response (the closed form's mean square is +inf)"
        )
    inputs = physical_inputs(m)
    leading = np.array([0 if u in road.delay else road.pattern.get(u, 0) for u in inputs], float)
    lagging = np.array([road.pattern.get(u, 0) if u in road.delay else 0 for u in inputs], float)
    # The weighted outputs' filters beside the car, fed by each part of the road.
    names = weighted_names(m) if weighted else []
    A, b_f, filtered = augment(m, car, B @ leading, s, leading, names)
    _, b_r, _ = augment(m, car, B @ lagging, s, lagging, names)
    n = A.shape[0]
    raw = np.hstack([s["C"], np.zeros((s["C"].shape[0], n - car.shape[0]))])
    rows = np.vstack([raw, filtered])
    doubled = np.zeros((2 * n, 2 * n))
    doubled[:n, :n] = doubled[n:, n:] = A
    W = dz.intensity(S0)
    phi, Q = dz.van_loan(doubled, np.concatenate([b_f, b_r]), W, dt)
    initial = np.zeros((n, n))
    factor = dz.covariance_factor(dz.stationary_covariance(A, b_f + b_r, W))
    initial[:, : factor.shape[1]] = factor
    plan = DelayedRoad(
        phi=np.ascontiguousarray(phi[:n, :n]),
        noise=np.ascontiguousarray(dz.covariance_factor(Q)),
        out_rows=np.ascontiguousarray(rows),
        initial=initial,
        delay_steps=steps,
        time_constant=dz.slowest_time_constant(A),
    )
    return plan, dt


def run(
    plan: DelayedRoad,
    burn_in_steps: int,
    steps: int,
    seed: int,
    realisations: int,
    threads: int,
    histories: bool,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Time averages of ``y^2`` (realisations x outputs), and the histories if asked for.

    Split between threads by realisation, each with its own random stream, so
    the results do not depend on ``threads``.
    """
    n, n_out, rank = plan.phi.shape[0], plan.out_rows.shape[0], plan.noise.shape[1]
    sums = np.zeros((realisations, n_out))
    history = np.zeros((realisations, steps, n_out)) if histories else None
    arrays = [plan.phi, plan.noise, plan.out_rows, plan.initial]

    def pointer(array: np.ndarray):
        return ffi.cast("double *", array.ctypes.data)

    def piece(first: int, stop: int) -> int:
        if stop == first:
            return 0
        ring = np.zeros(plan.delay_steps * n)  # this thread's pending increments
        return lib.halfcar_simulate_delayed(
            n,
            rank,
            n_out,
            plan.delay_steps,
            *(pointer(a) for a in arrays),
            burn_in_steps,
            steps,
            seed,
            first,
            stop - first,
            pointer(ring),
            pointer(sums[first:stop]),
            pointer(history[first:stop]) if history is not None else ffi.NULL,
        )

    statuses = in_parts(piece, realisations, threads or available_cores())
    if any(statuses):  # pragma: no cover - sizes are validated by the caller
        raise RuntimeError(f"the compiled simulator rejected its arguments ({statuses})")
    return sums / steps, history
