"""`brdfx paper [--json]`: each quantitative claim of the paper, measured two ways.

Measured by evaluating the exported files in float32 (what BRDF Explorer shows) and by
the float64 references of the lobe registry, side by side, under a definition stated
in full in every row (relative to what, which zone, which grid, which n). A claim the
text leaves ambiguous (which quantity bounds the tail bands) is measured under both
readings, one row each, the id suffixed with the reading's name. `holds` judges the
float32 measurement; `holds_float64` the reference (they agree for every claim here).
"""
from __future__ import annotations

import numpy as np

from .. import cache
from . import measure

PAPER_CUBIC_BOUND = 0.67       # percent, for all n in [1, 256] (Figure 3)
PAPER_SCHLICK_RATIO = 17.0     # "more than 17 times"
PAPER_BANDS = {"042_050": 1.0, "037_042": 3.0, "027_037": 10.0}   # percent
_GRID = (f"n = every integer 1 .. 256; c: {measure.EPI_POINTS} points uniform on "
         "[q, 1], q = 0.5^(1/n) (the epicenter, cos^n >= 0.5)")


def _claim(**kw) -> dict:
    kw.setdefault("unit", "%")
    return kw


def compute(src: measure.Source, scene: bool = True) -> list[dict]:
    """The claims as a list of dicts (the JSON schema of `brdfx paper --json`); a pure
    function of the files and the code, kept in the result cache. With scene, the
    rows judged in the Lit Object view follow (scene_rows; each render cached)."""
    ident = src.identity()
    rows = _compute(src) if ident is None else cache.get_or_compute(
        "claims", (ident,), lambda: _compute(src))
    return rows + (scene_rows(src) if scene else [])


# the scene of the lit-view claims: the paper's n, on a curved object under a sky
SCENE = dict(object="teapot", env="sky", size=256)
SCENE_N = 25.0                  # Figures 5 and 6
ENERGY_N = (25.0, 100.0, 256.0)
ENERGY_TOLERANCE = 0.05         # "replaces pow": the same reflected energy within 5 %


def scene_rows(src: measure.Source) -> list[dict]:
    """The paper's "gg reproduces the highlight" (Figure 6, BRDF Explorer's lit views)
    judged where a viewer judges it: FLIP of paper_combined's Lit Object image
    against blinn_phong's (the same samples) beside the noise floor (blinn_phong
    against itself under another sample scramble), and the furnace energy ratio."""
    from .. import scene
    from ..scene.flip import flip, ldr, stats
    pw, _ = src.file("blinn_phong")
    gg, _ = src.file("paper_combined")
    sc = scene.Scene(**SCENE)
    ref, test = scene.render_many([pw, gg], sc, [{"n": SCENE_N}] * 2)
    other = scene.render(pw, scene.Scene(**SCENE, scramble=1), {"n": SCENE_N})
    mask = ref.mask
    got = stats(flip(ldr(ref), ldr(test), False), mask)["mean"]
    floor = stats(flip(ldr(ref), ldr(other), False), mask)["mean"]
    ratios = {f"{n:g}": float(scene.albedo(gg, {"n": n})[0] / scene.albedo(pw, {"n": n})[0])
              for n in ENERGY_N}
    where = f"{sc.describe()}, n = {SCENE_N:g}"
    return [
        _claim(id="gg_lit_view_flip_n25", figure="Figure 6", unit="",
               claim="gg reproduces the highlight as pow does (the paper's lit views in "
                     "BRDF Explorer)",
               comparison="<=", paper_value=floor, measured_value=got,
               measured_float64=None, noise_floor=floor, holds=bool(got <= floor),
               holds_float64=None,
               definition=f"mean LDR-FLIP (NVIDIA's flip-evaluator) over the object of "
                          f"paper_combined.brdf's Lit Object image against "
                          f"blinn_phong.brdf's, both from BRDF Explorer's samples ({where}; "
                          "Mesa); the paper value is the noise floor: blinn_phong against "
                          "itself under another sample scramble. Holds when the lobes "
                          "differ no more than two renders of the same lobe do",
               files=["blinn_phong.brdf", "paper_combined.brdf"]),
        _claim(id="gg_furnace_energy_n100", figure="Figure 6", unit="x",
               claim="gg replaces pow: the same light is reflected (white furnace)",
               comparison="~=", paper_value=1.0, measured_value=ratios["100"],
               measured_float64=None, ratios=ratios,
               holds=bool(abs(ratios["100"] - 1) <= ENERGY_TOLERANCE), holds_float64=None,
               definition="furnace albedo of paper_combined.brdf over blinn_phong.brdf at "
                          "normal view (the integral of max(f, 0) N.L, 16 x 4065 of BRDF "
                          f"Explorer's samples, Mesa), at n = 100; holds within "
                          f"{100 * ENERGY_TOLERANCE:g} %; also at n = "
                          + ", ".join(f"{k}: {v:.2f}x" for k, v in ratios.items()),
               files=["blinn_phong.brdf", "paper_combined.brdf"])]


