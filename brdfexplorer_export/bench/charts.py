"""Charts of the bench: Pareto (error against measured cost), the stability heat map,
and the paper's monomial cubic against the stable form in float32 (matplotlib, Agg)."""
from __future__ import annotations

import math
import re
import textwrap
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..analysis.variants import SCORE_N
from . import targets

N_CLASSES = (("low n <= 10", 0.0, 10.0), ("mid 10 < n < 256", 10.0 + 1e-9, 256.0 - 1e-9),
             ("high n >= 256", 256.0, math.inf))
USABLE = 0.5 / 255.0          # select's default tolerance: half an 8-bit step
ERROR_FLOOR, ERROR_CEIL = 1e-8, 1e3


@dataclass(frozen=True)
class Target:
    """One device the cost axis is about: its name, what the cost is (measured time
    or a counted model), and the cost of a bench entry there (None: not available)."""
    name: str
    unit: str
    cost: Callable[[dict], float | None]


def measured_targets(res: dict) -> list[Target]:
    """Every target of the bench: its timing target, then the GPU compiler targets;
    the cost of an entry is its lobe's cost relative to pow there."""
    def cost_on(name):
        return lambda e: (e.get("costs", {}).get(name) or {}).get("vs_pow")
    out = []
    for name in res.get("targets") or [res.get("target", "llvmpipe")]:
        timed = targets.is_timed(name)
        out.append(Target(name, "x pow, " + ("timed per lobe evaluation, baseline "
                                             "subtracted" if timed else
                                             "counted from the GLSL (static op count)"
                                             if name == targets.OPCOUNT else
                                             "counted from the compiler (modelled cycles)"),
                          cost_on(name)))
    return out


def _plt():
    import matplotlib
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path: str) -> str:
    from ..views import plots
    return plots.save(fig, path)


def pareto_frontier(points):
    """Indices of the non-dominated (cost, error) points, by ascending cost."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def class_error(errors: list[dict], lo: float, hi: float, metric: str = "lobe_max_abs",
                precision: str = "float32", ns=SCORE_N) -> float | None:
    """The worst error over the n of `ns` in [lo, hi]; None unless the entry has every
    one of them (every variant is scored on the same n set, or not at all)."""
    want = {float(n) for n in ns if lo <= n <= hi}
    rows = {float(e["n"]): e[metric] for e in errors
            if e["precision"] == precision and float(e["n"]) in want}
    if not want or set(rows) != want:
        return None
    return max(math.inf if v is None else v for v in rows.values())


@dataclass
class Panel:
    """What one panel shows: points, their names, the frontier, what was left out."""
    target: str
    label: str
    points: list            # (cost, error) as plotted
    names: list
    frontier: list          # names on the frontier, by ascending cost
    left_out: list          # names without a cost or without every n of the class
    labels: list            # the matplotlib Text of each point's name


def panel_points(entries, target: Target, lo, hi, metric, floor):
    pts, names, left_out = [], [], []
    for e in entries:
        err, cost = class_error(e["errors"], lo, hi, metric), target.cost(e)
        if err is None or cost is None or not math.isfinite(cost):
            left_out.append(e["id"])
            continue
        pts.append((max(cost, floor), min(max(err, ERROR_FLOOR), ERROR_CEIL)))
        names.append(e["id"])
    return pts, names, left_out


def usable_frontier(points, usable: float = USABLE) -> list[int]:
    """The Pareto frontier among the points whose error is at most `usable`."""
    ok = [i for i, (_, err) in enumerate(points) if err <= usable]
    return [ok[j] for j in pareto_frontier([points[i] for i in ok])]


# inches: the chart's width, the room above a row's axes (panel titles), the axes'
# height, the room below them (axis label; what was left out, which may add lines), and
# the title's strip. Fixed in inches, so a row drawn alone is the same picture as that
# row in a taller figure.
WIDTH_IN, ABOVE_IN, AXES_IN, BELOW_IN, TITLE_IN = 19.0, 1.0, 5.05, 1.15, 0.8
NOTE_AT, NOTE_PT, NOTE_CHARS = -0.09, 8.0, 92    # the left-out note: y (axes), size, width


def _left_out_note(left_out) -> str:
    return textwrap.fill("not in this panel (no cost, or not scored at every n of the "
                         "class): " + ", ".join(left_out), NOTE_CHARS) if left_out else ""


def _below_in(notes) -> float:
    """The room below a row's axes for the longest of its left-out notes."""
    lines = max((len(t.splitlines()) for t in notes), default=0)
    return max(BELOW_IN, -NOTE_AT * AXES_IN + lines * NOTE_PT * 1.25 / 72 + 0.1)


