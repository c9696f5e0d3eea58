"""The derived equations of a model as readable LaTeX, for the .tex and .md documents.

Every displayed equation keeps the SymPy expression it was printed from, so
the tests can parse the LaTeX back and compare.  Symbols are the model's own
(``derive/models``); long right-hand sides are broken between terms into
lines of bounded width, products over a common denominator are shown as
``\\frac{1}{den} ( ... )`` so the numerator can break.

Headings and paragraphs are prose in the form :mod:`derive.prose` renders:
math in ``$...$``, code in backquotes.  A declaration's plain-text
descriptions name symbols by their identifiers (``v_in1``, ``c_s``); here
those become the symbols' math (``$v_{\\mathrm{in}1}$``), so a document names
each quantity one way.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import sympy as sp

from derive import spectral
from derive.c_code import factored
from derive.derivation import DerivedModel
from derive.state_space import DOT, definitions, namespace, parse

# Visible characters per line, estimated from the LaTeX (see _visible_width):
# conservative for an A4 page with 2 cm margins at 10 pt.
LINE_WIDTH = 62
OMEGA = "\\omega"


@dataclass(frozen=True)
class Equation:
    """``lhs = rhs`` with the right-hand side in lines; ``expr`` is the rhs's SymPy form."""

    lhs: str
    lines: tuple[str, ...]
    expr: sp.Expr
    lhs_expr: sp.Expr | None = None

    def aligned(self) -> str:
        """The body of an ``aligned`` environment: ``lhs &= line`` then ``&\\quad line``."""
        rows = [f"{self.lhs} &= {self.lines[0]}"]
        rows += [f"&\\quad {line}" for line in self.lines[1:]]
        return " \\\\\n".join(rows)


@dataclass(frozen=True)
class Section:
    """A heading, a paragraph (both prose) and the equations under them."""

    title: str
    text: str
    equations: tuple[Equation, ...] = ()


@dataclass
class Document:
    """What both documents show, headings and paragraphs as prose (:mod:`derive.prose`)."""

    name: str
    title: str
    source: str
    parameters: list[dict] = field(default_factory=list)
    sections: list[Section] = field(default_factory=list)
    symbols: dict[sp.Symbol, str] = field(default_factory=dict)
    parameters_heading: str = "Parameters"
    parameter_columns: tuple[str, ...] = ("Symbol", "Meaning", "Unit", "Default")

    def headings(self) -> list[str]:
        """Every heading the documents print, in order: the title first."""
        return [self.title, self.parameters_heading, *(s.title for s in self.sections)]


def _visible_width(latex: str) -> int:
    """Rough printed width of LaTeX math: commands, braces and scripts dropped."""
    text = re.sub(r"\\(mathrm|left|right|Big|quad|cdot|frac)", "", latex)
    text = re.sub(r"[{}\\^]", "", text)
    scripts = len(re.findall(r"_", latex))
    return len(text) - scripts


def _terms(expr: sp.Expr) -> list[sp.Expr]:
    return list(sp.Add.make_args(expr)) if expr.is_Add else [expr]


def _signed(terms: list[sp.Expr], names: dict, width: int = LINE_WIDTH) -> list[str]:
    """Each term as a signed piece; a term too wide for a line is opened up (:func:`_opened`)."""
    out = []
    for k, term in enumerate(terms):
        negative = term.could_extract_minus_sign()
        positive = -term if negative else term
        sign = "-" if negative else ("+" if k else "")
        body = sp.latex(positive, symbol_names=names)
        if term.is_Add:
            body = f"\\left({body}\\right)"
        if _visible_width(body) > width and positive.is_Mul:
            opened = _opened(positive, names, width)
            if opened:
                opened[0] = f"{sign} {opened[0]}".strip()
                out.extend(opened)
                continue
        out.append(f"{sign} {body}".strip())
    return out


def _opened(product: sp.Mul, names: dict, width: int) -> list[str] | None:
    """A wide product ``factors * (sum)`` as pieces ``factors \\Big(``, the sum's terms,
    ``\\Big)``, so the sum can break across lines (``\\left`` cannot); None if no sum."""
    sums = [f for f in product.args if f.is_Add]
    if not sums:
        return None
    widest = max(sums, key=lambda f: len(sp.latex(f, symbol_names=names)))
    rest = sp.Mul(*[f for f in product.args if f is not widest])
    lead = "" if rest == 1 else sp.latex(rest, symbol_names=names)
    if rest.is_Add:
        lead = f"\\left({lead}\\right)"
    pieces = _signed(_terms(widest), names, width)
    pieces[0] = f"{lead} \\Big( {pieces[0]}".strip()
    pieces[-1] += " \\Big)"
    return pieces


