"""`brdfx fit`: search the fitted families and the registry for the cheapest lobe."""
from __future__ import annotations

import math
import os

from .. import outputs
from ..bench import choose, counted, fit
from ..bench.choose import DEFAULT_TOLERANCE, ZONES, check_range
from ..brdf import export
from ..errors import BrdfxError
from .common import Progress, add_json, write_json

def add_commands(sub) -> None:
    p = sub.add_parser("fit", help="the cheapest lobe (fitted families included) within "
                       "a tolerance on a target; writes its .brdf",
                       description="Search every registry method and fitted family "
                       "member for a fixed n or an n range, verify each in float32 on "
                       "Mesa and in the GLSL evaluator, cost it on the target, and write "
                       "the cheapest that meets the tolerance, with a table of every "
                       "candidate.")
    p.add_argument("--target", default="llvmpipe",
                   help="llvmpipe (timed, the lobe alone; default), opcount (counted by "
                   "the project's static count, the lobe alone) or a GPU compiler target "
                   "(gfx1100, sm_90: counted, the whole exported file)")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--n", type=float, help="a fixed n (coefficients baked)")
    g.add_argument("--n-range", nargs=2, type=float, metavar=("LO", "HI"),
                   help="n from a slider over [LO, HI]")
    p.add_argument("--tolerance", type=float, default=None,
                   help=f"largest absolute error (default 0.5/255 = {DEFAULT_TOLERANCE:.5f})")
    p.add_argument("--display", choices=("8bit", "10bit"), default=None,
                   help="derive the tolerance from half a display step after tone mapping")
    p.add_argument("--exposure", type=float, default=1.0, help="with --display (default 1)")
    p.add_argument("--gamma", type=float, default=1.0, help="with --display (default 1)")
    p.add_argument("--zone", choices=ZONES, default="lobe",
                   help="where the error counts: lobe (0 <= c <= 1, default) or epicenter")
    p.add_argument("--regime", choices=counted.REGIMES, default="issue",
                   help="counted targets: issue (every instruction one slot, default) or "
                   "trans (bound by the busier of ALU and special-function unit)")
    p.add_argument("-o", "--output", default=os.path.join("brdfx-out", "fit"),
                   help="output folder (default: brdfx-out/fit)")
    p.add_argument("--force", action="store_true",
                   help="overwrite files there that brdfx did not write")
    p.add_argument("--quick", action="store_true", help="fewer n and c samples")
    add_json(p, "the candidate table")
    p.set_defaults(func=run_fit)


def tolerance_of(args) -> float:
    if args.display is None:
        if args.exposure != 1.0 or args.gamma != 1.0:
            raise BrdfxError("--exposure and --gamma need --display")
        return DEFAULT_TOLERANCE if args.tolerance is None else args.tolerance
    if args.tolerance is not None:
        raise BrdfxError("give either --tolerance or --display, not both")
    return fit.display_tolerance(args.exposure, args.gamma, bits=int(args.display[:-3]))


def run_fit(args) -> int:
    lo, hi = (args.n, args.n) if args.n is not None else tuple(args.n_range)
    check_range(lo, hi)
    if lo < 1.0:
        raise BrdfxError(f"n must be >= 1, got {lo:g}")
    tol = tolerance_of(args)
    with outputs.Plan(args.force) as plan:
        # every file fit might write is checked before the work: any candidate can win
        plan.folder(args.output)
        plan.check(None if args.json == outputs.STDOUT else args.json,
                   *(p for c in choose.candidate_variants(lo, hi, unique=False)
                     if c.variant is not None for p in _paths(args.output, c)))
        status = _fit(args, lo, hi, tol, plan)
        if status:
            plan.undo()          # nothing written: the folder it made goes again
        return status


def _stem(cand) -> str:
    return "fit_" + cand.label.replace("/", "_").replace(":", "_").replace("=", "")


def _paths(folder, cand) -> list[str]:
    return [os.path.join(folder, _stem(cand) + ext) for ext in (".brdf", ".txt")]


