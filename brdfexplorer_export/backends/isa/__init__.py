"""Instruction cost of .brdf files on GPUs, from the GPUs' own compilers, no GPU needed.

    isa_cost("brdfs/blinn_phong.brdf", "gfx1100")          # the whole BRDF()
    isa_cost(None, "sm_90", method="blinn_phong", lobe=True, n_mode="lane")
    isa_costs([Job(...), ...], "gfx1100")                   # many, one compiler run
    available_targets()                                      # {target: None or why not}

AMD targets (amd.py) compile the file's own GLSL with glslang and Mesa RADV's null
device; NVIDIA targets (nvidia.py) compile the CUDA C++ that glsl/emit/cuda.py prints
from the evaluator's tree with NVRTC and ptxas. A whole file is counted as a compute
program that reads L, V, N, X, Y per lane, calls BRDF and stores the result (so the
loads and stores are in its counts); a lobe alone (`lobe=True`) is the registry's
`lobe_<name>(c, n)` with n uniform (as from a slider) or per lane: on NVIDIA it is
kept in a `__noinline__` function and only that function is counted, on AMD (no
calls) the compute program less the same harness around `return c` (its index
math, loads and store), so both scopes are the lobe's own instructions. AMD code is
wave64 (RADV compiles compute at 64 lanes on every family here, as AMD's compilers
build pixel shaders); each report states its wave size (cost.FRAGMENT_WAVE).
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass, field

from ... import cache, lobes, parallel
from ...brdf import export
from ...brdf.file import load_file, loads_file
from ...errors import BrdfxError
from ...glsl import program
from ...glsl.emit import cuda
from . import amd, cost, nvidia

TARGETS = amd.TARGETS + nvidia.TARGETS
N_MODES = ("uniform", "lane")
LOBE_FUNCTION = "brdfx_lobe"
ENTRY = "brdfx_entry"
CYCLES_UNIT = ("clocks that 32 lanes keep one AMD SIMD or one NVIDIA SM sub-partition busy "
               "(see backends/isa/cost.py)")


@dataclass(frozen=True)
class Job:
    """One thing to count: a .brdf path, or a .brdf file's `text` (`source` then only
    names it in messages), or a registry method's exported file (method, lobe=False)
    or its lobe function alone (lobe=True); or any lobe's GLSL (`code` defining
    `float function(float c, float n)`, lobe=True; `method` then only names it), as
    the bench's coefficient deliveries and fitted lobes are."""
    source: str | None = None
    method: str | None = None
    lobe: bool = False
    n_mode: str = "uniform"
    code: str | None = None
    function: str | None = None
    text: str | None = None


@dataclass
class IsaReport:
    target: str
    compiler: str
    job: Job
    counts: dict
    registers: dict
    cycles: dict
    model: str
    assembly: str = ""
    stats: dict = field(default_factory=dict)   # the compiler's own statistics (RADV)

    def to_json(self) -> dict:
        j = self.job
        return {"file": j.source, "method": j.method, "lobe": j.lobe,
                "n_mode": j.n_mode if j.lobe else None, "wave_size": self.wave_size,
                "counts": self.counts, "registers": self.registers, "cycles": self.cycles}

    @property
    def wave_size(self) -> int:
        """The lanes of a wave as compiled (and as a fragment shader runs there)."""
        return cost.MODELS[self.target].wave


def available_targets() -> dict:
    """{target: None when it can be counted here, else the reason it cannot}."""
    why_amd = amd.missing()
    try:
        nvidia.tools()
        why_nv = None
    except nvidia.ToolMissing as exc:
        why_nv = str(exc)
    return {t: (why_amd if t in amd.TARGETS else why_nv) for t in TARGETS}


def check_target(target: str) -> None:
    if target not in TARGETS:
        raise BrdfxError(f"unknown target {target!r} (known: {', '.join(TARGETS)})")
    why = available_targets()[target]
    if why:
        raise BrdfxError(f"target {target} is not available: {why}")


def isa_cost(source=None, target="gfx1100", *, method=None, lobe=False,
             n_mode="uniform") -> IsaReport:
    return isa_costs([Job(source and os.fspath(source), method, lobe, n_mode)], target)[0]


def isa_costs(jobs, target: str) -> list[IsaReport]:
    """Reports for every job on target, in order. Compiles run side by side
    (parallel.jobs()) and are kept in the result cache under the compiled text, the
    target and the compilers' versions."""
    check_target(target)
    for j in jobs:
        if j.n_mode not in N_MODES:
            raise BrdfxError(f"n_mode must be one of {', '.join(N_MODES)}, not {j.n_mode!r}")
        if (j.source is None and j.text is None) == (j.method is None and j.code is None):
            raise BrdfxError("give a .brdf file or a method, not both or neither")
        if j.lobe and j.method is None and j.code is None:
            raise BrdfxError("a lobe alone needs a registry method (--method)")
        if (j.code is None) != (j.function is None) or (j.code is not None and not j.lobe):
            raise BrdfxError("lobe code needs its function name and lobe=True")
    if target in amd.TARGETS:
        return _amd(jobs, target)
    return _nvidia_all(jobs, target)


