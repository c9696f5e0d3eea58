"""Labelled sweeps: xarray Datasets, bounded memory with dask, progress with tqdm.

A sweep evaluates every (input, output) pair over the outer product of
the swept parameters and returns an :class:`xarray.Dataset` with named,
unit-carrying dimensions.  Eager sweeps compute in place in one array; with
``chunks=`` the Dataset is lazy and dask-backed, each block computed by the
compiled evaluator, so reductions over huge grids stream through memory and
run unchanged on a ``dask.distributed`` cluster.

Needs xarray (and dask for ``chunks=``, tqdm for progress): the ``sweep``
extra, ``pip install '.[sweep]'`` from a checkout (``halfcar.extras`` names
the packages); ``distributed`` as well for clusters (the ``cluster`` extra).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
import xarray as xr

from halfcar import evaluate
from halfcar.arguments import ArrayLike, as_float64, check_names, select
from halfcar.catalogue import Model
from halfcar.catalogue import model as find_model
from halfcar.problems import check_errors
from halfcar.units import S0_UNIT, output_units

# Eager sweeps above this many points show a progress bar when progress=None.
AUTO_PROGRESS_POINTS = 200_000_000
# Rows per progress step of an eager sweep, at the least.
_STEP_POINTS = 4_000_000


# Dimensions of every sweep's result: a swept dimension may not take their names.
RESULT_DIMS = ("input", "output", "output_unit")


def _optional(module: str):
    """``module``, or an ImportError saying which packages the sweep extra brings."""
    import importlib

    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        from halfcar.extras import install_hint

        raise ImportError(
            f"this sweep needs {exc.name}, which is not installed: {install_hint('sweep')}"
        ) from None


def axis(name: str, values: ArrayLike, units: str | None = None) -> xr.DataArray:
    """A 1-D sweep axis: ``values`` along dimension ``name``, which is also its coordinate.

    >>> cs = axis("c_s", [500.0, 1000.0], "N s/m")
    >>> dict(c_on1=2.2 * cs, c_off1=0.2 * cs)   # two parameters tied on one axis
    ... # doctest: +SKIP
    """
    values = np.asarray(values)
    if values.ndim != 1:
        raise ValueError(f"axis {name!r} needs 1-D values, got shape {values.shape}")
    attrs = {"units": units} if units else {}
    return xr.DataArray(
        values, dims=[name], coords={name: xr.Variable(name, values, attrs)}, name=name, attrs=attrs
    )


def _as_labelled(name: str, value: object, unit: str) -> xr.DataArray:
    """``value`` as a DataArray: kept, 0-d, or a 1-D sequence along a dimension ``name``."""
    if isinstance(value, xr.DataArray):
        as_float64(name, value.values)  # same checks as the evaluator: real numbers only
        labelled = value
    else:
        array = as_float64(name, value)
        if array.ndim > 1:
            raise TypeError(
                f"{name}: give a {array.ndim}-D parameter as an xarray.DataArray with named "
                "dims (a plain sequence must be 1-D; it becomes a dimension named after it)"
            )
        labelled = axis(name, array, unit) if array.ndim == 1 else xr.DataArray(array)
    if "units" not in labelled.attrs:
        labelled = labelled.assign_attrs(units=unit)
    return labelled.rename(name)


def _labelled_arguments(
    m: Model, S0: object, params: dict, input_names: list[str]
) -> dict[str, xr.DataArray]:
    params = dict(params)
    # The selected delayed inputs' own parameters (speed), by mean_square's rules.
    own = evaluate.own_parameters(m, input_names, params)
    check_names(m, params)
    units = m.units
    given = {p.name: params.get(p.name, p.default) for p in m.parameters} | own | {"S0": S0}
    labelled = {name: _as_labelled(name, value, units[name]) for name, value in given.items()}
    for name, array in labelled.items():
        taken = sorted(set(array.dims) & set(RESULT_DIMS))
        if taken:
            raise ValueError(
                f"{name} runs along {', '.join(map(repr, taken))}, a dimension of every "
                f"sweep's result ({', '.join(RESULT_DIMS)}); give it another name"
            )
    try:
        aligned = xr.align(*labelled.values(), join="exact")
    except ValueError as exc:
        raise ValueError(
            f"swept parameters disagree on a shared dimension's coordinates: {exc}"
        ) from None
    return dict(zip(labelled, aligned, strict=True))


def _swept_dims(arguments: dict[str, xr.DataArray]) -> tuple[list[str], dict[str, int]]:
    """The swept dimensions in order of first appearance, and their sizes."""
    dims: list[str] = []
    sizes: dict[str, int] = {}
    for array in arguments.values():
        for dim, size in array.sizes.items():
            if dim not in sizes:
                dims.append(dim)
                sizes[dim] = size
    return dims, sizes


def _aligned(array: xr.DataArray, dims: list[str]) -> np.ndarray:
    """``array``'s values with an axis per swept dimension (size 1 where it has none)."""
    own = [d for d in dims if d in array.dims]
    values = np.asarray(array.transpose(*own).values, dtype=np.float64)
    return values.reshape([array.sizes[d] if d in array.dims else 1 for d in dims])


