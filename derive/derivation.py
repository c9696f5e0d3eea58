"""A model declaration -> everything the templates need, derived symbolically.

``derive_model`` runs the generic derivation of the paper's Section 2 for any
declared linear model: equations of motion -> state space -> transfer
functions ``N(s)/D(s)`` -> ``a``/``b`` coefficients of ``|H|^2`` (Eq. 7) ->
closed-form mean square (Eq. 16 at order 4; Astrom's recursion in the kernels
above it, which needs only ``b`` and the numerators).
"""

from __future__ import annotations

import keyword
import re
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import sympy as sp

from derive import spectral
from derive.declaration import Model
from derive.state_space import ModelError, StateSpace, state_space
from derive.transfer import TransferFunctions, transfer_functions
from derive.weightings import WEIGHTINGS, Weighting

_IDENTIFIER = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
# The generated C names every parameter with this prefix (and nothing else
# it declares starts so), so a parameter named like a local of a template
# (``d``, ``i``, ``scale``, ``w1``) or a C keyword cannot collide with it.
C_PARAMETER_PREFIX = "p_"

# Each parameter domain's name in csrc/admissible.h, for the kernels' domain tables.
C_DOMAINS = {"positive": "HC_POSITIVE", "nonnegative": "HC_NONNEGATIVE", "real": "HC_REAL"}

# Keyword arguments of the runtime API (halfcar.mean_square, rms, sweep,
# coefficients), which a parameter passed as **params must not shadow.
API_KEYWORDS = (
    "model",
    "input",
    "output",
    "S0",
    "out",
    "threads",
    "errors",
    "chunks",
    "progress",
)


# A model's header is generated/<name>.h: no name of a hand-written or shared
# header may be a model's.
RESERVED_FILE_NAMES = frozenset(
    path.stem for path in (Path(__file__).resolve().parent.parent / "csrc").glob("*.h")
) | {"halfcar_kernels", "documents", "manifest"}


@dataclass(frozen=True)
class DerivedModel:
    """A model with its state space and transfer functions.

    Attributes
    ----------
    model
        The declaration.
    state_space
        Symbolic ``A``, ``B`` per input type and ``C`` per output.
    transfer
        Denominator ``b`` and numerators ``c`` of every transfer function.
    """

    model: Model
    state_space: StateSpace
    transfer: TransferFunctions

    @property
    def order(self) -> int:
        """The order ``n`` of the shared denominator."""
        return self.model.order

    @property
    def pairs(self) -> list[tuple[str, str]]:
        """(input type, output) pairs, input-type major: the kernels' result order."""
        return [(t.name, y.name) for t in self.model.input_types for y in self.model.outputs]

    @property
    def unweighted_pairs(self) -> list[tuple[str, str]]:
        """The pairs whose ``|H|^2`` is over ``D(s)`` alone (no ISO 2631-1 weighting), in order."""
        return [pair for pair in self.pairs if self.weighting(pair[1]) is None]

    def a(self, pair: tuple[str, str]) -> tuple[sp.Expr, ...]:
        """``a_1..a_n`` of ``|H(jw)|^2`` for one unweighted pair, in the parameters."""
        if self.weighting(pair[1]) is not None:
            raise ValueError(f"{pair[1]} is weighted: its |H|^2 is not over D(s) alone")
        return spectral.a_from_c(self.transfer.c[pair])

    def weighting(self, output: str) -> Weighting | None:
        """The ISO 2631-1 weighting of ``output``, or None for a raw output."""
        name = next(y.weighting for y in self.model.outputs if y.name == output)
        return None if name is None else WEIGHTINGS[name]

    @property
    def weightings(self) -> list[Weighting]:
        """The weightings the model's outputs use, in order of first use."""
        names = dict.fromkeys(y.weighting for y in self.model.outputs if y.weighting)
        return [WEIGHTINGS[name] for name in names]

    @cached_property
    def symbols(self) -> dict[str, sp.Symbol]:
        """Parameter symbols by name."""
        return {str(s): s for s in self.state_space.parameters}

    @property
    def closed_form(self) -> bool:
        """True where the kernels evaluate the closed form (order <= 4), else Astrom's recursion."""
        return spectral.closed_form(self.order)

    def integral(self, pair: tuple[str, str]) -> sp.Expr:
        """``integral |H(jw)|^2 dw`` over the real line, in the parameters.

        The closed form, for orders up to 4 only: above, it is not formed.
        """
        if not self.closed_form:
            raise ValueError(f"order {self.order}: no closed form is derived above order 4")
        P, Q = spectral.integral(self.a(pair), self.transfer.b)
        return sp.pi * P / Q


