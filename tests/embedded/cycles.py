"""Cycle estimate of the firmware's control tick on a Cortex-M4F, from QEMU's execution trace.

QEMU counts instructions, not cycles (it models no pipeline and no DWT cycle counter). This
script runs the firmware with one instruction per translation block (`-singlestep`) and the
execution log (`-d exec,nochain`), follows every call of `firmware::tick`, looks each executed
instruction up in the disassembly and charges it the cycles of the Cortex-M4 Technical Reference
Manual (ARM DDI 0439B, Table 3-1 "Cortex-M4 instruction set summary" and Table 7-1 "FPU
instruction set"), as two bounds: "high" takes the pessimistic end of every range (P = 3, no load pipelining),
"low" the optimistic one (P = 1, and a load or store right after another costs 1, the TRM's
pipelining of neighbouring loads):

    data processing, MUL, MOV, compare, IT, NOP ............ 1
    MLA, MLS ................................................ 2
    SDIV, UDIV .............................................. 12 (2-12)
    LDR*, STR* (single) ..................................... 2 (low: 1 after another LDR/STR)
    LDRD, STRD .............................................. 3
    LDM, STM, PUSH, POP ..................................... 1 + registers
    taken branch (B, BL, BX, CBZ/CBNZ, POP/LDR into pc) ..... 1 + P (refill, P = 1-3)
    not-taken conditional branch ............................ 1
    TBB, TBH ................................................ 2 + P
    VADD, VSUB, VMUL, VNMUL, VABS, VNEG, VCMP, VCVT, VMOV ... 1 (VMOV of two core registers 2)
    VMLA, VMLS, VNMLA, VNMLS, VFMA, VFMS, VFNMA, VFNMS ...... 3
    VDIV, VSQRT ............................................. 14
    VLDR, VSTR .............................................. 2
    VLDM, VSTM, VPUSH, VPOP ................................. 1 + words

Memory is taken as zero-wait: code from the STM32F4's flash through its ART accelerator (hits),
data in SRAM. The figure is an estimate for that assumption, not a measurement of silicon.

    python3 tests/embedded/cycles.py [ELF]   # default: the profile "firmware" build

Prints the instructions (cross-check against the firmware's -icount figures) and the estimated
cycles of the worst and the mean tick.
"""

from __future__ import annotations

import re
import struct
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEFAULT_ELF = HERE / "target/thumbv7em-none-eabihf/firmware/firmware"
GOLDEN = HERE.parent / "data/golden_vectors.bin"
GROUPS = ("step", "circle", "saturating", "bad input")
# Software double-precision arithmetic (the M4F's FPU is single precision only).
SOFT_F64 = re.compile(r"compiler_builtins::float::|__aeabi_d|__aeabi_f2d|__aeabi_d2f|df3$|df2$|sfdf2|dfsf2")
CONDS = ("eq", "ne", "cs", "hs", "cc", "lo", "mi", "pl", "vs", "vc", "hi", "ls", "ge", "lt", "gt", "le", "al")
BRANCHES = {"b", "bl", "blx", "bx", "cbz", "cbnz"}
FP_3 = {"vmla", "vmls", "vnmla", "vnmls", "vfma", "vfms", "vfnma", "vfnms"}
FP_14 = {"vdiv", "vsqrt"}
BASES = (
    BRANCHES
    | FP_3
    | FP_14
    | {"mla", "mls", "sdiv", "udiv", "ldrd", "strd", "tbb", "tbh", "push", "pop", "vpush", "vpop"}
)


def tools() -> tuple[str, str]:
    sysroot = subprocess.run(["rustc", "--print", "sysroot"], capture_output=True, text=True, check=True).stdout
    host = re.search(r"host: (\S+)", subprocess.run(["rustc", "-vV"], capture_output=True, text=True, check=True).stdout)
    assert host, "rustc -vV names no host"
    bin_dir = Path(sysroot.strip()) / "lib/rustlib" / host.group(1) / "bin"
    return str(bin_dir / "llvm-objdump"), str(bin_dir / "llvm-nm")