def sweep(
    model: str | Model,
    *,
    input: str | Sequence[str] | None = None,
    output: str | Sequence[str] | None = None,
    S0: ArrayLike | xr.DataArray = 1.0,
    chunks: int | dict[str, int] | str | None = None,
    progress: bool | None = None,
    errors: str = "warn",
    **params: ArrayLike | xr.DataArray,
) -> xr.Dataset:
    """Mean square and RMS of every pair over the outer product of the swept parameters.

    Parameters
    ----------
    model
        Model name.
    input, output
        As for :func:`halfcar.mean_square`: None keeps every one as a dimension
        (for ``input``, every input type); a name selects one (a scalar
        coordinate).  A half car's ``road`` input (the rear axle meeting the
        front's profile a wheelbase later) is selected by name, with ``speed``.
    S0
        Input velocity density [(m/s)^2 per rad/s], swept like a parameter.
    chunks
        None (default) computes eagerly.  Otherwise the result is lazy and
        dask-backed with these chunks of the swept dimensions (an int for
        every one, a dict by dimension, or ``"auto"``); each block is computed
        by the compiled evaluator when the Dataset (or a reduction of it) is
        computed, on any dask scheduler, ``dask.distributed`` included.
    progress
        Show a tqdm progress bar while an eager sweep runs: None (default)
        when it has more than ``AUTO_PROGRESS_POINTS`` points; True or False
        to force it.  Lazy sweeps use dask's own diagnostics.
    errors
        As for :func:`halfcar.mean_square`, counted once over the whole eager
        sweep (lazy sweeps do not look at their values).
    **params
        The model's parameters: a scalar; a 1-D sequence, which becomes a
        dimension named after the parameter; or an :class:`xarray.DataArray`,
        which brings its own dimensions, so parameters sharing a dimension
        (``c_on1=2.2 * cs, c_off1=0.2 * cs``) are tied on one axis.  With the
        ``road`` input selected, also ``speed`` [m/s], swept alike (the same
        axis as an ISO 8608 ``S0`` ties the two).

    Returns
    -------
    xarray.Dataset
        ``mean_square`` (in the output's unit squared) and ``rms`` (in the
        output's unit) over ``(input, output, *swept dims)``; coordinates for
        the inputs, the outputs and their units, every parameter (scalars
        included) with its units; the model's name and conventions as
        attributes.
    """
    check_errors(errors)
    m = find_model(model)
    input_names, input_axis = evaluate.select_inputs(m, input)
    outputs, output_axis = select("output", m.output_names, output, m.name)
    arguments = _labelled_arguments(m, S0, params, input_names)
    dims, sizes = _swept_dims(arguments)
    shape = tuple(sizes[d] for d in dims)
    output_names = [m.output_names[j] for j in outputs]
    if chunks is None or 0 in shape:  # nothing to stream in an empty sweep
        values = _eager(m, input_names, output_names, arguments, dims, shape, progress, errors)
    else:
        values = _lazy(m, input_names, output_names, arguments, dims, shape, chunks)
    dataset = _dataset(m, values, input_names, output_names, arguments, dims)
    if not input_axis:
        dataset = dataset.sel(input=input_names[0])
    if not output_axis:
        dataset = dataset.sel(output=output_names[0])
    return dataset


