"""The parametric walk of optimal bases, all points in lockstep: the equality rows eliminated
(:class:`_Reduced`), a basis per point turned counter-clockwise through a full turn with one
pivot per vertex, its certificate (primal feasible, dual feasible where entered, intervals that
chain through the turn), the seed bases from one batched LP and the starts of the other points
from their walked neighbours; the hulls found, and the points left to the support LPs.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

import numpy as np

from ..formulation import Constraints
from ..solvers import STATUS_INFEASIBLE, STATUS_OPTIMAL
from .support import _supports_full


# first direction of every walk (a generic angle: no face of a case is parallel to it by design)
_THETA0 = 0.3217505543966422
# relative loosening of the rows while choosing bases (no vertex is then degenerate; the vertices
# themselves are solved from the rows as they are)
_PERTURB = 1e-12
# a basis is primal feasible when no row is violated by more than this (rows of unit norm, the
# scaled variables of order one), dual feasible when no multiplier is below -_DUAL (absolute)
_PRIMAL = 1e-9
_DUAL = 1e-9
# points walked together at most (more are walked in blocks of this many)
_CHUNK = 1024


@dataclass(frozen=True)
class _Reduced:
    """The polytope of one batch of points in the coordinates ``xi = (u~, x~, lambda)``: ``G xi <= h``.

    ``z~ = z0 + T xi`` spans the solutions of the equality rows (``lambda`` over an orthonormal basis
    of the null space of their columns of ``w``); every row is of unit norm (zero rows read
    ``0 <= 1``)."""

    G: np.ndarray  # (N, R, D)
    h: np.ndarray  # (N, R)
    hp: np.ndarray  # (N, R), h loosened by _PERTURB
    z0: np.ndarray  # (N, k)
    T: np.ndarray  # (N, k, D)
    ok: np.ndarray  # (N,) the reduction exists (full row rank of the equality rows' w columns)


def _reduce(cons: Constraints, kernel=None) -> _Reduced:
    """The elimination (:class:`_Reduced`); with ``kernel`` (:mod:`cdpr.polygon._compiled`) one
    point after another in compiled code, the same rows in another orthonormal basis of the null
    space where the SVDs' signs differ. None where it does not apply (fewer than two dimensions)."""
    N, k = cons.N, cons.size
    A, b = cons.A_eq, cons.b_eq
    p = A.shape[1]
    kw = k - 2
    D = 2 + kw - p
    ok = cons.status == "ok"
    if D < 2 or kw < p:
        return None
    if kernel is not None:
        f = [np.ascontiguousarray(a, dtype=float) for a in (A, b, cons.A_ub, cons.b_ub, cons.lower, cons.upper)]
        G, h, z0, T, ok = kernel.reduce_rows(*f, np.ascontiguousarray(ok), _PRIMAL)
        return _Reduced(*_loosened(G, h), z0, T, ok)
    Ay, Aw = A[:, :, :2], A[:, :, 2:]
    if p:
        Uu, S, Vt = np.linalg.svd(Aw)
        ok = ok & (S[:, -1] > 1e-9 * S[:, 0]) & np.all(np.isfinite(S), axis=1)
        Sinv = 1.0 / np.where(S > 0, S, 1.0)
        V = np.swapaxes(Vt, 1, 2)
        pinv = np.einsum("nij,nj,nkj->nik", V[:, :, :p], Sinv, Uu)  # (N, kw, p)
        Z = V[:, :, p:]
        w0 = np.einsum("nij,nj->ni", pinv, b)
        W = -pinv @ Ay
    else:
        Z = np.broadcast_to(np.eye(kw), (N, kw, kw))
        w0 = np.zeros((N, kw))
        W = np.zeros((N, kw, 2))
    T = np.zeros((N, k, D))
    T[:, 0, 0] = T[:, 1, 1] = 1.0
    T[:, 2:, :2] = W
    T[:, 2:, 2:] = Z
    z0 = np.zeros((N, k))
    z0[:, 2:] = w0
    lo, up = cons.lower, cons.upper
    Gs = [cons.A_ub @ T, -T, T]
    hs = [cons.b_ub - np.einsum("nqk,nk->nq", cons.A_ub, z0), z0 - lo, up - z0]
    G = np.concatenate(Gs, axis=1)
    h = np.concatenate(hs, axis=1)
    nrm = np.linalg.norm(G, axis=2)
    # an infinite bound, or a row without the variables (a bound of a column the reduction fixes)
    free = ~np.isfinite(h) | (nrm <= 1e-14 * np.maximum(1.0, np.abs(np.where(np.isfinite(h), h, 0.0))))
    # a row 0 <= h with h < 0 at a point: nothing is admissible there; the LPs say so
    ok &= ~np.any(free & np.isfinite(h) & (h < -_PRIMAL), axis=1)
    nrm = np.where(free, 1.0, nrm)
    G = np.where(free[..., None], 0.0, G / nrm[..., None])
    h = np.where(free, 1.0, h / nrm)
    ok &= np.all(np.isfinite(G), axis=(1, 2)) & np.all(np.isfinite(h), axis=1)
    G = np.where(ok[:, None, None], G, 0.0)
    h = np.where(ok[:, None], h, 1.0)
    used = ~np.all(free | ~ok[:, None], axis=0)
    return _Reduced(*_loosened(G[:, used], h[:, used]), z0, T, ok)


