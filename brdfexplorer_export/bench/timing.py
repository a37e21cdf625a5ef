"""Cost, measured on a real GLSL compiler: GLSL 4.30 compute shaders via moderngl.

The method (every choice is there to measure throughput, not a compiler's cleverness):

- every lane (invocation) does `iters` independent evaluations; the inputs c and n
  vary per lane and per iteration (fract of irrational steps, seeded by a uniform that
  changes every repeat), so nothing folds to a constant and no coefficient work can be
  hoisted out of the loop (in a fragment shader every pixel pays it once);
- every result is summed and the sum is written to a storage buffer (read back at the
  end), so nothing is eliminated; n is summed too, in every program alike;
- the clock: on a software renderer (llvmpipe) the CPU time of this process, which
  sums llvmpipe's worker threads and does not count the time other programs hold the
  cores (the 2-core CI machine is shared); on a GPU wall time around glFinish;
- the same harness with an *empty lobe* (`return c;`) is timed in the same rounds and
  subtracted, so the cost is that of the lobe alone (`cost_ns`, per evaluation);
- one warm-up dispatch per program (the JIT compiles there), then `repeats` rounds in
  which every program, pow and the empty lobe run side by side, round-robin
  (odd rounds in reverse order); in a round each program keeps the fastest of `inner`
  back-to-back dispatches (interference from other work only ever adds time);
  costs are medians over rounds of (program - empty lobe) in the same round, and
  `cost_vs_pow` is the median over rounds of cost / cost of pow in that round: ratios
  measured in one run, robust to a machine that other work slows down and speeds up.
  pow is `blinn_phong`'s own program (its exported file at the file level), so
  blinn_phong is exactly 1.00 x pow and "x pow" means one thing everywhere;
- the resolution: copies of pow's program, compiled apart, are timed in the same rounds;
  costs closer than the farthest copy from 1.00 x pow (at least TIE_FLOOR, and at
  least the rounds' spread) are a tie, which the selection breaks by a stated order,
  not by noise.

Two levels: the lobe function alone, f(c, n), and each exported .brdf whole (its
BRDF(L, V, N, X, Y) over hemisphere samples, the file's uniforms at their defaults and
n driven per evaluation), against an empty BRDF.
"""
from __future__ import annotations

import dataclasses
import math

import re
import statistics
import time
from dataclasses import dataclass, field

import numpy as np

from .. import cache
from ..brdf import export
from ..backends import gl
from ..brdf.file import BrdfFile
from ..analysis.variants import Variant

LOCAL_SIZE = gl.LOCAL_SIZE
POW = Variant("blinn_phong")   # the reference: every cost is relative to it, same rounds

_LOBE_HARNESS = """#version 430
layout(local_size_x = %(local)d) in;
layout(std430, binding = 0) writeonly buffer BrdfxOut { float brdfx_result[]; };
uniform float brdfx_seed;
uniform int brdfx_iters;
uniform float brdfx_n_lo;
uniform float brdfx_n_span;
%(lobe)s
void main()
{
    uint id = gl_GlobalInvocationID.x;
    float c0 = fract(float(id) * 0.61803398 + brdfx_seed);
    float u0 = fract(float(id) * 0.41421356 + 0.5 * brdfx_seed);
    float acc = 0.0;
    float nacc = 0.0;
    for (int i = 0; i < brdfx_iters; ++i) {
        float c = fract(c0 + float(i) * 0.01370615);
        float n = brdfx_n_lo + brdfx_n_span * fract(u0 + float(i) * 0.00710678);
        acc += %(call)s(c, n);
        nacc += n;
    }
    brdfx_result[id] = acc + 1.0e-30 * nacc;
}
"""

EMPTY_LOBE = "float brdfx_empty(float c, float n)\n{\n    return c;\n}\n"

