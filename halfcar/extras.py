"""What to install for an optional part of halfcar, read from the package's own metadata.

The optional dependencies are declared once, as extras in ``pyproject.toml``;
an install hint names the packages of an extra as the index knows them
(``xarray``, ``dask[array]``), so that it works wherever halfcar was installed
from, and adds how to install the extra from a checkout of the project.
"""

from __future__ import annotations

import re
import shlex
from importlib import metadata

DISTRIBUTION = "halfcar-rms"
_EXTRA_MARKER = re.compile(r"""extra\s*==\s*['"]([^'"]+)['"]""")
_SELF = re.compile(rf"^{re.escape(DISTRIBUTION)}\s*\[([^\]]*)\]", re.IGNORECASE)


def requirements(extra: str) -> list[str]:
    """The requirements of ``extra`` (markers dropped, the project's own extras expanded).

    Empty where halfcar's metadata is not installed (running from a source
    folder) or the extra does not exist.
    """
    try:
        declared = metadata.requires(DISTRIBUTION) or []
    except metadata.PackageNotFoundError:
        return []
    by_extra: dict[str, list[str]] = {}
    for line in declared:
        requirement, _, marker = line.partition(";")
        found = _EXTRA_MARKER.search(marker)
        if found:
            by_extra.setdefault(found.group(1), []).append(requirement.strip())
    return _expand(extra, by_extra, seen=set())


def _expand(extra: str, by_extra: dict[str, list[str]], seen: set[str]) -> list[str]:
    if extra in seen:
        return []
    seen.add(extra)
    result: list[str] = []
    for requirement in by_extra.get(extra, []):
        nested = _SELF.match(requirement)
        if nested:
            for name in nested.group(1).split(","):
                result += _expand(name.strip(), by_extra, seen)
        elif requirement not in result:
            result.append(requirement)
    return result


def needs(extra: str, missing: str | None) -> bool:
    """Whether the missing module ``missing`` is one that ``extra`` would install."""
    top = (missing or "").partition(".")[0].lower()
    names = {re.split(r"[\s\[<>=!~;]", r, maxsplit=1)[0].lower() for r in requirements(extra)}
    return bool(top) and top in names


def install_hint(extra: str) -> str:
    """``pip install ...`` for the packages of ``extra``, and the extra from a checkout."""
    from_checkout = f"or, from a checkout of {DISTRIBUTION}: pip install '.[{extra}]'"
    packages = requirements(extra)
    if not packages:
        return f"pip install '.[{extra}]' from a checkout of {DISTRIBUTION}"
    return f"pip install {' '.join(shlex.quote(p) for p in packages)} ({from_checkout})"
