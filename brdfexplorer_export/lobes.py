"""The one registry of lobe methods: float64 reference, coefficients, GLSL, metadata.

Every part of the package (export, evaluation, plots, bench, select) iterates over
`METHODS`; a new approximation appears everywhere by being added here once.

A method's GLSL is a function `float lobe_<name>(float c, float n)` with c already
clamped to >= 0, plus shared helper blocks (coefficient tables, the closed-form
coefficient routine) that are emitted once per file even when several methods use
them. Coefficients reach the shader in one of three ways (`Delivery.mode`):

- "literal":     baked for one fixed n (the file then has no n slider);
- "table":       `const float[]` over integer n in the range, linearly interpolated
                 for the fractional n that BRDF Explorer's sliders produce;
- "closed-form": computed in the shader from the uniform n, float32-stable for n >= 1.

Two forms of the paper's functions (`Delivery.form`): "stable" (default; the cubic in
t = (1 - c)/(1 - q), the tail written without cancellation) and "paper" (the paper's
own monomial cubic a c^3 + b c^2 + c1 c and c / (a - b c), kept to show how they fail
in float32 at large n).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from . import lobemath
from .glslfmt import glsl_array, glsl_float

MODES = ("literal", "table", "closed-form")
FORMS = ("stable", "paper")


@dataclass(frozen=True)
class Delivery:
    mode: str = "table"
    n_range: tuple[float, float] = (1.0, 256.0)
    n: float | None = None          # the fixed n of literal mode
    form: str = "stable"

    def __post_init__(self):
        if self.mode not in MODES:
            raise ValueError(f"unknown coefficient mode {self.mode!r} "
                             f"(choose from {', '.join(MODES)})")
        if self.form not in FORMS:
            raise ValueError(f"unknown form {self.form!r} (choose from {', '.join(FORMS)})")
        lo, hi = self.n_range
        if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
            raise ValueError(f"bad n range {lo} .. {hi}")
        if lo < 1.0:
            raise ValueError(f"n range must start at 1 or above (the paper's domain), "
                             f"got {lo}")
        if self.mode == "table" and (lo != int(lo) or hi != int(hi) or hi <= lo):
            raise ValueError(f"a coefficient table needs integer n bounds LO < HI, "
                             f"got {lo} .. {hi}")
        if self.mode == "literal":
            if self.n is None or not math.isfinite(self.n) or self.n < 1.0:
                raise ValueError(f"literal coefficients need a fixed n >= 1, got {self.n}")


@dataclass(frozen=True)
class Glsl:
    blocks: tuple[tuple[str, str], ...]   # (key, text): helpers shared between methods
    function: str                         # defines float lobe_<name>(float c, float n)


@dataclass(frozen=True)
class Method:
    name: str
    title: str
    reference: Callable                   # float64 (c, n) -> what the GLSL computes
    glsl: Callable[["Method", Delivery], Glsl]
    has_coefficients: bool = False
    modes: tuple[str, ...] = MODES        # coefficient deliveries it supports
    forms: tuple[str, ...] = ("stable",)
    argument: str = "NdotH"               # default lobe argument: NdotH (Blinn) or RdotV
    n_min: float = 0.0                    # valid n: n_min < n (or <= for paper methods)
    n_max: float = math.inf
    exact: bool = False                   # computes cos^n itself (no approximation)
    baseline: bool = False                # is pow(c, n): the "exact" of comparisons
    sigma: bool = False                   # also has lobe_<name>_s(s, n), s = 1 - c
    paper: bool = False                   # proposed by the paper
    cost_class: str = ""                  # what the GLSL does, in words

    @property
    def function_name(self) -> str:
        return f"lobe_{self.name}"

    def call(self, n_expr: str) -> str:
        """The GLSL call in a BRDF body, where c and s = 1 - c are both defined."""
        if self.sigma:
            return f"{self.function_name}_s(s, {n_expr})"
        return f"{self.function_name}(c, {n_expr})"


# ---------------------------------------------------------------- coefficient sets

# Each set is a list of names and a float64 function of n returning their values.
def _paper_set(n):
    a, b, c1, _ = lobemath.cubic_coefficients(n)
    q, _ = lobemath.half_point(n)
    return a, b, c1, q


COEFFICIENT_SETS = {
    "t": (("k", "alpha", "beta", "gamma"), lobemath.cubic_t_coefficients),
    "paper": (("a", "b", "c1", "q"), _paper_set),
}


def _series_s() -> str:
    """GLSL for s = 1 - 0.5^(1/n) = -expm1(-x), x = ln2/n, as a Taylor series.

    10 terms: truncation below 1e-9 relative for every n >= 1 (x <= ln2), while
    1.0 - exp2(-1.0/n) in float32 would lose about log2(n) bits to cancellation.
    """
    inner = f"1.0 - x * {glsl_float(1 / 10)}"
    for j in range(9, 1, -1):
        inner = f"1.0 - x * {glsl_float(1 / j)} * ({inner})"
    return (f"    float m = max(n, 1.0);\n"
            f"    float x = {glsl_float(lobemath.LN2)} / m;\n"
            f"    float s = x * ({inner});\n")


_CLOSED_BODY = {
    "t": """    float q = 1.0 - s;
    float ns = m * s;
    float mu = 0.5 * ns / q;
    float hm = 0.5 * (q - ns) / q;
    float g1 = (s * s - (1.0 - mu) * s + hm) / (q * q);
    gamma = s * g1;
    beta = 2.0 * gamma + hm;
    alpha = 1.0 - mu + gamma;
    k = 1.0 / s;
