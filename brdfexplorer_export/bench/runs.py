"""One run of `brdfx bench`: timing, errors, stability, as one JSON-ready dict.

The timing harness is bench/timing.py, the error sweeps analysis/accuracy.py, the
stability matrix analysis/stability.py; this module runs them side by side for every
variant (analysis/variants.py) and collects what the tables, the JSON and the charts show.
"""
from __future__ import annotations

import datetime
import time

import numpy as np

from .. import lobes, outputs
from ..analysis import accuracy, stability
from ..backends import gl, open_brdf
from ..brdf import export
from ..errors import BrdfxError
from ..glsl.opcount import op_counts
from ..lobes import closed_forms
from ..analysis import variants
from . import counted, targets, timing


# literal variants: coefficients baked anew at each n of the common score set and of
# the tables' columns, so that they are compared with the others on the same n
LITERAL_SCORE_N = tuple(sorted(set(variants.SCORE_N) | set(accuracy.REPORT_N)))


# The quick bench's tables span the default files' slider (n 1 .. 256, brdfs/x.brdf),
# the full bench's BRDF Explorer's own (1 .. 1000, x_wide.brdf): RADV's compile time grows
# about as the square of a constant table's length (12 s for 1,001 entries, 0.5 s for 256,
# on this 2-core box), which would be most of a quick bench.
QUICK_TABLES = (1.0, 256.0)


def _static_ops(v: variants.Variant):
    """Operation counts by class of the variant's lobe function, from the NumPy
    evaluator's syntax tree (glsl/opcount.py)."""
    prog = accuracy.NumpyLobe._program(v.glsl(), v.function_name)
    return op_counts(prog, v.function_name)


def _file_static_ops(v: variants.Variant):
    """The same for the variant's whole exported BRDF() at the bench's parameters."""
    prog = open_brdf(export.build(v.spec()), backend="numpy")
    return op_counts(prog, "BRDF", params={"divide_by_NdotL": False})


def literal_errors(v: variants.Variant, evaluate, f64, ns, quick) -> list[dict]:
    """A literal variant's errors: coefficients baked anew for every n of ns."""
    rows = []
    for n in ns:
        lv = variants.with_literal(v, n)
        rows += accuracy.sweep(evaluate, lv, [n], "float32", quick=quick)
        rows += accuracy.sweep(f64, lv, [n], "float64", quick=quick)
    return rows


def crosscheck(v: variants.Variant, gl_eval, np_eval, ns=accuracy.REPORT_N) -> list[dict]:
    """How closely the NumPy evaluator in float32 predicts the compiled GLSL: the max
    |f_gl - f_numpy32| over the c grid, per n (both run the exported GLSL text)."""
    rows = []
    for n in accuracy.variant_ns(v, ns):
        c = accuracy.c_grid(n, quick=True)
        nn = np.full(c.size, n)
        a = np.asarray(gl_eval(v, c, nn, "float32"), dtype=np.float64)
        b = np.asarray(np_eval(v, c, nn, "float32"), dtype=np.float64)
        d = np.abs(a - b)
        rows.append({"n": n, "max_abs_diff": float(np.nanmax(d)) if d.size else 0.0,
                     "bit_identical": float(np.mean(a == b))})
    return rows


def preflight(vs: list[variants.Variant], target: str) -> dict[str, str]:
    """{variant id: why} for the variants whose GLSL cannot be emitted or compiled:
    they are reported and left out instead of stopping the whole timing."""
    failed = {}
    ctx = gl.device(target) if target != "numpy" else None
    for v in vs:
        try:
            src = v.glsl()
            if ctx is not None:
                timing.lobe_program(ctx, v.id, src, v.function_name)
            else:
                accuracy.NumpyLobe.probe(src, v.function_name)
        except (BrdfxError, ValueError, KeyError, ImportError) as exc:   # reported: "failed"
            failed[v.id] = " ".join(str(exc).split())[:200]
    return failed


