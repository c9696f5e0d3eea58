"""Time-domain simulation of a model under white road velocity, linear or on-off dampers.

:func:`simulate` measures what the closed form cannot: the mean squares under
the real on-off skyhook of paper Eq. 5, which the seed replaces by a linear
law (``c_on = 2.2 c_s``, ``c_off = 0.2 c_s``).  ``law="linear"`` simulates the
model as derived, and so checks the simulator against the closed form.

How it works
------------
Each damper ``j`` is declared once in the model (``derive/models``): its
coefficients ``c_on_j``, ``c_off_j``, the body corner's absolute velocity
``v_1`` and the deflection whose rate is the relative velocity ``v_12``.
With every damper held at one coefficient ``c`` the model is linear
(``F = k x + c v_12``: the declared law at ``c_on = c_off = c``), so the
on-off car is a switched linear system with ``2^d`` modes, one per on/off
combination.  Each mode is discretised exactly (:mod:`halfcar.discretisation`:
``Phi = expm(A dt)``, the noise's covariance by Van Loan's block exponential),
and the mode is re-chosen at every step from the state by Eq. 5: damper ``j``
is on where ``v_1 v_12 >= 0``.  The state-space matrices at the parameter
point come from the compiled ``<model>_state_space`` (derived once in SymPy);
the loop over realisations and steps is compiled too (``csrc/simulate.c``),
split between threads, with its own random numbers (xoshiro256++, one jumped
stream per realisation: results do not depend on the thread count).

The sign of ``v_12`` where the suspension stands on the input
-----------------------------------------------------------------
In the seed's 2-DOF models there is no wheel: ``v_12 = v_1 - v_in`` contains
the white input velocity itself, which has no value at an instant, so Eq. 5
does not define the damper in continuous time.  The rule here is what a
controller sampling every ``dt`` and differencing a deflection sensor does:
``v_12`` is the deflection's increment over the step just taken divided by
``dt`` (its average over that step; exact, since the discretisation is).
The mode must be fixed before a step's noise is drawn, both for the step to
be discretised exactly and so that the force is not correlated with the
noise that drives it.  The result depends on ``dt`` (a finer sampling sees
more of the input's noise in ``v_12``, so the switching grows more random);
the README gives the measured effect.  Where the damper sits on a wheel
(``v_12`` a difference of states) the sign is the plain one at ``t_k``, and
the step's effect is the ordinary sampling delay.

Needs scipy (matrix exponential, Lyapunov equation) and, for the Dataset,
xarray: ``pip install 'halfcar-rms[simulate]'``.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from halfcar import discretisation as dz
from halfcar.arguments import resolve_parameters
from halfcar.catalogue import Model
from halfcar.catalogue import model as find_model
from halfcar.compiled import ffi, lib
from halfcar.delayed_simulation import DelayedRoad, delayed_road
from halfcar.delayed_simulation import run as run_delayed
from halfcar.dispatch import available_cores, in_parts
from halfcar.evaluate import own_parameters
from halfcar.state_space import _entry, simulated_outputs, state_space
from halfcar.units import output_units
from halfcar.weighting_states import augment, weighted_names

Law = Literal["linear", "on_off"]
LAWS = ("linear", "on_off")
# Without a given burn-in, the on-off law first runs this many of its
# slowest mode's time constants (the start is the linear law's stationary
# state, close to the on-off one); the linear law starts stationary.
BURN_IN_TIME_CONSTANTS = 5.0
# Histories above this many bytes are refused rather than allocated.
MAX_HISTORY_BYTES = 2 << 30


@dataclass(frozen=True)
class Modes:
    """Everything the compiled loop needs, for one model, input, law and parameter point.

    Attributes
    ----------
    phi, noise, out_rows
        Per mode: ``Phi`` (n x n), the noise factor ``L`` (n x r, ``L L^T = Q``)
        and the output rows ``C`` (outputs x n).  Mode bit ``j`` set: damper
        ``j`` on.  One mode for the linear law.
    initial
        ``F`` with ``x_0 = F z``, ``z ~ N(0, I)``: the linear law's stationary
        covariance ``F F^T``.
    corner, deflection, relative
        Per switching damper, rows over the states (none for the linear law).
    increment
        Per switching damper, 1 where ``v_12`` is the deflection's increment
        over the last step (it contains the white input), 0 where it is
        ``relative x``.
    time_constant
        The slowest time constant over the modes [s].
    """

    phi: np.ndarray
    noise: np.ndarray
    out_rows: np.ndarray
    initial: np.ndarray
    corner: np.ndarray
    deflection: np.ndarray
    relative: np.ndarray
    increment: np.ndarray
    time_constant: float


@dataclass(frozen=True)
class Realisations:
    """Raw results of :func:`run`: per realisation, per output and damper."""

    mean_square: np.ndarray  # (realisations, outputs): time average of y^2
    on_fraction: np.ndarray  # (realisations, dampers): fraction of steps on
    history: np.ndarray | None  # (realisations, steps, outputs) or None


def _input_column(m: Model, B: np.ndarray, input: str) -> np.ndarray:
    """``B @ pattern``: the input type's column of the physical inputs."""
    if not isinstance(input, str):
        raise TypeError(f"input must be one input type name (str), got {input!r}")
    if input not in m.input_names:
        raise ValueError(
            f"unknown input {input!r} for model {m.name!r}; valid inputs: "
            f"{', '.join((*m.input_names, *m.delayed_names))}"
        )
    return B @ _pattern(m, input)


