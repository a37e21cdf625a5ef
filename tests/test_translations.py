"""The HLSL and WGSL translations (glsl/emit/hlsl.py, wgsl.py: `brdfx translate --to
hlsl|wgsl`) run on Vulkan (backends/vulkan.TranslationProgram: HLSL through glslang's
HLSL front end to SPIR-V, WGSL as printed, both read by wgpu's naga and run on
lavapipe) against the evaluator in float32, under the tolerance of the Mesa GL
cross-check (tests/glsl_harness.py), on the corpus, tests/engines_corpus (one file per
place where the languages differ from GLSL), brdfs/, random programs whose operands
write what other operands read and (with BRDFX_REFERENCE_BRDFS) BRDF Explorer's files.
Skipped without wgpu; BRDFX_REQUIRE_GL=1 (CI) turns the skip into a failure."""
from __future__ import annotations

import glob
import os
import subprocess

import numpy as np
import pytest

from brdfexplorer_export.backends import BackendUnavailable, open_brdf
from brdfexplorer_export.brdf.file import loads_file
from brdfexplorer_export.errors import BrdfxError
from brdfexplorer_export.glsl import emit, program
from glsl_harness import assert_agrees
from test_host_translation import random_program

HERE = os.path.dirname(__file__)
CORPUS = sorted(glob.glob(os.path.join(HERE, "glsl_corpus", "*.brdf")))
ENGINES = sorted(glob.glob(os.path.join(HERE, "engines_corpus", "*.brdf")))
OWN = sorted(glob.glob(os.path.join(HERE, "..", "brdfs", "*.brdf")))
REF = os.environ.get("BRDFX_REFERENCE_BRDFS")
SHIPPED = sorted(glob.glob(os.path.join(REF, "*.brdf"))) if REF else []
LANGUAGES = ("hlsl", "wgsl")
# what a translation refuses, or what its compilers refuse (one line naming the file):
# findings of these backends
REFUSED = {("hlsl", "builtins_bits.brdf"): "wgpu refuses the HLSL translation"}
# what GLSL leaves to the compiler, where the evaluator answers as Mesa's GL does and
# lavapipe otherwise (as on the Vulkan GLSL backend, tests/test_vulkan.py): run, not
# compared
OPEN = {"edge_values.brdf": "NaN operands (sqrt(-1) != sqrt(-1) is false here, true "
                            "on Mesa's GL)"}


def translation(path, language):
    try:
        return open_brdf(path, language)
    except BackendUnavailable as exc:
        if os.environ.get("BRDFX_REQUIRE_GL") == "1":
            pytest.fail(str(exc))
        pytest.skip(str(exc))


def agrees(path, language, trials, n, hemisphere, frame, seed) -> bool:
    """False where the translation or its compilers refuse the file (said in one line
    naming it)."""
    name = os.path.basename(path)
    try:
        prog = translation(path, language)
    except BrdfxError as exc:
        text = str(exc)
        assert name in text and "\n" not in text, text
        assert (language, name) in REFUSED or path in SHIPPED, text
        assert (language, name) not in REFUSED or REFUSED[language, name] in text, text
        return False
    assert (language, name) not in REFUSED, \
        f"{name} runs in {language} now: take it out of REFUSED"
    if name in OPEN:
        got = prog.evaluate(np.array([[0.0, 0.6, 0.8]]), np.array([[0.6, 0.0, 0.8]]))
        assert got.shape == (1, 3)
        return True
    assert_agrees(program.load(path), prog, f"{name} ({language})", trials, n, hemisphere,
                  frame, seed, language)
    return True


@pytest.mark.parametrize("language", LANGUAGES)
@pytest.mark.parametrize("path", CORPUS + ENGINES,
                         ids=[os.path.relpath(p, HERE) for p in CORPUS + ENGINES])
def test_the_corpus_translated(path, language):
    agrees(path, language, trials=3, n=1500, hemisphere=False, frame=True, seed=11)


@pytest.mark.parametrize("language", LANGUAGES)
@pytest.mark.parametrize("path", OWN, ids=[os.path.basename(p) for p in OWN])
def test_the_exported_files_translated(path, language):
    assert agrees(path, language, trials=3, n=2000, hemisphere=True, frame=False, seed=5)


@pytest.mark.parametrize("language", LANGUAGES)
@pytest.mark.skipif(not SHIPPED, reason="BRDF Explorer's files not here "
                    "(BRDFX_REFERENCE_BRDFS)")
def test_brdf_explorers_files_translated(language):
    ran = [agrees(p, language, trials=2, n=1500, hemisphere=True, frame=False, seed=7)
           for p in SHIPPED]
    assert all(ran), f"{len(ran) - sum(ran)} of {len(ran)} refused"


