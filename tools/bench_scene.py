#!/usr/bin/env python3
"""Wall-clock time of the Lit Object commands (`brdfx scene`, `compare`, `select
--scene`), cold and warm result cache, beside their targets (a benchmark, not a test).

    BRDFX_CACHE_DIR=$(mktemp -d) python tools/bench_scene.py [--only NAME ...] [--runs R]

The same runner as tools/bench_cli.py: each command in a fresh process, first with the
cache emptied, then again. What is timed is the command on this machine's CPU
(Mesa llvmpipe renders); the GPU cost inside select is counted from gfx1100's
compiler. Exit status 1 when a figure is over its target.
"""
from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench_cli  # noqa: E402

BLINN = os.path.join(bench_cli.ROOT, "brdfs", "blinn_phong.brdf")
PAPER = os.path.join(bench_cli.ROOT, "brdfs", "paper_combined.brdf")
COMMANDS = (
    ("scene teapot:sky 512, 4065 samples",
     ["scene", BLINN, "--object", "teapot", "--env", "sky", "--size", "512",
      "-o", "{out}.png"], 20.0, 1.0),
    ("scene sphere:furnace 512, 4065 samples",
     ["scene", BLINN, "--size", "512", "-o", "{out}.png"], 20.0, 1.0),
    ("compare teapot:sky 512 (+ noise floor)",
     ["compare", BLINN, PAPER, "--object", "teapot", "--env", "sky", "--size", "512",
      "-o", "{out}.png"], 40.0, 3.0),
    ("select 16..256 --scene teapot:sky 256",
     ["select", "--n-range", "16", "256", "--scene", "teapot:sky", "--max-flip", "0.02",
      "--target", "gfx1100", "--scene-size", "256"], 60.0, 2.0),
)

if __name__ == "__main__":
    sys.exit(bench_cli.main(COMMANDS, __doc__))
