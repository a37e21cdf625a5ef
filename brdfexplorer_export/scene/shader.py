"""The Lit Object's shading pass: one GL compute invocation per covered pixel runs all
of that pixel's samples through the file's BRDF (its snippet inserted as BRDF
Explorer inserts it: the parameters as uniforms, then the shader text).

The built-in environments are GLSL functions of an eye-space direction (env.GLSL).
"""
from __future__ import annotations

import math

import numpy as np

from ..backends import gl
from ..brdf import frame
from ..errors import BrdfxError
from . import env as envs

_HEAD = f"""#version 430
layout(local_size_x = {gl.LOCAL_SIZE}) in;
layout(std430, binding = 0) readonly buffer BrdfxN {{ float brdfx_n[]; }};
layout(std430, binding = 1) readonly buffer BrdfxP {{ int brdfx_p[]; }};
layout(std430, binding = 2) buffer BrdfxOut {{ float brdfx_out[]; }};
uniform uint brdfx_count;
uniform int brdfx_first;      // this pass's samples: first .. first + count - 1
uniform int brdfx_pass;
uniform int brdfx_total;
uniform uint brdfx_scramble;
uniform vec3 brdfx_light;
uniform int brdfx_face;
#if BRDFX_TABLE
layout(std430, binding = 3) readonly buffer BrdfxEnv {{ float brdfx_strip[]; }};
#endif
#if BRDFX_IMPORTANCE
layout(std430, binding = 4) readonly buffer BrdfxCdf {{ float brdfx_cdf[]; }};
layout(std430, binding = 5) readonly buffer BrdfxPdf {{ float brdfx_pdf[]; }};
#endif
"""

# BRDF Explorer's sample sequence, cube points and per-pixel frame, in GLSL that both
# GL 4.3 and GLSL ES 3.00 (the page's lit object, views/web) compile
SEQUENCE = """uint brdfx_hash(uint x, uint y)
{
    uint seed = (x * 1664525u + y + 1013904223u) * 1664525u;
    seed ^= seed >> 11u;
    seed ^= (seed << 7u) & 0x9d2c5680u;
    seed ^= (seed << 15u) & 0xefc60000u;
    seed ^= seed >> 18u;
    return seed;
}
float brdfx_radical_inverse(uint b)
{
    // the bits reversed by swaps (GLSL ES 3.00, for the page, has no bitfieldReverse)
    b = (b << 16u) | (b >> 16u);
    b = ((b & 0x00ff00ffu) << 8u) | ((b & 0xff00ff00u) >> 8u);
    b = ((b & 0x0f0f0f0fu) << 4u) | ((b & 0xf0f0f0f0u) >> 4u);
    b = ((b & 0x33333333u) << 2u) | ((b & 0xccccccccu) >> 2u);
    b = ((b & 0x55555555u) << 1u) | ((b & 0xaaaaaaaau) >> 1u);
    return float(b) * 2.3283064365386963e-10;
}
vec3 brdfx_cube_point(float u, float v)
{
    // u runs over the six faces side by side (+X -X +Y -Y +Z -Z), v down each
    float fu = u * 6.0;
    int face = min(int(fu), 5);
    float s = fract(fu) * 2.0 - 1.0, t = v * 2.0 - 1.0;
    if (face == 0) return vec3(1.0, t, -s);
    if (face == 1) return vec3(-1.0, t, s);
    if (face == 2) return vec3(s, 1.0, -t);
    if (face == 3) return vec3(s, -1.0, t);
    if (face == 4) return vec3(s, t, 1.0);
    return vec3(-s, t, -1.0);
}
// a pixel's tangent frame (t, b, n) from its eye-space normal n; returns the view
// vector, (0, 0, 1) in eye space, in that frame
vec3 brdfx_frame(vec3 n, out vec3 t, out vec3 b)
{
    vec3 up = abs(n.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    t = normalize(cross(up, n));
    b = cross(n, t);
    return vec3(t.z, b.z, n.z);
}
// the cube point of (u, v): its eye-space direction Le, L in the frame (t, b, n), and
// the sample's weight max(L.z, 0) * 24 |p|^-3
float brdfx_cube_sample(float u, float v, vec3 t, vec3 b, vec3 n, out vec3 Le, out vec3 L)
{
    vec3 p = brdfx_cube_point(u, v);
    Le = normalize(p);
    L = vec3(dot(Le, t), dot(Le, b), dot(Le, n));
    float r2 = dot(p, p);
    return max(L.z, 0.0) * (24.0 / (r2 * sqrt(r2)));
}
"""

