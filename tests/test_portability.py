"""`brdfx check --portability`: every undefined case of GLSL found where it is (line,
column, operation, first input) and not where it is not (each shader's clean twin),
every brdfs/ file portable, and the backends side by side (Mesa, Chromium when
BRDFX_REQUIRE_BROWSER=1)."""
from __future__ import annotations

import glob
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from brdfexplorer_export.analysis import portability
from brdfexplorer_export.brdf.file import loads_file

HERE = os.path.dirname(__file__)
ROOT = os.path.dirname(HERE)
OWN = sorted(glob.glob(os.path.join(ROOT, "brdfs", "*.brdf")))

HEAD = """analytic
::begin parameters
float k 0 1 0.5
::end parameters
::begin shader
"""
TAIL = "::end shader\n"

F = np.float32
# name: (undefined body, the marked line's token, clean twin body, operation,
#        condition on float32 (L, V, k) that the first finding sample must meet first)
# In each body the line ending with `// <-` holds the undefined operation.
CASES = {
    "pow": ("float a = pow(L.z, k + 0.5); // <-\nreturn vec3(a);", "pow(",
            "float a = pow(max(L.z, 0.0), k + 0.5);\nreturn vec3(a);", "pow",
            lambda L, V, k: L[2] < 0),
    "pow_zero": ("float a = pow(max(L.z, 0.0), k - 0.5); // <-\nreturn vec3(a);", "pow(",
                 "float a = pow(max(L.z, 0.0), k + 0.5);\nreturn vec3(a);", "pow",
                 lambda L, V, k: (max(L[2], 0) == 0) & (k - F(0.5) <= 0)),
    "log": ("float a = log(L.z); // <-\nreturn vec3(a);", "log(",
            "float a = L.z > 0.0 ? log(L.z) : 0.0;\nreturn vec3(a);", "log",
            lambda L, V, k: L[2] <= 0),
    "log2": ("float a = 1.0;\nif (V.x > -2.0)\n    a = log2(V.z); // <-\nreturn vec3(a);",
             "log2(", "float a = 1.0;\nif (V.z > 0.0)\n    a = log2(V.z);\nreturn vec3(a);",
             "log2", lambda L, V, k: V[2] <= 0),
    "sqrt": ("return vec3(sqrt(L.z)); // <-", "sqrt(",
             "return vec3(sqrt(max(L.z, 0.0)));", "sqrt", lambda L, V, k: L[2] < 0),
    "inversesqrt": ("return vec3(inversesqrt(V.z + 1.0)); // <-", "inversesqrt(",
                    "return vec3(inversesqrt(V.z + 2.0));", "inversesqrt",
                    lambda L, V, k: V[2] + F(1) <= 0),
    "asin": ("return vec3(asin(L.z * 1.5)); // <-", "asin(",
             "return vec3(asin(clamp(L.z * 1.5, -1.0, 1.0)));", "asin",
             lambda L, V, k: abs(L[2] * F(1.5)) > 1),
    "acos": ("return vec3(acos(dot(L, V) * 2.0)); // <-", "acos(",
             "return vec3(acos(dot(L, V) * 0.5));", "acos",
             lambda L, V, k: abs((L[0] * V[0] + L[1] * V[1] + L[2] * V[2]) * F(2)) > 1),
    "atan2": ("return vec3(atan(L.y, L.x)); // <-", "atan(",
              "return vec3(atan(L.y, L.x + 2.0));", "atan2",
              lambda L, V, k: (L[1] == 0) & (L[0] == 0)),
    "idiv": ("int q = 8 / int(L.z * 2.0); // <-\nreturn vec3(float(q));", "/",
             "int q = 8 / (int(L.z * 2.0) + 3);\nreturn vec3(float(q));", "/",
             lambda L, V, k: int(L[2] * F(2)) == 0),
    "idiv_overflow": ("int m = int(L.z * 0.5) - 2147483647 - 1;\n"
                      "int q = m / -1; // <-\nreturn vec3(float(q));", "/",
                      "int m = int(L.z * 0.5) - 2147483647;\n"
                      "int q = m / -1;\nreturn vec3(float(q));", "/",
                      lambda L, V, k: True),
    "imod": ("int r = int(L.x * 4.0) % 3; // <-\nreturn vec3(float(r));", "%",
             "int r = abs(int(L.x * 4.0)) % 3;\nreturn vec3(float(r));", "%",
             lambda L, V, k: int(L[0] * F(4)) < 0),
    "normalize": ("return normalize(L + V); // <-", "normalize(",
                  "return normalize(L + V + vec3(0.0, 0.0, 3.0));", "normalize",
                  lambda L, V, k: np.all(L + V == 0)),
    "clamp": ("return vec3(clamp(V.z, k, 0.5)); // <-", "clamp(",
              "return vec3(clamp(V.z, 0.5 * k, 0.5));", "clamp",
              lambda L, V, k: k > F(0.5)),
    "smoothstep": ("return vec3(smoothstep(k, 0.5, V.z)); // <-", "smoothstep(",
                   "return vec3(smoothstep(0.5 * k, 0.75, V.z));", "smoothstep",
                   lambda L, V, k: k >= F(0.5)),
    "index": ("float t[3] = float[3](1.0, 2.0, 3.0);\n"
              "return vec3(t[int(L.x * 2.0) + 1]); // <-", "t[",
              "float t[3] = float[3](1.0, 2.0, 3.0);\n"
              "return vec3(t[int(L.x * 1.5) + 1]);", "index",
              lambda L, V, k: not 0 <= int(L[0] * F(2)) + 1 <= 2),
    "index_write": ("vec3 c = vec3(0.0);\nc[int(V.x * 2.0) + 1] = 1.0; // <-\nreturn c;",
                    "c[", "vec3 c = vec3(0.0);\nc[int(V.x * 1.5) + 1] = 1.0;\nreturn c;",
                    "index", lambda L, V, k: not 0 <= int(V[0] * F(2)) + 1 <= 2),
    "uninitialised": ("vec3 u;\nu.x = 1.0;\nif (L.z > 0.0)\n    u.yz = vec2(2.0);\n"
                      "return u; // <-", "u;",
                      "vec3 u;\nu.x = 1.0;\nif (L.z > 0.0)\n    u.yz = vec2(2.0);\n"
                      "else\n    u.yz = vec2(3.0);\nreturn u;", "uninitialised",
                      lambda L, V, k: L[2] <= 0),
    "order": ("float t = L.z;\nfloat r = (t += 1.0) * t; // <-\nreturn vec3(r);", "*",
              "float t = L.z;\nt += 1.0;\nfloat r = t * t;\nreturn vec3(r);", "order",
              lambda L, V, k: True),
}