def _pattern(m: Model, input: str) -> np.ndarray:
    """The input type's multiple of the road velocity on each physical input."""
    pattern = m.inputs[m.input_names.index(input)].pattern
    physical = [u["name"] for u in _entry(m)["inputs"]]
    return np.array([pattern.get(name, 0) for name in physical], dtype=np.float64)


def simulation_outputs(m: Model, weighted: bool = False) -> list[str]:
    """The outputs a simulation gives, in its order: the raw ones, then with ``weighted``
    the weighted ones (each through its ISO 2631-1 filter's states,
    :mod:`halfcar.weighting_states`)."""
    return [*simulated_outputs(m), *(weighted_names(m) if weighted else [])]


def _with_filters(m: Model, mats: dict, input: str, names: list[str]) -> tuple[np.ndarray, ...]:
    """``(A, b, C)`` of the car at a point with the weighted outputs ``names``' filters."""
    A, b = mats["A"], _input_column(m, mats["B"], input)
    big, column, weighted = augment(m, A, b, mats, _pattern(m, input), names)
    raw = np.hstack([mats["C"], np.zeros((mats["C"].shape[0], big.shape[0] - A.shape[0]))])
    return big, column, np.vstack([raw, weighted])


def _point(m: Model, params: dict, law: str) -> np.ndarray:
    """The parameter point as float64 values in argument order, validated."""
    values = []
    for name, array in resolve_parameters(m, params):
        if array.ndim != 0:
            raise ValueError(f"simulate takes one parameter point: {name} has shape {array.shape}")
        values.append(float(array))
    for p, value in zip(m.parameters, values, strict=True):
        if not np.isfinite(value):
            raise ValueError(f"parameter {p.name} = {value} is not finite")
        if p.domain == "positive" and value <= 0:
            raise ValueError(f"parameter {p.name} = {value} must be > 0 ({p.description})")
        if p.domain == "nonnegative" and value < 0:
            raise ValueError(f"parameter {p.name} = {value} must be >= 0 ({p.description})")
    if law == "on_off":
        for damper in _entry(m)["simulation"]["dampers"]:
            for key in ("c_on", "c_off"):
                value = values[m.parameter_names.index(damper[key])]
                if value < 0:
                    raise ValueError(
                        f"on-off law: {damper[key]} = {value} must be >= 0 (a damper coefficient)"
                    )
    return np.array(values)