def pareto_figure(entries: list[dict], targets: list[Target], *,
                  metric: str = "lobe_max_abs", usable: float = USABLE, title: str = ""):
    """(figure, [Panel]): one row of three n-class panels per target, under the title's
    strip when there is a title."""
    plt = _plt()
    rows = []                    # per target: its panels' points, before any drawing
    for target in targets:
        costs = [c for c in map(target.cost, entries) if c is not None and c > 0]
        floor = (min(costs) if costs else 1e-3) * 0.5
        rows.append([(target, label, lo, hi, *panel_points(entries, target, lo, hi, metric,
                                                          floor), floor)
                     for label, lo, hi in N_CLASSES])
    below = _below_in(_left_out_note(p[6]) for row in rows for p in row)
    top = (TITLE_IN if title else 0.0) + ABOVE_IN
    height = top + len(rows) * (AXES_IN + below) + (len(rows) - 1) * ABOVE_IN
    fig, axes = plt.subplots(len(rows), 3, figsize=(WIDTH_IN, height), squeeze=False)
    fig.subplots_adjust(left=0.05, right=0.99, top=1 - top / height, bottom=below / height,
                        wspace=0.14, hspace=(ABOVE_IN + below) / AXES_IN)
    panels = [_draw_panel(ax, *p, usable, metric)
              for r, row in enumerate(rows) for ax, p in zip(axes[r], row)]
    if title:
        _title(fig, title)
    return fig, panels


def _title(fig, title: str) -> None:
    fig.suptitle(title, fontsize=14, y=1 - 0.15 / fig.get_figheight(), va="top")


def _draw_panel(ax, target, label, lo, hi, pts, names, left_out, floor, usable, metric):
    from matplotlib.ticker import NullFormatter
    ns = ", ".join(f"{n:g}" for n in SCORE_N if lo <= n <= hi)
    ax.set_title(f"{target.name}: {label}\nworst over n = {ns} (the same n for every "
                 "variant)", fontsize=11)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel(target.unit, fontsize=10)
    ax.set_ylabel(f"worst {metric}, float32 as compiled", fontsize=10)
    ax.tick_params(labelsize=9)
    ax.grid(True, which="both", alpha=0.25)
    ax.axhspan(usable, ERROR_CEIL * 10, color="0.94", zorder=0)
    ax.axhline(usable, color="0.5", ls="--", lw=0.8,
               label=f"usable: error <= {usable:.3g} (0.5/255)")
    if left_out:
        ax.text(0.0, NOTE_AT, _left_out_note(left_out), transform=ax.transAxes,
                fontsize=NOTE_PT, color="0.4", va="top")
    if not pts:
        ax.text(0.5, 0.5, "no variant has every n of this class", transform=ax.transAxes,
                ha="center")
        return Panel(target.name, label, [], [], [], left_out, [])
    front = usable_frontier(pts, usable)
    on = set(front)
    styles = {}          # one scatter per look: a chart of 267 points is not 267 artists
    for i, (x, y) in enumerate(pts):
        look = (55 if i in on else 26, "<" if x <= floor else "o",
                "C3" if i in on else ("C0" if y <= usable else "0.6"))
        styles.setdefault(look, []).append((x, y))
    for (size, marker, color), xy in styles.items():
        ax.scatter(*zip(*xy), s=size, zorder=3, marker=marker, color=color)
    fx, fy = [], []
    for x, y in sorted(pts[i] for i in front):
        if fx:
            fx.append(x)
            fy.append(fy[-1])
        fx.append(x)
        fy.append(y)
    frontier_line, = ax.plot(fx, fy, color="C3", lw=1.2, zorder=2,
                             label="Pareto frontier among usable")
    xs = [p[0] for p in pts]
    ax.set_xlim(min(xs) / 1.6, max(xs) * 2.2)
    ax.set_ylim(ERROR_FLOOR / 3, ERROR_CEIL * 30)
    legend = ax.legend(loc="lower right", fontsize=9)
    order = sorted(range(len(pts)), key=lambda i: (i not in on, pts[i][1] > usable))
    texts = place_labels(ax, pts, names, order, avoid=[legend], lines=[frontier_line],
                         colors=["C3" if i in on else ("0.15" if pts[i][1] <= usable
                                                       else "0.45")
                                 for i in range(len(pts))])
    return Panel(target.name, label, pts, names, [names[i] for i in
                                                  sorted(front, key=lambda i: pts[i][0])],
                 left_out, texts)


