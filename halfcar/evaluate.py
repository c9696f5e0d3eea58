"""Closed-form mean squares and |H|^2 coefficients over numpy arrays of parameters.

Parameters broadcast by numpy's rules and are never copied to the broadcast
shape: the compiled loop walks each argument by its own strides (0 along the
broadcast dimensions).

NaN and +inf results follow the rules of :mod:`halfcar.problems`: NaN outside
the model's domain, +inf where the system is not asymptotically stable.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from halfcar import dispatch, problems
from halfcar.arguments import (
    ArrayLike,
    as_float64,
    broadcast_shape,
    output_array,
    resolve_parameters,
    select,
)
from halfcar.catalogue import DelayedInput, Model
from halfcar.catalogue import model as find_model
from halfcar.compiled import ffi, lib
from halfcar.problems import check_errors


def _scalar_if_0d(result: np.ndarray) -> np.ndarray | np.float64:
    return result[()] if result.ndim == 0 else result


def select_inputs(m: Model, input) -> tuple[list[str], bool]:
    """The selected input names (input types and delayed inputs) and whether they form an axis.

    None selects the input types; a delayed input (``road``) is selected by name.
    """
    if input is None:
        return list(m.input_names), True
    indices, axis = select("input", m.input_names + m.delayed_names, input, m.name)
    names = m.input_names + m.delayed_names
    return [names[i] for i in indices], axis


def own_parameters(m: Model, chosen: list[str], params: dict) -> dict[str, object]:
    """The selected delayed inputs' own parameters (``speed``), taken out of ``params``
    as given (defaults filled in), for the caller to convert.

    Raises
    ------
    TypeError
        A selected delayed input's parameter without a default is missing, or
        a delayed input's parameter is given while that input is not selected.
    """
    own = {}
    for d in m.delayed_inputs:
        for p in d.parameters:
            if p.name not in params:
                if d.name in chosen and p.default is None:
                    raise TypeError(
                        f"the {d.name} input of model {m.name!r} needs {p.name} [{p.unit}]: "
                        f"{p.description}"
                    )
                if d.name in chosen:
                    own[p.name] = p.default
                continue
            value = params.pop(p.name)
            if d.name not in chosen:
                raise TypeError(
                    f"{p.name} is a parameter of the {d.name} input of model {m.name!r} "
                    f"only; select input={d.name!r} to use it"
                )
            own[p.name] = value
    return own


def _runs(m: Model, chosen: list[str]) -> list[tuple[int, int]]:
    """Maximal runs ``[start, stop)`` of the selection that one kernel call fills.

    Consecutive input types share the model's kernel; each delayed input has
    a kernel of its own, so it is a run by itself.
    """
    runs: list[tuple[int, int]] = []
    for k, name in enumerate(chosen):
        ordinary = m.delayed(name) is None
        if runs and ordinary and m.delayed(chosen[runs[-1][0]]) is None:
            runs[-1] = (runs[-1][0], k + 1)
        else:
            runs.append((k, k + 1))
    return runs


@dataclass(frozen=True)
class _Run:
    """One kernel call of a plan: the rows of selected inputs it fills."""

    kernel: str  # the smallest kernel computing them
    local: tuple[int, ...]  # their result slots in that kernel, in the call's order
    rows: tuple[int, int]  # the selected inputs [start, stop) it fills
    delayed: DelayedInput | None  # the delayed input it evaluates, or None


@dataclass(frozen=True)
class _Plan:
    """What a call's input and output selection come to, worked out once per selection."""

    inputs: tuple[str, ...]  # the selected inputs (input types, delayed inputs)
    n_outputs: int  # the selected outputs
    leading: tuple[int, ...]  # the result's axes before the broadcast shape
    runs: tuple[_Run, ...]  # the kernel calls that fill the result
    c_local: object  # a single ordinary run's slots as a C array, for the one-point path
    point: object  # that run's one-point entry; None where the plan is not one such run


def selection_kernel(m: Model, selection: Sequence[int]) -> tuple[str, list[int]]:
    """The mean-square kernel with the fewest pairs that include ``selection``, and
    the result slot of each selected pair in it.

    Every model has the kernel of all its pairs; closed-form models also one per
    pair (``derive.kernel_context.selections``), whose code computes only what
    that pair needs.
    """
    wanted = set(selection)
    name, pairs = min(
        (k for k in m.selection_kernels if wanted <= set(k[1])), key=lambda k: len(k[1])
    )
    return name, [pairs.index(k) for k in selection]