def modes(
    m: Model,
    input: str,
    law: str,
    S0: float,
    dt: float,
    values: np.ndarray,
    weighted: bool = False,
) -> Modes:
    """The exact discretisation of every damper mode at the parameter point ``values``,
    with ``weighted`` the weighted outputs' filter states too."""
    names = weighted_names(m) if weighted else []
    linear = state_space(m, values)
    if law == "linear":
        points, dampers = [values], []
    else:
        dampers = _entry(m)["simulation"]["dampers"]
        if not dampers:
            raise ValueError(f"model {m.name!r} declares no dampers: only law='linear' applies")
        points = []
        for mode in range(1 << len(dampers)):
            point = values.copy()
            for j, damper in enumerate(dampers):
                on_index = m.parameter_names.index(damper["c_on"])
                off_index = m.parameter_names.index(damper["c_off"])
                chosen = values[on_index] if mode >> j & 1 else values[off_index]
                point[on_index] = point[off_index] = chosen
            points.append(point)
    systems = [_with_filters(m, state_space(m, point), input, names) for point in points]
    d = len(dampers)
    start = _with_filters(m, linear, input, names)
    extra = start[0].shape[0] - m.order  # the filters' states: no damper reads them

    def padded(rows: np.ndarray) -> np.ndarray:
        return np.hstack([rows, np.zeros((rows.shape[0], extra))])

    return discretise(
        systems,
        dz.intensity(S0),
        dt,
        start=start[:2],
        corner=padded(linear["corner"][:d]),
        deflection=padded(linear["deflection"][:d]),
        relative=padded(linear["relative"][:d]),
        increment=[bool(damper["relative_velocity_feeds_input"]) for damper in dampers],
    )


def discretise(
    systems: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
    W: float,
    dt: float,
    start: tuple[np.ndarray, np.ndarray],
    corner: np.ndarray,
    deflection: np.ndarray,
    relative: np.ndarray,
    increment: list[bool],
) -> Modes:
    """:class:`Modes` from each mode's ``(A, b, C)`` (mode bit ``j``: damper ``j`` on).

    Parameters
    ----------
    systems
        ``2^d`` triples: state matrix, input column, output rows.
    W
        Intensity of the white input, ``2 pi S0``.
    dt
        Step [s].
    start
        ``(A, b)`` whose stationary covariance the realisations start from
        (the linear law); at rest where it is not asymptotically stable.
    corner, deflection, relative, increment
        The switching dampers' rows (``d x n``) and rules, as in :class:`Modes`.

    Raises
    ------
    ValueError
        If a mode is not asymptotically stable.
    """
    n = systems[0][0].shape[0]
    phis, factors, rows, constants = [], [], [], []
    for A, b, C in systems:
        if not dz.is_hurwitz(A):
            what = "the model" if len(systems) == 1 else "a damper mode (each at c_on or c_off)"
            raise ValueError(
                f"{what} is not asymptotically stable at these parameters: no stationary "
                "response (the closed form's mean square is +inf)"
            )
        phi, Q = dz.van_loan(A, b, W, dt)
        phis.append(phi)
        factors.append(dz.covariance_factor(Q))
        rows.append(C)
        constants.append(dz.slowest_time_constant(A))
    rank = max(f.shape[1] for f in factors)
    noise = np.zeros((len(systems), n, rank))
    for k, f in enumerate(factors):
        noise[k, :, : f.shape[1]] = f
    initial = np.zeros((n, n))
    if dz.is_hurwitz(start[0]):
        factor = dz.covariance_factor(dz.stationary_covariance(*start, W))
        initial[:, : factor.shape[1]] = factor
    return Modes(
        phi=np.ascontiguousarray(phis, dtype=np.float64),
        noise=noise,
        out_rows=np.ascontiguousarray(rows, dtype=np.float64),
        initial=initial,
        corner=np.ascontiguousarray(corner, dtype=np.float64).reshape(-1, n),
        deflection=np.ascontiguousarray(deflection, dtype=np.float64).reshape(-1, n),
        relative=np.ascontiguousarray(relative, dtype=np.float64).reshape(-1, n),
        increment=np.asarray(increment, dtype=np.int32).reshape(-1),
        time_constant=max(constants),
    )


def _pointer(array: np.ndarray, kind: str = "double *"):
    return ffi.cast(kind, array.ctypes.data)


