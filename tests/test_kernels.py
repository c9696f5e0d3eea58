"""The kernels' shortcuts give the bits of the plain way, for every model.

Each shortcut of the compiled evaluator (the per-pair selection kernels, the
one-point entry, arguments checked once per call, the result rules applied
after a block's loop and only where needed) must change no result: each test
compares one with the way around it, bit for bit, on points inside and
outside every model's domain.
"""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest

import halfcar
from halfcar import dispatch
from halfcar.compiled import ffi, lib
from halfcar.evaluate import selection_kernel

MODELS = halfcar.models()


def _random_points(m: halfcar.Model, rng: np.random.Generator, size: int) -> dict:
    """Every parameter of ``m`` around its default, over a factor of 2 either way;
    the dampers, which have none, passive at 200-5000 N s/m (stable cars)."""
    points = {}
    damping = 1000.0 * rng.uniform(0.2, 5.0, size)
    for name in m.parameter_names:
        if name in m.defaults:
            points[name] = m.defaults[name] * rng.uniform(0.5, 2.0, size)
        else:
            points[name] = damping
    return points


def _with_problems(m: halfcar.Model, points: dict, rng: np.random.Generator) -> dict:
    """``points`` with some outside the domain (a negative or NaN first parameter)
    and some not asymptotically stable (every dissipation, the parameters of
    domain "nonnegative", at 0: nothing damps the car), scattered over blocks."""
    points = {k: v.copy() for k, v in points.items()}
    size = len(next(iter(points.values())))
    first = m.parameter_names[0]
    for index in rng.choice(size, 6, replace=False)[:3]:
        points[first][index] = -points[first][index]
    points[first][rng.integers(size)] = np.nan
    dampers = [p.name for p in m.parameters if p.domain == "nonnegative"]
    for index in rng.choice(size, 4, replace=False):
        for name in dampers:
            points[name][index] = 0.0
    return points


@pytest.mark.parametrize("model", MODELS)
def test_every_selection_kernel_gives_the_bits_of_the_all_pairs_kernel(model, rng) -> None:
    m = halfcar.model(model)
    points = _with_problems(m, _random_points(m, rng, 600), rng)
    every = halfcar.mean_square(model, errors="ignore", **points)
    assert np.isnan(every).any() and np.isinf(every).any()
    for i, t in enumerate(m.input_names):
        for j, y in enumerate(m.output_names):
            alone = halfcar.mean_square(model, t, y, errors="ignore", **points)
            np.testing.assert_array_equal(alone, every[i, j], err_msg=f"{t} -> {y}")


@pytest.mark.parametrize("model", MODELS)
def test_one_pair_is_asked_of_its_own_kernel_where_the_model_has_one(model) -> None:
    m = halfcar.model(model)
    kernels = dict(m.selection_kernels)
    for pair in range(len(m.pairs)):
        name, slots = selection_kernel(m, [pair])
        assert pair in kernels[name] and slots == [kernels[name].index(pair)]
        smallest = min(len(p) for p in kernels.values() if pair in p)
        assert len(kernels[name]) == smallest


@pytest.mark.parametrize("model", MODELS)
def test_the_one_point_entry_gives_the_bits_of_the_array_path(model, rng) -> None:
    m = halfcar.model(model)
    points = _with_problems(m, _random_points(m, rng, 40), rng)
    for index in range(40):
        plain = {k: float(v[index]) for k, v in points.items()}
        as_arrays = {k: np.array(v) for k, v in plain.items()}  # 0-d: the numpy path
        for selection in ((None, None), (m.input_names[-1], m.output_names[-1])):
            one = halfcar.mean_square(model, *selection, errors="ignore", **plain)
            array = halfcar.mean_square(model, *selection, errors="ignore", **as_arrays)
            np.testing.assert_array_equal(one, array)


def test_the_one_point_entry_reports_problems_like_any_call() -> None:
    bad = {"m_s": -730.0, "c_on1": 980.0, "c_off1": 980.0, "c_on2": 980.0, "c_off2": 980.0}
    with pytest.warns(RuntimeWarning) as scalar:
        halfcar.mean_square("half_car_2dof", **bad)
    with pytest.warns(RuntimeWarning) as array:
        halfcar.mean_square("half_car_2dof", **{k: np.array(v) for k, v in bad.items()})
    assert [str(w.message) for w in scalar] == [str(w.message) for w in array]
    with pytest.raises(ValueError, match="m_s"):
        halfcar.mean_square("half_car_2dof", errors="raise", **bad)


