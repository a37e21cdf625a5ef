"""`brdfx check FILE`: property checks for any analytic .brdf file.

Checks (each finding names the parameter values and directions that produced it):
- load:         the file loads and its shader compiles / type-checks (and runs once);
- finite:       no NaN or inf over a dense hemisphere sampling, at the defaults, at
                every float slider's min and max (the others at their defaults), with
                every check box flipped, and at random slider values (seeded);
- nonnegative:  no channel below zero over the same samples;
- reciprocity:  f(L, V) = f(V, L) over the same samples (max relative asymmetry);
                level "warning": files that are not reciprocal by design (a BRDF that
                divides by N.L, as BRDF Explorer's blinnphong.brdf does) are reported;
- energy:       directional albedo  rho(L) = integral of f(L, V) cos(theta_V) dV  <= 1 for
                theta_L = 0, 5, .., 85 deg (phi_L = 45 deg), at the defaults and each
                slider's min and max; midpoint quadrature in polar coordinates around
                the mirror direction (denser near it), error estimated as the change
                from the same quadrature at half resolution; fails when rho - error > 1;
- fidelity:     (generated files that name a registry method) the file's float32 lobe
                against the method's float64 reference at integer n of the slider range;
- accuracy:     (same files, approximations) against the exact cos^n: max relative error
                in the epicenter (cos^n >= 0.5) and max absolute error over the lobe, at
                the slider's n values tried; level "warning" (a design property).

Directions: L and V over the open upper hemisphere, theta = 0, 4.5, 13.5, .., 85.5 and
89.5 deg by 16 phi (177 directions, 31329 pairs).

Modes: a *lobe* file (one the project exported: its header names a registry method)
returns an unnormalised specular lobe, cos^n scaled to 1 at its peak, not a whole
BRDF, so energy conservation does not apply to it and the energy check is skipped;
every other file is checked as a *brdf*. `--mode auto` (default) picks lobe from
the header, `--mode brdf|lobe` forces one. `--only CHECK` / `--skip CHECK` choose
checks (load always runs). One verdict: `passed` is false, and the exit status 1,
when a check of level "error" fails, or with --strict when any check fails.
"""
from __future__ import annotations

import os

import numpy as np

from ..lobes import closed_forms
from .. import lobes
from . import references
from ..brdf import frame
from ..brdf import params as P
from ..backends import BackendUnavailable, open_program
from ..errors import BrdfxError

THETAS_DEG = np.concatenate([[0.0], np.arange(4.5, 90.0, 9.0), [89.5]])
PHI_COUNT = 16
RANDOM_SETTINGS = 8
ALBEDO_THETAS_DEG = np.arange(0.0, 86.0, 5.0)
ALBEDO_PHI_DEG = 45.0
ALBEDO_RES = (96, 64)           # (alpha, beta) midpoints; half of it for the estimate
RECIPROCITY_TOL = 1e-3          # relative asymmetry (float32 evaluation noise is ~1e-6)
FIDELITY_TOL = 1e-4             # absolute, lobe values in [0, 1]
ACCURACY_REL = 0.01             # warning thresholds of the accuracy check
ACCURACY_ABS = 1.0 / 255.0
CHECKS = ("load", "finite", "nonnegative", "reciprocity", "energy", "fidelity", "accuracy")
MODES = ("auto", "brdf", "lobe")
LOBE_SKIPS = {"energy": "lobe mode: an unnormalised lobe (peak 1), not a whole BRDF; "
                        "energy conservation does not apply"}


# ---------------------------------------------------------------- samples, settings

def hemisphere_directions() -> np.ndarray:
    th = np.radians(THETAS_DEG[1:])
    ph = np.arange(PHI_COUNT) * (2 * np.pi / PHI_COUNT)
    tt, pp = np.meshgrid(th, ph, indexing="ij")
    d = frame.direction(tt, pp).reshape(-1, 3)
    return np.concatenate([[[0.0, 0.0, 1.0]], d])


def direction_pairs():
    d = hemisphere_directions()
    i, j = np.meshgrid(np.arange(len(d)), np.arange(len(d)), indexing="ij")
    return d[i.ravel()], d[j.ravel()]


