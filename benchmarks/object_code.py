"""What the compiled kernels' loops hold, counted from their object code.

The block kernels are compiled three times on x86-64 (``target_clones``:
AVX-512, AVX2+FMA, baseline) and the CPU picks one at load time.  This module
disassembles the built extension (``objdump -d``), finds each kernel's hot
loop (the backward branch enclosing the most vector instructions), sorts its
instructions into the classes that compete for the same execution resources
and turns them into an instruction-slot bound: the fewest cycles one loop
iteration can take on the machine's pipes, so the most points per second a
core can evaluate whatever the scheduling.  ``benchmarks/throughput.py``
prints it beside what the evaluator reaches; ``tests/test_object_code.py``
checks that every kernel is vectorised at its clone's width.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

# The clone of each fused block kernel per instruction set (GCC's names).
CLONES = {"AVX-512": "arch_x86_64_v4", "AVX2+FMA": "arch_x86_64_v3"}
# Doubles per register of each vector class.
WIDTH = {"%zmm": 8, "%ymm": 4, "%xmm": 2}

_MULTIPLY = re.compile(r"^v(mul|fn?madd|fn?msub)[0-9]*[ps]d$")
_ADD = re.compile(r"^v(add|sub)[ps]d$")
_DIVIDE = re.compile(r"^v(div|sqrt)[ps]d$")
_MOVE = re.compile(r"^v(mov|broadcast)")
_LINE = re.compile(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$")


@dataclass(frozen=True)
class Instruction:
    address: int
    mnemonic: str
    operands: str

    @property
    def vector(self) -> bool:
        return any(register in self.operands for register in WIDTH)

    @property
    def loads(self) -> bool:
        """A memory source operand (AT&T: every operand but the last)."""
        return "(" in self.operands.rsplit(",", 1)[0] if "," in self.operands else False

    @property
    def stores(self) -> bool:
        """A memory destination (AT&T: the last operand)."""
        return "," in self.operands and "(" in self.operands.rsplit(",", 1)[1]


@dataclass(frozen=True)
class Loop:
    """The hot loop of one function: its instructions by class, per iteration."""

    symbol: str
    width: int  # doubles per register of its widest vector arithmetic
    points: int  # points per iteration: its induction's step over 8-byte doubles
    multiply: int  # mul and FMA: the pipes that multiply
    add: int  # add and subtract
    divide: int  # divide and square root
    other_vector: int  # compares, selects, logic, shuffles: any vector pipe
    moves: int  # vector moves and broadcasts (register moves are renamed; memory ones load/store)
    loads: int  # instructions that read memory
    stores: int  # instructions that write memory
    total: int

    @property
    def vector_operations(self) -> int:
        """Instructions that take a vector pipe (moves go to the load/store units or are
        renamed away)."""
        return self.multiply + self.add + self.divide + self.other_vector


@dataclass(frozen=True)
class Pipes:
    """A core's resources for the classes of :class:`Loop`, per cycle, for vectors of
    ``width`` doubles (an instruction on wider vectors takes ``split`` slots)."""

    name: str
    vector: int  # vector pipes
    multiply: int  # of them, those that multiply (and fuse)
    loads: int
    stores: int
    native_width: int  # doubles per pipe per cycle

    def cycles(self, loop: Loop) -> float:
        """The fewest cycles an iteration of ``loop`` can take: each class over its pipes."""
        split = max(1, loop.width // self.native_width)
        return max(
            split * loop.vector_operations / self.vector,
            split * loop.multiply / self.multiply,
            loop.loads / self.loads,
            loop.stores / self.stores,
        )


def machine_pipes(cpuinfo: str) -> Pipes | None:
    """The pipes of the cores of ``/proc/cpuinfo``'s CPU, from the vendors' optimisation
    guides, or None where this module has no table (then no bound is given).

    AMD Zen 2 (family 17h, model >= 30h): four 256-bit FP pipes, two of them
    multiply/FMA, two loads and one store per cycle; Zen and Zen+ the same at
    128 bits; Zen 3 and 4 (family 19h): three loads and two stores, AVX-512 in
    256-bit halves.  Intel with AVX-512: for 512-bit vectors ports 0+1 fused
    and port 5 (both FMA on two-FMA parts), two loads and one store; Intel with
    AVX2: ports 0, 1 and 5, FMA on 0 and 1.
    """
    fields = dict(
        (key.strip(), value.strip())
        for key, _, value in (line.partition(":") for line in cpuinfo.splitlines())
        if key.strip() in ("vendor_id", "cpu family", "model", "flags")
    )
    vendor, flags = fields.get("vendor_id", ""), fields.get("flags", "").split()
    family, model = int(fields.get("cpu family", 0)), int(fields.get("model", 0))
    if vendor == "AuthenticAMD" and family == 0x17:
        if model >= 0x30:
            return Pipes("AMD Zen 2", 4, 2, 2, 1, 4)
        return Pipes("AMD Zen/Zen+", 4, 2, 2, 1, 2)
    if vendor == "AuthenticAMD" and family == 0x19:
        return Pipes("AMD Zen 3/4", 4, 2, 3, 2, 4)
    if vendor == "GenuineIntel" and "avx512f" in flags:
        return Pipes("Intel AVX-512", 2, 2, 2, 1, 8)
    if vendor == "GenuineIntel" and "avx2" in flags:
        return Pipes("Intel AVX2", 3, 2, 2, 1, 4)
    return None


def clone_here(cpuinfo: str) -> str | None:
    """Which instruction set's clone this CPU runs (GCC's resolver picks by these flags)."""
    flags = set(re.findall(r"^flags\s*:(.*)$", cpuinfo, re.M)[0].split()) if cpuinfo else set()
    if {"avx512f", "avx512bw", "avx512dq", "avx512vl"} <= flags:
        return "AVX-512"
    if {"avx2", "fma", "bmi2"} <= flags:
        return "AVX2+FMA"
    return None


def disassemble(library: Path) -> dict[str, list[Instruction]]:
    """Every function of ``library`` by symbol, as objdump prints it."""
    if shutil.which("objdump") is None:
        raise FileNotFoundError("objdump (binutils) is needed to read the object code")
    listing = subprocess.run(
        ["objdump", "-d", "--no-show-raw-insn", str(library)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    functions: dict[str, list[Instruction]] = {}
    current: list[Instruction] | None = None
    for line in listing.splitlines():
        header = re.match(r"^[0-9a-f]+ <(.+)>:$", line)
        if header:
            current = functions.setdefault(header.group(1), [])
            continue
        parsed = _LINE.match(line)
        if parsed and current is not None:
            address, mnemonic, operands = parsed.groups()
            current.append(Instruction(int(address, 16), mnemonic, operands.split("#")[0].strip()))
    return functions


def _backward_jumps(instructions: list[Instruction]) -> list[tuple[int, int]]:
    """(target, address) of every jump back: the loops' extents."""
    loops = []
    for jump in instructions:
        target = re.match(r"([0-9a-f]+) <", jump.operands)
        if jump.mnemonic.startswith("j") and target and int(target.group(1), 16) < jump.address:
            loops.append((int(target.group(1), 16), jump.address))
    return loops


