"""The Vulkan backend (backends/vulkan.py): every file's own GLSL through glslang to
SPIR-V, run by wgpu on lavapipe, against the evaluator in float32 under the tolerance
policy of the Mesa GL cross-check (tests/glsl_harness.py: float32 rounding, the
float64 evaluator's spread, the GPU's documented built-in errors, non-finite values in
kind), on the corpus, brdfs/ and (with BRDFX_REFERENCE_BRDFS) BRDF Explorer's files.
Skipped without wgpu; BRDFX_REQUIRE_GL=1 (CI) turns the skip into a failure."""
from __future__ import annotations

import glob
import os

import numpy as np
import pytest

from brdfexplorer_export.backends import BackendUnavailable, open_brdf
from brdfexplorer_export.errors import BrdfxError
from brdfexplorer_export.glsl import program
from glsl_harness import assert_agrees

HERE = os.path.dirname(__file__)
CORPUS = sorted(glob.glob(os.path.join(HERE, "glsl_corpus", "*.brdf")))
OWN = sorted(glob.glob(os.path.join(HERE, "..", "brdfs", "*.brdf")))
REF = os.environ.get("BRDFX_REFERENCE_BRDFS")
SHIPPED = sorted(glob.glob(os.path.join(REF, "*.brdf"))) if REF else []
# what Vulkan's tools refuse (one line naming the file): a finding of this backend.
# BRDF Explorer's files that overload a built-in (phong.brdf's `reflect`...) meet
# glslang's Vulkan rule on the overloads' precision qualifiers too.
REFUSED = {"overloads.brdf": "glslang refuses it for Vulkan: 'highp' : overloaded "
                             "functions must have the same parameter precision",
           "builtins_bits.brdf": "wgpu refuses its SPIR-V",
           "int_ops.brdf": "wgpu refuses its SPIR-V"}


# what GLSL leaves to the compiler, where the evaluator answers as Mesa's GL does and
# glslang/naga/lavapipe otherwise (the evaluator's domain tracking flags both): run,
# not compared
OPEN = {"edge_values.brdf": "NaN operands (sqrt(-1) != sqrt(-1) is false here, true "
                            "on Mesa's GL)",
        "write_order.brdf": "operands that write what another reads: another order"}


def vulkan(path):
    try:
        return open_brdf(path, "vulkan")
    except BackendUnavailable as exc:
        if os.environ.get("BRDFX_REQUIRE_GL") == "1":
            pytest.fail(str(exc))
        pytest.skip(str(exc))


def agrees(path, trials, n, hemisphere, frame, seed) -> bool:
    """False where Vulkan's tools refuse the file (said in one line naming it)."""
    name = os.path.basename(path)
    try:
        prog = vulkan(path)
    except BrdfxError as exc:
        text = str(exc)
        assert name in text and "\n" not in text, text
        assert name in REFUSED or path in SHIPPED, text
        assert name not in REFUSED or REFUSED[name] in text, text
        return False
    assert name not in REFUSED, f"{name} runs on Vulkan now: take it out of REFUSED"
    if name in OPEN:
        got = prog.evaluate(np.array([[0.0, 0.6, 0.8]]), np.array([[0.6, 0.0, 0.8]]))
        assert got.shape == (1, 3)
        return True
    assert_agrees(program.load(path), prog, name, trials, n, hemisphere, frame, seed,
                  "vulkan")
    return True


@pytest.mark.parametrize("path", CORPUS, ids=[os.path.basename(p) for p in CORPUS])
def test_the_corpus_on_vulkan(path):
    agrees(path, trials=4, n=1500, hemisphere=False, frame=True, seed=11)


@pytest.mark.parametrize("path", OWN, ids=[os.path.basename(p) for p in OWN])
def test_the_exported_files_on_vulkan(path):
    assert agrees(path, trials=4, n=3000, hemisphere=True, frame=False, seed=5)


@pytest.mark.skipif(not SHIPPED, reason="BRDF Explorer's files not here "
                    "(BRDFX_REFERENCE_BRDFS)")
def test_brdf_explorers_files_on_vulkan():
    ran = [agrees(p, trials=3, n=2000, hemisphere=True, frame=False, seed=7) for p in SHIPPED]
    assert sum(ran) >= 30, f"{len(ran) - sum(ran)} of {len(ran)} refused"


def test_eval_backend_vulkan_prints_the_evaluators_numbers(tmp_path):
    from brdfexplorer_export.cli import main
    vulkan("brdfs/blinn_phong.brdf")
    outs = []
    for backend in ("numpy", "vulkan"):
        out = tmp_path / f"{backend}.json"
        assert main(["eval", "brdfs/blinn_phong.brdf", "--backend", backend,
                     "--json", str(out)]) == 0
        outs.append(out.read_text())
    import json
    a, b = (np.array(json.loads(t)["rows"])[:, -3:] for t in outs)
    # lavapipe's pow is Mesa's (exp2(y log2 x)): within 1e-4, as on GL
    assert a.shape == b.shape and np.allclose(a, b, rtol=1e-4, atol=1e-6 * np.abs(a).max())


def test_a_compiler_refusal_is_one_line_at_the_files_line(tmp_path):
    vulkan("brdfs/blinn_phong.brdf")
    bad = tmp_path / "bad.brdf"
    bad.write_text("analytic\n::begin parameters\n::end parameters\n::begin shader\n"
                   "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
                   "    return vec3(undeclared_name);\n}\n::end shader\n")
    with pytest.raises(BrdfxError) as got:
        from brdfexplorer_export.backends import vulkan as vk
        from brdfexplorer_export.brdf.file import load_file
        vk.VulkanProgram(load_file(str(bad)))
    text = str(got.value)
    assert text.startswith(f"{bad}:7: glslang refuses it for Vulkan:") and "\n" not in text
