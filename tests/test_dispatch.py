"""Threads, output buffers, blocks and streaming stores: the same numbers every way."""

from __future__ import annotations

import numpy as np
import pytest
from reference_models import random_half_cars

import halfcar
from halfcar.dispatch import POINTS_PER_THREAD


def _grid(rows: int, columns: int) -> dict[str, np.ndarray]:
    k = np.linspace(1.0e4, 4.0e4, rows)[:, None]
    c = np.linspace(200.0, 5000.0, columns)
    return {"k_s2": k, "c_on1": 2.2 * c, "c_off1": 0.2 * c, "c_on2": 2.2 * c, "c_off2": 0.2 * c}


def test_thread_count_does_not_change_a_bit() -> None:
    # Rows of 333 points and a split that falls mid-row and mid-block.
    params = _grid(3 * POINTS_PER_THREAD // 333 + 7, 333)
    reference = halfcar.mean_square("half_car_2dof", threads=1, **params)
    for threads in (2, 3, 5):
        np.testing.assert_array_equal(
            halfcar.mean_square("half_car_2dof", threads=threads, **params), reference
        )


def test_each_point_matches_its_own_evaluation(rng: np.random.Generator) -> None:
    # Every point of a vectorised call, wherever it falls in a block, equals
    # the same point evaluated alone.
    cars = random_half_cars(rng, 700)
    batch = halfcar.mean_square("half_car_2dof", **cars)
    for i in rng.choice(700, 25, replace=False):
        alone = halfcar.mean_square("half_car_2dof", **{k: v[i] for k, v in cars.items()})
        np.testing.assert_array_equal(batch[..., i], alone)


def test_out_is_filled_and_returned() -> None:
    params = _grid(40, 50)
    expected = halfcar.mean_square("half_car_2dof", **params)
    out = np.full((2, 7, 40, 50), -1.0)
    assert halfcar.mean_square("half_car_2dof", out=out, **params) is out
    np.testing.assert_array_equal(out, expected)
    single = np.empty((40, 50))
    halfcar.rms("half_car_2dof", "pitch", "front_deflection", out=single, **params)
    np.testing.assert_array_equal(single, np.sqrt(expected[1, 2]))


@pytest.mark.parametrize(
    "out, error",
    [
        (np.empty((2, 7, 40, 49)), ValueError),
        (np.empty((2, 7, 40, 50), dtype=np.float32), ValueError),
        (np.empty((2, 7, 50, 40)).transpose(0, 1, 3, 2), ValueError),
        ([[0.0]], TypeError),
    ],
)
def test_bad_out_is_refused(out, error) -> None:
    with pytest.raises(error):
        halfcar.mean_square("half_car_2dof", out=out, **_grid(40, 50))


def test_bad_thread_counts_are_refused() -> None:
    for threads in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="threads must be a positive integer"):
            halfcar.mean_square("half_car_2dof", threads=threads, **_grid(2, 2))


def test_streamed_large_output_equals_small_pieces() -> None:
    # 2 x 4 x 400 x 700 doubles = 18 MB: above the streaming-store threshold.
    params = _grid(400, 700)
    whole = halfcar.mean_square("half_car_2dof", threads=1, **params)
    rows = [
        halfcar.mean_square("half_car_2dof", **dict(params, k_s2=params["k_s2"][r]))
        for r in (0, 199, 399)
    ]
    for r, row in zip((0, 199, 399), rows, strict=True):
        np.testing.assert_array_equal(whole[:, :, r], row)


def test_gathered_and_broadcast_arguments() -> None:
    c = np.linspace(300.0, 3000.0, 600)
    contiguous = halfcar.mean_square("half_car_2dof", c_on1=c, c_off1=c, c_on2=c, c_off2=c)
    strided = np.repeat(c, 3)[::3]
    column = c[:, None]
    gathered = halfcar.mean_square(
        "half_car_2dof", c_on1=strided, c_off1=strided, c_on2=c, c_off2=c
    )
    np.testing.assert_array_equal(gathered, contiguous)
    # Along a column the inner stride is 0 for the others: every block refills.
    as_column = halfcar.mean_square(
        "half_car_2dof", c_on1=column, c_off1=column, c_on2=column, c_off2=column
    )
    np.testing.assert_array_equal(as_column[..., 0], contiguous)


