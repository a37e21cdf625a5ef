"""`brdfx polar|cartesian|sphere|lobe3d`: BRDF Explorer's views, headless."""
from __future__ import annotations

import os
import textwrap

import numpy as np

from ..analysis import references
from ..backends import open_program
from ..brdf import params as P
from ..brdf.file import load_file
from ..errors import BrdfxError
from ..views import framing, geometry, plots
from .common import (add_backend, add_force, add_param, check_precision, finite,
                     param_assignments, positive)


# ---------------------------------------------------------------- shared options

def add_view_options(p, many: bool = True) -> None:
    p.add_argument("files", nargs="+" if many else 1, metavar="FILE",
                   help="analytic .brdf file(s)")
    p.add_argument("--theta-in", type=finite, default=45.0, metavar="DEG",
                   help="incident theta in degrees (default 45)")
    p.add_argument("--phi-in", type=finite, default=45.0, metavar="DEG",
                   help="incident phi in degrees (default 45)")
    add_param(p)
    p.add_argument("--precision", choices=("float32", "float64"), default="float32",
                   help="evaluation precision (default float32, what BRDF Explorer "
                        "computes; float64 needs --backend numpy)")
    add_backend(p)
    p.add_argument("-o", "--output", metavar="OUT",
                   help="image file, .png/.svg/.pdf (default: ./<command>.png)")
    add_force(p, "overwrite OUT even if brdfx did not write it")


def add_frame_options(p) -> None:
    p.add_argument("--view", choices=framing.VIEWS, default=None,
                   help="bx: BRDF Explorer's fixed view (default; unit hemisphere, guide "
                        "lines 2 long); fit: scale to the largest value with theta_V <= "
                        f"{framing.FIT_MAX_THETA_DEG:g} deg (default with --diff)")
    p.add_argument("--max", type=positive, default=None, metavar="R", dest="vmax",
                   help="scale R: values beyond it are clipped (bx: BRDF Explorer's zoom "
                        "x R; fit: the extent); the figure counts the clipped samples")


def add_plot_options(p) -> None:
    add_frame_options(p)
    p.add_argument("--diff", action="store_true",
                   help="two files A B: plot A - B and |A - B| instead of the curves")
    p.add_argument("--log", action="store_true", help="log plot: log10(b + 1)")
    p.add_argument("--ndotl", action="store_true", help="multiply by N.L")
    p.add_argument("--channel", choices=tuple(geometry.MASKS), default="lum",
                   help="plotted value: luminance (0.3, 0.59, 0.11, default) or one "
                        "channel")
    p.add_argument("--reference", action="store_true",
                   help="overlay the float64 reference of each generated file's "
                        "method (dashed) and, for approximations, exact cos^n (dotted)")


def add_commands(sub) -> None:
    p = sub.add_parser("polar", help="BRDF Explorer's polar plot of one or more files",
                       description="The polar lobe plot with BRDF Explorer's geometry: "
                       "V sweeps the plane of incidence in 361 steps of 0.5 deg, the "
                       "incident side on the left.")
    add_view_options(p)
    add_plot_options(p)
    p.set_defaults(func=run_polar, command_name="polar")

    p = sub.add_parser("cartesian", help="value against theta_V in the plane of incidence")
    add_view_options(p)
    add_plot_options(p)
    p.add_argument("--phi-v", type=finite, default=None, metavar="DEG",
                   help="phi of the plotted plane (default: locked to --phi-in)")
    p.set_defaults(func=run_cartesian, command_name="cartesian")

    p = sub.add_parser("sphere", help="BRDF Explorer's lit sphere",
                       description="An orthographic sphere seen from +z lit by a "
                       "directional light from L: pixel = (BRDF * N.L * 2^exposure)^(1/gamma).")
    add_view_options(p)
    p.add_argument("--exposure", type=finite, default=0.0, help="stops (default 0)")
    p.add_argument("--gamma", type=positive, default=2.2, help="display gamma (default 2.2)")
    p.add_argument("--no-ndotl", action="store_true", help="do not multiply by N.L")
    p.add_argument("--no-double-theta", action="store_true",
                   help="light at theta_in, not 2 * theta_in (BRDF Explorer doubles it "
                        "by default)")
    p.add_argument("--size", type=int, default=256,
                   help="pixels per side of each sphere image (default 256); a PNG is "
                        "N*SIZE x SIZE pixels for N files, the names drawn in it from 128 "
                        "pixels up")
    p.set_defaults(func=run_sphere, command_name="sphere")

    p = sub.add_parser("lobe3d", help="the lobe over the hemisphere as a 3D surface")
    add_view_options(p)
    add_frame_options(p)
    p.add_argument("--log", action="store_true", help="log plot: log10(b + 1)")
    p.add_argument("--ndotl", action="store_true", help="multiply by N.L")
    p.add_argument("--channel", choices=tuple(geometry.MASKS), default="lum")
    p.set_defaults(func=run_lobe3d, command_name="lobe3d")



