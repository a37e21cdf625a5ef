"""The device header of the CUDA printer: GLSL's types and built-ins in `namespace glsl`.

Generated once from the same signatures the evaluator resolves against (builtins.py),
so every overload a resolved call can name exists. Types are aggregates (brace
initialisation, usable in `__constant__` initialisers); `glsl::make<T>(...)` applies
GLSL's constructor rules (splat, diagonal, matrix resize, component flattening).
Built-ins follow what GLSL lets a driver do under fast math: pow is
exp2(y * log2(x)), division and transcendentals are the approximate hardware forms
(NVRTC --use_fast_math maps sinf, expf, log2f, sqrtf, x / y to them).
"""
from __future__ import annotations

import functools
import itertools

from ..builtins import BUILTINS

XYZW = "xyzw"
ELEM = {"float": "float", "int": "int", "bool": "bool"}
PREFIX = {"float": "", "int": "i", "bool": "b"}

# functions applied component by component to vectors (GLSL 4.10 sections 8.1-8.3)
COMPONENTWISE = frozenset("""radians degrees sin cos tan asin acos atan sinh cosh tanh
asinh acosh atanh pow exp log exp2 log2 sqrt inversesqrt abs sign floor trunc round
roundEven ceil fract mod modf min max clamp mix step smoothstep isnan isinf
floatBitsToInt intBitsToFloat fma frexp ldexp""".split())

# scalar float built-ins: the CUDA expression of each (arguments x, y, z)
SCALAR_FLOAT = {
    "radians": "x * 0.0174532925f", "degrees": "x * 57.2957795f",
    "sin": "sinf(x)", "cos": "cosf(x)", "tan": "tanf(x)", "asin": "asinf(x)",
    "acos": "acosf(x)", "atan/1": "atanf(x)", "atan/2": "atan2f(x, y)",
    "sinh": "sinhf(x)", "cosh": "coshf(x)", "tanh": "tanhf(x)", "asinh": "asinhf(x)",
    "acosh": "acoshf(x)", "atanh": "atanhf(x)",
    "pow": "exp2f(y * __log2f(x))",          # GLSL's definition of pow
    "exp": "expf(x)", "log": "logf(x)", "exp2": "exp2f(x)", "log2": "__log2f(x)",
    "sqrt": "sqrtf(x)", "inversesqrt": "rsqrtf(x)", "abs": "fabsf(x)",
    "sign": "x > 0.0f ? 1.0f : (x < 0.0f ? -1.0f : 0.0f)",
    "floor": "floorf(x)", "ceil": "ceilf(x)", "trunc": "truncf(x)", "round": "rintf(x)",
    "roundEven": "rintf(x)", "fract": "x - floorf(x)", "mod": "x - y * floorf(x / y)",
    "min": "fminf(x, y)", "max": "fmaxf(x, y)", "clamp": "fminf(fmaxf(x, y), z)",
    "mix": "fmaf(z, y - x, x)", "mix/bool": "z ? y : x", "step": "y < x ? 0.0f : 1.0f",
    "smoothstep": "smoothstep_(x, y, z)", "isnan": "::isnan(x)", "isinf": "::isinf(x)",
    "fma": "fmaf(x, y, z)", "ldexp": "ldexpf(x, y)", "floatBitsToInt": "__float_as_int(x)",
    "intBitsToFloat": "__int_as_float(x)",
}
SCALAR_INT = {
    "abs": "x < 0 ? -x : x", "sign": "x > 0 ? 1 : (x < 0 ? -1 : 0)",
    "min": "x < y ? x : y", "max": "x > y ? x : y", "clamp": "x < y ? y : (x > z ? z : x)",
}

# int operators whose C++ meaning differs from the evaluator's for some operands
INT_HELPERS = {"/": "idiv_", "%": "imod_", "<<": "shl_", ">>": "shr_"}

