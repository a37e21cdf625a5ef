"""Fitted lobe families with an accuracy knob: minimax coefficients for cos^n.

With s = 1 - c, three families, each a function of s with coefficients fitted to
c^n = (1 - s)^n by `minimax.nonlinear_minimax` (float64), then checked in float32 as
compiled wherever they are used:

- "exp2", degree d (1-3):  exp2(s (b1 + s (b2 + s b3)))        one transcendental;
  the unfitted degree 1, b1 = -n / ln 2, is the spherical Gaussian exp(-n s).
- "sq", degree d, k:        clamp(1 + s (a1 + s (a2 + ...)), 0, 1)^(2^k)   by k
  squarings, no transcendental; Lyon's (1 - n s / 2^k)^(2^k) and Beaudoin and
  Guardado's max(0, A c + B)^m (m = 2^k) are degree-1 members, octave_power's binomial
  series a degree-5 member.
- "rcp", degree d, k:       (1 / (1 + s (a1 + s (a2 + ...))))^(2^k)   one reciprocal
  (a transcendental on GPUs) and k squarings: the rational form, Schlick's kin.

The peak stays exact (value 1 at s = 0) in every member. A member is named
`fit_<family>_d<d>[_k<k>]` (fit_exp2_d2, fit_sq_d3_k3, fit_rcp_d2_k2) and
`lobes.get` builds its registry Method from the name. Coefficient delivery, as for
every registry method (`Delivery.mode`):

- literal:     fitted for the fixed n (the lobe minimax over c in [0, 1]);
- table:       fitted at every integer n of the range, interpolated linearly;
- closed form: constants fitted once over the whole n range (the minimax over s and
  n together), scaled in the shader by the uniform n: exp2 takes b_j = n B_j, sq and
  rcp take their polynomial in y = n s (a_j = u_j n^j, the large-n shape).
"""
from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass

import numpy as np

from .. import cache
from .literals import glsl_array, glsl_float
from .minimax import nonlinear_minimax

KINDS = ("exp2", "sq", "rcp")
LN2 = math.log(2.0)
SCALAR_BUDGET, SCALAR_MOST, SCALAR_WIDTH = 2 ** 12, 256, 1e-12    # _fit_scalar's search
_NAME = re.compile(r"^fit_(exp2|sq|rcp)_d([1-5])(?:_k([0-9]|1[0-2]))?$")


@dataclass(frozen=True)
class Member:
    """One family member: its kind and knobs (degree, squarings)."""
    kind: str
    degree: int
    k: int = 0

    def __post_init__(self):
        if self.kind not in KINDS or not 1 <= self.degree <= 5 or not 0 <= self.k <= 12:
            raise ValueError(f"no fitted family member {self}")
        if self.kind == "exp2" and self.k:
            raise ValueError("the exp2 family has no squarings")

    @property
    def name(self) -> str:
        tail = f"_k{self.k}" if self.kind != "exp2" else ""
        return f"fit_{self.kind}_d{self.degree}{tail}"

    @property
    def power(self) -> int:
        return 2 ** self.k

    def describe(self) -> str:
        poly = "polynomial of degree %d in s = 1 - c" % self.degree
        if self.kind == "exp2":
            return f"exp2 of a {poly} (minimax fit)"
        if self.kind == "sq":
            return f"a {poly}, clamped, to the power {self.power} by {self.k} squarings"
        return f"1 / ({poly}), to the power {self.power} by {self.k} squarings"


def parse(name: str) -> Member | None:
    m = _NAME.match(name)
    if not m:
        return None
    kind, d, k = m.group(1), int(m.group(2)), m.group(3)
    if (kind == "exp2") != (k is None):
        return None
    return Member(kind, d, int(k or 0))


# ---------------------------------------------------------------- the fit

def fit_grid(n: float, points: int = 700) -> np.ndarray:
    """s in [0, 1], dense where (1 - s)^n is above 1e-7, sparse beyond."""
    edge = min(1.0, 16.0 / max(n, 1e-9))
    return np.unique(np.concatenate([np.linspace(0.0, edge, points),
                                     np.linspace(edge, 1.0, 120)]))