def _make_run(m: Model, chosen: list[str], start: int, stop: int, outputs: list[int]) -> _Run:
    road = m.delayed(chosen[start])
    if road is None:
        names = chosen[start:stop]
        selection = [m.pair_index(name, m.output_names[j]) for name in names for j in outputs]
        kernel, local = selection_kernel(m, selection)
    else:
        entry = m.delayed_kernels[road.name]
        kernel = entry["kernel"]
        local = [entry["outputs"].index(m.output_names[j]) for j in outputs]
    return _Run(kernel, tuple(local), (start, stop), road)


def _make_plan(m: Model, input, output) -> _Plan:
    chosen, input_axis = select_inputs(m, input)
    outputs, output_axis = select("output", m.output_names, output, m.name)
    leading = ((len(chosen),) if input_axis else ()) + ((len(outputs),) if output_axis else ())
    runs = tuple(_make_run(m, chosen, start, stop, outputs) for start, stop in _runs(m, chosen))
    c_local = point = None
    if len(runs) == 1 and runs[0].delayed is None:
        c_local = ffi.new("int64_t[]", list(runs[0].local))
        point = getattr(lib, runs[0].kernel + "_point")
    return _Plan(tuple(chosen), len(outputs), leading, runs, c_local, point)


_PLANS: dict[tuple, _Plan] = {}


def _plan(m: Model, input, output) -> _Plan:
    """:func:`_make_plan`, remembered for selections given as names, lists or None."""
    try:
        key = (m.name, m.definition_hash, _hashable(input), _hashable(output))
        hash(key)
    except TypeError:  # e.g. an array of names: worked out every time
        return _make_plan(m, input, output)
    plan = _PLANS.get(key)
    if plan is None:
        plan = _PLANS[key] = _make_plan(m, input, output)
    return plan


def _hashable(chosen):
    # A list selects like the tuple of its names; a str or None is itself.
    return ("list", *chosen) if isinstance(chosen, list) else chosen


# The one-point path takes arguments of exactly these types (float, numpy's
# float64 and ints numpy would take as int64); anything else (an array, a 0-d
# array, float32, bool, ...) goes through numpy as before.
_INT_RANGE = 1 << 63
_MISSING = object()


def _point_values(m: Model, params: dict, S0) -> list[float] | None:
    """Every argument of a call as a float when the call is one point given as
    plain Python or numpy float64 numbers (and no unknown names), else None.
    Inline checks: at a few microseconds a call, each function call counts."""
    values, found = [], 0
    for p in m.parameters:
        value = params.get(p.name, _MISSING)
        if value is _MISSING:
            value = p.default
        else:
            found += 1
        kind = type(value)
        if not (kind is float or kind is np.float64):
            if kind is not int or not -_INT_RANGE <= value < _INT_RANGE:
                return None
        values.append(float(value))
    kind = type(S0)
    if found != len(params) or not (
        kind is float or kind is np.float64 or (kind is int and -_INT_RANGE <= S0 < _INT_RANGE)
    ):
        return None
    values.append(float(S0) + 0.0)  # S0 = -0 is the +0 it means, as below
    return values


def _mean_square_point(m, plan, values, errors, function) -> np.ndarray:
    """One point through the kernel's one-point entry: the same loop and rules
    as any call, without numpy's broadcasting and array set-up (an optimiser's
    call is a few microseconds)."""
    result = np.empty(plan.leading)
    problems_written = plan.point(
        ffi.new("double[]", values),
        len(plan.runs[0].local),
        plan.c_local,
        ffi.from_buffer("double[]", result, require_writable=True),
    )
    if problems_written < 0:  # pragma: no cover - the selection is validated
        raise RuntimeError(f"{plan.runs[0].kernel}_point rejected its arguments")
    if problems_written:
        nan = int(np.isnan(result).sum())
        inf = problems_written - nan
        names = [*m.parameter_names, "S0"]
        named = [(name, np.float64(v)) for name, v in zip(names, values, strict=True)]
        problems.report(
            m,
            function,
            errors,
            nan,
            inf,
            result.size,
            lambda: problems.first_problem(m, named, (), result),
            stacklevel=5,
        )
    return result


