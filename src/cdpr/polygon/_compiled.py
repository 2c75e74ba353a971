"""The parametric walk of :mod:`cdpr.polygon.walk` compiled with numba, one point after another:
each point starts from the first basis of its walked predecessor (or from a box around the origin)
and reaches an optimal basis in the first direction by the dual simplex; then it walks the full
turn, with the same pivots, tolerances and certificate as the batched walk, and its vertex
sequence is cleaned to a strictly convex hull (consecutive repeats and near-collinear vertices
dropped, as :func:`cdpr.polygon.walk._ordered_hulls` and :func:`cdpr.polygon.hull._strictly_convex`
do). A point whose walk fails anything goes back to the batched walk and the support LPs.

Only imported when numba is installed (the optional extra ``cdpr[fast]``); compiled on first use
and cached on disk.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# the box of the dual simplex's first basis: |xi_d| <= _BOX (the scaled variables are of order one)
_BOX = 1e6


@njit(cache=True)
def _invert(GA, M):
    """``M = GA^{-1}`` for the small matrix ``GA`` (D, D) by Gauss-Jordan with partial pivoting, in
    place of ``M``; False where singular to 1e-13 of the matrix's size (as :func:`walk._inv`)."""
    D = GA.shape[0]
    W = np.zeros((D, 2 * D))
    size = 0.0
    for r in range(D):
        for c in range(D):
            W[r, c] = GA[r, c]
            a = abs(GA[r, c])
            if a > size:
                size = a
        W[r, D + r] = 1.0
    if not size > 0.0:
        return False
    for c in range(D):
        p = c
        best = abs(W[c, c])
        for r in range(c + 1, D):
            if abs(W[r, c]) > best:
                best = abs(W[r, c])
                p = r
        if p != c:
            for k in range(2 * D):
                t = W[c, k]
                W[c, k] = W[p, k]
                W[p, k] = t
        piv = W[c, c]
        if not abs(piv) > 1e-13 * size:
            return False
        for k in range(2 * D):
            W[c, k] /= piv
        for r in range(D):
            if r != c:
                f = W[r, c]
                if f != 0.0:
                    for k in range(2 * D):
                        W[r, k] -= f * W[c, k]
    for r in range(D):
        for c in range(D):
            M[r, c] = W[r, D + c]
    return True