_FILE_HARNESS_TAIL = """
void main()
{
    uint id = gl_GlobalInvocationID.x;
    float a0 = fract(float(id) * 0.61803398 + brdfx_seed);
    float b0 = fract(float(id) * 0.41421356 + 0.5 * brdfx_seed);
    float e0 = fract(float(id) * 0.73205080 + 0.25 * brdfx_seed);
    float f0 = fract(float(id) * 0.23606797 + 0.75 * brdfx_seed);
    float u0 = fract(float(id) * 0.16227766 + 0.125 * brdfx_seed);
    vec3 brdfx_N = vec3(0.0, 0.0, 1.0);
    vec3 brdfx_X = vec3(1.0, 0.0, 0.0);
    vec3 brdfx_Y = vec3(0.0, 1.0, 0.0);
    vec3 acc = vec3(0.0);
    float nacc = 0.0;
    for (int i = 0; i < brdfx_iters; ++i) {
        float fi = float(i);
        vec3 L = normalize(vec3(2.0 * fract(a0 + fi * 0.01370615) - 1.0,
                                2.0 * fract(b0 + fi * 0.02236067) - 1.0, 0.75));
        vec3 V = normalize(vec3(2.0 * fract(e0 + fi * 0.03162277) - 1.0,
                                2.0 * fract(f0 + fi * 0.01732050) - 1.0, 0.75));
        float nn = brdfx_n_lo + brdfx_n_span * fract(u0 + fi * 0.00710678);
        %(set_n)s
        acc += BRDF(L, V, brdfx_N, brdfx_X, brdfx_Y);
        nacc += nn;
    }
    brdfx_result[id] = acc.x + acc.y + acc.z + 1.0e-30 * nacc;
}
"""

EMPTY_BRDF = "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n    return L + V;\n}\n"


# ---------------------------------------------------------------- programs

@dataclass
class Program:
    """One timed compute program: a label and the compiled shader."""
    key: str
    shader: object
    n_range: tuple[float, float]
    uniforms: dict = field(default_factory=dict)


def lobe_source(lobe_glsl: str, function_name: str) -> str:
    return _LOBE_HARNESS % {"local": LOCAL_SIZE, "lobe": lobe_glsl, "call": function_name}


def lobe_program(ctx, key: str, lobe_glsl: str, function_name: str,
                 n_range=(1.0, 1000.0)) -> Program:
    return Program(key, gl.compute_shader(ctx, lobe_source(lobe_glsl, function_name), key),
                   tuple(map(float, n_range)))


def file_source(bf: BrdfFile) -> tuple[str, bool]:
    """(compute shader for a whole .brdf, whether its n is driven per evaluation)."""
    decl = bf.uniform_declarations()
    has_n = any(p.name == "n" and p.kind == "float" for p in bf.parameters)
    if has_n:
        decl = re.sub(r"^uniform float n;\n", "float n;\n", decl, flags=re.M)
    head = (f"#version 430\nlayout(local_size_x = {LOCAL_SIZE}) in;\n"
            "layout(std430, binding = 0) writeonly buffer BrdfxOut "
            "{ float brdfx_result[]; };\n"
            "uniform float brdfx_seed;\nuniform int brdfx_iters;\n"
            "uniform float brdfx_n_lo;\nuniform float brdfx_n_span;\n")
    tail = _FILE_HARNESS_TAIL % {"set_n": "n = nn;" if has_n else ""}
    return head + decl + bf.shader + tail, has_n


def file_program(ctx, key: str, bf: BrdfFile, n_range=None, params=None) -> Program:
    source, has_n = file_source(bf)
    if n_range is None:
        p = next((p for p in bf.parameters if p.name == "n"), None)
        n_range = (p.min, p.max) if p is not None else (1.0, 1000.0)
    uniforms = {}
    values = dict(params or {})
    for p in bf.parameters:
        if p.name == "n" and has_n:
            continue
        v = values.get(p.name, p.default)
        uniforms[p.name] = (bool(v) if p.kind == "bool" else
                            tuple(float(x) for x in v) if p.kind == "color" else float(v))
    return Program(key, gl.compute_shader(ctx, source, key), tuple(map(float, n_range)), uniforms)


def empty_file() -> BrdfFile:
    return BrdfFile(parameters=[], shader=EMPTY_BRDF)


# ---------------------------------------------------------------- timing