_RADII = (5, 11, 18, 27, 38, 52, 70, 92, 120)      # points from the marker
_SPOTS = [(r, 2 * math.pi * k / 16) for r in _RADII for k in range(16)]


def place_labels(ax, pts, names, order, colors, fontsize=8.0, avoid=(), lines=()):
    """Each point's name next to it, in the first of a ring of positions (growing
    distance, 16 directions) whose text box overlaps no other label, no marker and no
    drawn line of `lines` (the frontier: a red label on the red line is unreadable),
    stays in the axes, and is nearer its own marker than any other (so it names the
    right point); where no position meets all of that, the first one that meets all
    but the nearness. A thin leader line joins a far label to its point.

    Each text is measured once; its box at every position is that box moved (display
    pixels), all positions tested at once, so a chart of 30 labels is not 4,000 text
    layouts."""
    from matplotlib.transforms import Bbox, offset_copy
    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    centers = np.array([ax.transData.transform(p) for p in pts]).reshape(-1, 2)
    inside = ax.get_window_extent(renderer)
    placed = [tuple(a.get_window_extent(renderer).extents) for a in avoid]
    placed += [(cx - 4, cy - 4, cx + 4, cy + 4) for cx, cy in centers]     # markers
    path = []
    for ln in lines:                       # the lines as points every 2 pixels
        xy = ax.transData.transform(np.column_stack(ln.get_data()).astype(float))
        for u, v in zip(xy[:-1], xy[1:]):
            k = max(2, int(np.hypot(*(v - u)) / 2) + 1)
            path.append(u + np.linspace(0, 1, k)[:, None] * (v - u))
    path = np.concatenate(path) if path else np.zeros((0, 2))
    scale = fig.dpi / 72.0
    r = np.array([s[0] for s in _SPOTS])
    dx = r * np.cos([s[1] for s in _SPOTS])
    dy = r * np.sin([s[1] for s in _SPOTS])
    ha = np.where(dx > 1, 0.0, np.where(dx < -1, 1.0, 0.5))    # left, right, center
    va = np.where(dy > 1, 0.0, np.where(dy < -1, 1.0, 0.5))    # bottom, top, center
    texts = [None] * len(pts)
    for i in order:
        px = centers[i]
        text = ax.text(*pts[i], names[i], fontsize=fontsize, color=colors[i], zorder=4,
                       ha="left", va="bottom")
        box0 = text.get_window_extent(renderer)      # at the point, left/bottom aligned
        w, h = box0.width, box0.height
        x0 = box0.x0 + dx * scale - ha * w
        y0 = box0.y0 + dy * scale - va * h
        x1, y1 = x0 + w, y0 + h
        ok = ((x0 >= inside.x0) & (x1 <= inside.x1) & (y0 >= inside.y0) & (y1 <= inside.y1))
        for bx0, by0, bx1, by1 in placed:
            ok &= ~((x0 <= bx1) & (bx0 <= x1) & (y0 <= by1) & (by0 <= y1))   # Bbox.overlaps
        if len(path):        # the line's points near the marker, against every box
            near = path[(np.abs(path[:, 0] - px[0]) < 1.5 * w + 200 * scale)
                        & (np.abs(path[:, 1] - px[1]) < 1.5 * h + 200 * scale)]
            if len(near):
                ok &= ~np.any((near[None, :, 0] > x0[:, None])
                              & (near[None, :, 0] < x1[:, None])
                              & (near[None, :, 1] > y0[:, None])
                              & (near[None, :, 1] < y1[:, None]), axis=1)
        # distance from each position's box to every marker: its own must be nearest
        gx = np.maximum(np.maximum(x0[:, None] - centers[None, :, 0], 0.0),
                        centers[None, :, 0] - x1[:, None])
        gy = np.maximum(np.maximum(y0[:, None] - centers[None, :, 1], 0.0),
                        centers[None, :, 1] - y1[:, None])
        dist = np.hypot(gx, gy)
        own = dist[:, i].copy()
        dist[:, i] = np.inf
        nearest = own < dist.min(axis=1) if len(pts) > 1 else np.ones(len(own), bool)
        good = np.flatnonzero(ok & nearest)
        fair = np.flatnonzero(ok)
        # the first position that meets everything, else the first but the nearness
        k = good[0] if good.size else (fair[0] if fair.size else None)
        radius = 5
        if k is not None:
            text.set_transform(offset_copy(ax.transData, fig, dx[k], dy[k], units="points"))
            text.set_ha({0.0: "left", 1.0: "right", 0.5: "center"}[ha[k]])
            text.set_va({0.0: "bottom", 1.0: "top", 0.5: "center"}[va[k]])
            radius = r[k]
        box = text.get_window_extent(renderer) if k is None else \
            Bbox.from_extents(x0[k], y0[k], x1[k], y1[k])     # box0 moved: no new layout
        placed.append(tuple(box.extents))
        texts[i] = text
        if radius > 11:
            end = (min(max(px[0], box.x0), box.x1), min(max(px[1], box.y0), box.y1))
            ax.plot(*ax.transData.inverted().transform([px, end]).T, color="0.6",
                    lw=0.5, zorder=2)
    return texts


