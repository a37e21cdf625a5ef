"""Drawing BRDF Explorer's views with matplotlib (Agg), and writing image files.

Output: PNG, SVG or PDF, chosen by the file's extension. Every image brdfx writes
carries the output policy's marker (outputs.py) in its metadata (PNG "Software",
SVG/PDF "Creator"), so re-running a command replaces its previous image while a user's
own image is not overwritten without --force.
"""
from __future__ import annotations

import hashlib
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import outputs  # noqa: E402
from ..errors import BrdfxError  # noqa: E402
from . import framing, geometry  # noqa: E402

MARK = outputs.GENERATOR
FORMATS = (".png", ".svg", ".pdf")
_META_KEY = {".png": "Software", ".svg": "Creator", ".pdf": "Creator"}

def _rgb(*c):
    return tuple(v / 255.0 for v in c)


# BRDF Explorer's polar plot (PlotPolarWidget::paintGL, ParameterGroupWidget's
# drawColors), as its window shows them: guides (173, 255, 173) etc., a 2.5-pixel
# line shader that fades to its edges (Plots.frag), so they read thin and pale; the
# lobes 3 pixels wide in 0.65-level colours; the surface line black faded to grey 99.
BX_NORMAL = _rgb(173, 255, 173)
BX_INCIDENT = _rgb(173, 255, 255)
BX_MIRROR = _rgb(255, 173, 255)
BX_HEMISPHERE = _rgb(226, 226, 173)
BX_SURFACE = _rgb(99, 99, 99)
BX_COLORS = (_rgb(166, 0, 0), _rgb(0, 166, 0), _rgb(0, 0, 166), _rgb(166, 166, 0),
             _rgb(0, 166, 166), _rgb(166, 0, 166), _rgb(166, 166, 166))
BX_GUIDE_PX = 2.0              # line widths in pixels of the written image
BX_LOBE_PX = 3.0
# the label colours: the guides' hues, dark enough to read on white
NORMAL_COLOR, INCIDENT_COLOR, MIRROR_COLOR = _rgb(138, 217, 138), _rgb(121, 204, 217), \
    _rgb(217, 121, 217)
HEMISPHERE_COLOR = _rgb(203, 203, 173)
LABEL_COLORS = {"N": "#4d8a4d", "L": "#3f8290", "R": "#8f4f8f"}
SPHERE_DPI = 100
COLORS = ("#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
          "#e377c2", "#17becf", "#7f7f7f", "#bcbd22")


def bx_color(i: int):
    """BRDF Explorer's colour for the i-th file it loads."""
    return BX_COLORS[i % len(BX_COLORS)]


def color(i: int) -> str:
    return COLORS[i % len(COLORS)]


# ---------------------------------------------------------------- writing

def check_output(path, force: bool = False) -> str:
    """Validate an image path before any work (extension, the output policy); returns
    the extension."""
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    if ext not in FORMATS:
        raise BrdfxError(f"unsupported image format {ext or '(none)'!r}: use "
                         f"{', '.join(FORMATS)}", path)
    outputs.resolve(path, force)
    return ext


def save(fig, path, force: bool = False, dpi: int = 110) -> str:
    """Write fig to path (format from the extension) under the output policy."""
    path = os.fspath(path)
    ext = check_output(path, force)
    try:
        outputs.write(path, lambda fh: fig.savefig(fh, format=ext[1:], dpi=dpi,
                                                   metadata={_META_KEY[ext]: MARK}),
                      force, suffix=ext)
    finally:
        plt.close(fig)
    return path


