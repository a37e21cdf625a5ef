"""`brdfx isa`: instruction counts and modelled cycles of .brdf files on GPU targets."""
from __future__ import annotations

from .. import lobes
from ..backends import isa
from ..errors import BrdfxError
from .. import outputs
from .common import add_force, add_json, write_json


def add_commands(sub) -> None:
    p = sub.add_parser(
        "isa", help="instruction counts and modelled cycles on GPUs (real GPU compilers, "
        "no GPU needed)",
        description="Compile .brdf files (the whole BRDF()) or registry lobes alone with a "
        "GPU's own compiler and count its instructions by class; a stated cost model "
        "turns them into cycles per 32 lanes (issue-bound, transcendental-bound). AMD "
        "targets: glslang + Mesa RADV's null device; NVIDIA targets: the CUDA C++ printed "
        "from the GLSL, NVRTC --use_fast_math + ptxas -O3. Counted, not timed.")
    p.add_argument("files", nargs="*", metavar="FILE", help="analytic .brdf files")
    p.add_argument("--method", action="append", default=[], metavar="NAME",
                   help="a registry method (repeatable, or 'all'): its exported file, or "
                   f"with --lobe its lobe function alone ({', '.join(lobes.BY_NAME)})")
    p.add_argument("--target", required=True, metavar="T",
                   help=f"one of: {', '.join(isa.TARGETS)}")
    p.add_argument("--lobe", action="store_true",
                   help="count the methods' lobe functions alone, not whole files")
    p.add_argument("--n-mode", choices=("uniform", "lane", "both"), default="both",
                   help="with --lobe: n from a uniform (a slider), per lane, or both "
                   "(default)")
    p.add_argument("--asm", action="store_true", help="print the assembly too")
    add_json(p)
    add_force(p)
    p.set_defaults(func=run_isa)


def jobs_of(args) -> list:
    methods = list(lobes.BY_NAME) if "all" in args.method else args.method
    for m in methods:
        if m not in lobes.BY_NAME:
            raise BrdfxError(f"unknown method {m!r} (known: {', '.join(lobes.BY_NAME)})")
    if args.lobe and args.files:
        raise BrdfxError("--lobe counts registry lobes alone: give --method, not files")
    if not args.files and not methods:
        raise BrdfxError("nothing to count: give .brdf files or --method NAME")
    if not args.lobe:
        return [isa.Job(source=f) for f in args.files] + [isa.Job(method=m) for m in methods]
    modes = ("uniform", "lane") if args.n_mode == "both" else (args.n_mode,)
    return [isa.Job(method=m, lobe=True, n_mode=k) for m in methods for k in modes]


def run_isa(args) -> int:
    if args.json:
        outputs.resolve(args.json, args.force)
    jobs = jobs_of(args)
    reports = isa.isa_costs(jobs, args.target)
    if args.json:
        out = {"target": args.target, "compiler": reports[0].compiler,
               "model": reports[0].model, "cycles_unit": isa.CYCLES_UNIT,
               "wave_size": reports[0].wave_size,
               "files": [r.to_json() for r in reports]}
        if args.asm:
            for entry, r in zip(out["files"], reports):
                entry["assembly"] = r.assembly
        write_json(out, args.json, args.force)
        return 0
    print(format_table(reports))
    if args.asm:
        for r in reports:
            print(f"\n== {label(r)}\n{r.assembly}")
    return 0


def label(r) -> str:
    j = r.job
    if j.lobe:
        return f"{j.method} (lobe, n {j.n_mode})"
    return j.source if j.source is not None else f"{j.method} (exported file)"


def format_table(reports) -> str:
    r0 = reports[0]
    head = ("what", "alu", "trans", "scalar", "memory", "branch", "total", "registers",
            "issue", "trans-bound", "bound")
    rows = []
    for r in reports:
        c, y = r.counts, r.cycles
        regs = " ".join(f"{k}={v}" for k, v in r.registers.items() if v is not None
                        and not k.startswith("spilled") or v)
        rows.append((label(r), *(str(c[k]) for k in ("alu", "trans", "scalar", "memory",
                                                     "branch", "total")),
                     regs, *(f"{y[k]:g}" for k in ("issue", "trans", "bound"))))
    widths = [max(len(x[i]) for x in rows + [head]) for i in range(len(head))]
    lines = [f"target {r0.target}: {r0.compiler}; instructions counted, not timed",
             f"cycles: {isa.CYCLES_UNIT}; wave{r0.wave_size}; model: {r0.model}",
             "  ".join(h.ljust(w) for h, w in zip(head, widths))]
    lines += ["  ".join(x.ljust(w) for x, w in zip(row, widths)) for row in rows]
    return "\n".join(lines)
