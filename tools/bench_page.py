#!/usr/bin/env python3
"""How fast `brdfx view`'s page draws in Debian's Chromium (WebGL2 on SwiftShader, this
machine's CPU), beside its targets (a benchmark, not a test).

    python tools/bench_page.py [--runs R]

Playwright drives /usr/bin/chromium as the browser tests do; each figure is the median
of R fresh page loads, read from the page's own clock (performance.now(), from the
start of navigation):
- the focus file's first panel (data-first-ms), 1 file;
- every panel of 10 files (#brdfx-status data-done-ms);
- the lit object's first image (after the first panel) and all 271 passes
  (data-object-first-ms, -done-ms);
- a slider move until the focused view is drawn again (view=polar, a 1D view): the
  first after the load (SwiftShader still compiling) apart, then the median of four.
Exit status 1 when a figure is over its target.
"""
from __future__ import annotations

import argparse
import glob
import os
import statistics
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, "tests"))

TARGETS = {"first panel, 1 file": 1000.0, "every panel, 10 files": 10000.0,
           "lit object, first image (after the first panel)": 500.0, "lit object, 4065 samples": None,
           "slider move, polar view": 100.0, "first slider move": None}


# set the n slider and time until the file's panel has drawn again (data-draws)
MOVE = """([sel, k, value]) => new Promise(done => {
    const box = document.querySelector(sel + " input[type=range][data-param='n']");
    const t0 = performance.now();
    const watch = new MutationObserver(() => {
        if (+document.querySelector(sel).getAttribute("data-draws") > k) {
            watch.disconnect(); done(performance.now() - t0);
        }
    });
    watch.observe(document.querySelector(sel), { attributes: true });
    box.value = value;
    box.dispatchEvent(new Event("input", { bubbles: true }));
})"""


def load(browser, path, fragment):
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    page.goto("file://" + path + "#" + fragment)
    page.wait_for_selector("#brdfx-status[data-done='1']", timeout=600_000, state="attached")
    return page


def attr(page, selector, name, wait=True) -> float:
    if wait:
        page.wait_for_selector(f"{selector}[{name}]", timeout=600_000, state="attached")
    return float(page.get_attribute(selector, name))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    from brdfexplorer_export.views import web
    from test_view_driven import launch
    files = sorted(glob.glob(os.path.join(ROOT, "brdfs", "*.brdf")))
    blinn = os.path.join(ROOT, "brdfs", "blinn_phong.brdf")
    ten = [blinn] + [f for f in files if f != blinn][:9]
    got = {k: [] for k in TARGETS}
    with tempfile.TemporaryDirectory() as d:
        one, many = os.path.join(d, "one.html"), os.path.join(d, "ten.html")
        web.write_view([blinn], one)
        web.write_view(ten, many)
        pw, browser = launch()
        try:
            for _ in range(args.runs):
                page = load(browser, one, "")
                sec = "section.file[data-file='blinn_phong.brdf']"
                got["first panel, 1 file"].append(attr(page, sec, "data-first-ms"))
                got["lit object, first image (after the first panel)"].append(
                    attr(page, sec, "data-object-first-ms") - attr(page, sec, "data-first-ms"))
                got["lit object, 4065 samples"].append(attr(page, sec, "data-object-done-ms"))
                page.close()
                page = load(browser, many, "")
                got["every panel, 10 files"].append(attr(page, "#brdfx-status", "data-done-ms"))
                page.close()
                page = load(browser, one, "view=polar")
                moves = []
                for value in ("333", "400", "500", "600", "700"):
                    k = int(page.get_attribute(sec, "data-draws"))
                    moves.append(page.evaluate(MOVE, [sec, k, value]))
                got["first slider move"].append(moves[0])
                ms = statistics.median(moves[1:])
                got["slider move, polar view"].append(ms)
                page.close()
        finally:
            browser.close()
            pw.stop()
    print(f"Chromium (SwiftShader) on {os.cpu_count()} CPUs; median of {args.runs} loads, "
          "milliseconds from the start of navigation (the page's performance.now())")
    over = 0
    for name, target in TARGETS.items():
        m = statistics.median(got[name])
        bad = target is not None and m > target
        over += bad
        print(f"  {name:28s} {m:8.0f} ms   target {'-' if target is None else f'{target:.0f}'}"
              f"{'   OVER' if bad else ''}")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
