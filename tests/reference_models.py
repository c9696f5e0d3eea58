"""Independent numerical references, written by hand from docs/model.md.

Nothing here uses the derivation or the a/b coefficients: the state matrices
are typed in from the equations of motion, and the mean square is computed
by quadrature of |C (jwI - A)^-1 B|^2 or by a Lyapunov solve.
"""

from __future__ import annotations

import numpy as np
import scipy.integrate
import scipy.linalg

# Paper Table 2 (docs/model.md), typed in here rather than read from the model,
# so a wrong default in the declaration fails the tests.
TABLE2 = {
    "m_s": 730.0,
    "I_yy": 2460.0,
    "k_s1": 17500.0,
    "k_s2": 17500.0,
    "l_f": 1.011,
    "l_r": 1.803,
}

HALF_CAR_INPUT_PATTERNS = {"heave": (1.0, 1.0), "pitch": (1.0, -1.0)}


def half_car_matrices(p: dict, input_type: str) -> tuple[np.ndarray, np.ndarray]:
    """A (4x4) and B (4x1) of the half car, states (x1, x2, x3, x4)."""
    m, inertia = p["m_s"], p["I_yy"]
    k1, k2, lf, lr = p["k_s1"], p["k_s2"], p["l_f"], p["l_r"]
    con1, coff1, con2, coff2 = p["c_on1"], p["c_off1"], p["c_on2"], p["c_off2"]
    # F1 = k1 x3 + con1 (x1 - lf x2) - coff1 v1 ; F2 = k2 x4 + con2 (x1 + lr x2) - coff2 v2
    # dF/dx rows, dF/dv rows:
    dF1 = np.array([con1, -lf * con1, k1, 0.0])
    dF2 = np.array([con2, lr * con2, 0.0, k2])
    A = np.vstack(
        [
            -(dF1 + dF2) / m,
            (lf * dF1 - lr * dF2) / inertia,
            [1.0, -lf, 0.0, 0.0],
            [1.0, lr, 0.0, 0.0],
        ]
    )
    v1, v2 = HALF_CAR_INPUT_PATTERNS[input_type]
    # dF1/dv = -coff1 v1, dF2/dv = -coff2 v2; dx3/dt has -v1, dx4/dt has -v2.
    f1, f2 = -coff1 * v1, -coff2 * v2
    B = np.array([-(f1 + f2) / m, (lf * f1 - lr * f2) / inertia, -v1, -v2])
    return A, B[:, None]


def quarter_car_matrices(p: dict, input_type: str = "road") -> tuple[np.ndarray, np.ndarray]:
    """A (2x2) and B (2x1) of the quarter car, states (x1, x2)."""
    m, k, con, coff = p["m_s"], p["k_s"], p["c_on"], p["c_off"]
    A = np.array([[-con / m, -k / m], [1.0, 0.0]])
    B = np.array([[coff / m], [-1.0]])
    return A, B


MATRICES = {"half_car_2dof": half_car_matrices, "quarter_car_1dof": quarter_car_matrices}


def lyapunov_mean_squares(A: np.ndarray, B: np.ndarray, S0: float = 1.0) -> np.ndarray:
    """S0 * integral |H_i(jw)|^2 dw for every state i: 2 pi S0 diag(P), A P + P A' + B B' = 0."""
    P = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
    return 2.0 * np.pi * S0 * np.diag(P)


def quadrature_mean_square(A: np.ndarray, B: np.ndarray, state: int, S0: float = 1.0) -> float:
    """S0 * integral over the real line of |e_state' (jwI - A)^-1 B|^2, by scipy quad."""
    n = A.shape[0]
    eye = np.eye(n)

    def power(w: float) -> float:
        h = np.linalg.solve(1j * w * eye - A, B[:, 0])[state]
        return float(abs(h) ** 2)

    poles = np.linalg.eigvals(A)
    if np.max(poles.real) >= 0:
        return np.inf
    # Break the half line at every resonance so quad resolves sharp peaks.
    peaks = sorted({abs(p.imag) for p in poles if abs(p.imag) > 0})
    top = 4.0 * max(peaks + [np.max(np.abs(poles))])
    kwargs = dict(epsabs=0.0, epsrel=1e-13, limit=2000)
    body, _ = scipy.integrate.quad(power, 0.0, top, points=peaks or None, **kwargs)
    tail, _ = scipy.integrate.quad(power, top, np.inf, **kwargs)
    return 2.0 * S0 * (body + tail)  # |H|^2 is even in w


def random_half_cars(rng: np.random.Generator, size: int) -> dict[str, np.ndarray]:
    """Random cars around Table 2, damping ratios ~0.05-1.5, semi-active or passive."""
    m = 730.0 * rng.uniform(0.5, 2.0, size)
    inertia = 2460.0 * rng.uniform(0.5, 2.0, size)
    k1 = 17500.0 * rng.uniform(0.3, 3.0, size)
    k2 = 17500.0 * rng.uniform(0.3, 3.0, size)
    lf = 1.011 * rng.uniform(0.5, 2.0, size)
    lr = 1.803 * rng.uniform(0.5, 2.0, size)
    cars = {"m_s": m, "I_yy": inertia, "k_s1": k1, "k_s2": k2, "l_f": lf, "l_r": lr}
    for corner, k, share in (("1", k1, lr / (lf + lr)), ("2", k2, lf / (lf + lr))):
        c_s = 2.0 * rng.uniform(0.05, 1.5, size) * np.sqrt(k * m * share)
        ratio = np.where(rng.uniform(size=size) < 0.3, 1.0, rng.uniform(1.0, 20.0, size))
        cars[f"c_on{corner}"] = c_s * np.sqrt(ratio)
        cars[f"c_off{corner}"] = c_s / np.sqrt(ratio)
    return cars