@dataclass
class Timing:
    key: str
    cost_ns: float                 # median over rounds of (t - t_empty) / evaluations
    cost_vs_pow: float | None      # median over rounds of cost / cost_pow
    raw_ms: float                  # median dispatch time, harness included
    spread_ns: float               # (p75 - p25) of the per-round costs
    rounds: list[float]            # the per-round costs, ns
    checksum: float
    resolution: float = 0.0        # x pow: what the run cannot tell apart (TIE_FLOOR)

    def cost_entry(self, pow_ns: float) -> dict:
        """This timing as a cost entry of the one form (bench/counted.py's docstring):
        relative to pow, the resolution is the larger of the interquartile spread, the
        run's resolution (the twins, at least TIE_FLOOR)."""
        spread = self.spread_ns / pow_ns if pow_ns > 0 else math.inf
        return {"vs_pow": self.cost_vs_pow, "ns": self.cost_ns,
                "tie": max(spread, self.resolution), "timed": True}


# Two timed costs closer than the resolution (x pow) are a tie. The run measures its
# own: TWINS separately compiled copies of pow's own code are timed beside the others,
# and the farthest of them from 1.00 x pow says how far apart two compiles of one code
# land in these rounds. On llvmpipe on the 2-core box under load the copies landed
# 0.59 .. 1.35 x pow (three runs of four copies), far more than the rounds'
# interquartile spread (0.02 .. 0.2), which alone let noise choose between pow and
# octave_power's literal (0.35 .. 1.06 x pow over 17 runs); three copies see less than
# the whole of that, so a software renderer's resolution is never under 0.35 x pow. A
# GPU's (wall clock): at least a tenth of pow, no GPU figure yet.
TIE_FLOOR = {"cpu": 0.35, "wall": 0.1}
TWINS = 3


def twin_source(source: str, k: int) -> str:
    """pow's program text made distinct (a comment), so that it is compiled anew."""
    return f"{source}// a separately compiled copy of pow's program ({k})\n"


CLOCKS = ("cpu", "wall")


def default_clock(ctx) -> str:
    """CPU time of this process for a software renderer (its threads do the work, and
    CPU time does not count the time other programs take the cores), wall time with
    glFinish for a GPU."""
    return "cpu" if gl.is_software(ctx.info["GL_RENDERER"]) else "wall"


def _now(clock: str) -> float:
    if clock == "cpu":
        return time.clock_gettime(time.CLOCK_PROCESS_CPUTIME_ID)
    return time.perf_counter()


def _dispatch(ctx, prog: Program, buf, groups: int, iters: int, seed: float,
              inner: int = 1, clock: str = "wall") -> float:
    sh = prog.shader
    lo, hi = prog.n_range
    gl.set_uniforms(sh, {**prog.uniforms, "brdfx_seed": seed, "brdfx_iters": iters,
                         "brdfx_n_lo": lo, "brdfx_n_span": hi - lo})
    buf.bind_to_storage_buffer(0)
    ctx.finish()
    best = float("inf")
    for _ in range(inner):
        t0 = _now(clock)
        sh.run(groups)
        ctx.finish()
        best = min(best, _now(clock) - t0)
    return best


MAX_ITERS = 1 << 16


def calibrate(extra, target_ms: float, start: int = 16) -> int:
    """Iterations per lane at which extra(iters) (seconds above the empty harness)
    reaches half of target_ms or more. At most 4x per step: one noisy probe that
    makes pow look free (the difference of two short, similar times) once made a
    quick run's dispatches 8x too long (1836 iterations where 190 did)."""
    iters = start
    for _ in range(10):
        e = extra(iters)
        if e * 1e3 >= 0.5 * target_ms or iters >= MAX_ITERS:
            break
        iters = int(min(MAX_ITERS, iters * min(4.0, max(2.0, target_ms / (e * 1e3)))))
    return iters


