"""A weighting's fixed poles and the residues of ``W(s) W(-s)`` there, as C literals.

Both routes that take a weighted output by residues need them: the road
kernel's wheelbase cross term (:mod:`derive.road_context`) and the mean-square
kernels' weighted groups (:mod:`derive.kernel_context`, ``csrc/residues.h``).
The numbers come at :data:`DIGITS` digits from the weighting's exact
polynomials (:mod:`derive.weightings`) and are rounded once to doubles.
"""

from __future__ import annotations

import mpmath
import sympy as sp

from derive.weightings import Weighting

DIGITS = 50
# A filter pole's damping below which the road kernel's e^(p tau) could not be
# taken as 0 where its sine argument leaves the reduced range (elementary.h).
_LEAST_POLE_DAMPING = 1e-3


def hex_literal(value) -> str:
    """The exact C99 hexadecimal literal of the double nearest ``value`` (mpmath or SymPy)."""
    return float(mpmath.mpf(value) if not isinstance(value, sp.Basic) else sp.N(value, 40)).hex()


def _residues(weighting: Weighting) -> list[tuple[mpmath.mpc, mpmath.mpc]]:
    """``(p_k, rho_k)`` for the poles in the upper half plane, ``rho_k = Res_(p_k) W(s) W(-s)
    = W_num(p_k) / W_den'(p_k) * W(-p_k)``, at :data:`DIGITS` digits.

    Every pole of the ISO 2631-1 weightings is complex and simple: a real one is
    refused (it would need a different sum), and so is one near the axis.
    """
    numerator, denominator = weighting.polynomials()
    num = [mpmath.mpf(sp.N(c, DIGITS + 10)) for c in numerator]
    den = [mpmath.mpf(sp.N(c, DIGITS + 10)) for c in denominator]
    roots = mpmath.polyroots(list(reversed(den)), maxsteps=200, extraprec=200)

    def value(coefs, s):
        return mpmath.polyval(list(reversed(coefs)), s)

    slope = [j * den[j] for j in range(1, len(den))]
    residues = []
    for p in sorted(roots, key=lambda r: (float(abs(r)), float(mpmath.im(r)))):
        if abs(mpmath.im(p)) < mpmath.mpf(10) ** -30:
            raise ValueError(f"{weighting.name} has a real pole {p}: not supported")
        if mpmath.im(p) < 0:
            continue
        if not (mpmath.re(p) < -_LEAST_POLE_DAMPING * abs(p)):
            raise ValueError(f"{weighting.name} has a pole {p} too close to the axis")
        residues.append((p, value(num, p) / value(slope, p) * value(num, -p) / value(den, -p)))
    return residues


def _pole_constants(residues, order: int) -> list[dict]:
    """The poles in the upper half plane, with ``rho_k`` and ``p_k^j`` (j <= order), as
    hexadecimal literals (``re``, ``im``, ``rho_re``, ``rho_im``, ``powers``)."""
    return [
        {
            "re": hex_literal(mpmath.re(p)),
            "im": hex_literal(mpmath.im(p)),
            "rho_re": hex_literal(mpmath.re(rho)),
            "rho_im": hex_literal(mpmath.im(rho)),
            "powers": [
                (hex_literal(mpmath.re(p**j)), hex_literal(mpmath.im(p**j)))
                for j in range(order + 1)
            ],
        }
        for p, rho in residues
    ]


def residue_constants(weighting: Weighting, order: int) -> dict:
    """What the residue route (``csrc/residues.h``) needs of a weighting for a model of
    ``order``: its name and C tag, its own order, the poles (:func:`_pole_constants`),
    their powers flat (``p_k^j`` at ``[k (order + 1) + j]``, as ``hc_split_pole_weights``
    reads them) and ``sum_k rho_k`` over every pole (each conjugate pair gives
    ``2 Re rho_k``): ``integral |W(jw)|^2 dw / (2 pi)``, what a feed-through contributes."""
    with mpmath.workdps(DIGITS):
        residues = _residues(weighting)
        poles = _pole_constants(residues, order)
        total = hex_literal(mpmath.fsum(2 * mpmath.re(rho) for _, rho in residues))
    return {
        "name": weighting.name,
        "tag": weighting.name.lower(),
        "weighting_order": weighting.order,
        "poles": poles,
        "power_re": [z[0] for p in poles for z in p["powers"]],
        "power_im": [z[1] for p in poles for z in p["powers"]],
        "residue_sum": total,
    }
