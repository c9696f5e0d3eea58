"""Thousands of random cars in one vectorised call against per-point Lyapunov solves."""

from __future__ import annotations

import numpy as np
from conftest import SEED_OUTPUTS
from reference_models import (
    half_car_matrices,
    lyapunov_mean_squares,
    quarter_car_matrices,
    random_half_cars,
)

import halfcar

N_CARS = 3000


def test_random_half_cars_match_lyapunov(rng: np.random.Generator) -> None:
    cars = random_half_cars(rng, N_CARS)
    S0 = rng.uniform(0.1, 10.0, N_CARS)
    computed = halfcar.mean_square("half_car_2dof", None, SEED_OUTPUTS, S0=S0, **cars)
    assert computed.shape == (2, 4, N_CARS)
    reference = np.empty_like(computed)
    for i in range(N_CARS):
        params = {name: values[i] for name, values in cars.items()}
        for t, input_type in enumerate(("heave", "pitch")):
            A, B = half_car_matrices(params, input_type)
            reference[t, :, i] = lyapunov_mean_squares(A, B, S0[i])
    relative = np.abs(computed - reference) / reference
    worst = np.unravel_index(np.argmax(relative), relative.shape)
    assert relative.max() <= 1e-9, f"worst point {worst}: {relative[worst]:.3g}"


def test_random_quarter_cars_match_lyapunov(rng: np.random.Generator) -> None:
    size = N_CARS
    params = {
        "m_s": rng.uniform(100.0, 1000.0, size),
        "k_s": rng.uniform(5e3, 1e5, size),
        "c_on": rng.uniform(50.0, 10000.0, size),
        "c_off": rng.uniform(10.0, 5000.0, size),
    }
    computed = halfcar.mean_square(
        "quarter_car_1dof", "heave", ["heave_velocity", "deflection"], **params
    )
    reference = np.empty_like(computed)
    for i in range(size):
        A, B = quarter_car_matrices({k: v[i] for k, v in params.items()})
        reference[:, i] = lyapunov_mean_squares(A, B)
    np.testing.assert_allclose(computed, reference, rtol=1e-9, atol=0)
