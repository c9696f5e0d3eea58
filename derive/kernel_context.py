"""Derived models -> the plain data the C templates render.

Everything symbolic ends here: the templates receive C text and numbers only.
Parameters appear in C as ``p_<name>`` (:data:`C_PARAMETER_PREFIX`), so no
parameter name can collide with the templates' own locals.

The kernels work on the polynomial form of the transfer functions
(``D(s) = d_0 s^n + ... + d_n``, numerators ``e_j = d_0 c_j``), so that the
only division per point is the one of the mean-square closed form; the
monic ``a``/``b`` of paper Eq. 7 are recovered by dividing by ``d_0``.
"""

from __future__ import annotations

import re

import sympy as sp

from derive import spectral
from derive.c_code import Assignment, c_expression, cheapest_form, shared_subexpressions
from derive.derivation import C_DOMAINS, C_PARAMETER_PREFIX, DerivedModel
from derive.magnitude import magnitude_range
from derive.weighting_poles import residue_constants


def _d_name(k: int) -> str:
    return f"d{k}"


def _e_name(pair: int, j: int) -> str:
    return f"e{pair}_{j}"


def _both(expr: sp.Expr, names: dict[sp.Symbol, str]) -> dict[str, str]:
    """C text of ``expr``, plain and with products fused into ``fma``."""
    return {"plain": c_expression(expr, names), "fused": c_expression(expr, names, fused=True)}


def order_formulas(n: int) -> dict:
    """C text of the order-``n`` closed form over local names ``d0..dn`` and ``w1..wn``.

    ``weights[k]`` multiplies ``A_(k+1)`` (paper Eq. 16 at ``n = 4``, the
    Hurwitz-determinant formula otherwise, multiplied through by ``d_0``);
    the weighted sum of one pair's ``A`` is :func:`pair_formulas`.
    """
    weights, denominator = spectral.homogeneous_integral(n)
    names = {s: _d_name(k) for k, s in enumerate(spectral.d_symbols(n))}
    return {
        "order": n,
        "formula": "paper Eq. 16" if n == 4 else f"the Hurwitz-determinant formula of order {n}",
        "weights": [_both(w, names) for w in weights],
        "denominator": _both(denominator, names),
    }


def _q_name(i: int, j: int) -> str:
    return f"q{i}_{j}"


def quadratic_coefficients(n: int) -> list[dict[str, str]]:
    """The per-point coefficients ``q_ij`` of the quadratic form, as C (from ``w1..wn``)."""
    names = {w: str(w) for w in sp.symbols(f"w1:{n + 1}")}
    return [
        {"name": _q_name(i, j), "value": c_expression(q, names)}
        for (i, j), q in spectral.quadratic_form(n).items()
    ]


def scaled_a_formulas(n: int, pair: int, numerator: tuple[sp.Expr, ...]) -> list[dict[str, str]]:
    """C text of one pair's ``A_1..A_n = d_0^2 a`` (paper Eq. 7) from its ``e``."""
    c = spectral.c_symbols(n)
    names = {s: _e_name(pair, j) for j, s in enumerate(c)}
    zero = {s: 0 for s, coef in zip(c, numerator, strict=True) if coef == 0}
    return [_both(sp.expand(A.xreplace(zero)), names) for A in spectral.a_from_c(c)]


def pair_formulas(n: int, pair: int, numerator: tuple[sp.Expr, ...]) -> dict:
    """C text of one pair's ``A_1..A_n = d_0^2 a`` (paper Eq. 7) from its ``e``, and of
    ``sum_k w_k A_k``, the numerator of its mean square, as the quadratic form
    ``sum_i e_i (q_ii e_i + sum_(j>i) q_ij e_j)`` with identically zero ``e`` left out.
    """
    form = spectral.quadratic_form(n)
    live = [j for j in range(n) if numerator[j] != 0]
    rows = []  # (e_i, [(q_ij, e_j), ...]) with the diagonal first
    for i in live:
        row = [(_q_name(i, j), _e_name(pair, j)) for j in live if j >= i and (i, j) in form]
        if row:
            rows.append((_e_name(pair, i), row))
    plain = " + ".join(
        f"{e_i}*(" + " + ".join(f"{q}*{e_j}" for q, e_j in row) + ")" for e_i, row in rows
    )
    fused = None
    for e_i, row in reversed(rows):
        inner = f"{row[0][0]}*{row[0][1]}"
        for q, e_j in row[1:]:
            inner = f"fma({q}, {e_j}, {inner})"
        fused = f"{e_i}*{inner}" if fused is None else f"fma({e_i}, {inner}, {fused})"
    return {
        "scaled_a": scaled_a_formulas(n, pair, numerator),
        "weighted_sum": {"plain": plain, "fused": fused},
    }


