"""`halfcar paper`: files, numbers, the paper's findings, and output-folder safety."""

from __future__ import annotations

import csv
import importlib
import json
import re
import shutil
from dataclasses import replace
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pytest
from conftest import PAPER_DAMPING, TABLE2
from matplotlib.backends.backend_agg import FigureCanvasAgg
from reference_models import half_car_matrices, lyapunov_mean_squares

from halfcar.cli import main
from halfcar.paper import figures as paper_figures
from halfcar.paper import findings, reproduce
from halfcar.staging import MARKER

FIGURES = range(3, 11)
OUTPUTS = ("heave_velocity", "pitch_velocity", "front_deflection", "rear_deflection")


reproduction = importlib.import_module("halfcar.paper.reproduce")  # the function shadows it


@pytest.fixture(scope="module")
def data() -> findings.Data:
    """Every number of the reproduction, computed once for the tests here."""
    return reproduction.compute()


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory, data: findings.Data) -> Path:
    """``halfcar paper`` written once, from ``data``."""
    out = tmp_path_factory.mktemp("paper") / "halfcar-paper"
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(reproduction, "compute", lambda: data)
        assert main(["paper", "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def summary(run: Path) -> dict:
    return json.loads((run / "summary.json").read_text())


def reference_rms(r_k: float, zeta: float, semi_active: bool) -> np.ndarray:
    """(input, output) RMS from a Lyapunov solve, with docs/model.md's parameterisation typed in."""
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
        [f"fig{n}.{suffix}" for n in FIGURES for suffix in ("png", "svg", "csv")]
        + ["summary.json", "report.md", MARKER]
        + [f"linearisation.{suffix}" for suffix in ("png", "svg", "csv")]
        + [f"pareto_fronts.{suffix}" for suffix in ("png", "svg", "csv")]
    )
    assert names == expected
    for n in FIGURES:
        png = (run / f"fig{n}.png").read_bytes()
        assert png.startswith(b"\x89PNG\r\n\x1a\n") and len(png) > 30_000
        svg = ElementTree.parse(run / f"fig{n}.svg").getroot()
        assert svg.tag == "{http://www.w3.org/2000/svg}svg" and len(svg.findall(".//*")) > 1000
        with (run / f"fig{n}.csv").open() as handle:
            rows = list(csv.reader(handle))
        assert len(rows) > 700
        values = np.array([float(x) for row in rows[1:] for x in row if _is_number(x)])
        assert np.all(np.isfinite(values)) and np.ptp(values) > 0
    report = (run / "report.md").read_text()
    for n in FIGURES:
        assert f"![Fig. {n}](fig{n}.png)" in report
    assert "limiting damping" in report.lower()


def test_no_seed_case_beats_the_fronts(summary: dict) -> None:
    """Every front point is an optimum: no case of the seed does better at its own travel
    than the front of a damper family that contains it (a passive case: both fronts; the
    2.2/0.2 rule's cases: the linear skyhook's)."""
    fronts = summary["pareto_fronts"]
    assert fronts["all_confirmed"]
    compared = 0
    for name, case in fronts["cases"].items():
        families = ["linear_skyhook"] + (["passive"] if name.startswith("passive") else [])
        for y in ("heave_velocity", "heave_acceleration_wk"):
            for family in families:
                best = case[f"best_{y}_{family}"]
                if best is not None:
                    compared += 1
                    assert best <= case[y] * (1 + 1e-6), (name, y, family)
    assert compared >= 6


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
    # The paper calls r_k = 5 soft, but it has the higher velocities and the lower
    # deflections of the two ends (above), as the stiffer spring does.
    assert verdicts["r_k_soft_and_stiff"] == "contradicted"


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


def test_overwrite_replaces_a_folder_it_wrote_and_is_deterministic(
    run: Path, tmp_path: Path
) -> None:
    """A copy of a run (files and record) is recognised and replaced; anything else is refused
    (tests/test_output_folders.py).  The second run computes its numbers afresh (a fifth of
    a second): the same bytes then show the numbers, not only the drawing, are repeatable."""
    out = tmp_path / "again"
    shutil.copytree(run, out)
    inode = out.stat().st_ino
    reproduce(out, overwrite=True)
    assert out.stat().st_ino != inode  # a new folder took its place
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in run.iterdir())
    for p in run.iterdir():
        assert (out / p.name).read_bytes() == p.read_bytes(), p.name
    assert sorted(p.name for p in tmp_path.iterdir()) == ["again"]  # no staging left beside it


