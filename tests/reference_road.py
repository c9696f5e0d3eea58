"""References for the road input (the wheelbase delay), written from MODELS-RIDE.md.

Nothing here uses the derivation or the kernels.  The state matrices are typed
in from the equations of motion (``half_car_2dof`` here, ``half_car_4dof``
from :mod:`reference_ride`), with one input column per axle, ``b_f`` (front,
``v_in1 = w(t)``) and ``b_r`` (rear, ``v_in2 = w(t - tau)``).  Two routes:

- :func:`mean_squares`, in mpmath at :data:`DIGITS` digits: the Lyapunov and
  Sylvester equations ``A X_ij + X_ij A^T + b_i b_j^T = 0`` solved as linear
  systems in their n^2 unknowns, ``E = expm(A tau)`` by mpmath, and
  ``E[y^2] = 2 pi S0 c (X_ff + X_rr + E X_fr + (E X_fr)^T) c^T``;
- :func:`quadrature`, in floats: ``S0 * integral |H_f(jw) + H_r(jw) e^(-jw tau)|^2 dw``
  by scipy's adaptive quadrature, the oscillating cross term by QAWF (a
  Fourier integral over ``[0, inf)``), which checks the first.
"""

from __future__ import annotations

import mpmath
import numpy as np
import scipy.integrate
from reference_ride import HALF_CAR_4DOF_OUTPUTS, half_car_4dof

DIGITS = 30

HALF_CAR_2DOF_OUTPUTS = ("heave_velocity", "pitch_velocity", "front_deflection", "rear_deflection")


def half_car_2dof(p: dict, front: float, rear: float, number=mpmath.mpf):
    """A (rows), B and the output rows of the seed's half car (states x1..x4) under
    ``v_in1 = front v``, ``v_in2 = rear v`` (docs/model.md, Eq. 1-4)."""
    q = {k: number(v) for k, v in p.items()}
    m, inertia, lf, lr = q["m_s"], q["I_yy"], q["l_f"], q["l_r"]
    # F1 = k1 x3 + con1 (x1 - lf x2) - coff1 v1 ; F2 = k2 x4 + con2 (x1 + lr x2) - coff2 v2
    dF1 = [q["c_on1"], -lf * q["c_on1"], q["k_s1"], 0]
    dF2 = [q["c_on2"], lr * q["c_on2"], 0, q["k_s2"]]
    A = [[number(0)] * 4 for _ in range(4)]
    for j in range(4):
        A[0][j] = -(dF1[j] + dF2[j]) / m
        A[1][j] = (lf * dF1[j] - lr * dF2[j]) / inertia
    A[2][0], A[2][1], A[3][0], A[3][1] = 1, -lf, 1, lr
    f1, f2 = -q["c_off1"] * front, -q["c_off2"] * rear  # dF/dv
    B = [-(f1 + f2) / m, (lf * f1 - lr * f2) / inertia, -number(front), -number(rear)]
    unit = [[1 if i == j else 0 for j in range(4)] for i in range(4)]
    return A, B, [unit[k] for k in range(4)]


def _half_car_4dof(p: dict, front: float, rear: float, number=mpmath.mpf):
    # The tyre deflections take the road: dx7/dt = x5 - v_in1, dx8/dt = x6 - v_in2.
    A, _, rows = half_car_4dof(p, "heave", number)
    return A, [0, 0, 0, 0, 0, 0, -number(front), -number(rear)], rows


MODELS = {
    "half_car_2dof": (half_car_2dof, HALF_CAR_2DOF_OUTPUTS),
    "half_car_4dof": (_half_car_4dof, HALF_CAR_4DOF_OUTPUTS),
}


def axles(model: str, car: dict, number=mpmath.mpf):
    """(A, b_f, b_r, output rows) of ``model`` for ``car`` in ``number``."""
    matrices, _ = MODELS[model]
    A, b_f, rows = matrices(car, 1, 0, number)
    _, b_r, _ = matrices(car, 0, 1, number)
    return A, b_f, b_r, rows


def sylvester(A: mpmath.matrix, Q: mpmath.matrix) -> mpmath.matrix:
    """X with ``A X + X A^T + Q = 0``, as a linear system in the n^2 entries of X.

    The system's matrix depends on ``A`` only: mpmath keeps its LU factors on
    it, so the callers solve every right-hand side with one ``K``.
    """
    n = A.rows
    K = _operator(A)
    rhs = mpmath.matrix([-Q[i, j] for i in range(n) for j in range(n)])
    x = mpmath.lu_solve(K, rhs)
    return mpmath.matrix([[x[i * n + j] for j in range(n)] for i in range(n)])


_OPERATORS: dict[int, tuple[mpmath.matrix, mpmath.matrix]] = {}


def _operator(A: mpmath.matrix) -> mpmath.matrix:
    """``I (x) A + A (x) I`` (row-major vec), one object per ``A`` so its LU is reused."""
    key = id(A)
    if key not in _OPERATORS or _OPERATORS[key][0] is not A:
        n = A.rows
        K = mpmath.zeros(n * n, n * n)
        for i in range(n):
            for j in range(n):
                for k in range(n):
                    K[i * n + j, k * n + j] += A[i, k]  # (A X)_ij
                    K[i * n + j, i * n + k] += A[j, k]  # (X A^T)_ij
        _OPERATORS.clear()  # one A at a time: the callers loop over cars
        _OPERATORS[key] = (A, K)
    return _OPERATORS[key][1]


