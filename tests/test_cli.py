"""`halfcar rms` prints the eight RMS values of Table 2's car per damping case."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import PAPER_DAMPING, half_car
from reference_models import half_car_matrices, lyapunov_mean_squares

from halfcar.cli import main


def _table(text: str) -> dict[tuple[str, str], list[float]]:
    rows = {}
    for line in text.splitlines():
        parts = line.split()
        if len(parts) > 3 and parts[0] in ("heave", "pitch"):
            rows[(parts[0], parts[1])] = [float(x) for x in parts[3:]]
    return rows


def test_default_run_prints_every_case(capsys: pytest.CaptureFixture) -> None:
    assert main(["rms"]) == 0
    out = capsys.readouterr().out
    header = next(line for line in out.splitlines() if line.startswith("input"))
    cases = header.split()[3:]
    assert cases == list(PAPER_DAMPING)
    rows = _table(out)
    assert len(rows) == 8
    for k, case in enumerate(cases):
        for input_type in ("heave", "pitch"):
            A, B = half_car_matrices(half_car(case), input_type)
            reference = np.sqrt(lyapunov_mean_squares(A, B))
            printed = [rows[key][k] for key in rows if key[0] == input_type]
            np.testing.assert_allclose(printed, reference, rtol=1e-5)  # 6 printed digits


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


def test_bad_arguments_exit_with_a_message(capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit, match="no case 'medium'"):
        main(["rms", "--case", "medium"])
    with pytest.raises(SystemExit, match="unknown parameter k_s3"):
        main(["rms", "--set", "k_s3=1"])
    with pytest.raises(SystemExit):
        main(["rms", "--set", "k_s1"])
    assert "expected NAME=VALUE" in capsys.readouterr().err
