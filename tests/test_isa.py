"""GPU instruction counts: the CUDA printer, the AMD and NVIDIA compile paths, the model.

The compilers are optional (`pip install ".[isa]"`, Debian mesa-vulkan-drivers and
glslang-tools): without them these tests skip with the reason, unless BRDFX_REQUIRE_ISA
is set (CI), which turns the skip into a failure. Compiles are cached per session.
"""
import glob
import json
import os
import re
import subprocess
import sys

import pytest

from brdfexplorer_export.backends import isa
from brdfexplorer_export.backends.isa import amd, cost, nvidia
from brdfexplorer_export.brdf.file import load_file
from brdfexplorer_export.glsl import program
from brdfexplorer_export.glsl.emit import cuda

HERE = os.path.dirname(__file__)
BRDFS = sorted(glob.glob(os.path.join(HERE, "..", "brdfs", "*.brdf")))
CORPUS = sorted(glob.glob(os.path.join(HERE, "glsl_corpus", "*.brdf")))
REF = os.environ.get("BRDFX_REFERENCE_BRDFS")
NAMED = ("blinn_phong", "paper_combined", "octave_power", "schlick", "spherical_gaussian")


def need(target):
    why = isa.available_targets()[target]
    if why:
        if os.environ.get("BRDFX_REQUIRE_ISA", "") not in ("", "0"):
            pytest.fail(f"BRDFX_REQUIRE_ISA is set but {target} is unavailable: {why}")
        pytest.skip(f"{target} unavailable: {why}")


# ------------------------------------------------------------------ CUDA printer
def _files():
    files = BRDFS + CORPUS
    if REF:
        ref = sorted(glob.glob(os.path.join(REF, "*.brdf")))
        assert len(ref) == 40, f"expected BRDF Explorer's 40 files in {REF}"
        files += ref
    return files


def test_every_file_translates_and_compiles_for_sm_90():
    """brdfs/, the evaluator's corpus and (BRDFX_REFERENCE_BRDFS) BRDF Explorer's 40
    files, each in its own namespace of one translation unit with its own kernel, through
    NVRTC and ptxas: every kernel must come out with code."""
    need("sm_90")
    # files share a unit until their tables fill half of the 64 KiB constant bank
    units, size = [[]], 0
    for path in _files():
        brdf = program.load(path)
        table = sum(4 * s.type.array * max(1, s.type.element().components)
                    for s in brdf.program.globals if s.type.array is not None)
        if units[-1] and size + table > 32768:
            units.append([])
            size = 0
        units[-1].append((path, brdf))
        size += table
    k = 0
    for unit in units:
        parts, kernels, names = [cuda.header()], [], []
        for path, brdf in unit:
            printer, code = cuda.translate_parts(brdf, f"f{k}")
            parts.append(code)
            kernels.append(f'extern "C" __global__ void k{k}(float *o) {{ glsl::vec3 r = '
                           f'f{k}::state().{printer.function_name("BRDF")}(glsl::vec3{{o[0], '
                           f'o[1], o[2]}}, glsl::vec3{{o[3], o[4], o[5]}}, glsl::vec3{{0, 0, 1}}, '
                           f'glsl::vec3{{1, 0, 0}}, glsl::vec3{{0, 1, 0}}); '
                           f'o[0] = r.x + r.y + r.z; }}\n')
            names.append((f"k{k}", path))
            k += 1
        functions, _ = nvidia.sass("".join(parts + kernels), "sm_90")
        for name, path in names:
            # a kernel that did not call BRDF would be a load, a store and an exit
            assert len(cost.nvidia_instructions(functions[name])) > 6, path


