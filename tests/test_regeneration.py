"""`python -m derive`: freshness check, determinism, and failures that change nothing."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TREE = ("derive", "templates", "generated", "csrc")


def run_derive(
    root: Path, *args: str, seed: str = "0", cache: bool = True
) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONHASHSEED=seed)
    if not cache:
        env["HALFCAR_CACHE"] = "off"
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


@pytest.mark.parametrize("seed, cache", [("0", True), ("12345", False)])
def test_committed_tree_is_fresh(seed: str, cache: bool) -> None:
    # Uncached under another hash seed: the derivation and the rendering do not
    # depend on Python's hash randomisation.  Cached: what the step cache gives
    # renders the committed files too.
    result = run_derive(ROOT, "--check", seed=seed, cache=cache)
    assert result.returncode == 0, result.stdout + result.stderr


def test_template_change_makes_tree_stale(tree: Path) -> None:
    template = tree / "templates" / "kernels.h.j2"
    template.write_text(template.read_text().replace("entry points of", "the entry points of"))
    result = run_derive(tree, "--check")
    assert result.returncode == 1
    assert "--- generated/halfcar_kernels.h" in result.stdout
    assert "+/* halfcar_kernels.h: the entry points of" in result.stdout


def test_model_change_makes_tree_stale(tree: Path) -> None:
    # The quarter car: no other model takes its declaration, so one cheap model
    # is derived anew.
    model = tree / "derive" / "models" / "quarter_car_1dof.py"
    text = model.read_text()
    model.write_text(text.replace('"m/s", "input velocity"', '"m/s", "road input velocity"'))
    assert model.read_text() != text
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


# Builds: the committed tree's objects come from the session's cache.
@pytest.mark.usefixtures("warm_objects")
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


# Builds: the committed tree's objects come from the session's cache.
@pytest.mark.usefixtures("warm_objects")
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


# Builds: the committed tree's objects come from the session's cache.
@pytest.mark.usefixtures("warm_objects")
def test_a_change_only_to_comments_compiles_only_the_manifest(
    tree: Path, derive_caches: Path, tmp_path_factory, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Objects are filed by their preprocessed source (comments left out) and
    # command (csrc/build_extension.py): a new extension from the same objects,
    # but for manifest.c, which carries the hash of every generated file.
    change_header_template(tree)
    assert run_derive(tree).returncode == 0
    derive_caches = private_cache(derive_caches, tmp_path_factory.mktemp("cache"), monkeypatch)
    assert any((derive_caches / "objects").iterdir())
    template = tree / "templates" / "kernels.h.j2"
    template.write_text(template.read_text().replace("Do not edit.", "Do not edit it."))
    result = run_derive(tree)
    assert result.returncode == 0, result.stderr
    assert re.search(
        r"rebuilt  halfcar/\S+ \(compiled 1 of (\d+) objects, (\d+) from", result.stdout
    ), result.stdout
    assert run_derive(tree, "--check").returncode == 0
    manifest = (tree / "generated" / "manifest.c").read_text()
    assert "halfcar_kernels.h" in manifest


@pytest.fixture
def built_tree(tmp_path: Path) -> Path:
    """A copy with the runtime package and its built extension, importable from there."""
    for name in (*TREE, "halfcar"):
        shutil.copytree(ROOT / name, tmp_path / name, ignore=shutil.ignore_patterns("__pycache__"))
    assert list((tmp_path / "halfcar").glob("_kernels*.so")), "no built extension to copy"
    return tmp_path


def import_halfcar(root: Path) -> subprocess.CompletedProcess:
    code = (
        "import halfcar; print(halfcar.mean_square('half_car_2dof', 'heave', "
        "'heave_velocity', c_on1=980, c_off1=980, c_on2=980, c_off2=980))"
    )
    return subprocess.run(
        [sys.executable, "-c", code], cwd=root, capture_output=True, text=True, timeout=120
    )


def extension_bytes(root: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in (root / "halfcar").glob("_kernels*.so")}


def change_header_template(root: Path) -> None:
    template = root / "templates" / "kernels.h.j2"
    text = template.read_text()
    template.write_text(text.replace("entry points of", "the entry points of"))
    assert template.read_text() != text


def test_broken_model_leaves_the_built_extension_alone(built_tree: Path) -> None:
    model = built_tree / "derive" / "models" / "half_car_2dof.py"
    model.write_text(
        model.read_text().replace('"m_s*dot(x1) = -F1 - F2"', '"m_s*dot(x1) = -F1" + "*x3"')
    )
    before, extension = snapshot(built_tree / "generated"), extension_bytes(built_tree)
    result = run_derive(built_tree)
    assert result.returncode == 1 and "half_car_2dof" in result.stderr
    assert snapshot(built_tree / "generated") == before
    assert extension_bytes(built_tree) == extension
    assert import_halfcar(built_tree).returncode == 0


# Builds: the committed tree's objects come from the session's cache.
@pytest.mark.usefixtures("warm_objects")
def test_generated_newer_than_the_extension_stops_the_import(built_tree: Path) -> None:
    change_header_template(built_tree)
    assert run_derive(built_tree, "--no-build").returncode == 0
    result = import_halfcar(built_tree)
    assert result.returncode != 0
    assert "run `python -m derive`" in result.stderr
    assert run_derive(built_tree).returncode == 0  # rebuilding mends it
    assert import_halfcar(built_tree).returncode == 0


def private_cache(derive_caches: Path, folder: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A copy of the session's caches that only this test uses (``HALFCAR_CACHE``
    for its subprocesses): the session's is shared with other pytest-xdist
    workers, which may add, prune or mend entries while the test looks."""
    shutil.copytree(derive_caches, folder, ignore=shutil.ignore_patterns(".*"), dirs_exist_ok=True)
    monkeypatch.setenv("HALFCAR_CACHE", str(folder))
    return folder