class Drawings:
    """Pictures drawn once per key: a picture is a pure function of what it shows and
    of the code (which the result cache's keys hold). Add them, then run(): the kept
    ones come from the cache, the rest are drawn side by side in forked processes
    (drawing is CPU-bound Python: threads would take turns) and kept."""

    def __init__(self, force: bool = False):
        self.force = force
        self._jobs: list = []        # (kind, parts, compute, path or None)

    def picture(self, key, path, draw) -> int:
        """draw() writes path and returns a value (a caption, the path); run() gives
        the value, and a kept picture is written to path again."""
        def compute():
            value = draw()
            with open(path, "rb") as f:
                return value, np.frombuffer(f.read(), np.uint8)
        self._jobs.append(("picture", (key, os.path.splitext(os.fspath(path))[1]),
                           compute, path))
        return len(self._jobs) - 1

    def pixels(self, key, figure, dpi: int = 110) -> int:
        """run() gives the RGBA pixels of figure() drawn at dpi (kept as PNG)."""
        def compute():
            import io
            fig = figure()
            buf = io.BytesIO()
            try:
                fig.savefig(buf, format="png", dpi=dpi)
            finally:
                plt.close(fig)
            return np.frombuffer(buf.getvalue(), np.uint8)
        self._jobs.append(("pixels", (key, dpi), compute, None))
        return len(self._jobs) - 1

    def run(self) -> list:
        """The value of every job added, in order."""
        import io
        from PIL import Image
        from .. import cache, parallel
        store = cache.store()
        kept = [store.get(kind, parts) for kind, parts, _, _ in self._jobs]
        missed = [i for i, v in enumerate(kept) if v is None]
        for i, v in zip(missed, parallel.forked_map(lambda i: self._jobs[i][2](), missed)):
            store.put(self._jobs[i][0], self._jobs[i][1], v)
            kept[i] = v
        out = []
        for i, ((kind, _, _, path), v) in enumerate(zip(self._jobs, kept)):
            if kind == "pixels":
                out.append(np.asarray(Image.open(io.BytesIO(v.tobytes())).convert("RGBA")))
                continue
            value, picture = v
            if i not in missed:
                outputs.write(path, picture.tobytes(), self.force,
                              suffix=os.path.splitext(os.fspath(path))[1])
            out.append(value)
        return out


def save_stacked(pictures, path, force: bool = False) -> str:
    """Write RGBA pictures of one width, top to bottom, as one PNG under the output
    policy (marked as brdfx's, like save)."""
    from PIL import Image, PngImagePlugin
    path = os.fspath(path)
    if check_output(path, force) != ".png":
        raise BrdfxError("a stacked picture is written as PNG only", path)
    if len({p.shape[1] for p in pictures}) != 1:
        raise ValueError(f"pictures of widths {[p.shape[1] for p in pictures]}")
    info = PngImagePlugin.PngInfo()
    info.add_text(_META_KEY[".png"], MARK)
    image = Image.fromarray(np.concatenate(pictures, axis=0), "RGBA")
    outputs.write(path, lambda fh: image.save(fh, "PNG", pnginfo=info), force,
                  suffix=".png")
    return path


def digest(data) -> str:
    """A SHA-256 of JSON-like data (what a chart draws), as a Drawings key."""
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), default=float)
    return hashlib.sha256(text.encode()).hexdigest()


# ---------------------------------------------------------------- polar plot

def _polar_theta_v(n: int) -> np.ndarray:
    """theta_V (degrees) of BRDF Explorer's polar samples: |a - 90 deg|."""
    if n != geometry.POLAR_SAMPLES:     # a curve is always sampled at the polar angles
        raise ValueError(f"{n} polar samples, not {geometry.POLAR_SAMPLES}")
    return np.abs(np.degrees(geometry.polar_angles()) - 90.0)


def frame_text(ax, frame: framing.Frame, extra: str = "") -> None:
    """The frame's rule and what it clipped, in small grey text under the axes."""
    text = "; ".join(t for t in (frame.rule, frame.note(), extra) if t)
    ax.text(0.0, -0.01, text, transform=ax.transAxes, fontsize=6.5, color="0.35",
            ha="left", va="top", wrap=True)


def _px(ax, px: float) -> float:
    """A line width of px pixels of the written image, in points."""
    return px * 72.0 / ax.figure.dpi


def _guide_end(d, g: float, frame: framing.Frame) -> float:
    """How far along unit direction d (x, y) from the origin a guide of length g
    stays inside the frame."""
    t = g
    if abs(d[0]) > 1e-12:
        t = min(t, (frame.xlim[1] if d[0] > 0 else -frame.xlim[0]) / abs(d[0]))
    if d[1] > 1e-12:
        t = min(t, frame.ylim[1] / d[1])
    return t


