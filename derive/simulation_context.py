"""A derived model -> its state space at one parameter point, as C, for the simulator.

The time-domain simulator (:mod:`halfcar.simulation`) needs each model's
``A``, ``B`` (per physical input) and ``C`` (per output) at given parameter
values, and for the on-off law of paper Eq. 5 each damper's structure: the
body corner's velocity ``v_1``, the deflection across it, and its rate, the
relative velocity ``v_12 = dot(deflection)``.  They are derived here once,
symbolically, checked against the equations of motion, and rendered by
``templates/state_space.c.j2`` as ``<model>_state_space()``, so the runtime
needs no SymPy.

Each row is a linear form in the states (``n`` entries, row major); the
relative velocity has in addition a row over the physical inputs: in a model
whose suspension stands directly on the road input (the seed's 2-DOF half
car) ``v_12`` contains the white input velocity itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive.c_code import c_expression
from derive.declaration import Damper
from derive.derivation import DerivedModel
from derive.state_space import ModelError, namespace, parse

# Parameters appear in the generated C as p_<name>, so that no parameter name
# can collide with the function's own locals (params, A, B, ...).
C_PREFIX = "p_"


@dataclass(frozen=True)
class DamperRows:
    """One damper's structure as symbolic rows (functions of the parameters).

    Attributes
    ----------
    damper
        Its declaration.
    corner
        ``1 x n``: ``v_1 = corner x``, the body corner's absolute velocity.
    deflection
        ``1 x n``: the deflection across the damper, ``deflection x``.
    relative
        ``1 x n`` and ``relative_input`` ``1 x m``: ``v_12 = relative x +
        relative_input u``, the deflection's rate.
    """

    damper: Damper
    corner: sp.Matrix
    deflection: sp.Matrix
    relative: sp.Matrix
    relative_input: sp.Matrix

    @property
    def feeds_input(self) -> bool:
        """True where ``v_12`` contains an input velocity (no wheel between)."""
        return any(entry != 0 for entry in self.relative_input)


def _state_row(derived: DerivedModel, what: str, text: str) -> sp.Matrix:
    """``text`` (linear in the states, no inputs) as a ``1 x n`` row."""
    model = derived.model
    ns = namespace(model)
    expr = sp.expand(parse(model, what, text, ns))
    states = [ns[s.name] for s in model.states]
    inputs = [ns[u.name] for u in model.inputs]
    row = [sp.diff(expr, x) for x in states]
    rest = sp.expand(expr - sum(c * x for c, x in zip(row, states, strict=True)))
    if rest != 0 or any(c.has(*states, *inputs) for c in row):
        raise ModelError(model, what, f"must be linear in the states alone: {text!r}")
    return sp.Matrix([row])


def _check_force_law(derived: DerivedModel, rows: DamperRows) -> sp.Matrix:
    """Raise unless the equations use the damper as declared; the column ``g`` its force
    enters the state derivatives by.

    ``f = A x + B u`` must depend on ``c_on`` as ``g v_1`` and on ``c_off`` as
    ``-g (v_1 - v_12)`` for one column ``g`` free of both, so that setting
    ``c_on = c_off = c`` gives the force ``c v_12`` of paper Eq. 5.
    """
    model, ss = derived.model, derived.state_space
    d = rows.damper
    symbols = derived.symbols
    what = f"damper {d.name}"
    for name in (d.c_on, d.c_off):
        if name not in symbols:
            raise ModelError(model, what, f"{name!r} is not a parameter")
    c_on, c_off = symbols[d.c_on], symbols[d.c_off]
    B = sp.Matrix.hstack(*ss.B_physical.values())
    dA_on, dB_on = ss.A.diff(c_on), B.diff(c_on)
    pivot = next((j for j, v in enumerate(rows.corner) if v != 0), None)
    if pivot is None:
        raise ModelError(model, what, "its corner velocity is identically zero")
    g = (dA_on[:, pivot] / rows.corner[pivot]).applyfunc(sp.cancel)
    expected_off_a = -g * (rows.corner - rows.relative)
    expected_off_b = g * rows.relative_input
    residuals = [
        dA_on - g * rows.corner,
        dB_on,
        ss.A.diff(c_off) - expected_off_a,
        B.diff(c_off) - expected_off_b,
    ]
    consistent = all(r.applyfunc(sp.simplify).is_zero_matrix for r in residuals)
    if not consistent or g.has(c_on, c_off) or g.is_zero_matrix:
        raise ModelError(
            model,
            what,
            f"the equations do not use it as F = ... + {d.c_on} v_1 - {d.c_off} (v_1 - v_12) "
            f"with v_1 = {d.corner_velocity} and v_12 = dot({d.deflection})",
        )
    return g


def _check_spring_and_travel(derived: DerivedModel, rows: DamperRows, g: sp.Matrix) -> None:
    """Raise unless the damper's declared spring acts beside it and its travel output is
    its deflection.

    The spring ``k`` must enter the state derivatives as ``g k s`` (the same
    column as the damper's force, times its deflection row ``s``), so that the
    damping ratio taken on it is the one of that suspension; the travel
    output's row must be ``s`` or ``-s``.
    """
    model, ss, d = derived.model, derived.state_space, rows.damper
    if d.spring is not None:
        spring = derived.symbols[d.spring]
        residual = (ss.A.diff(spring) - g * rows.deflection).applyfunc(sp.simplify)
        if not residual.is_zero_matrix:
            raise ModelError(
                model,
                f"damper {d.name} spring",
                f"the equations do not use {d.spring} as F = {d.spring} {d.deflection} + ... "
                "in the damper's force: it is not the spring beside this damper",
            )
    if d.travel is not None:
        row = ss.C[d.travel]
        if not any((row - sign * rows.deflection).is_zero_matrix for sign in (1, -1)):
            raise ModelError(
                model,
                f"damper {d.name} travel",
                f"the output {d.travel!r} is not the damper's deflection {d.deflection}",
            )


def damper_rows(derived: DerivedModel) -> list[DamperRows]:
    """Every declared damper's rows, checked against the equations of motion.

    Raises
    ------
    ModelError
        If a corner velocity or deflection is not linear in the states, a
        coefficient is not a parameter, or the equations do not use the
        damper by the linear skyhook law of ``docs/model.md``.
    """
    ss = derived.state_space
    B = sp.Matrix.hstack(*ss.B_physical.values())
    result = []
    names = [d.name for d in derived.model.dampers]
    if len(set(names)) != len(names):
        raise ModelError(derived.model, "dampers", f"duplicated names {names}")
    for d in derived.model.dampers:
        corner = _state_row(derived, f"damper {d.name} corner velocity", d.corner_velocity)
        deflection = _state_row(derived, f"damper {d.name} deflection", d.deflection)
        rows = DamperRows(
            damper=d,
            corner=corner,
            deflection=deflection,
            relative=(deflection * ss.A).applyfunc(sp.cancel),
            relative_input=(deflection * B).applyfunc(sp.cancel),
        )
        _check_spring_and_travel(derived, rows, _check_force_law(derived, rows))
        result.append(rows)
    return result


def _entries(matrix: sp.Matrix) -> list[sp.Expr]:
    return [matrix[i, j] for i in range(matrix.rows) for j in range(matrix.cols)]


def simulated_outputs(derived: DerivedModel) -> list[str]:
    """The outputs the simulator computes, rows ``y = C x``: the raw ones.

    A weighted output (ISO 2631-1) is the raw response through a filter with
    states of its own, which the simulator does not carry.
    """
    return [y.name for y in derived.model.outputs if y.weighting is None]


def simulation_context(derived: DerivedModel) -> dict:
    """Template context of ``<model>_state_space.c``: C statements filling each array."""
    model, ss = derived.model, derived.state_space
    rows = damper_rows(derived)
    B = sp.Matrix.hstack(*ss.B_physical.values())
    C = sp.Matrix.vstack(*(ss.C[name] for name in simulated_outputs(derived)))
    arrays: list[tuple[str, list[sp.Expr]]] = [
        ("A", _entries(ss.A)),
        ("B", _entries(B)),
        ("C", _entries(C)),
    ]
    for name, attribute in (
        ("corner", "corner"),
        ("deflection", "deflection"),
        ("relative", "relative"),
        ("relative_input", "relative_input"),
    ):
        arrays.append((name, [e for r in rows for e in _entries(getattr(r, attribute))]))
    # Every output's raw response y = C x + D u (a weighted output's before its
    # weighting, fed through where the raw one is), for halfcar.frequency_response.
    outputs = [y.name for y in model.outputs]
    arrays.append(("output_C", _entries(sp.Matrix.vstack(*(ss.C[y] for y in outputs)))))
    arrays.append(("output_D", _entries(sp.Matrix.vstack(*(ss.D[y] for y in outputs)))))
    prefixed = {s: sp.Symbol(C_PREFIX + str(s)) for s in ss.parameters}
    flat = [
        (name, k, sp.cancel(e).xreplace(prefixed)) for name, es in arrays for k, e in enumerate(es)
    ]
    live = [(name, k, e) for name, k, e in flat if e != 0]
    temporaries, reduced = sp.cse(
        [e for _, _, e in live], symbols=sp.numbered_symbols("t"), order="canonical"
    )
    assignments = [{"target": str(t), "value": c_expression(v)} for t, v in temporaries]
    stores = [
        {"target": f"{name}[{k}]", "value": c_expression(e)}
        for (name, k, _), e in zip(live, reduced, strict=True)
    ]
    return {
        "name": model.name,
        "title": model.title,
        "order": model.order,
        "parameters": [
            {"c_name": C_PREFIX + p.name, "index": i, "name": p.name}
            for i, p in enumerate(model.parameters)
        ],
        "sizes": {name: len(es) for name, es in arrays},
        "temporaries": assignments,
        "stores": stores,
        "derivatives": _derivatives(ss.parameters, prefixed, dict(arrays)),
    }


# The arrays whose derivatives halfcar.gradient needs: the state equation and
# every output's raw response.
DIFFERENTIATED = ("A", "B", "output_C", "output_D")


def _derivatives(parameters, prefixed: dict, arrays: dict[str, list[sp.Expr]]) -> dict:
    """``<model>_state_space_derivatives``: d(array)/d(parameter k) at entry ``k * size + i``.

    Exact (SymPy differentiates each entry), for :func:`halfcar.gradient`.
    """
    live = []
    for name in DIFFERENTIATED:
        size = len(arrays[name])
        for k, symbol in enumerate(parameters):
            for i, e in enumerate(arrays[name]):
                derivative = sp.cancel(sp.diff(e, symbol))
                if derivative != 0:
                    live.append((f"d{name}[{k * size + i}]", derivative.xreplace(prefixed)))
    temporaries, reduced = sp.cse(
        [e for _, e in live], symbols=sp.numbered_symbols("t"), order="canonical"
    )
    return {
        "arrays": [
            {"name": f"d{name}", "size": len(arrays[name]) * len(parameters)}
            for name in DIFFERENTIATED
        ],
        "temporaries": [{"target": str(t), "value": c_expression(v)} for t, v in temporaries],
        "stores": [
            {"target": target, "value": c_expression(e)}
            for (target, _), e in zip(live, reduced, strict=True)
        ],
    }


def simulation_manifest(derived: DerivedModel) -> dict:
    """The manifest's ``simulation`` entry: the function, array sizes and damper rules."""
    rows = damper_rows(derived)
    model = derived.model
    return {
        "state_space": f"{model.name}_state_space",
        "n_inputs": len(model.inputs),
        "n_outputs": len(simulated_outputs(derived)),
        "outputs": simulated_outputs(derived),
        "dampers": [
            {
                "name": r.damper.name,
                "c_on": r.damper.c_on,
                "c_off": r.damper.c_off,
                "relative_velocity": sp.sstr(
                    (r.relative * sp.Matrix([sp.Symbol(s.name) for s in model.states]))[0]
                    + (r.relative_input * sp.Matrix([sp.Symbol(u.name) for u in model.inputs]))[0]
                ),
                "relative_velocity_feeds_input": r.feeds_input,
            }
            for r in rows
        ],
    }
