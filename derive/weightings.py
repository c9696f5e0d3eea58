"""ISO 2631-1 frequency weightings (whole-body vibration, Annex A), exactly.

Each weighting is a product of analogue filters in ``s = j 2 pi f`` with
``w_i = 2 pi f_i`` (rad/s):

- band limit, high pass: ``Hh = s^2 / (s^2 + sqrt(2) w1 s + w1^2)``
- band limit, low pass:  ``Hl = w2^2 / (s^2 + sqrt(2) w2 s + w2^2)``
- acceleration-velocity transition:
  ``Ht = (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)``, with numerator 1 where
  ``f3`` is infinite (Wf)
- upward step: ``Hs = (s^2 + s w5/Q5 + w5^2) / (s^2 + s w6/Q6 + w6^2)``,
  absent where ``f5`` is not given (Wd, We).

:data:`WEIGHTINGS` is the table of the standard, the project's one copy of it.
The polynomials are exact SymPy numbers (``pi`` and ``sqrt(2)`` kept as
symbols of SymPy); the kernels receive them rounded once to doubles, and the
manifest carries the table for the runtime.  A weighted output's transfer
function is ``W(s) H(s)``: its polynomials are the vehicle's times these.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive.declaration import Output

S = sp.Symbol("s")


@dataclass(frozen=True)
class Weighting:
    """One frequency weighting of ISO 2631-1 Annex A (Table A.2).

    Attributes
    ----------
    name
        ``Wk``, ``Wd``, ``We`` or ``Wf``; a weighted output is named
        ``<output>_<name in lower case>``.
    use
        What the standard applies it to.
    f1, f2
        Band-limit corner frequencies, Hz (high pass, low pass).
    f3, f4, Q4
        Acceleration-velocity transition: ``f3`` Hz (``None``: infinite),
        ``f4`` Hz and its quality factor.
    f5, Q5, f6, Q6
        Upward step: its zero and pole frequencies, Hz, and quality factors;
        ``None`` where the weighting has no step.
    """

    name: str
    use: str
    f1: str
    f2: str
    f3: str | None
    f4: str
    Q4: str
    f5: str | None = None
    Q5: str | None = None
    f6: str | None = None
    Q6: str | None = None

    def factors(self) -> dict[str, sp.Expr]:
        """The filter's factors ``Hh``, ``Hl``, ``Ht`` (and ``Hs``) as exact functions of ``s``."""
        w = {key: 2 * sp.pi * sp.Rational(value) for key, value in self._frequencies().items()}
        q = {
            key: sp.Rational(getattr(self, key)) for key in ("Q4", "Q5", "Q6") if getattr(self, key)
        }
        root2 = sp.sqrt(2)
        w1, w2, w4 = w["f1"], w["f2"], w["f4"]
        transition = 1 + S / w["f3"] if "f3" in w else sp.Integer(1)
        factors = {
            "Hh": S**2 / (S**2 + root2 * w1 * S + w1**2),
            "Hl": w2**2 / (S**2 + root2 * w2 * S + w2**2),
            "Ht": transition / (1 + S / (q["Q4"] * w4) + S**2 / w4**2),
        }
        if self.f5 is not None:
            w5, w6 = w["f5"], w["f6"]
            factors["Hs"] = (S**2 + S * w5 / q["Q5"] + w5**2) / (S**2 + S * w6 / q["Q6"] + w6**2)
        return factors

    def _frequencies(self) -> dict[str, str]:
        keys = ("f1", "f2", "f3", "f4", "f5", "f6")
        return {key: getattr(self, key) for key in keys if getattr(self, key) is not None}

    def transfer(self) -> sp.Expr:
        """``W(s)``, the product of the factors, exact."""
        return sp.Mul(*self.factors().values())

    def polynomials(self) -> tuple[tuple[sp.Expr, ...], tuple[sp.Expr, ...]]:
        """``(numerator, denominator)`` coefficients of ``s^0, s^1, ...``, the denominator monic.

        Exact SymPy numbers; the relative degree (denominator degree minus
        numerator degree) is 3 for Wk, Wd and We and 4 for Wf.
        """
        numerator, denominator = sp.fraction(sp.together(self.transfer()))
        num = sp.Poly(sp.expand(numerator), S)
        den = sp.Poly(sp.expand(denominator), S)
        lead = den.LC()
        return (
            tuple(sp.expand(c / lead) for c in reversed(num.all_coeffs())),
            tuple(sp.expand(c / lead) for c in reversed(den.all_coeffs())),
        )

    def sections(self) -> list[tuple[tuple[sp.Expr, ...], tuple[sp.Expr, ...]]]:
        """Each factor's ``(numerator, denominator)`` coefficients of ``s^0, s^1, s^2``, the
        denominator monic: second-order sections, whose cascade realises ``W(s)`` without
        the huge coefficients of its product (for the time-domain simulator)."""
        found = []
        for factor in self.factors().values():
            numerator, denominator = sp.fraction(sp.together(factor))
            num = sp.Poly(sp.expand(numerator), S).all_coeffs()[::-1]
            den = sp.Poly(sp.expand(denominator), S).all_coeffs()[::-1]
            lead = den[-1]
            num = [*num, *[sp.Integer(0)] * (3 - len(num))]
            found.append((tuple(c / lead for c in num), tuple(c / lead for c in den)))
        return found

    @property
    def order(self) -> int:
        """Degree of the denominator: the order the weighting adds to a model."""
        return len(self.polynomials()[1]) - 1

    def magnitude(self, frequency_hz: float) -> float:
        """``|W(j 2 pi f)|`` at ``frequency_hz`` (Hz), to double precision."""
        value = self.transfer().subs(S, 2 * sp.pi * sp.I * sp.Rational(str(frequency_hz)))
        return float(sp.Abs(sp.N(value, 30)))


WEIGHTINGS: dict[str, Weighting] = {
    w.name: w
    for w in (
        Weighting("Wk", "vertical (z), seated", "0.4", "100", "12.5", "12.5", "0.63",
                  "2.37", "0.91", "3.35", "0.91"),
        Weighting("Wd", "horizontal (x, y)", "0.4", "100", "2.0", "2.0", "0.63"),
        Weighting("We", "rotational (pitch, roll)", "0.4", "100", "1.0", "1.0", "0.63"),
        Weighting("Wf", "motion sickness (z)", "0.08", "0.63", None, "0.25", "0.86",
                  "0.0625", "0.80", "0.1", "0.80"),
    )
}  # fmt: skip


def weighting(name: str) -> Weighting:
    """The weighting called ``name`` (``Wk``, ``Wd``, ``We``, ``Wf``); ValueError if none is."""
    try:
        return WEIGHTINGS[name]
    except KeyError:
        raise ValueError(
            f"unknown ISO 2631-1 weighting {name!r}; known: {', '.join(WEIGHTINGS)}"
        ) from None


def weighted(output: Output, name: str) -> Output:
    """``output`` weighted by ISO 2631-1 weighting ``name``: the output ``<output>_<name>``.

    The same response, unit and symbol (marked with the weighting); ``a_w`` of
    an acceleration in m/s^2 (rad/s^2 for a rotation), as the weightings are
    dimensionless.
    """
    row = weighting(name)
    subscript = name[1:]
    return Output(
        name=f"{output.name}_{name.lower()}",
        expression=output.expression,
        symbol=f"{{{output.symbol}}}^{{W_{{{subscript}}}}}",
        unit=output.unit,
        description=f"{output.description}, ISO 2631-1 {name}-weighted ({row.use})",
        weighting=name,
    )