def _compute(src: measure.Source) -> list[dict]:
    cubic = measure.epicenter_sweep(src, "paper_cubic")
    schlick = measure.epicenter_sweep(src, "schlick")
    bands = measure.band_sweep(src, "paper_rational")
    out = []

    i32, i64 = int(np.argmax(cubic.rel32)), int(np.argmax(cubic.rel64))
    out.append(_claim(
        id="cubic_max_rel_error_n1_256", figure="Figure 3",
        claim="for all n in [1, 256] the maximum relative error of the cubic f is "
              "<= 0.67 %",
        comparison="<=", paper_value=PAPER_CUBIC_BOUND,
        measured_value=100 * float(cubic.rel32[i32]),
        measured_float64=100 * float(cubic.rel64[i64]),
        at_n=float(cubic.ns[i32]), at_n_float64=float(cubic.ns[i64]),
        holds=bool(100 * cubic.rel32.max() <= PAPER_CUBIC_BOUND),
        holds_float64=bool(100 * cubic.rel64.max() <= PAPER_CUBIC_BOUND),
        largest_n_holding=measure.largest_n_holding(cubic.ns, 100 * cubic.rel32,
                                                    PAPER_CUBIC_BOUND),
        largest_n_holding_float64=measure.largest_n_holding(cubic.ns, 100 * cubic.rel64,
                                                            PAPER_CUBIC_BOUND),
        definition="max over n of max over the epicenter of |f(c) - c^n| / c^n "
                   f"(relative to the exact cos^n); {_GRID}; float32: paper_cubic.brdf "
                   "evaluated at N.H = c (divide_by_NdotL off), float64: the registry's "
                   "reference of paper_cubic",
        files=["paper_cubic.brdf"]))

    r32 = float(schlick.rel32.max() / cubic.rel32.max())
    r64 = float(schlick.rel64.max() / cubic.rel64.max())
    ok = cubic.ns >= 2           # at n = 1 both are exactly c: the ratio is 0/0
    per_n = schlick.rel64[ok] / cubic.rel64[ok]
    out.append(_claim(
        id="schlick_ratio", figure="Figure 3", unit="x",
        claim="on the same interval the cubic's maximum relative error is more than 17 "
              "times smaller than Schlick's c / (n - n c + c)",
        comparison=">", paper_value=PAPER_SCHLICK_RATIO,
        measured_value=r32, measured_float64=r64,
        min_ratio_per_n_float64=float(per_n.min()),
        at_n_min_ratio=float(cubic.ns[ok][int(np.argmin(per_n))]),
        schlick_max_rel_error=100 * float(schlick.rel32.max()),
        cubic_max_rel_error=100 * float(cubic.rel32.max()),
        holds=bool(r32 > PAPER_SCHLICK_RATIO),
        holds_float64=bool(r64 > PAPER_SCHLICK_RATIO),
        definition="(max over n of Schlick's max relative error in the epicenter) / "
                   "(max over n of the cubic's), both relative to cos^n; "
                   f"{_GRID}; float32: schlick.brdf and paper_cubic.brdf; the "
                   "per-n ratio (n = 2 .. 256; n = 1 is 0/0) is also reported",
        files=["schlick.brdf", "paper_cubic.brdf"]))

    for band, (lo, hi) in measure.BANDS.items():
        bound = PAPER_BANDS[band]
        for reading in measure.READINGS:
            s = bands[(band, reading)]
            j = int(np.argmax(s.rel32))
            by = "cos^n" if reading == "exact" else "g(c)"
            out.append(_claim(
                id=f"tail_band_{band}_{reading}", figure="Figure 5",
                claim=f"the tail g = c / (a - b c) has maximum relative error below "
                      f"{bound:g} % while {lo:g} < f < {hi:g}",
                reading=reading, comparison="<", paper_value=bound,
                measured_value=100 * float(s.rel32[j]),
                measured_float64=100 * float(s.rel64.max()),
                at_n=float(s.ns[j]),
                at_n25=100 * float(s.rel32[24]), at_n25_float64=100 * float(s.rel64[24]),
                holds=bool(100 * s.rel32.max() < bound),
                holds_float64=bool(100 * s.rel64.max() < bound),
                largest_n_holding=measure.largest_n_holding(s.ns, 100 * s.rel32, bound),
                largest_n_holding_float64=measure.largest_n_holding(
                    s.ns, 100 * s.rel64, bound),
                definition=f"max over n of max over the band {lo:g} <= {by} <= {hi:g} "
                           f"({reading} reading: the band is bounded by {by}) of "
                           "|g(c) - c^n| / c^n (relative to the exact cos^n); n = every "
                           f"integer 1 .. 256; c: {measure.BAND_POINTS} points uniform "
                           "over the band, endpoints included; float32: "
                           "paper_rational.brdf at N.H = c, float64: the registry's "
                           "reference of paper_rational",
                files=["paper_rational.brdf"]))
    return out


