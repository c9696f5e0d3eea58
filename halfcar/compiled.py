"""The compiled kernels, and the manifest they were built with.

The extension ``halfcar._kernels`` carries its own copy of
``generated/manifest.json``; model metadata is read from there, so the Python
API always describes the kernels it calls.  Where the package is imported from
a source checkout, the committed manifest is compared with the compiled one
and a mismatch stops the import: stale kernels are never used silently.
"""

from __future__ import annotations

import json
from pathlib import Path

_REBUILD = "run `python -m derive` (or `pip install .`) to rebuild it"
_PACKAGE = Path(__file__).resolve().parent

try:
    from halfcar._kernels import ffi, lib
except ImportError as exc:  # pragma: no cover - exercised only on broken installs
    if (_PACKAGE.parent / "derive").is_dir():
        hint = (
            f"this is the source tree's halfcar ({_PACKAGE}), which has no built "
            "extension: build it here with `pip install -e .` or `python -m derive`, "
            "or run Python from another folder to use an installed halfcar"
        )
    else:
        hint = "reinstall halfcar-rms (`pip install .` from its source)"
    raise ImportError(
        f"halfcar: the compiled extension halfcar._kernels is missing or broken ({exc}); {hint}"
    ) from exc

MANIFEST_TEXT: str = ffi.string(lib.halfcar_manifest_json()).decode()
MANIFEST: dict = json.loads(MANIFEST_TEXT)


_CHECKOUT = _PACKAGE.parent


def check_fresh(checkout: Path = _CHECKOUT) -> None:
    """Raise ImportError if ``checkout/generated`` holds another manifest than the kernels.

    Outside a source checkout (an installed wheel) there is nothing to compare
    and this does nothing.
    """
    committed = checkout / "generated" / "manifest.json"
    if not committed.is_file() or not (checkout / "derive").is_dir():
        return
    if committed.read_text() != MANIFEST_TEXT:
        raise ImportError(
            f"halfcar: the compiled extension was built from another generated/ than "
            f"{committed.parent}; {_REBUILD}"
        )


check_fresh()
