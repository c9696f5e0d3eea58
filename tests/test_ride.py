"""``halfcar ride``: comfort, road holding and travel on an ISO 8608 road, against the API."""

from __future__ import annotations

import json

import numpy as np
import pytest

import halfcar
from halfcar import ride
from halfcar.cli import main
from halfcar.comfort import reaction
from halfcar.road import iso8608

G = 9.81


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _semi_active_at(zeta: float, m: halfcar.Model) -> dict[str, float]:
    """The seed's conventions, typed in: c_s = 2 zeta sqrt(k_s m_i) on each axle's share."""
    d = m.defaults
    wheelbase = d["l_f"] + d["l_r"]
    shares = (d["m_s"] * d["l_r"] / wheelbase, d["m_s"] * d["l_f"] / wheelbase)
    c = [2 * zeta * np.sqrt(d[f"k_s{i + 1}"] * shares[i]) for i in range(2)]
    return {"c_on1": 2.2 * c[0], "c_off1": 0.2 * c[0], "c_on2": 2.2 * c[1], "c_off2": 0.2 * c[1]}


def test_the_three_groups_agree_with_the_api(capsys) -> None:
    code, out, _ = _run(capsys, "ride", "half_car_4dof", "--road", "C", "--speed", "20", "--json")
    assert code == 0
    report = json.loads(out)
    m = halfcar.model("half_car_4dof")
    car = _semi_active_at(0.3, m)
    S0 = iso8608("C", 20.0)
    expect = {y: float(halfcar.rms(m, "road", y, S0=S0, speed=20.0, **car)) for y in m.output_names}
    column = report["columns"]["semi-active"]
    assert column["comfort"]["a_w"][0] == pytest.approx(expect["heave_acceleration_wk"], rel=1e-14)
    assert column["comfort"]["rotational_a_w"]["pitch_acceleration_we"][0] == pytest.approx(
        expect["pitch_acceleration_we"], rel=1e-14
    )
    assert column["comfort"]["reaction"][0] == reaction(expect["heave_acceleration_wk"])
    d = m.defaults
    static = {
        "front": G * (d["m_s"] * d["l_r"] / (d["l_f"] + d["l_r"]) + d["m_u1"]),
        "rear": G * (d["m_s"] * d["l_f"] / (d["l_f"] + d["l_r"]) + d["m_u2"]),
    }
    assert column["static_load"] == pytest.approx(static, rel=1e-14)
    for axle in ("front", "rear"):
        holding = column["road_holding"][axle][0]
        assert holding == pytest.approx(expect[f"{axle}_tyre_load"] / static[axle], rel=1e-14)
        travel = column["travel"][axle]["rms"][0]
        assert travel == pytest.approx(expect[f"{axle}_deflection"], rel=1e-14)
    assert set(report["columns"]) == {"passive", "semi-active"}


def test_text_has_comfort_road_holding_and_travel(capsys) -> None:
    code, out, _ = _run(
        capsys, "ride", "half_car_4dof", "--road", "C", "--speed", "20", "--travel", "0.08"
    )
    assert code == 0
    for title in ride.GROUP_TITLES.values():
        assert title in out
    assert "3 sigma" in out and "vs limit 0.08 m" in out
    assert "uncomfortable" in out


def test_a_speed_sweep_and_a_car_without_tyres(capsys) -> None:
    code, out, _ = _run(
        capsys, "ride", "half_car_2dof", "--road", "B", "--speed", "5:40:8", "--json"
    )
    assert code == 0
    report = json.loads(out)
    np.testing.assert_allclose(report["speeds"], np.linspace(5, 40, 8))
    assert report["outputs"]["tyre_loads"] == {}
    assert all(not c["road_holding"] for c in report["columns"].values())
    assert len(report["columns"]["passive"]["comfort"]["a_w"]) == 8
    assert all(c["static_load"] == {} for c in report["columns"].values())


def test_a_quarter_car_rides_its_single_input(capsys) -> None:
    code, out, _ = _run(
        capsys, "ride", "quarter_car_2dof", "--road", "D", "--speed", "15", "--json"
    )
    assert code == 0
    report = json.loads(out)
    column = report["columns"]["passive"]
    car = ride.damping(halfcar.model("quarter_car_2dof"), 0.3, "passive")
    expect = halfcar.rms("quarter_car_2dof", "road", "tyre_load", S0=iso8608("D", 15.0), **car)
    static = G * (467.73 + 40.0)
    assert column["static_load"]["corner"] == pytest.approx(static, rel=1e-14)
    assert column["road_holding"]["corner"][0] == pytest.approx(float(expect) / static, rel=1e-12)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--road", "Z", "--speed", "20"], "ISO 8608 road class"),
        (["--road", "C", "--speed", "0"], "speeds must be finite and > 0"),
        (["--road", "C", "--speed", "5:40"], "START:STOP:COUNT"),
        (["--road", "C", "--speed", "20", "--zeta", "-1"], "--zeta"),
        (["--road", "C", "--speed", "20", "--set", "speed=3"], "unknown parameter speed"),
    ],
)
def test_usage_errors(capsys, argv: list[str], message: str) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["ride", "half_car_4dof", *argv])
    assert stop.value.code == 2
    assert message in capsys.readouterr().err


