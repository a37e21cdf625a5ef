"""The bench's pictures: Pareto chart (common n set, frontier among usable errors,
labels that do not overlap, one panel row per target) and the stability heat map;
the demo's recommendation in words."""
import math

import numpy as np

import matplotlib
matplotlib.use("Agg")

from brdfexplorer_export.bench import charts, recommend  # noqa: E402
from brdfexplorer_export.analysis.variants import SCORE_N  # noqa: E402
from viewhelpers import overlapping, text_boxes  # noqa: E402


def entry(name, cost, err, ns=SCORE_N, mode=None, spread=0.0):
    """A bench JSON entry whose float32 error is `err` (a number or f(n)) at each n."""
    f = err if callable(err) else (lambda n: err)
    return {"id": name, "cost_ns": cost, "cost_spread_ns": spread, "mode": mode,
            "backend": "llvmpipe",
            "errors": [{"n": float(n), "precision": "float32", "lobe_max_abs": f(n)}
                       for n in ns]}


def synthetic():
    es = [entry("exact_pow", 3.0, 1e-6), entry("cheap_bad", 0.3, 0.2),
          entry("fast_ok", 2.0, 1e-3), entry("faster_worse", 1.0, 5e-3),
          entry("slow_better", 5.0, 1e-7), entry("dominated", 4.0, 1e-5),
          entry("low_n_only", 0.5, 1e-4, ns=[n for n in SCORE_N if n <= 10])]
    es += [entry(f"crowd_{k}", 2.5 + 0.01 * k, 1e-6 * (1 + 0.01 * k)) for k in range(8)]
    return es


def test_frontier_is_among_usable_errors_only():
    fig, panels = charts.pareto_figure(synthetic(), [charts.Target(
        "llvmpipe", "ns", lambda e: e["cost_ns"])])
    low, mid, high = panels
    # cheap_bad (0.2) and faster_worse (5e-3) are above 0.5/255: never on the frontier
    # (exact_pow ties crowd_0's error at a higher cost: dominated)
    assert low.frontier == ["low_n_only", "crowd_0", "slow_better"]
    assert mid.frontier == high.frontier == ["fast_ok", "crowd_0", "slow_better"]
    # the same n for every variant: one without the mid/high n is left out there
    assert "low_n_only" in mid.left_out and "low_n_only" in low.names
    charts._plt().close(fig)


def test_every_point_labelled_without_overlap():
    fig, panels = charts.pareto_figure(synthetic(), [charts.Target(
        "llvmpipe", "ns", lambda e: e["cost_ns"])])
    for p in panels:
        assert [t.get_text() for t in p.labels] == p.names          # all labelled
        boxes = text_boxes(fig, p.labels)
        assert not overlapping(boxes), overlapping(boxes)
        ax_box = p.labels[0].axes.get_window_extent()
        for _, b in boxes:
            assert ax_box.x0 <= b.x0 and b.x1 <= ax_box.x1
            assert ax_box.y0 <= b.y0 and b.y1 <= ax_box.y1
    charts._plt().close(fig)


def test_one_panel_row_per_target():
    targets = [charts.Target("llvmpipe", "measured ns", lambda e: e["cost_ns"]),
               charts.Target("gfx1100", "modelled cycles",
                             lambda e: None if e["id"] == "slow_better" else 10 / e["cost_ns"])]
    fig, panels = charts.pareto_figure(synthetic(), targets)
    assert len(fig.axes) == 6 and [p.target for p in panels] == ["llvmpipe"] * 3 + \
        ["gfx1100"] * 3
    mid2 = panels[4]
    assert "slow_better" in mid2.left_out          # no cost on that target
    # the cost order turns over on the second target (cost 10 / ns)
    assert mid2.frontier == ["dominated", "exact_pow"]      # 2.5 and 3.33 there
    charts._plt().close(fig)


def test_class_error_needs_every_n():
    e = entry("x", 1.0, lambda n: n * 1e-6)
    assert charts.class_error(e["errors"], 0, 10) == 10 * 1e-6     # the worst, at n = 10
    e["errors"] = [r for r in e["errors"] if r["n"] != 3.0]
    assert charts.class_error(e["errors"], 0, 10) is None


