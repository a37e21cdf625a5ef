"""Fit the coefficient table of the `octave_power` lobe (issue 6) and print it.

The method: with u = n (1 - c),

    cos^n  ~  max(P(u), 0) ^ m,    m = 2^j, j = min(floor(log2 n), 3)

P(u) = 1 + p1 u + ... is a quintic for n < 2 (m = 1) and a cubic above (m = 2, 4, 8),
so for n >= 8 P approximates cos^(n/8): close to exp(-u/8), very smooth, which a cubic
meets to ~1e-6. Below n = 2 the lobe spans the whole hemisphere and c^n is nearly
singular at c = 0 (c^1.5), so the lowest octave needs a quintic.

Each node's P is the weighted minimax fit (Lawson's iteratively reweighted least
squares, NumPy only, deterministic) of cos^(n/m) as a function of u over the whole
hemisphere c in [0, 1], with tolerances that map the targets of issue 6 through the
power m: relative 2e-4 / 4 in the epicenter (cos^n >= 0.5), absolute (0.5/255) / 4
over the lobe. Nodes: n = 1 .. 2 in steps of 1/64, 2 .. 8 in steps of 1/16 (nodes 2 and 4 twice,
once for each m), then y = 8/n from 1 down to 0 in steps of 1/32 (n = 8 .. infinity).

    python tools/fit_octave_lobe.py > brdfexplorer_export/octave_table.py
"""
import numpy as np

REL, ABS = 2e-4, 0.5 / 255
MARGIN = 4.0


def _samples(n: float):
    """u over the lobe (c = 1 - u/n), and cos^n there."""
    # cos^n < 1e-13 beyond u = 30; there the shader's clamp u <= u0 (first zero or
    # turning point of P) keeps the lobe non-increasing and invisible
    u = np.linspace(0.0, min(n, 30.0), 6000)
    if np.isinf(n):  # the limit n -> infinity: cos^n(1 - u/n) -> exp(-u)
        return u, np.exp(-u)
    return u, np.maximum(1.0 - u / n, 0.0) ** n


def fit_node(n: float, m: int, degree: int, iterations: int = 80):
    """(p1..p5, u0): the fitted P and where it first reaches 0 (the shader clamps u)."""
    u, f = _samples(n)
    h = f ** (1.0 / m)
    tol = ABS / MARGIN / (m * np.maximum(h, 1e-30) ** (m - 1))
    tol = np.where(f >= 0.5, np.minimum(REL / MARGIN * h / m, tol), tol)
    tol = np.minimum(tol, (ABS / MARGIN) ** (1.0 / m))  # P^m itself must stay invisible
    A = np.stack([u ** i for i in range(1, degree + 1)], axis=1)
    w = np.ones_like(u)
    for _ in range(iterations):
        sw = np.sqrt(w) / tol
        p, *_ = np.linalg.lstsq(A * sw[:, None], (h - 1) * sw, rcond=None)
        r = np.abs(1 + A @ p - h) / tol
        w = w * (r + 1e-12)
        w /= w.sum()
    return list(p) + [0.0] * (5 - degree)


def first_root(p, n: float) -> float:
    """The first u > 0 where P(u) = 1 + p1 u + ... stops decreasing or reaches 0,
    capped at n (c = 0). The shader evaluates P(min(u, octave_clamp(n))), so that a
    polynomial turning up again far out in the tail cannot bring light back; main()
    checks that the clamp comes before u0 at every node."""
    cap = n if np.isfinite(n) else 1e6
    P = np.polynomial.Polynomial([1.0, *p])
    candidates = [cap]
    for poly in (P, P.deriv()):
        for r in poly.roots():
            if abs(r.imag) < 1e-12 and 0 < r.real < cap:
                candidates.append(r.real)
    return float(min(candidates))


def nodes():
    """[(n, m, degree)] in table order."""
    out = []
    for j, m in ((0, 1), (1, 2), (2, 4)):
        lo = 2.0 ** j
        steps = 64 if m == 1 else 16  # c^n near n = 1 changes fast: finer steps
        for i in range(int(steps * lo) + 1):
            out.append((lo + i / steps, m, 5 if m == 1 else 3))
    for i in range(33):
        y = 1.0 - i / 32.0
        out.append((8.0 / y if y > 0 else np.inf, 8, 3))
    return out


def main():
    from brdfexplorer_export.lobemath import octave_clamp
    rows = []
    for n, m, degree in nodes():
        p = fit_node(n, m, degree)
        u0, cap = first_root(p, n), float(octave_clamp(min(n, 1e30)))
        beyond = np.linspace(u0, max(cap, u0), 1001)
        P = 1 + sum(c * beyond ** (i + 1) for i, c in enumerate(p))
        # past u0 up to the clamp, P may only be <= 0 (the lobe is then exactly 0)
        assert cap <= u0 * (1 + 1e-12) or P.max() <= 1e-6, (n, u0, cap)
        rows.append(p)
    print('"""Coefficient table of the octave_power lobe, written by tools/fit_octave_lobe.py."""')
    print("# rows: p1..p5 of P(u) at the nodes of tools/fit_octave_lobe.py")
    print("OCTAVE_TABLE = (")
    for r in rows:
        print("    (" + ", ".join(repr(float(x)) for x in r) + "),")
    print(")")


if __name__ == "__main__":
    main()
