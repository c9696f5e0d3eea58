"""The emitted equations: they compile, they print as written, they say what the model says,
.md and .tex agree."""

from __future__ import annotations

import functools
import os
import re
import shutil
import subprocess
import unicodedata
from pathlib import Path

import pytest
import sympy as sp
from conftest import derived_model

import halfcar
from derive import spectral, step_cache
from derive.latex import Document, document
from derive.models import MODELS
from derive.prose import markdown_prose, spans, tex_prose
from halfcar.cli import main

GENERATED = Path(__file__).resolve().parent.parent / "generated"
ENGINE = shutil.which("pdflatex")
PDFTOTEXT = shutil.which("pdftotext")

# What LaTeX's OT1 text fonts print for an ASCII character typed as plain
# text: these glyphs in a document's extracted text mean markup leaked
# (the sources are ASCII; math never prints them).
MANGLED = {
    "\u2014": "| (or ---)",
    "\u2013": "--",
    "\u02c6": "^",
    "\u02dc": "~",
    "\u00a1": "< (or !`)",
    "\u00bf": "> (or ?`)",
    "\u201d": "\" (or '')",
    "\u201c": "``",
}


@functools.cache
def _document(name: str) -> Document:
    """The document of a model, built once for the tests that read it (and shared with
    the regeneration tests through the session's step cache, as `python -m derive` does)."""
    declaration = next(m for m in MODELS if m.name == name)
    return step_cache.cached("document", declaration, lambda: document(derived_model(declaration)))


def _need_engine() -> None:
    if ENGINE is None:
        if os.environ.get("CI"):
            pytest.fail("CI must have pdflatex (.ci/run installs it)")
        pytest.skip(
            "no pdflatex here: apt-get install texlive-latex-base texlive-latex-recommended latexmk"
        )


def _need_pdftotext() -> None:
    if PDFTOTEXT is None:
        if os.environ.get("CI"):
            pytest.fail("CI must have pdftotext (.ci/run installs poppler-utils)")
        pytest.skip("no pdftotext here: apt-get install poppler-utils")


def _compile(source: Path) -> tuple[subprocess.CompletedProcess, str]:
    """pdflatex on ``source`` in its folder: the run and the log."""
    run = subprocess.run(
        [ENGINE, "-interaction=nonstopmode", "-halt-on-error", source.name],
        cwd=source.parent,
        capture_output=True,
        text=True,
        timeout=300,
    )
    log = source.with_suffix(".log")
    return run, log.read_text(errors="replace") if log.exists() else run.stdout


@pytest.fixture(scope="module")
def compiled(tmp_path_factory: pytest.TempPathFactory):
    """The committed .tex of a model, compiled once per test module: (run, log, pdf)."""
    cache: dict[str, tuple[subprocess.CompletedProcess, str, Path]] = {}

    def build(name: str) -> tuple[subprocess.CompletedProcess, str, Path]:
        _need_engine()
        if name not in cache:
            source = tmp_path_factory.mktemp(name) / f"{name}.tex"
            source.write_text((GENERATED / source.name).read_text())
            run, log = _compile(source)
            cache[name] = (run, log, source.with_suffix(".pdf"))
        return cache[name]

    return build


def _pdf_text(pdf: Path) -> str:
    _need_pdftotext()
    run = subprocess.run(
        [PDFTOTEXT, "-enc", "UTF-8", str(pdf), "-"], capture_output=True, text=True, timeout=60
    )
    assert run.returncode == 0, run.stderr
    return run.stdout


@pytest.mark.parametrize("declaration", MODELS, ids=lambda m: m.name)
def test_every_document_compiles_without_errors_or_overfull_boxes(declaration, compiled) -> None:
    run, log, pdf = compiled(declaration.name)
    assert run.returncode == 0, log[-3000:]
    assert pdf.stat().st_size > 10_000
    assert "Overfull \\hbox" not in log and "Overfull \\vbox" not in log
    assert not re.search(r"^! ", log, re.M)


def _squeezed(text: str) -> str:
    """Text as compared: compatibility forms folded (the "fi" ligature), no white space."""
    return re.sub(r"\s", "", unicodedata.normalize("NFKC", text))


def _math_glyphs(latex: str) -> str:
    """What simple inline math prints, in reading order: ``|H(j\\omega)|^2`` -> ``|H(jω)|2``."""

    def command(match: re.Match) -> str:
        try:
            return unicodedata.lookup(f"GREEK SMALL LETTER {match.group(1)}")
        except KeyError:
            return ""  # \mathrm, \left, ...: layout, nothing printed

    return re.sub(r"[{}^_\s]", "", re.sub(r"\\([A-Za-z]+)", command, latex))


