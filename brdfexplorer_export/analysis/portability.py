"""`brdfx check FILE --portability`: undefined behaviour found with its inputs, and
every backend compared.

1. Scan: the evaluator runs the file in float32 with glsl/track.py's domain tracking
   over the sample plan (below). Each place where an undefined case happens is a
   finding: FILE:LINE:COLUMN, the operation and its operand values, the fraction of
   samples, the first sample (theta_L, phi_L, theta_V, phi_V, parameters) where it
   happens, and whether it reaches the output: the place is rerun, on (up to
   REACH_CAP of) the samples where it happens, with each alternative result another
   compiler may give there (NaN, 0, inf, the other clamp edge, the other index end,
   the other operand order, ...); if the BRDF's value changes on some sample, the
   undefined value reaches the output, otherwise it is contained (masked by a later
   max(0, ...), a select, or a branch not taken).
2. Backends: the evaluator in float32 and float64, Mesa (GL), Vulkan (the GLSL through
   glslang and wgpu, backends/vulkan.py), the CUDA translation
   built as host C++ (backends/host.py), the GLSL ES translation in headless
   Chromium, on the same samples. Per backend: the largest difference from
   the float64 evaluator outside the undefined regions (the samples where a finding
   happens) against the file's float32 noise floor (float32 evaluator vs float64),
   and the samples where it disagrees with the float64 evaluator, each traced to a
   finding or counted as unexplained.

The sample plan: L and V over the whole sphere (both hemispheres: the lit sphere's
doubled theta puts L below the horizon, its normals put V anywhere), theta in steps
of PLAN["full"]["theta_step"] deg from 0 to 180, phi in PLAN[...]["phi_count"] steps
(so the polar plot's plane of incidence, L = V and the mirror direction are all on the
grid), every pair; at the settings: defaults, each float slider's min and max (the
others at their defaults), every float at INTERIOR fractions of its range together,
all floats at their mins and at their maxes, and each bool both ways.
"""
from __future__ import annotations

import os

import numpy as np

from ..backends import BackendUnavailable, open_brdf
from ..brdf.file import load_file
from ..errors import BrdfxError
from ..glsl import program
from ..glsl.track import Tracker
from ..brdf.frame import direction
from . import references

PLAN = {"full": {"theta_step": 10.0, "phi_count": 18},
        "quick": {"theta_step": 22.5, "phi_count": 8}}
INTERIOR = (0.25, 0.5, 0.75)
REACH_CAP = 4096            # samples per finding rerun with each alternative
DISAGREE_FLOOR = 1e-3       # a backend disagrees where its error is above this ...
NOISE_FACTOR = 64.0         # ... and this many times float32's 99th percentile error
RELATIVE_TO_PEAK = 1e-3     # errors are relative to max(|f64|, this * the run's peak)


# ---------------------------------------------------------------- the plan

def directions(theta_step: float, phi_count: int) -> np.ndarray:
    """(D, 3): the poles and rings theta = step .. 180 - step deg by phi_count phis."""
    rings = np.arange(theta_step, 180.0 - theta_step / 2, theta_step)
    ph = np.arange(phi_count) * (360.0 / phi_count)
    tt, pp = np.meshgrid(np.radians(rings), np.radians(ph), indexing="ij")
    d = direction(tt, pp).reshape(-1, 3)
    return np.concatenate([[[0.0, 0.0, 1.0]], d, [[0.0, 0.0, -1.0]]])


def settings(bf) -> list[tuple[str, dict]]:
    """[(label, values)] of the plan (module doc), duplicates removed."""
    base = references.defaults(bf)
    floats = [p for p in bf.parameters if p.kind == "float"]
    out = [("defaults", dict(base))]
    for p in floats:
        for end, v in (("min", p.min), ("max", p.max)):
            out.append((f"{p.name}={end}", {**base, p.name: float(v)}))
    if floats:
        for q in INTERIOR:
            out.append((f"floats at {q:g} of their range",
                        {**base, **{p.name: float(p.min + q * (p.max - p.min))
                                    for p in floats}}))
        out.append(("floats at min", {**base, **{p.name: float(p.min) for p in floats}}))
        out.append(("floats at max", {**base, **{p.name: float(p.max) for p in floats}}))
    for p in bf.parameters:
        if p.kind == "bool":
            out.append((f"{p.name}={int(not base[p.name])}",
                        {**base, p.name: not base[p.name]}))
    seen, unique = set(), []
    for label, s in out:
        key = tuple(sorted((k, str(v)) for k, v in s.items()))
        if key not in seen:
            seen.add(key)
            unique.append((label, s))
    return unique


