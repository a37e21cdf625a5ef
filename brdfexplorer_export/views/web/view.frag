// The views, after the file's printed code (glsl/emit/glsles.py). BRDF Explorer's frame:
// N = (0, 0, 1), X = (1, 0, 0), Y = (0, 1, 0) except on the lit sphere (geometry.py).
uniform int brdfx_mode;            // 0: V per pixel from brdfx_dirs; 1: the lit sphere;
                                   // 2: V in row y of brdfx_dirs, L in row y + rows
uniform int brdfx_rows;            // mode 2: the rows of V (1: theta_H/D; the slice's)
uniform highp sampler2D brdfx_dirs; // RGBA32F, V in .xyz (polar samples, lobe grid)
uniform vec3 brdfx_L;              // the incident direction / the sphere's light
uniform float brdfx_size;          // sphere: pixels per side
uniform float brdfx_margin;        // sphere: it fills 1/margin of the image side
uniform float brdfx_background;
uniform bool brdfx_ndotl;
uniform float brdfx_exposure;
uniform float brdfx_gamma;
out vec4 brdfx_color;              // rgb, and a = 1 where a loop was cut

void main() {
    BRDFX_INIT();
    if (brdfx_mode == 0 || brdfx_mode == 2) {
        ivec2 at = ivec2(gl_FragCoord.xy);
        vec3 V = texelFetch(brdfx_dirs, at, 0).xyz;
        vec3 L = brdfx_mode == 2 ? texelFetch(brdfx_dirs, at + ivec2(0, brdfx_rows), 0).xyz
                                 : brdfx_L;
        vec3 c = BRDFX_ENTRY(L, V, vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0),
                             vec3(0.0, 1.0, 0.0));
        brdfx_color = vec4(c, BRDFX_LOOPED ? 1.0 : 0.0);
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
    brdfx_color = vec4(clamp(shown, 0.0, 1.0), BRDFX_LOOPED ? 1.0 : 0.0);
}
