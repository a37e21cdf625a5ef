"""Instruction classes and the cost model that turns counts into cycles, per target.

Classes (every instruction falls in exactly one; `total` is their sum):
  alu     vector ALU, transcendentals excluded
  trans   NVIDIA MUFU; AMD v_exp, v_log, v_rcp, v_rsq, v_sqrt, v_sin, v_cos
  scalar  AMD s_* ALU; NVIDIA uniform-datapath U* instructions
  memory  loads and stores of buffers, constants and local memory
  branch  jumps, calls, returns, convergence barriers
  other   waits, clause markers, program end, special-register reads
NOP padding and the self-branch after the last EXIT/RET (alignment, never executed)
are not instructions of the program and are dropped.

Cycles are clocks that 32 lanes keep one unit busy: one AMD SIMD, or one NVIDIA SM
sub-partition (a quarter SM with its own scheduler). `issue` is the vector pipeline's
time (its issue slots, or its ALU rate where that is slower), `trans` the
transcendental unit's, `bound` the larger: the units work side by side.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

CLASSES = ("alu", "trans", "scalar", "memory", "branch", "other")

# ------------------------------------------------------------------ AMD
_AMD_TRANS = re.compile(r"v_(exp|log|rcp|rsq|sqrt|sin|cos)_")
_AMD_MEMORY = re.compile(r"(buffer|global|flat|scratch|ds|image|tbuffer)_|"
                         r"s_(load|buffer_load|store|buffer_store|scratch|dcache)")
_AMD_BRANCH = re.compile(r"s_(branch|cbranch|setpc|swappc|call)")
_AMD_OTHER = re.compile(r"s_(waitcnt|nop|endpgm|clause|delay_alu|sendmsg|inst_prefetch|"
                        r"code_end|barrier|sleep|setprio|denorm_mode|round_mode|"
                        r"ttracedata|icache_inv|waitcnt_depctr)")


_REPEATED = re.compile(r"\(then repeated (\d+) times\)")


def amd_instructions(assembly: str) -> list[str]:
    """The instruction lines of RADV's disassembly (labels and blank lines dropped;
    ACO writes a run of identical instructions once, then "(then repeated N times)")."""
    out = []
    for line in assembly.splitlines():
        text = line.split(";", 1)[0].strip()
        again = _REPEATED.fullmatch(text)
        if again and out:
            out += [out[-1]] * int(again.group(1))
        elif text and not text.endswith(":"):
            out.append(text)
    return out


def amd_class(text: str) -> str:
    op = text.split()[0]
    if _AMD_OTHER.match(op):
        return "other"
    if _AMD_MEMORY.match(op):
        return "memory"
    if _AMD_BRANCH.match(op):
        return "branch"
    if op.startswith("s_"):
        return "scalar"
    if _AMD_TRANS.match(op):
        return "trans"
    return "alu"


# ------------------------------------------------------------------ NVIDIA
_NV_MEMORY = frozenset("LDG STG LD ST LDL STL LDS STS LDC ULDC ATOM ATOMG ATOMS RED LDSM "
                       "LDGSTS TEX TLD TLD4 SULD SUST".split())
_NV_BRANCH = frozenset("BRA BRX JMP JMX CALL RET EXIT BSSY BSYNC WARPSYNC BREAK BMOV KILL "
                       "BPT".split())
_NV_OTHER = frozenset("S2R CS2R S2UR DEPBAR BAR MEMBAR ERRBAR CCTL NANOSLEEP YIELD "
                      "VOTEU".split())


def nvidia_instructions(sass: list) -> list[str]:
    """Opcodes of one function's SASS [(opcode, text)], padding dropped."""
    ops = [op for op, _ in sass if not op.startswith("NOP")]
    while len(ops) >= 2 and ops[-1].startswith("BRA") and \
            ops[-2].split(".")[0] in ("EXIT", "RET"):
        ops.pop()   # the self-branch after the end
    return ops


def nvidia_class(op: str) -> str:
    base = op.split(".")[0]
    if base == "MUFU":
        return "trans"
    if base in _NV_MEMORY:
        return "memory"
    if base in _NV_BRANCH:
        return "branch"
    if base in _NV_OTHER:
        return "other"
    if base.startswith("U"):
        return "scalar"
    return "alu"


def count(items, classify) -> dict:
    c = dict.fromkeys(CLASSES, 0)
    for x in items:
        c[classify(x)] += 1
    c["total"] = sum(c[k] for k in CLASSES)
    return c


