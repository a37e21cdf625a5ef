"""GLSL 4.10 built-in functions: signatures, NumPy implementations and op classes.

Implementations take and return lane arrays (see types.py) and never raise: where GLSL
leaves a result undefined they give what GPUs give (documented per function below,
checked against Mesa llvmpipe where it is not a compile-time-folding artefact):
  pow(x, y) = exp2(y * log2(x)):  x < 0 -> NaN; pow(0, 0) -> NaN; pow(0, y < 0) -> +inf;
    pow(1, NaN) = pow(NaN, 0) = NaN (C and NumPy say 1); a constant exponent 1, 2 or 4
    or base 2 is rewritten first (compile.py), as GPU compilers do
  sqrt/inversesqrt/log/log2 of negatives -> NaN, of 0 -> 0 / +inf / -inf
  asin/acos(|x| > 1), acosh(x < 1), atanh(|x| >= 1) -> NaN (or +-inf at atanh(+-1))
  min/max/clamp ignore a NaN operand (IEEE maxNum, as llvmpipe and GPUs do)
  sign(NaN) = 0; step(NaN, x) = 0 (computed as x >= edge); normalize(0) -> NaN
  mod(x, 0) = NaN (x - y * floor(x / y)); smoothstep(e, e, x) = 0 (0/0 clamped)
  inverse of a singular matrix -> inf/NaN entries
modf and frexp have `out` parameters: their impl returns (result, out value).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .types import BOOL, FLOAT, INT, Type, gen_types


@dataclass
class Builtin:
    name: str
    params: tuple
    ret: Type
    impl: object                 # f(*in arrays) -> array, or (array, *out arrays)
    cost: dict = field(default_factory=dict)   # op class -> count per call
    outs: tuple = ()             # indices of `out` parameters (modf, frexp)

    @property
    def qualifiers(self):
        return ["out" if i in self.outs else "in" for i in range(len(self.params))]


def _c(x, v):
    """Constant v in the dtype of array x (keeps float32 code in float32)."""
    return x.dtype.type(v)


def _dot(a, b):
    if a.ndim == 1:
        return a * b
    acc = a[0] * b[0]
    for i in range(1, a.shape[0]):
        acc = acc + a[i] * b[i]
    return acc


def _pow(x, y):
    r = np.power(x, y)
    # GPUs compute exp2(y * log2(x)); C's pow, which NumPy follows, differs at
    # x < 0, x = 0 with y <= 0, and where y * log2(x) is NaN (pow(1, NaN),
    # pow(NaN, 0), pow(1, inf), pow(inf, 0)), which C defines as 1
    bad = (x < 0) | ((x == 0) & (y == 0))
    if not (np.isfinite(x).all() and np.isfinite(y).all()):
        bad |= (np.isnan(x) | np.isnan(y) | (np.isinf(y) & (x == 1))
                | (np.isinf(x) & (y == 0)))
    r = np.where(bad, np.nan, r)
    return np.where((x == 0) & (y < 0), np.inf, r).astype(r.dtype, copy=False)


def _sign(x):
    one = _c(x, 1)
    return np.where(x > 0, one, np.where(x < 0, -one, _c(x, 0)))


def _step(edge, x):
    dt = np.result_type(edge, x)
    return np.where(x >= edge, dt.type(1), dt.type(0))


def _clamp(x, lo, hi):
    if x.dtype.kind == "f":
        return np.fmin(np.fmax(x, lo), hi)
    return np.minimum(np.maximum(x, lo), hi)


def _smoothstep(e0, e1, x):
    t = _clamp((x - e0) / (e1 - e0), _c(x, 0), _c(x, 1))
    return t * t * (_c(x, 3) - _c(x, 2) * t)


def _mix(x, y, a):
    if a.dtype == np.bool_:
        return np.where(a, y, x)
    return x * (_c(x, 1) - a) + y * a


def _fma(a, b, c):
    if a.dtype == np.float32:  # one rounding, as a fused multiply-add has
        return (a.astype(np.float64) * b + c).astype(np.float32)
    return a * b + c


def _normalize(x):
    return x * (_c(x, 1) / np.sqrt(_dot(x, x)))


def _cross(a, b):
    return np.stack(np.broadcast_arrays(a[1] * b[2] - b[1] * a[2],
                                        a[2] * b[0] - b[2] * a[0],
                                        a[0] * b[1] - b[0] * a[1]))


def _refract(i, n, eta):
    d = _dot(n, i)
    k = _c(d, 1) - eta * eta * (_c(d, 1) - d * d)
    r = eta * i - (eta * d + np.sqrt(k)) * n
    return np.where(k < 0, _c(d, 0), r)


def _minor(m, col, row):
    return np.delete(np.delete(m, col, axis=0), row, axis=1)


def _determinant(m):
    """Laplace expansion down the first row, vectorised over lanes (m: (n, n, L))."""
    n = m.shape[0]
    if n == 1:
        return m[0, 0]
    if n == 2:
        return m[0, 0] * m[1, 1] - m[1, 0] * m[0, 1]
    acc = None
    for c in range(n):
        term = m[c, 0] * _determinant(_minor(m, c, 0))
        acc = term if acc is None else (acc - term if c % 2 else acc + term)
    return acc


def _inverse(m):
    """Adjugate over determinant: a singular matrix gives inf/NaN, no exception."""
    n = m.shape[0]
    det = _determinant(m)
    out = np.empty(np.broadcast_shapes(m.shape, (n, n, det.shape[-1])), dtype=m.dtype)
    for j in range(n):        # out[j][i] = (-1)^(i+j) det(A without row j, column i)
        for i in range(n):
            cof = _determinant(_minor(m, i, j)) if n > 1 else np.ones_like(det)
            out[j, i] = (cof if (i + j) % 2 == 0 else -cof) / det
    return out


def _any(v):
    return np.any(v, axis=0)


def _all(v):
    return np.all(v, axis=0)


BUILTINS: dict[str, list[Builtin]] = {}


def _add(name, params, ret, impl, cost, outs=()):
    BUILTINS.setdefault(name, []).append(Builtin(name, tuple(params), ret, impl, cost,
                                                 tuple(outs)))


def _modf(x):
    i = np.trunc(x)
    return x - i, i


def _frexp(x):
    m, e = np.frexp(x)
    return m, e.astype(np.int32)


def _ldexp(x, e):
    return np.ldexp(x, e).astype(x.dtype, copy=False)


def _float_bits_to_int(x):
    # the bits of the float32 value (float64 mode rounds to float32 first, as the
    # function is defined on 32-bit floats)
    return np.ascontiguousarray(x, dtype=np.float32).view(np.int32)


def _int_bits_to_float(i):
    return np.ascontiguousarray(i, dtype=np.int32).view(np.float32)


T, A, D, S, C, R = ("transcendental", "add_mul_fma", "div_rcp", "sqrt_rsqrt",
                    "compare_select", "rounding")   # op classes (opcount.py)
G = gen_types("float")
IG = gen_types("int")
F = Type("float")

UNARY = {   # float genType -> genType: implementation, cost per component
    "radians": (lambda x: x * _c(x, np.pi / 180), {A: 1}),
    "degrees": (lambda x: x * _c(x, 180 / np.pi), {A: 1}),
    "sin": (np.sin, {T: 1}), "cos": (np.cos, {T: 1}), "tan": (np.tan, {T: 2, D: 1}),
    "asin": (np.arcsin, {T: 1}), "acos": (np.arccos, {T: 1}),
    "atan": (np.arctan, {T: 1}), "sinh": (np.sinh, {T: 2, A: 2, D: 1}),
    "cosh": (np.cosh, {T: 2, A: 2, D: 1}), "tanh": (np.tanh, {T: 2, A: 2, D: 1}),
    "asinh": (np.arcsinh, {T: 2, S: 1, A: 2}), "acosh": (np.arccosh, {T: 2, S: 1, A: 2}),
    "atanh": (np.arctanh, {T: 1, D: 1, A: 3}),
    "exp": (np.exp, {T: 1, A: 1}), "log": (np.log, {T: 1, A: 1}),
    "exp2": (np.exp2, {T: 1}), "log2": (np.log2, {T: 1}),
    "sqrt": (np.sqrt, {S: 1}), "inversesqrt": (lambda x: _c(x, 1) / np.sqrt(x), {S: 1}),
    "floor": (np.floor, {R: 1}), "ceil": (np.ceil, {R: 1}), "trunc": (np.trunc, {R: 1}),
    "round": (np.rint, {R: 1}), "roundEven": (np.rint, {R: 1}),
    "fract": (lambda x: x - np.floor(x), {R: 1, A: 1}),
}


def _mod(x, y):
    return x - y * np.floor(x / y)


def per(g, cost):
    """A per-component cost times the components of g."""
    return {k: v * g.components for k, v in cost.items()}


def _define_unary():
    for name, (f, cost) in UNARY.items():
        for g in G:
            _add(name, [g], g, f, per(g, cost))


def _define_common():
    """Common functions of genType, with their scalar-operand forms."""
    for g in G:
        _add("atan", [g, g], g, np.arctan2, per(g, {T: 1, D: 1, C: 2}))
        _add("pow", [g, g], g, _pow, per(g, {T: 2, A: 1}))
        _add("abs", [g], g, np.abs, per(g, {C: 1}))
        _add("sign", [g], g, _sign, per(g, {C: 2}))
        _add("mod", [g, g], g, _mod, per(g, {D: 1, R: 1, A: 1}))
        _add("min", [g, g], g, np.fmin, per(g, {C: 1}))
        _add("max", [g, g], g, np.fmax, per(g, {C: 1}))
        _add("clamp", [g, g, g], g, _clamp, per(g, {C: 2}))
        _add("mix", [g, g, g], g, _mix, per(g, {A: 2}))
        _add("mix", [g, g, Type("bool", g.shape)], g, _mix, per(g, {C: 1}))
        _add("step", [g, g], g, _step, per(g, {C: 1}))
        _add("smoothstep", [g, g, g], g, _smoothstep, per(g, {A: 4, D: 1, C: 2}))
        _add("isnan", [g], Type("bool", g.shape), np.isnan, per(g, {C: 1}))
        _add("isinf", [g], Type("bool", g.shape), np.isinf, per(g, {C: 1}))
        _add("fma", [g, g, g], g, _fma, per(g, {A: 1}))
        if g.components > 1:
            _add("mod", [g, F], g, _mod, per(g, {D: 1, R: 1, A: 1}))
            _add("min", [g, F], g, np.fmin, per(g, {C: 1}))
            _add("max", [g, F], g, np.fmax, per(g, {C: 1}))
            _add("clamp", [g, F, F], g, _clamp, per(g, {C: 2}))
            _add("mix", [g, g, F], g, _mix, per(g, {A: 2}))
            _add("step", [F, g], g, _step, per(g, {C: 1}))
            _add("smoothstep", [F, F, g], g, _smoothstep, per(g, {A: 4, D: 1, C: 2}))


def _define_geometric():
    for g in G:
        n = g.components
        _add("length", [g], FLOAT, lambda x: np.sqrt(_dot(x, x)), {A: n, S: 1})
        _add("distance", [g, g], FLOAT, lambda a, b: np.sqrt(_dot(a - b, a - b)),
             {A: 2 * n, S: 1})
        _add("dot", [g, g], FLOAT, _dot, {A: n})
        _add("normalize", [g], g, _normalize, {A: 2 * n, S: 1})
        _add("faceforward", [g, g, g], g,
             lambda nn, i, nref: np.where(_dot(nref, i) < 0, nn, -nn), {A: 2 * n, C: n + 1})
        _add("reflect", [g, g], g, lambda i, nn: i - _c(i, 2) * _dot(nn, i) * nn,
             {A: 3 * n + 1})
        _add("refract", [g, g, FLOAT], g, _refract, {A: 4 * n + 5, S: 1, C: n + 1})
    _add("cross", [Type("float", (3,))] * 2, Type("float", (3,)), _cross, {A: 6})


def _define_bits_and_ints():
    for g, ig in zip(G, IG):
        _add("modf", [g, g], g, _modf, per(g, {R: 1, A: 1}), outs=(1,))
        _add("frexp", [g, ig], g, _frexp, per(g, {R: 2}), outs=(1,))
        _add("ldexp", [g, ig], g, _ldexp, per(g, {A: 1}))
        _add("floatBitsToInt", [g], ig, _float_bits_to_int, {})
        _add("intBitsToFloat", [ig], g, _int_bits_to_float, {})
    for ig in IG:
        _add("abs", [ig], ig, np.abs, per(ig, {C: 1}))
        _add("sign", [ig], ig, np.sign, per(ig, {C: 2}))
        for name, f in (("min", np.minimum), ("max", np.maximum)):
            _add(name, [ig, ig], ig, f, per(ig, {C: 1}))
            if ig.components > 1:
                _add(name, [ig, INT], ig, f, per(ig, {C: 1}))
        _add("clamp", [ig, ig, ig], ig, _clamp, per(ig, {C: 2}))
        if ig.components > 1:
            _add("clamp", [ig, INT, INT], ig, _clamp, per(ig, {C: 2}))


def _define_vector_relational():
    for n in (2, 3, 4):
        bv = Type("bool", (n,))
        for base in ("float", "int"):
            v = Type(base, (n,))
            for name, f in (("lessThan", np.less), ("lessThanEqual", np.less_equal),
                            ("greaterThan", np.greater),
                            ("greaterThanEqual", np.greater_equal),
                            ("equal", np.equal), ("notEqual", np.not_equal)):
                _add(name, [v, v], bv, f, {C: n})
        _add("equal", [bv, bv], bv, np.equal, {C: n})
        _add("notEqual", [bv, bv], bv, np.not_equal, {C: n})
        _add("any", [bv], BOOL, _any, {C: n - 1})
        _add("all", [bv], BOOL, _all, {C: n - 1})
        _add("not", [bv], bv, np.logical_not, {C: n})


def _define_matrix():
    for c in (2, 3, 4):
        for r in (2, 3, 4):
            m = Type("float", (c, r))
            _add("matrixCompMult", [m, m], m, np.multiply, {A: c * r})
            _add("outerProduct", [Type("float", (r,)), Type("float", (c,))], m,
                 lambda cv, rv: cv[None, :] * rv[:, None], {A: c * r})
            _add("transpose", [m], Type("float", (r, c)), lambda x: x.swapaxes(0, 1), {})
        m = Type("float", (c, c))
        _add("determinant", [m], FLOAT, _determinant, {A: {2: 3, 3: 14, 4: 40}[c]})
        _add("inverse", [m], m, _inverse,
             {A: {2: 4, 3: 30, 4: 100}[c], D: 1})


def _define():
    _define_unary()
    _define_common()
    _define_geometric()
    _define_bits_and_ints()
    _define_vector_relational()
    _define_matrix()


_define()
