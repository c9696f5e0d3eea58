"""Built extensions kept by what they were built from, so an unchanged build is not redone.

Compiling the kernels is most of a regeneration's time.  The extension is a
function of its inputs: the rendered files, the hand-written C and the build
script, and the toolchain (Python, cffi, compiler).  A build is filed under
the SHA-256 of all of them; a regeneration that would build the same thing
again (a change undone, an interrupted run repeated, the tests' copies of the
tree) takes the file instead.  It is still loaded and its manifest checked
before anything is replaced, exactly as a fresh build is.

The cache is ``$HALFCAR_CACHE/build`` or ``~/.cache/halfcar-rms/build`` (under
``$XDG_CACHE_HOME`` where set); ``HALFCAR_CACHE=off`` turns it off
(:func:`derive.step_cache.folder`).  It holds the :data:`KEEP` most recently
used builds; only files it wrote are ever removed.

Beside it, ``objects`` keeps compiled objects by their preprocessed source
and command (csrc/build_extension.py), so a build that changes one model's
file, or only comments, compiles that file alone; it holds the
:data:`KEEP_OBJECTS` most recently used.
"""

from __future__ import annotations

import hashlib
import os
import platform
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

from derive.step_cache import folder, prune

KEEP = 8
KEEP_OBJECTS = 96  # about five builds' objects
_SUFFIX = ".halfcar-build"


def _compiler() -> str:
    """The C compiler's identity (``cc --version``), as setuptools would call it."""
    command = (os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc").split()
    try:
        run = subprocess.run([*command, "--version"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return " ".join(command)
    return " ".join(command) + "\n" + run.stdout


def key(files: dict[str, str], sources: list[Path]) -> str:
    """SHA-256 of everything the built extension depends on."""
    import cffi

    digest = hashlib.sha256()
    toolchain = [sys.version, platform.platform(), cffi.__version__, _compiler()]
    toolchain += [os.environ.get(v, "") for v in ("CFLAGS", "CPPFLAGS", "LDFLAGS")]
    for part in toolchain:
        digest.update(part.encode() + b"\0")
    for name, text in sorted(files.items()):
        digest.update(name.encode() + b"\0" + text.encode() + b"\0")
    for path in sorted(sources):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def fetch(build_key: str, into: Path) -> Path | None:
    """A copy in ``into`` of the build filed under ``build_key``, or None."""
    where = folder("build")
    if where is None:
        return None
    kept = where / f"{build_key}{_SUFFIX}"
    try:
        copy = into / "cached" / kept.name
        copy.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(kept, copy)
        os.utime(kept)  # recently used: kept longest
    except OSError:
        return None
    return copy


def store(build_key: str, built: Path) -> None:
    """File ``built`` under ``build_key``, atomically; skipped where the cache cannot be written."""
    where = folder("build")
    if where is None:
        return
    try:
        where.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=where, prefix=".", suffix=_SUFFIX + ".tmp")
        with os.fdopen(fd, "wb") as handle:
            handle.write(built.read_bytes())
        os.replace(tmp, where / f"{build_key}{_SUFFIX}")
        prune(where, _SUFFIX, KEEP)
    except OSError:
        return


def objects() -> Path | None:
    """The folder of compiled objects for the build to use, or None when caching is off."""
    return folder("objects")


def prune_objects(suffix: str) -> None:
    """Keep the :data:`KEEP_OBJECTS` most recently used objects (files named
    ``*suffix``, the build script's ``OBJECT_SUFFIX``)."""
    where = objects()
    if where is not None and where.is_dir():
        try:
            prune(where, suffix, KEEP_OBJECTS)
        except OSError:
            return