def _loosened(G, h):
    """``(G, h, hp)``: the rows and their right-hand sides loosened by ``_PERTURB`` (relative, by
    a fixed pseudo-random factor in [0.5, 1) per row, so that no vertex is degenerate)."""
    return G, h, h + _PERTURB * (1.0 + np.abs(h)) * _factors(h.shape)


@functools.lru_cache(maxsize=4)
def _factors(shape):
    """The loosening factors of :func:`_loosened` for rows of ``shape`` (the same draw for the same
    shape; kept for the shapes of the last few calls, read-only)."""
    f = np.random.default_rng(12345).uniform(0.5, 1.0, shape)
    f.flags.writeable = False
    return f


def _inv(A):
    """Inverses of a stack of small matrices (n, D, D) by Gauss-Jordan with partial pivoting, all
    at once (a LAPACK call per matrix costs more than the arithmetic at this size); NaN where
    singular to 1e-13 of the matrix's size."""
    n, D, _ = A.shape
    W = np.concatenate([A, np.broadcast_to(np.eye(D), (n, D, D))], axis=2)
    ar = np.arange(n)
    size = np.abs(A).max(axis=(1, 2))
    sing = ~(size > 0)
    for c in range(D):
        p = c + np.argmax(np.abs(W[:, c:, c]), axis=1)
        if np.any(p != c):
            rc, rp = W[ar, c].copy(), W[ar, p].copy()
            W[ar, c], W[ar, p] = rp, rc
        piv = W[:, c, c]
        sing |= ~(np.abs(piv) > 1e-13 * size)
        W[:, c] /= np.where(sing, 1.0, piv)[:, None]
        f = W[:, :, c].copy()
        f[:, c] = 0.0
        W -= f[:, :, None] * W[:, c][:, None, :]
    out = W[:, :, D:]
    out[sing] = np.nan
    return out


def _rows_dot(G, x):
    """``G @ x`` over the last axis for G (n, R, D) and x (n, D), as D broadcast products."""
    out = G[:, :, 0] * x[:, :1]
    for d in range(1, G.shape[2]):
        out += G[:, :, d] * x[:, d:d + 1]
    return out


def _mat_vec(M, x):
    """``M @ x`` for M (n, D, D) and x (n, D)."""
    return _rows_dot(M, x)