def base(mnemonic: str) -> str:
    """The mnemonic without its size suffix, condition code and flag-setting `s`."""
    m = mnemonic.split(".")[0]
    for candidate in (m, m[:-2] if m[-2:] in CONDS else None):
        if candidate is None:
            continue
        if candidate in BASES or candidate.startswith(("ldr", "str", "ldm", "stm", "vldm", "vstm", "v")):
            return candidate
        if candidate.endswith("s") and candidate[:-1] in BASES:
            return candidate[:-1]
    return m


def registers(ops: str) -> int:
    """Words moved by a register list `{r4, r5, d8}` (a d register is two words)."""
    inside = ops[ops.find("{") + 1 : ops.find("}")]
    regs = [r.strip() for r in inside.split(",") if r.strip()]
    return sum(2 if r.startswith("d") else 1 for r in regs)


def cost(mnemonic: str, ops: str, taken: bool, refill: int, after_load: bool) -> int:
    """Cycles of one instruction; `after_load`: the previous one was a single LDR/STR and
    pipelining counts (the low bound)."""
    b = base(mnemonic)
    writes_pc = ops.split(",")[0].strip() == "pc" or ("pc" in ops and b in ("pop", "ldm", "ldmia"))
    if b in BRANCHES:
        return 1 + refill if taken else 1
    if b in ("tbb", "tbh"):
        return 2 + refill
    if b in ("push", "pop", "vpush", "vpop") or b.startswith(("ldm", "stm", "vldm", "vstm")):
        return 1 + registers(ops) + (refill if writes_pc else 0)
    if b in FP_14:
        return 14
    if b in FP_3:
        return 3
    if b in ("vldr", "vstr"):
        return 2
    if b == "vmov" and len([o for o in ops.split(",") if re.match(r"\s*r\d|\s*lr|\s*ip", o)]) >= 2:
        return 2
    if b in ("ldrd", "strd"):
        return 3
    if b.startswith(("ldr", "str")):
        return (1 if after_load else 2) + (refill if writes_pc else 0)
    if b in ("mla", "mls"):
        return 2
    if b in ("sdiv", "udiv"):
        return 12
    return 1


def disassemble(objdump: str, elf: Path) -> tuple[dict[int, tuple[str, str, int]], dict[int, str]]:
    """Instruction (mnemonic, operands, bytes) and enclosing function (demangled) by address."""
    out = subprocess.run([objdump, "-d", "-C", str(elf)], capture_output=True, text=True, check=True)
    table: dict[int, tuple[str, str, int]] = {}
    function: dict[int, str] = {}
    line_re = re.compile(r"^\s*([0-9a-f]+):\s+((?:[0-9a-f]{4}\s)+)\s*(\S+)\s*([^@<]*)")
    head_re = re.compile(r"^[0-9a-f]+ <(.*)>:$")
    current = "?"
    for line in out.stdout.splitlines():
        h = head_re.match(line)
        if h:
            current = re.sub(r"::h[0-9a-f]{16}$", "", h.group(1))
            continue
        m = line_re.match(line)
        if m:
            size = 2 * len(m.group(2).split())
            addr = int(m.group(1), 16)
            table[addr] = (m.group(3), m.group(4).strip(), size)
            function[addr] = current
    return table, function


