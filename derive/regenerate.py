"""Regenerate ``generated/`` and the compiled extension, or check they are fresh.

The order of work makes a failure harmless: derive every model, render every
file in memory, compile the extension from the new files in a scratch folder,
and only then replace files in ``generated/`` (each through a temporary file
and an atomic rename, the manifest last) and the extension in ``halfcar/``.
A model error, a template error or a compile error leaves ``generated/`` and
the built extension exactly as they were.
"""

from __future__ import annotations

import ctypes
import difflib
import importlib.machinery
import importlib.util
import os
import shutil
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from derive import build_cache
from derive.derivation import derive_model
from derive.models import MODELS
from derive.render import render_all
from derive.step_cache import cached

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"
PACKAGE = ROOT / "halfcar"
CSRC = ROOT / "csrc"
# The manifest is written last: a regeneration cut short leaves the old
# manifest, which no longer matches the sources it lists, so the freshness
# check and the import-time check both see the tree as stale.
_LAST = "manifest.json"


@dataclass
class Plan:
    """What a regeneration would change in ``generated/``."""

    files: dict[str, str]
    changed: list[str] = field(default_factory=list)
    added: list[str] = field(default_factory=list)
    removed: list[str] = field(default_factory=list)

    @property
    def stale(self) -> bool:
        """True where ``generated/`` differs from what the models give."""
        return bool(self.changed or self.added or self.removed)


def render_tree() -> dict[str, str]:
    """Derive every model and render every generated file, in memory."""
    return render_all([cached("derivation", m, lambda m=m: derive_model(m)) for m in MODELS])


def plan(files: dict[str, str], generated: Path = GENERATED) -> Plan:
    """Compare rendered ``files`` with the contents of ``generated``."""
    result = Plan(files=files)
    present = {p.name for p in generated.iterdir() if p.is_file()} if generated.is_dir() else set()
    for name, text in files.items():
        path = generated / name
        if name not in present:
            result.added.append(name)
        elif path.read_bytes() != text.encode():
            result.changed.append(name)
    result.removed = sorted(present - set(files))
    return result


def unified_diff(p: Plan, generated: Path = GENERATED) -> str:
    """The diff from ``generated/`` to what the models give."""
    chunks = []
    for name in sorted(p.changed + p.added + p.removed):
        path = generated / name
        old = path.read_text().splitlines(keepends=True) if path.exists() else []
        new = p.files.get(name, "").splitlines(keepends=True)
        chunks.extend(difflib.unified_diff(old, new, f"generated/{name}", f"rendered/{name}"))
    return "".join(chunks)


def _extension_name() -> str:
    """File name of the in-place extension: the one ``pip install -e .`` gives it.

    cffi's modules use the stable ABI on CPython, so setuptools names them
    ``*.abi3.so``; any other variant left in ``halfcar/`` would shadow it.
    """
    suffixes = importlib.machinery.EXTENSION_SUFFIXES
    suffix = ".abi3.so" if ".abi3.so" in suffixes else suffixes[0]
    return f"_kernels{suffix}"


def _shadowing_extensions() -> list[Path]:
    """Built extensions in ``halfcar/`` under another name than ours."""
    names = {f"_kernels{suffix}" for suffix in importlib.machinery.EXTENSION_SUFFIXES}
    return [PACKAGE / n for n in sorted(names - {_extension_name()}) if (PACKAGE / n).exists()]


def compile_extension(files: dict[str, str], scratch: Path) -> tuple[Path, str]:
    """Compile ``halfcar._kernels`` from rendered ``files``: the built module, and
    where it came from, in words: :mod:`derive.build_cache` (a build of the very
    same inputs), or the compiler, with how many objects it compiled and how
    many it took from the object cache.  Either way it is loaded and checked here.
    """
    build_key = build_cache.key(files, sorted(p for p in CSRC.iterdir() if p.is_file()))
    built = build_cache.fetch(build_key, scratch)
    if built is not None:
        try:
            if compiled_manifest(built) == files["manifest.json"]:
                return built, "the same build, from the build cache"
        except OSError:  # a damaged cache entry: build anew
            pass
    sources = scratch / "generated"
    sources.mkdir()
    for name, text in files.items():
        (sources / name).write_text(text)
    spec = importlib.util.spec_from_file_location("_halfcar_build", CSRC / "build_extension.py")
    build = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build)
    try:
        ffi = build.make_ffibuilder(sources)
        built, tally = build.build(ffi, scratch / "build", build_cache.objects())
    finally:
        build_cache.prune_objects(build.OBJECT_SUFFIX)
    # Load it before anything is replaced: an unresolved symbol fails here.
    if compiled_manifest(built) != files["manifest.json"]:
        raise RuntimeError(f"the extension built in {scratch} carries another manifest")
    build_cache.store(build_key, built)
    total = tally["compiled"] + tally["cached"]
    return (
        built,
        f"compiled {tally['compiled']} of {total} objects, {tally['cached']} from the object cache",
    )


