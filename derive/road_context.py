"""A model's delayed input (a road under both axles) -> the template context of its road kernel.

The mean square of ``y = c x`` under ``v_in1 = p_f w(t)``, ``v_in2 = p_r w(t - tau)``
(``docs/model.md``, "The wheelbase delay") is

    S0 (p_f^2 J_f + p_r^2 J_r) + 2 p_f p_r S0 c expm(A tau) Y c^T

with ``J_f``, ``J_r`` the mean squares under each physical input alone and
``Y = 2 pi X_fr``, ``A X_fr + X_fr A^T + b_f b_r^T = 0``.  Everything in it
but the exponential is derived here, symbolically, as C: the denominator and
the physical numerators of every output (for ``J``), the numerators of every
state from each physical input (``Y_ij`` is the cross spectrum of state ``i``
driven from the front and state ``j`` from the rear, integrated by the Routh
table of ``D``), the state matrix ``A``, the output rows ``c`` and the delay
``tau``.  ``csrc/wheelbase_delay.h`` does the rest per point.
"""

from __future__ import annotations

import sympy as sp

from derive.c_code import cheapest_form, shared_subexpressions
from derive.declaration import DelayedInput
from derive.derivation import C_PARAMETER_PREFIX, DerivedModel
from derive.kernel_context import magnitude_literals
from derive.state_space import ModelError, namespace, parse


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


def road_context(derived: DerivedModel, road: DelayedInput) -> dict:
    """Template context of ``<model>_road.c`` (templates/road_kernel.c.j2)."""
    model, ss, tf, n = derived.model, derived.state_space, derived.transfer, derived.order
    front, rear, delay = _split(derived, road)
    groups: list[list[tuple[str, sp.Expr]]] = [
        [(f"d{k}", cheapest_form(coef)) for k, coef in enumerate(tf.d)],
        [("delay", delay)],
    ]
    numerators = []
    for y, out in enumerate(model.outputs):
        group, names = [], {}
        for side, u in (("f", front), ("r", rear)):
            coefs = tf.e_physical[(u, out.name)]
            names[side] = []
            for j, coef in enumerate(coefs):
                if coef == 0:
                    names[side].append("0.0")
                    continue
                target = f"n{side}{y}_{j}"
                group.append((target, cheapest_form(coef)))
                names[side].append(target)
        groups.append(group)
        numerators.append({"name": out.name, "front": names["f"], "rear": names["r"]})
    states = []
    for i, x in enumerate(model.states):
        group, names = [], {}
        for side, u in (("f", front), ("r", rear)):
            coefs = tf.e_state[(u, x.name)]
            names[side] = []
            for j, coef in enumerate(coefs):
                if coef == 0:
                    names[side].append("0.0")
                    continue
                target = f"s{side}{i}_{j}"
                group.append((target, cheapest_form(coef)))
                names[side].append(target)
        groups.append(group)
        states.append({"name": x.name, "front": names["f"], "rear": names["r"]})
    matrices = [(f"a{i}_{j}", ss.A[i, j]) for i in range(n) for j in range(n) if ss.A[i, j] != 0]
    for y, out in enumerate(model.outputs):
        row = ss.C[out.name]
        matrices += [(f"c{y}_{j}", row[0, j]) for j in range(n) if row[0, j] != 0]
    groups.append([(target, sp.cancel(expr)) for target, expr in matrices])
    code = shared_subexpressions(groups, prefix="cse", renames=_c_names(derived, road))
    live = {target for target, _ in matrices}
    parameters = [
        {"name": p.name, "c_name": C_PARAMETER_PREFIX + p.name, "unit": p.unit, "index": k}
        | {"positive": p.domain == "positive"}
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
        "outputs": numerators,
        "states": states,
        "a": [f"a{i}_{j}" if f"a{i}_{j}" in live else "0.0" for i in range(n) for j in range(n)],
        "c": [
            f"c{y}_{j}" if f"c{y}_{j}" in live else "0.0"
            for y in range(len(model.outputs))
            for j in range(n)
        ],
        "code": [statement for group in code for statement in group],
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
