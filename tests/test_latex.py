"""The emitted equations: they compile, they say what the model says, .md and .tex agree."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
import sympy as sp

import halfcar
from derive import spectral
from derive.derivation import derive_model
from derive.latex import document
from derive.models import MODELS
from halfcar.cli import main

GENERATED = Path(__file__).resolve().parent.parent / "generated"
ENGINE = shutil.which("pdflatex")


def _need_engine() -> None:
    if ENGINE is None:
        if os.environ.get("CI"):
            pytest.fail("CI must have pdflatex (.ci/run installs it)")
        pytest.skip(
            "no pdflatex here: apt-get install texlive-latex-base texlive-latex-recommended latexmk"
        )


@pytest.mark.parametrize("declaration", MODELS, ids=lambda m: m.name)
def test_every_document_compiles_without_errors_or_overfull_boxes(declaration, tmp_path) -> None:
    _need_engine()
    source = tmp_path / f"{declaration.name}.tex"
    source.write_text((GENERATED / source.name).read_text())
    run = subprocess.run(
        [ENGINE, "-interaction=nonstopmode", "-halt-on-error", source.name],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    log = source.with_suffix(".log").read_text(errors="replace")
    assert run.returncode == 0, log[-3000:]
    assert source.with_suffix(".pdf").stat().st_size > 10_000
    assert "Overfull \\hbox" not in log and "Overfull \\vbox" not in log
    assert not re.search(r"^! ", log, re.M)


def _parseable(latex: str, placeholders: dict[str, str]) -> str:
    """The displayed LaTeX, with layout removed and symbols renamed for the parser."""
    text = latex.replace("\\Big(", "\\left(").replace("\\Big)", "\\right)")
    text = text.replace("\\left(", "\\cdot \\left(")
    for shown in sorted(placeholders, key=len, reverse=True):
        text = text.replace(shown, "{" + placeholders[shown] + "}")
    return text


def _round_trip(latex: str, symbols: dict[sp.Symbol, str]) -> sp.Expr:
    from sympy.parsing.latex import parse_latex

    placeholders = {shown: f"p_{{{k}}}" for k, shown in enumerate(symbols.values())}
    back = {sp.Symbol(f"p_{{{k}}}"): symbol for k, symbol in enumerate(symbols)}
    text = _parseable(latex, placeholders)
    # A product sign with nothing to multiply on its left (after "(", "+", ...) goes.
    text = re.sub(r"(^|[({\[+\-=])(\s*)\\cdot\s*", r"\1\2", text)
    return parse_latex(text).xreplace(back | {sp.Symbol("pi"): sp.pi})


@pytest.mark.parametrize("declaration", MODELS, ids=lambda m: m.name)
def test_every_emitted_expression_parses_back_to_its_sympy_expression(declaration) -> None:
    doc = document(derive_model(declaration))
    n = declaration.order
    generic = {
        s: sp.latex(s)
        for s in (*spectral.a_symbols(n), *spectral.b_symbols(n), *spectral.c_symbols(n))
    }
    symbols = {**doc.symbols, **generic}
    checked = 0
    for section in doc.sections:
        for eq in section.equations:
            parsed = _round_trip(" ".join(eq.lines), symbols)
            difference = sp.simplify(parsed - eq.expr)
            assert difference == 0, f"{section.title}: {eq.lhs} = {' '.join(eq.lines)}"
            if eq.lhs_expr is not None and not eq.lhs_expr.is_Symbol:
                assert sp.simplify(_round_trip(eq.lhs, symbols) - eq.lhs_expr) == 0
            checked += 1
    assert checked > 10


def _aligned_bodies(text: str) -> list[str]:
    return re.findall(r"\\begin\{aligned\}\n(.*?)\n\\end\{aligned\}", text, re.S)


@pytest.mark.parametrize("declaration", MODELS, ids=lambda m: m.name)
def test_markdown_and_latex_carry_the_same_equations(declaration) -> None:
    tex = (GENERATED / f"{declaration.name}.tex").read_text()
    markdown = (GENERATED / f"{declaration.name}.md").read_text()
    equations = _aligned_bodies(tex)
    assert len(equations) > 10 and equations == _aligned_bodies(markdown)
    m = halfcar.model(declaration.name)
    assert m.markdown() == markdown and m.latex() == tex
    assert m._repr_markdown_() == markdown


def test_equations_command(
    capsys: pytest.CaptureFixture, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    assert main(["equations", "half_car_2dof"]) == 0
    assert capsys.readouterr().out == (GENERATED / "half_car_2dof.md").read_text()
    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(SystemExit, match="apt-get install texlive-latex-base"):
        main(["equations", "half_car_2dof", "--pdf"])
    monkeypatch.undo()
    _need_engine()
    out = tmp_path / "car.pdf"
    assert main(["equations", "quarter_car_1dof", "--pdf", "--out", str(out)]) == 0
    assert out.read_bytes().startswith(b"%PDF")
