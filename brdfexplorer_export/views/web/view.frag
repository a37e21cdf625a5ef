// The views, after the file's printed code (glsl/emit/glsles.py). BRDF Explorer's frame:
// N = (0, 0, 1), X = (1, 0, 0), Y = (0, 1, 0) except on the lit sphere (geometry.py).
uniform int brdfx_mode;            // 0: V per pixel from brdfx_dirs; 1: the lit sphere;
                                   // 2: V in row y of brdfx_dirs, L in row y + rows;
                                   // 3, 4: the lit object (brdfx_dirs: its normals, .w = 1
                                   // where covered) under the environment / brdfx_L
uniform int brdfx_rows;            // mode 2: the rows of V (1: theta_H/D; the slice's)
uniform highp sampler2D brdfx_dirs; // RGBA32F, V in .xyz (polar samples, lobe grid)
uniform vec3 brdfx_L;              // the incident direction / the sphere's light
uniform float brdfx_size;          // sphere: pixels per side
uniform float brdfx_margin;        // sphere: it fills 1/margin of the image side
uniform float brdfx_background;
uniform bool brdfx_ndotl;
uniform float brdfx_exposure;
uniform float brdfx_gamma;
uniform int brdfx_env;             // the lit object's: 0 furnace, 1 spot, 2 sky, 3 strip
uniform highp sampler2D brdfx_strip; // 3: a loaded environment's cube strip (6F x F)
uniform int brdfx_first;           // the lit object's passes first .. first + passes - 1
uniform int brdfx_passes;          // (BRDF Explorer's pass p: samples p + 271 j, j < 15)
out vec4 brdfx_color;              // rgb; a = 1 where a loop was cut, + 2 x the first
                                   // undefined site (glsles: brdfx_site)

BRDFX_SCENE_GLSL
vec3 brdfx_environment(vec3 d, float u, float v) {
    if (brdfx_env == 0) return brdfx_env_furnace(d);
    if (brdfx_env == 1) return brdfx_env_spot(d);
    if (brdfx_env == 2) return brdfx_env_sky(d);
    ivec2 size = textureSize(brdfx_strip, 0);
    ivec2 at = ivec2(min(int(u * float(size.x)), size.x - 1),
                     min(int(v * float(size.y)), size.y - 1));
    return texelFetch(brdfx_strip, at, 0).rgb;
}

// scene/shader.py's pass, one pixel: every sample of BRDF Explorer's passes first ..
// first + passes - 1 (not averaged: the page sums the passes)
vec4 brdfx_object() {
    ivec2 at = ivec2(gl_FragCoord.xy);
    vec4 g = texelFetch(brdfx_dirs, at, 0);
    if (g.w < 0.5) {             // the background: the environment along (x, y, -1)
        vec2 p = gl_FragCoord.xy / brdfx_size * 2.0 - 1.0;
        vec3 d = normalize(vec3(p, -1.0));
        vec3 e = brdfx_mode == 4 ? vec3(0.1) : brdfx_environment(d, 0.0, 0.0);
        return vec4(e * float(brdfx_mode == 4 ? 1 : 15 * brdfx_passes), 0.0);
    }
    vec3 n = g.xyz, t, b;
    vec3 V = brdfx_frame(n, t, b);
    vec3 N = vec3(0.0, 0.0, 1.0), X = vec3(1.0, 0.0, 0.0), Y = vec3(0.0, 1.0, 0.0);
    if (brdfx_mode == 4) {
        vec3 L = vec3(dot(brdfx_L, t), dot(brdfx_L, b), dot(brdfx_L, n));
        vec3 f = BRDFX_ENTRY(L, V, N, X, Y);
        bool bad = any(isnan(f)) || any(isinf(f));
        return vec4(bad ? vec3(0.0) : max(f, vec3(0.0)) * dot(brdfx_L, n), 0.0);
    }
    uint s1 = brdfx_hash(uint(at.x), uint(at.y));
    uint s2 = brdfx_hash(s1, 1000u);
    float u0 = float(s1) / 4294967296.0;
    vec3 sum = vec3(0.0);
    for (int q = 0; q < 271; q++) {
        if (q >= brdfx_passes) break;
        for (int j = 0; j < 15; j++) {
            int k = brdfx_first + q + 271 * j;
            float u = fract(u0 + float(k) / 4065.0);
            float v = brdfx_radical_inverse(uint(k) ^ s2);
            vec3 Le, L;
            float w = brdfx_cube_sample(u, v, t, b, n, Le, L);
            vec3 light = brdfx_environment(Le, u, v) * w;
            vec3 f = BRDFX_ENTRY(L, V, N, X, Y);
            if (!(any(isnan(f)) || any(isinf(f)))) sum += light * max(f, vec3(0.0));
        }
    }
    return vec4(sum, 0.0);
}

void main() {
    BRDFX_INIT();
    if (brdfx_mode >= 3) {
        vec4 c = brdfx_object();
        brdfx_color = vec4(c.rgb, BRDFX_FLAGS);
        return;
    }
    if (brdfx_mode == 0 || brdfx_mode == 2) {
        ivec2 at = ivec2(gl_FragCoord.xy);
        vec3 V = texelFetch(brdfx_dirs, at, 0).xyz;
        vec3 L = brdfx_mode == 2 ? texelFetch(brdfx_dirs, at + ivec2(0, brdfx_rows), 0).xyz
                                 : brdfx_L;
        vec3 c = BRDFX_ENTRY(L, V, vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0),
                             vec3(0.0, 1.0, 0.0));
        brdfx_color = vec4(c, BRDFX_FLAGS);
        return;
    }
    // row 0 of the image is the top (world y = +margin), as geometry.sphere_geometry
    vec2 p = (gl_FragCoord.xy / brdfx_size * 2.0 - 1.0) * brdfx_margin;
    float r2 = dot(p, p);
    if (r2 >= 1.0) {
        brdfx_color = vec4(vec3(brdfx_background), 0.0);
        return;
    }
    vec3 n = vec3(p, sqrt(max(1.0 - r2, 0.0)));
    vec3 t = normalize(cross(vec3(0.0, 1.0, 0.0), n));
    vec3 b = cross(n, t);
    vec3 c = BRDFX_ENTRY(brdfx_L, vec3(0.0, 0.0, 1.0), n, t, b);
    bool bad = any(isnan(c)) || any(isinf(c));   // drawn black, as geometry.py does
    c = bad ? vec3(0.0) : max(c, vec3(0.0));
    if (brdfx_ndotl) {
        c *= dot(n, brdfx_L);
    }
    vec3 s = c * exp2(brdfx_exposure);
    vec3 shown = pow(max(s, vec3(1e-30)), vec3(1.0 / brdfx_gamma));
    shown = mix(vec3(0.0), shown, greaterThan(s, vec3(0.0)));
    brdfx_color = vec4(clamp(shown, 0.0, 1.0), BRDFX_FLAGS);
}
