"""50-digit references for the ride models on tyres, typed in from docs/model.md.

Nothing here uses the derivation: the state matrices of ``quarter_car_2dof``,
``quarter_car_3dof`` and ``half_car_4dof`` are written out by hand from the equations of motion,
each output is a row ``C`` of states (an acceleration is its state's row of
``A``, as neither model feeds the road through to the body), and the mean
square ``2 pi S0 C P C^T`` comes from the Lyapunov equation
``A P + P A^T + B B^T = 0`` solved by mpmath at 50 digits.
"""

from __future__ import annotations

import mpmath
import numpy as np

DIGITS = 50

# docs/model.md defaults, typed in.
QUARTER_CAR_2DOF = {"m_s": 467.73, "m_u": 40.0, "k_s": 17500.0, "k_t": 175000.0}
QUARTER_CAR_3DOF = {**QUARTER_CAR_2DOF, "m_p": 75.0, "k_p": 50000.0, "c_p": 1000.0}
HALF_CAR_4DOF = {
    "m_s": 730.0,
    "I_yy": 2460.0,
    "k_s1": 17500.0,
    "k_s2": 17500.0,
    "l_f": 1.011,
    "l_r": 1.803,
    "m_u1": 40.0,
    "m_u2": 40.0,
    "k_t1": 175000.0,
    "k_t2": 175000.0,
}
QUARTER_CAR_2DOF_OUTPUTS = (
    "body_velocity",
    "body_acceleration",
    "suspension_deflection",
    "tyre_load",
)
QUARTER_CAR_3DOF_OUTPUTS = (
    *QUARTER_CAR_2DOF_OUTPUTS,
    "seat_acceleration",
    "seat_deflection",
)
# The ISO 2631-1 weighted outputs each model adds after its raw ones (issue 11).
QUARTER_CAR_2DOF_WEIGHTED = ("body_acceleration_wk", "body_acceleration_wf")
HALF_CAR_WEIGHTED = ("heave_acceleration_wk", "heave_acceleration_wf", "pitch_acceleration_we")
HALF_CAR_4DOF_OUTPUTS = (
    "heave_velocity",
    "pitch_velocity",
    "heave_acceleration",
    "pitch_acceleration",
    "front_deflection",
    "rear_deflection",
    "front_tyre_load",
    "rear_tyre_load",
)
INPUT_PATTERNS = {"heave": (1, 1), "pitch": (1, -1), "road": (1,)}


def quarter_car_2dof(p: dict, input_type: str = "road", number=mpmath.mpf):
    """A (rows), B and the output rows C of the quarter car on a tyre (states x1..x4), in
    ``number`` (``mpmath.mpf`` for the references, ``float`` for a numpy solve)."""
    q = {k: number(v) for k, v in p.items()}
    ms, mu, ks, kt, con, coff = q["m_s"], q["m_u"], q["k_s"], q["k_t"], q["c_on"], q["c_off"]
    dF = [con, ks, -coff, 0]  # F = k_s x2 + c_on x1 - c_off x3
    A = [[number(0)] * 4 for _ in range(4)]
    for j in range(4):
        A[0][j] = -dF[j] / ms
        A[2][j] = dF[j] / mu
    A[2][3] -= kt / mu
    A[1][0], A[1][2] = 1, -1
    A[3][2] = 1
    B = [0, 0, 0, -1]
    rows = {
        "body_velocity": [1, 0, 0, 0],
        "body_acceleration": list(A[0]),
        "suspension_deflection": [0, 1, 0, 0],
        "tyre_load": [0, 0, 0, kt],
    }
    return A, B, [rows[name] for name in QUARTER_CAR_2DOF_OUTPUTS]


