"""Options that mean one thing in every command, and progress on stderr.

--backend numpy|gl   which evaluator runs the file (views, eval, check, paper, figures)
--target T           where cost is judged (bench, select, export --auto, fit, isa):
                     bench/targets.py, the one reading of it; --regime alike
--param NAME=VALUE   a slider, check box or colour: split here, converted per file by
                     brdf/params.py
--json [FILE]        machine-readable output, to FILE or (no FILE, or '-') stdout
-o/--output          the file or folder written;  --force  overwrite a foreign file
"""
from __future__ import annotations

import argparse
import math
import sys
import time

from .. import outputs
from ..backends import BACKEND_HELP, BACKENDS
from ..errors import BrdfxError
from ..glsl.compile import MAX_WORK


def add_backend(p) -> None:
    p.add_argument("--backend", choices=BACKENDS, default="numpy",
                   help=f"evaluator: {BACKEND_HELP}")
    p.add_argument("--max-work", type=WORK, default=None, metavar="N",
                   help=f"work budget: operations one sample may run, in {WORK.range} "
                   f"(default {MAX_WORK}; gl: estimated before compiling)")


# The exponents a command takes: the paper's domain starts at 1; past 10^5 (the
# stability matrix's largest n) the closed forms' coefficients exceed what float32
# can carry.
N_LIMITS = (1.0, 1e5)


def number(lo: float, hi: float, *, integer: bool = False, lo_open: bool = False):
    """argparse type: a finite number in [lo, hi] ((lo, hi] with lo_open), a whole
    one with integer; one line naming the range otherwise. Its `range` attribute is
    what --help says."""
    def parse(text: str):
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not math.isfinite(x):
            raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
        if integer and x != int(x):
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number")
        if x < lo or x > hi or (lo_open and x == lo):
            raise argparse.ArgumentTypeError(f"{text!r} is outside {parse.range}")
        return int(x) if integer else x
    parse.range = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"
    parse.__name__ = "number"
    return parse


exponent = number(*N_LIMITS)
tolerance = number(0.0, 10.0, lo_open=True)   # absolute (of a peak of 1) or relative
JOBS = number(1, 256, integer=True)
FLIP = number(0.0, 1.0, lo_open=True)
SCENE_SIZE = number(16, 1024, integer=True)
WORK = number(1, 1e12, integer=True)
angle = number(-360.0, 360.0)                  # degrees
EXPOSURE = number(-64.0, 64.0)                 # stops
GAMMA = number(0.1, 10.0)
SCALE = number(0.0, 1e30, lo_open=True)        # a plot's scale, a display factor
SIZE = number(16, 4096, integer=True)          # pixels per side
REPEATS = number(1, 1000, integer=True)
PAGE_MB = number(0.0, 4096.0, lo_open=True)
SEED = number(0, 2 ** 32 - 1, integer=True)
SAMPLES = number(1, 10 ** 8, integer=True)     # directions one evaluation may take


def positive_int(text: str) -> int:
    """argparse type: an int >= 1 (1e9 style accepted when it is a whole number)."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(x) and x >= 1 and x == int(x)):
        raise argparse.ArgumentTypeError(f"{text!r} must be a whole number >= 1")
    return int(x)


def add_param(p, what: str = "set a parameter in every file that has it") -> None:
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help=f"{what} (repeatable); bools 0/1, colours R,G,B")


def _json_file(text: str) -> str:
    # `--json FILE` takes an optional value, so `--json x.brdf` would read an input
    # file's name as the output: refuse rather than overwrite a .brdf with JSON.
    if text.lower().endswith(".brdf"):
        raise argparse.ArgumentTypeError(f"{text!r} is a .brdf file; write --json after "
                                         "the input files, or --json OUT.json")
    return text


def file_name(text: str) -> str:
    """argparse type: a file name (--name), never a path."""
    try:
        return outputs.name(text, "")
    except BrdfxError as exc:
        raise argparse.ArgumentTypeError(exc.message) from None


def param_assignments(items) -> list[tuple[str, str]]:
    """--param's ['n=25', ...] -> [('n', '25'), ...]; BrdfxError for a malformed item."""
    out = []
    for item in items or ():
        name, sep, value = item.partition("=")
        name, value = name.strip(), value.strip()
        if not sep or not name or not value:
            raise BrdfxError(f"--param {item!r}: expected NAME=VALUE")
        out.append((name, value))
    return out


def add_json(p, what: str = "machine-readable output") -> None:
    p.add_argument("--json", nargs="?", const=outputs.STDOUT, default=None, metavar="FILE",
                   type=_json_file,
                   help=f"{what}: JSON to FILE, or to stdout without FILE (or '-')")


def add_force(p, what: str = "overwrite files that brdfx did not write") -> None:
    p.add_argument("--force", action="store_true", help=what)


def add_targets(p, allowed=None, regime: bool = True) -> None:
    """--target (repeatable, its names checked by argparse and listed in --help) and
    --regime, alike in every command; bench/targets.py reads them."""
    from ..bench import targets
    allowed = tuple(allowed or targets.NAMES)
    help_ = targets.HELP if allowed == targets.NAMES else (
        f"where cost is counted (repeatable): {', '.join(allowed)}; default: every GPU "
        "compiler target available here")
    p.add_argument("--target", action="append", default=None, metavar="T",
                   choices=allowed, help=help_ + f" (choices: {', '.join(allowed)})")
    if regime:
        p.add_argument("--regime", choices=targets.REGIMES,
                       default=targets.REGIME_DEFAULT, help=targets.REGIME_HELP)


