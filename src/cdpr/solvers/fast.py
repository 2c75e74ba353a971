r"""Fast backend: an exact batched solver for the library's small LPs, in numpy.

Every LP of a batch is reduced to its equality-free form and solved by a batched two-phase
simplex, one numpy operation per step for the whole batch:

0. **Columns scaled** by powers of two so that each column's largest coefficient is near 1
   (the v^2 column of the index's speed LPs is 10^2..10^5 times smaller than the tension
   columns; unscaled, its optimal vertex can need a pivot too small to take).
1. **Equalities out.** ``A_eq x = b_eq`` is solved as ``x = x0 + N y`` (QR of ``A_eq^T``; SVD for
   rank-deficient or over-determined rows, which also decides inconsistency, i.e. infeasibility).
   Inequality rows and finite bounds become ``G y <= h`` in ``r = k - rank(A_eq)`` reduced
   coordinates, each row scaled to unit norm so that slacks are distances.
2. **Closed forms** for ``r = 0`` (a feasibility check) and ``r = 1`` (an interval); for ``r = 2``
   (tension distribution with two redundant cables) every basis at once, by Cramer's rule: the
   dual-feasible pair of rows of least dual objective, kept where its vertex is feasible (an
   optimality certificate); the LPs without such a certificate go on to step 3.
3. **Simplex on the dual** ``min h.lam  s.t.  G^T lam = g, lam >= 0`` — ``r`` rows, so the
   tableau is tiny; seen from the primal it is a dual simplex walking vertices ``G_B y = h_B``
   entering the most violated constraint. Dantzig's rule, switching to Bland's rule (which cannot
   cycle) after a fixed number of steps. Phase 1 with artificial variables finds a dual-feasible
   vertex. Dual unbounded means primal infeasible, once its ray is checked as a Farkas
   certificate (non-negative, ``G^T lam = 0``, ``h . lam`` below minus the rows' tolerance);
   a ray that fails the check leaves the LP undecided (status 4). Dual infeasible means the primal is
   infeasible or unbounded; which one is decided by the always-solvable feasibility problem
   ``max -t  s.t.  G y - t <= h, t >= 0`` solved the same way. A primal with a lineality space
   (``rank G < r``), found when phase 1 cannot drive out an artificial variable, is projected on
   the row space of ``G`` (SVD) and solved again.
   Reduced costs and pivots count only when significant against the rounding error of the
   tableau, so a near-degenerate basis (almost parallel rows, large dual values) cannot fake a
   violated row or an infeasibility certificate.
4. **Clean-up, polish and check.** Where the optimal vertex still violates a row within
   tolerance, a few zero-tolerance steps from a freshly factored tableau move to a vertex that
   does not (or prove infeasibility beyond tolerance and noise). The optimal basis is then
   re-solved directly (``G_B y = h_B`` and ``G_B^T lam = g``), so the answer is exact up to
   rounding, and checked: primal feasible, dual feasible. An LP that fails the check, or is
   otherwise undecided, is handed to the reference solver, unless ``fallback=False`` (then it
   has status 4; :func:`cdpr.solvers.solve` always hands them over). In the tests that
   happens for about one LP in 10^3 of the index's speed LPs, whose feasible set at the
   acceleration just found is a sliver, and for none of the random LPs.

The batch is processed in chunks so memory stays bounded whatever ``B`` is.
"""

from __future__ import annotations

import numpy as np

from .problem import STATUS_ERROR, STATUS_INFEASIBLE, STATUS_OPTIMAL, STATUS_UNBOUNDED, LinearProgram, LPSolution

__all__ = ["solve_fast"]

#: Primal feasibility tolerance, relative to ``1 + |rhs|`` of each (unit-norm) row.
FEAS_TOL = 1e-10
#: Dual (optimality) tolerance on the unit-norm reduced objective.
DUAL_TOL = 1e-10
#: Smallest pivot accepted in the ratio test.
PIVOT_TOL = 1e-9
#: Relative rounding error allowed for in reduced costs and pivots of the tableau.
NOISE = 1e-11
#: The same for a freshly factored tableau (clean-up steps).
CLEAN_NOISE = 1e-13
#: Relative size under which an equality-row or reduced-row norm counts as zero.
RANK_TOL = 1e-10
#: Simplex steps under Dantzig's rule before switching to Bland's rule.
DANTZIG_STEPS = 60
#: Largest number of reduced rows for which ``r = 2`` is solved by enumerating vertices.
PLANE_ROWS = 12
#: Smallest |sine| between two unit rows for their vertex to be computed (``r = 2``).
PLANE_DET = 1e-6
#: LPs per chunk.
CHUNK = 2048

# Internal status codes of the reduced solver (besides the public ones).
_RANK = -1  # rank-deficient reduced constraint matrix: project and retry