def test_heatmap_titles_apart_axis_labelled_slider_explained():
    cells = []
    for v in ("a/table:1-1000", "b/literal:n=100"):
        for p in ("float32", "float64"):
            for n in (0.5, 1.0, 1.0 + 1e-6, 2.0, 10.0, 256.0, 1000.0, 1e4, 1e5):
                cells.append({"variant": v, "n": n, "precision": p, "status": "ok",
                              "lobe_max_abs": 1e-3 * n})
            cells.append({"variant": v, "n": "slider", "precision": p, "status": "ok",
                          "lobe_max_abs": 1e-2, "slider_values": 250})
    fig, axes = charts.stability_figure(cells)
    titles = text_boxes(fig, [ax.title for ax in axes] + [fig._suptitle])
    assert not overlapping(titles)
    assert all(ax.get_xlabel().startswith("n ") for ax in axes)
    words = " ".join(t.get_text() for t in fig.texts)
    assert 'Column "slider"' in words and "250 fractional n" in words
    charts._plt().close(fig)


def test_recommendation_is_the_cheapest_usable():
    es = synthetic() + [entry("blinn_phong", 3.0, 1e-6),
                        entry("lit_ok", 0.4, 1e-4, mode="literal"),
                        entry("lit_bad", 0.1, 0.3, mode="literal")]
    res = {"method": {"n_grid": list(SCORE_N)}, "methods": es}
    lines, winners = recommend.recommend(res, [charts.Target("llvmpipe", "ns",
                                                             lambda e: e["cost_ns"])])
    # low_n_only lacks n > 10 and cheap_bad is not usable: fast_ok is the cheapest
    assert winners == {"llvmpipe": "fast_ok"}
    text = "\n".join(lines)
    assert "use fast_ok" in text and "0.67 x pow" in text
    assert "use lit_ok" in text


def _spread():
    """Points apart enough that each label can sit nearest its own marker."""
    return [entry("exact_pow", 3.0, 1e-6), entry("cheap_bad", 0.3, 0.2),
            entry("fast_ok", 2.0, 1e-3), entry("faster_worse", 1.0, 5e-3),
            entry("slow_better", 5.0, 1e-7), entry("dominated", 4.0, 1e-5),
            entry("closed_form", 1.5, 2.5e-3), entry("literal", 1.4, 1e-3)]


def _box_distance(box, p) -> float:
    """Display-space distance from point p to a box (0 inside)."""
    dx = max(box.x0 - p[0], 0.0, p[0] - box.x1)
    dy = max(box.y0 - p[1], 0.0, p[1] - box.y1)
    return math.hypot(dx, dy)


def test_labels_name_their_own_marker_and_stay_off_the_frontier():
    from viewhelpers import line_points, lines_through
    fig, panels = charts.pareto_figure(_spread(), [charts.Target(
        "llvmpipe", "ns", lambda e: e["cost_ns"])], title="t")
    for p in panels:
        ax = p.labels[0].axes
        centers = [ax.transData.transform(q) for q in p.points]
        frontier = {ln: pts for ln, pts in line_points(ax).items()
                    if ln.get_label().startswith("Pareto")}
        assert frontier
        for i, (_, box) in enumerate(text_boxes(fig, p.labels)):
            d = [_box_distance(box, c) for c in centers]
            assert min(range(len(d)), key=d.__getitem__) == i, p.names[i]
            assert not lines_through(box, frontier), p.names[i]
        assert all(t.get_fontsize() >= 8 for t in p.labels)          # readable
    assert fig._suptitle.get_fontsize() >= 12
    charts._plt().close(fig)


def test_heatmap_says_its_scale_is_clipped_and_names_rows_honestly():
    cells = []
    for v in ("m/table:1-1000", "m/literal:n=100"):
        for p in ("float32", "float64"):
            for n in (1.0, 10.0, 256.0):
                cells.append({"variant": v, "n": n, "precision": p, "status": "ok",
                              "lobe_max_abs": 1e5 if n == 256.0 else 1e-3})
            cells.append({"variant": v, "n": "slider", "precision": p,
                          "status": "refused: literal coefficients have no slider n"})
    fig, axes = charts.stability_figure(cells)
    from matplotlib.colors import to_rgb
    marks = [t for t in axes[0].texts if t.get_text() == "R"]     # on the empty grey
    assert marks and all(to_rgb(t.get_color()) == (0.0, 0.0, 0.0) for t in marks)
    rows = [t.get_text() for t in axes[0].get_yticklabels()]
    assert "m/literal (baked at each n)" in rows and not any("n=100" in r for r in rows)
    cbar = fig.axes[-1]
    assert "clipped" in cbar.get_ylabel() and "clipped" in fig._suptitle.get_text()
    # the suptitle clears the panel titles by a line
    boxes = dict(text_boxes(fig, [fig._suptitle, axes[0].title]))
    assert boxes[fig._suptitle.get_text()].y0 - boxes[axes[0].title.get_text()].y1 > 8
    charts._plt().close(fig)


