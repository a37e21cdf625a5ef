#!/usr/bin/env python3
"""Does brdfx give the same answer every run? Runs each command R times and prints
every distinct answer with its count (a benchmark of stability, not a test).

    python tools/stable_answers.py [--runs R] [--only NAME ...]

Every run is a fresh process with timings measured anew (the result cache keeps
counts, errors and fits, never timings unless --reuse-timings): the timed answers
(llvmpipe) are what could move. The demo's answers are its recommendation lines,
one per target and case ("with an n slider" / "with one fixed n"); select's, the
variant it selected. Exit status 1 when some command gave more than one answer.
"""
from __future__ import annotations

import argparse
import collections
import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
COMMANDS = (
    ("demo", ["demo", "-o", "{out}"]),
    ("select --target llvmpipe --quick",
     ["select", "--n-range", "1", "256", "--target", "llvmpipe", "--quick", "--json",
      "{out}.json"]),
    ("select --n 100 --target llvmpipe --quick",
     ["select", "--n-range", "100", "100", "--target", "llvmpipe", "--quick", "--json",
      "{out}.json"]),
)
_TARGET = re.compile(r"^Recommendation on (\S+) ")
_CASE = re.compile(r"^  with (an n slider|one fixed n)[^:]*: (use \S+|none)")


def answers(name: str, out: str, stdout: str) -> dict:
    """{question: answer} of one run."""
    if name == "demo":
        found, target = {}, None
        for line in stdout.splitlines():
            m = _TARGET.match(line)
            if m:
                target = m.group(1)
            m = _CASE.match(line)
            if m and target:
                found[f"{target}, {m.group(1)}"] = m.group(2)
        return found
    with open(out + ".json") as f:
        return {"selected": json.load(f)["variant"]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--only", action="append", default=[], metavar="NAME")
    args = ap.parse_args()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [ROOT] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else [])))
    print(f"{args.runs} runs each, {os.cpu_count()} CPUs, load average "
          f"{' '.join(f'{x:.1f}' for x in os.getloadavg())} at the start")
    moved = 0
    for name, argv in COMMANDS:
        if args.only and not any(o in name for o in args.only):
            continue
        seen = collections.defaultdict(collections.Counter)
        for _ in range(args.runs):
            with tempfile.TemporaryDirectory(prefix="brdfx-stable-") as d:
                out = os.path.join(d, "out")
                r = subprocess.run([sys.executable, "-m", "brdfexplorer_export",
                                    *[a.replace("{out}", out) for a in argv]], env=env,
                                   capture_output=True, text=True)
                if r.returncode not in (0, 1):
                    sys.stderr.write(r.stderr[-2000:])
                    return 2
                for q, a in answers(name, out, r.stdout).items():
                    seen[q][a] += 1
        print(f"== brdfx {' '.join(argv[:1])} ({name})")
        for q, counts in seen.items():
            moved += len(counts) > 1
            said = ", ".join(f"{a} x{k}" for a, k in counts.most_common())
            print(f"  {q}: {said}{'  (MOVES)' if len(counts) > 1 else ''}")
    print(f"load average {' '.join(f'{x:.1f}' for x in os.getloadavg())} at the end")
    return 1 if moved else 0


if __name__ == "__main__":
    sys.exit(main())
