"""Throughput of the compiled evaluator against what a user would otherwise pick,
and against the bounds of the machine it runs on.

Run from the repository root after ``pip install -e '.[test,bench]'``::

    python benchmarks/throughput.py

In one run: the 8 mean squares of ``half_car_2dof``'s raw outputs (selected by
name) on a broadcast grid (2000 rear spring rates x 2000 semi-active damping
levels, every other parameter a scalar) into a reused ``out=``, beside
numpy's ``out.fill(1.0)`` of the same array, the same kernels built without
the result rules (``HC_NO_CHECKS``), 1 output of the 8, 1 thread; one-point
calls as an optimiser makes them; the alternatives (sympy, scipy, python-control)
on subsamples, their results checked against the evaluator's; and the bounds:
the instruction-slot bound counted from the kernels' object code
(benchmarks/object_code.py, at the clock measured here) and the write bound
of streaming stores (csrc/stream_bound.c), with the fraction of each the
evaluator reaches, for ``half_car_2dof`` and ``half_car_4dof``.  It checks
the targets of the performance issues.  Nothing here is a test: timings on a
shared machine are noisy, so they are reported, never asserted.
"""

from __future__ import annotations

import argparse
import platform
import subprocess
import sys
import tempfile
import time
import tracemalloc
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests"), str(ROOT / "benchmarks"), str(ROOT / "csrc")]

import object_code  # noqa: E402
from reference_ride import HALF_CAR_4DOF_OUTPUTS  # noqa: E402
from reference_weighted import WEIGHTED_OUTPUTS  # noqa: E402

import halfcar  # noqa: E402
from halfcar import dispatch  # noqa: E402
from halfcar.compiled import ffi, lib  # noqa: E402
from halfcar.dispatch import available_cores  # noqa: E402
from halfcar.evaluate import selection_kernel  # noqa: E402

MODEL = "half_car_2dof"
# The 8 pairs of the raw outputs, selected by name (a model may have more outputs).
INPUTS = ("heave", "pitch")
OUTPUTS = ("heave_velocity", "pitch_velocity", "front_deflection", "rear_deflection")
RIDE_MODEL = "half_car_4dof"
# Its 8 raw outputs, in the rows of the typed-in reference; the weighted ones follow.
RIDE_OUTPUTS = list(HALF_CAR_4DOF_OUTPUTS)
# (weighted output, the row of the acceleration it weights in RIDE_OUTPUTS, weighting)
WEIGHTED = [(name, RIDE_OUTPUTS.index(base), w) for name, base, w in WEIGHTED_OUTPUTS[RIDE_MODEL]]


@dataclass
class Result:
    name: str
    points: int
    seconds: float
    peak_bytes: int | None = None
    max_relative_difference: float | None = None

    @property
    def rate(self) -> float:
        return self.points / self.seconds


def grid(rows: int, columns: int) -> dict[str, np.ndarray]:
    """The benchmark grid: rear spring [N/m] x semi-active damping level c_s [N s/m]."""
    k = np.linspace(10e3, 40e3, rows)[:, None]
    c = np.linspace(200.0, 5000.0, columns)
    return {"k_s2": k, "c_on1": 2.2 * c, "c_off1": 0.2 * c, "c_on2": 2.2 * c, "c_off2": 0.2 * c}


