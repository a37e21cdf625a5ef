"""`brdfx view` in a real browser: headless Chromium, WebGL2 on SwiftShader.

One page with every file of brdfs/, the evaluator's corpus and (with
BRDFX_REFERENCE_BRDFS) BRDF Explorer's shipped files is loaded once; its dump
(#dump=1) carries each file's polar samples and lit-sphere pixels, which are checked
against the NumPy evaluator (the numbers `brdfx eval` and `brdfx sphere` give).
Skipped when Chromium is missing; BRDFX_REQUIRE_BROWSER=1 turns the skip into a failure.
"""
from __future__ import annotations

import base64
import glob
import html.parser
import json
import os
import shutil
import subprocess
import time

import numpy as np
import pytest

from brdfexplorer_export.glsl import program
from brdfexplorer_export.views import geometry
from brdfexplorer_export.views.web import display_names, write_view
from viewhelpers import ENDLESS

HERE = os.path.dirname(__file__)
ROOT = os.path.dirname(HERE)
OWN = sorted(glob.glob(os.path.join(ROOT, "brdfs", "*.brdf")))
CORPUS = sorted(glob.glob(os.path.join(HERE, "glsl_corpus", "*.brdf")))
REF = os.environ.get("BRDFX_REFERENCE_BRDFS")
SHIPPED = sorted(glob.glob(os.path.join(REF, "*.brdf"))) if REF else []
FILES = OWN + CORPUS + SHIPPED
SIZE = 64            # sphere pixels per side in the test page
# values GLSL leaves undefined (NaN operands of min/max/clamp; int x / 0, % of negative
# operands), which the evaluator gives as llvmpipe does and SwiftShader does not:
# drawn, not compared
UNDEFINED = {"edge_values.brdf", "int_ops.brdf"}
# BRDF Explorer's files that hang on SwiftShader's acos, which is less precise than
# float32's (GLSL ES leaves its precision open): compared within 1e-3 of the peak, and
# only below 85 deg (theta_L and theta_V), where tan(acos(N.L)) near pi/2 amplifies it
# (3e-3 of the value at theta_H = 89.3 deg; at exactly 90 deg sin(alpha) - pow(2 beta /
# pi, 3) cancels and multiplies tan(pi/2))
GRAZING = {"orennayar.brdf": 1e-3}
CHROMIUM = os.environ.get("BRDFX_CHROMIUM") or shutil.which("chromium") \
    or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--enable-unsafe-swiftshader", "--use-gl=angle",
         "--use-angle=swiftshader", "--disable-background-networking",
         "--disable-component-update", "--no-first-run", "--disable-sync"]


def require_browser():
    if CHROMIUM:
        return
    if os.environ.get("BRDFX_REQUIRE_BROWSER") == "1":
        pytest.fail("BRDFX_REQUIRE_BROWSER=1 but no chromium on PATH (apt-get install "
                    "chromium)")
    pytest.skip("no chromium on PATH (Debian: apt-get install chromium)")


def dump_dom(page, fragment, tmp, timeout=900) -> str:
    """The page's DOM once its scripts are idle (virtual time runs only when idle)."""
    profile = tmp / f"profile-{time.monotonic_ns()}"
    url = "file://" + os.path.abspath(page) + "#" + fragment
    r = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}",
                        "--virtual-time-budget=600000", "--dump-dom", url],
                       capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout


class _Sections(html.parser.HTMLParser):
    """Attributes of every element with data-file, of #brdfx-status, and all tags."""

    def __init__(self, text):
        super().__init__()
        self.files, self.status, self.tags = {}, None, []
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append((tag, a))
        if "data-file" in a:
            self.files[a["data-file"]] = a
        if a.get("id") == "brdfx-status":
            self.status = a


def polar_of(section) -> np.ndarray:
    return np.array([[float(x) for x in row] for row in json.loads(section["data-polar"])])