def solve_fast(lp: LinearProgram, fallback: bool = True, chunk: int = CHUNK) -> LPSolution:
    """Solve a batch of LPs (maximisation) exactly, batched in numpy.

    Parameters
    ----------
    lp : LinearProgram
        ``B`` LPs of equal size.
    fallback : bool, optional
        Hand LPs whose solution fails the final optimality check to the reference solver (HiGHS).
        With ``False`` they are returned with status 4 (error). Default True.
    chunk : int, optional
        LPs solved together; bounds the memory in use. Default :data:`CHUNK`.

    Returns
    -------
    LPSolution
        Status (0 optimal, 2 infeasible, 3 unbounded, 4 error), optimal points ``x`` (NaN unless
        optimal) and objective values (NaN if infeasible, ``+inf`` if unbounded).
    """
    B, k = lp.c.shape
    status = np.full(B, STATUS_ERROR, dtype=int)
    x = np.full((B, k), np.nan)
    for start in range(0, B, chunk):
        sl = slice(start, min(start + chunk, B))
        status[sl], x[sl] = _solve_chunk(
            *(np.asarray(getattr(lp, f), float)[sl] for f in ("c", "A_eq", "b_eq", "A_ub", "b_ub", "lower", "upper"))
        )
    objective = np.full(B, np.nan)
    ok = status == STATUS_OPTIMAL
    objective[ok] = np.einsum("bk,bk->b", lp.c[ok], x[ok])
    objective[status == STATUS_UNBOUNDED] = np.inf
    x[~ok] = np.nan
    sol = LPSolution(status, x, objective)
    if fallback:
        from . import with_fallback

        sol = with_fallback(lp, sol)
    return sol


def _mv(M, v):
    """Batched matrix-vector product ``M v``; matmul is much faster than einsum here."""
    return (M @ v[..., None])[..., 0]


# ----------------------------------------------------------------------------------------------
# Step 1: equalities out, reduced rows


def _null_space(A_eq, b_eq, k):
    """Particular solutions and null-space bases of ``A_eq x = b_eq``.

    Returns ``groups``: a list of ``(idx, x0, N)`` with ``N`` of shape (n, k, r) for one ``r``
    each, and ``infeasible``: LPs whose equalities are inconsistent.
    """
    B, p, _ = A_eq.shape
    infeasible = np.zeros(B, dtype=bool)
    if p == 0:
        return [(np.arange(B), np.zeros((B, k)), np.broadcast_to(np.eye(k), (B, k, k)).copy())], infeasible
    rank = np.full(B, -1)
    x0 = np.zeros((B, k))
    V = np.zeros((B, k, k))  # columns: row space (first rank), then null space
    if p <= k:
        Qm, R = np.linalg.qr(np.swapaxes(A_eq, 1, 2), mode="complete")  # A_eq^T = Q R
        diag = np.abs(np.diagonal(R[:, :p, :p], axis1=1, axis2=2))
        good = diag.min(axis=1) > RANK_TOL * np.maximum(diag.max(axis=1), 1e-300)
        if good.all():  # the usual case: full row rank everywhere, no copies
            z = np.linalg.solve(np.swapaxes(R[:, :p, :p], 1, 2), b_eq[:, :, None])[:, :, 0]
            return [(np.arange(B), _mv(Qm[:, :, :p], z), Qm[:, :, p:])], infeasible
        if good.any():
            Rg = R[good, :p, :p]
            z = np.linalg.solve(np.swapaxes(Rg, 1, 2), b_eq[good][:, :, None])[:, :, 0]  # R^T z = b
            x0[good] = _mv(Qm[good, :, :p], z)
            V[good] = Qm[good]
            rank[good] = p
        todo = np.flatnonzero(~good)
    else:
        todo = np.arange(B)
    if todo.size:
        A = A_eq[todo]
        U, s, Vt = np.linalg.svd(A, full_matrices=True)
        smax = s[:, :1] if s.shape[1] else np.zeros((todo.size, 1))
        keep = s > RANK_TOL * np.maximum(smax, 1e-300)
        rk = keep.sum(axis=1)
        sinv = np.where(keep, 1.0 / np.where(keep, s, 1.0), 0.0)
        ub = _mv(np.swapaxes(U[:, :, : s.shape[1]], 1, 2), b_eq[todo])
        x0t = _mv(np.swapaxes(Vt[:, : s.shape[1], :], 1, 2), sinv * ub)
        resid = np.linalg.norm(_mv(A, x0t) - b_eq[todo], axis=1)
        scale = np.linalg.norm(b_eq[todo], axis=1) + smax[:, 0] * np.linalg.norm(x0t, axis=1)
        infeasible[todo] = resid > 1e-9 * (1.0 + scale)
        x0[todo] = x0t
        V[todo] = np.swapaxes(Vt, 1, 2)
        rank[todo] = rk
    groups = []
    for rk in np.unique(rank):
        idx = np.flatnonzero((rank == rk) & ~infeasible)
        if idx.size:
            groups.append((idx, x0[idx], V[idx][:, :, rk:]))
    return groups, infeasible


