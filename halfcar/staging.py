"""Write an output folder or file all at once, and never replace what halfcar did not write.

A folder is filled in a hidden sibling (``.NAME.XXXX``) and renamed into place;
a file is written to a hidden sibling and renamed over the target.  A failure
at any point removes what was staged and leaves the target as it was, so a
reader never finds a half-written result.

What may be replaced
--------------------
Every folder :func:`staged_folder` writes carries :data:`MARKER`, a JSON
record of the command that wrote it and the SHA-256 of every file it wrote.
An existing target is replaced (only with ``overwrite``) when it is an empty
folder, or a folder whose every entry is a regular file listed in its marker,
unchanged since, the marker naming the same command.  Anything else is
refused, naming the first entry that is not the command's own.  These are
refused whatever they hold: the current folder and its ancestors, the home
folder and its ancestors, the filesystem root.  An output file
(:func:`write_file`) is replaced only when ``owned`` recognises it.

A target that is a symbolic link is followed: the folder or file it points to
is the one checked and replaced, and the link stays; a dangling link is
refused.  Entries that are links, folders or other non-files are never the
command's own.  A missing parent folder is refused rather than created (a
mistyped or unmounted path should not grow a tree), the same for folders and
files.  The replaced folder is first renamed aside, then only the files its
marker lists (still unchanged) and the marker are deleted; anything else found
there is left in place and reported.  Nothing outside the target is touched
but the hidden siblings this module creates.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import stat
import tempfile
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

MARKER = ".halfcar.json"
"""Name of the record, in each output folder, of the files halfcar wrote there."""


class OutputError(Exception):
    """The output cannot be written or would replace something; the message says why."""


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _is_regular_file(path: Path) -> bool:
    """True for a regular file that is not a symbolic link."""
    try:
        return stat.S_ISREG(os.lstat(path).st_mode)
    except OSError:
        return False


def _resolve(target: Path | str) -> tuple[Path, Path, str]:
    """``(given, real, shown)``: the absolute path, where it leads, and how to name it.

    Raises OutputError for a dangling symbolic link.
    """
    given = Path(os.path.abspath(target))
    real = Path(os.path.realpath(given))
    if os.path.islink(given) and not real.exists():
        raise OutputError(f"{given} is a symbolic link to {real}, which does not exist")
    shown = str(given) if real == given else f"{given} (a link to {real})"
    return given, real, shown


def _refuse_protected(real: Path, shown: str) -> None:
    """Refuse the filesystem root, the current folder, the home folder and their ancestors."""
    if real.parent == real:
        raise OutputError(f"{shown} is the filesystem root; choose another output folder")
    try:
        here = Path.cwd().resolve()
    except OSError:  # the current folder was deleted: nothing to protect there
        here = None
    if here is not None and (real == here or real in here.parents):
        which = (
            "the current folder" if real == here else f"an ancestor of the current folder {here}"
        )
        raise OutputError(f"{shown} is {which}; choose another output folder")
    try:
        home = Path.home().resolve()
    except (RuntimeError, KeyError, OSError):  # no home folder known
        return
    if real == home or real in home.parents:
        which = "the home folder" if real == home else f"an ancestor of the home folder {home}"
        raise OutputError(f"{shown} is {which}; choose another output folder")


def _check_parent(real: Path, shown: str) -> None:
    """Refuse a target whose parent folder is missing or is not a folder."""
    parent = real.parent
    if not parent.exists():
        raise OutputError(
            f"cannot create {shown}: the folder {parent} does not exist (create it first)"
        )
    if not parent.is_dir():
        raise OutputError(f"cannot create {shown}: {parent} is a file, not a folder")


def _read_marker(folder: Path, writer: str) -> dict[str, str] | None:
    """The files (name -> SHA-256) that ``writer`` recorded in ``folder``, or None."""
    marker = folder / MARKER
    if not _is_regular_file(marker):
        return None
    try:
        record = json.loads(marker.read_text())
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    if not isinstance(record, dict) or record.get("written_by") != writer:
        return None
    files = record.get("files")
    if not isinstance(files, dict):
        return None
    if not all(_is_entry_name(k) and isinstance(v, str) for k, v in files.items()):
        return None  # a record naming paths outside the folder is nobody's
    return files


def _is_entry_name(name: object) -> bool:
    """True for the name of an entry directly inside a folder (no path, not . or ..)."""
    return (
        isinstance(name, str)
        and name not in ("", ".", "..")
        and "/" not in name
        and os.sep not in name
        and (os.altsep is None or os.altsep not in name)
        and "\0" not in name
    )


def foreign_entry(folder: Path, writer: str) -> str | None:
    """Why ``folder`` is not all ``writer``'s own ("holds NAME, which ..."), or None if it is.

    An entry is ``writer``'s own when it is a regular file (not a link) that
    ``folder``'s :data:`MARKER` lists with the SHA-256 it has now, or the
    marker itself.  An empty folder is nobody's and may be replaced.
    """
    entries = sorted(os.listdir(folder))
    if not entries:
        return None
    listed = _read_marker(folder, writer)
    if listed is None:
        first = next((e for e in entries if e != MARKER), MARKER)
        return f"holds {first}, which {writer} did not write"
    for name in entries:
        if name == MARKER:
            continue
        path = folder / name
        if name not in listed:
            return f"holds {name}, which {writer} did not write"
        if not _is_regular_file(path):
            return f"holds {name}, which is not a file {writer} wrote"
        if _sha256(path) != listed[name]:
            return f"holds {name}, changed since {writer} wrote it"
    return None


def _check_replaceable(real: Path, shown: str, writer: str, overwrite: bool) -> None:
    if not real.is_dir():
        raise OutputError(f"{shown} exists and is not a folder")
    why = foreign_entry(real, writer)
    if why is not None:
        raise OutputError(f"{shown} {why}, so it is not replaced; choose another output folder")
    if not overwrite:
        raise OutputError(f"{shown} already exists; pass --overwrite to replace it")


def check_folder_target(target: Path | str, writer: str, overwrite: bool = False) -> Path:
    """Check that ``writer`` may create (or replace) the folder ``target``; return its real path.

    Raises
    ------
    OutputError
        If the rules of this module forbid it.
    """
    given, real, shown = _resolve(target)
    _refuse_protected(real, shown)
    if os.path.lexists(real):
        _check_replaceable(real, shown, writer, overwrite)
    else:
        _check_parent(real, shown)
    return real


def _write_marker(folder: Path, writer: str) -> None:
    files = {}
    for name in sorted(os.listdir(folder)):
        if not _is_regular_file(folder / name):  # pragma: no cover - a writer's bug
            raise OutputError(f"{writer} staged {name}, which is not a file")
        files[name] = _sha256(folder / name)
    record = {
        "written_by": writer,
        "about": f"{writer} --overwrite replaces this folder only while it holds just "
        "these files, unchanged (SHA-256)",
        "files": files,
    }
    (folder / MARKER).write_text(json.dumps(record, indent=2) + "\n")


def _remove_retired(old: Path, writer: str) -> list[str]:
    """Delete what ``writer`` wrote in the renamed-aside folder ``old``; return what is left."""
    listed = _read_marker(old, writer) or {}
    # Only entries that are in the folder itself: a record is never trusted
    # to name what may be deleted.
    for name in sorted(os.listdir(old)):
        path = old / name
        if name != MARKER and name in listed and _is_regular_file(path):
            if _sha256(path) == listed[name]:
                path.unlink()
    if _is_regular_file(old / MARKER):
        (old / MARKER).unlink()
    left = sorted(os.listdir(old))
    if not left:
        old.rmdir()
        old.parent.rmdir()
    return left


def _swap(staging: Path, real: Path, shown: str, writer: str, overwrite: bool) -> None:
    """Put ``staging`` at ``real``, retiring the folder there (re-checked just before)."""
    if not os.path.lexists(real):
        os.replace(staging, real)
        return
    _check_replaceable(real, shown, writer, overwrite)
    retired = Path(tempfile.mkdtemp(prefix=f".{real.name}.old.", dir=real.parent))
    old = retired / real.name
    os.replace(real, old)
    try:
        os.replace(staging, real)
    except BaseException:
        os.replace(old, real)
        retired.rmdir()
        raise
    left = _remove_retired(old, writer)
    if left:
        raise OutputError(
            f"wrote {shown}, but {', '.join(left)} appeared in the folder it replaced while "
            f"{writer} ran; kept in {old}"
        )


@contextmanager
def staged_folder(target: Path | str, writer: str, overwrite: bool = False) -> Iterator[Path]:
    """Yield an empty folder to fill with files; on success it replaces ``target``.

    The folder gains :data:`MARKER`, listing its files, before it is renamed
    into place.  ``writer`` names the command (e.g. ``"halfcar paper"``) in
    the marker and in messages.

    Raises
    ------
    OutputError
        If the rules of this module forbid writing ``target`` (checked before
        the body runs and again before the rename), or it cannot be written.
    """
    given, real, shown = _resolve(target)
    check_folder_target(given, writer, overwrite)
    staging = None
    try:
        # A signal that arrives while the folder is made is held until its
        # name is known, so the cleanup below always knows what to remove.
        with signals_held():
            try:
                staging = Path(tempfile.mkdtemp(prefix=f".{real.name}.", dir=real.parent))
            except OSError as exc:
                raise OutputError(
                    f"cannot write into {real.parent}: {exc.strerror or exc}"
                ) from None
        yield staging
        with signals_held():  # the record and the rename finish once begun
            _write_marker(staging, writer)
            os.chmod(staging, 0o777 & ~_umask())  # mkdtemp makes it private
            _swap(staging, real, shown, writer, overwrite)
    except OSError as exc:
        _remove(staging)
        raise OutputError(f"cannot write {shown}: {exc.strerror or exc}") from None
    except BaseException:
        _remove(staging)
        raise


def _remove(staging: Path | None) -> None:
    """Delete the staging folder, if one was made, with signals held until it is gone."""
    if staging is not None:
        with signals_held():
            shutil.rmtree(staging, ignore_errors=True)


@contextmanager
def signals_held() -> Iterator[None]:
    """Hold SIGTERM and SIGINT while the body runs; one that arrives is acted on after.

    Python runs signal handlers in the main thread whichever thread the signal
    reached (the kernels' thread pool may be running), so the handlers are
    swapped for a recorder rather than the signals masked; on the way out the
    first signal recorded goes to the handler it was meant for.  Outside the
    main thread (where no handler can be set) the body runs as it is.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    held = (signal.SIGTERM, signal.SIGINT)
    previous = {s: signal.signal(s, lambda signum, frame: caught.append(signum)) for s in held}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        if caught:
            handler = previous[caught[0]]
            if callable(handler):
                handler(caught[0], None)
            elif handler == signal.SIG_DFL:
                os.kill(os.getpid(), caught[0])


def check_file_target(
    target: Path | str, owned: Callable[[Path], bool], writer: str, overwrite: bool = False
) -> Path:
    """Check that ``writer`` may create (or replace) the file ``target``; return its real path.

    An existing file is replaced only with ``overwrite`` and only when
    ``owned(path)`` says ``writer`` wrote it.

    Raises
    ------
    OutputError
        If it is a folder or another non-file, is not ``owned``, exists
        without ``overwrite``, or its parent folder is missing.
    """
    given, real, shown = _resolve(target)
    if os.path.lexists(real):
        if real.is_dir():
            raise OutputError(f"{shown} is a folder; give a file name")
        if not _is_regular_file(real) or not owned(real):
            raise OutputError(
                f"{shown} exists and {writer} did not write it, so it is not replaced; "
                "choose another output file"
            )
        if not overwrite:
            raise OutputError(f"{shown} already exists; pass --overwrite to replace it")
    else:
        _check_parent(real, shown)
    return real


def write_file(
    target: Path | str,
    data: bytes,
    owned: Callable[[Path], bool],
    writer: str,
    overwrite: bool = False,
) -> Path:
    """Write ``data`` to ``target`` all at once, by the rules of :func:`check_file_target`.

    Returns the real path written (``target`` with links followed).
    """
    real = check_file_target(target, owned, writer, overwrite)
    try:
        handle, name = tempfile.mkstemp(prefix=f".{real.name}.", dir=real.parent)
    except OSError as exc:
        raise OutputError(f"cannot write into {real.parent}: {exc.strerror or exc}") from None
    staged = Path(name)
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
        os.chmod(staged, 0o666 & ~_umask())  # mkstemp makes it private
        check_file_target(real, owned, writer, overwrite)  # again, just before replacing
        os.replace(staged, real)
    except OSError as exc:
        staged.unlink(missing_ok=True)
        raise OutputError(f"cannot write {real}: {exc.strerror or exc}") from None
    except BaseException:
        staged.unlink(missing_ok=True)
        raise
    return real