def run(
    plan: Modes,
    burn_in_steps: int,
    steps: int,
    seed: int,
    realisations: int,
    threads: int | None = None,
    histories: bool = False,
) -> Realisations:
    """Run the compiled loop on ``realisations`` realisations of ``steps`` steps each.

    The realisations are split into contiguous ranges, one per thread; each
    has its own random stream (the generator jumped by its index), so the
    results are the same for any ``threads``.
    """
    n, n_out = plan.phi.shape[1], plan.out_rows.shape[1]
    d, rank = plan.corner.shape[0], plan.noise.shape[2]
    sums = np.zeros((realisations, n_out))
    on = np.zeros((realisations, d))
    history = np.zeros((realisations, steps, n_out)) if histories else None
    keep = [np.ascontiguousarray(a) for a in (plan.phi, plan.noise, plan.out_rows, plan.initial)]
    rows = [
        np.ascontiguousarray(a).reshape(-1) if d else np.zeros(1)
        for a in (plan.corner, plan.deflection, plan.relative)
    ]
    increment = np.ascontiguousarray(plan.increment, dtype=np.int32) if d else np.zeros(1, np.int32)

    def piece(first: int, stop: int) -> int:
        count = stop - first
        if count == 0:
            return 0
        return lib.halfcar_simulate(
            n,
            rank,
            n_out,
            d,
            *(_pointer(a) for a in keep),
            *(_pointer(a) for a in rows),
            _pointer(increment, "const int32_t *"),
            burn_in_steps,
            steps,
            seed,
            first,
            count,
            _pointer(sums[first:stop]),
            _pointer(on[first:stop]) if d else _pointer(on),
            _pointer(history[first:stop]) if history is not None else ffi.NULL,
        )

    if threads is None:
        threads = available_cores()
    statuses = in_parts(piece, realisations, _count("threads", threads))
    if any(statuses):  # pragma: no cover - sizes are validated above
        raise RuntimeError(f"the compiled simulator rejected its arguments ({statuses})")
    return Realisations(sums / steps, on / steps, history)


