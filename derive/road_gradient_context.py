"""A model's delayed input -> the template context of its road gradient kernel.

The road kernel's mean square (:mod:`derive.road_context`) is, per output,
``S0 (p_f^2 J_f + p_r^2 J_r + 2 p_f p_r C)``.  Its cross term is written
through the mixed numerator ``M = sum_i r_i N_f,i`` (``r = c expm(A tau)``,
``N_f,i`` the front state numerators): a raw output's ``C`` is the bilinear
form of ``M`` and the rear numerator over ``D``; a weighted output's is the
same form over ``W_den D`` with both numerators times ``W_num``, plus its
weighting's pole terms ``2 Re(q_k (e^(p_k tau) H_f(p_k) - M(p_k) / D(p_k)))``,
``q_k = 2 pi rho_k H_r(-p_k)``.  Every part is differentiated backwards
(``csrc/gradient_lanes.h`` for the forms and the pole terms,
``csrc/expm_gradient.h`` for ``expm(A tau)``); the chain rule to the
parameters takes SymPy's slopes of every coefficient derived here: ``D``,
``tau``, ``A``, the front state numerators (shared by the outputs) and each
output's numerators and row.
"""

from __future__ import annotations

import sympy as sp

from derive.c_code import cheapest_form, shared_subexpressions
from derive.declaration import DelayedInput
from derive.derivation import C_DOMAINS, C_PARAMETER_PREFIX, DerivedModel
from derive.gradient_context import check_outputs, slopes, weighting_order, weighting_table
from derive.kernel_context import magnitude_literals
from derive.road_context import _c_names, _coefficient, _split


def _numerator(prefix: str, coefficients, size: int) -> list[tuple[str, sp.Expr]]:
    return [
        (f"{prefix}{j}", _coefficient(coefficients, j))
        for j in range(size)
        if _coefficient(coefficients, j) != 0
    ]


def _slot_names(names: list[str]) -> dict[str, int]:
    return {name: k for k, name in enumerate(names)}


def _output(derived, front, rear, y, symbols, renames, base_slot) -> dict:
    """One output's code (its front and rear numerators and row, with their slopes,
    stored for the group's step) and the chain rule's terms per parameter (C text)."""
    model, ss, tf, n = derived.model, derived.state_space, derived.transfer, derived.order
    out = model.outputs[y]
    weighted = out.weighting is not None
    size = n + 1 if weighted else n
    values = (
        _numerator("nf", tf.e_physical[(front, out.name)], size)
        + _numerator("nr", tf.e_physical[(rear, out.name)], size)
        + [(f"c{j}", sp.cancel(ss.C[out.name][0, j])) for j in range(n)]
    )
    values = [(t, e if t.startswith("c") else cheapest_form(e)) for t, e in values if e != 0]
    own_values = slopes(values, symbols)
    (code,) = shared_subexpressions([values + own_values], prefix="cse", renames=renames)
    present = {t for t, _ in values}
    own = _slot_names([t for t, _ in own_values])

    def stored(arrays: str, name: str, j: int) -> tuple[str, str]:
        return (f"s->{arrays}[{j}][l]", name if name in present else "0.0")

    stores = [stored("front", f"nf{j}", j) for j in range(size)]
    stores += [stored("rear", f"nr{j}", j) for j in range(size)]
    stores += [stored("c", f"c{j}", j) for j in range(n)]
    stores += [(f"s->own[{k}][l]", t) for t, k in own.items()]
    chain: list[list[str]] = [[] for _ in symbols]
    for i in range(len(symbols)):
        for j in range(size):
            for prefix, bar in (("nf", "front_bar"), ("nr", "rear_bar")):
                if f"d{prefix}{j}_{i}" in own:
                    chain[i].append(f"s->{bar}[{j}][l] * s->own[{own[f'd{prefix}{j}_{i}']}][l]")
        for j in range(n):
            if f"dc{j}_{i}" in own:
                chain[i].append(f"s->c_bar[{j}][l] * s->own[{own[f'dc{j}_{i}']}][l]")
        for k in range(n + 1):
            if f"dd{k}_{i}" in base_slot:
                chain[i].append(f"s->d_bar[{k}][l] * s->base[{base_slot[f'dd{k}_{i}']}][l]")
        for r in range(n):
            for j in range(n):
                if f"dsf{r}_{j}_{i}" in base_slot:
                    slot = base_slot[f"dsf{r}_{j}_{i}"]
                    chain[i].append(f"s->state_bar[{r * n + j}][l] * s->base[{slot}][l]")
    return {
        "index": y,
        "name": out.name,
        "code": code,
        "stores": stores,
        "own": len(own),
        "chain": [" + ".join(t) if t else "0.0" for t in chain],
        "weighting": out.weighting.lower() if weighted else None,
        "m": weighting_order(derived, out.weighting),
    }