def shader(body: str) -> str:
    lines = "\n".join("    " + x for x in body.splitlines())
    return (HEAD + "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n" + lines
            + "\n}\n" + TAIL)


def write(tmp_path, name, body):
    path = tmp_path / f"{name}.brdf"
    path.write_text(shader(body))
    return str(path)


def expected_first(path, cond):
    """(run, lane) of the first plan sample meeting cond, found independently."""
    plan = portability.Plan(loads_file(open(path).read(), path), quick=True)
    L, V = plan.L.astype(np.float32).T, plan.V.astype(np.float32).T
    for run, (_, s) in enumerate(plan.settings):
        k = F(s["k"])
        for lane in range(plan.lanes):
            if cond(L[:, lane], V[:, lane], k):
                return run, lane
    return None


@pytest.mark.parametrize("name", sorted(CASES))
def test_each_undefined_case_is_found_where_it_is(tmp_path, name):
    body, token, clean, op, cond = CASES[name]
    path = write(tmp_path, name, body)
    report = portability.run_portability(path, quick=True, others=())
    text = open(path).read().splitlines()
    line = next(i for i, x in enumerate(text, 1) if x.endswith("// <-"))
    col = text[line - 1].index(token) + 1
    found = [(f["line"], f["column"], f["operation"]) for f in report["findings"]]
    assert found == [(line, col, op)], found
    f = report["findings"][0]
    assert f["where"] == f"{path}:{line}:{col}"
    assert (f["first_run"], f["first_lane"]) == expected_first(path, cond)
    assert 0 < f["fraction"] <= 1
    assert report["verdict"].startswith("undefined at 1 place")
    # the twin computes something close, guarded: nothing to report
    twin = portability.run_portability(write(tmp_path, name + "_clean", clean),
                                       quick=True, others=())
    assert twin["findings"] == [] and twin["verdict"] == "portable", twin["findings"]


