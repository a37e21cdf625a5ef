"""The bench's conclusion in words: which lobe to use, from the bench's own numbers.

Per cost target (charts.Target), two cases, each decided by `choose.choose` (the
cheapest variant whose worst float32 error is within the tolerance):
- sliders over n = LO .. HI: the variants that serve every n of the bench's n grid in
  that range (computed or table coefficients), scored on all those n;
- one fixed n (literal coefficients baked into the file): the literal variants and the
  methods without coefficients (pow itself),
  scored on the common score set (variants.SCORE_N) within the range.
"""
from __future__ import annotations

import math

from . import targets
from .choose import DEFAULT_TOLERANCE, Candidate, choose
from ..analysis.variants import SCORE_N

def _worst(entry, ns, metric):
    rows = {float(r["n"]): r for r in entry["errors"] if r["precision"] == "float32"}
    if not ns or any(float(n) not in rows for n in ns):
        return None, None
    worst = max(ns, key=lambda n: math.inf if rows[float(n)][metric] is None
                else rows[float(n)][metric])
    v = rows[float(worst)][metric]
    return (math.inf if v is None else v), float(worst)


POW = "blinn_phong"        # exact pow(c, n): costs are relative to it on each target


def _f32_rows(entry) -> tuple:
    return tuple(sorted((r["n"], tuple(r.get(k) for k in sorted(r) if k != "n"))
                        for r in entry["errors"] if r["precision"] == "float32"))


def candidates(entries, target, ns, metric, literal: bool) -> list[Candidate]:
    """The bench entries that serve the case, as choose.Candidates whose one cost is
    the target's, relative to pow's there (its resolution: the entry's own "tie", or
    its timing spread)."""
    pow_entry = next((e for e in entries if e["id"] == POW), None)
    pow_cost = target.cost(pow_entry) if pow_entry else None
    timed = targets.is_timed(target.name)
    first: dict = {}          # float32 errors -> the first entry that has them
    out = []
    for e in entries:
        # a fixed n can use literal coefficients or a method with none (pow itself)
        if (e.get("mode") == "literal" and not literal) or \
                (literal and e.get("mode") not in ("literal", None)):
            continue
        err, at = _worst(e, ns, metric)
        # one code, one cost: on a timed target, entries whose float32 errors on Mesa are
        # identical at every n (pow's spellings after Mesa's lowering) share the timing
        # of the first (the registry's order), so noise cannot choose between them
        same = first.setdefault(_f32_rows(e), e) if timed else e
        cost = target.cost(same)
        if err is None or cost is None or not pow_cost:
            continue
        known = (same.get("costs") or {}).get(target.name) or {}
        tie = known.get("tie", (same.get("cost_spread_ns") or 0.0) / pow_cost)
        out.append(Candidate(None, e["id"], cost_vs_pow=cost / pow_cost, max_error=err,
                             worst_n=at, costs={target.name: {"vs_pow": cost / pow_cost,
                                                              "tie": tie, "timed": timed}}))
    return out


def _words(c: Candidate | None, metric, tolerance) -> str:
    if c is None:
        return f"none: no variant stays within {tolerance:.3g} ({metric})"
    return (f"use {c.label} (worst error {c.max_error:.2g} at n = {c.worst_n:g}; cost "
            f"{c.cost_vs_pow:.2f} x pow)")


def recommend(res: dict, targets, lo: float = 1.0, hi: float = 256.0,
              tolerance: float = DEFAULT_TOLERANCE, metric: str = "lobe_max_abs"):
    """(lines in words, {target name: winner label or None}) for the bench result."""
    grid = [n for n in res["method"]["n_grid"] if lo <= n <= hi]
    fixed = [n for n in SCORE_N if lo <= n <= hi]
    lines, winners = [], {}
    for t in targets:
        slider = candidates(res["methods"], t, grid, metric, literal=False)
        win = choose(slider, tolerance) if slider else None
        lit = candidates(res["methods"], t, fixed, metric, literal=True)
        win_lit = choose(lit, tolerance) if lit else None
        winners[t.name] = win.label if win else None
        ties = [c.label for c in slider if c.kept and c is not win and "a tie" in c.reason]
        lines.append(f"Recommendation on {t.name} (cost: {t.unit}), for an error within "
                     f"{tolerance:.3g} ({metric}, float32 as compiled):")
        lines.append(f"  with an n slider over {lo:g} .. {hi:g}: "
                     f"{_words(win, metric, tolerance)}"
                     + (f"; a tie within the resolution with {', '.join(ties)}"
                        if ties else ""))
        lines.append(f"  with one fixed n baked in (literal coefficients; scored at n = "
                     f"{', '.join(f'{n:g}' for n in fixed)}): "
                     f"{_words(win_lit, metric, tolerance)}")
    return lines, winners
