"""`halfcar paper`: files, numbers, the paper's findings, and output-folder safety."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from conftest import TABLE2
from reference_models import half_car_matrices, lyapunov_mean_squares

from halfcar.cli import main
from halfcar.paper import figures as paper_figures
from halfcar.paper import reproduce

FIGURES = range(3, 11)
OUTPUTS = ("heave_velocity", "pitch_velocity", "front_deflection", "rear_deflection")


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("paper") / "halfcar-paper"
    assert main(["paper", "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def summary(run: Path) -> dict:
    return json.loads((run / "summary.json").read_text())


def reference_rms(r_k: float, zeta: float, semi_active: bool) -> np.ndarray:
    """(input, output) RMS from a Lyapunov solve, with MODEL.md's parameterisation typed in."""
    k_s = 175000.0 / r_k
    m1 = TABLE2["m_s"] * TABLE2["l_r"] / (TABLE2["l_f"] + TABLE2["l_r"])
    m2 = TABLE2["m_s"] * TABLE2["l_f"] / (TABLE2["l_f"] + TABLE2["l_r"])
    c1, c2 = 2 * zeta * np.sqrt(k_s * m1), 2 * zeta * np.sqrt(k_s * m2)
    on, off = (2.2, 0.2) if semi_active else (1.0, 1.0)
    params = dict(
        TABLE2, k_s1=k_s, k_s2=k_s, c_on1=on * c1, c_off1=off * c1, c_on2=on * c2, c_off2=off * c2
    )
    return np.sqrt(
        [lyapunov_mean_squares(*half_car_matrices(params, t)) for t in ("heave", "pitch")]
    )


def test_every_file_is_written_and_non_trivial(run: Path) -> None:
    names = sorted(p.name for p in run.iterdir())
    expected = sorted(
        [f"fig{n}.png" for n in FIGURES]
        + [f"fig{n}.csv" for n in FIGURES]
        + ["summary.json", "report.md", "linearisation.png", "linearisation.csv"]
    )
    assert names == expected
    for n in FIGURES:
        png = (run / f"fig{n}.png").read_bytes()
        assert png.startswith(b"\x89PNG\r\n\x1a\n") and len(png) > 30_000
        with (run / f"fig{n}.csv").open() as handle:
            rows = list(csv.reader(handle))
        assert len(rows) > 700
        values = np.array([float(x) for row in rows[1:] for x in row if _is_number(x)])
        assert np.all(np.isfinite(values)) and np.ptp(values) > 0
    report = (run / "report.md").read_text()
    for n in FIGURES:
        assert f"![Fig. {n}](fig{n}.png)" in report
    assert "limiting damping" in report.lower()


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def test_natural_frequencies(summary: dict) -> None:
    undamped = summary["natural_frequencies_rad_s"]["undamped"]
    np.testing.assert_allclose(undamped, [5.0604, 7.2618], atol=5e-5)
    damped = summary["natural_frequencies_rad_s"]["damped_typical"]
    assert set(damped) == {"passive", "semi_active"}
    for values in damped.values():  # damping lowers each mode's frequency
        assert values[0] < undamped[0] and values[1] < undamped[1]


def test_crossover_matches_a_dense_grid_and_an_independent_solve(summary: dict) -> None:
    crossovers = summary["crossover_zeta"]
    assert set(crossovers) == {"heave", "pitch"}
    grid = np.linspace(0.05, 1.0, 1901)  # resolution 5e-4
    step = grid[1] - grid[0]
    from halfcar import rms
    from halfcar.parameterisation import paper_parameters

    for t in ("heave", "pitch"):
        assert set(crossovers[t]) == {"front_deflection", "rear_deflection"}
        for y, per_r_k in crossovers[t].items():
            assert set(per_r_k) == {"5", "10", "15", "20"}
            for r_k, zeta in per_r_k.items():
                semi = rms(
                    "half_car_2dof", t, y, **paper_parameters(float(r_k), grid, "semi_active")
                )
                passive = rms("half_car_2dof", t, y, **paper_parameters(float(r_k), grid))
                first_worse = grid[np.argmax(semi >= passive)]
                assert first_worse - step <= zeta <= first_worse
                # The Lyapunov reference changes sign across it, 1e-3 either side.
                j = OUTPUTS.index(y)
                i = ("heave", "pitch").index(t)
                below = (
                    reference_rms(float(r_k), zeta - 1e-3, True)[i, j]
                    - reference_rms(float(r_k), zeta - 1e-3, False)[i, j]
                )
                above = (
                    reference_rms(float(r_k), zeta + 1e-3, True)[i, j]
                    - reference_rms(float(r_k), zeta + 1e-3, False)[i, j]
                )
                assert below < 0 < above


