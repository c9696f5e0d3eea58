"""The models the compiled kernels provide, as read from their manifest.

The classes that describe a model's parts (Parameter, InputType, Output, Case)
are the declaration's own (derive/declaration.py): their fields and docstrings
come from the manifest's ``schema``, so the runtime re-declares none of them.
"""

from __future__ import annotations

from dataclasses import dataclass, field, make_dataclass

import numpy as np

from halfcar.compiled import MANIFEST
from halfcar.expressions import evaluate, names
from halfcar.units import S0_UNIT


def _declared(kind: str, **members: object) -> type:
    """The runtime class of the declaration's class ``kind`` (derive/declaration.py).

    Its fields and docstring are the declaration's, read from the manifest, so
    they are written once; ``members`` adds what only the runtime needs.
    """
    spec = MANIFEST["schema"][kind]
    cls = make_dataclass(kind, spec["fields"], frozen=True, namespace=members)
    cls.__module__ = __name__
    cls.__doc__ = spec["doc"]
    return cls


def _required(self) -> bool:
    """True where the caller must give a value."""
    return self.default is None


Parameter = _declared("Parameter", required=property(_required))
InputType = _declared("InputType")
DelayedInput = _declared("DelayedInput")
Output = _declared("Output")
Case = _declared("Case")
Damper = _declared("Damper")
Mass = _declared("Mass")
Tyre = _declared("Tyre")


