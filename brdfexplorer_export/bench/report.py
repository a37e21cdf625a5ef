"""The bench's tables and files: timing.txt, stability.txt, timing.json and charts."""
from __future__ import annotations

import math
import os

from .. import outputs
from ..analysis import accuracy, stability
from . import charts

OUTPUTS = ("timing.json", "timing.txt", "stability.txt", "pareto.png", "stability.png",
           "monomial.png")


OPS_SHORT = (("add_mul_fma", "+*"), ("div_rcp", "/"), ("sqrt_rsqrt", "sqrt"),
             ("transcendental", "T"), ("rounding", "rnd"), ("compare_select", "?"),
             ("convert", "cvt"), ("table_lookup", "[]"), ("branch", "br"))


def format_ops(ops) -> str:
    if not ops:
        return "-"
    return " ".join(f"{short}{ops[k]}" for k, short in OPS_SHORT if ops.get(k))


def _err_at(entry, n, precision="float32"):
    return next((e for e in entry["errors"] if e["n"] == n and e["precision"] == precision),
                None)


def _fmt(x, spec=".2e"):
    if x is None:
        return "-"
    if isinstance(x, float) and not math.isfinite(x):
        return "inf"
    return format(x, spec)


def format_cost_table(res: dict) -> str:
    m = res["method"]
    clock = ("CPU time of the renderer's threads" if m.get("clock") == "cpu"
             else "wall time")
    lines = [f"cost on {res['renderer']} (target {res['target']}): ns per evaluation "
             f"({clock}), empty-harness baseline subtracted, median of {m['repeats']} "
             f"rounds; +- = interquartile range; x pow = ratio to pow (blinn_phong's own "
             f"program and file) in the same rounds (pow: {_fmt(m['pow_cost_ns'], '.3f')} ns lobe, "
             f"{_fmt(m['file_pow_cost_ns'], '.3f')} ns whole file)",
             f"{'variant':36s} {'lobe ns':>8s} {'+-':>6s} {'x pow':>6s} {'file ns':>8s} "
             f"{'x pow':>6s}  {'static ops of the lobe (opcount)':34s} coefficients"]
    for e in res["methods"]:
        lines.append(f"{e['id']:36s} {_fmt(e['cost_ns'], '.3f'):>8s} "
                     f"{_fmt(e['cost_spread_ns'], '.3f'):>6s} "
                     f"{_fmt(e['cost_vs_pow'], '.2f'):>6s} "
                     f"{_fmt(e['file_cost_ns'], '.3f'):>8s} "
                     f"{_fmt(e['file_cost_vs_pow'], '.2f'):>6s}  "
                     f"{format_ops(e.get('static_ops')):34s} {e['delivery']}")
    return "\n".join(lines)


def format_error_table(res: dict, precision: str = "float32",
                       metrics=("epicenter_max_rel", "lobe_max_abs"), primary_only=True) -> str:
    ns = accuracy.REPORT_N
    lines = [f"errors, {precision} ({'as compiled on the GL device' if precision == 'float32' and res['target'] != 'numpy' else 'evaluator: ' + (res['methods'][0]['float64_evaluator'] if precision == 'float64' else 'numpy')}); "
             f"each cell: {' / '.join(metrics)}",
             f"{'variant':36s} " + " ".join(f"{('n=' + format(n, 'g')):>19s}" for n in ns)]
    for e in res["methods"]:
        if primary_only and not e["primary"]:
            continue
        cells = []
        for n in ns:
            r = _err_at(e, n, precision)
            cells.append("-" if r is None else
                         "/".join(_fmt(r[k], ".1e") for k in metrics))
        lines.append(f"{e['id']:36s} " + " ".join(f"{c:>19s}" for c in cells))
    return "\n".join(lines)


