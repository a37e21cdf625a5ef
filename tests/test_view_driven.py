"""`brdfx view` driven like a person: Playwright (Python) steers Debian's Chromium
(/usr/bin/chromium, WebGL2 on SwiftShader; no browser download). One browser and one
page serve the module (each load costs seconds on a small machine): a slider moved,
boxes ticked, the view switched, and the picture checked against the evaluator
(the numbers `brdfx eval` gives). Skipped without Playwright or Chromium;
BRDFX_REQUIRE_BROWSER=1 turns the skip into a failure."""
from __future__ import annotations

import json
import os
import shutil

import numpy as np
import pytest

from brdfexplorer_export.glsl import program
from brdfexplorer_export.views import geometry, web
from viewhelpers import BRDFS

CHROMIUM = os.environ.get("BRDFX_CHROMIUM") or shutil.which("chromium")
ARGS = ["--no-sandbox", "--enable-unsafe-swiftshader", "--use-gl=angle",
        "--use-angle=swiftshader"]
WAIT_MS = 300_000

# JavaScript's special names as parameters, a name longer than its column, and a
# shader whose value is NaN for V.x < a (sqrt of a negative number)
SPECIAL = """analytic
::begin parameters
float a 0 1 0.3
float constructor 0 1 0.5
float toString 0 1 0.5
bool valueOf 1
float hasOwnProperty 0 2 1
float show_paper_combined_closed_form_lobe_weight 0 1 1
::end parameters
::begin shader
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    float w = constructor * toString * hasOwnProperty * (valueOf ? 1.0 : 0.5);
    return vec3(sqrt(V.x - a) * w * show_paper_combined_closed_form_lobe_weight);
}
::end shader
"""


def launch():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        if os.environ.get("BRDFX_REQUIRE_BROWSER") == "1":
            pytest.fail("BRDFX_REQUIRE_BROWSER=1 but Playwright is not installed "
                        "(pip install -e .[test])")
        pytest.skip("Playwright not installed (pip install -e .[test])")
    if not CHROMIUM:
        if os.environ.get("BRDFX_REQUIRE_BROWSER") == "1":
            pytest.fail("BRDFX_REQUIRE_BROWSER=1 but no chromium (apt-get install chromium)")
        pytest.skip("no chromium on PATH (Debian: apt-get install chromium)")
    pw = sync_playwright().start()
    return pw, pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)


@pytest.fixture(scope="module")
def browser():
    pw, b = launch()
    yield b
    b.close()
    pw.stop()


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("driven")
    special = tmp / "special.brdf"
    special.write_text(SPECIAL)
    return [str(BRDFS / "blinn_phong.brdf"), str(BRDFS / "phong.brdf"), str(special)], tmp


def open_page(browser, path, fragment="dump=1&size=32", errors=None):
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    page.on("pageerror", lambda e: errors.append(str(e)) if errors is not None else None)
    page.goto("file://" + os.path.abspath(path) + "#" + fragment)
    page.wait_for_selector("#brdfx-status[data-done='1']", timeout=WAIT_MS, state="attached")
    return page


@pytest.fixture(scope="module")
def page(browser, files):
    paths, tmp = files
    out = tmp / "view.html"
    web.write_view(paths, out)
    errors = []
    p = open_page(browser, out, errors=errors)
    yield p, paths, errors
    p.close()


def section(page, name):
    return page.locator(f"section.file[data-file='{name}']")


def polar_of(page, name) -> np.ndarray:
    rows = json.loads(section(page, name).get_attribute("data-polar"))
    return np.array([[float(x) for x in r] for r in rows])


def wait_drawn(page, name, after: int):
    page.wait_for_function(
        "([n, k]) => +document.querySelector(`section.file[data-file='${n}']`)"
        ".getAttribute('data-draws') > k", arg=[name, after], timeout=WAIT_MS)


def draws(page, name) -> int:
    return int(section(page, name).get_attribute("data-draws") or 0)


def test_every_file_drawn_and_names_whole(page):
    p, paths, errors = page
    assert not errors, errors
    assert p.text_content("#brdfx-status").startswith("3 of 3 files drawn")
    labels = p.eval_on_selector_all(".file .controls > label", """ls => ls.map(l => [
        l.textContent, l.scrollWidth <= l.clientWidth + 1, l.getAttribute('title')])""")
    names = [t for t, _, _ in labels]
    assert "show_paper_combined_closed_form_lobe_weight" in names
    assert {"constructor", "toString", "valueOf", "hasOwnProperty"} <= set(names)
    cut = [t for t, whole, _ in labels if not whole]
    assert not cut, cut                                  # wrapped, never cut
    assert all(title == t for t, _, title in labels)     # and a tooltip with the name
    titles = p.eval_on_selector_all("section.file[data-file='phong.brdf'] figcaption",
                                    "cs => cs.map(c => c.textContent)")
    assert titles == ["polar plot", "cartesian plot (theta_V)", "theta_H plot (at theta_D)",
                      "theta_D plot (at theta_H)", "lit sphere", "3D lobe (drag to turn)",
                      "albedo (against theta_L)",
                      "image slice (theta_H across, theta_D down, at phi_D)",
                      "lit object (image-based light, BRDF Explorer's samples)"]


