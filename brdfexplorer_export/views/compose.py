"""The figures of `brdfx polar|cartesian|sphere|lobe3d`, composed from loaded files.

The command line (cli/views.py) parses options, loads files and prints; everything that
decides what a figure shows lives here. Each function returns a `Composed`: the
matplotlib figure and the lines the command prints (summaries, notes).
"""
from __future__ import annotations

import os
import textwrap
from dataclasses import dataclass, field

import numpy as np

from .. import lobes
from ..analysis import references
from ..brdf import params as P
from . import geometry, plots


@dataclass
class Options:
    """What every view shares (the command's options, by name)."""
    theta_in: float = 45.0
    phi_in: float = 45.0
    channel: str = "lum"
    ndotl: bool = False
    log: bool = False
    precision: str = "float32"
    backend: str = "numpy"
    view: str = "bx"
    vmax: float | None = None
    diff: bool = False
    reference: bool = False
    bare: bool = False


@dataclass
class Item:
    """One loaded file: its path, BrdfFile, program and the --param values for it."""
    path: object
    bf: object
    program: object
    settings: dict


@dataclass
class Composed:
    fig: object
    lines: list = field(default_factory=list)     # what the command prints
    dpi: int = 110


def label_of(item: Item, items) -> str:
    name = os.path.basename(os.fspath(item.path))
    if len({P.describe(i.settings) for i in items}) > 1 and item.settings:
        name += f" ({P.describe(item.settings)})"
    return name


def shown_values(items) -> str:
    """The slider values every file is drawn with, where they agree ('n=100'): a
    common --param, and the effective n (default or --param) when every file with a
    float slider n draws it at one value. Files that differ say so in their labels."""
    same = len({P.describe(i.settings) for i in items}) == 1
    values = dict(items[0].settings) if same and items else {}
    ns = {float(i.settings.get("n", p.default)) for i in items for p in i.bf.parameters
          if p.kind == "float" and p.name == "n"}
    if len(ns) == 1 and "n" not in values:
        values = {"n": ns.pop(), **values}
    return P.describe(values)


def options_text(opts: Options, items) -> str:
    parts = [f"theta_in={opts.theta_in:g}", f"phi_in={opts.phi_in:g}"]
    parts += [flag for flag in ("log", "ndotl") if getattr(opts, flag)]
    if opts.channel != "lum":
        parts.append(f"channel={opts.channel}")
    values = shown_values(items)
    if values:
        parts.append(values)
    return ", ".join(parts) + f"; {opts.backend} {opts.precision}"


def _color(opts: Options, i: int):
    return plots.bx_color(i) if opts.view == "bx" else plots.color(i)


def _reference_series(item: Item, curve, opts: Options, i: int, lines: list):
    """Dashed float64 reference and dotted exact lobe for a generated file."""
    fm = references.file_method(item.bf)
    if fm is None:
        lines.append(f"note: {item.path}: no '# method:' header naming a registry "
                     "method; no reference drawn")
        return []
    L = np.broadcast_to(curve.L, curve.V.shape)
    ref = references.reference_brdf(fm, item.bf, item.settings, L, curve.V)
    if ref is None:
        return []
    b = geometry.plotted_value(ref, curve.L, opts.channel, opts.ndotl, opts.log)
    name = os.path.basename(os.fspath(item.path))
    out = [(b, dict(color=_color(opts, i), style="--", width=1.0,
                    label=f"{name}: float64 reference"))]
    p = references.defaults(item.bf)
    p.update(item.settings)
    shown = fm.shown(p)
    if shown is not None and not shown.exact:
        ex = references.reference_brdf(fm, item.bf, item.settings, L, curve.V,
                                       lobe_fn=lobes.reference_exact)
        bx = geometry.plotted_value(ex, curve.L, opts.channel, opts.ndotl, opts.log)
        out.append((bx, dict(color="black", style=":", width=1.2,
                             label=f"{name}: exact cos^n")))
    return out


def _frame_lines(frame, summary=None) -> list:
    out = [summary] if summary else []
    if frame.note():
        out.append(f"note: {frame.note()}")
    return out


# ---------------------------------------------------------------- polar

