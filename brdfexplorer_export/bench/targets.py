"""Where cost is judged: the one reading of every `--target` (bench, select, export
--auto, fit, isa).

Names (argparse checks them against NAMES, listed in each command's --help):
- timed: `llvmpipe` (Mesa's software GL on the CPU), `gpu` (an EGL GPU device), `numpy`
  (the project's NumPy GLSL evaluator) -- ns per evaluation, relative to pow timed in
  the same rounds (bench/timing.py);
- counted: `opcount` (the project's static op count of the GLSL) and the GPU compiler
  targets (gfx*: glslang + Mesa RADV/ACO; sm_*: NVRTC + ptxas) -- modelled cycles,
  relative to pow counted the same way (bench/counted.py);
- `all`: llvmpipe and every GPU compiler target available here.

Every command: --target is repeatable; without it, cost is judged on every GPU compiler
target available here (llvmpipe, with a note saying why, when there is none). The
regime of counted cycles is REGIME_DEFAULT everywhere (`--regime`).
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from ..backends import isa
from ..errors import BrdfxError
from .counted import OPCOUNT, REGIMES, check_regime  # noqa: F401 (one door)

TIMED = ("llvmpipe", "gpu", "numpy")
GPU = isa.TARGETS
ALL = "all"
NAMES = TIMED + (OPCOUNT,) + GPU + (ALL,)
REGIME_DEFAULT = "trans"

HELP = ("where cost is judged (repeatable): timed on llvmpipe (Mesa, the CPU), gpu (an "
        "EGL GPU device) or numpy (the NumPy GLSL evaluator); counted by opcount (the "
        f"project's static count) or a GPU compiler target ({', '.join(GPU)}); all: "
        "llvmpipe and every GPU compiler target available here. Default: every GPU "
        "compiler target available here (llvmpipe when there is none)")
REGIME_HELP = ("counted targets: trans (bound by the busier of the ALU and the "
               "special-function unit; default) or issue (every instruction one slot)")


@dataclass(frozen=True)
class Targets:
    """The targets of one command, in the order asked, `all` expanded, no repeats."""
    names: tuple[str, ...]
    note: str | None = None        # why the default fell back to llvmpipe

    @property
    def timed(self) -> tuple[str, ...]:
        return tuple(t for t in self.names if t in TIMED)

    @property
    def counted(self) -> tuple[str, ...]:
        return tuple(t for t in self.names if t not in TIMED)

    @property
    def gpu(self) -> tuple[str, ...]:
        return tuple(t for t in self.names if t in GPU)

    def __iter__(self):
        return iter(self.names)

    def __len__(self):
        return len(self.names)


def is_timed(target: str) -> bool:
    return target in TIMED


def compiler(target: str) -> str:
    """Who produces the target's figure, in words."""
    if target == "llvmpipe":
        return "Mesa llvmpipe (GLSL 4.30 compute shaders), timed"
    if target == "gpu":
        return "an EGL GPU device (GLSL 4.30 compute shaders), timed"
    if target == "numpy":
        return "the project's NumPy GLSL evaluator, timed"
    if target == OPCOUNT:
        return "the project's static op count (glsl/opcount.py), counted"
    if target.startswith("gfx"):
        return "glslang + Mesa RADV/ACO (null device), counted"
    return "NVRTC + ptxas (CUDA C++ printed from the GLSL), counted"


def kind(target: str, whole_files: bool = False) -> str:
    """How a target's cost figure was obtained, in words (timed or counted, of what)."""
    if target in TIMED:
        return "timed, the lobe alone"
    if target == OPCOUNT:
        return "counted by the project's static op count, the lobe alone"
    scope = "the whole exported file" if whole_files else "the lobe alone"
    return f"counted from the compiler (modelled cycles), {scope}"


ISA_HINT = 'pip install ".[isa]"'


def available_gpus() -> tuple[tuple[str, ...], str]:
    """(the GPU compiler targets that can be counted here, why the others cannot: each
    missing tool once, and one install hint for the pip packages, ISA_HINT)."""
    avail = isa.available_targets()
    reasons = sorted({re.sub(r"\s*\(pip install [^)]*\)", "", w) for w in avail.values()
                      if w})
    pip = any("pip install" in w for w in avail.values() if w)
    why = "; ".join(reasons) + (f" ({ISA_HINT})" if pip else "")
    return tuple(t for t in GPU if avail[t] is None), why


def parse(values, *, allowed=NAMES, one_timed: bool = False,
          default_timed: str | None = None) -> Targets:
    """The Targets of --target's values (None or empty: the default).

    allowed: the names the command takes (a command without timing, `isa`, takes GPU
    targets only); one_timed: at most one timed target (bench's tables are of one);
    default_timed: a timed target the command always has (bench times on llvmpipe
    unless told another). An asked GPU target that cannot be counted here is an error."""
    values = list(values or ())
    for t in values:
        if t not in allowed:
            raise BrdfxError(f"unknown target {t!r} (choose from {', '.join(allowed)})")
    note = None
    names: list[str] = []
    if not values or ALL in values:
        gpus, why = available_gpus()
        if ALL in values and "llvmpipe" in allowed:
            names.append("llvmpipe")
        names += gpus
        if not gpus:
            if "llvmpipe" not in allowed:
                raise BrdfxError(f"no GPU compiler target is available here ({why})")
            note = (f"no GPU compiler target is available ({why}); judging cost on "
                    "llvmpipe")
            names.append("llvmpipe")
    for t in values:
        if t == ALL:
            continue
        if t in GPU:
            isa.check_target(t)
        names.append(t)
    names = list(dict.fromkeys(names))
    timed = [t for t in names if t in TIMED]
    if one_timed and len(timed) > 1:
        raise BrdfxError(f"one timed target at a time, not {', '.join(timed)}")
    if default_timed and not timed:
        names.insert(0, default_timed)
    return Targets(tuple(names), note)
