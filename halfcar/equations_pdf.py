"""The PDF of a model's equations, sealed so that ``--overwrite`` knows its own files.

``halfcar equations MODEL --pdf`` compiles the document compiled into the
extension with the machine's LaTeX.  The PDF's information dictionary gets
an entry ``/HalfcarWriter (halfcar equations sha256:<hex>)``: the SHA-256 of
the whole file as written, taken with the hex digits zeroed.  The entry has
a fixed width, so sealing changes no byte offset, and a file that was edited
after it was written in any way (an annotation saved incrementally, a
re-save by a viewer) no longer matches its seal and is not replaced.
"""

from __future__ import annotations

import hashlib
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

from halfcar.catalogue import Model

TEX_PACKAGES = "texlive-latex-base texlive-latex-recommended latexmk"
WRITER = "halfcar equations"
_UNSEALED = b"0" * 64
_SEAL = re.compile(rb"/HalfcarWriter \(halfcar equations sha256:([0-9a-f]{64})\)")


class PdfError(Exception):
    """The PDF could not be built; the message says why."""


def _marked_latex(m: Model) -> str:
    """The model's document with an unsealed mark in the PDF's information dictionary."""
    mark = f"/HalfcarWriter (halfcar equations sha256:{_UNSEALED.decode()})"
    return f"\\ifdefined\\pdfinfo\\pdfinfo{{{mark}}}\\fi\n{m.latex()}"


def _seal(data: bytes) -> bytes:
    """``data`` with its mark's digest filled in."""
    marks = list(_SEAL.finditer(data))
    if len(marks) != 1 or marks[0].group(1) != _UNSEALED:
        raise PdfError("the LaTeX engine did not write the PDF's information entry")
    start, end = marks[0].span(1)
    digest = hashlib.sha256(data).hexdigest().encode()
    return data[:start] + digest + data[end:]


MAX_BYTES = 64 << 20
"""A file larger than this is not one of ours (they are a few hundred kB): never read whole."""


def is_sealed(path: Path) -> bool:
    """True if ``path`` is a PDF ``halfcar equations`` wrote, unchanged since."""
    if path.stat().st_size > MAX_BYTES:
        return False
    data = path.read_bytes()
    marks = list(_SEAL.finditer(data))
    if not data.startswith(b"%PDF-") or len(marks) != 1:
        return False
    start, end = marks[0].span(1)
    unsealed = data[:start] + _UNSEALED + data[end:]
    return hashlib.sha256(unsealed).hexdigest().encode() == marks[0].group(1)


def build(m: Model) -> bytes:
    """The sealed PDF of ``m``'s equations, built with latexmk or pdflatex.

    Raises
    ------
    PdfError
        If no LaTeX engine is installed (naming the Debian packages) or it failed
        (with the end of its log).
    """
    engine = shutil.which("latexmk") or shutil.which("pdflatex")
    if engine is None:
        raise PdfError(f"--pdf needs a LaTeX engine: apt-get install {TEX_PACKAGES}")
    with tempfile.TemporaryDirectory(prefix="halfcar-tex-") as folder:
        source = Path(folder) / f"{m.name}.tex"
        source.write_text(_marked_latex(m))
        flags = ["-interaction=nonstopmode", "-halt-on-error", source.name]
        command = [engine, "-pdf", *flags] if engine.endswith("latexmk") else [engine, *flags]
        run = subprocess.run(command, cwd=folder, capture_output=True, text=True)
        pdf = source.with_suffix(".pdf")
        if run.returncode != 0 or not pdf.exists():
            log = source.with_suffix(".log")
            tail = log.read_text(errors="replace")[-2000:] if log.exists() else run.stdout
            raise PdfError(f"{Path(engine).name} failed:\n{tail}")
        return _seal(pdf.read_bytes())
