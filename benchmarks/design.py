"""Speed of the design tools: gradients, a constrained optimum and a Pareto front.

Run from the repository root after ``pip install -e '.[test,bench]'``::

    python benchmarks/design.py

In one run, on the machine's current load (printed):

- per point over a grid of cars on one thread, :func:`halfcar.gradient` with
  respect to every damping and spring parameter (dampers, suspension springs,
  tyres) against the mean square alone, for ``half_car_2dof`` and
  ``half_car_4dof``, on the ``heave`` input and the delayed ``road`` (the
  comfort output, a tyre load, every output), and the same at one point as
  the optimiser calls it;
- :func:`halfcar.optimize` of ``half_car_4dof``'s four dampers for Wk comfort
  on a class C road at 20 m/s within two travel and two road-holding limits,
  beside the same problem solved as a user would without halfcar: SLSQP with
  finite-difference gradients over per-point scipy mean squares (the compiled
  state space, ``solve_continuous_lyapunov``, ``solve_sylvester`` and
  ``expm``, the weighting's filter states appended); both optima printed;
- a 30-point :func:`halfcar.pareto` front of ``half_car_4dof``.

Timings on a shared machine are noisy: they are reported, never asserted.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402
import scipy.optimize  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT)]

import halfcar  # noqa: E402
from halfcar.state_space import state_space  # noqa: E402
from halfcar.weighting_states import augment  # noqa: E402

DAMPERS = ("c_on1", "c_off1", "c_on2", "c_off2")
BOX = (100.0, 8000.0)
LIMITS = {
    "front_deflection": 0.012,
    "rear_deflection": 0.012,
    "front_tyre_load": ("static", 0.3),
    "rear_tyre_load": ("static", 0.3),
}
COMFORT = "heave_acceleration_wk"


def best_time(repeats: int, run) -> float:
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - start)
    return best


def springs_and_dampers(m) -> list[str]:
    """Every damper coefficient, suspension spring and tyre stiffness (by unit)."""
    return [p.name for p in m.parameters if p.unit in ("N s/m", "N/m")]


POINTS = 20000


def gradient_rows() -> None:
    """Per point, on one thread, over a grid of cars: the gradient against the value."""
    print(
        f"gradient per point against the mean square alone ({POINTS} cars, one thread, "
        "best of 5; the gradient's call gives the mean squares too):"
    )
    rng = np.random.default_rng(0)
    for name in ("half_car_2dof", "half_car_4dof"):
        m = halfcar.model(name)
        car = {**m.defaults, **{d: 1500.0 if "on" in d else 700.0 for d in DAMPERS}}
        grid = {k: v * np.exp(rng.uniform(-0.3, 0.3, POINTS)) for k, v in car.items()}
        wrt = springs_and_dampers(m)
        raw = m.dampers[0].travel  # a raw output, by its role
        for input_name, own in (("heave", {}), ("road", {"speed": 20.0})):
            for outputs in (m.comfort, raw, None):
                args = (name, input_name, outputs)
                keywords = {**grid, **own, "threads": 1}
                value = best_time(5, lambda a=args, k=keywords: halfcar.mean_square(*a, **k))
                grad = best_time(
                    5, lambda a=args, k=keywords, w=wrt: halfcar.gradient(*a, wrt=w, **k)
                )
                what = outputs or f"all {len(m.outputs)} outputs"
                print(
                    f"  {name:14s} {input_name:6s} {what:26s} {len(wrt)} parameters: value "
                    f"{value / POINTS * 1e9:7.0f} ns, gradient {grad / POINTS * 1e9:7.0f} ns"
                    f" = {grad / value:5.1f} x"
                )
    print("one point (a call from Python, as the optimiser makes it):")
    for name in ("half_car_2dof", "half_car_4dof"):
        m = halfcar.model(name)
        car = {**m.defaults, **{d: 1500.0 if "on" in d else 700.0 for d in DAMPERS}}
        wrt = springs_and_dampers(m)
        for input_name, own in (("heave", {}), ("road", {"speed": 20.0})):
            args = (name, input_name, m.comfort)
            keywords = {**car, **own}
            value = best_time(50, lambda a=args, k=keywords: halfcar.mean_square(*a, **k))
            grad = best_time(50, lambda a=args, k=keywords, w=wrt: halfcar.gradient(*a, wrt=w, **k))
            print(
                f"  {name:14s} {input_name:6s} {m.comfort:26s} value {value * 1e6:6.1f} us, "
                f"gradient {grad * 1e6:6.1f} us = {grad / value:5.1f} x"
            )


def _scipy_mean_squares(m, params: dict, speed: float, S0: float, outputs) -> np.ndarray:
    """Per-point mean squares under the delayed road, as a user would write them."""
    values = np.array([params[p] for p in m.parameter_names])
    ss = state_space(m, values)
    tau = (params["l_f"] + params["l_r"]) / speed
    result = []
    for y in outputs:
        j = m.output_names.index(y)
        names = [y] if m.outputs[j].weighting else []
        A, bf, rows = augment(m, ss["A"], ss["B"][:, 0], ss, np.array([1.0, 0.0]), names)
        _, br, _ = augment(m, ss["A"], ss["B"][:, 1], ss, np.array([0.0, 1.0]), names)
        c = (
            rows[0]
            if names
            else np.concatenate([ss["output_C"][j], np.zeros(A.shape[0] - m.order)])
        )
        P = scipy.linalg.solve_continuous_lyapunov(A, -(np.outer(bf, bf) + np.outer(br, br)))
        X = scipy.linalg.solve_sylvester(A, A.T, -np.outer(bf, br))
        M = scipy.linalg.expm(A * tau) @ X
        result.append(2 * np.pi * S0 * c @ (P + M + M.T) @ c)
    return np.array(result)


def scipy_optimum(m, speed: float, S0: float):
    """SLSQP with finite differences over scipy mean squares, on log dampers."""
    statics = m.static_loads()
    bounds = {
        "front_deflection": 0.012,
        "rear_deflection": 0.012,
        "front_tyre_load": 0.3 * float(statics["front"]),
        "rear_tyre_load": 0.3 * float(statics["rear"]),
    }
    outputs = [COMFORT, *bounds]
    lo, hi = np.log(BOX)

    def values(u):
        params = {**m.defaults, **dict(zip(DAMPERS, np.exp(lo + u * (hi - lo)), strict=True))}
        return np.sqrt(_scipy_mean_squares(m, params, speed, S0, outputs))

    f0 = values(np.full(4, 0.5))[0]
    return scipy.optimize.minimize(
        lambda u: values(u)[0] / f0,
        np.full(4, 0.5),
        method="SLSQP",
        bounds=[(0, 1)] * 4,
        constraints=[
            {"type": "ineq", "fun": lambda u: 1 - values(u)[1:] / np.array(list(bounds.values()))}
        ],
        options={"ftol": 1e-12, "maxiter": 200},
    ), (lambda u: dict(zip(DAMPERS, np.exp(lo + u * (hi - lo)), strict=True)))


def optimum_rows() -> None:
    m = halfcar.model("half_car_4dof")
    over = {d: BOX for d in DAMPERS}
    S0 = halfcar.road.iso8608("C", 20.0)

    def ours(starts):
        return halfcar.optimize(
            m.name, COMFORT, over=over, subject_to=LIMITS, road="C", speed=20.0, starts=starts
        )

    print("\noptimize: half_car_4dof, 4 dampers, Wk comfort, 2 travel + 2 road-holding limits:")
    for starts in (1, 4):
        seconds = best_time(3, lambda s=starts: ours(s))
        result = ours(starts)
        print(
            f"  halfcar.optimize, {starts} start{'s' * (starts > 1)}: {seconds * 1e3:7.1f} ms, "
            f"a_w {result.rms[COMFORT]:.6f} m/s^2, {result.nit} iterations, active {result.active}"
        )
    start = time.perf_counter()
    run, params = scipy_optimum(m, 20.0, S0)
    seconds = time.perf_counter() - start
    found = params(run.x)
    check = float(halfcar.rms(m.name, "road", COMFORT, S0, speed=20.0, **m.defaults, **found))
    print(
        f"  scipy Lyapunov + finite differences, 1 start: {seconds * 1e3:7.1f} ms, "
        f"a_w {check:.6f} m/s^2, {run.nit} iterations, {run.nfev} evaluations ({run.message})"
    )


def pareto_rows() -> None:
    m = halfcar.model("half_car_4dof")
    over = {d: BOX for d in DAMPERS}
    start = time.perf_counter()
    front = halfcar.pareto(
        m.name, (COMFORT, "front_tyre_load"), over=over, points=30, road="C", speed=20.0
    )
    seconds = time.perf_counter() - start
    print(
        f"\npareto: half_car_4dof, 30 points, Wk comfort against front tyre load: "
        f"{seconds:.2f} s ({int(front.success.sum())} of 30 confirmed)"
    )


def main() -> int:
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    gradient_rows()
    optimum_rows()
    pareto_rows()
    print(f"load average {os.getloadavg()[0]:.2f} at the end")
    return 0


if __name__ == "__main__":
    sys.exit(main())
