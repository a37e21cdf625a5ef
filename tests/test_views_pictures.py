"""Each changed picture rendered, and a property checked that could fail: the size
asked for, labels present, inside and not overlapping, the numbers they show."""
import re

import numpy as np
import pytest

from brdfexplorer_export.analysis import measure
from brdfexplorer_export import cache, outputs, parallel
from brdfexplorer_export.backends import open_program
from brdfexplorer_export.cli import main
from brdfexplorer_export.views import figures, geometry, plots
from viewhelpers import (BRDFS, line_points, lines_through, overlapping, pixels,
                         png_size, text_boxes)


def sphere_rows(size, lines=2):
    """(top, bottom) caption bands: the PNG is size + top + bottom pixels high."""
    return plots.sphere_bands(size, lines)


@pytest.mark.parametrize("size", [96, 256, 480])
def test_sphere_size_is_the_image_size(tmp_path, capsys, backend, size):
    out = tmp_path / "s.png"
    top, bottom = sphere_rows(size)
    assert main(["sphere", str(BRDFS / "blinn_phong.brdf"), "--size", str(size),
                 "--backend", backend, "-o", str(out)]) == 0
    assert png_size(out) == (size, size + top + bottom)
    printed = capsys.readouterr().out
    assert "light theta 90 deg (theta_in 45 doubled" in printed   # said in words
    assert main(["sphere", str(BRDFS / "blinn_phong.brdf"), str(BRDFS / "schlick.brdf"),
                 "--size", str(size), "--backend", backend, "-o", str(out)]) == 0
    assert png_size(out) == (2 * size, size + top + bottom)
    capsys.readouterr()


def test_sphere_pixels_rounded_as_brdf_explorer(tmp_path, capsys):
    """GL writes round(x * 255): the 0.25 background is 64 and a saturated pixel 255
    (truncation gave 63 and 254); the sphere's pixels are the image's, one to one."""
    import matplotlib.image
    size = 128
    out = tmp_path / "s.png"
    assert main(["sphere", str(BRDFS / "blinn_phong.brdf"), "--size", str(size),
                 "--exposure", "3", "-o", str(out)]) == 0
    capsys.readouterr()
    png = np.round(matplotlib.image.imread(out)[..., :3] * 255).astype(int)
    top, _ = sphere_rows(size)
    disc = png[top:top + size]
    sph = geometry.sphere_image(open_program(BRDFS / "blinn_phong.brdf", "numpy"),
                                size=size, exposure=3)
    assert disc[0, 0].tolist() == [64, 64, 64]
    assert disc.max() == 255
    assert np.array_equal(disc, geometry.to_8bit(sph.image))


SHADOW = """analytic
::begin parameters
float k 0 1 1
::end parameters
::begin shader
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    return vec3(k / dot(N, L));
}
::end shader
"""


def test_shadow_line_as_brdf_explorer_draws_it(tmp_path):
    """A BRDF k / N.L times N.L is k wherever N.L > 0, however small: the shadow line's
    pixels are lit or black by the sign of N.L that BRDF Explorer's float light
    direction gives. At theta 2 x 45 deg its cos is -4.4e-8 in float, so the pixels
    with x = -y (N.L = 0 exactly) are black; a float64 light (cos = 6e-17) lit them."""
    path = tmp_path / "shadow.brdf"
    path.write_text(SHADOW)
    size = 64
    sph = geometry.sphere_image(open_program(path, "numpy"), size=size)
    L = geometry.sphere_light()
    assert L[2] < 0 and abs(L[2]) < 1e-7
    line = [sph.image[i, i] for i in range(size) if sph.inside[i, i]]   # world x = -y
    assert len(line) > 20 and np.all(np.asarray(line) == 0.0)
    lit = [sph.image[i, i + 2] for i in range(size - 2) if sph.inside[i, i + 2]]
    assert np.all(np.asarray(lit) > 0.99)          # one step to the lit side: k = 1