def _reduced_rows(c, A_ub, b_ub, lower, upper, x0, N):
    """Unit-norm reduced rows ``G y <= h``, their tolerances, and the reduced objective.

    Rows that vanish in reduced space are checked at once (``bad`` flags a violated one) and
    replaced by the inert row ``0 y <= 1``, like rows with an infinite right-hand side.
    """
    n, k, r = N.shape
    q = A_ub.shape[1]
    rhs = np.concatenate([b_ub, upper, -lower], axis=1)
    # Rows that are absent (infinite) in every LP of the group are dropped altogether.
    present = ~np.all(np.isposinf(rhs), axis=0)
    pu, pb = present[:q], present[q : q + k]
    pl = present[q + k :]
    Au = A_ub[:, pu]
    rhs = rhs[:, present]
    # Bound rows are +-e_j: their reduced rows are rows of N, their norm is 1.
    G = np.concatenate([Au @ N, N[:, pb], -N[:, pl]], axis=1)  # (n, Q, r)
    with np.errstate(invalid="ignore"):
        h = rhs - np.concatenate([_mv(Au, x0), x0[:, pb], -x0[:, pl]], axis=1)
    anorm = np.concatenate([np.sqrt((Au * Au).sum(axis=2)), np.ones((n, int(pb.sum() + pl.sum())))], axis=1)
    gnorm = np.sqrt((G * G).sum(axis=2))
    inert = np.isposinf(rhs) | (gnorm <= RANK_TOL * anorm)
    # Tolerance of each row in original units, FEAS_TOL (|a| + |rhs|), then as a reduced distance.
    tol = FEAS_TOL * (anorm + np.abs(np.where(np.isfinite(rhs), rhs, 0.0)))
    # A vanished row is the bare condition 0 <= h; -inf on the right is never satisfiable.
    viol = (np.isneginf(rhs) | (inert & ~np.isposinf(rhs) & (h < -tol))).any(axis=1)
    inv = np.where(inert, 0.0, 1.0 / np.where(inert, 1.0, gnorm))
    G = G * inv[:, :, None]
    with np.errstate(invalid="ignore"):
        h = np.where(inert, 1.0, h * inv)
    tol = np.where(inert, 1.0, tol * inv)
    g = _mv(np.swapaxes(N, 1, 2), c)
    gn = np.linalg.norm(g, axis=1)
    cn = np.linalg.norm(c, axis=1)
    zero = gn <= DUAL_TOL * cn
    g = np.where(zero[:, None], 0.0, g / np.where(zero, 1.0, gn)[:, None])
    return G, h, tol, g, viol


# ----------------------------------------------------------------------------------------------
# Step 2-3: the reduced problem  max g.y  s.t.  G y <= h


def _solve_reduced(G, h, tol, g, depth=0):
    """Solve ``max g.y s.t. G y <= h`` for a batch; returns ``(status, y)``.

    ``G`` (n, Q, r) has unit-norm or zero rows, ``g`` (n, r) unit norm or zero.
    """
    n, Q, r = G.shape
    status = np.full(n, STATUS_ERROR, dtype=int)
    y = np.zeros((n, r))
    if n == 0:
        return status, y
    if r == 0:
        status[:] = np.where((h >= -tol).all(axis=1), STATUS_OPTIMAL, STATUS_INFEASIBLE)
        return status, y
    if Q == 0:  # no constraint left: bounded only by a zero objective
        status[:] = np.where(np.abs(g).sum(axis=1) > 0, STATUS_UNBOUNDED, STATUS_OPTIMAL)
        return status, y
    if r == 1:
        return _interval(G[:, :, 0], h, tol, g[:, 0])
    if r == 2 and 2 <= Q <= PLANE_ROWS:
        status, y = _plane(G, h, tol, g)
        rest = np.flatnonzero(status == STATUS_ERROR)
        if rest.size:
            status[rest], y[rest] = _simplex(G[rest], h[rest], tol[rest], g[rest], depth)
        return status, y
    return _simplex(G, h, tol, g, depth)


def _simplex(G, h, tol, g, depth):
    """The general path of :func:`_solve_reduced`: dual simplex, then the special verdicts."""
    status, y, basis = _dual_simplex(G, h, tol, g)
    # Dual infeasible: the primal is unbounded if it is feasible at all.
    dinf = np.flatnonzero(status == STATUS_UNBOUNDED)
    if dinf.size and depth < 2:
        feasible, ok = _feasible(G[dinf], h[dinf], tol[dinf], depth)
        status[dinf] = np.where(ok, np.where(feasible, STATUS_UNBOUNDED, STATUS_INFEASIBLE), STATUS_ERROR)
    elif dinf.size:
        status[dinf] = STATUS_ERROR
    # Lineality: project on the row space of G and solve the smaller problem.
    lin = np.flatnonzero(status == _RANK)
    if lin.size and depth < 3:
        status[lin], y[lin] = _project(G[lin], h[lin], tol[lin], g[lin], depth)
    elif lin.size:
        status[lin] = STATUS_ERROR
    return status, y