# Builds: the committed tree's objects come from the session's cache.
@pytest.mark.usefixtures("warm_objects")
def test_a_cached_build_is_checked_and_a_damaged_one_rebuilt(
    built_tree: Path, derive_caches: Path, tmp_path_factory, monkeypatch: pytest.MonkeyPatch
) -> None:
    change_header_template(built_tree)  # as other tests do: built once a session
    assert run_derive(built_tree).returncode == 0
    derive_caches = private_cache(derive_caches, tmp_path_factory.mktemp("cache"), monkeypatch)
    extension = extension_bytes(built_tree)
    for path in extension_bytes(built_tree):
        (built_tree / "halfcar" / path).unlink()
    again = run_derive(built_tree)  # the same inputs: the same build, not compiled again
    assert again.returncode == 0 and "from the build cache" in again.stdout
    assert extension_bytes(built_tree) == extension
    assert import_halfcar(built_tree).returncode == 0
    for entry in (derive_caches / "build").glob("*.halfcar-build"):
        entry.write_bytes(b"not a shared object")
    for path in extension_bytes(built_tree):
        (built_tree / "halfcar" / path).unlink()
    mended = run_derive(built_tree)
    assert mended.returncode == 0 and "from the build cache" not in mended.stdout
    assert import_halfcar(built_tree).returncode == 0


def test_a_step_is_computed_once_and_anew_when_its_model_code_or_entry_changes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from derive import step_cache
    from derive.models import MODELS

    monkeypatch.setenv("HALFCAR_CACHE", str(tmp_path))
    calls = []

    def compute(value: object) -> object:
        calls.append(value)
        return {"result": value}

    first, second = MODELS[0], MODELS[1]
    assert step_cache.cached("step", first, lambda: compute(1)) == {"result": 1}
    assert step_cache.cached("step", first, lambda: compute(2)) == {"result": 1}
    assert step_cache.cached("other step", first, lambda: compute(3)) == {"result": 3}
    assert step_cache.cached("step", second, lambda: compute(4)) == {"result": 4}
    assert calls == [1, 3, 4]
    for entry in (tmp_path / "derive").glob("*.halfcar-step"):
        entry.write_bytes(b"damaged")
    assert step_cache.cached("step", first, lambda: compute(5)) == {"result": 5}
    # Another derive/ code: another key.
    monkeypatch.setattr(step_cache, "_code_fingerprint", lambda: "edited derive/")
    assert step_cache.cached("step", first, lambda: compute(6)) == {"result": 6}
    monkeypatch.setenv("HALFCAR_CACHE", "off")
    assert step_cache.cached("step", first, lambda: compute(7)) == {"result": 7}
    assert calls == [1, 3, 4, 5, 6, 7]


# Simulates `kill -9` before the k-th rename of a regeneration: everything a
# regeneration writes goes through a temporary file and os.replace, so the
# moments between renames are the only ones where the tree changes.
KILL_BEFORE_RENAME = """
import os, sys
import derive.regenerate as regenerate
limit, done, real = int(sys.argv[1]), [0], os.replace
def replace(source, target):
    if done[0] == limit:
        os._exit(137)
    done[0] += 1
    real(source, target)
os.replace = replace
sys.exit(regenerate.regenerate())
"""


# Builds: the committed tree's objects come from the session's cache.
@pytest.mark.usefixtures("warm_objects")
def test_a_regeneration_killed_at_any_rename_leaves_a_consistent_tree(
    built_tree: Path, tmp_path_factory: pytest.TempPathFactory
) -> None:
    old = snapshot(built_tree / "generated")
    change_header_template(built_tree)
    reference = tmp_path_factory.mktemp("completed")
    shutil.copytree(built_tree, reference, dirs_exist_ok=True)
    assert run_derive(reference).returncode == 0
    new = snapshot(reference / "generated")
    changed = [name for name in new if new[name] != old.get(name)]
    renames = len(changed) + 1  # and the extension
    pristine = tmp_path_factory.mktemp("pristine")
    shutil.copytree(built_tree, pristine, dirs_exist_ok=True)
    for limit in range(renames):
        shutil.rmtree(built_tree)
        shutil.copytree(pristine, built_tree)
        killed = subprocess.run(
            [sys.executable, "-c", KILL_BEFORE_RENAME, str(limit)],
            cwd=built_tree,
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert killed.returncode == 137, killed.stderr
        now = snapshot(built_tree / "generated")
        for name, data in now.items():
            if name.startswith("."):
                continue  # a staged temporary, never read; the next run removes it
            assert data in (old.get(name), new.get(name)), name
        # The manifest goes last, so an interrupted tree is stale, and says so.
        assert run_derive(built_tree, "--check").returncode == 1
        imported = import_halfcar(built_tree)
        assert imported.returncode == 0 or "run `python -m derive`" in imported.stderr
        assert run_derive(built_tree).returncode == 0
        assert run_derive(built_tree, "--check").returncode == 0
        assert snapshot(built_tree / "generated") == new
        assert import_halfcar(built_tree).returncode == 0