def sphere_of(section) -> np.ndarray:
    size = int(section["data-sphere-size"])
    return np.frombuffer(base64.b64decode(section["data-sphere"]), np.uint8) \
        .reshape(size, size, 3)


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    require_browser()
    tmp = tmp_path_factory.mktemp("view")
    out = tmp / "view.html"
    write_view(FILES, out)
    dom = _Sections(dump_dom(out, f"dump=1&size={SIZE}", tmp))
    return out, tmp, dom, dict(zip(display_names(FILES), FILES))


def test_every_file_compiles_and_draws(page):
    _, _, dom, names = page
    assert dom.status is not None and dom.status.get("data-done") == "1"
    bad = {n: dom.files.get(n, {}).get("data-status") for n in names
           if dom.files.get(n, {}).get("data-status") != "ok"}
    assert not bad, bad
    assert len(names) == len(FILES) >= 24 + len(CORPUS)


def test_polar_curve_agrees_with_the_evaluator(page):
    """The page's 361 BRDF values against views.polar_curve (brdfx eval's numbers):
    within 1e-4 of the curve's peak (SwiftShader's pow/exp/acos are not correctly
    rounded), non-finite exactly where the evaluator is."""
    _, _, dom, names = page
    worst = []
    for name, path in names.items():
        if name in UNDEFINED:
            continue
        got = polar_of(dom.files[name])
        ref = geometry.polar_curve(program.load(path)).rgb.astype(np.float64)
        fin = np.isfinite(ref)
        assert np.array_equal(fin, np.isfinite(got)), f"{name}: non-finite samples differ"
        peak = float(np.max(np.abs(ref[fin]), initial=0.0))
        err = float(np.max(np.abs(got - ref)[fin], initial=0.0))
        worst.append((err / peak if peak else err, name))
        assert err <= 1e-4 * peak + 1e-7, f"{name}: max |page - evaluator| = {err:g}, " \
            f"peak {peak:g}"
    exact = sum(1 for e, _ in worst if e == 0)
    print(f"\npolar: {exact} of {len(worst)} files bit for bit; worst error / peak:",
          ", ".join(f"{n} {e:.1e}" for e, n in sorted(worst)[-3:]))


def test_lit_sphere_agrees_with_brdfx_sphere(page):
    """Pixels against views.sphere_image at the same size: within 2 levels of 255,
    except where the evaluator's BRDF is not finite (GLSL leaves pow(x < 0, y)
    undefined there: llvmpipe gives NaN, SwiftShader a number)."""
    _, _, dom, names = page
    worst = []
    for name, path in names.items():
        if name in UNDEFINED:
            continue
        prog = program.load(path)
        ref = geometry.sphere_image(prog, size=SIZE)
        got = sphere_of(dom.files[name]).astype(np.float64)
        inside, n, t, b = geometry.sphere_geometry(SIZE)
        rgb = prog.evaluate(geometry.sphere_light(), [0, 0, 1], n, t, b)
        defined = np.ones((SIZE, SIZE), bool)
        defined[inside] = np.all(np.isfinite(rgb), axis=-1)
        diff = np.abs(got - ref.image * 255.0).max(axis=-1)[defined]
        worst.append((float(diff.max()), name))
        assert diff.max() <= 2.0, f"{name}: {int((diff > 2).sum())} pixels differ by " \
            f"more than 2 levels (max {diff.max():.1f})"
    print("\nworst sphere difference (levels of 255):",
          ", ".join(f"{n} {e:.1f}" for e, n in sorted(worst)[-3:]))


def test_fragment_sets_file_view_and_values(page):
    """#file=...&n=10&theta_in=... draws only that file, with those values: what a
    moved slider gives, and what the evaluator gives at the same settings."""
    out, tmp, dom, names = page
    dom2 = _Sections(dump_dom(out, "file=blinn_phong.brdf&view=sphere&n=10&theta_in=30"
                              "&phi_in=10&dump=1&size=32", tmp))
    moved = dom2.files["blinn_phong.brdf"]
    assert moved["data-status"] == "ok"
    assert all(a["data-status"] == "pending" for n, a in dom2.files.items()
               if n != "blinn_phong.brdf")
    prog = program.load(names["blinn_phong.brdf"])
    ref = geometry.polar_curve(prog, 30, 10, params={"n": 10}).rgb
    default = polar_of(dom.files["blinn_phong.brdf"])
    got = polar_of(moved)
    assert np.max(np.abs(got - ref)) <= 1e-4 * np.max(ref)
    assert np.max(np.abs(got - default)) > 0.1 * np.max(default)
    sphere = geometry.sphere_image(prog, 30, 10, params={"n": 10}, size=32).image * 255
    assert np.abs(sphere_of(moved) - sphere).max() <= 2.0


