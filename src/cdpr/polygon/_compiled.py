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


@njit(cache=True, error_model="numpy")
def _invert(GA, M, W, D):
    """``M = GA^{-1}`` for the small matrix ``GA`` (D, D) by Gauss-Jordan with partial pivoting, in
    place of ``M`` (``W`` (D, 2D) a work array); False where singular to 1e-13 of the matrix's size
    (as :func:`walk._inv`)."""
    size = 0.0
    for r in range(D):
        for c in range(2 * D):
            W[r, c] = 0.0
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


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
def _rhs(hp, r, R):
    return hp[r] if r < R else _BOX


@njit(cache=True, error_model="numpy")
def _basis_inverse(G, A, R, D, M, GA, W, g):
    for j in range(D):
        _row(G, A[j], R, D, g)
        for d in range(D):
            GA[j, d] = g[d]
    return _invert(GA, M, W, D)


@njit(cache=True, error_model="numpy")
def _dual_feasible(M, c0, c1, tol, D):
    for j in range(D):
        if abs(M[0, j]) + abs(M[1, j]) > 1e-13 and M[0, j] * c0 + M[1, j] * c1 < -tol:
            return False
    return True


@njit(cache=True, error_model="numpy")
def _vertex(M, hp, A, R, D, xi):
    for d in range(D):
        s = 0.0
        for j in range(D):
            s += M[d, j] * _rhs(hp, A[j], R)
        xi[d] = s


@njit(cache=True, error_model="numpy")
def _pivot(M, g, j, gm, col, D):
    """The basis inverse after row ``j`` of the basis becomes the row ``g``: product form (``gm``,
    ``col`` (D,) work arrays)."""
    for k in range(D):
        s = 0.0
        for d in range(D):
            s += g[d] * M[d, k]
        gm[k] = s
    gj = gm[j]
    if not abs(gj) > 0.0:
        return False
    for d in range(D):
        col[d] = M[d, j]
    for k in range(D):
        f = (gm[k] - (1.0 if k == j else 0.0)) / gj
        if f != 0.0:
            for d in range(D):
                M[d, k] -= col[d] * f
    return True


@njit(cache=True, error_model="numpy")
def _max_violation(G, x, b, D):
    """``max_q (G_q . x - b_q)`` over the rows of ``G`` (R, D) and the row where it is (R >= 1)."""
    R = G.shape[0]
    worst, r = -np.inf, 0
    for q in range(R):
        s = 0.0
        for d in range(D):
            s += G[q, d] * x[d]
        if s - b[q] > worst:
            worst, r = s - b[q], q
    return worst, r


@njit(cache=True, error_model="numpy")
def _dual_simplex(G, hp, A, M, c0, c1, dual_tol, max_iter, xi, g, gm, col, D):
    """From a basis ``A`` (D,) dual feasible in the direction ``(c0, c1, 0...)``, with inverse ``M``,
    pivots of the dual simplex until it is primal feasible in the loosened rows ``hp``; A and M in
    place (``xi``, ``g``, ``gm``, ``col`` (D,) work arrays). Returns 0 optimal, 1 primal infeasible
    (an empty set, not certified), 2 a box row left in the basis (no bound found in that direction),
    3 no convergence or a singular pivot, 4 an empty set certified (:func:`_certified_empty`)."""
    R = G.shape[0]
    for _ in range(max_iter):
        _vertex(M, hp, A, R, D, xi)
        worst, r = _max_violation(G, xi, hp, D)
        if worst <= 1e-13 * (1.0 + abs(hp[r])):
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
            return 4 if _certified_empty(A, M, g, hp, R, D, worst) else 1
        if not _pivot(M, g, jl, gm, col, D):
            return 3
        A[jl] = r
    return 3


#: an empty set is certified only where its violated row is violated by more than this (rows of
#: unit norm in the scaled variables), times (1 + sum |alpha|): beyond the tolerances of the LP
#: solvers (1e-7), so that an LP would call the set infeasible too
EMPTY_MARGIN = 1e-6


