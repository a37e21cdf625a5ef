"""The paper's Figures 2-5 and a Figure 6 panel regenerated, and Figures 7-8 (`brdfx figures`).

Each curve is the exported .brdf file evaluated in float32 (solid) with the float64
reference of the same method drawn over it (thin dashed); x is the angle between N and
H in degrees (c = cos x). Every figure carries a caption line with the numbers it shows,
and `figures()` returns those lines.
"""
from __future__ import annotations

import os

import numpy as np

from ..lobes import closed_forms
from .. import lobes
from ..analysis import measure
from . import plots
from ..analysis import references
from . import geometry
from .. import outputs

N_FIG = 25.0
FIG2_TOP = 1.6            # Figure 2's y range ends here; the cubic's rise beyond is marked
DIFF_GAIN = 16            # difference panels: 1/255 -> 16/255 (16 levels of 255 are white)
THETA_IN = 45.0
X_DEG = np.linspace(0.0, 90.0, 1801)
NUMBERS = (2, 3, 4, 5, 6, 7, 8)
TITLES = ("2: the cubic at n = 25", "3: the cubic's error against n",
          "4: the cubic's artifact below q", "5: f and g at n = 25",
          "6: gg in BRDF Explorer's views", "7: every method's error against n",
          "8: octave_power in BRDF Explorer's views")
NAMES = ("figure2_cubic_n25", "figure3_cubic_error_vs_n", "figure4_cubic_artifact",
         "figure5_f_and_g_n25", "figure6_gg_in_brdf_explorer",
         "figure7_every_method_error_vs_n", "figure8_octave_power_in_brdf_explorer")


def _axes_lobe(ax, title):
    ax.set_xlim(0, 90)
    ax.set_xlabel("x = angle between N and H (degrees)")
    ax.set_ylabel("value")
    ax.grid(alpha=0.3)
    ax.set_title(title, fontsize=9)


def _t_deg(n):
    q, _ = closed_forms.half_point(n)
    return float(np.degrees(np.arccos(q)))


def figure2(src, path, force):
    c = np.cos(np.radians(X_DEG))
    f32, f64 = measure.lobe_curve(src, "paper_cubic", N_FIG, c)
    exact = lobes.reference_exact(c, N_FIG)
    t = _t_deg(N_FIG)
    epi = X_DEG <= t
    rel = np.max(np.abs(f32[epi] - exact[epi]) / exact[epi])
    tail = ~epi
    jmax = int(np.argmax(f32[tail]))
    top, x_top = float(f32[tail][jmax]), float(X_DEG[tail][jmax])
    rising = X_DEG[tail][np.argmax(np.diff(f32[tail]) > 0)]
    fig = plots.new_figure(7, 4.6)
    ax = fig.add_axes([0.1, 0.2, 0.86, 0.72])
    ax.axvspan(t, 90, color="0.93", zorder=0)
    ax.plot(X_DEG, exact, color="black", lw=2, label=f"cos^n x, n = {N_FIG:g}")
    ax.plot(X_DEG, f32, color=plots.color(0), lw=1.6,
            label="cubic f: paper_cubic.brdf (float32)")
    ax.plot(X_DEG, f64, color="black", lw=0.7, ls=(0, (3, 3)), label="cubic f: float64 reference")
    ax.axvline(t, color="0.4", lw=0.8, ls=":")
    ax.axhline(0.5, color="0.4", lw=0.8, ls=":")
    ax.axhline(0, color="black", lw=0.6)
    ax.set_ylim(-0.05, FIG2_TOP)
    ax.text(t + 1, 1.0, f"t = {t:.2f} deg\n(cos^n = 0.5)", fontsize=8)
    ax.annotate(f"off scale: f rises to {top:.1f}\nat x = {x_top:.1f} deg",
                xy=(x_top, FIG2_TOP), xytext=(x_top - 30, 1.36), fontsize=8,
                annotation_clip=False, arrowprops=dict(arrowstyle="->", lw=0.8))
    ax.text(70, 0.55, "attenuation zone", fontsize=8, color="0.35", ha="center")
    # the red line at x = 90 deg is f coming back from off scale to f(c = 0) = 0
    back = float(X_DEG[tail][len(X_DEG[tail]) - 1 - int(np.argmax(f32[tail][::-1] > FIG2_TOP))])
    ax.annotate(f"f falls back from off scale\nto {f32[-1]:.2g} at x = 90 deg",
                xy=(back + 0.3, 0.75), xytext=(back - 25, 0.75), fontsize=8,
                color=plots.color(0), va="center",
                arrowprops=dict(arrowstyle="->", lw=0.8, color=plots.color(0)))
    _axes_lobe(ax, "Figure 2: the cubic approximation of cos^n x for n = 25")
    ax.legend(fontsize=8, loc="upper right", bbox_to_anchor=(1.0, 0.8))
    caption = (f"Figure 2 (n = 25): epicenter x <= t = {t:.2f} deg, max relative error "
               f"{100 * rel:.3f} %; beyond t the cubic turns upward at x = {rising:.1f} deg "
               f"and rises to {top:.2f} at x = {x_top:.1f} deg (cos^n there: "
               f"{exact[tail][jmax]:.1e})")
    plots.footer(fig, caption)
    plots.save(fig, path, force)
    return caption