def _mean_square(model, input, output, S0, out, threads, errors, params, function):
    """The work of :func:`mean_square`, reporting problems as ``function``."""
    check_errors(errors)
    m = find_model(model)
    plan = _plan(m, input, output)
    if out is None and plan.point is not None:
        values = _point_values(m, params, S0)
        if values is not None:
            if threads is not None:
                dispatch.thread_count(threads, 1)  # the same checks of its value
            return _mean_square_point(m, plan, values, errors, function)
    params = dict(params)
    own = {
        name: as_float64(name, value)
        for name, value in own_parameters(m, list(plan.inputs), params).items()
    }
    # + 0.0 makes S0 = -0 the +0 it means, so no mean square or RMS is -0.
    S0_argument = [("S0", as_float64("S0", S0) + 0.0)]
    model_arguments = resolve_parameters(m, params)
    named = model_arguments + list(own.items()) + S0_argument
    shape = broadcast_shape(named)
    result = output_array(out, plan.leading + shape)
    points = int(np.prod(shape, dtype=np.int64))
    rows = result.reshape(len(plan.inputs), plan.n_outputs, points)  # a view: out is contiguous
    nan = inf = 0
    for run in plan.runs:
        if run.delayed is None:
            arguments = model_arguments + S0_argument
            admissible = getattr(lib, m.kernels["arguments_admissible"])
        else:
            mine = [(p.name, own[p.name]) for p in run.delayed.parameters]
            arguments = model_arguments + mine + S0_argument
            admissible = None  # the kernel checks each block, speed's domain included
        counts = dispatch.run(
            getattr(lib, run.kernel),
            [a for _, a in arguments],
            shape,
            list(run.local),
            rows[run.rows[0] : run.rows[1]],
            points,
            1,
            threads,
            admissible=admissible,
        )
        nan, inf = nan + counts[0], inf + counts[1]
    problems.report(
        m,
        function,
        errors,
        nan,
        inf,
        result.size,
        lambda: problems.first_problem(m, named, shape, result),
        stacklevel=4,
    )
    return result


def mean_square(
    model: str | Model,
    input: str | Sequence[str] | None = None,
    output: str | Sequence[str] | None = None,
    S0: ArrayLike = 1.0,
    *,
    out: np.ndarray | None = None,
    threads: int | None = None,
    errors: problems.Errors = "warn",
    **params: ArrayLike,
) -> np.ndarray:
    """Exact mean square ``E[y^2] = S0 * integral |H_y(jw)|^2 dw`` (paper Eq. 6, 16).

    Parameters
    ----------
    model
        Model name, e.g. ``"half_car_2dof"`` (see :func:`halfcar.models`).
    input, output
        Input type and output names.  A name selects one and drops its axis;
        a sequence of names selects those, in that order, as an axis; None
        (default) selects all, in the model's order.
    S0
        Two-sided spectral density of the white-noise input velocity ``v_in``,
        per rad/s [(m/s)^2 / (rad/s)].  Broadcasts like a parameter.
    out : numpy.ndarray, optional
        C-contiguous float64 array of the result's shape to write into, so
        that large sweeps reuse their buffers; it is returned.
    threads : int, optional
        Threads to split the points between; default every available core.
        The results do not depend on it.
    errors : {"warn", "raise", "ignore"}
        What to do about NaN and +inf results (see :mod:`halfcar.problems`):
        one RuntimeWarning per call with the counts, a ValueError naming the
        first offending point, or nothing.
    **params
        The model's parameters in the units of ``halfcar.model(name).parameters``
        (SI).  For ``half_car_2dof``: ``m_s`` [kg], ``I_yy`` [kg m^2], ``k_s1``,
        ``k_s2`` [N/m], ``l_f``, ``l_r`` [m] default to the paper's Table 2;
        ``c_on1, c_off1, c_on2, c_off2`` [N s/m] must be given (passive:
        ``c_on = c_off = c_s``).  ``speed`` [m/s], the ``road`` input's own
        parameter, only with that input: <= 0 or not finite gives NaN.

    Returns
    -------
    numpy.ndarray
        float64, of shape ``(inputs, outputs, *broadcast shape)`` with the
        axes of single-name selections dropped; a numpy scalar when that is
        empty.  Units: the output's unit squared (e.g. (m/s)^2).  NaN outside
        the model's domain, +inf where the system is not asymptotically
        stable (the rules: :mod:`halfcar.problems`).

    Raises
    ------
    ValueError
        Unknown model, input or output; shapes that do not broadcast; a bad ``out``
        or ``threads``; with ``errors="raise"``, a NaN or +inf result.
    TypeError
        Unknown or missing parameters; non-numeric or complex values.
    """
    result = _mean_square(model, input, output, S0, out, threads, errors, params, "mean_square")
    return result if out is not None else _scalar_if_0d(result)


