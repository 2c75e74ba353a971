r"""The exact admissible set of (path acceleration, squared speed) at every point of a path, as polygons.

At a point of a path the cables and motors allow a convex polygon of ``(u, x) = (s_ddot,
s_dot^2)``: the projection onto ``(u, x)`` of the polytope of ``(u, x, tensions[, torques])`` that
:mod:`cdpr.formulation` describes. The time-optimal motion (:mod:`cdpr.time_optimal`) and the
exact law check (:mod:`cdpr.law_check`) only ask small questions of that set (the range of ``u``
at a speed, the largest speed, a ray from rest), which are closed forms over its edges once the
polygon is known.

The projection is computed exactly with finitely many LPs, all points at once. The supports in
``+u, +x, -u, -x`` give up to four vertices in counter-clockwise order; then every edge whose
outward normal has not been queried is refined by a support query in that normal: a support point
beyond the edge's line (by more than ``rtol`` of the polygon's size) becomes a new vertex between
the edge's ends, otherwise the edge is a face of the projection. Each round is one batched LP over
every pending edge of every point (:func:`cdpr.solvers.solve`, the fast backend by default). The
hull of support points is inside the projection, and once every edge is a face they are equal, so
the support function of the result is that of the projection to the solver's precision
(``tests/test_polygon.py`` compares it with HiGHS in random directions). A polygon has at most
as many vertices as the polytope, so the refinement ends; a point takes about ``2 V`` LPs for
``V`` vertices.

The LPs are over the formulation's scaled ``(u~, x~)`` (``u = scale_u u~``), where both are of
order one, and the results are physical.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .formulation import Constraints, solve_feasible
from .solvers import STATUS_INFEASIBLE, STATUS_OPTIMAL, STATUS_UNBOUNDED, LinearProgram

__all__ = ["Polygons", "admissible_polygons", "POLYGON_STATUSES"]

#: ``'ok'`` a polygon with area; ``'empty'`` no admissible (u, x) at all (not even held at rest);
#: ``'unbounded'`` the set has no upper bound in ``x`` (or no bound in ``u``): no motor speed
#: limit and nothing else bounding the speed there; ``'segment'`` and ``'point'`` degenerate sets
#: (area below ``rtol`` of the squared size); or the pose status of a point that is not ``'ok'``.
POLYGON_STATUSES = ("ok", "empty", "unbounded", "segment", "point")

# the supports that start every polygon, counter-clockwise: +u, +x, -u, -x
_START = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])


@dataclass(frozen=True)
class Polygons:
    r"""The admissible ``(u, x)`` polygon at each of N points.

    Attributes
    ----------
    vertices : ndarray, shape (N, V, 2)
        Vertices ``(u, x)`` [unit/s^2, unit^2/s^2], counter-clockwise, NaN-padded beyond ``count``.
    count : ndarray of int, shape (N,)
        Vertices per point (0 when ``'empty'``, ``'unbounded'`` or a bad pose; 2 for a segment,
        1 for a point).
    edges : ndarray, shape (N, E, 3)
        Half-planes ``(a, b, c)``: the polygon is ``{a u + b x <= c}`` over the first
        ``edge_count`` rows; padding rows are ``(0, 0, 1)`` (always true). An ``'empty'`` point has
        the one row ``(0, 0, -1)`` (never true); a segment its line both ways and its two end
        caps; a point four rows.
    edge_count : ndarray of int, shape (N,)
    status : ndarray of str, shape (N,)
        One of :data:`POLYGON_STATUSES`, or the pose status of a point that is not ``'ok'``.
    lps : int
        LPs solved.
    rounds : int
        Batched refinement rounds.
    """

    vertices: np.ndarray
    count: np.ndarray
    edges: np.ndarray
    edge_count: np.ndarray
    status: np.ndarray
    lps: int
    rounds: int

    @property
    def N(self) -> int:
        return self.count.size

    @property
    def bounded(self) -> np.ndarray:
        """Points whose set is known exactly: a polygon, a segment, a point or empty, shape (N,)."""
        return np.isin(self.status, ("ok", "segment", "point", "empty"))

    def subset(self, sel) -> "Polygons":
        """The polygons of the points at the indices or mask ``sel``."""
        sel = np.atleast_1d(np.arange(self.N)[sel])
        return Polygons(self.vertices[sel], self.count[sel], self.edges[sel], self.edge_count[sel],
                        self.status[sel], self.lps, self.rounds)

    def support(self, direction) -> np.ndarray:
        """``max d . (u, x)`` over each polygon, shape (N,) (NaN where there is no vertex).

        Parameters
        ----------
        direction : array_like, shape (2,) or (N, 2)
            Physical direction ``(d_u, d_x)``.
        """
        d = np.broadcast_to(np.asarray(direction, dtype=float), (self.N, 2))
        val = np.einsum("nvk,nk->nv", self.vertices, d)
        val = np.where(np.isnan(val), -np.inf, val)
        out = val.max(axis=1) if val.shape[1] else np.full(self.N, -np.inf)
        return np.where(self.count > 0, out, np.nan)

    def x_max(self) -> np.ndarray:
        """The largest squared speed of each polygon [unit^2/s^2], shape (N,) (NaN where none)."""
        return self.support([0.0, 1.0])

    def u_range(self, x) -> tuple[np.ndarray, np.ndarray]:
        """The interval of ``u`` at squared speed ``x`` in each polygon.

        Parameters
        ----------
        x : array_like, shape (N,) or scalar
            Squared path speed [unit^2/s^2].

        Returns
        -------
        lo, hi : ndarray, shape (N,)
            Bounds [unit/s^2]; both NaN where no ``u`` is admissible at that speed.
        """
        x = np.broadcast_to(np.asarray(x, dtype=float), (self.N,))
        return _interval(self, x, along=0)

    def x_range(self, u) -> tuple[np.ndarray, np.ndarray]:
        """The interval of ``x`` at path acceleration ``u`` in each polygon (NaN where none)."""
        u = np.broadcast_to(np.asarray(u, dtype=float), (self.N,))
        return _interval(self, u, along=1)

    def ray(self, direction) -> np.ndarray:
        """The largest ``w >= 0`` with ``w d`` in each polygon, shape (N,) (``inf`` if none
        bounds it; 0 where the origin itself is outside).

        Parameters
        ----------
        direction : array_like, shape (2,) or (N, 2)
            Physical ``(u, x)`` of the ray at ``w = 1``.
        """
        d = np.broadcast_to(np.asarray(direction, dtype=float), (self.N, 2))
        a, b, c = self.edges[..., 0], self.edges[..., 1], self.edges[..., 2]
        coef = a * d[:, :1] + b * d[:, 1:]
        with np.errstate(divide="ignore", invalid="ignore"):
            lim = np.where(coef > 0, np.maximum(c, 0.0) / np.where(coef > 0, coef, 1.0), np.inf)
        w = lim.min(axis=1) if lim.shape[1] else np.full(self.N, np.inf)
        # the origin outside: a row violated at w = 0 by more than rounding
        scale = np.abs(self.edges[..., :2]).max(axis=2) * np.nanmax(np.abs(self.vertices), axis=(1, 2),
                                                                       initial=0.0)[:, None]
        out = np.any(c < -1e-9 * np.maximum(scale, 1e-300), axis=1)
        return np.where(out, 0.0, w)

    def to_dict(self) -> dict:
        return {"status": self.status, "count": self.count, "vertices": self.vertices,
                "edges": self.edges, "edge_count": self.edge_count}

    def plot(self, i: int = 0, ax=None):
        """Draw the polygon of point ``i`` in the ``(u, x)`` plane; returns the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            ax = plt.figure().add_subplot()
        n = int(self.count[i])
        if n:
            V = self.vertices[i, :n]
            V = np.vstack([V, V[:1]])
            ax.plot(V[:, 0], V[:, 1], "-o", ms=3)
        ax.set_xlabel("path acceleration u")
        ax.set_ylabel("squared path speed x")
        ax.set_title(f"admissible (u, x), point {i}: {self.status[i]}")
        return ax