_TAIL = SEQUENCE + """#if BRDFX_TABLE
vec3 brdfx_texel(float u, float v)
{
    int c = min(int(u * float(6 * brdfx_face)), 6 * brdfx_face - 1);
    int r = min(int(v * float(brdfx_face)), brdfx_face - 1);
    int k = 3 * (r * 6 * brdfx_face + c);
    return vec3(brdfx_strip[k], brdfx_strip[k + 1], brdfx_strip[k + 2]);
}
#endif
#if BRDFX_IMPORTANCE
// the cell k of cdf[base .. base + n] with cdf[k] <= x < cdf[k + 1], and where x lies
// in it (the CDF is piecewise linear: uniform within a texel)
// (the search is unrolled: llvmpipe stops a loop after 65535 iterations in all, and
// a loop here would count every sample's steps)
float brdfx_invert(int base, int n, float x, out int cell)
{
    int lo = 0, hi = n, mid;
    if (n > brdfx_face) {   // a row of 6F columns
BRDFX_SEARCH_COLUMNS
    } else {                // F rows
BRDFX_SEARCH_ROWS
    }
    cell = lo;
    float a = brdfx_cdf[base + lo], b = brdfx_cdf[base + lo + 1];
    return b > a ? clamp((x - a) / (b - a), 0.0, 0.99999994) : 0.5;
}
#endif
bool brdfx_finite(vec3 f)
{
    return !(any(isnan(f)) || any(isinf(f)));
}
void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= brdfx_count)
        return;
    vec3 n = vec3(brdfx_n[3u * i], brdfx_n[3u * i + 1u], brdfx_n[3u * i + 2u]);
    vec3 t, b;
    vec3 V = brdfx_frame(n, t, b);
BRDFX_SUMS
#if BRDFX_IBL
    uint s1 = brdfx_hash(uint(brdfx_p[2u * i]), uint(brdfx_p[2u * i + 1u]));
    if (brdfx_scramble != 0u)
        s1 = brdfx_hash(s1, brdfx_scramble);
    uint s2 = brdfx_hash(s1, 1000u);
    float u0 = float(s1) / 4294967296.0;
    float done = 0.0;
    for (int j = 0; j < brdfx_pass; j++) {
        int k = brdfx_first + j;
        if (k >= brdfx_total)
            break;
        done += 1.0;
        float u = fract(u0 + float(k) / float(brdfx_total));
        float v = brdfx_radical_inverse(uint(k) ^ s2);
        float weight = 1.0;
#if BRDFX_IMPORTANCE
        int row, col;
        float in_row = brdfx_invert(0, brdfx_face, v, row);
        float in_col = brdfx_invert(brdfx_face + 1 + row * (6 * brdfx_face + 1),
                                    6 * brdfx_face, u, col);
        v = (float(row) + in_row) / float(brdfx_face);
        u = (float(col) + in_col) / float(6 * brdfx_face);
        weight = 1.0 / brdfx_pdf[row * 6 * brdfx_face + col];
#endif
        vec3 Le, L;
        float w = brdfx_cube_sample(u, v, t, b, n, Le, L);
#if BRDFX_TABLE
        vec3 env = brdfx_texel(u, v);
#else
        vec3 env = brdfx_env(Le);
#endif
        // shared by every file of the pass: the direction, its environment, its weight
        vec3 light = env * (w * weight);
BRDFX_EACH_SAMPLE
    }
#else
    vec3 Le = brdfx_light;
    vec3 L = vec3(dot(Le, t), dot(Le, b), dot(Le, n));
BRDFX_EACH_LIGHT
    float done = 1.0;
#endif
    // summed over the passes: each file's colour and samples not finite, then the
    // samples run (for the check that no loop was cut short)
BRDFX_STORE
    brdfx_out[BRDFX_STRIDE * i + BRDFX_STRIDE - 1u] += done;
}
"""

# pixels per batch, samples per dispatch: one dispatch of every pixel's 4065 samples
# would hold Mesa for a minute with no progress and no Ctrl-C; and llvmpipe ends any
# loop after 65535 iterations in all (the file's own loops included), so a pass runs
# few enough samples that a BRDF's loops may take 1000 steps a call
_BATCH = 32768
PASS = 64