def _columns(member: Member, s, n, closed: bool):
    """The fit's basis: s^j (literal), n s^j (closed exp2) or (n s)^j (closed sq/rcp)."""
    base = n * s if closed and member.kind != "exp2" else s
    cols = [base ** (j + 1) for j in range(member.degree)]
    if closed and member.kind == "exp2":
        cols = [n * col for col in cols]
    return np.stack(cols, axis=1)


def evaluate(member: Member, coeffs, s, n=None, closed: bool = False, jacobian=True):
    """(f, df/dcoeffs or False) of the member at s (float64); n only for closed-form
    constants."""
    V = _columns(member, np.asarray(s, dtype=np.float64), n, closed)
    f, slope = lobe(member, V @ np.asarray(coeffs, dtype=np.float64), jacobian)
    return f, jacobian and slope[:, None] * V


def lobe(member: Member, P, derivative: bool = False):
    """(f, df/dP or False): the member's lobe at P, its polynomial's value (any shape)."""
    M = member.power
    if member.kind == "exp2":
        f = np.exp2(np.minimum(P, 0.0))
        return f, derivative and f * LN2 * (P < 0.0)
    if member.kind == "sq":
        p = np.minimum(np.maximum(1.0 + P, 0.0), 1.0)
        f = _squarings(p, member.k)
        if not derivative:
            return f, False
        inside = (p > 0.0) & (p < 1.0)             # p^(M-1) = p^M / p where p > 0
        return f, M * np.divide(f, p, out=np.zeros_like(p), where=inside)
    r = 1.0 / np.maximum(1.0 + P, 1e-30)
    f = _squarings(r, member.k)
    return f, derivative and -M * f * r


def _squarings(p, k: int):
    """p^(2^k) by k squarings, as the shader computes it (and far cheaper than pow)."""
    for _ in range(k):
        p = p * p
    return p


def _starts(member: Member, n: float | None) -> list[np.ndarray]:
    """Taylor / binomial starting points (and Lyon's for sq); n None: closed form."""
    d, M = member.degree, member.power
    js = np.arange(1, d + 1)
    if member.kind == "exp2":
        b = -1.0 / (js * LN2)
        return [b * (n if n is not None else 1.0)]
    if n is None:                              # (n s)-shaped: p ~ exp(-+ y / M)
        sign = -1.0 if member.kind == "sq" else 1.0
        u = np.array([(sign / M) ** j / math.factorial(j) for j in js])
        return [u, np.where(js == 1, sign / M, 0.0)]
    a = n / M if member.kind == "sq" else -n / M
    binom, coeff = [], 1.0
    for j in js:                               # (1 - s)^a = sum binom(a, j) (-s)^j
        coeff *= (a - (j - 1)) / j
        binom.append(coeff * (-1.0) ** j)
    return [np.array(binom), np.where(js == 1, -a, 0.0)]


def _fit(member: Member, s, n_of_s, target, starts, closed: bool):
    if member.degree == 1:
        return _fit_scalar(member, s, n_of_s, target, starts[0][0], closed)
    best = None
    for x0 in starts:
        x, err = nonlinear_minimax(
            lambda x: evaluate(member, x, s, n_of_s, closed), x0, target)
        if best is None or err < best[1]:
            best = (x, err)
    return best


