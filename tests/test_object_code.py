"""Every mean-square kernel is vectorised at its clone's full width, one register per double.

Read from the built extension's object code (benchmarks/object_code.py): the
hot loop of each fused block kernel, in its AVX-512 and its AVX2+FMA clone.
Both ways the kernels have silently lost their speed while giving the same
numbers: a select the compiler kept as a branch (no vectorisation at all),
and 32-bit flags among doubles (vectorised at the flags' width, two registers
per double, which spilled).  x86-64 Linux with GCC only, where the clones are
built; CI runs there.
"""

from __future__ import annotations

import os
import platform
import shutil
import sys
from pathlib import Path

import pytest

import halfcar

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
import object_code  # noqa: E402

BUILT_WITH_CLONES = platform.machine() == "x86_64" and sys.platform == "linux"
pytestmark = pytest.mark.skipif(
    not (BUILT_WITH_CLONES and shutil.which("objdump")) and not os.environ.get("CI"),
    reason="needs the x86-64 Linux build and objdump (CI has both)",
)


@pytest.fixture(scope="module")
def functions() -> dict:
    return object_code.disassemble(object_code.extension_library())


@pytest.mark.parametrize("clone, width", [("AVX-512", 8), ("AVX2+FMA", 4)])
def test_every_block_loop_is_vectorised_one_register_per_double(functions, clone, width):
    blocks = object_code.block_functions(functions, clone)
    loops = [name for m in halfcar.models() for name, _ in halfcar.model(m).selection_kernels]
    assert {b.rsplit("_", 1)[0] for b in blocks} == set(loops)  # every kernel has its blocks
    wrong = {}
    for name, symbol in blocks.items():
        found = object_code.hot_loop(symbol, functions[symbol])
        if (found.width, found.points) != (width, width) or not found.multiply:
            wrong[name] = found
    assert not wrong, wrong