PRELUDE = r"""// GLSL types and built-ins for CUDA device code, written by brdfexplorer_export
namespace glsl {
#define GD __device__ __forceinline__
template <class T, int N> struct arr {
    T v[N];
    GD T &operator[](int i) { return v[i]; }
    GD const T &operator[](int i) const { return v[i]; }
};
template <class T> struct traits;   // elem, n (components), cols, rows
template <> struct traits<float> { using elem = float; static constexpr int n = 1, cols = 0, rows = 0;
    GD static float get(float a, int) { return a; } };
template <> struct traits<int> { using elem = int; static constexpr int n = 1, cols = 0, rows = 0;
    GD static int get(int a, int) { return a; } };
template <> struct traits<bool> { using elem = bool; static constexpr int n = 1, cols = 0, rows = 0;
    GD static bool get(bool a, int) { return a; } };
template <class E, int K> struct vec_of;
// GLSL leaves int / 0 and % of negative operands undefined; these give what the
// evaluator (and Mesa) computes: x / 0 = 0, % on the unsigned bit patterns, x % 0 = -1
GD int idiv_(int a, int b) {
    return b == 0 ? 0 : (b == -1 ? int(0u - unsigned(a)) : a / b);
}
GD int imod_(int a, int b) {
    return b == 0 ? -1 : int(unsigned(a) % unsigned(b));
}
GD int shl_(int a, int b) { return int(unsigned(a) << (b & 31)); }
GD int shr_(int a, int b) { return a >> (b & 31); }
GD int &idiv_eq_(int &a, int b) { return a = idiv_(a, b); }
GD int &imod_eq_(int &a, int b) { return a = imod_(a, b); }
GD int &shl_eq_(int &a, int b) { return a = shl_(a, b); }
GD int &shr_eq_(int &a, int b) { return a = shr_(a, b); }
template <int... I> GD int lane_(int i) {
    constexpr int m[] = {I...}, last = sizeof...(I) - 1;
    return m[i < 0 ? 0 : i > last ? last : i];   // out of range: the nearest lane
}
GD float smoothstep_(float e0, float e1, float x) {
    float t = fminf(fmaxf((x - e0) / (e1 - e0), 0.0f), 1.0f);
    return t * t * (3.0f - 2.0f * t);
}
"""

POSTLUDE = r"""
// GLSL constructor rules: one scalar splats (vectors) or fills the diagonal
// (matrices); one matrix to a matrix resizes; otherwise components in order
template <class E, class T> GD void put_(E *buf, int &k, const T &a) {
    for (int i = 0; i < traits<T>::n; ++i) buf[k++] = E(traits<T>::get(a, i));
}
template <class R, class A> GD R one_(const A &a) {
    using E = typename traits<R>::elem;
    R r{};
    if constexpr (traits<A>::n == 1) {
        if constexpr (traits<R>::cols == 0) {
            for (int i = 0; i < traits<R>::n; ++i) r[i] = E(a);
        } else {
            for (int c = 0; c < traits<R>::cols; ++c)
                for (int i = 0; i < traits<R>::rows; ++i) r[c][i] = c == i ? E(a) : E(0);
        }
    } else if constexpr (traits<R>::cols != 0 && traits<A>::cols != 0) {
        for (int c = 0; c < traits<R>::cols; ++c)
            for (int i = 0; i < traits<R>::rows; ++i)
                r[c][i] = c < traits<A>::cols && i < traits<A>::rows ? a[c][i]
                                                                     : (c == i ? 1.0f : 0.0f);
    } else {
        for (int i = 0; i < traits<R>::n; ++i) traits<R>::set(r, i, E(traits<A>::get(a, i)));
    }
    return r;
}
template <class R, class... A> GD R make(const A &...a) {
    if constexpr (sizeof...(A) == 1) {
        return one_<R>(a...);
    } else {
        using E = typename traits<R>::elem;
        E buf[(traits<A>::n + ...)];
        int k = 0;
        (put_(buf, k, a), ...);
        R r{};
        for (int i = 0; i < traits<R>::n; ++i) traits<R>::set(r, i, buf[i]);
        return r;
    }
}
// swizzles: read a copy; write through a reference proxy
template <int... I, class V> GD auto swizzle(const V &v) {
    return typename vec_of<typename traits<V>::elem, sizeof...(I)>::type{v[I]...};
}
template <class V, int... I> struct swizzle_ref_ {
    using R = typename vec_of<typename traits<V>::elem, sizeof...(I)>::type;
    V &v;
    GD operator R() const { return R{v[I]...}; }
    GD R operator=(const R &r) { int k = 0; ((v[I] = r[k++]), ...); return r; }
    template <class B> GD R operator+=(const B &b) { return *this = R(*this) + b; }
    template <class B> GD R operator-=(const B &b) { return *this = R(*this) - b; }
    template <class B> GD R operator*=(const B &b) { return *this = R(*this) * b; }
    template <class B> GD R operator/=(const B &b) { return *this = R(*this) / b; }
    using E = typename traits<V>::elem;
    GD R operator++() { return *this = R(*this) + E(1); }
    GD R operator--() { return *this = R(*this) - E(1); }
    GD R operator++(int) { R old = *this; *this = old + E(1); return old; }
    GD R operator--(int) { R old = *this; *this = old - E(1); return old; }
};
template <class T, int N> GD bool operator==(const arr<T, N> &a, const arr<T, N> &b) {
    for (int i = 0; i < N; ++i)
        if (!(a[i] == b[i])) return false;
    return true;
}
template <class T, int N> GD bool operator!=(const arr<T, N> &a, const arr<T, N> &b) {
    return !(a == b);
}
template <int... I, class V> GD swizzle_ref_<V, I...> swizzle_ref(V &v) { return {v}; }
template <class T> GD T sq_(const T &a) { return a * a; }
"""


