"""50-digit references for the ISO 2631-1 weighted outputs, by the state-space route.

Nothing here uses the derivation or the weightings' polynomials.  The vehicle's
state space is the one typed in from the equations of motion
(:mod:`reference_exact`, :mod:`reference_ride`), with the feed-through ``D``
of the seed's accelerations written out; the filter is typed in from the
standard's formulas (docs/model.md) as a cascade of second-order sections in
controllable canonical form, each factor with its own state space; the two in
series give ``dx/dt = A x + B v``, ``a_w = c x``.  The mean square
``2 pi S0 c P c^T`` comes from the Lyapunov equation ``A P + P A^T + B B^T = 0``
solved at 50 digits by blocks: the vehicle's block, then the filter's
coupling to it (a Sylvester equation), then the filter's own block, which is
exact and needs n^2 + n m + m^2 unknowns rather than (n + m)^2.

Only the table of corner frequencies and quality factors is shared with the
code under test, and it is checked against the standard's printed values.
"""

from __future__ import annotations

import mpmath
import reference_ride
from reference_exact import _mp_matrices

from derive.weightings import WEIGHTINGS

DIGITS = 50

# Each model's weighted outputs, as the issue names them: (output, the raw
# acceleration it weights, weighting).
_HALF_CAR = [
    ("heave_acceleration_wk", "heave_acceleration", "Wk"),
    ("heave_acceleration_wf", "heave_acceleration", "Wf"),
    ("pitch_acceleration_we", "pitch_acceleration", "We"),
]
WEIGHTED_OUTPUTS = {
    "half_car_2dof": _HALF_CAR,
    "half_car_4dof": _HALF_CAR,
    "quarter_car_2dof": [
        ("body_acceleration_wk", "body_acceleration", "Wk"),
        ("body_acceleration_wf", "body_acceleration", "Wf"),
    ],
    "quarter_car_1dof": [
        ("heave_acceleration_wk", "heave_acceleration", "Wk"),
        ("heave_acceleration_wf", "heave_acceleration", "Wf"),
    ],
}


def _section(numerator, denominator):
    """(A, B, C, D) of (n2 s^2 + n1 s + n0) / (s^2 + a1 s + a0), controllable canonical form."""
    n0, n1, n2 = numerator
    a0, a1 = denominator
    A = mpmath.matrix([[0, 1], [-a0, -a1]])
    B = mpmath.matrix([0, 1])
    C = mpmath.matrix([[n0 - n2 * a0, n1 - n2 * a1]])
    return A, B, C, n2


def filter_sections(name: str) -> list:
    """The weighting's factors Hh, Hl, Ht (and Hs) as second-order state spaces, in mpmath."""
    row = WEIGHTINGS[name]
    w = {k: 2 * mpmath.pi * mpmath.mpf(getattr(row, k)) for k in ("f1", "f2", "f4")}
    q4 = mpmath.mpf(row.Q4)
    root2 = mpmath.sqrt(2)
    w1, w2, w4 = w["f1"], w["f2"], w["f4"]
    sections = [
        _section((0, 0, 1), (w1**2, root2 * w1)),  # s^2 / (s^2 + sqrt2 w1 s + w1^2)
        _section((w2**2, 0, 0), (w2**2, root2 * w2)),
    ]
    # (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2), times w4^2 over w4^2
    if row.f3 is None:
        transition = (w4**2, 0, 0)
    else:
        w3 = 2 * mpmath.pi * mpmath.mpf(row.f3)
        transition = (w4**2, w4**2 / w3, 0)
    sections.append(_section(transition, (w4**2, w4 / q4)))
    if row.f5 is not None:
        w5 = 2 * mpmath.pi * mpmath.mpf(row.f5)
        w6 = 2 * mpmath.pi * mpmath.mpf(row.f6)
        q5, q6 = mpmath.mpf(row.Q5), mpmath.mpf(row.Q6)
        sections.append(_section((w5**2, w5 / q5, 1), (w6**2, w6 / q6)))
    return sections