def pareto_chart(entries: list[dict], path: str, *, targets: list[Target] | None = None,
                 metric: str = "lobe_max_abs", title: str = "", drawings=None):
    """entries: bench JSON method entries (id, errors, costs); targets: the devices
    the cost axis is about (default: the measured cost_ns). Written as the title's
    strip and one picture per target stacked: each row is drawn once per what it
    shows, so a run redraws only the rows of its new timings, not the rows counted
    from the compilers (two thirds of the demo's chart, some 5 s).

    With drawings (plots.Drawings), the rows join that batch and what is returned is
    the function that writes the chart once drawings.run()'s values are known."""
    from ..views import plots
    targets = targets or measured_targets({"backend": entries[0].get("backend",
                                                                      "llvmpipe")})
    title = title or "error against cost"

    def title_strip():
        fig = _plt().figure(figsize=(WIDTH_IN, TITLE_IN))
        _title(fig, title)
        return fig
    d = drawings or plots.Drawings()
    rows = [d.pixels(("pareto-title", title), title_strip)]
    for t in targets:
        shown = [(e["id"], t.cost(e), [class_error(e["errors"], lo, hi, metric)
                                       for _, lo, hi in N_CLASSES]) for e in entries]
        rows.append(d.pixels(("pareto-row", metric, t.name, t.unit, plots.digest(shown)),
                             lambda t=t: pareto_figure(entries, [t], metric=metric)[0]))

    def write(values):
        return plots.save_stacked([values[i] for i in rows], path)
    return write if drawings else write(d.run())


FLAG_WORDS = ("N NaN/inf", "- negative", "M not monotonic", "C clamped", "R refused",
              "F failed", ". not run")


def row_label(variant: str) -> str:
    """A row's name as the figure shows it: a literal variant is baked anew at each
    column's n (analysis/stability.cell), so its id's 'literal:n=100' would misname
    the row; it reads 'literal (baked at each n)'."""
    return re.sub(r"literal:n=[-+0-9.eE]+", "literal (baked at each n)", variant)


def stability_figure(cells: list[dict], *, metric: str = "lobe_max_abs"):
    """(figure, axes): one heat map panel per precision, colour = log10 metric."""
    from ..analysis.stability import SLIDER, STABILITY_N, _ncol, flags
    plt = _plt()
    cols = list(STABILITY_N) + [SLIDER]
    rows = []
    for c in cells:
        if c["variant"] not in rows:
            rows.append(c["variant"])
    fig, axes = plt.subplots(1, 2, figsize=(17, 0.34 * len(rows) + 3.6), sharey=True)
    sliders = {c.get("slider_values") for c in cells if c.get("n") == SLIDER} - {None}
    count = f"{max(sliders)} " if sliders else ""
    for ax, precision in zip(axes, ("float32", "float64")):
        by = {(c["variant"], c["n"]): c for c in cells if c["precision"] == precision}
        img = np.full((len(rows), len(cols)), np.nan)
        for i, r in enumerate(rows):
            for j, n in enumerate(cols):
                v = by.get((r, n), {}).get(metric)
                if v is not None:
                    img[i, j] = math.log10(max(v, 1e-9)) if math.isfinite(v) else 4.0
        im = ax.imshow(np.clip(img, -9, 4), aspect="auto", cmap="viridis", vmin=-9, vmax=4)
        for i, r in enumerate(rows):
            for j, n in enumerate(cols):
                f = flags(by.get((r, n), {}))
                if f:
                    # black on the grey of an empty cell and on viridis' light end,
                    # white on its dark end
                    ax.text(j, i, f, ha="center", va="center", fontsize=8,
                            fontweight="bold", color="black" if np.isnan(img[i, j])
                            or img[i, j] >= -2 else "white")
        ax.set_xticks(range(len(cols)), [_ncol(n) for n in cols], fontsize=8)
        ax.set_yticks(range(len(rows)), [row_label(r) for r in rows], fontsize=8)
        ax.set_xlabel("n (the lobe exponent)", fontsize=9)
        ax.set_title(f"{precision}" + (" (as compiled on the GL device)"
                                       if precision == "float32" else ""), fontsize=10)
        ax.set_facecolor("0.85")
    h = fig.get_figheight()
    fig.subplots_adjust(left=0.16, right=0.9, top=1 - 1.05 / h, bottom=1.5 / h,
                        wspace=0.05)
    fig.colorbar(im, ax=axes, shrink=0.8, extend="both",
                 label=f"log10 {metric} (clipped to -9 .. 4)")
    fig.suptitle(f"stability: log10 {metric} over the lobe per variant and n "
                 "(colour scale clipped at 1e-9 and 1e4)", fontsize=11, y=1 - 0.2 / h)
    fig.text(0.16, 0.25 / fig.get_figheight(),
             "colours clipped: below 1e-9 drawn as -9, 1e4 and above (and inf/NaN) as 4 "
             "(the arrows of the scale).   cell marks: " + ", ".join(FLAG_WORDS) +
             ".   Column \"slider\": the worst "
             f"over {count}fractional n that a BRDF Explorer slider from 1 to 1000 gives "
             "(1000 steps of 0.999: n = 1.999, 2.998, ...), where a table interpolates; "
             "literal coefficients have no slider (R).", fontsize=8, va="bottom",
             wrap=True)
    return fig, axes


