"""Stability where methods fail: the matrix, edge directions, monomial against stable.

The matrix: every registry method x form x coefficient delivery (literal, table over
BRDF Explorer's slider range 1..1000, closed form; methods without coefficients have
one row) x n in STABILITY_N and the fractional n of a BRDF Explorer slider x float32
(as compiled on the GL device) and float64 (the NumPy evaluator through the same GLSL,
or the registry's float64 reference until that exists). Each cell reports the maximum
absolute error over the lobe, the epicenter's maximum relative error, negative values,
lost monotonicity (the largest decrease of f as c grows), NaN/inf, the value at c = q
exactly and the jump across it, and a status saying what the shader did with that n:

- "ok": computed at that n;
- "clamped to N": the output is identical to the output at n = N (a table's end, or
  the closed form's n >= 1): measured, by running both, not assumed;
- "refused: ...": no such shader can be made (literal coefficients need n >= 1), or
  the float64 reference refuses the n;
- "not run: ...": nothing honest can be computed (float64 of a clamping shader without
  the NumPy evaluator).

Edge directions run each exported .brdf whole: grazing and back-facing L and V, the
undefined half vector of L = -V, with divide_by_NdotL on and off.
"""
from __future__ import annotations

import math

import numpy as np

from .. import cache
from . import accuracy
from ..brdf import export
from .. import lobes
from .accuracy import c_grid, f32, metrics
from ..errors import BrdfxError
from .variants import WIDE, Variant, delivery, modes_of, with_literal

STABILITY_N = (0.5, 1.0, 1.0 + 1e-6, 2.0, 10.0, 256.0, 1000.0, 1e4, 1e5)
SLIDER = "slider"        # the column of fractional n from a 1..1000 slider (1000 steps)
MONOMIAL_N = (256.0, 1000.0, 1e4)


def slider_ns(lo: float = 1.0, hi: float = 1000.0, steps: int = 1000,
              quick: bool = False) -> np.ndarray:
    """BRDF Explorer slider values MIN + (k/1000) (MAX - MIN), the non-integer ones."""
    k = np.arange(steps + 1)
    v = f32(lo + (k / steps) * (hi - lo))
    v = v[v != np.round(v)]
    return v[:: 16 if quick else 4]


def stability_variants(table_range=WIDE) -> list[Variant]:
    out = []
    for m in lobes.METHODS:
        if not m.has_coefficients:
            out.append(Variant(m.name))
            continue
        for form in m.forms:
            for mode in lobes.MODES:
                if mode in modes_of(m):
                    out.append(Variant(m.name, delivery(m, mode, form=form, n=100.0,
                                                        table_range=table_range)))
    return out


def _monotonic_loss(c: np.ndarray, f: np.ndarray) -> float:
    """The largest decrease of f between consecutive c (c ascending); 0 if none."""
    d = f[:-1] - f[1:]
    d = d[np.isfinite(d)]
    return float(max(d.max(), 0.0)) if d.size else 0.0


def _at_q(evaluate, v: Variant, n: float, precision: str) -> dict:
    q = np.float32(0.5 ** (1.0 / n)) if precision == "float32" else 0.5 ** (1.0 / n)
    if precision == "float32":
        cs = np.array([np.nextafter(q, np.float32(0)), q, np.nextafter(q, np.float32(1))],
                      dtype=np.float64)
        nn = float(np.float32(n))
    else:
        cs = np.array([np.nextafter(q, 0.0), q, np.nextafter(q, 1.0)])
        nn = n
    f = np.asarray(evaluate(v, cs, np.full(3, nn), precision), dtype=np.float64)
    return {"value_at_q": float(f[1]), "jump_at_q": float(max(abs(f[2] - f[1]),
                                                              abs(f[1] - f[0])))}


def _flags_tol(precision: str) -> float:
    return 4 * 2.0 ** -23 if precision == "float32" else 1e-12