@dataclass(frozen=True)
class Model:
    """A model: its parameters, input types, outputs and order.

    Attributes
    ----------
    name, title, source
        Identity and provenance.
    order
        Order ``n`` of the transfer functions' shared denominator.
    parameters
        In the kernels' argument order.
    inputs
        Input types (the leading result axis), in order.
    delayed_inputs
        Inputs under which the physical inputs see one road at different
        times (``road`` of the half cars: the rear axle a wheelbase behind the
        front), with parameters of their own (``speed``).  Selected by name
        only: ``input=None`` means :attr:`inputs`.
    outputs
        Outputs (the second result axis), in order.
    cases
        The paper's named parameter sets, e.g. its damping cases.
    definition_hash
        SHA-256 of the model's declaration the kernels were derived from.
    magnitude_range
        ``(low, high)``: nonzero parameter magnitudes outside it give NaN,
        since the kernels could not rule out overflow or underflow
        (:mod:`halfcar.problems`).
    dampers, masses, tyres
        The declaration's roles: each semi-active damper (its parameters, the
        spring beside it, the output of its travel), each mass gravity acts
        on, each tyre (the output of its dynamic load).
    comfort
        The Wk-weighted output where the occupant sits (a seat, or the body
        where there is none), or None: the model's ISO 2631-1 comfort figure.
    road
        The input that is a road under the vehicle (an input type or a
        delayed input), or None.
    statics
        The manifest's static equilibrium: ``gravity`` [m/s^2], and per tyre
        its static load [N] and per damper its spring's carried mass [kg], as
        expressions of the parameters (:meth:`static_loads`, :meth:`carried_masses`).
    kernels, pairs, coefficient_layout, selection_kernels, delayed_kernels
        The manifest's contract with the compiled kernels: their names, the
        (input type, output) of each mean-square result, where the
        coefficient kernel writes each pair's ``a`` and the shared ``b``, the
        mean-square kernels of pair subsets (name, pair indices in their
        result order; the first is every pair), and per delayed input its
        kernel and the output of each of its results.
    """

    name: str
    title: str
    source: str
    order: int
    parameters: tuple[Parameter, ...]
    inputs: tuple[InputType, ...]
    outputs: tuple[Output, ...]
    cases: tuple[Case, ...]
    equations: tuple[str, ...]
    definition_hash: str
    magnitude_range: tuple[float, float]
    kernels: dict[str, str]
    pairs: tuple[tuple[str, str], ...]
    coefficient_layout: dict
    selection_kernels: tuple[tuple[str, tuple[int, ...]], ...]
    delayed_inputs: tuple[DelayedInput, ...] = ()
    delayed_kernels: dict = field(default_factory=dict)
    dampers: tuple[Damper, ...] = ()
    masses: tuple[Mass, ...] = ()
    tyres: tuple[Tyre, ...] = ()
    comfort: str | None = None
    road: str | None = None
    statics: dict = field(default_factory=dict)

    def pair_index(self, input_name: str, output_name: str) -> int:
        """The kernels' result index of (input type, output), from the manifest's layout."""
        return self.pairs.index((input_name, output_name))

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Parameter names in argument order."""
        return tuple(p.name for p in self.parameters)

    @property
    def input_names(self) -> tuple[str, ...]:
        """Input type names in result order."""
        return tuple(t.name for t in self.inputs)

    @property
    def delayed_names(self) -> tuple[str, ...]:
        """Delayed input names (``road`` of the half cars), selectable after :attr:`input_names`."""
        return tuple(d.name for d in self.delayed_inputs)

    def delayed(self, name: str) -> DelayedInput | None:
        """The delayed input called ``name``, or None if ``name`` is not one."""
        return next((d for d in self.delayed_inputs if d.name == name), None)

    def speed_parameter(self, input_name: str) -> str | None:
        """The parameter in m/s (the driving speed) that the delayed input ``input_name``
        takes, or None where ``input_name`` is an input type (no speed).

        Raises
        ------
        ValueError
            Where the delayed input has no speed, or several parameters in m/s.
        """
        road = self.delayed(input_name)
        if road is None:
            return None
        speeds = [p.name for p in road.parameters if p.unit == "m/s"]
        if len(speeds) != 1:
            raise ValueError(
                f"model {self.name!r}: the delayed input {input_name!r} takes "
                f"{len(speeds)} parameters in m/s, so none of them is its one speed"
            )
        return speeds[0]

    @property
    def output_names(self) -> tuple[str, ...]:
        """Output names in result order."""
        return tuple(y.name for y in self.outputs)

    @property
    def units(self) -> dict[str, str]:
        """The SI unit of every parameter (a delayed input's too), every output and ``S0``."""
        named = {p.name: p.unit for p in self.parameters} | {y.name: y.unit for y in self.outputs}
        own = {p.name: p.unit for d in self.delayed_inputs for p in d.parameters}
        return named | own | {"S0": S0_UNIT}

    @property
    def defaults(self) -> dict[str, float]:
        """Default values of the parameters that have one, by name."""
        return {p.name: p.default for p in self.parameters if p.default is not None}

    def static_loads(self, **params) -> dict[str, np.ndarray]:
        """Each tyre's static load [N] under gravity, compressive positive, by tyre name.

        Derived from the equations with gravity on every declared mass
        (``derive/statics.py``); ``params`` override the defaults and
        broadcast as numpy does.  Empty for a model without tyres.  NaN where
        a parameter is outside its domain (as for the mean squares) or the
        state matrix is singular (a zero stiffness: no unique equilibrium).
        """
        return self._static("tyre_loads", params)

    def carried_masses(self, **params) -> dict[str, np.ndarray]:
        """The mass [kg] each damper's spring carries at rest, by damper name.

        The spring's static force over ``g``, for the dampers that declare a
        spring; ``params`` as for :meth:`static_loads`.
        """
        return self._static("carried_masses", params)

    def _static(self, kind: str, params: dict) -> dict[str, np.ndarray]:
        """The manifest's static ``kind`` evaluated at ``params`` over the defaults."""
        unknown = sorted(set(params) - set(self.parameter_names))
        if unknown:
            raise TypeError(
                f"unknown parameters {', '.join(unknown)} for model {self.name!r}; "
                f"valid: {', '.join(self.parameter_names)}"
            )
        values = {**self.defaults, **params}
        found = {}
        for name, text in self.statics.get(kind, {}).items():
            try:
                found[name] = evaluate(text, values)
            except KeyError as exc:
                raise TypeError(f"model {self.name!r}: {exc.args[0]}") from None
        if not found:
            return found
        undefined = self._outside_statics(values)
        return {name: np.where(undefined, np.nan, value) for name, value in found.items()}

    def _outside_statics(self, values: dict) -> np.ndarray:
        """True where no static equilibrium is defined: a parameter outside its domain
        (``halfcar.problems``' rules) or a singular state matrix.  A parameter not
        given (a damper's, which no static load depends on) is not checked."""
        determinant = self.statics["determinant"]
        undefined = np.asarray(False)
        if names(determinant) <= set(values):
            undefined = np.asarray(evaluate(determinant, values) == 0)
        for p in self.parameters:
            if p.name not in values:
                continue
            x = np.asarray(values[p.name], dtype=float)
            bad = ~np.isfinite(x)
            if p.domain == "positive":
                bad |= ~(x > 0)
            elif p.domain == "nonnegative":
                bad |= ~(x >= 0)
            undefined = undefined | bad
        return undefined

    def markdown(self) -> str:
        """The derived equations as Markdown with ``$$`` math (generated/<model>.md)."""
        return _document(self.name, latex=False)

    def latex(self) -> str:
        """The derived equations as a standalone LaTeX document (generated/<model>.tex)."""
        return _document(self.name, latex=True)

    def _repr_markdown_(self) -> str:  # Jupyter shows the equations
        return self.markdown()

    def case(self, name: str) -> Case:
        """The named case; ``ValueError`` listing the valid names otherwise."""
        for case in self.cases:
            if case.name == name:
                return case
        valid = ", ".join(c.name for c in self.cases) or "none"
        raise ValueError(f"model {self.name!r} has no case {name!r}; valid cases: {valid}")


def _document(name: str, latex: bool) -> str:
    from halfcar.compiled import ffi, lib

    text = lib.halfcar_document(name.encode(), int(latex))
    if text == ffi.NULL:  # pragma: no cover - every manifest model has a document
        raise KeyError(f"no equations document for model {name!r}")
    return ffi.string(text).decode()


def _build(name: str, entry: dict) -> Model:
    return Model(
        name=name,
        title=entry["title"],
        source=entry["source"],
        order=entry["order"],
        parameters=tuple(Parameter(**p) for p in entry["parameters"]),
        inputs=tuple(
            InputType(**{**t, "pattern": dict(t["pattern"])}) for t in entry["input_types"]
        ),
        outputs=tuple(Output(**y) for y in entry["outputs"]),
        cases=tuple(Case(**{**c, "values": dict(c["values"])}) for c in entry["cases"]),
        equations=tuple(entry["equations"]),
        definition_hash=entry["definition_hash"],
        magnitude_range=(entry["magnitude_range"]["low"], entry["magnitude_range"]["high"]),
        kernels=dict(entry["kernels"]),
        pairs=tuple((t, y) for t, y in entry["layout"]["mean_square"]),
        coefficient_layout=dict(entry["layout"]["coefficients"]),
        selection_kernels=tuple(
            (k["kernel"], tuple(k["pairs"])) for k in entry["selection_kernels"]
        ),
        delayed_inputs=tuple(
            DelayedInput(
                **{
                    **d,
                    "pattern": dict(d["pattern"]),
                    "delay": dict(d["delay"]),
                    "parameters": tuple(Parameter(**p) for p in d["parameters"]),
                }
            )
            for d in entry.get("delayed_inputs", ())
        ),
        delayed_kernels={name: dict(k) for name, k in entry.get("delayed", {}).items()},
        dampers=tuple(Damper(**d) for d in entry["dampers"]),
        masses=tuple(Mass(**w) for w in entry["masses"]),
        tyres=tuple(Tyre(**t) for t in entry["tyres"]),
        comfort=entry["comfort"],
        road=entry["road"],
        statics=entry["statics"],
    )


_MODELS: dict[str, Model] = {name: _build(name, e) for name, e in MANIFEST["models"].items()}


def models() -> tuple[str, ...]:
    """Names of the available models, in the order they were generated."""
    return tuple(_MODELS)


def model(name: str | Model) -> Model:
    """The model called ``name`` (a :class:`Model` passes through).

    Raises
    ------
    ValueError
        If there is no such model; the message lists the valid names.
    TypeError
        If ``name`` is neither a str nor a :class:`Model`.
    """
    if isinstance(name, Model):
        return name
    if not isinstance(name, str):
        raise TypeError(f"model must be a model name (str), got {type(name).__name__}")
    try:
        return _MODELS[name]
    except KeyError:
        raise ValueError(f"unknown model {name!r}; valid models: {', '.join(_MODELS)}") from None
