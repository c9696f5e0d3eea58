"""Accuracy of the compiled closed form over the wide parameter domain.

Run from the repository root: ``python benchmarks/accuracy.py``.  Prints the
relative error against exact rational arithmetic (tests/reference_exact.py)
for random cars and every corner of the domain of the reliability issue, the
worst point, and how the error grows as the damping ratio approaches the
stability boundary.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from reference_exact import ExactHalfCar, corners, relative_errors, wide_domain  # noqa: E402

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


def main() -> int:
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
