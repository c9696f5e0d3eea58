"""ISO 2631-1 weighted outputs in the time domain: each weighting's states beside the car's.

A weighted output is its raw response ``y = c x + d u`` through ``W(s)``.
The simulator carries ``W`` as a cascade of its second-order sections
(:attr:`halfcar.comfort.Weighting.sections`, each in controllable canonical
form), never as the product polynomial, whose coefficients span some 20
orders of magnitude.  Every weighted output gets its own filter states,
driven by the car's states and input; the car's own rows are unchanged, so
the switching dampers' rows just gain zeros.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from halfcar.catalogue import Model
from halfcar.comfort import weighting


def _section(numerator, denominator) -> tuple[np.ndarray, ...]:
    """``(F, G, H, J)`` of ``(n0 + n1 s + n2 s^2) / (a0 + a1 s + s^2)``."""
    n0, n1, n2 = numerator
    a0, a1, _ = denominator
    F = np.array([[0.0, 1.0], [-a0, -a1]])
    G = np.array([[0.0], [1.0]])
    H = np.array([[n0 - n2 * a0, n1 - n2 * a1]])
    return F, G, H, np.array([[n2]])


@cache
def cascade(name: str) -> tuple[np.ndarray, ...]:
    """``(F, G, H, J)`` of the weighting ``name``: its sections in series.

    Kept once per weighting (the gradient's every evaluation takes it), so read-only.
    """
    F, G, H, J = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1))
    for numerator, denominator in weighting(name).sections:
        F2, G2, H2, J2 = _section(numerator, denominator)
        k, m = F.shape[0], F2.shape[0]
        top = np.hstack([F, np.zeros((k, m))])
        bottom = np.hstack([G2 @ H, F2])
        F, G = np.vstack([top, bottom]), np.vstack([G, G2 @ J])
        H, J = np.hstack([J2 @ H, H2]), J2 @ J
    for array in (F, G, H, J):
        array.flags.writeable = False
    return F, G, H, J


def weighted_names(m: Model) -> list[str]:
    """The model's weighted outputs, in its order."""
    return [y.name for y in m.outputs if y.weighting is not None]


def augment(
    m: Model,
    A: np.ndarray,
    b: np.ndarray,
    matrices: dict[str, np.ndarray],
    weights: np.ndarray,
    names: list[str],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The car with the filter states of the weighted outputs ``names`` appended.

    Parameters
    ----------
    A, b
        The car's state matrix and input column (``B`` times the input's pattern).
    matrices
        :func:`halfcar.state_space.state_space` at the point: ``output_C`` and
        ``output_D`` give each output's raw response.
    weights
        The input's pattern over the physical inputs (``d`` of a raw response
        is ``output_D @ weights``).
    names
        The weighted outputs to carry (none: the car as it is).

    Returns
    -------
    A, b, rows
        The augmented state matrix and input column, and the weighted
        outputs' rows over the augmented states (each strictly proper).
    """
    n = A.shape[0]
    blocks, columns, couplings, rows = [], [], [], []
    size = n
    for name in names:
        j = m.output_names.index(name)
        c, d = matrices["output_C"][j], float(matrices["output_D"][j] @ weights)
        F, G, H, J = cascade(m.outputs[j].weighting)
        if abs(J[0, 0]) > 0:  # pragma: no cover - every weighting is strictly proper
            raise ValueError(f"the weighting of {name} has feed-through")
        blocks.append(F)
        couplings.append(G @ c[None, :])
        columns.append(G[:, 0] * d)
        rows.append((size, H[0]))
        size += F.shape[0]
    big = np.zeros((size, size))
    big[:n, :n] = A
    column = np.zeros(size)
    column[:n] = b
    offset = n
    for F, coupling, extra in zip(blocks, couplings, columns, strict=True):
        k = F.shape[0]
        big[offset : offset + k, offset : offset + k] = F
        big[offset : offset + k, :n] = coupling
        column[offset : offset + k] = extra
        offset += k
    out = np.zeros((len(rows), size))
    for i, (start, H) in enumerate(rows):
        out[i, start : start + H.size] = H
    return big, column, out
