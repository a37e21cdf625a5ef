"""Fitted families and `brdfx fit`: minimax fits, float32 on Mesa, the CLI."""
import json
import math
import os
import re

import numpy as np
import pytest

from brdfexplorer_export import lobes
from brdfexplorer_export.backends import gl, isa
from brdfexplorer_export.backends.isa import cost
from brdfexplorer_export.bench import choose, counted, fit, targets
from brdfexplorer_export.analysis.variants import Variant
from brdfexplorer_export.brdf import export
from brdfexplorer_export.cli import main
from brdfexplorer_export.errors import BrdfxError
from brdfexplorer_export.lobes import fitted
from brdfexplorer_export.lobes import minimax
from brdfexplorer_export.lobes.minimax import linear_minimax

TOL = 0.5 / 255


def _best_line_to_exp():
    """The best line to exp on [0, 1], known in closed form: slope e - 1, the error
    levelled at 0, xi = ln(e - 1) and 1, h = (2 - e + (e - 1) ln(e - 1)) / 2."""
    slope = math.e - 1.0
    xi = math.log(slope)
    h = (2.0 - math.e + slope * xi) / 2.0
    x = np.union1d(np.linspace(0.0, 1.0, 2001), [xi])   # the optimum's points on the grid
    return x, np.stack([np.ones_like(x), x], 1), np.exp(x), (1.0 - h, slope), h


def test_exchange_reaches_the_best_line_to_exp():
    x, A, b, coef_true, h = _best_line_to_exp()
    coef, err = linear_minimax(A, b)
    assert abs(err - h) < 1e-12 and np.allclose(coef, coef_true, atol=1e-12)
    r = b - A @ coef        # equioscillation: +h, -h, +h at 0, xi, 1
    assert np.allclose(r[[0, np.argmin(r), -1]], [h, -h, h], atol=1e-12)


def test_exchange_reaches_the_best_quadratic_to_abs():
    """|x| on [-1, 1] by a quadratic: x^2 + 1/8, the error 1/8 at 0, +-1/sqrt 2, +-1
    (five points, one more than the three unknowns need: the optimum is not unique in
    its reference, and the exchange must still stop there)."""
    x = np.union1d(np.linspace(-1.0, 1.0, 2001), [-0.5 ** 0.5, 0.5 ** 0.5])
    A = np.stack([np.ones_like(x), x, x * x], 1)
    coef, err = linear_minimax(A, np.abs(x))
    assert abs(err - 0.125) < 1e-12 and np.allclose(coef, [0.125, 0.0, 1.0], atol=1e-12)
    # the exchange itself converged (Lawson, the fallback, levels to 1e-4 only)
    scale = np.sqrt((A * A).sum(0))
    assert minimax.exchange(A / scale, np.abs(x))[2] is not None


@pytest.mark.parametrize("seed", range(6))
def test_exchange_optimum_has_its_dual_certificate(seed):
    """Random problems (no Haar condition): the final reference's weights are >= 0 and
    sum lam_k s_k A_k = 0, so h = sum lam_k s_k b_k bounds every x's error from below
    (weak duality); the exchange's error equals it, so its x is optimal."""
    rng = np.random.default_rng(seed)
    m = 1 + seed % 5
    A, b = rng.normal(size=(300, m)), rng.normal(size=300)
    x, e, ref = minimax.exchange(A, b)
    assert ref is not None and np.abs(A @ x - b).max() == e
    s = np.sign(b - A @ x)[ref]
    lam = np.linalg.solve(np.vstack([(s[:, None] * A[ref]).T, np.ones(m + 1)]),
                          np.eye(m + 1)[m])
    assert lam.min() >= -1e-12 and abs(lam @ (s * b[ref]) - e) <= 1e-9 * e


def test_singular_exchange_falls_back_to_lawson(monkeypatch):
    """A rank-deficient A (a column twice): no regular reference exists, the exchange
    says so, and Lawson's algorithm gives the optimum (levelled to its 1e-4)."""
    x, A, b, _, h = _best_line_to_exp()
    A = np.column_stack([A, A[:, 1]])
    assert minimax.exchange(A / np.sqrt((A * A).sum(0)), b)[2] is None
    calls = []
    real = minimax._lawson
    monkeypatch.setattr(minimax, "_lawson", lambda *a: calls.append(1) or real(*a))
    coef, err = linear_minimax(A, b, iters=500)
    assert calls and h <= err <= h * (1 + 1e-3)
    assert np.abs(A @ coef - b).max() == pytest.approx(err, rel=1e-12)


@pytest.mark.parametrize("member,n", [(("sq", 1, 5), 3.0), (("sq", 1, 5), 18.0),
                                      (("sq", 1, 5), 256.0), (("sq", 1, 1), 100.0),
                                      (("exp2", 1, 0), 10.0), (("rcp", 1, 2), 40.0),
                                      (("sq", 1, 3), None)])
