"""The `brdfx` command: subcommands, one-line errors, exit status 0 / 1 / 2 / 130 / 143.

Exit status everywhere: 0 success, 1 a check or a selection failed, 2 a usage or input
error (one line: `brdfx: error: FILE:LINE:COLUMN: message`), 130 interrupted (Ctrl-C),
143 terminated (SIGTERM), each one line (process.py). Each command group is a module
of this package with `add_commands(subparsers)` (COMMAND_MODULES); `brdfx demo` runs
DEMO_STEPS, each `(out_dir, args, plan) -> summary lines` with the list of files it
writes, `(out_dir) -> paths`, under one outputs.Plan that checks all of them before
any step runs. Only argparse and printing live in cli/; nothing outside it imports it. Heavy modules are imported after the interrupt handler is in place.
"""
from __future__ import annotations

import argparse
import errno
import importlib
import sys
import warnings

from ..version import __version__
from ..errors import BrdfxError

COMMAND_MODULES = ("export", "views", "analysis", "bench", "isa", "fit", "eval", "view",
                   "translate", "cache", "scene")

DEMO_STEPS = (("export", "demo_step", "demo_outputs"),
              ("analysis", "demo_figures", "figure_outputs"),
              ("analysis", "demo_claims", "claims_outputs"),
              ("view", "demo_step", "demo_outputs"),
              ("scene", "demo_step", "demo_outputs"),
              ("bench", "demo_step", "demo_outputs"))

# Each command's module and one-line help, so that `brdfx --help`, `--version` and any
# one command import only what they need (tests/test_cli_startup.py checks this table
# against the modules' own parsers). A module missing here is imported every time.
COMMANDS = {
    "export": ("export", "write BRDF Explorer .brdf files"),
    "coefficients": ("export", "print the paper's coefficients for some n"),
    "polar": ("views", "BRDF Explorer's polar plot of one or more files"),
    "cartesian": ("views", "value against theta_V in the plane of incidence"),
    "sphere": ("views", "BRDF Explorer's lit sphere"),
    "lobe3d": ("views", "the lobe over the hemisphere as a 3D surface"),
    "figures": ("analysis", "the paper's Figures 2, 3, 4, 5, 6, 7, 8 regenerated from "
                "the exported files"),
    "paper": ("analysis", "the paper's claims table: paper value, measured value (float32 "
              "file, float64 reference), holds"),
    "check": ("analysis", "property checks of an analytic .brdf file"),
    "bench": ("bench", "measure cost (GL compute shaders) and accuracy of every method; "
              "Pareto chart, stability matrix, JSON"),
    "select": ("bench", "the cheapest method (by measured cost) within a tolerance over "
               "an n range"),
    "isa": ("isa", "instruction counts and modelled cycles on GPUs (real GPU compilers, no "
            "GPU needed)"),
    "fit": ("fit", "the cheapest lobe (fitted families included) within a tolerance on "
            "its targets; writes its .brdf"),
    "eval": ("eval", "evaluate a .brdf file's shader numerically (NumPy GLSL evaluator)"),
    "view": ("view", "write one HTML page that shows the files in a browser (WebGL2, each "
             "file's own GLSL)"),
    "translate": ("translate", "the file's GLSL as CUDA C++, host C++17, GLSL ES 3.00, HLSL or "
                  "WGSL source"),
    "cache": ("cache", "the result cache (compiler counts, errors, fits): info or clear"),
    "scene": ("scene", "BRDF Explorer's Lit Object view: the files' lobes lighting an "
              "object under an environment (Mesa)"),
    "compare": ("scene", "two files in the same scene from the same samples: FLIP against "
                "its noise floor, and their energy"),
}
# the commands that read the result cache or run compilers: --no-cache, --jobs, ...
CACHED = ("demo", "export", "bench", "select", "fit", "isa", "check", "paper", "figures",
          "scene", "compare", "view")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line and exit status 2, like every input error
        self.exit(2, f"brdfx: error: {message}\n")

    def _print_message(self, message, file=None):
        # argparse drops a failed write; --help that never reached stdout must fail
        if message and file is sys.stdout:
            file.write(message)
        else:
            super()._print_message(message, file)


def _command_of(argv) -> str | None:
    """The command named in argv (the top level takes no option with a value)."""
    for a in argv:
        if not a.startswith("-"):
            return a
    return None


def build_parser(argv=None, full: bool = True) -> argparse.ArgumentParser:
    """The whole parser (full), or one with only argv's command built for real and
    the others as placeholders with their help line (what main uses)."""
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
    want = _command_of(sys.argv[1:] if argv is None else argv)
    lazy = {m for m, _ in COMMANDS.values()}
    for name in COMMAND_MODULES:
        if full or name not in lazy or want == "demo" or COMMANDS.get(want, ("",))[0] == name:
            importlib.import_module(f".{name}", __package__).add_commands(sub)
        else:
            for c, (m, text) in COMMANDS.items():
                if m == name:
                    sub.add_parser(c, help=text, add_help=False)
    if full or want in CACHED:
        from .common import add_cache
        for c in CACHED:
            if full or c == want:
                add_cache(sub.choices[c])
    return parser


