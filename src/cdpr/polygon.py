r"""The exact admissible set of (path acceleration, squared speed) at every point of a path, as polygons.

At a point of a path the cables and motors allow a convex polygon of ``(u, x) = (s_ddot,
s_dot^2)``: the projection onto ``(u, x)`` of the polytope of ``(u, x, tensions[, torques])`` that
:mod:`cdpr.formulation` describes. The time-optimal motion (:mod:`cdpr.time_optimal`) and the
exact law check (:mod:`cdpr.law_check`) only ask small questions of that set (the range of ``u``
at a speed, the largest speed, a ray from rest), which are closed forms over its edges once the
polygon is known.

The projection is computed exactly by a parametric walk of optimal bases, all points in
lockstep. The equality rows are eliminated first (``z~ = z0 + T xi`` over ``xi = (u~, x~,
lambda)``, ``lambda`` on an orthonormal basis of their null space), leaving ``G xi <= h`` in
``D = 2 + (unknowns - equations)`` dimensions with rows of unit norm. A basis (``D`` rows held
tight) is optimal for the direction ``c = (cos t, sin t, 0...)`` while its multipliers
``mu = G_B^{-T} c``, linear in ``c``, are non-negative: an interval of angles. The walk starts
from a basis optimal in one direction and turns the direction counter-clockwise through a full
turn; at the end of each basis' interval one multiplier reaches zero, its row leaves, and the
ratio test along the edge that opens picks the row that enters (one pivot, the basis inverse
updated in product form). Each basis visited gives one vertex, in counter-clockwise order, about
``V + 4`` pivots a point. Ties are broken by choosing the pivots in rows loosened by 1e-12 (no
vertex is then degenerate); the vertices are solved from the rows as they are.

The result carries its own certificate: every basis is primal feasible (its vertex violates no
row by more than 1e-9) and dual feasible where it was entered, and the intervals chain through
the whole turn, so every direction has an optimal basis among them, and the support function of
the polygon is that of the projection (LP duality), to those tolerances. A point whose walk fails
the certificate (an ill-conditioned basis, an edge without end: no bound on ``x``) or a point the
elimination does not apply to (dependent equality rows) is computed by the
support LPs instead: supports in ``+u, +x, -u, -x``, then every edge refined by a support query in
its outward normal until none moves (each round one batched LP, :func:`cdpr.solvers.solve`).

Starting bases cost one batched LP at a few seed points (one every 256 points of a run); every
other point starts from a basis of its nearest walked neighbour that is, at the point, primal
feasible and dual feasible at the middle of its interval there (consecutive points of a path have
nearly the same polygon), and a point without one becomes a seed of the next round.
``tests/test_polygon.py`` compares the support function with HiGHS in random directions, on the
case study and on random robots of every motion type with gravity and speed limits.

The work is over the formulation's scaled ``(u~, x~)`` (``u = scale_u u~``), where both are of
order one, and the results are physical. Each vertex also carries a whole solution ``z`` of the
constraints (:attr:`Polygons.solutions`): the tensions (and torques) that give it.
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass

import numpy as np

from .formulation import Constraints, solve_feasible
from .solvers import STATUS_INFEASIBLE, STATUS_OPTIMAL, STATUS_UNBOUNDED, LinearProgram

__all__ = ["Polygons", "admissible_polygons", "admissible_polygons_of", "POLYGON_STATUSES"]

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
        Batched refinement rounds of the support LPs (0 where the walk found every polygon).
    solutions : ndarray, shape (N, V, k), optional
        A whole physical solution ``z = [u, x, tensions(, torques)]`` of the constraints at each
        vertex (its ``u, x`` the vertex's): the tensions that give it. NaN where not known (a
        point left to the support LPs, a degenerate set); ``None`` when none is.
    """

    vertices: np.ndarray
    count: np.ndarray
    edges: np.ndarray
    edge_count: np.ndarray
    status: np.ndarray
    lps: int
    rounds: int
    solutions: np.ndarray | None = None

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
                        self.status[sel], self.lps, self.rounds,
                        None if self.solutions is None else self.solutions[sel])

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
        V, cnt, _ = _assemble(N, status, g, Vg, c_g, tol, rtol)
    edges, ecount = _edges(V, cnt, status, su, sx)
    return Polygons(V * np.array([su, sx]), cnt, edges, ecount, status.astype(str), lps, rounds)


