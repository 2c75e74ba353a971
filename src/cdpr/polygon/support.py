"""The support-LP projection, kept as the fallback of the parametric walk: supports in ``+u, +x,
-u, -x``, then every edge refined by a support query in its outward normal until none moves (each
round one batched LP, :func:`cdpr.solvers.solve`); the support queries themselves also give the
walk its starting bases.
"""

from __future__ import annotations

import numpy as np

from ..formulation import Constraints, solve_feasible
from ..solvers import STATUS_INFEASIBLE, STATUS_OPTIMAL, STATUS_UNBOUNDED, LinearProgram
from .hull import _START, _assemble, _edges
from .result import Polygons


def _supports_full(base: LinearProgram, points, dirs, solver):
    """Support queries: maximise ``dirs . (u~, x~)``; statuses, whole solutions and values."""
    lp = base[points]
    c = np.zeros_like(lp.c)
    c[:, :2] = dirs
    sol = solve_feasible(LinearProgram(c, lp.A_eq, lp.b_eq, lp.A_ub, lp.b_ub, lp.lower, lp.upper), solver)
    return sol.status, sol.x, sol.objective


def _supports(base: LinearProgram, points, dirs, solver):
    """Support queries: maximise ``dirs . (u~, x~)`` over the polytope of each of ``points``."""
    lp = base[points]
    c = np.zeros_like(lp.c)
    c[:, :2] = dirs
    sol = solve_feasible(LinearProgram(c, lp.A_eq, lp.b_eq, lp.A_ub, lp.b_ub, lp.lower, lp.upper), solver)
    return sol.status, sol.x[:, :2], sol.objective


def _lp_polygons(cons: Constraints, *, solver: str | None = "fast", rtol: float = 1e-10,
                 max_rounds: int = 64) -> Polygons:
    """:func:`cdpr.polygon.admissible_polygons` by support LPs alone, refined edge by edge: the
    walk's fallback, and the previous method (kept for the benchmarks' comparison).

    ``cons`` and ``solver`` are those of :func:`~cdpr.polygon.admissible_polygons` (here ``solver``
    is the backend of every support query). An edge is a face once no support point lies beyond it
    by more than ``rtol`` of the polygon's size (in the scaled ``(u~, x~)``); ``max_rounds`` bounds
    the refinement rounds (never reached: a polygon has finitely many vertices). Returns
    :class:`~cdpr.polygon.Polygons`.
    """
    N, k = cons.N, cons.size
    su, sx = float(cons.scale[0]), float(cons.scale[1])
    status = np.array(cons.status, dtype=object)
    idx = np.flatnonzero(cons.status == "ok")
    base = cons.lp(np.zeros(k))
    lps = 0
    V = np.full((N, 4, 2), np.nan)
    cnt = np.zeros(N, dtype=int)
    rounds = 0
    if idx.size:
        st, pts, _ = _supports(base, np.repeat(idx, 4), np.tile(_START, (idx.size, 1)), solver)
        lps += st.size
        st, pts = st.reshape(-1, 4), pts.reshape(-1, 4, 2)
        empty = np.any(st == STATUS_INFEASIBLE, axis=1) | np.any(~np.isin(st, (STATUS_OPTIMAL, STATUS_UNBOUNDED)),
                                                                 axis=1)
        unb = ~empty & np.any(st == STATUS_UNBOUNDED, axis=1)
        status[idx[empty]] = "empty"
        status[idx[unb]] = "unbounded"
        good = ~empty & ~unb
        g = idx[good]
        P = pts[good]
        size = np.max(np.abs(P), axis=(1, 2))
        # (a set smaller than 1e-9 of the formulation's units of u and x is a point)
        tol = rtol * np.maximum(size, 1e-9)
        # drop repeated supports (a vertex extreme in two of the four directions)
        far = lambda a, b: np.max(np.abs(a - b), axis=-1) > tol  # noqa: E731
        keep = np.ones((g.size, 4), dtype=bool)
        keep[:, 1] = far(P[:, 1], P[:, 0])
        keep[:, 2] = far(P[:, 2], P[:, 1]) & far(P[:, 2], P[:, 0])
        keep[:, 3] = far(P[:, 3], P[:, 2]) & far(P[:, 3], P[:, 0])
        order = np.argsort(~keep, axis=1, kind="stable")
        P = np.take_along_axis(P, order[:, :, None], axis=1)
        c_g = keep.sum(axis=1)
        P[np.arange(4)[None, :] >= c_g[:, None]] = np.nan
        Vg, c_g, rounds, n_lp = _refine(base, g, P, c_g, tol, solver, max_rounds)
        lps += n_lp
        V, cnt, _ = _assemble(N, status, g, Vg, c_g, tol, rtol)
    edges, ecount = _edges(V, cnt, status, su, sx)
    return Polygons(V * np.array([su, sx]), cnt, edges, ecount, status.astype(str), lps, rounds)


def _refine(base, g, P, cnt, tol, solver, max_rounds):
    """Refine every edge of the hulls ``P`` (G, C, 2) by support queries until none moves."""
    G = g.size
    C = P.shape[1]
    done = np.zeros((G, C), dtype=bool)
    rounds = lps = 0
    for _ in range(max_rounds):
        J = np.arange(C)
        valid = J[None, :] < cnt[:, None]
        pend = valid & ~done & (cnt[:, None] >= 2)
        if not pend.any():
            break
        rounds += 1
        gi, gj = np.nonzero(pend)
        a = P[gi, gj]
        b = P[gi, (gj + 1) % cnt[gi]]
        e = b - a
        L = np.linalg.norm(e, axis=1)
        # an edge no longer than rounding has no normal to ask about: it is done
        short = ~(L > 1e-3 * tol[gi])
        done[gi[short], gj[short]] = True
        if short.all():
            continue
        gi, gj, a, b, e, L = gi[~short], gj[~short], a[~short], b[~short], e[~short], L[~short]
        n = np.stack([e[:, 1], -e[:, 0]], axis=1) / L[:, None]
        st, p, h = _supports(base, g[gi], n, solver)
        lps += st.size
        t = tol[gi]
        far = (np.max(np.abs(p - a), axis=1) > t) & (np.max(np.abs(p - b), axis=1) > t)
        moved = (st == STATUS_OPTIMAL) & (h - np.einsum("bk,bk->b", n, a) > t) & far
        ins = np.zeros((G, C), dtype=int)
        ins[gi[moved], gj[moved]] = 1
        pos = J[None, :] + np.cumsum(ins, axis=1) - ins
        new_cnt = cnt + ins.sum(axis=1)
        C2 = int(new_cnt.max())
        P2 = np.full((G, C2, 2), np.nan)
        done2 = np.zeros((G, C2), dtype=bool)
        r, c = np.nonzero(valid)
        P2[r, pos[r, c]] = P[r, c]
        done2[r, pos[r, c]] = done[r, c]
        still = ~moved
        done2[gi[still], pos[gi[still], gj[still]]] = True
        P2[gi[moved], pos[gi[moved], gj[moved]] + 1] = p[moved]
        P, done, cnt, C = P2, done2, new_cnt, C2
    return P, cnt, rounds, lps
