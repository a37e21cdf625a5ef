"""Model no more than a scene needs: the cheapest method that is accurate enough.

Candidates are built from the registry for an n range: every method without
coefficients as it is, and every coefficient method x form x delivery that serves the
range (literal when the range is a single n, the smallest integer table covering the
range, the closed form). Each is measured: its float32 error as compiled, the worst
over n in the range (integers, their midpoints, a log grid above 256, the ends; for
`brdfx fit` also through the GLSL evaluator, the larger counting), and its cost on
every target relative to pow there, in one entry shape {"vs_pow", "tie", "timed", ...}:
timed on the GL device (lobe level, baseline subtracted, the same run for all) or
counted (bench/counted.py). `choose()` keeps those whose error is within the tolerance
and picks the cheapest on its worst target; `select()` is the whole request as one
library call (candidates, errors, costs, choice) -> Selection, what `brdfx select`,
`export --auto`, `fit` and the demo use; the bench's recommendation decides with
`choose()` on the bench's own numbers.

Pruned before paying: cost is measured only for candidates whose error is within the
tolerance (only they can win). One cost for one code: on a timed target, candidates
whose float32 outputs on Mesa are bit-identical over the whole error grid (the same
code after Mesa's lowering, e.g. exp2_log2 and blinn_phong on llvmpipe) are timed once,
as the first of them in ORDER. Ties (within one modelled cycle of the cheapest; timed,
where the two timings' resolutions overlap) go to the smaller error, then to the
simpler method: the registry's order (`lobes.METHODS`, blinn_phong first among pow's
spellings, fitted members after), then the order of the deliveries (literal, table,
closed form).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import lobes
from ..analysis import accuracy
from ..backends import gl
from ..brdf import export
from ..errors import BrdfxError
from . import targets as targets_mod
from ..analysis.variants import Variant, modes_of

DEFAULT_TOLERANCE = 0.5 / 255.0
ZONES = ("lobe", "epicenter")
MAX_TABLE = 4096          # entries per coefficient array; larger ranges use the closed form


def metric_name(relative: bool, zone: str) -> str:
    if zone not in ZONES:
        raise BrdfxError(f"unknown zone {zone!r} (choose from {', '.join(ZONES)})")
    return f"{zone}_max_{'rel' if relative else 'abs'}"


@dataclass
class Candidate:
    variant: Variant | None
    label: str
    cost_ns: float | None = None
    cost_vs_pow: float | None = None
    max_error: float | None = None
    worst_n: float | None = None
    kept: bool = False
    reason: str = ""
    extra: dict = field(default_factory=dict)
    costs: dict = field(default_factory=dict)    # target -> {"vs_pow", "tie", ...}

    @property
    def worst(self) -> tuple[float, str | None]:
        """(cost relative to pow on the worst target, that target)."""
        if not self.costs:
            return math.inf, None
        t = max(self.costs, key=lambda k: self.costs[k]["vs_pow"])
        return self.costs[t]["vs_pow"], t

    def as_json(self) -> dict:
        v = self.variant
        return {"id": v.id if v else self.label, "method": v.method if v else None,
                "delivery": v.describe() if v else None,
                "cost_ns": self.cost_ns, "cost_vs_pow": self.cost_vs_pow,
                "max_error": self.max_error, "worst_n": self.worst_n,
                "cost_spread_ns": self.extra.get("spread_ns"),
                "costs": self.costs, "worst_vs_pow": self.worst[0] if self.costs else None,
                "decided_by": self.worst[1], "kept": self.kept, "reason": self.reason,
                **({"scene_flip": self.extra["scene_flip"]}
                   if "scene_flip" in self.extra else {})}


def check_range(lo: float, hi: float) -> None:
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo <= 0 or hi < lo:
        raise BrdfxError(f"bad n range {lo:g} .. {hi:g} (need 0 < LO <= HI, finite)")


def check_tolerance(tolerance: float) -> None:
    if not math.isfinite(tolerance) or tolerance <= 0:
        raise BrdfxError(f"tolerance must be a positive number, got {tolerance:g}")


MAX_FIT_TABLE = 128      # fitted members' tables: each entry is a minimax fit


def candidate_variants(lo: float, hi: float, fitted: bool = True,
                       unique: bool = True) -> list[Candidate]:
    """Every registry method x form x delivery that could serve n in [lo, hi], and
    (with fitted) the fitted family members of lobes.FITTED_CANDIDATES; those that
    cannot serve are returned already dropped, with the reason. unique=False keeps
    the candidates whose GLSL repeats another's (no GLSL is made: the quick list of
    what a selection might pick, whose output paths are checked before the work)."""
    check_range(lo, hi)
    out = []
    methods = list(lobes.METHODS)
    if fitted:
        methods += [lobes.get(name) for name in lobes.FITTED_CANDIDATES]
    for m in methods:
        if not m.has_coefficients:
            if lo <= m.n_min or hi > m.n_max:
                out.append(Candidate(None, m.name, reason=f"dropped: serves only "
                                     f"{m.n_min:g} < n <= {m.n_max:g}"))
            else:
                out.append(Candidate(Variant(m.name), m.name))
            continue
        for form in m.forms:
            tag = m.name + ("/monomial" if form == "paper" else "")
            if lo < 1.0:
                out.append(Candidate(None, tag, reason="dropped: coefficients are defined "
                                     "for n >= 1 only (the shader would clamp n to 1)"))
                continue
            deliveries = []
            modes = modes_of(m)
            if lo == hi and "literal" in modes:
                deliveries.append(lobes.Delivery(mode="literal", n=lo, form=form))
            t_lo, t_hi = math.floor(lo), math.ceil(hi)
            if t_hi == t_lo:
                t_hi += 1
            limit = MAX_FIT_TABLE if m.name.startswith("fit_") else MAX_TABLE
            if "table" not in modes:
                pass
            elif t_hi - t_lo + 1 <= limit:
                deliveries.append(lobes.Delivery(mode="table", n_range=(t_lo, t_hi),
                                                 form=form))
            else:
                out.append(Candidate(None, f"{tag}/table", reason=f"dropped: a table "
                                     f"over {t_lo}..{t_hi} exceeds {limit} entries"))
            if "closed-form" in modes:
                deliveries.append(lobes.Delivery(mode="closed-form", n_range=(lo, hi),
                                                 form=form))
            for d in deliveries:
                v = Variant(m.name, d)
                out.append(Candidate(v, v.id))
    return _drop_duplicates(out) if unique else out


def _drop_duplicates(cands: list[Candidate]) -> list[Candidate]:
    """A candidate whose GLSL is that of an earlier one (e.g. Phong's pow is Blinn's;
    they differ in the lobe argument, which export --argument sets) is not measured;
    one whose GLSL cannot be printed for its delivery is dropped with the reason."""
    seen: dict[str, str] = {}
    for c in cands:
        if c.variant is None:
            continue
        try:
            key = c.variant.glsl().replace(c.variant.function_name, "LOBE")
        except (ValueError, KeyError) as exc:   # a delivery the member cannot print
            c.variant, c.reason = None, f"dropped: no GLSL for this delivery ({exc})"
            continue
        if key in seen:
            c.variant, c.reason = None, f"dropped: same GLSL as {seen[key]}"
        else:
            seen[key] = c.label
    return cands


def choose(candidates: list[Candidate], tolerance: float) -> Candidate | None:
    """Mark each candidate kept or dropped (with why) and return the winner.

    A candidate is kept when its measured error is within the tolerance and its cost
    was measured; the winner is the kept one whose cost on its worst target is least,
    where candidates within the resolution of the cheapest (per target: one modelled
    cycle, or the timing resolution, bench/timing.py, plus the candidate's own) tie:
    the smaller error wins, then the earlier in the list (candidate_variants lists the
    registry's order, the simpler first). None when no candidate meets the tolerance."""
    check_tolerance(tolerance)
    kept = []
    order = {id(c): i for i, c in enumerate(candidates)}
    for c in candidates:
        if c.variant is None and c.reason:
            c.kept = False
            continue
        if c.max_error is None or not math.isfinite(c.max_error):
            c.kept, c.reason = False, "dropped: NaN/inf or no error measured"
        elif c.max_error > tolerance:
            at = f" at n = {c.worst_n:g}" if c.worst_n is not None else ""
            on = f" ({c.extra['error_on']})" if "error_on" in c.extra else ""
            c.kept, c.reason = False, (f"dropped: error {c.max_error:.3g}{on}{at} > "
                                       f"tolerance {tolerance:.3g}")
            if not c.costs:
                c.reason += " (not costed)"
        elif not c.costs or not math.isfinite(c.worst[0]):
            c.kept, c.reason = False, "dropped: cost not measured"
        else:
            c.kept, c.reason = True, f"kept: error {c.max_error:.3g} <= {tolerance:.3g}"
            kept.append(c)
    if not kept:
        return None
    rank = lambda c: (c.max_error, order[id(c)])     # the stated order of ties
    cheapest = min(kept, key=lambda c: (c.worst[0],) + rank(c))
    low, target = cheapest.worst
    tie = cheapest.costs[target]["tie"]
    tied = [c for c in kept if c.worst[0] <= low + tie + _own_tie(c)]
    best = min(tied, key=rank)
    for c in kept:
        ratio, where = c.worst
        if c is best:
            c.reason += f"; selected: {ratio:.2f} x pow on its worst target, {where}"
            if len(tied) > 1:
                c.reason += (" (a tie within the resolution, won by the smaller error, "
                             "then the simpler method)")
        else:
            c.reason += f"; {ratio:.2f} x pow on {where}"
            if c in tied:
                why = ("more accurate" if best.max_error < c.max_error
                       else "as accurate and simpler")
                c.reason += f" (a tie with {best.label}, which is {why})"
    return best


def _own_tie(c: Candidate) -> float:
    """A timed cost's own resolution, added to the cheapest's: two timings tie when
    their resolutions overlap. A count is exact: the cheapest's one cycle suffices."""
    entry = c.costs[c.worst[1]]
    return entry["tie"] if entry.get("timed") else 0.0


EVALUATOR_NS = 12    # the GLSL evaluator is slow: it checks up to this many n of the grid


def measure_errors(candidates: list[Candidate], ctx, *, lo: float, hi: float,
                   metric: str, quick: bool = False, evaluator: bool = False,
                   progress=None) -> None:
    """Fill max_error and worst_n: float32 as compiled in ctx (Mesa), the worst over n
    in the range; with evaluator, also through the project's GLSL evaluator
    (accuracy.NumpyLobe) on up to EVALUATOR_NS of those n, the larger error counting
    (extra keeps both, and "error_on" which one it was). extra["output_hash"]: a hash
    of the float32 outputs on Mesa over the whole grid (one code, one cost)."""
    live = [c for c in candidates if c.variant is not None]
    if not live:
        return
    ns = accuracy.n_grid(lo, hi, quick=quick, fractional=True)
    mesa = accuracy.GLLobe(ctx)
    pick = np.unique(np.linspace(0, ns.size - 1, min(ns.size, EVALUATOR_NS)).astype(int))
    for i, c in enumerate(live):
        found = {"Mesa": accuracy.worst_error(mesa, c.variant, ns, metric, quick=quick)}
        if evaluator:
            found["evaluator"] = accuracy.worst_error(accuracy.NumpyLobe(), c.variant,
                                                      ns[pick], metric, quick=quick)
        on = max(found, key=lambda name: found[name]["error"])     # equal: Mesa's
        c.max_error, c.worst_n = found[on]["error"], found[on]["n"]
        c.extra["output_hash"] = found["Mesa"]["output_hash"]
        if evaluator:
            c.extra.update(error_gl=found["Mesa"]["error"],
                           error_evaluator=found["evaluator"]["error"], error_on=on)
        if progress:
            progress(f"errors {i + 1}/{len(live)}: {c.label}")


def _timings(target: str, variants: list[Variant], ctx, quick: bool, repeats: int,
             progress):
    from . import timing
    if target == "numpy":
        return timing.time_numpy(variants, repeats=repeats, progress=progress)
    dev = ctx if ctx is not None and gl.kind_of(ctx) == target else gl.device(target)
    return timing.time_lobes(dev, variants, repeats=repeats,
                             target_ms=8.0 if quick else 15.0, progress=progress)[0]


def measure_costs(candidates: list[Candidate], ctx, targets, *, quick: bool = False,
                  repeats: int = 5, whole_files: bool = False,
                  regime: str = targets_mod.REGIME_DEFAULT, progress=None) -> None:
    """Fill the costs of the live candidates on every target: timed (bench/timing.py,
    on ctx when it is the target's device) for llvmpipe, gpu and numpy (the lobe
    alone), counted (bench/counted.py, in the regime) for opcount (the lobe alone) and
    the GPU compiler targets: the lobe alone, or with whole_files each candidate's whole
    exported file. On the timed target whose device ran the errors (ctx), candidates of
    the same output hash (measure_errors) share the cost of the first of them."""
    from . import counted
    live = [c for c in candidates if c.variant is not None]
    if not live:
        return
    stage = getattr(progress, "stage", progress)
    for target in targets:
        if not targets_mod.is_timed(target):
            continue
        same = ctx is not None and gl.kind_of(ctx) == target
        first: dict[str, Candidate] = {}
        for c in live:
            first.setdefault((same and c.extra.get("output_hash")) or c.label, c)
        reps = list(first.values())
        if stage:
            stage(f"timing {len(reps)} of {len(live)} candidates on {target} "
                  f"({repeats} rounds)")
        timings = _timings(target, [c.variant for c in reps], ctx, quick, repeats,
                           progress)
        pow_ns = timings["_pow"].cost_ns
        for c in live:
            rep = first[(same and c.extra.get("output_hash")) or c.label]
            t = timings[rep.variant.id]
            c.costs[target] = t.cost_entry(pow_ns)
            if rep is not c:
                c.costs[target]["same_code_as"] = rep.label
            c.cost_ns, c.cost_vs_pow = t.cost_ns, t.cost_vs_pow
            c.extra["spread_ns"] = t.spread_ns

    # the counted targets after every timing (which must have the machine to itself)
    count_on = [t for t in targets if not targets_mod.is_timed(t)]
    if count_on and stage:
        stage(f"counting {len(live)} {'files' if whole_files else 'lobes'} on "
              f"{', '.join(count_on)}" + (" side by side" if len(count_on) > 1 else ""))
    got_on = counted.costs_on([c.variant for c in live], count_on, regime, whole_files)
    for target, got in got_on.items():
        for c in live:
            c.costs[target] = {**got[c.variant.id], "timed": False}


@dataclass
class Selection:
    """The answer of one selection request (`select`)."""
    winner: Candidate | None
    candidates: list[Candidate]
    targets: targets_mod.Targets
    lo: float
    hi: float
    tolerance: float
    metric: str
    regime: str
    errors_on: str                       # the GL renderer that ran the float32 GLSL
    whole_files: bool = False

    @property
    def costs(self) -> dict:
        """The winner's cost entry per target ({} without a winner)."""
        return self.winner.costs if self.winner else {}

    @property
    def decided_by(self) -> str | None:
        """The target on which the winner is dearest: the one that decided."""
        return self.winner.worst[1] if self.winner else None

    def failure(self) -> str | None:
        """Why nothing was selected, in words (None when a winner exists)."""
        if self.winner is not None:
            return None
        return impossible_message(self.candidates, self.metric, self.tolerance,
                                  self.lo, self.hi)

    def table(self) -> str:
        return format_candidates(self.candidates, self.metric, self.tolerance,
                                 self.winner, self.targets.names)

    def as_json(self) -> dict:
        w = self.winner
        return {"winner": w.variant.id if w else None,
                "method": w.variant.method if w else None,
                "variant": w.variant.id if w else None,
                "delivery": w.variant.describe() if w else None,
                "max_error": w.max_error if w else None,
                "targets": list(self.targets.names), "decided_by": self.decided_by,
                "cost_vs_pow": w.worst[0] if w else None, "costs": self.costs or None,
                "cost_kinds": {t: targets_mod.kind(t, self.whole_files)
                               for t in self.targets},
                "regime": self.regime, "tolerance": self.tolerance, "metric": self.metric,
                "precision": "float32", "n_range": [self.lo, self.hi],
                "errors_measured_on": self.errors_on,
                "candidates": [c.as_json() for c in self.candidates],
                "error": self.failure()}


def select(lo: float, hi: float, *, targets: targets_mod.Targets | None = None,
           tolerance: float = DEFAULT_TOLERANCE, relative: bool = False,
           zone: str = "lobe", regime: str = targets_mod.REGIME_DEFAULT,
           quick: bool = False, repeats: int = 5, fitted: bool = True,
           evaluator: bool = False, whole_files: bool = False,
           scene=None, progress=None) -> Selection:
    """The cheapest lobe for n in [lo, hi] whose float32 error stays within tolerance.

    Candidates: candidate_variants(lo, hi, fitted). Errors: float32 as compiled on
    Mesa (on the GPU device when "gpu" is a target), with evaluator also through the
    NumPy GLSL evaluator. Costs: only for the candidates within the tolerance, on
    every target (targets.parse's default when None; counted in the regime; with
    whole_files the whole exported file on GPU compiler targets). The rule: choose().

    scene: None, or (SceneSpec, max_flip, stat, size, samples): the scene is the
    tolerance (bench/scene_judge.py): a candidate's error is its worst FLIP against
    pow's image over the sampled n, and max_flip the tolerance."""
    check_range(lo, hi)
    check_tolerance(tolerance)
    metric = metric_name(relative, zone)
    if scene is not None:
        spec, tolerance, stat, size, samples = scene
        check_tolerance(tolerance)
        metric = f"scene_flip_{stat}"
    targets_mod.check_regime(regime)
    targets = targets if targets is not None else targets_mod.parse(None)
    stage = getattr(progress, "stage", progress)
    if stage:
        stage(f"building the candidates for n = {lo:g} .. {hi:g}"
              + (" (fitted members: minimax fits)" if fitted else ""))
    ctx = gl.device("gpu" if "gpu" in targets.names else "llvmpipe")
    cands = candidate_variants(lo, hi, fitted=fitted)
    live = [c for c in cands if c.variant is not None]
    if stage:
        stage(f"errors of {len(live)} candidates in float32 on {gl.renderer(ctx)}"
              + (" and in the GLSL evaluator" if evaluator else ""))
    if scene is None:
        measure_errors(cands, ctx, lo=lo, hi=hi, metric=metric, quick=quick,
                       evaluator=evaluator, progress=progress)
    else:
        from . import scene_judge
        if stage:
            stage(f"rendering {spec.describe()} at n = "
                  f"{', '.join(f'{n:g}' for n in scene_judge.scene_ns(lo, hi))} "
                  f"({size} x {size}, {samples} samples): pow and {len(live)} candidates")
        scene_judge.judge(cands, lo, hi, spec, export_spec, stat, size, samples, tolerance,
                          progress)
    can_win = [c for c in live if c.max_error is not None and c.max_error <= tolerance]
    if stage:
        stage(f"costing {len(can_win)} of {len(live)} candidates (the others fail the "
              f"tolerance) on {len(targets)} target{'s' * (len(targets) != 1)}: "
              f"{', '.join(targets)}")
    measure_costs(can_win, ctx, targets.names, quick=quick, repeats=repeats,
                  whole_files=whole_files, regime=regime, progress=progress)
    winner = choose(cands, tolerance)
    return Selection(winner, cands, targets, lo, hi, tolerance, metric, regime,
                     gl.renderer(ctx), whole_files)


def export_delivery(v: Variant, lo: float, hi: float) -> lobes.Delivery:
    """The Delivery to write for a selected variant: its own, or the n-only slider."""
    if v.delivery is not None:
        d = v.delivery
        if d.mode == "literal":
            return d
        return lobes.Delivery(mode=d.mode, n_range=d.n_range, form=d.form)
    try:
        return lobes.Delivery(mode="closed-form", n_range=(lo, hi))
    except ValueError as exc:
        raise BrdfxError(f"cannot export n range {lo:g} .. {hi:g}: {exc}") from None


def format_candidates(cands: list[Candidate], metric: str, tolerance: float,
                      winner: Candidate | None, targets=("llvmpipe",)) -> str:
    """One row per candidate: its error, its cost relative to pow on each target
    (timed or counted), and why it was kept or dropped."""
    cols = " ".join(f"{t[:9]:>9s}" for t in targets)
    lines = [f"{'candidate':40s} {metric:>18s} {'at n':>8s} {cols}  decision",
             f"{'':40s} {'':>18s} {'':>8s} {'cost relative to pow':>{10 * len(targets) - 1}s}"]
    order = sorted(cands, key=lambda c: (not c.kept, c.worst[0]))
    for c in order:
        err = "-" if c.max_error is None else f"{c.max_error:.3g}"
        at = "-" if c.worst_n is None else f"{c.worst_n:g}"
        ratios = " ".join(f"{c.costs[t]['vs_pow']:9.2f}" if t in c.costs else f"{'-':>9s}"
                          for t in targets)
        lines.append(f"{c.label:40s} {err:>18s} {at:>8s} {ratios}  {c.reason}")
    if winner is None:
        lines.append(f"no candidate meets tolerance {tolerance:.3g} ({metric})")
    else:
        ratio, where = winner.worst
        how = ("timed" if winner.costs[where].get("timed") else
               "counted from the GLSL" if where == targets_mod.OPCOUNT else
               "counted from the compiler")
        lines.append(f"selected: {winner.label} ({winner.variant.describe()}), "
                     f"{metric} {winner.max_error:.3g} <= {tolerance:.3g}, cost "
                     f"{ratio:.2f} x pow on {where} ({how}), the target that decided")
    return "\n".join(lines)


def impossible_message(cands: list[Candidate], metric: str, tolerance: float,
                       lo: float, hi: float) -> str:
    measured = [c for c in cands if c.max_error is not None and math.isfinite(c.max_error)]
    best = min(measured, key=lambda c: c.max_error, default=None)
    msg = (f"no method meets tolerance {tolerance:.3g} ({metric}, float32 as compiled) "
           f"over n = {lo:g} .. {hi:g}")
    if best is not None:
        msg += (f"; the most accurate, {best.label}, reaches {best.max_error:.3g} "
                f"(at n = {best.worst_n:g})")
    return msg


def export_spec(v: Variant, lo: float, hi: float, name: str | None = None,
                argument: str | None = None):
    """The .brdf export of a selected variant: its method alone, with the smallest
    coefficient delivery that covers [lo, hi] (export --auto)."""
    d = export_delivery(v, lo, hi)
    if name:
        stem = name
    elif v.delivery is None:        # no coefficients: the name and the n range only
        stem = v.method + ("" if (lo, hi) == (1.0, 256.0) else f"_n{lo:g}-{hi:g}")
        if argument and argument != lobes.get(v.method).argument:
            stem += "_" + argument
    else:
        stem = export.stem_for(v.method, d, None)
    return export.ExportSpec(stem, (v.method,), d, argument=argument)
