"""cffi build script (out-of-line API mode) of the compiled evaluator.

``pip install .`` runs :func:`setuptools_ffibuilder` through setuptools'
``cffi_modules`` (setup.py);
``python -m derive`` calls :func:`make_ffibuilder` on freshly rendered sources
in a scratch folder before it replaces anything.  The kernels are the files of
``generated/`` (rendered from templates/) plus the hand-written headers here.
"""

from __future__ import annotations

import importlib.util
import platform
import re
import sys
from pathlib import Path

from cffi import FFI

CSRC = Path(__file__).resolve().parent
ROOT = CSRC.parent
GENERATED = ROOT / "generated"
MODULE = "halfcar._kernels"

# -O3 vectorises the block loops.  The compiler may not contract a*b + c on
# its own (-ffp-contract=off): the fused kernels say fma() where they mean it,
# so every code path rounds the same way.  -fno-math-errno lets fma() be an
# instruction.  -fno-trapping-math: nothing here runs with floating-point
# traps enabled, and without it GCC keeps a select on an ordered comparison
# ("could trap") as a branch in some kernels and not in others, which stops
# the vectoriser (tests/test_object_code.py); it changes no value.  No
# -ffast-math: its reassociation and finite-math assumptions would break the
# NaN/inf rules.  On x86-64 the AVX-512 clone of each kernel uses full
# 512-bit vectors.
COMPILE_ARGS = [
    "-O3",
    "-std=c99",
    "-fno-math-errno",
    "-fno-trapping-math",
    "-ffp-contract=off",
    "-Werror=implicit-function-declaration",
]
if platform.machine() in ("x86_64", "AMD64") and sys.platform != "win32":
    COMPILE_ARGS.append("-mprefer-vector-width=512")


def kernel_sources(generated: Path) -> list[Path]:
    """The C files to compile, in a fixed order: the generated ones, then csrc's."""
    return sorted(generated.glob("*.c")) + sorted(CSRC.glob("*.c"))


def make_ffibuilder(generated: Path = GENERATED, relative_to: Path | None = None) -> FFI:
    """An FFI that builds ``halfcar._kernels`` from the files in ``generated``.

    Parameters
    ----------
    generated
        Folder holding the rendered ``halfcar_kernels.cdef``, headers and ``*.c``.
    relative_to
        Give source paths relative to this folder (setuptools wants relative
        paths when it builds a wheel); absolute paths if None.
    """
    ffi = FFI()
    ffi.cdef((generated / "halfcar_kernels.cdef").read_text())

    def path(p: Path) -> str:
        return str(p.relative_to(relative_to)) if relative_to else str(p)

    ffi.set_source(
        MODULE,
        '#include "halfcar_kernels.h"\n',
        sources=[path(p) for p in kernel_sources(generated)],
        include_dirs=[path(generated), path(CSRC)],
        extra_compile_args=COMPILE_ARGS,
        libraries=[] if sys.platform == "win32" else ["m"],
    )
    return ffi


def setuptools_ffibuilder() -> FFI:
    """The FFI of the committed ``generated/``, for setuptools ``cffi_modules``."""
    return make_ffibuilder(GENERATED, relative_to=ROOT)


def _declarations_of(cdef: str, prefixes: tuple[str, ...]) -> str:
    """The declarations in ``cdef`` of the functions whose names start with ``prefixes``."""
    text = re.sub(r"/\*.*?\*/", "", cdef, flags=re.S)
    kept = []
    for declaration in text.split(";"):
        name = re.search(r"(\w+)\s*\(", declaration)
        if name and name.group(1).startswith(prefixes):
            kept.append(declaration.strip() + ";")
    return "\n".join(kept) + "\n"


def build_variant(models: list[str], defines: list[str], scratch: Path, generated=GENERATED):
    """Build and load an extension of just ``models``' kernels compiled with ``-D``
    ``defines`` (``HC_NO_CHECKS``: the kernels without the NaN/+inf rules), for the
    benchmark to measure what the rules cost and the tests to check that it is only
    that.  Never installed; its module is ``_halfcar_variant`` in ``scratch``.

    Returns the loaded module (``.ffi``, ``.lib``).
    """
    name = "_halfcar_variant"
    ffi = FFI()
    kinds = ("mean_square", "coefficients", "arguments_admissible")
    prefixes = tuple(f"{m}_{kind}" for m in models for kind in kinds)
    ffi.cdef(_declarations_of((generated / "halfcar_kernels.cdef").read_text(), prefixes))
    ffi.set_source(
        name,
        '#include "halfcar_kernels.h"\n',
        sources=[str(generated / f"{m}.c") for m in models],
        include_dirs=[str(generated), str(CSRC)],
        extra_compile_args=COMPILE_ARGS + [f"-D{d}" for d in defines],
        libraries=[] if sys.platform == "win32" else ["m"],
    )
    built = ffi.compile(tmpdir=str(scratch), verbose=False)
    spec = importlib.util.spec_from_file_location(name, built)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