@pytest.mark.parametrize("model", MODELS)
def test_arguments_checked_once_per_call_change_no_bit(model, rng) -> None:
    # All admissible: the call checks each argument once and the loop skips its
    # per-block pass.  One inadmissible point more: every block is checked.
    m = halfcar.model(model)
    points = _random_points(m, rng, 700)
    checked_once = halfcar.mean_square(model, **points)
    assert np.isfinite(checked_once).all()
    first = m.parameter_names[0]
    spoilt = {k: np.append(v, -1.0 if k == first else v[0]) for k, v in points.items()}
    per_block = halfcar.mean_square(model, errors="ignore", **spoilt)
    np.testing.assert_array_equal(per_block[..., :-1], checked_once)
    assert np.isnan(per_block[..., -1]).all()


@pytest.mark.parametrize("model", MODELS)
def test_rules_applied_after_a_blocks_loop_match_each_point_alone(model, rng) -> None:
    # One block of 256 points with every kind of problem in it, so the rules
    # run after its loop; a point alone in its block of 1 has them only if it
    # needs them.  Overflow: an S0 that turns the largest results into +inf
    # before the rules, which make them NaN.
    m = halfcar.model(model)
    points = _with_problems(m, _random_points(m, rng, 256), rng)
    S0 = np.ones(256)
    S0[rng.choice(256, 5, replace=False)] = 1e308
    S0[7] = 0.0
    block = halfcar.mean_square(model, S0=S0, errors="ignore", **points)
    assert np.isnan(block[..., S0 == 1e308]).any()
    for index in range(256):
        alone = halfcar.mean_square(
            model, S0=S0[index], errors="ignore", **{k: v[index] for k, v in points.items()}
        )
        np.testing.assert_array_equal(block[..., index], alone)
    assert (block[..., 7][np.isfinite(block[..., 7])] == 0.0).all()


@pytest.mark.parametrize("model", MODELS)
def test_nan_and_inf_counts_are_those_written(model, rng) -> None:
    # Counted only in the blocks whose kernel says it wrote some: the counts
    # must still be every NaN and +inf of the result, in every output order.
    m = halfcar.model(model)
    points = _with_problems(m, _random_points(m, rng, 3000), rng)
    arrays = [np.asarray(points[name]) for name in m.parameter_names] + [np.float64(1.0)]
    pairs = len(m.pairs)
    for selection in (list(range(pairs)), [pairs - 1], [pairs - 1, 0]):
        kernel, slots = selection_kernel(m, selection)
        out = np.empty((len(selection), 3000))
        nan, inf = dispatch.run(
            getattr(lib, kernel),
            arrays,
            (3000,),
            slots,
            out,
            3000,
            1,
            threads=2,
            admissible=getattr(lib, m.kernels["arguments_admissible"]),
        )
        assert (nan, inf) == (np.isnan(out).sum(), np.isinf(out).sum())
        assert nan > 0 and inf > 0


def test_stream_fill_writes_exactly_its_range() -> None:
    # The benchmark's write bound: unaligned start, a length no vector divides.
    out = np.zeros(5000)
    lib.halfcar_stream_fill(ffi.from_buffer("double[]", out[3:]), 4990, 2.5)
    assert (out[:3] == 0.0).all() and (out[3:4993] == 2.5).all() and (out[4993:] == 0.0).all()


@pytest.mark.skipif(
    shutil.which("cc") is None and not os.environ.get("CI"),
    reason="needs a C compiler (CI has one: the install compiles)",
)
def test_the_build_without_checks_differs_only_by_the_rules(rng, tmp_path) -> None:
    # benchmarks/throughput.py measures what the rules cost with this build:
    # on points inside the model and stable it must give the same bits.
    build_extension = _build_script()
    variant = build_extension.build_variant(["quarter_car_1dof"], ["HC_NO_CHECKS"], tmp_path)
    m = halfcar.model("quarter_car_1dof")
    points = _random_points(m, rng, 1000)
    arrays = [points[name] for name in m.parameter_names] + [np.float64(1.0)]
    out = np.empty((2, 1000))
    counts = dispatch.run(
        variant.lib.quarter_car_1dof_mean_square, arrays, (1000,), [0, 1], out, 1000, 1, threads=1
    )
    assert counts == (0, 0)
    # pairs 0 and 1: the input type's first two outputs
    np.testing.assert_array_equal(out, halfcar.mean_square("quarter_car_1dof", **points)[0, :2])


def _build_script():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "csrc" / "build_extension.py"
    spec = importlib.util.spec_from_file_location("_halfcar_build_script", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