def format_value(v, unit):
    if v is None:
        return "-"
    if unit == "":          # a FLIP value
        return f"{v:.4f}"
    return f"{v:.3f} {unit}" if unit == "%" else f"{v:.2f}{unit}"


def format_table(rows, src: measure.Source | None = None, brief: bool = False) -> str:
    """The claims table; brief: one line a claim (no claim text, no definition)."""
    head = (f"{'id':<30} {'figure':<9} {'paper':>10} {'float32 file':>13} "
            f"{'float64 ref':>12} {'holds':>5}  {'holds up to n':>13}")
    lines = []
    if src is not None:
        lines.append(f"the paper's claims, measured (files: {src.describe()}; "
                     f"{src.backend} backend, float32, beside the float64 references)")
    lines += [head, "-" * len(head)]
    for r in rows:
        u = r["unit"]
        paper = (f"{r['comparison']} {r['paper_value']:.4f}" if u == "" else
                 f"{r['comparison']} {r['paper_value']:g}{' %' if u == '%' else u}")
        upto = r.get("largest_n_holding", "n/a")
        upto = "n/a" if upto == "n/a" else ("none" if upto is None else f"{upto:g}")
        lines.append(f"{r['id']:<30} {r['figure']:<9} {paper:>10} "
                     f"{format_value(r['measured_value'], u):>13} "
                     f"{format_value(r['measured_float64'], u):>12} "
                     f"{'yes' if r['holds'] else 'no':>5}  {upto:>13}")
        if brief:
            continue
        lines.append(f"    claim: {r['claim']}")
        extra = ""
        if "at_n" in r:
            extra = f"worst at n = {r['at_n']:g}"
        if "at_n25" in r:
            extra += f"; at n = 25 (Figure 5): {r['at_n25']:.3f} %"
        if "min_ratio_per_n_float64" in r:
            extra = (f"Schlick {r['schlick_max_rel_error']:.3f} % vs cubic "
                     f"{r['cubic_max_rel_error']:.3f} %; smallest per-n ratio "
                     f"{r['min_ratio_per_n_float64']:.2f}x at n = "
                     f"{r['at_n_min_ratio']:g}")
        if "ratios" in r:
            extra = "energy ratio at n = " + ", ".join(f"{k}: {v:.2f}x"
                                                       for k, v in r["ratios"].items())
        if "noise_floor" in r:
            extra = (f"FLIP {r['measured_value']:.4f} against a noise floor of "
                     f"{r['noise_floor']:.4f} ({r['measured_value'] / r['noise_floor']:.0f}x)")
        if extra:
            lines.append(f"    measured: {extra}")
        lines.append(f"    definition: {r['definition']}")
    return "\n".join(lines)