def test_charts_of_errors_alone_are_drawn_once_per_data(tmp_path, monkeypatch):
    """The heat map shows errors only (no timing): the same cells draw once, the kept
    picture is written again byte for byte, other cells draw afresh."""
    from brdfexplorer_export import cache
    monkeypatch.setattr(cache, "_STORE", cache.Store(str(tmp_path / "cache")))
    cells = [{"variant": "a/literal:n=100", "n": n, "precision": p, "status": "ok",
              "lobe_max_abs": 1e-3 * n} for p in ("float32", "float64")
             for n in (1.0, 10.0, 256.0)]
    drawn = []
    real = charts.stability_figure
    monkeypatch.setattr(charts, "stability_figure", lambda c, **k: drawn.append(1) or
                        real(c, **k))
    a, b = str(tmp_path / "a.png"), str(tmp_path / "b.png")
    assert charts.stability_heatmap(cells, a) == a and charts.stability_heatmap(cells, b) == b
    assert len(drawn) == 1 and open(a, "rb").read() == open(b, "rb").read()
    cells[0]["lobe_max_abs"] = 0.5
    charts.stability_heatmap(cells, str(tmp_path / "c.png"))
    assert len(drawn) == 2


def test_pareto_rows_are_drawn_once_per_what_they_show(tmp_path, monkeypatch):
    """The chart is the title's strip over one row per target: a second chart with the
    same data draws nothing again and writes the same pixels; a new cost on one target
    redraws that target's row only; the file is marked as brdfx's."""
    from PIL import Image
    from brdfexplorer_export import cache, outputs
    monkeypatch.setattr(cache, "_STORE", cache.Store(str(tmp_path / "cache")))
    es = synthetic()
    scale = {"a": 1.0}
    targets = [charts.Target("a", "timed", lambda e: scale["a"] * e["cost_ns"]),
               charts.Target("b", "counted", lambda e: 10 / e["cost_ns"])]
    from viewhelpers import Calls
    drawn = Calls(tmp_path / "drawn")         # rows are drawn in forked processes
    real = charts.pareto_figure
    monkeypatch.setattr(charts, "pareto_figure", lambda es, ts, **k: drawn.add(
        " ".join(t.name for t in ts)) or real(es, ts, **k))
    a, b, c = (str(tmp_path / f"{x}.png") for x in "abc")
    charts.pareto_chart(es, a, targets=targets, title="t")
    assert sorted(drawn.lines()) == ["a", "b"]
    charts.pareto_chart(es, b, targets=targets, title="t")
    assert len(drawn) == 2
    pa, pb = (np.asarray(Image.open(p)) for p in (a, b))
    assert (pa == pb).all()
    scale["a"] = 1.5
    charts.pareto_chart(es, c, targets=targets, title="t")
    assert drawn.lines()[2:] == ["a"]
    pc = np.asarray(Image.open(c))
    dpi = 110
    row_in = charts.ABOVE_IN + charts.AXES_IN + charts.BELOW_IN     # a one-line note
    rows = [int(round(x * dpi)) for x in (charts.TITLE_IN, row_in, row_in)]
    assert pa.shape[:2] == (sum(rows), int(round(charts.WIDTH_IN * dpi)))
    top, row_b = rows[0] + rows[1], slice(rows[0] + rows[1], None)
    assert (pc[row_b] == pa[row_b]).all() and not (pc[:top] == pa[:top]).all()
    assert outputs.written_by_brdfx(a)


def test_what_a_panel_leaves_out_is_said_inside_the_figure():
    es = synthetic() + [entry(f"a_long_variant_name_{k}/table:1-256", 1.0, 1e-3,
                              ns=[1.0]) for k in range(12)]
    fig, panels = charts.pareto_figure(es, [charts.Target(
        "llvmpipe", "ns", lambda e: e["cost_ns"])], title="t")
    assert all(len(p.left_out) >= 12 for p in panels[1:])
    fig_box = fig.bbox
    for name, box in text_boxes(fig):
        assert fig_box.x0 <= box.x0 and box.x1 <= fig_box.x1, name
        assert fig_box.y0 <= box.y0 and box.y1 <= fig_box.y1, name
    charts._plt().close(fig)