HOSTILE = """analytic
# </script><img id="injected" src="x" onerror="document.title='pwned'"><!--
::begin parameters
float k 0 1 0.5
::end parameters
::begin shader
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(k); }
::end shader
"""


def test_hostile_text_endless_loop_and_lost_context_are_contained(tmp_path):
    """Markup in a file's name and comments stays text; an endless loop and a lost
    WebGL context (#lose=phong.brdf simulates one) fail only their own file."""
    require_browser()
    evil = tmp_path / "evil<img src=x>.brdf"
    evil.write_text(HOSTILE)
    loop = tmp_path / "endless.brdf"
    loop.write_text(ENDLESS)
    files = [str(evil), str(loop), os.path.join(ROOT, "brdfs", "phong.brdf"),
             os.path.join(ROOT, "brdfs", "blinn_phong.brdf")]
    out = tmp_path / "hostile.html"
    write_view(files, out)
    assert "\\u003c/script\\u003e\\u003cimg id=" in out.read_text()   # the comment is there
    dom = _Sections(dump_dom(out, "dump=1&size=16&lose=phong.brdf", tmp_path))
    assert dom.files["phong.brdf"]["data-status"].startswith("the WebGL context was lost")
    assert not [t for t, a in dom.tags if t == "img" or a.get("id") == "injected"]
    assert dom.files["evil<img src=x>.brdf"]["data-status"] == "ok"
    assert dom.files["endless.brdf"]["data-status"].startswith("a loop did not finish")
    assert dom.files["blinn_phong.brdf"]["data-status"] == "ok"
    assert dom.status["data-done"] == "1"


def half_of(section, which) -> np.ndarray:
    return np.array([[float(x) for x in row]
                     for row in json.loads(section["data-" + which.replace("_", "-")])])


def slice_of(section) -> np.ndarray:
    S = geometry.SLICE
    return np.frombuffer(base64.b64decode(section["data-slice"]), np.float32) \
        .reshape(S, S, 3).astype(np.float64)


def undefined_at(section, view) -> list:
    """The samples of a view where the page met an operation GLSL leaves undefined
    (its value there is the GPU's own: not compared)."""
    return json.loads(section["data-undefined-at"])[view]


BLINN = program.load(os.path.join(ROOT, "brdfs", "blinn_phong.brdf"))


def beyond_85(L, V) -> np.ndarray:
    return np.minimum(L[..., 2], V[..., 2]) < np.cos(np.radians(85.0))


def agrees_with_the_evaluator(page, dumped, reference, what, view=None,
                              grazing=None) -> int:
    """Every defined file's dumped values (dumped(section)) against
    reference(program, precision): within 1e-4 of the peak plus twice what float32's
    own rounding moves the value there (the evaluator's float32 against its float64:
    near a singularity two float32 GPUs cannot be asked to agree closer), non-finite
    exactly where the evaluator is, except at the samples the page flags undefined in
    view (and, for GRAZING's files, the samples where grazing is true); how many
    files."""
    _, _, dom, names = page
    checked = 0
    for name, path in names.items():
        if name in UNDEFINED:
            continue
        got = dumped(dom.files[name])
        prog = program.load(path)
        ref = np.asarray(reference(prog, "float32"), np.float64)
        wide = np.asarray(reference(prog, "float64"), np.float64)
        assert got.shape == ref.shape, name
        keep = np.ones(len(got), bool)
        if view is not None:
            keep[undefined_at(dom.files[name], view)] = False
        if name in GRAZING:
            keep &= ~grazing
        got, ref, wide = got[keep], ref[keep], wide[keep]
        fin = np.isfinite(ref)
        assert np.array_equal(fin, np.isfinite(got)), f"{name}: non-finite samples differ"
        peak = float(np.max(np.abs(ref[fin]), initial=0.0))
        rounding = np.where(np.isfinite(wide), np.abs(ref - wide), 0.0)
        excess = (np.abs(got - ref) - 2.0 * rounding)[fin]
        err = float(np.max(excess, initial=0.0))
        assert err <= GRAZING.get(name, 1e-4) * peak + 1e-7, \
            f"{name}: {what} max error {err:g} beyond " \
            f"float32's rounding, peak {peak:g}"
        checked += 1
    return checked


