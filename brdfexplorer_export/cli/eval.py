"""`brdfx eval FILE`: a .brdf file's BRDF() at sampled directions, as numbers."""
from __future__ import annotations

import math

import numpy as np

from .. import outputs
from ..backends import open_program
from ..brdf import frame
from ..brdf import params as P
from ..errors import BrdfxError
from ..views import geometry
from .common import (SAMPLES, add_backend, add_force, add_json, add_param, angle,
                     check_precision, param_assignments)


def add_commands(sub) -> None:
    p = sub.add_parser("eval", help="evaluate a .brdf file's shader numerically "
                       "(NumPy GLSL evaluator)",
                       description="Evaluate BRDF(L, V, N, X, Y) of an analytic .brdf "
                       "file with BRDF Explorer's frame (N = z, X = x, Y = y). "
                       "'plane' samples V over the plane of incidence as the polar "
                       "plot does (361 samples); 'hemisphere:N' takes N directions V "
                       "on a Fibonacci spiral over the upper hemisphere.")
    p.add_argument("file", metavar="FILE", help="an analytic .brdf file")
    p.add_argument("--theta-in", type=angle, default=45.0, metavar="DEG",
                   help=f"incident polar angle in degrees, in {angle.range} (default 45)")
    p.add_argument("--phi-in", type=angle, default=45.0, metavar="DEG",
                   help=f"incident azimuth in degrees, in {angle.range} (default 45)")
    add_param(p, "set a parameter")
    p.add_argument("--samples", default="plane", metavar="plane|hemisphere:N",
                   help="which V directions (default plane; N in [1, --max-samples])")
    p.add_argument("--max-samples", type=SAMPLES, default=MAX_SAMPLES, metavar="N",
                   help=f"refuse hemisphere:N above N, in {SAMPLES.range} (default "
                   f"{MAX_SAMPLES}: about 1 GB of memory and 165 MB of JSON)")
    fmt = p.add_mutually_exclusive_group()
    add_json(fmt, "the samples")
    fmt.add_argument("--csv", action="store_true", help="write CSV (the default is a "
                     "text table)")
    p.add_argument("-o", "--output", metavar="OUT",
                   help="write to OUT instead of stdout ('-': stdout)")
    add_force(p, "overwrite OUT even if brdfx did not write it")
    p.add_argument("--precision", choices=("float32", "float64"), default="float32",
                   help="numeric mode (default float32, as GPUs compute; float64 needs "
                   "--backend numpy)")
    add_backend(p)
    p.set_defaults(func=run_eval)


# about 1 KB of memory per sample while the table is built (1 GB RSS and a 165 MB
# JSON file at 10^6 samples, measured); refused up front beyond --max-samples
MAX_SAMPLES = 10 ** 6


def sample_directions(spec, theta_in, phi_in, max_samples=MAX_SAMPLES):
    """(L, V, angles): L is BRDF Explorer's incident direction; V per --samples."""
    L = frame.incident_direction(theta_in, phi_in)
    if spec == "plane":            # the polar plot's plane of incidence (views/geometry)
        return L, geometry.polar_view_directions(phi_in), {
            "angle_deg": np.degrees(geometry.polar_angles())}
    kind, _, count = spec.partition(":")
    try:
        x = float(count)          # 1e7 is a count too
        n = int(x) if math.isfinite(x) and x == int(x) else 0
    except ValueError:            # not a count: refused below, with the accepted forms
        n = 0
    if kind != "hemisphere" or n < 1:
        raise BrdfxError(f"--samples must be 'plane' or 'hemisphere:N' with N >= 1, "
                         f"got {spec!r}")
    if n > max_samples:
        raise BrdfxError(f"--samples {spec}: more than {max_samples} samples, the limit "
                         "(about 1 KB of memory each; raise it with --max-samples)")
    k = np.arange(n) + 0.5
    z = 1.0 - k / n
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    phi = k * math.pi * (3.0 - math.sqrt(5.0))
    V = np.stack([r * np.cos(phi), r * np.sin(phi), z], -1)
    return L, V, {"theta_v_deg": np.degrees(np.arccos(z)),
                  "phi_v_deg": np.degrees(phi) % 360.0}


def run_eval(args) -> int:
    check_precision(args)
    out = args.output
    if args.json not in (None, outputs.STDOUT):
        if out not in (None, args.json):
            raise BrdfxError(f"--json {args.json} and -o {out}: name the file once")
        out = args.json
    if out is not None:
        outputs.resolve(out, args.force)
    L, V, cols = sample_directions(args.samples, args.theta_in, args.phi_in,
                                   args.max_samples)   # before any work: it may refuse
    brdf = open_program(args.file, args.backend)
    params = P.settings_for([brdf.file], param_assignments(args.param))[0]
    values = brdf.evaluate(L, V, params=params, precision=args.precision)
    names = list(cols)
    data = np.column_stack([cols[c] for c in names] + [V, values])
    header = names + ["vx", "vy", "vz", "r", "g", "b"]
    if args.json:
        text = outputs.to_json({
            "file": args.file, "backend": args.backend, "theta_in_deg": args.theta_in,
            "phi_in_deg": args.phi_in, "precision": args.precision, "L": L,
            "params": {p.name: params.get(p.name, p.default) for p in brdf.parameters},
            "columns": header, "rows": data}, indent=None)
    else:
        lines = []
        if args.csv:
            lines.append(",".join(header))
            lines += [",".join(_csv(x) for x in row) for row in data]
        else:
            lines.append(" ".join(f"{h:>12s}" for h in header))
            lines += [" ".join(f"{x:12.6g}" for x in row) for row in data]
        text = "\n".join(lines) + "\n"
        if out not in (None, outputs.STDOUT):   # a file gets the marker line (outputs.py)
            text = outputs.table(text, f"brdfx eval {args.file}".replace("\n", " "))
    outputs.write(out or outputs.STDOUT, text, args.force)
    return 0


def _csv(x) -> str:
    v = outputs.plain(float(x))
    return v if isinstance(v, str) else repr(v)