def _check_names(model: Model) -> None:
    groups = {
        "parameter": [p.name for p in model.parameters],
        "state": [s.name for s in model.states],
        "input": [u.name for u in model.inputs],
        "input type": [t.name for t in model.input_types],
        "output": [y.name for y in model.outputs],
        "case": [c.name for c in model.cases],
    }
    if not _IDENTIFIER.match(model.name) or keyword.iskeyword(model.name):
        raise ModelError(model, "name", "must be an identifier")
    if model.name in RESERVED_FILE_NAMES:
        raise ModelError(
            model, "name", "is a header's name in csrc/ or generated/; its own would shadow it"
        )
    for group, names in groups.items():
        for name in names:
            if not _IDENTIFIER.match(name) or keyword.iskeyword(name):
                raise ModelError(model, f"{group} {name!r}", "must be an identifier")
        duplicated = sorted({n for n in names if names.count(n) > 1})
        if duplicated:
            raise ModelError(model, f"{group}s", f"duplicated names {duplicated}")
        if not names and group not in ("case",):
            raise ModelError(model, f"{group}s", "none declared")
    for p in model.parameters:
        if p.domain not in C_DOMAINS:
            raise ModelError(
                model,
                f"parameter {p.name!r}",
                f"unknown domain {p.domain!r}; valid: {', '.join(C_DOMAINS)}",
            )
    for name in groups["parameter"]:
        if name in API_KEYWORDS:
            raise ModelError(
                model,
                f"parameter {name!r}",
                f"collides with the keyword argument {name}= of halfcar.mean_square, rms, "
                "coefficients and sweep, so it could never be passed; rename it",
            )
    symbol_names = groups["parameter"] + groups["state"] + groups["input"]
    clashes = sorted({n for n in symbol_names if symbol_names.count(n) > 1})
    clashes += sorted(n for n in symbol_names + list(model.definitions) if n == "dot")
    if clashes:
        raise ModelError(model, "names", f"reserved or shared between kinds: {clashes}")
    for out in model.outputs:
        if out.weighting is not None and out.weighting not in WEIGHTINGS:
            raise ModelError(
                model,
                f"output {out.name!r}",
                f"unknown weighting {out.weighting!r}; ISO 2631-1 gives {', '.join(WEIGHTINGS)}",
            )
    known = set(groups["parameter"])
    for case in model.cases:
        unknown = sorted(set(case.values) - known)
        if unknown:
            raise ModelError(model, f"case {case.name}", f"unknown parameters {unknown}")


def _check_roles(model: Model) -> None:
    """Every role names something of the model's that can play it (derive.declaration.Model)."""
    parameters = {p.name for p in model.parameters}
    states = {s.name for s in model.states}
    outputs = {y.name: y for y in model.outputs}
    raw = {name for name, y in outputs.items() if y.weighting is None}
    inputs = {t.name for t in model.input_types}
    delayed = {d.name for d in model.delayed_inputs}

    def need(what: str, name: str | None, valid: set[str], kind: str) -> None:
        if name is not None and name not in valid:
            listed = ", ".join(sorted(valid)) or "none"
            raise ModelError(model, what, f"{name!r} is not {kind} (valid: {listed})")

    if inputs & delayed:
        raise ModelError(
            model,
            "inputs",
            f"{sorted(inputs & delayed)} name both an input type and a delayed input; "
            "an input name must say which it is",
        )
    need("road", model.road, inputs | delayed, "an input type or a delayed input")
    for road in model.delayed_inputs:
        speeds = [p.name for p in road.parameters if p.unit == "m/s"]
        if len(speeds) != 1:
            raise ModelError(
                model,
                f"delayed input {road.name!r}",
                f"takes {len(speeds)} parameters in m/s; it must take one, its driving speed",
            )
    wk = {name for name, y in outputs.items() if y.weighting == "Wk"}
    need(
        "comfort",
        model.comfort,
        wk,
        "a Wk-weighted output (ISO 2631-1 measures seated comfort by Wk)",
    )
    for group, roles in (("mass", model.masses), ("tyre", model.tyres), ("damper", model.dampers)):
        names = [r.name for r in roles]
        duplicated = sorted({n for n in names if names.count(n) > 1})
        if duplicated:
            raise ModelError(model, f"{group}s", f"duplicated names {duplicated}")
    for mass in model.masses:
        need(f"mass {mass.name!r}", mass.parameter, parameters, "a parameter")
        need(f"mass {mass.name!r} velocity", mass.velocity, states, "a state")
    velocities = [mass.velocity for mass in model.masses]
    shared = sorted({v for v in velocities if velocities.count(v) > 1})
    if shared:
        raise ModelError(model, "masses", f"two masses move with the same state {shared}")
    for tyre in model.tyres:
        need(f"tyre {tyre.name!r} load", tyre.load, raw, "an unweighted output")
    domains = {p.name: p.domain for p in model.parameters}
    for damper in model.dampers:
        need(f"damper {damper.name!r}", damper.c_on, parameters, "a parameter")
        need(f"damper {damper.name!r}", damper.c_off, parameters, "a parameter")
        for name in (damper.c_on, damper.c_off):
            if domains[name] == "real":
                raise ModelError(
                    model,
                    f"damper {damper.name!r}",
                    f"{name} is declared with domain 'real'; a damper's coefficient is a "
                    "dissipation: declare it 'nonnegative' (NaN below 0)",
                )
        need(f"damper {damper.name!r} spring", damper.spring, parameters, "a parameter")
        need(f"damper {damper.name!r} travel", damper.travel, raw, "an unweighted output")


def derive_model(model: Model) -> DerivedModel:
    """Derive ``model``'s state space and transfer functions.

    Raises
    ------
    ModelError
        Naming the model and the equation or output at fault, if the model is
        not linear, not strictly proper, of another order than declared, or
        badly named.
    """
    _check_names(model)
    ss = state_space(model)
    _check_roles(model)
    return DerivedModel(model=model, state_space=ss, transfer=transfer_functions(model, ss))