def _printed(prose: str) -> str:
    """The characters a heading written as ``prose`` prints (math by :func:`_math_glyphs`)."""
    return "".join(_math_glyphs(body) if kind == "math" else body for kind, body in spans(prose))


def _mangled(text: str) -> list[str]:
    return [
        f"{line.strip()!r}: {glyph!r} is what LaTeX prints for text {MANGLED[glyph]}"
        for line in text.splitlines()
        for glyph in MANGLED
        if glyph in line
    ]


@pytest.mark.parametrize("declaration", MODELS, ids=lambda m: m.name)
def test_every_heading_prints_as_written(declaration, compiled) -> None:
    """Each heading of the built PDF, as extracted, is the words the templates render from."""
    run, log, pdf = compiled(declaration.name)
    assert run.returncode == 0, log[-3000:]
    lines = {_squeezed(line) for line in _pdf_text(pdf).splitlines()}
    headings = _document(declaration.name).headings()
    assert len(headings) > 5
    missing = [h for h in headings if _squeezed(_printed(h)) not in lines]
    assert not missing, f"headings not printed as written: {missing}"


@pytest.mark.parametrize("declaration", MODELS, ids=lambda m: m.name)
def test_no_text_in_the_pdf_is_mangled_markup(declaration, compiled) -> None:
    run, log, pdf = compiled(declaration.name)
    assert run.returncode == 0, log[-3000:]
    text = _pdf_text(pdf)
    assert "Parameters" in text
    assert not _mangled(text), "\n".join(_mangled(text))


def test_every_ascii_character_in_prose_prints_as_itself(tmp_path: Path) -> None:
    """The prose escaping, for every printable ASCII character, through pdflatex and back."""
    _need_engine()
    _need_pdftotext()
    # $ and ` delimit math and code spans, so they cannot be text there.
    ascii_text = "".join(chr(c) for c in range(33, 127) if chr(c) not in "$`")
    # In pieces short enough for a line, each unbroken.
    pieces = [ascii_text[k : k + 24] for k in range(0, len(ascii_text), 24)]
    paragraphs = [*pieces, *(f"`{piece}`" for piece in pieces), "a--b", "a---b"]
    source = tmp_path / "ascii.tex"
    source.write_text(
        "\\documentclass{article}\\pagestyle{empty}\\begin{document}\n"
        + "\n\n".join(f"\\mbox{{{tex_prose(p)}}}" for p in paragraphs)
        + "\n\\end{document}\n"
    )
    run, log = _compile(source)
    assert run.returncode == 0, log[-3000:]
    # The fonts name the straight quote glyphs of the typewriter face as
    # typographic quotes, and ' in roman is an apostrophe: both as intended.
    quotes = str.maketrans("\u2018\u2019", "`'")
    printed = _squeezed(_pdf_text(source.with_suffix(".pdf"))).translate(quotes)
    assert printed == _squeezed(ascii_text * 2 + "a--ba---b")


def _markdown_parts(markdown: str) -> tuple[list[str], str]:
    """The math of a Markdown document (display, then inline) and the rest, code removed."""
    markdown = re.sub(r"<!--.*?-->", "", markdown, flags=re.S)
    display = re.compile(r"^\$\$\n(.*?)\n\$\$$", re.S | re.M)
    rest = display.sub("", markdown)
    inline = re.compile(r"\$([^$\n]+)\$")
    prose = re.sub(r"`[^`\n]*`", "", inline.sub("", rest))
    return display.findall(markdown) + inline.findall(rest), prose


def _latex_parts(tex: str) -> tuple[list[str], str]:
    """The math of a LaTeX document (display, then inline) and the rest, code removed."""
    tex = re.sub(r"^%.*$", "", tex, flags=re.M)
    display = re.compile(r"\\begin\{equation\*\}(.*?)\\end\{equation\*\}", re.S)
    rest = display.sub("", tex)
    inline = re.compile(r"\$([^$]+)\$")
    code = re.compile(r"\\texttt\{(?:[^{}]|\{[^{}]*\})*\}")
    return display.findall(tex) + inline.findall(rest), code.sub("", inline.sub("", rest))


@pytest.mark.parametrize("declaration", MODELS, ids=lambda m: m.name)
def test_markdown_math_survives_githubs_markdown(declaration) -> None:
    r"""GitHub runs Markdown before math: a backslash before ASCII punctuation is read as an
    escape (``\,`` prints a comma), except ``\\`` ending a line."""
    markdown = (GENERATED / f"{declaration.name}.md").read_text()
    math, _ = _markdown_parts(markdown)
    assert len(math) > 10
    for formula in math:
        escapes = re.findall(r"\\[!-/:-@\[-`{-~]", re.sub(r"\\\\$", "", formula, flags=re.M))
        assert not escapes, f"{escapes} in {formula!r}"
    # A bar splits a table's cells even inside math or code.
    rows = [line for line in markdown.splitlines() if line.startswith("|")]
    columns = len(_document(declaration.name).parameter_columns)
    assert len(rows) == len(declaration.parameters) + 2
    assert all(len(re.findall(r"(?<!\\)\|", row)) == columns + 1 for row in rows), rows


