"""The measurement method itself: baseline subtraction, a slower method measures slower,
reported errors match a direct computation, select's decision rule.

Timing assertions are orderings with large margins only (this runs on 2 busy cores);
GL tests skip visibly without EGL unless BRDFX_REQUIRE_GL=1 (conftest.gl_context).
"""
from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from brdfexplorer_export.analysis import accuracy
from brdfexplorer_export.backends import gl
from brdfexplorer_export.bench import timing
from brdfexplorer_export import cli
from brdfexplorer_export import lobes
from brdfexplorer_export.lobes import closed_forms
from brdfexplorer_export.analysis import stability
from brdfexplorer_export.analysis import variants
from brdfexplorer_export.bench import choose as sel
from brdfexplorer_export.errors import BrdfxError


def all_variants():
    """Primary variants first, then the other deliveries (no duplicates)."""
    seen, out = set(), []
    for v in variants.primary_variants() + variants.delivery_variants():
        if v.id not in seen:
            seen.add(v.id)
            out.append(v)
    return out


def _slow_glsl(m, d):
    """pow(c, n) plus a loop of 12 dependent transcendental operations (the loop result
    is folded into the value so the compiler cannot drop it)."""
    return lobes.Glsl((), f"float {m.function_name}(float c, float n)\n{{\n"
                          "    float x = c;\n"
                          "    for (int k = 0; k < 12; ++k)\n"
                          "        x = sin(x * 1.3 + 0.1) + exp2(-x) * 0.5;\n"
                          "    return pow(c, n) + 1.0e-20 * x;\n}\n")


SLOW = lobes.Method("slow_pow", "pow with 12 extra transcendental steps", closed_forms.exact,
                    _slow_glsl, exact=True, cost_class="deliberately slow")


@pytest.fixture
def with_slow_method(monkeypatch):
    """A registry-like method added to the registry, as the lead's issue 6 will do."""
    monkeypatch.setattr(lobes, "METHODS", lobes.METHODS + (SLOW,))
    monkeypatch.setattr(lobes, "BY_NAME", {**lobes.BY_NAME, SLOW.name: SLOW})
    return SLOW


@pytest.fixture(scope="module")
def ctx(gl_context):
    c = gl_context  # conftest: skipped visibly without EGL, a failure under BRDFX_REQUIRE_GL
    if c.version_code < 430:
        pytest.skip(f"compute shaders need GL 4.3, have {c.version_code}")
    return c


# ---------------------------------------------------------------- timing method

def test_registry_iteration_picks_up_a_new_method(with_slow_method):
    ids = [v.id for v in all_variants()]
    assert "slow_pow" in ids
    assert [m.name for m in lobes.METHODS if m.name in ids or any(
        i.startswith(m.name + "/") for i in ids)] == [m.name for m in lobes.METHODS]


def test_baseline_is_subtracted_and_slow_method_measures_slower(ctx, with_slow_method):
    empty_copy = timing.lobe_program(ctx, "empty_copy", timing.EMPTY_LOBE, "brdfx_empty")
    slow = variants.Variant("slow_pow")
    res, iters = timing.time_lobes(ctx, [slow], repeats=5, target_ms=6.0, groups=64)
    # the same again with an empty-lobe copy measured side by side
    empty = timing.lobe_program(ctx, "_empty", timing.EMPTY_LOBE, "brdfx_empty")
    pow_prog = timing.lobe_program(ctx, "_pow", timing.POW.glsl(), timing.POW.function_name)
    res2 = timing.time_programs(ctx, [empty_copy], empty, pow_prog, groups=64, iters=iters,
                               repeats=5)
    evals = 64 * timing.LOCAL_SIZE * iters
    harness_ns = res2["_empty"].raw_ms * 1e6 / evals
    assert res["_empty"].cost_ns == 0.0 and res2["_empty"].cost_ns == 0.0
    # the empty harness itself takes real time; an identical copy costs ~nothing after
    # the subtraction (far below the harness time and below pow)
    assert harness_ns > 0
    assert abs(res2["empty_copy"].cost_ns) < 0.5 * harness_ns
    assert abs(res2["empty_copy"].cost_ns) < 0.5 * res2["_pow"].cost_ns
    # 12 sin + exp2 steps on top of pow: several times pow, with a wide margin
    assert res["slow_pow"].cost_ns > 2.0 * res["_pow"].cost_ns > 0
    assert res["slow_pow"].cost_vs_pow > 2.0
    assert len(res["slow_pow"].rounds) == 5
    assert math.isfinite(res["slow_pow"].checksum)


