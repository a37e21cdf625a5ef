"""Minimax (Chebyshev) fits in float64 with numpy alone.

Two layers:

- `linear_minimax(A, b)`: the discrete linear Chebyshev problem, x minimising
  max_i |A x - b|_i. With few unknowns (m <= 5 here) and many points, the exchange
  method is exact and cheap: the simplex method on the problem's dual, whose basis is a
  reference of m + 1 points with signs; each step solves (m + 1)-square systems and
  swaps in the point of largest residual, the levelled reference error rises
  monotonically, and it stops at the true optimum (no point beyond the levelled error).
  A singular reference (a rank-deficient A; a non-Haar system may lead to one) or a
  step count past the cap (cycling on a degenerate reference) falls back to Lawson's
  algorithm (iteratively reweighted least squares, w_i <- w_i |r_i|, which converges
  to the minimax for any A, slowly); the better of the two is returned.
- `nonlinear_minimax(model, x0, target)`: max |model(x) - target| minimised by
  Gauss-Newton steps, each the linear minimax of the model's Jacobian against the
  residual (the exchange started from the last step's reference), with step halving
  so the true maximum error never grows.

Accuracy needs are modest (fits must beat 0.5/255 with margin, and every coefficient
is checked afterwards in float32 as compiled), so no LP solver (scipy) is needed.
"""
from __future__ import annotations

import numpy as np


def linear_minimax(A: np.ndarray, b: np.ndarray, *,
                   iters: int = 300) -> tuple[np.ndarray, float]:
    """(x, max |A x - b|) for the discrete Chebyshev problem: the exchange method,
    Lawson's algorithm (at most `iters` steps) where the exchange fails."""
    return _linear_minimax(A, b, iters, None)[:2]


