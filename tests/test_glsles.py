"""The GLSL ES 3.00 printer: glslang accepts its output, and the printed code, read
back by the project's own parser and evaluated, gives the original file's values."""
from __future__ import annotations

import glob
import os
import shutil
import subprocess

import numpy as np
import pytest

from brdfexplorer_export.brdf.file import BrdfFile, Parameter
from brdfexplorer_export.glsl import program
from brdfexplorer_export.glsl.emit import glsles
from viewhelpers import ENDLESS

HERE = os.path.dirname(__file__)
ROOT = os.path.dirname(HERE)
FILES = sorted(glob.glob(os.path.join(ROOT, "brdfs", "*.brdf"))
               + glob.glob(os.path.join(HERE, "glsl_corpus", "*.brdf")))
REF = os.environ.get("BRDFX_REFERENCE_BRDFS")
if REF:
    FILES += sorted(glob.glob(os.path.join(REF, "*.brdf")))
IDS = [os.path.relpath(f, ROOT) if f.startswith(ROOT) else os.path.basename(f)
       for f in FILES]


def fragment_shader(es) -> str:
    return (glsles.HEADER + es.uniform_block + es.source + "out vec4 color;\n"
            f"void main() {{\n    {glsles.INIT}();\n    vec3 c = {es.entry}("
            "vec3(0.6, 0.0, 0.8), vec3(0.0, 0.6, 0.8), vec3(0.0, 0.0, 1.0), "
            f"vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0));\n"
            f"    color = vec4(c, {es.looped()} ? 1.0 : 0.0);\n}}\n")


def reread(brdf, es):
    """The printed code as a .brdf of its own: parameters under their printed names,
    BRDF calling the printed entry after brdfx_init()."""
    params = [Parameter(p.kind, es.uniforms[p.name], p.default, p.min, p.max)
              for p in brdf.parameters]
    shader = (es.source + "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) {\n"
              f"    {glsles.INIT}();\n    return {es.entry}(L, V, N, X, Y);\n}}\n")
    lines = list(range(1, shader.count("\n") + 1))
    return program.from_file(BrdfFile(params, shader, lines, path=brdf.path))