def run_measurements(target: str = "llvmpipe", *, gpu_targets=(), quick: bool = False,
                     repeats: int | None = None, regime: str = targets.REGIME_DEFAULT,
                     progress=None) -> dict:
    """Everything `brdfx bench` reports, as one JSON-ready dict: cost timed on
    `target` (llvmpipe, gpu or numpy) and counted on each of `gpu_targets` (GPU
    compiler targets or opcount, in the regime), errors, stability."""
    progress = progress or (lambda msg: None)
    stage = getattr(progress, "stage", progress)
    repeats = repeats or (5 if quick else 9)
    if repeats < 3:
        raise BrdfxError("--repeats must be at least 3 (a median needs them)")
    t_start = time.perf_counter()
    prim = variants.primary_variants()
    deliv = [v for v in variants.delivery_variants(QUICK_TABLES if quick else variants.WIDE)
             if v.id not in {p.id for p in prim}]
    failed = preflight(prim + deliv, target)
    for key, msg in failed.items():
        stage(f"SKIPPED {key}: {msg}")
    prim = [v for v in prim if v.id not in failed]
    allv = prim + [v for v in deliv if v.id not in failed]
    run = _timed(target, allv, prim, quick, repeats, progress)
    if gpu_targets:     # after the timing, which must have the machine to itself
        stage(f"counting {len(allv)} lobe variants on {', '.join(gpu_targets)} side by "
              f"side ({'; '.join(dict.fromkeys(targets.compiler(t) for t in gpu_targets))})")
    counted_costs = counted.costs_on(allv, gpu_targets, regime)
    ns = accuracy.n_grid(1.0, variants.FULL_RANGE[1], quick=quick)
    stage(f"errors over {len(ns)} n (1 .. 1e4) in float32 ({run['f32'].name}) and "
          f"float64 ({run['f64'].name})")
    entries = []
    for v in allv:
        entries.append(_entry(v, v in prim, target, run, counted_costs, ns, quick))
        progress(f"errors: {v.id}")
    stage("stability matrix")
    f32_eval, f64_eval = run["f32"], run["f64"]
    cells = stability.matrix(f32_eval, f64_eval, quick=quick, progress=progress)
    mono = stability.monomial_table(f32_eval, f64_eval, quick=quick)
    edges = stability.edge_directions(
        backends=("numpy",) if target == "numpy" else ("gl", "numpy"))
    curves, msweep = monomial_curves(f32_eval, quick=quick)
    ctx, file_t = run["ctx"], run["file_t"]
    return {
        "generator": outputs.GENERATOR,
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "target": target, "targets": [target] + list(gpu_targets),
        "renderer": run["renderer"], "quick": quick,
        "method": {"doc": timing.__doc__.strip(), "counted_doc": counted.__doc__.strip(),
                   "regime": regime,
                   "repeats": repeats, "inner": run["inner"],
                   "clock": timing.default_clock(ctx) if ctx is not None else "cpu",
                   "groups": 128, "local_size": timing.LOCAL_SIZE,
                   "lobe_iters_per_lane": run["lobe_iters"],
                   "file_iters_per_lane": run["file_iters"],
                   "pow_cost_ns": run["lobe_t"]["_pow"].cost_ns, "file_pow_cost_ns":
                       file_t["_pow"].cost_ns if file_t else None,
                   "errors_doc": accuracy.__doc__.strip(),
                   "n_grid": [float(x) for x in ns]},
        "methods": entries,
        "stability": cells, "stability_doc": stability.__doc__.strip(),
        "monomial": mono, "monomial_sweep": msweep, "monomial_curves": curves,
        "edges": edges,
        "failed": failed,
        "seconds": time.perf_counter() - t_start,
    }


def _timed(target, allv, prim, quick, repeats, progress) -> dict:
    """Time every variant's lobe and every primary file whole on the timing target."""
    stage = getattr(progress, "stage", progress)
    if target == "numpy":
        stage(f"timing {len(allv)} lobe variants in the NumPy evaluator")
        return {"ctx": None, "renderer": "NumPy GLSL evaluator (CPU)",
                "f32": accuracy.NumpyLobe(), "f64": accuracy.NumpyLobe(),
                "lobe_t": timing.time_numpy(allv, repeats=repeats, progress=progress),
                "lobe_iters": None, "file_t": {}, "file_iters": None, "inner": 1}
    ctx = gl.device(target)
    renderer = gl.renderer(ctx)
    stage(f"{renderer}: timing {len(allv)} lobe variants side by side ({repeats} rounds)")
    # quick: shorter dispatches, best of 2; the twins' resolution (timing.py) says
    # what that costs in precision, and the choice treats what it cannot tell apart as
    # a tie
    inner = 2 if quick else 5
    lobe_t, lobe_iters = timing.time_lobes(ctx, allv, repeats=repeats,
                                          target_ms=5.0 if quick else 12.0,
                                          inner=inner, progress=progress)
    stage(f"timing {len(prim)} exported files whole")
    file_t, file_iters = timing.time_files(ctx, prim, repeats=repeats,
                                          target_ms=4.0 if quick else 12.0,
                                          inner=inner, progress=progress)
    return {"ctx": ctx, "renderer": renderer, "f32": accuracy.GLLobe(ctx),
            "f64": accuracy.float64_evaluator(), "lobe_t": lobe_t, "lobe_iters": lobe_iters,
            "file_t": file_t, "file_iters": file_iters, "inner": inner}


