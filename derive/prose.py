"""Prose for the equations documents, rendered for LaTeX and for GitHub Markdown.

Headings and paragraphs are written once, as plain text with two kinds of
span: dollar-delimited ``$...$`` is LaTeX math, kept as it is in both outputs,
and backquoted text is code (a file or parameter name), shown in a typewriter
face.  Everything else is plain text, escaped for each output so that no ASCII
character is read as markup or printed as another glyph: in LaTeX's default
(OT1) text fonts a bar prints an em dash, ``<`` and ``>`` print inverted
exclamation and question marks, ``^`` and ``~`` print accents, a double quote
prints a closing quote and ``--`` an en dash.
"""

from __future__ import annotations

import re

# A span of math or of code, or plain text between them.
_SPANS = re.compile(r"(\$[^$]*\$|`[^`]*`)")

# Plain-text characters that LaTeX would read as markup or print as another
# glyph.  The typewriter face (cmtt) carries every printable ASCII character
# at its own code, so ``\char`` there prints (and extracts as) the character.
_TEX_TEXT = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"{\ttfamily\char95}",
    "{": r"\{",
    "}": r"\}",
    "|": r"\textbar{}",
    "<": r"\textless{}",
    ">": r"\textgreater{}",
    "~": r"{\ttfamily\char126}",
    "^": r"{\ttfamily\char94}",
    '"': r"{\ttfamily\char34}",
    "`": r"{\ttfamily\char96}",
}

# Characters that start Markdown markup (CommonMark/GFM) in running text.
_MARKDOWN_TEXT = set("\\`*_[]<>|~#&")


def spans(text: str) -> list[tuple[str, str]]:
    """``text`` as ``(kind, body)`` pairs, kind ``"text"``, ``"math"`` or ``"code"``.

    Raises
    ------
    ValueError
        Where a ``$`` or a backtick is left unpaired.
    """
    out = []
    for piece in _SPANS.split(text):
        if not piece:
            continue
        if piece[0] == "$" and len(piece) > 1 and piece[-1] == "$":
            out.append(("math", piece[1:-1]))
        elif piece[0] == "`" and len(piece) > 1 and piece[-1] == "`":
            out.append(("code", piece[1:-1]))
        elif "$" in piece or "`" in piece:
            raise ValueError(f"unpaired $ or ` in {text!r}")
        else:
            out.append(("text", piece))
    return out


def tex_escape(text: str) -> str:
    """Plain text (no math) that prints as itself in LaTeX's text fonts."""
    escaped = "".join(_TEX_TEXT.get(ch, ch) for ch in text)
    # "--" and "---" are dash ligatures.
    return re.sub(r"-(?=-)", "-{}", escaped)


def tex_code(text: str) -> str:
    """``text`` in the typewriter face, every non-alphanumeric character by its code."""
    body = "".join(ch if ch.isalnum() or ch in " ./:,()" else f"{{\\char{ord(ch)}}}" for ch in text)
    return "\\texttt{" + body + "}"


def tex_prose(text: str) -> str:
    """Prose for LaTeX: math kept, code in the typewriter face, the rest escaped."""
    rendered = {"math": lambda body: f"${body}$", "code": tex_code, "text": tex_escape}
    return "".join(rendered[kind](body) for kind, body in spans(text))


def markdown_escape(text: str) -> str:
    """Plain text that GitHub's Markdown prints as itself."""
    return "".join("\\" + ch if ch in _MARKDOWN_TEXT else ch for ch in text)


def markdown_prose(text: str) -> str:
    """Prose for Markdown: math and code spans kept, the rest escaped."""
    rendered = {
        "math": lambda body: f"${body}$",
        "code": lambda body: f"`{body}`",
        "text": markdown_escape,
    }
    return "".join(rendered[kind](body) for kind, body in spans(text))