def directions(rng, n):
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    v[: n // 2, 2] = np.abs(v[: n // 2, 2])      # mostly the upper hemisphere
    return v


@pytest.mark.parametrize("path", FILES, ids=IDS)
def test_printed_code_computes_the_same(path):
    brdf = program.load(path)
    es = glsles.emit(brdf)
    again = reread(brdf, es)
    rng = np.random.default_rng(7)
    L, V = directions(rng, 4000), directions(rng, 4000)
    N = directions(rng, 4000)
    N[::2] = (0, 0, 1)
    for args in ((L, V), (L, V, N)):
        a = brdf.evaluate(*args)
        b = again.evaluate(*args)
        if "brdfx_fma(" in es.source:   # a * b + c rounds twice, fma once
            assert np.allclose(a, b, rtol=1e-5, atol=1e-5, equal_nan=True)
            continue
        assert np.array_equal(a, b, equal_nan=True), \
            f"{int((a != b).sum())} values differ, e.g. {a[a != b][:3]} vs {b[a != b][:3]}"


@pytest.mark.skipif(shutil.which("glslangValidator") is None,
                    reason="glslangValidator (Debian glslang-tools) not installed")
def test_glslang_accepts_every_file(tmp_path):
    failures = []
    for path in FILES:
        src = tmp_path / (os.path.basename(path) + ".frag")
        src.write_text(fragment_shader(glsles.emit(program.load(path))))
        r = subprocess.run(["glslangValidator", str(src)], capture_output=True, text=True)
        if r.returncode:
            failures.append(f"{path}: {r.stdout.strip()[-500:]}")
    assert not failures, "\n".join(failures)


def test_names_cannot_meet_builtins_or_each_other():
    text = """analytic
::begin parameters
float n 1 10 2
float a_b 0 1 0.25
::end parameters
::begin shader
float a__b = 0.5;
vec3 reflect(vec3 i, vec3 n) { return i; }
float phi(float x) { float phi = x * 2.0; return phi; }
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    float x = a__b;
    { float x = x + a_b; L.x += x; }
    return reflect(L, N) * phi(n) + vec3(x);
}
::end shader
"""
    brdf = program.loads(text)
    es = glsles.emit(brdf)
    assert "reflect(" not in es.source.replace("f0_reflect(", "")
    assert len(set(es.uniforms.values())) == 2   # (a parameter named a__b is refused)
    assert all("__" not in name for name in es.uniforms.values())
    assert "a__b" not in es.source
    r = reread(brdf, es).evaluate([0.6, 0.0, 0.8], [0, 0, 1])
    assert np.allclose(r, brdf.evaluate([0.6, 0.0, 0.8], [0, 0, 1]))
    assert np.allclose(r, [(0.6 + 0.75) * 4 + 0.5, 0.5, 0.8 * 4 + 0.5])


def test_endless_loop_is_cut_and_reported():
    brdf = program.loads(ENDLESS)
    es = glsles.emit(brdf, loop_cap=100)
    assert es.looped() in fragment_shader(es)
    again = reread(brdf, es)      # the printed loop stops after loop_cap iterations
    assert again.evaluate([0, 0, 1], [0, 0, 1])[0] == 100.0


def test_float_literals_round_trip_in_float32():
    for v in (0.1, 1e-5, 3.4028234663852886e38, 1 / 3, 2.0, 1e-45, 123456789.0):
        text = glsles.float_literal(v)
        assert np.float32(float(text)) == np.float32(v), text
        assert "." in text or "e" in text
    assert glsles.float_literal(1e39) == "intBitsToFloat(0x7f800000)"
    assert glsles.int_literal(-1) == "0xffffffff"


def deep_sum_file(terms=600):
    """A BRDF whose return is a sum of `terms` terms: deeper than Python's recursion
    limit for a recursive printer, so printing is retried in deep.run's worker."""
    body = "".join(" + n * 0.5" for _ in range(terms))
    return ("analytic\n::begin parameters\nfloat n 0 2 1\n::end parameters\n::begin shader\n"
            "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
            f"    return vec3(L.x{body});\n}}\n::end shader\n")


def test_a_deep_sum_prints_once(tmp_path):
    """The retry after the recursion limit starts from a fresh printer: BRDF defined
    once (a reused half-filled printer defined it inside itself), same values."""
    brdf = program.loads(deep_sum_file())
    es = glsles.emit(brdf)
    assert es.source.count(f"vec3 {es.entry}(") == 1
    assert es.source.count(f"void {glsles.INIT}()") == 1
    again = reread(brdf, es)
    L = directions(np.random.default_rng(3), 50)
    assert np.array_equal(brdf.evaluate(L, [0, 0, 1]), again.evaluate(L, [0, 0, 1]))
    if shutil.which("glslangValidator"):
        src = tmp_path / "deep.frag"
        src.write_text(fragment_shader(es))
        r = subprocess.run(["glslangValidator", str(src)], capture_output=True, text=True)
        assert r.returncode == 0, r.stdout[-500:]


@pytest.mark.skipif(shutil.which("glslangValidator") is None,
                    reason="glslangValidator (Debian glslang-tools) not installed")
def test_a_page_whose_shader_fails_is_an_error(tmp_path, monkeypatch):
    """brdfx view refuses to write a page whose shader glslang refuses (named file)."""
    from brdfexplorer_export.errors import BrdfxError
    from brdfexplorer_export.views import web
    path = os.path.join(ROOT, "brdfs", "blinn_phong.brdf")
    with pytest.raises(BrdfxError, match="blinn_phong.brdf.*does not compile"):
        glsles.check_compiles("#version 300 es\nvoid main() { x; }\n", path)
    from brdfexplorer_export import cache
    # a cache of its own: the run's may hold this file's real translation
    monkeypatch.setattr(cache, "_STORE", cache.Store(str(tmp_path / "cache")))
    monkeypatch.setattr(web, "fragment_shader", lambda es: "#version 300 es\nbroken\n")
    out = tmp_path / "view.html"
    with pytest.raises(BrdfxError, match="does not compile"):
        web.write_view([path], str(out))
    assert not out.exists()


def test_a_deep_sum_is_split_into_temporaries_angle_accepts(tmp_path):
    """ANGLE refuses expression trees deeper than 256: the 600-term sum prints as
    temporaries of at most 2 x SPLIT operators each, still left to right."""
    brdf = program.loads(deep_sum_file())
    es = glsles.emit(brdf)
    lines = [ln for ln in es.source.splitlines() if "u0_n * 0.5" in ln]
    assert len(lines) > 3 and all(ln.count(" + ") <= 2 * glsles.SPLIT for ln in lines)
    temps = [ln.split("=")[0].split()[-1] for ln in lines if ln.strip().startswith("float brdfx_t")]
    # each temporary starts from the one before: the sum's order is kept
    for a, b in zip(temps, temps[1:]):
        assert any(ln.strip().startswith(f"float {b} = {a} + ") for ln in lines), (a, b)
    glsles.check_compiles(glsles.source(brdf), "deep.brdf")   # glslang takes it


def test_the_deep_sum_runs_in_chromium_as_in_the_evaluator():
    import os
    from brdfexplorer_export.backends import browser
    if browser.chromium() is None:
        if os.environ.get("BRDFX_REQUIRE_BROWSER", "") not in ("", "0"):
            pytest.fail("BRDFX_REQUIRE_BROWSER is set but there is no chromium")
        pytest.skip("no chromium")
    brdf = program.loads(deep_sum_file())
    L = np.array([[0.3, 0.2, 0.93], [0.1, 0.5, 0.86]])
    V = np.array([[0.0, 0.0, 1.0]] * 2)
    for s, got in zip(({}, {"n": 1.37}), browser.evaluate_runs(brdf, L, V, [{}, {"n": 1.37}])):
        assert np.array_equal(got, brdf.evaluate(L, V, params=s).astype(np.float32)), s