def vec(base, n):
    return f"{PREFIX[base]}vec{n}"


def mat(c, r):
    return f"mat{c}" if c == r else f"mat{c}x{r}"


def _vector_types():
    out = []
    for base, n in itertools.product(("float", "int", "bool"), (2, 3, 4)):
        v, e, m = vec(base, n), ELEM[base], XYZW[:n]
        out.append(
            f"struct {v} {{ {e} {', '.join(m)};\n"
            f"    GD {e} &operator[](int i) {{ return (&x)[i]; }}\n"
            f"    GD {e} operator[](int i) const {{ return (&x)[i]; }} }};\n"
            f"template <> struct vec_of<{e}, {n}> {{ using type = {v}; }};\n"
            f"template <> struct traits<{v}> {{ using elem = {e}; "
            f"static constexpr int n = {n}, cols = 0, rows = 0;\n"
            f"    GD static {e} get(const {v} &a, int i) {{ return a[i]; }}\n"
            f"    GD static void set({v} &a, int i, {e} s) {{ a[i] = s; }} }};\n")
    return "".join(out)


def _vector_ops():
    out = []
    for base, n in itertools.product(("float", "int", "bool"), (2, 3, 4)):
        v, e, m = vec(base, n), ELEM[base], XYZW[:n]
        cmp_all = " && ".join(f"a.{c} == b.{c}" for c in m)
        out.append(f"GD bool operator==(const {v} &a, const {v} &b) {{ return {cmp_all}; }}\n"
                   f"GD bool operator!=(const {v} &a, const {v} &b) {{ return !(a == b); }}\n")
        if base == "bool":
            continue
        ops = ["+", "-", "*", "/"] + (["%", "&", "|", "^", "<<", ">>"] if base == "int" else [])
        for op in ops:
            helper = INT_HELPERS.get(op) if base == "int" else None
            for lt, rt, lx, rx in ((v, v, "a.{}", "b.{}"), (v, e, "a.{}", "b"),
                                   (e, v, "a", "b.{}")):
                comps = ", ".join(f"{helper}({lx.format(c)}, {rx.format(c)})" if helper
                                  else f"{lx.format(c)} {op} {rx.format(c)}" for c in m)
                out.append(f"GD {v} operator{op}({lt} a, {rt} b) {{ return {v}{{{comps}}}; }}\n")
            out.append(f"GD {v} &operator{op}=({v} &a, {v} b) {{ return a = a {op} b; }}\n"
                       f"GD {v} &operator{op}=({v} &a, {e} b) {{ return a = a {op} b; }}\n")
        neg = ", ".join(f"-a.{c}" for c in m)
        out.append(f"GD {v} operator-({v} a) {{ return {v}{{{neg}}}; }}\n"
                   f"GD {v} operator+({v} a) {{ return a; }}\n"
                   f"GD {v} &operator++({v} &a) {{ return a += {e}(1); }}\n"
                   f"GD {v} &operator--({v} &a) {{ return a -= {e}(1); }}\n"
                   f"GD {v} operator++({v} &a, int) {{ {v} r = a; a += {e}(1); return r; }}\n"
                   f"GD {v} operator--({v} &a, int) {{ {v} r = a; a -= {e}(1); return r; }}\n")
        if base == "int":
            inv = ", ".join(f"~a.{c}" for c in m)
            out.append(f"GD {v} operator~({v} a) {{ return {v}{{{inv}}}; }}\n")
    return "".join(out)