def full_parameters(params: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Every parameter of the model, broadcast to the grid's shape."""
    values = dict(halfcar.model(MODEL).defaults, **params)
    shape = np.broadcast_shapes(*(np.shape(v) for v in values.values()))
    return {k: np.broadcast_to(np.asarray(v, dtype=float), shape) for k, v in values.items()}


def best_of(repeats: int, run: Callable[[], object]) -> tuple[float, object]:
    best, value = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        value = run()
        best = min(best, time.perf_counter() - start)
    return best, value


def peak_memory(run: Callable[[], object]) -> int:
    """Peak bytes traced (numpy allocations included) while ``run`` runs once."""
    tracemalloc.start()
    tracemalloc.reset_peak()
    run()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def relative_difference(values: np.ndarray, reference: np.ndarray) -> float:
    return float(np.max(np.abs(values - reference) / np.abs(reference)))


def parallel_fill(out: np.ndarray, threads: int) -> None:
    """numpy's ``fill`` of every element of ``out`` once, split between threads (numpy
    releases the GIL)."""
    pieces = np.array_split(out.reshape(-1), threads)
    with ThreadPoolExecutor(threads) as pool:
        list(pool.map(lambda piece: piece.fill(1.0), pieces))


def stream_fill(out: np.ndarray, threads: int) -> None:
    """``out`` written once with the kernels' streaming stores (csrc/stream_bound.c),
    split between threads: the write bound of a call into ``out``."""
    pieces = np.array_split(out.reshape(-1), threads)
    with ThreadPoolExecutor(threads) as pool:
        list(
            pool.map(
                lambda p: lib.halfcar_stream_fill(ffi.from_buffer("double[]", p), p.size, 1.0),
                pieces,
            )
        )


def without_checks(scratch: Path):
    """The kernels of both benchmarked models built with ``HC_NO_CHECKS`` (no
    admissibility, stability verdict or NaN/+inf rules): what the rules cost."""
    import build_extension

    return build_extension.build_variant([MODEL, RIDE_MODEL], ["HC_NO_CHECKS"], scratch)


def unchecked_call(variant, model: str, params: dict, out: np.ndarray, selection=None):
    """What ``halfcar.mean_square(model, out=out, **params)`` does, with ``variant``'s
    kernels: the same selection kernel, arguments and threads."""
    m = halfcar.model(model)
    values = dict(m.defaults, **params)
    arrays = [np.asarray(values[name], dtype=float) for name in m.parameter_names]
    shape = np.broadcast_shapes(*(a.shape for a in arrays))
    pairs = selection if selection is not None else list(range(len(m.pairs)))
    kernel, slots = selection_kernel(m, pairs)
    points = int(np.prod(shape))
    return lambda: dispatch.run(
        getattr(variant.lib, kernel),
        [*arrays, np.float64(1.0)],
        shape,
        slots,
        out,
        points,
        1,
        None,
    )


def interleaved(runs: list[tuple[str, Callable[[], object]]], repeats: int) -> list[float]:
    """The best time of each run, the runs interleaved so that they share whatever the
    other tenants of a shared machine are doing."""
    best = [np.inf] * len(runs)
    for _ in range(repeats):
        for k, (_, run) in enumerate(runs):
            best[k] = min(best[k], best_of(1, run)[0])
    return best


def bench_evaluator(params, shape, repeats, variant) -> tuple[list[Result], np.ndarray]:
    """The evaluator's 8 raw outputs into a reused ``out=`` on all cores and on 1, without
    the checks, 1 output of the 8, into new arrays; numpy's fill of the same array and
    the streaming-store fill (the write bound)."""
    points = int(np.prod(shape))
    cores = available_cores()
    out = np.empty((len(INPUTS), len(OUTPUTS), *shape))
    names = {"input": list(INPUTS), "output": list(OUTPUTS)}
    m = halfcar.model(MODEL)
    pairs = [m.pair_index(t, y) for t in INPUTS for y in OUTPUTS]
    reference = halfcar.mean_square(MODEL, **names, **params)
    flat = out.reshape(len(pairs), *shape)
    runs = [
        (
            f"halfcar, 8 outputs, {cores} threads, out=",
            lambda: halfcar.mean_square(MODEL, **names, out=out, **params),
            0,
        ),
        (
            "halfcar, 8 outputs, 1 thread, out=",
            lambda: halfcar.mean_square(MODEL, **names, out=out, threads=1, **params),
            0,
        ),
        (
            f"halfcar without the checks, {cores} threads",
            unchecked_call(variant, MODEL, params, flat, pairs),
            0,
        ),
        (
            f"halfcar, 1 output of 8, {cores} threads, out=",
            lambda: halfcar.mean_square(
                MODEL, "heave", "front_deflection", out=out[0, 2], **params
            ),
            0,
        ),
        (
            f"halfcar, 8 outputs, {cores} threads, new array",
            lambda: halfcar.mean_square(MODEL, **names, **params),
            None,
        ),
        ("numpy out.fill(1.0), the same array", lambda: out.fill(1.0), 0),
        (f"numpy fill, the same array, {cores} threads", lambda: parallel_fill(out, cores), 0),
        (f"streaming-store fill, {cores} threads", lambda: stream_fill(out, cores), 0),
    ]
    best = interleaved([(name, run) for name, run, _ in runs], repeats)
    results = [
        Result(name, points, seconds, peak_memory(run) if memory is None else memory)
        for (name, run, memory), seconds in zip(runs, best, strict=True)
    ]
    return results, reference


def closed_forms():
    """The 8 closed forms as SymPy expressions, and the parameter symbols in order."""
    from derive.derivation import derive_model
    from derive.models import HALF_CAR_2DOF

    derived = derive_model(HALF_CAR_2DOF)
    return list(derived.state_space.parameters), [
        derived.integral(p) for p in derived.unweighted_pairs
    ]


def bench_lambdify(params, reference, rows) -> Result:
    import sympy as sp

    symbols, exprs = closed_forms()
    function = sp.lambdify(symbols, exprs, modules="numpy", cse=True)
    sliced = full_parameters({k: v[:rows] if np.ndim(v) == 2 else v for k, v in params.items()})
    args = [sliced[str(s)] for s in symbols]
    seconds, values = best_of(2, lambda: np.array(function(*args)))
    memory = peak_memory(lambda: function(*args))
    expected = reference[:, :, :rows].reshape(8, *values.shape[1:])
    return Result(
        "sympy.lambdify (numpy, cse)",
        values[0].size,
        seconds,
        memory,
        relative_difference(values, expected),
    )


def bench_ufuncify(params, reference, rows) -> Result:
    import tempfile

    from sympy.utilities.autowrap import ufuncify

    symbols, exprs = closed_forms()
    with tempfile.TemporaryDirectory() as build:
        functions = [ufuncify(symbols, e, backend="numpy", tempdir=build) for e in exprs]
        sliced = full_parameters({k: v[:rows] if np.ndim(v) == 2 else v for k, v in params.items()})
        args = [np.ascontiguousarray(sliced[str(s)]) for s in symbols]
        seconds, values = best_of(2, lambda: np.array([f(*args) for f in functions]))
        memory = peak_memory(lambda: [f(*args) for f in functions])
    expected = reference[:, :, :rows].reshape(8, *values.shape[1:])
    return Result(
        "sympy ufuncify (8 ufuncs)",
        values[0].size,
        seconds,
        memory,
        relative_difference(values, expected),
    )


def sample_points(params, shape, count: int, seed: int = 1):
    """``count`` grid points: their parameter dicts and flat indices."""
    full = full_parameters(params)
    flat = np.random.default_rng(seed).choice(int(np.prod(shape)), count, replace=False)
    index = np.unravel_index(flat, shape)
    return [
        {k: float(v[tuple(i[n] for i in index)]) for k, v in full.items()} for n in range(count)
    ], index


def per_point(
    name: str, params, shape, reference, count: int, evaluate: Callable[[dict], np.ndarray]
) -> Result:
    points, index = sample_points(params, shape, count)
    start = time.perf_counter()
    values = np.array([evaluate(p) for p in points])  # (count, 2, 4)
    seconds = time.perf_counter() - start
    memory = peak_memory(lambda: evaluate(points[0]))
    expected = np.moveaxis(reference[(slice(None), slice(None), *index)], -1, 0)
    return Result(name, count, seconds, memory, relative_difference(values, expected))


def lyapunov(p: dict) -> np.ndarray:
    from reference_models import half_car_matrices, lyapunov_mean_squares

    return np.array([lyapunov_mean_squares(*half_car_matrices(p, t)) for t in ("heave", "pitch")])


def control_h2(p: dict) -> np.ndarray:
    import control
    from reference_models import half_car_matrices

    values = np.empty((2, 4))
    for i, t in enumerate(("heave", "pitch")):
        A, B = half_car_matrices(p, t)
        for j in range(4):
            system = control.ss(A, B, np.eye(4)[j : j + 1], 0.0)
            # ||H||_2^2 = (1/2 pi) integral |H|^2 dw, so E[y^2] = 2 pi S0 ||H||_2^2.
            values[i, j] = 2.0 * np.pi * control.norm(system, p=2) ** 2
    return values


def quadrature(p: dict) -> np.ndarray:
    from reference_models import half_car_matrices, quadrature_mean_square

    return np.array(
        [
            [quadrature_mean_square(*half_car_matrices(p, t), j) for j in range(4)]
            for t in ("heave", "pitch")
        ]
    )


def startup(runs: int = 9) -> tuple[float, float, float]:
    """Median seconds, each in a new process, for ``import numpy`` alone, for
    ``import halfcar`` (numpy included), and for the first call after it.

    Medians, not minima: a user's import is a typical one.  numpy's own import
    is most of halfcar's, so it is measured beside it in the same run.
    """
    code = (
        "import time; t0 = time.perf_counter(); import halfcar; t1 = time.perf_counter(); "
        "halfcar.mean_square('half_car_2dof', c_on1=980, c_off1=980, c_on2=980, c_off2=980); "
        "t2 = time.perf_counter(); print(t1 - t0, t2 - t1)"
    )
    numpy_only = (
        "import time; t0 = time.perf_counter(); import numpy; print(time.perf_counter() - t0)"
    )
    halfcar_runs, numpy_runs = [], []
    for _ in range(runs):
        for source, into in ((code, halfcar_runs), (numpy_only, numpy_runs)):
            out = subprocess.run(
                [sys.executable, "-c", source], capture_output=True, text=True, check=True, cwd=ROOT
            )
            into.append([float(x) for x in out.stdout.split()])
    numpy_s = float(np.median(np.array(numpy_runs)[:, 0]))
    import_s, first_s = np.median(np.array(halfcar_runs), axis=0)
    return numpy_s, float(import_s), float(first_s)


def machine() -> str:
    name = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                name = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (
        f"{name}, {available_cores()} cores, Python {platform.python_version()}, "
        f"numpy {np.__version__}"
    )


def object_code_summary() -> str:
    """What the compiled kernels hold: AVX-512 / AVX2 / FMA instructions, and which run here."""
    try:
        functions = object_code.disassemble(object_code.extension_library())
    except FileNotFoundError as missing:
        return f"object code: not inspected ({missing})"
    instructions = [i for body in functions.values() for i in body]
    counts = {
        "AVX-512 (zmm)": sum("%zmm" in i.operands for i in instructions),
        "AVX2 (ymm)": sum("%ymm" in i.operands for i in instructions),
        "FMA": sum(i.mnemonic.startswith("vfmadd") for i in instructions),
    }
    cpuinfo = Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").exists() else ""
    here = object_code.clone_here(cpuinfo) or "baseline"
    found = ", ".join(f"{name} {count} instructions" for name, count in counts.items())
    return f"object code: {found}; this CPU runs the {here} clone"


def ride_lyapunov(p: dict) -> np.ndarray:
    """All 16 mean squares of the half car on tyres at one point, by two scipy Lyapunov
    solves of the state matrices typed in from docs/model.md (tests/reference_ride.py)."""
    import scipy.linalg
    from reference_ride import half_car_4dof

    values = np.empty((2, 8))
    for i, t in enumerate(("heave", "pitch")):
        A, B, rows = (np.array(m, dtype=float) for m in half_car_4dof(p, t, number=float))
        B = B[:, None]
        C = rows
        P = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
        values[i] = 2.0 * np.pi * np.einsum("ij,jk,ik->i", C, P, C)
    return values


def per_point_on_grid(
    name: str, params: dict, reference: np.ndarray, count: int, solve: Callable
) -> Result:
    """``solve`` (all pairs at one point of ``RIDE_MODEL``) timed on ``count`` random points
    of the grid ``params``, and its largest difference from ``reference`` there."""
    shape = reference.shape[2:]
    defaults = halfcar.model(RIDE_MODEL).defaults
    flat = np.random.default_rng(1).choice(int(np.prod(shape)), count, replace=False)
    rows, columns = np.unravel_index(flat, shape)
    samples = [
        {**defaults, **{k: float(np.broadcast_to(v, shape)[r, c]) for k, v in params.items()}}
        for r, c in zip(rows, columns, strict=True)
    ]
    start = time.perf_counter()
    values = np.array([solve(p) for p in samples])
    seconds = time.perf_counter() - start
    expected = np.moveaxis(reference[:, :, rows, columns], -1, 0)
    return Result(name, count, seconds, None, relative_difference(values, expected))


def bench_ride(size: int, repeats: int, variant) -> tuple[list[Result], list[tuple[str, bool]]]:
    """half_car_4dof, its 16 raw mean squares on the same kind of grid, 2 and 1 threads
    into a reused out=, without the checks, the streaming-store fill of the same array,
    against scipy's Lyapunov solver per point, in one run."""
    params = grid(size, size)
    shape = (size, size)
    points, cores = size * size, available_cores()
    out = np.empty((len(INPUTS), len(RIDE_OUTPUTS), *shape))
    raw = {"input": list(INPUTS), "output": RIDE_OUTPUTS}
    m = halfcar.model(RIDE_MODEL)
    pairs = [m.pair_index(t, y) for t in INPUTS for y in RIDE_OUTPUTS]
    runs = [
        (
            f"{RIDE_MODEL}, {cores} threads, out=",
            lambda: halfcar.mean_square(RIDE_MODEL, **raw, out=out, **params),
        ),
        (
            f"{RIDE_MODEL}, 1 thread, out=",
            lambda: halfcar.mean_square(RIDE_MODEL, **raw, out=out, threads=1, **params),
        ),
        (
            f"{RIDE_MODEL} without the checks, {cores} threads",
            unchecked_call(variant, RIDE_MODEL, params, out.reshape(len(pairs), *shape), pairs),
        ),
        (f"streaming-store fill, {cores} threads", lambda: stream_fill(out, cores)),
    ]
    best = interleaved(runs, repeats)
    reference = halfcar.mean_square(RIDE_MODEL, **raw, **params)
    results = [Result(name, points, t, 0) for (name, _), t in zip(runs, best, strict=True)]
    lyap = per_point_on_grid(
        f"{RIDE_MODEL}: scipy solve_continuous_lyapunov", params, reference, 400, ride_lyapunov
    )
    results.append(lyap)
    default, one, unchecked = results[0], results[1], results[2]
    checks = [
        (
            f"{RIDE_MODEL}: {cores} threads >= 1.8x 1 thread: {default.rate / one.rate:.2f}x",
            default.rate >= 1.8 * one.rate,
        ),
        (
            f"{RIDE_MODEL}: the checks cost <= 10 %: "
            f"{default.seconds / unchecked.seconds - 1:+.0%}",
            default.seconds <= 1.1 * unchecked.seconds,
        ),
        (
            f"{RIDE_MODEL} >= 1e4x scipy Lyapunov: {default.rate / lyap.rate:.3g}x",
            default.rate >= 1e4 * lyap.rate,
        ),
    ]
    return results, checks


def _float_filter(name: str) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, float]]:
    """The weighting's second-order sections (tests/reference_weighted.py) in float64."""
    from reference_weighted import filter_sections

    return [
        (
            np.array(A.tolist(), dtype=float),
            np.array(B.tolist(), dtype=float).ravel(),
            np.array(C.tolist(), dtype=float).ravel(),
            float(D),
        )
        for A, B, C, D in filter_sections(name)
    ]


