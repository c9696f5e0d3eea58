"""Exact discretisation of a linear system driven by white noise (Van Loan, 1978).

``dx/dt = A x + b w`` with ``w`` white of two-sided density ``S0`` per rad/s,
so ``E[w(t) w(s)] = 2 pi S0 delta(t - s)`` (paper Eq. 6 integrates over
angular frequency).  Sampled every ``dt`` it is exactly

    x_(k+1) = Phi x_k + e_k,   Phi = expm(A dt),   e_k ~ N(0, Q),
    Q = integral_0^dt expm(A s) b W b^T expm(A^T s) ds,   W = 2 pi S0,

with ``e_k`` independent between steps.  ``Q`` comes from one matrix
exponential of Van Loan's block matrix (C. F. Van Loan, "Computing integrals
involving the matrix exponential", IEEE Trans. Automat. Control 23 (1978)
395-404), not from an Euler step or a zero-order hold of the noise.  The
stationary covariance of the sampled chain equals the continuous one, the
solution of ``A P + P A^T + b W b^T = 0``, so the simulated mean squares have
exactly the closed form's expectation.  Needs scipy.
"""

from __future__ import annotations

import numpy as np
from scipy import linalg


def intensity(S0: float) -> float:
    """``W = 2 pi S0``: the white noise's intensity for a two-sided density ``S0`` per rad/s."""
    return 2.0 * np.pi * S0


def van_loan(A: np.ndarray, b: np.ndarray, W: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """``(Phi, Q)`` of one step ``dt`` [s] of ``dx/dt = A x + b w``, ``w`` of intensity ``W``.

    ``expm([[-A, b W b^T], [0, A^T]] dt) = [[., F12], [0, F22]]`` gives
    ``Phi = F22^T`` and ``Q = Phi F12`` (Van Loan 1978, Theorem 1).
    """
    n = A.shape[0]
    b = b.reshape(n, 1)
    block = np.zeros((2 * n, 2 * n))
    block[:n, :n] = -A
    block[:n, n:] = W * (b @ b.T)
    block[n:, n:] = A.T
    F = linalg.expm(block * dt)
    Phi = F[n:, n:].T
    Q = Phi @ F[:n, n:]
    return Phi, 0.5 * (Q + Q.T)


def covariance_factor(Q: np.ndarray) -> np.ndarray:
    """``L`` with ``L L^T = Q`` for a symmetric positive semi-definite ``Q``.

    ``Q`` of one short step is nearly singular (its eigenvalues scale like
    ``dt, dt^3, dt^5, ...``) and exactly singular where the noise does not
    reach every state, so a Cholesky factorisation can fail; the symmetric
    eigen-decomposition cannot.  Eigenvalues below rounding level (negative
    ones included) are dropped, so ``L`` has as many columns as ``Q`` has
    numerical rank and the simulator draws that many normals per step.
    """
    values, vectors = np.linalg.eigh(Q)
    top = max(float(values.max(initial=0.0)), 0.0)
    keep = values > top * Q.shape[0] * np.finfo(float).eps
    return vectors[:, keep] * np.sqrt(values[keep])


def stationary_covariance(A: np.ndarray, b: np.ndarray, W: float) -> np.ndarray:
    """The solution ``P`` of ``A P + P A^T + b W b^T = 0`` (``A`` Hurwitz): ``Cov(x)``."""
    n = A.shape[0]
    b = b.reshape(n, 1)
    P = linalg.solve_continuous_lyapunov(A, -W * (b @ b.T))
    return 0.5 * (P + P.T)


def is_hurwitz(A: np.ndarray) -> bool:
    """True where every eigenvalue of ``A`` has a negative real part."""
    return bool(np.all(np.linalg.eigvals(A).real < 0.0))


def slowest_time_constant(A: np.ndarray) -> float:
    """``1 / min |Re(lambda)|`` over the eigenvalues of a Hurwitz ``A`` [s]."""
    return float(1.0 / np.min(-np.linalg.eigvals(A).real))