def _interval(a, h, tol, g):
    """``r = 1``: the feasible set is an interval ``lo <= y <= hi``."""
    n = a.shape[0]
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = h / a
    up = a > 0.5  # unit-norm rows: a is +1, -1 or 0
    dn = a < -0.5
    hi = np.where(up, bound, np.inf).min(axis=1)
    lo = np.where(dn, bound, -np.inf).max(axis=1)
    ihi = np.where(up, bound, np.inf).argmin(axis=1)
    ilo = np.where(dn, bound, -np.inf).argmax(axis=1)
    ar = np.arange(n)
    slack = tol[ar, ihi] * up[ar, ihi] + tol[ar, ilo] * dn[ar, ilo]
    feasible = lo <= hi + slack  # rows with a = 0 are inert by construction (checked already)
    with np.errstate(invalid="ignore"):
        mid = np.where(lo > hi, 0.5 * (lo + hi), np.nan)
    y = np.where(g > 0, hi, np.where(g < 0, lo, np.clip(0.0, lo, hi)))
    y = np.where(np.isnan(mid), y, mid)
    status = np.where(feasible, STATUS_OPTIMAL, STATUS_INFEASIBLE)
    unb = feasible & np.isinf(y)
    status = np.where(unb, STATUS_UNBOUNDED, status)
    y = np.where(np.isfinite(y), y, 0.0)
    return status, y[:, None]


def _plane(G, h, tol, g):
    """``r = 2``: the bases of the dual enumerated at once, each answer certified.

    A basis is a pair of rows ``B = (i, j)`` that are not nearly parallel; the multipliers
    ``lam_B`` of ``G_B^T lam = g`` and the vertex ``y_B`` of ``G_B y = h_B`` follow by Cramer's
    rule. The pairs with ``lam_B >= 0`` are the basic solutions of the dual
    ``min h.lam  s.t.  G^T lam = g, lam >= 0``, so where the LP has an optimum the dual-feasible
    pair of least ``h_B.lam_B`` is an optimal basis. Its vertex is then checked (every slack
    ``>= -tol``): primal and dual feasible is the LP's own certificate of optimality. Where that
    pair fails the check (no optimum: infeasible or unbounded; or a tie of the dual with a zero
    multiplier) or no pair is dual feasible, the LP keeps status ERROR and goes to the simplex,
    which decides it.
    """
    n, Q, _ = G.shape
    status = np.full(n, STATUS_ERROR, dtype=int)
    i, j = np.triu_indices(Q, 1)
    G0, G1 = np.ascontiguousarray(G[:, :, 0]), np.ascontiguousarray(G[:, :, 1])
    a0, a1, b0, b1 = G0[:, i], G1[:, i], G0[:, j], G1[:, j]  # (n, P): rows i and j of each pair
    det = a0 * b1 - a1 * b0  # sine of the angle (unit rows)
    valid = np.abs(det) >= PLANE_DET
    d = np.where(valid, det, 1.0)
    g0, g1 = g[:, :1], g[:, 1:]
    li = (g0 * b1 - g1 * b0) / d
    lj = (a0 * g1 - a1 * g0) / d
    dual = valid & (li >= -DUAL_TOL) & (lj >= -DUAL_TOL)
    best = np.where(dual, h[:, i] * li + h[:, j] * lj, np.inf).argmin(axis=1)
    ar = np.arange(n)
    bi, bj, bd = i[best], j[best], d[ar, best]
    hbi, hbj = h[ar, bi], h[ar, bj]
    y = np.stack([(hbi * G1[ar, bj] - hbj * G1[ar, bi]) / bd, (G0[ar, bi] * hbj - G0[ar, bj] * hbi) / bd], axis=1)
    found = dual[ar, best] & (h - G0 * y[:, :1] - G1 * y[:, 1:] >= -tol).all(axis=1)
    status[found] = STATUS_OPTIMAL
    y[~found] = 0.0
    return status, y