def symbol(nm: str, elf: Path, pattern: str) -> int:
    out = subprocess.run([nm, str(elf)], capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        addr, kind, name = line.split(maxsplit=2)
        if kind.lower() == "t" and re.search(pattern, name):
            return int(addr, 16) & ~1
    raise SystemExit(f"no symbol matching {pattern} in {elf}")


def main() -> int:
    elf = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_ELF
    objdump, nm = tools()
    code, function = disassemble(objdump, elf)
    by_function: dict[str, int] = {}
    entry = symbol(nm, elf, r"firmware4tick17h")
    stop = symbol(nm, elf, r"care125solve17h")
    returns = {a + size for a, (mn, ops, size) in code.items() if mn.startswith("bl") and f"{entry:x}" in ops}
    if not returns:
        raise SystemExit("no call of firmware::tick found")
    cmd = [
        "qemu-system-arm", "-M", "mps2-an386", "-cpu", "cortex-m4", "-nographic", "-monitor", "none",
        "-serial", "none", "-semihosting-config", "enable=on,target=native",
        "-icount", "shift=6,align=off,sleep=off", "-singlestep", "-d", "exec,nochain",
        "-D", "/dev/stderr", "-kernel", str(elf),
    ]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    assert proc.stderr is not None
    ticks: list[tuple[int, int, int, int]] = []
    inside = False
    prev: tuple[str, str, int] | None = None
    prev_pc = 0
    n = hi = lo = soft = 0
    load = False
    pc_re = re.compile(r"\[[0-9a-f]+/([0-9a-f]+)/")
    for line in proc.stderr:
        m = pc_re.search(line)
        if not m:
            continue
        pc = int(m.group(1), 16)
        if inside and prev is not None:
            taken = pc != prev_pc + prev[2]
            c_hi = cost(prev[0], prev[1], taken, 3, False)
            hi += c_hi
            name = function[prev_pc]
            by_function[name] = by_function.get(name, 0) + c_hi
            if SOFT_F64.search(name):
                soft += c_hi
            lo += cost(prev[0], prev[1], taken, 1, load)
            b = base(prev[0])
            load = b.startswith(("ldr", "str")) and b not in ("ldrd", "strd")
        prev = None
        if pc == entry:
            inside, n, hi, lo, soft, load = True, 0, 0, 0, 0, False
        elif inside and pc in returns:
            inside = False
            ticks.append((n, lo, hi, soft))
        elif pc == stop:
            break
        if inside:
            ins = code.get(pc)
            if ins is None:
                raise SystemExit(f"pc {pc:#x} is not in the disassembly")
            n += 1
            prev, prev_pc = ins, pc
    proc.kill()
    proc.wait()
    if not ticks:
        raise SystemExit("no tick was traced")
    raw = GOLDEN.read_bytes()
    # Header: magic, version, count, record size, then the gains; the records fill the rest
    # (tests/embedded/src/golden.rs), so the header's size follows from the file's.
    count, size = struct.unpack_from("<II", raw, 12)
    header = len(raw) - count * size
    if raw[:8] != b"QCGOLDEN" or header < 20:
        raise SystemExit(f"{GOLDEN} is not a golden-vector file this script can read")
    groups = [struct.unpack_from("<I", raw, header + i * size + 4)[0] for i in range(count)]
    if len(groups) != len(ticks):
        raise SystemExit(f"{len(ticks)} ticks traced, the golden file has {len(groups)}")
    print(f"{len(ticks)} ticks traced in {elf}; cycles per tick on a Cortex-M4 (TRM, zero-wait memory)")
    print(
        "group        ticks | instructions mean   max | cycles low mean   max | high mean   max | CPI low-high"
        " | soft f64 share"
    )
    for g, name in [*enumerate(GROUPS), (None, "all")]:
        sel = [t for t, k in zip(ticks, groups) if g is None or k == g]
        n = [t[0] for t in sel]
        lo = [t[1] for t in sel]
        hi = [t[2] for t in sel]
        soft = [t[3] for t in sel]
        print(
            f"{name:<12} {len(sel):>5} | {sum(n) / len(n):>17.0f} {max(n):>5} | "
            f"{sum(lo) / len(lo):>15.0f} {max(lo):>5} | {sum(hi) / len(hi):>9.0f} {max(hi):>5} | "
            f"{sum(lo) / sum(n):.2f}-{sum(hi) / sum(n):.2f}      | {100 * sum(soft) / sum(hi):.0f} %"
        )
    worst_lo, worst_hi = max(t[1] for t in ticks), max(t[2] for t in ticks)
    worst = max(range(len(ticks)), key=lambda i: ticks[i][2])
    print(
        f"worst tick: vector {worst} ({GROUPS[groups[worst]]}), {ticks[worst][0]} instructions, "
        f"{ticks[worst][2]} cycles (high), {ticks[worst][3]} of them in soft f64"
    )
    print(
        f"worst tick at 168 MHz: {worst_lo / 168:.1f}-{worst_hi / 168:.1f} us, "
        f"{worst_lo / 1680:.2f}-{worst_hi / 1680:.2f} % of a 1 kHz period (budget 5 %: 8,400 cycles)"
    )
    total = sum(by_function.values())
    print("where the cycles go (high bound, all ticks):")
    for name, cycles in sorted(by_function.items(), key=lambda kv: -kv[1])[:10]:
        print(f"  {100 * cycles / total:5.1f} %  {name[:110]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