def _series(A, b, c, d, sections):
    """The vehicle ``(A, b, c, d)`` followed by each filter section: ``(A, b, c)``."""
    for Af, bf, cf, df in sections:
        n, m = len(A), len(Af)
        whole = np.zeros((n + m, n + m))
        whole[:n, :n], whole[n:, :n], whole[n:, n:] = A, np.outer(bf, c), Af
        A, b, c, d = whole, np.concatenate([b, bf * d]), np.concatenate([df * c, cf]), df * d
    return A, b, c


def weighted_lyapunov(p: dict, filters: dict) -> np.ndarray:
    """The 6 weighted mean squares at one point: scipy's Lyapunov solver on each order-16
    (or 14) series system of the typed-in vehicle and the typed-in filter."""
    import scipy.linalg
    from reference_ride import half_car_4dof

    values = np.empty((2, len(WEIGHTED)))
    for i, t in enumerate(("heave", "pitch")):
        A, B, rows = (np.array(m, dtype=float) for m in half_car_4dof(p, t, number=float))
        for j, (_, row, w) in enumerate(WEIGHTED):
            As, bs, cs = _series(A, B, rows[row], 0.0, filters[w])
            P = scipy.linalg.solve_continuous_lyapunov(As, -np.outer(bs, bs))
            values[i, j] = 2.0 * np.pi * cs @ P @ cs
    return values