def add_select_options(p, *, n_range: bool = True) -> None:
    """The options of a selection request (select, export --auto)."""
    from ..bench import choose
    if n_range:
        p.add_argument("--n-range", nargs=2, type=exponent, metavar=("LO", "HI"),
                       default=None, help=f"the n the scene uses, in {exponent.range} "
                       "(default 1 256)")
    p.add_argument("--tolerance", type=tolerance, default=None,
                   help=f"largest acceptable error, in {tolerance.range} (default 0.5/255 "
                   f"= {choose.DEFAULT_TOLERANCE:.5f} absolute)")
    p.add_argument("--relative", action="store_true",
                   help="the tolerance is a relative error (|f - cos^n| / cos^n)")
    p.add_argument("--zone", choices=choose.ZONES, default=None,
                   help="lobe (0 <= c <= 1; default) or epicenter (cos^n >= 0.5)")
    add_targets(p)
    p.add_argument("--quick", action="store_true", help="fewer samples and repeats")
    g = p.add_argument_group("the scene as the tolerance")
    g.add_argument("--scene", metavar="OBJECT:ENV[:LIGHT]", default=None,
                   help="judge candidates by their Lit Object image against pow's (e.g. "
                   "teapot:sky, sphere:furnace): FLIP at the n range's ends and middle")
    g.add_argument("--max-flip", type=FLIP, default=None, metavar="X",
                   help=f"with --scene: the largest FLIP, in {FLIP.range} (default 0.05)")
    g.add_argument("--flip-stat", choices=("mean", "p99"), default="p99",
                   help="with --scene: which FLIP statistic is held to --max-flip "
                   "(default p99)")
    g.add_argument("--scene-size", type=SCENE_SIZE, default=256, metavar="N",
                   help=f"with --scene: pixels per side, in {SCENE_SIZE.range} (default 256)")


def select_request(args, progress=None):
    """choose.select of the selection options (a note on stderr when the default
    targets fell back to llvmpipe)."""
    from ..bench import choose, targets
    lo, hi = args.n_range or (1.0, 256.0)
    chosen = targets.parse(args.target)
    if chosen.note:
        print(f"brdfx: note: {chosen.note}", file=sys.stderr)
    tol = choose.DEFAULT_TOLERANCE if args.tolerance is None else args.tolerance
    scene = None
    if getattr(args, "scene", None):
        from ..bench import scene_judge
        if args.tolerance is not None or args.relative or args.zone:
            raise BrdfxError("--scene is the tolerance: --tolerance, --relative and "
                             "--zone do not apply (use --max-flip)")
        scene = (scene_judge.SceneSpec.parse(args.scene),
                 0.05 if args.max_flip is None else args.max_flip, args.flip_stat,
                 args.scene_size, 4065)
    elif getattr(args, "max_flip", None) is not None:
        raise BrdfxError("--max-flip goes with --scene")
    return choose.select(lo, hi, targets=chosen, tolerance=tol, relative=args.relative,
                         zone=args.zone or "lobe", regime=args.regime, quick=args.quick,
                         scene=scene, progress=progress)


def check_precision(args) -> None:
    """--precision float64 is the NumPy evaluator's analysis mode; GLSL is float32."""
    if args.precision == "float64" and args.backend != "numpy":
        raise BrdfxError("--precision float64 needs --backend numpy (GLSL computes in "
                         "float32)")


def write_json(data, path, force: bool = False) -> None:
    """--json's output: to stdout ('-') or to a file under the output policy."""
    outputs.write(path, outputs.to_json(data), force)


_RUN_START = [time.perf_counter()]   # one clock per command run (main starts it)


def start_clock() -> None:
    _RUN_START[0] = time.perf_counter()


class Progress:
    """Progress on stderr: a rewritten line on a terminal, stage lines otherwise; times
    from the start of the run, so nested stages (the demo's bench) read on one clock."""

    def __init__(self, stream=None):
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.t0 = _RUN_START[0]

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def stage(self, msg: str) -> None:
        self._write(f"[{time.perf_counter() - self.t0:5.1f}s] {msg}", final=True)

    def __call__(self, msg: str) -> None:
        if self.tty:
            self._write(f"[{time.perf_counter() - self.t0:5.1f}s]   {msg}", final=False)

    def _write(self, text: str, final: bool) -> None:
        try:
            if self.tty:
                self.stream.write("\r\033[K" + text + ("\n" if final else ""))
            else:
                self.stream.write(text + "\n")
            self.stream.flush()
        except (OSError, ValueError):   # stderr closed or gone: progress is not output
            pass

    def done(self):
        if self.tty:
            self._write("", final=False)


def add_cache(p) -> None:
    """--no-cache, --reuse-timings and --jobs: the result cache and parallel compilers."""
    g = p.add_argument_group("cache and parallelism")
    g.add_argument("--no-cache", action="store_true",
                   help="neither read nor write the result cache (see `brdfx cache info`)")
    g.add_argument("--reuse-timings", action="store_true",
                   help="reuse llvmpipe/GPU timings of earlier runs from the cache "
                   "(by default only counts, errors and fits are reused)")
    g.add_argument("--jobs", type=JOBS, default=None, metavar="N",
                   help=f"compilers run at once, in {JOBS.range} (default: the CPU count)")


def apply_cache(args) -> None:
    """Set up the process's result cache and parallelism from add_cache's options."""
    from .. import cache, parallel
    if hasattr(args, "no_cache"):
        cache.configure(enabled=not args.no_cache, reuse_timings=args.reuse_timings)
        parallel.set_jobs(args.jobs)