def test_help_names_every_format_of_the_figures(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(["paper", "--help"])
    assert exit_.value.code == 0
    formats = " and ".join(suffix.upper() for suffix in paper_figures.FORMATS)
    assert f"figures ({formats})" in " ".join(capsys.readouterr().out.split())


def test_unwritable_target_gives_a_clear_message(tmp_path: Path) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    with pytest.raises(SystemExit, match="a-file is a file, not a folder"):
        main(["paper", "--out", str(blocker / "out")])
    with pytest.raises(SystemExit, match="exists and is not a folder"):
        main(["paper", "--out", str(blocker)])


def test_failure_midway_leaves_nothing(
    data: findings.Data, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Figs. 3-6 are saved (as stand-ins), Fig. 7 fails."""

    def disk_full_at_fig7(fig, path: Path) -> list[Path]:
        if path.name == "fig7":
            raise RuntimeError("disk full")
        path.with_suffix(".png").write_bytes(b"half a figure")
        return [path.with_suffix(".png")]

    monkeypatch.setattr(reproduction, "compute", lambda: data)
    monkeypatch.setattr(paper_figures, "save", disk_full_at_fig7)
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


# --- The CSVs: units in every heading, the damping cases' values in every row.


def _csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    with path.open() as handle:
        reader = csv.DictReader(handle)
        return list(reader.fieldnames or []), list(reader)


@pytest.mark.parametrize(("number", "unit"), [(3, "-"), (4, "rad/m"), (5, "s"), (6, "s")])
def test_frequency_csv_gives_units_and_damper_values(run: Path, number: int, unit: str) -> None:
    header, rows = _csv(run / f"fig{number}.csv")
    dampers = ["c_on1 [N s/m]", "c_off1 [N s/m]", "c_on2 [N s/m]", "c_off2 [N s/m]"]
    assert header == [
        "output",
        "system",
        "input",
        "damping",
        *dampers,
        "omega [rad/s]",
        f"magnitude [{unit}]",
    ]
    seen = set()
    for row in rows:
        c_on, c_off = PAPER_DAMPING[f"{row['system']}_{row['damping']}"]
        assert [float(row[d]) for d in dampers] == [c_on, c_off, c_on, c_off]
        seen.add((row["system"], row["damping"]))
    assert len(seen) == len(PAPER_DAMPING)


def test_rms_csv_gives_units_and_the_springs_and_dampers(run: Path) -> None:
    header, rows = _csv(run / "fig8.csv")
    assert header[:4] == ["system", "input", "r_k [-]", "zeta_s [-]"]
    assert header[-2:] == ["rms front_deflection [m]", "rms rear_deflection [m]"]
    assert "k_s1 [N/m]" in header and "c_off2 [N s/m]" in header
    row = next(r for r in rows if r["system"] == "semi_active" and r["r_k [-]"] == "20")
    k_s = 175000.0 / 20  # docs/model.md's r_k = k_t / k_s, typed in
    m2 = TABLE2["m_s"] * TABLE2["l_f"] / (TABLE2["l_f"] + TABLE2["l_r"])
    c2 = 2 * float(row["zeta_s [-]"]) * np.sqrt(k_s * m2)
    np.testing.assert_allclose(float(row["k_s2 [N/m]"]), k_s, rtol=1e-11)
    np.testing.assert_allclose(float(row["c_on2 [N s/m]"]), 2.2 * c2, rtol=1e-11)
    np.testing.assert_allclose(float(row["c_off2 [N s/m]"]), 0.2 * c2, rtol=1e-11)


# --- Each finding's verdict follows the data: fed data where the claim does not
# hold (or holds throughout), the verdict changes.


def _levels_as(d, values: tuple[float, float, float]):
    """|H| at the natural frequencies set to light/typical/heavy = ``values`` everywhere."""
    level = dict(zip(("light", "typical", "heavy"), values, strict=True))
    return replace(
        d,
        resonances={
            y: {key: np.full_like(v, level[key[2]]) for key, v in per_y.items()}
            for y, per_y in d.resonances.items()
        },
    )


def _optima_interior(d, interior: bool):
    return replace(
        d,
        optima={
            s: {
                t: {
                    y: {r: replace(o, interior=interior) for r, o in per_y.items()}
                    for y, per_y in per_t.items()
                }
                for t, per_t in per_s.items()
            }
            for s, per_s in d.optima.items()
        },
    )


def _semi_sweep_times(d, factor: float):
    """Semi-active RMS = ``factor`` x passive RMS everywhere."""
    return replace(
        d, sweeps={"passive": d.sweeps["passive"], "semi_active": factor * d.sweeps["passive"]}
    )


def _flipped(d, axis: int, *systems: str):
    """The sweeps of ``systems`` (default all) with r_k (axis 2) or zeta_s (axis 3) reversed."""
    flip = systems or tuple(d.sweeps)
    return replace(
        d, sweeps={s: np.flip(v, axis=axis) if s in flip else v for s, v in d.sweeps.items()}
    )


def _semi_response_times(d, factor: float):
    """Semi-active |H| = ``factor`` x passive |H| of the same input and level."""
    return replace(
        d,
        responses={
            y: {
                key: factor * per_y[("passive", *key[1:])] if key[0] == "semi_active" else v
                for key, v in per_y.items()
            }
            for y, per_y in d.responses.items()
        },
    )


def _semi_light_heavy_swapped(d):
    """Semi-active light and heavy responses swapped: the low-frequency plateau falls."""
    swap = {"light": "heavy", "typical": "typical", "heavy": "light"}
    return replace(
        d,
        responses={
            y: {
                key: per_y[(key[0], key[1], swap[key[2]])] if key[0] == "semi_active" else v
                for key, v in per_y.items()
            }
            for y, per_y in d.responses.items()
        },
    )


def _no_crossovers(d):
    return replace(
        d,
        crossovers={
            t: {y: dict.fromkeys(per_y) for y, per_y in per_t.items()}
            for t, per_t in d.crossovers.items()
        },
    )


def _natural(d, undamped: tuple[float, float]):
    return replace(d, modes=replace(d.modes, undamped_rad_s=undamped))


# key: (this run's verdict, [(fabricated data, its verdict), ...])
FABRICATED = {
    "natural_frequencies": (
        "confirmed",
        [
            (lambda d: _natural(d, (5.06, 7.50)), "partly confirmed"),
            (lambda d: _natural(d, (5.20, 7.50)), "contradicted"),
        ],
    ),
    "damping_lowers_resonance": (
        "partly confirmed",
        [
            (lambda d: _levels_as(d, (3.0, 2.0, 1.0)), "confirmed"),
            (lambda d: _levels_as(d, (1.0, 2.0, 3.0)), "contradicted"),
        ],
    ),
    "semi_active_lower_peaks": (
        "partly confirmed",
        [
            (lambda d: _semi_response_times(d, 0.5), "confirmed"),
            (lambda d: _semi_response_times(d, 2.0), "contradicted"),
        ],
    ),
    "deflection_frequency_limits": (
        "confirmed",
        [(_semi_light_heavy_swapped, "partly confirmed")],
    ),
    "semi_active_lowers_velocities": (
        "confirmed",
        [(lambda d: _semi_sweep_times(d, 1.5), "contradicted")],
    ),
    "deflection_limiting_damping": ("confirmed", [(_no_crossovers, "contradicted")]),
    "softer_spring_trend": ("confirmed", [(lambda d: _flipped(d, 2), "contradicted")]),
    "r_k_soft_and_stiff": (
        "contradicted",
        [
            (lambda d: _flipped(d, 2), "confirmed"),
            (lambda d: _flipped(d, 2, "semi_active"), "partly confirmed"),
        ],
    ),
    "passive_velocity_optimum": (
        "partly confirmed",
        [
            (lambda d: _optima_interior(d, True), "confirmed"),
            (lambda d: _optima_interior(d, False), "contradicted"),
        ],
    ),
    "semi_active_velocities_fall": ("confirmed", [(lambda d: _flipped(d, 3), "contradicted")]),
    "passive_deflections_fall": ("confirmed", [(lambda d: _flipped(d, 3), "contradicted")]),
    "semi_active_deflection_optimum": (
        "confirmed",
        [(lambda d: _optima_interior(d, False), "contradicted")],
    ),
}


def test_every_finding_has_a_fabricated_case(data) -> None:
    assert [f.key for f in findings.check_all(data)] == list(FABRICATED)


@pytest.mark.parametrize("key", list(FABRICATED))
def test_each_verdict_changes_with_the_data(data, key: str) -> None:
    check = dict(zip(FABRICATED, findings.CHECKS, strict=True))[key]
    verdict, cases = FABRICATED[key]
    real = check(data)
    assert (real.key, real.verdict) == (key, verdict)
    for fabricate, expected in cases:
        made = check(fabricate(data))
        assert made.verdict == expected
        assert made.evidence != real.evidence  # the numbers quoted are the data's


def test_r_k_finding_quotes_the_parameterisation(data) -> None:
    evidence = next(f for f in findings.check_all(data) if f.key == "r_k_soft_and_stiff").evidence
    # docs/model.md's r_k = k_t / k_s with k_t = 175000 N/m, typed in.
    assert f"k_s = {175000 / 5:.0f} N/m" in evidence and f"{175000 / 20:.0f} N/m" in evidence
    # What r_k = 5 does in every (system, input, output, zeta_s) case, as the
    # independent numbers of test_paper_findings_hold_on_independent_numbers show.
    cases = 2 * 2 * len(OUTPUTS) * data.zeta.size
    assert (
        "r_k = 5 has the higher RMS velocities and the smaller RMS deflections in all "
        f"{cases} (system, input, output, zeta_s) cases against r_k = 20, as the stiffer "
        "spring does" in evidence
    )


def test_r_k_finding_names_the_papers_words_whatever_the_sweeps_order(data, monkeypatch) -> None:
    """The paper's soft r_k is 5 and its stiff one 20, not the sweep's first and last."""
    from halfcar.paper import analysis

    expected = findings._r_k_words(data)
    monkeypatch.setattr(analysis, "R_K", tuple(reversed(analysis.R_K)))
    finding = findings._r_k_words(_flipped(data, 2))  # the same sweep, r_k from 20 down to 5
    assert finding.claim == "The paper calls r_k = 5 a soft spring and r_k = 20 a stiff one."
    assert (finding.evidence, finding.verdict) == (expected.evidence, "contradicted")


# --- One source of truth: every unit printed is the model's, the RMS one evaluator call.


def test_every_unit_printed_is_the_models(data, summary: dict, tmp_path: Path, monkeypatch) -> None:
    """Declared differently in the model, the units change in every file that prints them."""
    import halfcar.catalogue
    from halfcar.paper import analysis, report, tables

    real = analysis.model(analysis.MODEL)
    fake = replace(
        real, parameters=tuple(replace(p, unit=f"new {p.unit}") for p in real.parameters)
    )
    monkeypatch.setattr(analysis, "model", lambda name: fake)
    monkeypatch.setattr(halfcar.catalogue, "S0_UNIT", "new S0 unit")
    found = [findings.Finding(**f) for f in summary["findings"]]
    text = report.render(summary, found)
    assert "S0 = 1 new S0 unit;" in text and "m_s = 730 new kg" in text
    assert "c_on1 = c_off1 = c_on2 = c_off2 = 980 new N s/m" in text
    summarised = reproduction.summarise(data, found)
    assert summarised["conventions"]["S0"].startswith("1 new S0 unit,")
    fig = paper_figures.rms_plot(
        paper_figures.RMS_FIGURES[0],
        data.zeta,
        data.sweeps,
        data.limits,
    )
    assert "S0 = 1 new S0 unit" in fig.get_suptitle()
    assert "r_k = 5 (k_s = 35000 new N/m)" in [t.get_text() for t in fig.legends[0].get_texts()]
    assert "r_k = 5 is k_s = 35000 new N/m" in findings._r_k_words(data).evidence
    fig = paper_figures.frequency_plot(
        paper_figures.FREQUENCY_FIGURES[0],
        data.omega,
        data.responses["heave_velocity"],
        data.modes.undamped_rad_s,
    )
    assert "light: c_s = 196 new N s/m" in [t.get_text() for t in fig.legends[0].get_texts()]
    tables.write_rms_csv(
        tmp_path / "rms.csv", "heave_velocity", "pitch_velocity", data.zeta, data.sweeps
    )
    assert "k_s1 [new N/m]" in _csv(tmp_path / "rms.csv")[0]
    freq = tmp_path / "frequency.csv"
    tables.write_frequency_csv(freq, "heave_velocity", data.omega, data.responses["heave_velocity"])
    assert "c_off2 [new N s/m]" in _csv(freq)[0]


def test_paper_rms_matches_a_lyapunov_solve() -> None:
    """One function for every RMS of the paper's parameterisation: all pairs, or one, any shape."""
    from halfcar.paper import analysis

    r_k, zeta = np.array([[5.0], [20.0]]), np.array([0.1, 0.4, 0.9])
    every = analysis.paper_rms("semi_active", r_k, zeta)
    assert every.shape == (2, 4, 2, 3)
    for a, b in np.ndindex(2, 3):
        reference = reference_rms(r_k[a, 0], zeta[b], True)
        np.testing.assert_allclose(every[..., a, b], reference, rtol=1e-9)
    one = analysis.paper_rms("passive", 10.0, 0.3, "pitch", "rear_deflection")
    assert one.shape == ()
    np.testing.assert_allclose(one, reference_rms(10.0, 0.3, False)[1, 3], rtol=1e-9)


# --- The figures: legends clear of every panel, Fig. 8's limiting damping marked.


def _figures(d) -> dict[int, object]:
    drawn = {
        spec.number: paper_figures.frequency_plot(
            spec, d.omega, d.responses[spec.output], d.modes.undamped_rad_s
        )
        for spec in paper_figures.FREQUENCY_FIGURES
    }
    for spec in paper_figures.RMS_FIGURES:
        drawn[spec.number] = paper_figures.rms_plot(spec, d.zeta, d.sweeps, d.limits)
    return drawn


@pytest.fixture(scope="module")
def drawn(data) -> dict[int, object]:
    return _figures(data)


def test_legends_cover_no_panel_and_stay_inside_the_figure(drawn) -> None:
    for number, fig in drawn.items():
        renderer = FigureCanvasAgg(fig).get_renderer()
        fig.draw_without_rendering()
        page = fig.bbox
        panels = [ax.get_tightbbox(renderer) for ax in fig.axes]  # titles and labels included
        legends = [leg.get_window_extent(renderer) for leg in fig.legends]
        legends += [
            ax.get_legend().get_window_extent(renderer) for ax in fig.axes if ax.get_legend()
        ]
        assert legends, number
        for box in legends:
            assert not any(box.overlaps(panel) for panel in panels), number
            assert page.x0 <= box.x0 and box.x1 <= page.x1, number
            assert page.y0 <= box.y0 and box.y1 <= page.y1, number


def test_figures_only_draw(data, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every number of Figs. 3-10 comes from the computed data: drawing evaluates nothing."""
    from halfcar.paper import analysis

    def no_evaluation(*args, **kwargs):
        raise AssertionError("a figure called the evaluator")

    for name in ("rms", "coefficients", "magnitude"):
        monkeypatch.setattr(analysis, name, no_evaluation)
    for plot, args, _ in paper_figures.jobs(data, tmp_path):
        plot(*args)


def _limit_points(ax, marker: str) -> np.ndarray:
    return np.array(
        [
            (line.get_xdata()[0], line.get_ydata()[0])
            for line in ax.lines
            if line.get_marker() == marker
        ]
    )


def test_fig8_marks_the_limiting_damping_ratio_on_every_curve(drawn, summary: dict) -> None:
    """Each curve's marker sits at the RMS of a Lyapunov solve at that input's crossover zeta."""
    panels = dict(zip(paper_figures.PANELS, drawn[8].axes, strict=True))
    for (system, t), ax in panels.items():
        i = ("heave", "pitch").index(t)
        for y, marker in (("front_deflection", "D"), ("rear_deflection", "s")):
            points = _limit_points(ax, marker)
            assert points.shape == (4, 2), (system, t, y)
            for point, r_k in zip(points, (5.0, 10.0, 15.0, 20.0), strict=True):
                zeta = summary["crossover_zeta"][t][y][f"{r_k:g}"]
                reference = reference_rms(r_k, zeta, system == "semi_active")[i]
                np.testing.assert_allclose(point, reference[2:], rtol=1e-9)
    # Figs. 9-10 have the front deflection on one axis: its limit only.
    for number in (9, 10):
        for ax in drawn[number].axes:
            assert len(_limit_points(ax, "D")) == 8 and len(_limit_points(ax, "s")) == 0


# --- report.md: Table 2 and the typical damping as the model declares them.


def test_report_states_the_models_car_and_damping(run: Path, summary: dict) -> None:
    report = (run / "report.md").read_text()
    for name, value in TABLE2.items():
        assert f"{name} = {value:g} " in report
    c_on, c_off = PAPER_DAMPING["semi_active_typical"]
    assert f"c_on1 = c_on2 = {c_on:g}, c_off1 = c_off2 = {c_off:g} N s/m" in report
    c_s, _ = PAPER_DAMPING["passive_typical"]
    assert f"c_on1 = c_off1 = c_on2 = c_off2 = {c_s:g} N s/m" in report
    for n in FIGURES:
        assert f"`fig{n}.svg`" in report


def test_report_text_follows_the_summary(summary: dict) -> None:
    from halfcar.paper import report

    changed = json.loads(json.dumps(summary))
    changed["conventions"]["typical_damping"]["passive"] = dict.fromkeys(
        ("c_on1", "c_off1", "c_on2", "c_off2"), 1234.5
    )
    found = [findings.Finding(**f) for f in summary["findings"]]
    text = report.render(changed, found)
    assert "c_on1 = c_off1 = c_on2 = c_off2 = 1234.5 N s/m" in text
    assert f"{PAPER_DAMPING['passive_typical'][0]:g} N s/m" not in text


def test_readme_counts_of_findings_are_this_runs(summary: dict) -> None:
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    words = "zero one two three four five six seven eight nine ten eleven twelve".split()
    text = " ".join(readme.split())
    found = re.search(
        r"Of the paper's (\w+) findings checked in `report.md`, (\w+) are confirmed, "
        r"(\w+) holds? with exceptions.*?and (\w+) (?:is|are) contradicted",
        text,
    )
    assert found, "README's sentence counting the findings"
    total, confirmed, partly, contradicted = (words.index(w) for w in found.groups())
    verdicts = [f["verdict"] for f in summary["findings"]]
    assert (total, confirmed, partly, contradicted) == (
        len(verdicts),
        verdicts.count("confirmed"),
        verdicts.count("partly confirmed"),
        verdicts.count("contradicted"),
    )


def test_the_linearisation_figure_says_what_it_shows(tmp_path: Path, monkeypatch) -> None:
    # Drawn from made-up sweeps (the simulation is the paper run's): its title names the
    # comparison and S0, its legend the outputs in words, every text inside the canvas.
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from halfcar.paper import linearisation

    drawn = []
    monkeypatch.setattr(linearisation.figures, "save", lambda fig, path: drawn.append(fig) or [])
    k = len(linearisation.ZETA)
    ones = np.ones((4, k))
    sweep = linearisation.Sweep(ones, 0.01 * ones, ones, ones, np.ones((2, k)), (1.0,) * k)
    from halfcar import model as find_model

    model = find_model("half_car_2dof")
    linearisation.figure({t: sweep for t in model.input_names}, tmp_path / "linearisation")
    (fig,) = drawn
    title = fig._suptitle.get_text()
    assert "on-off damper" in title and "S0 = 1" in title
    labels = [t.get_text() for t in fig.axes[-1].get_legend().get_texts()]
    assert "within 10 %" in labels and all("_" not in label for label in labels), labels
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw_without_rendering()
    for text in [fig._suptitle, *(ax.title for ax in fig.axes)]:
        box = text.get_window_extent(renderer)
        assert fig.bbox.x0 <= box.x0 and box.x1 <= fig.bbox.x1, text.get_text()