@njit(cache=True, error_model="numpy")
def _certified_empty(A, M, g, hp, R, D, worst):
    """Whether the violated row ``g`` (violated by ``worst`` at the basis's vertex) proves the set
    empty (Farkas): ``g = sum_j alpha_j G_Aj`` with ``alpha_j <= 0``, so every point within the
    basis rows has ``g . xi >= g . xi_A``, beyond the row. The ratio test's ``alpha_j <= 1e-12``
    (rounding's positive factors) each weaken that by ``alpha_j`` times the slack of their row,
    bounded within the box ``|xi_d| <= 1e6`` (the scaled variables are of order one) by
    ``|hp_j| + D 1e6``. Only with no box row in the basis (else the proof would be for the box
    alone) and a violation beyond :data:`EMPTY_MARGIN`."""
    total = 1.0
    extra = 0.0
    for j in range(D):
        if A[j] >= R:
            return False
        a = 0.0
        for d in range(D):
            a += g[d] * M[d, j]
        if a > 1e-12:
            return False
        if a > 0.0:
            extra += a * (abs(hp[A[j]]) + D * _BOX)
        else:
            total -= a
    return worst > EMPTY_MARGIN * total + extra


@njit(cache=True, error_model="numpy")
def _walk_one(G, h, hp, A, M, theta0, max_steps, primal, dual, verts, Wd, Wr, D):
    """The walk of one point from the basis ``A`` (inverse ``M``) optimal at ``theta0``: the vertices
    of the bases visited, in the rows as they are.
    Returns (count, good); ``Wd`` (7, D) and ``Wr`` (2, R) are work arrays."""
    R = G.shape[0]
    two_pi = 2.0 * math.pi
    xi, shift, xt, dxi, g, gm, col = Wd[0], Wd[1], Wd[2], Wd[3], Wd[4], Wd[5], Wd[6]
    slack, Gd = Wr[0], Wr[1]
    _vertex(M, hp, A, R, D, xi)
    for q in range(R):
        s = 0.0
        for d in range(D):
            s += G[q, d] * xi[d]
        slack[q] = hp[q] - s
    theta = theta0
    turned = 0.0
    count = 0
    c0, c1 = math.cos(theta), math.sin(theta)
    for step in range(max_steps + 1):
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
            bound = _max_violation(G, xt, h, D)[0]
        bad = (not feas) or (not bound <= primal)
        for d in range(D):
            verts[count, d] = xt[d]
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
        # the next direction: where the leaving multiplier reaches zero, e_j = (-m1, m0) normalised
        e0, e1 = -M[1, jmin], M[0, jmin]
        ne = math.sqrt(e0 * e0 + e1 * e1)
        if left > 0.0:
            c0, c1 = e0 / ne, e1 / ne
        if not _pivot(M, g, jmin, gm, col, D):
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


@njit(cache=True, error_model="numpy")
def _clean_hull(P, cnt, tol, keep, gone, sel):
    """Consecutive repeats (within ``tol``) dropped from the vertex sequence ``P`` (S, 2) of one walk,
    then near-collinear vertices (``hull._strictly_convex``, round by round); the indices of the
    vertices kept into ``keep``; returns their number (``gone``, ``sel`` work arrays)."""
    n = 0
    for s in range(cnt):
        p = s - 1 if s > 0 else cnt - 1
        if max(abs(P[s, 0] - P[p, 0]), abs(P[s, 1] - P[p, 1])) > tol:
            keep[n] = s
            n += 1
    if n == 0 and cnt > 0:
        keep[0] = 0
        n = 1
    while n >= 3:
        for j in range(n):
            # (the neighbours by comparison, not %: an integer division costs more than the rest)
            a, b, c = keep[j - 1 if j > 0 else n - 1], keep[j], keep[j + 1 if j + 1 < n else 0]
            ex, ey = P[c, 0] - P[a, 0], P[c, 1] - P[a, 1]
            L = math.sqrt(ex * ex + ey * ey)  # (hypot's care for overflow costs more than the rest here)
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
            prev = gone[j - 1 if j > 0 else n - 1]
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


