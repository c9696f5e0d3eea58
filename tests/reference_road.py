"""References for the road input (the wheelbase delay), written from docs/model.md.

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

DIGITS = 24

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


def sylvester(P: mpmath.matrix, Q: mpmath.matrix, R: mpmath.matrix | None = None) -> mpmath.matrix:
    """X with ``P X + X R^T + Q = 0`` (``R = P`` by default), as a linear system in
    the entries of X.

    The system's matrix depends on ``P`` and ``R`` only: its LU factors are
    kept (:func:`_operator`), so each further right-hand side is two triangular solves.
    """
    R = P if R is None else R
    p, r = P.rows, R.rows
    factors, pivots = _operator(P, R)
    rhs = mpmath.matrix([-Q[i, j] for i in range(p) for j in range(r)])
    x = mpmath.mp.U_solve(factors, mpmath.mp.L_solve(factors, rhs, pivots))
    return mpmath.matrix([[x[i * r + j] for j in range(r)] for i in range(p)])


_OPERATORS: dict[tuple, tuple[mpmath.matrix, list]] = {}


def _operator(P: mpmath.matrix, R: mpmath.matrix) -> tuple[mpmath.matrix, list]:
    """The LU factors (mpmath's, with its pivots) of ``I (x) P + R (x) I`` on row-major X,
    kept by the values of ``P`` and ``R``: a car's ``A`` serves every output, a
    filter's every car."""
    key = (mpmath.mp.prec, _key(P), _key(R))
    if key not in _OPERATORS:
        p, r = P.rows, R.rows
        K = mpmath.zeros(p * r, p * r)
        for i in range(p):
            for j in range(r):
                for k in range(p):
                    K[i * r + j, k * r + j] += P[i, k]  # (P X)_ij
                for k in range(r):
                    K[i * r + j, i * r + k] += R[j, k]  # (X R^T)_ij
        if len(_OPERATORS) >= 32:  # the callers loop over cars
            _OPERATORS.pop(next(iter(_OPERATORS)))
        _OPERATORS[key] = mpmath.mp.LU_decomp(K, overwrite=True, use_cache=False)
    return _OPERATORS[key]


def _key(M: mpmath.matrix) -> tuple:
    return (M.rows, M.cols, *(M[i, j] for i in range(M.rows) for j in range(M.cols)))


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


def quadrature(
    model: str, car: dict, speed: float, output: int | str, weighting: str | None = None
) -> float:
    """``integral |W|^2 |H_f(jw) + H_r(jw) e^(-jw tau)|^2 dw`` (S0 = 1) by scipy.integrate.quad.

    ``output`` is the index of a raw output of :data:`MODELS`, or with
    ``weighting`` the name of the acceleration it weights (its row of ``A``
    and its feed-through ``D``, as :func:`weighted_mean_squares`); ``W`` is
    the product of the weighting's sections typed in from the standard
    (``reference_weighted.filter_sections``), 1 without a weighting.
    ``2 integral_0^inf (|H_f|^2 + |H_r|^2) dw`` adaptively, plus the cross term
    ``4 integral_0^inf Re(H_f conj(H_r) e^(jw tau)) dw``, whose cosine and
    sine parts go to QUADPACK's QAWO on the pieces and QAWF on the tail.
    """
    A, b_f, b_r, rows = axles(model, car, float)
    A, b_f, b_r = np.array(A, dtype=float), np.array(b_f, dtype=float), np.array(b_r, dtype=float)
    tau = (car["l_f"] + car["l_r"]) / speed
    identity = np.eye(len(A))
    feed = (0.0, 0.0)
    gain = lambda w: 1.0  # noqa: E731
    if weighting is None:
        c = np.array(rows[output], dtype=float)
    else:
        row = {"heave_acceleration": 0, "pitch_acceleration": 1}[output]
        c, feed = A[row], (b_f[row], b_r[row])
        gain = _weighting_gain(weighting)

    def responses(w: float) -> tuple[complex, complex]:
        solved = np.linalg.solve(1j * w * identity - A, np.column_stack([b_f, b_r]))
        weight = gain(w)
        return weight * (c @ solved[:, 0] + feed[0]), weight * (c @ solved[:, 1] + feed[1])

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
    poles = np.abs(np.linalg.eigvals(A))
    if weighting is not None:  # and the weighting's corners (up to 100 Hz)
        poles = np.concatenate([poles, 2 * np.pi * np.array([0.08, 0.4, 1.0, 2.37, 12.5, 100.0])])
    marks = np.unique(np.clip(poles, 1e-3, None))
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


def _weighting_gain(weighting: str):
    """w -> W(jw) of ISO 2631-1 ``weighting``, its sections typed in (reference_weighted)."""
    from reference_weighted import filter_sections

    sections = [
        (
            np.array(A.tolist(), dtype=float),
            np.array(B.tolist(), dtype=float).ravel(),
            np.array(C.tolist(), dtype=float).ravel(),
            float(D),
        )
        for A, B, C, D in filter_sections(weighting)
    ]

    def gain(w: float) -> complex:
        total = 1.0 + 0j
        for A, B, C, D in sections:
            total *= C @ np.linalg.solve(1j * w * np.eye(2) - A, B) + D
        return total

    return gain


def random_speeds(rng: np.random.Generator, size: int) -> np.ndarray:
    """Speeds 1..60 m/s, log-uniform (the issue's range)."""
    return np.exp(rng.uniform(np.log(1.0), np.log(60.0), size))


def _outer(u, v) -> mpmath.matrix:
    return mpmath.matrix([[u[i] * v[j] for j in range(len(v))] for i in range(len(u))])


def _block(X, rows: slice, columns: slice) -> mpmath.matrix:
    return X[rows, columns]


def _block_sylvester(A, G, F, Q) -> mpmath.matrix:
    """X with ``Z X + X Z^T + Q = 0`` for ``Z = [[A, 0], [G, F]]``, by blocks.

    Four Sylvester equations of sizes n^2, n m (twice, one operator) and m^2
    instead of one of (n + m)^2: (1,1) ``A X11 + X11 A^T = -Q11``; (2,1)
    ``F X21 + X21 A^T = -(G X11 + Q21)``; (1,2), transposed, ``F X12^T + X12^T
    A^T = -(G X11^T + Q12^T)``; (2,2) ``F X22 + X22 F^T = -(G X12 + X21 G^T + Q22)``.
    """
    n, m = A.rows, F.rows
    top, low = slice(0, n), slice(n, n + m)
    X11 = sylvester(A, Q[top, top])
    X21 = sylvester(F, G * X11 + Q[low, top], A)
    X12 = sylvester(F, G * X11.T + Q[top, low].T, A).T
    X22 = sylvester(F, G * X12 + X21 * G.T + Q[low, low])
    X = mpmath.zeros(n + m, n + m)
    for i in range(n + m):
        for j in range(n + m):
            if i < n and j < n:
                X[i, j] = X11[i, j]
            elif i >= n and j < n:
                X[i, j] = X21[i - n, j]
            elif i < n:
                X[i, j] = X12[i, j - n]
            else:
                X[i, j] = X22[i - n, j - n]
    return X


def weighted_mean_squares(
    model: str, car: dict, speeds, output: str, weighting: str, digits: int = DIGITS
) -> np.ndarray:
    """Mean squares (S0 = 1) of ``output`` weighted by ISO 2631-1 ``weighting`` under the road.

    The vehicle with the output's feed-through (``reference_weighted.vehicle``
    typed in) in series with the weighting's cascade of sections
    (``reference_weighted.filter_sections``), once per axle: the two share
    ``Z = [[A, 0], [G, F]]`` and the output row, and differ in their input
    columns; then the road's formula on ``Z``.  Shape (speeds,).
    """
    from reference_weighted import filter_sections, series, vehicle

    raw = output[: -len(weighting) - 1]  # heave_acceleration_wk -> heave_acceleration
    with mpmath.workdps(digits):
        sections = filter_sections(weighting)
        A, B_front, C, D_front = _axle_vehicle(model, car, raw, 1, 0, vehicle)
        _, B_rear, _, D_rear = _axle_vehicle(model, car, raw, 0, 1, vehicle)
        Z, b_f, c = series(A, B_front, C, D_front, sections)
        _, b_r, _ = series(A, B_rear, C, D_rear, sections)
        n, size = A.rows, Z.rows
        G, F = Z[n:size, 0:n], Z[n:size, n:size]
        both = _block_sylvester(A, G, F, _outer(b_f, b_f) + _outer(b_r, b_r))
        cross = _block_sylvester(A, G, F, _outer(b_f, b_r))
        wheelbase = mpmath.mpf(car["l_f"]) + mpmath.mpf(car["l_r"])
        result = np.empty(len(speeds))
        for k, speed in enumerate(speeds):
            M = mpmath.expm(Z * (wheelbase / mpmath.mpf(speed))) * cross
            total = both + M + M.T
            terms = (c[0, i] * total[i, j] * c[0, j] for i in range(size) for j in range(size))
            result[k] = float(2 * mpmath.pi * mpmath.fsum(terms))
    return result


def _axle_vehicle(model: str, car: dict, raw: str, front: int, rear: int, vehicle):
    """(A, B, C, D) of the raw output ``raw`` with the input on one axle (``front``, ``rear``)."""
    if model == "half_car_2dof":
        A, B, rows = half_car_2dof(car, front, rear)
        A, B = mpmath.matrix(A), mpmath.matrix(B)
        row = {"heave_acceleration": 0, "pitch_acceleration": 1}[raw]
        return A, B, A[row : row + 1, :], B[row]
    A, B, rows = _half_car_4dof(car, front, rear)
    A = mpmath.matrix(A)
    C = mpmath.matrix([rows[HALF_CAR_4DOF_OUTPUTS.index(raw)]])
    return A, mpmath.matrix(B), C, 0
