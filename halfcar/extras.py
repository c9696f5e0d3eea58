"""What to install for an optional part of halfcar, read from the package's own metadata.

The optional dependencies are declared once, as extras in ``pyproject.toml``;
an install hint names the packages of an extra as the index knows them
(``xarray``, ``dask[array]``), so that it works wherever halfcar was installed
from, and adds how to install the extra from a checkout of the project.
"""

from __future__ import annotations

import shlex
from importlib import metadata

from packaging.requirements import InvalidRequirement, Requirement
from packaging.utils import canonicalize_name

DISTRIBUTION = "halfcar-rms"


def _declared() -> list[Requirement]:
    try:
        lines = metadata.requires(DISTRIBUTION) or []
    except metadata.PackageNotFoundError:  # running from a source folder
        return []
    requirements = []
    for line in lines:
        try:
            requirements.append(Requirement(line))
        except InvalidRequirement:  # pragma: no cover - metadata written by setuptools
            continue
    return requirements


def _in_extra(requirement: Requirement, extra: str) -> bool:
    marker = requirement.marker
    return marker is not None and marker.evaluate({"extra": extra})


def requirements(extra: str) -> list[Requirement]:
    """The requirements ``extra`` brings, the project's own nested extras expanded.

    Empty where halfcar's metadata is not installed (running from a source
    folder) or the extra does not exist.
    """
    declared = _declared()
    found: list[Requirement] = []
    pending, seen = [extra], set()
    while pending:
        current = pending.pop(0)
        if current in seen:
            continue
        seen.add(current)
        for requirement in declared:
            if not _in_extra(requirement, current):
                continue
            if canonicalize_name(requirement.name) == DISTRIBUTION:
                pending += sorted(requirement.extras)
            elif all(str(r) != str(requirement) for r in found):
                found.append(requirement)
    return found


def needs(extra: str, missing: str | None) -> bool:
    """Whether installing ``extra`` would bring the missing module ``missing``.

    True as well where that cannot be known (no installed metadata), so that a
    hint is given rather than a traceback.
    """
    top = (missing or "").partition(".")[0]
    if not top:
        return False
    wanted = {canonicalize_name(r.name) for r in requirements(extra)}
    if not wanted:
        return top != "halfcar"
    # An import name is not always its distribution's name (yaml is PyYAML).
    providers = metadata.packages_distributions().get(top, [top])
    return any(canonicalize_name(p) in wanted for p in providers)


def _as_typed(requirement: Requirement) -> str:
    """``requirement`` as one types it after ``pip install``: without its marker."""
    extras = f"[{','.join(sorted(requirement.extras))}]" if requirement.extras else ""
    return f"{requirement.name}{extras}{requirement.specifier}"


def install_hint(extra: str) -> str:
    """``pip install ...`` for the packages of ``extra``, and the extra from a checkout."""
    packages = [_as_typed(r) for r in requirements(extra)]
    if not packages:
        return f"pip install '.[{extra}]' from a checkout of {DISTRIBUTION}"
    listed = " ".join(shlex.quote(p) for p in packages)
    return f"pip install {listed} (or, from a checkout of {DISTRIBUTION}: pip install '.[{extra}]')"
