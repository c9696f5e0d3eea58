"""Derived models -> the gradient kernels' template context (templates/gradient_kernel.c.j2).

A mean square is ``S0`` times Astrom's integral of ``N(s)/D(s)``, and its
derivative with respect to a parameter ``p`` is, by the chain rule,

    S0 (sum_k dI/dd_k dd_k/dp + sum_j dI/de_j de_j/dp).

The integral's partials come from the recursion's adjoint, compiled once for
every model of an order (``csrc/gradient_lanes.h``); ``dd_k/dp`` and ``de_j/dp`` are
SymPy's derivatives of the coefficient polynomials, derived here with the
coefficients, one CSE pass for ``D`` (shared by every output) and one per
pair.  A weighted output's integral is of ``W_num (N + f D) / (W_den D)``
(the products with the weighting's fixed polynomials are formed per point).
Straight-line code only is generated, so each model's gradient file
compiles about as fast as its mean-square kernels.
"""

from __future__ import annotations

import sympy as sp

from derive.c_code import cheapest_form, shared_subexpressions
from derive.derivation import C_DOMAINS, C_PARAMETER_PREFIX, DerivedModel
from derive.kernel_context import magnitude_literals
from derive.state_space import ModelError
from derive.weighting_poles import hex_literal, residue_constants

# The strided loop's group mask has one bit per output (csrc/strided_loop.inc).
MAX_OUTPUTS = 32
# csrc/astrom.h: HC_ASTROM_MAX_ORDER, the largest order of the recursion.
MAX_ORDER = 32


def weighting_table(derived: DerivedModel, name: str) -> dict:
    """What ``hc_weighting`` (csrc/gradient_lanes.h) holds of one weighting, as C
    literals: its numerator (ascending, as long as its denominator's degree), its
    denominator (descending, monic) and its poles of the upper half plane with the
    residues of ``W(s) W(-s)`` there and their powers up to the model's order."""
    weighting = next(w for w in derived.weightings if w.name == name)
    numerator, denominator = weighting.polynomials()
    m = len(denominator) - 1
    if derived.order + m > MAX_ORDER:
        raise ModelError(
            derived.model,
            f"weighting {name}",
            f"order {derived.order} with it is {derived.order + m} > {MAX_ORDER} (csrc/astrom.h)",
        )
    ascending = [*numerator, *[sp.Integer(0)] * (m - len(numerator))]
    poles = residue_constants(weighting, derived.order)["poles"]
    return {
        "name": name,
        "tag": name.lower(),
        "order": m,
        "numerator": [hex_literal(c) for c in ascending],
        "denominator": [hex_literal(c) for c in reversed(denominator)],
        "poles": poles,
    }


def slopes(values: list[tuple[str, sp.Expr]], symbols) -> list[tuple[str, sp.Expr]]:
    """``(d<name>_<i>, d value / d symbol i)`` for each nonzero slope of each named value."""
    found = []
    for name, value in values:
        for i, s in enumerate(symbols):
            slope = sp.diff(value, s)
            if slope != 0:
                found.append((f"d{name}_{i}", slope))
    return found