def stability_heatmap(cells: list[dict], path: str, *, metric: str = "lobe_max_abs",
                      drawings=None) -> str:
    """The heat map of the cells (errors only, no timing: drawn once per data); with
    drawings (plots.Drawings), it joins that batch, written when the batch runs."""
    from ..views import plots
    d = drawings or plots.Drawings()
    d.picture(("stability", metric, plots.digest(cells)), path,
              lambda: _save(stability_figure(cells, metric=metric)[0], path))
    if not drawings:
        d.run()
    return path


def monomial_figure(curves: list[dict], sweep: list[dict], path: str,
                    drawings=None) -> str:
    """curves: {n, t, exact, stable, monomial_literal, monomial_closed}; sweep: rows of
    {form, n, epicenter_max_rel} (closed form, float32) over n (errors only: drawn
    once per data); drawings as stability_heatmap's."""
    from ..views import plots
    d = drawings or plots.Drawings()
    d.picture(("monomial", plots.digest([curves, sweep])), path,
              lambda: _monomial_figure(curves, sweep, path))
    if not drawings:
        d.run()
    return path


def _monomial_figure(curves, sweep, path) -> None:
    plt = _plt()
    fig, axes = plt.subplots(1, len(curves) + 1, figsize=(5 * (len(curves) + 1), 4.4))
    for ax, cv in zip(axes, curves):
        ax.plot(cv["t"], cv["exact"], color="k", lw=2.2, label="cos^n (float64)")
        ax.plot(cv["t"], cv["stable"], color="C2", lw=1.2, label="stable t-form, float32")
        ax.plot(cv["t"], cv["monomial_literal"], color="C3", lw=0.9,
                label="monomial, literal coefficients, float32")
        ax.plot(cv["t"], cv["monomial_closed"], color="C1", lw=0.7, alpha=0.8,
                label="monomial, closed-form coefficients, float32")
        ax.set_ylim(-0.5, 1.6)
        ax.set_xlabel("t = (1 - c) / (1 - q)   (epicenter: t <= 1)")
        ax.set_title(f"the paper's cubic, n = {cv['n']:g}")
        ax.axvline(1.0, color="0.6", lw=0.7, ls=":")
        ax.grid(alpha=0.25)
    axes[0].legend(fontsize=7, loc="lower left")
    ax = axes[-1]
    for form, color, label in (("stable", "C2", "stable t-form"),
                               ("paper", "C3", "paper's monomial")):
        rows = sorted((r for r in sweep if r["form"] == form), key=lambda r: r["n"])
        ax.loglog([r["n"] for r in rows], [max(r["epicenter_max_rel"], 1e-9) for r in rows],
                  color=color, label=f"{label}, float32 (closed form)")
    ax.axhline(0.0067, color="0.5", ls="--", lw=0.8, label="paper's claim 0.67 %")
    ax.set_xlabel("n")
    ax.set_ylabel("epicenter max relative error")
    ax.set_title("cubic in the epicenter, float32 as compiled")
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.25)
    fig.tight_layout()
    _save(fig, path)
