"""High-precision references for the accuracy checks.

``ExactHalfCar`` evaluates the derived polynomials (denominator, numerators,
closed form) in exact rational arithmetic at the float64 parameter values,
so it measures what the kernels lose to rounding alone.  ``mp_lyapunov`` is an
independent route at 50 digits: the Lyapunov equation of the state matrices
typed in from docs/model.md (as in reference_models), solved by mpmath.
"""

from __future__ import annotations

import itertools
from fractions import Fraction

import mpmath
import numpy as np
import sympy as sp
from reference_models import TABLE2

from derive import spectral
from derive.derivation import derive_model
from derive.models import HALF_CAR_2DOF


class ExactHalfCar:
    """Exact ``mean square / pi`` (S0 = 1) of every unweighted pair of ``half_car_2dof``."""

    def __init__(self) -> None:
        derived = derive_model(HALF_CAR_2DOF)
        self.names = [str(s) for s in derived.state_space.parameters]
        symbols = derived.state_space.parameters
        self._d = sp.lambdify(symbols, list(derived.transfer.d), modules=[{}])
        self._e = sp.lambdify(
            symbols, [list(derived.transfer.e[p]) for p in derived.unweighted_pairs], modules=[{}]
        )
        weights, denominator = spectral.homogeneous_integral(4)
        d = spectral.d_symbols(4)
        self._w = sp.lambdify(d, list(weights), modules=[{}])
        self._q = sp.lambdify(d, denominator, modules=[{}])

    def __call__(self, values: dict[str, float]) -> list[Fraction]:
        args = [Fraction(values[name]) for name in self.names]
        d = self._d(*args)
        w, q = self._w(*d), self._q(*d)
        result = []
        for e in self._e(*args):
            scaled_a = [
                e[3] ** 2,
                e[2] ** 2 - 2 * e[1] * e[3],
                e[1] ** 2 - 2 * e[0] * e[2],
                e[0] ** 2,
            ]
            result.append(sum(wk * ak for wk, ak in zip(w, scaled_a, strict=True)) / q)
        return result


def mp_lyapunov(values: dict[str, float], input_type: str, digits: int = 50) -> list:
    """Mean squares (S0 = 1) of the 4 states at ``digits`` digits: 2 pi diag(P)."""
    with mpmath.workdps(digits):
        A, B = _mp_matrices(values, input_type)
        n = 4
        K = mpmath.zeros(n * n, n * n)
        for i in range(n):
            for j in range(n):
                for k in range(n):
                    K[i * n + j, k * n + j] += A[i, k]
                    K[i * n + j, i * n + k] += A[j, k]
        rhs = mpmath.matrix([-B[i] * B[j] for i in range(n) for j in range(n)])
        P = mpmath.lu_solve(K, rhs)
        return [2 * mpmath.pi * P[i * n + i] for i in range(n)]


def _mp_matrices(p: dict[str, float], input_type: str):
    """docs/model.md's state matrices at ``digits`` digits (as reference_models types them)."""
    mp = {k: mpmath.mpf(v) for k, v in p.items()}
    m, inertia, k1, k2 = mp["m_s"], mp["I_yy"], mp["k_s1"], mp["k_s2"]
    lf, lr = mp["l_f"], mp["l_r"]
    con1, coff1, con2, coff2 = mp["c_on1"], mp["c_off1"], mp["c_on2"], mp["c_off2"]
    dF1 = [con1, -lf * con1, k1, 0]
    dF2 = [con2, lr * con2, 0, k2]
    A = mpmath.matrix(4, 4)
    for j in range(4):
        A[0, j] = -(dF1[j] + dF2[j]) / m
        A[1, j] = (lf * dF1[j] - lr * dF2[j]) / inertia
    A[2, 0], A[2, 1], A[3, 0], A[3, 1] = 1, -lf, 1, lr
    v1, v2 = (1, 1) if input_type == "heave" else (1, -1)
    f1, f2 = -coff1 * v1, -coff2 * v2
    B = [-(f1 + f2) / m, (lf * f1 - lr * f2) / inertia, -v1, -v2]
    return A, B


# The wide domain: damping ratio 1e-3..10, mass, inertia and springs
# 0.1x..10x Table 2, lengths 0.1x..10x, c_on/c_off 1..100.
SCALED = ("m_s", "I_yy", "k_s1", "k_s2", "l_f", "l_r")


def wide_domain(exponents: np.ndarray) -> dict[str, np.ndarray]:
    """Cars from exponents in [-1, 1]: columns 0-5 scale Table 2 by 10^x, 6-7 give
    log10 zeta in [-3, 1], 8-9 log10 (c_on / c_off) in [0, 2]."""
    x = np.atleast_2d(exponents)
    cars = {name: TABLE2[name] * 10.0 ** x[:, k] for k, name in enumerate(SCALED)}
    wheelbase = cars["l_f"] + cars["l_r"]
    shares = (cars["m_s"] * cars["l_r"] / wheelbase, cars["m_s"] * cars["l_f"] / wheelbase)
    for corner, (k, share) in enumerate(zip((cars["k_s1"], cars["k_s2"]), shares, strict=True)):
        zeta = 10.0 ** (-1.0 + 2.0 * x[:, 6 + corner])
        ratio = 10.0 ** (1.0 + x[:, 8 + corner])
        c_s = 2.0 * zeta * np.sqrt(k * share)
        cars[f"c_on{corner + 1}"] = c_s * np.sqrt(ratio)
        cars[f"c_off{corner + 1}"] = c_s / np.sqrt(ratio)
    return cars


def corners() -> np.ndarray:
    """Every corner of the wide domain: 2^10 exponent vectors of +-1."""
    return np.array(list(itertools.product((-1.0, 1.0), repeat=10)))


def relative_errors(
    computed: np.ndarray, cars: dict[str, np.ndarray], exact: ExactHalfCar
) -> np.ndarray:
    """|computed - exact| / exact for every pair and car: shape (8, cars)."""
    points = len(next(iter(cars.values())))
    flat = computed.reshape(8, points)
    errors = np.zeros((8, points))
    for i in range(points):
        references = exact({name: float(v[i]) for name, v in cars.items()})
        for k, reference in enumerate(references):
            value = Fraction(float(flat[k, i])) / Fraction(np.pi)
            errors[k, i] = float(abs(value - reference) / reference) if reference else 0.0
    return errors