# ------------------------------------------------------------------ cost models
@dataclass(frozen=True)
class Model:
    """Clocks per 32 lanes: a vector ALU instruction on its pipe, a transcendental on
    its unit, a transcendental on the vector pipe (its issue slot, or all of it where
    there is no separate unit), and any instruction on the scheduler (0: not limiting),
    for programs compiled at `wave` lanes (what the counts here are: RADV compiles
    compute in wave64 on every AMD family, NVIDIA's warp is 32)."""
    alu: float
    trans: float
    trans_on_vector: float
    issue: float
    source: str
    wave: int = 32

    def cycles(self, c: dict) -> dict:
        vector = c["alu"] * self.alu + c["trans"] * self.trans_on_vector
        issue = max(vector, c["total"] * self.issue)
        trans = c["trans"] * self.trans
        return {"issue": issue, "trans": trans, "bound": max(issue, trans)}


_CUDA_GUIDE = ("CUDA C++ Programming Guide, Arithmetic Instructions table: results per "
               "clock per SM")
MODELS = {
    # 64 FP32/clk/SM on 7.5 -> 16 lanes per sub-partition: 2 clk per warp; SFU 16/SM
    # -> 4 per sub-partition: 8 clk per warp (its own pipe); the sub-partition's
    # scheduler issues one warp instruction per clock.
    "sm_75": Model(2.0, 8.0, 0.0, 1.0, _CUDA_GUIDE + ": FP32 64, SFU 16 (7.5)"),
    # 128 FP32/clk/SM on 8.6, 8.9, 9.0: 1 clk per warp; SFU 16/SM: 8 clk per warp.
    "sm_86": Model(1.0, 8.0, 0.0, 1.0, _CUDA_GUIDE + ": FP32 128, SFU 16 (8.6)"),
    "sm_89": Model(1.0, 8.0, 0.0, 1.0, _CUDA_GUIDE + ": FP32 128, SFU 16 (8.9)"),
    "sm_90": Model(1.0, 8.0, 0.0, 1.0, _CUDA_GUIDE + ": FP32 128, SFU 16 (9.0)"),
    # RDNA3 in wave64 (what RADV compiles here): ROCm Compute Profiler, RDNA "Workgroup
    # processor" page: "Navi3 / RDNA3-class CUs sustain up to 128 V_FMA_F32 ops per
    # cycle per CU in wave64 mode". A CU has two SIMD32s, so a wave64 VALU instruction
    # issues in one clock per SIMD: 0.5 clk per 32 lanes (in wave32 without VOPD
    # pairing it would be 1). Transcendentals at a quarter rate on their own unit
    # beside the VALU (AMD RDNA3 ISA guide), through the VALU's issue slot.
    "gfx1100": Model(0.5, 4.0, 0.5, 0.0,
                     "AMD RDNA3, wave64: VALU 64 lanes/clk per SIMD (ROCm: 128 FP32 FMA "
                     "per CU per clock in wave64), transcendental unit 1/4 rate", 64),
    # RDNA2 / RDNA1: a wave64 VALU instruction takes two passes of the SIMD32 (1 clk
    # per 32 lanes); quarter-rate transcendentals taken on the VALU (LLVM's AMDGPU
    # scheduling model gives them 4 passes; RDNA3 is the first with a separate unit).
    "gfx1030": Model(1.0, 4.0, 4.0, 0.0,
                     "AMD RDNA2, wave64: VALU 32 lanes/clk per SIMD, transcendentals 1/4 "
                     "rate on it", 64),
    "gfx1010": Model(1.0, 4.0, 4.0, 0.0,
                     "AMD RDNA1, wave64: VALU 32 lanes/clk per SIMD, transcendentals 1/4 "
                     "rate on it", 64),
    # GCN5: SIMD16, a wave64 instruction takes 4 clocks (2 per 32 lanes); quarter-rate
    # transcendentals 16 clocks per wave64 (8 per 32 lanes), on the same VALU.
    "gfx900": Model(2.0, 8.0, 8.0, 0.0,
                    "AMD GCN5 (Vega ISA guide): SIMD16, 4 clk per wave64, transcendentals "
                    "1/4 rate", 64),
}

# The wave a BRDF Explorer fragment shader gets (an OpenGL pixel shader): GCN runs
# wave64 only; on RDNA, AMD's compiler builds pixel shaders in wave64 and the other
# stages in wave32 (LLVM AMDGPU's amdpal test for gfx1010: "Check that PS is wave64",
# VS/GS/HS/CS wave32), so the wave64 counts here are what a fragment shader runs.
FRAGMENT_WAVE = {**{t: 32 for t in ("sm_75", "sm_86", "sm_89", "sm_90")},
                 **{t: 64 for t in ("gfx1100", "gfx1030", "gfx1010", "gfx900")}}