def cell(evaluate, v: Variant, n: float, precision: str, *, quick: bool = False) -> dict:
    """One matrix cell (n is the asked exponent; v the row's variant)."""
    out = {"variant": v.id, "n": n, "precision": precision, "evaluator": evaluate.name}
    run = v
    if v.mode == "literal":
        try:
            run = with_literal(v, n)
        except ValueError as exc:
            return {**out, "status": f"refused: {exc}"}
    c = c_grid(n, quick=quick)
    nn = f32(np.full(c.size, n)) if precision == "float32" else np.full(c.size, n)
    lo, hi = run.served()
    status = "ok"
    clamp_to = lo if n < lo else hi if n > hi else None
    if isinstance(evaluate, accuracy.ReferenceLobe) and clamp_to is not None:
        return {**out, "status": "not run: float64 of a clamping shader needs the "
                                 "NumPy evaluator"}
    try:
        f = np.asarray(evaluate(run, c, nn, precision), dtype=np.float64)
    except ValueError as exc:
        return {**out, "status": f"refused: {str(exc)[:80]}"}
    if clamp_to is not None:
        g = np.asarray(evaluate(run, c, np.full_like(nn, clamp_to), precision))
        status = (f"clamped to {clamp_to:g}" if np.array_equal(f, g, equal_nan=True)
                  else f"ok (computed beyond the nominal range {lo:g}..{hi:g})")
    m = metrics(c, f, lobes.reference_exact(c, float(nn[0])))
    loss = _monotonic_loss(c, f)
    out.update(m)
    out.update({"status": status, "monotonic_loss": loss,
                "monotonic": loss <= _flags_tol(precision)})
    out.update(_at_q(evaluate, run, n, precision))
    return out


def slider_cell(evaluate, v: Variant, precision: str, *, quick: bool = False) -> dict:
    """The worst over fractional slider n within the row's range (1..1000)."""
    lo, hi = WIDE
    ns = slider_ns(lo, hi, quick=quick)
    out = {"variant": v.id, "n": SLIDER, "precision": precision,
           "evaluator": evaluate.name, "slider_values": int(ns.size)}
    if v.mode == "literal":
        return {**out, "status": "refused: literal coefficients have no slider n"}
    rows = accuracy.sweep(evaluate, v, ns, precision, quick=True)
    worst = {k: max(r[k] for r in rows) for k in accuracy.METRICS}
    worst["nonfinite"] = sum(r["nonfinite"] for r in rows)
    worst["negative"] = min(r["negative"] for r in rows)
    i = int(np.argmax([r["lobe_max_abs"] for r in rows]))
    return {**out, **worst, "status": "ok", "worst_n": rows[i]["n"]}


def matrix(gl_eval, f64_eval, variants=None, *, quick: bool = False,
           progress=None) -> list[dict]:
    """Every cell of variants x STABILITY_N (and the slider) x both precisions; with
    evaluators that have an identity, kept in the result cache under it and the
    variants' GLSL (the cells are errors alone)."""
    variants = variants or stability_variants()
    idents = [getattr(e, "identity", None) for e in (gl_eval, f64_eval)]
    if None in idents:
        return _matrix(gl_eval, f64_eval, variants, quick, progress)
    parts = (idents, [(v.id, v.glsl()) for v in variants], bool(quick))
    return cache.get_or_compute("stability", parts, lambda: _matrix(
        gl_eval, f64_eval, variants, quick, progress))


def _matrix(gl_eval, f64_eval, variants, quick, progress) -> list[dict]:
    cells = []
    for i, v in enumerate(variants):
        for precision, ev in (("float32", gl_eval), ("float64", f64_eval)):
            for n in STABILITY_N:
                try:
                    cells.append(cell(ev, v, n, precision, quick=quick))
                except (BrdfxError, KeyError) as exc:
                    cells.append({"variant": v.id, "n": n, "precision": precision,
                                  "evaluator": ev.name,
                                  "status": f"failed: {' '.join(str(exc).split())[:160]}"})
            if isinstance(ev, accuracy.ReferenceLobe) and v.delivery is not None:
                cells.append({"variant": v.id, "n": SLIDER, "precision": precision,
                              "evaluator": ev.name, "status": "not run: interpolated "
                              "coefficients in float64 need the NumPy evaluator"})
            else:
                try:
                    cells.append(slider_cell(ev, v, precision, quick=quick))
                except (BrdfxError, KeyError) as exc:
                    cells.append({"variant": v.id, "n": SLIDER, "precision": precision,
                                  "evaluator": ev.name,
                                  "status": f"failed: {' '.join(str(exc).split())[:160]}"})
        if progress:
            progress(f"stability {i + 1}/{len(variants)}: {v.id}")
    return cells