def rms(
    model: str | Model,
    input: str | Sequence[str] | None = None,
    output: str | Sequence[str] | None = None,
    S0: ArrayLike = 1.0,
    *,
    out: np.ndarray | None = None,
    threads: int | None = None,
    errors: problems.Errors = "warn",
    **params: ArrayLike,
) -> np.ndarray:
    """Root mean square: ``sqrt`` of :func:`mean_square`, same arguments and rules.

    Units: the output's unit (e.g. m/s for ``heave_velocity``).
    """
    result = _mean_square(model, input, output, S0, out, threads, errors, params, "rms")
    np.sqrt(result, out=result)
    return result if out is not None else _scalar_if_0d(result)


def coefficients(
    model: str | Model,
    input: str,
    output: str,
    *,
    errors: problems.Errors = "warn",
    **params: ArrayLike,
) -> tuple[np.ndarray, np.ndarray]:
    """The ``a`` and ``b`` of ``|H(jw)|^2`` (paper Eq. 7) for one input type and output.

    ``|H(jw)|^2 = (a_1 w^(2n-2) + ... + a_n) / |D(jw)|^2`` with
    ``D(s) = s^n + b_1 s^(n-1) + ... + b_n``.

    Parameters
    ----------
    model
        Model name.
    input, output
        One input type name and one output name, unweighted (an ISO 2631-1
        weighted output has the weighting's poles too: ValueError).
    errors : {"warn", "raise", "ignore"}
        As for :func:`mean_square`, about NaN coefficients.
    **params
        The model's parameters, as for :func:`mean_square`.

    Returns
    -------
    a, b : numpy.ndarray
        float64 of shape ``(*broadcast shape, n)`` holding ``a_1..a_n`` and
        ``b_1..b_n``.  ``b_k`` has units of s^-k; ``a_k`` those of the output
        per input velocity squared times s^(2k-2n).  NaN where a parameter
        is outside the model's domain.
    """
    check_errors(errors)
    m = find_model(model)
    if not isinstance(input, str) or not isinstance(output, str):
        raise TypeError("coefficients() takes one input name and one output name")
    if m.delayed(input) is not None:
        raise ValueError(
            f"the {input} input of model {m.name!r} delays the rear axle by tau = "
            "(l_f + l_r)/speed: its |H(jw)|^2 holds e^(-jw tau), which is not a ratio of "
            "polynomials in w, so it has no a, b; its mean square comes from "
            f"halfcar.mean_square(..., input={input!r}, speed=...)"
        )
    (i,), _ = select("input", m.input_names, input, m.name)
    (j,), _ = select("output", m.output_names, output, m.name)
    weighted = m.outputs[j].weighting
    if weighted is not None:
        raise ValueError(
            f"{m.output_names[j]} of model {m.name!r} is ISO 2631-1 {weighted}-weighted: its "
            f"|H|^2 is over D(s) times the weighting's denominator, not D(s) alone, so it has "
            f"no a, b of order {m.order}; its mean square comes from halfcar.mean_square, and "
            f"|W(j 2 pi f)| from halfcar.comfort.weighting({weighted!r}).magnitude"
        )
    named = resolve_parameters(m, params)
    shape = broadcast_shape(named)
    arrays = [a for _, a in named] + [np.float64(1.0)]
    layout = m.coefficient_layout
    n, pair = layout["n"], m.pair_index(m.input_names[i], m.output_names[j])
    selection = [layout["a"][pair] + k for k in range(n)] + [layout["b"] + k for k in range(n)]
    result = np.empty((*shape, 2 * n), dtype=np.float64)
    kernel = getattr(lib, m.kernels["coefficients"])
    admissible = getattr(lib, m.kernels["arguments_admissible"])
    nan, inf = dispatch.run(
        kernel, arrays, shape, selection, result, 1, 2 * n, threads=1, admissible=admissible
    )
    problems.report(
        m,
        "coefficients",
        errors,
        nan,
        inf,
        result.size,
        lambda: problems.first_problem(m, named, shape, np.moveaxis(result, -1, 0)),
        stacklevel=3,
    )
    return result[..., :n], result[..., n:]
