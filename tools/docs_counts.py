#!/usr/bin/env python3
"""The manual's instruction-count table (docs/gpu-cost.md), from the compilers: the
table between its `<!-- counts: begin -->` and `<!-- counts: end -->` markers is this
tool's output, and tests/test_docs_counts.py fails when the two differ.

    python tools/docs_counts.py            # print the table
    python tools/docs_counts.py --write    # write it into docs/gpu-cost.md

Counted (not timed): gfx1100 through glslang + Mesa RADV/ACO's null device, sm_90
through NVRTC + ptxas; vector instructions with the transcendental ones in brackets,
and the cost model's bound cycles (backends/isa/cost.py).
"""
from __future__ import annotations

import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
DOC = os.path.join(ROOT, "docs", "gpu-cost.md")
METHODS = ("blinn_phong", "schlick", "spherical_gaussian", "paper_combined", "octave_power")
BEGIN, END = "<!-- counts: begin -->", "<!-- counts: end -->"


def _vector(r) -> str:
    c = r.counts
    return f"{c['alu'] + c['trans']} ({c['trans']})"


def _cycles(r) -> str:
    return f"{r.cycles['bound']:g}"


def table() -> str:
    from brdfexplorer_export.backends import isa
    from brdfexplorer_export.backends.isa import amd, nvidia
    files = [os.path.join(ROOT, "brdfs", f"{m}.brdf") for m in METHODS]
    amd_r = isa.isa_costs([isa.Job(f) for f in files], "gfx1100")
    nv_r = isa.isa_costs([isa.Job(f) for f in files], "sm_90")
    lobes = isa.isa_costs([isa.Job(None, m, True, "lane") for m in METHODS], "sm_90")
    rows = ["| method | gfx1100 file | gfx1100 cycles | sm_90 file | sm_90 lobe, n per lane "
            "| sm_90 lobe cycles |", "|---|---|---|---|---|---|"]
    for m, a, n, lo in zip(METHODS, amd_r, nv_r, lobes):
        rows.append(f"| {m} | {_vector(a)} | {_cycles(a)} | {_vector(n)} | {_vector(lo)} "
                    f"| {_cycles(lo)} |")
    rows.append("")
    rows.append(f"(gfx1100: {amd.compiler_version()}; sm_90: {nvidia.compiler_version()}; "
                "`python tools/docs_counts.py` writes this table.)")
    return "\n".join(rows)


def current() -> str:
    text = open(DOC, encoding="utf-8").read()
    m = re.search(re.escape(BEGIN) + r"\n(?:(.*?)\n)?" + re.escape(END), text, re.S)
    return (m.group(1) or "") if m else ""


def main() -> int:
    got = table()
    if "--write" in sys.argv[1:]:
        text = open(DOC, encoding="utf-8").read()
        new = re.sub(re.escape(BEGIN) + r"\n(?:.*?\n)?" + re.escape(END),
                     lambda _: f"{BEGIN}\n{got}\n{END}", text, flags=re.S)
        with open(DOC, "w", encoding="utf-8") as f:
            f.write(new)
    print(got)
    return 0


if __name__ == "__main__":
    sys.exit(main())
