"""The static equilibrium under gravity: each tyre's static load, each spring's carried mass.

Road holding compares a tyre's RMS dynamic load with its static load, and
the seed's damping ratio ``c_s = 2 zeta sqrt(k_s m_i)`` is taken on the mass
``m_i`` a spring carries.  Both follow from the equations, not from a list
of names: gravity adds ``-g`` to the derivative of each declared mass's
vertical velocity (positive up), and with the inputs at rest the state
settles where ``A x + g_vec = 0``.  Velocities are zero there; the
deflections give the loads.  Solved symbolically, once, at derive time: the
manifest carries each load as an expression of the parameters, which the
runtime evaluates over numpy arrays (``halfcar.expressions``).

A state matrix that is singular (a mode at ``s = 0``: more deflection
states than positions, as where four corners hold one rigid body) leaves
the equilibrium undetermined; such a model is refused here, naming the cause.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from derive.derivation import DerivedModel
from derive.state_space import ModelError, definitions, namespace, parse

GRAVITY = 9.81
"""Standard gravity [m/s^2], as the ride references take it; in the manifest for the runtime."""

# Gravity stays a symbol through the solve, so that it cancels exactly from
# the carried masses; its value goes into the tyre loads at the end.
_G = sp.Dummy("g", positive=True)


@dataclass(frozen=True)
class Statics:
    """A model's static equilibrium.

    Attributes
    ----------
    tyre_loads
        Tyre name -> its static load [N], compressive positive, in the parameters.
    carried_masses
        Damper name -> the mass [kg] its spring's static force holds up
        (the force over ``g``), for the dampers that name a spring.
    determinant
        ``D(0) = det(-A)``, zero exactly where the state matrix is singular at
        a point (a spring or tyre of zero stiffness): there the equilibrium,
        and so every static quantity, is undetermined.
    """

    tyre_loads: dict[str, sp.Expr]
    carried_masses: dict[str, sp.Expr]
    determinant: sp.Expr = sp.Integer(1)


def _gravity_column(derived: DerivedModel) -> sp.Matrix:
    """``g_vec``: ``-g`` in the row of each declared mass's velocity state."""
    states = [s.name for s in derived.model.states]
    column = sp.zeros(len(states), 1)
    for mass in derived.model.masses:
        column[states.index(mass.velocity)] += -_G
    return column


def _sample(derived: DerivedModel) -> dict[sp.Symbol, sp.Expr]:
    """Every parameter at its default (1 where it has none), to test for singularity and sign."""
    symbols = derived.symbols
    return {
        symbols[p.name]: sp.Float(1 if p.default is None else p.default)
        for p in derived.model.parameters
    }


def equilibrium(derived: DerivedModel) -> sp.Matrix:
    """The states at rest under gravity, ``x = -A^-1 g_vec``, in the parameters."""
    A = derived.state_space.A
    sample = _sample(derived)
    numeric = np.array(A.xreplace(sample).evalf(), dtype=float)
    if np.linalg.matrix_rank(numeric) < A.rows:
        raise ModelError(
            derived.model,
            "masses",
            "the state matrix is singular (a mode at s = 0), so the static equilibrium under "
            "gravity is not unique and no static load can be derived",
        )
    x = A.LUsolve(-_gravity_column(derived))
    return x.applyfunc(lambda e: sp.factor(sp.cancel(e)))


def _positive(derived: DerivedModel, what: str, expr: sp.Expr) -> sp.Expr:
    """``expr`` signed so that it is positive at the defaults; refused where it is zero there."""
    value = expr.xreplace({**_sample(derived), _G: sp.Float(GRAVITY)}).evalf()
    if value == 0:
        raise ModelError(
            derived.model,
            what,
            "carries no static load with gravity on the declared masses (declare the masses "
            "above it)",
        )
    return sp.factor(-expr) if value < 0 else expr


def statics(derived: DerivedModel) -> Statics:
    """Each tyre's static load and each spring's carried mass (see :class:`Statics`)."""
    model = derived.model
    if not model.masses and not model.tyres and not any(d.spring for d in model.dampers):
        return Statics({}, {})
    if not model.masses:
        raise ModelError(
            model, "masses", "none declared: tyre loads and spring loads need gravity on masses"
        )
    x = equilibrium(derived)
    states = [sp.Symbol(s.name, real=True) for s in model.states]
    at_rest = dict(zip(states, x, strict=True))
    loads = {}
    for tyre in model.tyres:
        row = derived.state_space.C[tyre.load]
        load = _positive(derived, f"tyre {tyre.name!r}", sp.factor(sp.cancel((row * x)[0, 0])))
        loads[tyre.name] = load.xreplace({_G: sp.Float(GRAVITY)})
    ns = namespace(model)
    scope = {**ns, **definitions(model, ns)}
    masses = {}
    for damper in model.dampers:
        if damper.spring is None:
            continue
        what = f"damper {damper.name!r} deflection"
        deflection = parse(model, what, damper.deflection, scope).xreplace(at_rest)
        carried = sp.factor(sp.cancel(ns[damper.spring] * deflection / _G))
        masses[damper.name] = _positive(derived, f"damper {damper.name!r} spring", carried)
    return Statics(loads, masses, sp.factor(derived.transfer.b[-1]))


def python_text(expr: sp.Expr) -> str:
    """``expr`` as the arithmetic the runtime evaluates (``+ - * / **``, names, numbers)."""
    return sp.sstr(expr, full_prec=False)
