"""The compiled closed form against scipy quadrature of |C (jwI - A)^-1 B|^2."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import PAPER_DAMPING, half_car
from reference_models import (
    half_car_matrices,
    quadrature_mean_square,
    quarter_car_matrices,
    random_half_cars,
)

import halfcar

OUTPUTS = ("heave_velocity", "pitch_velocity", "front_deflection", "rear_deflection")


@pytest.mark.parametrize("case", sorted(PAPER_DAMPING))
@pytest.mark.parametrize("input_type", ["heave", "pitch"])
def test_table2_car_matches_quadrature(case: str, input_type: str) -> None:
    params = half_car(case)
    A, B = half_car_matrices(params, input_type)
    computed = halfcar.mean_square("half_car_2dof", input_type, **params)
    for state, name in enumerate(OUTPUTS):
        reference = quadrature_mean_square(A, B, state)
        assert computed[state] == pytest.approx(reference, rel=1e-9), name


def test_random_cars_match_quadrature(rng: np.random.Generator) -> None:
    cars = random_half_cars(rng, 6)
    computed = halfcar.mean_square("half_car_2dof", **cars)
    for i in range(6):
        params = {name: values[i] for name, values in cars.items()}
        for t, input_type in enumerate(("heave", "pitch")):
            A, B = half_car_matrices(params, input_type)
            for state in range(4):
                reference = quadrature_mean_square(A, B, state)
                assert computed[t, state, i] == pytest.approx(reference, rel=1e-9)


@pytest.mark.parametrize("c_on, c_off", [(980.0, 980.0), (2156.0, 196.0), (150.0, 900.0)])
def test_quarter_car_matches_quadrature(c_on: float, c_off: float) -> None:
    params = {"m_s": 467.7, "k_s": 17500.0, "c_on": c_on, "c_off": c_off}
    A, B = quarter_car_matrices(params)
    computed = halfcar.mean_square("quarter_car_1dof", "road", S0=0.25, **params)
    for state in range(2):
        reference = quadrature_mean_square(A, B, state, S0=0.25)
        assert computed[state] == pytest.approx(reference, rel=1e-9)
