"""`brdfx fit`: search the fitted families and the registry for the cheapest lobe."""
from __future__ import annotations

import math
import os
import sys

from .. import outputs
from ..bench import choose, fit, targets
from ..bench.choose import DEFAULT_TOLERANCE, ZONES, check_range
from ..errors import BrdfxError
from ..brdf import export
from .common import (GAMMA, SCALE, Progress, add_json, add_targets, exponent, tolerance,
                     write_json)


def add_commands(sub) -> None:
    p = sub.add_parser("fit", help="the cheapest lobe (fitted families included) within "
                       "a tolerance on its targets; writes its .brdf",
                       description="Search every registry method and fitted family "
                       "member for a fixed n or an n range, verify each in float32 on "
                       "Mesa and in the GLSL evaluator, cost those within the tolerance "
                       "on the targets (timed: the lobe alone; opcount: the lobe alone; "
                       "GPU compiler targets: the whole exported file) and write the "
                       "cheapest on its worst target, with a table of every candidate.")
    add_targets(p)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--n", type=exponent,
                   help=f"a fixed n (coefficients baked), in {exponent.range}")
    g.add_argument("--n-range", nargs=2, type=exponent, metavar=("LO", "HI"),
                   help=f"n from a slider over [LO, HI], both in {exponent.range}")
    p.add_argument("--tolerance", type=tolerance, default=None,
                   help=f"largest absolute error, in {tolerance.range} (default 0.5/255 = "
                   f"{DEFAULT_TOLERANCE:.5f})")
    p.add_argument("--display", choices=("8bit", "10bit"), default=None,
                   help="derive the tolerance from half a display step after tone mapping")
    p.add_argument("--exposure", type=SCALE, default=1.0,
                   help=f"with --display: a factor, in {SCALE.range} (default 1)")
    p.add_argument("--gamma", type=GAMMA, default=1.0,
                   help=f"with --display, in {GAMMA.range} (default 1)")
    p.add_argument("--zone", choices=ZONES, default="lobe",
                   help="where the error counts: lobe (0 <= c <= 1, default) or epicenter")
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


def stem_of(label: str) -> str:
    """The written file's stem: the winner's label, marked fit_ once."""
    stem = label.replace("/", "_").replace(":", "_").replace("=", "")
    return stem if stem.startswith("fit_") else "fit_" + stem


def run_fit(args) -> int:
    lo, hi = (args.n, args.n) if args.n is not None else tuple(args.n_range)
    check_range(lo, hi)
    if lo < 1.0:
        raise BrdfxError(f"n must be >= 1, got {lo:g}")
    tol = tolerance_of(args)
    chosen = targets.parse(args.target)
    if chosen.note:
        print(f"brdfx: note: {chosen.note}", file=sys.stderr)
    with outputs.Plan(args.force) as plan:
        # every file fit might write is checked before the work: any candidate can win
        plan.folder(args.output)
        plan.check(None if args.json == outputs.STDOUT else args.json,
                   *(p for c in choose.candidate_variants(lo, hi, unique=False)
                     if c.variant is not None for p in _paths(args.output, c.label)))
        status = _fit(args, lo, hi, tol, chosen, plan)
        if status:
            plan.undo()          # nothing written: the folder it made goes again
        return status


def _paths(folder, label) -> list[str]:
    return [os.path.join(folder, stem_of(label) + ext) for ext in (".brdf", ".txt")]


def _fit(args, lo, hi, tol, chosen, plan) -> int:
    progress = Progress()
    got = choose.select(lo, hi, targets=chosen, tolerance=tol, zone=args.zone,
                        regime=args.regime, quick=args.quick, evaluator=True,
                        whole_files=True, progress=progress)
    progress.done()
    table = format_rows(got)
    to_stdout = args.json == outputs.STDOUT
    if args.json:
        write_json(rows_json(got), args.json, args.force)
    if not to_stdout:
        print(table)
    if got.winner is None:
        return 1
    brdf, txt = _paths(args.output, got.winner.label)
    export.write_specs([got.winner.variant.spec(stem_of(got.winner.label))], args.output,
                       plan=plan)
    plan.write(txt, outputs.table(f"{table}\n", "brdfx fit: " + request_line(got)))
    if not to_stdout:
        print(f"wrote {brdf} and {txt}")
    return 0


def request_line(got) -> str:
    n = f"n = {got.lo:g}" if got.lo == got.hi else f"n in [{got.lo:g}, {got.hi:g}]"
    return (f"targets {', '.join(got.targets)}, {n}, tolerance {got.tolerance:.3g} "
            f"({got.metric}), regime {got.regime}")


def cost_kind(got, target) -> str:
    kind = targets.kind(target, whole_files=True)
    return kind if kind.startswith("timed") else f"{kind}, regime {got.regime}"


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


def format_rows(got) -> str:
    """One row per candidate: both errors, the cost on each target, the decision."""
    err = lambda c, k: "-" if c.extra.get(k) is None else f"{c.extra[k]:.3g}"
    lines = [f"cost on {t}: {cost_kind(got, t)}; relative to pow(c, n) there "
             f"({_pow_text(got.candidates, t)})" for t in got.targets]
    lines.append(f"{'candidate':44s} {'error Mesa':>10s} {'evaluator':>10s} {'at n':>7s} "
                 + " ".join(f"{'cost on ' + t:>38s}" for t in got.targets) + "  decision")
    order = sorted(got.candidates, key=lambda c: (not c.kept, c.worst[0], c.label))
    for c in order:
        at = "-" if c.worst_n is None else f"{c.worst_n:g}"
        lines.append(f"{c.label:44s} {err(c, 'error_gl'):>10s} "
                     f"{err(c, 'error_evaluator'):>10s} {at:>7s} "
                     + " ".join(f"{_cost_text(c.costs.get(t)):>38s}" for t in got.targets)
                     + f"  {c.reason}")
    w = got.winner
    if w is None:
        lines.append(f"no candidate meets tolerance {got.tolerance:.3g} ({got.metric})")
    else:
        t = got.decided_by
        lines.append(f"selected: {w.label}, {got.metric} {w.max_error:.3g} <= "
                     f"{got.tolerance:.3g}, cost {_cost_text(w.costs[t])} on {t} "
                     f"({cost_kind(got, t)}), its worst target")
    return "\n".join(lines)


def _num(x):
    return None if x is None or not math.isfinite(x) else float(x)


def rows_json(got) -> dict:
    return {**got.as_json(),
            "cost": {t: cost_kind(got, t) for t in got.targets},
            "winner": got.winner.label if got.winner else None,
            "candidates": [{**c.as_json(), "max_error": _num(c.max_error),
                            "error_gl": _num(c.extra.get("error_gl")),
                            "error_evaluator": _num(c.extra.get("error_evaluator"))}
                           for c in got.candidates]}