def _u_name(physical: int, output: int, j: int) -> str:
    return f"u{physical}_{output}_{j}"


def _combination(derived: DerivedModel, kind_index: int, output_index: int, j: int) -> sp.Expr:
    """The pair's ``e_j`` as its input type's combination of physical numerators."""
    model = derived.model
    kind, out = model.input_types[kind_index], model.outputs[output_index]
    total = sp.Integer(0)
    for u_index, u in enumerate(model.inputs):
        weight = kind.pattern.get(u.name, 0)
        if weight and derived.transfer.e_physical[(u.name, out.name)][j] != 0:
            total += weight * sp.Symbol(_u_name(u_index, output_index, j))
    return total


def magnitude_literals(derived: DerivedModel) -> dict:
    """The admissible magnitudes as exact C99 hexadecimal literals."""
    bounds = magnitude_range(derived)
    return {"degree": bounds.degree, "low": bounds.low.hex(), "high": bounds.high.hex()}


def result_layout(derived: DerivedModel) -> dict:
    """Where each kernel puts each result of a point: the contract the runtime reads.

    ``mean_square``: result ``k`` is the mean square of pair ``pairs[k]``.
    ``coefficients``: ``a_1..a_n`` of pair ``k`` start at result ``a[k]``,
    ``b_1..b_n`` at result ``b`` (templates/model_kernel.c.j2 writes them so).
    A weighted pair has no ``a`` over ``D(s)`` (``a[k]`` is None): its
    ``|H|^2`` has the weighting's denominator too.
    """
    n, pairs = derived.order, derived.pairs
    starts: list[int | None] = []
    for _, output in pairs:
        weighted = derived.weighting(output) is not None
        starts.append(None if weighted else n * sum(s is not None for s in starts))
    unweighted = sum(s is not None for s in starts)
    return {
        "mean_square": [list(pair) for pair in pairs],
        "coefficients": {"a": starts, "b": unweighted * n, "n": n, "results": (unweighted + 1) * n},
    }


def weighting_contexts(derived: DerivedModel) -> list[dict]:
    """Per weighting, what the residue route needs of it (:func:`residue_constants`) for
    the model's order ``n``."""
    n = derived.order
    return [residue_constants(w, n) | {"order": n} for w in derived.weightings]


def selections(derived: DerivedModel) -> list[tuple[str, list[int]]]:
    """The pair sets that get a mean-square kernel of their own, by C name suffix.

    The first is every pair (suffix ``""``, the kernel every call can use: its
    groups, the raw outputs and one per weighting, run only where a call
    selects one of their pairs); then each pair of the closed form alone, so
    that a call asking for one result computes only what that result needs.
    The runtime takes the smallest set holding what a call asks for
    (:func:`halfcar.evaluate`); to add a set (a group of outputs, say), list
    it here.

    Pairs of Astrom's recursion (an order above 4) and weighted pairs have no
    kernel alone for now: such a pair's kernel still builds a whole Routh
    table or factorisation, and the sixteen of ``half_car_4dof`` made its file
    take 27 s to compile instead of 7 s.
    """
    every = list(range(len(derived.pairs)))
    raw = [k for k, (_, y) in enumerate(derived.pairs) if derived.weighting(y) is None]
    alone = [(f"_pair{k}", [k]) for k in raw] if len(every) > 1 and derived.closed_form else []
    return [("", every), *alone]


_IDENTIFIER = re.compile(r"\b[A-Za-z_]\w*\b")


def _names_in(*texts: str) -> set[str]:
    return {name for text in texts for name in _IDENTIFIER.findall(text)}


def _pruned(groups: list[list[Assignment]], roots: set[str]) -> list[list[Assignment]]:
    """``groups`` with only the assignments that ``roots`` need, in their order."""
    needed, kept = set(roots), []
    for group in reversed(groups):
        keep = []
        for a in reversed(group):
            if a.target in needed:
                keep.append(a)
                needed |= _names_in(a.plain, a.fused)
        kept.append(keep[::-1])
    return kept[::-1]


