"""`brdfx figures`, `brdfx paper`, `brdfx check`, and the figures and claims steps of
`brdfx demo`."""
from __future__ import annotations

import argparse
import os

from .. import outputs
from ..analysis import checks, claims, measure, portability
from ..errors import BrdfxError
from ..views import plots
from ..views import figures
from ..views import portability as portability_figure
from .common import (SEED, add_backend, add_force, add_json, add_param,
                     param_assignments, write_json)


def add_commands(sub) -> None:
    numbers = ", ".join(str(n) for n in figures.NUMBERS)
    p = sub.add_parser("figures", help=f"the paper's Figures {numbers} regenerated from "
                       "the exported files",
                       description=f"Write Figures {numbers} into DIR from the exported "
                       ".brdf files: " + "; ".join(figures.TITLES) + ".")
    p.add_argument("-o", "--output", default="figures", metavar="DIR",
                   help="output folder (default ./figures); created if missing")
    p.add_argument("--format", choices=("png", "svg", "pdf"), default="png")
    p.add_argument("--brdfs", metavar="DIR",
                   help="folder with the exported files (default: the project's brdfs/)")
    add_backend(p)
    add_force(p)
    p.set_defaults(func=run_figures)

    p = sub.add_parser("paper", help="the paper's claims table: paper value, measured "
                       "value (float32 file, float64 reference), holds",
                       description="Measure each quantitative claim of the paper through "
                       "the exported .brdf files (float32) and the float64 references.")
    add_json(p, "the claims")
    p.add_argument("--brdfs", metavar="DIR",
                   help="folder with the exported files (default: the project's brdfs/)")
    add_backend(p)
    add_force(p)
    p.set_defaults(func=run_paper)

    p = sub.add_parser("check", help="property checks of an analytic .brdf file",
                       description="Load, finite, non-negative, reciprocity, energy and "
                       "(for generated files) error checks; exit 1 when one fails.")
    p.add_argument("file", metavar="FILE")
    add_param(p, "pin a parameter for every setting tried")
    add_json(p, "the report")
    p.add_argument("--strict", action="store_true",
                   help="warnings (reciprocity, accuracy) fail too")
    p.add_argument("--mode", choices=checks.MODES, default="auto",
                   help="lobe: the file is a specular lobe, not a whole BRDF (no energy "
                        "check); brdf: every check; auto (default): lobe for files this "
                        "project exported (their header names a lobe method)")
    p.add_argument("--only", action="append", default=[], metavar="CHECK",
                   type=_checks, help="run only these checks (repeatable or a,b; "
                   f"{', '.join(checks.CHECKS)})")
    p.add_argument("--skip", action="append", default=[], metavar="CHECK",
                   type=_checks, help="leave out these checks (repeatable or a,b)")
    p.add_argument("--seed", type=SEED, default=0,
                   help=f"seed of the random settings, in {SEED.range}")
    p.add_argument("--portability", action="store_true",
                   help="instead: undefined behaviour (line, operation, first input, "
                   "whether it reaches the output) and every backend side by side; "
                   "--strict exits 1 when a finding reaches the output")
    p.add_argument("--quick", action="store_true",
                   help="with --portability: a coarse sample plan (22.5 deg steps)")
    p.add_argument("--skip-backend", action="append", default=[],
                   choices=portability.OTHERS, metavar="BACKEND",
                   help="with --portability: leave out a backend (repeatable; "
                   f"{', '.join(portability.OTHERS)})")
    p.add_argument("-o", "--output", metavar="FIG",
                   help="with --portability: a figure of where the findings lie")
    add_backend(p)
    add_force(p)
    p.set_defaults(func=run_check)


def run_figures(args) -> int:
    src = measure.source(args.brdfs, args.backend)
    with outputs.Plan(args.force) as plan:
        lines = figures.figures(src, args.output, args.format, plan)
    print("\n".join(lines))
    return 0


def run_paper(args) -> int:
    if args.json:
        outputs.resolve(args.json, args.force)
    src = measure.source(args.brdfs, args.backend)
    rows = claims.compute(src)
    if args.json:
        write_json({"claims": rows}, args.json, args.force)
    else:
        print(claims.format_table(rows, src))
    return 0


def run_check(args) -> int:
    if args.json:
        outputs.resolve(args.json, args.force)
    if args.portability:
        return _run_portability(args)
    if args.quick or args.output or args.skip_backend:
        raise BrdfxError("--quick, --skip-backend and -o go with --portability")
    report = checks.run_checks(args.file, param_assignments(args.param), args.backend,
                               args.seed,
                               mode=args.mode, only=args.only, skip=args.skip,
                               strict=args.strict)
    if args.json:
        write_json(report, args.json, args.force)
    else:
        print(checks.format_report(report))
    return 0 if report["passed"] else 1      # one verdict: the JSON's "passed"


def _run_portability(args) -> int:
    if args.param or args.only or args.skip or args.mode != "auto" \
            or args.backend != "numpy":
        raise BrdfxError("--portability samples its own settings and runs every "
                         "backend: --param, --only, --skip, --mode and --backend do "
                         "not apply (--skip-backend leaves one out)")
    if args.output:
        plots.check_output(args.output, args.force)
    others = [b for b in portability.OTHERS if b not in args.skip_backend]
    report = portability.run_portability(args.file, quick=args.quick, others=others)
    if args.output:
        portability_figure.figure(report, args.output, args.force)
    if args.json:
        write_json(portability.public(report), args.json, args.force)
    else:
        print(portability.format_report(report))
    # a backend that refused or crashed is a failed check, whatever --strict says
    return 1 if report["failed_backends"] or (args.strict and report["reaching"]) else 0


def _checks(text: str) -> str:
    try:
        checks.split_checks([text])
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def _demo_source(out_dir):
    return measure.source(os.path.join(out_dir, "brdfs"), "numpy")


def figure_outputs(out_dir) -> list[str]:
    return [os.path.join(out_dir, "figures", f"{name}.png") for name in figures.NAMES]


def claims_outputs(out_dir) -> list[str]:
    return [os.path.join(out_dir, "paper_claims.txt"),
            os.path.join(out_dir, "paper_claims.json")]


def demo_figures(out_dir, args, plan) -> list[str]:
    folder = os.path.join(out_dir, "figures")
    lines = figures.figures(_demo_source(out_dir), folder, "png", plan)
    return [f"paper's figures in {folder}:"] + lines


def demo_claims(out_dir, args, plan) -> list[str]:
    """Write paper_claims.txt and paper_claims.json into the demo folder."""
    src = _demo_source(out_dir)
    txt, js = claims_outputs(out_dir)
    plan.check(txt, js)
    rows = claims.compute(src)
    plan.write(txt, outputs.table(claims.format_table(rows, src) + "\n", "brdfx paper"))
    plan.write(js, outputs.to_json({"claims": rows}))
    held = sum(r["holds"] for r in rows)
    return [f"paper's claims: {held} of {len(rows)} hold (claims and definitions in {txt}, "
            f"{js}):", claims.format_table(rows, None, brief=True)]
