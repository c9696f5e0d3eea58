"""Undamped natural frequencies of Table 2's car: 5.0604 and 7.2618 rad/s (docs/model.md)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import TABLE2

import halfcar

UNDAMPED = {"c_on1": 0.0, "c_off1": 0.0, "c_on2": 0.0, "c_off2": 0.0}


def test_from_compiled_denominator() -> None:
    # Undamped, D(s) = s^4 + b2 s^2 + b4, so w^2 solves w^4 - b2 w^2 + b4 = 0.
    _, b = halfcar.coefficients("half_car_2dof", "heave", "heave_velocity", **UNDAMPED)
    assert b[0] == 0.0 and b[2] == 0.0
    w = np.sort(np.sqrt(np.roots([1.0, -b[1], b[3]]).real))
    np.testing.assert_allclose(w, [5.0604, 7.2618], atol=5e-5)


def test_from_mass_and_stiffness_matrices() -> None:
    # Independent route: the 2-DOF mass and stiffness matrices of Fig. 1.
    m, inertia, k1, k2, lf, lr = (TABLE2[k] for k in ("m_s", "I_yy", "k_s1", "k_s2", "l_f", "l_r"))
    M = np.diag([m, inertia])
    K = np.array([[k1 + k2, -k1 * lf + k2 * lr], [-k1 * lf + k2 * lr, k1 * lf**2 + k2 * lr**2]])
    w = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real))
    _, b = halfcar.coefficients("half_car_2dof", "pitch", "pitch_velocity", **UNDAMPED)
    w_compiled = np.sort(np.sqrt(np.roots([1.0, -b[1], b[3]]).real))
    np.testing.assert_allclose(w_compiled, w, rtol=1e-12)
    assert w == pytest.approx([5.0604, 7.2618], abs=5e-5)


def test_undamped_mean_square_is_infinite() -> None:
    result = halfcar.mean_square("half_car_2dof", errors="ignore", **UNDAMPED)
    assert np.all(np.isposinf(result))
