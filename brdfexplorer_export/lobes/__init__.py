"""The one registry of lobe methods: float64 reference, coefficients, GLSL, metadata.

Every part of the package (export, evaluation, plots, bench, select) iterates over
`METHODS`; a new approximation appears everywhere by being added here once. The
engines' forms (`engines.py`) are entries like the paper's; the fitted family members
(`fitted.py`, named fit_<family>_d<d>[_k<k>]) are built by `get(name)` on demand and
tried by select/fit through `FITTED_CANDIDATES`.

A method's GLSL is a function `float lobe_<name>(float c, float n)` with c already
clamped to >= 0 (a method with `sigma` also defines `lobe_<name>_s(float s, float n)`,
s = 1 - c, which a BRDF computes without cancellation), plus shared helper blocks
(coefficient tables, the closed-form coefficient routine) that are emitted once per
file even when several methods use them. Coefficients reach the shader in one of
three ways (`Delivery.mode`; `Method.modes` says which a method offers):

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

import functools
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from . import closed_forms, engines, fitted
from .literals import glsl_array, glsl_float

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

    @property
    def source(self) -> str:
        """The lobe alone as GLSL: its helper blocks, then its function (a file that
        holds several lobes shares the blocks instead: brdf/export.py)."""
        return "".join(text for _, text in self.blocks) + self.function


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
    a, b, c1, _ = closed_forms.cubic_coefficients(n)
    q, _ = closed_forms.half_point(n)
    # a and c1 are exactly 0 at n = 1, 2; what float64 leaves there (1e-15 of the largest
    # coefficient) is rounding noise that differs between libm builds, so the written
    # tables would depend on the machine: it is snapped to 0.
    scale = np.maximum.reduce([np.abs(a), np.abs(b), np.abs(c1)])
    a, b, c1 = (np.where(np.abs(x) <= 1e-12 * scale, 0.0, x) for x in (a, b, c1))
    return a, b, c1, q


COEFFICIENT_SETS = {
    "t": (("k", "alpha", "beta", "gamma"), closed_forms.cubic_t_coefficients),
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
            f"    float x = {glsl_float(closed_forms.LN2)} / m;\n"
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


def _binomial_glsl(a, t: str, indent: str = "    ") -> str:
    """GLSL for b = (1 - t)^a by its binomial series to t^5, nested like
    closed_forms.binomial_power: b = 1 - a t (1 - (a-1)/2 t (1 - ...)). With a number
    for a (literal mode) the factors (a - k + 1)/k are baked."""
    lines = []
    for k in range(closed_forms.BINOMIAL_TERMS, 0, -1):
        if isinstance(a, str):
            factor = f"({a} - {glsl_float(k - 1)}) * {glsl_float(1 / k)}" if k > 1 else a
        else:
            factor = glsl_float((a - (k - 1)) / k)
        inner = " * b" if k < closed_forms.BINOMIAL_TERMS else ""
        decl = "float " if k == closed_forms.BINOMIAL_TERMS else ""
        lines.append(f"{indent}{decl}b = 1.0 - {factor} * {t}{inner};\n")
    return "".join(lines)


def _glsl_octave(m: Method, d: Delivery) -> Glsl:
    """The octave-power lobe as a function of s = 1 - c (and of c, for the registry)."""
    head = f"float {m.function_name}_s(float s, float n)\n{{\n"
    tail = (f"float {m.function_name}(float c, float n)\n{{\n"
            f"    return {m.function_name}_s(1.0 - c, n);\n}}\n")
    if d.mode == "literal":
        root, a, sq = closed_forms.octave_split(d.n)
        body = (f"    // baked for n = {glsl_float(d.n)} (the argument n is not used): "
                f"cos^n = (base^{glsl_float(a)})^{2 ** sq}\n")
        if root:
            body += "    s = 1.0 - sqrt(1.0 - s);  // base sqrt(c)\n"
        body += (f"    float t = min(s, {glsl_float(closed_forms.BINOMIAL_STOP / a)});\n"
                 + _binomial_glsl(a, "t") + "    float p = max(b, 0.0);\n"
                 + "".join("    p *= p;\n" for _ in range(sq)) + "    return p;\n")
        return Glsl((), head + body + "}\n" + tail)
    stop = glsl_float(closed_forms.BINOMIAL_STOP)
    body = ("    float m = max(n, 1.0);\n"
            "    // cos^n = ((1 - s)^a)^(2^sq), a = n / 2^sq in [1, 2) below n = 8, n / 8 above;\n"
            "    // below n = 2 the base is sqrt(c), a = n (no cancellation matters there)\n"
            "    bool low = m < 2.0;\n"
            "    int sq = m < 4.0 ? 1 : (m < 8.0 ? 2 : 3);\n"
            "    float a = low ? m : m * (sq == 1 ? 0.5 : (sq == 2 ? 0.25 : 0.125));\n"
            "    float r = low ? 1.0 - sqrt(1.0 - s) : s;\n"
            "    // (1 - r)^a by its binomial series to r^5; it turns up again only past\n"
            f"    // a r = 2.005, where its 8th power is below 7e-9: r stops at {stop} / a\n"
            f"    float t = min(r, {stop} / a);\n"
            + _binomial_glsl("a", "t")
            + "    float p = max(b, 0.0);\n"
              "    float pp = p * p;\n    float pppp = pp * pp;\n"
              "    return sq == 1 ? pp : (sq == 2 ? pppp : pppp * pppp);\n")
    return Glsl((), head + body + "}\n" + tail)


def _simple(expr: str) -> Callable[[Method, Delivery], Glsl]:
    def emit(m: Method, d: Delivery) -> Glsl:
        return Glsl((), f"float {m.function_name}(float c, float n)\n{{\n"
                        f"    return {expr};\n}}\n")
    return emit


_LOG2E = glsl_float(1.0 / math.log(2.0))


# ---------------------------------------------------------------- engines' forms

def _glsl_ue4(m: Method, d: Delivery) -> Glsl:
    return Glsl((), engines.ue4_phong_approx_glsl(m.function_name))


def _glsl_lyon(m: Method, d: Delivery) -> Glsl:
    fixed = float(d.n) if d.mode == "literal" else None
    return Glsl((), engines.lyon_glsl(m.function_name, fixed, d.n_range[1]))


def _glsl_elemental(m: Method, d: Delivery) -> Glsl:
    return Glsl((), engines.elemental_glsl(m.function_name))


def _bg_member(n: float) -> fitted.Member:
    return fitted.Member("sq", 1, engines.bg_squarings(n))


def _bg_reference(c, n):
    c, n = np.broadcast_arrays(np.asarray(c, dtype=np.float64), np.asarray(n, dtype=np.float64))
    out = np.empty(c.shape)
    for value in np.unique(n):
        mask = n == value
        out[mask] = fitted.reference(_bg_member(value), c[mask], value)
    return out


def _glsl_bg(m: Method, d: Delivery) -> Glsl:
    """Literal: max(A c + B, 0)^m as published; table: A per integer n, closed form: A
    proportional to n (fitted once over the range), m fixed by the range's top in both,
    written in s = 1 - c (the same function: A c + B = 1 - A s)."""
    if d.mode != "literal":
        blocks, func = fitted.glsl(_bg_member(d.n_range[1]), m.function_name, d)
        return Glsl(blocks, func)
    member = _bg_member(d.n)
    (a1,), err = fitted.fit_at(member, float(d.n))
    body = (f"    // Beaudoin-Guardado: max(A c + B, 0)^{member.power}, A and B fitted for "
            f"n = {glsl_float(d.n)} (max error {err:.3g}); the argument n is not used\n"
            f"    float p = max({glsl_float(-a1)} * c + {glsl_float(1.0 + a1)}, 0.0);\n"
            + "".join("    p *= p;\n" for _ in range(member.k)) + "    return p;\n")
    return Glsl((), f"float {m.function_name}(float c, float n)\n{{\n{body}}}\n")


# ---------------------------------------------------------------- fitted families

def _glsl_fitted(m: Method, d: Delivery) -> Glsl:
    blocks, func = fitted.glsl(fitted.parse(m.name), m.function_name, d)
    return Glsl(blocks, func)


@functools.lru_cache(maxsize=None)
def fitted_method(name: str) -> Method | None:
    """The registry Method of a fitted family member named fit_<family>_d<d>[_k<k>]."""
    member = fitted.parse(name)
    if member is None:
        return None
    return Method(name, "fitted: " + member.describe(),
                  functools.partial(fitted.reference, member), _glsl_fitted,
                  has_coefficients=True, n_min=1.0,
                  cost_class="fitted polynomial: " + member.describe())


# The family members `select`, `export --auto` and `brdfx fit` try by default: the
# knobs that reach 0.5/255 somewhere in n = 1 .. 10^4 at few instructions.
FITTED_CANDIDATES = ("fit_exp2_d1", "fit_exp2_d2", "fit_exp2_d3", "fit_sq_d1_k1",
                     "fit_sq_d3_k1", "fit_sq_d3_k2", "fit_sq_d3_k3", "fit_sq_d3_k4",
                     "fit_sq_d4_k2", "fit_rcp_d2_k3")

METHODS: tuple[Method, ...] = (
    Method("blinn_phong", "Blinn-Phong, exact: pow(N.H, n)", closed_forms.exact,
           _simple("pow(c, n)"), exact=True, baseline=True, cost_class="one pow"),
    Method("phong", "Phong, exact: pow(R.V, n)", closed_forms.exact,
           _simple("pow(c, n)"), argument="RdotV", exact=True, baseline=True,
           cost_class="one pow"),
    Method("exp2_log2", "exp2(n * log2(c))", closed_forms.exact,
           # log2(0) is undefined in GLSL: c = 0 (N.H <= 0) gives 0 by a select
           _simple("c > 0.0 ? exp2(n * log2(c)) : 0.0"), exact=True,
           cost_class="log2 + exp2"),
    Method("paper_cubic", "the paper's cubic f (epicenter only)", closed_forms.cubic_t,
           _glsl_cubic, has_coefficients=True, forms=FORMS, n_min=1.0, paper=True,
           cost_class="3 fma + coefficients"),
    Method("paper_rational", "the paper's rational tail g = c / (a - b c)",
           closed_forms.rational_tail, _glsl_rational, has_coefficients=True, forms=FORMS,
           n_min=1.0, paper=True, cost_class="one division + coefficients"),
    Method("paper_combined", "the paper's combined gg: f where cos^n >= 0.5, else g",
           closed_forms.combined, _glsl_combined, has_coefficients=True, forms=FORMS,
           n_min=1.0, paper=True, cost_class="select of cubic and division"),
    Method("schlick", "Schlick: c / (n - n c + c)", closed_forms.schlick,
           _simple("c / (n - n * c + c)"), cost_class="one division"),
    Method("spherical_gaussian", "spherical Gaussian: exp(n (c - 1)) as exp2",
           closed_forms.spherical_gaussian,
           _simple(f"exp2(n * {_LOG2E} * (c - 1.0))"), cost_class="one exp2"),
    Method("octave_power", "octave power: ((1 - s)^a)^(2^sq), (1 - s)^a by its binomial series",
           closed_forms.octave_power, _glsl_octave, has_coefficients=True,
           modes=("literal", "closed-form"), n_min=1.0, sigma=True,
           cost_class="5 fma + up to 3 squarings; no table, no transcendental"),
    Method("ue4_phong_approx", "Unreal Engine 4 mobile PhongApprox: exp((n + 0.775)(c - 1))",
           engines.ue4_phong_approx, _glsl_ue4, cost_class="one fma + one exp2"),
    Method("lyon", "Lyon 1993: (1 - n (1 - c) / 2^k)^(2^k), k squarings",
           engines.lyon, _glsl_lyon, has_coefficients=True,
           modes=("literal", "closed-form"), n_min=1.0,
           cost_class="one fma + k squarings; no transcendental"),
    Method("beaudoin_guardado", "Beaudoin-Guardado: max(A c + B, 0)^m, A, B fitted per n",
           _bg_reference, _glsl_bg, has_coefficients=True,
           n_min=1.0, cost_class="one fma + log2(m) squarings; no transcendental"),
    Method("elemental_gaussian", "UE4 Elemental demo: exp(-((c - 1)/(0.04^(1/n) - 1))^2)",
           engines.elemental_gaussian, _glsl_elemental,
           cost_class="pow + division + exp2 (as published)"),
)

BY_NAME = {m.name: m for m in METHODS}


def default_mode(method: Method) -> str:
    """The coefficient delivery a method's files use unless told: the paper's table."""
    return "table" if "table" in method.modes else method.modes[-1]


def get(name: str) -> Method:
    """A registry method by name; fit_<family>_d<d>[_k<k>] names a fitted member."""
    method = BY_NAME.get(name) or fitted_method(name)
    if method is None:
        raise KeyError(f"unknown method {name!r} (known: {', '.join(BY_NAME)}, and "
                       f"fitted members fit_exp2_d<1-5>, fit_sq_d<1-5>_k<0-12>, "
                       f"fit_rcp_d<1-5>_k<0-12>)")
    return method


def reference_exact(c, n):
    """The target every method is judged against: max(c, 0)^n in float64."""
    return closed_forms.exact(c, n)
