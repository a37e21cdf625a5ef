"""Accuracy, measured: each variant's GLSL lobe run as compiled, against cos^n in float64.

Evaluators (each returns the lobe f(c, n) for arrays c, n):

- `GLLobe`: the variant's GLSL (exactly the blocks and function the exporter writes)
  in a GLSL 4.30 compute shader on the GL device, float32, c and n rounded to float32;
- `NumpyLobe`: the same GLSL through the project's NumPy GLSL evaluator (float32 or
  float64), once `brdfexplorer_export.glsl.program` exists;
- `ReferenceLobe`: the registry's float64 reference of the method (what the GLSL is
  meant to compute), used for float64 when the NumPy evaluator is not available.

Errors are always taken against `lobes.reference_exact(c, n)` = max(c, 0)^n in float64,
at the very c and n the evaluator received (the float32-rounded values in float32).

Error measures, per n (c = cos of the lobe angle, 0 <= c <= 1, q = 0.5^(1/n)):

- `epicenter_max_rel`: max |f - c^n| / c^n over the epicenter, c^n >= 0.5 (c >= q);
- `epicenter_max_abs`: max |f - c^n| there;
- `lobe_max_abs`: max |f - c^n| over the whole lobe, 0 <= c <= 1;
- `lobe_max_rel`: max relative error where c^n >= 0.5/255 (below half an 8-bit step a
  relative error is invisible, and every approximation's is unbounded there);
- `rms`: sqrt(integral over 0..1 of (f - c^n)^2 dc): the RMS over the hemisphere of
  directions of the lobe axis (c uniform on [0, 1] for uniform directions);
- `nonfinite`: NaN/inf count, `negative`: the most negative value (0 if none).

The c grid adapts to n: dense in t = (1 - c)/(1 - q) over the epicenter (t <= 1) and
the shoulder, plus a uniform grid over [0, 1], plus c = 0, q and 1.
"""
from __future__ import annotations

import functools

import numpy as np

from .. import cache, lobes
from ..backends import gl
from ..brdf.file import BrdfFile
from ..errors import BrdfxError
from .variants import Variant

REPORT_N = (1.0, 10.0, 25.0, 100.0, 256.0, 1000.0, 10000.0)
VISIBLE = 0.5 / 255.0
METRICS = ("epicenter_max_rel", "epicenter_max_abs", "lobe_max_abs", "lobe_max_rel", "rms")


def f32(x) -> np.ndarray:
    """float32-rounded values, returned as float64."""
    return np.asarray(x, dtype=np.float32).astype(np.float64)