def bench_weighted(size: int, repeats: int) -> tuple[list[Result], list[tuple[str, bool]]]:
    """half_car_4dof's three ISO 2631-1 weighted outputs for both inputs (6 mean squares),
    Wk alone, and the seed car's three, against scipy's Lyapunov solver on the series
    systems; the largest difference is scipy's (tests/reference_weighted.py is the truth)."""
    params = grid(size, size)
    shape = (size, size)
    points, cores = size * size, available_cores()
    names = [name for name, _, _ in WEIGHTED]
    out, wk_out = np.empty((2, len(names), *shape)), np.empty((2, 1, *shape))
    runs = [
        (f"{RIDE_MODEL} weighted, {cores} threads, out=", RIDE_MODEL, names, out, None),
        (f"{RIDE_MODEL} weighted, 1 thread, out=", RIDE_MODEL, names, out, 1),
        (f"{RIDE_MODEL} Wk only, {cores} threads, out=", RIDE_MODEL, names[:1], wk_out, None),
        (f"{MODEL} weighted, {cores} threads, out=", MODEL, names, out, None),
    ]
    best = [np.inf] * len(runs)
    for _ in range(repeats):
        for k, (_, model, selected, target, threads) in enumerate(runs):
            seconds, _ = best_of(
                1,
                lambda m=model, y=selected, o=target, n=threads: halfcar.mean_square(
                    m, None, y, out=o, threads=n, **params
                ),
            )
            best[k] = min(best[k], seconds)
    results = [Result(name, points, t, 0) for (name, *_), t in zip(runs, best, strict=True)]
    reference = halfcar.mean_square(RIDE_MODEL, None, names, **params)
    filters = {w: _float_filter(w) for _, _, w in WEIGHTED}
    results.append(
        per_point_on_grid(
            f"{RIDE_MODEL} weighted: scipy Lyapunov, order 16",
            params,
            reference,
            100,
            lambda p: weighted_lyapunov(p, filters),
        )
    )
    default = results[0]
    checks = [
        (
            f"{RIDE_MODEL} weighted, both inputs, {cores} threads >= 1e7 points/s: "
            f"{default.rate:.3g}",
            default.rate >= 1e7,
        )
    ]
    return results, checks