def _pack(pieces: list[str], width: int) -> list[str]:
    lines: list[str] = []
    for piece in pieces:
        if lines and _visible_width(lines[-1] + " " + piece) <= width:
            lines[-1] += " " + piece
        else:
            lines.append(piece)
    return lines


def break_lines(expr: sp.Expr, names: dict, width: int = LINE_WIDTH) -> tuple[str, ...]:
    """``expr`` as LaTeX lines of at most ``width`` visible characters, broken between terms."""
    whole = sp.latex(expr, symbol_names=names)
    if _visible_width(whole) <= width:
        return (whole,)
    numerator, denominator = sp.fraction(sp.together(expr))
    if denominator != 1 and numerator.is_Add:
        lead = f"\\frac{{1}}{{{sp.latex(denominator, symbol_names=names)}}} \\Big("
        lines = _pack([lead, *_signed(_terms(numerator), names)], width)
        lines[-1] += " \\Big)"
        return tuple(lines)
    return tuple(_pack(_signed(_terms(expr), names), width))


def _display(expr: sp.Expr) -> sp.Expr:
    """A readable form: each polynomial factored where that is shorter."""
    numerator, denominator = sp.fraction(sp.cancel(expr))
    expanded = sp.expand(numerator)
    numerator = min(
        (
            expanded,
            factored(expanded),
            sp.factor_terms(sp.collect(expanded, sorted(numerator.free_symbols, key=str))),
        ),
        key=sp.count_ops,
    )
    return numerator / factored(sp.expand(denominator))


def _symbol_names(derived: DerivedModel) -> dict[sp.Symbol, str]:
    model = derived.model
    ns = namespace(model)
    names = {ns[p.name]: p.symbol for p in model.parameters}
    names |= {ns[s.name]: s.symbol for s in model.states}
    names |= {ns[u.name]: u.symbol for u in model.inputs}
    return names


def _dots(derived: DerivedModel) -> dict:
    """``dot(x)`` -> a symbol printed ``\\dot{x}_1``, for the equations of motion."""
    model = derived.model
    ns = namespace(model)
    replace, names = {}, {}
    for state in model.states:
        symbol = sp.Symbol(f"dot_{state.name}", real=True)
        replace[DOT(ns[state.name])] = symbol
        base, _, index = state.symbol.partition("_")
        names[symbol] = f"\\dot{{{base}}}_{{{index.strip('{}')}}}" if index else f"\\dot{{{base}}}"
    return {"replace": replace, "names": names}


# An identifier in a declaration's text that names a symbol: one letter, an
# underscore, a subscript (``c_s``, ``v_in1``).
_IDENTIFIER = r"[A-Za-z]_[A-Za-z0-9]+"


def _identifier_math(name: str) -> str:
    """``v_in1`` -> ``v_{\\mathrm{in}1}``: a word in a subscript upright, as the models write it."""
    base, _, subscript = name.partition("_")
    letters, digits = re.fullmatch(r"([A-Za-z]*)(\w*)", subscript).groups()
    if len(letters) > 1:
        letters = f"\\mathrm{{{letters}}}"
    return f"{base}_{{{letters}{digits}}}"


def describe(text: str, symbols: dict[str, str]) -> str:
    """A declaration's plain ``text`` as prose: identifiers, and relations between them, as math.

    ``symbols`` maps the model's names to their LaTeX; an identifier it does
    not declare (``c_s``, ``v_in``) is written as :func:`_identifier_math` gives.
    A run such as ``v_in1 = v_in, v_in2 = -v_in`` becomes one formula per
    relation: ``$v_{\\mathrm{in}1} = v_{\\mathrm{in}}$, $v_{\\mathrm{in}2} = -v_{\\mathrm{in}}$``.
    """
    # Declared names that look like identifiers (a digit or an underscore), so
    # that a one-letter name never captures an ordinary word.
    declared = sorted((n for n in symbols if re.search(r"[\d_]", n)), key=len, reverse=True)
    identifier = "|".join([*map(re.escape, declared), _IDENTIFIER])
    identifier = rf"(?<![\w.])(?:{identifier})(?!\w)"
    operand = rf"(?:-\s*)?(?:{identifier}|\d+(?:\.\d+)?)"
    relation = re.compile(rf"{identifier}(?:\s*[-=+*/<>]\s*{operand})*")

    def as_math(match: re.Match) -> str:
        body = re.sub(
            identifier,
            lambda m: symbols.get(m.group()) or _identifier_math(m.group()),
            match.group(),
        )
        return "$" + body.replace("*", " ") + "$"

    return relation.sub(as_math, text)