class Plan:
    def __init__(self, bf, quick: bool = False):
        self.kind = "quick" if quick else "full"
        spec = PLAN[self.kind]
        d = directions(spec["theta_step"], spec["phi_count"])
        i, j = np.meshgrid(np.arange(len(d)), np.arange(len(d)), indexing="ij")
        self.L, self.V = d[i.ravel()], d[j.ravel()]
        self.settings = settings(bf)
        self.spec = spec
        self.ndirs = len(d)

    @property
    def lanes(self) -> int:
        return len(self.L)

    @property
    def samples(self) -> int:
        return self.lanes * len(self.settings)

    def describe(self) -> str:
        s = self.spec
        return (f"{self.kind}: L and V over the sphere, theta 0..180 deg in "
                f"{s['theta_step']:g} deg steps by {s['phi_count']} phi ({self.ndirs} "
                f"directions, {self.lanes} pairs) at {len(self.settings)} settings = "
                f"{self.samples} samples")

    def sample(self, run: int, lane: int) -> dict:
        label, s = self.settings[run]
        L, V = self.L[lane], self.V[lane]
        return {"theta_L": _theta(L), "phi_L": _phi(L), "theta_V": _theta(V),
                "phi_V": _phi(V), "setting": label, "params": _plain(s)}


def _theta(v):
    return round(float(np.degrees(np.arccos(np.clip(v[2], -1.0, 1.0)))), 3)


def _phi(v):
    if abs(v[0]) < 1e-12 and abs(v[1]) < 1e-12:
        return 0.0
    return round(float(np.degrees(np.arctan2(v[1], v[0])) % 360.0), 3)


def _plain(s: dict) -> dict:
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in s.items()}


def _json_value(x):
    if isinstance(x, list):
        return [_json_value(v) for v in x]
    if isinstance(x, float) and not np.isfinite(x):
        return str(x)
    return x


# ---------------------------------------------------------------- backends

def _runs(evaluate, plan):
    return [np.asarray(evaluate(plan.L, plan.V, s), dtype=np.float64)
            for _, s in plan.settings]


OTHERS = ("gl", "vulkan", "hlsl", "wgsl", "cuda-host", "browser")   # besides the evaluator


class Failure(str):
    """Why a backend that is installed gave no values (it refused the file, or its
    code crashed): a failed check, where a missing backend is only skipped."""


def backend_outputs(bf, brdf, plan, f32, others=OTHERS):
    """[(name, outputs per run or None, why skipped)] for the compared backends."""
    rows = [("evaluator float32", f32, None),
            ("evaluator float64",
             _runs(lambda L, V, s: brdf.evaluate(L, V, params=s, precision="float64",
                                                 chunk=plan.lanes), plan), None)]
    if "gl" in others:
        rows.append(("Mesa GL", *_gl_runs(bf, plan)))
    if "vulkan" in others:
        rows.append(("Vulkan GLSL", *_gl_runs(bf, plan, "vulkan")))
    if "hlsl" in others:
        rows.append(("HLSL on Vulkan", *_gl_runs(bf, plan, "hlsl")))
    if "wgsl" in others:
        rows.append(("WGSL on Vulkan", *_gl_runs(bf, plan, "wgsl")))
    if "cuda-host" in others:
        rows.append(("CUDA as host C++", *_host_runs(brdf, plan)))
    if "browser" in others:
        rows.append(("Chromium GLSL ES", *_browser_runs(brdf, plan)))
    return rows


def _gl_runs(bf, plan, backend="gl"):
    """The file's own GLSL on Mesa GL or on Vulkan (glslang's SPIR-V, wgpu), or its
    HLSL or WGSL translation on Vulkan (a translation refused is a finding too)."""
    try:
        prog = open_brdf(bf, backend)
    except BackendUnavailable as exc:
        return None, str(exc)
    except BrdfxError as exc:   # the compiler refuses the file: a result of its own
        return None, Failure(f"does not compile: {exc}")
    return _runs(lambda L, V, s: prog.evaluate(L, V, params=s), plan), None