def table(results: list[Result], evaluator_rate: float) -> str:
    head = (
        f"| {'alternative':42s} | {'points':>9s} | {'points/s':>10s} | "
        f"{'halfcar speed-up':>16s} | {'peak MB':>8s} | {'max rel. diff':>13s} |"
    )
    lines = [head, "|" + "|".join("-" * (len(c)) for c in head.split("|")[1:-1]) + "|"]
    for r in results:
        memory = "-" if r.peak_bytes is None else f"{r.peak_bytes / 1e6:.1f}"
        diff = "-" if r.max_relative_difference is None else f"{r.max_relative_difference:.1e}"
        lines.append(
            f"| {r.name:42s} | {r.points:9d} | {r.rate:10.3g} | "
            f"{evaluator_rate / r.rate:16.3g} | {memory:>8s} | {diff:>13s} |"
        )
    return "\n".join(lines)


def small_calls(calls: int, repeats: int) -> list[tuple[str, float]]:
    """Seconds per call of one point given as Python floats, as an optimiser makes them,
    and per evaluation of a scipy.optimize.minimize over the damping."""
    import scipy.optimize

    car = {"c_on1": 2156.0, "c_off1": 196.0, "c_on2": 2156.0, "c_off2": 196.0}
    m = halfcar.model(MODEL)
    values = [*(dict(m.defaults, **car)[n] for n in m.parameter_names), 1.0]
    kernel, slots = selection_kernel(m, list(range(len(m.pairs))))
    point = getattr(lib, kernel + "_point")
    c_values, c_sel = ffi.new("double[]", values), ffi.new("int64_t[]", slots)
    c_out = ffi.new("double[]", len(slots))
    runs = [
        ("halfcar.mean_square, every output", lambda: halfcar.mean_square(MODEL, **car)),
        (
            "halfcar.rms, 1 output",
            lambda: halfcar.rms(MODEL, "heave", "front_deflection", **car),
        ),
        (
            "the compiled one-point entry, through cffi",
            lambda: point(c_values, len(slots), c_sel, c_out),
        ),
    ]
    results = []
    for name, run in runs:
        seconds = min(
            best_of(1, lambda r=run: [r() for _ in range(calls)])[0] for _ in range(repeats)
        )
        results.append((name, seconds / calls))

    def objective(x: np.ndarray) -> float:
        return halfcar.rms(
            MODEL, "heave", "heave_velocity", c_on1=x[0], c_off1=x[1], c_on2=x[0], c_off2=x[1]
        )

    start = time.perf_counter()
    found = scipy.optimize.minimize(
        objective, x0=[1000.0, 500.0], method="Nelder-Mead", bounds=[(50.0, 2e4)] * 2
    )
    seconds = time.perf_counter() - start
    results.append(
        (f"scipy.optimize.minimize over c_on, c_off ({found.nfev} calls)", seconds / found.nfev)
    )
    return results