""",
    "paper": """    q = 1.0 - s;
    float ns = m * s;
    float mu = 0.5 * ns / q;
    float hm = 0.5 * (q - ns) / q;
    float g1 = (s * s - (1.0 - mu) * s + hm) / (q * q);
    float beta = 2.0 * s * g1 + hm;
    float alpha = 1.0 - mu + s * g1;
    a = g1 / (s * s);
    b = (hm - g1 * (3.0 - 2.0 * s)) / (s * s);
    c1 = (alpha * s - 2.0 * beta + 3.0 * g1) / (s * s);
""",
}


def coefficient_block(set_name: str, d: Delivery) -> tuple[str, str]:
    """(function name, GLSL block) of `void NAME(float n, out float ...)`."""
    names, fn = COEFFICIENT_SETS[set_name]
    outs = ", ".join(f"out float {v}" for v in names)
    if d.mode == "literal":
        fname = f"brdfx_{set_name}_n{glsl_float(d.n).replace('.', 'p').replace('-', 'm')}"
        values = fn(float(d.n))
        body = f"    // baked for n = {glsl_float(d.n)}; the argument n is not used\n"
        body += "".join(f"    {v} = {glsl_float(x)};\n" for v, x in zip(names, values))
        return fname, f"void {fname}(float n, {outs})\n{{\n{body}}}\n"
    if d.mode == "closed-form":
        fname = f"brdfx_{set_name}_closed"
        body = "    // closed form from the uniform n (n < 1 is clamped to 1)\n"
        body += _series_s() + _CLOSED_BODY[set_name]
        return fname, f"void {fname}(float n, {outs})\n{{\n{body}}}\n"
    lo, hi = int(d.n_range[0]), int(d.n_range[1])
    fname = f"brdfx_{set_name}_table_{lo}_{hi}"
    grid = np.arange(lo, hi + 1, dtype=np.float64)
    values = fn(grid)
    size = hi - lo + 1
    text = "".join(glsl_array(f"{fname.upper()}_{v.upper()}", x)
                   for v, x in zip(names, values))
    body = (f"    // integer n = {lo} .. {hi}; linear interpolation between entries\n"
            f"    float x = clamp(n, {glsl_float(lo)}, {glsl_float(hi)}) - {glsl_float(lo)};\n"
            f"    int i = min(int(x), {size - 2});\n"
            f"    float w = x - float(i);\n")
    body += "".join(f"    {v} = mix({fname.upper()}_{v.upper()}[i], "
                    f"{fname.upper()}_{v.upper()}[i + 1], w);\n" for v in names)
    return fname, text + f"void {fname}(float n, {outs})\n{{\n{body}}}\n"


def _with_coefficients(method: Method, d: Delivery, set_name: str, body: str) -> Glsl:
    fname, block = coefficient_block(set_name, d)
    names, _ = COEFFICIENT_SETS[set_name]
    decl = f"    float {', '.join(names)};\n    {fname}(n, {', '.join(names)});\n"
    func = (f"float {method.function_name}(float c, float n)\n{{\n{decl}{body}}}\n")
    return Glsl(((fname, block),), func)


# ---------------------------------------------------------------- GLSL per method

_CUBIC_T = "1.0 - t * (alpha - t * (beta - t * gamma))"
# The tail written in t: c / (a - b c) = 0.5 c / (c + p (t - 1)), p = n s, so that its
# denominator (2q at the joint) is no difference of ~2n terms. p is taken from the
# cubic's own slope condition, p = 2 q (alpha - 2 beta + 3 gamma), so the joint stays
# C1 even for interpolated (fractional-n) coefficients.
_TAIL_T = ("    float p = 2.0 * (1.0 - 1.0 / k) * (alpha - 2.0 * beta + 3.0 * gamma);\n"
           "    return 0.5 * c / (c + p * (t - 1.0));\n")
_CUBIC_PAPER = "((a * c + b) * c + c1) * c"
_TAIL_PAPER = "c / (2.0 * n * q - (2.0 * n - 2.0) * c)"


def _glsl_cubic(m: Method, d: Delivery) -> Glsl:
    if d.form == "paper":
        return _with_coefficients(m, d, "paper", f"    return {_CUBIC_PAPER};\n")
    return _with_coefficients(m, d, "t", f"    float t = (1.0 - c) * k;\n"
                                         f"    return {_CUBIC_T};\n")


def _glsl_rational(m: Method, d: Delivery) -> Glsl:
    if d.form == "paper":
        return _with_coefficients(m, d, "paper", f"    return {_TAIL_PAPER};\n")
    return _with_coefficients(m, d, "t", "    float t = (1.0 - c) * k;\n" + _TAIL_T)


def _glsl_combined(m: Method, d: Delivery) -> Glsl:
    if d.form == "paper":
        return _with_coefficients(m, d, "paper",
                                  f"    if (c >= q)\n        return {_CUBIC_PAPER};\n"
                                  f"    return {_TAIL_PAPER};\n")
    return _with_coefficients(m, d, "t", "    float t = (1.0 - c) * k;\n"
                                         f"    if (t <= 1.0)\n        return {_CUBIC_T};\n"
                              + _TAIL_T)


def _poly(coeffs, var: str) -> str:
    """Horner form of sum(coeffs[k] var^k) with float32-exact literals."""
    text = glsl_float(coeffs[-1])
    for a in reversed(coeffs[:-1]):
        text = f"{glsl_float(a)} + {var} * ({text})"
    return text


def _octave_block(d: Delivery) -> tuple[str, str]:
    """The octave-power coefficients: computed from n in the shader, or baked for one n."""
    names = ("p1", "p2", "p3", "p4", "p5")
    outs = ", ".join(f"out float {v}" for v in names) + ", out float ucap, out int sq"
    if d.mode == "literal":
        fname = f"brdfx_octave_n{glsl_float(d.n).replace('.', 'p')}"
        sq, p = lobemath.octave_coefficients(float(d.n))
        body = f"    // baked for n = {glsl_float(d.n)}; the argument n is not used\n"
        body += "".join(f"    {v} = {glsl_float(x)};\n" for v, x in zip(names, p))
        body += (f"    ucap = {glsl_float(lobemath.octave_clamp(float(d.n)))};\n"
                 f"    sq = {int(sq)};\n")
        return fname, f"void {fname}(float n, {outs})\n{{\n{body}}}\n"
    from .octave_table import OCTAVE_COEFFICIENTS
    regions = lobemath.OCTAVE_REGIONS
    # every region's coefficients padded to 5 polynomials of one degree in x
    degree = max(r[4] for r in regions)
    padded = [[list(row) + [0.0] * (degree + 1 - len(row)) for row in rows]
              + [[0.0] * (degree + 1)] * (5 - len(rows)) for rows in OCTAVE_COEFFICIENTS]
    fname = "brdfx_octave_closed"
    pick = ("float brdfx_octave_pick(bvec4 r, float a, float b, float c, float d, float e)\n"
            "{\n    // the value of the first region whose flag is set, else the last one\n"
            "    return r.x ? a : (r.y ? b : (r.z ? c : (r.w ? d : e)));\n}\n")
    flags = ", ".join(f"m < {glsl_float(r[1])}" for r in regions[:-1])
    starts = [glsl_float(r[0]) for r in regions[:-1]]
    scales = [glsl_float(1 / (r[1] - r[0])) for r in regions[:-1]]
    body = ("    // Each coefficient of P is a polynomial in the region variable x, fitted by\n"
            "    // tools/fit_octave_lobe.py, so any fractional n gets its own. Regions are\n"
            "    // picked by selects, not branches: with n varying per pixel a SIMD machine\n"
            "    // would run every branch anyway.\n"
            "    float m = max(n, 1.0);\n"
            f"    bvec4 r = bvec4({flags});\n"
            f"    float x = r.w ? (m - brdfx_octave_pick(r, {', '.join(starts)}, 0.0))\n"
            f"                  * brdfx_octave_pick(r, {', '.join(scales)}, 0.0)\n"
            f"              : {glsl_float(regions[-1][0])} / m;\n")
    for i, name in enumerate(names):
        used = [k for k in range(5) if any(padded[k][i])]
        if used == [0, 1]:  # only the lowest octave's quintic has p4, p5: a shorter select
            terms = [f"(r.x ? {glsl_float(padded[0][i][j])} : "
                     f"(r.y ? {glsl_float(padded[1][i][j])} : 0.0))" for j in range(degree + 1)]
        else:
            terms = [f"brdfx_octave_pick(r, {', '.join(glsl_float(padded[k][i][j]) for k in range(5))})"
                     for j in range(degree + 1)]
        expr = terms[-1]
        for t in reversed(terms[:-1]):
            expr = f"{t}\n         + x * ({expr})"
        body += f"    {name} = {expr};\n"
    body += ("    // past P's first zero or turning point (validated by the fitting tool) u\n"
             "    // stops growing, so the lobe stays non-increasing\n"
             "    ucap = r.w ? m : min(0.84 * m, 22.5);\n"
             "    sq = r.y ? 0 : (r.z ? 1 : (r.w ? 2 : 3));\n")
    return fname, pick + f"void {fname}(float n, {outs})\n{{\n{body}}}\n"


def _glsl_octave(m: Method, d: Delivery) -> Glsl:
    fname, block = _octave_block(d)
    # the lobe is a function of s = 1 - c, which a BRDF can compute without
    # cancellation (|N - H|^2 / 2): at n = 1e4 float32 1 - dot(N, H) alone errs by 6e-4
    func = (f"float {m.function_name}_s(float s, float n)\n{{\n"
            "    float p1, p2, p3, p4, p5, ucap;\n    int sq;\n"
            f"    {fname}(n, p1, p2, p3, p4, p5, ucap, sq);\n"
            "    float u = min(max(n, 1.0) * s, ucap);\n"
            "    float p = max(1.0 + u * (p1 + u * (p2 + u * (p3 + u * (p4 + u * p5)))), 0.0);\n"
            "    // the power 2^sq by squaring, selected without branching\n"
            "    float pp = p * p;\n    float pppp = pp * pp;\n"
            "    return sq == 0 ? p : (sq == 1 ? pp : (sq == 2 ? pppp : pppp * pppp));\n}\n"
            f"float {m.function_name}(float c, float n)\n{{\n"
            f"    return {m.function_name}_s(1.0 - c, n);\n}}\n")
    return Glsl(((fname, block),), func)


def _simple(expr: str) -> Callable[[Method, Delivery], Glsl]:
    def emit(m: Method, d: Delivery) -> Glsl:
        return Glsl((), f"float {m.function_name}(float c, float n)\n{{\n"
                        f"    return {expr};\n}}\n")
    return emit


_LOG2E = glsl_float(1.0 / math.log(2.0))

METHODS: tuple[Method, ...] = (
    Method("blinn_phong", "Blinn-Phong, exact: pow(N.H, n)", lobemath.exact,
           _simple("pow(c, n)"), exact=True, baseline=True, cost_class="one pow"),
    Method("phong", "Phong, exact: pow(R.V, n)", lobemath.exact,
           _simple("pow(c, n)"), argument="RdotV", exact=True, baseline=True,
           cost_class="one pow"),
    Method("exp2_log2", "exp2(n * log2(c))", lobemath.exact,
           _simple("exp2(n * log2(c))"), exact=True, cost_class="log2 + exp2"),
    Method("paper_cubic", "the paper's cubic f (epicenter only)", lobemath.cubic_t,
           _glsl_cubic, has_coefficients=True, forms=FORMS, n_min=1.0, paper=True,
           cost_class="3 fma + coefficients"),
    Method("paper_rational", "the paper's rational tail g = c / (a - b c)",
           lobemath.rational_tail, _glsl_rational, has_coefficients=True, forms=FORMS,
           n_min=1.0, paper=True, cost_class="one division + coefficients"),
    Method("paper_combined", "the paper's combined gg: f where cos^n >= 0.5, else g",
           lobemath.combined, _glsl_combined, has_coefficients=True, forms=FORMS,
           n_min=1.0, paper=True, cost_class="select of cubic and division"),
    Method("schlick", "Schlick: c / (n - n c + c)", lobemath.schlick,
           _simple("c / (n - n * c + c)"), cost_class="one division"),
    Method("spherical_gaussian", "spherical Gaussian: exp(n (c - 1)) as exp2",
           lobemath.spherical_gaussian,
           _simple(f"exp2(n * {_LOG2E} * (c - 1.0))"), cost_class="one exp2"),
    Method("octave_power", "octave power: max(P(n (1 - c)), 0)^(2^j), P fitted per octave",
           lobemath.octave_power, _glsl_octave, has_coefficients=True,
           modes=("literal", "closed-form"), n_min=1.0, sigma=True,
           cost_class="5 fma + up to 3 squarings, no division"),
)

BY_NAME = {m.name: m for m in METHODS}


def default_mode(method: Method) -> str:
    """The coefficient delivery a method's files use unless told: the paper's table."""
    return "table" if "table" in method.modes else method.modes[-1]


def get(name: str) -> Method:
    try:
        return BY_NAME[name]
    except KeyError:
        raise KeyError(f"unknown method {name!r} (known: {', '.join(BY_NAME)})") from None


def reference_exact(c, n):
    """The target every method is judged against: max(c, 0)^n in float64."""
    return lobemath.exact(c, n)
