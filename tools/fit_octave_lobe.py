"""Fit the coefficients of the `octave_power` lobe (issue 6) and write them as Python.

The method: with u = n (1 - c),

    cos^n  ~  max(P(u), 0) ^ (2^sq),    sq = 0 (n < 2), 1 (n < 4), 2 (n < 8), 3 (n >= 8)

so for n >= 8, P approximates cos^(n/8), which is close to exp(-u/8) and smooth
enough for a cubic in u; below n = 2 the lobe covers the whole hemisphere and c^n is
nearly singular at c = 0 (c^1.5), so there P is a quintic. Each coefficient of P is
itself a polynomial in a region variable x in [0, 1] (x = (n - lo)/(hi - lo), or
x = 8/n for n >= 8, where x = 0 is n = infinity), so any fractional n from a slider
gets its own coefficients with no table: the shader computes them from n.

All coefficients of one region come from one weighted minimax fit (Lawson's
iteratively reweighted least squares; NumPy only, deterministic) over samples of
(n, u) covering the whole hemisphere, with tolerances that map issue 6's targets
through the final power: relative 2e-4 / MARGIN in the epicenter (cos^n >= 0.5),
absolute (0.5/255) / MARGIN over the lobe. The script then validates the result on a
denser grid (different n and c) and prints the worst errors to stderr.

    python tools/fit_octave_lobe.py > brdfexplorer_export/octave_table.py
"""
import sys

import numpy as np

sys.path.insert(0, __file__.rsplit("/tools/", 1)[0])
from brdfexplorer_export.lobemath import OCTAVE_REGIONS, octave_power  # noqa: E402

REL, ABS = 2e-4, 0.5 / 255
MARGIN = 3.0


def n_of(region, x):
    lo, hi = region[0], region[1]
    if np.isinf(hi):
        return lo / x if x > 0 else np.inf
    return lo + x * (hi - lo)


def samples(n, count=1500):
    """u over the lobe (cos^n < 1e-13 beyond u = 30, where the clamp takes over)."""
    u = np.linspace(0.0, min(n, 30.0), count)
    f = np.exp(-u) if np.isinf(n) else np.maximum(1.0 - u / n, 0.0) ** n
    return u, f


def fit_region(region, iterations=60):
    lo, hi, sq, degree_u, degree_x = region
    m = 2 ** sq
    rows, rhs, tols = [], [], []
    for x in np.linspace(0.0, 1.0, 41):
        u, f = samples(n_of(region, x))
        h = f ** (1.0 / m)
        tol = ABS / MARGIN / (m * np.maximum(h, 1e-30) ** (m - 1))
        tol = np.where(f >= 0.5, np.minimum(REL / MARGIN * h / m, tol), tol)
        tol = np.minimum(tol, (ABS / MARGIN) ** (1.0 / m))  # P^m itself stays invisible
        rows.append(np.stack([u ** i * x ** k for i in range(1, degree_u + 1)
                              for k in range(degree_x + 1)], axis=1))
        rhs.append(h - 1.0)
        tols.append(tol)
    A, b, tol = np.vstack(rows), np.concatenate(rhs), np.concatenate(tols)
    w = np.ones_like(b)
    for _ in range(iterations):
        sw = np.sqrt(w) / tol
        a, *_ = np.linalg.lstsq(A * sw[:, None], b * sw, rcond=None)
        r = np.abs(A @ a - b) / tol
        w = w * (r + 1e-12)
        w /= w.sum()
    return a.reshape(degree_u, degree_x + 1)


def validate(table):
    """Worst epicenter relative error, lobe absolute error and rise, on a denser grid."""
    import brdfexplorer_export.octave_table as ot
    ot.OCTAVE_COEFFICIENTS = table
    worst = {}
    ns = np.concatenate([np.linspace(1, 8, 701), 8 / np.linspace(1, 1e-4, 400)[:-1], [1e6]])
    for n in ns:
        q = 0.5 ** (1 / n)
        c = np.unique(np.concatenate([np.linspace(0, 1, 4001), np.linspace(q, 1, 2001),
                                      1 - np.linspace(0, min(1, 30 / n), 4001)]))
        f, g = c ** n, octave_power(c, n)
        ep = f >= 0.5
        key = next(i for i, r in enumerate(OCTAVE_REGIONS) if r[0] <= n < r[1])
        w = worst.setdefault(key, [0.0, 0.0, 0.0])
        w[0] = max(w[0], np.max(np.abs(g - f)[ep] / f[ep]))
        w[1] = max(w[1], np.max(np.abs(g - f)))
        w[2] = max(w[2], -np.min(np.diff(g)))  # c ascending: g must not decrease
    return worst


def main():
    table = tuple(tuple(tuple(float(v) for v in row) for row in fit_region(r))
                  for r in OCTAVE_REGIONS)
    for key, (rel, ab, rise) in validate(table).items():
        lo, hi = OCTAVE_REGIONS[key][:2]
        print(f"n in [{lo:g}, {hi:g}): max rel. error (epicenter) {rel:.3e}, "
              f"max abs. error (lobe) {ab:.3e}, max rise {rise:.1e}", file=sys.stderr)
    print('"""Coefficients of the octave_power lobe, written by tools/fit_octave_lobe.py."""')
    print("# per region of lobemath.OCTAVE_REGIONS: rows p1, p2, ... of P(u) = 1 + p1 u + ...,")
    print("# each row the coefficients of a polynomial in the region variable x (x^0 first)")
    print("OCTAVE_COEFFICIENTS = (")
    for region in table:
        print("    (")
        for row in region:
            print("        (" + ", ".join(repr(v) for v in row) + "),")
        print("    ),")
    print(")")


if __name__ == "__main__":
    main()