@njit(cache=True)
def _row(G, r, R, D, out):
    """Row ``r`` of ``G`` (R, D), or of the box beyond it (``R + 2d``: ``+e_d``, ``R + 2d + 1``: ``-e_d``)."""
    if r < R:
        for d in range(D):
            out[d] = G[r, d]
    else:
        for d in range(D):
            out[d] = 0.0
        q = r - R
        out[q // 2] = 1.0 if q % 2 == 0 else -1.0


@njit(cache=True)
def _rhs(hp, r, R):
    return hp[r] if r < R else _BOX


@njit(cache=True)
def _basis_inverse(G, A, R, D, M):
    GA = np.zeros((D, D))
    g = np.zeros(D)
    for j in range(D):
        _row(G, A[j], R, D, g)
        for d in range(D):
            GA[j, d] = g[d]
    return _invert(GA, M)


@njit(cache=True)
def _dual_feasible(M, c0, c1, tol):
    D = M.shape[0]
    for j in range(D):
        if abs(M[0, j]) + abs(M[1, j]) > 1e-13 and M[0, j] * c0 + M[1, j] * c1 < -tol:
            return False
    return True


@njit(cache=True)
def _vertex(M, hp, A, R, xi):
    D = M.shape[0]
    for d in range(D):
        s = 0.0
        for j in range(D):
            s += M[d, j] * _rhs(hp, A[j], R)
        xi[d] = s


@njit(cache=True)
def _pivot(M, g, j):
    """The basis inverse after row ``j`` of the basis becomes the row ``g``: product form."""
    D = M.shape[0]
    gm = np.zeros(D)
    for k in range(D):
        s = 0.0
        for d in range(D):
            s += g[d] * M[d, k]
        gm[k] = s
    gj = gm[j]
    if not abs(gj) > 0.0:
        return False
    col = M[:, j].copy()
    for k in range(D):
        f = (gm[k] - (1.0 if k == j else 0.0)) / gj
        if f != 0.0:
            for d in range(D):
                M[d, k] -= col[d] * f
    return True


@njit(cache=True)
def _dual_simplex(G, hp, A, M, c0, c1, dual_tol, max_iter):
    """From a basis ``A`` (D,) dual feasible in the direction ``(c0, c1, 0...)``, with inverse ``M``,
    pivots of the dual simplex until it is primal feasible in the loosened rows ``hp``; A and M in
    place. Returns 0 optimal, 1 primal infeasible (an empty set), 2 a box row left in the basis
    (no bound found in that direction), 3 no convergence or a singular pivot."""
    R, D = G.shape
    xi = np.zeros(D)
    g = np.zeros(D)
    for _ in range(max_iter):
        _vertex(M, hp, A, R, xi)
        worst = 0.0
        r = -1
        for q in range(R):
            s = 0.0
            for d in range(D):
                s += G[q, d] * xi[d]
            v = s - hp[q]
            if v > worst:
                worst = v
                r = q
        if r < 0 or worst <= 1e-13 * (1.0 + abs(hp[r])):
            for j in range(D):
                if A[j] >= R:
                    return 2
            return 0
        # the entering row r: G_r = alpha G_A with alpha = G_r M; keep mu - t alpha >= 0
        for d in range(D):
            g[d] = G[r, d]
        best = np.inf
        jl = -1
        for j in range(D):
            a = 0.0
            for d in range(D):
                a += g[d] * M[d, j]
            if a > 1e-12:
                mu = M[0, j] * c0 + M[1, j] * c1
                if mu < 0.0:
                    mu = 0.0
                t = mu / a
                if t < best:
                    best = t
                    jl = j
        if jl < 0:
            return 1
        if not _pivot(M, g, jl):
            return 3
        A[jl] = r
    return 3


@njit(cache=True)
def _walk_one(G, h, hp, A, M, theta0, max_steps, primal, dual, bases, angles, verts):
    """The walk of one point from the basis ``A`` (inverse ``M``) optimal at ``theta0``: the bases
    visited, the angles where each was entered and their vertices in the rows as they are.
    Returns (count, good)."""
    R, D = G.shape
    two_pi = 2.0 * math.pi
    xi = np.zeros(D)
    _vertex(M, hp, A, R, xi)
    slack = np.zeros(R)
    for q in range(R):
        s = 0.0
        for d in range(D):
            s += G[q, d] * xi[d]
        slack[q] = hp[q] - s
    theta = theta0
    turned = 0.0
    count = 0
    shift = np.zeros(D)
    xt = np.zeros(D)
    dxi = np.zeros(D)
    Gd = np.zeros(R)
    g = np.zeros(D)
    for step in range(max_steps + 1):
        c0, c1 = math.cos(theta), math.sin(theta)
        # the next break of the multipliers (walk._next_break)
        feas = True
        jmin = -1
        pmin = np.inf
        for j in range(D):
            m0, m1 = M[0, j], M[1, j]
            if not abs(m0) + abs(m1) > 1e-13:
                continue
            mu = m0 * c0 + m1 * c1
            if not mu >= -dual:
                feas = False
            ex, ey = -m1 * c0 + m0 * c1, m1 * c1 + m0 * c0
            r = abs(ex) + abs(ey)
            x = ex / r if r > 0 else ex
            ps = 1.0 - x if ey >= -1e-13 * r else 3.0 + x
            if ps < pmin:
                pmin = ps
                jmin = j
        left = np.inf
        if jmin >= 0:
            m0, m1 = M[0, jmin], M[1, jmin]
            ex, ey = -m1 * c0 + m0 * c1, m1 * c1 + m0 * c0
            left = math.atan2(ey, ex)
            if left < 0:
                left = 0.0 if pmin < 1.0 else left + two_pi
            if not np.isfinite(pmin):
                left = np.inf
        # the vertex in the rows as they are, and its violation
        nrm = 0.0
        for d in range(D):
            s = 0.0
            for k in range(D):
                s += M[d, k] * (hp[A[k]] - h[A[k]])
            shift[d] = s
            nrm += s * s
            xt[d] = xi[d] - s
        worst = -np.inf
        for q in range(R):
            v = (hp[q] - h[q]) - slack[q]
            if v > worst:
                worst = v
        bound = math.sqrt(nrm) + worst
        if not bound <= primal:
            worst = -np.inf
            for q in range(R):
                s = 0.0
                for d in range(D):
                    s += G[q, d] * xt[d]
                v = s - h[q]
                if v > worst:
                    worst = v
            bound = worst
        bad = (not feas) or (not bound <= primal)
        for d in range(D):
            bases[count, d] = A[d]
            verts[count, d] = xt[d]
        angles[count] = theta
        count += 1
        if bad:
            return count, False
        if turned + left >= two_pi:
            return count, True
        if step == max_steps:
            return count, False
        # along the edge off the leaving row; the ratio test in the loosened rows
        tot = 0.0
        for d in range(D):
            dxi[d] = -M[d, jmin]
            tot += abs(dxi[d])
        for q in range(R):
            s = 0.0
            for d in range(D):
                s += G[q, d] * dxi[d]
            Gd[q] = s
        for k in range(D):
            Gd[A[k]] = 0.0
        Gd[A[jmin]] = -1.0
        iq = -1
        tmin = np.inf
        for q in range(R):
            if Gd[q] > 1e-12 * tot:
                t = (slack[q] if slack[q] > 0.0 else 0.0) / Gd[q]
                if t < tmin:
                    tmin = t
                    iq = q
        if iq < 0 or not np.isfinite(tmin):
            return count, False  # an edge without end: the LPs say how the set is unbounded
        for d in range(D):
            g[d] = G[iq, d]
        if not _pivot(M, g, jmin):
            return count, False
        for d in range(D):
            xi[d] += tmin * dxi[d]
        for q in range(R):
            slack[q] -= tmin * Gd[q]
        slack[iq] = 0.0
        A[jmin] = iq
        theta += left
        turned += left
    return count, False


@njit(cache=True)
def _clean_hull(P, cnt, tol, keep):
    """Consecutive repeats (within ``tol``) dropped from the vertex sequence ``P`` (S, 2) of one walk,
    then near-collinear vertices (``hull._strictly_convex``, round by round); the indices of the
    vertices kept into ``keep``; returns their number."""
    n = 0
    for s in range(cnt):
        p = s - 1 if s > 0 else cnt - 1
        if max(abs(P[s, 0] - P[p, 0]), abs(P[s, 1] - P[p, 1])) > tol:
            keep[n] = s
            n += 1
    if n == 0 and cnt > 0:
        keep[0] = 0
        n = 1
    gone = np.zeros(keep.size, dtype=np.bool_)
    sel = np.zeros(keep.size, dtype=np.bool_)
    while n >= 3:
        for j in range(n):
            a, b, c = keep[(j - 1) % n], keep[j], keep[(j + 1) % n]
            ex, ey = P[c, 0] - P[a, 0], P[c, 1] - P[a, 1]
            L = math.hypot(ex, ey)
            dist = ((P[b, 0] - P[a, 0]) * ey - (P[b, 1] - P[a, 1]) * ex) / L if L > 0 else 0.0
            gone[j] = dist <= tol
        first = -1
        every = True
        for j in range(n):
            if gone[j] and first < 0:
                first = j
            if not gone[j]:
                every = False
        if first < 0:
            first = 0
        tot = 0
        for j in range(n):
            prev = gone[(j - 1) % n]
            sel[j] = gone[j] and ((not prev) or (every and j == first))
            if sel[j]:
                tot += 1
        drop = False
        for j in range(n):
            if sel[j] and not (n - tot >= 2 or j == first):
                sel[j] = False
            if sel[j]:
                drop = True
        if not drop:
            break
        m = 0
        for j in range(n):
            if not sel[j]:
                keep[m] = keep[j]
                m += 1
        n = m
    return n


@njit(cache=True)
def walk_points(G, h, hp, ok, theta0, max_steps, primal, dual, rtol):
    """The polygons of the points ``ok`` (N,) of the reduced rows ``G xi <= h`` (N, R, D), one point
    after another.

    Returns ``good`` (N,), the hull vertices' ``xi`` (N, S, D) (scaled ``(u~, x~)`` first, NaN
    beyond ``count``), ``count`` (N,) and the tolerance of each hull (N,)."""
    N, R, D = G.shape
    S = max_steps + 1
    good = np.zeros(N, dtype=np.bool_)
    out = np.full((N, S, D), np.nan)
    count = np.zeros(N, dtype=np.int64)
    tols = np.zeros(N)
    bases = np.zeros((S, D), dtype=np.int64)
    angles = np.zeros(S)
    verts = np.zeros((S, D))
    keep = np.zeros(S, dtype=np.int64)
    M = np.zeros((D, D))
    A = np.zeros(D, dtype=np.int64)
    first = np.zeros(D, dtype=np.int64)
    have_first = False
    c0, c1 = math.cos(theta0), math.sin(theta0)
    for n in range(N):
        if not ok[n]:
            continue
        Gn, hn, hpn = G[n], h[n], hp[n]
        started = False
        if have_first:
            for d in range(D):
                A[d] = first[d]
            if _basis_inverse(Gn, A, R, D, M) and _dual_feasible(M, c0, c1, dual):
                started = _dual_simplex(Gn, hpn, A, M, c0, c1, dual, 4 * R + 8) == 0
        if not started:
            # the box: every multiplier +-c_d >= 0
            for d in range(D):
                A[d] = R + 2 * d + (0 if (c0 if d == 0 else (c1 if d == 1 else 0.0)) >= 0 else 1)
            _basis_inverse(Gn, A, R, D, M)
            if _dual_simplex(Gn, hpn, A, M, c0, c1, dual, 8 * R + 16) != 0:
                continue
        for d in range(D):
            first[d] = A[d]
        have_first = True
        cnt, g = _walk_one(Gn, hn, hpn, A, M, theta0, max_steps, primal, dual, bases, angles, verts)
        if not g:
            continue
        size = 0.0
        for s in range(cnt):
            size = max(size, abs(verts[s, 0]), abs(verts[s, 1]))
        tol = rtol * max(size, 1e-9)
        m = _clean_hull(verts, cnt, tol, keep)
        for j in range(m):
            for d in range(D):
                out[n, j, d] = verts[keep[j], d]
        count[n] = m
        tols[n] = tol
        good[n] = True
    return good, out, count, tols
