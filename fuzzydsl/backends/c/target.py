"""Run a generated header on an emulated microcontroller: ``fuzzydsl run-on-target``.

The header is built with ``arm-none-eabi-gcc`` for the board's CPU, linked with a minimal
start-up (vector table, FPU on, ``.bss`` cleared: :data:`STARTUP`) and a driver that holds the
input rows as exact hexadecimal literals, evaluates them in sequence and writes every output's
bit pattern over semihosting; ``qemu-system-arm`` runs the image. So the numbers are those of
the target's FPU and its newlib ``libm``, transferred without rounding.

Instructions per evaluation come from QEMU's instruction counter: with ``-icount shift=S`` the
virtual clock advances ``2**S`` ns per instruction, and the SysTick timer (processor clock,
:attr:`Board.clock_hz`) is read before and after each evaluation; the difference over
``clock_hz * 2**S * 1e-9`` ticks per instruction is the count, less the cost of reading
the timer itself (measured with nothing between the two reads). ``.text/.data/.bss`` are
``arm-none-eabi-size`` of the linked image (driver, start-up and libm included).
"""

from __future__ import annotations

import math
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fuzzydsl.backends.c.naming import Names
from fuzzydsl.backends.c.render import render_header
from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir

CC = "arm-none-eabi-gcc"
SIZE = "arm-none-eabi-size"
QEMU = "qemu-system-arm"
#: ``-icount`` shift: 1024 ns per instruction, i.e. 25.6 SysTick ticks at 25 MHz
ICOUNT_SHIFT = 10


@dataclass(frozen=True)
class Board:
    """A QEMU machine: compiler flags, memory map, SysTick clock."""

    machine: str
    cflags: tuple[str, ...]
    code: tuple[int, int]  # origin, length
    ram: tuple[int, int]
    clock_hz: float


BOARDS: dict[str, Board] = {
    # Arm MPS2 with the AN386 FPGA image: Cortex-M4 with FPU (single precision), 25 MHz,
    # 4 MB SSRAM1 at 0 (code), 4 MB SSRAM2/3 at 0x20000000 (data)
    "mps2-an386": Board(
        machine="mps2-an386",
        cflags=("-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16"),
        code=(0x00000000, 0x00400000),
        ram=(0x20000000, 0x00400000),
        clock_hz=25e6,
    ),
}

LINKER = """\
MEMORY
{{
  CODE (rx) : ORIGIN = {code0:#x}, LENGTH = {code1:#x}
  RAM (rwx) : ORIGIN = {ram0:#x}, LENGTH = {ram1:#x}
}}
ENTRY(fz_reset)
SECTIONS
{{
  .text : {{ KEEP(*(.vectors)) *(.text*) *(.rodata*) . = ALIGN(4); }} > CODE
  .ARM.exidx : {{ *(.ARM.exidx*) }} > CODE
  .data : {{ *(.data*) . = ALIGN(4); }} > RAM
  .bss (NOLOAD) : {{ fz_bss_start = .; *(.bss*) *(COMMON) . = ALIGN(4); fz_bss_end = .; }} > RAM
  end = .; _end = .; __end__ = .;
  fz_stack_top = ORIGIN(RAM) + LENGTH(RAM);
}}
"""

#: vector table, reset (FPU on, .bss cleared), semihosting output and exit
STARTUP = r"""
#include <stddef.h>
extern unsigned long fz_bss_start, fz_bss_end, fz_stack_top;
int main(void);
static int fz_semihost(int op, const void *arg)
{
    register int r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}
void fz_write(const char *s) { fz_semihost(0x04, s); }
void fz_exit(int code)
{
    /* SYS_EXIT with ADP_Stopped_ApplicationExit (0x20026) or RunTimeErrorUnknown (0x20023) */
    fz_semihost(0x18, (const void *)(code == 0 ? 0x20026 : 0x20023));
    for (;;) {
    }
}
void fz_fault(void) { fz_write("FAULT\n"); fz_exit(1); }
void fz_reset(void)
{
    unsigned long *p;
    *(volatile unsigned long *)0xE000ED88UL |= 0xFUL << 20; /* CPACR: CP10, CP11 full access */
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    for (p = &fz_bss_start; p < &fz_bss_end; ++p) {
        *p = 0;
    }
    fz_exit(main());
}
__attribute__((section(".vectors"), used))
static void (*const fz_vectors[16])(void) = {
    (void (*)(void))(&fz_stack_top), fz_reset, fz_fault, fz_fault, fz_fault, fz_fault,
    fz_fault, 0, 0, 0, 0, fz_fault, fz_fault, 0, fz_fault, fz_fault,
};
"""