def _matrix_types():
    out = []
    for c, r in itertools.product((2, 3, 4), (2, 3, 4)):
        m, col = mat(c, r), vec("float", r)
        out.append(
            f"struct {m} {{ {col} c[{c}];\n"
            f"    GD {col} &operator[](int i) {{ return c[i]; }}\n"
            f"    GD const {col} &operator[](int i) const {{ return c[i]; }} }};\n"
            f"template <> struct traits<{m}> {{ using elem = float; "
            f"static constexpr int n = {c * r}, cols = {c}, rows = {r};\n"
            f"    GD static float get(const {m} &a, int i) {{ return a.c[i / {r}][i % {r}]; }}\n"
            f"    GD static void set({m} &a, int i, float s) {{ a.c[i / {r}][i % {r}] = s; }} }};\n")
    return "".join(out)


def _matrix_ops():
    out = []
    for c, r in itertools.product((2, 3, 4), (2, 3, 4)):
        m = mat(c, r)
        each = lambda f: "{{" + ", ".join(f(i) for i in range(c)) + "}}"   # noqa: E731
        for op in "+-/":
            out.append(f"GD {m} operator{op}(const {m} &a, const {m} &b) "
                       f"{{ return {m}{each(lambda i: f'a.c[{i}] {op} b.c[{i}]')}; }}\n")
        for op in "+-*/":
            out.append(f"GD {m} operator{op}(const {m} &a, float b) "
                       f"{{ return {m}{each(lambda i: f'a.c[{i}] {op} b')}; }}\n"
                       f"GD {m} operator{op}(float a, const {m} &b) "
                       f"{{ return {m}{each(lambda i: f'a {op} b.c[{i}]')}; }}\n"
                       f"GD {m} &operator{op}=({m} &a, float b) {{ return a = a {op} b; }}\n")
        for op in "+-/":
            out.append(f"GD {m} &operator{op}=({m} &a, const {m} &b) {{ return a = a {op} b; }}\n")
        out.append(f"GD {m} operator-(const {m} &a) {{ return {m}{each(lambda i: f'-a.c[{i}]')}; }}\n"
                   f"GD {m} operator+(const {m} &a) {{ return a; }}\n"
                   f"GD bool operator==(const {m} &a, const {m} &b) {{ return "
                   + " && ".join(f"a.c[{i}] == b.c[{i}]" for i in range(c)) + "; }\n"
                   f"GD bool operator!=(const {m} &a, const {m} &b) {{ return !(a == b); }}\n")
        # matrix * vector (a column combination), vector * matrix (dots with columns)
        vr, vc = vec("float", r), vec("float", c)
        mv = " + ".join(f"a.c[{i}] * b.{XYZW[i]}" for i in range(c))
        vm = ", ".join(f"dot(a, b.c[{i}])" for i in range(c))
        out.append(f"GD {vr} operator*(const {m} &a, const {vc} &b) {{ return {mv}; }}\n"
                   f"GD {vc} operator*(const {vr} &a, const {m} &b) {{ return {vc}{{{vm}}}; }}\n")
        if c == r:
            out.append(f"GD {vc} &operator*=({vc} &a, const {m} &b) {{ return a = a * b; }}\n")
        for k in (2, 3, 4):   # (c x r) * (k x c) = (k x r)
            b, res = mat(k, c), mat(k, r)
            cols = ", ".join(f"a * b.c[{j}]" for j in range(k))
            out.append(f"GD {res} operator*(const {m} &a, const {b} &b) "
                       f"{{ return {res}{{{{{cols}}}}}; }}\n")
        if c == r:
            out.append(f"GD {m} &operator*=({m} &a, const {m} &b) {{ return a = a * b; }}\n")
    return "".join(out)


