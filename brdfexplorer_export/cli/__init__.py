"""The `brdfx` command: subcommands, one-line errors, exit status 0 / 1 / 2 / 130.

Exit status everywhere: 0 success, 1 a check or a selection failed, 2 a usage or input
error (one line: `brdfx: error: FILE:LINE:COLUMN: message`), 130 interrupted (one
line). Each command group is a module of this package with `add_commands(subparsers)`
(COMMAND_MODULES); `brdfx demo` runs DEMO_STEPS, each `(out_dir, args, plan) -> summary
lines`, under one outputs.Plan. Only argparse and printing live in cli/; nothing outside
it imports it. Heavy modules are imported after the interrupt handler is in place.
"""
from __future__ import annotations

import argparse
import importlib
import sys
import warnings

from ..version import __version__
from ..errors import BrdfxError

COMMAND_MODULES = ("export", "views", "analysis", "bench", "isa", "fit", "eval", "view")

DEMO_STEPS = (("export", "demo_step"), ("analysis", "demo_figures"),
              ("analysis", "demo_claims"), ("view", "demo_step"), ("bench", "demo_step"))


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line and exit status 2, like every input error
        self.exit(2, f"brdfx: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="brdfx", description="Fast specular lobes for Disney's BRDF "
                     "Explorer: export, re-execute, validate, benchmark.")
    parser.add_argument("--version", action="version", version=f"brdfx {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    demo = sub.add_parser("demo", help="the main job: export every file, report, plot, "
                          "bench (quick) into one folder")
    demo.add_argument("-o", "--output", default="brdfx-out",
                      help="output folder (default: ./brdfx-out)")
    demo.add_argument("--force", action="store_true",
                      help="overwrite files there that brdfx did not write")
    demo.set_defaults(func=run_demo)
    for name in COMMAND_MODULES:
        importlib.import_module(f".{name}", __package__).add_commands(sub)
    return parser


DEMO_SAYS = {"export": "exporting the .brdf files", "demo_figures": "drawing the figures",
             "demo_claims": "checking the paper's claims", "view": "writing the web view",
             "bench": "the quick bench (timing on llvmpipe, counts, errors, stability)"}


def run_demo(args) -> int:
    import os
    from .. import outputs
    from .common import Progress
    out = args.output
    progress = Progress()
    progress.stage(f"brdfx demo: {len(DEMO_STEPS)} steps into {os.path.abspath(out)}")
    with outputs.Plan(args.force) as plan:
        plan.folder(out)
        lines = [f"brdfx demo {__version__}: output in {os.path.abspath(out)}"]
        for i, (module, func) in enumerate(DEMO_STEPS):
            progress.stage(f"step {i + 1}/{len(DEMO_STEPS)}: "
                           f"{DEMO_SAYS.get(func, DEMO_SAYS.get(module, module))}")
            step = getattr(importlib.import_module(f".{module}", __package__), func)
            lines += step(out, args, plan)
    print("\n".join(lines))
    progress.stage(f"brdfx demo: done in {progress.elapsed():.0f} s")
    return 0


def _say_warning(message, category, filename, lineno, file=None, line=None):
    print(f"brdfx: warning: {message}", file=sys.stderr)


def main(argv=None) -> int:
    try:
        # NumPy's floating-point warnings never reach the terminal: non-finite values
        # are results here (reported as such in tables and checks), not accidents.
        warnings.simplefilter("ignore", RuntimeWarning)
        # the library's warnings (brdf/params.py: a slider value out of range) are
        # said once each, on one line, like errors
        warnings.showwarning = _say_warning
        parser = build_parser()
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:       # --help (0) or a usage error (2, one line)
            return int(exc.code or 0)
        return int(args.func(args) or 0)
    except BrdfxError as exc:
        print(f"brdfx: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("brdfx: interrupted", file=sys.stderr)
        return 130
    except MemoryError:
        print("brdfx: error: out of memory (fewer samples, a smaller --size?)",
              file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
