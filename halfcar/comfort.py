"""ISO 2631-1 ride comfort: the frequency weightings and the comfort reactions.

The weighted outputs of every model (``heave_acceleration_wk``,
``pitch_acceleration_we``, ...) give the frequency-weighted RMS acceleration
``a_w`` of ISO 2631-1 exactly, through :func:`halfcar.rms`.  This module
reads the weightings the kernels were built with from their manifest (the
one table is ``derive/weightings.py``) and turns an overall ``a_w`` into the
standard's words for it (Annex C).

>>> from halfcar.comfort import reaction
>>> reaction(0.2)
'not uncomfortable'
>>> reaction(0.55)
'a little uncomfortable to fairly uncomfortable'
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from halfcar.arguments import ArrayLike
from halfcar.compiled import MANIFEST

#: ISO 2631-1 Annex C: the likely reaction to an overall weighted RMS
#: acceleration ``a_w`` [m/s^2] of public transport.  The bands overlap in
#: the standard: ``(lowest, highest, words)``.  As the standard words them,
#: the first is "less than 0.315" and the last "greater than 2", and each
#: band between holds both its ends ("0.5 m/s^2 to 1 m/s^2"): 0.315 is "a
#: little uncomfortable" and 0.5 both that and "fairly uncomfortable".
BANDS: tuple[tuple[float, float, str], ...] = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)


def reaction(a_w: ArrayLike) -> str | np.ndarray:
    """The ISO 2631-1 comfort reaction (Annex C) to a weighted RMS acceleration.

    Parameters
    ----------
    a_w : float or array_like
        Overall frequency-weighted RMS acceleration [m/s^2]: the RMS of a
        ``*_wk`` output for vertical vibration.  +inf is "extremely
        uncomfortable" (reports print :func:`verdict`'s "no verdict" for an
        unstable car instead).

    Returns
    -------
    str or numpy.ndarray
        The band's words; where the standard's bands overlap, the lowest and
        highest band the value lies in, joined by "to" (0.55 m/s^2 is "a
        little uncomfortable to fairly uncomfortable").  An array of them
        (dtype object, the shape of ``a_w``) for an array.

    Raises
    ------
    ValueError
        Where a value is NaN, negative or not a number: no band holds it.
    """
    try:
        values = np.asarray(a_w, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"a_w must be non-negative numbers of m/s^2, got {a_w!r}") from None
    if np.any(np.isnan(values)) or np.any(values < 0):
        raise ValueError(f"a_w must be non-negative numbers of m/s^2, got {a_w!r}")
    if values.ndim:
        return np.vectorize(_words, otypes=[object])(values)
    return _words(float(values))


def verdict(a_w: float) -> str:
    """:func:`reaction`'s words for one ``a_w`` [m/s^2] as a report prints them:
    "no verdict (+inf: not stable)" for +inf (an unstable car, not an
    uncomfortable one) and "no verdict (NaN)" for NaN."""
    if math.isnan(a_w):
        return "no verdict (NaN)"
    return "no verdict (+inf: not stable)" if math.isinf(a_w) else reaction(a_w)


def _words(value: float) -> str:
    words = [name for k, (low, high, name) in enumerate(BANDS) if _inside(value, k, low, high)]
    return words[0] if len(words) == 1 else f"{words[0]} to {words[-1]}"


def _inside(value: float, band: int, low: float, high: float) -> bool:
    """Annex C's wording: "less than" the first band's top, "greater than"
    the last band's bottom (+inf included), both ends of every band between."""
    if band == 0:
        return value < high
    if band == len(BANDS) - 1:
        return value > low
    return low <= value <= high


@dataclass(frozen=True)
class Weighting:
    """One ISO 2631-1 frequency weighting, as the kernels apply it.

    Attributes
    ----------
    name
        ``Wk``, ``Wd``, ``We`` or ``Wf``.
    use
        What the standard applies it to.
    table
        Its corner frequencies [Hz] and quality factors (``f1``..``Q6``;
        ``None`` where the standard gives none, ``f3`` of Wf infinite).
    numerator, denominator
        Coefficients of ``s^0, s^1, ...`` of ``W(s)`` [s in rad/s], the
        denominator monic.
    sections
        Each factor of ``W(s)`` (band limits, transition, step) as
        ``(numerator, denominator)`` coefficients of ``s^0, s^1, s^2``, the
        denominator monic: the cascade the simulator realises ``W`` by.
    """

    name: str
    use: str
    table: dict
    numerator: tuple[float, ...]
    denominator: tuple[float, ...]
    sections: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...] = ()

    def response(self, frequency: np.typing.ArrayLike) -> np.ndarray:
        """``W(j 2 pi f)`` (complex, dimensionless) at ``frequency`` [Hz], elementwise."""
        s = 2j * np.pi * np.asarray(frequency, dtype=np.float64)
        num = np.polynomial.polynomial.polyval(s, self.numerator)
        den = np.polynomial.polynomial.polyval(s, self.denominator)
        return num / den

    def magnitude(self, frequency: np.typing.ArrayLike) -> np.ndarray:
        """``|W(j 2 pi f)|`` (dimensionless) at ``frequency`` [Hz], elementwise."""
        return np.abs(self.response(frequency))


WEIGHTINGS: dict[str, Weighting] = {
    name: Weighting(
        name=name,
        use=entry["use"],
        table=dict(entry["table"]),
        numerator=tuple(entry["numerator"]),
        denominator=tuple(entry["denominator"]),
        sections=tuple((tuple(q["numerator"]), tuple(q["denominator"])) for q in entry["sections"]),
    )
    for name, entry in MANIFEST["weightings"].items()
}


def weighting(name: str) -> Weighting:
    """The weighting called ``name`` (``Wk``, ``Wd``, ``We``, ``Wf``)."""
    try:
        return WEIGHTINGS[name]
    except KeyError:
        raise ValueError(
            f"unknown ISO 2631-1 weighting {name!r}; known: {', '.join(WEIGHTINGS)}"
        ) from None
