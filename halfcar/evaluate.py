"""Closed-form mean squares and |H|^2 coefficients over numpy arrays of parameters.

Parameters broadcast by numpy's rules and are never copied to the broadcast
shape: the compiled loop walks each argument by its own strides (0 along the
broadcast dimensions).

Numerical rules, per point
--------------------------
- A parameter that is NaN or +-inf, a non-positive value of a positive
  parameter (mass, inertia, length), or ``S0`` negative or not finite: NaN.
- A system that is not asymptotically stable (its denominator ``D(s)`` is not
  Hurwitz: zero or negative damping, zero stiffness, ...): ``+inf``.
- Otherwise the mean square ``S0 * integral |H(jw)|^2 dw``, finite and >= 0;
  an overflow that would make it infinite or negative gives NaN instead.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from halfcar import dispatch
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
from halfcar.compiled import lib


def _scalar_if_0d(result: np.ndarray) -> np.ndarray | np.float64:
    return result[()] if result.ndim == 0 else result


def mean_square(
    model: str | Model,
    input: str | Sequence[str] | None = None,
    output: str | Sequence[str] | None = None,
    S0: ArrayLike = 1.0,
    *,
    out: np.ndarray | None = None,
    threads: int | None = None,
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
        stable (see the module docstring).

    Raises
    ------
    KeyError
        Unknown model.
    ValueError
        Unknown input or output; shapes that do not broadcast.
    TypeError
        Unknown or missing parameters; non-numeric or complex values.
    """
    m = find_model(model)
    inputs, input_axis = select("input", m.input_names, input, m.name)
    outputs, output_axis = select("output", m.output_names, output, m.name)
    named = resolve_parameters(m, params) + [("S0", as_float64("S0", S0))]
    shape = broadcast_shape(named)
    arrays = [a for _, a in named]
    selection = [i * len(m.outputs) + j for i in inputs for j in outputs]
    leading = ((len(inputs),) if input_axis else ()) + ((len(outputs),) if output_axis else ())
    result = output_array(out, leading + shape)
    points = int(np.prod(shape, dtype=np.int64))
    kernel = getattr(lib, f"{m.name}_mean_square")
    dispatch.run(kernel, arrays, shape, selection, result, points, 1, threads)
    return result if out is not None else _scalar_if_0d(result)


def rms(
    model: str | Model,
    input: str | Sequence[str] | None = None,
    output: str | Sequence[str] | None = None,
    S0: ArrayLike = 1.0,
    *,
    out: np.ndarray | None = None,
    threads: int | None = None,
    **params: ArrayLike,
) -> np.ndarray:
    """Root mean square: ``sqrt`` of :func:`mean_square`, same arguments and rules.

    Units: the output's unit (e.g. m/s for ``heave_velocity``).
    """
    result = mean_square(model, input, output, S0, out=out, threads=threads, **params)
    return np.sqrt(result, out=result) if out is not None else np.sqrt(result)


def coefficients(
    model: str | Model, input: str, output: str, **params: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """The ``a`` and ``b`` of ``|H(jw)|^2`` (paper Eq. 7) for one input type and output.

    ``|H(jw)|^2 = (a_1 w^(2n-2) + ... + a_n) / |D(jw)|^2`` with
    ``D(s) = s^n + b_1 s^(n-1) + ... + b_n``.

    Parameters
    ----------
    model
        Model name.
    input, output
        One input type name and one output name.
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
    m = find_model(model)
    if not isinstance(input, str) or not isinstance(output, str):
        raise TypeError("coefficients() takes one input name and one output name")
    (i,), _ = select("input", m.input_names, input, m.name)
    (j,), _ = select("output", m.output_names, output, m.name)
    named = resolve_parameters(m, params)
    shape = broadcast_shape(named)
    arrays = [a for _, a in named] + [np.float64(1.0)]
    n, pair = m.order, i * len(m.outputs) + j
    n_pairs = len(m.inputs) * len(m.outputs)
    selection = [pair * n + k for k in range(n)] + [n_pairs * n + k for k in range(n)]
    result = np.empty((*shape, 2 * n), dtype=np.float64)
    kernel = getattr(lib, f"{m.name}_coefficients")
    dispatch.run(kernel, arrays, shape, selection, result, 1, 2 * n, threads=1)
    return result[..., :n], result[..., n:]