def format_counted_table(res: dict) -> str:
    """The lobes' cost on each GPU compiler target: modelled cycles (per 32 lanes, the
    larger of issue- and transcendental-bound) and the ratio to pow there."""
    gpus = [t for t in res.get("targets", []) if t != res["target"]]
    if not gpus:
        return ""
    head = "".join(f"{t:>16s}" for t in gpus)
    lines = [f"cost counted from the GPU compilers (not timed): the lobe alone, n from a "
             f"uniform; each cell: modelled cycles / x pow on that target "
             f"(backends/isa/cost.py)", f"{'variant':36s}{head}"]
    for e in res["methods"]:
        cells = []
        for t in gpus:
            c = e["costs"].get(t)
            cells.append("-" if c is None else f"{c['cycles']:g} / {c['vs_pow']:.2f}")
        lines.append(f"{e['id']:36s}" + "".join(f"{x:>16s}" for x in cells))
    return "\n".join(lines)


def format_tables(res: dict) -> str:
    counted = format_counted_table(res)
    parts = [format_cost_table(res), ""] + ([counted, ""] if counted else []) + [
             format_error_table(res, "float32"), "",
             format_error_table(res, "float32", ("rms",)), "",
             format_error_table(res, "float64"), "",
             stability.format_monomial(res["monomial"])]
    return "\n".join(parts)


def _pareto_title(res: dict) -> str:
    gpus = [t for t in res.get("targets", []) if t != res["target"]]
    where = f"{res['target']} timed ({res['renderer']})" + (
        f"; {', '.join(gpus)} counted from the compilers" if gpus else "")
    return (f"error against cost relative to pow, one row per target: {where}\n"
            "literal variants: coefficients baked anew for each n; grey band: not "
            "usable, frontier drawn among the usable")


def write_outputs(res: dict, folder: str, json_path: str | None) -> list[str]:
    """Write the bench's files into folder (and the JSON to json_path, a file); the
    command's outputs.Plan has checked every path (and approved it under --force)."""
    written = []
    text = format_tables(res)
    note = f"brdfx bench, {res['date']}, {res['renderer']}"
    outputs.write(os.path.join(folder, "timing.txt"), outputs.table(text + "\n", note))
    written.append(os.path.join(folder, "timing.txt"))
    st = [stability.format_matrix(res["stability"], p) for p in ("float32", "float64")]
    st.append(stability.format_matrix(res["stability"], "float32", "epicenter_max_rel"))
    st.append(stability.format_at_q(res["stability"], "float32"))
    for backend, precision in (("gl", "float32"), ("numpy", "float32"),
                               ("numpy", "float64")):
        text = stability.format_edges(res["edges"], backend, precision)
        if text:
            st.append(text)
    st.append(stability.format_monomial(res["monomial"]))
    outputs.write(os.path.join(folder, "stability.txt"),
                  outputs.table("\n\n".join(st) + "\n", note))
    written.append(os.path.join(folder, "stability.txt"))
    data = outputs.to_json(res)
    outputs.write(os.path.join(folder, "timing.json"), data)
    written.append(os.path.join(folder, "timing.json"))
    if json_path and json_path != outputs.STDOUT:
        outputs.write(json_path, data)
        written.append(json_path)
    prim = [e for e in res["methods"] if e["primary"]]
    extra = [e for e in res["methods"] if not e["primary"]]
    from ..views import plots
    pictures = plots.Drawings()           # the three charts' drawings side by side
    pareto = charts.pareto_chart(prim + extra, os.path.join(folder, "pareto.png"),
                                 targets=charts.measured_targets(res),
                                 title=_pareto_title(res), drawings=pictures)
    heat = charts.stability_heatmap(res["stability"], os.path.join(folder, "stability.png"),
                                    drawings=pictures)
    mono = charts.monomial_figure(res["monomial_curves"], res["monomial_sweep"],
                                  os.path.join(folder, "monomial.png"),
                                  drawings=pictures) if res["monomial_curves"] else None
    written.append(pareto(pictures.run()))
    written += [p for p in (heat, mono) if p]
    return written