def unit_prose(unit: str) -> str:
    """A unit as upright math, ``kg m^2`` -> ``$\\mathrm{kg\\ m^{2}}$``; anything else as text."""
    if not re.fullmatch(r"[A-Za-z]+(\^-?\d+)?([ /][A-Za-z]+(\^-?\d+)?)*", unit):
        return unit
    body = re.sub(r"\^(-?\d+)", r"^{\1}", unit)
    # A control space, not \, (GitHub's Markdown drops the backslash of \,).
    return f"$\\mathrm{{{body.replace(' ', chr(92) + ' ')}}}$"


def _power(variable: str, k: int) -> str:
    return "" if k == 0 else variable if k == 1 else f"{variable}^{{{k}}}"


def _polynomial(terms: list[str]) -> str:
    """``t_1 + t_2 + \\dots + t_n``, every term shown where there are three or fewer."""
    shown = terms if len(terms) <= 3 else [*terms[:2], "\\dots", terms[-1]]
    return " + ".join(term.strip() for term in shown)


def document(derived: DerivedModel) -> Document:
    """Everything the documents show for ``derived``, in the order they show it."""
    model, n = derived.model, derived.order
    names = _symbol_names(derived)
    dots = _dots(derived)
    all_names = (
        names | dots["names"] | {sp.Symbol(k): sp.latex(sp.Symbol(k)) for k in model.definitions}
    )
    by_name = {str(symbol): shown for symbol, shown in all_names.items()}

    def prose(text: str) -> str:
        return describe(text, by_name)

    doc = Document(model.name, prose(model.title), prose(model.source), symbols=all_names)
    doc.parameters = [
        {
            "symbol": p.symbol,
            "name": p.name,
            "description": prose(p.description),
            "unit": unit_prose(p.unit),
            "default": "given" if p.default is None else f"{p.default:g}",
        }
        for p in model.parameters
    ]
    ns = namespace(model)
    equations = [
        Equation(all_names[sp.Symbol(name)], break_lines(value, all_names), value, sp.Symbol(name))
        for name, value in definitions(model, ns).items()
    ]
    for text in model.equations:
        lhs_text, _, rhs_text = text.partition("=")
        scope = {**ns, **{k: sp.Symbol(k) for k in model.definitions}}
        lhs = parse(model, "equation", lhs_text, scope).xreplace(dots["replace"])
        rhs = parse(model, "equation", rhs_text, scope).xreplace(dots["replace"])
        equations.append(
            Equation(sp.latex(lhs, symbol_names=all_names), break_lines(rhs, all_names), rhs, lhs)
        )
    doc.sections.append(
        Section(
            "Equations of motion",
            f"As declared in `derive/models/{model.name}.py`, after {doc.source}.",
            tuple(equations),
        )
    )

    ss = derived.state_space
    entries = []
    for i in range(n):
        for j in range(n):
            value = ss.A[i, j]
            if value != 0:
                entries.append(
                    Equation(f"A_{{{i + 1}{j + 1}}}", break_lines(_display(value), names), value)
                )
    doc.sections.append(
        Section(
            "State matrix",
            "The nonzero entries of $A$ in $\\dot{x} = A x + B v_{\\mathrm{in}}$, "
            "states "
            + ", ".join(
                f"${s.symbol}$ ({prose(s.description)}, {unit_prose(s.unit)})" for s in model.states
            )
            + ".",
            tuple(entries),
        )
    )
    inputs = []
    for kind in model.input_types:
        for i in range(n):
            value = ss.B[kind.name][i, 0]
            if value != 0:
                inputs.append(
                    Equation(
                        f"B^{{\\mathrm{{{kind.name}}}}}_{{{i + 1}}}",
                        break_lines(_display(value), names),
                        value,
                    )
                )
    outputs = []
    for label, out in _responses(model).items():
        states = [sp.Symbol(s.name, real=True) for s in model.states]
        physical = [sp.Symbol(u.name, real=True) for u in model.inputs]
        value = sum(ss.C[out.name][0, j] * x for j, x in enumerate(states))
        value += sum(ss.D[out.name][0, k] * u for k, u in enumerate(physical))
        outputs.append(
            Equation(f"y_{{\\text{{{label.replace('_', ' ')}}}}}", break_lines(value, names), value)
        )
    fed = any(ss.D[y.name] != sp.zeros(1, len(model.inputs)) for y in model.outputs)
    doc.sections.append(
        Section(
            "Inputs and outputs",
            "$B$ for each input type ("
            + "; ".join(f"{t.name}: {prose(t.description)}" for t in model.input_types)
            + "), and each output $y = C x$"
            + (
                " (plus $D v_{\\mathrm{in}}$ where the input feeds through, which only a "
                "weighting below makes finite)."
                if fed
                else "."
            ),
            tuple(inputs + outputs),
        )
    )
    if derived.weightings:
        doc.sections.append(_weightings_section(derived, prose))

    denominator = [
        Equation(f"b_{{{k + 1}}}", break_lines(_display(b), names), b)
        for k, b in enumerate(derived.transfer.b)
    ]
    characteristic = _polynomial(
        [_power("s", n)] + [f"b_{{{k}}} {_power('s', n - k)}" for k in range(1, n + 1)]
    )
    doc.sections.append(
        Section(
            "Denominator",
            f"Every transfer function shares $D(s) = \\det(sI - A) = {characteristic}$.",
            tuple(denominator),
        )
    )
    numerator = _polynomial([f"c_{{{j}}} {_power('s', j)}" for j in range(n)])
    raw_numerator = _polynomial([f"c_{{{j}}} {_power('s', j)}" for j in range(n + 1)])
    responses = {out.name: label for label, out in _responses(model).items()}
    for t, y in derived.pairs:
        w = derived.weighting(y)
        if w is not None and responses.get(y) is None:
            continue  # the same raw response as another weighted output, shown there
        coefficients = [
            Equation(f"c_{{{j}}}", break_lines(_display(c), names), c)
            for j, c in enumerate(derived.transfer.c[(t, y)])
        ]
        if w is None:
            title = f"Numerator: {t} input, {y.replace('_', ' ')}"
            text = (
                f"$N(s) = {numerator}$ of {y.replace('_', ' ')} per input velocity "
                "$v_{\\mathrm{in}}$, over $D(s)$."
            )
        else:
            label = responses[y].replace("_", " ")
            title = f"Numerator: {t} input, {label} (weighted)"
            text = (
                f"$N(s) + D \\det(sI - A) = {raw_numerator}$ of the raw {label} per input "
                "velocity $v_{\\mathrm{in}}$, over $D(s)$; its weighted outputs are the "
                "weighting's $W(s)$ times this."
            )
        doc.sections.append(Section(title, text, tuple(coefficients)))

    c = spectral.c_symbols(n)
    a_eqs = [
        Equation(f"a_{{{k + 1}}}", (sp.latex(a),), a) for k, a in enumerate(spectral.a_from_c(c))
    ]
    spectrum = (
        "$|H(j\\omega)|^2 = ("
        + _polynomial([f"a_{{{k}}} {_power(OMEGA, 2 * (n - k))}" for k in range(1, n + 1)])
        + ") / |D(j\\omega)|^2$"
    )
    doc.sections.append(
        Section(
            "Coefficients of $|H(j\\omega)|^2$",
            f"{spectrum} (paper Eq. 7). Its denominator is $(\\omega^4 - b_2 \\omega^2 + "
            "b_4)^2 + (b_1 \\omega^3 - b_3 \\omega)^2$: the paper prints $+ b_3 \\omega$, a "
            "typo (errata in `docs/model.md`)."
            if n == 4
            else f"{spectrum}, as paper Eq. 7 for order 4.",
            tuple(a_eqs),
        )
    )
    doc.sections.append(_mean_square_section(n, weighted=bool(derived.weightings)))
    return doc