def _pair(derived: DerivedModel, kind: str, y: int, symbols, renames, base: dict) -> dict:
    """One (input type, output) pair's code (its numerator and slopes, stored for the
    integral's step) and its chain rule per parameter (C text).

    The numerator is the input type's combination of the physical inputs'
    numerators (each in its cheapest form, as the mean-square kernels take
    them), and so are its slopes."""
    model = derived.model
    n, out = derived.order, model.outputs[y]
    size = n + 1 if out.weighting is not None else n
    pattern = next(t for t in model.input_types if t.name == kind).pattern
    values, combined = [], {j: [] for j in range(size)}
    for u, physical in enumerate(model.inputs):
        weight = pattern.get(physical.name, 0)
        coefficients = derived.transfer.e_physical[(physical.name, out.name)]
        for j in range(size):
            coefficient = coefficients[j] if j < len(coefficients) else 0
            if weight and coefficient != 0:
                values.append((f"u{u}_{j}", cheapest_form(coefficient)))
                combined[j].append((weight, f"u{u}_{j}"))
    physical_slopes = slopes(values, symbols)
    present = {name for name, _ in physical_slopes}
    sums = []
    for j, terms in combined.items():
        if terms:
            sums.append((f"e{j}", sp.Add(*(w * sp.Symbol(t) for w, t in terms))))
        for i in range(len(symbols)):
            parts = [(w, f"d{t}_{i}") for w, t in terms if f"d{t}_{i}" in present]
            if parts:
                sums.append((f"de{j}_{i}", sp.Add(*(w * sp.Symbol(t) for w, t in parts))))
    found = values + physical_slopes + sums
    (code,) = shared_subexpressions([found], prefix="cse", renames=renames)
    own = {name: k for k, (name, _) in enumerate(t for t in sums if t[0].startswith("de"))}
    numerators = {name for name, _ in sums}
    stores = [(f"s->e[{j}][l]", f"e{j}" if f"e{j}" in numerators else "0.0") for j in range(size)]
    stores += [(f"s->own[{k}][l]", name) for name, k in own.items()]
    chain = []
    for i in range(len(symbols)):
        terms = [
            f"s->d_bar[{k}][l] * s->base[{base[f'dd{k}_{i}']}][l]"
            for k in range(n + 1)
            if f"dd{k}_{i}" in base
        ]
        terms += [
            f"s->e_bar[{j}][l] * s->own[{own[f'de{j}_{i}']}][l]"
            for j in range(size)
            if f"de{j}_{i}" in own
        ]
        chain.append(" + ".join(terms) if terms else "0.0")
    return {
        "output": out.name,
        "index": y,
        "code": code,
        "stores": stores,
        "own": len(own),
        "chain": chain,
        "weighting": out.weighting.lower() if out.weighting else None,
        "m": weighting_order(derived, out.weighting),
    }


def weighting_order(derived: DerivedModel, name: str | None) -> int:
    """The order of the weighting ``name`` (its denominator's degree), 0 for None."""
    if name is None:
        return 0
    return next(w for w in derived.weightings if w.name == name).order


def denominator_code(derived: DerivedModel, symbols, renames) -> tuple[list, dict[str, int]]:
    """``D``'s coefficients and their slopes: the CSE'd code and each name's slot."""
    values = [(f"d{k}", cheapest_form(c)) for k, c in enumerate(derived.transfer.d) if c != 0]
    found = values + slopes(values, symbols)
    (code,) = shared_subexpressions([found], prefix="cse", renames=renames)
    return code, {name: k for k, (name, _) in enumerate(found)}


def check_outputs(derived: DerivedModel) -> None:
    """ModelError where the model has more outputs than the group mask has bits."""
    count = len(derived.model.outputs)
    if count > MAX_OUTPUTS:
        raise ModelError(
            derived.model,
            "outputs",
            f"{count} outputs; the gradient kernels take at most {MAX_OUTPUTS}",
        )


def gradient_context(derived: DerivedModel) -> dict:
    """Template context of ``<model>_gradient.c``: per undelayed input type, one
    kernel whose results are, per output, the mean square then its derivative with
    respect to each parameter in argument order."""
    model, n = derived.model, derived.order
    check_outputs(derived)
    symbols = list(derived.state_space.parameters)
    if [str(s) for s in symbols] != [p.name for p in model.parameters]:
        raise ModelError(model, "parameters", "the state space's symbols are not in argument order")
    renames = {str(s): C_PARAMETER_PREFIX + str(s) for s in symbols}
    base_code, base = denominator_code(derived, symbols, renames)
    kernels = [
        {
            "input": kind.name,
            "pairs": [
                _pair(derived, kind.name, y, symbols, renames, base)
                for y in range(len(model.outputs))
            ],
        }
        for kind in model.input_types
    ]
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
    return {
        "name": model.name,
        "order": n,
        "parameters": parameters,
        "n_args": len(parameters) + 1,
        "kernels": kernels,
        "base_code": base_code,
        "base": list(base),
        "d": [f"s->base[{base[f'd{k}']}][l]" if f"d{k}" in base else "0.0" for k in range(n + 1)],
        "own": max([p["own"] for k in kernels for p in k["pairs"]] + [1]),
        "weightings": [weighting_table(derived, w.name) for w in derived.weightings],
        "orders": sorted({p["m"] for k in kernels for p in k["pairs"]}),
        "magnitude": magnitude_literals(derived),
    }


def gradient_manifest(derived: DerivedModel) -> dict:
    """The manifest's entry: each input's gradient kernel (the delayed ones' from
    templates/road_gradient_kernel.c.j2)."""
    name = derived.model.name
    inputs = [*derived.model.input_types, *derived.model.delayed_inputs]
    return {kind.name: f"{name}_{kind.name}_gradient" for kind in inputs}