def series(A, B, C, D, sections):
    """The vehicle ``(A, B, C, D)`` followed by each section in turn: ``(A, B, c)`` of the whole.

    The whole must have no feed-through (a strictly proper weighting).
    """
    for Af, Bf, Cf, Df in sections:
        n, m = A.rows, Af.rows
        big = mpmath.zeros(n + m, n + m)
        for i in range(n):
            for j in range(n):
                big[i, j] = A[i, j]
        for i in range(m):
            for j in range(n):
                big[n + i, j] = Bf[i] * C[0, j]
            for j in range(m):
                big[n + i, n + j] = Af[i, j]
        column = mpmath.matrix([*(B[i] for i in range(n)), *(Bf[i] * D for i in range(m))])
        row = mpmath.matrix([[*(Df * C[0, j] for j in range(n)), *(Cf[0, j] for j in range(m))]])
        A, B, C, D = big, column, row, Df * D
    if D != 0:
        raise ValueError("the weighted output has feed-through")
    return A, B, C


def _sylvester(F, A, rhs):
    """X (m x n) with F X + X A^T = rhs, by its m n unknowns."""
    m, n = F.rows, A.rows
    K = mpmath.zeros(m * n, m * n)
    for i in range(m):
        for j in range(n):
            row = i * n + j
            for k in range(m):
                K[row, k * n + j] += F[i, k]
            for k in range(n):
                K[row, i * n + k] += A[j, k]
    x = mpmath.lu_solve(K, mpmath.matrix([rhs[i, j] for i in range(m) for j in range(n)]))
    X = mpmath.matrix(m, n)
    for i in range(m):
        for j in range(n):
            X[i, j] = x[i * n + j]
    return X


def block_lyapunov(A, B, n: int):
    """The lower-right block of P, ``A P + P A^T + B B^T = 0``, for ``A`` block lower
    triangular with an ``n x n`` upper-left block (the vehicle) and the rest the filter."""
    size = A.rows
    m = size - n
    A11 = A[0:n, 0:n]
    G = A[n:size, 0:n]
    F = A[n:size, n:size]
    B1 = mpmath.matrix([B[i] for i in range(n)])
    B2 = mpmath.matrix([B[n + i] for i in range(m)])
    P11 = reference_ride.lyapunov(A11, [B1[i] for i in range(n)])
    # (2,1): F P21 + P21 A11^T = -(G P11 + B2 B1^T)
    P21 = _sylvester(F, A11, -(G * P11 + B2 * B1.T))
    # (2,2): F P22 + P22 F^T = -(G P21^T + P21 G^T + B2 B2^T), symmetric
    rhs = G * P21.T + P21 * G.T + B2 * B2.T
    return reference_ride.lyapunov(F, None, rhs=rhs)


def vehicle(model: str, car: dict, input_type: str, output: str):
    """``(A, B, C, D)`` of one acceleration output of ``model``, typed in, in mpmath."""
    if model == "half_car_2dof":
        A, B = _mp_matrices(car, input_type)
        row = {"heave_acceleration": 0, "pitch_acceleration": 1}[output]
        return A, mpmath.matrix(B), A[row : row + 1, :], B[row]
    if model == "quarter_car_1dof":
        m, k = mpmath.mpf(car["m_s"]), mpmath.mpf(car["k_s"])
        con, coff = mpmath.mpf(car["c_on"]), mpmath.mpf(car["c_off"])
        A = mpmath.matrix([[-con / m, -k / m], [1, 0]])
        B = mpmath.matrix([coff / m, -1])
        return A, B, A[0:1, :], B[0]
    matrices, _ = reference_ride.MODELS[model]
    A, B, rows = matrices(car, input_type)
    names = {
        "half_car_4dof": reference_ride.HALF_CAR_4DOF_OUTPUTS,
        "quarter_car_2dof": reference_ride.QUARTER_CAR_2DOF_OUTPUTS,
        "quarter_car_3dof": reference_ride.QUARTER_CAR_3DOF_OUTPUTS,
    }[model]
    return mpmath.matrix(A), mpmath.matrix(B), mpmath.matrix([rows[names.index(output)]]), 0


def weighted_mean_square(
    model: str, car: dict, input_type: str, output: str, weighting: str, digits: int = DIGITS
) -> mpmath.mpf:
    """``integral |W(jw) H(jw)|^2 dw`` (S0 = 1) of one weighted output, at ``digits`` digits."""
    with mpmath.workdps(digits):
        A, B, C, D = vehicle(model, car, input_type, output)
        n = A.rows
        A, B, c = series(A, B, C, D, filter_sections(weighting))
        P22 = block_lyapunov(A, B, n)
        if any(c[0, j] for j in range(n)):
            raise ValueError("the weighted output reads the vehicle's states directly")
        cz = c[0, n:]
        total = mpmath.fsum(
            cz[i] * P22[i, j] * cz[j] for i in range(P22.rows) for j in range(P22.rows)
        )
        return 2 * mpmath.pi * total