def _scalar_builtins():
    out = []
    for key, body in SCALAR_FLOAT.items():
        name, _, variant = key.partition("/")
        if variant == "1" or (not variant and name in ("atan",)):
            args = "float x"
        elif variant == "bool":
            args = "float x, float y, bool z"
        elif name in ("floatBitsToInt",):
            out.append(f"GD int {name}(float x) {{ return {body}; }}\n")
            continue
        elif name in ("intBitsToFloat",):
            out.append(f"GD float {name}(int x) {{ return {body}; }}\n")
            continue
        elif name in ("isnan", "isinf"):
            out.append(f"GD bool {name}(float x) {{ return {body}; }}\n")
            continue
        elif name == "ldexp":
            args = "float x, int y"
        else:
            arity = {"pow", "atan", "mod", "min", "max", "step"}
            three = {"clamp", "mix", "smoothstep", "fma"}
            args = ("float x, float y, float z" if name in three else
                    "float x, float y" if name in arity else "float x")
        out.append(f"GD float {name}(float x{args[7:]}) {{ return {body}; }}\n")
    for name, body in SCALAR_INT.items():
        n = {"abs": 1, "sign": 1, "min": 2, "max": 2, "clamp": 3}[name]
        args = ", ".join(f"int {a}" for a in "xyz"[:n])
        out.append(f"GD int {name}({args}) {{ return {body}; }}\n")
    out.append("GD float modf(float x, float &i) { i = truncf(x); return x - i; }\n"
               "GD float frexp(float x, int &e) { return frexpf(x, &e); }\n")
    return "".join(out)


def _ctype(t):
    if t.is_matrix:
        return mat(*t.shape)
    if t.is_vector:
        return vec(t.base, t.shape[0])
    return ELEM[t.base]


def _componentwise():
    """Vector overloads of the component-wise built-ins, from builtins.py's signatures."""
    out = []
    for name in sorted(COMPONENTWISE):
        for b in BUILTINS[name]:
            n = max((p.shape[0] for p in b.params if p.is_vector), default=0)
            if not n:
                continue
            params, calls = [], {c: [] for c in XYZW[:n]}
            for i, p in enumerate(b.params):
                ref = "&" if i in b.outs else ""
                params.append(f"{_ctype(p)} {ref}a{i}")
                for c in XYZW[:n]:
                    calls[c].append(f"a{i}.{c}" if p.is_vector else f"a{i}")
            comps = ", ".join(f"{name}({', '.join(calls[c])})" for c in XYZW[:n])
            out.append(f"GD {_ctype(b.ret)} {name}({', '.join(params)}) "
                       f"{{ return {_ctype(b.ret)}{{{comps}}}; }}\n")
    return "".join(out)