def compiled_manifest(path: Path) -> str:
    """The manifest compiled into the extension at ``path``, read through ctypes
    (all symbols resolved at load, and no stale ``halfcar`` ever imported)."""
    library = ctypes.CDLL(str(path))
    library.halfcar_manifest_json.restype = ctypes.c_char_p
    return library.halfcar_manifest_json().decode()


def _stage(path: Path, data: bytes) -> Path:
    """Write ``data`` to a temporary file beside ``path``, flushed to disk."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    with os.fdopen(fd, "wb") as handle:
        handle.write(data)
        handle.flush()
        os.fsync(handle.fileno())
    return Path(tmp)


def apply(p: Plan, built: Path | None, generated: Path = GENERATED) -> None:
    """Write the plan's files into ``generated`` and install the built extension.

    Every new file is first staged beside its target; only when all are
    staged are they renamed into place (atomic per file, the manifest last).
    """
    generated.mkdir(exist_ok=True)
    names = sorted(p.changed + p.added, key=lambda n: (n == _LAST, n))
    targets = [generated / name for name in names]
    payloads = [p.files[name].encode() for name in names]
    if built is not None:
        targets.insert(0, PACKAGE / _extension_name())
        payloads.insert(0, built.read_bytes())
    staged: list[Path] = []
    try:
        for target, data in zip(targets, payloads, strict=True):
            staged.append(_stage(target, data))
    except BaseException:
        for tmp in staged:
            tmp.unlink(missing_ok=True)
        raise
    for tmp, target in zip(staged, targets, strict=True):
        os.replace(tmp, target)
    for name in p.removed:
        (generated / name).unlink()
    if built is not None:
        for stale in _shadowing_extensions():
            stale.unlink()


def extension_matches(manifest: str) -> bool:
    """True where the in-place extension in ``halfcar/`` was built from ``manifest``."""
    path = PACKAGE / _extension_name()
    try:
        return path.exists() and compiled_manifest(path) == manifest
    except OSError:  # not loadable: rebuild it
        return False


def regenerate(build: bool = True, out=sys.stdout) -> int:
    """Re-derive, re-render, rebuild and report; the exit status of ``python -m derive``."""
    files = render_tree()
    p = plan(files)
    built, origin = None, ""
    if build and (p.stale or not extension_matches(files["manifest.json"])):
        with tempfile.TemporaryDirectory(prefix="halfcar-build-") as scratch:
            built_in_scratch, origin = compile_extension(files, Path(scratch))
            kept = Path(tempfile.mkdtemp(prefix="halfcar-ext-")) / built_in_scratch.name
            shutil.copy2(built_in_scratch, kept)
            built = kept
    apply(p, built)
    for label, names in (("changed", p.changed), ("added", p.added), ("removed", p.removed)):
        for name in names:
            print(f"{label:8s} generated/{name}", file=out)
    if not p.stale:
        print("generated/ is up to date", file=out)
    if built is not None:
        print(f"rebuilt  halfcar/{_extension_name()} ({origin})", file=out)
        shutil.rmtree(built.parent, ignore_errors=True)
    return 0


def check(out=sys.stdout) -> int:
    """Exit status of ``python -m derive --check``: 1 with a diff where stale."""
    p = plan(render_tree())
    if p.stale:
        print(unified_diff(p), file=out, end="")
        print("generated/ is stale: run `python -m derive`", file=out)
        return 1
    print("generated/ is fresh", file=out)
    return 0