def time_programs(ctx, programs: list[Program], empty: Program, pow_prog: Program | None,
                  *, groups: int = 128, iters: int | None = None, repeats: int = 7,
                  target_ms: float = 15.0, inner: int = 3, clock: str | None = None,
                  twins: list[Program] = (), progress=None) -> dict[str, Timing]:
    """Time every program side by side; see the module docstring for the method.

    iters None: calibrated so that pow (or the first program) takes about target_ms
    above the empty harness. Returns Timing per key, the empty and pow programs included.
    twins: copies of pow's program, timed alike; every Timing's resolution is the
    farthest of them from 1.00 x pow, at least TIE_FLOOR (they are not returned).
    """
    allp = ([empty] + ([pow_prog] if pow_prog is not None else []) + list(programs)
            + list(twins))
    keys = [p.key for p in allp]
    if len(set(keys)) != len(keys):
        raise ValueError("duplicate program keys")
    clock = clock or default_clock(ctx)
    if clock not in CLOCKS:
        raise ValueError(f"unknown clock {clock!r}")
    count = groups * LOCAL_SIZE
    ctx.__enter__()   # current: another context (gl.device, gl.context) may be since
    buf = ctx.buffer(reserve=count * 4)
    try:
        if iters is None:
            probe = pow_prog or programs[0]

            def extra(k):          # seconds of the probe above the empty harness
                _dispatch(ctx, empty, buf, groups, k, 0.1)
                _dispatch(ctx, probe, buf, groups, k, 0.1)
                te = _dispatch(ctx, empty, buf, groups, k, 0.2, 2, clock)
                tp = _dispatch(ctx, probe, buf, groups, k, 0.2, 2, clock)
                return max(tp - te, 1e-5, 0.05 * tp)
            iters = calibrate(extra, target_ms)
        for i, p in enumerate(allp):          # warm-up: JIT compile, caches
            _dispatch(ctx, p, buf, groups, iters, 0.05)
            if progress:
                progress(f"warm-up {i + 1}/{len(allp)}: {p.key}")
        raw = {k: [] for k in keys}
        for r in range(repeats):
            for j, p in enumerate(allp):
                # odd rounds run backwards: a slow drift of the machine hits all alike
                pp = allp[j] if r % 2 == 0 else allp[-1 - j]
                raw[pp.key].append(_dispatch(ctx, pp, buf, groups, iters,
                                             0.1 + 0.0137 * r + 0.001 * j, inner, clock))
            if progress:
                progress(f"round {r + 1}/{repeats}")
        evals = count * iters
        per_round = {k: [(raw[k][r] - raw[empty.key][r]) / evals * 1e9
                         for r in range(repeats)] for k in keys}
        checks = {}
        for p in allp:
            _dispatch(ctx, p, buf, groups, iters, 0.3)
            checks[p.key] = float(np.frombuffer(buf.read(), dtype=np.float32)
                                  .astype(np.float64).sum())
    finally:
        buf.release()
    out = {}
    for k in keys:
        rounds = per_round[k]
        ratio = None
        if pow_prog is not None:
            pr = per_round[pow_prog.key]
            ratios = [a / b for a, b in zip(rounds, pr) if b > 0]
            ratio = statistics.median(ratios) if ratios else None
        q = np.percentile(rounds, [25, 75])
        out[k] = Timing(k, statistics.median(rounds), ratio,
                        statistics.median(raw[k]) * 1e3, float(q[1] - q[0]), rounds,
                        checks[k])
    ratios = [out.pop(t.key).cost_vs_pow for t in twins]
    far = max([TIE_FLOOR[clock]] + [math.inf if r is None else abs(r - 1.0)
                                    for r in ratios]) if twins else 0.0
    for t in out.values():
        t.resolution = far
    out["_iters"] = iters
    out["_clock"] = clock
    return out


# ---------------------------------------------------------------- the two levels

def time_lobes(ctx, variants: list[Variant], *, extra: dict[str, tuple[str, str]] | None = None,
               repeats: int = 7, target_ms: float = 15.0, groups: int = 128,
               inner: int = 3, progress=None) -> tuple[dict[str, Timing], int]:
    """Lobe-level cost of each variant (and of `extra` {key: (glsl, function)}), pow
    being POW's own program (blinn_phong: 1.00 x pow), also under the key "_pow".
    Kept in the result cache as a timing: shared by the stages of one run, reused by
    a later run only with --reuse-timings."""
    parts = (gl.renderer(ctx), [(v.id, v.glsl()) for v in variants],
             sorted((extra or {}).items()), repeats, target_ms, groups, inner)
    found = cache.store().get(cache.TIMING, parts)
    if found is not None:
        timings, iters = found
        return {k: Timing(**t) for k, t in timings.items()}, iters
    res, iters = _time_lobes(ctx, variants, extra, repeats, target_ms, groups, inner,
                             progress)
    cache.store().put(cache.TIMING, parts, ({k: dataclasses.asdict(t) for k, t in
                                             res.items()}, iters))
    return res, iters