@pytest.mark.parametrize("which", ["theta_h", "theta_d"])
def test_theta_h_and_theta_d_plots_agree_with_the_evaluator(page, which):
    """BRDF Explorer's theta_H and theta_D plots (L and V from the half and difference
    angles, both moving): the page's 181 values against geometry.theta_h_curve /
    theta_d_curve, within 1e-4 of the curve's peak, non-finite where the evaluator is."""
    curve = getattr(geometry, f"{which}_curve")
    assert agrees_with_the_evaluator(page, lambda sec: half_of(sec, which),
                                     lambda prog, p: curve(prog, precision=p).rgb, which,
                                     which, beyond_85(curve(BLINN).L, curve(BLINN).V)) >= 20
    assert curve(program.load(os.path.join(ROOT, "brdfs", "blinn_phong.brdf"))).rgb.shape \
        == (geometry.HALF_SAMPLES, 3)


def test_the_theta_sliders_follow_the_fragment(tmp_path):
    require_browser()
    out = tmp_path / "view.html"
    blinn = os.path.join(ROOT, "brdfs", "blinn_phong.brdf")
    write_view([blinn], out)
    dom = _Sections(dump_dom(out, "dump=1&size=32&view=theta_h&thetaD=30&thetaH=10",
                             tmp_path))
    sec = next(iter(dom.files.values()))
    brdf = program.load(blinn)
    for which, at in (("theta_h", 30.0), ("theta_d", 10.0)):
        got = half_of(sec, which)
        ref = getattr(geometry, f"{which}_curve")(brdf, at).rgb
        assert np.allclose(got, ref, rtol=1e-4, atol=1e-4 * np.abs(ref).max()), which


def test_the_image_slice_agrees_with_the_evaluator(page):
    """BRDF Explorer's image slice (theta_H across, theta_D down, at phi_D): the page's
    64 x 64 BRDF values against geometry.slice_values, within 1e-4 of the peak."""
    S = geometry.SLICE
    assert agrees_with_the_evaluator(page, lambda sec: slice_of(sec).reshape(S * S, 3),
                                     lambda prog, p: geometry.slice_values(
                                         prog, precision=p).reshape(S * S, 3),
                                     "slice", "slice",
                                     beyond_85(*(d.reshape(S * S, 3) for d in
                                                 geometry.slice_directions()))) >= 20


VIEWS = ["polar", "cartesian", "theta_h", "theta_d", "sphere", "lobe", "albedo", "slice",
         "object"]


def test_every_file_offers_draws_and_dumps_all_nine_views(page):
    """BRDF Explorer's nine views (its Lit Sphere and Lit Object, 3D, Albedo, theta_H,
    theta_D, theta_V as the cartesian plot, Polar, Image Slice) for every file: a figure
    each, a dump each, and the lit object refined to all of its 4065 samples."""
    _, _, dom, names = page
    offered = [a["data-view"] for tag, a in dom.tags if tag == "figure" and "data-view" in a]
    assert offered == VIEWS * len(names)
    for name in names:
        sec = dom.files[name]
        for key in ("data-polar", "data-theta-h", "data-theta-d", "data-slice", "data-sphere",
                    "data-albedo", "data-object", "data-undefined"):
            assert sec.get(key), f"{name}: no {key}"
        assert sec["data-object-done"] == "1" and sec["data-object-samples"] == "4065", name
        size = int(sec["data-object-size"])
        img = np.frombuffer(base64.b64decode(sec["data-object"]), "<f4")
        assert img.shape == (size * size * 3,) and np.isfinite(img).all(), name