#: points walked one after another from one start (each block starts from the box, so that a
#: point's polygon does not depend on points far away along the batch)
BLOCK = 2048
#: hull vertices kept a point (a point with more goes back to the batched walk)
WIDTH = 16


@njit(cache=True, error_model="numpy")
def _walk_block(G, h, hp, ok, a, b, theta0, max_steps, primal, dual, rtol, good, out, count, tols, empty, D):
    """The points ``a .. b - 1``, one after another (:func:`walk_points`), into the outputs (``D`` the
    columns of ``G``, a constant where :func:`walk_points` specialises)."""
    N, R = G.shape[0], G.shape[1]
    S = max_steps + 1
    W = out.shape[1]
    verts = np.zeros((S, D))
    keep = np.zeros(S, dtype=np.int64)
    M = np.zeros((D, D))
    A = np.zeros(D, dtype=np.int64)
    first = np.zeros(D, dtype=np.int64)
    GA = np.zeros((D, D))
    WJ = np.zeros((D, 2 * D))
    Wd = np.zeros((7, D))
    Wr = np.zeros((2, R))
    gone = np.zeros(S, dtype=np.bool_)
    sel = np.zeros(S, dtype=np.bool_)
    xi, g, gm, col = Wd[0], Wd[1], Wd[2], Wd[3]
    have_first = False
    c0, c1 = math.cos(theta0), math.sin(theta0)
    for n in range(a, b):
        if not ok[n]:
            continue
        Gn, hn, hpn = G[n], h[n], hp[n]
        started = False
        if have_first:
            for d in range(D):
                A[d] = first[d]
            if _basis_inverse(Gn, A, R, D, M, GA, WJ, g) and _dual_feasible(M, c0, c1, dual, D):
                code = _dual_simplex(Gn, hpn, A, M, c0, c1, dual, 4 * R + 8, xi, g, gm, col, D)
                if code == 4:
                    empty[n] = True
                    continue
                started = code == 0
        if not started:
            # the box: every multiplier +-c_d >= 0
            for d in range(D):
                A[d] = R + 2 * d + (0 if (c0 if d == 0 else (c1 if d == 1 else 0.0)) >= 0 else 1)
            _basis_inverse(Gn, A, R, D, M, GA, WJ, g)
            code = _dual_simplex(Gn, hpn, A, M, c0, c1, dual, 8 * R + 16, xi, g, gm, col, D)
            if code == 4:
                empty[n] = True
            if code != 0:
                continue
        for d in range(D):
            first[d] = A[d]
        have_first = True
        cnt, closed = _walk_one(Gn, hn, hpn, A, M, theta0, max_steps, primal, dual, verts, Wd, Wr, D)
        if not closed:
            continue
        size = 0.0
        for s in range(cnt):
            size = max(size, abs(verts[s, 0]), abs(verts[s, 1]))
        tol = rtol * max(size, 1e-9)
        m = _clean_hull(verts, cnt, tol, keep, gone, sel)
        if m > W:
            continue
        for j in range(m):
            for d in range(D):
                out[n, j, d] = verts[keep[j], d]
        count[n] = m
        tols[n] = tol
        good[n] = True


@njit(cache=True, error_model="numpy")
def _outputs(N, D):
    return np.zeros(N, dtype=np.bool_), np.full((N, WIDTH, D), np.nan), np.zeros(N, dtype=np.int64), np.zeros(N)