def _assemble(N, status, g, Vg, c_g, tol, rtol, Zg=None):
    """The hulls ``Vg`` (G, C, 2) of the points ``g`` (scaled, counter-clockwise) as the vertex
    arrays of all N points, near-collinear vertices dropped and degenerate sets classified
    (``status`` updated in place); with ``Zg`` (G, C, k), the solutions that go with the vertices
    (NaN for degenerate sets), returned third."""
    cnt = np.zeros(N, dtype=int)
    Vg, c_g, Zg = _strictly_convex(Vg, c_g, tol, Zg)
    V = np.full((N, max(Vg.shape[1], 1), 2), np.nan)
    V[g, : Vg.shape[1]], cnt[g] = Vg, c_g
    Z = None
    if Zg is not None:
        Z = np.full((N, V.shape[1], Zg.shape[2]), np.nan)
        Z[g, : Zg.shape[1]] = Zg
    status[g] = "ok"
    if not g.size:
        return V, cnt, Z
    # degenerate sets
    area = _area(Vg, c_g)
    with np.errstate(invalid="ignore"):
        ext = np.nanmax(np.abs(Vg - np.nanmean(Vg, axis=1, keepdims=True)), axis=(1, 2))
    point = (c_g <= 1) | (ext <= tol)
    segment = ~point & (np.abs(area) <= 1e3 * rtol * np.maximum(ext, 1e-300) ** 2)
    status[g[point]] = "point"
    status[g[segment]] = "segment"
    for j in np.flatnonzero(point | segment):
        i = g[j]
        if Z is not None:
            Z[i] = np.nan
        W = Vg[j, : c_g[j]]
        if point[j]:
            V[i, 0], V[i, 1:] = W.mean(axis=0), np.nan
            cnt[i] = 1
        else:
            d2 = np.sum((W[:, None] - W[None]) ** 2, axis=2)
            a, b = np.unravel_index(np.argmax(d2), d2.shape)
            V[i, 0], V[i, 1], V[i, 2:] = W[a], W[b], np.nan
            cnt[i] = 2
    return V, cnt, Z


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


def _strictly_convex(P, cnt, tol, Z=None):
    """Drop every vertex within ``tol`` of the chord of its neighbours (or inside it).

    Support points found a hair off a face (``x = -1e-12`` on ``x >= 0``) would otherwise leave
    vertices almost on top of each other, and the line through two of them can cut the polygon
    by far more than their error. All hulls at once: each round drops the first vertex of every run
    of such vertices (the vertices of a straight edge that the walk passes on its way along it).
    """
    P = P.copy()
    cnt = cnt.copy()
    G, C = cnt.size, P.shape[1]
    if not G or not C:
        return P, cnt, Z
    slot = np.broadcast_to(np.arange(C), (G, C)).copy()  # where each vertex came from
    J = np.arange(C)[None, :]
    t = np.asarray(tol, dtype=float)
    act = np.flatnonzero(cnt >= 3)  # the hulls that may still lose a vertex
    for _ in range(C):
        if not act.size:
            break
        Pa, ca = P[act], cnt[act]
        valid = J < ca[:, None]
        c_ = np.maximum(ca, 1)[:, None]
        Ap = np.take_along_axis(Pa, ((J - 1) % c_)[:, :, None], axis=1)
        Cn = np.take_along_axis(Pa, ((J + 1) % c_)[:, :, None], axis=1)
        ex, ey = Cn[..., 0] - Ap[..., 0], Cn[..., 1] - Ap[..., 1]
        L = np.hypot(ex, ey)
        with np.errstate(invalid="ignore", divide="ignore"):
            # outward distance of a vertex from the chord of its neighbours (to its right)
            dist = np.where(L > 0, ((Pa[..., 0] - Ap[..., 0]) * ey - (Pa[..., 1] - Ap[..., 1]) * ex)
                            / np.where(L > 0, L, 1.0), 0.0)
        dist = np.where(valid, dist, np.inf)
        gone = dist <= t[act][:, None]
        # the first of each run of such vertices (two close ones would each lie on the chord
        # through the other: only one goes a round), and never below 2 vertices
        prev = np.take_along_axis(gone, (J - 1) % c_, axis=1)
        first = J == np.argmax(gone, axis=1)[:, None]
        every = (gone | ~valid).all(axis=1)[:, None]
        gone &= ~prev | (every & first)
        gone &= (ca - gone.sum(axis=1) >= 2)[:, None] | first
        drop = gone.any(axis=1)
        if not drop.any():
            break
        g = act[drop]
        keep = ~gone[drop] & valid[drop]
        order = np.argsort(~keep, axis=1, kind="stable")
        nk = keep.sum(axis=1)
        tail = np.arange(C)[None, :] >= nk[:, None]
        Q = np.take_along_axis(P[g], order[:, :, None], axis=1)
        Q[tail] = np.nan
        P[g] = Q
        slot[g] = np.take_along_axis(slot[g], order, axis=1)
        cnt[g] = nk
        act = g[cnt[g] >= 3]
    if Z is not None:
        Z = np.take_along_axis(Z, slot[:, :, None], axis=1)
        Z[np.arange(C)[None, :] >= cnt[:, None]] = np.nan
    return P, cnt, Z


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


