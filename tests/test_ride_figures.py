"""halfcar ride's figures, checked by their content on every model: every text inside the
canvas, band names beside the data, one legend entry per drawn line, the carpet's speed."""

from __future__ import annotations

import numpy as np
import pytest

import halfcar
from halfcar import ride

pytest.importorskip("matplotlib")
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402

from halfcar import ride_figures  # noqa: E402

RIDING = [
    name
    for name in halfcar.models()
    if halfcar.model(name).road is not None and halfcar.model(name).dampers
]


def _report(name: str, speeds) -> tuple[ride.Report, list]:
    m = halfcar.model(name)
    columns = [
        (ride.SYSTEM_LABELS[s], {k: float(v) for k, v in ride.damping(m, 0.3, s).items()})
        for s in ride.SYSTEMS
    ]
    return ride.evaluate(m, "C", speeds, columns, 0.08), columns


def _texts_inside(fig) -> None:
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw_without_rendering()
    page = fig.bbox
    # What the figure writes (tick labels are matplotlib's own to place).
    texts = [fig._suptitle] if fig._suptitle is not None else []
    for ax in fig.axes:
        texts += [ax.title, ax.xaxis.label, ax.yaxis.label, *ax.texts]
        if ax.get_legend() is not None:
            texts += ax.get_legend().get_texts()
    texts = [t for t in texts if t.get_text().strip() and t.get_visible()]
    assert texts
    for text in texts:
        box = text.get_window_extent(renderer)
        inside = page.x0 - 1 <= box.x0 and box.x1 <= page.x1 + 1
        inside &= page.y0 - 1 <= box.y0 and box.y1 <= page.y1 + 1
        assert inside, f"{text.get_text()!r} leaves the canvas"


def _one_entry_per_line(ax) -> None:
    legend = ax.get_legend()
    assert legend is not None
    labelled = [line.get_label() for line in ax.lines if not line.get_label().startswith("_")]
    entries = [t.get_text() for t in legend.get_texts()]
    assert sorted(entries) == sorted(set(entries)), "a legend entry twice"
    assert set(labelled) <= set(entries), "a labelled line without its legend entry"


@pytest.mark.parametrize("name", RIDING)
def test_the_comfort_figure_keeps_its_texts_inside_and_its_bands_beside_the_data(name) -> None:
    report, _ = _report(name, ride_figures.DEFAULT_SPEEDS)
    fig = ride_figures.comfort_figure(report, np.array([20.0]))
    _texts_inside(fig)
    comfort = fig.axes[0]
    _one_entry_per_line(comfort)
    bands = [t for t in comfort.texts if "(from " in t.get_text()]
    assert bands, "no comfort band named"
    renderer = FigureCanvasAgg(fig).get_renderer()
    frame = comfort.get_window_extent(renderer)
    for band in bands:  # named beside the panel, where no curve is drawn
        assert band.get_window_extent(renderer).x0 >= frame.x1, band.get_text()


@pytest.mark.parametrize("name", RIDING)
def test_the_carpet_names_each_spring_line_once_and_says_its_speed(name) -> None:
    report, columns = _report(name, np.array([10.0, 20.0, 35.0]))
    speed = ride_figures.carpet_speed(report)
    assert speed == 20.0  # one of the speeds asked for
    fig = ride_figures.carpet_figure(report.model, report, speed, {})
    _texts_inside(fig)
    ax = fig.axes[0]
    _one_entry_per_line(ax)
    assert len({t.get_text() for t in ax.get_legend().get_texts()}) >= 2 * len(
        ride_figures.CARPET_SPRINGS
    )
    assert "at 20 m/s" in fig._suptitle.get_text()
    m = report.model
    if len(m.tyres) == 1:
        assert "worst" not in ax.get_xlabel()
    labels = [t for t in ax.texts if t.get_text().startswith("ζ=")]
    renderer = FigureCanvasAgg(fig).get_renderer()
    boxes = [t.get_window_extent(renderer) for t in labels]
    for i, a in enumerate(boxes):  # the damping-ratio labels do not overlap
        assert not any(a.overlaps(b) for b in boxes[i + 1 :]), labels[i].get_text()


def test_ride_plot_takes_the_carpet_speed_it_is_given(tmp_path, capsys) -> None:
    from halfcar.cli import main

    name = RIDING[0]
    status = main(
        ["ride", name, "--road", "C", "--speed", "5:40:8", "--carpet-speed", "30"]
        + ["--plot", str(tmp_path / "plots")]
    )
    assert status == 0
    assert "the trade-off carpet at 30 m/s" in capsys.readouterr().err


@pytest.mark.parametrize("name", RIDING)
def test_the_comfort_spectrum_integrates_to_the_a_w_it_is_labelled_with(name) -> None:
    report, _ = _report(name, np.array([20.0]))
    fig = ride_figures.psd_figure(report, 20.0)
    _texts_inside(fig)
    ax = fig.axes[0]
    _one_entry_per_line(ax)
    for line in ax.lines:
        f, G = line.get_xdata(), line.get_ydata()
        area = float(np.sum((G[1:] + G[:-1]) / 2 * np.diff(f)))  # over 0.1-100 Hz
        a_w = float(line.get_label().split("a_w = ")[1].split()[0])
        assert area == pytest.approx(a_w**2, rel=0.05), line.get_label()