def test_paper_findings_hold_on_independent_numbers(summary: dict) -> None:
    verdicts = {f["key"]: f["verdict"] for f in summary["findings"]}
    zetas = (0.05, 0.2, 0.5, 1.0)
    r_ks = (5.0, 10.0, 15.0, 20.0)
    semi = np.array([[reference_rms(r, z, True) for z in zetas] for r in r_ks])
    passive = np.array([[reference_rms(r, z, False) for z in zetas] for r in r_ks])
    # semi/passive: (r_k, zeta, input, output)
    assert np.all(semi[..., :2] < passive[..., :2])
    assert verdicts["semi_active_lowers_velocities"] == "confirmed"
    # Deflections: semi-active better at zeta 0.05, worse at 1.
    assert np.all(semi[:, 0, :, 2:] < passive[:, 0, :, 2:])
    assert np.all(semi[:, -1, :, 2:] > passive[:, -1, :, 2:])
    assert verdicts["deflection_limiting_damping"] == "confirmed"
    # Softer spring (larger r_k): lower velocities, higher deflections.
    for sweep in (semi, passive):
        assert np.all(np.diff(sweep[..., :2], axis=0) < 0)
        assert np.all(np.diff(sweep[..., 2:], axis=0) > 0)
    assert verdicts["softer_spring_trend"] == "confirmed"
    # Passive deflections fall with damping; semi-active velocities fall with damping.
    assert np.all(np.diff(passive[..., 2:], axis=1) < 0)
    assert verdicts["passive_deflections_fall"] == "confirmed"
    assert np.all(np.diff(semi[..., :2], axis=1) < 0)
    assert verdicts["semi_active_velocities_fall"] == "confirmed"
    # The r_k wording of the paper is contradicted by its own trends.
    assert verdicts["r_k_words_contradict_numbers"] == "contradicted"


def test_typical_rms_table(summary: dict) -> None:
    table = summary["rms_typical"]
    for system, (c_on, c_off) in {
        "passive": (980.0, 980.0),
        "semi_active": (2156.0, 196.0),
    }.items():
        params = dict(TABLE2, c_on1=c_on, c_off1=c_off, c_on2=c_on, c_off2=c_off)
        for t in ("heave", "pitch"):
            reference = np.sqrt(lyapunov_mean_squares(*half_car_matrices(params, t)))
            np.testing.assert_allclose([table[system][t][y] for y in OUTPUTS], reference, rtol=1e-9)


def test_existing_folder_is_refused_and_left_alone(run: Path) -> None:
    before = {p.name: p.read_bytes() for p in run.iterdir()}
    with pytest.raises(SystemExit, match="already exists; pass --overwrite"):
        main(["paper", "--out", str(run)])
    assert {p.name: p.read_bytes() for p in run.iterdir()} == before


def test_overwrite_replaces_and_is_deterministic(run: Path, tmp_path: Path) -> None:
    out = tmp_path / "again"
    out.mkdir()
    (out / "stale.txt").write_text("old")
    reproduce(out, overwrite=True)
    assert not (out / "stale.txt").exists()
    for p in run.iterdir():
        assert (out / p.name).read_bytes() == p.read_bytes(), p.name


def test_unwritable_target_gives_a_clear_message(tmp_path: Path) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    with pytest.raises(SystemExit, match="a-file is a file, not a folder"):
        main(["paper", "--out", str(blocker / "out")])
    with pytest.raises(SystemExit, match="exists and is not a folder"):
        main(["paper", "--out", str(blocker)])


def test_failure_midway_leaves_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(paper_figures, "rms_figure", broken)
    with pytest.raises(RuntimeError, match="disk full"):
        reproduce(tmp_path / "out")
    assert list(tmp_path.iterdir()) == []


def test_readme_crossover_table_is_this_runs(summary: dict) -> None:
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    rows = [
        line
        for line in readme.splitlines()
        if line.startswith(("| heave | ", "| pitch | ")) and "_deflection |" in line
    ]
    assert len(rows) == 4
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        t, y, values = cells[0], cells[1], [float(v) for v in cells[2:]]
        expected = [summary["crossover_zeta"][t][y][r] for r in ("5", "10", "15", "20")]
        np.testing.assert_allclose(values, expected, atol=5e-5)