# ------------------------------------------------------------------ sources
def _file(j: Job):
    """The BrdfFile of a job that counts a whole file."""
    if j.text is not None:
        return loads_file(j.text, j.source)
    if j.source is not None:
        return load_file(j.source)
    m = _method(j.method)
    spec = export.ExportSpec(m.name, (m.name,), lobes.Delivery(mode=lobes.default_mode(m)))
    return export.build(spec)


def _method(name):
    try:
        return lobes.get(name)
    except KeyError as exc:
        raise BrdfxError(exc.args[0]) from None


def _lobe_code(j: Job) -> tuple[str, str]:
    """(GLSL of the lobe function with its helper blocks, function name)."""
    if j.code is not None:
        return j.code, j.function
    m = _method(j.method)
    g = m.glsl(m, lobes.Delivery(mode=lobes.default_mode(m)))
    return g.source, m.function_name


# ------------------------------------------------------------------ AMD
def _amd_glsl(j: Job) -> str:
    if j.lobe:
        code, fn = _lobe_code(j)
        return amd.lobe_glsl(code, fn, j.n_mode)
    bf = _file(j)
    program.from_file(bf)   # the evaluator's checks first: located errors
    return amd.file_glsl(bf.parameters, bf.shader)


def _compiled(target: str, version: str, texts, compile_all) -> dict:
    """{text: compiler result} for the distinct texts: from the result cache (keyed by
    the compilers' identity: version, files, environment), the rest by
    compile_all(texts) -> results (in order), which are then cached."""
    store = cache.store()
    got, todo = {}, []
    for t in dict.fromkeys(texts):
        hit = store.get("isa", (target, version, t))
        if hit is None:
            todo.append(t)
        else:
            got[t] = hit
    if todo:
        for t, r in zip(todo, compile_all(todo)):
            store.put("isa", (target, version, t), r)
            got[t] = r
    return got


def _amd_compile_all(texts, jobs, target) -> list:
    """glslang on every text, then RADV, both side by side (parallel.jobs())."""
    source = {t: j.source for t, j in zip(texts, jobs)}   # the harness: None

    def compile_all(todo):
        def spirv(t):
            try:
                return amd.spirv(t)
            except amd.CompileError as exc:
                raise BrdfxError(f"glslang refused the shader: {exc}",
                                 source.get(t)) from None
        modules = parallel.map_ordered(spirv, todo)
        # one RADV worker per run of modules (a worker's device set-up is paid once)
        runs = parallel.chunks(modules, parallel.jobs())
        try:
            return [r for rs in parallel.map_ordered(
                lambda m: amd.compile_many(m, target), runs) for r in rs]
        except (amd.CompileError, amd.ToolMissing) as exc:
            raise BrdfxError(str(exc)) from None
    return compile_all


# A lobe alone on AMD (no calls to count apart) is its program less the same harness
# around `return c`: the index math, the loads of c and the store are not the lobe's,
# as on NVIDIA, where the __noinline__ function alone is counted.
_IDENTITY = ("float brdfx_identity(float c, float n)\n{\n    return c;\n}\n",
             "brdfx_identity")


def _amd_counts(r: dict) -> dict:
    # the disassembly goes on past the program into its constant data (tables)
    insns = cost.amd_instructions(r["assembly"])[:r["stats"]["Instructions"]]
    return cost.count(insns, cost.amd_class)


def _amd(jobs, target) -> list[IsaReport]:
    texts = [_amd_glsl(j) for j in jobs]
    harness = {m: amd.lobe_glsl(*_IDENTITY, m) for m in sorted({j.n_mode for j in jobs
                                                                 if j.lobe})}
    version = amd.compiler_version()
    compiled = _compiled(target, amd.compiler_identity(), texts + list(harness.values()),
                         _amd_compile_all(texts, jobs, target))
    model = cost.MODELS[target]
    out = []
    for t, j in zip(texts, jobs):
        r = compiled[t]
        st = r["stats"]
        counts = _amd_counts(r)
        if j.lobe:
            base = _amd_counts(compiled[harness[j.n_mode]])
            counts = {k: max(0, counts[k] - base[k]) for k in cost.CLASSES}
            counts["total"] = sum(counts.values())
        regs = {"vgpr": st.get("VGPRs"), "sgpr": st.get("SGPRs"),
                "spilled_vgpr": st.get("Spilled VGPRs"), "spilled_sgpr": st.get("Spilled SGPRs")}
        out.append(IsaReport(target, version, j, counts, regs, model.cycles(counts),
                             model.source, r["assembly"], st))
    return out


