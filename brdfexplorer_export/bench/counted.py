"""Cost counted, not timed: by the GPUs' own compilers (backends/isa) or by the
project's static op count (glsl.opcount), for `bench`, `select` and `fit`.

Targets and scopes:
- a GPU compiler target (gfx1100, sm_90, ...): backends/isa's modelled cycles
  (backends/isa/cost.py) of the lobe function alone with n from a uniform, as BRDF
  Explorer's slider gives it (`lobe_costs`), or of the variant's whole exported file
  (`file_costs`: what a scene runs, loads, normalize and 1/N.L included);
- "opcount": the project's own count of the lobe's GLSL, no GPU compiler involved: ALU
  = every counted operation but transcendentals, divisions and square roots, which go
  to the special-function unit (SFU).

The regime says which cycles rank: "trans" (the default) the bound of the vector pipe
and the transcendental unit (backends/isa's "bound"; for opcount max(ALU, 4 x SFU),
the SFU at a quarter of the FP32 rate as on AMD), "issue" one slot per instruction
(backends/isa's "issue"; for opcount ALU + SFU).

Every entry has the same shape: {"vs_pow": cycles / pow's cycles on the same target
and scope, "tie": the model's resolution (one vector ALU instruction's cycles on that
target, e.g. half a cycle on gfx1100 in wave64; one op for opcount) / pow's cycles,
"cycles", ...}.
"""
from __future__ import annotations

from .. import parallel
from ..backends import isa
from ..backends.isa import cost
from ..brdf import export
from ..errors import BrdfxError
from ..analysis.variants import Variant

POW = Variant("blinn_phong")
RESOLUTION_CYCLES = 1.0     # opcount's: one operation
REGIMES = ("issue", "trans")
OPCOUNT = "opcount"
OPCOUNT_SFU_RATE = 4
_ISA_CYCLES = {"trans": "bound", "issue": "issue"}
_SFU_KINDS = ("transcendental", "div_rcp", "sqrt_rsqrt")


def check_regime(regime: str) -> None:
    if regime not in REGIMES:
        raise BrdfxError(f"unknown regime {regime!r} (choose from {', '.join(REGIMES)})")


def job(v: Variant, n_mode: str = "uniform") -> isa.Job:
    return isa.Job(method=v.id, lobe=True, n_mode=n_mode, code=v.glsl(),
                   function=v.function_name)


def file_job(v: Variant) -> isa.Job:
    return isa.Job(source=f"<{v.id}>", text=export.render(v.spec()))


def lobe_costs(variants: list[Variant], target: str,
               regime: str = "trans") -> dict[str, dict]:
    """{variant id: entry} of the lobe function alone on target (GPU or opcount)."""
    if target == OPCOUNT:
        return _opcount_costs(variants, regime)
    return _isa_entries(variants, [job(v) for v in [POW] + list(variants)], target, regime)


def costs_on(variants: list[Variant], targets, regime: str = "trans",
             whole_files: bool = False) -> dict[str, dict[str, dict]]:
    """{target: {variant id: entry}} on every counted target, the targets side by side
    (each waits on its compilers' processes); whole_files: each variant's exported file
    rather than its lobe (opcount counts the lobe alone)."""
    def one(target):
        if whole_files and target != OPCOUNT:
            return file_costs(variants, target, regime)
        return lobe_costs(variants, target, regime)
    return dict(zip(targets, parallel.map_ordered(one, list(targets))))


def file_costs(variants: list[Variant], target: str, regime: str) -> dict[str, dict]:
    """{variant id: entry} of each variant's whole exported file on a GPU target."""
    return _isa_entries(variants, [file_job(v) for v in [POW] + list(variants)], target,
                        regime)


def _ratios(cycles: float, pow_cycles: float, target: str) -> tuple[float, float]:
    """(vs_pow, tie) of a count against pow's on the same target and scope."""
    if pow_cycles <= 0:
        raise BrdfxError(f"{target}: pow counted as {pow_cycles} cycles")
    step = cost.MODELS[target].alu if target in cost.MODELS else RESOLUTION_CYCLES
    return cycles / pow_cycles, step / pow_cycles


def _isa_entries(variants, jobs, target: str, regime: str) -> dict[str, dict]:
    """Entries from one compiler run of jobs (pow's first, then the variants')."""
    check_regime(regime)
    key = _ISA_CYCLES[regime]
    reports = isa.isa_costs(jobs, target)
    out = {}
    for v, r in zip(variants, reports[1:]):
        vs_pow, tie = _ratios(r.cycles[key], reports[0].cycles[key], target)
        out[v.id] = {"cycles": r.cycles[key], "issue": r.cycles["issue"],
                     "trans": r.cycles["trans"], "vs_pow": vs_pow, "counts": r.counts,
                     "registers": r.registers, "tie": tie}
    return out


def opcount(v: Variant) -> tuple[int, int]:
    """(ALU, SFU) operations of the variant's lobe function, by glsl.opcount."""
    from ..analysis.accuracy import NumpyLobe
    from ..glsl.opcount import op_counts
    counts = op_counts(NumpyLobe._program(v.glsl(), v.function_name), v.function_name)
    sfu = sum(counts[k] for k in _SFU_KINDS)
    alu = sum(n for k, n in counts.items()
              if k not in _SFU_KINDS and k not in ("branch", "loops_unbounded"))
    return alu, sfu


def _opcount_costs(variants, regime: str) -> dict[str, dict]:
    check_regime(regime)

    def cycles(alu, sfu):
        return float(alu + sfu if regime == "issue" else max(alu, sfu * OPCOUNT_SFU_RATE))
    pow_cycles = cycles(*opcount(POW))
    out = {}
    for v in variants:
        alu, sfu = opcount(v)
        vs_pow, tie = _ratios(cycles(alu, sfu), pow_cycles, OPCOUNT)
        out[v.id] = {"cycles": cycles(alu, sfu), "alu": alu, "sfu": sfu,
                     "vs_pow": vs_pow, "tie": tie}
    return out
