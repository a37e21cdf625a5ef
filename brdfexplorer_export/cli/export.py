"""`brdfx export` and `brdfx coefficients`, and the export step of `brdfx demo`."""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np

from .. import lobes, outputs
from ..bench import choose, targets
from ..brdf import export
from ..errors import BrdfxError
from ..lobes import closed_forms
from .common import (Progress, add_force, add_json, add_select_options, exponent,
                     file_name, select_request, write_json)

TABLE_N = (1, 2, 25, 256, 1000)


def add_commands(sub) -> None:
    p = sub.add_parser("export", help="write BRDF Explorer .brdf files",
                       description="Write the standard set of .brdf files (the ones "
                       "committed in brdfs/), or the methods named with --method.")
    p.add_argument("--method", action="append", metavar="NAME", type=method_name,
                   help="export this method only (repeatable): "
                   + ", ".join(m.name for m in lobes.METHODS) + ", or a fitted family "
                   "member fit_exp2_d<1-5>, fit_sq_d<1-5>_k<0-12>, fit_rcp_d<1-5>_k<0-12>")
    p.add_argument("--n-range", nargs=2, type=exponent, metavar=("LO", "HI"),
                   help=f"slider range of n, in {exponent.range} (default 1 256)")
    p.add_argument("--coefficients", choices=lobes.MODES, default=None,
                   help="how coefficients reach the shader (default: the method's own, "
                   "table for the paper's methods)")
    p.add_argument("--n", type=exponent,
                   help=f"the fixed n of --coefficients literal, in {exponent.range}")
    p.add_argument("--form", choices=lobes.FORMS, default=None,
                   help="stable (default) or the paper's monomial form")
    p.add_argument("--argument", choices=("NdotH", "RdotV"),
                   help="default lobe argument (default: the method's own)")
    p.add_argument("--name", type=file_name, help="file stem when exporting one method")
    p.add_argument("-o", "--output", default="brdfs", help="output folder (default brdfs)")
    add_force(p)
    p.add_argument("--check", action="store_true",
                   help="write nothing; exit 1 if any file differs from what would be written")
    p.add_argument("--auto", action="store_true",
                   help="write only the cheapest method that meets --tolerance over "
                   "--n-range (see brdfx select), with the smallest coefficient table")
    add_select_options(p, n_range=False)
    p.set_defaults(func=run_export)

    c = sub.add_parser("coefficients", help="print the paper's coefficients for some n")
    c.add_argument("n", nargs="*", type=exponent,
                   help=f"exponents, in {exponent.range} (default {TABLE_N})")
    add_json(c)
    add_force(c)
    c.set_defaults(func=run_coefficients)


def method_name(text: str) -> str:
    """argparse type: a registry method or fitted family member (lobes.get)."""
    try:
        lobes.get(text)
    except KeyError as exc:
        raise argparse.ArgumentTypeError(exc.args[0]) from None
    return text


def selected_specs(args) -> list[export.ExportSpec]:
    custom = any(v is not None for v in (args.n_range, args.coefficients, args.n,
                                         args.form, args.argument, args.name))
    if not args.method:
        if custom:
            raise BrdfxError("options --n-range/--coefficients/--n/--form/--argument/"
                             "--name need --method")
        return export.standard_specs()
    if args.name and len(args.method) > 1:
        raise BrdfxError("--name needs exactly one --method")
    if args.n is not None and args.coefficients not in (None, "literal"):
        raise BrdfxError("--n is the fixed n of --coefficients literal")
    specs = []
    for name in args.method:
        mode = args.coefficients or ("literal" if args.n is not None
                                     else lobes.default_mode(lobes.get(name)))
        try:
            delivery = lobes.Delivery(mode=mode, n_range=tuple(args.n_range or (1.0, 256.0)),
                                      n=args.n, form=args.form or "stable")
        except ValueError as exc:
            raise BrdfxError(str(exc)) from None
        stem = args.name or export.stem_for(name, delivery, args.argument)
        specs.append(export.ExportSpec(stem, (name,), delivery, argument=args.argument))
    return specs


def run_export(args) -> int:
    if args.auto:
        if not args.check:    # any candidate can win: check every file it might write
            with outputs.Plan(args.force) as plan:
                plan.folder(args.output)
                plan.check(*auto_paths(args))
                specs = auto_specs(args)
                if specs is None:
                    plan.undo()
                    return 1
                for path in export.write_specs(specs, args.output, plan=plan):
                    print(f"wrote {path}")
                return 0
        specs = auto_specs(args)
        if specs is None:
            return 1
    else:
        reject_select_options(args)
        specs = selected_specs(args)
    if args.check:
        stale = export.check_specs(specs, args.output)
        for path in stale:
            print(f"stale: {path} (regenerate with: brdfx export -o {args.output})")
        if stale:
            return 1
        print(f"{len(specs)} files in {args.output} are up to date")
        return 0
    paths = export.write_specs(specs, args.output, force=args.force)
    for path in paths:
        print(f"wrote {path}")
    return 0