def n_grid(lo: float = 1.0, hi: float = 10000.0, *, quick: bool = False,
           log_points: int = 64, fractional: bool = False) -> np.ndarray:
    """Integers lo..min(hi, 256), a log grid above 256 (float32-exact values), the
    REPORT_N inside the range; with fractional, also the midpoints of the integers."""
    ints = np.arange(max(1.0, np.ceil(lo)), min(hi, 256.0) + 1.0)
    if quick:
        ints = ints[(ints <= 16) | (ints % 16 == 0)]
    parts = [ints, [x for x in REPORT_N if lo <= x <= hi], [lo, hi]]
    if hi > 256.0:
        k = max(2, log_points // (4 if quick else 1))
        g = np.geomspace(max(256.0, lo), hi, k)
        parts.append(g)
    if fractional:
        mids = ints[:-1] + 0.5
        if quick:
            mids = mids[::4]
        parts.append(mids[(mids >= lo) & (mids <= hi)])
        parts.append(np.array([lo + 0.5 * (hi - lo) / 997.0]))  # a slider-like value
    out = f32(np.concatenate([np.asarray(p, dtype=np.float64) for p in parts]))
    out = out[(out >= f32(lo)) & (out <= f32(hi))]
    return np.unique(out)


def c_grid(n: float, *, quick: bool = False) -> np.ndarray:
    """float32-representable c in [0, 1] adapted to the lobe width at exponent n
    (built once per (n, quick) in a run, and read-only: callers share it)."""
    return _c_grid(float(n), bool(quick))


@functools.lru_cache(maxsize=65536)
def _c_grid(n: float, quick: bool) -> np.ndarray:
    k = 128 if quick else 512
    s = -np.expm1(-np.log(2.0) / n)
    t_epi = np.linspace(0.0, 1.0, k)
    t_far = np.geomspace(1.0, max(1.0 / s, 1.0 + 1e-9), k)
    c = np.concatenate([1.0 - s * t_epi, 1.0 - s * t_far, np.linspace(0.0, 1.0, k),
                        [0.0, 1.0, 1.0 - s]])
    c = f32(np.clip(c, 0.0, 1.0))
    q32 = np.float32(1.0 - s)
    extra = [np.nextafter(q32, np.float32(0)), q32, np.nextafter(q32, np.float32(1))]
    out = np.unique(np.concatenate([c, f32(extra)]))
    out.flags.writeable = False
    return out


_trapezoid = getattr(np, "trapezoid", None) or getattr(np, "trapz")


def metrics(c: np.ndarray, f: np.ndarray, exact: np.ndarray) -> dict:
    """The error measures of one n (c sorted ascending over [0, 1])."""
    f = np.asarray(f, dtype=np.float64)
    finite = np.isfinite(f)
    err = np.where(finite, np.abs(f - exact), np.inf)
    epi = exact >= 0.5
    vis = exact >= VISIBLE
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        rel = err / exact
    with np.errstate(over="ignore", invalid="ignore"):
        sq = np.where(finite, (f - exact) ** 2, np.inf)
    rms = float(np.sqrt(_trapezoid(sq, c))) if np.all(finite) else float("inf")
    neg = f[finite & (f < 0.0)]
    return {
        "epicenter_max_rel": float(rel[epi].max()) if epi.any() else 0.0,
        "epicenter_max_abs": float(err[epi].max()) if epi.any() else 0.0,
        "lobe_max_abs": float(err.max()),
        "lobe_max_rel": float(rel[vis].max()) if vis.any() else 0.0,
        "rms": rms,
        "nonfinite": int((~finite).sum()),
        "negative": float(neg.min()) if neg.size else 0.0,
    }


# ---------------------------------------------------------------- evaluators

class GLLobe:
    """Variants' lobe functions compiled as GLSL 4.30 compute shaders (float32), run
    through the GL door (backends/gl.py)."""
    name = "gl"

    def __init__(self, ctx):
        self.ctx = ctx

    @functools.cached_property
    def identity(self) -> tuple:
        """What its results depend on besides the GLSL: Mesa's renderer and version,
        its driver's files and the variables that steer it."""
        from ..backends import identity
        info = self.ctx.info
        return ("gl", info.get("GL_RENDERER"), info.get("GL_VERSION"),
                identity.loaded(("libgallium", "_dri.so", "libLLVM")),
                identity.environment(identity.GL_PREFIXES))

    @staticmethod
    def runs(variant: Variant) -> tuple:
        """What of the variant it runs: the GLSL text and the function called."""
        return variant.glsl(), variant.function_name

    def __call__(self, variant: Variant, c, n, precision: str = "float32") -> np.ndarray:
        if precision != "float32":
            raise BrdfxError(f"the GL backend computes in float32 only, not {precision}")
        return gl.lobe_run(self.ctx, variant.glsl(), variant.function_name, c, n)


class NumpyLobe:
    """The variant's GLSL through the project's NumPy GLSL evaluator (float32/float64).

    The lobe is wrapped in a probe .brdf whose BRDF returns vec3(lobe(L.x, L.y)): c
    and n travel in L, so the evaluator runs exactly the exported GLSL text."""
    name = "numpy"
    identity = ("numpy",)      # the package's own evaluator: the cache key has its code
    runs = staticmethod(GLLobe.runs)

    @staticmethod
    @functools.lru_cache(maxsize=256)
    def _program(glsl: str, function_name: str):
        from ..backends import open_brdf
        shader = (glsl + "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
                  f"    return vec3({function_name}(L.x, L.y), 0.0, 0.0);\n}}\n")
        return open_brdf(BrdfFile(parameters=[], shader=shader), backend="numpy")

    @classmethod
    def probe(cls, glsl: str, function_name: str):
        prog = cls._program(glsl, function_name)

        def run(c, n, precision="float32"):
            dt = np.float32 if precision == "float32" else np.float64
            c = np.asarray(c, dtype=dt)
            n = np.broadcast_to(np.asarray(n, dtype=dt), c.shape)
            L = np.stack([c, n, np.zeros_like(c)], axis=-1)
            return np.asarray(prog.evaluate(L, np.array([0.0, 0.0, 1.0], dtype=dt),
                                            precision=precision))[..., 0]
        return run

    def __call__(self, variant: Variant, c, n, precision: str = "float32") -> np.ndarray:
        return self.probe(variant.glsl(), variant.function_name)(c, n, precision)


class ReferenceLobe:
    """The registry's float64 reference of the method (ValueError outside its domain)."""
    name = "reference"
    identity = ("reference",)

    @staticmethod
    def runs(variant: Variant) -> tuple:
        return (variant.method,)

    def __call__(self, variant: Variant, c, n, precision: str = "float64") -> np.ndarray:
        return np.asarray(variant.m.reference(np.asarray(c, dtype=np.float64),
                                              np.asarray(n, dtype=np.float64)),
                          dtype=np.float64)


def float64_evaluator():
    """The float64 evaluation of a variant: its exported GLSL in the NumPy evaluator."""
    return NumpyLobe()


# ---------------------------------------------------------------- sweeps

def sweep(evaluate, variant: Variant, ns, precision: str, *, quick: bool = False,
          chunk: int = 400_000) -> list[dict]:
    """Error measures of the variant at each n (one evaluator call per chunk of n).
    An evaluator with an `identity` (GLLobe, NumpyLobe, ReferenceLobe) has its rows
    kept in the result cache under the GLSL text, the n, the precision and the grid;
    a ValueError (outside a reference's domain) is not kept."""
    ns = [float(x) for x in ns]
    ident = getattr(evaluate, "identity", None)
    if ident is None:
        return _sweep(evaluate, variant, ns, precision, quick, chunk)
    parts = (ident, evaluate.runs(variant), ns, precision, bool(quick))
    # kept as columns (one list per measure): a tenth of the decoding of rows
    cols = cache.get_or_compute("errors", parts, lambda: _columns(
        _sweep(evaluate, variant, ns, precision, quick, chunk)))
    names = list(cols)
    return [dict(zip(names, values)) for values in zip(*cols.values())]


def _columns(rows: list[dict]) -> dict:
    return {k: [r[k] for r in rows] for k in rows[0]} if rows else {}


def _sweep(evaluate, variant: Variant, ns, precision: str, quick: bool,
           chunk: int) -> list[dict]:
    grids = [c_grid(n, quick=quick) for n in ns]
    out: list[dict] = []
    i = 0
    while i < len(ns):
        j, size = i, 0
        while j < len(ns) and (size == 0 or size + grids[j].size <= chunk):
            size += grids[j].size
            j += 1
        c = np.concatenate(grids[i:j])
        nn = np.concatenate([np.full(g.size, n) for g, n in zip(grids[i:j], ns[i:j])])
        if precision == "float32":
            c, nn = f32(c), f32(nn)
        f = np.asarray(evaluate(variant, c, nn, precision), dtype=np.float64)
        rows = segment_metrics(c, f, lobes.reference_exact(c, nn), [g.size for g in grids[i:j]])
        out += [{"n": n, "precision": precision, **row} for n, row in zip(ns[i:j], rows)]
        i = j
    return out


def segment_metrics(c, f, exact, sizes) -> list[dict]:
    """metrics() of each run of `sizes` consecutive samples, all runs at once (the
    RMS's trapezoid sums in another order: equal to a few ulps)."""
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.intp)
    f = np.asarray(f, dtype=np.float64)
    finite = np.isfinite(f)
    err = np.where(finite, np.abs(f - exact), np.inf)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        rel = err / exact
        sq = np.where(finite, (f - exact) ** 2, np.inf)
        terms = np.diff(c) * (sq[1:] + sq[:-1]) / 2.0
    last = np.zeros(c.size, dtype=bool)
    last[starts[1:] - 1] = True
    last[-1] = True
    terms = np.where(last[:-1], 0.0, terms)
    terms = np.append(terms, 0.0)

    def seg_max(x, mask):
        found = np.logical_or.reduceat(mask, starts)
        return np.where(found, np.maximum.reduceat(np.where(mask, x, -np.inf), starts), 0.0)
    epi, vis = exact >= 0.5, exact >= VISIBLE
    bad = np.add.reduceat((~finite).astype(np.int64), starts)
    with np.errstate(invalid="ignore"):
        rms = np.where(bad == 0, np.sqrt(np.add.reduceat(terms, starts)), np.inf)
    cols = {"epicenter_max_rel": seg_max(rel, epi), "epicenter_max_abs": seg_max(err, epi),
            "lobe_max_abs": np.maximum.reduceat(err, starts),
            "lobe_max_rel": seg_max(rel, vis), "rms": rms,
            "negative": np.minimum.reduceat(np.where(finite & (f < 0.0), f, 0.0), starts)}
    out = [{k: float(v[k_]) for k, v in cols.items()} for k_ in range(len(starts))]
    for row, n_bad in zip(out, bad):
        row["nonfinite"] = int(n_bad)
    return [{k: row[k] for k in _ORDER} for row in out]