def renamed(bf, k: int):
    """(uniform declarations, shader text, {parameter: uniform name}) of file number k
    of a pass, every name it declares prefixed `b<k>_` (tokens of the evaluator's
    tokenizer; built-in functions, gl_ names and what follows a `.` stay), so several
    files live in one shader; None where the text cannot be renamed safely (a struct,
    text the tokenizer refuses)."""
    from ..glsl import tokens
    from ..glsl.builtins import BUILTINS
    from ..glsl.errors import GLSLError
    try:
        toks = tokens.tokenize(bf.shader)
    except GLSLError:
        return None
    if any(t.kind == tokens.KEYWORD and t.text == "struct" for t in toks):
        return None

    def new(name):
        return f"b{k}{'u' if name.startswith('_') else '_'}{name}"
    out, last, prev = [], 0, None
    for t in toks:
        if t.kind == tokens.IDENT and not (prev is not None and prev.text == ".") \
                and t.text not in BUILTINS and not t.text.startswith("gl_"):
            out.append(bf.shader[last:t.pos] + new(t.text))
            last = t.pos + len(t.text)
        prev = t
    out.append(bf.shader[last:])
    names = {p.name: new(p.name) for p in bf.parameters}
    decls = bf.uniform_declarations()
    for p, name in names.items():
        decls = decls.replace(f" {p};\n", f" {name};\n")
    return decls, "".join(out), names


def source(bfs, ibl: bool, env: str, table: bool = False, importance: bool = False,
           face: int = 1, rename: bool = True):
    """(compute shader text, the line where the first file's snippet starts, each
    file's {parameter: uniform}) of one pass over the files (renamed, one shader), or
    of one file as BRDF Explorer inserts it (rename=False); env a built-in's name (its
    GLSL) unless table (the strip in a buffer)."""
    head = (f"#define BRDFX_IBL {int(ibl)}\n#define BRDFX_TABLE {int(table)}\n"
            f"#define BRDFX_IMPORTANCE {int(importance)}\n"
            f"#define BRDFX_STRIDE {4 * len(bfs) + 1}u\n")
    head = _HEAD.replace("uniform uint brdfx_count;", head + "uniform uint brdfx_count;")
    parts = []
    for k, bf in enumerate(bfs):
        got = renamed(bf, k) if rename else None
        if got is None:
            if len(bfs) > 1:
                return None
            got = (bf.uniform_declarations(), bf.shader, {p.name: p.name
                                                          for p in bf.parameters})
        parts.append(got)
    calls = [("b%d_BRDF" % k) if rename else "BRDF" for k in range(len(bfs))]
    args = "(L, V, vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0))"
    each = "".join(f"""        {{
            vec3 f = {c}{args};
            if (brdfx_finite(f)) {{
                vec3 value = light * max(f, vec3(0.0));
#if BRDFX_IMPORTANCE
                value = min(value, vec3(50.0));    // BRDF Explorer clamps each sample at 50
#endif
                sum{k} += value;
            }} else {{
                bad{k} += 1.0;
            }}
        }}
""" for k, c in enumerate(calls))
    light = "".join(f"""    {{
        vec3 f = {c}{args};
        if (brdfx_finite(f)) sum{k} = max(f, vec3(0.0)) * dot(Le, n); else bad{k} = 1.0;
    }}
""" for k, c in enumerate(calls))
    sums = "".join(f"    vec3 sum{k} = vec3(0.0);\n    float bad{k} = 0.0;\n"
                   for k in range(len(bfs)))
    store = "".join(f"    brdfx_out[BRDFX_STRIDE * i + {4 * k}u] += sum{k}.x;\n"
                    f"    brdfx_out[BRDFX_STRIDE * i + {4 * k + 1}u] += sum{k}.y;\n"
                    f"    brdfx_out[BRDFX_STRIDE * i + {4 * k + 2}u] += sum{k}.z;\n"
                    f"    brdfx_out[BRDFX_STRIDE * i + {4 * k + 3}u] += bad{k};\n"
                    for k in range(len(bfs)))
    step = ("        mid = (lo + hi) / 2;\n        if (hi - lo > 1) { if (brdfx_cdf[base + mid] "
            "<= x) lo = mid; else hi = mid; }\n")
    steps = (lambda n: step * max(1, math.ceil(math.log2(n))))   # noqa: E731
    tail = ("" if table else envs.GLSL[env]) + (
        _TAIL.replace("BRDFX_SEARCH_COLUMNS\n", steps(6 * face))
        .replace("BRDFX_SEARCH_ROWS\n", steps(face))
        .replace("BRDFX_EACH_SAMPLE\n", each).replace("BRDFX_EACH_LIGHT\n", light)
        .replace("BRDFX_SUMS\n", sums).replace("BRDFX_STORE\n", store))
    text = head + parts[0][0]
    first = text.count("\n") + 1
    text += parts[0][1]
    for decls, shader, _ in parts[1:]:
        text += decls + shader
    return text + tail, first, [names for _, _, names in parts]


def shade(bf, gbuf, scene, params=None, progress=None):
    """(count, 3) linear colours of the covered pixels, and how many samples were not
    finite."""
    return shade_many([bf], gbuf, scene, [params], progress)[0]