def figure3(src, path, force):
    s = measure.epicenter_sweep(src, "paper_cubic")
    bound = 0.67
    upto32 = measure.largest_n_holding(s.ns, 100 * s.rel32, bound)
    fig = plots.new_figure(7, 6)
    ax1 = fig.add_axes([0.11, 0.57, 0.85, 0.36])
    ax2 = fig.add_axes([0.11, 0.13, 0.85, 0.34])
    ax1.plot(s.ns, 100 * s.rel32, color=plots.color(0), lw=1.6,
             label="paper_cubic.brdf (float32)")
    ax1.plot(s.ns, 100 * s.rel64, color="black", lw=0.8, ls="--", label="float64 reference")
    ax1.axhline(bound, color="0.4", ls=":", lw=1, label="paper: 0.67 %")
    ax1.set_ylabel("max relative error (%)")
    ax1.set_title("Figure 3: maximum relative and absolute error of the cubic in the "
                  "epicenter (cos^n >= 0.5)", fontsize=9)
    ax1.legend(fontsize=8, loc="lower right")
    ax2.plot(s.ns, s.abs32, color=plots.color(1), lw=1.6, label="paper_cubic.brdf (float32)")
    ax2.plot(s.ns, s.abs64, color="black", lw=0.8, ls="--", label="float64 reference")
    ax2.axhline(1 / 255, color="0.4", ls=":", lw=1, label="1/255")
    ax2.set_ylabel("max absolute error")
    ax2.set_xlabel("n")
    ax2.legend(fontsize=8, loc="lower right")
    for ax in (ax1, ax2):
        ax.set_xlim(1, 256)
        ax.grid(alpha=0.3)
    i = int(np.argmax(s.rel32))
    caption = (f"Figure 3 (n = 1 .. 256): max relative error {100 * s.rel32[i]:.3f} % "
               f"(float64 {100 * s.rel64.max():.3f} %) at n = {s.ns[i]:g}; <= 0.67 % only "
               f"up to n = {upto32:g}; max absolute error {s.abs32.max():.4f} "
               f"(float64 {s.abs64.max():.4f})")
    plots.footer(fig, caption)
    plots.save(fig, path, force)
    return caption


def _polar_series(src, stems, params, theta_in=THETA_IN):
    series, curves = [], []
    for i, stem in enumerate(stems):
        bf, prog = src.file(stem)
        p = {k: v for k, v in params.items() if any(q.name == k for q in bf.parameters)}
        c = geometry.polar_curve(prog, theta_in, 45.0, p)
        series.append(dict(xy=c.xy, label=f"{stem}.brdf", color=plots.color(i)))
        curves.append(c)
    return series, curves


N_DIP = 2.59      # where the exact cubic's dip below zero is deepest (2 < n < 3)