def _host_runs(brdf, plan):
    """The CUDA translation built as host C++ (`brdfx translate --to cuda --host`)."""
    from ..backends import host
    from ..glsl import emit
    if host.compiler() is None:
        return None, "no C++ compiler (install clang or g++, or set BRDFX_CXX)"
    try:
        lib = host.build([emit.translate(brdf, "cuda", host=True)])
    except host.CompileError as exc:   # the compiler refuses the translation
        return None, Failure(f"does not build: {exc.message}")
    except BrdfxError as exc:   # not translatable, or no folder of one's own for it
        return None, Failure(f"not built: {exc}")
    dirs = host.directions(plan.L, plan.V)
    try:
        return [host.call(lib, "brdfx_eval", dirs,
                          host.parameter_values(brdf.parameters, s)).astype(np.float64)
                for _, s in plan.settings], None
    except host.Crashed as exc:
        return None, Failure(exc.message)


def _browser_runs(brdf, plan):
    from ..backends import browser
    try:
        runs = browser.evaluate_runs(brdf, plan.L, plan.V, [s for _, s in plan.settings])
    except BackendUnavailable as exc:
        return None, str(exc)
    except BrdfxError as exc:   # WebGL2 refuses the translation
        return None, Failure(f"does not compile: {exc}")
    return [r.astype(np.float64) for r in runs], None


def _errors(out, ref):
    """Per run, per lane: |out - ref| relative to max(|ref|, RELATIVE_TO_PEAK * peak);
    0 where both are the same non-finite value, inf where only one is finite."""
    errs = []
    for o, r in zip(out, ref):
        fin = np.isfinite(r)
        peak = float(np.max(np.abs(r[fin]), initial=0.0)) or 1.0
        scale = np.maximum(np.abs(r), RELATIVE_TO_PEAK * peak)
        with np.errstate(invalid="ignore"):
            e = np.abs(o - r) / np.where(fin, scale, 1.0)
        same = (o == r) | (np.isnan(o) & np.isnan(r))
        e = np.where(same, 0.0, np.where(np.isfinite(o) & fin, e, np.inf))
        errs.append(e.max(axis=-1))
    return errs


# ---------------------------------------------------------------- the check

def run_portability(path, quick: bool = False, others=OTHERS) -> dict:
    """The report of `brdfx check FILE --portability --json` (others: which of
    OTHERS to run besides the evaluator; the tests of the scan leave them out)."""
    if not os.path.isfile(path):
        raise BrdfxError("no such file", path)
    bf = load_file(path)
    brdf = program.from_file(bf)
    plan = Plan(bf, quick)
    tracker = Tracker()
    f32 = []
    for run, (_, s) in enumerate(plan.settings):
        tracker.begin(run)
        f32.append(np.asarray(brdf.evaluate(plan.L, plan.V, params=s, instrument=tracker,
                                            chunk=plan.lanes), dtype=np.float64))
    sites = sorted((s for s in tracker.sites.values() if s.hits),
                   key=lambda s: (s.pos, s.kind))
    findings = [_finding(brdf, plan, tracker, s, f32) for s in sites]
    undefined = [np.zeros(plan.lanes, bool) for _ in plan.settings]
    for s in sites:
        for run, h in s.hits.items():
            undefined[run] |= h
    backends = backend_outputs(bf, brdf, plan, f32, others)
    outs = {name: o for name, o, _ in backends}
    for f, s in zip(findings, sites):
        run, lane = f["first_run"], f["first_lane"]
        f["backends"] = {name: (None if o is None else
                                _json_value(o[run][lane].tolist()))
                         for name, o in outs.items()}
    rows = _compare(backends, findings, sites, undefined, plan)
    reach = sum(1 for f in findings if f["reaches_output"])
    failed = [r["backend"] for r in rows if "failed" in r]
    verdict = ("portable" if not findings else
               f"undefined at {len(findings)} place{'s' * (len(findings) != 1)} "
               f"({reach} reach{'es' * (reach == 1)} the output)")
    if failed:   # a backend that refused or crashed: no verdict of portability
        verdict = (f"not judged portable: {', '.join(failed)} failed" if not findings
                   else f"{verdict}; {', '.join(failed)} failed")
    return {"file": path, "check": "portability", "plan": plan.describe(),
            "samples": plan.samples, "settings": [label for label, _ in plan.settings],
            "findings": findings, "backends": rows, "verdict": verdict,
            "portable": not findings and not failed, "failed_backends": failed,
            "reaching": reach,
            "_hits": [(f["where"], s.hits) for f, s in zip(findings, sites)],
            "_plan": plan}