def _responses(model) -> dict:
    """The distinct responses the outputs are made of, by label: a raw output's own name,
    a weighted output's name without its weighting (``heave_acceleration``), first one kept."""
    responses = {}
    for out in model.outputs:
        label = out.name if out.weighting is None else out.name.rsplit("_", 1)[0]
        responses.setdefault(label, out)
    return responses


_FACTOR_TEXT = {
    "Hh": "band limit, high pass",
    "Hl": "band limit, low pass",
    "Ht": "acceleration-velocity transition",
    "Hs": "upward step",
}


def _factor_equations() -> tuple[Equation, ...]:
    """The four factor shapes of ISO 2631-1 Annex A, in generic symbols."""
    s = sp.Symbol("s")
    w = {k: sp.Symbol(f"omega_{k}") for k in range(1, 7)}
    q = {k: sp.Symbol(f"Q_{k}") for k in (4, 5, 6)}
    shapes = {
        "h": s**2 / (s**2 + sp.sqrt(2) * w[1] * s + w[1] ** 2),
        "l": w[2] ** 2 / (s**2 + sp.sqrt(2) * w[2] * s + w[2] ** 2),
        "t": (1 + s / w[3]) / (1 + s / (q[4] * w[4]) + s**2 / w[4] ** 2),
        "s": (s**2 + s * w[5] / q[5] + w[5] ** 2) / (s**2 + s * w[6] / q[6] + w[6] ** 2),
    }
    return tuple(Equation(f"H_{{{k}}}(s)", (sp.latex(expr),), expr) for k, expr in shapes.items())