def clock_hz(adds: int = 2 * 10**8, repeats: int = 5) -> float | None:
    """Cycles per second of this core as it runs (csrc/stream_bound.c), None if unknown."""
    if lib.halfcar_dependent_adds(64) == 0:
        return None
    return adds / min(
        best_of(1, lambda: lib.halfcar_dependent_adds(adds))[0] for _ in range(repeats)
    )


@dataclass
class Bound:
    model: str
    outputs: int
    loop: object_code.Loop
    cycles_per_point: float  # the instruction-slot bound of one core
    slot_rate: float  # points/s of one core at the measured clock
    write_rate: float  # points/s the streaming stores can write, every core
    one_thread: float  # points/s the evaluator reached on 1 thread, out=
    reached: float  # points/s it reached on every core, out=


def bound(model: str, pairs: list[int], rates: tuple[float, float], write_bytes_per_s, clock):
    """The two bounds of ``model``'s kernel for ``pairs`` on this machine, beside the
    ``(1 thread, every core)`` rates reached; None where the object code or the pipes
    are not known here.  The slot bound is one core's: how many cores' pipes the
    threads really get is what the 1-thread and all-core rows show (on a machine
    whose vCPUs share one core's floating point, one)."""
    cpuinfo = Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").exists() else ""
    pipes, clone = object_code.machine_pipes(cpuinfo), object_code.clone_here(cpuinfo)
    if pipes is None or clone is None or clock is None:
        return None
    kernel, _ = selection_kernel(halfcar.model(model), pairs)
    block = f"{kernel}_raw"  # the raw outputs' group (templates/model_kernel.c.j2)
    loop = object_code.block_kernel_loops(object_code.extension_library(), [block], clone)[block]
    cycles = pipes.cycles(loop) / loop.points
    return Bound(
        model,
        len(pairs),
        loop,
        cycles,
        clock / cycles,
        write_bytes_per_s / (8 * len(pairs)),
        *rates,
    )