def half_car_4dof(p: dict, input_type: str, number=mpmath.mpf):
    """A (rows), B and the output rows C of the half car on tyres (states x1..x8), in ``number``."""
    q = {k: number(v) for k, v in p.items()}
    ms, inertia, lf, lr = q["m_s"], q["I_yy"], q["l_f"], q["l_r"]
    # F1 = k_s1 x3 + c_on1 (x1 - l_f x2) - c_off1 x5; F2 = k_s2 x4 + c_on2 (x1 + l_r x2) - c_off2 x6
    dF1 = [q["c_on1"], -lf * q["c_on1"], q["k_s1"], 0, -q["c_off1"], 0, 0, 0]
    dF2 = [q["c_on2"], lr * q["c_on2"], 0, q["k_s2"], 0, -q["c_off2"], 0, 0]
    A = [[number(0)] * 8 for _ in range(8)]
    for j in range(8):
        A[0][j] = -(dF1[j] + dF2[j]) / ms
        A[1][j] = (lf * dF1[j] - lr * dF2[j]) / inertia
        A[4][j] = dF1[j] / q["m_u1"]
        A[5][j] = dF2[j] / q["m_u2"]
    A[4][6] -= q["k_t1"] / q["m_u1"]
    A[5][7] -= q["k_t2"] / q["m_u2"]
    A[2][0], A[2][1], A[2][4] = 1, -lf, -1
    A[3][0], A[3][1], A[3][5] = 1, lr, -1
    A[6][4], A[7][5] = 1, 1
    v1, v2 = INPUT_PATTERNS[input_type]
    B = [0, 0, 0, 0, 0, 0, -v1, -v2]
    unit = [[1 if i == j else 0 for j in range(8)] for i in range(8)]
    rows = {
        "heave_velocity": unit[0],
        "pitch_velocity": unit[1],
        "heave_acceleration": list(A[0]),
        "pitch_acceleration": list(A[1]),
        "front_deflection": unit[2],
        "rear_deflection": unit[3],
        "front_tyre_load": [q["k_t1"] if j == 6 else 0 for j in range(8)],
        "rear_tyre_load": [q["k_t2"] if j == 7 else 0 for j in range(8)],
    }
    return A, B, [rows[name] for name in HALF_CAR_4DOF_OUTPUTS]


def quarter_car_3dof(p: dict, input_type: str = "road", number=mpmath.mpf):
    """A (rows), B and the output rows C of the quarter car with a seated occupant
    (states x1..x6, docs/model.md), in ``number``."""
    q = {k: number(v) for k, v in p.items()}
    ms, mu, mp, kt = q["m_s"], q["m_u"], q["m_p"], q["k_t"]
    dF = [q["c_on"], q["k_s"], -q["c_off"], 0, 0, 0]  # F = k_s x2 + c_on x1 - c_off x3
    dFp = [-q["c_p"], 0, 0, 0, q["c_p"], q["k_p"]]  # Fp = k_p x6 + c_p (x5 - x1)
    A = [[number(0)] * 6 for _ in range(6)]
    for j in range(6):
        A[0][j] = (-dF[j] + dFp[j]) / ms
        A[2][j] = dF[j] / mu
        A[4][j] = -dFp[j] / mp
    A[2][3] -= kt / mu
    A[1][0], A[1][2] = 1, -1
    A[3][2] = 1
    A[5][4], A[5][0] = 1, -1
    B = [0, 0, 0, -1, 0, 0]
    rows = {
        "body_velocity": [1, 0, 0, 0, 0, 0],
        "body_acceleration": list(A[0]),
        "suspension_deflection": [0, 1, 0, 0, 0, 0],
        "tyre_load": [0, 0, 0, kt, 0, 0],
        "seat_acceleration": list(A[4]),
        "seat_deflection": [0, 0, 0, 0, 0, 1],
    }
    return A, B, [rows[name] for name in QUARTER_CAR_3DOF_OUTPUTS]


MODELS = {
    "quarter_car_2dof": (quarter_car_2dof, ("road",)),
    "quarter_car_3dof": (quarter_car_3dof, ("road",)),
    "half_car_4dof": (half_car_4dof, ("heave", "pitch")),
}


