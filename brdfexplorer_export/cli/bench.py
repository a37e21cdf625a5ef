"""`brdfx bench` and `brdfx select`, and the quick bench step of `brdfx demo`."""
from __future__ import annotations

import os
import sys

from .. import outputs
from ..bench import targets
from ..errors import BrdfxError
from .common import (REPEATS, Progress, add_force, add_json, add_select_options,
                     add_targets, select_request, write_json)


def add_commands(sub) -> None:
    p = sub.add_parser("bench", help="measure cost (GL compute shaders) and accuracy of "
                       "every method; Pareto chart, stability matrix, JSON",
                       description="Measure every registry method: cost per lobe "
                       "evaluation and per whole exported file on a real GLSL compiler "
                       "(baseline subtracted, relative to pow in the same run), errors "
                       "over n = 1 .. 10^4 in float32 as compiled and float64, the "
                       "stability matrix, and the charts. The tables are timed on one "
                       "timed target (llvmpipe unless --target names another); counted "
                       "targets add a column each.")
    add_targets(p)
    p.add_argument("--quick", action="store_true",
                   help="fewer n, c samples and repeats, tables over n 1 .. 256 (the full "
                   "bench: 1 .. 1000)")
    add_json(p, "all results")
    p.add_argument("-o", "--output", default=os.path.join("brdfx-out", "bench"),
                   help="output folder (default: brdfx-out/bench)")
    add_force(p)
    p.add_argument("--repeats", type=REPEATS,
                   help=f"timing rounds, in {REPEATS.range} (default 5 quick, 9 full)")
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


def run_bench(args) -> int:
    from ..bench import report, runs      # not imported for select: its start-up
    if args.repeats is not None and args.repeats < 3:
        raise BrdfxError("--repeats must be at least 3 (a median needs them)")
    json_file = args.json if args.json != outputs.STDOUT else None
    with outputs.Plan(args.force) as plan:
        plan.folder(args.output)
        plan.check(*(os.path.join(args.output, n) for n in report.OUTPUTS), json_file)
        progress = Progress()
        chosen = targets.parse(args.target, one_timed=True, default_timed="llvmpipe")
        res = runs.run_measurements(chosen.timed[0], gpu_targets=chosen.counted,
                                    quick=args.quick, repeats=args.repeats,
                                    regime=args.regime, progress=progress)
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


DEMO_GPU_TARGETS = ("gfx1100", "sm_90")   # RDNA3 and Hopper: one AMD, one NVIDIA


def demo_outputs(out_dir) -> list[str]:
    from ..bench import report
    return [os.path.join(out_dir, "bench", n) for n in report.OUTPUTS]


def demo_step(out_dir, args, plan) -> list[str]:
    from ..bench import charts, recommend, report, runs
    folder = plan.folder(os.path.join(out_dir, "bench"))
    plan.check(*demo_outputs(out_dir))
    avail, why = targets.available_gpus()
    gpus = [t for t in DEMO_GPU_TARGETS if t in avail]
    progress = Progress()
    start = progress.elapsed()          # the step's own time, its files included
    res = runs.run_measurements("llvmpipe", gpu_targets=gpus, quick=True,
                                progress=progress)
    progress.stage("writing tables, JSON and charts")
    written = report.write_outputs(res, folder, None)
    words, _ = recommend.recommend(res, charts.measured_targets(res))
    table = report.format_counted_table(res) or (
        f"no GPU cost table: {why}")
    return [f"quick bench ({res['renderer']}, {progress.elapsed() - start:.0f} s): "
            f"{len(written)} files in {folder} (cost and error tables in timing.txt)",
            table, ""] + words + [
            f"Pictures: the paper's figures and Figures 7-8 in "
            f"{os.path.join(out_dir, 'figures')}; error against cost in "
            f"{os.path.join(folder, 'pareto.png')}, where methods fail in "
            f"{os.path.join(folder, 'stability.png')}, the paper's cubic in float32 in "
            f"{os.path.join(folder, 'monomial.png')}."]


# ---------------------------------------------------------------- select

def run_select(args) -> int:
    if args.json:
        outputs.resolve(args.json, args.force)
    progress = Progress()
    got = select_request(args, progress)
    progress.done()
    if args.json:
        write_json(got.as_json(), args.json, args.force)
    else:
        print(f"n = {got.lo:g} .. {got.hi:g}, tolerance {got.tolerance:.4g} "
              f"({got.metric}, float32 as compiled on {got.errors_on}); cost on "
              f"{', '.join(got.targets)}")
        print(got.table())
    if got.winner is None:
        print(f"brdfx: {got.failure()}", file=sys.stderr)
        return 1
    return 0