def test_cuda_translation_structure():
    """Renaming and dialect rules that C++ needs: a user function named like a built-in,
    a local shadowing in its own initializer, ^^, a written global, a swizzle store."""
    text = """analytic
::begin parameters
float k 0 1 0.5
::end parameters
::begin shader
float g = 1.0;
float dot(float a) { return a * 2.0; }
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    float k2 = k;
    { float k2 = k2 + 1.0; g = k2; }
    vec3 v = L;
    v.zx = V.xy;
    bool b = (L.x > 0.0) ^^ (V.x > 0.0);
    return b ? v * dot(g) : vec3(pow(L.x, 2.0));
}
::end shader
"""
    _, code = cuda.translate_parts(program.loads(text))
    # every user name has the prefix: no header's name (glsl::dot here) can clash
    assert "float s_dot(float s_a)" in code and "s_dot(s_g)" in code
    assert "float s_k2_1 = s_k2 + 1.0f;" in code                   # GLSL's scope rule
    assert "bool(s_L.x > 0.0f) != bool(s_V.x > 0.0f)" in code
    assert "    float s_g = 1.0f;" in code                          # per-thread member
    assert "glsl::swizzle_ref<2, 0>(s_v) = glsl::swizzle<0, 1>(s_V);" in code
    assert "glsl::sq_(s_L.x)" in code                               # pow(x, 2) = x * x
    assert "__constant__ float s_k;" in code


# ------------------------------------------------------------------ NVIDIA counts
def test_pow_on_sm_90_is_a_few_instructions():
    """pow(c, n) with n per lane: log2, multiply, exp2 (and the return, with at most
    one move of the subroutine's calling convention)."""
    need("sm_90")
    r = isa.isa_cost(None, "sm_90", method="blinn_phong", lobe=True, n_mode="lane")
    assert 3 <= r.counts["total"] <= 5, r.assembly
    assert "RET" in r.assembly and r.counts["branch"] == 1
    assert r.counts["trans"] == 2 and "MUFU.LG2" in r.assembly and "MUFU.EX2" in r.assembly
    assert r.cycles["bound"] == r.cycles["trans"] == 16.0   # 2 MUFU at 8 clocks


def test_lobe_n_uniform_reads_the_constant_bank_on_sm_90():
    need("sm_90")
    r = isa.isa_cost(None, "sm_90", method="schlick", lobe=True, n_mode="uniform")
    assert r.counts["memory"] >= 1 and "c[" in r.assembly
    assert r.counts["trans"] == 1   # the division's reciprocal


# ------------------------------------------------------------------ AMD counts
def _independent_glsl(bf):
    """A wrapper written apart from amd.py: BRDF Explorer's loose uniforms (glslang -R
    gathers them), inputs as vec4 records, a vec4 output."""
    uni = "".join(f"uniform {dict(float='float', bool='bool', color='vec3')[p.kind]} {p.name};\n"
                  for p in bf.parameters)
    return ("#version 450\nlayout(local_size_x = 64) in;\n"
            "layout(std430, binding = 1) readonly buffer In { vec4 rec[]; };\n"
            "layout(std430, binding = 2) writeonly buffer Out { vec4 res[]; };\n" + uni
            + bf.shader + "\nvoid main() {\n    uint i = 5u * gl_GlobalInvocationID.x;\n"
            "    res[gl_GlobalInvocationID.x] = vec4(BRDF(rec[i].xyz, rec[i + 1u].xyz, "
            "rec[i + 2u].xyz, rec[i + 3u].xyz, rec[i + 4u].xyz), 1.0);\n}\n")


def test_gfx1100_counts_match_an_independent_wrapper():
    need("gfx1100")
    paths = [os.path.join(HERE, "..", "brdfs", f"{m}.brdf") for m in NAMED]
    reports = isa.isa_costs([isa.Job(p) for p in paths], "gfx1100")
    spirvs = [amd.spirv(_independent_glsl(load_file(p))) for p in paths]
    for p, r, other in zip(paths, reports, amd.compile_many(spirvs, "gfx1100")):
        n = other["stats"]["Instructions"]
        c = cost.count(cost.amd_instructions(other["assembly"])[:n], cost.amd_class)
        assert c["trans"] == r.counts["trans"], p
        vector = r.counts["alu"] + r.counts["trans"]
        assert abs((c["alu"] + c["trans"]) - vector) <= 4, (p, c, r.counts)
        assert 30 <= vector <= 90, (p, r.counts)   # a BRDF, not an empty program