def test_albedo_view_agrees_with_brdfx_check(page):
    """The page's directional albedo (theta_L = 0 .. 85 deg) against `brdfx check`'s
    quadrature over the evaluator (analysis/checks.albedo, the same rule)."""
    from brdfexplorer_export.analysis import checks
    p, paths, _ = page
    got = np.array([float(x) for x in json.loads(
        section(p, "phong.brdf").get_attribute("data-albedo"))])
    rho, _ = checks.albedo(program.load(paths[1]), {}, res=(48, 32))   # the page's grid
    want = rho @ np.array(geometry.LUMINANCE)
    assert got.shape == want.shape == (18,)
    assert np.max(np.abs(got - want)) <= 1e-3 * np.max(want) + 1e-6, (got, want)
    assert want.min() > 0.01 and np.ptp(want) > 1e-3     # not zero, not flat


def test_slider_changes_the_polar_values_as_the_evaluator_says(page):
    p, paths, _ = page
    name = "blinn_phong.brdf"
    before = polar_of(p, name)
    k = draws(p, name)
    section(p, name).locator("input[type=range][data-param='n']").fill("200")
    wait_drawn(p, name, k)
    n = 1 + 200 / 1000 * (256 - 1)                       # BRDF Explorer's slider step
    ref = geometry.polar_curve(program.load(paths[0]), 45, 45, {"n": n}).rgb
    got = polar_of(p, name)
    assert np.max(np.abs(got - ref)) <= 1e-4 * np.max(ref)
    assert np.max(np.abs(got - before)) > 0.1 * np.max(before)    # it did change
    frag = p.evaluate("location.hash")
    assert "file=blinn_phong.brdf" in frag and f"n={n:g}" in frag  # the link follows


def test_overlay_follows_the_ticked_files(page):
    p, _, _ = page
    overlay = p.locator("#overlay")
    assert overlay.get_attribute("data-overlaid") == "blinn_phong.brdf"   # the focus
    picture = p.eval_on_selector("#overlay canvas", "c => c.toDataURL()")
    overlay.locator("label.tick[data-file='phong.brdf'] input").check()
    p.wait_for_function("() => document.querySelector('#overlay')"
                        ".getAttribute('data-overlaid').includes('phong.brdf,')"
                        " || document.querySelector('#overlay')"
                        ".getAttribute('data-overlaid').endsWith(',phong.brdf')",
                        timeout=WAIT_MS)
    assert p.eval_on_selector("#overlay canvas", "c => c.toDataURL()") != picture
    overlay.locator("label.tick[data-file='blinn_phong.brdf'] input").uncheck()
    assert overlay.get_attribute("data-overlaid") == "phong.brdf"
    words = overlay.locator(".scale").text_content()
    assert "blinn_phong.brdf (the file in focus)" in words and "scale" in words
    assert "overlay=phong.brdf" in p.evaluate("location.hash")


def test_switching_the_view_and_the_non_finite_status(page):
    p, paths, _ = page
    sec = section(p, "special.brdf")
    want = np.isnan(geometry.polar_curve(program.load(paths[2])).b).sum()
    assert 0 < want < 361
    status = sec.get_attribute("data-nonfinite")
    assert status.startswith("NaN at theta_V = ") and f"({want} of 361 samples" in status
    assert "NaN at theta_V" in sec.locator(".status").text_content()
    small = sec.locator("canvas.sphere").bounding_box()["width"]
    p.select_option("#brdfx-view", "sphere")
    assert sec.locator("figure[data-view='polar']").is_hidden()
    assert sec.locator("figure[data-view='sphere']").is_visible()
    assert sec.locator("canvas.sphere").bounding_box()["width"] > small   # sized up
    assert "view=sphere" in p.evaluate("location.hash")
    p.select_option("#brdfx-view", "all")


def test_a_parameter_named_proto_leaves_the_page_alive(browser, files, monkeypatch):
    """The loader refuses names with '__' (GLSL reserves them); the page must not
    depend on that: a parameter shown as __proto__ is a value like any other."""
    paths, tmp = files
    real = web.file_data

    def renamed(path, name):
        d = real(path, name)
        if name == "special.brdf":
            d["params"][0]["name"] = "__proto__"
        return d
    monkeypatch.setattr(web, "file_data", renamed)
    out = tmp / "proto.html"
    web.write_view(paths[1:], out)
    errors = []
    p = open_page(browser, out, "dump=1&size=16&__proto__=0.9", errors)
    try:
        assert not errors, errors
        assert p.text_content("#brdfx-status").startswith("2 of 2 files drawn")
        assert section(p, "special.brdf").get_attribute("data-status") == "ok"
        box = section(p, "special.brdf").locator(
            "input[type=range][data-param='__proto__']")
        assert box.input_value() == "900"                # the fragment's value, kept
    finally:
        p.close()
