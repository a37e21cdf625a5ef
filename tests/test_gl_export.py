"""Every exported file compiles and runs in a real GLSL compiler (Mesa via EGL).

Skipped with a visible reason only when no EGL context can be made; CI sets
BRDFX_REQUIRE_GL=1, which turns that skip into a failure (see conftest.py).
"""
from pathlib import Path

import numpy as np
import pytest

from brdfexplorer_export.backends import gl
from brdfexplorer_export.lobes import closed_forms
from brdfexplorer_export import lobes
from brdfexplorer_export.brdf.file import load_file, loads_file

ROOT = Path(__file__).resolve().parents[1]
FILES = sorted((ROOT / "brdfs").glob("*.brdf"))


def directions(count, seed=0):
    rng = np.random.default_rng(seed)
    def hemi(k):
        v = rng.normal(size=(k, 3))
        v[:, 2] = np.abs(v[:, 2]) + 0.05
        return v / np.linalg.norm(v, axis=1, keepdims=True)
    return hemi(count), hemi(count)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_compiles_links_and_gives_finite_values(gl_context, path):
    bf = load_file(path)
    prog = gl.GLProgram(bf)
    L, V = directions(64)
    rng = np.random.default_rng(1)
    settings = [{}]
    for _ in range(3):  # random slider values, all check boxes flipped at random
        s = {}
        for p in bf.parameters:
            if p.kind == "float":
                s[p.name] = rng.uniform(p.min, p.max)
            elif p.kind == "bool":
                s[p.name] = bool(rng.integers(2))
        settings.append(s)
    for s in settings:
        out = prog.evaluate(L, V, params=s)
        assert out.shape == (64, 3)
        assert np.all(np.isfinite(out)), (path.name, s)


@pytest.mark.parametrize("name", ["blinn_phong", "paper_combined", "schlick", "paper_cubic",
                                  "paper_combined_closed_form", "paper_combined_literal_n25"])
def test_defaults_return_exactly_vec3_of_the_lobe(gl_context, name):
    text = (ROOT / "brdfs" / f"{name}.brdf").read_text()
    shade = ("    return diffuse_weight * 0.318309886 * diffuse_color\n"
             "         + specular_weight * lobe * specular_color;\n")
    assert shade in text
    pure = loads_file(text.replace(shade, "    return vec3(lobe);\n"))
    L, V = directions(500, seed=3)
    off = {"divide_by_NdotL": False}
    a = gl.GLProgram(loads_file(text)).evaluate(L, V, params=off)
    b = gl.GLProgram(pure).evaluate(L, V, params=off)
    assert np.array_equal(a, b)           # bit for bit
    assert np.array_equal(a[:, 0], a[:, 2])
    on = gl.GLProgram(loads_file(text)).evaluate(L, V)
    np.testing.assert_allclose(on[:, 0], a[:, 0] / L[:, 2], rtol=2e-6, atol=1e-30)


def test_blinn_and_phong_arguments(gl_context):
    prog = gl.GLProgram(load_file(ROOT / "brdfs" / "blinn_phong.brdf"))
    L, V = directions(400, seed=5)
    n = 37.5
    H = (L + V) / np.linalg.norm(L + V, axis=1, keepdims=True)
    R = 2 * L[:, 2:3] * np.array([0, 0, 1.0]) - L
    base = {"n": n, "divide_by_NdotL": False}
    blinn = prog.evaluate(L, V, params=base)[:, 0]
    phong = prog.evaluate(L, V, params={**base, "use_RdotV": True})[:, 0]
    np.testing.assert_allclose(blinn, np.maximum(H[:, 2], 0) ** n, rtol=2e-4, atol=1e-7)
    np.testing.assert_allclose(phong, np.maximum((R * V).sum(1), 0) ** n, rtol=2e-4, atol=1e-7)
    assert np.max(np.abs(blinn - phong)) > 0.1