# ---------------------------------------------------------------- loading

def load_programs(paths, backend: str):
    """[(path, BrdfFile, program)]; BrdfxError (exit 2) for a bad file or backend."""
    out = []
    for path in paths:
        bf = load_file(path)
        out.append((path, bf, open_program(path, backend)))
    return out


def prepare(args):
    """Validate options and the output path, load files, apply --param."""
    check_precision(args)
    if not (0.0 <= args.theta_in <= 90.0):
        raise BrdfxError(f"--theta-in {args.theta_in:g}: must be 0 .. 90 degrees")
    if hasattr(args, "vmax"):
        check_frame_options(args)
    out = args.output or f"{args.command_name}.png"
    plots.check_output(out, args.force)
    assignments = param_assignments(args.param)
    loaded = load_programs(args.files, args.backend)
    settings = P.settings_for([bf for _, bf, _ in loaded], assignments)
    return out, loaded, settings


def check_frame_options(args) -> None:
    """--view defaults to bx, or fit with --diff; --diff takes exactly two files."""
    diff = getattr(args, "diff", False)
    if args.view is None:
        args.view = "fit" if diff else "bx"
    framing.check_view(args.view, args.vmax)
    if diff and len(args.files) != 2:
        raise BrdfxError(f"--diff compares exactly two files A B, got {len(args.files)}")
    if diff and args.reference:
        raise BrdfxError("--diff and --reference cannot be combined")


def label_of(path, settings: dict, all_settings) -> str:
    name = os.path.basename(os.fspath(path))
    if len({P.describe(s) for s in all_settings}) > 1 and settings:
        name += f" ({P.describe(settings)})"
    return name


def options_text(args) -> str:
    parts = [f"theta_in={args.theta_in:g}", f"phi_in={args.phi_in:g}"]
    for flag in ("log", "ndotl"):
        if getattr(args, flag, False):
            parts.append(flag)
    if getattr(args, "channel", "lum") != "lum":
        parts.append(f"channel={args.channel}")
    common = {P.describe(s) for s in getattr(args, "_settings", [])}
    if len(common) == 1 and next(iter(common)):
        parts.append(next(iter(common)))
    return ", ".join(parts) + f"; {args.backend} {args.precision}"