def _feasible(G, h, tol, depth):
    """Is ``G y <= h`` feasible? Solves ``max -t s.t. G y - t <= h, -t <= 0``."""
    n, Q, r = G.shape
    nz = np.abs(G).sum(axis=2) > 0  # inert rows stay inert
    col = np.where(nz, -1.0, 0.0)[:, :, None]
    Gp = np.concatenate([G, col], axis=2)
    Gp = np.concatenate([Gp, np.broadcast_to(np.eye(r + 1)[-1:] * -1.0, (n, 1, r + 1))], axis=1)
    norms = np.linalg.norm(Gp, axis=2)
    norms = np.where(norms > 0, norms, 1.0)
    Gp = Gp / norms[:, :, None]
    hp = np.concatenate([h, np.zeros((n, 1))], axis=1) / norms
    tp = np.concatenate([tol, np.full((n, 1), FEAS_TOL)], axis=1) / norms
    gp = np.zeros((n, r + 1))
    gp[:, -1] = -1.0
    st, yp = _solve_reduced(Gp, hp, tp, gp, depth + 1)
    ok = st == STATUS_OPTIMAL
    # t is the largest violation of the original unit rows; compare with their tolerance.
    t = yp[:, -1]
    feasible = ok & (t <= np.min(np.where(nz, tol, np.inf), axis=1, initial=np.inf))
    return feasible, ok


def _project(G, h, tol, g, depth):
    """Primal with a lineality space: solve on the row space of ``G``."""
    n, Q, r = G.shape
    status = np.full(n, STATUS_ERROR, dtype=int)
    y = np.zeros((n, r))
    _, s, Vt = np.linalg.svd(G, full_matrices=True)
    keep = s > PIVOT_TOL * np.maximum(s[:, :1], 1e-300)
    rank = keep.sum(axis=1)
    for rk in np.unique(rank):
        idx = np.flatnonzero(rank == rk)
        V1 = np.swapaxes(Vt[idx, :rk, :], 1, 2)  # (m, r, rk)
        V2 = np.swapaxes(Vt[idx, rk:, :], 1, 2)
        Gz = G[idx] @ V1
        gz = _mv(np.swapaxes(V1, 1, 2), g[idx])
        free = np.linalg.norm(_mv(np.swapaxes(V2, 1, 2), g[idx]), axis=1) > DUAL_TOL
        gzn = np.linalg.norm(gz, axis=1)
        gz = np.where((gzn > DUAL_TOL)[:, None], gz / np.where(gzn > DUAL_TOL, gzn, 1.0)[:, None], 0.0)
        # Renormalise rows: they are unit already up to rounding, since G V2 = 0.
        st, z = _solve_reduced(Gz, h[idx], tol[idx], gz, depth + 1)
        st = np.where(free & (st == STATUS_OPTIMAL), STATUS_UNBOUNDED, st)
        status[idx] = st
        y[idx] = _mv(V1, z)
    return status, y


def _dual_simplex(G, h, tol, g):
    """Two-phase primal simplex on ``min h.lam s.t. G^T lam = g, lam >= 0``.

    Returns ``(status, y, basis)`` where ``status`` is OPTIMAL (``y`` the primal vertex),
    INFEASIBLE (dual unbounded), UNBOUNDED (meaning *dual infeasible*: primal infeasible or
    unbounded, decided by the caller), _RANK or ERROR.
    """
    n, Q, r = G.shape
    ar = np.arange(n)
    sgn = np.where(g < 0, -1.0, 1.0)  # rows scaled so the right-hand side is >= 0
    # Tableau rows: r constraints, phase-1 cost, phase-2 cost; columns: Q lambdas, rhs.
    T = np.empty((n, r + 2, Q + 1))
    T[:, :r, :Q] = np.swapaxes(G, 1, 2) * sgn[:, :, None]
    T[:, :r, Q] = np.abs(g)
    T[:, r, :] = -T[:, :r, :].sum(axis=1)
    T[:, r + 1, :Q] = h
    T[:, r + 1, Q] = 0.0
    basis = np.broadcast_to(Q + np.arange(r), (n, r)).copy()  # artificials
    # Phase 1: tolerance on reduced costs of the (unit) dual columns.
    st1 = _pivot_loop(T, basis, r, DUAL_TOL * np.ones((n, Q)), Q, np.concatenate([np.zeros((n, Q)), np.ones((n, r))], axis=1))
    status = np.full(n, STATUS_ERROR, dtype=int)
    infeas1 = -T[:, r, Q] > 1e-9  # sum of artificials left: dual infeasible
    go = (st1 == 0) & ~infeas1
    status[(st1 == 0) & infeas1] = STATUS_UNBOUNDED
    # Drive artificial variables out of the basis (they sit at zero).
    for i in range(r):
        art = go & (basis[:, i] >= Q)
        if not art.any():
            continue
        rowv = np.abs(T[:, i, :Q])
        j = rowv.argmax(axis=1)
        can = art & (rowv[ar, j] > PIVOT_TOL)
        stuck = art & ~can
        status[stuck] = _RANK
        go &= ~stuck
        if can.any():
            idx = np.flatnonzero(can)
            T[idx, i, Q] = 0.0
            _pivot(T, basis, idx, np.full(idx.size, i), j[idx])
    # Phase 2 on the LPs that reached a dual-feasible basis.
    idx = np.flatnonzero(go)
    y = np.zeros((n, r))
    if idx.size:
        Ts, bs = T[idx], basis[idx]
        cvec = np.concatenate([h[idx], np.zeros((idx.size, r))], axis=1)
        ray = np.zeros(idx.size, dtype=int)
        st2 = _pivot_loop(Ts, bs, r + 1, tol[idx], Q, cvec, ray=ray)
        # Dual unbounded is primal infeasible only with a ray that proves it; otherwise undecided.
        unb = np.flatnonzero(st2 == 1)
        if unb.size:
            proven = _farkas(G[idx[unb]], h[idx[unb]], tol[idx[unb]], Ts[unb], bs[unb], ray[unb], Q)
            st2[unb[~proven]] = 2
        # Clean-up: where the optimal vertex violates a row within tolerance, carry on from a
        # freshly factored tableau (exact slacks) with zero tolerance; keep the new vertex where
        # that ends optimal (otherwise the LP is feasible only within tolerance).
        done = np.flatnonzero(st2 == 0)
        if done.size:
            infeasible = _cleanup(G[idx[done]], h[idx[done]], tol[idx[done]], g[idx[done]], bs, done, Q, r)
            st2[done[infeasible]] = 1
        basis[idx] = bs
        st = np.where(st2 == 0, STATUS_OPTIMAL, np.where(st2 == 1, STATUS_INFEASIBLE, STATUS_ERROR))
        opt = idx[st == STATUS_OPTIMAL]
        status[idx] = st
        if opt.size:
            yo, good = _polish(G[opt], h[opt], tol[opt], g[opt], basis[opt])
            y[opt] = yo
            status[opt[~good]] = STATUS_ERROR
    return status, y, basis