def mean_squares(model: str, car: dict, speeds, digits: int = DIGITS) -> np.ndarray:
    """Mean squares (S0 = 1) of every output of ``model`` under the road at each speed.

    Returns shape (outputs, speeds).  ``tau = (l_f + l_r) / speed``.
    """
    with mpmath.workdps(digits):
        A, b_f, b_r, rows = axles(model, car)
        A = mpmath.matrix(A)
        n = A.rows

        def outer(u, v) -> mpmath.matrix:
            return mpmath.matrix([[u[i] * v[j] for j in range(n)] for i in range(n)])

        both = sylvester(A, outer(b_f, b_f) + outer(b_r, b_r))
        cross = sylvester(A, outer(b_f, b_r))
        wheelbase = mpmath.mpf(car["l_f"]) + mpmath.mpf(car["l_r"])
        result = np.empty((len(rows), len(speeds)))
        for k, speed in enumerate(speeds):
            M = mpmath.expm(A * (wheelbase / mpmath.mpf(speed))) * cross
            total = both + M + M.T
            for y, c in enumerate(rows):
                terms = (c[i] * total[i, j] * c[j] for i in range(n) for j in range(n))
                quadratic = mpmath.fsum(terms)
                result[y, k] = float(2 * mpmath.pi * quadratic)
    return result


def quadrature(model: str, car: dict, speed: float, output: int) -> float:
    """``integral |H_f(jw) + H_r(jw) e^(-jw tau)|^2 dw`` (S0 = 1) by scipy.integrate.quad.

    ``2 integral_0^inf (|H_f|^2 + |H_r|^2) dw`` adaptively, plus the cross term
    ``4 integral_0^inf Re(H_f conj(H_r) e^(jw tau)) dw``, whose cosine and
    sine parts go to QUADPACK's QAWF (``weight="cos"``/``"sin"``, infinite range).
    """
    A, b_f, b_r, rows = axles(model, car, float)
    A, b_f, b_r = np.array(A, dtype=float), np.array(b_f, dtype=float), np.array(b_r, dtype=float)
    c = np.array(rows[output], dtype=float)
    tau = (car["l_f"] + car["l_r"]) / speed
    identity = np.eye(len(A))

    def responses(w: float) -> tuple[complex, complex]:
        solved = np.linalg.solve(1j * w * identity - A, np.column_stack([b_f, b_r]))
        return c @ solved[:, 0], c @ solved[:, 1]

    def power(w: float) -> float:
        f, r = responses(w)
        return abs(f) ** 2 + abs(r) ** 2

    def cross(w: float, part: str) -> float:
        f, r = responses(w)
        g = f * np.conj(r)
        return g.real if part == "re" else g.imag

    # Re(g e^(jw tau)) = Re(g) cos(w tau) - Im(g) sin(w tau).  Finite pieces between
    # the poles' magnitudes (QAWO for the oscillating ones), then [top, inf) (QAWF).
    options = {"limit": 2000, "epsabs": 0.0, "epsrel": 1e-11}
    marks = np.unique(np.clip(np.abs(np.linalg.eigvals(A)), 1e-3, None))
    top = 100.0 * marks.max()
    pieces = list(zip(np.r_[0.0, marks], np.r_[marks, top], strict=True))
    total = scipy.integrate.quad(power, top, np.inf, **options)[0]
    for lo, hi in pieces:
        total += scipy.integrate.quad(power, lo, hi, **options)[0]
        for part, weight, sign in (("re", "cos", 2.0), ("im", "sin", -2.0)):
            value = scipy.integrate.quad(
                cross, lo, hi, args=(part,), weight=weight, wvar=tau, **options
            )[0]
            total += sign * value
    fourier = {"limlst": 200, "limit": 2000, "epsabs": 1e-15}
    for part, weight, sign in (("re", "cos", 2.0), ("im", "sin", -2.0)):
        # QAWF integrates from its lower limit: shift to [0, inf) in u = w - top.
        shifted = lambda u, part=part: cross(u + top, part)  # noqa: E731
        on_cos = scipy.integrate.quad(shifted, 0.0, np.inf, weight="cos", wvar=tau, **fourier)[0]
        on_sin = scipy.integrate.quad(shifted, 0.0, np.inf, weight="sin", wvar=tau, **fourier)[0]
        # cos(tau (u + top)) = cos(tau u) cos(tau top) - sin(tau u) sin(tau top), and
        # sin(tau (u + top)) = sin(tau u) cos(tau top) + cos(tau u) sin(tau top).
        ct, st = np.cos(tau * top), np.sin(tau * top)
        value = on_cos * ct - on_sin * st if weight == "cos" else on_sin * ct + on_cos * st
        total += sign * value
    return 2.0 * total


def random_speeds(rng: np.random.Generator, size: int) -> np.ndarray:
    """Speeds 1..60 m/s, log-uniform (the issue's range)."""
    return np.exp(rng.uniform(np.log(1.0), np.log(60.0), size))