# ACO takes about 15 s of CPU per file with four 1000-entry tables; these four repeat
# tables compiled here in another file: paper_combined_wide has paper_cubic_wide's
# and paper_rational_wide's four (and runs both lobes), paper_cubic_monomial has
# paper_combined_monomial's, and compare_wide is those of paper_combined_wide and
# beaudoin_guardado_wide together, with the lobes of compare.brdf (the largest
# program, its tables at 256 entries). All four still go through NVRTC and ptxas
# (test_every_file_translates_and_compiles_for_sm_90) and, as GLSL ES, through
# glslang (test_glsles.py).
GFX1100_SAME_TABLES = {"paper_cubic_wide.brdf", "paper_rational_wide.brdf",
                       "paper_combined_monomial.brdf", "compare_wide.brdf"}


def test_gfx1100_every_brdfs_file():
    need("gfx1100")
    files = [p for p in BRDFS if os.path.basename(p) not in GFX1100_SAME_TABLES]
    assert len(files) == len(BRDFS) - len(GFX1100_SAME_TABLES)
    tables = lambda p: set(re.findall(r"const float \w+\[\d+\] = [^;]*;", open(p).read()))
    kept = set().union(*map(tables, files))
    for p in set(BRDFS) - set(files):          # every table they hold is compiled here
        assert tables(p) and tables(p) <= kept, p
    reports = isa.isa_costs([isa.Job(p) for p in files], "gfx1100")
    by = {os.path.basename(r.job.source): r for r in reports}
    for r in reports:
        assert r.counts["total"] == r.stats["Instructions"]
        assert r.registers["spilled_vgpr"] == 0
    # pow is log2, multiply, exp2 on RDNA3: as cheap as the cheapest approximation
    # and cheaper than the paper's combined function with its table
    bp = by["blinn_phong.brdf"].cycles["bound"]
    assert bp < by["paper_combined.brdf"].cycles["bound"]
    assert by["blinn_phong.brdf"].counts["trans"] == 4   # rsq, log, exp, rcp


def test_radv_family_per_target():
    """RADV_FORCE_FAMILY takes effect per target (one worker per family)."""
    need("gfx900")
    spv = amd.spirv(amd.lobe_glsl("float f(float c, float n) { return pow(c, n); }\n",
                                  "f", "lane"))
    for target, name in (("gfx1100", "GFX1100"), ("gfx900", "VEGA10")):
        assert name in amd.compile_many([spv], target)[0]["device"]


# ------------------------------------------------------------------ model, CLI
def test_cost_model_rules():
    c = {"alu": 40, "trans": 10, "scalar": 0, "memory": 0, "branch": 0, "other": 0,
         "total": 50}
    # RDNA3 in wave64: a VALU instruction is half a clock per 32 lanes (128 FMA/CU/clk)
    assert cost.MODELS["gfx1100"].cycles(c) == {"issue": 25, "trans": 40, "bound": 40}
    assert {t: m.wave for t, m in cost.MODELS.items()} == cost.FRAGMENT_WAVE
    assert cost.MODELS["gfx1030"].cycles(c) == {"issue": 80, "trans": 40, "bound": 80}
    assert cost.MODELS["sm_90"].cycles(c) == {"issue": 50, "trans": 80, "bound": 80}
    assert cost.MODELS["sm_75"].cycles(c)["issue"] == 80     # FP32 at half rate
    assert cost.amd_class("v_exp_f32_e32 v1, v1") == "trans"
    assert cost.amd_class("s_buffer_load_b32 s0, s[8:11], null") == "memory"
    assert cost.nvidia_class("MUFU.RSQ") == "trans" and cost.nvidia_class("ULDC.64") == "memory"
    assert cost.nvidia_instructions([("FMUL", ""), ("EXIT", ""), ("BRA", ""), ("NOP", "")]) \
        == ["FMUL", "EXIT"]