def _weightings_section(derived: DerivedModel, prose) -> Section:
    """Which outputs are weighted and by what; the weightings' factors and numbers."""
    model = derived.model
    uses = "; ".join(
        f"`{y.name}`: {y.name.rsplit('_', 1)[0].replace('_', ' ')} by "
        f"${y.weighting[0]}_{{{y.weighting[1:]}}}$"
        for y in model.outputs
        if y.weighting
    )
    rows = []
    for w in derived.weightings:
        values = [
            f"$f_{{{key[1]}}}$ = {getattr(w, key)} Hz"
            if key.startswith("f")
            else f"$Q_{{{key[1]}}}$ = {getattr(w, key)}"
            for key in ("f1", "f2", "f3", "f4", "Q4", "f5", "Q5", "f6", "Q6")
            if getattr(w, key) is not None
        ]
        step = "" if w.f5 is not None else ", no upward step"
        transition = ", $f_{3}$ infinite (numerator 1 in $H_{t}$)" if w.f3 is None else ""
        rows.append(
            f"${w.name[0]}_{{{w.name[1:]}}}$ ({prose(w.use)}): "
            + ", ".join(values)
            + transition
            + step
            + f"; order {w.order}"
        )
    text = (
        "ISO 2631-1 (Annex A) weights accelerations by $W(s) = H_{h}(s) H_{l}(s) H_{t}(s) "
        "H_{s}(s)$, with $\\omega_i = 2 \\pi f_i$ and $s$ in rad/s; the weighted RMS is the "
        "standard's $a_w$, in the unit of the acceleration. Outputs: "
        + uses
        + ". "
        + " ".join(f"{row}." for row in rows)
        + " A weighted output's transfer function is $W(s)$ times the raw response's, "
        "$W(s) (N(s) + D \\det(sI - A)) / \\det(sI - A)$: every weighting has relative degree "
        "3 or more, so it is strictly proper even where the raw response feeds the input "
        "through, and its polynomials are the vehicle's times the weighting's numbers."
    )
    return Section("ISO 2631-1 frequency weightings", text, _factor_equations())


