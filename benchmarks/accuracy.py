"""Accuracy of the compiled mean squares over wide parameter domains.

Run from the repository root: ``python benchmarks/accuracy.py``.  Prints the
relative error of ``half_car_2dof`` against exact rational arithmetic
(tests/reference_exact.py) for random cars and every corner of the domain of
the reliability issue, the worst point, and how the error grows as the
damping ratio approaches the stability boundary; then, for the ride models
on tyres (``quarter_car_2dof``, order 4, and ``half_car_4dof``, order 8),
the error against a 50-digit Lyapunov solve of typed-in state matrices
(tests/reference_ride.py) on random cars of the any-order issue's domain.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from reference_exact import ExactHalfCar, corners, relative_errors, wide_domain  # noqa: E402
from reference_ride import mean_squares, random_cars  # noqa: E402

import halfcar  # noqa: E402


def summary(label: str, cars: dict, exact: ExactHalfCar) -> None:
    errors = relative_errors(halfcar.mean_square("half_car_2dof", **cars), cars, exact)
    k, i = np.unravel_index(np.argmax(errors), errors.shape)
    pair = halfcar.model("half_car_2dof")
    pairs = [(t, y) for t in pair.input_names for y in pair.output_names]
    car = ", ".join(f"{name}={v[i]:.4g}" for name, v in cars.items())
    print(
        f"{label}: {errors.size} values, median {np.median(errors):.1e}, "
        f"99th percentile {np.percentile(errors, 99):.1e}, max {errors.max():.1e}"
    )
    print(f"  worst: {pairs[k][0]} -> {pairs[k][1]} at {car}")


def ride_summary(model: str, size: int) -> None:
    """Random cars (damping ratios 0.01..3, c_on/c_off 1..20, the rest 0.2x..5x the
    defaults) against 50 digits: median and worst relative error, and where."""
    cars = random_cars(model, np.random.default_rng(2009), size)
    computed = halfcar.mean_square(model, **cars)
    reference = np.stack(
        [mean_squares(model, {k: float(v[i]) for k, v in cars.items()}) for i in range(size)],
        axis=-1,
    )
    errors = np.abs(computed - reference) / reference
    t, y, i = np.unravel_index(np.argmax(errors), errors.shape)
    m = halfcar.model(model)
    print(
        f"{model} (order {m.order}), {size} random cars: {errors.size} values, "
        f"median {np.median(errors):.1e}, 99th percentile {np.percentile(errors, 99):.1e}, "
        f"max {errors.max():.1e}"
    )
    car = ", ".join(f"{name}={v[i]:.4g}" for name, v in cars.items())
    print(f"  worst: {m.input_names[t]} -> {m.output_names[y]} at {car}")


def main() -> int:
    ride_summary("quarter_car_2dof", 2000)
    ride_summary("half_car_4dof", 500)
    print()
    exact = ExactHalfCar()
    summary("random cars", wide_domain(np.random.default_rng(7).uniform(-1, 1, (3000, 10))), exact)
    summary("corners", wide_domain(corners()), exact)
    print("\nTable 2's car, both damping ratios equal, c_on = c_off * 10:")
    print("| zeta_s | heave velocity RMS, heave input [m/s] | max relative error |")
    print("| --- | --- | --- |")
    for zeta in 10.0 ** -np.arange(1, 10):
        x = (np.log10(zeta) + 1) / 2
        cars = wide_domain(np.array([[0, 0, 0, 0, 0, 0, x, x, 0, 0]], dtype=float))
        errors = relative_errors(halfcar.mean_square("half_car_2dof", **cars), cars, exact)
        rms = float(halfcar.rms("half_car_2dof", "heave", "heave_velocity", **cars)[0])
        print(f"| {zeta:.0e} | {rms:.4g} | {errors.max():.1e} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