def test_file_level_timing_runs_whole_files(ctx):
    v = [variants.Variant(m.name) for m in lobes.METHODS if not m.has_coefficients][:2]
    res, iters = timing.time_files(ctx, v, repeats=3, target_ms=3.0, groups=32)
    assert iters >= 1
    for x in v:
        assert res[x.id].cost_ns > 0      # a whole BRDF is never free
        assert math.isfinite(res[x.id].checksum)


def test_file_source_drives_n_per_evaluation():
    from brdfexplorer_export.brdf import export
    bf = export.build(export.ExportSpec("x", (lobes.METHODS[0].name,)))
    src, has_n = timing.file_source(bf)
    assert has_n and "uniform float n;" not in src and "\nfloat n;\n" in src
    assert "n = nn;" in src


# ---------------------------------------------------------------- errors

def test_reported_errors_match_direct_computation_float64():
    v = variants.Variant("schlick")
    rows = accuracy.sweep(accuracy.ReferenceLobe(), v, [10.0, 100.0], "float64")
    for r in rows:
        n = r["n"]
        c = np.linspace(0.0, 1.0, 2_000_001)
        f = c / (n - n * c + c)
        e = c ** n
        err = np.abs(f - e)
        assert r["lobe_max_abs"] == pytest.approx(err.max(), rel=1e-3)
        epi = e >= 0.5
        assert r["epicenter_max_rel"] == pytest.approx((err[epi] / e[epi]).max(), rel=1e-3)
        rms = math.sqrt(np.mean(err ** 2))           # c uniform on [0, 1]
        assert r["rms"] == pytest.approx(rms, rel=1e-3)


def test_reported_errors_match_direct_computation_float32_on_gl(ctx):
    v = variants.Variant("schlick")
    ev = accuracy.GLLobe(ctx)
    n = 25.0
    row = accuracy.sweep(ev, v, [n], "float32")[0]
    c = accuracy.c_grid(n)
    c32 = c.astype(np.float32)
    n32 = np.float32(n)
    f = (c32 / (n32 - n32 * c32 + c32)).astype(np.float64)    # schlick in float32
    got = ev(v, c, np.full(c.size, n))
    assert np.allclose(got, f, rtol=3e-7, atol=3e-8)
    err = np.abs(f - c ** n)
    assert row["lobe_max_abs"] == pytest.approx(err.max(), rel=1e-4)


def test_c_grid_resolves_the_lobe_at_large_n():
    for n in (1.0, 256.0, 1e4, 1e5):
        c = accuracy.c_grid(n)
        q = 0.5 ** (1.0 / n)
        assert c[0] == 0.0 and c[-1] == 1.0 and np.all(np.diff(c) > 0)
        assert (c >= q).sum() > 50          # the epicenter is sampled densely
        assert np.float32(q) in c.astype(np.float32)


def test_n_grid_covers_integers_and_log_grid():
    ns = accuracy.n_grid()
    assert set(range(1, 257)) <= set(ns.tolist())
    assert ns.max() == 1e4 and len(ns[ns > 256]) >= 32
    assert all(x in ns for x in accuracy.REPORT_N)


# ---------------------------------------------------------------- stability