def settings(bf, pinned: dict, seed: int = 0, randoms: int = RANDOM_SETTINGS,
             flips: bool = True):
    """[(label, values)]: defaults, each float's min and max, each bool flipped, random."""
    base = references.defaults(bf)
    base.update(pinned)
    out = [("defaults", dict(base))]
    for p in bf.parameters:
        if p.name in pinned:
            continue
        if p.kind == "float":
            for end, v in (("min", p.min), ("max", p.max)):
                s = dict(base)
                s[p.name] = float(v)
                out.append((f"{p.name}={end}", s))
        elif p.kind == "bool" and flips:
            s = dict(base)
            s[p.name] = not base[p.name]
            out.append((f"{p.name} flipped", s))
    rng = np.random.default_rng(seed)
    for k in range(randoms):
        s = dict(base)
        for p in bf.parameters:
            if p.name in pinned:
                continue
            if p.kind == "float":
                s[p.name] = float(rng.uniform(p.min, p.max))
            elif p.kind == "bool":
                s[p.name] = bool(rng.integers(2))
            else:
                s[p.name] = tuple(float(x) for x in rng.uniform(0, 1, 3))
        out.append((f"random #{k + 1}", s))
    return out


def _deg(v) -> dict:
    v = np.asarray(v, dtype=np.float64)
    return {"theta": round(float(np.degrees(np.arccos(np.clip(v[2], -1, 1)))), 3),
            "phi": round(float(np.degrees(np.arctan2(v[1], v[0])) % 360.0), 3)}


def _plain(values: dict) -> dict:
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in values.items()}


def finding(check, passed, worst_value, params, level="error", **kw) -> dict:
    d = {"check": check, "passed": bool(passed), "level": level,
         "worst_value": worst_value, "params": _plain(params) if params is not None else None}
    d.update(kw)
    return d


# ---------------------------------------------------------------- the checks

def check_values(prog, bf, setting_list):
    """finite, nonnegative and reciprocity findings over the direction pairs."""
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        return _check_values(prog, bf, setting_list)


def _check_values(prog, bf, setting_list):
    L, V = direction_pairs()
    worst_nf = (0, None, None, None)          # count, label, params, (L, V)
    worst_neg = (np.inf, None, None, None)
    worst_rec = (-1.0, None, None, None, 0.0)
    for label, s in setting_list:
        f = prog.evaluate(np.concatenate([L, V]), np.concatenate([V, L]), params=s)
        f = np.asarray(f, dtype=np.float64)
        a, b = f[: len(L)], f[len(L):]
        bad = ~np.isfinite(a)
        nbad = int(np.any(bad, axis=-1).sum())
        if nbad > worst_nf[0]:
            i = int(np.nonzero(np.any(bad, axis=-1))[0][0])
            worst_nf = (nbad, label, s, (L[i], V[i], a[i].tolist()))
        fin = np.where(np.isfinite(a), a, np.inf)
        i, ch = np.unravel_index(int(np.argmin(fin)), fin.shape)
        if fin[i, ch] < worst_neg[0]:
            worst_neg = (float(fin[i, ch]), label, s, (L[i], V[i], a[i].tolist()))
        ok = np.isfinite(a) & np.isfinite(b)
        diff = np.where(ok, np.abs(a - b), 0.0)
        scale = np.maximum(np.maximum(np.abs(a), np.abs(b)), 1e-6)
        rel = np.where(ok, diff / scale, 0.0)
        i, ch = np.unravel_index(int(np.argmax(rel)), rel.shape)
        if rel[i, ch] > worst_rec[0]:
            worst_rec = (float(rel[i, ch]), label, s, (L[i], V[i], a[i].tolist(),
                                                        b[i].tolist()), float(diff[i, ch]))
    out = []
    count, label, s, where = worst_nf
    msg = (f"{count} of {len(L)} direction pairs non-finite at {label}" if count
           else f"all {len(L)} direction pairs finite at {len(setting_list)} settings")
    extra = {}
    if where:
        extra = {"L": _deg(where[0]), "V": _deg(where[1]), "value": _nan_safe(where[2])}
    out.append(finding("finite", count == 0, count, s, setting=label, message=msg,
                       **extra))
    value, label, s, where = worst_neg
    out.append(finding("nonnegative", value >= 0.0, value, s, setting=label,
                       L=_deg(where[0]), V=_deg(where[1]), value=where[2],
                       message=f"min value {value:.6g} at {label}"))
    value, label, s, where, absdiff = worst_rec
    passed = value <= RECIPROCITY_TOL
    out.append(finding("reciprocity", passed, value, s, level="warning", setting=label,
                       L=_deg(where[0]), V=_deg(where[1]), f_LV=_nan_safe(where[2]),
                       f_VL=_nan_safe(where[3]), max_abs_asymmetry=absdiff,
                       tolerance=RECIPROCITY_TOL,
                       message=(f"max relative asymmetry {value:.3g} (|f(L,V) - f(V,L)| "
                                f"{absdiff:.3g}) at {label}" +
                                ("" if passed else "; not reciprocal"))))
    return out