def polar_axes(ax, series, theta_in: float, caption: str | None = None,
               log: bool = False, view: str = "bx", vmax: float | None = None,
               note: bool = True, least: float = 1.0,
               legend: bool = True, scale_mark: bool = True) -> framing.Frame:
    """Draw polar curves as BRDF Explorer does: radius b in direction (cos a, sin a),
    incident side left, normal, surface line, incident and mirror directions and the
    unit hemisphere, framed by `framing` (view "bx" or "fit", --max); "bx" also in
    BRDF Explorer's colours and line widths. series: dicts with 'xy' (S, 2), 'label',
    'color', optional 'style' and 'width'. The N, L and R labels sit beside their
    guides (never on a guide line); the legend and the frame's words go under the
    plot area. Returns the frame (with the clipped sample counts)."""
    curves = []
    for s in series:
        xy = np.asarray(s["xy"], dtype=np.float64)
        curves.append((np.hypot(xy[:, 0], xy[:, 1]), _polar_theta_v(len(xy))))
    frame = framing.polar_frame(view, curves, vmax, least)
    g = frame.guide
    ti = np.radians(theta_in)
    bx = view == "bx"
    colors = ((BX_SURFACE, BX_NORMAL, BX_INCIDENT, BX_MIRROR, BX_HEMISPHERE) if bx else
              ((0, 0, 0), NORMAL_COLOR, INCIDENT_COLOR, MIRROR_COLOR, HEMISPHERE_COLOR))
    lw = _px(ax, BX_GUIDE_PX) if bx else 1.6
    surface, normal, incident, mirror, hemi = colors
    dirs = {"N": (0.0, 1.0), "L": (-np.sin(ti), np.cos(ti)), "R": (np.sin(ti), np.cos(ti))}
    ax.plot([-g, g], [0, 0], color=surface, lw=lw, zorder=1, solid_capstyle="butt")
    for name, col in (("N", normal), ("L", incident), ("R", mirror)):
        d = dirs[name]
        ax.plot([0, d[0] * g], [0, d[1] * g], color=col, lw=lw, zorder=1,
                solid_capstyle="butt")
    a = np.linspace(0, np.pi, 181)
    ax.plot(np.cos(a), np.sin(a), color=hemi, lw=lw, zorder=1)   # radius 1
    # each label in the quarter beside its line's tip that no guide passes through:
    # L (up-left line) below-left of its tip, R below-right, N to the right
    for name, (ha, va, off) in (("L", ("right", "top", (-4, -2))),
                                ("R", ("left", "top", (4, -2))),
                                ("N", ("left", "top", (4, 0)))):
        d = dirs[name]
        t = 0.92 * _guide_end(d, g, frame)
        ax.annotate(name, (d[0] * t, d[1] * t), xytext=off, textcoords="offset points",
                    color=LABEL_COLORS[name], ha=ha, va=va, fontsize=9,
                    fontweight="bold", annotation_clip=True)
    if scale_mark:
        ax.text(1.0, -0.01, "1" if not log else "1: log10(b+1) = 1, b = 9",
                color="#888888", fontsize=7, ha="center", va="top", clip_on=True)
    for s in series:
        x, y, k = framing.clip_polyline(*np.asarray(s["xy"]).T, frame)
        if s.get("label"):
            frame.clipped[s["label"]] = k
        width = s.get("width", 1.8)
        if bx and s.get("style", "-") == "-" and "width" not in s:
            width = _px(ax, BX_LOBE_PX)
        ax.plot(x, y, color=s.get("color", "C0"), ls=s.get("style", "-"),
                lw=width, label=s.get("label"), zorder=3)
    ax.set_xlim(*frame.xlim)
    ax.set_ylim(*frame.ylim)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)
    words = "; ".join(t for t in (frame.rule, frame.note()) if t) if note else ""
    if legend and any(s.get("label") for s in series):
        ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.005), fontsize=8,
                  frameon=False, ncol=2 if len(series) > 3 else 1,
                  title=words or None, title_fontsize=6.5, alignment="left")
    elif words:
        frame_text(ax, frame)
    if caption:
        ax.set_title(caption, fontsize=8)
    return frame


