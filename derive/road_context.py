"""A model's delayed input (a road under both axles) -> the template context of its road kernel.

The mean square of ``y = c x + d_f v_in1 + d_r v_in2`` under
``v_in1 = p_f w(t)``, ``v_in2 = p_r w(t - tau)`` (``docs/model.md``, "The
wheelbase delay") is

    S0 (p_f^2 J_f + p_r^2 J_r + 2 p_f p_r C(tau)),
    C(tau) = integral |W(jw)|^2 H_f(jw) conj(H_r(jw)) e^(jw tau) dw

with ``J_f``, ``J_r`` the mean squares under each physical input alone and
``W`` the output's ISO 2631-1 weighting (1 for a raw output).  Raw outputs
(no feed-through): ``C = c expm(A tau) v``, ``v_i`` the cross spectrum of
state ``i`` from the front with the output from the rear,
``integral Re(N_f,i conj(N_r)) / |D|^2 dw``, which the kernel takes from the
Routh table of ``D`` (``A X + X A^T + b_f b_r^T = 0`` is never solved as
such: ``v = 2 pi X_fr c^T``).  Weighted outputs: closing the contour of
``C`` around the left half plane picks the residues at the eigenvalues of
``A`` and at the weighting's fixed poles ``p_k``,

    C = c expm(A tau) Z + 2 pi sum_k rho_k H_r(-p_k) (e^(p_k tau) H_f(p_k) - c expm(A tau) s_f(p_k))

with ``Z_i`` the weighted cross spectrum (a bilinear form by the residues at
the weighting's poles, ``csrc/residues.h``, as ``J_f`` and ``J_r`` are),
``s_f(p) = (p I - A)^-1 b_f`` and ``rho_k = Res_(p_k) W(s) W(-s)``, derive-time
numbers like ``p_k`` and its powers.  The bracket is ``c Phi(p_k) b_f + e^(p_k
tau) d_f``, ``Phi(p) = integral_0^tau e^(A (tau - u)) e^(p u) du``, which the
kernel takes from an exponential of ``[[A, b_f e1^T], [0, P_k]]`` where the two
terms would cancel (a vehicle pole near a filter pole).

Everything but the exponentials is derived here as C: ``D``, the physical
numerators of every output, the front state numerators, ``A``, ``b_f``, the
output rows ``c`` and feed-throughs, and ``tau``; ``csrc/wheelbase_delay.h``
does the rest per point.
"""

from __future__ import annotations

import sympy as sp

from derive.c_code import cheapest_form, shared_subexpressions
from derive.declaration import DelayedInput
from derive.derivation import C_DOMAINS, C_PARAMETER_PREFIX, DerivedModel
from derive.kernel_context import magnitude_literals
from derive.state_space import ModelError, namespace, parse
from derive.weighting_poles import residue_constants

# HC_EXPM_MAX_ORDER of csrc/expm.h: the exact route for a weighting's poles
# takes an exponential of order n + (the weighting's order).
_EXPM_MAX_ORDER = 16


def _split(derived: DerivedModel, road: DelayedInput) -> tuple[str, str, sp.Expr]:
    """(undelayed input, delayed input, delay) of ``road``; ModelError unless it has that shape."""
    model = derived.model
    what = f"delayed input {road.name}"
    names = [u.name for u in model.inputs]
    unknown = sorted((set(road.pattern) | set(road.delay)) - set(names))
    if unknown:
        raise ModelError(model, what, f"unknown physical inputs {unknown}")
    driven = [u for u in names if road.pattern.get(u, 0) != 0]
    delayed = [u for u in driven if u in road.delay]
    if len(driven) != 2 or len(delayed) != 1 or set(road.delay) - set(driven):
        raise ModelError(
            model,
            what,
            "needs exactly two driven physical inputs, the second delayed "
            f"(driven {driven}, delayed {sorted(road.delay)})",
        )
    front = next(u for u in driven if u not in road.delay)
    (rear,) = delayed
    own = {p.name: sp.Symbol(p.name, real=True) for p in road.parameters}
    clash = sorted(set(own) & {p.name for p in model.parameters})
    if clash:
        raise ModelError(model, what, f"parameters {clash} are the model's already")
    scope = {k: v for k, v in namespace(model).items() if k in {p.name for p in model.parameters}}
    delay = parse(model, f"{what}, delay of {rear}", road.delay[rear], {**scope, **own})
    return front, rear, delay


def _c_names(derived: DerivedModel, road: DelayedInput) -> dict[str, str]:
    names = [p.name for p in derived.model.parameters] + [p.name for p in road.parameters]
    return {name: C_PARAMETER_PREFIX + name for name in names}


def _coefficient(coefficients, j: int) -> sp.Expr:
    """Coefficient ``j`` of a list that leaves out trailing zeros."""
    return coefficients[j] if j < len(coefficients) else sp.Integer(0)


def _named(prefix: str, coefficients, size: int) -> tuple[list[tuple[str, sp.Expr]], list[str]]:
    """Assignments ``prefix_j = coefficient j`` for the nonzero ones, and the C names (``0.0``)."""
    assignments, names = [], []
    for j in range(size):
        coef = _coefficient(coefficients, j)
        if coef == 0:
            names.append("0.0")
            continue
        assignments.append((f"{prefix}_{j}", cheapest_form(coef)))
        names.append(f"{prefix}_{j}")
    return assignments, names


