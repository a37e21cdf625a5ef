"""`brdfx bench` and `brdfx select`, and the quick bench step of `brdfx demo`."""
from __future__ import annotations

import os
import sys

from .. import outputs
from ..backends import isa
from ..bench import choose as sel
from ..bench import charts, counted, recommend, report, runs, timing
from ..errors import BrdfxError
from .common import Progress, add_force, add_json, write_json


def add_commands(sub) -> None:
    p = sub.add_parser("bench", help="measure cost (GL compute shaders) and accuracy of "
                       "every method; Pareto chart, stability matrix, JSON",
                       description="Measure every registry method: cost per lobe "
                       "evaluation and per whole exported file on a real GLSL compiler "
                       "(baseline subtracted, relative to pow in the same run), errors "
                       "over n = 1 .. 10^4 in float32 as compiled and float64, the "
                       "stability matrix, and the charts.")
    p.add_argument("--target", action="append", default=None, metavar="T",
                   choices=timing.TARGETS + isa.TARGETS + ("all",),
                   help="where cost is measured (repeatable): timed on llvmpipe (Mesa, "
                   "CPU; default), gpu (an EGL GPU device) or numpy (the NumPy GLSL "
                   f"evaluator), counted on GPU compiler targets ({', '.join(isa.TARGETS)}"
                   "), or all (llvmpipe and every GPU compiler target available here)")
    p.add_argument("--quick", action="store_true",
                   help="fewer n, c samples and repeats: under a minute on 2 cores")
    add_json(p, "all results")
    p.add_argument("-o", "--output", default=os.path.join("brdfx-out", "bench"),
                   help="output folder (default: brdfx-out/bench)")
    add_force(p)
    p.add_argument("--repeats", type=int, help="timing rounds (default 5 quick, 9 full)")
    p.set_defaults(func=run_bench)

    s = sub.add_parser("select", help="the cheapest method (by measured cost) within a "
                       "tolerance over an n range",
                       description="Measure every candidate (registry method x form x "
                       "coefficient delivery) for the n range and pick the cheapest "
                       "whose float32 error, as compiled, stays within the tolerance. "
                       "Exit status 1 when no candidate meets it.")
    add_select_options(s)
    add_json(s)
    add_force(s)
    s.set_defaults(func=run_select)


def add_select_options(p, *, n_range: bool = True) -> None:
    if n_range:
        p.add_argument("--n-range", nargs=2, type=float, metavar=("LO", "HI"),
                       default=None, help="the n the scene uses (default 1 256)")
    p.add_argument("--tolerance", type=float, default=None,
                   help=f"largest acceptable error (default 0.5/255 = "
                   f"{sel.DEFAULT_TOLERANCE:.5f} absolute)")
    p.add_argument("--relative", action="store_true",
                   help="the tolerance is a relative error (|f - cos^n| / cos^n)")
    p.add_argument("--zone", choices=sel.ZONES, default=None,
                   help="lobe (0 <= c <= 1; default) or epicenter (cos^n >= 0.5)")
    p.add_argument("--target", action="append", default=None, metavar="T",
                   choices=("llvmpipe", "gpu", "all") + isa.TARGETS,
                   help="where cost is judged (repeatable): llvmpipe or gpu (timed), or a "
                   f"GPU compiler target ({', '.join(isa.TARGETS)}; counted), or all; "
                   "default: every GPU compiler target available here, the winner being "
                   "cheapest on the worst of them")
    p.add_argument("--quick", action="store_true", help="fewer samples and repeats")


def run_bench(args) -> int:
    if args.repeats is not None and args.repeats < 3:
        raise BrdfxError("--repeats must be at least 3 (a median needs them)")
    json_file = args.json if args.json != outputs.STDOUT else None
    with outputs.Plan(args.force) as plan:
        plan.folder(args.output)
        plan.check(*(os.path.join(args.output, n) for n in report.OUTPUTS), json_file)
        progress = Progress()
        timed, gpus = bench_targets(args.target)
        res = runs.run_measurements(timed, gpu_targets=gpus, quick=args.quick,
                                    repeats=args.repeats, progress=progress)
        progress.stage("writing tables, JSON and charts")
        written = report.write_outputs(res, args.output, json_file)
    progress.done()
    out = sys.stderr if args.json == outputs.STDOUT else sys.stdout
    print(report.format_tables(res), file=out)
    print(f"\nwrote {', '.join(written)} ({res['seconds']:.0f} s)", file=out)
    if args.json == outputs.STDOUT:
        write_json(res, outputs.STDOUT)
    for key, msg in res["failed"].items():
        print(f"brdfx: {key} was not measured: {msg}", file=sys.stderr)
    return 1 if res["failed"] else 0


def bench_targets(asked) -> tuple[str, list[str]]:
    """(the timing target, the GPU compiler targets) of bench's --target values."""
    asked = asked or ["llvmpipe"]
    timed = [t for t in asked if t in timing.TARGETS]
    if len(timed) > 1:
        raise BrdfxError(f"one timing target at a time, not {', '.join(timed)}")
    gpus = [t for t in asked if t not in timing.TARGETS]
    return (timed or ["llvmpipe"])[0], counted.resolve_targets(gpus) if gpus else []


DEMO_GPU_TARGETS = ("gfx1100", "sm_90")   # RDNA3 and Hopper: one AMD, one NVIDIA


def demo_outputs(out_dir) -> list[str]:
    return [os.path.join(out_dir, "bench", n) for n in report.OUTPUTS]