def _next_break(M, c):
    """For bases with inverses ``M`` (n, D, D) and unit directions ``c`` (n, 2): whether every
    multiplier is non-negative there (dual feasibility), the angle [rad] through which the
    direction turns counter-clockwise before the first one falls to zero, and its row.

    The multiplier of row ``j`` is ``mu_j = m_j . c`` with ``m_j = M[:2, j]``; it falls to zero at
    the direction ``m_j`` turned by +90 degrees. The first such direction counter-clockwise from
    ``c`` is found by a pseudo-angle (monotone in the angle, no trigonometry), and only its angle
    is computed."""
    m0, m1 = M[:, 0, :], M[:, 1, :]
    c0, c1 = c[:, :1], c[:, 1:]
    size = np.abs(m0) + np.abs(m1)
    # absolute tolerances: the direction is of unit length and the rows too, so a multiplier of
    # -eps loosens the bound on the support by eps times a slack of the polygon's size (relative
    # ones would let an ill-conditioned basis, |M| ~ 1e15, pass with a multiplier of -1e6)
    big = size > 1e-13
    mu = m0 * c0 + m1 * c1
    feas = np.all(~big | (mu >= -_DUAL), axis=1)
    # the end direction e_j = (-m1, m0): its cosine and sine relative to c
    ex, ey = -m1 * c0 + m0 * c1, m1 * c1 + m0 * c0  # e . c and c x e
    # at the end already (rounding, mu ~ 0 and falling): nothing left
    r = np.abs(ex) + np.abs(ey)
    with np.errstate(invalid="ignore", divide="ignore"):
        x = ex / np.where(r > 0, r, 1.0)
    # in [0, 4), 0 at c itself; a multiplier a hair below zero (rounding) counts as zero
    pseudo = np.where(ey >= -1e-13 * r, 1.0 - x, 3.0 + x)
    pseudo = np.where(big, pseudo, np.inf)
    j = np.argmin(pseudo, axis=1)
    ar = np.arange(j.size)
    pj = pseudo[ar, j]
    ang = np.arctan2(ey[ar, j], ex[ar, j])
    ang = np.where(ang < 0, np.where(pj < 1.0, 0.0, ang + 2.0 * np.pi), ang)
    ang = np.where(np.isfinite(pj), ang, np.inf)
    return feas, ang, j


