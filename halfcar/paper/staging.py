"""Write an output folder all at once: into a hidden sibling, then renamed into place.

A failure at any point removes the staging folder and leaves the target as it
was, so a reader never finds a half-written result.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


class OutputError(Exception):
    """The output folder cannot be written; the message says why."""


@contextmanager
def staged_folder(target: Path, overwrite: bool = False) -> Iterator[Path]:
    """Yield an empty folder to fill; on success it replaces ``target``.

    Raises
    ------
    OutputError
        If ``target`` exists (and ``overwrite`` is false), is a file, or its
        parent cannot be created or written.
    """
    target = Path(target).absolute()
    if target.exists() and not target.is_dir():
        raise OutputError(f"{target} exists and is not a folder")
    if target.exists() and not overwrite:
        raise OutputError(f"{target} already exists; pass --overwrite to replace it")
    existing = next(p for p in target.parents if p.exists())
    if not existing.is_dir():
        raise OutputError(f"cannot create {target}: {existing} is a file, not a folder")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
    except OSError as exc:
        raise OutputError(f"cannot write into {target.parent}: {exc.strerror or exc}") from None
    try:
        yield staging
        os.chmod(staging, 0o755)  # mkdtemp makes it private
        if target.exists():
            retired = Path(tempfile.mkdtemp(prefix=f".{target.name}.old.", dir=target.parent))
            os.replace(target, retired / target.name)
            os.replace(staging, target)
            shutil.rmtree(retired)
        else:
            os.replace(staging, target)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