def _interval(poly, t, along):
    """Range of the ``along`` coordinate (0: u, 1: x) at the other one fixed to ``t``, per point.

    A row is violated when by more than 1e-12 of its terms over the polygon (a vertex found a
    hair off an axis leaves the row ``x >= 0`` at ``-1e-17``), and bounds crossed by less than
    that are a vertex.
    """
    edges = poly.edges
    p = edges[..., along]
    q = edges[..., 1 - along]
    rhs = edges[..., 2] - q * t[:, None]
    size = np.nanmax(np.abs(poly.vertices), axis=1, initial=0.0)  # (N, 2)
    tol = 1e-12 * (np.abs(edges[..., 0]) * size[:, :1] + np.abs(edges[..., 1]) * size[:, 1:])
    with np.errstate(divide="ignore", invalid="ignore"):
        r = rhs / np.where(p != 0, p, 1.0)
        hi = np.where(p > 0, r, np.inf).min(axis=1, initial=np.inf)
        lo = np.where(p < 0, r, -np.inf).max(axis=1, initial=-np.inf)
    bad = np.any((p == 0) & (rhs < -tol), axis=1) | (lo > hi + 1e-12 * size[:, along])
    return np.where(bad, np.nan, np.minimum(lo, hi)), np.where(bad, np.nan, hi)