def figure4(src, path, force):
    c = np.cos(np.radians(X_DEG))
    fig = plots.new_figure(12, 4.4)
    # (a) n = 25: far below the inflection point the cubic rises again
    ax = fig.add_axes([0.05, 0.2, 0.28, 0.68])
    f32, f64 = measure.lobe_curve(src, "paper_cubic", N_FIG, c)
    ex = lobes.reference_exact(c, N_FIG)
    j = int(np.argmax(f32))
    ax.plot(X_DEG, ex, color="black", lw=2, label="cos^n x")
    ax.plot(X_DEG, f32, color=plots.color(0), lw=1.6, label="f: paper_cubic.brdf")
    ax.plot(X_DEG, f64, color="black", lw=0.7, ls=(0, (3, 3)))
    ax.axvline(_t_deg(N_FIG), color="0.4", lw=0.8, ls=":")
    _axes_lobe(ax, f"(a) n = {N_FIG:g}: f below t rises to {f32[j]:.1f}")
    ax.legend(fontsize=8, loc="upper right")
    # (b) 2 < n < 3: the exact cubic dips below zero; the table file interpolates
    ax = fig.add_axes([0.39, 0.2, 0.27, 0.68])
    d32, d64 = measure.lobe_curve(src, "paper_cubic", N_DIP, c)
    exd = lobes.reference_exact(c, N_DIP)
    k64, k32 = int(np.argmin(d64)), int(np.argmin(d32))
    ax.fill_between(X_DEG, -1, 0, color="#fde0dd", zorder=0)
    ax.plot(X_DEG, exd, color="black", lw=2, label="cos^n x")
    ax.plot(X_DEG, d64, color=plots.color(1), lw=1.6, label="f: float64 reference")
    ax.plot(X_DEG, d32, color=plots.color(0), lw=1.2, ls="--",
            label="f: paper_cubic.brdf (table, interpolated)")
    ax.axhline(0, color="black", lw=0.6)
    ax.set_ylim(-0.01, 0.06)
    ax.set_xlim(60, 90)
    ax.set_xlabel("x (degrees)")
    ax.grid(alpha=0.3)
    ax.set_title(f"(b) n = {N_DIP:g}: f dips to {d64[k64]:.4f}", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    # (c) what BRDF Explorer's polar plot shows at n = 25
    series, curves = _polar_series(src, ("paper_cubic", "blinn_phong"), {"n": N_FIG})
    ax2 = fig.add_axes([0.69, 0.2, 0.30, 0.68])
    frame = plots.polar_axes(ax2, series, THETA_IN, "(c) polar plot, n = 25, theta_in "
                             "= 45 (file defaults),\nBRDF Explorer's fixed view",
                             note=False)
    clipped = frame.clipped.get("paper_cubic.brdf", 0)
    caption = (f"Figure 4: below t the cubic is unusable: at n = {N_FIG:g} it rises to "
               f"{f32[j]:.2f} at x = {X_DEG[j]:.1f} deg (cos^n: {ex[j]:.1e}); for 2 < n < 3 "
               f"it goes negative (float64 min {d64[k64]:.4f} at x = {X_DEG[k64]:.1f} deg, "
               f"n = {N_DIP:g}; the table file, interpolating n, gives {d32[k32]:.4f}); the "
               f"polar lobe of paper_cubic.brdf at n = 25 peaks at {curves[0].b.max():.2f} "
               f"vs {curves[1].b.max():.2f} exact ({clipped} of its 361 samples lie "
               "beyond the fixed view's frame)")
    plots.footer(fig, caption)
    plots.save(fig, path, force)
    return caption


def figure5(src, path, force):
    c = np.cos(np.radians(X_DEG))
    n = N_FIG
    f32, _ = measure.lobe_curve(src, "paper_cubic", n, c)
    g32, _ = measure.lobe_curve(src, "paper_rational", n, c)
    gg32, gg64 = measure.lobe_curve(src, "paper_combined", n, c)
    exact = lobes.reference_exact(c, n)
    t = _t_deg(n)
    epi = X_DEG <= t
    fig = plots.new_figure(7, 4.6)
    ax = fig.add_axes([0.1, 0.2, 0.86, 0.72])
    ax.axvspan(t, 90, color="0.93", zorder=0)
    ax.plot(X_DEG, exact, color="black", lw=2.2, label="cos^n x")
    ax.plot(X_DEG[epi], f32[epi], color=plots.color(0), lw=1.6, label="f (cubic), epicenter")
    ax.plot(X_DEG[~epi], f32[~epi], color=plots.color(0), lw=0.8, ls="--")
    ax.plot(X_DEG[~epi], g32[~epi], color=plots.color(1), lw=1.6, label="g = c / (a - b c), tail")
    ax.plot(X_DEG[epi], g32[epi], color=plots.color(1), lw=0.8, ls="--")
    # gg is f in the epicenter and g in the tail: drawn as a wide band under them,
    # or it would vanish beneath the two curves it is made of
    ax.plot(X_DEG, gg32, color=plots.color(2), lw=7, alpha=0.35, zorder=1.5,
            solid_capstyle="butt", label="gg: paper_combined.brdf (wide band: f, then g)")
    ax.axvline(t, color="0.4", lw=0.8, ls=":")
    ax.axhline(0, color="black", lw=0.6)
    ax.set_ylim(-0.1, 1.02)
    _axes_lobe(ax, "Figure 5: f and g for n = 25 (solid where each is used)")
    ax.legend(fontsize=8, loc="upper right")
    bands = measure.band_sweep(src, "paper_rational")
    rel_f = np.max(np.abs(f32[epi] - exact[epi]) / exact[epi])
    band_txt = ", ".join(f"{lo:g}..{hi:g}: {100 * bands[(b, 'exact')].rel32[24]:.2f} %"
                         for b, (lo, hi) in measure.BANDS.items())
    caption = (f"Figure 5 (n = 25): f max rel. error {100 * rel_f:.3f} % (epicenter); g max "
               f"rel. error in cos^n bands {band_txt}; gg max abs. error over the lobe "
               f"{np.max(np.abs(gg32 - exact)):.4f} (float64 {np.max(np.abs(gg64 - exact)):.4f})")
    plots.footer(fig, caption)
    plots.save(fig, path, force)
    return caption


def figure6(src, path, force):
    return _explorer_panel(src, path, force, "paper_combined", "Figure 6 panel: gg")


def _explorer_panel(src, path, force, stem, what):
    """Polar plot and lit sphere of one file against exact Blinn-Phong (Figure 6)."""
    stems = (stem, "blinn_phong")
    params = {"n": N_FIG}
    series, curves = _polar_series(src, stems, params)
    # the exact lobe wide and pale underneath, the file on top: where they agree
    # (octave_power) both stay visible
    exact = dict(series[1], color="#9ecae1", width=6.0,
                 label="blinn_phong.brdf (exact; wide, underneath)")
    fig = plots.new_figure(11, 3.5)
    ax = fig.add_axes([0.005, 0.27, 0.43, 0.66])
    plots.polar_axes(ax, [exact, series[0]], THETA_IN, "polar plot: n = 25, theta_in = "
                     "phi_in = 45, file defaults (divide_by_NdotL on)", note=False)
    images = []
    for i, stem in enumerate(stems):
        bf, prog = src.file(stem)
        img, _, inside = geometry.sphere_image(prog, THETA_IN, 45.0, params, size=200)
        images.append(img)
        a = fig.add_axes([0.445 + 0.185 * i, 0.12, 0.175, 0.72])
        plots.sphere_axes(a, img, f"{stem}.brdf")
    levels = np.abs(geometry.to_8bit(images[0]).astype(int)
                    - geometry.to_8bit(images[1]).astype(int))
    d8 = levels.max()
    a = fig.add_axes([0.445 + 0.185 * 2, 0.12, 0.175, 0.72])
    title = (f"8-bit |difference| x {DIFF_GAIN}\n(white: >= {-(-255 // DIFF_GAIN)} "
             "levels of 255)" if d8 else
             "8-bit |difference|: 0 at every pixel\n(below 1/255 everywhere)")
    plots.sphere_axes(a, np.clip(levels * DIFF_GAIN / 255.0, 0, 1), title)
    fig.text(0.72, 0.93, "lit sphere (BRDF Explorer defaults: double theta, * N.L, "
             "gamma 2.2)", ha="center", fontsize=8)
    db = np.max(np.abs(curves[0].b - curves[1].b))
    peak = float(np.max(curves[1].b))
    caption = (f"{what} vs exact Blinn-Phong, n = 25, theta_in = 45: polar max "
               f"|difference| {db:.2g} (peak {peak:.4f}, {100 * db / peak:.2g} %); lit "
               f"sphere max pixel difference {d8:.0f}/255")
    plots.footer(fig, caption)
    plots.save(fig, path, force)
    return caption


LINE_STYLES = ("-", "--", "-.", ":")   # a 2nd, 3rd ... cycle of the colours: no two alike
FIG7_N = np.unique(np.round(np.geomspace(1.0, 256.0, 40), 2))


def figure7(src, path, force):
    """Beyond the paper: every approximation of the registry, as Figure 3 shows the
    cubic, with the lobe-wide absolute error beside the epicenter's relative error."""
    rows = []
    for m in lobes.METHODS:
        if m.baseline:
            continue
        bf, prog = src.file(m.name)
        rel, ab = [], []
        for n in FIG7_N:
            c = np.unique(np.concatenate([np.linspace(0.0, 1.0, 801), measure.epicenter_c(n)]))
            v, seen = references.file_lobe(prog, bf, c, n)
            exact = lobes.reference_exact(seen, n)
            epi = exact >= 0.5
            rel.append(np.max(np.abs(v - exact)[epi] / exact[epi]))
            ab.append(np.max(np.abs(v - exact)))
        rows.append((m.name, np.array(rel), np.array(ab)))
    fig = plots.new_figure(8, 6.4)
    ax1 = fig.add_axes([0.1, 0.57, 0.62, 0.36])
    ax2 = fig.add_axes([0.1, 0.12, 0.62, 0.36])
    for i, (name, rel, ab) in enumerate(rows):
        kw = dict(color=plots.color(i), ls=LINE_STYLES[i // len(plots.COLORS)],
                  lw=2.2 if name == "octave_power" else 1.2, label=f"{name}.brdf")
        ax1.semilogy(FIG7_N, np.maximum(rel, 1e-9), **kw)
        ax2.semilogy(FIG7_N, np.maximum(ab, 1e-9), **kw)
    ax1.axhline(2e-4, color="0.4", ls=":", lw=1, label="threshold 0.02 % (relative)")
    ax2.axhline(0.5 / 255, color="0.4", ls="--", lw=1,
                label="threshold 0.5/255 (absolute)")
    ax1.set_ylabel("max relative error, epicenter")
    ax2.set_ylabel("max absolute error, lobe")
    ax2.set_xlabel("n")
    ax1.set_title("Figure 7: every method of the registry, float32 through its exported "
                  "file", fontsize=9)
    for ax in (ax1, ax2):
        ax.set_xscale("log")
        ax.set_xlim(1, 256)
        ax.grid(alpha=0.3, which="both")
    ax1.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax2.legend(handles=[ax2.get_lines()[-1]], fontsize=7, loc="upper left",
               bbox_to_anchor=(1.01, 1.0))
    best = min((r for r in rows if not lobes.get(r[0]).exact), key=lambda r: r[2].max())
    gg = next(r for r in rows if r[0] == "paper_combined")
    caption = (f"Figure 7 (n = 1 .. 256, {len(FIG7_N)} n): best approximation {best[0]} "
               f"(max {best[2].max():.1e} abs, {100 * best[1].max():.4f} % rel); gg max "
               f"{gg[2].max():.3f} abs, {100 * gg[1].max():.3f} % rel")
    plots.footer(fig, caption)
    plots.save(fig, path, force)
    return caption


def figure8(src, path, force):
    return _explorer_panel(src, path, force, "octave_power",
                           "Figure 8 (the Figure 6 panel for this project's octave_power):")


FIGURES = (figure2, figure3, figure4, figure5, figure6, figure7, figure8)


def figures(src, folder, fmt="png", plan=None) -> list[str]:
    """Write every figure into folder (outputs.Plan: checked first, atomic); returns
    the caption lines."""
    plan = plan or outputs.Plan()
    plan.folder(folder)
    paths = [os.path.join(folder, f"{name}.{fmt}") for name in NAMES]
    for p in paths:           # refuse before drawing anything
        plots.check_output(p, plan.force)
    plan.check(*paths)
    ident = src.identity()
    if ident is None:      # not a pure function of the files (the GL backend): drawn here
        captions = [fn(src, p, plan.force) for fn, p in zip(FIGURES, paths)]
    else:                  # drawn side by side, or as drawn before from the same files
        d = plots.Drawings(plan.force)
        for fn, name, p in zip(FIGURES, NAMES, paths):
            d.picture(("figure", name, ident), p, lambda fn=fn, p=p: fn(src, p, plan.force))
        captions = d.run()
    return [c + f" [{p}]" for c, p in zip(captions, paths)]
