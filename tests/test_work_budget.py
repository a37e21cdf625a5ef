"""The work budget (glsl/work.py): tiny files that would run for hours are refused with
a located one-line error, counted as they run (NumPy) or estimated before compiling
(GL); deep nesting compiles in linear time; Ctrl-C in the deep-recursion worker ends
with one line and status 130. Work is bounded by counts and CPU time, never a clock."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from brdfexplorer_export import BrdfxError, loads
from brdfexplorer_export.cli import main
from brdfexplorer_export.glsl import work

from workcount import calls

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HEAD = "analytic\n::begin parameters\nfloat n 1 10 2\n::end parameters\n::begin shader\n"
BRDF = "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) {\n"
L0 = np.array([0.0, 0.0, 1.0])


def text(body, functions=""):
    return HEAD + functions + BRDF + body + "\n}\n::end shader\n"


THREE_LOOPS = text("float s = 0.0;\nfor (int i = 0; i < 60000; i++)\n"
                   "for (int j = 0; j < 60000; j++)\nfor (int k = 0; k < 60000; k++)\n"
                   "s += 1.0;\nreturn vec3(s);")
CALLS = ("float f0(float x) { return x + 1.0; }\n"
         + "".join(f"float f{i}(float x) {{ return f{i - 1}(x) + f{i - 1}(x); }}\n"
                   for i in range(1, 41)))
DOUBLING_CALLS = text("return vec3(f40(n));", CALLS)


def nested_loops(depth, inner="s += 1.0;"):
    return text("float s = 0.0;\n" + "for (int i = 0; i < 1; i++)\n" * depth + inner
                + "\nreturn vec3(s);")


def nested_blocks(depth):
    return text("float s = n;\n" + "{ float s = s + 1.0;\n" * depth + "}\n" * depth
                + "return vec3(s);")


def cpu(fn):
    t = time.process_time()
    out = fn()
    return out, time.process_time() - t


@pytest.mark.parametrize("source, lines", [(THREE_LOOPS, {10}),          # innermost loop
                                           (DOUBLING_CALLS, set(range(6, 47)))])  # a call
def test_endless_work_is_refused_located_within_the_budget(source, lines):
    brdf = loads(source, "w.brdf")
    with pytest.raises(BrdfxError, match="work budget") as e:
        brdf.evaluate(L0, L0, max_work=20000)
    assert e.value.file == "w.brdf" and e.value.line in lines and e.value.column == 1
    assert "--max-work" in e.value.message
    # the default budget stops them too (about a second of CPU on one lane)
    with pytest.raises(BrdfxError, match="more than 1000000 operations"):
        brdf.evaluate(L0, L0)


def test_the_budget_is_charged_per_operation_not_per_lane():
    """Budget is per sample: 361 lanes of a loop cost what one lane costs."""
    brdf = loads(text("float s = 0.0;\nfor (int i = 0; i < 1000; i++) s += n;\n"
                      "return vec3(s);"))
    V = np.tile(L0, (361, 1))
    assert np.all(brdf.evaluate(L0, V, max_work=20000) == 2000.0)
    with pytest.raises(BrdfxError, match="work budget"):
        brdf.evaluate(L0, V, max_work=2000)
    with work.limit(2000):   # the CLI's --max-work sets this default
        with pytest.raises(BrdfxError, match="work budget"):
            brdf.evaluate(L0, V)
    assert np.all(brdf.evaluate(L0, V) == 2000.0)


def test_the_cli_option_raises_and_lowers_the_budget(tmp_path, capsys):
    f = tmp_path / "loops.brdf"
    f.write_text(text("float s = 0.0;\nfor (int i = 0; i < 3000; i++) s += n;\n"
                      "return vec3(s);"))
    assert main(["eval", str(f), "--samples", "hemisphere:2", "--max-work", "100"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"brdfx: error: {f}:8:1: ") and "--max-work" in err
    assert len(err.splitlines()) == 1
    assert main(["eval", str(f), "--samples", "hemisphere:2", "--max-work", "1e5"]) == 0
    assert main(["eval", str(f), "--max-work", "0"]) == 2


def test_static_estimate_matches_what_runs():
    for source in (nested_loops(50, "for (int k = 0; k < 20; k += 2) s += n;"),
                   text("float s = 0.0;\nfor (int i = 10; i >= 0; i--) s += n;\n"
                        "return vec3(s);"),
                   text("return vec3(f8(n));", CALLS.split("float f9")[0])):
        brdf = loads(source)
        est = work.estimate(brdf)
        brdf.evaluate(L0, L0, max_work=est)              # the estimate is enough
        with pytest.raises(BrdfxError, match="work budget"):
            brdf.evaluate(L0, L0, max_work=est // 2)     # and not far above what runs
    # exponential call trees and nested counted loops, without running them
    (est, took) = cpu(lambda: work.estimate(loads(DOUBLING_CALLS)))
    assert est > 2 ** 40 and took < 1.0
    assert work.estimate(loads(THREE_LOOPS)) > 60000 ** 3


def test_gl_backend_refuses_before_compiling(monkeypatch):
    from brdfexplorer_export.backends import gl
    from brdfexplorer_export.brdf.file import loads_file
    compiled = []
    monkeypatch.setattr(gl, "context", lambda: compiled.append(1))
    for source in (THREE_LOOPS, DOUBLING_CALLS):
        with pytest.raises(BrdfxError, match="estimated before compiling") as e:
            gl.GLProgram(loads_file(source, "g.brdf"))
        assert e.value.file == "g.brdf" and e.value.line is not None
    assert compiled == []   # Mesa was never asked


@pytest.mark.parametrize("make, depth", [(nested_loops, 3000), (nested_blocks, 3000)])
def test_deep_nesting_compiles_in_linear_work(make, depth):
    """3000 nested loops (29 s at 2000 once) and shadowing blocks (over 60 s once)."""
    def go(d):
        b = loads(make(d))
        return b.evaluate(L0, L0, precision="float64")
    # calls counted, not CPU time (which a busy machine inflates): x4 depth ~ x4 calls
    small, made_small = calls(go, depth // 4)
    big, made_big = calls(go, depth)
    assert big[2] == (1.0 if make is nested_loops else 2.0)
    assert made_big < 6 * made_small, (made_small, made_big)


SLOW_DEEP = nested_loops(3000, "for (int k = 0; k < 100000000; k++) s += 1.0;")
MARK = "brdfx-test: deep worker started"


@pytest.mark.parametrize("workers_before_signal", [1, 3])
def test_ctrl_c_in_the_deep_worker_is_one_line_and_130(tmp_path, workers_before_signal):
    """SIGINT while the deep worker runs (load's parse, or the evaluation itself): the
    worker stops before the recursion limit is put back; one line, exit status 130."""
    f = tmp_path / "deep.brdf"
    f.write_text(SLOW_DEEP)
    script = (
        "import sys\n"
        "from brdfexplorer_export.glsl import deep\n"
        "join = deep._join\n"
        "def marked(w):\n"
        f"    print({MARK!r}, file=sys.stderr, flush=True)\n"
        "    join(w)\n"
        "deep._join = marked\n"
        "from brdfexplorer_export.cli import main\n"
        f"sys.exit(main(['eval', {str(f)!r}, '--max-work', '1e12']))\n")
    env = dict(os.environ, PYTHONPATH=ROOT)
    proc = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE,
                            stdout=subprocess.DEVNULL, text=True, env=env)
    seen = 0
    for line in proc.stderr:
        seen += line.strip() == MARK
        if seen == workers_before_signal:
            break
    assert seen == workers_before_signal
    proc.send_signal(signal.SIGINT)
    rest = proc.stderr.read()
    assert proc.wait(timeout=120) == 130, rest
    assert rest.strip() == "brdfx: interrupted", rest


def test_ctrl_c_while_mesa_compiles_is_one_line_and_130(tmp_path):
    """moderngl holds the interpreter while Mesa compiles: SIGINT must still end the
    process with one line and status 130 (backends/sigint.py)."""
    from brdfexplorer_export.backends import gl
    try:
        gl.context()
    except gl.GLUnavailable as exc:
        if os.environ.get("BRDFX_REQUIRE_GL", "") not in ("", "0"):
            raise
        pytest.skip(f"no GL: {exc}")
    f = tmp_path / "calls.brdf"   # 2^16 calls inlined: Mesa compiles for minutes
    f.write_text(text("return vec3(f16(n));", "float f0(float x) { return sin(x); }\n" + "".join(
        f"float f{i}(float x) {{ return f{i - 1}(x) * 1.0001 + f{i - 1}(x * 0.5); }}\n"
        for i in range(1, 17))))
    script = (
        "import sys, contextlib\n"
        "from brdfexplorer_export.backends import sigint\n"
        "inner = sigint.ends_process\n"
        "@contextlib.contextmanager\n"
        "def marked():\n"
        "    with inner():\n"
        f"        print({MARK!r}, file=sys.stderr, flush=True)\n"
        "        yield\n"
        "sigint.ends_process = marked\n"
        "from brdfexplorer_export.cli import main\n"
        f"sys.exit(main(['eval', {str(f)!r}, '--backend', 'gl', '--max-work', '1e9']))\n")
    proc = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE,
                            stdout=subprocess.DEVNULL, text=True,
                            env=dict(os.environ, PYTHONPATH=ROOT))
    assert proc.stderr.readline().strip() == MARK
    proc.send_signal(signal.SIGINT)
    rest = proc.stderr.read()
    assert proc.wait(timeout=120) == 130, rest
    assert rest.strip() == "brdfx: interrupted", rest
