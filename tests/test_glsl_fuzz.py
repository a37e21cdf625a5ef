"""Robustness of the loader: mutated valid files (the long-table
brdfs/paper_combined.brdf as well as the small corpus shaders), random token soup and
random text either load (and evaluate) or raise BrdfxError, never anything else, each
after work bounded by the text's length. The work is counted in calls
(tests/workcount.py), not timed, so a loaded machine passes. The fixed cases are the
ones that once took minutes or raised bare Python errors. tools/fuzz_loader.py runs the
same mutations for as long as asked.
"""
from __future__ import annotations

import glob
import os
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from brdfexplorer_export import BrdfxError
from brdfexplorer_export import loads

from glsl_harness import FUZZ_TOKENS, load_and_run, mutate
from workcount import calls

HERE = os.path.dirname(__file__)
SMALL = sorted(glob.glob(os.path.join(HERE, "glsl_corpus", "*.brdf")))
TABLE = os.path.join(HERE, "..", "brdfs", "paper_combined.brdf")
HEAD = "analytic\n::begin parameters\nfloat n 1 10 2\n::end parameters\n::begin shader\n"
BRDF = "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { "


def budget(text) -> int:
    """Calls allowed to load and evaluate text: at most 13 per byte and 73000 for a
    small file were made when this was written; the cases that once ran for minutes
    made many millions."""
    return 100_000 + 30 * len(text)


def bounded(text, fn=load_and_run):
    out, made = calls(fn, text)
    assert made <= budget(text), f"{made} calls > {budget(text)} for {text[:200]!r}..."
    if isinstance(out, Exception):
        raise out
    return out


def shader(body):
    return HEAD + BRDF + body + " }\n::end shader\n"


def _table_text():
    return open(TABLE).read()


def _table_numbers(text):
    """Offsets of a digit inside the first and the middle number of the long
    const float[] table (a typo in the middle once made the loader run for minutes)."""
    m = re.search(r"const\s+float\s*\w*\s*\[\d*\]\s*\w*\s*(\[\d*\])?\s*=", text)
    assert m, "paper_combined.brdf has no const float[] table"
    nums = [x.start() + m.end() + 2
            for x in re.finditer(r"\d\.\d", text[m.end():text.index(";", m.end())])]
    return nums[0], nums[len(nums) // 2]


def test_typos_in_the_long_table_are_refused_at_once_and_located():
    text = _table_text()
    cases = []
    for i in _table_numbers(text):
        j = text.index(",", i)
        cases += [text[:i] + "x" + text[i:], text[:j] + text[j + 1:],
                  text[:j] + ",," + text[j + 1:], text[:i] + ")" + text[i:]]
    for bad in cases:
        with pytest.raises(BrdfxError) as e:
            bounded(bad, lambda t: loads(t, "p.brdf"))
        assert e.value.line is not None and e.value.column is not None, str(e.value)
        assert "syntax error" in e.value.message


def test_long_expressions_and_deep_nesting_load_and_evaluate():
    L = np.array([[0.0, 0.0, 1.0]])
    cases = [("float f = n" + " + n * 0.5" * 3000 + "; return vec3(f);", 3002.0),
             ("return vec3(" + "(" * 200 + "n" + ")" * 200 + ");", 2.0),
             ("return vec3(" + "(" * 4000 + "n" + ")" * 4000 + ");", 2.0),
             ("float f = " + "(n + " * 1500 + "n" + ")" * 1500 + "; return vec3(f);", 3002.0),
             ("float f = " + "- " * 3000 + "n; return vec3(f);", 2.0),
             ("vec3 v = L" + ".xyz" * 2000 + "; return v;", 1.0)]
    for body, want in cases:
        out = bounded(shader(body), lambda t: loads(t).evaluate(L, L))
        assert out[0, 2] == want


def test_nesting_beyond_the_limit_says_so():
    with pytest.raises(BrdfxError) as e:
        loads(shader("return vec3(" + "(" * 6000 + "n" + ")" * 6000 + ");"), "d.brdf")
    assert "nested more than 5000 levels" in e.value.message and e.value.line == 6


@pytest.mark.parametrize("body", [
    "int i = " + "9" * 100000 + "; return vec3(1.0);",
    "float f = " + "9" * 100000 + ".0; return vec3(f);",
    "return vec3(" + "1.0 + " * 10000 + "1.0);",
    "float f = 1.0;" + " f += 1.0;" * 5000 + " return vec3(f);",
    "return vec3(n" + ", n" * 20000 + ");",
    "return vec3(" + "(" * 30000 + "n);",
    "return vec3(n)" + ")" * 30000 + ";",
    "{" * 30000,
    "return vec3(" + "-" * 60000 + "n);",
])
def test_huge_inputs_finish_after_bounded_work(body):
    bounded(shader(body))


def test_mutated_long_table_file():
    text = _table_text()
    rng = np.random.default_rng(1)
    outcomes = [bounded(mutate(text, rng)) for _ in range(60)]
    assert "refused" in outcomes


def test_mutated_small_files():
    texts = [open(p).read() for p in SMALL]
    rng = np.random.default_rng(2)
    outcomes = [bounded(mutate(texts[rng.integers(len(texts))], rng)) for _ in range(250)]
    assert "refused" in outcomes and "loaded" in outcomes


@settings(max_examples=60, deadline=None)   # a wall-clock deadline fails loaded machines
@given(st.lists(st.sampled_from(FUZZ_TOKENS), max_size=60).map(" ".join))
def test_random_token_soup_in_a_shader(body):
    load_and_run("analytic\n::begin parameters\nfloat x 0 1 0.5\n::end parameters\n"
                 f"::begin shader\n{body}\n::end shader\n")


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.text(max_size=300))
def test_random_text(text):
    load_and_run(text)
    load_and_run("analytic\n::begin shader\n" + text + "\n::end shader\n")