def _nan_safe(v):
    return [x if np.isfinite(x) else str(x) for x in v]


def rotation_to(axis) -> np.ndarray:
    """A 3x3 matrix whose third column is `axis` (an orthonormal frame around it)."""
    z = np.asarray(axis, dtype=np.float64)
    z = z / np.linalg.norm(z)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def albedo_quadrature(na: int, nb: int):
    """Local directions and weights over the sphere around +z: alpha = pi u^2 (dense
    near the axis), midpoints in u and beta; weight = sin(alpha) dalpha dbeta."""
    u = (np.arange(na) + 0.5) / na
    alpha = np.pi * u * u
    dalpha = 2 * np.pi * u / na
    beta = (np.arange(nb) + 0.5) * (2 * np.pi / nb)
    aa, bb = np.meshgrid(alpha, beta, indexing="ij")
    w = (np.sin(aa) * dalpha[:, None] * (2 * np.pi / nb)).ravel()
    return frame.direction(aa, bb).reshape(-1, 3), w


def albedo(prog, s, thetas_deg=ALBEDO_THETAS_DEG, res=ALBEDO_RES):
    """(rho (T, 3), error estimate (T, 3)) for L at each theta, phi = ALBEDO_PHI_DEG."""
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        return _albedo(prog, s, thetas_deg, res)