def flags(cell: dict) -> str:
    """Short markers: N NaN/inf, - negative, M lost monotonicity, C clamped, R refused."""
    st = cell.get("status", "")
    if st.startswith("refused"):
        return "R"
    if st.startswith("failed"):
        return "F"
    if st.startswith("not run"):
        return "."
    f = ""
    if cell.get("nonfinite"):
        f += "N"
    if cell.get("negative", 0.0) < 0.0:
        f += "-"
    if cell.get("monotonic") is False:
        f += "M"
    if st.startswith("clamped"):
        f += "C"
    return f


def format_matrix(cells: list[dict], precision: str, metric: str = "lobe_max_abs") -> str:
    cols = list(STABILITY_N) + [SLIDER]
    rows = []
    for c in cells:
        if c["precision"] == precision and c["variant"] not in rows:
            rows.append(c["variant"])
    by = {(c["variant"], c["n"]): c for c in cells if c["precision"] == precision}
    head = f"{'variant':38s}" + "".join(f"{_ncol(n):>11s}" for n in cols)
    lines = [f"{precision}: {metric} (flags: N NaN/inf, - negative, M not monotonic, "
             f"C clamped, R refused, F failed, . not run)", head]
    for r in rows:
        line = f"{r:38s}"
        for n in cols:
            c = by.get((r, n), {})
            val = c.get(metric)
            txt = "" if val is None else ("inf" if not math.isfinite(val) else f"{val:.1e}")
            line += f"{(txt + flags(c)):>11s}"
        lines.append(line)
    return "\n".join(lines)


def format_at_q(cells: list[dict], precision: str = "float32",
                ns=(2.0, 10.0, 256.0, 1000.0, 1e4)) -> str:
    """f at c = q exactly (cos^n = 0.5 there) and the largest step between q and its
    neighbouring representable c: a joint that is not continuous shows here."""
    lines = [f"{precision}: f(q) - 0.5 / largest step at q (q = 0.5^(1/n) rounded to "
             f"{precision}; neighbours one ulp away)",
             f"{'variant':38s}" + "".join(f"{_ncol(n):>22s}" for n in ns)]
    rows = []
    for c in cells:
        if c["precision"] == precision and c["variant"] not in rows:
            rows.append(c["variant"])
    by = {(c["variant"], c["n"]): c for c in cells if c["precision"] == precision}
    for r in rows:
        line = f"{r:38s}"
        for n in ns:
            c = by.get((r, n), {})
            if "value_at_q" in c:
                txt = f"{c['value_at_q'] - 0.5:+.1e} / {c['jump_at_q']:.1e}"
            else:
                txt = flags(c) or "-"
            line += f"{txt:>22s}"
        lines.append(line)
    return "\n".join(lines)


def _ncol(n) -> str:
    if n == SLIDER:
        return "slider"
    return "1+1e-6" if n == 1.0 + 1e-6 else f"{n:g}"


# ---------------------------------------------------------------- edge directions

def _dir(theta_deg: float, phi_deg: float = 0.0) -> np.ndarray:
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])


_F32_COS90 = float(np.cos(np.float32(math.pi / 2)))   # cos(90 deg) in float32: -4.4e-8

EDGE_CASES = (
    ("normal: L = V = N", np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 1.0])),
    ("grazing L exactly (N.L = 0)", np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])),
    ("theta_L = 90 deg via float32 cos", np.array([1.0, 0.0, _F32_COS90]),
     np.array([0.0, 0.0, 1.0])),
    ("grazing V exactly, L at 45 deg", _dir(45, 180), np.array([1.0, 0.0, 0.0])),
    ("L = -V grazing (H = normalize(0))", np.array([1.0, 0.0, 0.0]),
     np.array([-1.0, 0.0, 0.0])),
    ("back-facing L (theta_L = 100)", _dir(100), _dir(30, 180)),
    ("back-facing V (theta_V = 100)", _dir(30, 180), _dir(100)),
    ("back-facing both (N.H < 0)", _dir(120), _dir(120, 180)),
)