def test_compare_file_error_channels(gl_context):
    prog = gl.GLProgram(load_file(ROOT / "brdfs" / "compare.brdf"))
    L, V = directions(400, seed=7)
    params = {"n": 25.0, "divide_by_NdotL": False, "error_channels": True}
    rgb = prog.evaluate(L, V, params=params)
    H = (L + V) / np.linalg.norm(L + V, axis=1, keepdims=True)
    c = np.maximum(H[:, 2], 0)
    np.testing.assert_allclose(rgb[:, 1], c ** 25, rtol=1e-4, atol=1e-7)
    np.testing.assert_allclose(rgb[:, 0], closed_forms.combined(c, 25), rtol=1e-4, atol=1e-6)
    assert np.array_equal(rgb[:, 2], np.abs(rgb[:, 0] - rgb[:, 1]))
    schlick = prog.evaluate(L, V, params={**params, "show_paper_combined": False,
                                          "show_schlick": True})
    np.testing.assert_allclose(schlick[:, 0], closed_forms.schlick(c, 25), rtol=1e-4, atol=1e-6)


def lobe_error(name, delivery, n, zone="epicenter"):
    """(max |float32 GL - float64 reference| at the same c, max rel. error vs cos^n)."""
    q = 0.5 ** (1 / n)
    c = np.linspace(q, 1, 50001) if zone == "epicenter" else np.linspace(0, 1, 50001)
    c32 = c.astype(np.float32)
    got = gl.lobe_values(name, delivery, c32, n).astype(np.float64)
    c64 = c32.astype(np.float64)
    ref = lobes.get(name).reference(c64, n)
    exact = c64 ** n
    return np.max(np.abs(got - ref)), np.max(np.abs(got - exact) / exact)


@pytest.mark.parametrize("n", [25.0, 256.0, 1000.0, 1e4])
@pytest.mark.parametrize("mode", ["literal", "closed-form"])
def test_stable_emission_keeps_float64_accuracy_in_float32(gl_context, n, mode):
    d = lobes.Delivery(mode=mode, n=n if mode == "literal" else None, n_range=(1.0, 1e5))
    for name in ("paper_cubic", "paper_combined"):
        dev, rel32 = lobe_error(name, d, n)
        _, rel64 = lobe_error(name, d, n)  # same grid
        c = np.linspace(0.5 ** (1 / n), 1, 50001).astype(np.float32).astype(np.float64)
        rel64 = np.max(np.abs(lobes.get(name).reference(c, n) - c ** n) / c ** n)
        assert dev < 5e-7, (name, n, dev)             # a few float32 ulps of 0.5..1
        assert rel32 < rel64 + 1e-6, (name, n, rel32, rel64)


def test_paper_monomial_form_fails_in_float32_at_large_n(gl_context):
    stable = lobes.Delivery(mode="literal", n=1000.0)
    paper = lobes.Delivery(mode="literal", n=1000.0, form="paper")
    dev_stable, _ = lobe_error("paper_cubic", stable, 1000.0)
    dev_paper, rel_paper = lobe_error("paper_cubic", paper, 1000.0)
    assert dev_paper > 1e-3 and dev_paper > 1000 * dev_stable
    assert rel_paper > 0.02  # vs the cubic's own 0.70 % in float64


def test_table_interpolation_for_fractional_slider_values(gl_context):
    """The table holds integer n; the error at fractional n stays near the method's own."""
    d = lobes.Delivery(n_range=(1.0, 256.0))
    worst_extra = 0.0
    for n in (1.255, 1.51, 2.53, 7.65, 24.97, 100.3, 255.745):
        _, rel = lobe_error("paper_combined", d, n)
        c = np.linspace(0.5 ** (1 / n), 1, 50001)
        own = np.max(np.abs(closed_forms.combined(c, n) - c ** n) / c ** n)
        worst_extra = max(worst_extra, rel - own)
    assert worst_extra < 4e-3
