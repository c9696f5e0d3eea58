"""The linearisation check of `halfcar paper` (halfcar.paper.linearisation), at small sizes."""

from __future__ import annotations

import csv
import functools
from pathlib import Path

import numpy as np
import pytest

from halfcar.paper import linearisation as lin
from halfcar.parameterisation import paper_parameters


@pytest.fixture
def small(monkeypatch: pytest.MonkeyPatch) -> None:
    """Three damping ratios and short runs: the same code in a second or two."""
    monkeypatch.setattr(lin, "ZETA", (0.2, 0.5, 1.0))
    monkeypatch.setattr(lin, "DURATION_AT_UNIT_ZETA", 4.0)
    monkeypatch.setattr(lin, "REALISATIONS", 8)


def test_files_summary_and_section(small: None, tmp_path: Path) -> None:
    summary, files = lin.write(tmp_path)
    assert [p.name for p in files] == list(lin.FILES)
    assert files[0].read_bytes().startswith(b"\x89PNG")
    assert files[1].read_text().lstrip().startswith("<?xml")
    with files[2].open() as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 2 * 4 * 3
    for row in rows:
        ratio = float(row["on_off_rms"]) / float(row["linearised_rms"])
        assert float(row["ratio"]) == pytest.approx(ratio, rel=1e-5)
    ratios = summary["ratio_on_off_over_linearised"]
    assert set(ratios) == {"heave", "pitch"}
    assert all(
        len(v) == 3 and np.all(np.isfinite(v)) for per in ratios.values() for v in per.values()
    )
    assert all(
        0 < f < 1 for per in summary["on_fraction"].values() for v in per.values() for f in v
    )
    assert set(summary["limiting_zeta"]["heave"]) == {"front_deflection", "rear_deflection"}
    text = lin.section(summary)
    assert "![On-off / linearised RMS](linearisation.png)" in text
    assert text.count("| heave |") == 4 + 2 and text.count("| pitch |") == 4 + 2


def test_equal_on_and_off_ratios_give_the_passive_closed_form(
    small: None, monkeypatch: pytest.MonkeyPatch
) -> None:
    # With c_on = c_off the on-off damper is the passive one, whose closed form
    # is the reference: the ratio must be 1 within its standard error.
    passive = functools.partial(paper_parameters, on_ratio=1.0, off_ratio=1.0)
    monkeypatch.setattr(lin, "paper_parameters", passive)
    s = lin.sweep("heave")
    z = (s.ratio - 1) / s.ratio_se
    assert np.all(np.abs(z) < 4), z
    assert abs(z.mean()) < 1.5


def _exact_sweep(input_type: str, on: float, off: float) -> lin.Sweep:
    """A sweep whose 'on-off' RMS is the linear law's at (on, off), 1 % standard error."""
    truth = np.sqrt(lin._linear_mean_square(input_type, on, off))
    linear = np.sqrt(lin._linear_mean_square(input_type, lin.ON_RATIO, lin.OFF_RATIO))
    return lin.Sweep(truth, 0.01 * truth, linear, linear, np.full((2, len(lin.ZETA)), 0.5), ())


def test_equivalent_pair_recovers_a_known_linear_law() -> None:
    sweeps = {t: _exact_sweep(t, 1.5, 0.4) for t in ("heave", "pitch")}
    for pairs in ([("heave", 0)], [("heave", 0), ("pitch", 2), ("pitch", 3)]):
        fit = lin.equivalent_pair(sweeps, pairs)
        assert fit["on_ratio"] == pytest.approx(1.5, rel=1e-3)
        assert fit["off_ratio"] == pytest.approx(0.4, rel=1e-3)
        assert fit["max_rms_error"] < 1e-4


def test_within_tolerance_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(lin, "ZETA", (0.1, 0.2, 0.3, 0.4, 0.5))
    assert lin.within_tolerance(np.array([1.2, 1.05, 0.95, 1.3, 1.0])) == [[0.2, 0.3], [0.5, 0.5]]
    assert lin.within_tolerance(np.array([2.0] * 5)) == []


def test_crossover_is_interpolated_where_on_off_rises_through_passive(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(lin, "ZETA", (0.1, 0.2, 0.3))
    passive = np.ones((1, 3))
    rising = np.exp(np.array([[-0.2, -0.1, 0.1]]))
    s = lin.Sweep(rising, 0.01 * rising, passive, passive, np.zeros((2, 3)), ())
    crossing = lin.on_off_crossover(s, 0)
    assert crossing["zeta"] == pytest.approx(0.25)
    assert crossing["se"] == pytest.approx(np.hypot(0.01, 0.01) / 2.0, rel=1e-2)  # 4 digits
    worse = lin.Sweep(2 * passive, 0.01 * passive, passive, passive, np.zeros((2, 3)), ())
    assert lin.on_off_crossover(worse, 0) == {
        "zeta": None,
        "se": None,
        "on_off_worse_everywhere": True,
    }
