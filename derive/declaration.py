"""The data a model is declared with.

A model is plain data: names, units, descriptions, defaults and its linear
equations of motion written as text the way ``docs/model.md`` writes them.  Nothing
here knows SymPy; :mod:`derive.state_space` turns the text into matrices.  The
declaration is the project's single source of truth for parameter names,
symbols, units, defaults and descriptions: the manifest, the C kernels, the
runtime API and the documentation are all generated from it.

Equation syntax
---------------
Each equation is a string ``"lhs = rhs"`` in SymPy syntax.  The time derivative
of a state ``x`` is written ``dot(x)``.  Names that may appear are the model's
parameters, states, physical inputs and its named ``definitions`` (auxiliary
quantities such as suspension forces, substituted before anything else).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field
from typing import Literal

Domain = Literal["positive", "nonnegative", "real"]


@dataclass(frozen=True)
class Parameter:
    """A physical parameter of a model.

    Parameters
    ----------
    name
        Identifier used in the Python API and in C (``m_s``).
    symbol
        LaTeX symbol (``m_s``, ``I_{yy}``).
    unit
        SI unit as text (``kg``, ``N s/m``).
    description
        One line saying what it is.
    default
        Default value in ``unit``, or ``None`` when the user must give it.
    domain
        ``"positive"``: values <= 0 are outside the model (result NaN).
        ``"nonnegative"``: values < 0 are (a damper's coefficient: a dissipation).
        ``"real"``: any finite value is admitted; stability decides the result.
    """

    name: str
    symbol: str
    unit: str
    description: str
    default: float | None = None
    domain: Domain = "real"


@dataclass(frozen=True)
class State:
    """A state variable: ``name`` as used in the equations, with its meaning."""

    name: str
    symbol: str
    unit: str
    description: str


@dataclass(frozen=True)
class PhysicalInput:
    """An input signal entering the equations of motion (``v_in1``)."""

    name: str
    symbol: str
    unit: str
    description: str


@dataclass(frozen=True)
class InputType:
    """A way of driving the physical inputs from one scalar white noise ``v_in``.

    ``pattern`` maps each physical input to its multiple of ``v_in``; inputs not
    named are zero.  The paper's heave input is ``{"v_in1": 1, "v_in2": 1}``.
    """

    name: str
    description: str
    pattern: dict[str, int]


@dataclass(frozen=True)
class DelayedInput:
    """A road under the axles: the physical inputs see one white profile at different times.

    ``pattern`` maps each physical input to its multiple of the road velocity
    ``w``, as for :class:`InputType`; ``delay`` maps a physical input to the
    time in s by which it lags (an expression of the model's parameters and
    of ``parameters``), the others lag by nothing: ``v_in2(t) = w(t - tau)``
    with ``tau = (l_f + l_r)/speed`` for a half car's rear axle.  The mean
    square is not rational in the parameters: it takes the state matrix's
    exponential over ``tau`` (``docs/model.md``, "The wheelbase delay").
    ``parameters`` are those of the input alone (``speed``), given only when
    this input is evaluated.
    """

    name: str
    description: str
    pattern: dict[str, int]
    delay: dict[str, str]
    parameters: tuple[Parameter, ...] = ()


@dataclass(frozen=True)
class Output:
    """A response: a linear combination of states, written as an expression.

    ``weighting`` names the ISO 2631-1 frequency weighting applied to the
    response (``Wk``, ``Wd``, ``We``, ``Wf``), or is ``None`` for the raw
    response.  A weighted output's transfer function is the weighting's times
    the raw one's; as every weighting is strictly proper, the raw response may
    then have feed-through from the input (paper Eq. 1-2's accelerations).
    ``derive.weightings.weighted`` declares one from its raw output.
    """

    name: str
    expression: str
    symbol: str
    unit: str
    description: str
    weighting: str | None = None


@dataclass(frozen=True)
class Damper:
    """A semi-active damper: the coefficients it switches between and where it acts.

    One declaration serves both damper laws of the source paper.  The linear
    (linearised skyhook) law the equations are written with,
    ``F = ... + c_on v_corner - c_off (v_corner - v_12)``, and the on-off law
    of paper Eq. 5, ``F = ... + c v_12`` with ``c = c_on`` where
    ``v_corner v_12 >= 0`` and ``c = c_off`` otherwise.  The pipeline checks
    the equations against this declaration: the force's derivative in
    ``c_on`` must be a column times ``v_corner`` and in ``c_off`` the same
    column times ``-(v_corner - v_12)``.

    Attributes
    ----------
    name
        Identifier (``front``).
    c_on, c_off
        Names of the parameters of its on-state and off-state damping.
    corner_velocity
        The absolute vertical velocity of the body where the damper acts, as
        an expression in the states (``x1 - l_f*x2``); ``v_1`` of Eq. 5.
    deflection
        The damper's deflection as an expression in the states (``x3``): its
        time derivative is the relative velocity ``v_12`` across it.
    spring
        The stiffness parameter of the spring beside it (``k_s1``), or None:
        the damping ratio ``c_s = 2 zeta sqrt(k m)`` is taken on it and on the
        mass ``m`` its static force carries (derived, :mod:`derive.statics`).
    travel
        The output that reports this suspension's deflection (its travel), or None.
    """

    name: str
    c_on: str
    c_off: str
    corner_velocity: str
    deflection: str
    spring: str | None = None
    travel: str | None = None


@dataclass(frozen=True)
class Mass:
    """A body gravity acts on: static loads follow from these (:mod:`derive.statics`).

    Attributes
    ----------
    name
        What it is (``body``, ``front wheel``, ``occupant``).
    parameter
        The name of its mass parameter (``m_s``).
    velocity
        The state that is the absolute vertical velocity of its centre of
        gravity, positive up (``x1``): gravity adds ``-g`` to its derivative.
    """

    name: str
    parameter: str
    velocity: str


@dataclass(frozen=True)
class Tyre:
    """A tyre: where the car meets the road, for road holding.

    Attributes
    ----------
    name
        Its position (``front``, ``rear``, ``corner``), as its damper's where it has one.
    load
        The output that is its dynamic force in N (``front_tyre_load``); its
        static load is derived from the equations with gravity on every
        declared :class:`Mass`.
    """

    name: str
    load: str


@dataclass(frozen=True)
class Case:
    """A named set of parameter values the source paper uses (a damping case)."""

    name: str
    description: str
    values: dict[str, float]


@dataclass(frozen=True)
class Model:
    """A linear model declared as data; see the module docstring for the syntax.

    Besides its equations, a model says what each thing is (its roles), and
    every command, report and test reads them rather than names: its
    ``dampers`` (with the spring beside each and the output of its travel),
    its ``masses`` (what gravity acts on), its ``tyres`` (which output is
    whose dynamic load), ``comfort`` (the Wk-weighted output where the
    occupant sits: the seat, or the body where there is none) and ``road``
    (the input that is a road under the vehicle: an input type or a delayed
    input).
    """

    name: str
    title: str
    source: str
    order: int
    parameters: tuple[Parameter, ...]
    states: tuple[State, ...]
    inputs: tuple[PhysicalInput, ...]
    input_types: tuple[InputType, ...]
    outputs: tuple[Output, ...]
    equations: tuple[str, ...]
    definitions: dict[str, str] = field(default_factory=dict)
    cases: tuple[Case, ...] = ()
    dampers: tuple[Damper, ...] = ()
    delayed_inputs: tuple[DelayedInput, ...] = ()
    masses: tuple[Mass, ...] = ()
    tyres: tuple[Tyre, ...] = ()
    comfort: str | None = None
    road: str | None = None

    def to_dict(self) -> dict:
        """The declaration as JSON-ready data, in declaration order."""
        return asdict(self)

    def definition_hash(self) -> str:
        """SHA-256 of the canonical JSON of the declaration.

        Any edit to the declaration (an equation, a unit, a description)
        changes it; it is stamped into the manifest and the compiled extension
        so that stale kernels are detected at import.
        """
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()