def _positive(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be finite and > 0, got {value}")
    return value


def _count(name: str, value: object, low: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class Setup:
    """A validated simulation: the model, its modes and the step counts."""

    model: Model
    input: str
    law: str
    S0: float
    dt: float
    steps: int
    burn_in_steps: int
    values: np.ndarray
    modes: Modes | DelayedRoad
    own: dict = field(default_factory=dict)  # a delayed input's own parameters (speed)
    weighted: bool = False  # the weighted outputs simulated too


def setup(
    model: str | Model,
    input: str,
    *,
    S0: float,
    duration: float,
    dt: float,
    law: str,
    burn_in: float | None,
    params: dict,
    weighted: bool = False,
) -> Setup:
    """Validate the arguments of :func:`simulate` and discretise the model."""
    m = find_model(model)
    if not isinstance(weighted, bool):
        raise TypeError(f"weighted must be True or False, got {weighted!r}")
    if law not in LAWS:
        raise ValueError(f"law must be one of {', '.join(LAWS)}, got {law!r}")
    if isinstance(S0, bool) or not isinstance(S0, numbers.Real) or not S0 >= 0 or S0 == np.inf:
        raise ValueError(f"S0 must be a finite number >= 0, got {S0!r}")
    dt = _positive("dt", dt)
    duration = _positive("duration", duration)
    road = m.delayed(input) if isinstance(input, str) else None
    params = dict(params)
    own = {
        k: _positive(k, v) for k, v in own_parameters(m, [input] if road else [], params).items()
    }
    values = _point(m, params, law)
    if road is not None:
        if law != "linear":
            raise ValueError(
                f"the on-off law is simulated under input types ({', '.join(m.input_names)}); "
                f"under the delayed {input} input each step's increments would depend on the "
                "damper modes a wheelbase ahead"
            )
        plan, dt = delayed_road(m, input, float(S0), dt, values, own, weighted)
        settle = BURN_IN_TIME_CONSTANTS * plan.time_constant + plan.delay_steps * dt
    else:
        plan = modes(m, input, law, float(S0), dt, values, weighted)
        settle = 0.0 if law == "linear" else BURN_IN_TIME_CONSTANTS * plan.time_constant
    steps = int(round(duration / dt))
    if steps < 1:
        raise ValueError(f"duration {duration} s is shorter than one step of dt = {dt} s")
    if burn_in is None:
        burn_in = settle
    elif (
        isinstance(burn_in, bool)
        or not isinstance(burn_in, numbers.Real)
        or not (0 <= burn_in < np.inf)
    ):
        raise ValueError(f"burn_in must be a finite number of seconds >= 0, got {burn_in!r}")
    burn_in_steps = int(np.ceil(burn_in / dt))
    return Setup(m, input, law, float(S0), dt, steps, burn_in_steps, values, plan, own, weighted)


def simulate(
    model: str | Model,
    input: str,
    *,
    S0: float = 1.0,
    duration: float,
    dt: float = 1e-3,
    realisations: int,
    seed: int,
    law: Law = "linear",
    burn_in: float | None = None,
    histories: bool = False,
    threads: int | None = None,
    weighted: bool = False,
    **params: float,
):
    """Simulate ``realisations`` independent time histories and measure their RMS.

    Parameters
    ----------
    model
        Model name (see :func:`halfcar.models`).
    input
        One input type name (``"heave"``, ``"pitch"``): the physical inputs
        follow one white-noise road velocity ``v_in`` by its pattern.  Or a
        delayed input (``"road"``, with its ``speed`` among ``params``), under
        the linear law: the lagging inputs meet the profile ``tau`` later,
        exactly (:mod:`halfcar.delayed_simulation`); ``dt`` is then set to the
        nearest ``tau / m`` (the ``dt`` attribute says which).
    S0
        Two-sided spectral density of ``v_in`` per rad/s [(m/s)^2 / (rad/s)],
        as for :func:`halfcar.mean_square`.
    duration
        Length of each realisation after the burn-in [s]; rounded to whole steps.
    dt
        Time step [s].  The linear parts are discretised exactly at any
        ``dt``; the on-off law's switching is re-evaluated every step.
    realisations
        Number of independent realisations (>= 2 for a standard error).
    seed
        Integer in ``[0, 2^64)``: the same seed gives the same results, for
        any ``threads``.
    law : {"linear", "on_off"}
        ``"linear"``: the model as derived (the linearised skyhook, whose
        mean square is the closed form).  ``"on_off"``: each declared damper
        switches by paper Eq. 5, force ``c v_12`` with ``c = c_on`` where
        ``v_1 v_12 >= 0`` and ``c_off`` otherwise (see the module docstring
        for ``v_12`` where it contains the input).
    burn_in
        Time simulated and discarded before each realisation [s].  Default:
        0 for the linear law, which starts from its exact stationary state
        (the Lyapunov solution); for the on-off law 5 slowest time constants
        of its modes, from the linear law's stationary state.
    histories
        Also return every output's time history (``history``); memory
        ``realisations * duration/dt * outputs * 8`` bytes, refused above 2 GiB.
    threads
        Threads to split the realisations between; default every core.
    weighted
        Also simulate every ISO 2631-1 weighted output (``a_w`` as a time
        average), each through its filter's own states, a cascade of the
        weighting's second-order sections (:mod:`halfcar.weighting_states`);
        they follow the raw outputs in ``output``.
    **params
        The model's parameters at one point, as for :func:`halfcar.mean_square`.

    Returns
    -------
    xarray.Dataset
        Over ``output``: ``mean_square`` (unit squared) and ``rms`` (the
        output's unit), each with a standard error across realisations
        (``mean_square_se``, ``rms_se``, the latter by the delta method);
        ``realisation_mean_square`` over ``realisation, output``; for the
        on-off law ``on_fraction`` over ``damper`` (share of steps on).  With
        ``histories``, ``history`` over ``realisation, time, output``.
        Attributes: model, input, law, S0, dt, duration, burn_in, seed and
        the parameter values.

    Raises
    ------
    ValueError
        Bad sizes, steps or law; a parameter outside the model; a system (or,
        for the on-off law, a damper mode) that is not asymptotically stable.
    TypeError
        Unknown or missing parameters, as for :func:`halfcar.mean_square`.
    """
    try:
        import xarray as xr
    except ModuleNotFoundError as exc:
        from halfcar.extras import install_hint

        raise ImportError(
            f"halfcar.simulate needs {exc.name}, which is not installed: "
            + install_hint("simulate")
        ) from None

    s = setup(
        model,
        input,
        S0=S0,
        duration=duration,
        dt=dt,
        law=law,
        burn_in=burn_in,
        params=params,
        weighted=weighted,
    )
    realisations = _count("realisations", realisations)
    seed = _count("seed", seed, low=0)
    if threads is not None:
        _count("threads", threads)
    if seed >= 1 << 64:
        raise ValueError(f"seed must be below 2^64, got {seed}")
    n_out = len(simulation_outputs(s.model, s.weighted))
    if histories and realisations * s.steps * n_out * 8 > MAX_HISTORY_BYTES:
        raise ValueError(
            f"histories of {realisations} x {s.steps} steps x {n_out} outputs need "
            f"{realisations * s.steps * n_out * 8 / 2**30:.1f} GiB (limit 2 GiB): ask for fewer "
            "realisations or a shorter duration"
        )
    if isinstance(s.modes, DelayedRoad):
        sums, history = run_delayed(
            s.modes, s.burn_in_steps, s.steps, seed, realisations, threads, histories
        )
        result = Realisations(sums, np.zeros((realisations, 0)), history)
    else:
        result = run(s.modes, s.burn_in_steps, s.steps, seed, realisations, threads, histories)
    return dataset(s, seed, result, xr)


def summary(mean_square: np.ndarray) -> dict[str, np.ndarray]:
    """Mean square, RMS and their standard errors from per-realisation mean squares.

    ``mean_square``: (realisations, ...).  The standard error is the sample
    standard deviation over realisations / sqrt(realisations) (NaN for one
    realisation); the RMS's is the delta method's ``se / (2 rms)``.
    """
    count = mean_square.shape[0]
    mean = mean_square.mean(axis=0)
    if count > 1:
        se = mean_square.std(axis=0, ddof=1) / np.sqrt(count)
    else:
        se = np.full_like(mean, np.nan)
    rms = np.sqrt(mean)
    with np.errstate(divide="ignore", invalid="ignore"):
        # An output that is identically zero (S0 = 0) has no spread: 0, not 0/0.
        rms_se = np.where(se == 0, 0.0, se / (2.0 * rms))
    return {"mean_square": mean, "mean_square_se": se, "rms": rms, "rms_se": rms_se}


def dataset(s: Setup, seed: int, result: Realisations, xr):
    """The labelled result of :func:`simulate`."""
    m = s.model
    outputs = simulation_outputs(m, s.weighted)
    unit_of = {y.name: y.unit for y in m.outputs}
    units = [unit_of[name] for name in outputs]
    variables = {}
    for name, values in summary(result.mean_square).items():
        unit = output_units(units, square=name.startswith("mean_square"))
        variables[name] = xr.DataArray(values, dims="output", attrs={"units": unit})
    variables["realisation_mean_square"] = xr.DataArray(
        result.mean_square,
        dims=("realisation", "output"),
        attrs={"units": output_units(units, square=True)},
    )
    coords = {
        "output": outputs,
        "output_unit": ("output", units),
        "realisation": np.arange(result.mean_square.shape[0]),
    }
    if s.law == "on_off":
        dampers = [d["name"] for d in _entry(m)["simulation"]["dampers"]]
        variables["on_fraction"] = xr.DataArray(result.on_fraction.mean(axis=0), dims="damper")
        coords["damper"] = dampers
    if result.history is not None:
        variables["history"] = xr.DataArray(
            result.history,
            dims=("realisation", "time", "output"),
            attrs={"units": output_units(units)},
        )
        coords["time"] = (
            "time",
            s.burn_in_steps * s.dt + s.dt * np.arange(s.steps),
            {"units": "s"},
        )
    attrs = {
        "model": m.name,
        "input": s.input,
        "law": s.law,
        "S0": s.S0,
        "dt": s.dt,
        "duration": s.steps * s.dt,
        "burn_in": s.burn_in_steps * s.dt,
        "realisations": int(result.mean_square.shape[0]),
        "seed": seed,
        **dict(zip(m.parameter_names, s.values.tolist(), strict=True)),
        **s.own,
    }
    return xr.Dataset(variables, coords=coords, attrs=attrs)