# ------------------------------------------------------------------------------ the projection
def _supports(base: LinearProgram, points, dirs, solver):
    """Support queries: maximise ``dirs . (u~, x~)`` over the polytope of each of ``points``."""
    lp = base[points]
    c = np.zeros_like(lp.c)
    c[:, :2] = dirs
    sol = solve_feasible(LinearProgram(c, lp.A_eq, lp.b_eq, lp.A_ub, lp.b_ub, lp.lower, lp.upper), solver)
    return sol.status, sol.x[:, :2], sol.objective


def admissible_polygons(cons: Constraints, *, solver: str | None = "fast", rtol: float = 1e-10,
                        max_rounds: int = 64) -> Polygons:
    """The exact admissible ``(u, x)`` polygon at every point of ``cons``.

    Parameters
    ----------
    cons : cdpr.formulation.Constraints
        The constraints at N points (either model).
    solver : {'fast', 'reference'}, optional
        LP backend of the support queries.
    rtol : float
        An edge is a face once no support point lies beyond it by more than ``rtol`` of the
        polygon's size (in the scaled ``(u~, x~)``).
    max_rounds : int
        Safety bound on the refinement rounds (never reached: a polygon has finitely many vertices).

    Returns
    -------
    Polygons
    """
    N, k = cons.N, cons.size
    su, sx = float(cons.scale[0]), float(cons.scale[1])
    status = np.array(cons.status, dtype=object)
    status[status == "ok"] = "ok"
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
        Vg, c_g = _strictly_convex(Vg, c_g, tol)
        V = np.full((N, Vg.shape[1], 2), np.nan)
        V[g], cnt[g] = Vg, c_g
        status[g] = "ok"
        # degenerate sets
        area, ext = _area(Vg, c_g), np.nanmax(np.abs(Vg - np.nanmean(Vg, axis=1, keepdims=True)), axis=(1, 2))
        point = (c_g <= 1) | (ext <= tol)
        segment = ~point & (np.abs(area) <= 1e3 * rtol * np.maximum(ext, 1e-300) ** 2)
        status[g[point]] = "point"
        status[g[segment]] = "segment"
        for j in np.flatnonzero(point | segment):
            i = g[j]
            W = Vg[j, : c_g[j]]
            if point[j]:
                V[i, 0], V[i, 1:] = W.mean(axis=0), np.nan
                cnt[i] = 1
            else:
                d2 = np.sum((W[:, None] - W[None]) ** 2, axis=2)
                a, b = np.unravel_index(np.argmax(d2), d2.shape)
                V[i, 0], V[i, 1], V[i, 2:] = W[a], W[b], np.nan
                cnt[i] = 2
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