def test_concurrent_calls_from_eight_threads_are_bit_identical() -> None:
    from concurrent.futures import ThreadPoolExecutor

    params = _grid(300, 400)
    reference = halfcar.mean_square("half_car_2dof", **params)

    def call(threads: int) -> np.ndarray:
        return halfcar.mean_square("half_car_2dof", threads=threads, **params)

    with ThreadPoolExecutor(8) as pool:
        results = list(pool.map(call, [1, 2, 3, None, 1, 2, 3, None] * 2))
    for result in results:
        np.testing.assert_array_equal(result, reference)


def _unaligned(shape: tuple[int, ...], offset: int = 4) -> np.ndarray:
    """A writeable, C-contiguous float64 array whose data is not 8-byte aligned."""
    count = int(np.prod(shape))
    buffer = bytearray(count * 8 + offset)
    array = np.frombuffer(buffer, dtype=np.float64, count=count, offset=offset).reshape(shape)
    assert not array.flags.aligned and array.flags.c_contiguous and array.flags.writeable
    return array


@pytest.mark.parametrize("offset", [1, 4])
def test_unaligned_out_and_inputs_give_the_same_numbers(offset: int) -> None:
    # 2 x 4 x 400 x 700 doubles = 18 MB, above the streaming-store threshold
    # on one thread: the case that used to end the process with SIGSEGV.
    params = _grid(400, 700)
    expected = halfcar.mean_square("half_car_2dof", **params)
    out = _unaligned(expected.shape, offset)
    assert halfcar.mean_square("half_car_2dof", out=out, threads=1, **params) is out
    np.testing.assert_array_equal(out, expected)
    unaligned_params = {}
    for name, value in params.items():
        copy = _unaligned(value.shape, offset)
        copy[...] = value
        unaligned_params[name] = copy
    np.testing.assert_array_equal(
        halfcar.mean_square("half_car_2dof", **unaligned_params), expected
    )
    single = _unaligned(expected.shape[2:], offset)
    halfcar.rms("half_car_2dof", "heave", "rear_deflection", out=single, **unaligned_params)
    np.testing.assert_array_equal(single, np.sqrt(expected[0, 3]))


def test_out_overlapping_an_input_reads_the_inputs_first() -> None:
    # numpy's rule: as if every input had been copied before anything is written.
    # Here a broadcast parameter is row 0 of `out`: row 0 is written first, so
    # reading it in place would feed its results to rows 1 and 2.
    c = np.linspace(200.0, 5000.0, 1000)
    k = np.array([[1.0e4], [2.0e4], [3.0e4]])
    damping = dict.fromkeys(("c_on1", "c_off1", "c_on2", "c_off2"), c)
    expected = halfcar.mean_square("half_car_2dof", "heave", "front_deflection", k_s1=k, **damping)
    out = np.empty((3, c.size))
    out[0] = c
    shared = dict.fromkeys(damping, out[0])
    halfcar.mean_square("half_car_2dof", "heave", "front_deflection", k_s1=k, out=out, **shared)
    np.testing.assert_array_equal(out, expected)
    # The damping a reversed view of row 1 and the spring rate column 0 of
    # out, sharing out[1, 0] (so k[1] is the last damping value): every
    # element read is also written, and every row is checked.
    k = np.array([[1.0e4], [c[-1]], [3.0e4]])
    damping = dict.fromkeys(damping, c)
    expected = halfcar.mean_square("half_car_2dof", "heave", "front_deflection", k_s1=k, **damping)
    out = np.empty((3, c.size))
    out[1] = c[::-1]
    out[:, 0] = k[:, 0]
    halfcar.mean_square(
        "half_car_2dof",
        "heave",
        "front_deflection",
        k_s1=out[:, :1],
        out=out,
        **dict.fromkeys(damping, out[1, ::-1]),
    )
    np.testing.assert_array_equal(out, expected)