def _cleanup(G, h, tol, g, bs, done, Q, r):
    """Zero-tolerance steps from the optimal bases ``bs[done]``; updates ``bs`` in place.

    Returns, over ``done``, the LPs now shown infeasible: their vertex violates a row by more
    than its tolerance (a violation the tableau took for rounding noise) and the fresh steps
    end with an infeasibility certificate.
    """
    infeasible = np.zeros(done.size, dtype=bool)
    B0 = bs[done]
    GB = np.take_along_axis(G, B0[:, :, None], axis=1)
    hB = np.take_along_axis(h, B0, axis=1)
    try:
        y = np.linalg.solve(GB, hB[:, :, None])[:, :, 0]
    except np.linalg.LinAlgError:
        return infeasible
    slack = h - _mv(G, y)
    scale = np.abs(h) + np.sqrt((y * y).sum(axis=1))[:, None]
    vi = np.flatnonzero((slack < -CLEAN_NOISE * scale).any(axis=1))
    if vi.size == 0:
        return infeasible
    m = vi.size
    T2 = np.zeros((m, r + 2, Q + 1))
    GBt = np.swapaxes(GB[vi], 1, 2)
    T2[:, :r, :Q] = np.linalg.solve(GBt, np.swapaxes(G[vi], 1, 2))
    T2[:, :r, Q] = np.linalg.solve(GBt, g[vi][:, :, None])[:, :, 0]
    T2[:, r + 1, :Q] = slack[vi]
    b2 = B0[vi].copy()
    cvec = np.concatenate([h[vi], np.zeros((m, r))], axis=1)
    noise = np.abs(h[vi]) + (np.abs(T2[:, :r, :Q]) * np.abs(hB[vi])[:, :, None]).sum(axis=1)
    # Slacks computed directly are good to about CLEAN_NOISE * scale; a few steps keep that.
    ray = np.zeros(m, dtype=int)
    st3 = _pivot_loop(T2, b2, r + 1, 10 * CLEAN_NOISE * scale[vi], Q, cvec, noise_rel=0.0, ray=ray)
    ok = st3 == 0
    bs[done[vi[ok]]] = b2[ok]
    # Only a violation beyond tolerance and beyond the rounding noise of the basis (large dual
    # values in a near-degenerate basis), with a ray that proves it, is a verdict; otherwise the
    # LP stays undecided here and the final check sends it to the fallback.
    unb = np.flatnonzero(st3 == 1)
    proven = np.zeros(m, dtype=bool)
    if unb.size:
        proven[unb] = _farkas(G[vi[unb]], h[vi[unb]], tol[vi[unb]], T2[unb], b2[unb], ray[unb], Q)
    infeasible[vi] = proven & (slack[vi] < -(tol[vi] + NOISE * noise)).any(axis=1)
    return infeasible


#: Relative size of the negative parts and of the residual ``G^T lam`` a Farkas ray may have.
RAY_TOL = 1e-9


