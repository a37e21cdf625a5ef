#!/usr/bin/env python3
"""A screenshot of each of the page's nine views, for the manual (docs/page-VIEW.png).

    python tools/page_screenshots.py [OUT_DIR]      # default: docs/

`brdfx view` of brdfs/blinn_phong.brdf and brdfs/paper_combined.brdf, opened in Debian's
Chromium (WebGL2 on SwiftShader) by Playwright, one view at a time (#view=NAME), the
first file's panel captured once everything it shows is drawn (the lit object: the
teapot under the sky, all 4065 samples). tests/test_docs_pictures.py runs this script.
"""
from __future__ import annotations

import os
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, "tests"))

VIEWS = ("polar", "cartesian", "theta_h", "theta_d", "sphere", "lobe", "albedo", "slice",
         "object")
FRAGMENT = {"theta_h": "&thetaD=20", "theta_d": "&thetaH=10",
            "object": "&object=teapot&env=sky"}


def main(out_dir: str) -> list[str]:
    from brdfexplorer_export.views import web
    from test_view_driven import launch
    files = [os.path.join(ROOT, "brdfs", f) for f in ("blinn_phong.brdf",
                                                     "paper_combined.brdf")]
    os.makedirs(out_dir, exist_ok=True)
    written = []
    with tempfile.TemporaryDirectory() as d:
        page_path = os.path.join(d, "view.html")
        web.write_view(files, page_path)
        pw, browser = launch()
        try:
            for view in VIEWS:
                page = browser.new_page(viewport={"width": 760, "height": 640})
                page.goto(f"file://{page_path}#file=blinn_phong.brdf&view={view}&size=256"
                          + FRAGMENT.get(view, ""))
                sec = "section.file[data-file='blinn_phong.brdf']"
                page.wait_for_selector("#brdfx-status[data-done='1']", timeout=600_000,
                                       state="attached")
                if view == "object":
                    page.wait_for_selector(sec + "[data-object-done='1']", timeout=600_000,
                                           state="attached")
                out = os.path.join(out_dir, f"page-{view}.png")
                tmp = out + ".part"
                page.locator(f"{sec} figure[data-view='{view}']").screenshot(path=tmp,
                                                                            type="png")
                os.replace(tmp, out)
                written.append(out)
                page.close()
        finally:
            browser.close()
            pw.stop()
    return written


if __name__ == "__main__":
    for path in main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "docs")):
        print(path)
