"""The same answer every run: `brdfx select --n-range 1 256 --target llvmpipe --quick`
five times gives one choice; the selection is a library call (no argparse); pow's
spellings share one timed cost, and pow is 1.00 x pow."""
import json

import pytest

from brdfexplorer_export import cli
from brdfexplorer_export.analysis.variants import Variant
from brdfexplorer_export.bench import choose, targets, timing


@pytest.fixture(scope="module")
def ctx(gl_context):
    return gl_context   # conftest: skipped visibly without EGL, failure under REQUIRE_GL


def test_select_from_python_without_argparse(ctx):
    got = choose.select(1.0, 256.0, targets=targets.parse(["llvmpipe"]), quick=True,
                        fitted=False)
    assert isinstance(got, choose.Selection) and got.winner is not None
    assert got.decided_by == "llvmpipe" and got.costs["llvmpipe"]["timed"] is True
    by = {c.label: c for c in got.candidates}
    # pruned before paying: a candidate outside the tolerance is never timed
    assert all(not c.costs for c in got.candidates
               if c.max_error is not None and c.max_error > got.tolerance)
    # exp2(n log2 c) is pow after Mesa's lowering: the same outputs, one timed cost
    assert by["exp2_log2"].extra["output_hash"] == by["blinn_phong"].extra["output_hash"]
    assert by["exp2_log2"].costs["llvmpipe"]["same_code_as"] == "blinn_phong"
    assert by["blinn_phong"].costs["llvmpipe"]["vs_pow"] == 1.0
    # a tie at equal error goes to the simpler spelling, listed first
    assert got.winner.label != "exp2_log2"
    doc = got.as_json()
    assert doc["variant"] == got.winner.variant.id and doc["targets"] == ["llvmpipe"]


def test_five_runs_give_one_answer(ctx, tmp_path):
    answers = set()
    for i in range(5):
        out = tmp_path / f"s{i}.json"
        assert cli.main(["select", "--n-range", "1", "256", "--target", "llvmpipe",
                         "--quick", "--json", str(out)]) == 0
        answers.add(json.loads(out.read_text())["variant"])
    assert len(answers) == 1, answers


def test_pow_is_one_in_every_timing(ctx):
    res, _ = timing.time_lobes(ctx, [Variant("blinn_phong"), Variant("schlick")],
                               repeats=3, target_ms=2.0, groups=16, inner=1)
    assert res["_pow"] is res["blinn_phong"] and res["blinn_phong"].cost_vs_pow == 1.0
    assert res["blinn_phong"].cost_entry(res["_pow"].cost_ns)["vs_pow"] == 1.0
    files, _ = timing.time_files(ctx, [Variant("blinn_phong")], repeats=3,
                                 target_ms=2.0, groups=16, inner=1)
    assert files["blinn_phong"].cost_vs_pow == 1.0
    numpy = timing.time_numpy([Variant("schlick")], size=1 << 10, repeats=3)
    assert numpy["_pow"].cost_vs_pow == 1.0


def test_the_bench_recommendation_gives_pow_spellings_one_timed_cost():
    """recommend (the demo's conclusion): exp2_log2 with blinn_phong's float32 errors on
    Mesa is blinn_phong's code after lowering; a noisy 0.90 cannot make it win."""
    from brdfexplorer_export.bench import charts, recommend
    ns = [1.0, 10.0, 100.0]

    def entry(name, cost, err):
        rows = [{"n": n, "precision": "float32", "lobe_max_abs": err, "nonfinite": 0}
                for n in ns]
        return {"id": name, "mode": None, "cost_spread_ns": 0.01, "errors": rows,
                "costs": {"llvmpipe": {"vs_pow": cost, "tie": 0.01, "timed": True}}}
    res = {"method": {"n_grid": ns},
           "methods": [entry("blinn_phong", 1.0, 2e-5), entry("exp2_log2", 0.9, 2e-5),
                       entry("schlick", 0.1, 0.2)]}
    target = charts.measured_targets({"targets": ["llvmpipe"]})[0]
    _, winners = recommend.recommend(res, [target], lo=1.0, hi=100.0)
    assert winners == {"llvmpipe": "blinn_phong"}
    # counted targets are deterministic: there the figures stand as counted
    res["methods"][1]["costs"] = {"gfx1100": {"vs_pow": 0.9, "tie": 0.01}}
    res["methods"][0]["costs"] = {"gfx1100": {"vs_pow": 1.0, "tie": 0.01}}
    counted = charts.measured_targets({"targets": ["gfx1100"]})[0]
    _, winners = recommend.recommend(res, [counted], lo=1.0, hi=100.0)
    assert winners == {"gfx1100": "exp2_log2"}


def test_twins_give_every_timing_the_run_resolution(ctx):
    res, _ = timing.time_lobes(ctx, [Variant("blinn_phong"), Variant("schlick")],
                               repeats=3, target_ms=2.0, groups=16, inner=1)
    assert not any(k.startswith("_pow_twin") for k in res)        # measured, not shown
    found = {t.resolution for t in res.values()}
    assert len(found) == 1 and found.pop() >= timing.TIE_FLOOR["cpu"]   # llvmpipe
    t, pow_ns = res["schlick"], res["_pow"].cost_ns
    entry = t.cost_entry(pow_ns)
    assert entry["tie"] == max(t.spread_ns / pow_ns, t.resolution)
    assert "copy of pow" in timing.twin_source("x", 1) and timing.twin_source("x", 1) != \
        timing.twin_source("x", 2)


def _timed(label, cost, tie, err, timed=True):
    return choose.Candidate(Variant("blinn_phong"), label, max_error=err, worst_n=1.0,
                            costs={"llvmpipe": {"vs_pow": cost, "tie": tie,
                                                "timed": timed}})


def test_timed_costs_tie_where_their_resolutions_overlap():
    # 0.68 +- 0.3 against 1.00 +- 0.17: a tie, which the exact one wins
    exact, cheap = _timed("exact", 1.0, 0.17, 1e-5), _timed("cheap", 0.68, 0.3, 7e-4)
    assert choose.choose([exact, cheap], 2e-3) is exact and "a tie" in cheap.reason
    # 0.4 +- 0.1 against 1.00 +- 0.1: told apart, the cheaper wins
    exact, cheap = _timed("exact", 1.0, 0.1, 1e-5), _timed("cheap", 0.4, 0.1, 7e-4)
    assert choose.choose([exact, cheap], 2e-3) is cheap
    # a count is exact: only the cheapest's one cycle counts, not the other's too
    exact = _timed("exact", 1.0, 0.2, 1e-5, timed=False)
    cheap = _timed("cheap", 0.75, 0.2, 7e-4, timed=False)
    assert choose.choose([exact, cheap], 2e-3) is cheap