def _width(body: list[Instruction]) -> int:
    """Doubles per register of the widest vector arithmetic in ``body`` (1: none)."""
    arithmetic = [i for i in body if _MULTIPLY.match(i.mnemonic) or _ADD.match(i.mnemonic)]
    return max((w for r, w in WIDTH.items() for i in arithmetic if r in i.operands), default=1)


def _points_per_iteration(body: list[Instruction]) -> int | None:
    """The step of the loop's induction (``add $step, %reg`` on a register of its last
    ``cmp``) in doubles, or None if the loop does not end that way."""
    compares = [i for i in body if i.mnemonic == "cmp"]
    if not compares:
        return None
    registers = set(re.findall(r"%\w+", compares[-1].operands))
    for i in body:
        step = re.fullmatch(r"\$0x([0-9a-f]+),(%\w+)", i.operands)
        if i.mnemonic == "add" and step and step.group(2) in registers:
            return int(step.group(1), 16) // 8
    return None


def hot_loop(symbol: str, instructions: list[Instruction]) -> Loop:
    """The block loop of ``instructions`` (one function): of the innermost loops (the
    kernels' loops over a point's coefficients unroll completely), the one whose
    arithmetic is widest, and of those the one with the most vector instructions
    (not the narrower copy the compiler makes for a block's last points)."""
    loops = _backward_jumps(instructions)
    innermost = [
        (a, b)
        for a, b in loops
        if not any(a <= c and d <= b and (c, d) != (a, b) for c, d in loops)
    ]
    best: list[Instruction] = []
    for start, end in innermost:
        body = [i for i in instructions if start <= i.address <= end]
        rank = (_width(body), sum(i.vector for i in body))
        if rank > (_width(best), sum(i.vector for i in best)):
            best = body
    if not best:
        raise ValueError(f"{symbol}: no loop with vector instructions")
    classes: Counter[str] = Counter()
    for i in best:
        if _MULTIPLY.match(i.mnemonic):
            classes["multiply"] += 1
        elif _ADD.match(i.mnemonic):
            classes["add"] += 1
        elif _DIVIDE.match(i.mnemonic):
            classes["divide"] += 1
        elif _MOVE.match(i.mnemonic):
            classes["moves"] += 1
        elif i.vector:
            classes["other_vector"] += 1
    return Loop(
        symbol=symbol,
        width=_width(best),
        points=_points_per_iteration(best) or _width(best),
        multiply=classes["multiply"],
        add=classes["add"],
        divide=classes["divide"],
        other_vector=classes["other_vector"],
        moves=classes["moves"],
        loads=sum(i.loads for i in best),
        stores=sum(i.stores for i in best),
        total=len(best),
    )


# A mean-square kernel's block functions: <loop>_<group>_fused (templates/model_kernel.c.j2).
_BLOCK = re.compile(r"^(\w+_mean_square(?:_pair\d+)?)_([a-z]+)_fused\.(\w+)$")


def block_functions(functions: dict[str, list[Instruction]], clone: str) -> dict[str, str]:
    """Every fused mean-square block function in the clone for instruction set ``clone``:
    ``<loop>_<group>`` (``half_car_2dof_mean_square_raw``, ...) -> its symbol."""
    found = {}
    for symbol in functions:
        match = _BLOCK.match(symbol)
        if match and match.group(3) == CLONES[clone]:
            found[f"{match.group(1)}_{match.group(2)}"] = symbol
    return found


def block_kernel_loops(library: Path, blocks: list[str], clone: str) -> dict[str, Loop]:
    """The hot loop of each of the fused block functions ``blocks``
    (``<model>_mean_square_raw``, ``<model>_coefficients``, ...) in the clone for
    instruction set ``clone``."""
    functions = disassemble(library)
    found = {}
    for name in blocks:
        symbol = f"{name}_fused.{CLONES[clone]}"
        if symbol not in functions:
            raise KeyError(f"{symbol} is not in {library}")
        found[name] = hot_loop(symbol, functions[symbol])
    return found


def extension_library() -> Path:
    """The built ``halfcar._kernels`` of the imported package."""
    from halfcar import _kernels

    return Path(_kernels.__file__)