def cartesian_axes(ax, series, theta_in: float, ylabel: str = "b",
                   caption: str | None = None, view: str = "bx",
                   vmax: float | None = None, signed: bool = False,
                   note: bool = True) -> framing.Frame:
    """Value against theta_V (degrees; positive = mirror side), BRDF Explorer's
    cartesian plot, framed by `framing`. series: dicts with 'x' (degrees), 'y',
    'label', 'color'. Returns the frame (with the clipped sample counts)."""
    frame = framing.cartesian_frame(view, [(s["y"], s["x"]) for s in series], vmax,
                                    signed)
    for s in series:
        y = np.asarray(s["y"], dtype=np.float64)
        if s.get("label"):
            frame.clipped[s["label"]] = int((np.isfinite(y) & ~frame.inside(
                np.asarray(s["x"]), np.nan_to_num(y))).sum())
        ax.plot(s["x"], y, color=s.get("color", "C0"), ls=s.get("style", "-"),
                lw=s.get("width", 1.6), label=s.get("label"))
    ax.axvline(theta_in, color=MIRROR_COLOR, lw=1.5, zorder=0)
    ax.axvline(-theta_in, color=INCIDENT_COLOR, lw=1.5, zorder=0)
    ax.axhline(0, color="black", lw=0.8, zorder=0)
    ax.set_xlim(*frame.xlim)
    ax.set_ylim(*frame.ylim)
    ax.set_xticks([-90, -45, 0, 45, 90])
    ax.set_xlabel("theta_V (degrees; + = mirror side)")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    if any(s.get("label") for s in series):
        ax.legend(fontsize=8, frameon=False)
    words = "; ".join(t for t in (frame.rule, frame.note()) if t) if note else ""
    if caption or words:
        ax.set_title("\n".join(t for t in (caption, words) if t), fontsize=8)
    return frame


def sphere_axes(ax, image, title: str | None = None) -> None:
    ax.imshow(geometry.to_8bit(image), interpolation="nearest")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=8)


def sphere_bands(size: int, footer_lines: int) -> tuple[int, int]:
    """(top, bottom) pixel heights of the caption bands around a sphere image: the
    name above, footer_lines of footer below, none under 128 pixels."""
    if size < 128:
        return 0, 0
    line = min(10.0, size / 32.0) * SPHERE_DPI / 72.0 * 1.3
    return int(np.ceil(line + 6)), int(np.ceil(line * footer_lines + 6))


def sphere_figure(images, labels, footer_text: str):
    """One panel per image at exactly one image pixel per output pixel, with the file
    name in a band above and footer_text in a band below, on BRDF Explorer's grey, so
    no text covers the sphere (PNG: k * size wide, size plus the bands high; no bands
    below 128 pixels, where the caller's printed line says it). The font scales with
    the size and shrinks until the text fits the panel (left out where it cannot fit
    at 5 points)."""
    size = images[0].shape[0]
    k = len(images)
    top, bottom = sphere_bands(size, footer_text.count("\n") + 1)
    H = size + top + bottom
    grey = (geometry.SPHERE_BACKGROUND,) * 3
    fig = plt.figure(figsize=(k * size / SPHERE_DPI, H / SPHERE_DPI), dpi=SPHERE_DPI,
                     facecolor=grey)
    for i, (img, label) in enumerate(zip(images, labels)):
        ax = fig.add_axes([i / k, bottom / H, 1.0 / k, size / H])
        ax.imshow(geometry.to_8bit(img), interpolation="nearest", aspect="auto")
        ax.set_axis_off()
        if not top:
            continue
        for y, va, text, color in ((1 - 3 / H, "top", label, "white"),
                                   (3 / H, "bottom", footer_text, "0.9")):
            t = fig.text((i + 0.5) / k, y, text, ha="center", va=va,
                         fontsize=min(10.0, size / 32.0), color=color)
            fit_text(fig, t, size * 0.98)
    return fig


def fit_text(fig, text, width_px: float, smallest: float = 5.0) -> bool:
    """Shrink a text's font until its box is at most width_px wide; a text that does
    not fit even at the smallest size is hidden (False): never drawn clipped."""
    renderer = fig.canvas.get_renderer()
    while True:
        if text.get_window_extent(renderer).width <= width_px:
            return True
        if text.get_fontsize() * 0.9 < smallest:
            text.set_visible(False)
            return False
        text.set_fontsize(text.get_fontsize() * 0.9)