def _walk(red: _Reduced, pts, A0, theta0, max_steps):
    """The parametric walk: from the bases ``A0`` (n, D) of the points ``pts`` (n,), optimal in the
    direction ``theta0`` (n,), turn the direction counter-clockwise through a full turn, one pivot
    per breakpoint (the leaving row the multiplier that reaches zero, the entering one by the ratio
    test in the loosened rows), all points in lockstep.

    Returns the bases visited (n, S, D) with ``count`` (n,), the angles at which each was entered
    (n, S), their vertices ``xi`` from the rows as they are (n, S, D), and ``good`` (n,):
    the walk closed the turn with every basis dual feasible where it was entered and primal
    feasible in the rows as they are (the certificate: every direction has an optimal basis among
    them). The vertex in the rows as they are is ``xi - M (hp_A - h_A)``; its violation of any row
    is at most that shift's norm, the loosening and the loosened rows' own rounding."""
    n = pts.size
    G, hp, h = red.G[pts], red.hp[pts], red.h[pts]
    R, D = G.shape[1], G.shape[2]
    ar = np.arange(n)
    A = A0.copy()
    M = _inv(G[ar[:, None], A])
    fin = np.all(np.isfinite(M), axis=(1, 2))
    M = np.where(fin[:, None, None], M, 0.0)
    dh = hp - h
    xi = _mat_vec(M, hp[ar[:, None], A])
    slack = hp - _rows_dot(G, xi)
    theta = theta0.astype(float).copy()
    turned = np.zeros(n)
    cap = min(max_steps + 1, 24)  # slots for the bases visited; doubled when full
    bases = np.zeros((n, cap, D), dtype=int)
    angles = np.full((n, cap), np.nan)
    verts = np.full((n, cap, D), np.nan)
    count = np.zeros(n, dtype=int)
    good = fin.copy()
    live = fin.copy()
    for step in range(max_steps + 1):
        c = np.stack([np.cos(theta), np.sin(theta)], axis=1)
        feas, left, j = _next_break(M, c)
        shift = _mat_vec(M, dh[ar[:, None], A])
        xi_t = xi - shift
        bound = np.sqrt(np.sum(shift * shift, axis=1)) + (dh - slack).max(axis=1)
        loose = live & ~(bound <= _PRIMAL)
        if loose.any():  # the bound is not enough (an ill-conditioned basis): the rows themselves
            q = np.flatnonzero(loose)
            bound[q] = (_rows_dot(G[q], xi_t[q]) - h[q]).max(axis=1)
        bad = ~feas | ~(bound <= _PRIMAL)
        Lv = np.flatnonzero(live)
        cL = count[Lv]
        if cL.size and cL.max() >= cap:
            bases = np.concatenate([bases, np.zeros((n, cap, D), dtype=int)], axis=1)
            angles = np.concatenate([angles, np.full((n, cap), np.nan)], axis=1)
            verts = np.concatenate([verts, np.full((n, cap, D), np.nan)], axis=1)
            cap *= 2
        bases[Lv, cL] = A[Lv]
        angles[Lv, cL] = theta[Lv]
        verts[Lv, cL] = xi_t[Lv]
        count[Lv] = cL + 1
        done = ~bad & (turned + left >= 2.0 * np.pi)
        good &= ~(live & bad)
        live &= ~(bad | done)
        if step == max_steps:
            good &= ~live
            break
        if not live.any():
            break
        dxi = -M[ar, :, j]  # (n, D): off the leaving row, along the edge
        Gd = _rows_dot(G, dxi)
        Gd[ar[:, None], A] = 0.0
        Gd[ar, A[ar, j]] = -1.0  # the leaving row: G_A dxi = -e_j
        block = Gd > 1e-12 * np.abs(dxi).sum(axis=1)[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(block, np.maximum(slack, 0.0) / Gd, np.inf)
        i = np.argmin(t, axis=1)
        step_t = t[ar, i]
        unb = live & ~np.isfinite(step_t)
        good &= ~unb  # an edge without end: the set is unbounded (the LPs say how)
        live &= ~unb
        ok = live
        step_t = np.where(ok, step_t, 0.0)
        # the pivot: row j of the basis becomes row i; M's columns by the product form
        g = G[ar, i]  # (n, D)
        gm = _rows_dot(np.swapaxes(M, 1, 2), g)  # g @ M, (n, D)
        gj = gm[ar, j]
        ok &= np.abs(gj) > 0
        colj = M[ar, :, j]
        e = np.zeros((n, D))
        e[ar, j] = 1.0
        upd = M - colj[:, :, None] * ((gm - e) / np.where(ok, gj, 1.0)[:, None])[:, None, :]
        M = np.where(ok[:, None, None], upd, M)
        xi = xi + step_t[:, None] * dxi
        slack = slack - step_t[:, None] * Gd
        slack[ar, i] = np.where(ok, 0.0, slack[ar, i])
        A[ok, j[ok]] = i[ok]
        theta = np.where(ok, theta + left, theta)
        turned = np.where(ok, turned + left, turned)
    S = max(int(count.max()) if n else 1, 1)
    return bases[:, :S], angles[:, :S], verts[:, :S], count, good


def _seed_bases(red: _Reduced, cons: Constraints, pts, solver):
    """Bases optimal in the direction ``_THETA0`` at the points ``pts``, from one batched LP: the
    rows active at its solution (a degenerate vertex: the first choice of ``D`` of them that is a
    basis, primal feasible in the loosened rows and dual feasible). Returns (bases (n, D), found (n,),
    the LP statuses (n,))."""
    D = red.G.shape[2]
    base = cons.lp(np.zeros(cons.size))
    d = np.array([np.cos(_THETA0), np.sin(_THETA0)])
    st, z, _ = _supports_full(base, pts, np.tile(d, (pts.size, 1)), solver)
    A = np.zeros((pts.size, D), dtype=int)
    found = np.zeros(pts.size, dtype=bool)
    for r, i in enumerate(pts):
        if st[r] != STATUS_OPTIMAL:
            continue
        T, z0 = red.T[i], red.z0[i]
        xi = np.linalg.lstsq(T, z[r] - z0, rcond=None)[0]
        G, h, hp = red.G[i], red.h[i], red.hp[i]
        slack = h - G @ xi
        cand = np.flatnonzero((slack <= 1e-7) & (np.linalg.norm(G, axis=1) > 0))
        cand = cand[np.argsort(slack[cand], kind="stable")]
        for combo in itertools.islice(itertools.combinations(cand.tolist(), D), 500):
            GA = G[list(combo)]
            if abs(np.linalg.det(GA)) < 1e-10:
                continue
            M = np.linalg.inv(GA)
            x = M @ hp[list(combo)]
            if np.any(G @ x > hp + 1e-13 * (1 + np.abs(hp))):
                continue
            mu = M.T @ np.r_[d, np.zeros(D - 2)]
            if np.any(mu < -_DUAL):
                continue
            A[r], found[r] = combo, True
            break
    return A, found, st


def _ordered_hulls(P, count, tol, Z):
    """Consecutive repeats (within ``tol``, shape (n,)) dropped from the walks' vertex sequences ``P``
    (n, S, 2), the closing repeat of the first one too; returns (hulls (n, C, 2), counts, and the
    rows of ``Z`` (n, S, k) that go with the hulls' vertices)."""
    n, S, _ = P.shape
    prev = np.roll(P, 1, axis=1)
    last = np.take_along_axis(P, np.maximum(count - 1, 0)[:, None, None], axis=1)[:, 0]
    prev[:, 0] = last
    valid = np.arange(S)[None, :] < count[:, None]
    new = valid & (np.max(np.abs(P - prev), axis=2) > tol[:, None])
    # a walk that never moved: one vertex
    none = ~new.any(axis=1) & (count > 0)
    new[none, 0] = True
    c = new.sum(axis=1)
    C = max(int(c.max()) if n else 1, 1)
    order = np.argsort(~new, axis=1, kind="stable")[:, :C]
    H = np.take_along_axis(P, order[:, :, None], axis=1)
    H[np.arange(C)[None, :] >= c[:, None]] = np.nan
    Zh = np.take_along_axis(Z, order[:, :, None], axis=1)
    Zh[np.arange(C)[None, :] >= c[:, None]] = np.nan
    return H, c, Zh


def _walk_polygons(cons: Constraints, red: _Reduced, solver, rtol, stride=256, max_rounds=4):
    """Every point's polygon by the parametric walk where it closes with its certificate.

    A few seed points (every ``stride``-th) start from the basis of one batched LP; every other
    point from a basis of its nearest walked neighbour's walk that is, at the point, primal
    feasible and dual feasible somewhere (``_starts_from_neighbours``); points without one become
    seeds of the next round. Returns the walked points' hulls (scaled) as a list of
    ``(points, hulls, counts, tol)``, the points left to the support LPs, the LPs solved, and the
    points whose seed LP is infeasible (empty: feasibility does not depend on the direction, so
    no support LP is asked about them)."""
    N = cons.N
    D = red.G.shape[2]
    R = red.G.shape[1]
    max_steps = 4 * R + 8
    hulls = []
    lps = 0
    known = np.zeros(N, dtype=bool)
    KB = np.zeros((N, 1, D), dtype=int)  # per walked point its bases (wide intervals only) ...
    KT = np.full((N, 1), np.nan)  # ... and the middle angle of each one's interval
    left_over, empty = [], []
    pending = np.flatnonzero(red.ok)
    for rnd in range(max_rounds):
        if not pending.size:
            break
        A0 = np.zeros((pending.size, D), dtype=int)
        th0 = np.full(pending.size, _THETA0)
        start = np.zeros(pending.size, dtype=bool)
        if known.any():
            start, A0, th0 = _starts_from_neighbours(red, pending, np.flatnonzero(known), KB, KT)
        if rnd == max_rounds - 1 or not known.any():
            # seeds: every stride-th point of each run of points without a start, and its last one
            wait = pending[~start]
            runs = np.split(wait, np.flatnonzero(np.diff(wait) > 1) + 1) if wait.size else []
            seeds = np.unique(np.concatenate([np.r_[r[::stride], r[-1]] for r in runs])) if runs else wait
            if rnd == max_rounds - 1:
                seeds = wait
        else:
            # points without a start next to one that has none either: seeds in the middle of each run
            wait = pending[~start]
            runs = np.split(wait, np.flatnonzero(np.diff(wait) > 1) + 1) if wait.size else []
            seeds = np.array([r[r.size // 2] for r in runs], dtype=int)
        is_seed = np.isin(pending, seeds) & ~start
        sp = pending[is_seed]
        if sp.size:
            As, found, st = _seed_bases(red, cons, sp, solver)
            lps += sp.size
            A0[is_seed], start[is_seed] = As, found
            infeasible = st == STATUS_INFEASIBLE
            empty.append(sp[infeasible])
            left_over.append(sp[~found & ~infeasible])
        pts = pending[start]
        nxt = pending[~start & ~is_seed]
        if pts.size:
            bases, angles, XI, count, good = _walk(red, pts, A0[start], th0[start], max_steps)
            P = XI[..., :2]
            # the whole solution z~ = z0 + T xi of every vertex (tensions, torques)
            Z = red.z0[pts][:, None, :] + np.einsum("nkd,nsd->nsk", red.T[pts], XI)
            size = np.nanmax(np.abs(P), axis=(1, 2))
            tol = rtol * np.maximum(np.where(np.isfinite(size), size, 0.0), 1e-9)
            H, c, Zh = _ordered_hulls(P, count, tol, Z)
            g = np.flatnonzero(good)
            hulls.append((pts[g], H[g], c[g], tol[g], Zh[g]))
            # the walks' bases and the middle angles of their intervals, for the neighbours
            S = angles.shape[1]
            a = angles[g]
            cg = count[g]
            J = np.arange(S)[None, :]
            nxt_a = np.where(J + 1 < cg[:, None], np.roll(a, -1, axis=1), a[:, :1] + 2.0 * np.pi)
            mid = np.where((J < cg[:, None]) & (nxt_a - a > 1e-9), 0.5 * (a + nxt_a), np.nan)
            if S > KB.shape[1]:
                KB = np.concatenate([KB, np.zeros((N, S - KB.shape[1], D), dtype=int)], axis=1)
                KT = np.concatenate([KT, np.full((N, S - KT.shape[1]), np.nan)], axis=1)
            KB[pts[g], :S], KT[pts[g], :S] = bases[g], mid
            KT[pts[g], S:] = np.nan
            known[pts[g]] = True
            bad = pts[~good]
            # a failed walk from a seed's LP basis goes to the LPs; elsewhere it waits for a seed
            left_over.append(bad[np.isin(bad, sp)])
            nxt = np.union1d(nxt, bad[~np.isin(bad, sp)])
        pending = nxt
    left_over.append(pending)
    return hulls, np.unique(np.concatenate(left_over)), lps, np.concatenate(empty or [np.zeros(0, dtype=int)])


def _starts_from_neighbours(red: _Reduced, pending, keys, KB, KT):
    """Start bases of the points ``pending`` from the walks of their nearest walked neighbours
    ``keys`` (bases ``KB``, middle angles ``KT`` of their intervals, NaN-padded): the first basis
    of the nearer neighbour's, then of the other one's, that is, at the point, primal feasible in
    the loosened rows and dual feasible at that angle (tried one slot at a time, for the points
    still without one)."""
    n = pending.size
    D = KB.shape[2]
    S = KB.shape[1]
    pos = np.searchsorted(keys, pending)
    nb = np.stack([keys[np.maximum(pos - 1, 0)], keys[np.minimum(pos, keys.size - 1)]], axis=1)  # (n, 2)
    far = np.abs(nb[:, 0] - pending) > np.abs(nb[:, 1] - pending)
    nb[far] = nb[far][:, ::-1]
    cb = KB[nb].reshape(n, 2 * S, D)
    ct = KT[nb].reshape(n, 2 * S)
    start = np.zeros(n, dtype=bool)
    A0 = np.zeros((n, D), dtype=int)
    th0 = np.full(n, _THETA0)
    for slot in range(2 * S):
        r = np.flatnonzero(~start & np.isfinite(ct[:, slot]))
        if not r.size:
            if start.all():
                break
            continue
        B, th = cb[r, slot], ct[r, slot]
        pts = pending[r]
        ar = np.arange(r.size)[:, None]
        G = red.G[pts]
        with np.errstate(all="ignore"):
            M = _inv(G[ar, B])
            fin = np.all(np.isfinite(M), axis=(1, 2))
            M = np.where(fin[:, None, None], M, 0.0)
            hp = red.hp[pts]
            xi = _mat_vec(M, hp[ar, B])
            viol = _rows_dot(G, xi) - hp
        feas, _, _ = _next_break(M, np.stack([np.cos(th), np.sin(th)], axis=1))
        ok = fin & (viol.max(axis=1) <= 1e-13) & feas
        r = r[ok]
        start[r] = True
        A0[r], th0[r] = B[ok], th[ok]
    return start, A0, th0