def bounds_table(found: list[Bound], clock: float) -> str:
    cpuinfo = Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").exists() else ""
    pipes = object_code.machine_pipes(cpuinfo)
    lines = [
        f"pipes: {pipes.name}: {pipes.vector} vector pipes, {pipes.multiply} of them multiply, "
        f"{pipes.loads} loads and {pipes.stores} store per cycle; clock {clock / 1e9:.2f} GHz "
        f"(measured, 1 thread busy)",
        "| model, outputs | per point: vector / mul+FMA / loads / stores | slot bound of a "
        "core: cycles/point, points/s | 1 thread reached (of it) | write bound points/s | "
        f"{available_cores()} threads reached (of it) |",
        "|---|---|---|---|---|---|",
    ]
    for b in found:
        n = b.loop.points
        per_point = (
            f"{b.loop.vector_operations / n:.1f} / {b.loop.multiply / n:.1f} / "
            f"{b.loop.loads / n:.1f} / {b.loop.stores / n:.1f}"
        )
        lines.append(
            f"| {b.model}, {b.outputs} | {per_point} | {b.cycles_per_point:.1f}, "
            f"{b.slot_rate:.3g} | {b.one_thread:.3g} ({b.one_thread / b.slot_rate:.0%}) | "
            f"{b.write_rate:.3g} | {b.reached:.3g} ({b.reached / b.write_rate:.0%}) |"
        )
    return "\n".join(lines)