def _reference_series(kind, path, bf, settings, curve, args, i):
    """Dashed float64 reference and dotted exact lobe for a generated file."""
    fm = references.file_method(bf)
    if fm is None:
        print(f"note: {path}: no '# method:' header naming a registry method; "
              "no reference drawn")
        return []
    out = []
    L = np.broadcast_to(curve.L, curve.V.shape)
    ref = references.reference_brdf(fm, bf, settings, L, curve.V)
    if ref is None:
        return []
    b = geometry.plotted_value(ref, curve.L, args.channel, args.ndotl, args.log)
    name = os.path.basename(os.fspath(path))
    out.append((b, dict(color=plots.color(i), style="--", width=1.0,
                        label=f"{name}: float64 reference")))
    p = references.defaults(bf)
    p.update(settings)
    shown = fm.shown(p)
    if shown is not None and not shown.exact:
        from .. import lobes
        ex = references.reference_brdf(fm, bf, settings, L, curve.V,
                                       lobe_fn=lobes.reference_exact)
        bx = geometry.plotted_value(ex, curve.L, args.channel, args.ndotl, args.log)
        out.append((bx, dict(color="black", style=":", width=1.2,
                             label=f"{name}: exact cos^n")))
    return out


# ---------------------------------------------------------------- commands

def run_polar(args) -> int:
    out, loaded, settings = prepare(args)
    args._settings = settings
    curves = [geometry.polar_curve(prog, args.theta_in, args.phi_in, s, args.channel,
                                   args.ndotl, args.log, args.precision)
              for (_, _, prog), s in zip(loaded, settings)]
    labels = [label_of(path, s, settings) for (path, _, _), s in zip(loaded, settings)]
    if args.diff:
        series, title, summary = _diff_polar(curves, labels)
    else:
        series, title, summary = [], "polar plot: ", None
        for i, ((path, bf, _), s, c) in enumerate(zip(loaded, settings, curves)):
            series.append(dict(xy=c.xy, label=labels[i], color=plots.color(i)))
            if args.reference:
                for b, style in _reference_series("polar", path, bf, s, c, args, i):
                    xy = np.stack([b * np.cos(c.angle), b * np.sin(c.angle)], -1)
                    series.append(dict(xy=xy, **style))
    fig = plots.new_figure(7.5, 4.8)
    ax = fig.add_axes([0.02, 0.06, 0.96, 0.86])
    frame = plots.polar_axes(ax, series, args.theta_in, title + options_text(args),
                             log=args.log, view=args.view, vmax=args.vmax,
                             least=0.0 if args.diff else 1.0)
    _report(frame, summary)
    print(f"wrote {plots.save(fig, out, args.force)}")
    return 0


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


def _report(frame, summary) -> None:
    if summary:
        print(summary)
    if frame.note():
        print(f"note: {frame.note()}")


def run_cartesian(args) -> int:
    out, loaded, settings = prepare(args)
    args._settings = settings
    x = np.degrees(geometry.cartesian_thetas())
    curves = [geometry.cartesian_curve(prog, args.theta_in, args.phi_in, args.phi_v, s,
                                       args.channel, args.ndotl, args.log, args.precision)
              for (_, _, prog), s in zip(loaded, settings)]
    labels = [label_of(path, s, settings) for (path, _, _), s in zip(loaded, settings)]
    ylabel = ("log10(b + 1)" if args.log else "b") + (" * N.L" if args.ndotl else "")
    phi_v = args.phi_in if args.phi_v is None else args.phi_v
    caption = f"cartesian plot (phi_V={phi_v:g}): " + options_text(args)
    if args.diff:
        return _diff_cartesian(args, out, x, curves, labels, caption)
    series = []
    for i, ((path, bf, _), s, c) in enumerate(zip(loaded, settings, curves)):
        series.append(dict(x=x, y=c.b, label=labels[i], color=plots.color(i)))
        if args.reference:
            for b, style in _reference_series("cartesian", path, bf, s, c, args, i):
                series.append(dict(x=x, y=b, **style))
    fig = plots.new_figure(7.5, 4.5)
    ax = fig.add_subplot(111)
    frame = plots.cartesian_axes(ax, series, args.theta_in, ylabel, caption,
                                 view=args.view, vmax=args.vmax)
    fig.tight_layout()
    _report(frame, None)
    print(f"wrote {plots.save(fig, out, args.force)}")
    return 0