def lyapunov(A, B, rhs=None) -> mpmath.matrix:
    """P with A P + P A^T + Q = 0, from its n(n+1)/2 unknowns P_ij, i <= j.

    ``Q = B B^T`` for a column ``B``, or the symmetric ``rhs`` where given.
    """
    n = A.rows
    index = {}
    for i in range(n):
        for j in range(i, n):
            index[(i, j)] = len(index)
    K = mpmath.zeros(len(index), len(index))
    constant = mpmath.matrix(len(index), 1)
    for (i, j), row in index.items():
        for k in range(n):
            # (A P)_ij = sum_k A_ik P_kj ; (P A^T)_ij = sum_k P_ik A_jk
            if A[i, k]:
                K[row, index[(min(k, j), max(k, j))]] += A[i, k]
            if A[j, k]:
                K[row, index[(min(i, k), max(i, k))]] += A[j, k]
        constant[row] = -(mpmath.mpf(B[i]) * B[j] if rhs is None else rhs[i, j])
    solution = mpmath.lu_solve(K, constant)
    P = mpmath.matrix(n, n)
    for (i, j), row in index.items():
        P[i, j] = P[j, i] = solution[row]
    return P


def mean_squares(model: str, car: dict, digits: int = DIGITS) -> np.ndarray:
    """Every (input type, output) mean square of ``car`` (S0 = 1): shape (inputs, outputs).

    +inf where ``A`` has an eigenvalue with real part >= 0 (checked in floats).
    """
    matrices, input_types = MODELS[model]
    with mpmath.workdps(digits):
        result = []
        for input_type in input_types:
            A, B, rows = matrices(car, input_type)
            A = mpmath.matrix(A)
            if max(np.linalg.eigvals(np.array(A.tolist(), dtype=float)).real) >= 0:
                result.append([np.inf] * len(rows))
                continue
            P = lyapunov(A, B)
            values = []
            for c in rows:
                quadratic = mpmath.fsum(
                    c[i] * P[i, j] * c[j] for i in range(A.rows) for j in range(A.rows)
                )
                values.append(float(2 * mpmath.pi * quadratic))
            result.append(values)
    return np.array(result)


def random_cars(model: str, rng: np.random.Generator, size: int) -> dict[str, np.ndarray]:
    """Random cars over the issue's wide domain, log-uniform: damping ratios 0.01..3,
    c_on/c_off 1..20, masses, inertia, springs, tyres and lengths 0.2x..5x the defaults.

    The damping ratio is per corner, on the corner's static share of the body
    mass (the seed's convention): ``c_s = 2 zeta sqrt(k_s m_i)``, then
    ``c_on = c_s sqrt(ratio)``, ``c_off = c_s / sqrt(ratio)``.
    """

    def spread(low: float, high: float) -> np.ndarray:
        return np.exp(rng.uniform(np.log(low), np.log(high), size))

    defaults = QUARTER_CAR_2DOF if model == "quarter_car_2dof" else HALF_CAR_4DOF
    cars = {name: value * spread(0.2, 5.0) for name, value in defaults.items()}
    if model == "quarter_car_2dof":
        corners = [("", cars["k_s"], cars["m_s"])]
    else:
        wheelbase = cars["l_f"] + cars["l_r"]
        corners = [
            ("1", cars["k_s1"], cars["m_s"] * cars["l_r"] / wheelbase),
            ("2", cars["k_s2"], cars["m_s"] * cars["l_f"] / wheelbase),
        ]
    for suffix, k, share in corners:
        c_s = 2.0 * spread(0.01, 3.0) * np.sqrt(k * share)
        ratio = spread(1.0, 20.0)
        cars[f"c_on{suffix}"] = c_s * np.sqrt(ratio)
        cars[f"c_off{suffix}"] = c_s / np.sqrt(ratio)
    return cars