def _fit_scalar(member: Member, s, n_of_s, target, x0: float, closed: bool):
    """One coefficient x: every point's value is monotone in it, so the largest residual
    U(x) = max (f - target) and D(x) = -min (f - target) move in opposite directions, and
    the maximum error max(U, D) is least where they cross. Trial values of x, evaluated
    in one (trials x points) array, bracket that crossing in one of their intervals;
    each round searches that interval, from [x0/8, 8 x0] down to a width of 1e-12 x0 (the
    golden section's 56 sequential steps stopped at 1.6e-11 x0).

    A point that can no longer give U or D anywhere in the bracket (its residual, lying
    between its values at the bracket's ends, stays inside the least U and D there) is
    dropped: after a round or two only the few points that set the error are left, and
    the rounds take more trials (about SCALAR_BUDGET residuals a round, at most
    SCALAR_MOST trials) and shrink the bracket up to 256-fold, with U and D still exact."""
    base = _columns(member, s, n_of_s, closed)[:, 0]   # the polynomial is x * base
    lo, hi = sorted((x0 / 8.0, x0 * 8.0))
    best_x, best_e = x0, float(np.abs(lobe(member, x0 * base)[0] - target).max())
    while hi - lo > SCALAR_WIDTH * abs(x0):
        trials = min(max(SCALAR_BUDGET // base.size, 16), SCALAR_MOST) + 1
        xs = lo + (hi - lo) / (trials - 1) * np.arange(trials)
        # (trials x points), laid out with the longer axis contiguous: numpy reduces
        # slowly along a short contiguous axis (the last rounds: 2 points, many trials)
        P = xs[:, None] * base if base.size >= trials else (base[:, None] * xs).T
        R = lobe(member, P)[0] - target
        U, D = R.max(axis=1), -R.min(axis=1)
        e = np.maximum(U, D)
        at = int(np.argmin(e))
        if e[at] < best_e:
            best_x, best_e = float(xs[at]), float(e[at])
        rising = (U - D) * np.sign(U[-1] - U[0])    # oriented to grow with the index
        i = min(max(int(np.count_nonzero(rising <= 0.0)) - 1, 0), trials - 2)
        lo, hi = xs[i], xs[i + 1]
        ends = R[i:i + 2]
        keep = ((ends.max(axis=0) >= U[i:i + 2].min())
                | (ends.min(axis=0) <= -D[i:i + 2].min()))
        base, target = base[keep], target[keep]
    return np.array([best_x]), best_e


def _key(member: Member, *ns) -> tuple:
    return (member.kind, member.degree, member.k) + tuple(float(n) for n in ns)


@functools.lru_cache(maxsize=4096)
def fit_at(member: Member, n: float) -> tuple[tuple[float, ...], float]:
    """(coefficients, float64 max abs error over c in [0, 1]) fitted for one n (kept
    in the result cache)."""
    return cache.get_or_compute("fit", _key(member, n), lambda: _fit_at(member, float(n)))


def _fit_at(member: Member, n: float):
    s = fit_grid(n)
    target = (1.0 - s) ** n
    x, err = _fit(member, s, None, target, _starts(member, n), closed=False)
    return tuple(float(v) for v in x), float(err)


@functools.lru_cache(maxsize=256)
def fit_range(member: Member, lo: float, hi: float) -> tuple[tuple[float, ...], float]:
    """(constants, float64 max abs error) of the closed form over n in [lo, hi] (kept
    in the result cache)."""
    return cache.get_or_compute("fit-range", _key(member, lo, hi),
                                lambda: _fit_range(member, lo, hi))


def _fit_range(member: Member, lo: float, hi: float):
    ns = np.unique(np.geomspace(lo, hi, 24 if hi > lo else 1))
    grids = [fit_grid(n, 300) for n in ns]
    s = np.concatenate(grids)
    n_of_s = np.concatenate([np.full(g.size, n) for g, n in zip(grids, ns)])
    target = (1.0 - s) ** n_of_s
    x, err = _fit(member, s, n_of_s, target, _starts(member, None), closed=True)
    return tuple(float(v) for v in x), float(err)


def reference(member: Member, c, n) -> np.ndarray:
    """float64 values of the member fitted for each n (literal semantics)."""
    c = np.maximum(np.asarray(c, dtype=np.float64), 0.0)
    n = np.broadcast_to(np.asarray(n, dtype=np.float64), c.shape)
    out = np.empty(c.shape)
    for value in np.unique(n):
        mask = n == value
        coeffs, _ = fit_at(member, float(value))
        out[mask] = evaluate(member, coeffs, 1.0 - c[mask], jacobian=False)[0]
    return out


# ---------------------------------------------------------------- GLSL

def horner(var: str, coeffs: list[str]) -> str:
    """coeffs[0] + var * (coeffs[1] + var * (...)) as GLSL text."""
    text = coeffs[-1]
    for c in reversed(coeffs[:-1]):
        text = f"{c} + {var} * ({text})" if " " in text else f"{c} + {var} * {text}"
    return text


def _shape(member: Member, var: str, coeffs: list[str], scale: str = "") -> str:
    """GLSL statements computing the lobe from the polynomial coefficients."""
    poly = horner(var, coeffs)
    if member.kind == "exp2":
        return f"    return exp2({scale or var} * ({poly}));\n"
    if member.kind == "sq":
        lines = f"    float p = clamp(1.0 + {var} * ({poly}), 0.0, 1.0);\n"
    else:
        lines = f"    float p = 1.0 / (1.0 + {var} * ({poly}));\n"
    return lines + "".join("    p *= p;\n" for _ in range(member.k)) + "    return p;\n"


def coefficient_names(member: Member) -> list[str]:
    prefix = "b" if member.kind == "exp2" else "a"
    return [f"{prefix}{j}" for j in range(1, member.degree + 1)]


def glsl(member: Member, function_name: str, delivery) -> tuple[tuple, str]:
    """(helper blocks, function text) of the member for a lobes.Delivery."""
    head = f"float {function_name}(float c, float n)\n{{\n    float s = 1.0 - c;\n"
    if delivery.mode == "literal":
        coeffs, err = fit_at(member, float(delivery.n))
        note = (f"    // {member.name} fitted for n = {glsl_float(delivery.n)} (minimax, "
                f"float64 max error {err:.2e}); the argument n is not used\n")
        body = note + _shape(member, "s", [glsl_float(v) for v in coeffs])
        return (), head + body + "}\n"
    if delivery.mode == "closed-form":
        lo, hi = delivery.n_range
        coeffs, err = fit_range(member, float(lo), float(hi))
        note = (f"    // {member.name}: constants fitted over n = {lo:g} .. {hi:g} "
                f"(minimax, float64 max error {err:.2e})\n")
        lits = [glsl_float(v) for v in coeffs]
        if member.kind == "exp2":
            body = note + "    float x = n * s;\n" + _shape(member, "s", lits, scale="x")
        else:
            body = note + "    float y = n * s;\n" + _shape(member, "y", lits)
        return (), head + body + "}\n"
    return _table_glsl(member, function_name, delivery, head)


def table_values(member: Member, lo: int, hi: int) -> np.ndarray:
    """Coefficients fitted at every integer n = lo .. hi, shape (hi - lo + 1, degree)
    (one result-cache entry for the table). A table's fits are independent: they run
    side by side in forked processes, each keeping its fits in the result cache."""
    from .. import parallel

    def fits(ns):
        return [fit_at(member, float(n))[0] for n in ns]

    def compute():
        ns = list(range(lo, hi + 1))
        parts = parallel.forked_map(fits, parallel.chunks(ns, parallel.jobs()))
        return np.array([x for part in parts for x in part])
    return cache.get_or_compute("fit-table", _key(member, lo, hi), compute)


def _table_glsl(member: Member, function_name: str, delivery, head: str):
    lo, hi = int(delivery.n_range[0]), int(delivery.n_range[1])
    values = table_values(member, lo, hi)
    names = coefficient_names(member)
    tag = f"{member.name}_table_{lo}_{hi}".upper()
    arrays = "".join(glsl_array(f"{tag}_{v.upper()}", values[:, j])
                     for j, v in enumerate(names))
    body = (f"    // {member.name} fitted at every integer n = {lo} .. {hi}; linear "
            f"interpolation between entries\n"
            f"    float x = clamp(n, {glsl_float(lo)}, {glsl_float(hi)}) - {glsl_float(lo)};\n"
            f"    int i = min(int(x), {hi - lo - 1});\n"
            f"    float w = x - float(i);\n")
    body += "".join(f"    float {v} = mix({tag}_{v.upper()}[i], {tag}_{v.upper()}[i + 1], w);\n"
                    for v in names)
    body += _shape(member, "s", names)
    return ((tag, arrays),), head + body + "}\n"