def _finding(brdf, plan, tracker, site, f32) -> dict:
    line, col = brdf.locate(site.pos)
    count = sum(int(h.sum()) for h in site.hits.values())
    run = min(site.hits)
    lane, values = site.first[run]
    reaches, alts = _reaches(brdf, plan, tracker, site, f32)
    return {"where": f"{brdf.path}:{line}:{col}", "line": line, "column": col,
            "operation": site.kind, "undefined": site.what,
            "operands": _json_value(values), "count": count,
            "fraction": count / plan.samples, "first": plan.sample(run, lane),
            "first_run": run, "first_lane": lane, "reaches_output": reaches,
            "alternatives": alts}


def _reaches(brdf, plan, tracker, site, f32):
    """(whether some alternative result changes the BRDF's value on the samples where
    the site fires, {alternative: samples changed of samples tried})."""
    chosen = []
    left = REACH_CAP
    for run in sorted(site.hits):
        lanes = np.nonzero(site.hits[run])[0][:left]
        if lanes.size:
            chosen.append((run, lanes))
            left -= lanes.size
        if left <= 0:
            break
    alts = {}
    tracker.begin(None)
    try:
        for k, name in enumerate(site.alts):
            tracker.subst = (site.key, k)
            changed = tried = 0
            for run, lanes in chosen:
                out = np.asarray(brdf.evaluate(plan.L[lanes], plan.V[lanes],
                                               params=plan.settings[run][1],
                                               instrument=tracker, chunk=lanes.size),
                                 dtype=np.float64)
                base = f32[run][lanes]
                same = (out == base) | (np.isnan(out) & np.isnan(base))
                changed += int((~same.all(axis=-1)).sum())
                tried += lanes.size
            alts[name] = {"changed": changed, "tried": tried}
    finally:
        tracker.subst = None
    return any(a["changed"] for a in alts.values()), alts


def _compare(backends, findings, sites, undefined, plan):
    """A row per backend: against the float64 evaluator outside the undefined samples
    (its largest finite error, the samples where one side is not finite), and the
    samples where it disagrees with the float32 evaluator (error above the
    tolerance), traced to the findings there or counted as unexplained."""
    ref = next(o for name, o, _ in backends if name == "evaluator float64")
    f32 = next(o for name, o, _ in backends if name == "evaluator float32")
    noise = np.concatenate([e[~u & np.isfinite(e)] for e, u in
                            zip(_errors(f32, ref), undefined)] + [np.zeros(1)])
    floor = float(noise.max())
    # disagreeing: beyond what float32 rounding gives on 99 % of the samples (a file
    # that cancels catastrophically somewhere has a float32 max error of any size)
    tol = max(DISAGREE_FLOOR, NOISE_FACTOR * float(np.quantile(noise, 0.99)))
    rows = []
    for name, out, why in backends:
        if out is None:
            rows.append({"backend": name, ("failed" if isinstance(why, Failure)
                                           else "skipped"): str(why)})
            continue
        worst, at = 0.0, None
        inside = outside = nonfinite = 0
        traced = {}
        first_unexplained = None
        for run, (e, d, u) in enumerate(zip(_errors(out, ref), _errors(out, f32),
                                            undefined)):
            outer = np.where(u | ~np.isfinite(e), 0.0, e)
            k = int(np.argmax(outer))
            if outer[k] > worst:
                worst, at = float(outer[k]), (run, k)
            nonfinite += int((~u & ~np.isfinite(e)).sum())
            bad = d > tol     # disagreeing with the float32 evaluator (GLSL's precision)
            inside += int((bad & u).sum())
            out_bad = bad & ~u
            outside += int(out_bad.sum())
            if out_bad.any() and first_unexplained is None:
                first_unexplained = plan.sample(run, int(np.nonzero(out_bad)[0][0]))
            for f, s in zip(findings, sites):
                h = s.hits.get(run)
                if h is not None and (bad & h).any():
                    traced[f["where"]] = traced.get(f["where"], 0) + int((bad & h).sum())
        rows.append({"backend": name, "max_error_outside_undefined": worst,
                     "at": plan.sample(*at) if at else None, "noise_floor": floor,
                     "times_noise_floor": worst / floor if floor else None,
                     "nonfinite_mismatch_outside_undefined": nonfinite,
                     "tolerance": tol, "disagree_in_undefined": inside,
                     "traced_to": traced, "disagree_unexplained": outside,
                     "first_unexplained": first_unexplained})
    return rows


