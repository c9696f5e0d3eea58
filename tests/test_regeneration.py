"""`python -m derive`: freshness check, determinism, and failures that change nothing."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TREE = ("derive", "templates", "generated", "csrc")


def run_derive(root: Path, *args: str, seed: str = "0") -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONHASHSEED=seed)
    return subprocess.run(
        [sys.executable, "-m", "derive", *args],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """A copy of the pipeline's folders, to edit without touching the checkout."""
    for name in TREE:
        shutil.copytree(ROOT / name, tmp_path / name, ignore=shutil.ignore_patterns("__pycache__"))
    (tmp_path / "halfcar").mkdir()
    return tmp_path


def snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


@pytest.mark.parametrize("seed", ["0", "12345"])
def test_committed_tree_is_fresh(seed: str) -> None:
    # Two hash seeds: the rendering must not depend on Python's hash randomisation.
    result = run_derive(ROOT, "--check", seed=seed)
    assert result.returncode == 0, result.stdout + result.stderr


def test_template_change_makes_tree_stale(tree: Path) -> None:
    template = tree / "templates" / "kernels.h.j2"
    template.write_text(template.read_text().replace("entry points of", "the entry points of"))
    result = run_derive(tree, "--check")
    assert result.returncode == 1
    assert "--- generated/halfcar_kernels.h" in result.stdout
    assert "+/* halfcar_kernels.h: the entry points of" in result.stdout


def test_model_change_makes_tree_stale(tree: Path) -> None:
    model = tree / "derive" / "models" / "half_car_2dof.py"
    model.write_text(model.read_text().replace('"pitch moment of inertia"', '"pitch inertia"'))
    result = run_derive(tree, "--check")
    assert result.returncode == 1
    assert "--- generated/manifest.json" in result.stdout
    assert '"definition_hash"' in result.stdout


def test_broken_model_leaves_everything_as_it_was(tree: Path) -> None:
    model = tree / "derive" / "models" / "half_car_2dof.py"
    model.write_text(
        model.read_text().replace('"m_s*dot(x1) = -F1 - F2"', '"m_s*dot(x1) = -F1*x1"')
    )
    before = snapshot(tree / "generated")
    result = run_derive(tree)
    assert result.returncode == 1
    assert "half_car_2dof" in result.stderr and "equation 1" in result.stderr
    assert "not linear" in result.stderr
    assert snapshot(tree / "generated") == before
    assert not any((tree / "halfcar").iterdir())


def test_template_that_does_not_compile_leaves_everything_as_it_was(tree: Path) -> None:
    template = tree / "templates" / "model_kernel.c.j2"
    text = template.read_text()
    broken = text.replace("const double scale = ", "const double scale = = ", 1)
    assert broken != text
    template.write_text(broken)
    before = snapshot(tree / "generated")
    result = run_derive(tree)
    assert result.returncode == 1, result.stdout
    assert "nothing was changed" in result.stderr
    assert snapshot(tree / "generated") == before
    assert not any((tree / "halfcar").iterdir())


def test_regeneration_writes_only_what_changed_and_builds(tree: Path) -> None:
    template = tree / "templates" / "kernels.h.j2"
    template.write_text(template.read_text().replace("entry points of", "the entry points of"))
    before = snapshot(tree / "generated")
    result = run_derive(tree)
    assert result.returncode == 0, result.stderr
    after = snapshot(tree / "generated")
    changed = sorted(name for name in after if after[name] != before[name])
    # The header changed, and so does the manifest that lists its hash.
    assert changed == ["halfcar_kernels.h", "manifest.c", "manifest.json"]
    assert "changed  generated/halfcar_kernels.h" in result.stdout
    assert [p.name for p in (tree / "halfcar").iterdir()][0].startswith("_kernels")
    assert run_derive(tree, "--check").returncode == 0