def reject_select_options(args) -> None:
    used = [o for o in ("tolerance", "relative", "zone", "target", "quick")
            if getattr(args, o, None) not in (None, False)]
    if args.regime != targets.REGIME_DEFAULT:
        used.append("regime")
    if used:
        raise BrdfxError(f"{', '.join('--' + o for o in used)} only work with --auto")


def auto_paths(args) -> list[str]:
    """Every file `export --auto` might write (one per candidate that could win)."""
    lo, hi = args.n_range or (1.0, 256.0)
    choose.check_range(lo, hi)
    return sorted({os.path.join(args.output, choose.export_spec(
        c.variant, lo, hi, args.name, args.argument).filename)
        for c in choose.candidate_variants(lo, hi, unique=False) if c.variant is not None})


def auto_specs(args):
    """For `brdfx export --auto`: the selected method alone, smallest table for the
    range; None when no method meets the tolerance (exit status 1, as `select`)."""
    clash = [o for o in ("method", "coefficients", "n", "form")
             if getattr(args, o, None)]
    if clash:
        raise BrdfxError(f"--auto chooses the method and its coefficients itself; drop "
                         f"{', '.join('--' + o for o in clash)}")
    progress = Progress()
    got = select_request(args, progress)
    progress.done()
    print(got.table(), file=sys.stderr)
    if got.winner is None:
        print(f"brdfx: {got.failure()}", file=sys.stderr)
        return None
    return [choose.export_spec(got.winner.variant, got.lo, got.hi, args.name,
                               args.argument)]


def coefficient_rows(ns) -> list[dict]:
    ns = np.asarray(ns, dtype=np.float64)
    a, b, c1, d = closed_forms.cubic_coefficients(ns)
    ra, rb = closed_forms.rational_coefficients(ns)
    q, s = closed_forms.half_point(ns)
    k, alpha, beta, gamma = closed_forms.cubic_t_coefficients(ns)
    rows = []
    for i, n in enumerate(ns):
        rows.append({"n": float(n), "q": float(q[i]), "cubic_a": float(a[i]),
                     "cubic_b": float(b[i]), "cubic_c": float(c1[i]), "cubic_d": float(d[i]),
                     "rational_a": float(ra[i]), "rational_b": float(rb[i]),
                     "t_k": float(k[i]), "t_alpha": float(alpha[i]),
                     "t_beta": float(beta[i]), "t_gamma": float(gamma[i])})
    return rows


def format_coefficient_table(rows) -> str:
    head = (f"{'n':>6} {'q':>10} {'a':>14} {'b':>15} {'c':>14} {'d':>2} "
            f"{'g: a':>10} {'g: b':>6}   t-form: {'k':>9} {'alpha':>8} {'beta':>8} {'gamma':>9}")
    out = [head]
    for r in rows:
        out.append(f"{r['n']:>6g} {r['q']:>10.7f} {r['cubic_a']:>14.6f} {r['cubic_b']:>15.6f} "
                   f"{r['cubic_c']:>14.6f} {r['cubic_d']:>2g} {r['rational_a']:>10.5f} "
                   f"{r['rational_b']:>6g}           {r['t_k']:>9.4f} {r['t_alpha']:>8.6f} "
                   f"{r['t_beta']:>8.6f} {r['t_gamma']:>9.3e}")
    return "\n".join(out)


def run_coefficients(args) -> int:
    try:
        rows = coefficient_rows(args.n or TABLE_N)
    except ValueError as exc:
        raise BrdfxError(str(exc)) from None
    if args.json:
        write_json({"coefficients": rows}, args.json, args.force)
    else:
        print(format_coefficient_table(rows))
    return 0


def demo_outputs(out_dir) -> list[str]:
    return [os.path.join(out_dir, "brdfs", s.filename) for s in export.standard_specs()]


def demo_step(out_dir, args, plan) -> list[str]:
    folder = os.path.join(out_dir, "brdfs")
    paths = export.write_specs(export.standard_specs(), folder, plan=plan)
    return [f"exported {len(paths)} .brdf files to {folder}",
            "paper's coefficients (cubic a c^3 + b c^2 + c c + d; tail c / (a - b c)):",
            format_coefficient_table(coefficient_rows(TABLE_N))]