def _fit(args, lo, hi, tol, plan) -> int:
    from ..bench import timing
    ctx = timing.device_context("llvmpipe")
    progress = Progress()
    cands, winner, metric = fit.run(
        args.target, lo, hi, tolerance=tol, zone=args.zone, regime=args.regime, ctx=ctx,
        quick=args.quick, progress=progress)
    progress.done()
    table = format_rows(cands, winner, metric, tol, args)
    to_stdout = args.json == outputs.STDOUT
    if args.json:
        write_json(rows_json(cands, winner, metric, tol, args), args.json, args.force)
    if not to_stdout:
        print(table)
    if winner is None:
        return 1
    brdf, txt = _paths(args.output, winner)
    export.write_specs([winner.variant.spec(_stem(winner))], args.output, plan=plan)
    plan.write(txt, outputs.table(f"{table}\n", "brdfx fit: "
                                  + request_line(args, lo, hi, tol)))
    if not to_stdout:
        print(f"wrote {brdf} and {txt}")
    return 0


def request_line(args, lo, hi, tol) -> str:
    n = f"n = {lo:g}" if lo == hi else f"n in [{lo:g}, {hi:g}]"
    return (f"target {args.target}, {n}, tolerance {tol:.3g} ({args.zone}), "
            f"regime {args.regime}")


def cost_kind(args) -> str:
    kind = choose.cost_kind(args.target, whole_files=True)
    return kind if kind.startswith("timed") else f"{kind}, regime {args.regime}"


def _cost_text(entry) -> str:
    if entry is None:
        return "-"
    if entry["timed"]:
        return f"{entry['ns']:.3f} ns = {entry['vs_pow']:.2f} x pow"
    alu, sfu = ((entry["alu"], entry["sfu"]) if "alu" in entry
                else (entry["counts"]["alu"], entry["counts"]["trans"]))
    return f"{entry['cycles']:g} cyc ({alu} ALU + {sfu} SFU) = {entry['vs_pow']:.2f} x pow"


def _pow_text(cands, target) -> str:
    """pow's own figure on the target, from any costed candidate's ratio."""
    e = next((c.costs[target] for c in cands if target in c.costs
              and c.costs[target]["vs_pow"]), None)
    if e is None:
        return "-"
    if e["timed"]:
        return f"{e['ns'] / e['vs_pow']:.3f} ns"
    return f"{e['cycles'] / e['vs_pow']:g} cyc"


def format_rows(cands, winner, metric, tol, args) -> str:
    t = args.target
    err = lambda c, k: "-" if c.extra.get(k) is None else f"{c.extra[k]:.3g}"
    lines = [f"cost on {t}: {cost_kind(args)}; relative to pow(c, n) there "
             f"({_pow_text(cands, t)})",
             f"{'candidate':44s} {'error Mesa':>10s} {'evaluator':>10s} {'at n':>7s} "
             f"{'cost on ' + t:>38s}  decision"]
    order = sorted(cands, key=lambda c: (not c.kept, c.worst[0], c.label))
    for c in order:
        at = "-" if c.worst_n is None else f"{c.worst_n:g}"
        lines.append(f"{c.label:44s} {err(c, 'error_gl'):>10s} "
                     f"{err(c, 'error_evaluator'):>10s} {at:>7s} "
                     f"{_cost_text(c.costs.get(t)):>38s}  {c.reason}")
    if winner is None:
        lines.append(f"no candidate meets tolerance {tol:.3g} ({metric})")
    else:
        lines.append(f"selected: {winner.label}, {metric} {winner.max_error:.3g} <= "
                     f"{tol:.3g}, cost {_cost_text(winner.costs[t])} on {t} "
                     f"({cost_kind(args)})")
    return "\n".join(lines)


def _num(x):
    return None if x is None or not math.isfinite(x) else float(x)


def rows_json(cands, winner, metric, tol, args) -> dict:
    return {"target": args.target, "cost": cost_kind(args), "regime": args.regime,
            "metric": metric, "tolerance": tol,
            "winner": winner.label if winner else None,
            "candidates": [{**c.as_json(), "max_error": _num(c.max_error),
                            "error_gl": _num(c.extra.get("error_gl")),
                            "error_evaluator": _num(c.extra.get("error_evaluator"))}
                           for c in cands]}
