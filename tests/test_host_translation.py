"""The CUDA printer's translation, compiled as host C++17, computes what the evaluator does.

Every corpus file (tests/glsl_corpus, tests/cuda_corpus), every brdfs/ file and (with
BRDFX_REFERENCE_BRDFS) BRDF Explorer's 40 files are translated with
`translate(..., "cuda", host=True)`, compiled together into one shared object (each in
its own namespace with its own entry; a few translation units compiled in parallel)
and run through ctypes on the same samples as the evaluator (float32), at the file's
defaults and at two random parameter sets.

Tolerance per lane and channel: |host - ev| <= ATOL * scale + RTOL * max(|host|, |ev|)
+ SPREAD * |ev - ev64|, where scale is the file's largest finite |ev| over the samples
(a BRDF of 1e4 at the peak may be off by float32 noise of that size elsewhere) and
ev64 the evaluator in float64 (how much float32 rounding alone moves this lane: the
host's libm and NumPy's float32 functions may round differently). Non-finite values
must match in kind (NaN / +inf / -inf) where the float64 evaluator is finite and the
float32 one is not far from it; where float64 itself is non-finite, or float32 and
float64 disagree in kind, GLSL leaves the result to rounding and either side may be
anything.
"""
import glob
import os
import random

import numpy as np
import pytest

from brdfexplorer_export.backends import host, isa
from brdfexplorer_export.backends.isa import cost, nvidia
from brdfexplorer_export.cli import main
from brdfexplorer_export.errors import BrdfxError
from brdfexplorer_export.glsl import emit, program
from brdfexplorer_export.glsl.emit import cuda
from test_glsles import deep_sum_file

HERE = os.path.dirname(__file__)
CORPUS = sorted(glob.glob(os.path.join(HERE, "glsl_corpus", "*.brdf"))
                + glob.glob(os.path.join(HERE, "cuda_corpus", "*.brdf")))
BRDFS = sorted(glob.glob(os.path.join(HERE, "..", "brdfs", "*.brdf")))
REF = os.environ.get("BRDFX_REFERENCE_BRDFS")
REF_FILES = sorted(glob.glob(os.path.join(REF, "*.brdf"))) if REF else []
FILES = CORPUS + BRDFS + REF_FILES
IDS = [os.path.relpath(f, os.path.join(HERE, "..")) if not f.startswith(REF or "\0")
       else "ref/" + os.path.basename(f) for f in FILES]
ATOL, RTOL, SPREAD = 1e-6, 1e-4, 8.0
UNITS = max(2, os.cpu_count() or 1)   # translation units, compiled in parallel


def _need_compiler():
    if host.compiler() is None:
        pytest.skip("no C++ compiler (clang++ or g++)")


@pytest.fixture(scope="module")
def library():
    """(shared object, {path: (entry, loaded BRDF)}): every file, built once."""
    _need_compiler()
    header = cuda.header(host=True)
    units, entries = [[] for _ in range(UNITS)], {}
    for k, path in enumerate(FILES):
        brdf = program.load(path)
        printer, code = cuda.translate_parts(brdf, f"brdfx_f{k}", host=True)
        units[k % UNITS].append(code + printer.host_entry(brdf, f"brdfx_eval{k}"))
        entries[path] = (f"brdfx_eval{k}", brdf)
    return host.build([header + "".join(u) for u in units if u]), entries


