"""Labelled sweeps: values, dims, coords, units, dask, LocalCluster, bounded memory, progress."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

xr = pytest.importorskip("xarray")

import halfcar  # noqa: E402

PAPER_DIMS = ("input", "output", "r_k", "system", "zeta_s")


def paper_sweep_parameters():
    system = xr.DataArray(
        ["passive", "semi_active"], dims="system", coords={"system": ["passive", "semi_active"]}
    )
    return halfcar.paper_parameters(
        halfcar.axis("r_k", [5.0, 10.0, 15.0, 20.0]),
        halfcar.axis("zeta_s", np.linspace(0.05, 1.0, 96)),
        system,
    )


def test_values_equal_mean_square_on_the_same_points() -> None:
    cs = halfcar.axis("c_s", np.linspace(200.0, 5000.0, 7), "N s/m")
    k = np.linspace(1.0e4, 4.0e4, 5)
    ds = halfcar.sweep(
        "half_car_2dof", k_s1=k, c_on1=2.2 * cs, c_off1=0.2 * cs, c_on2=2.2 * cs, c_off2=0.2 * cs
    )
    assert ds.mean_square.dims == ("input", "output", "k_s1", "c_s")
    expected = halfcar.mean_square(
        "half_car_2dof",
        k_s1=k[:, None],
        c_on1=2.2 * cs.values,
        c_off1=0.2 * cs.values,
        c_on2=2.2 * cs.values,
        c_off2=0.2 * cs.values,
    )
    np.testing.assert_array_equal(ds.mean_square.values, expected)
    np.testing.assert_array_equal(ds.rms.values, np.sqrt(expected))


def test_dataarray_with_dims_but_no_coordinates() -> None:
    # xr.DataArray(values, dims="c") is the commonest way to write a swept
    # parameter; its dimension stays unlabelled, as xarray leaves it.
    values = np.linspace(300.0, 3000.0, 6)
    c = xr.DataArray(values, dims="c")
    k = xr.DataArray([1.5e4, 2.5e4], dims="k")
    expected = halfcar.mean_square(
        "half_car_2dof",
        k_s2=k.values[:, None],
        c_on1=values,
        c_off1=values,
        c_on2=values,
        c_off2=values,
    )
    for chunks in (None, {"c": 4}):
        ds = halfcar.sweep(
            "half_car_2dof", chunks=chunks, k_s2=k, c_on1=c, c_off1=c, c_on2=c, c_off2=c
        )
        assert ds.mean_square.dims == ("input", "output", "k", "c")
        assert "c" not in ds.indexes and "k" not in ds.indexes
        np.testing.assert_array_equal(ds.c_on1.values, values)
        np.testing.assert_array_equal(ds.mean_square.values, expected)
    # Unlabelled on one argument and labelled on another: the label is used.
    labelled = halfcar.sweep(
        "half_car_2dof", c_on1=c, c_off1=halfcar.axis("c", values), c_on2=c, c_off2=c
    )
    np.testing.assert_array_equal(labelled.c.values, values)
    with pytest.raises(ValueError, match="conflicting dimension sizes"):
        halfcar.sweep("half_car_2dof", c_on1=c, c_off1=c[:4], c_on2=c, c_off2=c)
    # A DataArray named like its parameter still brings no coordinate.
    own = halfcar.sweep(
        "half_car_2dof",
        c_on1=xr.DataArray(values, dims="c_on1"),
        c_off1=200.0,
        c_on2=200.0,
        c_off2=200.0,
    )
    assert "c_on1" not in own.indexes and own.c_on1.dims == ("c_on1",)
    for reserved in ("input", "output", "output_unit"):
        with pytest.raises(ValueError, match="a dimension of every sweep's result"):
            halfcar.sweep(
                "half_car_2dof",
                c_on1=xr.DataArray(values, dims=reserved),
                c_off1=200.0,
                c_on2=200.0,
                c_off2=200.0,
            )
    empty = halfcar.sweep(
        "half_car_2dof",
        chunks=2,
        c_on1=halfcar.axis("c", []),
        c_off1=200.0,
        c_on2=200.0,
        c_off2=200.0,
    )
    assert empty.rms.shape == (2, 7, 0)
    with pytest.raises(ValueError, match="names a swept dimension"):
        halfcar.sweep(
            "half_car_2dof",
            c_on1=xr.DataArray(values, dims="c_off1"),
            c_off1=100.0,
            c_on2=c,
            c_off2=c,
        )


def test_units_attribute_is_each_outputs_own() -> None:
    c = halfcar.axis("c", np.linspace(300.0, 3000.0, 4))
    damping = dict(c_on1=c, c_off1=c, c_on2=c, c_off2=c)
    units = {y.name: y.unit for y in halfcar.model("half_car_2dof").outputs}
    for name, unit in units.items():
        one = halfcar.sweep("half_car_2dof", output=name, **damping)
        assert one.rms.attrs["units"] == unit == str(one.output_unit.values)
    deflections = halfcar.sweep(
        "half_car_2dof", output=["front_deflection", "rear_deflection"], **damping
    )
    assert deflections.rms.attrs["units"] == "m"
    assert deflections.mean_square.attrs["units"] == "m^2"
    every = halfcar.sweep("half_car_2dof", **damping)
    assert every.rms.attrs["units"] == "m/s, rad/s, m, m/s^2 or rad/s^2 (by output: output_unit)"
    assert every.mean_square.attrs["units"] == (
        "(m/s)^2, (rad/s)^2, m^2, (m/s^2)^2 or (rad/s^2)^2 (by output: output_unit)"
    )
    # a_w, the ISO 2631-1 weighted RMS, is in the acceleration's own unit.
    assert (
        halfcar.sweep("half_car_2dof", output="heave_acceleration_wk", **damping).rms.attrs["units"]
        == "m/s^2"
    )
    assert (
        halfcar.sweep("half_car_2dof", output="pitch_acceleration_we", **damping).rms.attrs["units"]
        == "rad/s^2"
    )
    assert [str(u) for u in every.rms.sel(output="pitch_velocity").output_unit.values.flat] == [
        "rad/s"
    ]
    # What xarray's .plot() puts on the axis.
    from xarray.plot.utils import label_from_attrs

    assert label_from_attrs(
        halfcar.sweep("half_car_2dof", output="pitch_velocity", **damping).rms
    ).endswith("[rad/s]")


def test_dims_coords_and_units() -> None:
    ds = halfcar.sweep("half_car_2dof", **paper_sweep_parameters())
    assert ds.mean_square.dims == PAPER_DIMS and ds.rms.shape == (2, 7, 4, 2, 96)
    assert list(ds.input.values) == ["heave", "pitch"]
    assert list(ds.output_unit.values) == ["m/s", "rad/s", "m", "m", "m/s^2", "m/s^2", "rad/s^2"]
    assert ds.attrs["model"] == "half_car_2dof"
    assert set(ds.c_on1.dims) == {"system", "zeta_s", "r_k"}  # tied to three axes
    assert ds.c_on1.attrs["units"] == "N s/m" and ds.k_s1.attrs["units"] == "N/m"
    assert ds.m_s.attrs["units"] == "kg" and float(ds.m_s) == 730.0  # scalars recorded
    assert ds.S0.attrs["units"] == "(m/s)^2 per rad/s"
    one = halfcar.sweep(
        "half_car_2dof", input="pitch", output="front_deflection", **paper_sweep_parameters()
    )
    assert (
        one.rms.dims == ("r_k", "system", "zeta_s") and str(one.output.values) == "front_deflection"
    )
    # The paper's own figure sweep, cross-checked against the numpy API.
    passive = halfcar.rms(
        "half_car_2dof",
        **halfcar.paper_parameters(
            np.array([5.0, 10.0, 15.0, 20.0])[:, None], np.linspace(0.05, 1.0, 96)
        ),
    )
    np.testing.assert_array_equal(ds.rms.sel(system="passive").values, passive)


def test_a_plain_sequence_becomes_a_dimension_named_after_it() -> None:
    ds = halfcar.sweep("quarter_car_1dof", c_on=[500.0, 1000.0, 2000.0], c_off=300.0)
    assert ds.rms.dims == ("input", "output", "c_on")
    np.testing.assert_array_equal(ds.c_on.values, [500.0, 1000.0, 2000.0])
    with pytest.raises(TypeError, match="xarray.DataArray with named dims"):
        halfcar.sweep("quarter_car_1dof", c_on=np.ones((2, 2)), c_off=300.0)
    with pytest.raises(TypeError, match="unknown parameter k_s1"):
        halfcar.sweep("quarter_car_1dof", k_s1=1.0, c_on=1.0, c_off=1.0)
    with pytest.raises(ValueError, match="errors must be one of"):
        halfcar.sweep("quarter_car_1dof", c_on=1.0, c_off=1.0, errors="loud")
    with pytest.warns(RuntimeWarning, match="of 8 results, 8 \\+inf"):
        halfcar.sweep("quarter_car_1dof", c_on=[0.0, 500.0], c_off=0.0, k_s=-1000.0)
    with pytest.raises(ValueError, match="disagree on a shared dimension"):
        halfcar.sweep(
            "quarter_car_1dof",
            c_on=halfcar.axis("c", [1.0, 2.0]),
            c_off=halfcar.axis("c", [1.0, 3.0]),
        )


def test_iso_road_as_S0() -> None:
    speed = halfcar.axis("speed", [10.0, 20.0, 30.0], "m/s")
    ds = halfcar.sweep(
        "half_car_2dof",
        S0=halfcar.road.iso8608("C", speed),
        c_on1=980.0,
        c_off1=980.0,
        c_on2=980.0,
        c_off2=980.0,
    )
    unit = halfcar.sweep("half_car_2dof", c_on1=980.0, c_off1=980.0, c_on2=980.0, c_off2=980.0)
    expected = unit.mean_square.values[..., None] * np.pi * 0.1**2 * 256e-6 * speed.values
    np.testing.assert_allclose(ds.mean_square.values, expected, rtol=1e-15)


def test_a_road_sweep_ties_the_speed_of_S0_and_of_the_wheelbase_delay() -> None:
    # One speed axis drives both the ISO 8608 density and the rear axle's delay.
    speed = halfcar.axis("speed", [5.0, 20.0, 60.0], "m/s")
    car = dict(c_on1=1700.0, c_off1=1700.0, c_on2=1300.0, c_off2=1300.0)
    outputs = ["heave_acceleration_wk", "front_deflection"]
    S0 = halfcar.road.iso8608("C", speed)
    ds = halfcar.sweep(
        "half_car_4dof", input=["heave", "road"], output=outputs, S0=S0, speed=speed, **car
    )
    assert ds.mean_square.dims == ("input", "output", "speed")
    assert ds.speed.attrs["units"] == "m/s"
    road = halfcar.mean_square(
        "half_car_4dof", "road", outputs, S0.values, speed=speed.values, **car
    )
    heave = halfcar.mean_square("half_car_4dof", "heave", outputs, S0.values, **car)
    np.testing.assert_array_equal(ds.mean_square.sel(input="road").values, road)
    np.testing.assert_array_equal(ds.mean_square.sel(input="heave").values, heave)
    lazy = halfcar.sweep(
        "half_car_4dof", input="road", output=outputs, S0=S0, speed=speed, chunks=2, **car
    )
    np.testing.assert_array_equal(lazy.mean_square.values, road)
    with pytest.raises(TypeError, match="select input='road'"):
        halfcar.sweep("half_car_4dof", input="heave", speed=speed, **car)
    with pytest.raises(TypeError, match="needs speed"):
        halfcar.sweep("half_car_4dof", input="road", **car)


def test_lazy_sweep_equals_the_eager_one() -> None:
    pytest.importorskip("dask")
    lazy = halfcar.sweep(
        "half_car_2dof", chunks={"zeta_s": 25, "r_k": 2}, **paper_sweep_parameters()
    )
    assert lazy.mean_square.chunks is not None
    eager = halfcar.sweep("half_car_2dof", **paper_sweep_parameters())
    np.testing.assert_array_equal(lazy.mean_square.values, eager.mean_square.values)
    best = lazy.rms.min("zeta_s").compute()
    np.testing.assert_array_equal(best.values, eager.rms.min("zeta_s").values)
    with pytest.raises(ValueError, match="not swept"):
        halfcar.sweep("half_car_2dof", chunks={"speed": 3}, **paper_sweep_parameters())


def test_local_cluster_with_two_worker_processes() -> None:
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster,
        distributed.Client(cluster),
    ):
        lazy = halfcar.sweep("half_car_2dof", chunks=32, **paper_sweep_parameters())
        on_cluster = lazy.rms.min("zeta_s").compute()
    eager = halfcar.sweep("half_car_2dof", **paper_sweep_parameters())
    np.testing.assert_array_equal(on_cluster.values, eager.rms.min("zeta_s").values)


STREAMED = """
import resource, numpy as np, halfcar
n = {n}
ds = halfcar.sweep("half_car_2dof", k_s2=halfcar.axis("k", np.linspace(1e4, 4e4, n)),
                   c_on1=halfcar.axis("c", np.linspace(200, 5000, n)), c_off1=196.0,
                   c_on2=2156.0, c_off2=196.0, chunks={{"k": {rows}, "c": n}})
