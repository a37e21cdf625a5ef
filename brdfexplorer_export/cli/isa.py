"""`brdfx isa`: instruction counts and modelled cycles of .brdf files on GPU targets."""
from __future__ import annotations

from .. import lobes, outputs
from ..backends import isa
from ..bench import targets
from ..errors import BrdfxError
from .common import Progress, add_force, add_json, add_targets, write_json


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
                   help="a registry method or fitted family member (repeatable, or "
                   "'all': the registry): its exported file, or with --lobe its lobe "
                   f"function alone ({', '.join(lobes.BY_NAME)}, fit_...)")
    add_targets(p, allowed=targets.GPU + (targets.ALL,), regime=False)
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
        try:
            lobes.get(m)
        except KeyError as exc:
            raise BrdfxError(exc.args[0]) from None
    if args.lobe and args.files:
        raise BrdfxError("--lobe counts registry lobes alone: give --method, not files")
    if not args.files and not methods:
        raise BrdfxError("nothing to count: give .brdf files or --method NAME")
    if not args.lobe:
        return [isa.Job(source=f) for f in args.files] + [isa.Job(method=m) for m in methods]
    modes = ("uniform", "lane") if args.n_mode == "both" else (args.n_mode,)
    return [isa.Job(method=m, lobe=True, n_mode=k) for m in methods for k in modes]


def run_isa(args) -> int:
    """One table (or JSON object) per target; JSON: that object for one target, else
    {"targets": [one per target]}."""
    if args.json:
        outputs.resolve(args.json, args.force)
    jobs = jobs_of(args)
    chosen = targets.parse(args.target, allowed=targets.GPU + (targets.ALL,))
    progress = Progress()
    per_target = []
    for t in chosen:
        progress.stage(f"counting {len(jobs)} on {t} ({targets.compiler(t)})")
        per_target.append(isa.isa_costs(jobs, t))
    progress.done()
    if args.json:
        docs = [json_of(t, reports, args.asm) for t, reports in zip(chosen, per_target)]
        write_json(docs[0] if len(docs) == 1 else {"targets": docs}, args.json,
                   args.force)
        return 0
    for i, reports in enumerate(per_target):
        print(("\n" if i else "") + format_table(reports))
        if args.asm:
            for r in reports:
                print(f"\n== {label(r)}\n{r.assembly}")
    return 0


def json_of(target: str, reports, asm: bool) -> dict:
    out = {"target": target, "compiler": reports[0].compiler,
           "model": reports[0].model, "cycles_unit": isa.CYCLES_UNIT,
           "wave_size": reports[0].wave_size, "files": [r.to_json() for r in reports]}
    if asm:
        for entry, r in zip(out["files"], reports):
            entry["assembly"] = r.assembly
    return out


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