def _geometric():
    out = ["GD float dot(float a, float b) { return a * b; }\n",
           "GD float length(float a) { return fabsf(a); }\n",
           "GD float distance(float a, float b) { return fabsf(a - b); }\n",
           "GD float normalize(float a) { return a * rsqrtf(a * a); }\n",
           "GD float faceforward(float n, float i, float r) { return r * i < 0.0f ? n : -n; }\n",
           "GD float reflect(float i, float n) { return i - 2.0f * n * i * n; }\n",
           "GD float refract(float i, float n, float eta) { float d = n * i;\n"
           "    float k = 1.0f - eta * eta * (1.0f - d * d);\n"
           "    return k < 0.0f ? 0.0f : eta * i - (eta * d + sqrtf(k)) * n; }\n",
           "GD vec3 cross(vec3 a, vec3 b) { return vec3{a.y * b.z - b.y * a.z, "
           "a.z * b.x - b.z * a.x, a.x * b.y - b.x * a.y}; }\n"]
    for n in (2, 3, 4):
        v = vec("float", n)
        d = " + ".join(f"a.{c} * b.{c}" for c in XYZW[:n])
        out.append(
            f"GD float dot({v} a, {v} b) {{ return {d}; }}\n"
            f"GD float length({v} a) {{ return sqrtf(dot(a, a)); }}\n"
            f"GD float distance({v} a, {v} b) {{ return length(a - b); }}\n"
            f"GD {v} normalize({v} a) {{ return a * rsqrtf(dot(a, a)); }}\n"
            f"GD {v} faceforward({v} n, {v} i, {v} r) {{ return dot(r, i) < 0.0f ? n : -n; }}\n"
            f"GD {v} reflect({v} i, {v} n) {{ return i - 2.0f * dot(n, i) * n; }}\n"
            f"GD {v} refract({v} i, {v} n, float eta) {{ float d = dot(n, i);\n"
            f"    float k = 1.0f - eta * eta * (1.0f - d * d);\n"
            f"    return k < 0.0f ? {v}{{}} : eta * i - (eta * d + sqrtf(k)) * n; }}\n")
    return "".join(out)


def _relational():
    out = []
    ops = {"lessThan": "<", "lessThanEqual": "<=", "greaterThan": ">",
           "greaterThanEqual": ">=", "equal": "==", "notEqual": "!="}
    for n in (2, 3, 4):
        bv, m = vec("bool", n), XYZW[:n]
        for base in ("float", "int", "bool"):
            v = vec(base, n)
            for name, op in ops.items():
                if base == "bool" and name not in ("equal", "notEqual"):
                    continue
                comps = ", ".join(f"a.{c} {op} b.{c}" for c in m)
                out.append(f"GD {bv} {name}({v} a, {v} b) {{ return {bv}{{{comps}}}; }}\n")
        out.append(f"GD bool any({bv} a) {{ return {' || '.join('a.' + c for c in m)}; }}\n"
                   f"GD bool all({bv} a) {{ return {' && '.join('a.' + c for c in m)}; }}\n"
                   f"GD {bv} not_({bv} a) {{ return {bv}{{{', '.join('!a.' + c for c in m)}}}; }}\n")
    return "".join(out)


def _det(rows, cols, e):
    """C expression of the determinant of the submatrix (rows x cols) of e(col, row)."""
    if len(rows) == 1:
        return e(cols[0], rows[0])
    terms = []
    for k, c in enumerate(cols):
        minor = _det(rows[1:], cols[:k] + cols[k + 1:], e)
        terms.append(f"{'-' if k % 2 else '+'} {e(c, rows[0])} * ({minor})")
    return " ".join(terms).lstrip("+ ")