def _albedo(prog, s, thetas_deg, res):
    fine = albedo_quadrature(*res)
    coarse = albedo_quadrature(res[0] // 2, res[1] // 2)
    Ls, Vs, spans = [], [], []
    for th in thetas_deg:
        L = frame.incident_direction(th, ALBEDO_PHI_DEG)
        R = rotation_to(frame.mirror_direction(L))
        for local, _ in (fine, coarse):
            V = local @ R.T
            Ls.append(np.broadcast_to(L, V.shape))
            Vs.append(V)
            spans.append(len(V))
    f = np.asarray(prog.evaluate(np.concatenate(Ls), np.concatenate(Vs), params=s),
                   dtype=np.float64)
    V = np.concatenate(Vs)
    cos_v = V[:, 2]
    up = cos_v > 0
    integrand = np.where(up[:, None], f * np.maximum(cos_v, 0)[:, None], 0.0)
    rho, err = [], []
    pos = 0
    for _ in thetas_deg:
        vals = []
        for _, w in (fine, coarse):
            part = integrand[pos: pos + len(w)]
            pos += len(w)
            vals.append(np.sum(part * w[:, None], axis=0))
        rho.append(vals[0])
        err.append(np.abs(vals[0] - vals[1]))
    return np.array(rho), np.array(err)


def check_energy(prog, bf, setting_list):
    worst = (-np.inf, None, None, None, None)
    for label, s in setting_list:
        rho, err = albedo(prog, s)
        rho_safe = np.where(np.isfinite(rho), rho, np.inf)
        low = rho_safe - np.where(np.isfinite(err), err, 0)
        i, ch = np.unravel_index(int(np.argmax(low)), low.shape)
        if low[i, ch] > worst[0]:
            worst = (float(low[i, ch]), label, s, float(ALBEDO_THETAS_DEG[i]),
                     (float(rho_safe[i, ch]), float(err[i, ch]), "rgb"[ch]))
    low, label, s, theta, (rho, err, ch) = worst
    passed = bool(low <= 1.0)
    return finding("energy", passed, rho, s, setting=label,
                   L={"theta": theta, "phi": ALBEDO_PHI_DEG}, channel=ch,
                   error_estimate=err,
                   message=(f"max directional albedo {rho:.4g} +- {err:.2g} (channel {ch}) "
                            f"at theta_L = {theta:g} deg, {label}"
                            + ("" if passed else "; > 1: more energy out than in")),
                   method=f"midpoint quadrature {ALBEDO_RES[0]}x{ALBEDO_RES[1]} around the "
                          "mirror direction; error = |fine - half resolution|")


def _n_values(bf, pinned):
    p = next((q for q in bf.parameters if q.name == "n" and q.kind == "float"), None)
    if p is None:
        return [None]
    if "n" in pinned:
        return [float(pinned["n"])]
    ints = [float(x) for x in {np.ceil(p.min), np.floor(p.max), 25.0, 100.0,
                               float(round(p.default))} if p.min <= x <= p.max]
    return sorted(ints)


def check_lobe(prog, bf, pinned):
    """fidelity and accuracy findings of a generated file (None when not one)."""
    fm = references.file_method(bf)
    if fm is None:
        return []
    d = references.defaults(bf)
    d.update(pinned)
    m = fm.shown(d)
    if m is None:
        return []
    extra = {}
    if fm.compare:
        extra = {k: v for k, v in d.items() if k.startswith("show_")}
    ns = _n_values(bf, pinned)
    if ns == [None]:
        if fm.fixed_n is None:
            return []
        ns = [fm.fixed_n]
    c = np.linspace(0.0, 1.0, 4097)
    worst_fid = (-1.0, None, None)
    worst_rel = (-1.0, None, None)
    worst_abs = (-1.0, None, None)
    for n in ns:
        v, seen = references.file_lobe(prog, bf, c, n if "n" in d else None, **extra)
        v = np.asarray(v, dtype=np.float64)
        ref = m.reference(seen, n)
        scale = max(1.0, float(np.nanmax(np.abs(ref))))   # the lobe's range at this n
        dev = np.abs(v - ref) / scale
        dev = np.where(np.isfinite(dev), dev, np.inf)
        i = int(np.argmax(dev))
        if dev[i] > worst_fid[0]:
            worst_fid = (float(dev[i]), n, float(seen[i]))
        exact = lobes.reference_exact(seen, n)
        q, _ = closed_forms.half_point(max(n, 1.0))
        epi = seen >= q
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            rel = np.where(epi, np.abs(v - exact) / exact, 0.0)
        i = int(np.nanargmax(rel))
        if rel[i] > worst_rel[0]:
            worst_rel = (float(rel[i]), n, float(seen[i]))
        ab = np.abs(v - exact)
        i = int(np.nanargmax(ab))
        if ab[i] > worst_abs[0]:
            worst_abs = (float(ab[i]), n, float(seen[i]))
    lp = references.lobe_params(bf, None, **extra)
    out = []
    dev, n, cc = worst_fid
    out.append(finding("fidelity", dev <= FIDELITY_TOL, dev, {**lp, "n": n}, method=m.name,
                       n_values=ns, at_c=cc, tolerance=FIDELITY_TOL,
                       message=(f"float32 lobe vs {m.name}'s float64 reference: max "
                                f"deviation {dev:.3g} (relative to max(1, max |reference|)) "
                                f"at n = {n:g}, N.H = {cc:.6f}")))
    if not m.exact:
        rel, n1, c1 = worst_rel
        ab, n2, c2 = worst_abs
        out.append(finding("accuracy", rel <= ACCURACY_REL and ab <= ACCURACY_ABS, rel,
                           {**lp, "n": n1}, level="warning", method=m.name, n_values=ns,
                           max_rel_error_epicenter=rel, at_n=n1, at_c=c1,
                           max_abs_error=ab, abs_at_n=n2, abs_at_c=c2,
                           thresholds={"relative": ACCURACY_REL, "absolute": ACCURACY_ABS},
                           message=(f"vs exact cos^n: max relative error in the epicenter "
                                    f"{100 * rel:.3g} % (n = {n1:g}), max absolute error "
                                    f"over the lobe {ab:.3g} (n = {n2:g}, N.H = {c2:.4f})")))
    return out


def split_checks(texts) -> set[str]:
    """{names} from --only/--skip values ("a,b" or repeated); ValueError for an unknown
    name."""
    names = {t.strip() for x in texts for t in x.split(",") if t.strip()}
    bad = sorted(names - set(CHECKS))
    if bad:
        raise ValueError(f"unknown check {bad[0]!r} (choose from {', '.join(CHECKS)})")
    return names


def selected_checks(only=(), skip=()) -> set[str]:
    """The checks to run: --only (or all) minus --skip; load always runs."""
    try:
        chosen, left_out = split_checks(only) or set(CHECKS), split_checks(skip)
    except ValueError as exc:
        raise BrdfxError(str(exc)) from None
    return (chosen - left_out) | {"load"}


def file_mode(bf, mode: str = "auto") -> tuple[str, str]:
    """("lobe" | "brdf", why)."""
    if mode not in MODES:
        raise BrdfxError(f"unknown mode {mode!r} (choose from {', '.join(MODES)})")
    if mode != "auto":
        return mode, f"--mode {mode}"
    fm = references.file_method(bf)
    if fm is not None:
        names = ", ".join(m.name for m in fm.methods)
        return "lobe", f"auto: the header names the lobe method {names}"
    return "brdf", "auto: no lobe method named in the header"


def run_checks(path, assignments=(), backend="numpy", seed=0, *, mode="auto",
               only=(), skip=(), strict=False) -> dict:
    """The report dict of `brdfx check --json`, the parameters pinned by assignments
    ((name, value text) pairs, brdf/params.py). A file that fails to load or compile is
    a failed 'load' finding; an unreadable path, a bad setting, only/skip/mode or a
    backend that is not available here raise BrdfxError (exit status 2)."""
    if not os.path.isfile(path):
        raise BrdfxError("no such file", path)
    wanted = selected_checks(only, skip)
    findings = []
    head = {"file": path, "backend": backend, "strict": bool(strict)}
    try:
        prog = open_program(path, backend)        # the file, read once, travels with it
    except BackendUnavailable:
        raise
    except BrdfxError as exc:                     # does not load or compile: a finding
        return {**_load_failed(path, backend, exc), "strict": bool(strict)}
    bf = prog.file
    pinned = P.settings_for([bf], assignments)[0] if assignments else {}
    try:
        prog.evaluate([0, 0, 1], [0, 0, 1], params=pinned or None)
    except BrdfxError as exc:                     # fails on first evaluation: a finding
        return {**_load_failed(path, backend, exc), "strict": bool(strict)}
    kind, why = file_mode(bf, mode)
    skipped = {c: "not selected (--only/--skip)" for c in CHECKS if c not in wanted}
    if kind == "lobe":
        skipped.update({c: r for c, r in LOBE_SKIPS.items() if c in wanted})
    findings.append(finding("load", True, None, pinned,
                            message=f"loads and compiles ({len(bf.parameters)} parameters)"))
    full = settings(bf, pinned, seed)
    if {"finite", "nonnegative", "reciprocity"} - set(skipped):
        findings += [f for f in check_values(prog, bf, full) if f["check"] not in skipped]
    if "energy" not in skipped:
        short = settings(bf, pinned, seed, randoms=0, flips=False)
        findings.append(check_energy(prog, bf, short))
    findings += [f for f in check_lobe(prog, bf, pinned) if f["check"] not in skipped]
    return {**head, "mode": kind, "mode_reason": why,
            "passed": verdict(findings, strict), "settings_tried": len(full),
            "findings": findings, "skipped": skipped}


def verdict(findings, strict: bool = False) -> bool:
    """The one verdict: every error-level check passed (with strict: every check)."""
    return all(f["passed"] for f in findings if strict or f["level"] == "error")


def _load_failed(path, backend, exc) -> dict:
    return {"file": path, "backend": backend, "passed": False,
            "findings": [finding("load", False, str(exc), None, message=str(exc))]}


def format_report(report) -> str:
    mode = f", {report['mode']} mode ({report['mode_reason']})" if "mode" in report else ""
    lines = [f"brdfx check {report['file']} ({report['backend']} backend{mode})"]
    for f in report["findings"]:
        tag = "PASS" if f["passed"] else ("FAIL" if f["level"] == "error" else "WARN")
        where = ""
        if not f["passed"] and f.get("params"):
            where = f"\n      params: {P.describe({k: tuple(v) if isinstance(v, list) else v for k, v in f['params'].items()})}"
            if "L" in f and "V" in f:
                where += f"\n      L = {f['L']}, V = {f['V']}"
            elif "L" in f:
                where += f"\n      L = {f['L']}"
        lines.append(f"  {tag} {f['check']}: {f.get('message', '')}{where}")
    for check, why in report.get("skipped", {}).items():
        if not why.startswith("not selected"):
            lines.append(f"  SKIP {check}: {why}")
    strict = " (--strict: warnings count)" if report.get("strict") else ""
    lines.append(("passed" if report["passed"] else "FAILED") + strict)
    return "\n".join(lines)