def shade_many(bfs, gbuf, scene, params=None, progress=None) -> list:
    """shade() of several files in one pass: every sample direction, its environment
    lookup and weight computed once and given to each file's BRDF (the files renamed
    into one shader); one file alone runs its text as BRDF Explorer inserts it. Where
    the files cannot share a shader (a name clash, a compile error), each runs alone,
    so its errors name its own lines."""
    from ..glsl.program import check_work
    params = list(params or [None] * len(bfs))
    for bf in bfs:
        check_work(bf)                  # Mesa cannot be stopped once it compiles
    ibl = scene.light == "ibl"
    environment = envs.Environment(scene.env) if ibl else None
    tables = environment.tables() if ibl and scene.sampling == "importance" else None
    table = ibl and (tables is not None or not environment.built_in)
    extra = []
    if table:
        extra.append(environment.strip())
    if tables is not None:
        extra += list(tables)
    face = environment.face if environment else 1
    got = source(bfs, ibl, scene.env, table, tables is not None, face,
                 rename=len(bfs) > 1)
    ctx = gl.context()
    prog = None
    if got is not None:
        text, first, names = got
        try:
            prog = gl.compute_shader(ctx, text, "the Lit Object shader", bfs[0], first)
        except BrdfxError:
            if len(bfs) == 1:
                raise
    if prog is None:                    # each alone: its own located errors
        return [r for bf, p in zip(bfs, params)
                for r in shade_many([bf], gbuf, scene, [p], progress)]
    uniforms = {}
    for bf, p, name in zip(bfs, params, names):
        uniforms.update({name[k]: v for k, v in gl.uniform_values(bf, p).items()})
    uniforms.update({"brdfx_total": int(scene.samples) if ibl else 1,
                     "brdfx_scramble": int(scene.scramble) & 0xFFFFFFFF,
                     "brdfx_light": tuple(float(x) for x in frame.incident_direction(
                         scene.theta_in, scene.phi_in)),
                     "brdfx_face": face, "brdfx_pass": PASS})
    count = gbuf.normal.shape[0]
    total = int(scene.samples) if ibl else 1
    stride = 4 * len(bfs) + 1
    out = np.zeros((count, stride), np.float32)
    for start in range(0, count, _BATCH):
        stop = min(count, start + _BATCH)
        out[start:stop] = run(ctx, prog, stop - start,
                              [gbuf.normal[start:stop],
                               gbuf.pixel[start:stop].view(np.float32)], extra,
                              uniforms, total, stride)
        if progress:
            progress(f"shading {stop} of {count} pixels")
    prog.release()
    if not (out[:, -1] == total).all():   # every sample ran (no loop was cut short)
        raise BrdfxError(f"the Lit Object pass ran {int(out[:, -1].min())} of {total} "
                         "samples on some pixel (Mesa stopped a loop)", bfs[0].path)
    return [(out[:, 4 * k:4 * k + 3].astype(np.float64) / total,
             int(out[:, 4 * k + 3].sum())) for k in range(len(bfs))]


def run(ctx, prog, count, inputs, tables, uniforms, total, stride) -> np.ndarray:
    """Every pass of PASS samples over count pixels, summed on the device: inputs at
    bindings 0 and 1, the sums (count x stride) at 2, the tables at 3, 4, 5."""
    ctx.__enter__()
    bufs = [ctx.buffer(np.ascontiguousarray(a, np.float32).tobytes()) for a in inputs]
    out = ctx.buffer(np.zeros(max(count, 1) * stride, np.float32).tobytes())
    extra = [ctx.buffer(np.ascontiguousarray(t, np.float32).tobytes()) for t in tables]
    try:
        for i, b in enumerate(bufs):
            b.bind_to_storage_buffer(i)
        out.bind_to_storage_buffer(2)
        for i, b in enumerate(extra):
            b.bind_to_storage_buffer(3 + i)
        gl.set_uniforms(prog, {**uniforms, "brdfx_count": count})
        for first in range(0, total, PASS):
            gl.set_uniforms(prog, {"brdfx_first": first})
            with gl.sigint.ends_process():
                prog.run((count + gl.LOCAL_SIZE - 1) // gl.LOCAL_SIZE)
            ctx.memory_barrier()
        res = np.frombuffer(out.read(), np.float32)[:count * stride].copy()
    finally:
        for b in bufs + extra + [out]:
            b.release()
    return res.reshape(count, stride)


def background(spec: str, size: int) -> np.ndarray:
    """What BRDF Explorer shows behind the object: the environment along
    (2 uv - 1, -1), a 90 degree field of view."""
    c = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    x, y = np.meshgrid(c, -c)
    return envs.Environment(spec).radiance(np.stack([x, y, -np.ones_like(x)], -1))