def _farkas(G, h, tol, T, basis, enter, Q):
    """Do the rays of the tableaux ``T`` prove ``G y <= h`` infeasible (beyond tolerance)?

    The ray of entering column ``j`` is ``lam_j = 1``, ``lam_B = -T[:, j]``: where it is (to
    rounding) non-negative with ``G^T lam = 0``, every ``y`` has ``lam . (h - G y) = h . lam``,
    so ``h . lam < -tol . lam`` means that no ``y`` satisfies the rows even within their
    tolerance. A ray that fails that (a basic variable it drives negative through a pivot too
    small to take, or a violation within tolerance) proves nothing: the LP is undecided.
    """
    n, Q_, r = G.shape
    ar = np.arange(n)
    col = T[ar, :r, enter]  # (n, r)
    lam = np.zeros((n, Q + r))
    lam[ar, enter] = 1.0
    np.add.at(lam, (ar[:, None].repeat(r, axis=1), basis), -col)
    size = np.abs(lam).max(axis=1)
    ok = (lam[:, :Q] >= -RAY_TOL * size[:, None]).all(axis=1)
    ok &= (np.abs(lam[:, Q:]) <= RAY_TOL * size[:, None]).all(axis=1)  # no artificial variable moves
    lq = np.maximum(lam[:, :Q], 0.0)
    resid = np.abs(_mv(np.swapaxes(G, 1, 2), lq)).max(axis=1)
    ok &= resid <= RAY_TOL * lq.sum(axis=1)
    margin = (h * lq).sum(axis=1) + (tol * lq).sum(axis=1)
    return ok & (margin < 0)


def _pivot(T, basis, idx, rows, cols):
    """Pivot LPs ``idx`` of tableau ``T`` on (row, col)."""
    piv = T[idx, rows, cols]
    prow = T[idx, rows, :] / piv[:, None]
    colv = T[idx, :, cols]  # (m, R)
    T[idx] -= colv[:, :, None] * prow[:, None, :]
    T[idx, rows, :] = prow
    basis[idx, rows] = cols


def _pivot_loop(T, basis, crow, tolv, Q, cvec, noise_rel=None, ray=None):
    """Simplex steps on cost row ``crow`` until optimal; modifies ``T`` and ``basis``.

    ``cvec`` (n, Q + r) are the costs of the columns, artificial ones last. A reduced cost counts
    as negative when it is below ``-tolv`` and also significant against the rounding error of
    the terms it is made of, ``NOISE * (|c_j| + sum_i |T_ij| |c_B_i|)``: in a near-degenerate
    basis (almost parallel rows) the dual values are large and a tiny negative reduced cost is
    noise, not a violated constraint or an infeasibility certificate.

    Returns per LP: 0 optimal, 1 unbounded, 2 iteration limit. Where unbounded, ``ray`` (an int
    array of n, when given) gets the entering column whose ray it is.
    """
    n, R, _ = T.shape
    r = basis.shape[1]
    out = np.full(n, 2, dtype=int)
    act = np.arange(n)  # LPs still iterating (positions in T)
    W, Bw, tw, cw = T, basis, tolv, np.abs(cvec)
    noise_rel = NOISE if noise_rel is None else noise_rel
    max_iter = 50 * (Q + r) + 100
    for it in range(max_iter):
        m = W.shape[0]
        if m == 0:
            break
        cost = W[:, crow, :Q]
        neg = cost < -tw
        if it < DANTZIG_STEPS:
            enter = np.where(neg, cost, 0.0).argmin(axis=1)
        else:
            enter = neg.argmax(axis=1)  # Bland: lowest index
        a = np.arange(m)
        colv = W[a, :, enter]  # (m, R)
        c = colv[:, :r]
        # Significance of the entering column only (cheaper than all of them; should it be
        # noise while another is not, the clean-up steps from a fresh tableau take over).
        cB = np.take_along_axis(cw, Bw, axis=1)  # (m, r)
        noise = cw[a, enter] + (np.abs(c) * cB).sum(axis=1)
        done = ~neg[a, enter] | (cost[a, enter] >= -(tw[a, enter] + noise_rel * noise))
        rhs = W[:, :r, Q]
        okp = c > np.maximum(PIVOT_TOL, NOISE * np.abs(c).max(axis=1))[:, None]  # relative too
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(okp, np.maximum(rhs, 0.0) / np.where(okp, c, 1.0), np.inf)
        rmin = ratio.min(axis=1)
        unb = ~done & np.isinf(rmin)
        cand = okp & (ratio <= rmin[:, None] * (1 + 1e-12) + 1e-14)
        if it < DANTZIG_STEPS:
            leave = np.where(cand, c, -np.inf).argmax(axis=1)  # largest pivot among ties
        else:
            leave = np.where(cand, Bw, np.iinfo(Bw.dtype).max).argmin(axis=1)  # Bland
        fin = done | unb
        if fin.any():
            f = np.flatnonzero(fin)
            out[act[f]] = np.where(unb[f], 1, 0)
            if ray is not None:
                ray[act[f]] = enter[f]
            if W is not T:
                T[act[f]] = W[f]
                basis[act[f]] = Bw[f]
            keep = np.flatnonzero(~fin)
            if keep.size == 0:
                break
            W, Bw, tw, cw, act = W[keep], Bw[keep], tw[keep], cw[keep], act[keep]
            enter, leave, colv = enter[keep], leave[keep], colv[keep]
            m = keep.size
            a = np.arange(m)
        piv = W[a, leave, enter]
        prow = W[a, leave, :] / piv[:, None]
        W -= colv[:, :, None] * prow[:, None, :]
        W[a, leave, :] = prow
        W[a, leave, Q] = np.maximum(W[a, leave, Q], 0.0)
        Bw[a, leave] = enter
    else:
        if W is not T and W.shape[0]:
            T[act] = W
            basis[act] = Bw
    return out