def test_operands_and_reach(tmp_path):
    """The operand values at the first sample; a NaN masked by max(0, ...) is
    contained, the same NaN returned reaches the output."""
    body = "float a = log(L.z - 0.5);\nreturn vec3(max(a, 0.0), a, 1.0);"
    report = portability.run_portability(write(tmp_path, "reach", body), quick=True,
                                         others=())
    (f,) = report["findings"]
    first = portability.Plan(loads_file(shader(body)), quick=True).L[f["first_lane"]]
    assert f["operands"][0] == pytest.approx(float(F(first[2]) - F(0.5)))
    assert f["reaches_output"]
    contained = "float a = log(L.z - 0.5);\nreturn vec3(max(a, 0.0));"
    report = portability.run_portability(write(tmp_path, "contained", contained),
                                         quick=True, others=())
    (f,) = report["findings"]
    assert not f["reaches_output"] and f["alternatives"]["nan"]["tried"] > 0
    assert report["verdict"] == "undefined at 1 place (0 reach the output)"


def test_tracking_changes_no_value(tmp_path):
    """The tracked run computes what the plain evaluator computes."""
    from brdfexplorer_export.glsl import program
    from brdfexplorer_export.glsl.track import Tracker
    for name, (body, *_rest) in sorted(CASES.items()):
        brdf = program.loads(shader(body))
        rng = np.random.default_rng(1)
        L, V = rng.normal(size=(2, 500, 3))
        t = Tracker()
        t.begin(0)
        got = brdf.evaluate(L, V, instrument=t, chunk=500)
        assert np.array_equal(got, brdf.evaluate(L, V), equal_nan=True), name


@pytest.mark.parametrize("path", OWN, ids=os.path.basename)
def test_every_exported_file_is_portable(path):
    report = portability.run_portability(path, quick=True, others=())
    assert report["verdict"] == "portable", [(f["where"], f["operation"])
                                            for f in report["findings"]]


def _cli(*args):
    env = dict(os.environ, PYTHONPATH=ROOT)
    return subprocess.run([sys.executable, "-m", "brdfexplorer_export", "check", *args],
                          capture_output=True, text=True, env=env)


def test_side_by_side_with_mesa_and_the_host_compiler(tmp_path):
    """The CLI table and JSON: every backend a row; Mesa and the host C++ build within the float32 noise
    (times a small factor) outside the undefined region, and where it disagrees the
    disagreement is traced to the finding (llvmpipe's pow of a negative base from a
    uniform exponent is NaN, SwiftShader's is |x|^y)."""
    from brdfexplorer_export.backends import gl
    body = "float a = pow(L.z - 0.25, k + 0.5);\nreturn vec3(a, 1.0, V.z);"
    path = write(tmp_path, "side", body)
    fig = tmp_path / "where.png"
    r = _cli(path, "--portability", "--quick", "--json", "-o", str(fig))
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    rows = {b["backend"]: b for b in report["backends"]}
    assert list(rows) == ["evaluator float32", "evaluator float64", "Mesa GL",
                          "Vulkan GLSL", "HLSL on Vulkan", "WGSL on Vulkan",
                          "CUDA as host C++", "Chromium GLSL ES"]
    if "skipped" in rows["Mesa GL"]:
        if gl.gl_required():
            pytest.fail(rows["Mesa GL"]["skipped"])
        pytest.skip(rows["Mesa GL"]["skipped"])
    mesa = rows["Mesa GL"]
    assert mesa["times_noise_floor"] < 16
    assert mesa["disagree_unexplained"] == 0
    (f,) = report["findings"]
    assert f["reaches_output"]
    assert mesa["traced_to"] == {f["where"]: mesa["disagree_in_undefined"]} or \
        mesa["disagree_in_undefined"] == 0
    assert set(f["backends"]) == set(rows)
    for name in ("Vulkan GLSL", "HLSL on Vulkan", "WGSL on Vulkan"):
        vk = rows[name]               # lavapipe: llvmpipe's NaN where pow(x < 0, y)
        if os.environ.get("BRDFX_REQUIRE_GL") == "1":
            assert "skipped" not in vk, vk
            assert vk["times_noise_floor"] < 16 and vk["disagree_unexplained"] == 0, vk
            assert f["backends"][name] is not None
    from brdfexplorer_export.backends import host
    cuda = rows["CUDA as host C++"]
    if host.compiler() is not None:   # CI has g++ or clang++
        assert "skipped" not in cuda, cuda
        assert cuda["times_noise_floor"] < 16 and cuda["disagree_unexplained"] == 0
        assert f["backends"]["CUDA as host C++"] is not None
    assert fig.stat().st_size > 1000
    if os.environ.get("BRDFX_REQUIRE_BROWSER") == "1":
        chrome = rows["Chromium GLSL ES"]
        assert "skipped" not in chrome, chrome
        assert chrome["disagree_unexplained"] == 0
        assert chrome["disagree_in_undefined"] > 0   # |x|^y where llvmpipe gives NaN
    # --strict: a finding that reaches the output fails
    r = _cli(path, "--portability", "--quick", "--strict", "--skip-backend", "browser")
    assert r.returncode == 1 and r.stdout.strip().endswith(
        "undefined at 1 place (1 reaches the output)"), r.stdout
    assert "side.brdf:" in r.stdout and "pow" in r.stdout


