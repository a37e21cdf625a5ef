#!/usr/bin/env python3
"""The minimax fits, old against new: max error and CPU time per case, side by side.

The old implementation is `lobes/minimax.py` and `lobes/fitted.py` as committed at a git
ref (default 1fc2ebb, the last with Lawson's algorithm alone and the golden-section
search), loaded into temporary modules; the new one is the working tree's.
Both run uncached (`fitted._fit_range` / `_fit_at`) in this process, timed by
`time.process_time()`. Cases: every member of lobes.FITTED_CANDIDATES and the
Beaudoin-Guardado members, as select delivers them: closed form over 1..256, 1..1000,
1..10000; literal at n = 1, 10, 25, 100, 256, 1000, 10000; BG's table over 1..256.
A case passes when new error <= old error * (1 + 1e-3); a table's entries are compared
one by one too (an entry can differ by float64 rounding, 1e-15: the lobe's power is now
k squarings, as the shader computes it, where it was pow). Usage:
  python tools/bench_fits.py [--old REF] [--quick]
(--quick: the select --n-range 1 256 cases only: closed forms over 1..256, BG's table.)
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import subprocess
import sys
import time
import types

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
sys.path.insert(0, ROOT)

from brdfexplorer_export import lobes  # noqa: E402
from brdfexplorer_export.lobes import fitted  # noqa: E402

PKG = "brdfexplorer_export.lobes"
RANGES = ((1.0, 256.0), (1.0, 1000.0), (1.0, 10000.0))
LITERALS = (1.0, 10.0, 25.0, 100.0, 256.0, 1000.0, 10000.0)
SLACK = 1e-3


def old_modules(ref: str) -> types.ModuleType:
    """fitted.py at `ref`, its nonlinear_minimax that of minimax.py at `ref`."""
    mods = {}
    for name in ("minimax", "fitted"):
        src = subprocess.run(["git", "-C", ROOT, "show", f"{ref}:brdfexplorer_export/lobes/"
                              f"{name}.py"], check=True, capture_output=True, text=True).stdout
        mod = types.ModuleType(f"{PKG}._old_{name}")
        mod.__package__ = PKG
        sys.modules[mod.__name__] = mod       # dataclasses look their module up
        exec(compile(src, f"{ref}:{name}.py", "exec"), mod.__dict__)
        mods[name] = mod
    mods["fitted"].nonlinear_minimax = mods["minimax"].nonlinear_minimax
    return mods["fitted"]


def cases(quick: bool):
    """(label, member (kind, degree, k), how, args)."""
    def bg(n):                       # Beaudoin-Guardado's member at n (m from n)
        return dataclasses.astuple(lobes._bg_member(n))
    members = [dataclasses.astuple(fitted.parse(name)) for name in lobes.FITTED_CANDIDATES]
    for lo, hi in RANGES[:1] if quick else RANGES:
        for key in members + [bg(hi)]:
            yield f"closed {lo:g}..{hi:g}", key, "range", (lo, hi)
    if not quick:
        for n in LITERALS:
            for key in members + [bg(n)]:
                yield f"literal n={n:g}", key, "at", (n,)
    yield "table 1..256", bg(256.0), "table", (1, 256)


def run(module, key, how, args):
    """(max error, CPU seconds) of one case in one implementation."""
    member = module.Member(*key)
    t0 = time.process_time()
    if how == "range":
        err = [module._fit_range(member, *args)[1]]
    elif how == "at":
        err = [module._fit_at(member, *args)[1]]
    else:
        err = [module._fit_at(member, float(n))[1] for n in range(args[0], args[1] + 1)]
    return np.array(err), time.process_time() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", default="1fc2ebb", help="git ref of the old implementation")
    ap.add_argument("--quick", action="store_true")
    opts = ap.parse_args()
    old = old_modules(opts.old)
    print(f"{'case':18} {'member':16} {'old err':>10} {'new err':>10} {'new/old':>8} "
          f"{'old s':>7} {'new s':>7}")
    total_old = total_new = 0.0
    worse = 0
    for label, key, how, args in cases(opts.quick):
        name = fitted.Member(*key).name
        e_old, t_old = run(old, key, how, args)
        e_new, t_new = run(fitted, key, how, args)
        total_old += t_old
        total_new += t_new
        if e_old.size > 1:     # a table: each entry's error, beside the largest
            up = e_new - e_old
            print(f"  {e_old.size} entries: {np.count_nonzero(up > 0)} worse than old, by at "
                  f"most {up.max():.2g} (n = {args[0] + int(np.argmax(up))})")
        e_old, e_new = e_old.max(), e_new.max()
        bad = e_new > e_old * (1 + SLACK)
        worse += bad
        ratio = e_new / e_old if e_old else (1.0 if e_new == e_old else np.inf)
        print(f"{label:18} {name:16} {e_old:10.4e} {e_new:10.4e} {ratio:8.5f} "
              f"{t_old:7.3f} {t_new:7.3f}{'  WORSE' if bad else ''}", flush=True)
    print(f"total CPU: old {total_old:.2f} s, new {total_new:.2f} s "
          f"({total_old / max(total_new, 1e-9):.1f}x); cases worse than old * (1 + {SLACK:g}):"
          f" {worse}")
    return 1 if worse else 0


if __name__ == "__main__":
    sys.exit(main())