def _pair_roots(pair: dict) -> set[str]:
    """The locals a pair's mean square reads: its numerator's C text."""
    if "weighted" in pair:
        return _names_in(*pair["weighted"]["numerator"])
    if "weighted_sum" in pair:
        return _names_in(pair["weighted_sum"]["plain"], pair["weighted_sum"]["fused"])
    return _names_in(*pair["numerator"])


def _selected_group(context: dict, group: dict, slot: dict[int, int]) -> dict | None:
    """``group`` with only the pairs in ``slot`` (and their result slots), its one CSE
    schedule pruned to what their results need; None if it has none of them."""
    n = context["order"]
    pairs = [p for out in group["outputs"] for p in out["pairs"] if p["index"] in slot]
    if not pairs:
        return None
    roots = {_d_name(k) for k in range(n + 1)}
    for p in pairs:
        roots |= _pair_roots(p)
    code = [group["denominator_code"]]
    for out in group["outputs"]:
        code.append(out["code"])
        code.extend(p["combinations"] for p in out["pairs"])
    pruned = iter(_pruned(code, roots))
    denominator_code, outputs = next(pruned), []
    for out in group["outputs"]:
        out_code, kept = next(pruned), []
        for p in out["pairs"]:
            combinations = next(pruned)
            if p["index"] in slot:
                kept.append(dict(p, slot=slot[p["index"]], combinations=combinations))
        if out_code or kept:  # an output's code may define what a later one needs
            outputs.append(dict(out, code=out_code, pairs=kept))
    selected = dict(group, denominator_code=denominator_code, outputs=outputs)
    if context["closed_form"] and group["weighting"] is None:
        # Only the q_ij and w_k the chosen pairs' numerators use (an unused
        # one would be a compiler warning).
        used = " ".join(p["weighted_sum"]["plain"] for p in pairs)
        selected["quadratic"] = [
            q for q in context["quadratic"] if re.search(rf"\b{q['name']}\b", used)
        ]
        weights = _names_in(*(q["value"] for q in selected["quadratic"]))
        selected["weights"] = [
            dict(w, name=f"w{k}")
            for k, w in enumerate(context["formulas"]["weights"], start=1)
            if f"w{k}" in weights
        ]
    return selected


def selection_kernel(context: dict, suffix: str, chosen: list[int]) -> dict:
    """The mean-square kernel of the pairs ``chosen``: the groups holding them, each
    group's CSE schedule pruned to what their results need (dead code removed at
    derive time, not left to the compiler), and their result slots and group
    mask bits in that order."""
    slot = {k: s for s, k in enumerate(chosen)}
    groups = [g for g in (_selected_group(context, g, slot) for g in context["groups"]) if g]
    mask = {p["index"]: g["mask"] for g in groups for out in g["outputs"] for p in out["pairs"]}
    return {
        "suffix": suffix,
        "pairs": [context["pairs"][k] | {"slot": s, "mask": mask[k]} for s, k in enumerate(chosen)],
        "groups": groups,
    }


def _c_names(derived: DerivedModel) -> dict[str, str]:
    """Each parameter's name -> its C name, ``p_<name>``."""
    return {str(s): C_PARAMETER_PREFIX + str(s) for s in derived.state_space.parameters}


def kernel_groups(derived: DerivedModel, outputs: list[dict]) -> list[dict]:
    """The mean-square kernel's groups: the raw outputs, then one per weighting.

    A call computes only the groups its selected pairs are in (the strided
    loop's group mask, csrc/strided_loop.inc): a weighting's group factors
    D's Hurwitz matrix and sums over the weighting's poles (csrc/residues.h),
    and the seed's raw outputs must not pay for it.  Each group has its own
    CSE pass over the denominator and its outputs' numerators, so its code
    stands alone.  Group ``k`` has mask bit ``1 << k``; the raw group comes
    first even where it is empty (the coefficient kernel uses its
    denominator code).
    """
    model = derived.model
    weightings = {w["name"]: w for w in weighting_contexts(derived)}
    members = [(None, [y for y, out in enumerate(model.outputs) if out.weighting is None])]
    members += [
        (name, [y for y, out in enumerate(model.outputs) if out.weighting == name])
        for name in weightings
    ]
    groups = []
    for bit, (name, ys) in enumerate(members):
        denominator_code, *codes = shared_subexpressions(
            [_denominator_assignments(derived), *(_numerator_assignments(derived, y) for y in ys)],
            renames=_c_names(derived),
        )
        groups.append(
            {
                "tag": "raw" if name is None else weightings[name]["tag"],
                "mask": 1 << bit,
                "weighting": None if name is None else weightings[name],
                "denominator_code": denominator_code,
                "outputs": [outputs[y] | {"code": code} for y, code in zip(ys, codes, strict=True)],
            }
        )
    return groups