def test_stability_reports_clamping_and_refusal(ctx):
    ev = accuracy.GLLobe(ctx)
    table = variants.Variant("paper_combined", lobes.Delivery(mode="table",
                                                              n_range=(1.0, 1000.0)))
    cell = stability.cell(ev, table, 1e5, "float32", quick=True)
    assert cell["status"] == "clamped to 1000"
    lit = variants.Variant("paper_combined", lobes.Delivery(mode="literal", n=100.0))
    assert stability.cell(ev, lit, 0.5, "float32", quick=True)["status"].startswith("refused")
    closed = variants.Variant("paper_combined", lobes.Delivery(mode="closed-form",
                                                               n_range=(1.0, 1e4)))
    assert stability.cell(ev, closed, 0.5, "float32", quick=True)["status"] == "clamped to 1"


def test_monomial_cubic_fails_in_float32_where_stable_form_holds(ctx):
    ev = accuracy.GLLobe(ctx)
    rows = {}
    for form in ("stable", "paper"):
        v = variants.Variant("paper_cubic", lobes.Delivery(mode="literal", n=1e4, form=form))
        rows[form] = accuracy.sweep(ev, v, [1e4], "float32", quick=True)[0]
    assert rows["stable"]["epicenter_max_rel"] < 0.01
    assert rows["paper"]["epicenter_max_rel"] > 10 * rows["stable"]["epicenter_max_rel"]


# ---------------------------------------------------------------- select

def _cands(costs=None):
    """Candidates with a cost relative to pow per target (default: one timed target)."""
    base = {"blinn_phong": 1.0, "schlick": 0.1, "spherical_gaussian": 0.3, "exp2_log2": 0.9}
    errs = {"blinn_phong": 1e-6, "schlick": 0.2, "spherical_gaussian": 1e-3, "exp2_log2": 1e-6}
    costs = costs or {"llvmpipe": {k: (v, 0.01) for k, v in base.items()}}
    out = []
    for name in base:
        c = sel.Candidate(variants.Variant(name), name, max_error=errs[name], worst_n=10.0)
        c.costs = {t: {"vs_pow": by[name][0], "tie": by[name][1]} for t, by in costs.items()}
        out.append(c)
    return out


def test_select_picks_the_cheapest_within_tolerance():
    c = _cands()
    w = sel.choose(c, 2e-3)
    assert w.label == "spherical_gaussian"
    by = {x.label: x for x in c}
    assert not by["schlick"].kept and "0.2" in by["schlick"].reason
    assert by["exp2_log2"].kept and "0.90 x pow on llvmpipe" in by["exp2_log2"].reason
    assert sel.choose(_cands(), 1e-5).label == "exp2_log2"
    assert sel.choose(_cands(), 1.0).label == "schlick"


def test_select_judges_by_the_worst_target_and_ties_go_to_accuracy():
    # spherical_gaussian is cheapest on llvmpipe but the dearest on sm_90: the worst
    # target decides, so exp2_log2 wins (0.85 on its worst target, gfx-like)
    costs = {"llvmpipe": {"blinn_phong": (1.0, 0.01), "schlick": (0.1, 0.01),
                          "spherical_gaussian": (0.3, 0.01), "exp2_log2": (0.8, 0.01)},
             "sm_90": {"blinn_phong": (1.0, 0.06), "schlick": (0.5, 0.06),
                       "spherical_gaussian": (2.0, 0.06), "exp2_log2": (0.85, 0.06)}}
    c = _cands(costs)
    w = sel.choose(c, 2e-3)
    assert w.label == "exp2_log2" and w.worst == (0.85, "sm_90")
    assert "selected" in w.reason and "sm_90" in w.reason
    # a tie at equal error goes to the simpler method: blinn_phong, the first of pow's
    # spellings in the registry's order, whichever of the two measured cheaper
    costs["sm_90"]["exp2_log2"] = (0.95, 0.06)
    c = _cands(costs)
    w = sel.choose(c, 2e-3)
    assert w.label == "blinn_phong" and "simpler" in w.reason
    assert "as accurate and simpler" in {x.label: x for x in c}["exp2_log2"].reason
    # within one resolution step of the cheapest, the more accurate one wins
    costs["sm_90"]["exp2_log2"] = (0.99, 0.06)
    costs["llvmpipe"]["exp2_log2"] = (0.9, 0.01)
    c = _cands(costs)
    by = {x.label: x for x in c}
    by["blinn_phong"].max_error = 1e-7          # pow: 1.00, within 0.06 of 0.99
    w = sel.choose(c, 2e-3)
    assert w.label == "blinn_phong" and "a tie" in w.reason
    assert "which is more accurate" in by["exp2_log2"].reason