def _time_lobes(ctx, variants, extra, repeats, target_ms, groups, inner, progress):
    empty = lobe_program(ctx, "_empty", EMPTY_LOBE, "brdfx_empty")
    pow_prog = lobe_program(ctx, POW.id, POW.glsl(), POW.function_name,
                            POW.cost_n_range())
    progs = [lobe_program(ctx, v.id, v.glsl(), v.function_name, v.cost_n_range())
             for v in variants if v.id != POW.id]
    for key, (src, fn) in (extra or {}).items():
        progs.append(lobe_program(ctx, key, src, fn))
    twins = [lobe_program(ctx, f"_pow_twin{k}", twin_source(POW.glsl(), k),
                          POW.function_name, POW.cost_n_range()) for k in range(TWINS)]
    res = time_programs(ctx, progs, empty, pow_prog, groups=groups, repeats=repeats,
                        target_ms=target_ms, inner=inner, twins=twins, progress=progress)
    iters = res.pop("_iters")
    res.pop("_clock", None)
    res["_pow"] = res[POW.id]
    return res, iters


def time_files(ctx, variants: list[Variant], *, repeats: int = 7, target_ms: float = 15.0,
               groups: int = 128, inner: int = 3, progress=None) -> tuple[dict[str, Timing], int]:
    """Whole-file cost: each variant's exported .brdf, BRDF() over hemisphere samples,
    relative to POW's exported file (BRDF Explorer's own model) timed in the same
    rounds, also under the key "_pow"."""
    empty = file_program(ctx, "_empty", empty_file(), (1.0, 1000.0))

    def program(v, key=None, twin=None):
        bf = export.build(v.spec())
        if twin is not None:
            bf = dataclasses.replace(bf, shader=twin_source(bf.shader, twin))
        return file_program(ctx, key or v.id, bf, v.cost_n_range(),
                            params={"divide_by_NdotL": False})
    progs = [program(v) for v in variants if v.id != POW.id]
    twins = [program(POW, f"_pow_twin{k}", k) for k in range(TWINS)]
    res = time_programs(ctx, progs, empty, program(POW), groups=groups, repeats=repeats,
                        target_ms=target_ms, inner=inner, twins=twins, progress=progress)
    iters = res.pop("_iters")
    res.pop("_clock", None)
    res["_pow"] = res[POW.id]
    return res, iters


# ---------------------------------------------------------------- NumPy evaluator

def time_numpy(variants: list[Variant], *, size: int = 1 << 16, repeats: int = 5,
               progress=None) -> dict[str, Timing]:
    """Cost of each variant's lobe in the NumPy GLSL evaluator (float32), same method:
    empty-lobe probe subtracted, medians of interleaved rounds, ratio to pow."""
    from ..analysis import accuracy
    rng = np.random.default_rng(1)
    c = rng.random(size).astype(np.float32)
    n = (1.0 + 999.0 * rng.random(size)).astype(np.float32)
    probes = {"_empty": accuracy.NumpyLobe.probe(EMPTY_LOBE, "brdfx_empty")}
    for v in [POW] + [v for v in variants if v.id != POW.id]:
        probes[v.id] = accuracy.NumpyLobe.probe(v.glsl(), v.function_name)
    raw = {k: [] for k in probes}
    for k, p in probes.items():
        p(c, n, "float32")
    for r in range(repeats):
        for k, p in probes.items():
            t0 = _now("cpu")
            p(c, n, "float32")
            raw[k].append(_now("cpu") - t0)
        if progress:
            progress(f"numpy round {r + 1}/{repeats}")
    out = {}
    for k in probes:
        rounds = [(raw[k][r] - raw["_empty"][r]) / size * 1e9 for r in range(repeats)]
        pr = [(raw[POW.id][r] - raw["_empty"][r]) / size * 1e9 for r in range(repeats)]
        ratios = [a / b for a, b in zip(rounds, pr) if b > 0]
        q = np.percentile(rounds, [25, 75])
        out[k] = Timing(k, statistics.median(rounds),
                        statistics.median(ratios) if ratios else None,
                        statistics.median(raw[k]) * 1e3, float(q[1] - q[0]), rounds, 0.0)
    out["_pow"] = out[POW.id]
    return out