DRIVER = r"""
#include "fz.h"
void fz_write(const char *s);
#define SYST_CSR (*(volatile unsigned long *)0xE000E010UL)
#define SYST_RVR (*(volatile unsigned long *)0xE000E014UL)
#define SYST_CVR (*(volatile unsigned long *)0xE000E018UL)
static const @REAL@ fz_in[@ROWS@][@NIN@] = {@INPUTS@};
static char fz_line[64];
static void fz_hex(const unsigned char *bytes, int n, char end)
{
    static const char digits[] = "0123456789abcdef";
    int i, k = 0;
    for (i = n - 1; i >= 0; --i) {
        fz_line[k++] = digits[bytes[i] >> 4];
        fz_line[k++] = digits[bytes[i] & 15];
    }
    fz_line[k++] = end;
    fz_line[k] = 0;
    fz_write(fz_line);
}
static void fz_count(unsigned long v)
{
    fz_hex((const unsigned char *)&v, (int)sizeof v, '\n');
}
int main(void)
{
    @REAL@ out[@NOUT@];
    unsigned long r, t0, t1, idle;
    int j;
    @STATE@
    SYST_RVR = 0xFFFFFFUL;
    SYST_CVR = 0UL;
    SYST_CSR = 5UL; /* enable, processor clock, no interrupt */
    t0 = SYST_CVR;
    t1 = SYST_CVR;
    idle = (t0 - t1) & 0xFFFFFFUL;
    fz_write("I ");
    fz_count(idle);
    for (r = 0; r < @ROWS@UL; ++r) {
        t0 = SYST_CVR;
        @CALL@;
        t1 = SYST_CVR;
        fz_write("R ");
        for (j = 0; j < @NOUT@; ++j) {
            fz_hex((const unsigned char *)&out[j], (int)sizeof out[j], j + 1 < @NOUT@ ? ' ' : ' ');
        }
        fz_count((t0 - t1) & 0xFFFFFFUL);
    }
    return 0;
}
"""


@dataclass
class TargetRun:
    """What a run on the target gave: outputs ``(N, n_outputs)`` float64, instructions per
    evaluation ``(N,)``, and the image's section sizes."""

    outputs: np.ndarray
    instructions: np.ndarray
    text: int
    data: int
    bss: int


def missing_tools() -> list[str]:
    """The tools a run needs that are not on the PATH."""
    return [t for t in (CC, SIZE, QEMU) if shutil.which(t) is None]


def _literal(v: float, real: str) -> str:
    if math.isnan(v):
        return "NAN"
    if math.isinf(v):
        return "INFINITY" if v > 0 else "-INFINITY"
    if real == "float":
        with np.errstate(over="ignore"):
            f = np.float32(v)
        if np.isinf(f):
            return "INFINITY" if f > 0 else "-INFINITY"
        return float(f).hex() + "f"
    return float(v).hex()


def _decode(word: str, real: str) -> float:
    raw = int(word, 16)
    if real == "float":
        return float(np.array([raw], dtype=np.uint32).view(np.float32)[0])
    return float(np.array([raw], dtype=np.uint64).view(np.float64)[0])


