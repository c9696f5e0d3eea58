"""`halfcar rms` prints the RMS of Table 2's car per damping case, with the ISO 2631-1 comfort
of its Wk-weighted a_w, and says why not."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import warnings
from itertools import pairwise
from pathlib import Path

import numpy as np
import pytest
import tomllib
from conftest import PAPER_DAMPING, SEED_OUTPUTS, half_car
from reference_models import half_car_matrices, lyapunov_mean_squares
from reference_weighted import WEIGHTED_OUTPUTS, weighted_mean_square

import halfcar
from halfcar import problems
from halfcar.cli import explain, main
from halfcar.comfort import reaction

WEIGHTED = WEIGHTED_OUTPUTS["half_car_2dof"]


def _table(text: str) -> dict[tuple[str, str], list[float]]:
    """The printed RMS (or mean square) table: (input, output) -> one value per case."""
    rows = {}
    block = text.split(" responses\n", 1)[1].split("\n\n", 1)[0]
    for line in block.splitlines():
        parts = line.split()
        if len(parts) > 3 and parts[0] in ("heave", "pitch", "road"):
            rows[(parts[0], parts[1])] = [float(x) for x in parts[3:]]
    return rows


def _comfort(text: str) -> dict[tuple[str, str, str], tuple[float, str]]:
    """The printed comfort lines: (input, output, case) -> (a_w, words)."""
    block = text.split("Wk-weighted RMS a_w\n", 1)[1]
    if "\n\n" in block:
        block = block.split("\n\n", 1)[0]
    lines = {}
    for line in block.splitlines():
        t, y, case, a_w, unit, *words = line.split()
        assert unit == "m/s^2"
        lines[(t, y, case)] = (float(a_w), " ".join(words))
    return lines


@pytest.fixture(scope="module")
def weighted_reference() -> dict[tuple[str, str, str], float]:
    """50-digit mean squares (S0 = 1) of the weighted outputs, by (case, input, output)."""
    return {
        (case, t, y): float(weighted_mean_square("half_car_2dof", half_car(case), t, base, w))
        for case in PAPER_DAMPING
        for t in ("heave", "pitch")
        for y, base, w in WEIGHTED
    }


def test_default_run_prints_every_case(
    capsys: pytest.CaptureFixture, weighted_reference: dict
) -> None:
    from halfcar.comfort import reaction

    assert main(["rms"]) == 0
    out = capsys.readouterr().out
    header = next(line for line in out.splitlines() if line.startswith("input"))
    cases = header.split()[3:]
    assert cases == list(PAPER_DAMPING)
    rows = _table(out)
    assert len(rows) == 2 * (4 + len(WEIGHTED))
    # At the paper's unit S0 there is no ride to judge: a note, no verdicts.
    assert "Wk-weighted RMS a_w\n" not in out and "give --road CLASS --speed V" in out
    assert main(["rms", "--S0", "1"]) == 0
    comfort = _comfort(capsys.readouterr().out)
    assert len(comfort) == 2 * len(cases)  # Wk only: Annex C's bands are vertical
    for k, case in enumerate(cases):
        for input_type in ("heave", "pitch"):
            A, B = half_car_matrices(half_car(case), input_type)
            reference = np.sqrt(lyapunov_mean_squares(A, B))
            printed = [rows[(input_type, y)][k] for y in SEED_OUTPUTS]
            np.testing.assert_allclose(printed, reference, rtol=1e-5)  # 6 printed digits
            for y, _, _ in WEIGHTED:
                a_w = np.sqrt(weighted_reference[(case, input_type, y)])
                assert rows[(input_type, y)][k] == pytest.approx(a_w, rel=1e-5)
            a_w = np.sqrt(weighted_reference[(case, input_type, "heave_acceleration_wk")])
            printed_a_w, words = comfort[(input_type, "heave_acceleration_wk", case)]
            assert printed_a_w == pytest.approx(a_w, rel=1e-3) and words == reaction(a_w)


def test_road_and_speed_set_S0_from_iso_8608(capsys: pytest.CaptureFixture) -> None:
    # Class C: G_d(n0) = 256e-6 m^3, S0 = pi n0^2 G_d V at n0 = 0.1 cycle/m.
    code, out, err = run(
        ["rms", "--case", "passive_typical", "--road", "c", "--speed", "25"], capsys
    )
    assert code == 0 and err == []
    assert "ISO 8608 class C road at 25 m/s" in out
    S0 = np.pi * 0.01 * 256e-6 * 25.0
    A, B = half_car_matrices(half_car("passive_typical"), "heave")
    reference = np.sqrt(lyapunov_mean_squares(A, B, S0=S0))
    printed = [_table(out)[("heave", y)][0] for y in SEED_OUTPUTS]
    np.testing.assert_allclose(printed, reference, rtol=1e-5)
    from halfcar.comfort import reaction

    a_w = np.sqrt(
        S0
        * weighted_mean_square(
            "half_car_2dof", half_car("passive_typical"), "heave", "heave_acceleration", "Wk"
        )
    )
    printed_a_w, words = _comfort(out)[("heave", "heave_acceleration_wk", "passive_typical")]
    assert printed_a_w == pytest.approx(float(a_w), rel=1e-3) and words == reaction(float(a_w))
    # An unstable car has no comfort reaction, nor a NaN one.
    code, out, _ = run(
        ["rms", "--road", "C", "--set", "k_s1=-5", "--case", "passive_light"], capsys
    )
    assert code == 1
    assert _comfort(out)[("heave", "heave_acceleration_wk", "passive_light")][1] == (
        "no verdict (+inf: not stable)"
    )
    for argv, message in (
        (["rms", "--road", "C", "--S0", "1"], "give --S0 or --road, not both"),
        (["rms", "--speed", "20"], "--speed needs --road"),
        (["rms", "--road", "Z"], "ISO 8608 road class must be one of A, B, C"),
        (["rms", "--road", "C", "--speed", "-1"], "--speed must be a finite speed > 0"),
        (["rms", "--road", "C", "--speed", "0"], "--speed must be a finite speed > 0"),
        (["rms", "--road", "C", "--speed", "nan"], "--speed must be a finite speed > 0"),
    ):
        assert message in usage_error(argv, capsys)


def test_set_and_case_override(capsys: pytest.CaptureFixture) -> None:
    assert main(["rms", "--case", "passive_typical", "--set", "k_s1=20000", "--S0", "4"]) == 0
    rows = _table(capsys.readouterr().out)
    A, B = half_car_matrices(half_car("passive_typical", k_s1=20000.0), "pitch")
    reference = np.sqrt(lyapunov_mean_squares(A, B, S0=4.0))
    np.testing.assert_allclose(
        [
            rows[("pitch", y)][0]
            for y in ("heave_velocity", "pitch_velocity", "front_deflection", "rear_deflection")
        ],
        reference,
        rtol=1e-5,
    )


def usage_error(argv: list[str], capsys: pytest.CaptureFixture) -> str:
    """Run ``argv``, expect exit status 2 (as argparse's), return the last line of stderr."""
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    return captured.err.strip().splitlines()[-1]


def test_bad_arguments_exit_with_a_message(capsys: pytest.CaptureFixture) -> None:
    assert "no case 'medium'; valid cases: passive_light" in usage_error(
        ["rms", "--case", "medium"], capsys
    )
    assert "unknown parameter k_s3" in usage_error(["rms", "--set", "k_s3=1"], capsys)
    assert "expected NAME=VALUE" in usage_error(["rms", "--set", "k_s1"], capsys)
    assert "invalid choice: 'loud'" in usage_error(["rms", "--errors", "loud"], capsys)


@pytest.mark.parametrize(
    "argv",
    [
        ["rms", "--model", "full_car"],
        ["rms", "full_car"],
        ["ride", "full_car", "--road", "C", "--speed", "20"],
        ["equations", "full_car"],
        ["equations", "full_car", "--pdf"],
    ],
)
def test_an_unknown_model_is_one_line_and_exit_2(
    argv: list[str], capsys: pytest.CaptureFixture
) -> None:
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith(f"halfcar {argv[0]}: error: unknown model 'full_car'")
    assert "valid models: half_car_2dof, quarter_car_1dof" in err


def test_a_road_and_speed_add_the_road_input_as_ride_takes_it(capsys) -> None:
    argv = ["rms", "half_car_4dof", "--case", "semi_active_typical", "--road", "C", "--speed", "20"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    rows = _table(out)
    damping = halfcar.model("half_car_4dof").case("semi_active_typical").values
    S0 = halfcar.road.iso8608("C", 20.0)
    for output in ("heave_acceleration_wk", "rear_tyre_load", "front_deflection"):
        expected = halfcar.rms("half_car_4dof", "road", output, S0=S0, speed=20.0, **damping)
        assert rows[("road", output)][0] == pytest.approx(float(expected), rel=1e-5)
    a_w = halfcar.rms("half_car_4dof", "road", "heave_acceleration_wk", S0=S0, speed=20, **damping)
    line = _comfort(out)[("road", "heave_acceleration_wk", "semi_active_typical")]
    assert line == (pytest.approx(float(a_w), rel=1e-3), reaction(float(a_w)))
    # Without a road there is no speed, so no road row.
    assert main(["rms", "half_car_4dof", "--case", "semi_active_typical"]) == 0
    assert not any(t == "road" for t, _ in _table(capsys.readouterr().out))


def test_rms_takes_the_model_as_ride_and_equations_do(capsys: pytest.CaptureFixture) -> None:
    # `halfcar rms MODEL` and `halfcar rms --model MODEL` are one command.
    argv = ["--case", "passive_typical", "--S0", "2"]
    assert main(["rms", "half_car_4dof", *argv]) == 0
    positional = _table(capsys.readouterr().out)
    assert main(["rms", "--model", "half_car_4dof", *argv]) == 0
    assert _table(capsys.readouterr().out) == positional
    damping = halfcar.model("half_car_4dof").case("passive_typical").values
    expected = halfcar.rms("half_car_4dof", "heave", "front_tyre_load", S0=2.0, **damping)
    assert positional[("heave", "front_tyre_load")][0] == pytest.approx(float(expected), rel=1e-3)
    message = usage_error(["rms", "half_car_4dof", "--model", "half_car_2dof"], capsys)
    assert "two models named: half_car_4dof and --model half_car_2dof" in message
    # ride and equations take both spellings too, and need one.
    assert main(["equations", "--model", "quarter_car_1dof"]) == 0
    assert capsys.readouterr().out == halfcar.model("quarter_car_1dof").markdown()
    ride = ["ride", "--road", "C", "--speed", "20"]
    assert "name a model, one of half_car_2dof" in usage_error(ride, capsys)
    assert main([*ride, "--model", "quarter_car_2dof", "--json"]) == 0
    by_option = capsys.readouterr().out
    assert main([*ride, "quarter_car_2dof", "--json"]) == 0
    assert capsys.readouterr().out == by_option
    assert "--overwrite needs --plot" in usage_error(
        [*ride, "half_car_4dof", "--overwrite"], capsys
    )


def test_an_unknown_model_is_a_value_error_in_the_api() -> None:
    with pytest.raises(ValueError, match="unknown model 'nope'; valid models: half_car_2dof"):
        halfcar.model("nope")
    with pytest.raises(ValueError, match="unknown model 'nope'; valid models: half_car_2dof"):
        halfcar.mean_square("nope", c_on1=1.0, c_off1=1.0, c_on2=1.0, c_off2=1.0)


def test_version_is_the_packages(capsys: pytest.CaptureFixture) -> None:
    pyproject = tomllib.loads(
        (Path(__file__).resolve().parent.parent / "pyproject.toml").read_text()
    )
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out == f"halfcar {pyproject['project']['version']}\n"


def run(argv: list[str], capsys: pytest.CaptureFixture) -> tuple[int, str, list[str]]:
    """Exit status, stdout and stderr lines of ``argv``; any Python warning fails the test."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err.splitlines()


ALL_SIX = "in all 6 cases"


@pytest.mark.parametrize(
    "given, lines",
    [
        (["--set", "m_s=-730"], [f"m_s = -730 kg: must be > 0; NaN {ALL_SIX}"]),
        (["--S0", "-1"], [f"S0 = -1 (m/s)^2 per rad/s: must be finite and >= 0; NaN {ALL_SIX}"]),
        (
            ["--set", "m_s=-730", "--S0", "-1"],
            [
                f"m_s = -730 kg: must be > 0; NaN {ALL_SIX}",
                f"S0 = -1 (m/s)^2 per rad/s: must be finite and >= 0; NaN {ALL_SIX}",
            ],
        ),
        (["--set", "l_f=nan"], [f"l_f = nan m: is not finite; NaN {ALL_SIX}"]),
        (["--S0", "inf"], [f"S0 = inf (m/s)^2 per rad/s: must be finite and >= 0; NaN {ALL_SIX}"]),
        (["--set", "I_yy=-0"], [f"I_yy = -0 kg m^2: must be > 0; NaN {ALL_SIX}"]),
        (
            ["--set", "k_s2=1e300", "--case", "passive_light"],
            [
                "k_s2 = 1e+300 N/m: is outside the admissible magnitudes [{low:.3g}, {high:.3g}]; "
                "NaN in case passive_light"
            ],
        ),
        (
            ["--set", "k_s1=-5", "--case", "passive_light", "--case", "semi_active_heavy"],
            [
                "k_s1 = -5 N/m: not asymptotically stable (D(s) is not Hurwitz); "
                "+inf in cases passive_light, semi_active_heavy"
            ],
        ),
        (
            [f"--set={name}=0" for name in ("c_on1", "c_off1", "c_on2", "c_off2")],
            [
                "c_on1 = 0 N s/m, c_off1 = 0 N s/m, c_on2 = 0 N s/m, c_off2 = 0 N s/m: "
                "not asymptotically stable (D(s) is not Hurwitz); +inf in case given"
            ],
        ),
    ],
)
def test_nan_and_inf_are_explained_once_per_cause_and_exit_1(
    given: list[str], lines: list[str], capsys: pytest.CaptureFixture
) -> None:
    low, high = halfcar.model("half_car_2dof").magnitude_range
    code, out, err = run(["rms", *given], capsys)
    assert code == 1
    assert err == [f"halfcar rms: {line.format(low=low, high=high)}" for line in lines]
    assert "nan" in out or "inf" in out  # the table is still printed (--errors warn)


def test_overflow_is_named_in_the_cases_it_happens(
    capsys: pytest.CaptureFixture, weighted_reference: dict
) -> None:
    """An S0 that makes some cases' mean squares exceed the double range and not others."""
    largest = {
        case: max(
            *(
                lyapunov_mean_squares(*half_car_matrices(half_car(case), t)).max()
                for t in ("heave", "pitch")
            ),
            *(v for (c, _, _), v in weighted_reference.items() if c == case),
        )
        for case in PAPER_DAMPING
    }
    ordered = sorted(largest.values())
    low, high = max(pairwise(ordered), key=lambda pair: pair[1] / pair[0])
    assert high / low > 1.5  # a wide margin either side of the threshold
    S0 = np.finfo(np.float64).max / np.sqrt(low * high)
    overflowing = [case for case in PAPER_DAMPING if largest[case] > np.finfo(float).max / S0]
    assert 0 < len(overflowing) < len(PAPER_DAMPING)
    code, out, err = run(["rms", "--S0", repr(float(S0))], capsys)
    assert code == 1
    assert err == [
        "halfcar rms: the mean square overflows the double range (a weighted output: or "
        "the car is too close to the edge of stability for its verdict); NaN in "
        + ("case " if len(overflowing) == 1 else "cases ")
        + ", ".join(overflowing)
    ]


def test_errors_ignore_prints_the_table_and_exits_0(capsys: pytest.CaptureFixture) -> None:
    code, out, err = run(["rms", "--set", "m_s=-730", "--errors", "ignore"], capsys)
    assert code == 0 and err == []
    rows = _table(out)
    assert len(rows) == 14 and all(np.isnan(v).all() for v in rows.values())


def test_errors_raise_prints_only_the_causes(capsys: pytest.CaptureFixture) -> None:
    code, out, err = run(["rms", "--set", "m_s=-730", "--errors", "raise"], capsys)
    assert code == 1 and out == ""
    assert err == [f"halfcar rms: m_s = -730 kg: must be > 0; NaN {ALL_SIX}"]


@pytest.mark.parametrize("errors", ["warn", "raise", "ignore"])
def test_finite_results_exit_0_quietly(errors: str, capsys: pytest.CaptureFixture) -> None:
    code, out, err = run(["rms", "--errors", errors], capsys)
    assert code == 0 and err == [] and len(_table(out)) == 14


def test_a_cause_without_a_nonpositive_parameter_says_so() -> None:
    """The rule for +inf names the parameters <= 0, and says when there are none."""
    m = halfcar.model("half_car_2dof")
    values = {**m.defaults, "c_on1": 10.0, "c_off1": 900.0, "c_on2": 10.0, "c_off2": 900.0}
    (cause,) = problems.causes(m, values, [np.inf])
    assert (cause.kind, cause.parameters, cause.result) == ("unstable", (), "+inf")
    line = explain(m, [("given", values)], 1.0, [np.array([np.inf])])
    assert line == [
        "not asymptotically stable (D(s) is not Hurwitz), with no parameter <= 0 "
        "(the damping law destabilises it); +inf in case given"
    ]


def _halfcar(*args: str, **popen) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "halfcar", *args], stderr=subprocess.PIPE, text=True, **popen
    )