def test_one_coefficient_search_beats_a_dense_scan(member, n, monkeypatch):
    """The zooming grid search ends no worse than the best of 4001 values over the
    whole bracket [x0/8, 8 x0], in a handful of rounds (the golden section took 57
    sequential evaluations); n None: the closed form over n = 1 .. 256."""
    m = fitted.Member(*member)
    if n is None:
        ns = np.geomspace(1.0, 256.0, 24)
        s = np.concatenate([fitted.fit_grid(v, 300) for v in ns])
        n_of_s = np.repeat(ns, [fitted.fit_grid(v, 300).size for v in ns])
        x0 = fitted._starts(m, None)[0][0]
    else:
        s, n_of_s = fitted.fit_grid(n), None
        x0 = fitted._starts(m, n)[0][0]
    target = (1.0 - s) ** (n if n_of_s is None else n_of_s)
    rounds = []
    real = fitted.lobe
    monkeypatch.setattr(fitted, "lobe", lambda *a: rounds.append(1) or real(*a))
    (x,), err = fitted._fit_scalar(m, s, n_of_s, target, x0, n_of_s is not None)
    monkeypatch.undo()
    assert len(rounds) <= 12
    scan = np.linspace(*sorted((x0 / 8.0, 8.0 * x0)), 4001)
    closed = n_of_s is not None
    errors = [np.abs(fitted.evaluate(m, part[None, :], s, n_of_s, closed, jacobian=False)[0]
                     - target[:, None]).max(axis=0) for part in np.array_split(scan, 40)]
    assert err <= np.concatenate(errors).min()
    assert err == np.abs(fitted.evaluate(m, [x], s, n_of_s, closed, jacobian=False)[0]
                         - target).max()


def test_names_round_trip_and_reject():
    for name in ("fit_exp2_d2", "fit_sq_d3_k3", "fit_rcp_d2_k2"):
        assert fitted.parse(name).name == name
        assert lobes.get(name).name == name
    for bad in ("fit_exp2_d2_k1", "fit_sq_d3", "fit_sq_d9_k1"):
        assert fitted.parse(bad) is None
    with pytest.raises(KeyError):
        lobes.get("fit_sq_d3")


EIGHT_ALU = ("fit_sq_d1_k1", "fit_sq_d3_k1", "fit_sq_d3_k2", "fit_sq_d3_k3", "fit_sq_d4_k2")


@pytest.mark.parametrize("n", [2.0, 2.5, 7.0, 33.0, 250.0, 1000.0])
def test_no_transcendental_member_meets_half_a_step_in_float32_on_mesa(gl_context, n):
    """Goal: any fixed n, no transcendental, s + d FMAs + k squarings <= 8 ALU (the
    clamp folds into the last FMA on gfx1100 and sm_90): float32 as compiled on Mesa."""
    d = lobes.Delivery(mode="literal", n=n)
    c = np.linspace(0.0, 1.0, 100001).astype(np.float32)
    errors = {}
    for name in EIGHT_ALU:
        m = fitted.parse(name)
        assert 1 + m.degree + m.k <= 8
        got = gl.lobe_values(name, d, c, n).astype(np.float64)
        errors[name] = np.abs(got - c.astype(np.float64) ** n).max()
        text = lobes.get(name).glsl(lobes.get(name), d).function
        code = re.sub(r"//[^\n]*", "", text)
        assert not re.search(r"\b(exp2?|log2?|pow|sqrt|inversesqrt)\s*\(|/", code), code
    assert min(errors.values()) <= TOL, errors


def test_exp2_closed_form_over_16_1000(gl_context):
    """Goal: a slider over [16, 1000], one exp2, constants fitted over the range."""
    d = lobes.Delivery(mode="closed-form", n_range=(16.0, 1000.0))
    c = np.linspace(0.0, 1.0, 100001).astype(np.float32)
    for n in (16.0, 16.5, 40.0, 100.0, 333.3, 1000.0):
        got = gl.lobe_values("fit_exp2_d2", d, c, n).astype(np.float64)
        assert np.abs(got - c.astype(np.float64) ** np.float32(n)).max() <= TOL


def test_display_tolerance():
    assert math.isclose(fit.display_tolerance(1.0, 1.0), TOL)
    # gamma 2.2 at black: (E d)^(1/2.2) = h
    d = fit.display_tolerance(2.0, 2.2)
    assert math.isclose((2.0 * d) ** (1 / 2.2), TOL, rel_tol=1e-9)
    d = fit.display_tolerance(1.0, 0.5)
    assert math.isclose(1 - (1 - d) ** 2, TOL, rel_tol=1e-9)


