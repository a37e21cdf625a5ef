"""Paths shared by the views/checks/claims tests (the `backend` fixture is conftest's)."""
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BRDFS = ROOT / "brdfs"
BAD = Path(__file__).resolve().parent / "brdfs_bad"
# BRDF Explorer's shipped files, when a local copy is named (they are not in the project)
REF = Path(os.environ.get("BRDFX_REFERENCE_BRDFS", "/nonexistent"))


def text_boxes(fig, texts=None):
    """Display-space bounding boxes of the figure's visible, non-empty texts (or of
    `texts`), measured with the figure's own renderer."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    if texts is None:
        from matplotlib.text import Text      # not a legend's TextArea around its Text
        texts = [t for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]
        # tick labels outside an axis's view interval exist but are not drawn
        ticks, drawn = set(), set()
        for ax in fig.axes:
            for axis in ax._axis_map.values():
                for tk in axis.get_major_ticks() + axis.get_minor_ticks():
                    ticks |= {tk.label1, tk.label2}
                for tk in axis._update_ticks():
                    drawn |= {tk.label1, tk.label2}
        texts = [t for t in texts if t not in ticks or t in drawn]
    return [(getattr(t, "get_text", lambda: type(t).__name__)(), t.get_window_extent(renderer))
            for t in texts]


def overlapping(boxes):
    """Pairs of (text, text) whose boxes overlap."""
    out = []
    for i, (a, ba) in enumerate(boxes):
        for b, bb in boxes[i + 1:]:
            if ba.overlaps(bb):
                out.append((a, b))
    return out


def png_size(path):
    """(width, height) from a PNG's IHDR chunk."""
    data = Path(path).read_bytes()[:24]
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


# a shader whose loop never ends (k < 1 at its default): the printers must cut it
ENDLESS = """analytic
::begin parameters
float k 0 1 0
::end parameters
::begin shader
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)
{
    float s = 0.0;
    while (k < 1.0) { s += 1.0; }
    return vec3(s);
}
::end shader
"""


def line_points(ax, lines=None, step_px=0.5):
    """Display-space points every step_px along each visible line of ax (or `lines`):
    {line: (K, 2) array}, NaN gaps left out."""
    import numpy as np
    out = {}
    for line in (ax.get_lines() if lines is None else lines):
        if not line.get_visible():
            continue
        xy = ax.transData.transform(np.column_stack(line.get_data()).astype(float))
        pts = []
        for a, b in zip(xy[:-1], xy[1:]):
            if not (np.isfinite(a).all() and np.isfinite(b).all()):
                continue
            k = max(2, int(np.hypot(*(b - a)) / step_px) + 1)
            pts.append(a + np.linspace(0, 1, k)[:, None] * (b - a))
        if pts:
            out[line] = np.concatenate(pts)
    return out


def lines_through(box, points, pad=0.0):
    """The lines of `points` (line_points' dict) with a point inside box."""
    hit = []
    for line, p in points.items():
        inside = ((p[:, 0] > box.x0 - pad) & (p[:, 0] < box.x1 + pad)
                  & (p[:, 1] > box.y0 - pad) & (p[:, 1] < box.y1 + pad))
        if inside.any():
            hit.append(line)
    return hit


def pixels(fig):
    """The figure as drawn by Agg: (H, W, 3) uint8, row 0 at the top."""
    import numpy as np
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


class Calls:
    """Calls counted across processes (drawings run in forked children): one line each
    in a file."""

    def __init__(self, path):
        self.path = Path(path)
        self.path.write_text("")

    def add(self, what="1"):
        with open(self.path, "a") as f:
            f.write(f"{what}\n")

    def lines(self) -> list[str]:
        return self.path.read_text().splitlines()

    def __len__(self):
        return len(self.lines())