def _polish(G, h, tol, g, basis):
    """Re-solve an optimal basis directly and check it: returns ``(y, good)``."""
    n, Q, r = G.shape
    GB = np.take_along_axis(G, basis[:, :, None], axis=1)  # (n, r, r)
    hB = np.take_along_axis(h, basis, axis=1)
    good = np.ones(n, dtype=bool)
    try:
        y = np.linalg.solve(GB, hB[:, :, None])[:, :, 0]
        lam = np.linalg.solve(np.swapaxes(GB, 1, 2), g[:, :, None])[:, :, 0]
    except np.linalg.LinAlgError:
        y = np.zeros((n, r))
        lam = np.zeros((n, r))
        for b in range(n):
            try:
                y[b] = np.linalg.solve(GB[b], hB[b])
                lam[b] = np.linalg.solve(GB[b].T, g[b])
            except np.linalg.LinAlgError:
                good[b] = False
    slack = h - _mv(G, y)
    good &= np.isfinite(y).all(axis=1) & (slack >= -10 * tol).all(axis=1) & (lam >= -1e-8).all(axis=1)
    return y, good


# ----------------------------------------------------------------------------------------------


def _column_scale(A_eq, A_ub):
    """Powers of two ``D`` (B, k) that bring the largest coefficient of each column near 1.

    The speed LPs of the index have a v^2 column of ~1e-3 (and down to ~1e-5) against
    tension columns of ~1..10: unscaled, the optimal vertex can need a pivot below
    :data:`PIVOT_TOL`, and the simplex then took the column for an infeasibility certificate
    (``cdpr index --start 3.2875,2.5625 --end 3.2885,2.5625 --points 2``). Powers of two scale
    without rounding.
    """
    cols = np.concatenate([np.abs(A_eq), np.abs(A_ub)], axis=1)
    cmax = cols.max(axis=1) if cols.shape[1] else np.ones((A_eq.shape[0], A_eq.shape[2]))
    good = np.isfinite(cmax) & (cmax > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        e = np.where(good, -np.round(np.log2(np.where(good, cmax, 1.0))), 0.0)
    return np.ldexp(1.0, np.clip(e, -1000, 1000).astype(int))


def _solve_chunk(c, A_eq, b_eq, A_ub, b_ub, lower, upper):
    B, k = c.shape
    D = _column_scale(A_eq, A_ub)  # x = D x': solved in the scaled variables x'
    c, A_eq, A_ub = c * D, A_eq * D[:, None, :], A_ub * D[:, None, :]
    lower, upper = lower / D, upper / D
    status, x = _solve_scaled(c, A_eq, b_eq, A_ub, b_ub, lower, upper)
    return status, x * D


def _solve_scaled(c, A_eq, b_eq, A_ub, b_ub, lower, upper):
    B, k = c.shape
    status = np.full(B, STATUS_ERROR, dtype=int)
    x = np.full((B, k), np.nan)
    bad_bounds = (lower > upper).any(axis=1) | np.isposinf(lower).any(axis=1) | np.isneginf(upper).any(axis=1)
    groups, eq_infeasible = _null_space(A_eq, b_eq, k)
    status[eq_infeasible | bad_bounds] = STATUS_INFEASIBLE
    for idx, x0, N in groups:
        keep = ~bad_bounds[idx]
        idx, x0, N = idx[keep], x0[keep], N[keep]
        if idx.size == 0:
            continue
        G, h, tol, g, viol = _reduced_rows(c[idx], A_ub[idx], b_ub[idx], lower[idx], upper[idx], x0, N)
        st, y = _solve_reduced(G, h, tol, g)
        st = np.where(viol, STATUS_INFEASIBLE, st)
        xs = x0 + _mv(N, y)
        status[idx] = st
        x[idx] = xs
    return status, x
