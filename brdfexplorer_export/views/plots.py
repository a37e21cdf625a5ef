"""Drawing BRDF Explorer's views with matplotlib (Agg), and writing image files.

Output: PNG, SVG or PDF, chosen by the file's extension. Every image brdfx writes
carries the output policy's marker (outputs.py) in its metadata (PNG "Software",
SVG/PDF "Creator"), so re-running a command replaces its previous image while a user's
own image is not overwritten without --force.
"""
from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import outputs  # noqa: E402
from ..errors import BrdfxError  # noqa: E402
from . import framing  # noqa: E402

MARK = outputs.GENERATOR
FORMATS = (".png", ".svg", ".pdf")
_META_KEY = {".png": "Software", ".svg": "Creator", ".pdf": "Creator"}

# BRDF Explorer's polar-plot colours (PlotPolarWidget::paintGL)
_C = 173.0 / 255.0
_C2 = 226.0 / 255.0
NORMAL_COLOR = (_C * 0.8, 0.85, _C * 0.8)     # (c, 1, c), darkened a little for print
INCIDENT_COLOR = (_C * 0.7, 0.8, 0.85)        # (c, 1, 1)
MIRROR_COLOR = (0.85, _C * 0.7, 0.85)         # (1, c, 1)
HEMISPHERE_COLOR = (_C2 * 0.9, _C2 * 0.9, _C)  # (c2, c2, c)
SPHERE_DPI = 100
COLORS = ("#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
          "#e377c2", "#17becf", "#7f7f7f", "#bcbd22")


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


# ---------------------------------------------------------------- polar plot

def _polar_theta_v(n: int) -> np.ndarray:
    """theta_V (degrees) of BRDF Explorer's 361 polar samples: |a - 90 deg|."""
    if n != 361:
        return np.zeros(n)
    return np.abs(np.arange(n) * 0.5 - 90.0)


def frame_text(ax, frame: framing.Frame, extra: str = "") -> None:
    """The frame's rule and what it clipped, in small grey text under the axes."""
    text = "; ".join(t for t in (frame.rule, frame.note(), extra) if t)
    ax.text(0.0, -0.01, text, transform=ax.transAxes, fontsize=6.5, color="0.35",
            ha="left", va="top", wrap=True)


def polar_axes(ax, series, theta_in: float, caption: str | None = None,
               log: bool = False, view: str = "bx", vmax: float | None = None,
               note: bool = True, least: float = 1.0) -> framing.Frame:
    """Draw polar curves as BRDF Explorer does: radius b in direction (cos a, sin a),
    incident side left, normal, surface line, incident and mirror directions and the
    unit hemisphere, framed by `framing` (view "bx" or "fit", --max). series: dicts
    with 'xy' (S, 2), 'label', 'color', optional 'style' and 'width'. Returns the
    frame (with the clipped sample counts)."""
    curves = []
    for s in series:
        xy = np.asarray(s["xy"], dtype=np.float64)
        curves.append((np.hypot(xy[:, 0], xy[:, 1]), _polar_theta_v(len(xy))))
    frame = framing.polar_frame(view, curves, vmax, least)
    g = frame.guide
    ti = np.radians(theta_in)
    ax.plot([-g, g], [0, 0], color="black", lw=1.2, zorder=1)                # surface
    ax.plot([0, 0], [0, g], color=NORMAL_COLOR, lw=2, zorder=1)               # normal
    ax.plot([0, -g * np.sin(ti)], [0, g * np.cos(ti)], color=INCIDENT_COLOR, lw=2,
            zorder=1)
    ax.plot([0, g * np.sin(ti)], [0, g * np.cos(ti)], color=MIRROR_COLOR, lw=2, zorder=1)
    a = np.linspace(0, np.pi, 181)
    ax.plot(np.cos(a), np.sin(a), color=HEMISPHERE_COLOR, lw=1, zorder=1)   # radius 1
    ax.text(-g * np.sin(ti) * 0.97, g * np.cos(ti) * 0.97, "L", color="#4a8a99",
            ha="right", va="bottom", fontsize=9, clip_on=True)
    ax.text(g * np.sin(ti) * 0.97, g * np.cos(ti) * 0.97, "R", color="#995a99",
            ha="left", va="bottom", fontsize=9, clip_on=True)
    ax.text(0.02 * g, g * 0.98, "N", color="#4d8a4d", fontsize=9, va="top", clip_on=True)
    ax.text(1.0, -0.01, "1" if not log else "1: log10(b+1) = 1, b = 9", color="#888888",
            fontsize=7, ha="center", va="top", clip_on=True)
    for s in series:
        x, y, k = framing.clip_polyline(*np.asarray(s["xy"]).T, frame)
        if s.get("label"):
            frame.clipped[s["label"]] = k
        ax.plot(x, y, color=s.get("color", "C0"), ls=s.get("style", "-"),
                lw=s.get("width", 1.8), label=s.get("label"), zorder=3)
    ax.set_xlim(*frame.xlim)
    ax.set_ylim(*frame.ylim)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)
    if any(s.get("label") for s in series):
        ax.legend(loc="upper left", fontsize=8, frameon=False)
    if caption:
        ax.set_title(caption, fontsize=8)
    if note:
        frame_text(ax, frame)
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
    ax.imshow(image, interpolation="nearest")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=8)


def sphere_figure(images, labels, footer_text: str):
    """One panel per image at exactly one image pixel per output pixel (PNG: width
    k * size, height size); the file name at the top and footer_text at the bottom of
    each panel, drawn on the grey background in a font that scales with the size and
    shrinks until the text fits the panel (left out where it cannot fit at 5 points,
    and below 128 pixels; the caller prints it too)."""
    size = images[0].shape[0]
    k = len(images)
    fig = plt.figure(figsize=(k * size / SPHERE_DPI, size / SPHERE_DPI), dpi=SPHERE_DPI)
    box = dict(facecolor=(0.25, 0.25, 0.25), edgecolor="none", alpha=0.75, pad=1.5)
    for i, (img, label) in enumerate(zip(images, labels)):
        ax = fig.add_axes([i / k, 0.0, 1.0 / k, 1.0])
        ax.imshow(img, interpolation="nearest", aspect="auto")
        ax.set_axis_off()
        if size < 128:
            continue
        for y, va, text, color in ((0.995, "top", label, "white"),
                                   (0.005, "bottom", footer_text, "0.9")):
            t = ax.text(0.5, y, text, transform=ax.transAxes, ha="center", va=va,
                        fontsize=min(10.0, size / 32.0), color=color, bbox=box)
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
    for d, col in ((L, "#4a8a99"), (L * [-1, -1, 1], "#995a99"), ((0, 0, 1), "#4d8a4d")):
        d = np.asarray(d, dtype=np.float64)
        t = min([guide] + [half / abs(x) for x in d if abs(x) > 1e-12])  # stay in the box
        ax.plot([0, d[0] * t], [0, d[1] * t], [0, d[2] * t], color=col, lw=2)
    a = np.linspace(0, 2 * np.pi, 61)
    if half >= 1.0:
        ax.plot(np.cos(a), np.sin(a), np.zeros_like(a), color=(0.8, 0.8, 0), lw=1)
    g = np.linspace(-half, half, 2)
    gx, gy = np.meshgrid(g, g)
    ax.plot_surface(gx, gy, np.zeros_like(gx), color="0.85", alpha=0.3)
    ax.set_xlim(-half, half)
    ax.set_ylim(-half, half)
    ax.set_zlim(0, half)
    ax.set_box_aspect((2, 2, 1))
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