def _entry(v, primary, target, run, counted_costs, ns, quick) -> dict:
    """One variant's row of the bench: costs on every target, errors, op counts."""
    f32_eval, f64_eval = run["f32"], run["f64"]
    if v.mode == "literal":
        errs = literal_errors(v, f32_eval, f64_eval, LITERAL_SCORE_N, quick)
    else:
        errs = accuracy.errors_for(v, f32_eval, f64_eval, ns, quick=quick)
    t = run["lobe_t"][v.id]
    ft = run["file_t"].get(v.id)
    costs = {target: t.cost_entry(run["lobe_t"]["_pow"].cost_ns)}
    for gpu, got in counted_costs.items():
        costs[gpu] = {**got[v.id], "timed": False}
    entry = {
        "id": v.id, "name": v.method, "delivery": v.describe(), "mode": v.mode,
        "form": v.form, "primary": primary, "target": target, "costs": costs,
        "cost_ns": t.cost_ns, "cost_vs_pow": t.cost_vs_pow,
        "cost_spread_ns": t.spread_ns, "cost_rounds_ns": t.rounds,
        "file_cost_ns": ft.cost_ns if ft else None,
        "file_cost_vs_pow": ft.cost_vs_pow if ft else None,
        "static_ops": _static_ops(v),
        "file_static_ops": _file_static_ops(v) if primary else None,
        "float64_evaluator": f64_eval.name,
        "literal_note": ("coefficients baked anew for each n; cost measured at n = "
                         f"{v.delivery.n:g}") if v.mode == "literal" else None,
        "errors": errs,
    }
    if target != "numpy" and primary:
        entry["numpy_float32_vs_gl"] = crosscheck(v, f32_eval, f64_eval)
    return entry


def monomial_curves(f32_eval, *, quick=False):
    """Curves (t, f) at MONOMIAL_N and an epicenter sweep over n, stable vs monomial."""
    cubic = next((m for m in lobes.METHODS if m.has_coefficients and "paper" in m.forms
                  and m.name.endswith("cubic")),
                 next((m for m in lobes.METHODS if m.has_coefficients
                       and "paper" in m.forms), None))
    if cubic is None:
        return [], []
    curves = []
    t = np.linspace(0.0, 1.6, 400 if quick else 1200)
    for n in stability.MONOMIAL_N:
        q, s = closed_forms.half_point(n)
        c = accuracy.f32(1.0 - s * t)
        out = {"n": n, "t": ((1.0 - c) / s).tolist(),
               "exact": lobes.reference_exact(c, n).tolist()}
        for key, d in (("stable", lobes.Delivery(mode="literal", n=n)),
                       ("monomial_literal", lobes.Delivery(mode="literal", n=n,
                                                           form="paper")),
                       ("monomial_closed", lobes.Delivery(mode="closed-form",
                                                          n_range=(1.0, 1e5),
                                                          form="paper"))):
            f = f32_eval(variants.Variant(cubic.name, d), c, np.full(c.size, n))
            out[key] = np.asarray(f, dtype=np.float64).tolist()
        curves.append(out)
    ns = accuracy.n_grid(1.0, 1e4, quick=True)
    sweep = []
    for form in ("stable", "paper"):
        v = variants.Variant(cubic.name, lobes.Delivery(mode="closed-form",
                                                        n_range=(1.0, 1e4), form=form))
        for r in accuracy.sweep(f32_eval, v, ns, "float32", quick=True):
            sweep.append({"form": form, "n": r["n"],
                          "epicenter_max_rel": r["epicenter_max_rel"]})
    return curves, sweep


