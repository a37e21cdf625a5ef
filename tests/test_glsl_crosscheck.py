"""The Mesa cross-check tier: the NumPy evaluator against a real GLSL compiler.

Every shader of tests/glsl_corpus/ (written for these tests, one or more constructs
each) and every file in brdfs/ runs in both the evaluator (float32) and Mesa llvmpipe
(gl.GLProgram, a #version 410 shader built like BRDF Explorer's templates) on the same
random directions (plus fixed edge directions) and random slider values; every lane
and channel must agree within the tolerance policy of tests/glsl_harness.py.
Skipped, with the reason, only when no OpenGL 4.1 context can be made; with
BRDFX_REQUIRE_GL=1 (CI) a missing context is a failure. The files BRDF Explorer ships
are checked too when BRDFX_REFERENCE_BRDFS names a folder holding them (they are not
part of this repository).
"""
from __future__ import annotations

import glob
import os

import numpy as np
import pytest

from brdfexplorer_export.backends import gl
from brdfexplorer_export.brdf.file import load_file
from brdfexplorer_export.glsl.program import from_file

from glsl_harness import assert_agrees, compare

HERE = os.path.dirname(__file__)
CORPUS = sorted(glob.glob(os.path.join(HERE, "glsl_corpus", "*.brdf")))
SHIPPED = sorted(glob.glob(os.path.join(HERE, "..", "brdfs", "*.brdf")))
REFERENCE = os.environ.get("BRDFX_REFERENCE_BRDFS")


@pytest.fixture(scope="module")
def glctx(gl_context):
    # the skip-or-fail rule (BRDFX_REQUIRE_GL) lives in conftest.gl_context
    return gl_context


def _check(path, trials, n, hemisphere, frame, seed):
    bf = load_file(path)
    assert_agrees(from_file(bf), gl.GLProgram(bf), os.path.basename(path), trials, n,
                  hemisphere, frame, seed)


@pytest.mark.parametrize("path", CORPUS, ids=[os.path.basename(p) for p in CORPUS])
def test_corpus_agrees_with_mesa(glctx, path):
    _check(path, trials=4, n=1500, hemisphere=False, frame=True, seed=11)


@pytest.mark.parametrize("path", SHIPPED, ids=[os.path.basename(p) for p in SHIPPED])
def test_exported_files_agree_with_mesa(glctx, path):
    _check(path, trials=4, n=3000, hemisphere=True, frame=False, seed=5)


def test_corpus_is_complete():
    assert len(CORPUS) >= 20
    assert len(SHIPPED) >= 1


@pytest.mark.skipif(not REFERENCE, reason="set BRDFX_REFERENCE_BRDFS to a folder of BRDF "
                    "Explorer's shipped .brdf files to check them too")
def test_reference_files_agree_with_mesa(glctx):
    files = sorted(glob.glob(os.path.join(REFERENCE, "*.brdf")))
    assert files, f"no .brdf files in {REFERENCE}"
    for path in files:
        _check(path, trials=3, n=2000, hemisphere=True, frame=False, seed=7)


def test_the_policy_catches_real_differences():
    ev = np.array([[1.0, 0.5, 0.0]])
    assert len(compare(ev, ev, ev)) == 0
    assert len(compare(ev, ev, ev * (1 + 1e-4))) == 1          # 1e-4 relative: too far
    assert len(compare(ev, ev, ev + [0, 0, 1e-5])) == 1         # absolute, near zero
    assert len(compare(ev, ev, np.array([[1.0, 0.5, np.nan]]))) == 1   # NaN vs a number
    assert len(compare(np.array([[np.inf, 0, 0]]), ev, np.array([[-np.inf, 0, 0]]))) == 1
    # a lane whose float64 result moves by 1e-3 may differ by about that much
    assert len(compare(ev, ev + [1e-3, 0, 0], ev + [2e-3, 0, 0])) == 0