# Astrom's recursion as the kernels run it (csrc/astrom.h), for orders above 4.
_ASTROM_STEPS = (
    "Start from $A_{n}(s) = D(s) = s^{n} + b_1 s^{n-1} + \\dots + b_{n}$ and "
    "$B_{n}(s) = N(s) = c_{n-1} s^{n-1} + \\dots + c_0$ (the kernels use both multiplied "
    "by the common denominator $d_0$ of the coefficients, which leaves the ratio as it is). "
    "At level $k = {n}, {n-1}, \\dots, 1$, "
    "with $A_k(s) = \\alpha^{(k)}_0 s^k + \\alpha^{(k)}_1 s^{k-1} + \\dots + \\alpha^{(k)}_k$ and "
    "$B_k(s) = \\beta^{(k)}_0 s^{k-1} + \\dots + \\beta^{(k)}_{k-1}$: "
    "(1) the Routh pivot $\\alpha^{(k)}_1$ must be positive, else $D$ is not Hurwitz "
    "and the mean square is infinite; "
    "(2) $r_k = \\alpha^{(k)}_0 / \\alpha^{(k)}_1$ and $q_k = \\beta^{(k)}_0 / \\alpha^{(k)}_1$; "
    "(3) the next row of the Routh table, "
    "$\\alpha^{(k-1)}_i = \\alpha^{(k)}_{i+1}$ for even $i$ and "
    "$\\alpha^{(k-1)}_i = \\alpha^{(k)}_{i+1} - r_k \\alpha^{(k)}_{i+2}$ for odd $i$; "
    "(4) the numerator without its part along the odd part of $A_k$, "
    "$\\beta^{(k-1)}_i = \\beta^{(k)}_{i+1}$ for even $i$ and "
    "$\\beta^{(k-1)}_i = \\beta^{(k)}_{i+1} - q_k \\alpha^{(k)}_{i+2}$ for odd $i$. "
    "Then the integral is $\\pi \\sum_{k=1}^{n} q_k^2 / r_k$, a sum of positive terms. "
    "The table of $D$ is built once per point and shared by every numerator, "
    "$O(n^2)$ operations in all. Before it, $s$ is rescaled by a power of two near "
    "$b_{n}^{1/{n}}$ and both polynomials by a power of two near their leading coefficient "
    "(exact in binary arithmetic), so no entry overflows or underflows whatever the units."
)


def _mean_square_section(n: int, weighted: bool = False) -> Section:
    """Paper Eq. 16 at order 4 (the closed form), Astrom's recursion above; the weighted
    outputs by residues at the weighting's poles."""
    text = (
        "$E[y^2] = S_0$ times this integral, $S_0$ the two-sided density of the input "
        "velocity per rad/s; valid where $D$ is Hurwitz (else infinite). "
    )
    if weighted:
        text += (
            "A weighted output's integral, of $|W(j\\omega)|^2$ times the vehicle's "
            "$|H(j\\omega)|^2$ with $H = N/D + D_f$ ($D_f$ the feed-through), comes from the "
            "residues at the weighting's fixed poles $p_k$: with $g_k$ the residue of "
            "$W(s) W(-s)$ at $p_k$ and $H(s) H(-s) = \\Phi_+(s) + \\Phi_+(-s) + D_f^2$, "
            "$\\Phi_+$ stable and strictly proper, it is "
            "$2 \\pi \\sum_k g_k (2 \\Phi_+(-p_k) + D_f^2)$. The numerator of $\\Phi_+$ "
            "solves a linear system whose matrix is $D$'s Hurwitz matrix, factored once per "
            "point by Routh's elimination; nothing of order $n$ plus the weighting's is formed. "
            "Whether it is finite is $D$'s verdict (that elimination's pivots are its Routh "
            "pivots). "
        )
    if not spectral.closed_form(n):
        return Section(
            "Mean square",
            text + f"At order {n} the kernels run Astrom's recursion (Astrom 1970, ch. 5) on the "
            "coefficients above, rather than a closed form of the Hurwitz-determinant kind "
            "(paper Eq. 16 is its order-4 case). "
            # Braced, so that s^{n-1} stays one exponent: s^{11}, not s^11.
             + _ASTROM_STEPS.replace("{n}", f"{{{n}}}").replace("{n-1}", f"{{{n - 1}}}"),
        )
    a, b = spectral.a_symbols(n), spectral.b_symbols(n)
    P, Q = spectral.integral(a, b)
    closed = sp.pi * P / Q
    astrom = (
        " Astrom's recursion (Astrom 1970, ch. 5), for the weighted outputs: "
        + _ASTROM_STEPS  # in the generic n, as written
        if weighted
        else ""
    )
    return Section(
        "Mean square",
        text
        + (
            ("For the raw outputs this is" if weighted else "This is")
            + " paper Eq. 16, as printed."
            if n == 4
            else f"The general Hurwitz-determinant formula at order {n} (paper Eq. 16 is its "
            "order-4 case)."
        )
        + astrom,
        (
            Equation(
                # A control space, not \\, (GitHub's Markdown drops the backslash of \\,).
                "\\int_{-\\infty}^{\\infty} |H(j\\omega)|^2 \\ d\\omega",
                break_lines(closed, {}),
                closed,
            ),
        ),
    )
