"""CPU time of loading shapes of shader text, per stage (README's 2 s per MB promise).

    PYTHONPATH=. python tools/bench_loader.py            # every shape, a table
    PYTHONPATH=. python tools/bench_loader.py --profile functions

Shapes: many small functions, many statements, long swizzle chains, a big table.
Times are time.process_time() (CPU of this process): other programs' time is left
out, but a busy machine still slows this one down (loads of 0.65-0.76 s of CPU on a
quiet box took 2.04-2.29 s in a busy CI), so compare figures of one run. Stages:
tokens, parse, resolve (together: `load`), and compile (the first evaluation builds
the NumPy closures).
"""
from __future__ import annotations

import argparse
import cProfile
import pstats
import sys
import time

HEAD = "analytic\n::begin parameters\nfloat n 1 10 2\n::end parameters\n::begin shader\n"
BRDF = "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) {\n"
TAIL = "}\n::end shader\n"


def functions(count=20000):
    fs = "".join(f"float f{i}(float x) {{ return x * {i % 7 + 1}.0; }}\n"
                 for i in range(count))
    return HEAD + fs + BRDF + "    return vec3(f0(n) + f1(n));\n" + TAIL


def statements(count=49000):
    body = "float s = n;\n" + "s += n;\n" * count
    return HEAD + BRDF + body + "    return vec3(s);\n" + TAIL


def swizzles(count=20000):
    body = "vec3 v = L;\n" + "v = v.zxy + v.yzx;\n" * count
    return HEAD + BRDF + body + "    return v;\n" + TAIL


def table(count=90000):
    values = ", ".join(f"{0.001 * i:.6f}" for i in range(count))
    return (HEAD + f"const float T[{count}] = float[{count}]({values});\n" + BRDF
            + "    return vec3(T[int(n)]);\n" + TAIL)


SHAPES = {"functions": functions, "statements": statements, "swizzles": swizzles,
          "table": table}


def stages(text):
    from brdfexplorer_export.brdf.file import loads_file
    from brdfexplorer_export.glsl import deep, parser, program, resolve, tokens
    out = {}
    t = time.process_time()
    bf = loads_file(text, "bench.brdf")
    toks = tokens.tokenize(bf.shader)
    out["tokens"] = time.process_time() - t
    t = time.process_time()
    tree = deep.run(parser.parse_tokens, toks)
    out["parse"] = time.process_time() - t
    t = time.process_time()
    uniforms = [(p.name, program._UNIFORM_TYPES[p.kind]) for p in bf.parameters]
    deep.run(resolve.resolve, tree, uniforms, program.ENTRY)
    out["resolve"] = time.process_time() - t
    t = time.process_time()
    brdf = program.from_file(bf)
    out["load"] = time.process_time() - t
    t = time.process_time()
    brdf.evaluate([0.0, 0.0, 1.0], [0.0, 0.0, 1.0])
    out["compile+eval"] = time.process_time() - t
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("shapes", nargs="*", metavar="SHAPE",
                    help=f"some of {', '.join(SHAPES)} (default: all)")
    ap.add_argument("--profile", action="store_true", help="cProfile load of each shape")
    args = ap.parse_args(argv)
    bad = [s for s in args.shapes if s not in SHAPES]
    if bad:
        ap.error(f"unknown shape(s) {', '.join(bad)}")
    args.shapes = args.shapes or list(SHAPES)
    print(f"{'shape':12s} {'KB':>6s} {'tokens':>7s} {'parse':>6s} {'resolve':>7s} "
          f"{'load':>6s} {'s/MB':>5s} {'compile+eval':>12s}")
    for name in args.shapes:
        text = SHAPES[name]()
        if args.profile:
            from brdfexplorer_export.glsl import program
            prof = cProfile.Profile(time.process_time)
            prof.runcall(program.loads, text)
            pstats.Stats(prof).sort_stats("tottime").print_stats(12)
            continue
        s = stages(text)
        mb = len(text) / 1e6
        print(f"{name:12s} {len(text) / 1e3:6.0f} {s['tokens']:7.2f} {s['parse']:6.2f} "
              f"{s['resolve']:7.2f} {s['load']:6.2f} {s['load'] / mb:5.2f} "
              f"{s['compile+eval']:12.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