def test_cli_json_lobe_sm_90():
    need("sm_90")
    r = subprocess.run([sys.executable, "-m", "brdfexplorer_export", "isa", "--method",
                        "blinn_phong", "--lobe", "--target", "sm_90", "--json"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["target"] == "sm_90" and out["compiler"].startswith("NVRTC")
    assert [f["n_mode"] for f in out["files"]] == ["uniform", "lane"]
    for f in out["files"]:
        assert set(f["counts"]) >= {"alu", "trans", "scalar", "memory", "branch", "total"}
        assert set(f["cycles"]) == {"issue", "trans", "bound"}
        assert f["file"] is None and f["method"] == "blinn_phong"


def test_cli_errors():
    for argv in (["isa", "--target", "sm_90"], ["isa", "--target", "gfx1", "--method", "x"],
                 ["isa", "--target", "sm_90", "--lobe", "brdfs/schlick.brdf"]):
        r = subprocess.run([sys.executable, "-m", "brdfexplorer_export", *argv],
                           capture_output=True, text=True)
        assert r.returncode == 2 and r.stderr.count("\n") == 1, (argv, r.stderr)


def test_missing_compiler_is_named(monkeypatch):
    monkeypatch.setattr(amd.shutil, "which", lambda name: None)
    amd.missing.cache_clear()
    try:
        why = isa.available_targets()["gfx1100"]
        assert "glslang" in why
    finally:
        monkeypatch.undo()
        amd.missing.cache_clear()


def test_amd_disassembly_runs_of_repeated_instructions_count_in_full():
    # ACO prints a run of identical instructions once, then "(then repeated N times)"
    asm = ("BB0:\n\tv_mul_f32_e32 v2, v2, v2   ; 10040502\n\t(then repeated 9 times)\n"
           "\ts_endpgm                     ; bfb00000\n")
    ins = cost.amd_instructions(asm)
    assert ins.count("v_mul_f32_e32 v2, v2, v2") == 10 and len(ins) == 11


# ------------------------------------------------------------------ result cache
@pytest.mark.parametrize("target", ["gfx1100", "sm_90"])
def test_counts_come_from_the_cache_until_the_compiler_changes(target, tmp_path,
                                                                monkeypatch):
    """A second run reads the counts back (no compiler call) and they are the same;
    another compiler version compiles afresh."""
    need(target)
    from brdfexplorer_export import cache
    backend = amd if target in amd.TARGETS else nvidia
    name = "compile_many" if backend is amd else "cubin"
    calls = []
    real = getattr(backend, name)
    monkeypatch.setattr(backend, name, lambda *a: calls.append(1) or real(*a))
    job = isa.Job(method="schlick", lobe=True)
    monkeypatch.setattr(cache, "_STORE", cache.Store(str(tmp_path)))
    first = isa.isa_costs([job], target)[0]
    compiles = len(calls)      # AMD: the lobe's program and its harness's
    monkeypatch.setattr(cache, "_STORE", cache.Store(str(tmp_path)))    # a new run
    again = isa.isa_costs([job], target)[0]
    assert compiles >= 1 and len(calls) == compiles
    assert (again.counts, again.registers, again.cycles, again.assembly) == \
        (first.counts, first.registers, first.cycles, first.assembly)
    version = backend.compiler_version()
    monkeypatch.setattr(backend, "compiler_version", lambda: version + " (another)")
    assert isa.isa_costs([job], target)[0].counts == first.counts
    assert len(calls) == 2 * compiles


def test_compiles_run_side_by_side_in_input_order(monkeypatch):
    """--jobs 2: results in the jobs' order, the same as one at a time."""
    need("gfx1100")
    from brdfexplorer_export import cache, parallel
    jobs = [isa.Job(method=m, lobe=True) for m in NAMED]
    monkeypatch.setattr(cache, "_STORE", cache.Store(enabled=False))
    parallel.set_jobs(2)
    try:
        two = isa.isa_costs(jobs, "gfx1100")
        parallel.set_jobs(1)
        one = isa.isa_costs(jobs, "gfx1100")
    finally:
        parallel.set_jobs(None)
    assert [r.job.method for r in two] == list(NAMED)
    assert [r.counts for r in two] == [r.counts for r in one]


def test_nvidia_tables_sit_in_the_constant_bank():
    """Whole-program mode, as a driver builds it: a table is read at a constant-bank
    offset (c[0x3][R + imm]), with no relocated address (MOV of a symbol) per table
    and no BSSY/BSYNC in the lobe; the __noinline__ lobe is still counted apart."""
    need("sm_90")
    r = isa.isa_cost(None, "sm_90", method="paper_combined", lobe=True, n_mode="uniform")
    assert "c[0x3][R" in r.assembly and "`(_Z" not in r.assembly
    assert "BSSY" not in r.assembly and "BSYNC" not in r.assembly
    assert r.counts["memory"] >= 4 and r.counts["total"] <= 48, r.assembly


def test_amd_lobe_alone_leaves_out_the_harness():
    """gfx1100 pow with n per lane: log, multiply, exp; the harness's index math,
    loads and store are the identity lobe's, and subtracted (as on NVIDIA)."""
    need("gfx1100")
    r = isa.isa_cost(None, "gfx1100", method="blinn_phong", lobe=True, n_mode="lane")
    assert (r.counts["alu"], r.counts["trans"], r.counts["memory"]) == (1, 2, 0), r.assembly
    assert r.wave_size == 64 and r.to_json()["wave_size"] == 64


def test_amd_compiles_are_wave64():
    """A branch's mask is 64 bits wide (exec, vcc; no vcc_lo/exec_lo): wave64."""
    need("gfx1100")
    r = isa.isa_cost(None, "gfx1100", method="paper_combined", lobe=True)
    assert "exec" in r.assembly or "vcc" in r.assembly or "s_cbranch" in r.assembly
    assert "vcc_lo" not in r.assembly and "exec_lo" not in r.assembly


def test_one_nvdisasm_run_lists_each_cubin_as_alone_and_as_its_elf_mode(tmp_path):
    """The cubins' code laid end to end and disassembled once: every function's
    instructions are those of nvdisasm's ELF mode on its own cubin, in order, and
    branch targets are addresses in their own cubin."""
    need("sm_90")
    codes = []
    for method in ("schlick", "paper_combined"):
        src, _ = isa.cuda_source(isa.Job(method=method, lobe=True))
        codes.append(nvidia.cubin(src, "sm_90")[0])
    both = nvidia.disassemble(codes, "sm_90")
    assert both == [nvidia.disassemble([c], "sm_90")[0] for c in codes]
    for k, (code, functions) in enumerate(zip(codes, both)):
        assert set(functions) == {isa.ENTRY, isa.LOBE_FUNCTION}
        path = tmp_path / f"{k}.cubin"
        path.write_bytes(code)
        elf = subprocess.run([nvidia.tools()["nvdisasm"], "-c", str(path)],
                             capture_output=True, text=True, check=True).stdout
        ops = [m.group(1).split()[1 if m.group(1).startswith("@") else 0]
               for m in re.finditer(r"/\*[0-9a-f]{4,}\*/\s+(.*?)\s*;", elf)]
        ours = [op for fn in (isa.ENTRY, isa.LOBE_FUNCTION) for op, _ in functions[fn]]
        assert ours == ops
        calls = [t for op, t in functions[isa.ENTRY] if op.startswith("CALL")]
        assert calls == [f"CALL.REL.NOINC `({isa.LOBE_FUNCTION})"]
        # every target is named, as in ELF mode: by a function's name, or by a label
        # whose line is in the listing (ELF mode numbers them in another order)
        ours = "\n".join(t for fn in functions.values() for _, t in fn)
        labels = re.findall(r"^(\.L_x_\d+):$", ours, re.M)
        named = re.findall(r"`\(([^)]+)\)", ours)
        assert len(named) == len(re.findall(r"`\(", elf))
        assert len(set(labels)) == len(labels) and set(named) <= set(labels) | set(functions)
        assert len(labels) == len(set(re.findall(r"`\((\.L_x_\d+)\)", elf)))
        assert not re.search(r"(BRA|CALL|BSSY)\S* .*0x[0-9a-f]+$", ours, re.M)
