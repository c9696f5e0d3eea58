"""|H(jw)| of a model's transfer functions, from the compiled a and b coefficients.

``|H(jw)|^2 = (a_1 w^(2n-2) + ... + a_n) / |D(jw)|^2`` with
``D(s) = s^n + b_1 s^(n-1) + ... + b_n`` (paper Eq. 7), so the magnitude needs
nothing but the coefficients the kernels compute.
"""

from __future__ import annotations

import numpy as np

from halfcar.catalogue import Model
from halfcar.evaluate import ArrayLike, coefficients


def magnitude(
    model: str | Model, input: str, output: str, omega: ArrayLike, **params: ArrayLike
) -> np.ndarray:
    """``|H(jw)|`` of one (input type, output) pair.

    Parameters
    ----------
    model, input, output
        As for :func:`halfcar.coefficients`.
    omega : array_like
        Angular frequency [rad/s]; broadcasts with the parameters.
    **params
        The model's parameters.

    Returns
    -------
    numpy.ndarray
        ``|H(jw)|`` over the broadcast of ``omega`` and the parameters, in the
        output's unit per m/s of input velocity (dimensionless for a velocity
        output; s for a deflection; rad/m for pitch velocity).
    """
    a, b = coefficients(model, input, output, **params)
    w = np.asarray(omega, dtype=np.float64)[..., None]
    n = a.shape[-1]
    numerator = np.sum(a * w ** (2 * np.arange(n - 1, -1, -1)), axis=-1)
    s = 1j * w[..., 0]
    denominator = np.ones(np.broadcast_shapes(s.shape, b.shape[:-1]), dtype=complex)
    for k in range(n):  # Horner's rule for D(jw)
        denominator = denominator * s + b[..., k]
    return np.sqrt(np.maximum(numerator, 0.0)) / np.abs(denominator)
