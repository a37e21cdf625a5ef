#!/usr/bin/env python3
"""Wall-clock time of brdfx's main commands, cold and warm result cache, beside the
targets they should meet (a benchmark, not a test).

    BRDFX_CACHE_DIR=$(mktemp -d) python tools/bench_cli.py [--only NAME ...] [--runs R]

Each command runs as a user runs it (`python -m brdfexplorer_export ...` in a fresh
process, outputs in a temporary folder): first with the cache in $BRDFX_CACHE_DIR
emptied (`brdfx cache clear`: cold), then again (warm), R times each (the best
counts); `--version` runs once only. Bytecode is compiled before timing, as in an
installed package. Prints each time beside its target and the cache's hit counts
(BRDFX_CACHE_STATS), and the machine's speed at the start and the end (a Python loop's
time); exit status 1 when a figure is over its target.
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (name, arguments, cold target s, warm target s); "{out}" is a fresh folder per run
COMMANDS = (
    ("demo", ["demo", "-o", "{out}"], 60.0, 20.0),
    ("select (all GPU targets)", ["select", "--n-range", "1", "256"], 30.0, 2.0),
    ("select --target gfx1100", ["select", "--n-range", "1", "256", "--target", "gfx1100"],
     10.0, 1.0),
    ("fit --target gfx1100 --n 1000 --quick",
     ["fit", "--target", "gfx1100", "--n", "1000", "--quick", "-o", "{out}"], 15.0, 2.0),
    ("--version", ["--version"], None, 0.3),
)
_STATS = re.compile(r"brdfx: cache: (\d+) hits, (\d+) misses")


def run(args, env) -> tuple[float, int, str]:
    """(seconds, exit status, the cache's hit line) of one brdfx run."""
    with tempfile.TemporaryDirectory(prefix="brdfx-bench-") as d:
        argv = [a.replace("{out}", os.path.join(d, "out")) for a in args]
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "brdfexplorer_export", *argv], env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        dt = time.perf_counter() - t0
    m = _STATS.search(r.stderr)
    hits = f"{m.group(1)} hits / {m.group(2)} misses" if m else "-"
    if r.returncode not in (0, 1):
        sys.stderr.write(r.stderr[-2000:])
    return dt, r.returncode, hits


def machine_speed() -> float:
    """Seconds for 10^7 additions in a Python loop: this box's speed at the moment (a
    shared host's varies by a third over an hour), to compare runs of this tool."""
    t0 = time.perf_counter()
    s = 0
    for i in range(10 ** 7):
        s += i
    return time.perf_counter() - t0


def main(commands=COMMANDS, doc: str = __doc__) -> int:
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--only", action="append", default=[], metavar="NAME",
                    help="run only the commands whose name contains NAME (repeatable)")
    ap.add_argument("--runs", type=int, default=1, help="runs of each (default 1)")
    args = ap.parse_args()
    folder = os.environ.get("BRDFX_CACHE_DIR")
    if not folder:
        sys.exit("bench_cli: set BRDFX_CACHE_DIR to an empty folder (BRDFX_CACHE_DIR="
                 "$(mktemp -d) python tools/bench_cli.py)")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env.update(PYTHONPATH=os.pathsep.join([ROOT] + ([env["PYTHONPATH"]]
                                                     if env.get("PYTHONPATH") else [])),
               BRDFX_CACHE_STATS="1")
    # bytecode written and the imports warm, outside the cache folder's life
    subprocess.run([sys.executable, "-c", "import compileall, sys; compileall.compile_dir("
                    f"{os.path.join(ROOT, 'brdfexplorer_export')!r}, quiet=1)"], env=env,
                   check=True)
    with os.popen(f"{sys.executable} -m brdfexplorer_export --version") as p:
        version = p.read().strip()
    print(f"{version}, {os.cpu_count()} CPUs, load average "
          f"{' '.join(f'{x:.1f}' for x in os.getloadavg())} at the start; cache {folder}; "
          f"10^7 Python additions in {machine_speed():.2f} s")
    print(f"{'command':42s} {'cold s':>8s} {'target':>7s} {'warm s':>8s} {'target':>7s}  "
          "cache (cold; warm)")
    failed = 0
    for name, argv, cold_t, warm_t in commands:
        if args.only and not any(o in name for o in args.only):
            continue
        cold = warm = None
        hits = ["-", "-"]
        if cold_t is not None:
            if os.path.exists(os.path.join(folder, "results.sqlite")):
                subprocess.run([sys.executable, "-m", "brdfexplorer_export", "cache",
                                "clear"], env=env, stdout=subprocess.DEVNULL, check=True)
            best = None
            for k in range(args.runs):
                if k:      # every cold run starts from an empty cache
                    subprocess.run([sys.executable, "-m", "brdfexplorer_export", "cache",
                                    "clear"], env=env, stdout=subprocess.DEVNULL, check=True)
                dt, rc, hits[0] = run(argv, env)
                best = dt if best is None else min(best, dt)
            cold = best
        best = None
        for _ in range(args.runs):
            dt, rc, hits[1] = run(argv, env)
            best = dt if best is None else min(best, dt)
        warm = best
        ok = (cold is None or cold <= cold_t) and warm <= warm_t
        failed += not ok
        cold_s = "-" if cold is None else f"{cold:8.2f}"
        print(f"{name:42s} {cold_s:>8s} {cold_t or '-':>7} {warm:8.2f} {warm_t:>7}  "
              f"{hits[0]}; {hits[1]}{'' if ok else '  (over target)'}", flush=True)
    print(f"load average {' '.join(f'{x:.1f}' for x in os.getloadavg())} at the end; "
          f"10^7 Python additions in {machine_speed():.2f} s")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