# ------------------------------------------------------------------ NVIDIA
_KERNEL_FILE = """
extern "C" __global__ void brdfx_entry(const float *__restrict__ in, float *__restrict__ out)
{
    using namespace glsl;
    int i = blockIdx.x * blockDim.x + threadIdx.x;
    const float *p = in + 15 * i;
    vec3 r = brdfx_shader::state().%s(vec3{p[0], p[1], p[2]}, vec3{p[3], p[4], p[5]},
        vec3{p[6], p[7], p[8]}, vec3{p[9], p[10], p[11]}, vec3{p[12], p[13], p[14]});
    out[3 * i] = r.x;
    out[3 * i + 1] = r.y;
    out[3 * i + 2] = r.z;
}
"""
_KERNEL_LOBE = """
extern "C" __device__ __noinline__ float brdfx_lobe(float c%s)
{
    return brdfx_shader::state().%s(c, %s);
}
extern "C" __global__ void brdfx_entry(const float *__restrict__ in, float *__restrict__ out)
{
    int i = blockIdx.x * blockDim.x + threadIdx.x;
    out[i] = brdfx_lobe(in[2 * i]%s);
}
"""


def cuda_source(j: Job) -> tuple[str, str]:
    """(CUDA C++ of a job, the function whose SASS is counted)."""
    if j.lobe:
        code, fn = _lobe_code(j)
        text = ("analytic\n::begin parameters\nfloat n 1 256 100\n::end parameters\n"
                f"::begin shader\n{code}vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n"
                f"{{\n    return vec3({fn}(L.x, n));\n}}\n::end shader\n")
        brdf = program.loads(text, f"<lobe {j.method or fn}>")
        printer, device = cuda.translate_parts(brdf)
        lane = j.n_mode == "lane"
        n = "n" if lane else f"brdfx_shader::{printer.sym_name(brdf.program.globals[0])}"
        kernel = _KERNEL_LOBE % (", float n" if lane else "", printer.function_name(fn), n,
                                 ", in[2 * i + 1]" if lane else "")
        return cuda.header() + device + kernel, LOBE_FUNCTION
    brdf = program.from_file(_file(j))
    printer, device = cuda.translate_parts(brdf)
    return (cuda.header() + device + _KERNEL_FILE % printer.function_name("BRDF"), ENTRY)


def _nvidia_all(jobs, target) -> list[IsaReport]:
    sources = [cuda_source(j) for j in jobs]
    version = nvidia.compiler_version()
    where = {src: j.source for (src, _), j in zip(sources, jobs)}

    def compile_one(src):
        try:
            return nvidia.cubin(src, target)
        except nvidia.CompileError as exc:
            raise BrdfxError(f"the CUDA translation did not compile for {target}: "
                             f"{str(exc).strip()[:2000]}", where[src]) from None

    def compile_all(todo):
        # NVRTC and ptxas side by side; one nvdisasm run for all (its start-up is most
        # of its time)
        built = parallel.map_ordered(compile_one, todo)
        try:
            listings = nvidia.disassemble([code for code, _ in built], target)
        except nvidia.CompileError as exc:
            raise BrdfxError(f"nvdisasm failed for {target}: {str(exc).strip()[:2000]}") \
                from None
        return [(functions, regs) for functions, (_, regs) in zip(listings, built)]
    got = _compiled(target, nvidia.compiler_identity(), [src for src, _ in sources],
                    compile_all)
    return [_nvidia_report(j, target, got[src], fn, version)
            for (src, fn), j in zip(sources, jobs)]


def _nvidia_report(j: Job, target, compiled, fn, version) -> IsaReport:
    functions, regs = compiled
    sass = functions[fn]
    ops = cost.nvidia_instructions(sass)
    counts = cost.count(ops, cost.nvidia_class)
    model = cost.MODELS[target]
    # padding dropped, all but the label line it may carry (nvidia.disassemble)
    lines = [t.rpartition("\n")[0] if op.startswith("NOP") else t for op, t in sass]
    text = "\n".join(t for t in lines if t)
    # ptxas -v names the registers of kernels only; a called function's are the
    # highest register it touches (R0..Rk: k + 1)
    used = regs.get(fn) or 1 + max((int(r) for _, t in sass for r in _REG.findall(t)),
                                   default=-1)
    return IsaReport(target, version, j, counts, {"registers": used},
                     model.cycles(counts), model.source, text)


_REG = re.compile(r"\bR(\d+)\b")