def _strictly_convex(P, cnt, tol):
    """Drop every vertex within ``tol`` of the chord of its neighbours (or inside it).

    Support points found a hair off a face (``x = -1e-12`` on ``x >= 0``) would otherwise leave
    vertices almost on top of each other, and the line through two of them can cut the polygon
    by far more than their error."""
    P = P.copy()
    cnt = cnt.copy()
    for j in range(cnt.size):
        n = int(cnt[j])
        if n < 3:
            continue
        W = [tuple(w) for w in P[j, :n]]
        t = float(tol[j])
        changed = True
        while changed and len(W) >= 3:
            changed = False
            for i in range(len(W)):
                (ax, ay), (bx, by), (cx, cy) = W[i - 1], W[i], W[(i + 1) % len(W)]
                ex, ey = cx - ax, cy - ay
                L = (ex * ex + ey * ey) ** 0.5
                # outward distance of b from the chord a -> c (counter-clockwise: to its right)
                dist = ((bx - ax) * ey - (by - ay) * ex) / L if L > 0 else 0.0
                if dist <= t:
                    del W[i]
                    changed = True
                    break
        P[j] = np.nan
        P[j, : len(W)] = W
        cnt[j] = len(W)
    return P, cnt


def _area(P, cnt):
    """Signed (shoelace) area of each hull (G, C, 2), its first ``cnt`` vertices."""
    C = P.shape[1]
    J = np.arange(C)
    nxt = np.where(J[None, :] + 1 < cnt[:, None], J[None, :] + 1, 0)
    Q = np.take_along_axis(P, nxt[:, :, None], axis=1)
    cr = P[..., 0] * Q[..., 1] - P[..., 1] * Q[..., 0]
    return 0.5 * np.where(J[None, :] < cnt[:, None], cr, 0.0).sum(axis=1)


def _edges(V, cnt, status, su, sx):
    """Half-planes (physical) of the hulls ``V`` (scaled), padded with ``(0, 0, 1)``."""
    N, C = cnt.size, V.shape[1]
    E = max(C, 4, 1)
    edges = np.zeros((N, E, 3))
    edges[..., 2] = 1.0
    ecount = np.zeros(N, dtype=int)
    J = np.arange(C)
    ok = status == "ok"
    if ok.any() and C:
        c_ok = cnt[ok]
        A = V[ok]
        nxt = np.where(J[None, :] + 1 < c_ok[:, None], J[None, :] + 1, 0)
        B = np.take_along_axis(A, nxt[:, :, None], axis=1)
        e = B - A
        n = np.stack([e[..., 1], -e[..., 0]], axis=-1)
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        # an edge within 1e-9 of an axis (the bounds x >= 0, x <= cap^2, found up to rounding) is on it
        n = np.where(np.abs(n) <= 1e-9, 0.0, n)
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        mid = 0.5 * (A + B)
        rows = np.concatenate([n, np.einsum("nck,nck->nc", n, mid)[..., None]], axis=-1)
        valid = J[None, :] < c_ok[:, None]
        rows[~valid] = (0.0, 0.0, 1.0)
        edges[ok, :C] = rows
        ecount[ok] = c_ok
    for i in np.flatnonzero((status == "segment") | (status == "point")):
        if status[i] == "point":
            p = V[i, 0]
            dirs = _START
            rows = np.concatenate([dirs, (dirs @ p)[:, None]], axis=1)
        else:
            A, B = V[i, 0], V[i, 1]
            e = (B - A) / np.linalg.norm(B - A)
            n = np.array([e[1], -e[0]])
            rows = np.array([[*n, n @ A], [*(-n), -(n @ A)], [*e, e @ B], [*(-e), -(e @ A)]])
        edges[i, :4] = rows
        ecount[i] = 4
    emp = status == "empty"
    edges[emp, 0] = (0.0, 0.0, -1.0)
    ecount[emp] = 1
    # physical: n~ . (u / su, x / sx) <= c
    edges[..., 0] /= su
    edges[..., 1] /= sx
    return edges, ecount