# ------------------------------------------------------------------------------ the parametric walk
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


def _reduce(cons: Constraints) -> _Reduced:
    N, k = cons.N, cons.size
    A, b = cons.A_eq, cons.b_eq
    p = A.shape[1]
    kw = k - 2
    D = 2 + kw - p
    ok = cons.status == "ok"
    if D < 2 or kw < p:
        return None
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
    G, h = G[:, used], h[:, used]
    rng = np.random.default_rng(12345)
    hp = h + _PERTURB * (1.0 + np.abs(h)) * rng.uniform(0.5, 1.0, h.shape)
    return _Reduced(G, h, hp, z0, T, ok)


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
    ``(points, hulls, counts, tol)``, the points left to the support LPs, and the LPs solved."""
    N = cons.N
    D = red.G.shape[2]
    R = red.G.shape[1]
    max_steps = 4 * R + 8
    hulls = []
    lps = 0
    known = np.zeros(N, dtype=bool)
    KB = np.zeros((N, 1, D), dtype=int)  # per walked point its bases (wide intervals only) ...
    KT = np.full((N, 1), np.nan)  # ... and the middle angle of each one's interval
    left_over = []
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
            left_over.append(sp[~found])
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
    return hulls, np.unique(np.concatenate(left_over)), lps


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


def _merge(N, parts):
    """Polygons of N points from ``parts``, pairs (point indices, Polygons of those points)."""
    V = max([p.vertices.shape[1] for _, p in parts] + [1])
    E = max([p.edges.shape[1] for _, p in parts] + [1])
    verts = np.full((N, V, 2), np.nan)
    edges = np.zeros((N, E, 3))
    edges[..., 2] = 1.0
    cnt = np.zeros(N, dtype=int)
    ecnt = np.zeros(N, dtype=int)
    status = np.empty(N, dtype=object)
    k = next((p.solutions.shape[2] for _, p in parts if p.solutions is not None), None)
    sols = None if k is None else np.full((N, V, k), np.nan)
    lps = rounds = 0
    for idx, p in parts:
        verts[idx, : p.vertices.shape[1]] = p.vertices
        edges[idx, : p.edges.shape[1]] = p.edges
        cnt[idx], ecnt[idx], status[idx] = p.count, p.edge_count, p.status
        if p.solutions is not None:
            sols[idx, : p.solutions.shape[1]] = p.solutions
        lps += p.lps
        rounds = max(rounds, p.rounds)
    return Polygons(verts, cnt, edges, ecnt, status.astype(str), lps, rounds, sols)


def admissible_polygons(cons: Constraints, *, solver: str | None = "fast", rtol: float = 1e-10,
                        max_rounds: int = 64) -> Polygons:
    """The exact admissible ``(u, x)`` polygon at every point of ``cons``.

    Parameters
    ----------
    cons : cdpr.formulation.Constraints
        The constraints at N points (either model).
    solver : {'fast', 'reference'}, optional
        LP backend of the seed LPs and of the points the walk leaves to the support LPs.
    rtol : float
        Vertices closer than ``rtol`` of the polygon's size (in the scaled ``(u~, x~)``) are one.
    max_rounds : int
        Safety bound on the refinement rounds of the support LPs (never reached: a polygon has
        finitely many vertices).

    Returns
    -------
    Polygons
    """
    N = cons.N
    if N > 2 * _CHUNK:
        # blocks of consecutive points, each walked on its own (arrays that stay in the cache)
        parts = [(np.arange(a, min(a + _CHUNK, N)),
                  admissible_polygons(cons.subset(np.arange(a, min(a + _CHUNK, N))), solver=solver, rtol=rtol,
                                      max_rounds=max_rounds)) for a in range(0, N, _CHUNK)]
        return _merge(N, parts)
    red = _reduce(cons)
    if red is None or not red.ok.any():
        return _lp_polygons(cons, solver=solver, rtol=rtol, max_rounds=max_rounds)
    hulls, rest, lps = _walk_polygons(cons, red, solver, rtol)
    su, sx = float(cons.scale[0]), float(cons.scale[1])
    parts = []
    if hulls:
        g = np.concatenate([h[0] for h in hulls])
        C = max(h[1].shape[1] for h in hulls)
        H = np.full((g.size, C, 2), np.nan)
        Zs = np.full((g.size, C, cons.size), np.nan)
        o = 0
        for _, Hh, _, _, Zh in hulls:
            H[o : o + Hh.shape[0], : Hh.shape[1]] = Hh
            Zs[o : o + Hh.shape[0], : Hh.shape[1]] = Zh
            o += Hh.shape[0]
        c = np.concatenate([h[2] for h in hulls])
        tol = np.concatenate([h[3] for h in hulls])
        status = np.array(["ok"] * g.size, dtype=object)
        V, cnt, Z = _assemble(g.size, status, np.arange(g.size), H, c, tol, rtol, Zs)
        edges, ecount = _edges(V, cnt, status, su, sx)
        parts.append((g, Polygons(V * np.array([su, sx]), cnt, edges, ecount, status.astype(str), lps, 0,
                                  Z * cons.scale)))
    others = np.setdiff1d(np.arange(N), parts[0][0] if parts else np.zeros(0, int))
    if others.size:
        parts.append((others, _lp_polygons(cons.subset(others), solver=solver, rtol=rtol, max_rounds=max_rounds)))
    return _merge(N, parts)


def _concatenate(conses) -> Constraints:
    """One :class:`~cdpr.formulation.Constraints` of the points of several (the same robot and
    model), all in the units of ``u`` and ``x`` of the first."""
    first = conses[0]
    parts = []
    for c in conses:
        for col in (0, 1):
            if c.scale[col] != first.scale[col]:
                c = c.rescaled(col, float(first.scale[col]))
        parts.append(c)
    N = first.N
    out = {}
    for f in dataclasses.fields(first):
        v = getattr(first, f.name)
        if isinstance(v, np.ndarray) and v.ndim >= 1 and v.shape[0] == N and f.name != "scale":
            out[f.name] = np.concatenate([getattr(c, f.name) for c in parts], axis=0)
    return dataclasses.replace(first, **out)


def admissible_polygons_of(conses, *, solver: str | None = "fast", rtol: float = 1e-10) -> list[Polygons]:
    """:func:`admissible_polygons` of several sets of constraints (the pieces of a path between
    its stops) in one call: the points of all of them walked together.

    Parameters
    ----------
    conses : sequence of cdpr.formulation.Constraints
        Of the same robot and model (the same variables and rows per point).
    solver : {'fast', 'reference'}, optional
        LP backend (:func:`admissible_polygons`).
    rtol : float
        As :func:`admissible_polygons`.

    Returns
    -------
    list of Polygons
        One per element of ``conses``, in order.
    """
    conses = list(conses)
    if len(conses) == 1:
        return [admissible_polygons(conses[0], solver=solver, rtol=rtol)]
    shapes = {(c.A_eq.shape[1:], c.A_ub.shape[1:]) for c in conses}
    if len(shapes) > 1:
        return [admissible_polygons(c, solver=solver, rtol=rtol) for c in conses]
    poly = admissible_polygons(_concatenate(conses), solver=solver, rtol=rtol)
    out, o = [], 0
    for c in conses:
        out.append(poly.subset(np.arange(o, o + c.N)))
        o += c.N
    return out
