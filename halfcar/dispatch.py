"""Calling a compiled strided loop, split between threads.

Every thread runs the same compiled loop over the whole flat range of points,
taking chunks from one shared counter until none is left (csrc/strided_loop.inc),
so the work splits itself by how fast each thread runs; cffi releases the GIL
during each call, so they run in parallel and write disjoint parts of the
output.  Each point is computed by the same code whatever the split, so
results do not depend on the number of threads.
"""

from __future__ import annotations

import functools
import os

import numpy as np

from halfcar.compiled import ffi

# Below this many points per thread, handing out work costs more than it saves.
POINTS_PER_THREAD = 1 << 15

# csrc/hc_common.h: the caller checked every argument (strided loop flags).
ARGUMENTS_ADMISSIBLE = 1


def available_cores() -> int:
    """Cores this process may run on: the default number of threads."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


@functools.lru_cache(maxsize=4)
def _pool(workers: int):
    # Imported here: concurrent.futures (and logging with it) is a few ms of
    # `import halfcar` that single-threaded calls never need.
    from concurrent.futures import ThreadPoolExecutor

    return ThreadPoolExecutor(max_workers=workers, thread_name_prefix="halfcar")


def in_parts(piece, total: int, threads: int) -> list:
    """``piece(first, stop)`` over ``[0, total)`` in contiguous parts, one per thread (at
    most ``threads`` and ``total``), run side by side; each part's return value, in order."""
    count = max(1, min(threads, total))
    bounds = np.linspace(0, total, count + 1).astype(np.int64).tolist()
    if count == 1:
        return [piece(0, total)]
    return list(_pool(count).map(piece, bounds[:-1], bounds[1:]))


def thread_count(threads: int | None, points: int) -> int:
    """Threads to use for ``points`` points: ``threads`` (default all cores), fewer if small."""
    if threads is None:
        threads = available_cores()
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ValueError(f"threads must be a positive integer or None, got {threads!r}")
    return int(max(1, min(threads, points // POINTS_PER_THREAD)))


def readable_inputs(arrays: list[np.ndarray], out: np.ndarray) -> list[np.ndarray]:
    """``arrays`` made safe for the compiled loop to read while it writes ``out``.

    The loop reads each argument as ``double *``: an array not aligned to 8
    bytes (``np.frombuffer(..., offset=4)``) would be undefined behaviour, so
    it is copied.  An argument that may share memory with ``out`` is copied
    too, so that the result is as if every input were read before any output
    was written (numpy's rule for ufuncs).  Copies are of the arguments as
    given, never of their broadcast shape.
    """
    return [a.copy() if not a.flags.aligned or np.may_share_memory(a, out) else a for a in arrays]


def _address(a: np.ndarray):
    """``a``'s first element as ``const char *``: through the buffer protocol where
    ``a`` is contiguous (a fraction of a microsecond), else numpy's ctypes
    address (the first element of a strided or reversed view)."""
    if a.flags.c_contiguous:
        return ffi.cast("const char *", ffi.from_buffer("char[]", a))
    return ffi.cast("const char *", a.ctypes.data)


def _strides(a: np.ndarray, ndim: int) -> list[int]:
    """``a``'s byte strides over an ``ndim``-dimensional broadcast shape: 0 along the
    dimensions it is broadcast over (numpy's rule), so it is never copied."""
    lead = [0] * (ndim - a.ndim)
    return lead + [0 if n == 1 else s for n, s in zip(a.shape, a.strides, strict=True)]


def run(
    kernel,
    arrays: list[np.ndarray],
    shape: tuple[int, ...],
    selection: list[int],
    out: np.ndarray,
    stride_sel: int,
    stride_point: int,
    threads: int | None,
    admissible=None,
) -> tuple[int, int]:
    """Evaluate every point of ``shape`` with ``kernel``, writing ``out``.

    Parameters
    ----------
    kernel
        A compiled strided loop: ``<model>_mean_square``, one of its selection
        kernels, or ``<model>_coefficients``.
    arrays
        The point arguments as float64 arrays that broadcast to ``shape``.
    selection
        Which of the kernel's per-point results to write, in order.
    out, stride_sel, stride_point
        Result ``s`` of flat point ``i`` goes to
        ``out.flat[s * stride_sel + i * stride_point]``.  An ``out`` that is
        not aligned to 8 bytes is filled through an aligned temporary (the
        kernels store whole, aligned doubles).
    threads
        As for :func:`thread_count`.  The threads take chunks of points from
        one shared counter (csrc/strided_loop.inc), so a thread the machine
        slows down does less of the work instead of holding up the call.
    admissible
        The model's compiled ``<model>_arguments_admissible``, or None.  Where
        it finds every element of every argument admissible (one pass over
        each argument's own elements), the loop skips its per-block checks.

    Returns
    -------
    (int, int)
        How many of the results written are NaN and how many +inf.
    """
    arrays = readable_inputs(arrays, out)
    if not out.flags.aligned:
        aligned = np.empty_like(out)
        counts = run(
            kernel, arrays, shape, selection, aligned, stride_sel, stride_point, threads, admissible
        )
        out[...] = aligned
        return counts
    ndim = len(shape)
    points = int(np.prod(shape, dtype=np.int64))
    c_args = ffi.new("const char *[]", [_address(a) for a in arrays])
    c_strides = ffi.new("int64_t[]", [s for a in arrays for s in _strides(a, ndim)] or [0])
    c_shape = ffi.new("int64_t[]", list(shape) or [0])
    c_sel = ffi.new("int64_t[]", selection or [0])
    c_out = (
        ffi.from_buffer("double[]", out, require_writable=True)
        if out.flags.c_contiguous
        else ffi.cast("double *", out.ctypes.data)
    )
    flags = 0
    if admissible is not None and points and admissible(ndim, c_shape, c_args, c_strides):
        flags = ARGUMENTS_ADMISSIBLE
    count = thread_count(threads, points)
    shared = ffi.new("int64_t[1]", [0]) if count > 1 else ffi.NULL

    def piece(_: int = 0) -> tuple[int, int, int]:
        counts = ffi.new("int64_t[2]")
        status = kernel(
            ndim,
            c_shape,
            c_args,
            c_strides,
            0,
            points,
            len(selection),
            c_sel,
            c_out,
            stride_sel,
            stride_point,
            counts,
            shared,
            flags,
        )
        return status, counts[0], counts[1]

    pieces = [piece()] if count == 1 else list(_pool(count).map(piece, range(count)))
    if any(status for status, _, _ in pieces):  # pragma: no cover - arguments are validated
        raise RuntimeError(f"compiled kernel rejected its arguments ({pieces})")
    return sum(p[1] for p in pieces), sum(p[2] for p in pieces)