def polar(items, opts: Options) -> Composed:
    curves = [geometry.polar_curve(i.program, opts.theta_in, opts.phi_in, i.settings,
                                   opts.channel, opts.ndotl, opts.log, opts.precision)
              for i in items]
    labels = [label_of(i, items) for i in items]
    lines = []
    if opts.diff:
        series, title, summary = _diff_polar(curves, labels)
    else:
        series, title, summary = [], "polar plot: ", None
        for k, (item, c) in enumerate(zip(items, curves)):
            series.append(dict(xy=c.xy, label=labels[k], color=_color(opts, k)))
            if opts.reference:
                for b, style in _reference_series(item, c, opts, k, lines):
                    xy = np.stack([b * np.cos(c.angle), b * np.sin(c.angle)], -1)
                    series.append(dict(xy=xy, **style))
    if opts.bare:       # the plot area alone, BRDF Explorer's widget size
        fig = plots.new_figure(5.12, 3.0, dpi=100)
        ax = fig.add_axes([0, 0, 1, 1])
    else:
        fig = plots.new_figure(7.5, 5.4, dpi=110)
        ax = fig.add_axes([0.02, 0.2, 0.96, 0.72])
    frame = plots.polar_axes(ax, series, opts.theta_in,
                             None if opts.bare else title + options_text(opts, items),
                             log=opts.log, view=opts.view, vmax=opts.vmax,
                             note=not opts.bare, least=0.0 if opts.diff else 1.0,
                             legend=not opts.bare, scale_mark=not opts.bare)
    return Composed(fig, lines + _frame_lines(frame, summary), 100 if opts.bare else 110)


def _diff_values(b_a, b_b, labels):
    d = np.asarray(b_a, dtype=np.float64) - np.asarray(b_b, dtype=np.float64)
    i = int(np.nanargmax(np.abs(d))) if np.isfinite(d).any() else 0
    return d, i, f"A - B with A = {labels[0]}, B = {labels[1]}"


def _diff_polar(curves, labels):
    """|A - B| as the radius, solid where A > B and dashed where A < B."""
    d, i, what = _diff_values(curves[0].b, curves[1].b, labels)
    ang = curves[0].angle
    r = np.abs(d)
    series = []
    for sign, style, name in ((1, "-", "A > B"), (-1, "--", "A < B")):
        rr = np.where(np.sign(d) == sign, r, np.nan)
        series.append(dict(xy=np.stack([rr * np.cos(ang), rr * np.sin(ang)], -1),
                           label=f"|A - B| where {name}", style=style,
                           color=plots.color(0 if sign > 0 else 1)))
    y = np.degrees(ang[i]) - 90.0           # > 0: V on the incident side
    summary = (f"{what}: max |A - B| = {abs(d[i]):.3g} with V {abs(y):.1f} deg from N on "
               f"the {'incident' if y > 0 else 'mirror'} side (A - B = {d[i]:+.3g})")
    return series, f"polar |A - B| ({what}): ", summary


# ---------------------------------------------------------------- cartesian

def cartesian(items, opts: Options, phi_v: float | None = None) -> Composed:
    x = np.degrees(geometry.cartesian_thetas())
    curves = [geometry.cartesian_curve(i.program, opts.theta_in, opts.phi_in, phi_v,
                                       i.settings, opts.channel, opts.ndotl, opts.log,
                                       opts.precision) for i in items]
    labels = [label_of(i, items) for i in items]
    ylabel = ("log10(b + 1)" if opts.log else "b") + (" * N.L" if opts.ndotl else "")
    shown_phi = opts.phi_in if phi_v is None else phi_v
    caption = f"cartesian plot (phi_V={shown_phi:g}): " + options_text(opts, items)
    if opts.diff:
        return _diff_cartesian(opts, x, curves, labels, caption)
    series, lines = [], []
    for k, (item, c) in enumerate(zip(items, curves)):
        series.append(dict(x=x, y=c.b, label=labels[k], color=plots.color(k)))
        if opts.reference:
            for b, style in _reference_series(item, c, opts, k, lines):
                series.append(dict(x=x, y=b, **style))
    fig = plots.new_figure(7.5, 4.5)
    ax = fig.add_subplot(111)
    frame = plots.cartesian_axes(ax, series, opts.theta_in, ylabel, caption,
                                 view=opts.view, vmax=opts.vmax)
    fig.tight_layout()
    return Composed(fig, lines + _frame_lines(frame))


