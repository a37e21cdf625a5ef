#!/usr/bin/env python3
"""Time a .brdf file on Vulkan three ways (a benchmark, not a test): its own GLSL
(`--backend vulkan`), its HLSL and its WGSL translation (`--backend hlsl|wgsl`).

    python tools/bench_translations.py [FILE ...] [--samples N] [--runs R]

Each (file, backend) runs in a fresh process with Mesa's shader cache off
(MESA_SHADER_CACHE_DISABLE=true), so "cold" is the whole first path: translate,
glslang (GLSL, HLSL), naga, the driver's compile (lavapipe compiles at the first
dispatch) and the first evaluation of N samples. "eval" is the median of R evaluations
after it. Timed on this machine's Vulkan adapter
(lavapipe, Mesa's CPU driver, where there is no GPU); the adapter is printed.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FILES = ("brdfs/blinn_phong.brdf", "brdfs/paper_combined.brdf", "brdfs/compare_wide.brdf")
BACKENDS = ("vulkan", "hlsl", "wgsl")
CHILD = r"""
import json, sys, time
import numpy as np
from brdfexplorer_export.backends import open_brdf
path, backend, n, runs = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
t = time.perf_counter()
prog = open_brdf(path, backend)
rng = np.random.default_rng(0)
L, V = (rng.normal(size=(n, 3)) for _ in range(2))
L[:, 2], V[:, 2] = abs(L[:, 2]), abs(V[:, 2])
L /= np.linalg.norm(L, axis=1, keepdims=True)
V /= np.linalg.norm(V, axis=1, keepdims=True)
prog.evaluate(L, V)
cold = time.perf_counter() - t
times = []
for _ in range(runs):
    t = time.perf_counter()
    prog.evaluate(L, V)
    times.append(time.perf_counter() - t)
print(json.dumps({"cold": cold, "eval": times, "device": prog.device}))
"""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="*", default=list(FILES))
    ap.add_argument("--samples", type=int, default=100_000)
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args(argv)
    env = dict(os.environ, MESA_SHADER_CACHE_DISABLE="true", PYTHONPATH=ROOT)
    device = None
    print(f"{'file':<26} {'backend':<8} {'cold s':>8} {'eval s':>8}  ({args.samples} samples)")
    for path in args.files:
        for backend in BACKENDS:
            r = subprocess.run([sys.executable, "-c", CHILD, path, backend,
                                str(args.samples), str(args.runs)],
                               capture_output=True, text=True, env=env, cwd=ROOT)
            if r.returncode:
                print(f"{os.path.basename(path):<26} {backend:<8} failed: "
                      f"{r.stderr.strip().splitlines()[-1][:120]}")
                continue
            got = json.loads(r.stdout.strip().splitlines()[-1])
            device = got["device"]
            print(f"{os.path.basename(path):<26} {backend:<8} {got['cold']:8.2f} "
                  f"{statistics.median(got['eval']):8.3f}")
    print(f"timed on {device}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
