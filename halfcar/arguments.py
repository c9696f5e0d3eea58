"""Checking and normalising the arguments of the evaluator.

Every user-facing error of :mod:`halfcar.evaluate` is raised here, before any
compiled code runs: unknown or missing parameters, values that are not real
numbers, shapes that do not broadcast, unknown inputs or outputs, and output
buffers that cannot hold the result.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from halfcar.catalogue import Model

ArrayLike = float | int | Sequence | np.ndarray


def as_float64(name: str, value: object) -> np.ndarray:
    """``value`` as a float64 array, rejecting what is not a real number."""
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be a real number or array of them, got {value!r}")
    if isinstance(value, np.ma.MaskedArray):
        # np.asarray would drop the mask and compute the masked points as if
        # they were data: refuse rather than return a result without it.
        raise TypeError(
            f"{name} is a masked array, whose mask the result would not keep; pass the "
            f"points to compute: np.ma.filled({name}, value) or {name}.compressed()"
        )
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


def check_names(m: Model, params: dict[str, object]) -> None:
    """TypeError for unknown parameters (listing the valid ones) or missing required ones."""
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


def resolve_parameters(m: Model, params: dict[str, object]) -> list[tuple[str, np.ndarray]]:
    """The model's arguments in kernel order as float64 arrays, with defaults filled in."""
    check_names(m, params)
    return [(p.name, as_float64(p.name, params.get(p.name, p.default))) for p in m.parameters]


def broadcast_shape(arrays: list[tuple[str, np.ndarray]]) -> tuple[int, ...]:
    try:
        return np.broadcast_shapes(*(a.shape for _, a in arrays))
    except ValueError:
        shapes = ", ".join(f"{name} {a.shape}" for name, a in arrays if a.ndim)
        raise ValueError(f"parameter shapes do not broadcast: {shapes}") from None


def select(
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


def output_array(out: np.ndarray | None, shape: tuple[int, ...]) -> np.ndarray:
    """``out`` checked to hold the result in place, or a new array."""
    if out is None:
        return np.empty(shape, dtype=np.float64)
    if not isinstance(out, np.ndarray):
        raise TypeError(f"out must be a numpy array, got {type(out).__name__}")
    if out.dtype != np.float64 or out.shape != shape:
        raise ValueError(f"out must be float64 of shape {shape}, got {out.dtype} {out.shape}")
    if not (out.flags.c_contiguous and out.flags.writeable):
        raise ValueError("out must be C-contiguous and writeable")
    return out
