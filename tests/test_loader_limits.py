"""The loader's two size limits (documented in glsl/parser.py and glsl/tokens.py): a
file of any size is loaded or refused within the time bound, with an error naming
the limit; shaders of the size Mesa users write load. Bounds are CPU time
(time.process_time), so a loaded machine passes."""
import time

import numpy as np
import pytest

from brdfexplorer_export import BrdfxError, loads

BOUND_S = 2.0


def shader(expr: str) -> str:
    return ("analytic\n::begin parameters\nfloat n 1 256 10\n::end parameters\n"
            "::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
            f"    return vec3({expr});\n}}\n::end shader\n")


def timed_refusal(text, match):
    t0 = time.process_time()
    with pytest.raises(BrdfxError, match=match) as info:
        loads(text, "big.brdf")
    assert time.process_time() - t0 < BOUND_S
    assert str(info.value).startswith("big.brdf:8:")     # located in the file
    return info.value


def test_a_3000_term_expression_loads_and_evaluates():
    prog = loads(shader(" + ".join(["n * 0.5"] * 3000)))
    out = prog.evaluate([0, 0, 1], [0, 0, 1], params={"n": 2.0}, precision="float64")
    assert np.allclose(out, 3000.0)


def test_too_many_operations_are_refused_in_time():
    timed_refusal(shader(" + ".join(["n"] * 100000)), "more than 50000 operators")


def test_too_many_tokens_are_refused_in_time():
    timed_refusal(shader("+".join(["n*L.x"] * 160000)), "more than 400000 tokens")


def test_a_megabyte_table_loads_in_time():
    values = ", ".join(f"{0.001 * i:.6f}" for i in range(90000))
    text = shader("T[int(n)]").replace(
        "vec3 BRDF", f"const float T[90000] = float[90000]({values});\nvec3 BRDF")
    assert len(text) > 900_000
    t0 = time.process_time()
    prog = loads(text)
    assert time.process_time() - t0 < BOUND_S
    assert np.allclose(prog.evaluate([0, 0, 1], [0, 0, 1], params={"n": 7.0}), 0.007)


def _shapes():
    import importlib.util
    import os
    path = os.path.join(os.path.dirname(__file__), "..", "tools", "bench_loader.py")
    spec = importlib.util.spec_from_file_location("bench_loader", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _python_calls(text) -> int:
    """Python and C function calls made while loading text: work counted, not timed."""
    import sys
    n = [0]

    def count(frame, event, arg):
        n[0] += 1
    sys.setprofile(count)
    try:
        loads(text)
    finally:
        sys.setprofile(None)
    return n[0]


@pytest.mark.parametrize("shape", ["functions", "statements", "swizzles"])
def test_loading_time_is_linear_in_the_text(shape):
    """tools/bench_loader.py's shapes at a quarter and at full size: CPU time grows
    about linearly (a quadratic stage would take 16 times as long), and the calls made
    per byte of text are few. The calls are counted, not timed: the CPU time of one
    load doubled here when both cores' hyperthreads were busy."""
    make = getattr(_shapes(), shape)
    full = {"functions": 12000, "statements": 24000, "swizzles": 12000}[shape]
    times = []
    for count in (full // 4, full):
        text = make(count)
        t0 = time.process_time()
        loads(text)
        times.append(time.process_time() - t0)
    assert times[1] < 6 * times[0] + 0.3, times
    # 12 to 26 profile events per byte when this was written; a quadratic stage at the
    # quarter size (50-120 kB) makes thousands
    quarter = make(full // 4)
    assert _python_calls(quarter) < 40 * len(quarter)