def test_select_refuses_impossible_and_bad_tolerances():
    c = _cands()
    assert sel.choose(c, 1e-9) is None
    msg = sel.impossible_message(c, "lobe_max_abs", 1e-9, 1, 10)
    assert "no method meets tolerance 1e-09" in msg and "blinn_phong" in msg
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(BrdfxError):
            sel.choose(_cands(), bad)


def test_candidates_cover_registry_and_respect_domains():
    cands = sel.candidate_variants(0.5, 10.0)
    dropped = [c for c in cands if c.variant is None]
    assert dropped and all("n >= 1" in c.reason for c in dropped if "coefficients" in c.reason)
    live = {c.variant.method for c in cands if c.variant is not None}
    plain = {m.name for m in lobes.METHODS if not m.has_coefficients}
    same = {c.label for c in cands if c.reason.startswith("dropped: same GLSL")}
    assert live == plain - same and "phong" in same     # Phong's pow is Blinn's
    one = sel.candidate_variants(100.0, 100.0)
    assert any(c.variant and c.variant.mode == "literal" for c in one)
    # the deliveries alone (unique=False prints no GLSL: the fitted members' 39-entry
    # tables would be 39 minimax fits each, a minute of CPU, for a range check)
    tab = [c.variant.delivery for c in sel.candidate_variants(3.5, 40.2, unique=False)
           if c.variant and c.variant.mode == "table"]
    assert tab and all(d.n_range == (3, 41) for d in tab)   # the smallest covering table


