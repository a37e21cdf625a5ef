"""The Lit Object's shading pass: one GL compute invocation per covered pixel runs all
of that pixel's samples through the file's BRDF (its snippet inserted as BRDF
Explorer inserts it: the parameters as uniforms, then the shader text).

Built-in environments, as GLSL functions of an eye-space direction d:
- furnace: 1 everywhere (the white furnace test: a pixel shows the lobe's
  directional albedo);
- spot: 20 inside a cone of half-angle 10 deg around (0.5, 0.7, 0.5), else 0.05;
- sky: a horizon-to-zenith blue gradient over the upper half (y up in eye space),
  a dim grey ground, and a sun of radius 3 deg.
"""
from __future__ import annotations

import numpy as np

from ..backends import gl

ENVS = ("furnace", "spot", "sky")

_ENV_GLSL = {
    "furnace": "vec3 brdfx_env(vec3 d) { return vec3(1.0); }\n",
    "spot": """vec3 brdfx_env(vec3 d) {
    return dot(normalize(d), normalize(vec3(0.5, 0.7, 0.5))) > 0.98480775 ? vec3(20.0)
                                                                           : vec3(0.05);
}
""",
    "sky": """vec3 brdfx_env(vec3 d) {
    d = normalize(d);
    vec3 sun = normalize(vec3(-0.3, 0.8, 0.5));
    if (dot(d, sun) > 0.99862953) return vec3(60.0, 56.0, 48.0);
    if (d.y < 0.0) return vec3(0.18, 0.17, 0.16);
    float t = sqrt(d.y);
    return mix(vec3(0.9, 0.95, 1.0), vec3(0.25, 0.45, 0.9), t);
}
""",
}

_HEAD = f"""#version 430
layout(local_size_x = {gl.LOCAL_SIZE}) in;
layout(std430, binding = 0) readonly buffer BrdfxN {{ float brdfx_n[]; }};
layout(std430, binding = 1) readonly buffer BrdfxP {{ int brdfx_p[]; }};
layout(std430, binding = 2) writeonly buffer BrdfxOut {{ float brdfx_out[]; }};
uniform uint brdfx_count;
uniform int brdfx_samples;
uniform int brdfx_total;
uniform uint brdfx_scramble;
uniform vec3 brdfx_light;
"""

_TAIL = """
uint brdfx_hash(uint x, uint y)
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
    return float(bitfieldReverse(b)) * 2.3283064365386963e-10;
}
vec3 brdfx_cube_point(float u, float v)
{
    // u runs over the six faces side by side (+X -X +Y -Y +Z -Z), v down each
    float fu = u * 6.0;
    int face = min(int(fu), 5);
    float s = fract(fu) * 2.0 - 1.0, t = v * 2.0 - 1.0;
    if (face == 0) return vec3(1.0, -t, -s);
    if (face == 1) return vec3(-1.0, -t, s);
    if (face == 2) return vec3(s, 1.0, t);
    if (face == 3) return vec3(s, -1.0, -t);
    if (face == 4) return vec3(s, -t, 1.0);
    return vec3(-s, -t, -1.0);
}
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
    vec3 up = abs(n.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 t = normalize(cross(up, n));
    vec3 b = cross(n, t);
    vec3 V = vec3(t.z, b.z, n.z);          // (0, 0, 1) in the tangent frame
    vec3 sum = vec3(0.0);
    float bad = 0.0;
#if BRDFX_IBL
    uint s1 = brdfx_hash(uint(brdfx_p[2u * i]), uint(brdfx_p[2u * i + 1u]));
    if (brdfx_scramble != 0u)
        s1 = brdfx_hash(s1, brdfx_scramble);
    uint s2 = brdfx_hash(s1, 1000u);
    float u0 = float(s1) / 4294967296.0;
    for (int k = 0; k < brdfx_samples; k++) {
        float u = fract(u0 + float(k) / float(brdfx_total));
        float v = brdfx_radical_inverse(uint(k) ^ s2);
        vec3 p = brdfx_cube_point(u, v);
        vec3 Le = normalize(p);
        vec3 L = vec3(dot(Le, t), dot(Le, b), dot(Le, n));
        vec3 f = BRDF(L, V, vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0));
        if (!brdfx_finite(f)) {
            bad += 1.0;
            continue;
        }
        float r2 = dot(p, p);
        sum += brdfx_env(Le) * max(f, vec3(0.0)) * max(L.z, 0.0) * (24.0 / (r2 * sqrt(r2)));
    }
    sum /= float(brdfx_samples);
#else
    vec3 Le = brdfx_light;
    vec3 L = vec3(dot(Le, t), dot(Le, b), dot(Le, n));
    vec3 f = BRDF(L, V, vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0));
    if (brdfx_finite(f))
        sum = max(f, vec3(0.0)) * dot(Le, n);
    else
        bad = 1.0;
#endif
    brdfx_out[4u * i] = sum.x;
    brdfx_out[4u * i + 1u] = sum.y;
    brdfx_out[4u * i + 2u] = sum.z;
    brdfx_out[4u * i + 3u] = bad;
}
"""

