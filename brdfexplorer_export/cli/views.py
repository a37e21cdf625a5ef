"""`brdfx polar|cartesian|sphere|lobe3d`: BRDF Explorer's views, headless."""
from __future__ import annotations

from ..backends import open_program
from ..brdf import params as P
from ..errors import BrdfxError
from ..views import compose, framing, geometry, plots
from .common import (EXPOSURE, GAMMA, SCALE, SIZE, add_backend, add_force, add_param,
                     angle, check_precision, param_assignments)


# ---------------------------------------------------------------- shared options

def add_view_options(p, many: bool = True) -> None:
    p.add_argument("files", nargs="+" if many else 1, metavar="FILE",
                   help="analytic .brdf file(s)")
    p.add_argument("--theta-in", type=angle, default=45.0, metavar="DEG",
                   help=f"incident theta in degrees, in {angle.range} (default 45)")
    p.add_argument("--phi-in", type=angle, default=45.0, metavar="DEG",
                   help=f"incident phi in degrees, in {angle.range} (default 45)")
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
    p.add_argument("--max", type=SCALE, default=None, metavar="R", dest="vmax",
                   help=f"scale R, in {SCALE.range}: values beyond it are clipped (bx: BRDF Explorer's zoom "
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
    p.add_argument("--bare", action="store_true",
                   help="the plot area alone, 512 x 300 pixels like BRDF Explorer's "
                        "widget: no title, legend or footer")
    p.set_defaults(func=run_polar, command_name="polar")

    p = sub.add_parser("cartesian", help="value against theta_V in the plane of incidence")
    add_view_options(p)
    add_plot_options(p)
    p.add_argument("--phi-v", type=angle, default=None, metavar="DEG",
                   help=f"phi of the plotted plane, in {angle.range} (default: locked to "
                   "--phi-in)")
    p.set_defaults(func=run_cartesian, command_name="cartesian")

    p = sub.add_parser("sphere", help="BRDF Explorer's lit sphere",
                       description="An orthographic sphere seen from +z lit by a "
                       "directional light from L: pixel = (BRDF * N.L * 2^exposure)^(1/gamma).")
    add_view_options(p)
    p.add_argument("--exposure", type=EXPOSURE, default=0.0,
                   help=f"stops, in {EXPOSURE.range} (default 0)")
    p.add_argument("--gamma", type=GAMMA, default=2.2,
                   help=f"display gamma, in {GAMMA.range} (default 2.2)")
    p.add_argument("--no-ndotl", action="store_true", help="do not multiply by N.L")
    p.add_argument("--no-double-theta", action="store_true",
                   help="light at theta_in, not 2 * theta_in (BRDF Explorer doubles it "
                        "by default)")
    p.add_argument("--size", type=SIZE, default=256,
                   help=f"pixels per side of each sphere image, in {SIZE.range} (default "
                   "256); a PNG is "
                        "N*SIZE pixels wide for N files and SIZE high, plus bands above "
                        "and below with the names and settings from 128 pixels up")
    p.set_defaults(func=run_sphere, command_name="sphere")

    p = sub.add_parser("lobe3d", help="the lobe over the hemisphere as a 3D surface")
    add_view_options(p)
    add_frame_options(p)
    p.add_argument("--log", action="store_true", help="log plot: log10(b + 1)")
    p.add_argument("--ndotl", action="store_true", help="multiply by N.L")
    p.add_argument("--channel", choices=tuple(geometry.MASKS), default="lum")
    p.set_defaults(func=run_lobe3d, command_name="lobe3d")



# ---------------------------------------------------------------- loading

def prepare(args):
    """Validate options and the output path, load files, apply --param:
    (output path, [compose.Item], compose.Options)."""
    check_precision(args)
    if not (0.0 <= args.theta_in <= 90.0):
        raise BrdfxError(f"--theta-in {args.theta_in:g}: must be 0 .. 90 degrees")
    if hasattr(args, "vmax"):
        check_frame_options(args)
    out = args.output or f"{args.command_name}.png"
    plots.check_output(out, args.force)
    assignments = param_assignments(args.param)
    loaded = [(path, prog.file, prog) for path, prog in
              ((p, open_program(p, args.backend)) for p in args.files)]   # read once
    settings = P.settings_for([bf for _, bf, _ in loaded], assignments)
    items = [compose.Item(path, bf, prog, s) for (path, bf, prog), s in zip(loaded, settings)]
    opts = compose.Options(**{k: getattr(args, k) for k in (
        "theta_in", "phi_in", "channel", "ndotl", "log", "precision", "backend", "view",
        "vmax", "diff", "reference", "bare") if hasattr(args, k)})
    return out, items, opts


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


def finish(composed: compose.Composed, out, force: bool) -> int:
    for line in composed.lines:
        print(line)
    print(f"wrote {plots.save(composed.fig, out, force, dpi=composed.dpi)}")
    return 0


# ---------------------------------------------------------------- commands

def run_polar(args) -> int:
    out, items, opts = prepare(args)
    return finish(compose.polar(items, opts), out, args.force)


def run_cartesian(args) -> int:
    out, items, opts = prepare(args)
    return finish(compose.cartesian(items, opts, args.phi_v), out, args.force)


def run_sphere(args) -> int:
    if not 8 <= args.size <= 4096:
        raise BrdfxError(f"--size {args.size}: must be 8 .. 4096")
    if args.gamma <= 0:
        raise BrdfxError(f"--gamma {args.gamma:g}: must be > 0")
    out, items, opts = prepare(args)
    return finish(compose.sphere(items, opts, args.size, args.exposure, args.gamma,
                                 not args.no_ndotl, not args.no_double_theta),
                  out, args.force)


def run_lobe3d(args) -> int:
    out, items, opts = prepare(args)
    return finish(compose.lobe3d(items, opts), out, args.force)