@pytest.mark.parametrize("declaration", MODELS, ids=lambda m: m.name)
def test_both_documents_print_the_headings_they_are_rendered_from(declaration) -> None:
    tex = (GENERATED / f"{declaration.name}.tex").read_text()
    markdown = (GENERATED / f"{declaration.name}.md").read_text()
    headings = _document(declaration.name).headings()
    shown = re.findall(r"^#+ (.*)$", markdown, re.M)
    assert shown == [markdown_prose(h) for h in headings]
    shown = re.findall(r"^\\(?:title|section\*)\{(.*)\}$", tex, re.M)
    assert shown == [tex_prose(h) for h in headings]


@pytest.mark.parametrize("declaration", MODELS, ids=lambda m: m.name)
def test_documents_name_each_symbol_one_way(declaration) -> None:
    r"""An identifier in prose is math (or code), and math writes each declared name as its
    symbol: ``F_{1}``, never ``F1``; ``v_{\mathrm{in}1}``, never ``v_in1``."""
    shown = {q.name: q.symbol for q in (*declaration.parameters, *declaration.states)}
    shown |= {u.name: u.symbol for u in declaration.inputs}
    shown |= {name: sp.latex(sp.Symbol(name)) for name in declaration.definitions}
    raw = [name for name, symbol in shown.items() if name != symbol]
    assert raw
    tex = (GENERATED / f"{declaration.name}.tex").read_text()
    markdown = (GENERATED / f"{declaration.name}.md").read_text()
    for kind, (math, prose) in (("tex", _latex_parts(tex)), ("md", _markdown_parts(markdown))):
        # The escaped forms of "_" in plain text: an identifier left as text.
        assert not re.findall(r".{0,30}(?:_|\\_|char95).{0,30}", prose), kind
        for formula in math:
            for name in raw:
                assert not re.search(rf"(?<![\\\w]){re.escape(name)}(?!\w)", formula), (
                    f"{kind}: {name} written as an identifier in {formula!r}"
                )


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
    doc = _document(declaration.name)
    n = declaration.order
    generic = {
        s: sp.latex(s)
        for s in (*spectral.a_symbols(n), *spectral.b_symbols(n), *spectral.c_symbols(n))
    }
    symbols = {**doc.symbols, **generic}
    # Symbols of the document's own (the weightings' omega_i, Q_i, s) print as SymPy does.
    for section in doc.sections:
        for eq in section.equations:
            # (s itself stays: a one-letter placeholder would rewrite \\sqrt.)
            symbols |= {
                x: sp.latex(x) for x in eq.expr.free_symbols - symbols.keys() if x.name != "s"
            }
    # One parse per distinct text (a third of the equations repeat one, and
    # antlr's parser is the test's cost); each equation is still compared
    # with its own expression, so a text shown for two expressions fails.
    parse = functools.cache(lambda text: _round_trip(text, symbols))
    checked = 0
    for section in doc.sections:
        for eq in section.equations:
            parsed = parse(" ".join(eq.lines))
            assert _equal(parsed, eq.expr), f"{section.title}: {eq.lhs} = {' '.join(eq.lines)}"
            if eq.lhs_expr is not None:  # a defined name too: F_{1}, not F1
                assert _equal(parse(eq.lhs), eq.lhs_expr)
            checked += 1
    assert checked > 10


def _equal(a: sp.Expr, b: sp.Expr) -> bool:
    """Whether two expressions are equal: ``cancel`` decides it for rational
    functions (exactly, and quickly), ``simplify`` for the rest."""
    difference = a - b
    return sp.cancel(difference) == 0 or sp.simplify(difference) == 0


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
    monkeypatch.chdir(tmp_path)  # the default PDF goes to the current folder
    assert main(["equations", "half_car_2dof"]) == 0
    assert capsys.readouterr().out == (GENERATED / "half_car_2dof.md").read_text()
    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(SystemExit, match="apt-get install texlive-latex-base"):
        main(["equations", "half_car_2dof", "--pdf"])
    monkeypatch.undo()
    monkeypatch.chdir(tmp_path)
    _need_engine()
    out = tmp_path / "car.pdf"
    assert main(["equations", "quarter_car_1dof", "--pdf", "--out", str(out)]) == 0
    assert out.read_bytes().startswith(b"%PDF")