def demo_step(out_dir, args, plan) -> list[str]:
    folder = plan.folder(os.path.join(out_dir, "bench"))
    plan.check(*demo_outputs(out_dir))
    avail = isa.available_targets()
    gpus = [t for t in DEMO_GPU_TARGETS if avail[t] is None]
    res = runs.run_measurements("llvmpipe", gpu_targets=gpus, quick=True,
                                progress=Progress())
    written = report.write_outputs(res, folder, None)
    words, _ = recommend.recommend(res, charts.measured_targets(res))
    missing = [f"{t} ({avail[t]})" for t in DEMO_GPU_TARGETS if avail[t] is not None]
    table = report.format_counted_table(res) or (
        "no GPU cost table: " + "; ".join(missing) + " (pip install \".[isa]\")")
    return [f"quick bench ({res['renderer']}, {res['seconds']:.0f} s): "
            f"{len(written)} files in {folder} (cost and error tables in timing.txt)",
            table, ""] + words + [
            f"Pictures: the paper's figures and Figures 7-8 in "
            f"{os.path.join(out_dir, 'figures')}; error against cost in "
            f"{os.path.join(folder, 'pareto.png')}, where methods fail in "
            f"{os.path.join(folder, 'stability.png')}, the paper's cubic in float32 in "
            f"{os.path.join(folder, 'monomial.png')}."]


# ---------------------------------------------------------------- select

def select_settings(args):
    lo, hi = args.n_range or (1.0, 256.0)
    sel.check_range(lo, hi)
    tol = sel.DEFAULT_TOLERANCE if args.tolerance is None else args.tolerance
    sel.check_tolerance(tol)
    metric = sel.metric_name(args.relative, args.zone or "lobe")
    return lo, hi, tol, metric


def selection_targets(asked) -> list[str]:
    """--target's values as a list; none: every GPU compiler target available here
    (llvmpipe, with a note, when there is none)."""
    timed = [t for t in asked or () if t in timing.TARGETS]
    gpus = [t for t in asked or () if t not in timing.TARGETS]
    if asked and not gpus:
        return timed
    targets = timed + counted.resolve_targets(gpus)
    if not targets:
        why = "; ".join(sorted({w for w in isa.available_targets().values() if w}))
        print(f"brdfx: note: no GPU compiler target is available ({why}); judging cost "
              "on llvmpipe", file=sys.stderr)
        return ["llvmpipe"]
    return targets


def run_selection(args, progress=None):
    lo, hi, tol, metric = select_settings(args)
    targets = selection_targets(args.target)
    ctx = timing.device_context("gpu" if "gpu" in targets else "llvmpipe")
    cands = sel.candidate_variants(lo, hi)
    sel.measure(cands, ctx, lo=lo, hi=hi, metric=metric, targets=targets,
                quick=args.quick, progress=progress)
    winner = sel.choose(cands, tol)
    return lo, hi, tol, metric, cands, winner, timing.renderer_of(ctx), targets


def run_select(args) -> int:
    if args.json:
        outputs.resolve(args.json, args.force)
    progress = Progress()
    lo, hi, tol, metric, cands, winner, renderer, targets = run_selection(args, progress)
    progress.done()
    if args.json:
        w = winner
        write_json({
            "method": w.variant.method if w else None,
            "variant": w.variant.id if w else None,
            "delivery": w.variant.describe() if w else None,
            "max_error": w.max_error if w else None,
            "targets": targets, "decided_by": w.worst[1] if w else None,
            "cost_vs_pow": w.worst[0] if w else None,
            "costs": w.costs if w else None,
            "tolerance": tol, "metric": metric, "precision": "float32",
            "n_range": [lo, hi], "errors_measured_on": renderer,
            "candidates": [c.as_json() for c in cands],
            "error": None if w else sel.impossible_message(cands, metric, tol, lo, hi)},
            args.json, args.force)
    else:
        print(f"n = {lo:g} .. {hi:g}, tolerance {tol:.4g} ({metric}, float32 as compiled "
              f"on {renderer}); cost on {', '.join(targets)}")
        print(sel.format_candidates(cands, metric, tol, winner, targets))
    if winner is None:
        print(f"brdfx: {sel.impossible_message(cands, metric, tol, lo, hi)}",
              file=sys.stderr)
        return 1
    return 0


def reject_select_options(args) -> None:
    used = [o for o in ("tolerance", "relative", "zone", "target", "quick")
            if getattr(args, o, None) not in (None, False)]
    if used:
        raise BrdfxError(f"{', '.join('--' + o for o in used)} only work with --auto")


def auto_paths(args) -> list[str]:
    """Every file `export --auto` might write (one per candidate that could win)."""
    lo, hi = args.n_range or (1.0, 256.0)
    sel.check_range(lo, hi)
    return sorted({os.path.join(args.output, sel.export_spec(c.variant, lo, hi, args.name,
                                                             args.argument).filename)
                   for c in sel.candidate_variants(lo, hi, unique=False)
                   if c.variant is not None})


def auto_specs(args):
    """For `brdfx export --auto`: the selected method alone, smallest table for the
    range; None when no method meets the tolerance (exit status 1, as `select`)."""
    clash = [o for o in ("method", "coefficients", "n", "form")
             if getattr(args, o, None)]
    if clash:
        raise BrdfxError(f"--auto chooses the method and its coefficients itself; drop "
                         f"{', '.join('--' + o for o in clash)}")
    progress = Progress()
    lo, hi, tol, metric, cands, winner, renderer, targets = run_selection(args, progress)
    progress.done()
    print(sel.format_candidates(cands, metric, tol, winner, targets), file=sys.stderr)
    if winner is None:
        print(f"brdfx: {sel.impossible_message(cands, metric, tol, lo, hi)}",
              file=sys.stderr)
        return None
    return [sel.export_spec(winner.variant, lo, hi, args.name, args.argument)]