def edge_directions(backends=("gl",), ns=(1.0, 100.0), precision_of=None) -> list[dict]:
    """Each method's default exported file (brdfs/<name>.brdf) at the edge cases."""
    from ..backends import open_brdf
    rows = []
    L = np.stack([c[1] for c in EDGE_CASES])
    V = np.stack([c[2] for c in EDGE_CASES])
    specs = {s.stem: s for s in export.standard_specs()}
    for m in lobes.METHODS:
        bf = export.build(specs.get(m.name) or export.ExportSpec(m.name, (m.name,)))
        for backend in backends:
            precisions = ("float32",) if backend == "gl" else ("float32", "float64")
            try:
                prog = open_brdf(bf, backend=backend)
            except (BrdfxError, ImportError) as exc:
                rows.append({"method": m.name, "backend": backend,
                             "status": f"not run: {exc}"})
                continue
            for precision in precisions:
                for n in ns:
                    for div in (True, False):
                        params = {"divide_by_NdotL": div}
                        if any(p.name == "n" for p in bf.parameters):
                            params["n"] = n
                        vals = np.asarray(prog.evaluate(L, V, params=params,
                                                        precision=precision))[..., 1]
                        for (name, _, _), val in zip(EDGE_CASES, vals):
                            val = float(val)
                            rows.append({"method": m.name, "backend": backend,
                                         "precision": precision, "n": n,
                                         "divide_by_NdotL": div, "case": name,
                                         "value": val if math.isfinite(val) else None,
                                         "finite": math.isfinite(val),
                                         "text": f"{val:.3g}"})
    return rows


def format_edges(rows: list[dict], backend: str = "gl", precision: str = "float32") -> str:
    """One line per case x divide_by_NdotL: the methods' values at n = 100."""
    methods = [m.name for m in lobes.METHODS]
    sel = [r for r in rows if r.get("backend") == backend and r.get("n") == 100.0
           and r.get("precision") == precision]
    if not sel:
        return ""
    where = "on the GL device" if backend == "gl" else "in the NumPy evaluator"
    lines = [f"edge directions, the exported files brdfs/<method>.brdf, {precision} {where}, "
             "n = 100, green channel:",
             f"{'case':40s} {'/N.L':>5s} " + " ".join(f"{m[:10]:>10s}" for m in methods)]
    for name, _, _ in EDGE_CASES:
        for div in (True, False):
            vals = {r["method"]: r["text"] for r in sel
                    if r["case"] == name and r["divide_by_NdotL"] == div}
            lines.append(f"{name:40s} {'on' if div else 'off':>5s} "
                         + " ".join(f"{vals.get(m, '-'):>10s}" for m in methods))
    return "\n".join(lines)


# ---------------------------------------------------------------- monomial vs stable

def monomial_variants() -> list[tuple[Variant, Variant]]:
    """(stable, monomial) pairs of every method that has the paper's monomial form."""
    pairs = []
    for m in lobes.METHODS:
        if m.has_coefficients and "paper" in m.forms:
            for mode in [x for x in ("literal", "closed-form") if x in modes_of(m)]:
                mk = (lambda form: lobes.Delivery(mode=mode, n=100.0, form=form)
                      if mode == "literal" else
                      lobes.Delivery(mode=mode, n_range=(1.0, 1e4), form=form))
                pairs.append((Variant(m.name, mk("stable")), Variant(m.name, mk("paper"))))
    return pairs


def monomial_table(gl_eval, f64_eval, ns=MONOMIAL_N, *, quick=False) -> list[dict]:
    rows = []
    for stable, mono in monomial_variants():
        for v in (stable, mono):
            for n in ns:
                run = with_literal(v, n) if v.mode == "literal" else v
                for precision, ev in (("float32", gl_eval), ("float64", f64_eval)):
                    r = accuracy.sweep(ev, run, [n], precision, quick=quick)[0]
                    rows.append({"method": v.method, "form": v.form, "mode": v.mode,
                                 "evaluator": ev.name, **r})
    return rows


def format_monomial(rows: list[dict]) -> str:
    lines = ["the paper's monomial form against the stable t-form (epicenter max rel / "
             "lobe max abs):",
             f"{'method':16s} {'coefficients':12s} {'n':>6s} {'stable f32':>21s} "
             f"{'monomial f32':>21s} {'monomial f64':>21s}"]
    keys = sorted({(r["method"], r["mode"], r["n"]) for r in rows},
                  key=lambda k: (k[0], k[1], k[2]))
    for method, mode, n in keys:
        def get(form, prec):
            r = next((r for r in rows if (r["method"], r["mode"], r["n"], r["form"],
                                          r["precision"]) == (method, mode, n, form, prec)),
                     None)
            if r is None:
                return "-"
            return f"{r['epicenter_max_rel']:.2e} / {r['lobe_max_abs']:.1e}"
        lines.append(f"{method:16s} {mode:12s} {n:>6g} {get('stable', 'float32'):>21s} "
                     f"{get('paper', 'float32'):>21s} {get('paper', 'float64'):>21s}")
    return "\n".join(lines)
