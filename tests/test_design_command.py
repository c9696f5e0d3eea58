"""``halfcar design``: on every declared model, the report, JSON, the front's figure,
refusals and exit statuses."""

from __future__ import annotations

import json

import pytest

import halfcar
from halfcar.cli import main

MODELS = halfcar.models()


def _own(m) -> dict:
    """The road input's own parameters (speed) at 20 m/s, where it has them."""
    delayed = m.delayed(m.road)
    return {p.name: 20.0 for p in delayed.parameters} if delayed else {}


def _arguments(m) -> list[str]:
    """Comfort over passive dampers within a travel limit, class C at 20 m/s."""
    args = ["design", m.name, "--minimize", m.comfort, "--road", "C", "--speed", "20"]
    for d in m.dampers:
        args += ["--over", f"{d.c_on},{d.c_off}=50:20000", "--limit", f"{d.travel}<=0.02"]
    return args


@pytest.mark.parametrize("name", MODELS)
def test_reports_the_optimum_in_an_engineers_terms(name, capsys):
    m = halfcar.model(name)
    assert main([*_arguments(m), "--starts", "2"]) == 0
    out = capsys.readouterr().out
    assert "comfort: a_w = " in out and m.comfort in out
    for d in m.dampers:
        assert f"travel, {d.name}: {d.travel}" in out
    for t in m.tyres:
        assert f"road holding, {t.name} tyre" in out and "static load" in out


@pytest.mark.parametrize("name", MODELS)
def test_json_agrees_with_optimize(name, capsys):
    m = halfcar.model(name)
    assert main([*_arguments(m), "--starts", "2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    direct = halfcar.optimize(
        m.name,
        m.comfort,
        over={(d.c_on, d.c_off): (50.0, 20000.0) for d in m.dampers},
        subject_to={d.travel: 0.02 for d in m.dampers},
        road="C",
        speed=20.0,
        starts=2,
    )
    assert data["params"] == direct.params  # the command poses optimize's problem
    assert data["success"] is True and data["units"][m.comfort] == m.units[m.comfort]
    # and reports the kernels' numbers at the optimum it prints
    again = halfcar.rms(
        m.name, m.road, None, halfcar.road.iso8608("C", 20.0), **data["params"], **_own(m)
    )
    assert [data["rms"][y] for y in m.output_names] == pytest.approx(list(again), rel=1e-14)
    for d in m.dampers:
        assert data["rms"][d.travel] <= 0.02 * (1 + 1e-8)


def test_pareto_table_and_figure(tmp_path, capsys):
    m = halfcar.model(MODELS[0])
    target = tmp_path / "front"
    second = m.dampers[0].travel
    args = ["design", m.name, "--minimize", m.comfort, "--road", "C", "--speed", "20"]
    for d in m.dampers:
        args += ["--over", f"{d.c_on},{d.c_off}=50:20000"]
    args += ["--pareto", second, "--points", "4", "--plot", str(target)]
    assert main(args) == 0
    out = capsys.readouterr()
    assert f"Pareto front: {m.comfort} against {second}" in out.out
    assert sorted(p.name for p in target.iterdir()) == [
        ".halfcar.json",
        "pareto_front.png",
        "pareto_front.svg",
    ]
    with pytest.raises(SystemExit, match="--overwrite"):  # its own folder, kept without it
        main(args)
    assert main([*args, "--overwrite"]) == 0


def test_an_unreachable_limit_exits_1(capsys):
    m = halfcar.model(MODELS[0])
    d = m.dampers[0]
    args = ["design", m.name, "--minimize", m.comfort, "--road", "C", "--speed", "20"]
    args += [f"--over={e.c_on},{e.c_off}=50:20000" for e in m.dampers]
    args += ["--limit", f"{d.travel} <= 1e-7"]  # spaces are allowed
    assert main([*args, "--starts", "1"]) == 1
    err = capsys.readouterr().err
    assert "cannot be met" in err and d.travel in err


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        (["--over", "nope=1:2"], "unknown parameter 'nope'"),
        (["--over", "{damper}=1:2", "--over", "{damper}=3:4"], "given twice"),
        (["--over", "c=1"], "NAME=LOW:HIGH"),
        (["--limit", "x<3"], "OUTPUT<=VALUE"),
        (["--road", "C"], "--road needs --speed"),
        (["--points", "5"], "--pareto"),
        (["--plot", "somewhere"], "--pareto"),
        (["--points", "1", "--pareto", "x"], "--points"),
        (["--starts", "100000"], "--starts"),
        (["--set", "nope=3"], "not a parameter"),
        (["--set", "over=3"], "not a parameter"),
        (["--limit", "x<=1", "--limit", "x<=2"], "given twice"),
    ],
)
def test_usage_errors_exit_2(extra, words, capsys):
    m = halfcar.model(MODELS[0])
    base = ["design", m.name, "--minimize", m.comfort, "--S0", "1e-4"]
    base += [f"--over={d.c_on},{d.c_off}=50:20000" for d in m.dampers]
    extra = [e.format(damper=m.dampers[0].c_on) for e in extra]
    with pytest.raises(SystemExit) as stop:
        main([*base, *extra])
    assert stop.value.code == 2
    assert words in capsys.readouterr().err


def test_the_input_size_is_required(capsys):
    m = halfcar.model(MODELS[0])
    args = ["design", m.name, "--minimize", m.comfort]
    args += [f"--over={d.c_on},{d.c_off}=50:20000" for d in m.dampers]
    with pytest.raises(SystemExit) as stop:
        main(args)
    assert stop.value.code == 2 and "--road CLASS --speed V" in capsys.readouterr().err
