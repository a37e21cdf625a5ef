"""The loader's two size limits (documented in glsl/parser.py and glsl/tokens.py): a
file of any size is loaded or refused after work bounded by its length, with an error
naming the limit; shaders of the size Mesa users write load. The work is counted in calls
(tests/workcount.py), not timed: in a busy CI, loads of 0.65-0.76 s of CPU on a
quiet box took 2.04-2.29 s. tools/bench_loader.py measures the time."""
import re

import numpy as np
import pytest

from brdfexplorer_export import BrdfxError, loads

from workcount import calls

# calls per byte of text; 1.9-3.3 for the cases below when this was written, where a
# stage quadratic in the text would make thousands
CALLS_PER_BYTE = 8


def shader(expr: str) -> str:
    return ("analytic\n::begin parameters\nfloat n 1 256 10\n::end parameters\n"
            "::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
            f"    return vec3({expr});\n}}\n::end shader\n")


def bounded_refusal(text, match):
    err, made = calls(loads, text, "big.brdf")
    assert isinstance(err, BrdfxError) and re.search(match, str(err)), err
    assert made < CALLS_PER_BYTE * len(text), made
    assert str(err).startswith("big.brdf:8:")     # located in the file
    return err


def test_a_3000_term_expression_loads_and_evaluates():
    prog = loads(shader(" + ".join(["n * 0.5"] * 3000)))
    out = prog.evaluate([0, 0, 1], [0, 0, 1], params={"n": 2.0}, precision="float64")
    assert np.allclose(out, 3000.0)


def test_too_many_operations_are_refused_after_bounded_work():
    bounded_refusal(shader(" + ".join(["n"] * 100000)), "more than 50000 operators")


def test_too_many_tokens_are_refused_after_bounded_work():
    bounded_refusal(shader("+".join(["n*L.x"] * 160000)), "more than 400000 tokens")


def test_a_megabyte_table_loads_after_bounded_work():
    values = ", ".join(f"{0.001 * i:.6f}" for i in range(90000))
    text = shader("T[int(n)]").replace(
        "vec3 BRDF", f"const float T[90000] = float[90000]({values});\nvec3 BRDF")
    assert len(text) > 900_000
    prog, made = calls(loads, text)
    assert made < CALLS_PER_BYTE * len(text), made
    assert np.allclose(prog.evaluate([0, 0, 1], [0, 0, 1], params={"n": 7.0}), 0.007)


def _shapes():
    import importlib.util
    import os
    path = os.path.join(os.path.dirname(__file__), "..", "tools", "bench_loader.py")
    spec = importlib.util.spec_from_file_location("bench_loader", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("shape", ["functions", "statements", "swizzles"])
def test_loading_work_is_linear_in_the_text(shape):
    """tools/bench_loader.py's shapes at a quarter and at full size: the calls made grow
    about linearly (a quadratic stage would make 16 times as many), and are few per
    byte of text. Counted, not timed: tools/bench_loader.py times them."""
    make = getattr(_shapes(), shape)
    full = {"functions": 12000, "statements": 24000, "swizzles": 12000}[shape]
    quarter, whole = make(full // 4), make(full)
    made = [calls(loads, text)[1] for text in (quarter, whole)]
    assert made[1] < 6 * made[0], made
    # 6 to 13 calls per byte when this was written; a quadratic stage at the quarter
    # size (50-120 kB) makes thousands
    assert made[0] < 20 * len(quarter), made