def small_calls_table(calls: list[tuple[str, float]]) -> str:
    lines = ["| one-point call | us per call | calls/s |", "|---|---|---|"]
    lines += [f"| {name} | {seconds * 1e6:.2f} | {1 / seconds:.3g} |" for name, seconds in calls]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", type=int, default=2000, help="grid side (default 2000)")
    parser.add_argument("--repeats", type=int, default=15, help="timing repeats (best of)")
    parser.add_argument(
        "--ride-only", action="store_true", help=f"only the {RIDE_MODEL} rows (order 8)"
    )
    args = parser.parse_args(argv)
    cores = available_cores()
    print(f"machine: {machine()}")
    print(object_code_summary())
    with tempfile.TemporaryDirectory() as scratch:
        variant = without_checks(Path(scratch))
        ride, ride_checks = bench_ride(min(args.size, 1000), max(3, args.repeats // 3), variant)
        weighted, weighted_checks = bench_weighted(min(args.size, 1000), max(3, args.repeats // 3))
        ride_checks += weighted_checks
        if args.ride_only:
            print(
                f"grid: {min(args.size, 1000)} squared points, the 16 raw mean squares of "
                f"{RIDE_MODEL}"
            )
            print(table(ride, ride[0].rate))
            print("\nISO 2631-1 weighted outputs, both inputs:")
            print(table(weighted, weighted[0].rate))
            for text, ok in ride_checks:
                print(f"  [{'met' if ok else 'MISSED'}] {text}")
            return 0
        params = grid(args.size, args.size)
        shape = (args.size, args.size)
        print(f"grid: {args.size} x {args.size} points, the 8 raw-output mean squares of {MODEL}\n")
        fast, reference = bench_evaluator(params, shape, args.repeats, variant)
    slow = [
        bench_lambdify(params, reference, rows=max(1, args.size // 20)),
        bench_ufuncify(params, reference, rows=max(1, args.size // 100)),
        per_point("scipy solve_continuous_lyapunov", params, shape, reference, 2000, lyapunov),
        per_point("python-control norm(p=2)", params, shape, reference, 100, control_h2),
        per_point("scipy.integrate.quad", params, shape, reference, 3, quadrature),
    ]
    default, one, unchecked, single, new, fill, _, streamed = fast
    results = fast + slow
    print(table(results, default.rate))
    calls = small_calls(calls=20000, repeats=5)
    print("\n" + small_calls_table(calls))
    print(f"\nThe half car on tyres, order 8, its 16 raw mean squares ({RIDE_MODEL}):")
    print(table(ride, ride[0].rate))
    print("\nISO 2631-1 weighted outputs (a_w), both inputs:")
    print(table(weighted, weighted[0].rate))

    clock = clock_hz()
    m = halfcar.model(MODEL)
    pairs = [m.pair_index(t, y) for t in INPUTS for y in OUTPUTS]
    bytes_per_s = 8 * len(pairs) * streamed.rate
    ride_model = halfcar.model(RIDE_MODEL)
    ride_pairs = [ride_model.pair_index(t, y) for t in INPUTS for y in RIDE_OUTPUTS]
    ride_bytes_per_s = 8 * len(ride_pairs) * ride[3].rate
    found = [
        b
        for b in (
            bound(MODEL, pairs, (one.rate, default.rate), bytes_per_s, clock),
            bound(RIDE_MODEL, ride_pairs, (ride[1].rate, ride[0].rate), ride_bytes_per_s, clock),
        )
        if b is not None
    ]
    if found:
        print("\nBounds (instruction slots from the object code; streaming-store writes):")
        print(bounds_table(found, clock))
    numpy_s, import_s, first_s = startup()
    print(
        f"\nimport halfcar (median of 9 new processes): {import_s * 1e3:.1f} ms, of which "
        f"import numpy alone takes {numpy_s * 1e3:.1f} ms; first call after import: "
        f"{first_s * 1e3:.2f} ms"
    )

    control_rate = next(r for r in slow if r.name.startswith("python-control")).rate
    ufunc_rate = next(r for r in slow if r.name.startswith("sympy ufuncify")).rate
    scalar = calls[0][1]
    checks = [
        (
            f"8 outputs into out= <= 1.0x numpy's out.fill(1.0): "
            f"{default.seconds / fill.seconds:.2f}x",
            default.seconds <= fill.seconds,
        ),
        (
            f"the checks cost <= 10 %: {default.seconds / unchecked.seconds - 1:+.0%}",
            default.seconds <= 1.1 * unchecked.seconds,
        ),
        (
            f"1 output of 8 <= 0.4x all 8: {single.seconds / default.seconds:.2f}x",
            single.seconds <= 0.4 * default.seconds,
        ),
        (
            f"a one-point call <= 10 us: {scalar * 1e6:.2f} us ({1 / scalar:.3g} calls/s)",
            scalar <= 10e-6,
        ),
        (
            f"{cores} threads >= 1.8x 1 thread: {default.rate / one.rate:.2f}x",
            default.rate >= 1.8 * one.rate,
        ),
        (f">= 100x ufuncify: {default.rate / ufunc_rate:.3g}x", default.rate >= 100 * ufunc_rate),
        (
            f">= 1e5x python-control: {default.rate / control_rate:.3g}x",
            default.rate >= 1e5 * control_rate,
        ),
    ]
    checks += ride_checks
    agree = all(
        r.max_relative_difference is None or r.max_relative_difference < 1e-8
        for r in results + ride + [w for w in weighted if "scipy" not in w.name]
    )
    print("\ntargets:")
    for text, ok in checks:
        print(f"  [{'met' if ok else 'MISSED'}] {text}")
    print(f"  [{'met' if agree else 'MISSED'}] every alternative agrees to 1e-8 relative")
    print(
        f"  [info] into new arrays (page faults: the kernel zeroes them first): "
        f"{new.rate:.3g} points/s"
    )
    return 0 if agree else 1


if __name__ == "__main__":
    sys.exit(main())
