"""Flash and RAM of every system in ``rules/`` on a Cortex-M4F: ``.text/.data/.bss``.

For each generated header (float and double builds) this compiles one object with Debian's
``gcc-arm-none-eabi`` (``-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -Os``)
and prints ``arm-none-eabi-size`` of it (Berkeley: ``text`` includes read-only data such as
``static const`` tables). ``linked`` is the flash the controller adds to a newlib-nano
firmware image (``--gc-sections``), i.e. with the libm functions it pulls in (``expf`` ...):
the size of an image whose ``main`` calls ``PREFIX_eval`` minus one whose ``main`` does not.

Run: ``python benchmarks/c_sizes.py`` (needs ``apt-get install gcc-arm-none-eabi
libnewlib-arm-none-eabi``).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from fuzzydsl.backends.c.regenerate import REPO, expected

CC = "arm-none-eabi-gcc"
SIZE = "arm-none-eabi-size"
FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion",
         "-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-Os",
         "-ffunction-sections", "-fdata-sections"]
LINK = ["--specs=nano.specs", "--specs=nosys.specs", "-Wl,--gc-sections"]


def _size(path: Path) -> tuple[int, int, int]:
    out = subprocess.run([SIZE, str(path)], capture_output=True, text=True, check=True).stdout
    text, data, bss = out.splitlines()[1].split()[:3]
    return int(text), int(data), int(bss)


def measure(header: str, tmp: Path) -> dict[str, object]:
    """Object sizes and linked flash of one header."""
    prefix = re.search(r"#define (\w+)_FORMAT_VERSION", header)
    assert prefix is not None
    upper = prefix.group(1)
    lower = re.search(r"void (\w+)_eval\(", header)
    assert lower is not None
    name = lower.group(1)
    stateful = f"{name}_state" in header
    (tmp / "h.h").write_text(header)
    (tmp / "obj.c").write_text(f'#define {upper}_API\n#include "h.h"\n')
    subprocess.run([CC, *FLAGS, "-c", "obj.c", "-o", "obj.o"], cwd=tmp, check=True)
    text, data, bss = _size(tmp / "obj.o")
    call = (f"{name}_state st; {name}_init(&st); {name}_eval(&st, in, out);" if stateful
            else f"{name}_eval(in, out);")
    n_in = re.search(rf"#define {upper}_N_INPUTS (\d+)", header)
    n_out = re.search(rf"#define {upper}_N_OUTPUTS (\d+)", header)
    assert n_in and n_out
    decl = (f"static volatile {name}_real vin[{max(int(n_in.group(1)), 1)}];"
            f" static volatile {name}_real vout[{n_out.group(1)}];")
    use = (f"{name}_real in[{max(int(n_in.group(1)), 1)}]; {name}_real out[{n_out.group(1)}];"
           f" unsigned i; for (i = 0; i < sizeof in / sizeof in[0]; ++i) in[i] = vin[i];"
           f" {call} for (i = 0; i < sizeof out / sizeof out[0]; ++i) vout[i] = out[i];")
    (tmp / "with.c").write_text(f'#include "h.h"\n{decl}\nint main(void) {{ {use} return 0; }}\n')
    (tmp / "without.c").write_text(
        f'#include "h.h"\n{decl}\nint main(void) {{ vout[0] = vin[0]; return 0; }}\n')
    for stem in ("with", "without"):
        subprocess.run([CC, *FLAGS, *LINK, f"{stem}.c", "-o", f"{stem}.elf", "-lm"], cwd=tmp,
                       check=True, capture_output=True)
    linked = _size(tmp / "with.elf")[0] - _size(tmp / "without.elf")[0]
    return {"text": text, "data": data, "bss": bss, "linked": linked}


def main() -> int:
    if shutil.which(CC) is None or shutil.which(SIZE) is None:
        print("arm-none-eabi-gcc not found: apt-get install gcc-arm-none-eabi "
              "libnewlib-arm-none-eabi", file=sys.stderr)
        return 1
    print(f"{'header':40s} {'.text':>7s} {'.data':>6s} {'.bss':>5s} {'linked':>7s}")
    with tempfile.TemporaryDirectory() as tmp:
        for path, text in expected().items():
            m = measure(text, Path(tmp))
            print(f"{str(path.relative_to(REPO)):40s} {m['text']:7d} {m['data']:6d} "
                  f"{m['bss']:5d} {m['linked']:7d}")
        # the paper's controller with exact centroids (derived from rules/cr3/flc.fz)
        import fuzzydsl
        from fuzzydsl.backends.c import render_header
        from fuzzydsl.interop import with_integration

        flc = with_integration(fuzzydsl.load(str(REPO / "rules/cr3/flc.fz")), "exact")
        for real in ("float", "double"):
            m = measure(render_header(flc, real=real, prefix="cr3_flc"), Path(tmp))
            print(f"{'cr3/flc.fz exact (' + real + ')':40s} {m['text']:7d} {m['data']:6d} "
                  f"{m['bss']:5d} {m['linked']:7d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
