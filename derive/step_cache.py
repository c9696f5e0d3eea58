"""Results of the slow derivation steps, kept by model and by the code that computed them.

Deriving a model and building what its templates are given (the kernel's
scheduled expressions, the documents' equations) is SymPy work that depends
on nothing but the model's declaration and the code of ``derive/``.  Each such
step's result is filed under the SHA-256 of the step's name, the model's
:meth:`~derive.declaration.Model.definition_hash`, every source file of
``derive/`` (the model files excepted: their declarations are in the hash
already) and the Python and SymPy versions.  Any edit to the derivation
code, or to the model, misses; a regeneration after a template or C edit,
an interrupted run repeated, and the tests' copies of the tree hit.

The cache is ``$HALFCAR_CACHE/derive`` or ``~/.cache/halfcar-rms/derive``
(under ``$XDG_CACHE_HOME`` where set); ``HALFCAR_CACHE=off`` turns it off,
for this and :mod:`derive.build_cache` alike.  A damaged entry is computed
anew.  It holds the :data:`KEEP` most recently used entries.
"""

from __future__ import annotations

import functools
import hashlib
import os
import pickle
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from derive.declaration import Model

KEEP = 64
DERIVE = Path(__file__).resolve().parent
_SUFFIX = ".halfcar-step"
T = TypeVar("T")


def folder(kind: str) -> Path | None:
    """Where the cache ``kind`` ("derive", "build") is kept, or None when caching is off."""
    chosen = os.environ.get("HALFCAR_CACHE")
    if chosen is not None:
        off = chosen.strip().lower() in ("", "0", "off", "no")
        return None if off else Path(chosen) / kind
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "halfcar-rms" / kind


@functools.lru_cache(maxsize=1)
def _code_fingerprint() -> str:
    import sympy

    digest = hashlib.sha256(f"{sys.version}\0{sympy.__version__}\0".encode())
    models = DERIVE / "models"
    for path in sorted(DERIVE.rglob("*.py")):
        if models not in path.parents:
            digest.update(str(path.relative_to(DERIVE)).encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


def cached(step: str, model: Model, compute: Callable[[], T]) -> T:
    """``compute()``, or its result from an earlier run of the same step on the same model."""
    where = folder("derive")
    if where is None:
        return compute()
    key = hashlib.sha256(
        f"{step}\0{model.definition_hash()}\0{_code_fingerprint()}".encode()
    ).hexdigest()
    entry = where / f"{key}{_SUFFIX}"
    try:
        with entry.open("rb") as handle:
            result = pickle.load(handle)
        os.utime(entry)  # recently used: kept longest
        return result
    except Exception:  # missing or damaged: compute it (any unpickling error)
        pass
    result = compute()
    _store(where, entry, result)
    return result


def _store(where: Path, entry: Path, result: object) -> None:
    try:
        where.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=where, prefix=".", suffix=_SUFFIX + ".tmp")
        with os.fdopen(fd, "wb") as handle:
            pickle.dump(result, handle, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, entry)
        prune(where, _SUFFIX, KEEP)
    except (OSError, pickle.PicklingError):  # an unwritable cache is no cache
        return


def prune(where: Path, suffix: str, keep: int) -> None:
    """Remove all but the ``keep`` most recently used entries (only files named by us)."""
    entries = sorted(where.glob(f"*{suffix}"), key=lambda p: p.stat().st_mtime, reverse=True)
    for old in entries[keep:]:
        old.unlink(missing_ok=True)