def _diff_cartesian(args, out, x, curves, labels, caption) -> int:
    """A - B (linear, framed) above |A - B| (log scale, so float noise shows too)."""
    d, i, what = _diff_values(curves[0].b, curves[1].b, labels)
    fig = plots.new_figure(7.5, 6.4)
    ax1 = fig.add_axes([0.11, 0.56, 0.85, 0.34])
    ax2 = fig.add_axes([0.11, 0.09, 0.85, 0.34])
    frame = plots.cartesian_axes(ax1, [dict(x=x, y=d, label=what, color=plots.color(0))],
                                 args.theta_in, "A - B", "difference, " + caption,
                                 view=args.view, vmax=args.vmax, signed=True)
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
    _report(frame, summary)
    print(f"wrote {plots.save(fig, out, args.force)}")
    return 0


def light_words(args) -> str:
    """The light direction in words: BRDF Explorer doubles theta by default."""
    if args.no_double_theta:
        return f"light theta {args.theta_in:g}, phi {args.phi_in:g} deg"
    return (f"light theta {2 * args.theta_in:g} deg (theta_in {args.theta_in:g} doubled, "
            f"as BRDF Explorer does), phi {args.phi_in:g}")


def run_sphere(args) -> int:
    if not 8 <= args.size <= 4096:
        raise BrdfxError(f"--size {args.size}: must be 8 .. 4096")
    if args.gamma <= 0:
        raise BrdfxError(f"--gamma {args.gamma:g}: must be > 0")
    out, loaded, settings = prepare(args)
    args._settings = settings
    images, labels = [], []
    for (path, bf, prog), s in zip(loaded, settings):
        sph = geometry.sphere_image(prog, args.theta_in, args.phi_in, s, args.size,
                                    args.exposure, args.gamma, 1.0, not args.no_ndotl,
                                    not args.no_double_theta, args.precision)
        images.append(sph.image)
        labels.append(label_of(path, s, settings))
        if sph.nonfinite:
            print(f"note: {path}: {sph.nonfinite} pixels have a non-finite BRDF value "
                  "(drawn black)")
    words = (f"{light_words(args)}, exposure {args.exposure:g}, gamma {args.gamma:g}"
             + ("" if args.no_ndotl else ", * N.L"))
    light = (f"light theta {args.theta_in:g} deg" if args.no_double_theta else
             f"light theta {2 * args.theta_in:g} deg = 2 x {args.theta_in:g} "
             "(BRDF Explorer's double theta)")
    fig = plots.sphere_figure(images, labels, f"{light}\nphi {args.phi_in:g}, exposure "
                              f"{args.exposure:g}, gamma {args.gamma:g}"
                              + ("" if args.no_ndotl else ", * N.L"))
    print(f"lit sphere: {words}; {args.backend} {args.precision}")
    print(f"wrote {plots.save(fig, out, args.force, dpi=plots.SPHERE_DPI)}")
    return 0


def run_lobe3d(args) -> int:
    out, loaded, settings = prepare(args)
    args._settings = settings
    surfaces = []
    L = None
    tt, _, _ = geometry.hemisphere_grid()
    for i, ((path, bf, prog), s) in enumerate(zip(loaded, settings)):
        pts, _, L = geometry.lobe3d_surface(prog, args.theta_in, args.phi_in, s,
                                            args.channel, args.ndotl, args.log,
                                            precision=args.precision)
        surfaces.append(dict(points=pts, theta_v=np.degrees(tt),
                             label=label_of(path, s, settings), color=plots.color(i)))
    fig = plots.new_figure(7.0, 5.0)
    ax = fig.add_subplot(111, projection="3d")
    frame = plots.lobe3d_axes(ax, surfaces, L, "3D lobe: " + options_text(args),
                              view=args.view, vmax=args.vmax)
    _report(frame, None)
    print(f"wrote {plots.save(fig, out, args.force)}")
    return 0