def test_portable_file_strict_passes_and_bad_options(tmp_path):
    path = write(tmp_path, "fine", "return vec3(max(dot(N, L), 0.0));")
    r = _cli(path, "--portability", "--quick", "--strict", "--skip-backend", "browser")
    assert r.returncode == 0 and r.stdout.strip().endswith("portable"), r.stdout
    r = _cli(path, "--quick")
    assert r.returncode == 2 and "--portability" in r.stderr
    r = _cli(path, "--portability", "--backend", "gl")
    assert r.returncode == 2 and "--backend" in r.stderr and r.stdout == ""
    r = _cli(path, "--portability", "-o", str(tmp_path / "where.txt"))
    assert r.returncode == 2 and r.stderr.startswith("brdfx: error:") \
        and "where.txt" in r.stderr and not (tmp_path / "where.txt").exists()


REF = os.environ.get("BRDFX_REFERENCE_BRDFS")


@pytest.mark.skipif(not REF, reason="BRDFX_REFERENCE_BRDFS not set")
def test_brdf_explorers_cooktorrance_pow_of_a_negative_base_at_l_equals_v():
    """The case `brdfx check` reports only as non-finite: pow(1 - u, 5) in its Schlick
    Fresnel term, u = dot(L, H) a rounding above 1 at L = V, found with its line and
    first input, and reaching the output (a GPU giving 0 or |x|^5 draws a value)."""
    path = os.path.join(REF, "cooktorrance.brdf")
    report = portability.run_portability(path, quick=True, others=())
    pows = [f for f in report["findings"] if f["operation"] == "pow"]
    assert pows and pows[0]["reaches_output"]
    f = pows[0]
    assert open(path).read().splitlines()[f["line"] - 1][f["column"] - 1:].startswith("pow(")
    s = f["first"]
    assert (s["theta_L"], s["phi_L"]) == (s["theta_V"], s["phi_V"])   # L = V
    assert -1e-6 < f["operands"][0] < 0 and f["operands"][1] == 5.0


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_translations_give_the_same_findings(tmp_path, name):
    """The held-out cases with the HLSL and WGSL rows: the same findings as without
    them, and where a translation disagrees with the evaluator it is inside a finding."""
    path = write(tmp_path, name, CASES[name][0])
    alone = portability.run_portability(path, quick=True, others=())
    report = portability.run_portability(path, quick=True, others=("hlsl", "wgsl"))
    def strip(fs):     # what each backend returns at the sample is the rows' own
        return [{k: v for k, v in f.items() if k != "backends"} for f in fs]
    assert strip(report["findings"]) == strip(alone["findings"])
    rows = {b["backend"]: b for b in report["backends"]}
    for backend in ("HLSL on Vulkan", "WGSL on Vulkan"):
        row = rows[backend]
        if "skipped" in row:
            if os.environ.get("BRDFX_REQUIRE_GL") == "1":
                pytest.fail(row["skipped"])
            pytest.skip(row["skipped"])
        assert row["disagree_unexplained"] == 0, (backend, row)