def road_gradient_context(derived: DerivedModel, road: DelayedInput) -> dict:
    """Template context of ``<model>_<road>_gradient.c`` (templates/road_gradient_kernel.c.j2)."""
    model, ss, tf, n = derived.model, derived.state_space, derived.transfer, derived.order
    check_outputs(derived)
    front, rear, delay = _split(derived, road)
    symbols = [*ss.parameters, *(sp.Symbol(p.name, real=True) for p in road.parameters)]
    renames = _c_names(derived, road)
    # What every output shares: D, tau, A and the front state numerators, with slopes.
    # (the polynomials in their cheapest form; A's entries and tau are rational)
    values = [(f"d{k}", cheapest_form(c)) for k, c in enumerate(tf.d) if c != 0]
    values += [("tau", delay)]
    values += [(f"a{i}_{j}", sp.cancel(ss.A[i, j])) for i in range(n) for j in range(n)]
    for r, x in enumerate(model.states):
        states = _numerator(f"sf{r}_", tf.e_state[(front, x.name)], n)
        values += [(t, cheapest_form(e)) for t, e in states]
    values = [(t, e) for t, e in values if e != 0]
    found = values + slopes(values, symbols)
    (base_code,) = shared_subexpressions([found], prefix="cse", renames=renames)
    kept = [t for t, _ in found]
    base_slot = _slot_names(kept)
    outputs = [
        _output(derived, front, rear, y, symbols, renames, base_slot)
        for y in range(len(model.outputs))
    ]
    # The exponential's and the delay's part of the chain rule, per parameter.
    shared_terms = []
    for i in range(len(symbols)):
        terms = [
            f"s->k[{r * n + j}][l] * s->base[{base_slot[f'da{r}_{j}_{i}']}][l]"
            for r in range(n)
            for j in range(n)
            if f"da{r}_{j}_{i}" in base_slot
        ]
        if f"dtau_{i}" in base_slot:
            terms.append(f"tau_bar * s->base[{base_slot[f'dtau_{i}']}][l]")
        shared_terms.append(" + ".join(terms) if terms else "0.0")
    parameters = [
        {"name": p.name, "c_name": C_PARAMETER_PREFIX + p.name, "unit": p.unit, "index": k}
        | {"c_domain": C_DOMAINS[p.domain]}
        for k, p in enumerate((*model.parameters, *road.parameters))
    ]
    return {
        "name": model.name,
        "input": road.name,
        "order": n,
        "front": front,
        "rear": rear,
        "weights": {"front": road.pattern[front], "rear": road.pattern[rear]},
        "parameters": parameters,
        "n_args": len(parameters) + 1,
        "base_code": base_code,
        "base": [(base_slot[t], t) for t in kept],
        "d": [f"s->base[{base_slot[f'd{k}']}][l]" if f"d{k}" in base_slot else "0.0"
              for k in range(n + 1)],
        "tau": f"s->base[{base_slot['tau']}][l]",
        "a": [
            f"s->base[{base_slot[f'a{i}_{j}']}][l]" if f"a{i}_{j}" in base_slot else "0.0"
            for i in range(n)
            for j in range(n)
        ],
        "states": [
            f"s->base[{base_slot[f'sf{r}_{j}']}][l]" if f"sf{r}_{j}" in base_slot else "0.0"
            for r in range(n)
            for j in range(n)
        ],
        "outputs": outputs,
        "weightings": [weighting_table(derived, w.name) for w in derived.weightings],
        "orders": sorted({out["m"] for out in outputs}),
        "own": max(out["own"] for out in outputs),
        "shared_terms": shared_terms,
        "magnitude": magnitude_literals(derived),
    }