_ORDER = ("epicenter_max_rel", "epicenter_max_abs", "lobe_max_abs", "lobe_max_rel", "rms",
          "nonfinite", "negative")


# ---------------------------------------------------------------- the worst error

MAX_METRICS = tuple(m for m in METRICS if "_max_" in m)


@functools.lru_cache(maxsize=8)
def _shared_grid(ns: tuple, quick: bool):
    """(c, n, exact, starts) of every n's c grid end to end, float32-rounded as the
    evaluators receive them: built once per n set in a run and shared by every
    candidate (read-only)."""
    grids = [c_grid(n, quick=quick) for n in ns]
    c = np.concatenate(grids)
    nn = f32(np.concatenate([np.full(g.size, n) for g, n in zip(grids, ns)]))
    exact = lobes.reference_exact(c, nn)
    starts = np.concatenate([[0], np.cumsum([g.size for g in grids])[:-1]]).astype(np.intp)
    for a in (c, nn, exact, starts):
        a.flags.writeable = False
    return c, nn, exact, starts


def worst_error(evaluate, variant: Variant, ns, metric: str, *, quick: bool = False,
                chunk: int = 400_000) -> dict:
    """{"error", "n", "nonfinite", "output_hash"}: the worst of one max metric over ns
    in float32 (inf and the first n with a NaN/inf output where there is one), and a
    SHA-256 of every float32 output (equal hashes: the same outputs everywhere, e.g.
    one code after the compiler's lowering). What selection needs of a sweep, on one
    shared grid; kept in the result cache as sweep() is."""
    if metric not in MAX_METRICS:
        raise BrdfxError(f"worst_error takes one of {', '.join(MAX_METRICS)}, not {metric}")
    ns = tuple(float(x) for x in ns)
    ident = getattr(evaluate, "identity", None)
    compute = lambda: _worst_error(evaluate, variant, ns, metric, bool(quick), chunk)
    if ident is None:
        return compute()
    return cache.get_or_compute("worst-error", (ident, evaluate.runs(variant), ns, metric,
                                                bool(quick)), compute)


