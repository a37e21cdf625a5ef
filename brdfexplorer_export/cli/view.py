"""`brdfx view FILE ...`: BRDF Explorer's views in a browser (one self-contained page)."""
from __future__ import annotations

import glob
import os
import pathlib
import webbrowser

from ..errors import BrdfxError
from .common import PAGE_MB


def add_commands(sub) -> None:
    p = sub.add_parser("view", help="write one HTML page that shows the files in a "
                       "browser (WebGL2, each file's own GLSL)",
                       description="Write a self-contained HTML page (no network, opens "
                       "from disk) with, per file, BRDF Explorer's parameter sliders, "
                       "the incident direction, the polar plot, the lit sphere and the "
                       "3D lobe, all computed by the file's GLSL printed as GLSL ES "
                       "3.00, and the polar plots overlaid. The URL fragment selects "
                       "file, view and values: #file=blinn_phong.brdf&view=sphere&n=100 "
                       "(also theta_in, phi_in, channel, log, ndotl, exposure, gamma, "
                       "size).")
    p.add_argument("files", nargs="+", metavar="FILE", help="analytic .brdf file(s)")
    p.add_argument("-o", "--output", "--html", dest="html", default="view.html",
                   metavar="OUT.html",
                   help="the page to write (default: ./view.html; --html is the same)")
    p.add_argument("--open", action="store_true",
                   help="open the page in the default browser (file:// URL)")
    p.add_argument("--force", action="store_true",
                   help="overwrite OUT.html even if brdfx did not write it")
    p.add_argument("--max-page-mb", type=PAGE_MB, default=64.0, metavar="MB",
                   help=f"refuse a page larger than MB megabytes, in {PAGE_MB.range} "
                   "(default 64)")
    p.set_defaults(func=run_view)


def run_view(args) -> int:
    from ..views.web import write_view
    path = write_view(args.files, args.html, args.force, max_mb=args.max_page_mb)
    url = pathlib.Path(os.path.abspath(path)).as_uri()
    print(f"wrote {path} ({len(args.files)} files); open {url}")
    if args.open and not webbrowser.open(url):
        raise BrdfxError("no browser could be started; open the page yourself", path)
    return 0


def demo_outputs(out_dir) -> list[str]:
    return [os.path.join(out_dir, "view.html")]


def demo_step(out_dir, args, plan) -> list[str]:
    """The page for the files the demo exported (brdfs/), next to its figures."""
    from ..views.web import write_view
    files = sorted(glob.glob(os.path.join(out_dir, "brdfs", "*.brdf")))
    if not files:
        return []
    path = write_view(files, demo_outputs(out_dir)[0], plan=plan)
    return [f"browser view of the {len(files)} files: {path} (open it in a browser "
            "with WebGL2)"]