best = ds.rms.min("c").compute()
eager = halfcar.sweep("half_car_2dof", k_s2=ds.k.values[::997], c_on1=ds.c.values,
                      c_off1=196.0, c_on2=2156.0, c_off2=196.0)
assert np.array_equal(best.values[:, :, ::997], eager.rms.min("c_on1").values)
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
"""


def test_a_streamed_reduction_stays_in_bounded_memory() -> None:
    pytest.importorskip("dask")
    # 8000 x 8000 points x 8 results = 4.1 GB if held at once.
    out = subprocess.run(
        [sys.executable, "-c", STREAMED.format(n=8000, rows=250)],
        capture_output=True,
        text=True,
        timeout=600,
        check=True,
    )
    peak = int(out.stdout.split()[-1])
    assert peak < 1.5e9, f"peak resident memory {peak / 1e9:.2f} GB"


def test_progress_bar_for_long_eager_sweeps(capsys: pytest.CaptureFixture) -> None:
    pytest.importorskip("tqdm")
    halfcar.sweep(
        "quarter_car_1dof",
        c_on=np.linspace(100.0, 2000.0, 1000),
        c_off=np.linspace(50.0, 500.0, 9000),
        progress=True,
    )
    assert "sweep quarter_car_1dof" in capsys.readouterr().err
    halfcar.sweep("quarter_car_1dof", c_on=[1000.0], c_off=[100.0], progress=False)
    assert capsys.readouterr().err == ""
