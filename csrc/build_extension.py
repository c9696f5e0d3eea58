"""cffi build script (out-of-line API mode) of the compiled evaluator.

``pip install .`` runs :func:`setuptools_ffibuilder` through setuptools'
``cffi_modules`` (setup.py);
``python -m derive`` calls :func:`make_ffibuilder` on freshly rendered sources
in a scratch folder before it replaces anything, and builds it with
:func:`build`.  The kernels are the files of ``generated/`` (rendered from
templates/) plus the hand-written headers here.

Both compile the sources side by side (:class:`ParallelBuildExt`): the
kernel files are large, each takes the compiler seconds to tens of seconds
at -O3, and setuptools would compile them one after another.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import io
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from cffi import FFI
from setuptools import Distribution
from setuptools.command.build_ext import build_ext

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


def build_jobs() -> int:
    """Compiler processes to run at once: ``HALFCAR_BUILD_JOBS``, else the usable cores."""
    chosen = os.environ.get("HALFCAR_BUILD_JOBS", "").strip()
    if chosen:
        if not chosen.isdigit() or int(chosen) < 1:
            raise ValueError(f"HALFCAR_BUILD_JOBS must be a positive integer, got {chosen!r}")
        return int(chosen)
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


# How the cached objects are named (derive/build_cache.py prunes them by it).
OBJECT_SUFFIX = ".halfcar-object"


def _object_key(compiler, src: str, cc_args: list[str], extra_postargs: list[str]) -> str | None:
    """SHA-256 of what the object of ``src`` depends on: the command and the
    preprocessed source (``-E -P``: every header in, comments and line markers
    left out, so that a change to comments alone misses nothing; ccache's
    preprocessor mode keeps the markers).  A hit's debug line numbers are thus
    those of the build that compiled it; the scratch sources they name are
    gone after any build.  None if it cannot be preprocessed here (the
    object is then compiled, not cached)."""
    command = [*compiler.compiler_so, *[a for a in cc_args if a != "-c"]]
    try:
        preprocessed = subprocess.run(
            [*command, "-E", "-P", src, *extra_postargs], capture_output=True, timeout=120
        )
        # The include folders are scratch folders, named anew by each build:
        # what they held is in the preprocessed text, their names are not.
        command = [a for a in command if not a.startswith("-I")]
        version = subprocess.run(
            [compiler.compiler_so[0], "--version"], capture_output=True, timeout=30
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    if preprocessed.returncode != 0 or version.returncode != 0:
        return None
    digest = hashlib.sha256()
    for part in (version.stdout, "\0".join(command + extra_postargs).encode()):
        digest.update(part + b"\0")
    digest.update(preprocessed.stdout)
    return digest.hexdigest()


def _compile_cached(compile_one, folder: Path, compiler, obj, src, ext, cc_args, extra, pp):
    """``compile_one`` (the compiler's own ``_compile``), or the object it made
    before from the same preprocessed source and command, copied from ``folder``.
    Returns True where the object came from ``folder``."""
    key = _object_key(compiler, src, cc_args, extra)
    kept = folder / f"{key}{OBJECT_SUFFIX}" if key else None
    if kept is not None:
        try:
            shutil.copyfile(kept, obj)
        except OSError:
            pass
        else:
            try:
                os.utime(kept)  # recently used: kept longest
            except OSError:  # a read-only cache: the object is still good
                pass
            return True
    compile_one(obj, src, ext, cc_args, extra, pp)
    if kept is None:
        return False
    try:  # filed atomically; skipped where the cache cannot be written
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".", suffix=OBJECT_SUFFIX + ".tmp")
        with os.fdopen(fd, "wb") as handle:
            handle.write(Path(obj).read_bytes())
        os.replace(tmp, kept)
    except OSError:
        pass
    return False


def compile_in_parallel(
    compiler, jobs: int, object_cache: Path | None = None, tally: dict | None = None
) -> None:
    """Make ``compiler.compile`` (a setuptools CCompiler) run its sources' compiler
    processes ``jobs`` at a time, and, given ``object_cache``, take an object made
    before from the same preprocessed source and command from that folder.

    ``CCompiler.compile`` calls ``self._compile`` once per source, in order; here
    those calls are handed to a thread pool and waited for before ``compile``
    returns, so the first failure still raises its ``CompileError`` (and the
    sources not yet started are skipped, as the serial loop would).  Other
    than Unix-like compilers (MSVC overrides ``compile`` whole) are left as
    they are.  ``tally``, where given, counts the objects ``"compiled"`` and those
    taken ``"cached"``.
    """
    # Only the Unix-like compilers' compile() is the loop over _compile (every
    # CCompiler has a _compile, MSVC's a stub it never calls).
    unix_like = getattr(compiler, "compiler_type", "") in ("unix", "mingw32", "cygwin")
    if getattr(compiler, "_halfcar_parallel", False) or not unix_like:
        return
    serial_compile = compiler._compile
    sequential = compiler.compile

    counts = tally if tally is not None else {}
    counts.update(compiled=0, cached=0)
    lock = threading.Lock()

    def compile_one(obj, src, ext, cc_args, extra_postargs, pp_opts):
        cached = False
        if object_cache is None:
            serial_compile(obj, src, ext, cc_args, extra_postargs, pp_opts)
        else:
            cached = _compile_cached(
                serial_compile,
                object_cache,
                compiler,
                obj,
                src,
                ext,
                cc_args,
                extra_postargs,
                pp_opts,
            )
        with lock:
            counts["cached" if cached else "compiled"] += 1

    def compile(*args, **kwargs):
        failed = threading.Event()

        def unless_failed(*a):
            if failed.is_set():  # as the serial loop would: stop at the first failure
                return
            try:
                compile_one(*a)
            except BaseException:
                failed.set()
                raise

        with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            futures = []
            compiler._compile = lambda *a: futures.append(pool.submit(unless_failed, *a))
            try:
                objects = sequential(*args, **kwargs)
            finally:
                compiler._compile = serial_compile
            for future in futures:
                future.result()
        return objects

    compiler.compile = compile
    compiler._halfcar_parallel = True


class ParallelBuildExt(build_ext):
    """setuptools' ``build_ext``, compiling each extension's sources side by side
    (:func:`compile_in_parallel`, :func:`build_jobs` at a time).  ``object_cache``
    (a folder, or None) is set by :func:`build`; ``pip install`` leaves it None."""

    object_cache: Path | None = None
    tally: dict | None = None

    def build_extension(self, ext) -> None:
        compile_in_parallel(self.compiler, build_jobs(), self.object_cache, self.tally)
        super().build_extension(ext)


def build(ffi: FFI, tmpdir: Path, object_cache: Path | None = None) -> tuple[Path, dict]:
    """Compile ``ffi``'s module in ``tmpdir`` as ``ffi.compile`` would, but with
    :class:`ParallelBuildExt`; returns the built module's path and how many
    objects were ``"compiled"`` and how many taken ``"cached"`` from ``object_cache``.

    Raises
    ------
    setuptools.errors.CompileError, LinkError
        If the compiler or linker fails (its messages are on stderr).
    """
    tmpdir.mkdir(parents=True, exist_ok=True)
    with contextlib.redirect_stdout(io.StringIO()):  # cffi prints "generating ..."
        ext = ffi.distutils_extension(str(tmpdir), verbose=False)
    dist = Distribution({"ext_modules": [ext], "cmdclass": {"build_ext": ParallelBuildExt}})
    command = dist.get_command_obj("build_ext")
    command.build_lib = command.build_temp = str(tmpdir)
    command.force = True
    command.object_cache = object_cache
    command.tally = {}
    dist.run_command("build_ext")
    [built] = command.get_outputs()
    return Path(built), command.tally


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