def _diff_cartesian(opts, x, curves, labels, caption) -> Composed:
    """A - B (linear, framed) above |A - B| (log scale, so float noise shows too)."""
    d, i, what = _diff_values(curves[0].b, curves[1].b, labels)
    fig = plots.new_figure(7.5, 6.4)
    ax1 = fig.add_axes([0.11, 0.56, 0.85, 0.34])
    ax2 = fig.add_axes([0.11, 0.09, 0.85, 0.34])
    frame = plots.cartesian_axes(ax1, [dict(x=x, y=d, label=what, color=plots.color(0))],
                                 opts.theta_in, "A - B", "difference, " + caption,
                                 view=opts.view, vmax=opts.vmax, signed=True)
    ax1.set_xlabel("")
    absd = np.abs(d)
    shown = np.where(absd > 0, absd, np.nan)
    ax2.semilogy(x, shown, color=plots.color(1), lw=1.4, label="|A - B| (zeros not drawn)")
    ax2.set_xlim(-90, 90)
    ax2.set_xticks([-90, -45, 0, 45, 90])
    ax2.set_xlabel("theta_V (degrees; + = mirror side)")
    ax2.set_ylabel("|A - B|")
    ax2.grid(alpha=0.3, which="both")
    ax2.legend(fontsize=8, frameon=False)
    summary = (f"{what}: max |A - B| = {absd[i]:.3g} at theta_V = {x[i]:+.1f} deg "
               f"(A - B = {d[i]:+.3g}); equal at {int((d == 0).sum())} of {d.size} samples")
    ax2.set_title(textwrap.fill(summary, 110), fontsize=8)
    return Composed(fig, _frame_lines(frame, summary))


# ---------------------------------------------------------------- lit sphere

def light_words(theta_in: float, phi_in: float, double_theta: bool) -> str:
    """The light direction in words: BRDF Explorer doubles theta by default."""
    if not double_theta:
        return f"light theta {theta_in:g}, phi {phi_in:g} deg"
    return (f"light theta {2 * theta_in:g} deg (theta_in {theta_in:g} doubled, "
            f"as BRDF Explorer does), phi {phi_in:g}")


def sphere(items, opts: Options, size: int = 256, exposure: float = 0.0,
           gamma: float = 2.2, ndotl: bool = True, double_theta: bool = True) -> Composed:
    images, labels, lines = [], [], []
    for item in items:
        sph = geometry.sphere_image(item.program, opts.theta_in, opts.phi_in,
                                    item.settings, size, exposure, gamma, 1.0, ndotl,
                                    double_theta, opts.precision)
        images.append(sph.image)
        labels.append(label_of(item, items))
        if sph.nonfinite:
            lines.append(f"note: {item.path}: {sph.nonfinite} pixels have a non-finite "
                         "BRDF value (drawn black)")
    words = (f"{light_words(opts.theta_in, opts.phi_in, double_theta)}, exposure "
             f"{exposure:g}, gamma {gamma:g}" + ("" if not ndotl else ", * N.L"))
    light = (f"light theta {2 * opts.theta_in:g} deg = 2 x {opts.theta_in:g} "
             "(BRDF Explorer's double theta)" if double_theta else
             f"light theta {opts.theta_in:g} deg")
    fig = plots.sphere_figure(images, labels, f"{light}\nphi {opts.phi_in:g}, exposure "
                              f"{exposure:g}, gamma {gamma:g}" + (", * N.L" if ndotl else ""))
    lines.insert(0, f"lit sphere: {words}; {opts.backend} {opts.precision}")
    return Composed(fig, lines, plots.SPHERE_DPI)


# ---------------------------------------------------------------- 3D lobe

def lobe3d(items, opts: Options) -> Composed:
    surfaces = []
    L = None
    tt, _, _ = geometry.hemisphere_grid()
    for k, item in enumerate(items):
        pts, _, L = geometry.lobe3d_surface(item.program, opts.theta_in, opts.phi_in,
                                            item.settings, opts.channel, opts.ndotl,
                                            opts.log, precision=opts.precision)
        surfaces.append(dict(points=pts, theta_v=np.degrees(tt),
                             label=label_of(item, items), color=plots.color(k)))
    fig = plots.new_figure(9.0, 7.0)
    ax = fig.add_axes([0.0, 0.05, 1.0, 0.86], projection="3d")
    frame = plots.lobe3d_axes(ax, surfaces, L, "3D lobe: " + options_text(opts, items),
                              view=opts.view, vmax=opts.vmax)
    return Composed(fig, _frame_lines(frame))