def _linear_minimax(A, b, iters, reference):
    """(x, error, the exchange's final reference or None); `reference` (point indices)
    starts the exchange, as the previous Gauss-Newton step's optimum nearly does."""
    A = np.asarray(A, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    # column scaling: the monomial columns of a fit can differ by many orders
    scale = np.sqrt((A * A).sum(axis=0))
    scale[scale == 0] = 1.0
    As = A / scale
    with np.errstate(all="ignore"):   # a diverging iterate is simply not the best
        x, e, reference = exchange(As, b, reference)
        if reference is None:
            x, e = _lawson(As, b, iters, x, e)
    return x / scale, e, reference


def exchange(A, b, reference=None, *, steps: int | None = None):
    """(x, max |A x - b|, the optimal reference or None where it failed) by the simplex
    method on the dual of min t subject to -t <= b - A x <= t.

    A basis is m + 1 points i_k with signs s_k and weights lam_k >= 0 such that
    sum lam_k s_k A_ik = 0, sum lam_k = 1; its levelled error h = sum lam_k s_k b_ik is a
    lower bound of the optimum, attained by the x with s_k (b_ik - A_ik x) = h. Each
    step brings in the point j of largest |b_j - A_j x| (sign s_j) and drops the basis
    point the ratio test names, so the weights stay >= 0 and h never falls; when no
    residual exceeds h, x is optimal (weak duality). It fails where no first basis is
    regular (A of rank < m) or a basis turns singular, or after `steps` (cycling)."""
    N, m = A.shape
    x = np.zeros(m)
    e = float(np.abs(b).max())
    basis = _basis(A, b, reference) if reference is not None else None
    if basis is None:
        first = _first_reference(A)
        basis = None if first is None else _basis(A, b, first)
    if basis is None:
        return x, e, None
    idx, M, c = basis
    unit = np.zeros(m + 1)
    unit[m] = 1.0
    bscale = float(np.abs(b).max())
    for _ in range(steps or 40 * (m + 1) + 100):
        try:
            y = np.linalg.solve(M.T, c)
        except np.linalg.LinAlgError:
            return x, e, None
        x, h = y[:m], y[m]
        r = b - A @ x
        j = int(np.argmax(np.abs(r)))
        e = float(abs(r[j]))
        if not np.isfinite(e):
            return x, np.inf, None
        if e <= h * (1.0 + 1e-10) + 1e-15 * bscale:
            return x, e, idx
        s = 1.0 if r[j] > 0.0 else -1.0
        col = np.append(s * A[j], 1.0)
        try:
            lam, d = np.linalg.solve(M, np.stack([unit, col], axis=1)).T
        except np.linalg.LinAlgError:
            return x, e, None
        ok = d > 1e-13 * np.abs(d).max()    # some d > 0: sum d = 1 (the last row)
        if not ok.any():
            return x, e, None
        k = int(np.flatnonzero(ok)[np.argmin(np.maximum(lam[ok], 0.0) / d[ok])])
        idx[k], M[:, k], c[k] = j, col, s * b[j]
    return x, e, None


def _basis(A, b, idx):
    """(idx, M, c) of the dual-feasible basis on the m + 1 rows idx: the weights and
    signs from the null vector of A_R^T (signs flipped so that h >= 0); None where that
    null vector is not unique or has a zero (a singular or degenerate reference)."""
    idx = list(idx)
    m = A.shape[1]
    if len(set(idx)) != m + 1:
        return None
    _, sv, vt = np.linalg.svd(A[idx].T)
    nu = vt[-1]
    if sv[-1] <= 1e-12 * sv[0] or np.abs(nu).min() <= 1e-12 * np.abs(nu).max():
        return None
    sign = np.where(nu > 0.0, 1.0, -1.0)
    if nu @ b[idx] < 0.0:            # h = nu.b / sum |nu|
        sign = -sign
    return idx, np.vstack([(sign[:, None] * A[idx]).T, np.ones(m + 1)]), sign * b[idx]


def _first_reference(A):
    """m + 1 rows whose null vector (of A_R^T) has no zero: m rows picked greedily
    (pivoted Gram-Schmidt: each the row least explained by those before), then the row
    whose coordinates in those m are all farthest from zero; None where A has rank < m."""
    m = A.shape[1]
    R = A.copy()
    idx = []
    floor = 1e-24 * max(float(np.einsum("ij,ij->i", A, A).max()), 1e-300)
    for _ in range(m):
        norms = np.einsum("ij,ij->i", R, R)
        i = int(np.argmax(norms))
        if norms[i] <= floor:
            return None
        idx.append(i)
        q = R[i] / np.sqrt(norms[i])
        R -= np.outer(R @ q, q)
    coords = np.linalg.solve(A[idx].T, A.T).T     # row i = sum coords[i, k] A[idx[k]]
    score = np.abs(coords).min(axis=1)
    score[idx] = 0.0
    last = int(np.argmax(score))
    return None if score[last] <= 1e-12 else idx + [last]


def _lawson(As, b, iters, best_x, best_e):
    w = np.full(As.shape[0], 1.0 / As.shape[0])
    for _ in range(iters):
        x = _weighted_least_squares(As, b, w)
        r = np.abs(As @ x - b)
        e = float(r.max())
        if e < best_e:
            best_x, best_e = x, e
        w = w * r
        total = w.sum()
        if not np.isfinite(total) or total <= 0.0:
            break
        w /= total
        # equioscillation reached: the error is levelled to a few parts in 1e4
        if e - float((w * r).sum() / max(w.sum(), 1e-300)) <= 1e-4 * e:
            break
    return best_x, best_e


def _weighted_least_squares(A, b, w):
    """argmin sum w (A x - b)^2: normal equations (columns are unit-scaled and few),
    least squares where they are singular."""
    Aw = A.T * w
    try:
        return np.linalg.solve(Aw @ A, Aw @ b)
    except np.linalg.LinAlgError:
        sw = np.sqrt(w)
        return np.linalg.lstsq(A * sw[:, None], b * sw, rcond=None)[0]


def nonlinear_minimax(model, x0, target: np.ndarray, *, iters: int = 30,
                      inner: int = 200, stop: float = 1e-6) -> tuple[np.ndarray, float]:
    """Minimise max |f - target| where (f, J) = model(x) (J = df/dx, one row per point).

    Gauss-Newton: each step solves the linear minimax of J d against target - f and
    takes the largest of d, d/2, d/4, ... that lowers the true maximum error. It stops
    where no step helps, after `iters` steps, or where both the gain made and the gain
    the linear model promised are below `stop` of the error: either alone misleads (a
    small gain while much is promised is a bend being rounded; clamped points promise
    nothing, yet a step moves them)."""
    x = np.asarray(x0, dtype=np.float64).copy()
    f, J = model(x)
    err = float(np.abs(f - target).max())
    reference = None
    for _ in range(iters):
        d, promised, reference = _linear_minimax(J, target - f, inner, reference)
        step = 1.0
        while step > 1e-4:
            x2 = x + step * d
            f2, J2 = model(x2)
            e2 = float(np.abs(f2 - target).max())
            if e2 < err:
                break
            step *= 0.5
        else:
            break
        gained = err - e2
        x, f, J, err = x2, f2, J2, e2
        if max(gained, err + gained - promised) <= stop * err:
            break
    return x, err