def _unit(rng, n):
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    v[: 3 * n // 4, 2] = np.abs(v[: 3 * n // 4, 2])      # mostly the upper hemisphere
    return v


def samples(n=1500, seed=0):
    rng = np.random.default_rng(seed)
    L, V = _unit(rng, n), _unit(rng, n)
    # edge lanes: L = V = N, grazing, L = -V (H = normalize(0))
    L[:4] = [[0, 0, 1], [1, 0, 0], [0.6, 0, 0.8], [0, 0, 1]]
    V[:4] = [[0, 0, 1], [1, 0, 0], [-0.6, 0, -0.8], [0, 0.6, 0.8]]
    return L.astype(np.float32), V.astype(np.float32)


def parameter_sets(brdf, seed=1):
    rng = np.random.default_rng(seed)
    sets = [{}]
    for _ in range(2):
        s = {}
        for p in brdf.parameters:
            if p.kind == "bool":
                s[p.name] = bool(rng.integers(2))
            elif p.kind == "color":
                s[p.name] = tuple(rng.uniform(0, 1, 3))
            else:
                lo, hi = sorted((p.min, p.max))
                s[p.name] = float(rng.uniform(lo, hi))
        sets.append(s)
    return sets


def _kind(x):
    return np.where(np.isnan(x), 1, np.where(x == np.inf, 2, np.where(x == -np.inf, 3, 0)))


def check(brdf, run, L, V, params):
    """Assert the host output run(dirs, flat params) agrees with the evaluator."""
    try:
        ev = brdf.evaluate(L, V, params=params)
    except BrdfxError as exc:   # a loop that never ends: NaN on the lanes it runs
        assert "loop did not finish" in str(exc)
        assert np.isnan(run(host.directions(L, V),
                            host.parameter_values(brdf.parameters, params))).any()
        return
    ev64 = brdf.evaluate(L, V, params=params, precision="float64")
    got = run(host.directions(L, V), host.parameter_values(brdf.parameters, params))
    free = ~np.isfinite(ev64) | (_kind(ev) != _kind(ev64))
    bad = (_kind(got) != _kind(ev)) & ~free
    assert not bad.any(), (f"{params}: non-finite mismatch at {np.argwhere(bad)[:5]}: "
                           f"host {got[bad][:5]}, evaluator {ev[bad][:5]}")
    fin = np.isfinite(got) & np.isfinite(ev) & ~free
    scale = np.max(np.abs(ev[fin]), initial=0.0)
    with np.errstate(invalid="ignore"):   # inf - inf on the lanes `fin` leaves out
        tol = (ATOL * scale + RTOL * np.maximum(np.abs(got), np.abs(ev))
               + SPREAD * np.abs(ev.astype(np.float64) - ev64))
        err = np.where(fin, np.abs(got.astype(np.float64) - ev), 0.0)
    tol = np.where(fin, tol, np.inf)
    worst = np.unravel_index(np.argmax(err - tol), err.shape)
    assert (err <= tol).all(), (f"{params}: lane {worst[0]} (L {L[worst[0]]}, V "
                                f"{V[worst[0]]}): host {got[worst]}, evaluator "
                                f"{ev[worst]} (float64 {ev64[worst]})")


@pytest.mark.parametrize("path", FILES, ids=IDS)
def test_host_translation_computes_what_the_evaluator_does(library, path):
    lib, entries = library
    entry, brdf = entries[path]
    L, V = samples()
    for params in parameter_sets(brdf):
        check(brdf, lambda d, p: host.call(lib, entry, d, p), L, V, params)


def test_reference_files_are_all_there():
    if not REF:
        pytest.skip("BRDFX_REFERENCE_BRDFS is not set")
    assert len(REF_FILES) == 40, f"expected BRDF Explorer's 40 files in {REF}"


def test_host_evaluate_matches_the_layout():
    """host.evaluate: parameters in file order (a colour is three floats), shapes."""
    _need_compiler()
    text = """analytic
::begin parameters
float a 0 2 1
color c 0.1 0.2 0.3
bool b 1
::end parameters
::begin shader
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    return b ? c * a + L.x : vec3(V.y);
}
::end shader
"""
    brdf = program.loads(text)
    L = np.array([[0.5, 0, 0.5], [0.25, 0, 0.75]], np.float32)
    V = np.array([[0, 0.5, 0.5]], np.float32)
    got = host.evaluate(brdf, L, V, params={"a": 2.0})
    assert got.shape == (2, 3)
    np.testing.assert_allclose(got, [[0.7, 0.9, 1.1], [0.45, 0.65, 0.85]], rtol=1e-6)
    got = host.evaluate(brdf, L, V, params={"b": False})
    np.testing.assert_array_equal(got, [[0.5] * 3] * 2)


def test_translate_command(tmp_path):
    """`brdfx translate`: the host C++ it writes compiles and runs; it refuses a file
    brdfx did not write (without --force) and --host without --to cuda."""
    _need_compiler()
    src = os.path.join(HERE, "glsl_corpus", "copy_in_out.brdf")
    out = tmp_path / "shader.cpp"
    assert main(["translate", src, "--to", "cuda", "--host", "-o", str(out)]) == 0
    brdf = program.load(src)
    lib = host.build([out.read_text()])
    L, V = samples(200)
    check(brdf, lambda d, p: host.call(lib, "brdfx_eval", d, p), L, V, {})
    assert main(["translate", src, "--to", "cuda", "-o", str(out)]) == 0   # its own file
    assert "__global__ void brdfx_eval" in out.read_text()
    mine = tmp_path / "mine.cpp"
    mine.write_text("int main() {}\n")
    assert main(["translate", src, "--to", "glsles", "-o", str(mine)]) == 2
    assert mine.read_text() == "int main() {}\n"
    assert main(["translate", src, "--to", "glsles", "--host", "-o", str(out)]) == 2
    brdf_copy = tmp_path / "copy.brdf"
    brdf_copy.write_text(open(src).read())
    assert main(["translate", str(brdf_copy), "--to", "cuda", "-o", str(brdf_copy),
                 "--force"]) == 2
    assert brdf_copy.read_text() == open(src).read()
    assert main(["translate", src, "--to", "glsles", "-o", str(mine), "--force"]) == 0
    assert mine.read_text().startswith("#version 300 es\n")


def test_a_deep_sum_translates_once():
    """600 terms: the CUDA printer's retry after the recursion limit starts afresh."""
    _need_compiler()
    brdf = program.loads(deep_sum_file())
    text = cuda.translate(brdf, host=True)
    assert text.count(" s_BRDF(vec3 s_L, vec3 s_V") == 1
    lib = host.build([text])
    L, V = samples(100)
    check(brdf, lambda d, p: host.call(lib, "brdfx_eval", d, p), L, V, {})


# ------------------------------------------------------------------ random programs
def _expr(r, depth):
    """A random float expression over a, b, c, the global g and the vector w, full of
    operands that write what others read (assignments, ++, inout calls, swizzles)."""
    k = r.randrange(16 if depth < 3 else 2)
    v, sub = r.choice("abcg"), (lambda: _expr(r, depth + 1))
    return [
        lambda: v, lambda: r.choice(["1.0", "0.5", "2.0", "-1.5"]),
        lambda: f"({sub()} {r.choice('+-*')} {sub()})",
        lambda: f"({v} {r.choice(['+=', '-=', '*=', '='])} {sub()})",
        lambda: f"({v}{r.choice(['++', '--'])})", lambda: f"(++{v})",
        lambda: f"f({sub()}, {sub()})", lambda: f"max({sub()}, {sub()})",
        lambda: f"vec2({sub()}, {sub()}).{r.choice('xy')}",
        lambda: f"bump({v}, {sub()})", lambda: f"wg({sub()})",
        lambda: f"({sub()} < {sub()} ? {sub()} : {sub()})",
        lambda: f"w.{r.choice('xyz')}",
        lambda: (f"(w.{r.choice(['yz', 'zx', 'xzy'])}[{r.randrange(2)}] "
                 f"{r.choice(['+=', '=', '*='])} {sub()})"),
        lambda: f"bump(w.{r.choice('xyz')}, {sub()})",
        lambda: f"(w.{r.choice(['xy', 'zy'])}{r.choice(['++', '--'])}).x",
    ][k]()


def random_program(seed) -> str:
    r = random.Random(seed)
    body = "".join(f"    {r.choice('abcg')} = {_expr(r, 0)};\n" for _ in range(4))
    return f"""analytic
::begin parameters
float n 0 2 1
::end parameters
::begin shader
float g = 0.25;
float f(float x, float y) {{ return x * 10.0 + y; }}
float bump(inout float x, float by) {{ x += by; g += 1.0; return x * 2.0; }}
float wg(float x) {{ g = g * 0.5 + x; return g; }}
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{{
    float a = L.x; float b = V.y + n; float c = 1.0; vec3 w = L;
{body}    return vec3(a + g + w.x, b + w.y, c + w.z) * 0.001;
}}
::end shader
"""


def test_random_writing_expressions_agree():
    """150 random programs whose operands write what other operands read: the host
    build gives the evaluator's values (with the evaluation-order temporaries switched
    off, 3 of these 150 differ; with clang 14)."""
    _need_compiler()
    brdfs = [program.loads(random_program(s), f"<random {s}>") for s in range(150)]
    parts = []
    for k, brdf in enumerate(brdfs):
        printer, code = cuda.translate_parts(brdf, f"brdfx_r{k}", host=True)
        parts.append(code + printer.host_entry(brdf, f"brdfx_rand{k}"))
    header = cuda.header(host=True)
    lib = host.build([header + "".join(parts[i::UNITS]) for i in range(UNITS)])
    L, V = samples(40)
    for k, brdf in enumerate(brdfs):
        check(brdf, lambda d, p: host.call(lib, f"brdfx_rand{k}", d, p), L, V, {})


def test_device_translation_compiles_for_sm_90():
    """`brdfx translate --to cuda` (no --host): the kernel brdfx_eval comes out of
    NVRTC and ptxas with code that calls BRDF (more than a load, a store and an exit)."""
    why = isa.available_targets()["sm_90"]
    if why:
        if os.environ.get("BRDFX_REQUIRE_ISA", "") not in ("", "0"):
            pytest.fail(f"BRDFX_REQUIRE_ISA is set but sm_90 is unavailable: {why}")
        pytest.skip(f"sm_90 unavailable: {why}")
    text = emit.translate(os.path.join(HERE, "glsl_corpus", "copy_in_out.brdf"), "cuda")
    functions, _ = nvidia.sass(text, "sm_90")
    assert len(cost.nvidia_instructions(functions["brdfx_eval"])) > 10
