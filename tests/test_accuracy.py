"""Accuracy over the whole parameter space against 50-digit and exact references.

The domain of the reliability issue: damping ratio 1e-3..10; mass, inertia
and springs 0.1x..10x Table 2; lengths 0.1x..10x; c_on/c_off 1..100.  The
relative error must be <= 1e-12 wherever the reference is finite.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SEED_OUTPUTS
from reference_exact import ExactHalfCar, corners, mp_lyapunov, relative_errors, wide_domain

import halfcar

TOLERANCE = 1e-12


@pytest.fixture(scope="module")
def exact() -> ExactHalfCar:
    return ExactHalfCar()


def _worst(errors: np.ndarray, cars: dict) -> str:
    k, i = np.unravel_index(np.argmax(errors), errors.shape)
    car = ", ".join(f"{name}={v[i]:.4g}" for name, v in cars.items())
    return f"worst {errors[k, i]:.2e} at pair {k}: {car}"


def test_random_cars_over_the_wide_domain(exact: ExactHalfCar) -> None:
    cars = wide_domain(np.random.default_rng(7).uniform(-1.0, 1.0, (1500, 10)))
    errors = relative_errors(
        halfcar.mean_square("half_car_2dof", None, SEED_OUTPUTS, **cars), cars, exact
    )
    assert errors.max() <= TOLERANCE, _worst(errors, cars)


def test_every_corner_of_the_wide_domain(exact: ExactHalfCar) -> None:
    cars = wide_domain(corners())
    errors = relative_errors(
        halfcar.mean_square("half_car_2dof", None, SEED_OUTPUTS, **cars), cars, exact
    )
    assert errors.max() <= TOLERANCE, _worst(errors, cars)


def test_independent_50_digit_lyapunov_solve() -> None:
    cars = wide_domain(np.random.default_rng(11).uniform(-1.0, 1.0, (40, 10)))
    computed = halfcar.mean_square("half_car_2dof", None, SEED_OUTPUTS, **cars)
    for i in range(40):
        car = {k: float(v[i]) for k, v in cars.items()}
        for t, input_type in enumerate(("heave", "pitch")):
            reference = [float(x) for x in mp_lyapunov(car, input_type)]
            np.testing.assert_allclose(computed[t, :, i], reference, rtol=TOLERANCE, atol=0)


def test_conditioning_near_the_stability_boundary(exact: ExactHalfCar) -> None:
    # Relative error as the damping ratio falls towards 0, the stability
    # boundary, where the mean square grows like 1/zeta: the polynomial form
    # has no cancellation along this path, so it stays at rounding level
    # (benchmarks/accuracy.py follows it down to 1e-9).
    zeta = np.geomspace(1e-1, 1e-6, 11)
    cars = wide_domain(
        np.column_stack(
            [
                np.zeros((11, 6)),
                (np.log10(zeta) + 1) / 2,
                (np.log10(zeta) + 1) / 2,
                np.zeros((11, 2)),
            ]
        )
    )
    errors = relative_errors(
        halfcar.mean_square("half_car_2dof", None, SEED_OUTPUTS, **cars), cars, exact
    )
    assert errors.max() <= TOLERANCE, _worst(errors, cars)