def build(system: ir.System, X: np.ndarray, board: str = "mps2-an386", real: str = "float",
          workdir: Path | None = None, opt: str = "-Os") -> Path:
    """The firmware image (ELF) evaluating rows ``X`` on ``board``."""
    if board not in BOARDS:
        raise FzError(f"unknown board '{board}'", hint="one of: " + ", ".join(BOARDS))
    missing = missing_tools()
    if missing:
        raise FzError(f"run-on-target needs {', '.join(missing)}",
                      hint="apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi "
                           "qemu-system-arm")
    b = BOARDS[board]
    work = workdir or Path(tempfile.mkdtemp(prefix="fz-target-"))
    prefix = "fzt"
    header = render_header(system, real=real, prefix=prefix)
    names = Names(prefix)
    stateful = f"{prefix}_state" in header
    n_in, n_out = len(system.inputs), len(system.outputs)
    rows = X.reshape(len(X), n_in) if n_in else np.zeros((len(X), 1))
    lits = ", ".join("{" + ", ".join(_literal(float(v), real) for v in row) + "}"
                     for row in rows) if len(rows) else "{0}"
    sub = {
        "@REAL@": f"{prefix}_real", "@ROWS@": str(max(len(rows), 1) if len(rows) else 0),
        "@NIN@": str(max(n_in, 1)), "@NOUT@": str(n_out), "@INPUTS@": lits,
        "@STATE@": f"{names.state} st; {names.init}(&st);" if stateful else "",
        "@CALL@": (f"{names.eval}(&st, fz_in[r], out)" if stateful
                   else f"{names.eval}(fz_in[r], out)"),
    }
    if not len(rows):
        sub["@ROWS@"] = "1"
    driver = DRIVER
    for k, v in sub.items():
        driver = driver.replace(k, v)
    if not len(rows):
        driver = driver.replace("r < 1UL", "r < 0UL")
    (work / "fz.h").write_text(header)
    (work / "driver.c").write_text(driver)
    (work / "startup.c").write_text(STARTUP)
    (work / "link.ld").write_text(LINKER.format(code0=b.code[0], code1=b.code[1],
                                                ram0=b.ram[0], ram1=b.ram[1]))
    elf = work / "fz.elf"
    cmd = [CC, "-std=gnu99", *b.cflags, opt, "-ffunction-sections", "-fdata-sections",
           "-fno-math-errno", "-nostartfiles", "-T", "link.ld", "driver.c", "startup.c",
           "-o", str(elf), "-Wl,--gc-sections", "--specs=nano.specs", "--specs=nosys.specs",
           "-lm"]
    proc = subprocess.run(cmd, cwd=work, capture_output=True, text=True)
    if proc.returncode != 0:
        raise FzError(f"the cross compiler failed:\n{proc.stderr.strip()[:3000]}",
                      hint="this is a fuzzydsl bug; please report it")
    return elf


def sizes(elf: Path) -> tuple[int, int, int]:
    """``.text``, ``.data``, ``.bss`` of an image (Berkeley format: text has rodata)."""
    out = subprocess.run([SIZE, str(elf)], capture_output=True, text=True, check=True).stdout
    text, data, bss = out.splitlines()[1].split()[:3]
    return int(text), int(data), int(bss)


def run(system: ir.System, X: np.ndarray, board: str = "mps2-an386", real: str = "float",
        timeout_s: float = 600.0, opt: str = "-Os") -> TargetRun:
    """Evaluate rows ``X`` (``(N, n_inputs)``, one time sequence) on the emulated board."""
    X = np.asarray(X, dtype=float).reshape(-1, len(system.inputs))
    with tempfile.TemporaryDirectory(prefix="fz-target-") as tmp:
        elf = build(system, X, board, real, Path(tmp), opt)
        text, data, bss = sizes(elf)
        cmd = [QEMU, "-M", BOARDS[board].machine, "-nographic", "-monitor", "none",
               "-serial", "none", "-semihosting-config", "enable=on,target=native",
               "-icount", f"shift={ICOUNT_SHIFT},align=off", "-kernel", str(elf)]
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s,
                                  stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            raise FzError(f"the emulated {board} did not finish within {timeout_s:g} s") from None
    # QEMU writes the semihosting console to its stderr
    lines = (proc.stdout + proc.stderr).splitlines()
    if proc.returncode != 0 or any(line.startswith("FAULT") for line in lines):
        raise FzError(f"the program failed on the emulated {board} (exit {proc.returncode}):\n"
                      + (proc.stdout + proc.stderr).strip()[:2000])
    per_tick = BOARDS[board].clock_hz * (2 ** ICOUNT_SHIFT) * 1e-9  # ticks per instruction
    idle = 0
    outs, counts = [], []
    for line in lines:
        parts = line.split()
        if parts and parts[0] == "I":
            idle = int(parts[1], 16)
        elif parts and parts[0] == "R":
            outs.append([_decode(w, real) for w in parts[1:-1]])
            counts.append((int(parts[-1], 16) - idle) / per_tick)
    if len(outs) != len(X):
        raise FzError(f"the emulated {board} printed {len(outs)} of {len(X)} rows:\n"
                      + (proc.stdout + proc.stderr)[-2000:])
    n_out = len(system.outputs)
    return TargetRun(np.asarray(outs, dtype=float).reshape(len(X), n_out),
                     np.asarray(counts, dtype=float), text, data, bss)


__all__ = ["BOARDS", "TargetRun", "build", "missing_tools", "run", "sizes"]