def _denominator_assignments(derived: DerivedModel) -> list[tuple[str, sp.Expr]]:
    return [(_d_name(k), cheapest_form(coef)) for k, coef in enumerate(derived.transfer.d)]


def _numerator_assignments(derived: DerivedModel, y: int) -> list[tuple[str, sp.Expr]]:
    """The physical numerators ``u<input>_<y>_<j>`` of output ``y`` (those not identically 0)."""
    out = derived.model.outputs[y]
    return [
        (_u_name(u, y, j), cheapest_form(coef))
        for u, physical in enumerate(derived.model.inputs)
        for j, coef in enumerate(derived.transfer.e_physical[(physical.name, out.name)])
        if coef != 0
    ]


def model_context(derived: DerivedModel) -> dict:
    """Template context of one model's kernel file.

    The kernels go output by output: the physical numerators of an output
    (one per physical input), then each input type's numerator as their
    combination and its mean square, so each value is used soon after it is
    computed.  Results keep the manifest's pair order (input-type major).
    Orders up to 4 evaluate the closed form (paper Eq. 16); above, every
    pair's numerator goes to Astrom's recursion (``csrc/astrom.h``) over the
    Routh table of the shared denominator, built once per point.
    """
    model, n = derived.model, derived.order
    outputs = []
    for y, out in enumerate(model.outputs):
        pairs = []
        for t, kind in enumerate(model.input_types):
            k = derived.pairs.index((kind.name, out.name))
            numerator = derived.transfer.e[(kind.name, out.name)]
            combinations = [
                Assignment(_e_name(k, j), *_both(_combination(derived, t, y, j), {}).values())
                for j in range(len(numerator))
                if numerator[j] != 0
            ]
            pair = {
                "index": k,
                "input": kind.name,
                "output": out.name,
                "combinations": combinations,
            }
            if out.weighting is not None:  # its numerator has n + 1 terms
                pair["weighted"] = {
                    "numerator": [
                        _e_name(k, j) if numerator[j] != 0 else "0.0" for j in range(n + 1)
                    ],
                    # e_n = D d_0: the feed-through, where it is not identically 0
                    "feed": numerator[n] != 0,
                }
            else:
                pair["numerator"] = [
                    _e_name(k, j) if numerator[j] != 0 else "0.0" for j in range(n)
                ]
                if derived.closed_form:
                    pair |= pair_formulas(n, k, numerator)
                else:
                    pair["scaled_a"] = scaled_a_formulas(n, k, numerator)
            pairs.append(pair)
        outputs.append(
            {
                "name": out.name,
                "index": y,
                "weighting": out.weighting,
                "tag": out.weighting.lower() if out.weighting else None,
                "pairs": pairs,
            }
        )
    parameters = [
        {
            "name": p.name,
            "c_name": C_PARAMETER_PREFIX + p.name,
            "unit": p.unit,
            "index": i,
            "c_domain": C_DOMAINS[p.domain],
        }
        for i, p in enumerate(model.parameters)
    ]
    context = {
        "name": model.name,
        "title": model.title,
        "source": model.source,
        "order": n,
        "closed_form": derived.closed_form,
        "parameters": parameters,
        "n_args": len(model.parameters) + 1,
        "pairs": [{"index": k, "input": t, "output": y} for k, (t, y) in enumerate(derived.pairs)],
        "groups": kernel_groups(derived, outputs),
        "magnitude": magnitude_literals(derived),
        "layout": result_layout(derived),
    }
    if derived.closed_form:
        context["formulas"] = order_formulas(n)
        # Only the q_ij some pair's numerator uses (an e_j identically zero in
        # every pair leaves its q unused, which the compiler would warn of).
        used = " ".join(
            p["weighted_sum"]["plain"]
            for out in outputs
            for p in out["pairs"]
            if "weighted_sum" in p
        )
        context["quadratic"] = [
            q for q in quadratic_coefficients(n) if re.search(rf"\b{q['name']}\b", used)
        ]
    context["mean_square_kernels"] = [
        selection_kernel(context, suffix, chosen) for suffix, chosen in selections(derived)
    ]
    return context