def _matrix_builtins():
    out = []
    for c, r in itertools.product((2, 3, 4), (2, 3, 4)):
        m, t = mat(c, r), mat(r, c)
        comp = ", ".join(f"vec{r}{{{', '.join(f'a.c[{i}].{x} * b.c[{i}].{x}' for x in XYZW[:r])}}}"
                         for i in range(c))
        out.append(f"GD {m} matrixCompMult(const {m} &a, const {m} &b) {{ return {m}{{{{{comp}}}}}; }}\n")
        outer = ", ".join(f"a * b.{XYZW[i]}" for i in range(c))
        out.append(f"GD {m} outerProduct(vec{r} a, vec{c} b) {{ return {m}{{{{{outer}}}}}; }}\n")
        tr = ", ".join(f"vec{c}{{{', '.join(f'a.c[{j}].{XYZW[i]}' for j in range(c))}}}"
                       for i in range(r))
        out.append(f"GD {t} transpose(const {m} &a) {{ return {t}{{{{{tr}}}}}; }}\n")
    for n in (2, 3, 4):
        m, idx = mat(n, n), list(range(n))
        e = lambda col, row: f"a.c[{col}].{XYZW[row]}"   # noqa: E731
        out.append(f"GD float determinant(const {m} &a) {{ return {_det(idx, idx, e)}; }}\n")
        # inverse = adjugate / determinant; adj[col j][row i] = cofactor(i, j)
        cols = []
        for j in idx:
            entries = []
            for i in idx:
                sign = "-" if (i + j) % 2 else ""
                rows_ = [x for x in idx if x != j]
                cs = [x for x in idx if x != i]
                minor = _det(rows_, cs, e) if n > 1 else "1.0f"
                entries.append(f"{sign}({minor}) * d")
            cols.append(f"vec{n}{{{', '.join(entries)}}}")
        out.append(f"GD {m} inverse(const {m} &a) {{ float d = 1.0f / determinant(a);\n"
                   f"    return {m}{{{{{', '.join(cols)}}}}}; }}\n")
    return "".join(out)


# plain C++17 in place of CUDA: device qualifiers defined away, the CUDA math
# intrinsics the header calls written with <cmath>'s float overloads
HOST_PRELUDE = r"""// host C++17 build: no CUDA header needed
#include <cmath>
#include <cstring>
#define __device__
#define __forceinline__ inline
#define __constant__
static inline float __int_as_float(int i) { float f; std::memcpy(&f, &i, 4); return f; }
static inline int __float_as_int(float f) { int i; std::memcpy(&i, &f, 4); return i; }
static inline float rsqrtf(float x) { return 1.0f / std::sqrt(x); }
#include <type_traits>
namespace glsl {
// a[i] with i maybe out of [0, N): the element, or (out of range) a scratch copy of
// the nearest one, so a read gets the evaluator's clamped value and a write is lost
template <int N, class A> decltype(auto) at_(A &&a, int i) {
    using R = decltype(a[0]);
    if constexpr (std::is_reference_v<R>) {
        if (unsigned(i) < unsigned(N)) return static_cast<R>(a[i]);
        static std::remove_const_t<std::remove_reference_t<R>> scratch;
        scratch = a[i < 0 ? 0 : N - 1];
        return static_cast<R>(scratch);
    } else {
        return a[i < 0 ? 0 : i >= N ? N - 1 : i];
    }
}
}  // namespace glsl
"""


@functools.cache
def header(host: bool = False) -> str:
    """The whole header (text prepended to every translated program): CUDA device
    code, or with host=True plain C++17 for a CPU compiler."""
    text = (PRELUDE + _vector_types() + _matrix_types() + _scalar_builtins()
            + _vector_ops() + _geometric() + _matrix_ops() + _componentwise()
            + _relational() + _matrix_builtins() + POSTLUDE + "}  // namespace glsl\n")
    if host:   # glibc's ::isnan is the double one, its __log2f an internal name
        text = HOST_PRELUDE + (text.replace("::isnan(", "std::isnan(")
                               .replace("::isinf(", "std::isinf(")
                               .replace("__log2f(", "log2f("))
    return text


# the names the header defines: a user identifier with one of them is renamed
HEADER_NAMES = frozenset(
    ["glsl", "arr", "traits", "vec_of", "make", "swizzle", "swizzle_ref", "not_",
     "smoothstep_", "sq_", "put_", "one_", "swizzle_ref_", "GD", "idiv_", "imod_",
     "shl_", "shr_", "idiv_eq_", "imod_eq_", "shl_eq_", "shr_eq_", "lane_", "at_", "std",
     "rsqrtf"]
    + [vec(b, n) for b in ELEM for n in (2, 3, 4)]
    + [mat(c, r) for c in (2, 3, 4) for r in (2, 3, 4)])
