"""``python -m derive``: regenerate ``generated/`` and rebuild the extension.

``python -m derive --check`` only compares: it exits 1 with a unified diff
where ``generated/`` is stale, and changes nothing.
"""

from __future__ import annotations

import argparse
import sys

import jinja2

from derive.regenerate import check, regenerate
from derive.state_space import ModelError


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m derive",
        description="Derive every model, render generated/ and rebuild halfcar/_kernels.",
    )
    parser.add_argument(
        "--check",
        action="store_true",
        help="only check that generated/ is fresh; exit 1 with a diff if not",
    )
    parser.add_argument(
        "--no-build", action="store_true", help="render generated/ but do not rebuild the extension"
    )
    args = parser.parse_args(argv)
    try:
        if args.check:
            return check()
        return regenerate(build=not args.no_build)
    except ModelError as exc:
        print(f"error: {exc}", file=sys.stderr)
    except jinja2.TemplateError as exc:
        where = f" ({exc.filename}:{exc.lineno})" if getattr(exc, "lineno", None) else ""
        print(f"error: template{where}: {exc}", file=sys.stderr)
    except Exception as exc:  # a C compiler failure surfaces as many types
        if args.check:
            raise
        print(f"error: {type(exc).__name__}: {exc}", file=sys.stderr)
    print("nothing was changed: generated/ and the extension are as they were", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