def road_context(derived: DerivedModel, road: DelayedInput) -> dict:
    """Template context of ``<model>_road.c`` (templates/road_kernel.c.j2)."""
    model, ss, tf, n = derived.model, derived.state_space, derived.transfer, derived.order
    front, rear, delay = _split(derived, road)
    front_index = [u.name for u in model.inputs].index(front)
    renames = _c_names(derived, road)
    # The base group: everything every output needs, and the raw outputs.
    base: list[list[tuple[str, sp.Expr]]] = [
        [(f"d{k}", cheapest_form(coef)) for k, coef in enumerate(tf.d)],
        [("delay", delay)],
    ]
    states = []
    for i, x in enumerate(model.states):
        assignments, names = _named(f"sf{i}", tf.e_state[(front, x.name)], n)
        base.append(assignments)
        states.append({"name": x.name, "front": names})
    matrix = [(f"a{i}_{j}", sp.cancel(ss.A[i, j])) for i in range(n) for j in range(n)]
    matrix = [(t, e) for t, e in matrix if e != 0]
    column = ss.B_physical[front]
    b_front = [(f"bf{i}", sp.cancel(column[i, 0])) for i in range(n) if column[i, 0] != 0]
    base.append(matrix + b_front)
    live = {t for t, _ in matrix + b_front}
    outputs, groups = [], [{"tag": "raw", "mask": 1, "weighting": None, "outputs": []}]
    weightings = {w.name: w for w in derived.weightings}
    for w in weightings.values():
        poles = len(w.polynomials()[1]) - 1
        if n + poles > _EXPM_MAX_ORDER:
            raise ModelError(
                model,
                f"delayed input {road.name}",
                f"order {n} with the {w.name} weighting needs an exponential of order "
                f"{n + poles} > {_EXPM_MAX_ORDER} (csrc/expm.h)",
            )
        groups.append(
            {
                "tag": w.name.lower(),
                "mask": 1 << len(groups),
                "weighting": residue_constants(w, n),
                "outputs": [],
                "statements": [],
            }
        )
    by_tag = {g["tag"]: g for g in groups}
    weighted_code: dict[str, list] = {g["tag"]: [] for g in groups[1:]}
    for y, out in enumerate(model.outputs):
        weighted = out.weighting is not None
        group = by_tag[out.weighting.lower() if weighted else "raw"]
        size = n + 1 if weighted else n
        f_assign, f_names = _named(f"nf{y}", tf.e_physical[(front, out.name)], size)
        r_assign, r_names = _named(f"nr{y}", tf.e_physical[(rear, out.name)], size)
        row = ss.C[out.name]
        c_assign = [(f"c{y}_{j}", sp.cancel(row[0, j])) for j in range(n) if row[0, j] != 0]
        c_names = [f"c{y}_{j}" if row[0, j] != 0 else "0.0" for j in range(n)]
        feed = {}
        if weighted:
            # The front's alone: the rear's is in its numerator (N + D det(sI - A)),
            # and only the front's meets the poles' delay factors e^(p_k tau).
            value = sp.cancel(ss.D[out.name][0, front_index])
            feed["f"] = f"feedf{y}" if value != 0 else "0.0"
            if value != 0:
                c_assign.append((f"feedf{y}", value))
        # Rows and feed-throughs in the base group: the exponential's rows are needed
        # before the weighted groups run (they use c expm(A tau)).
        base.append(c_assign)
        statements = f_assign + r_assign
        entry = {
            "index": y,
            "name": out.name,
            "front": f_names,
            "rear": r_names,
            # Whether a weighted output's numerator from each axle has the
            # feed-through term e_n = f d0 (csrc/residues.h takes it apart).
            "feed_front": weighted and _coefficient(tf.e_physical[(front, out.name)], n) != 0,
            "feed_rear": weighted and _coefficient(tf.e_physical[(rear, out.name)], n) != 0,
            "c": c_names,
            "feed": feed,
            "mask": group["mask"],
        }
        group["outputs"].append(entry)
        outputs.append(entry)
        if weighted:
            weighted_code[group["tag"]].append(statements)
        else:
            base.append(statements)
    base_code = shared_subexpressions(base, prefix="cse", renames=renames)
    for g in groups[1:]:
        code = shared_subexpressions(weighted_code[g["tag"]], prefix="cse", renames=renames)
        g["code"] = [statement for part in code for statement in part]
    parameters = [
        {"name": p.name, "c_name": C_PARAMETER_PREFIX + p.name, "unit": p.unit, "index": k}
        | {"c_domain": C_DOMAINS[p.domain]}
        for k, p in enumerate((*model.parameters, *road.parameters))
    ]
    return {
        "name": model.name,
        "title": model.title,
        "input": road.name,
        "order": n,
        "front": front,
        "rear": rear,
        "delay": f"{rear} lags by {road.delay[rear]} s",
        "weights": {"front": road.pattern[front], "rear": road.pattern[rear]},
        "parameters": parameters,
        "n_args": len(parameters) + 1,
        "outputs": outputs,
        "groups": [g for g in groups if g["outputs"]],
        "states": states,
        "a": [f"a{i}_{j}" if f"a{i}_{j}" in live else "0.0" for i in range(n) for j in range(n)],
        "b_front": [f"bf{i}" if f"bf{i}" in live else "0.0" for i in range(n)],
        "code": [statement for group in base_code for statement in group],
        "magnitude": magnitude_literals(derived),
    }


def road_manifest(derived: DerivedModel, road: DelayedInput) -> dict:
    """The manifest's entry for the road kernel: its name and what each result is."""
    front, rear, _ = _split(derived, road)
    return {
        "kernel": f"{derived.model.name}_{road.name}_mean_square",
        "input": road.name,
        "parameters": [p.name for p in road.parameters],
        "front": front,
        "rear": rear,
        "outputs": [out.name for out in derived.model.outputs],
    }