def _eager(m, input_names, output_names, arguments, dims, shape, progress, errors):
    result = np.empty((len(input_names), len(output_names), *shape))
    points = int(np.prod(shape, dtype=np.int64))
    arrays = {name: _aligned(a, dims) for name, a in arguments.items()}
    show = points > AUTO_PROGRESS_POINTS if progress is None else bool(progress)
    if not dims or not show:
        _evaluate_into(m, input_names, output_names, arrays, result, slice(None))
    else:
        tqdm = _optional("tqdm.auto").tqdm

        rows = max(1, _STEP_POINTS // max(1, points // shape[0]))
        with tqdm(total=points, unit="pt", unit_scale=True, desc=f"sweep {m.name}") as bar:
            for start in range(0, shape[0], rows):
                part = slice(start, min(start + rows, shape[0]))
                _evaluate_into(m, input_names, output_names, arrays, result, part)
                bar.update((part.stop - part.start) * (points // shape[0]))
    if errors != "ignore":
        _report_once(m, errors, result, arrays, dims, shape)
    return result


def _evaluate_into(m, input_names, output_names, arrays, result, rows: slice) -> None:
    """Evaluate rows ``rows`` of the first swept dimension into ``result`` in place."""

    def part(a: np.ndarray) -> np.ndarray:
        return a[rows] if a.ndim and a.shape[0] > 1 else a

    target = result[:, :, rows] if result.ndim > 2 else result
    args = {name: part(a) for name, a in arrays.items()}
    S0 = args.pop("S0")
    if target.flags.c_contiguous:
        evaluate.mean_square(m, input_names, output_names, S0, out=target, errors="ignore", **args)
    else:  # a slice of the first swept dimension is strided across inputs and outputs
        target[...] = evaluate.mean_square(
            m, input_names, output_names, S0, errors="ignore", **args
        )


def _report_once(m, errors, result, arrays, dims, shape) -> None:
    nan = int(np.count_nonzero(np.isnan(result)))
    inf = int(np.count_nonzero(np.isposinf(result)))
    if nan + inf == 0:
        return
    from halfcar import problems

    named = [(name, np.broadcast_to(a, shape)) for name, a in arrays.items()]
    problems.report(
        m,
        "sweep",
        errors,
        nan,
        inf,
        result.size,
        lambda: problems.first_problem(m, named, shape, result),
        stacklevel=4,
    )


def _chunk_sizes(chunks, dims: list[str], shape: tuple[int, ...]) -> tuple:
    da = _optional("dask.array")

    if isinstance(chunks, dict):
        unknown = sorted(set(chunks) - set(dims))
        if unknown:
            raise ValueError(f"chunks name dimensions that are not swept: {unknown}; swept: {dims}")
        spec = tuple(chunks.get(d, -1) for d in dims)
    else:
        spec = chunks
    # A block of points holds up to 8 results each: 16 MiB of points is a
    # 128 MiB block of results, about 10 ms of work.
    return da.core.normalize_chunks(spec, shape, limit="16MiB", dtype=np.float64)


def _lazy(m, input_names, output_names, arguments, dims, shape, chunks):
    da = _optional("dask.array")

    sizes = _chunk_sizes(chunks, dims, shape)
    arrays = []
    names = []
    for name, array in arguments.items():
        values = _aligned(array, dims)
        block = tuple(c if n > 1 else (1,) for c, n in zip(sizes, values.shape, strict=True))
        arrays.append(da.from_array(values, chunks=block))
        names.append(name)
    return da.map_blocks(
        _evaluate_block,
        *arrays,
        names=tuple(names),
        model_name=m.name,
        definition_hash=m.definition_hash,
        input_names=tuple(input_names),
        output_names=tuple(output_names),
        new_axis=[0, 1],
        chunks=((len(input_names),), (len(output_names),), *sizes),
        dtype=np.float64,
        meta=np.empty((0,) * (2 + len(dims))),
    )


def _evaluate_block(*blocks, names, model_name, definition_hash, input_names, output_names):
    """One dask block: runs wherever dask sends it, so it checks the kernels there."""
    from halfcar.catalogue import model as find

    here = find(model_name)
    if here.definition_hash != definition_hash:
        raise RuntimeError(
            f"this worker's halfcar has other kernels for {model_name!r} than the client's "
            f"(definition {here.definition_hash[:12]} vs {definition_hash[:12]}): install the "
            "same halfcar-rms on every worker"
        )
    args = dict(zip(names, blocks, strict=True))
    S0 = args.pop("S0")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return evaluate.mean_square(
            here, list(input_names), list(output_names), S0, threads=1, errors="ignore", **args
        )


def _dimension_coordinate(dim: str, arguments: dict[str, xr.DataArray]) -> tuple | None:
    """The coordinate of swept dimension ``dim``, or None where no argument labels it.

    A plain 1-D sequence became an :func:`axis`, labelled by its values.  An
    ``xr.DataArray(values, dims="c")`` brings no coordinate, and its dimension
    stays unlabelled here too: xarray's own convention.
    """
    for array in arguments.values():
        if dim in array.coords and array.coords[dim].dims == (dim,):
            coord = array.coords[dim]
            return (dim, coord.values, coord.attrs)
    return None


def _coordinates(input_names, output_names, units, arguments, dims) -> dict[str, tuple]:
    coords = {
        "input": ("input", input_names),
        "output": ("output", output_names),
        "output_unit": ("output", units),
    }
    for dim in dims:
        coordinate = _dimension_coordinate(dim, arguments)
        if coordinate is not None:
            coords[dim] = coordinate
    for name, array in arguments.items():
        if name in dims:
            if array.dims != (name,):
                raise ValueError(
                    f"{name!r} names a swept dimension, but parameter {name} itself does not "
                    f"run along it alone (its dims: {array.dims}); give that dimension "
                    "another name"
                )
            continue
        coords[name] = (array.dims, array.values, array.attrs)
    return coords


def _dataset(m, values, input_names, output_names, arguments, dims) -> xr.Dataset:
    unit_of = {y.name: y.unit for y in m.outputs}
    units = [unit_of[y] for y in output_names]
    coords = _coordinates(input_names, output_names, units, arguments, dims)
    mean_square = xr.DataArray(
        values,
        dims=("input", "output", *dims),
        coords=coords,
        name="mean_square",
        attrs={
            "long_name": "mean square response, S0 * integral |H(jw)|^2 dw",
            "units": output_units(units, square=True),
        },
    )
    rms = (
        np.sqrt(mean_square)
        .rename("rms")
        .assign_attrs(long_name="root mean square response", units=output_units(units))
    )
    return xr.Dataset(
        {"mean_square": mean_square, "rms": rms},
        attrs={
            "model": m.name,
            "title": m.title,
            "source": m.source,
            "S0": f"two-sided density of the white input velocity, {S0_UNIT}",
            "conventions": "halfcar.problems: NaN outside the model's domain, "
            "+inf where not asymptotically stable",
        },
    )