def lobe3d_axes(ax, surfaces, L, caption: str | None = None, view: str = "bx",
                vmax: float | None = None) -> framing.Frame:
    """surfaces: dicts with 'points' (T, P, 3), 'theta_v' (T, P) degrees, 'label',
    'color'. One file is drawn as a shaded surface, several as wireframes in their
    colours; points beyond the box are not drawn (counted in the returned frame)."""
    single = len(surfaces) == 1
    radii = []
    for s in surfaces:
        p = np.asarray(s["points"], dtype=np.float64)
        radii.append(np.linalg.norm(p, axis=-1))
    half, rule = framing.lobe3d_half(view, [(r, s["theta_v"]) for r, s in
                                            zip(radii, surfaces)], vmax)
    frame = framing.Frame((-half, half), (-half, half), 0.0, rule)
    for s, r in zip(surfaces, radii):
        p = np.asarray(s["points"], dtype=np.float64).copy()
        bad = ~np.all(np.isfinite(p), axis=-1)
        p[bad] = 0.0
        reach = np.maximum(np.max(np.abs(p), axis=-1) / half, -p[..., 2] / 1e-9)
        out = bad | (reach > 1.0)          # beyond the box (or below the surface)
        frame.clipped[s.get("label") or f"surface {len(frame.clipped) + 1}"] = int(out.sum())
        # clipped points move onto the box along their ray (a clean cut, as GL clips),
        # except near grazing, where a 1/N.V BRDF would draw a skirt along the floor
        p = np.where(out[..., None], p / np.maximum(reach, 1.0)[..., None], p)
        p[bad | (out & (np.asarray(s["theta_v"]) > framing.FIT_MAX_THETA_DEG))] = np.nan
        if single:
            ax.plot_surface(p[..., 0], p[..., 1], p[..., 2], color=s["color"], alpha=0.8,
                            linewidth=0, antialiased=True, shade=True)
            ax.plot([], [], color=s["color"], label=s.get("label"))
        else:
            ax.plot_wireframe(p[..., 0], p[..., 1], p[..., 2], color=s["color"],
                              linewidth=0.5, rstride=3, cstride=4, label=s.get("label"))
    L = np.asarray(L, dtype=np.float64)
    guide = framing.LOBE3D_GUIDE if view == "bx" else half
    for name, d in (("L", L), ("R", L * [-1, -1, 1]), ("N", (0, 0, 1))):
        d = np.asarray(d, dtype=np.float64)
        t = min([guide] + [half / abs(x) for x in d if abs(x) > 1e-12])  # stay in the box
        ax.plot([0, d[0] * t], [0, d[1] * t], [0, d[2] * t], color=LABEL_COLORS[name],
                lw=2)
        ax.text(d[0] * t * 1.06, d[1] * t * 1.06, d[2] * t * 1.06, name, fontsize=11,
                fontweight="bold", color=LABEL_COLORS[name], ha="center", va="bottom")
    a = np.linspace(0, 2 * np.pi, 61)
    if half >= 1.0:
        ax.plot(np.cos(a), np.sin(a), np.zeros_like(a), color=(0.8, 0.8, 0), lw=1)
    g = np.linspace(-half, half, 2)
    gx, gy = np.meshgrid(g, g)
    ax.plot_surface(gx, gy, np.zeros_like(gx), color="0.85", alpha=0.3)
    ax.set_xlim(-half, half)
    ax.set_ylim(-half, half)
    ax.set_zlim(0, half)
    ax.set_box_aspect((2, 2, 1), zoom=1.15)
    ax.view_init(elev=25, azim=-60)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.legend(fontsize=8, loc="upper left")
    words = "; ".join(t for t in (frame.rule, frame.note()) if t)
    ax.set_title("\n".join(t for t in (caption, words) if t), fontsize=8)
    return frame


def new_figure(w: float = 7.0, h: float = 4.5, **kw):
    return plt.figure(figsize=(w, h), **kw)


def footer(fig, text: str) -> None:
    """The caption line under a figure (the numbers it shows)."""
    fig.text(0.5, 0.01, text, ha="center", va="bottom", fontsize=7.5, wrap=True)
