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

from halfcar.catalogue import Model
from halfcar.catalogue import model as find_model
from halfcar.compiled import ffi, lib

ArrayLike = float | int | Sequence | np.ndarray


def _as_float64(name: str, value: object) -> np.ndarray:
    """``value`` as a float64 array, rejecting what is not a real number."""
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be a real number or array of them, got {value!r}")
    try:
        array = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be a real number or array of them: {exc}") from None
    kind = array.dtype.kind
    if kind == "c":
        raise TypeError(f"{name} is complex; the model's parameters are real numbers")
    if kind not in "iuf":
        raise TypeError(f"{name} must be a real number or array of them, got dtype {array.dtype}")
    return array.astype(np.float64, copy=False)


def _resolve_parameters(m: Model, params: dict[str, object]) -> list[tuple[str, np.ndarray]]:
    """The model's arguments in kernel order, with defaults filled in."""
    valid = m.parameter_names
    unknown = [name for name in params if name not in valid]
    if unknown:
        raise TypeError(
            f"unknown parameter{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} "
            f"for model {m.name!r}; valid parameters: {', '.join(valid)}"
        )
    missing = [p.name for p in m.parameters if p.required and p.name not in params]
    if missing:
        raise TypeError(
            f"model {m.name!r} needs parameter{'s' if len(missing) > 1 else ''} "
            f"{', '.join(missing)} (no default)"
        )
    return [(p.name, _as_float64(p.name, params.get(p.name, p.default))) for p in m.parameters]


def _broadcast_shape(arrays: list[tuple[str, np.ndarray]]) -> tuple[int, ...]:
    try:
        return np.broadcast_shapes(*(a.shape for _, a in arrays))
    except ValueError:
        shapes = ", ".join(f"{name} {a.shape}" for name, a in arrays if a.ndim)
        raise ValueError(f"parameter shapes do not broadcast: {shapes}") from None


def _select(
    kind: str, names: tuple[str, ...], chosen: str | Sequence[str] | None, model_name: str
) -> tuple[list[int], bool]:
    """Indices of the chosen names and whether they form a result axis."""
    if chosen is None:
        return list(range(len(names))), True
    axis = not isinstance(chosen, str)
    wanted = list(chosen) if axis else [chosen]
    indices = []
    for name in wanted:
        if name not in names:
            raise ValueError(
                f"unknown {kind} {name!r} for model {model_name!r}; "
                f"valid {kind}s: {', '.join(names)}"
            )
        indices.append(names.index(name))
    return indices, axis


def _run(
    kernel,
    arrays: list[tuple[str, np.ndarray]],
    shape: tuple[int, ...],
    selection: list[int],
    out: np.ndarray,
    stride_sel: int,
    stride_point: int,
) -> None:
    """Call a compiled strided loop on broadcast views of ``arrays``."""
    views = [np.broadcast_to(a, shape) for _, a in arrays]
    ndim = len(shape)
    c_args = ffi.new("const char *[]", [ffi.cast("const char *", v.ctypes.data) for v in views])
    strides = ffi.new("int64_t[]", [s for v in views for s in v.strides] or [0])
    c_shape = ffi.new("int64_t[]", list(shape) or [0])
    c_sel = ffi.new("int64_t[]", selection or [0])
    c_out = ffi.cast("double *", out.ctypes.data)
    status = kernel(
        ndim, c_shape, c_args, strides, len(selection), c_sel, c_out, stride_sel, stride_point
    )
    if status != 0:  # pragma: no cover - the Python side validates every argument
        raise RuntimeError(f"compiled kernel rejected its arguments (status {status})")


def _scalar_if_0d(result: np.ndarray) -> np.ndarray | np.float64:
    return result[()] if result.ndim == 0 else result


def mean_square(
    model: str | Model,
    input: str | Sequence[str] | None = None,
    output: str | Sequence[str] | None = None,
    S0: ArrayLike = 1.0,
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
    inputs, input_axis = _select("input", m.input_names, input, m.name)
    outputs, output_axis = _select("output", m.output_names, output, m.name)
    arrays = _resolve_parameters(m, params) + [("S0", _as_float64("S0", S0))]
    shape = _broadcast_shape(arrays)
    n_outputs = len(m.outputs)
    selection = [i * n_outputs + j for i in inputs for j in outputs]
    result = np.empty((len(selection), *shape), dtype=np.float64)
    points = int(np.prod(shape, dtype=np.int64))
    _run(getattr(lib, f"{m.name}_mean_square"), arrays, shape, selection, result, points, 1)
    result = result.reshape(len(inputs), len(outputs), *shape)
    if not output_axis:
        result = result[:, 0]
    if not input_axis:
        result = result[0]
    return _scalar_if_0d(result)


def rms(
    model: str | Model,
    input: str | Sequence[str] | None = None,
    output: str | Sequence[str] | None = None,
    S0: ArrayLike = 1.0,
    **params: ArrayLike,
) -> np.ndarray:
    """Root mean square: ``sqrt`` of :func:`mean_square`, same arguments and rules.

    Units: the output's unit (e.g. m/s for ``heave_velocity``).
    """
    return np.sqrt(mean_square(model, input, output, S0, **params))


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
    (i,), _ = _select("input", m.input_names, input, m.name)
    (j,), _ = _select("output", m.output_names, output, m.name)
    arrays = _resolve_parameters(m, params) + [("S0", np.float64(1.0))]
    shape = _broadcast_shape(arrays)
    n, pair = m.order, i * len(m.outputs) + j
    n_pairs = len(m.inputs) * len(m.outputs)
    selection = [pair * n + k for k in range(n)] + [n_pairs * n + k for k in range(n)]
    result = np.empty((*shape, 2 * n), dtype=np.float64)
    _run(getattr(lib, f"{m.name}_coefficients"), arrays, shape, selection, result, 1, 2 * n)
    return result[..., :n], result[..., n:]