@njit(cache=True, error_model="numpy")
def walk_points(G, h, hp, ok, theta0, max_steps, primal, dual, rtol):
    """The polygons of the points ``ok`` (N,) of the reduced rows ``G xi <= h`` (N, R, D), one point
    after another in blocks of :data:`BLOCK` (a point starts from its predecessor's first basis,
    the first of a block from the box).

    Returns ``good`` (N,), the hull vertices' ``xi`` (N, WIDTH, D) (scaled ``(u~, x~)`` first, NaN
    beyond ``count``), ``count`` (N,), the tolerance of each hull (N,) and the points certified
    empty (N,) (:func:`_certified_empty`)."""
    N, R, D = G.shape
    good, out, count, tols = _outputs(N, D)
    empty = np.zeros(N, dtype=np.bool_)
    for q in range((N + BLOCK - 1) // BLOCK):
        a, b = q * BLOCK, min(N, (q + 1) * BLOCK)
        # the dimensions of the usual robots as constants (one redundant cable or two: the loops
        # over D unrolled: a walk step about a fifth faster), any other at run time
        if D == 3:
            _walk_block(G, h, hp, ok, a, b, theta0, max_steps, primal, dual, rtol, good, out, count, tols, empty,
                        3)
        elif D == 4:
            _walk_block(G, h, hp, ok, a, b, theta0, max_steps, primal, dual, rtol, good, out, count, tols, empty,
                        4)
        else:
            _walk_block(G, h, hp, ok, a, b, theta0, max_steps, primal, dual, rtol, good, out, count, tols, empty,
                        D)
    return good, out, count, tols, empty


@njit(cache=True, error_model="numpy")
def _null_space(Aw, Aeq, beq, Q, B, y, z0, Tn, v, e):
    """Householder QR of ``Aw^T = Q R`` (kw, p): the particular solution ``z0[2:] = Aw^+ (b - A_y y)``
    as ``Q_1 R^{-T}`` applied to ``b`` and to the columns of ``u, x``, into ``z0`` and ``Tn[2:, :2]``;
    the null space ``Q_2`` into ``Tn[2:, 2:]``. False where ``Aw`` is not of full row rank to 1e-9
    (its condition number, bounded by ``|R|_F |R^-1|_F``, at or above 1e9); ``v`` (kw,) and ``e``
    (p,) are work arrays."""
    p, kw = Aw.shape
    for i in range(kw):
        for j in range(p):
            B[i, j] = Aw[j, i]
        for j in range(kw):
            Q[i, j] = 1.0 if i == j else 0.0
    for j in range(p):
        nx = 0.0
        for i in range(j, kw):
            nx += B[i, j] * B[i, j]
        nx = math.sqrt(nx)
        if not nx > 0.0:
            return False
        alpha = -nx if B[j, j] >= 0.0 else nx
        nv = 0.0
        for i in range(j, kw):
            v[i] = B[i, j] - (alpha if i == j else 0.0)
            nv += v[i] * v[i]
        nv = math.sqrt(nv)
        for i in range(j, kw):
            v[i] /= nv
        for c in range(j, p):
            t = 0.0
            for i in range(j, kw):
                t += v[i] * B[i, c]
            for i in range(j, kw):
                B[i, c] -= 2.0 * t * v[i]
        for r in range(kw):
            t = 0.0
            for i in range(j, kw):
                t += Q[r, i] * v[i]
            for i in range(j, kw):
                Q[r, i] -= 2.0 * t * v[i]
    # the condition number of R: |R|_F |R^-1|_F (R^-1 by back substitution)
    fro = 0.0
    for i in range(p):
        for j in range(i, p):
            fro += B[i, j] * B[i, j]
    inv = 0.0
    for c in range(p):
        for i in range(p - 1, -1, -1):
            t = 1.0 if i == c else 0.0
            for j in range(i + 1, p):
                t -= B[i, j] * e[j]
            e[i] = t / B[i, i]
            inv += e[i] * e[i]
    if not math.sqrt(fro * inv) < 1e9:
        return False
    # R^T y = (b, -A_u, -A_x) by forward substitution, then Q_1 y
    for i in range(p):
        for c in range(3):
            t = beq[i] if c == 0 else -Aeq[i, c - 1]
            for j in range(i):
                t -= B[j, i] * y[j, c]
            y[i, c] = t / B[i, i]
    for r in range(kw):
        for c in range(3):
            t = 0.0
            for i in range(p):
                t += Q[r, i] * y[i, c]
            if c == 0:
                z0[2 + r] = t
            else:
                Tn[2 + r, c - 1] = t
        for l in range(kw - p):
            Tn[2 + r, 2 + l] = Q[r, p + l]
    return True


@njit(cache=True, error_model="numpy")
def reduce_rows(A_eq, b_eq, A_ub, b_ub, lower, upper, ok, primal):
    """The elimination of :func:`cdpr.polygon.walk._reduce`, one point after another: the rows
    ``G xi <= h`` (N, R, D) of unit norm (of the inequality rows, then the bounds ``-z <= -lo``,
    ``z <= up``, those with variables or a bound at some point: the others dropped; zero rows read
    ``0 <= 1``), ``z0`` (N, k), ``T`` (N, k, D) and ``ok`` (N,)."""
    N, p, k = A_eq.shape
    D = k - p
    # the dimensions of the usual robots as constants, as walk_points does
    if D == 3:
        return _reduce_points(A_eq, b_eq, A_ub, b_ub, lower, upper, ok, primal, 3)
    if D == 4:
        return _reduce_points(A_eq, b_eq, A_ub, b_ub, lower, upper, ok, primal, 4)
    return _reduce_points(A_eq, b_eq, A_ub, b_ub, lower, upper, ok, primal, D)


@njit(cache=True, error_model="numpy")
def _reduce_points(A_eq, b_eq, A_ub, b_ub, lower, upper, ok, primal, D):
    """:func:`reduce_rows` with ``D = k - p`` the reduced dimension (a constant where that
    specialises)."""
    N, p, k = A_eq.shape
    q = A_ub.shape[1]
    kw = k - 2
    Rall = q + 2 * k
    G = np.zeros((N, Rall, D))
    h = np.ones((N, Rall))
    free = np.ones((N, Rall), dtype=np.bool_)
    z0 = np.zeros((N, k))
    T = np.zeros((N, k, D))
    good = ok.copy()
    Aw = np.zeros((p, kw))
    Q = np.zeros((kw, kw))
    Rm = np.zeros((kw, p))
    y = np.zeros((p, 3))
    vw, ew = np.zeros(kw), np.zeros(p)  # work arrays of _null_space
    row = np.zeros(D)
    for n in range(N):
        Tn = T[n]
        Tn[0, 0] = 1.0
        Tn[1, 1] = 1.0
        if p:
            for i in range(p):
                for j in range(kw):
                    Aw[i, j] = A_eq[n, i, 2 + j]
            fin = True
            for i in range(p):
                for j in range(kw):
                    if not np.isfinite(Aw[i, j]):
                        fin = False
            if not fin:
                good[n] = False
                continue
            if not _null_space(Aw, A_eq[n], b_eq[n], Q, Rm, y, z0[n], Tn, vw, ew):
                good[n] = False
                continue
        else:
            for j in range(kw):
                Tn[2 + j, 2 + j] = 1.0
        for r in range(Rall):
            if r < q:
                hr = b_ub[n, r]
                for d in range(D):
                    s = 0.0
                    for c in range(k):
                        s += A_ub[n, r, c] * Tn[c, d]
                    row[d] = s
                for c in range(k):
                    hr -= A_ub[n, r, c] * z0[n, c]
            elif r < q + k:
                c = r - q
                hr = z0[n, c] - lower[n, c]
                for d in range(D):
                    row[d] = -Tn[c, d]
            else:
                c = r - q - k
                hr = upper[n, c] - z0[n, c]
                for d in range(D):
                    row[d] = Tn[c, d]
            nrm = 0.0
            for d in range(D):
                nrm += row[d] * row[d]
            nrm = math.sqrt(nrm)
            if not np.isfinite(hr) or nrm <= 1e-14 * max(1.0, abs(hr) if np.isfinite(hr) else 0.0):
                if np.isfinite(hr) and hr < -primal:
                    good[n] = False  # 0 <= h < 0: nothing is admissible there; the LPs say so
                continue
            if not np.isfinite(nrm):
                good[n] = False
                continue
            free[n, r] = False
            for d in range(D):
                G[n, r, d] = row[d] / nrm
            h[n, r] = hr / nrm
        if not good[n]:
            for r in range(Rall):
                for d in range(D):
                    G[n, r, d] = 0.0
                h[n, r] = 1.0
                free[n, r] = True
    # the rows free at every point dropped
    used = np.zeros(Rall, dtype=np.int64)
    R = 0
    for r in range(Rall):
        for n in range(N):
            if not free[n, r]:
                used[R] = r
                R += 1
                break
    if R == Rall:
        return G, h, z0, T, good
    Gu, hu = np.empty((N, R, D)), np.empty((N, R))
    for n in range(N):
        for j in range(R):
            r = used[j]
            hu[n, j] = h[n, r]
            for d in range(D):
                Gu[n, j, d] = G[n, r, d]
    return Gu, hu, z0, T, good


@njit(cache=True, error_model="numpy")
def finish_hulls(XI, count, good, tols, rtol, su, sx, z0, T, zscale):
    """The walked hulls ``XI`` (N, C, D) as the arrays of :class:`~cdpr.polygon.result.Polygons`
    (:func:`cdpr.polygon.hull._assemble` and :func:`~cdpr.polygon.hull._edges` for sets with area):
    vertices (N, C, 2) and solutions ``z0 + T xi`` (N, C, k) physical, the half-planes (N, E, 3)
    physical (padded ``(0, 0, 1)``) and their number, and per point 0 a polygon with area, 1 a
    degenerate set (a segment or a point: ``_assemble`` classifies it), 2 not walked."""
    N, C, D = XI.shape
    k = z0.shape[1]
    E = max(C, 4)
    V = np.full((N, C, 2), np.nan)
    Z = np.full((N, C, k), np.nan)
    edges = np.zeros((N, E, 3))
    ecount = np.zeros(N, dtype=np.int64)
    kind = np.full(N, 2, dtype=np.int64)
    for n in range(N):
        for e in range(E):
            edges[n, e, 2] = 1.0
        if not good[n]:
            continue
        c = count[n]
        # degenerate: one vertex, all within tol of their mean, or an area of rounding's size
        mu, mx = 0.0, 0.0
        for j in range(c):
            mu += XI[n, j, 0]
            mx += XI[n, j, 1]
        mu /= max(c, 1)
        mx /= max(c, 1)
        ext = 0.0
        area = 0.0
        for j in range(c):
            ext = max(ext, abs(XI[n, j, 0] - mu), abs(XI[n, j, 1] - mx))
            q = j + 1 if j + 1 < c else 0
            area += XI[n, j, 0] * XI[n, q, 1] - XI[n, j, 1] * XI[n, q, 0]
        area *= 0.5
        if c <= 1 or ext <= tols[n] or abs(area) <= 1e3 * rtol * max(ext, 1e-300) ** 2:
            kind[n] = 1
            continue
        kind[n] = 0
        for j in range(c):
            V[n, j, 0] = XI[n, j, 0] * su
            V[n, j, 1] = XI[n, j, 1] * sx
            for r in range(k):
                z = z0[n, r]
                for d in range(D):
                    z += T[n, r, d] * XI[n, j, d]
                Z[n, j, r] = z * zscale[r]
        for j in range(c):
            q = j + 1 if j + 1 < c else 0
            ax, ay = XI[n, j, 0], XI[n, j, 1]
            bx, by = XI[n, q, 0], XI[n, q, 1]
            n0, n1 = by - ay, -(bx - ax)
            L = np.sqrt(n0 * n0 + n1 * n1)
            n0, n1 = n0 / L, n1 / L
            # an edge within 1e-9 of an axis (the bounds x >= 0, x <= cap^2, found up to rounding) is on it
            if abs(n0) <= 1e-9:
                n0 = 0.0
            if abs(n1) <= 1e-9:
                n1 = 0.0
            L = np.sqrt(n0 * n0 + n1 * n1)
            n0, n1 = n0 / L, n1 / L
            edges[n, j, 0] = n0 / su
            edges[n, j, 1] = n1 / sx
            edges[n, j, 2] = n0 * 0.5 * (ax + bx) + n1 * 0.5 * (ay + by)
        ecount[n] = c
    return V, Z, edges, ecount, kind


@njit(cache=True, error_model="numpy")
def _sizes(vertices, n):
    """``max |u|``, ``max |x|`` over the vertices of point ``n`` that are not NaN (0 where none)."""
    su = sx = 0.0
    for j in range(vertices.shape[1]):
        a, b = abs(vertices[n, j, 0]), abs(vertices[n, j, 1])
        if a > su:
            su = a
        if b > sx:
            sx = b
    return su, sx


@njit(cache=True, error_model="numpy")
def intervals(edges, vertices, t, along):
    """:func:`cdpr.polygon.result._interval` point by point: the range ``(lo, hi)`` (N,) of the
    coordinate ``along`` (0: u, 1: x) at the other one fixed to ``t`` (N,), over the half-planes
    ``edges`` (N, E, 3) (padding rows included, as there), NaN where none."""
    N, E = edges.shape[0], edges.shape[1]
    lo_out, hi_out = np.empty(N), np.empty(N)
    for n in range(N):
        su, sx = _sizes(vertices, n)
        size = su if along == 0 else sx
        lo, hi = -np.inf, np.inf
        bad = False
        for e in range(E):
            a, b, c = edges[n, e, 0], edges[n, e, 1], edges[n, e, 2]
            p, q = (a, b) if along == 0 else (b, a)
            rhs = c - q * t[n]
            if p > 0.0:
                r = rhs / p
                if r < hi or r != r:  # NaN propagates as in numpy's min
                    if hi == hi:
                        hi = r
            elif p < 0.0:
                r = rhs / p
                if r > lo or r != r:
                    if lo == lo:
                        lo = r
            elif p == 0.0:
                tol = 1e-12 * (abs(a) * su + abs(b) * sx)
                if rhs < -tol:
                    bad = True
        if lo > hi + 1e-12 * size:
            bad = True
        if bad:
            lo_out[n] = hi_out[n] = np.nan
        else:
            lo_out[n] = np.nan if (lo != lo or hi != hi) else min(lo, hi)
            hi_out[n] = hi
    return lo_out, hi_out


@njit(cache=True, error_model="numpy")
def rays(edges, vertices, d):
    """:meth:`cdpr.polygon.result.Polygons.ray` point by point: the largest ``w >= 0`` with
    ``w d`` (N, 2) inside the half-planes ``edges`` (N, E, 3), 0 where the origin is outside."""
    N, E = edges.shape[0], edges.shape[1]
    out = np.empty(N)
    for n in range(N):
        su, sx = _sizes(vertices, n)
        vmax = max(su, sx)
        w = np.inf
        outside = False
        for e in range(E):
            a, b, c = edges[n, e, 0], edges[n, e, 1], edges[n, e, 2]
            coef = a * d[n, 0] + b * d[n, 1]
            if coef > 0.0:
                lim = (c if c > 0.0 else 0.0) / coef
                if lim < w:
                    w = lim
            if c < -1e-9 * max(max(abs(a), abs(b)) * vmax, 1e-300):
                outside = True
        out[n] = 0.0 if outside else w
    return out