DEMO_SAYS = {"export": "exporting the .brdf files", "demo_figures": "drawing the figures",
             "demo_claims": "checking the paper's claims", "view": "writing the web view",
             "scene": "the Lit Object view: pow, the paper's lobe and the scene's choice",
             "bench": "the quick bench (timing on llvmpipe, counts, errors, stability)"}


def run_demo(args) -> int:
    import os
    from .. import outputs
    from .common import Progress
    out = args.output
    progress = Progress()
    steps = [(importlib.import_module(f".{module}", __package__), func, files)
             for module, func, files in DEMO_STEPS]
    with outputs.Plan(args.force) as plan:
        for path in (p for module, _, files in steps for p in getattr(module, files)(out)):
            plan.folder(os.path.dirname(path))   # every path checked before any work
            plan.check(path)
        progress.stage(f"brdfx demo: {len(DEMO_STEPS)} steps into {os.path.abspath(out)}")
        lines = [f"brdfx demo {__version__}: output in {os.path.abspath(out)}"]
        for i, (module, func, _) in enumerate(steps):
            name = module.__name__.rsplit(".", 1)[-1]
            progress.stage(f"step {i + 1}/{len(steps)}: "
                           f"{DEMO_SAYS.get(func, DEMO_SAYS.get(name, name))}")
            lines += getattr(module, func)(out, args, plan)
    print("\n".join(lines))
    progress.stage(f"brdfx demo: done in {progress.elapsed():.0f} s")
    return 0


def _on_stdout(exc) -> bool:
    """Whether an OSError came from writing standard output (not a file brdfx opened:
    those say their path in a BrdfxError)."""
    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        return True
    return getattr(exc, "filename", None) is None


def _say_warning(message, category, filename, lineno, file=None, line=None):
    print(f"brdfx: warning: {message}", file=sys.stderr)


def main(argv=None) -> int:
    from .process import guarded
    if sys.stdout is None:          # started with standard output closed (`>&-`)
        sys.stdout = _Closed()
    with guarded():    # signal handlers, matplotlib's config folder
        status = _main(argv)
    # what is still buffered goes out now: a full or closed stdout is a failed
    # command (one line, as coreutils say it), not a traceback at exit
    try:
        sys.stdout.flush()
    except (OSError, ValueError) as exc:
        return _stdout_failed(exc)
    return status


class _Closed:
    """sys.stdout when file descriptor 1 is closed: every write fails as write(2) would."""
    def write(self, text):
        raise OSError(9, "Bad file descriptor")

    def flush(self):
        pass

    @property
    def buffer(self):
        return self

    def isatty(self):
        return False


def _stdout_failed(exc) -> int:
    import os
    why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
    print(f"brdfx: error: cannot write to standard output: {why}", file=sys.stderr)
    try:     # nothing more to say there: no second error when Python exits
        sys.stdout = open(os.devnull, "w")
    except OSError:
        sys.stdout = None
    return 2


def _main(argv) -> int:
    from .process import Terminated, deferred
    try:
        # NumPy's floating-point warnings never reach the terminal: non-finite values
        # are results here (reported as such in tables and checks), not accidents.
        warnings.simplefilter("ignore", RuntimeWarning)
        # the library's warnings (a slider value out of range, a default outside its
        # range) are said once each, on one line, like errors
        warnings.showwarning = _say_warning
        with deferred():                # the command's modules, NumPy's and others
            parser = build_parser(argv, full=False)
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:       # --help (0) or a usage error (2, one line)
            if exc.code in (0, None):   # help printed: did it reach stdout?
                sys.stdout.flush()
            return int(exc.code or 0)
        from .. import outputs
        from ..glsl import work
        from .common import apply_cache, start_clock
        start_clock()
        apply_cache(args)
        # one plan per command: no write of it may replace one of its input files
        inputs = [getattr(args, k, None) for k in ("file", "brdfs")] + list(
            getattr(args, "files", None) or ())
        with work.limit(getattr(args, "max_work", None)), \
                outputs.Plan(getattr(args, "force", False), inputs=inputs):
            return int(args.func(args) or 0)
    except BrdfxError as exc:
        print(f"brdfx: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("brdfx: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print("brdfx: terminated", file=sys.stderr)
        return 143
    except MemoryError:
        print("brdfx: error: out of memory (fewer samples, a smaller --size?)",
              file=sys.stderr)
        return 2
    except BrokenPipeError:         # the reader left (`| head`): not an error
        import os
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            sys.stdout = None
        return 0
    except OSError as exc:
        if exc.errno in (errno.ENOSPC, errno.EBADF, errno.EIO) and _on_stdout(exc):
            return _stdout_failed(exc)
        raise


if __name__ == "__main__":
    sys.exit(main())
