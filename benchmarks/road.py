"""Speed of the road input (the wheelbase delay) against per-point scipy.

Run from the repository root after ``pip install -e '.[test,bench]'``::

    python benchmarks/road.py

``half_car_4dof`` under ``input="road"``, every output (the ISO 2631-1
weighted ones included; scipy is checked on the raw ones), on random cars
(reference_ride's wide domain) at speeds 1..60 m/s, log-uniform: the
compiled kernel on 1 and 2 threads against what a user would write per point
with scipy, ``A``, ``B``, ``C`` from :func:`halfcar.simulation.state_space`,
``scipy.linalg.solve_continuous_lyapunov`` for ``X_ff + X_rr``,
``scipy.linalg.solve_sylvester`` for ``X_fr`` and ``scipy.linalg.expm``
(on a subsample, its results checked against the kernel's).  Prints points
per second and the ratios, the matrix exponential's products per point, and
the issue's targets (1e6 points/s on 2 threads, 100 times scipy).  Timings
on a shared machine are noisy: they are reported, never asserted.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

# One BLAS thread: scipy's per-point solves are tiny, and a BLAS pool would only
# contend with the kernel's threads for the cores.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

import halfcar  # noqa: E402
from halfcar.simulation import state_space  # noqa: E402

MODEL = "half_car_4dof"


def cars(points: int, seed: int = 1) -> dict[str, np.ndarray]:
    """Random stable cars and speeds: reference_ride's wide domain, speed 1..60 m/s."""
    from reference_ride import random_cars

    rng = np.random.default_rng(seed)
    chosen = random_cars(MODEL, rng, points)
    chosen["speed"] = np.exp(rng.uniform(0.0, np.log(60.0), points))
    return chosen


def kernel(points: dict[str, np.ndarray], threads: int) -> np.ndarray:
    return halfcar.mean_square(MODEL, "road", threads=threads, errors="ignore", **points)


def scipy_per_point(points: dict[str, np.ndarray], count: int) -> np.ndarray:
    """The mean squares of the first ``count`` points, one Lyapunov, Sylvester and expm each."""
    import scipy.linalg

    m = halfcar.model(MODEL)
    raw = [y for y in m.outputs if y.weighting is None]  # the simulator's C: the raw outputs
    result = np.empty((len(raw), count))
    for i in range(count):
        values = np.array([points[p.name][i] for p in m.parameters])
        matrices = state_space(m, values)
        A, B, C = matrices["A"], matrices["B"], matrices["C"]
        b_f, b_r = B[:, :1], B[:, 1:2]
        both = scipy.linalg.solve_continuous_lyapunov(A, -(b_f @ b_f.T + b_r @ b_r.T))
        cross = scipy.linalg.solve_sylvester(A, A.T, -b_f @ b_r.T)
        tau = (points["l_f"][i] + points["l_r"][i]) / points["speed"][i]
        M = scipy.linalg.expm(A * tau) @ cross
        result[:, i] = 2 * np.pi * np.einsum("yi,ij,yj->y", C, both + M + M.T, C)
    return result


def squarings(points: dict[str, np.ndarray], count: int) -> tuple[float, float]:
    """The exponential's squarings per point over the first ``count`` points (a multiple
    of 8): each point's own, and its block of 8's (csrc/expm.h squares a block as often
    as its most-scaled point), s = floor(log2 |A tau|_1) + 1 after balancing, as the
    kernel takes it (scipy's balancing for csrc/expm.h's: both are Parlett-Reinsch's
    without permutations, so they may differ by a power of two here and there)."""
    import scipy.linalg

    m = halfcar.model(MODEL)
    own = np.empty(count)
    for i in range(count):
        values = np.array([points[p.name][i] for p in m.parameters])
        balanced, _ = scipy.linalg.matrix_balance(state_space(m, values)["A"], permute=False)
        tau = (points["l_f"][i] + points["l_r"][i]) / points["speed"][i]
        norm = np.abs(balanced).sum(axis=0).max() * tau
        own[i] = np.floor(np.log2(norm)) + 1 if norm >= 1 else 0
    return float(own.mean()), float(own.reshape(-1, 8).max(axis=1).mean())


def best_of(repeats: int, run) -> tuple[float, object]:
    best, value = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        value = run()
        best = min(best, time.perf_counter() - start)
    return best, value


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--points", type=int, default=1_000_000, help="kernel points")
    parser.add_argument("--scipy-points", type=int, default=2000, help="scipy subsample")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    points = cars(args.points)
    print(f"{MODEL}, input='road', all {len(halfcar.model(MODEL).output_names)} outputs")
    machine = platform.processor() or platform.machine()
    print(f"machine: {machine}, {os.cpu_count()} cores, python {platform.python_version()}")
    kernel(points, 1)  # load, warm the pool
    rates = {}
    for threads in (1, 2):
        seconds, values = best_of(args.repeats, lambda t=threads: kernel(points, t))
        rates[threads] = args.points / seconds
    sub = {k: v[: args.scipy_points] for k, v in points.items()}
    seconds, reference = best_of(1, lambda: scipy_per_point(sub, args.scipy_points))
    scipy_rate = args.scipy_points / seconds
    m = halfcar.model(MODEL)
    raw = [k for k, y in enumerate(m.outputs) if y.weighting is None]  # scipy's C: the raw ones
    computed = values[raw, : args.scipy_points]
    finite = np.isfinite(computed).all(axis=0) & np.isfinite(reference).all(axis=0)
    worst = np.max(np.abs(computed[:, finite] / reference[:, finite] - 1))
    print(f"{'route':40s} {'points/s':>12s} {'ratio':>8s}")
    print(f"{'scipy per point (expm, Sylvester, Lyapunov)':40s} {scipy_rate:12.4g} {1.0:8.3g}")
    for threads, rate in rates.items():
        label = f"halfcar, {threads} thread{'s' if threads > 1 else ''}"
        print(f"{label:40s} {rate:12.4g} {rate / scipy_rate:8.3g}")
    print(f"largest relative difference from scipy on {finite.sum()} points: {worst:.2g}")
    alone, blocks = squarings(sub, args.scipy_points // 8 * 8)
    print(
        f"matrix products of the exponential per point: 7 + squarings, {alone:.2f} a point "
        f"alone, {blocks:.2f} for its block of 8"
    )
    print(
        f"targets: 1e6 points/s on 2 threads: {'met' if rates[2] >= 1e6 else 'NOT met'}; "
        f"100 x scipy: {'met' if rates[2] >= 100 * scipy_rate else 'NOT met'}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