@pytest.mark.parametrize("size", [128, 256, 1024])
def test_sphere_titles_inside_and_apart(size):
    img = np.full((size, size, 3), 0.25)
    names = ["paper_combined_closed_form.brdf", "blinn_phong.brdf"]
    footer = ("light theta 90 deg = 2 x 45 (BRDF Explorer's double "
              "theta)\nphi 45, exposure 0, gamma 2.2, * N.L")
    fig = plots.sphere_figure([img, img], names, footer)
    boxes = text_boxes(fig)
    assert {t for t, _ in boxes} >= set(names)         # the names always fit
    W, H = fig.bbox.width, fig.bbox.height
    top, bottom = sphere_rows(size)
    assert (W, H) == (2 * size, size + top + bottom)
    r = size / 2 / geometry.SPHERE_MARGIN
    for t, b in boxes:                        # each text inside one panel
        panel = int((b.x0 + b.x1) / 2 // size)
        assert panel * size - 0.5 <= b.x0 and b.x1 <= (panel + 1) * size + 0.5, t
        assert 0 <= b.y0 and b.y1 <= H, t
        # and off the sphere: the disc is centred in the panel, between the bands
        cx, cy = panel * size + size / 2, bottom + size / 2
        nx = np.clip(cx, b.x0, b.x1) - cx
        ny = np.clip(cy, b.y0, b.y1) - cy
        assert np.hypot(nx, ny) >= r, t
    assert not overlapping(boxes)
    plots.plt.close(fig)


def test_polar_and_cartesian_diff(tmp_path, capsys, backend):
    a, b = BRDFS / "paper_combined.brdf", BRDFS / "blinn_phong.brdf"
    ca = geometry.polar_curve(open_program(a, backend), 45, 45, {"n": 25.0})
    cb = geometry.polar_curve(open_program(b, backend), 45, 45, {"n": 25.0})
    expect = np.max(np.abs(ca.b.astype(np.float64) - cb.b))
    for command in ("polar", "cartesian"):
        out = tmp_path / f"{command}.png"
        assert main([command, str(a), str(b), "--diff", "--param", "n=25",
                     "--backend", backend, "-o", str(out)]) == 0
        text = capsys.readouterr().out
        got = float(re.search(r"max \|A - B\| = ([0-9.e+-]+)", text).group(1))
        assert np.isclose(got, expect, rtol=2e-3), text
        assert outputs.written_by_brdfx(out)


@pytest.fixture(scope="module")
def drawn(tmp_path_factory):
    """Every figure of `brdfx figures`, kept open: {name: (figure, caption)}. Drawn from
    the NumPy evaluator: these are checks of the pictures' layout; the GL backend's
    figures are written and their captions checked in test_views_figures.py."""
    backend = "numpy"
    kept = {}
    real_save = plots.save

    def keep(fig, path, force=False, dpi=110):
        fig.canvas.draw()
        kept[str(path)] = fig
        return real_save(fig, path, force, dpi)

    mp = pytest.MonkeyPatch()
    mp.setattr(plots, "save", keep)
    mp.setattr(plots.plt, "close", lambda fig=None: None)   # keep them to inspect
    # drawn here, in this process (not in forked ones), and not taken from the cache
    mp.setattr(cache, "_STORE", cache.Store(str(tmp_path_factory.mktemp("cache"))))
    parallel.set_jobs(1)
    try:
        folder = tmp_path_factory.mktemp("figs")
        lines = figures.figures(measure.source(str(BRDFS), backend), str(folder))
    finally:
        mp.undo()
        parallel.set_jobs(None)
    out = {}
    for name, line in zip(figures.NAMES, lines):
        path = str(folder / f"{name}.png")
        out[name] = (kept[path], line)
    yield out
    for fig, _ in out.values():
        plots.plt.close(fig)


def test_figure2_arrow_points_at_the_rise(drawn):
    fig, caption = drawn["figure2_cubic_n25"]
    x_top = float(re.search(r"rises to [0-9.]+ at x = ([0-9.]+) deg", caption).group(1))
    ann = [a for a in fig.axes[0].texts if a.get_text().startswith("off scale")]
    assert len(ann) == 1
    assert abs(ann[0].xy[0] - x_top) < 0.06 and ann[0].xy[1] == figures.FIG2_TOP
    assert not overlapping(text_boxes(fig, fig.axes[0].texts + [
        fig.axes[0].get_legend()]))


def test_figure4c_shows_the_exact_lobe(drawn):
    fig, caption = drawn["figure4_cubic_artifact"]
    ax = fig.axes[2]
    exact = [ln for ln in ax.get_lines() if ln.get_label() == "blinn_phong.brdf"][0]
    x, y = np.asarray(exact.get_xdata()), np.asarray(exact.get_ydata())
    assert np.all(np.isfinite(x)) and np.all(np.isfinite(y))     # nothing clipped
    peak = np.max(np.hypot(x, y))
    assert peak > 1.3 and peak < ax.get_ylim()[1]                # and at unit scale
    assert re.search(r"\(\d+ of its 361 samples lie beyond", caption)


def test_figure8_fixed_gain_and_noise_floor(drawn):
    for name in ("figure6_gg_in_brdf_explorer", "figure8_octave_power_in_brdf_explorer"):
        fig, caption = drawn[name]
        levels = int(re.search(r"max pixel difference (\d+)/255", caption).group(1))
        diff_ax = [a for a in fig.axes if "|difference|" in a.get_title()][0]
        if levels:
            assert f"x {figures.DIFF_GAIN}" in diff_ax.get_title()
        shown = np.asarray(diff_ax.get_images()[0].get_array()) / 255.0   # 8-bit, as GL
        assert np.isclose(shown.max(), min(1.0, levels * figures.DIFF_GAIN / 255.0),
                          atol=0.5 / 255)
    assert "0/255" in drawn["figure8_octave_power_in_brdf_explorer"][1]


def test_figure7_title_and_threshold_legends(drawn):
    fig, _ = drawn["figure7_every_method_error_vs_n"]
    assert fig.axes[0].get_title().startswith("Figure 7:")
    legends = [t.get_text() for ax in fig.axes[:2] for t in ax.get_legend().get_texts()]
    assert any("0.5/255" in t for t in legends) and any("0.02 %" in t for t in legends)


def test_figures_help_lists_2_to_8(capsys):
    assert main(["figures", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert all(f" {k}:" in text for k in range(2, 9)), text
    assert len(figures.NAMES) == 7          # and every one of them is written


# ---------------------------------------------------------------- generic checks


def test_no_two_series_share_colour_and_style(drawn):
    from matplotlib.colors import to_rgba
    for name, (fig, _) in drawn.items():
        for ax in fig.axes:
            seen = {}
            for ln in ax.get_lines():
                if ln.get_label().startswith("_"):
                    continue
                key = (to_rgba(ln.get_color()), ln.get_linestyle())
                assert key not in seen, (name, ln.get_label(), seen.get(key))
                seen[key] = ln.get_label()


def test_texts_apart_in_every_figure(drawn):
    for name, (fig, _) in drawn.items():
        assert not overlapping(text_boxes(fig)), name


def test_guide_labels_off_their_lines_and_the_legend(drawn):
    for name in ("figure4_cubic_artifact", "figure6_gg_in_brdf_explorer",
                 "figure8_octave_power_in_brdf_explorer"):
        fig, _ = drawn[name]
        ax = [a for a in fig.axes if any(t.get_text() == "L" for t in a.texts)][0]
        guides = {ln: p for ln, p in line_points(ax).items()
                  if ln.get_label().startswith("_")}
        boxes = dict(text_boxes(fig, [t for t in ax.texts if t.get_text() in "NLR"]))
        legend = ax.get_legend().get_window_extent(fig.canvas.get_renderer())
        for t, b in boxes.items():
            assert not lines_through(b, guides, pad=1.0), (name, t)
            assert not b.overlaps(legend), (name, t)


def _changed_by(fig, artist) -> int:
    """Pixels that artist changes in fig: a series that lies hidden under others
    changes none."""
    with_it = pixels(fig)
    artist.set_visible(False)
    without = pixels(fig)
    artist.set_visible(True)
    return int(np.any(with_it != without, axis=-1).sum())


def test_every_series_visible_where_curves_coincide(drawn):
    fig, _ = drawn["figure8_octave_power_in_brdf_explorer"]
    ax = fig.axes[0]
    for ln in ax.get_lines():
        if not ln.get_label().startswith("_"):
            assert _changed_by(fig, ln) > 300, ln.get_label()    # octave_power too
    fig, _ = drawn["figure5_f_and_g_n25"]
    gg = [ln for ln in fig.axes[0].get_lines() if ln.get_label().startswith("gg")][0]
    assert _changed_by(fig, gg) > 2000


def test_a_panel_all_below_one_level_says_so(drawn):
    for name in ("figure6_gg_in_brdf_explorer", "figure8_octave_power_in_brdf_explorer"):
        fig, caption = drawn[name]
        levels = int(re.search(r"max pixel difference (\d+)/255", caption).group(1))
        diff_ax = [a for a in fig.axes if "|difference|" in a.get_title()][0]
        said = "below 1/255 everywhere" in diff_ax.get_title()
        assert said == (levels == 0), (name, diff_ax.get_title())


def test_figure_explorer_panels_fill_their_image(drawn):
    for name in ("figure6_gg_in_brdf_explorer", "figure8_octave_power_in_brdf_explorer"):
        img = pixels(drawn[name][0])
        blank_rows = np.all(img >= 250, axis=(1, 2)).mean()
        assert blank_rows < 0.2, (name, blank_rows)


def test_figure2_says_why_f_returns_at_90(drawn):
    fig, _ = drawn["figure2_cubic_n25"]
    ax = fig.axes[0]
    back = [a for a in ax.texts if "falls back" in a.get_text()]
    assert len(back) == 1 and back[0].xy[0] > 85
    box = text_boxes(fig, back)[0][1]
    assert box.x1 <= ax.get_window_extent().x1          # inside the plot, not cut
