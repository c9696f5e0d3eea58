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
from halfcar.catalogue import Model
from halfcar.catalogue import model as find_model
from halfcar.compiled import ffi, lib
from halfcar.problems import check_errors


def _scalar_if_0d(result: np.ndarray) -> np.ndarray | np.float64:
    return result[()] if result.ndim == 0 else result


@dataclass(frozen=True)
class _Plan:
    """What a call's input and output selection come to, worked out once per selection."""

    selection: tuple[int, ...]  # the model's pair index of each result, in order
    leading: tuple[int, ...]  # the result's axes before the broadcast shape
    kernel: str  # the smallest selection kernel computing them
    local: tuple[int, ...]  # their result slots in that kernel
    c_local: object  # the same as a C array, for the one-point path
    point: object  # that kernel's one-point entry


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


def _make_plan(m: Model, input, output) -> _Plan:
    inputs, input_axis = select("input", m.input_names, input, m.name)
    outputs, output_axis = select("output", m.output_names, output, m.name)
    selection = [m.pair_index(m.input_names[i], m.output_names[j]) for i in inputs for j in outputs]
    leading = ((len(inputs),) if input_axis else ()) + ((len(outputs),) if output_axis else ())
    kernel, local = selection_kernel(m, selection)
    c_local = ffi.new("int64_t[]", local)
    return _Plan(
        tuple(selection), leading, kernel, tuple(local), c_local, getattr(lib, kernel + "_point")
    )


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
        len(plan.local),
        plan.c_local,
        ffi.from_buffer("double[]", result, require_writable=True),
    )
    if problems_written < 0:  # pragma: no cover - the selection is validated
        raise RuntimeError(f"{plan.kernel}_point rejected its arguments")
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
    if out is None:
        values = _point_values(m, params, S0)
        if values is not None:
            if threads is not None:
                dispatch.thread_count(threads, 1)  # the same checks of its value
            return _mean_square_point(m, plan, values, errors, function)
    # + 0.0 makes S0 = -0 the +0 it means, so no mean square or RMS is -0.
    named = resolve_parameters(m, params) + [("S0", as_float64("S0", S0) + 0.0)]
    shape = broadcast_shape(named)
    result = output_array(out, plan.leading + shape)
    points = int(np.prod(shape, dtype=np.int64))
    nan, inf = dispatch.run(
        getattr(lib, plan.kernel),
        [a for _, a in named],
        shape,
        list(plan.local),
        result,
        points,
        1,
        threads,
        admissible=getattr(lib, m.kernels["arguments_admissible"]),
    )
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
        ``c_on = c_off = c_s``).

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
