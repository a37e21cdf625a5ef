"""`brdfx polar --view bx` looks like BRDF Explorer: its colours and line widths read
back from the drawn pixels, labels beside (never on) the guides, n in the title."""
import numpy as np
import pytest

from brdfexplorer_export.backends import open_program
from brdfexplorer_export.brdf.file import load_file
from brdfexplorer_export.cli import main
from brdfexplorer_export.views import compose, plots
from viewhelpers import BRDFS, line_points, lines_through, pixels, png_size, text_boxes

# BRDF Explorer's colours as its window shows them (PlotPolarWidget, drawColors)
LOBE, N_GUIDE, L_GUIDE, R_GUIDE = (166, 0, 0), (173, 255, 173), (173, 255, 255), (255, 173, 255)
HEMI, SURFACE = (226, 226, 173), (99, 99, 99)


def polar(bare, *stems, theta_in=45.0):
    items = [compose.Item(BRDFS / f"{s}.brdf", load_file(BRDFS / f"{s}.brdf"),
                          open_program(BRDFS / f"{s}.brdf", "numpy"), {}) for s in stems]
    return compose.polar(items, compose.Options(theta_in=theta_in, bare=bare))


@pytest.fixture(scope="module")
def bare():
    c = polar(True, "blinn_phong")
    yield c.fig, pixels(c.fig)
    plots.plt.close(c.fig)


def near(img, rgb, tol=2):
    return np.all(np.abs(img.astype(int) - rgb) <= tol, axis=-1)


def to_px(fig, ax, x, y):
    """(row, col) of data point (x, y)."""
    dx, dy = ax.transData.transform((x, y))
    return int(round(fig.bbox.height - dy - 0.5)), int(round(dx - 0.5))


def test_bare_is_brdf_explorers_widget_size(tmp_path, capsys):
    out = tmp_path / "p.png"
    assert main(["polar", str(BRDFS / "blinn_phong.brdf"), "--bare", "-o", str(out)]) == 0
    assert png_size(out) == (512, 300)
    capsys.readouterr()


def test_guides_and_lobe_in_brdf_explorers_colours(bare):
    fig, img = bare
    ax = fig.axes[0]
    s45, a30 = np.sqrt(0.5), np.radians(150)
    for rgb, (x, y) in ((N_GUIDE, (0.0, 1.6)), (L_GUIDE, (-1.1 * s45, 1.1 * s45)),
                        (R_GUIDE, (1.6 * s45, 1.6 * s45)), (SURFACE, (-1.5, 0.0)),
                        (HEMI, (np.cos(a30), np.sin(a30)))):
        r, c = to_px(fig, ax, x, y)
        win = img[r - 2:r + 3, c - 2:c + 3]
        assert near(win, rgb).any(), (rgb, win.reshape(-1, 3).tolist())
    assert near(img, LOBE).sum() > 300          # the lobe, 3 px wide, in (166, 0, 0)
    for old in ((214, 39, 40), (138, 217, 138), (121, 204, 217), (20, 20, 20)):
        assert not near(img, old, 1).any(), old      # brdfx's former palette is gone


def test_guides_thin_lobe_three_pixels(bare):
    fig, img = bare
    ax = fig.axes[0]
    r, c = to_px(fig, ax, 0.0, 1.5)               # a row across the normal guide only
    row = img[r, c - 8:c + 9].astype(int)
    inked = int((np.abs(row - 255).max(axis=-1) > 8).sum())
    assert 1 <= inked <= 3, row.tolist()
    r, c = to_px(fig, ax, -1.2, 0.0)               # a column across the surface line
    col = img[r - 8:r + 9, c].astype(int)
    assert 1 <= int((np.abs(col - 255).max(axis=-1) > 8).sum()) <= 3


def test_labels_beside_not_on_their_guides():
    for theta in (0.0, 20.0, 45.0, 80.0):
        c = polar(False, "blinn_phong", "paper_combined", theta_in=theta)
        ax = c.fig.axes[0]
        boxes = [(t, b) for t, b in text_boxes(c.fig) if t in ("N", "L", "R")]
        assert {t for t, _ in boxes} == {"N", "L", "R"}
        guides = {ln: p for ln, p in line_points(ax).items() if ln.get_label()[:1] == "_"}
        for t, b in boxes:
            assert not lines_through(b, guides, pad=1.0), (theta, t)
        plots.plt.close(c.fig)


def test_title_names_n():
    c = polar(False, "blinn_phong")
    assert "n=100" in c.fig.axes[0].get_title()
    plots.plt.close(c.fig)


def test_lobe3d_large_with_its_guides_named():
    item = compose.Item(BRDFS / "blinn_phong.brdf", load_file(BRDFS / "blinn_phong.brdf"),
                        open_program(BRDFS / "blinn_phong.brdf", "numpy"), {})
    c = compose.lobe3d([item], compose.Options())
    boxes = dict((t, b) for t, b in text_boxes(c.fig))
    assert {"L", "R", "N"} <= set(boxes)
    W, H = c.fig.bbox.width, c.fig.bbox.height
    assert W >= 900                                   # was 700 pixels wide
    drawn = c.fig.axes[0].get_tightbbox(c.fig.canvas.get_renderer())
    assert drawn.width > 0.7 * W                      # the box fills the figure
    plots.plt.close(c.fig)