def test_fit_cli_writes_the_winner(gl_context, tmp_path, capsys):
    rc = main(["fit", "--target", "opcount", "--n", "300", "--quick", "-o", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0
    assert "selected:" in out and "fit_sq_d3_k3/literal:n=300" in out
    brdfs = list(tmp_path.glob("*.brdf"))
    assert len(brdfs) == 1 and (tmp_path / (brdfs[0].stem + ".txt")).exists()
    # the fitted winner's name is marked fit_ once, not twice
    won = re.search(r"^selected: (fit_\S+)/literal:n=300,", out, re.M).group(1)
    assert brdfs[0].name == f"{won}_literal_n300.brdf"
    # an impossible tolerance selects nothing: exit status 1
    assert main(["fit", "--target", "opcount", "--n", "300", "--quick", "--tolerance",
                 "1e-12", "-o", str(tmp_path)]) == 1
    assert main(["fit", "--target", "no_such_gpu", "--n", "300", "-o", str(tmp_path)]) == 2
    assert "brdfx: error: argument --target" in capsys.readouterr().err
    assert main(["fit", "--target", "opcount", "--n", "300", "--regime", "bogus",
                 "-o", str(tmp_path)]) == 2


def test_fit_json_file(gl_context, tmp_path, capsys):
    out = tmp_path / "fit.json"
    assert main(["fit", "--target", "opcount", "--n", "300", "--quick", "-o",
                 str(tmp_path / "o"), "--json", str(out)]) == 0
    assert "selected:" in capsys.readouterr().out      # the table still on stdout
    data = json.loads(out.read_text())
    assert data["targets"] == ["opcount"] and "lobe alone" in data["cost"]["opcount"]
    live = [c for c in data["candidates"] if c["error_gl"] is not None]
    assert live and data["winner"] in {c["id"] for c in live if c["kept"]}
    for c in live:
        assert c["max_error"] == max(c["error_gl"], c["error_evaluator"])


def test_fit_run_is_choose_on_unified_candidates(gl_context):
    """fit's request is choose.select, called from Python without argparse:
    choose.Candidates, both errors kept, the larger counting, costs in the one entry
    shape only for the candidates within the tolerance (pruned before paying), and the
    winner by choose.choose's rule."""
    got = choose.select(300.0, 300.0, targets=targets.parse(["opcount"]), tolerance=TOL,
                        regime="issue", quick=True, evaluator=True, whole_files=True)
    cands, win, metric = got.candidates, got.winner, got.metric
    assert metric == "lobe_max_abs" and isinstance(win, choose.Candidate)
    assert got.decided_by == "opcount" and got.costs is win.costs
    live = [c for c in cands if c.variant is not None]
    by = {c.label: c for c in live}
    for c in live:
        gl_err, ev_err = c.extra["error_gl"], c.extra["error_evaluator"]
        assert c.max_error == max(gl_err, ev_err)
        assert c.extra["error_on"] == ("Mesa" if gl_err >= ev_err else "evaluator")
        if c.max_error > TOL:                    # cannot win: never costed
            assert not c.costs and "not costed" in c.reason
            continue
        e = c.costs["opcount"]
        assert {"vs_pow", "tie", "cycles", "alu", "sfu"} <= set(e) and e["timed"] is False
        assert e["cycles"] == e["alu"] + e["sfu"]       # regime issue: one slot each
    # pow is exp2(n log2 c): one multiply, two transcendentals; the squarings none
    pow_entry = by["blinn_phong"].costs["opcount"]
    assert (pow_entry["alu"], pow_entry["sfu"], pow_entry["vs_pow"]) == (1, 2, 1.0)
    assert by["fit_sq_d3_k3/literal:n=300"].costs["opcount"]["sfu"] == 0
    kept = [c for c in live if c.kept]
    assert win in kept and all(c.max_error <= TOL for c in kept)
    low = min(c.worst[0] for c in kept)
    tie = win.costs["opcount"]["tie"]
    assert win.worst[0] <= low + tie
    assert all(c.max_error >= win.max_error for c in kept if c.worst[0] <= low + tie)
    # the same candidates chosen again by choose.choose: the same winner
    assert choose.choose(cands, TOL) is win


def test_whole_file_costs_are_the_exported_files(tmp_path):
    """counted.file_costs counts the whole exported file from its text: the same as the
    file written to disk, more than the lobe alone, relative to pow's file."""
    if isa.available_targets()["gfx1100"]:
        if os.environ.get("BRDFX_REQUIRE_ISA", "") not in ("", "0"):
            pytest.fail(f"BRDFX_REQUIRE_ISA is set: {isa.available_targets()['gfx1100']}")
        pytest.skip(isa.available_targets()["gfx1100"])
    v = Variant("fit_exp2_d2", lobes.Delivery(mode="closed-form", n_range=(16.0, 1000.0)))
    files = counted.file_costs([v], "gfx1100", "issue")[v.id]
    lobe = counted.lobe_costs([v], "gfx1100", "issue")[v.id]
    paths = export.write_specs([counted.POW.spec(), v.spec()], str(tmp_path))
    on_disk = isa.isa_costs([isa.Job(source=p) for p in paths], "gfx1100")
    assert files["cycles"] == on_disk[1].cycles["issue"]
    assert math.isclose(files["vs_pow"], files["cycles"] / on_disk[0].cycles["issue"])
    # a tie is one vector instruction of the target's model (half a cycle in wave64)
    assert math.isclose(files["tie"], cost.MODELS["gfx1100"].alu / on_disk[0].cycles["issue"])
    assert files["cycles"] > lobe["cycles"] and files["counts"]["trans"] >= 1
    with pytest.raises(BrdfxError, match="regime"):
        counted.file_costs([v], "gfx1100", "bogus")