# ---------------------------------------------------------------- output

def public(report: dict) -> dict:
    """The report without its in-memory parts (for JSON)."""
    return {k: v for k, v in report.items() if not k.startswith("_")}


def format_report(report: dict) -> str:
    lines = [f"brdfx check {report['file']} --portability",
             f"  plan: {report['plan']}"]
    if report["findings"]:
        lines.append(f"  {'where':<34} {'operation':<13} {'samples':>9}  {'reaches':<9} "
                     "first (theta_L, phi_L, theta_V, phi_V; setting), operands")
    for f in report["findings"]:
        s = f["first"]
        ops = "" if not f["operands"] else f" operands {f['operands']}"
        lines.append(f"  {_short(f['where']):<34} {f['operation']:<13} "
                     f"{100 * f['fraction']:>8.3g}%  "
                     f"{'output' if f['reaches_output'] else 'contained':<9} "
                     f"({s['theta_L']:g}, {s['phi_L']:g}, {s['theta_V']:g}, "
                     f"{s['phi_V']:g}; {s['setting']}){ops}")
        lines.append(f"      {f['undefined']}; there: " + ", ".join(
            f"{name} {_vec(v)}" for name, v in f["backends"].items() if v is not None))
    lines.append(f"  {'backend':<20} {'max err outside':>15} {'x noise':>9} "
                 f"{'non-finite':>10} {'disagree: undefined':>19} {'unexplained':>11}")
    for r in report["backends"]:
        if "skipped" in r or "failed" in r:
            what = "skipped" if "skipped" in r else "FAILED"
            why = one_line(r.get("skipped") or r["failed"])
            lines.append(f"  {r['backend']:<20} {what}: {why}")
            continue
        x = r["times_noise_floor"]
        lines.append(f"  {r['backend']:<20} {r['max_error_outside_undefined']:>15.3g} "
                     f"{'-' if x is None else format(x, '.3g'):>9} "
                     f"{r['nonfinite_mismatch_outside_undefined']:>10} "
                     f"{r['disagree_in_undefined']:>19} {r['disagree_unexplained']:>11}")
    floor = next((r["noise_floor"] for r in report["backends"] if "noise_floor" in r), 0)
    tol = next((r["tolerance"] for r in report["backends"] if "tolerance" in r), 0)
    lines.append(f"  (against the float64 evaluator, outside the samples of the findings: "
                 f"errors relative to max(|float64|, {RELATIVE_TO_PEAK:g} x peak); "
                 f"float32 noise floor {floor:.3g}; non-finite: samples where only one "
                 f"side is finite; disagree: with the float32 evaluator, error above "
                 f"{tol:.3g})")
    lines.append(report["verdict"])
    return "\n".join(lines)


def one_line(text: str, width: int = 160) -> str:
    """A backend's message on one line of the table, cut at width characters."""
    text = " ".join(str(text).split())
    return text if len(text) <= width else text[:width - 3] + "..."


def _short(where: str) -> str:
    path, _, rest = where.partition(":")
    return os.path.basename(path) + ":" + rest


def _vec(v):
    return "(" + ", ".join(x if isinstance(x, str) else f"{x:.4g}" for x in v) + ")"