# pixels per dispatch: a dispatch of all 200k pixels x 4065 samples would hold
# Mesa for a minute with no progress and no Ctrl-C
_BATCH = 16384


def source(bf, ibl: bool, env: str) -> tuple[str, int]:
    """(compute shader text, the line where the file's snippet starts)."""
    head = _HEAD + f"#define BRDFX_IBL {int(ibl)}\n" + bf.uniform_declarations()
    tail = _ENV_GLSL[env] + _TAIL
    return head + bf.shader + tail, head.count("\n") + 1


def light_direction(theta_deg: float, phi_deg: float) -> np.ndarray:
    t, p = np.radians(theta_deg), np.radians(phi_deg)
    return np.array([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)])


def shade(bf, gbuf, scene, params=None, progress=None):
    """(count, 3) linear colours of the covered pixels, and how many samples were not
    finite."""
    from ..glsl.program import check_work
    check_work(bf)                      # Mesa cannot be stopped once it compiles
    ibl = scene.light == "ibl"
    text, first = source(bf, ibl, scene.env)
    ctx = gl.context()
    prog = gl.compute_shader(ctx, text, "the Lit Object shader", bf, first)
    uniforms = gl_program_uniforms(bf, params)
    uniforms.update({"brdfx_samples": int(scene.samples), "brdfx_total": int(scene.samples),
                     "brdfx_scramble": int(scene.scramble) & 0xFFFFFFFF,
                     "brdfx_light": tuple(float(x) for x in light_direction(
                         scene.theta_in, scene.phi_in))})
    count = gbuf.normal.shape[0]
    out = np.zeros((count, 4), np.float32)
    for start in range(0, count, _BATCH):
        stop = min(count, start + _BATCH)
        with gl.sigint.ends_process():
            out[start:stop] = gl.run(ctx, prog, stop - start,
                                     [gbuf.normal[start:stop],
                                      gbuf.pixel[start:stop].view(np.float32)],
                                     4, uniforms)
        if progress:
            progress(f"shading {stop} of {count} pixels")
    prog.release()
    return out[:, :3].astype(np.float64), int(out[:, 3].sum())


def gl_program_uniforms(bf, params=None) -> dict:
    """The file's uniforms: defaults, overridden by params (converted values)."""
    params = dict(params or {})
    out = {}
    for p in bf.parameters:
        v = params.pop(p.name, p.default)
        out[p.name] = (bool(v) if p.kind == "bool" else
                       tuple(float(x) for x in v) if p.kind == "color" else float(v))
    if params:
        from ..errors import BrdfxError
        raise BrdfxError(f"unknown parameter(s): {', '.join(sorted(params))}", bf.path)
    return out


def background(env: str, size: int) -> np.ndarray:
    """What BRDF Explorer shows behind the object: the environment along
    (2 uv - 1, -1), a 90 degree field of view (evaluated here for the built-ins)."""
    c = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    x, y = np.meshgrid(c, -c)
    d = np.stack([x, y, -np.ones_like(x)], -1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    if env == "furnace":
        return np.ones(d.shape)
    if env == "spot":
        axis = np.array([0.5, 0.7, 0.5]) / np.linalg.norm([0.5, 0.7, 0.5])
        inside = d @ axis > 0.98480775
        return np.where(inside[..., None], 20.0, 0.05) * np.ones(3)
    sun = np.array([-0.3, 0.8, 0.5]) / np.linalg.norm([-0.3, 0.8, 0.5])
    t = np.sqrt(np.clip(d[..., 1], 0.0, None))[..., None]
    sky = (1 - t) * np.array([0.9, 0.95, 1.0]) + t * np.array([0.25, 0.45, 0.9])
    sky = np.where(d[..., 1:2] < 0, np.array([0.18, 0.17, 0.16]), sky)
    return np.where((d @ sun > 0.99862953)[..., None], np.array([60.0, 56.0, 48.0]), sky)