def test_select_cli_bad_options_exit_2(capsys):
    assert cli.main(["select", "--tolerance", "0"]) == 2
    assert cli.main(["select", "--n-range", "10", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 2 and "Traceback" not in err


def test_pareto_frontier():
    pts = [(1.0, 1.0), (2.0, 0.5), (0.5, 2.0), (3.0, 0.6), (2.5, 0.1)]
    assert sel_front(pts) == [2, 0, 1, 4]


def sel_front(pts):
    from brdfexplorer_export.bench import charts
    return charts.pareto_frontier(pts)


# ---------------------------------------------------------------- the CLI end to end

@pytest.fixture
def small_registry(monkeypatch):
    keep = {"blinn_phong", "schlick", "paper_combined"}
    methods = tuple(m for m in lobes.METHODS if m.name in keep)
    monkeypatch.setattr(lobes, "METHODS", methods)
    return methods


def test_bench_cli_json_and_files(ctx, small_registry, tmp_path, capsys):
    out = tmp_path / "b"
    js = tmp_path / "r.json"
    assert cli.main(["bench", "--quick", "--repeats", "3", "--target", "llvmpipe",
                     "-o", str(out), "--json", str(js)]) == 0
    printed = capsys.readouterr().out
    assert "x pow" in printed and "n=10000" in printed
    data = json.loads(js.read_text())
    names = {e["name"] for e in data["methods"]}
    assert names == {m.name for m in small_registry}
    for e in data["methods"]:
        assert {"name", "target", "cost_ns", "cost_vs_pow", "errors"} <= set(e)
        assert e["target"] == "llvmpipe"
        for r in e["errors"]:
            assert {"n", "precision", "epicenter_max_rel", "lobe_max_abs", "rms"} <= set(r)
    prim = {e["name"]: e for e in data["methods"] if e["primary"]}
    # "x pow" means one thing: blinn_phong's own cost in the same rounds, so pow is 1.00
    pow_ = prim["blinn_phong"]
    assert pow_["cost_vs_pow"] == pow_["file_cost_vs_pow"] == 1.0
    assert pow_["costs"]["llvmpipe"]["vs_pow"] == 1.0
    assert data["method"]["pow_cost_ns"] == pow_["cost_ns"]
    ns = {r["n"] for r in prim["paper_combined"]["errors"]}
    assert {1.0, 10.0, 25.0, 100.0, 256.0, 1000.0, 1e4} <= ns
    for name in ("pareto.png", "stability.png", "monomial.png", "stability.txt",
                 "timing.json"):
        assert (out / name).stat().st_size > 0
    # a second run may overwrite its own files; a foreign file is refused
    (out / "pareto.png").write_text("not ours")
    assert cli.main(["bench", "--quick", "--target", "llvmpipe", "-o", str(out)]) == 2
    assert "--force" in capsys.readouterr().err
    assert (out / "pareto.png").read_text() == "not ours"


def test_bench_gpu_backend_refused_cleanly_without_gpu(ctx, tmp_path, capsys):
    if not gl.is_software(ctx.info["GL_RENDERER"]):
        pytest.skip("a GPU is present")
    assert cli.main(["bench", "--target", "gpu", "-o", str(tmp_path)]) == 2
    assert "gpu" in capsys.readouterr().err


def test_export_auto_writes_only_the_winner(ctx, small_registry, tmp_path, capsys):
    out = tmp_path / "auto"
    # costs counted by opcount: the choice of what to write is the same code on every
    # target, and README's `brdfx export --auto` runs the default (every GPU target)
    rc = cli.main(["export", "--auto", "--n-range", "100", "100", "--tolerance", "0.01",
                   "--zone", "epicenter", "--relative", "--quick", "--target", "opcount",
                   "-o", str(out)])
    assert rc == 0
    files = sorted(p.name for p in out.iterdir())
    assert len(files) == 1
    text = (out / files[0]).read_text()
    assert "fixed at 100" in text or "n range" in text
    assert cli.main(["export", "--auto", "--method", "schlick", "-o", str(out)]) == 2
    assert cli.main(["export", "--tolerance", "0.1", "-o", str(out)]) == 2


def test_bench_skips_a_method_that_does_not_compile(ctx, small_registry, monkeypatch,
                                                     tmp_path, capsys):
    broken = dataclasses.replace(
        SLOW, name="broken",
        glsl=lambda m, d: lobes.Glsl((), "float lobe_broken(float c, float n)\n"
                                         "{\n    return undefined_thing;\n}\n"))
    monkeypatch.setattr(lobes, "METHODS", lobes.METHODS + (broken,))
    monkeypatch.setattr(lobes, "BY_NAME", {**lobes.BY_NAME, "broken": broken})
    failed = __import__("brdfexplorer_export.bench.runs", fromlist=["x"]).preflight(
        all_variants(), "llvmpipe")
    assert list(failed) == ["broken"] and "undefined_thing" in failed["broken"]


def test_bench_unwritable_output_is_one_line_exit_2(tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("x")
    assert cli.main(["bench", "--quick", "-o", str(target / "sub")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("brdfx: error:") and err.count("\n") == 1


def test_calibration_is_not_blown_up_by_one_noisy_probe():
    """pow's time above the empty harness is the difference of two short times: a probe
    that says 'free' must not make every dispatch many times longer than asked."""
    per_iter = 0.5e-3 / 100                    # 5 ms of extra at 1000 iterations

    def honest(k):
        return k * per_iter
    need = timing.calibrate(honest, 5.0)
    assert 500 <= need <= 2000                 # half the target or more, not far over
    for bad_call in range(4):                  # each probe in turn says ~free once
        calls = []

        def noisy(k):
            calls.append(k)
            return 1e-5 if len(calls) == bad_call + 1 else k * per_iter
        got = timing.calibrate(noisy, 5.0)
        assert got <= 4 * need, (bad_call, calls)
        assert got * per_iter * 1e3 >= 2.5 or got == timing.MAX_ITERS