def _worst_error(evaluate, variant, ns, metric, quick, chunk) -> dict:
    import hashlib
    c, nn, exact, starts = _shared_grid(ns, quick)
    digest = hashlib.sha256()
    per_n, bad = np.zeros(len(ns)), np.zeros(len(ns), dtype=np.int64)
    bounds = list(starts) + [c.size]
    i = 0
    while i < len(ns):                   # whole n per evaluator call, about chunk samples
        j = i + 1
        while j < len(ns) and bounds[j + 1] - bounds[i] <= chunk:
            j += 1
        a, b = bounds[i], bounds[j]
        f32_out = np.asarray(evaluate(variant, c[a:b], nn[a:b], "float32"), dtype=np.float32)
        digest.update(f32_out.tobytes())
        f = f32_out.astype(np.float64)
        finite = np.isfinite(f)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            err = np.where(finite, np.abs(f - exact[a:b]), np.inf)
            if metric.endswith("_rel"):
                err = err / exact[a:b]
        zone = np.ones(b - a, dtype=bool)
        if metric.startswith("epicenter"):
            zone = exact[a:b] >= 0.5
        elif metric == "lobe_max_rel":
            zone = exact[a:b] >= VISIBLE
        zone |= ~finite                   # a NaN/inf counts wherever it is
        seg = starts[i:j] - a
        found = np.logical_or.reduceat(zone, seg)
        per_n[i:j] = np.where(found, np.maximum.reduceat(np.where(zone, err, -np.inf), seg),
                              0.0)
        bad[i:j] = np.add.reduceat((~finite).astype(np.int64), seg)
        i = j
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        return {"error": float("inf"), "n": ns[k], "nonfinite": int(bad.sum()),
                "output_hash": digest.hexdigest()}
    k = int(np.argmax(per_n))
    return {"error": float(per_n[k]), "n": ns[k], "nonfinite": 0,
            "output_hash": digest.hexdigest()}


def variant_ns(variant: Variant, ns) -> list[float]:
    """The n of `ns` that the variant serves (a literal variant: its own n only)."""
    return [float(n) for n in ns if variant.serves(n)]


def errors_for(variant: Variant, gl_eval, f64_eval, ns, *, quick=False) -> list[dict]:
    """float32 (as compiled on the GL device) and float64 errors over the served ns."""
    ns = variant_ns(variant, ns)
    return (sweep(gl_eval, variant, ns, "float32", quick=quick)
            + sweep(f64_eval, variant, ns, "float64", quick=quick))


def worst(rows, metric: str, precision: str = "float32", lo=-np.inf, hi=np.inf) -> float:
    vals = [r[metric] for r in rows if r["precision"] == precision and lo <= r["n"] <= hi]
    return max(vals) if vals else float("nan")