@pytest.mark.parametrize("language", LANGUAGES)
def test_random_writing_expressions_translated(language):
    """40 random programs whose operands write what other operands read (the host
    translation's, tests/test_host_translation.py): both printers sequence the
    operands in the evaluator's order and give its values for every one."""
    translation(OWN[0], language)
    for seed in range(40):
        bf = loads_file(random_program(seed), f"<random {seed}>")
        assert_agrees(program.from_file(bf), open_brdf(bf, language),
                      f"random {seed} ({language})", 1, 40, True, False, seed, language)


def test_a_writing_side_in_a_loops_header(tmp_path):
    """`i < 4 && (k++ < 10)` in a for's condition: WGSL runs it as the loop's first
    statements and agrees; HLSL has no room to sequence it there and refuses it in one
    line at the operator."""
    path = tmp_path / "header.brdf"
    path.write_text("analytic\n::begin parameters\nfloat n 0 5 2\n::end parameters\n"
                    "::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
                    "    int k = int(L.x * 12.0);\n    float s = 0.0;\n"
                    "    for (int i = 0; i < 4 && (k++ < 10); i++) { s += V.y + float(k); }\n"
                    "    return vec3(s, float(k), n);\n}\n::end shader\n")
    translation(OWN[0], "wgsl")
    bf = loads_file(path.read_text(), str(path))
    assert_agrees(program.from_file(bf), open_brdf(bf, "wgsl"), "header.brdf (wgsl)", 2, 200,
                  True, False, 3, "wgsl")
    with pytest.raises(BrdfxError) as got:
        emit.translate(str(path), "hlsl")
    assert str(got.value) == (f"{path}:10:27: a right operand of && that writes has no HLSL "
                              "translation here")


@pytest.mark.parametrize("language", LANGUAGES)
def test_translate_writes_what_runs(tmp_path, language):
    """`brdfx translate --to hlsl|wgsl -o OUT` writes the text the backend runs; the HLSL
    compiles with the command its header names, unchanged."""
    from brdfexplorer_export.cli import main
    translation(OWN[0], language)
    out = tmp_path / f"paper_combined.{language}"
    path = os.path.join(HERE, "..", "brdfs", "paper_combined.brdf")
    assert main(["translate", path, "--to", language, "-o", str(out)]) == 0
    text = out.read_text()
    assert emit.translate(path, language) in text and "brdfx_eval" in text
    assert main(["translate", path, "--to", language, "-o", str(out)]) == 0   # its own
    if language == "hlsl":
        spv = tmp_path / "x.spv"
        r = subprocess.run(["glslangValidator", "-D", "-V", "-S", "comp", "-e", "brdfx_eval",
                            str(out), "-o", str(spv)], capture_output=True, text=True)
        assert r.returncode == 0, r.stdout + r.stderr
        assert spv.read_bytes()[:4] == b"\x03\x02#\x07"


def test_eval_backends_print_the_evaluators_numbers(tmp_path):
    from brdfexplorer_export.cli import main
    import json
    translation(OWN[0], "wgsl")
    rows = {}
    for backend in ("numpy", "hlsl", "wgsl"):
        out = tmp_path / f"{backend}.json"
        assert main(["eval", "brdfs/paper_combined.brdf", "--backend", backend,
                     "--json", str(out)]) == 0
        rows[backend] = np.array(json.loads(out.read_text())["rows"])[:, -3:]
    for backend in ("hlsl", "wgsl"):
        a, b = rows["numpy"], rows[backend]
        assert a.shape == b.shape and np.allclose(a, b, rtol=1e-4, atol=1e-6 * np.abs(a).max())


def test_a_construct_without_a_translation_is_one_line_at_its_column(tmp_path):
    bad = tmp_path / "inverse4.brdf"
    bad.write_text("analytic\n::begin parameters\n::end parameters\n::begin shader\n"
                   "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
                   "    return inverse(mat4(L.x))[0].xyz;\n}\n::end shader\n")
    for language in LANGUAGES:
        with pytest.raises(BrdfxError) as got:
            emit.translate(str(bad), language)
        text = str(got.value)
        assert text.startswith(f"{bad}:7:12: inverse of a 4 x 4 matrix has no "
                               f"{language.upper()} translation here"), text


def test_readme_shows_the_hlsl_brdfx_prints():
    import re
    readme = open(os.path.join(HERE, "..", "README.md"), encoding="utf-8").read()
    block = re.search(r"```hlsl\n(.*?)```", readme, re.S).group(1)
    assert block.count("\n") > 5
    assert block in emit.translate(os.path.join(HERE, "..", "brdfs", "paper_combined.brdf"),
                                   "hlsl")