def test_a_reader_that_goes_away_is_no_traceback() -> None:
    # `halfcar rms | head -1`: the pipe closes before the table is written.
    read_end, write_end = os.pipe()
    os.close(read_end)
    process = _halfcar("rms", "--mean-square", stdout=write_end)
    os.close(write_end)
    _, err = process.communicate(timeout=120)
    assert process.returncode != 0 and "Traceback" not in err, err


def test_sigterm_during_paper_leaves_no_partial_output(tmp_path: Path) -> None:
    process = _halfcar("paper", "--out", "p", cwd=tmp_path, stdout=subprocess.DEVNULL)
    # Once the staging folder exists, the figures take seconds more to draw.
    deadline = time.monotonic() + 120
    while not list(tmp_path.glob(".p.*")) and process.poll() is None:
        assert time.monotonic() < deadline, "no staging folder appeared"
        time.sleep(0.02)
    assert process.poll() is None, "halfcar paper finished before it could be stopped"
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 128 + signal.SIGTERM, err
    assert "Traceback" not in err and err.count("stopped by signal") <= 1, err
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_is_one_line_and_exit_130(monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr("halfcar.cli.mean_square", interrupted)
    assert main(["rms"]) == 130
    assert capsys.readouterr().err.strip() == "halfcar: interrupted"
