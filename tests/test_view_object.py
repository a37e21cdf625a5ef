"""The page's lit object (BRDF Explorer's Lit Object view in WebGL2) against `brdfx
scene` (Mesa) and the furnace quadrature, and the page's flags where GLSL leaves a value
undefined, driven in Chromium (SwiftShader) by Playwright. Skipped as the other browser
tests are (BRDFX_REQUIRE_BROWSER=1 turns the skip into a failure)."""
from __future__ import annotations

import base64
import json
import os

import numpy as np
import pytest

from brdfexplorer_export import scene
from brdfexplorer_export.brdf.file import load_file
from brdfexplorer_export.views import geometry, web
from test_scene import furnace_quadrature
from test_view_driven import WAIT_MS, browser, open_page, section  # noqa: F401 (a fixture)
from viewhelpers import BRDFS

FILES = [str(BRDFS / "blinn_phong.brdf"), str(BRDFS / "paper_combined.brdf")]
# log of a number <= 0 where k V.x <= -1: the page's GPU gives some number there
LOG_K = """analytic
# log of a negative number where k is high
::begin parameters
float k 0 2 1
::end parameters
::begin shader
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    return vec3(log(1.0 + k * V.x));
}
::end shader
"""


@pytest.fixture(scope="module")
def view_page(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("object")
    (tmp / "log_k.brdf").write_text(LOG_K)
    out = tmp / "view.html"
    web.write_view(FILES + [str(tmp / "log_k.brdf")], out)
    return out, tmp


def lit_object(browser, path, fragment, names):
    """{name: (size, size, 3) linear image} once every named file has its samples."""
    page = open_page(browser, path, fragment)
    out = {}
    try:
        for name in names:
            page.wait_for_selector(f"section.file[data-file='{name}'][data-object-done='1']",
                                   timeout=WAIT_MS, state="attached")
            sec = section(page, name)
            n = int(sec.get_attribute("data-object-size"))
            out[name] = np.frombuffer(base64.b64decode(sec.get_attribute("data-object")),
                                      "<f4").reshape(n, n, 3).astype(np.float64)
    finally:
        page.close()
    return out


def test_the_furnace_centre_is_the_quadrature_and_brdfx_scenes_image(browser, view_page,
                                                                       gl_context):
    path, _ = view_page
    got = lit_object(browser, path, "dump=1&size=48&view=object", ["blinn_phong.brdf",
                                                                     "paper_combined.brdf"])
    for f in FILES:
        img = got[os.path.basename(f)]
        exact = 255 * furnace_quadrature(f) ** (1 / 2.2)
        assert abs(scene.to_display(img)[24, 24, 0] - exact) <= 1.0, f
        ref = scene.render(load_file(f), scene.Scene(size=48)).shown_linear()
        # the same samples, summed in BRDF Explorer's pass order: float32 rounding apart
        assert np.abs(img - ref).max() <= 1e-4 * ref.max(), f


def test_the_teapot_under_the_sky_and_the_directional_light(browser, view_page, gl_context):
    path, _ = view_page
    bf = load_file(FILES[0])
    got = lit_object(browser, path, "dump=1&size=96&view=object&object=teapot&env=sky",
                     ["blinn_phong.brdf"])["blinn_phong.brdf"]
    ref = scene.render(bf, scene.Scene(object="teapot", env="sky", size=96))
    a, b = scene.to_display(got).astype(int), ref.display().astype(int)
    # rasterized by SwiftShader here and by llvmpipe there: a silhouette pixel may differ
    assert (np.abs(a - b).max(-1) <= 2).mean() >= 0.98
    assert np.median(np.abs(got - ref.shown_linear())[ref.mask]) < 1e-3
    got = lit_object(browser, path, "dump=1&size=48&view=object&light=directional&theta_in=30"
                     "&phi_in=70", ["blinn_phong.brdf"])["blinn_phong.brdf"]
    ref = scene.render(bf, scene.Scene(size=48, light="directional", theta_in=30, phi_in=70))
    assert np.abs(got - ref.shown_linear()).max() <= 1e-4 * ref.linear.max()


def test_an_hdr_from_the_file_picker_lights_the_object(browser, view_page, gl_context):
    oiio = pytest.importorskip("OpenImageIO")
    path, tmp = view_page
    env = np.zeros((32, 64, 3), np.float32)
    env[:16] = [2.0, 1.0, 0.5]             # the upper half bright, the lower dark
    env[16:] = 0.25
    hdr = tmp / "halves.hdr"
    out = oiio.ImageOutput.create(str(hdr))
    out.open(str(hdr), oiio.ImageSpec(64, 32, 3, "float"))
    out.write_image(env)
    out.close()
    page = open_page(browser, path, "dump=1&size=32&view=object")
    try:
        page.set_input_files("#brdfx-env-file", str(hdr))
        page.wait_for_function("() => document.querySelector(\"section.file[data-file="
                               "'blinn_phong.brdf']\").getAttribute('data-object-done') === '1'"
                               " && document.querySelector('#brdfx-status').textContent"
                               ".includes('halves.hdr')", timeout=WAIT_MS)
        sec = section(page, "blinn_phong.brdf")
        got = np.frombuffer(base64.b64decode(sec.get_attribute("data-object")), "<f4") \
            .reshape(32, 32, 3).astype(np.float64)
        assert "halves.hdr" in sec.locator("figure[data-view='object'] .words").text_content()
    finally:
        page.close()
    ref = scene.render(load_file(FILES[0]), scene.Scene(env=str(hdr), size=32))
    inside = ref.mask
    assert np.abs(got - ref.linear)[inside].max() <= 1e-4 * ref.linear.max()
    assert got[inside].std() > 0.01          # lit from above, not a constant


def test_undefined_values_are_flagged_where_and_why(browser, view_page):
    path, _ = view_page
    page = open_page(browser, path, "dump=1&size=32&file=log_k.brdf&k=2")
    try:
        sec = section(page, "log_k.brdf")
        status = sec.locator(".status").text_content()
        report = json.loads(sec.get_attribute("data-undefined"))
        at = json.loads(sec.get_attribute("data-undefined-at"))
    finally:
        page.close()
    # log(1 + 2 V.x) leaves GLSL's domain where V.x <= -0.5, as the float32 operands say
    V = geometry.polar_curve(load_program(path.parent / "log_k.brdf"), params={"k": 2}).V
    expected = np.flatnonzero(np.float32(1) + np.float32(2) * V[:, 0].astype(np.float32) <= 0)
    assert at["polar"] == expected.tolist() and len(expected) > 80
    polar = next(r for r in report if r["view"] == "polar")
    assert polar["sites"] == [{"line": 9, "column": 17, "what": "log of a number <= 0"}]
    assert polar["where"] == "theta_V = 45 .. 90 deg"
    assert status.startswith("ok; undefined at theta_V = 45 .. 90 deg (polar): log of a "
                             "number <= 0 (line 9, column 17)")
    # a file that stays in GLSL's domain is flagged nowhere
    page = open_page(browser, path, "dump=1&size=32")
    try:
        assert json.loads(section(page, "blinn_phong.brdf").get_attribute(
            "data-undefined")) == []
    finally:
        page.close()


def load_program(path):
    from brdfexplorer_export.glsl import program
    return program.load(str(path))