def test_an_unstable_car_exits_1_and_says_why(capsys) -> None:
    code, _, err = _run(
        capsys,
        "ride",
        "half_car_4dof",
        "--road",
        "C",
        "--speed",
        "20",
        "--set",
        "c_on1=0",
        "--set",
        "c_off1=0",
        "--set",
        "c_on2=0",
        "--set",
        "c_off2=0",
    )
    assert code == 1
    assert "not asymptotically stable" in err


def test_plots_are_written(tmp_path, capsys) -> None:
    pytest.importorskip("matplotlib")
    target = tmp_path / "plots"
    code, _, err = _run(
        capsys,
        "ride",
        "half_car_4dof",
        "--road",
        "C",
        "--speed",
        "20",
        "--travel",
        "0.1",
        "--plot",
        str(target),
    )
    assert code == 0, err
    names = sorted(p.name for p in target.iterdir())
    for stem in ("comfort_vs_speed", "road_holding_vs_speed", "comfort_psd", "tradeoff_carpet"):
        assert f"{stem}.png" in names and f"{stem}.svg" in names


def test_a_refused_plot_folder_is_said_before_any_computing(tmp_path, capsys) -> None:
    pytest.importorskip("matplotlib")
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("not halfcar's")
    missing_parent = tmp_path / "no" / "such" / "folder"
    for target in (foreign, missing_parent):
        with pytest.raises(SystemExit) as exc:
            main(
                [
                    "ride",
                    "half_car_4dof",
                    "--road",
                    "C",
                    "--speed",
                    "5:40:36",
                    "--plot",
                    str(target),
                ]
            )
        captured = capsys.readouterr()
        assert str(exc.value.code).startswith("halfcar ride: ")
        assert captured.out == ""  # no report: nothing was computed
    assert [p.name for p in foreign.iterdir()] == ["notes.txt"]
    assert not missing_parent.parent.exists()


@pytest.mark.parametrize(
    "model, setting, named",
    [
        ("half_car_4dof", "m_s=-730", "m_s = -730 kg: must be > 0"),
        ("half_car_4dof", "k_s1=-20000", "k_s1 = -20000 N/m carrying 467.729 kg"),
        ("quarter_car_2dof", "k_s=-20000", "k_s = -20000 N/m carrying 467.73 kg"),
        ("half_car_4dof", "c_off1=-100", "c_off1 = -100 N s/m: must be >= 0"),
    ],
)
def test_zeta_refuses_a_car_no_damping_ratio_can_damp(capsys, model, setting, named) -> None:
    # c_s = 2 zeta sqrt(k m) has no value where k m < 0: a usage error naming
    # the spring and the mass share, not NaN dampers blamed for the result.
    with pytest.raises(SystemExit) as exc:
        main(["ride", model, "--road", "C", "--speed", "20", "--set", setting])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("halfcar ride: error: --zeta "), err
    assert named in err and "give the dampers with --case (and --set to change them)" in err
    # The same car with its dampers given is evaluated (and explained) as usual.
    code, _, err = _run(
        capsys,
        "ride",
        model,
        "--road",
        "C",
        "--speed",
        "20",
        "--case",
        "passive_typical",
        "--set",
        setting,
    )
    assert code == 1 and err


def test_plots_without_matplotlib_say_what_to_install_before_computing(
    tmp_path, capsys, monkeypatch
) -> None:
    import importlib

    real = importlib.import_module

    def without_matplotlib(name: str, *args):
        if name == "halfcar.ride_figures":
            raise ModuleNotFoundError("No module named 'matplotlib'", name="matplotlib")
        return real(name, *args)

    monkeypatch.setattr(importlib, "import_module", without_matplotlib)
    with pytest.raises(SystemExit) as exc:
        main(
            ["ride", "half_car_4dof", "--road", "C", "--speed", "20", "--plot", str(tmp_path / "p")]
        )
    message = str(exc.value.code)
    assert message.startswith("halfcar ride --plot needs matplotlib, which is not installed: ")
    assert "pip install" in message
    assert capsys.readouterr().out == ""  # refused before any computing
    assert not (tmp_path / "p").exists()
