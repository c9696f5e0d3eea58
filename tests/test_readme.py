"""Every Python block of the README and docs/ runs as written, with only the extras its
section names.

A newcomer copies a block after the install command its section gives.  Each
block runs here in a fresh interpreter that sees only the packages of
``halfcar-rms`` plus the extras named (as ``pip install '.[extra]'``) in the
text of its section before it: a folder of links to exactly those
distributions, and Python started without its site-packages.  A block that
needs a package its section does not name fails, as it would for the reader.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest
from packaging.markers import default_environment
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
# The documents whose Python blocks a reader runs: the front page and the docs it links.
DOCUMENTS = (README, *sorted((ROOT / "docs").glob("*.md")))
BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)
# A block's printed output, where the README shows it: "prints", then a text block.
PRINTS = re.compile(r"\s*prints\s*\n\s*```text\n(.*?)^```", re.S | re.M)
HEADING = re.compile(r"^#+ .*$", re.M)
EXTRA = re.compile(r"pip install '\.\[([a-z_,]+)\]'")
DISTRIBUTION = "halfcar-rms"


def readme_blocks() -> list[tuple[str, str, tuple[str, ...], str | None]]:
    """(where, code, extras named in its section before it, the output the document shows
    for it or None) of each Python block of :data:`DOCUMENTS`."""
    found = []
    for document in DOCUMENTS:
        found += _blocks(document)
    return found


def _blocks(document: Path) -> list[tuple[str, str, tuple[str, ...], str | None]]:
    text = document.read_text()
    found = []
    for match in BLOCK.finditer(text):
        headings = [h.end() for h in HEADING.finditer(text, 0, match.start())]
        section = text[headings[-1] if headings else 0 : match.start()]
        extras = sorted({e for group in EXTRA.findall(section) for e in group.split(",")})
        shown = PRINTS.match(text, match.end())
        found.append(
            (
                f"{document.relative_to(ROOT)} line {text.count(chr(10), 0, match.start()) + 1}",
                match.group(1),
                tuple(extras),
                shown.group(1) if shown else None,
            )
        )
    return found


def _requirements_of(name: str, extras: set[str]) -> list[Requirement]:
    """The installed ``name``'s requirements that apply with ``extras``."""
    wanted = []
    for line in metadata.requires(name) or []:
        requirement = Requirement(line)
        marker = requirement.marker
        if marker is None or any(
            marker.evaluate(dict(default_environment(), extra=extra)) for extra in extras or {""}
        ):
            wanted.append(requirement)
    return wanted


def distributions(
    extras: tuple[str, ...], also: tuple[str, ...] = ()
) -> dict[str, metadata.Distribution]:
    """``halfcar-rms`` with ``extras`` (and the distributions ``also``) and
    everything they need, as installed here."""
    found: dict[str, metadata.Distribution] = {}
    pending = [(DISTRIBUTION, set(extras))] + [(name, set()) for name in also]
    seen: set[tuple[str, frozenset]] = set()
    while pending:
        name, wanted = pending.pop()
        key = (canonicalize_name(name), frozenset(wanted))
        if key in seen:
            continue
        seen.add(key)
        try:
            found[key[0]] = metadata.distribution(name)
        except metadata.PackageNotFoundError:
            continue  # an optional dependency that is not installed
        for requirement in _requirements_of(name, wanted):
            pending.append((requirement.name, set(requirement.extras)))
    return found


def environment(folder: Path, extras: tuple[str, ...], also: tuple[str, ...] = ()) -> Path:
    """A folder of links to the files of exactly these distributions."""
    folder.mkdir()
    for dist in distributions(extras, also).values():
        for file in dist.files or []:
            top = file.parts[0]
            if top == ".." or (folder / top).exists() or top.endswith(".pth"):
                continue
            source = Path(dist.locate_file(top))
            if source.exists():
                (folder / top).symlink_to(source)
    return folder


def run_isolated(code: str, site: Path, cwd: Path) -> subprocess.CompletedProcess:
    """``code`` in a Python that sees the standard library, ``site`` and this checkout."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    env.update(PYTHONPATH=os.pathsep.join([str(site), str(ROOT)]), MPLBACKEND="Agg")
    return subprocess.run(
        [sys.executable, "-S", "-c", code],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )


BLOCKS = readme_blocks()


def test_the_readme_has_its_examples_and_names_real_extras() -> None:
    assert len(BLOCKS) >= 3
    assert any(shown for *_, shown in BLOCKS)
    declared = {
        canonicalize_name(e) for e in metadata.metadata(DISTRIBUTION).get_all("Provides-Extra")
    }
    for line, _, extras, _ in BLOCKS:
        assert {canonicalize_name(e) for e in extras} <= declared, (line, extras)


def test_the_isolated_interpreter_hides_what_the_extras_do_not_bring(tmp_path: Path) -> None:
    # The check behind the blocks' test must be able to fail.
    site = environment(tmp_path / "site", ())
    hidden = run_isolated("import xarray", site, tmp_path)
    assert hidden.returncode != 0 and "No module named 'xarray'" in hidden.stderr
    base = run_isolated("import halfcar; print(halfcar.models())", site, tmp_path)
    assert base.returncode == 0, base.stderr
    hint = run_isolated("import halfcar; halfcar.sweep", site, tmp_path)
    assert "pip install" in hint.stderr and "'xarray>=" in hint.stderr
    # The install hints name packages the index has, read from the metadata.
    paper = run_isolated(
        "import sys; from halfcar.cli import main; sys.exit(main(['paper', '--out', 'p']))",
        site,
        tmp_path,
    )
    assert paper.returncode != 0 and "Traceback" not in paper.stderr
    assert "pip install 'matplotlib>=" in paper.stderr and "'.[paper]'" in paper.stderr
    # xarray without dask or tqdm: the lazy and the long sweeps say what to install.
    partial = environment(tmp_path / "xarray-only", (), also=("xarray",))
    for call in ("chunks=2", "progress=True"):
        code = (
            f"import halfcar; halfcar.sweep('quarter_car_1dof', c_on=[1.0, 2.0], c_off=1.0, {call})"
        )
        hint = run_isolated(code, partial, tmp_path)
        assert "Traceback" in hint.stderr and "'dask[array]>=" in hint.stderr, hint.stderr


@pytest.mark.parametrize("where, code, extras, shown", BLOCKS, ids=[w for w, *_ in BLOCKS])
def test_readme_block_runs_as_written(
    where: str, code: str, extras: tuple[str, ...], shown: str | None, tmp_path: Path
) -> None:
    site = environment(tmp_path / "site", extras)
    result = run_isolated(code, site, tmp_path)
    assert result.returncode == 0, (
        f"{where} (extras: {', '.join(extras) or 'none'}):\n{result.stderr}"
    )
    if shown is not None:  # what the document says it prints, it prints
        assert result.stdout == shown, where
