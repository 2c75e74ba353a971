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

With numba installed (the optional extra ``cdpr[fast]``, :mod:`cdpr._numba`) the elimination, the
walk and the half-planes run compiled instead (:mod:`cdpr.polygon._compiled`), one point after
another, each started from its predecessor's first basis or from a box by the dual simplex (no
LP); a point the compiled walk does not close goes to the batched walk, and from there to the
support LPs. ``tests/test_compiled.py`` holds the two walks to each other.
``tests/test_polygon.py`` compares the support function with HiGHS in random directions, on the
case study and on random robots of every motion type with gravity and speed limits.

The work is over the formulation's scaled ``(u~, x~)`` (``u = scale_u u~``), where both are of
order one, and the results are physical. Each vertex also carries a whole solution ``z`` of the
constraints (:attr:`Polygons.solutions`): the tensions (and torques) that give it.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .. import _numba
from ..formulation import Constraints
from .hull import _assemble, _edges
from .result import POLYGON_STATUSES, Polygons, _interval, _merge  # noqa: F401 (re-exported)
from .support import _lp_polygons
from .walk import _CHUNK, _reduce, _walk_polygons

__all__ = ["Polygons", "admissible_polygons", "admissible_polygons_of", "POLYGON_STATUSES"]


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
    kernel = _numba.kernel("cdpr.polygon._compiled", points=N)
    if kernel is None and N > 2 * _CHUNK:
        # blocks of consecutive points, each walked on its own (arrays that stay in the cache)
        parts = [(np.arange(a, min(a + _CHUNK, N)),
                  admissible_polygons(cons.subset(np.arange(a, min(a + _CHUNK, N))), solver=solver, rtol=rtol,
                                      max_rounds=max_rounds)) for a in range(0, N, _CHUNK)]
        return _merge(N, parts)
    red = _reduce(cons, kernel)
    if red is None or not red.ok.any():
        return _lp_polygons(cons, solver=solver, rtol=rtol, max_rounds=max_rounds)
    su, sx = float(cons.scale[0]), float(cons.scale[1])
    parts, lps = [], 0
    if kernel is not None:
        parts, red = _compiled_polygons(kernel, cons, red, rtol)
        if len(parts) == 1 and parts[0][0].size == N:
            return parts[0][1]
    hulls = []
    if red.ok.any():
        hulls, _, lps, empty = _walk_polygons(cons, red, solver, rtol)
        if empty.size:  # (the LPs counted once, with the first part that has them)
            parts.append((empty, _empty_polygons(empty.size, cons, lps)))
            lps = 0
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
        parts.append((g, _hull_polygons(H, c, tol, rtol, Zs, su, sx, cons.scale, lps)))
    done = np.concatenate([p_[0] for p_ in parts]) if parts else np.zeros(0, int)
    others = np.setdiff1d(np.arange(N), done)
    if others.size:
        parts.append((others, _lp_polygons(cons.subset(others), solver=solver, rtol=rtol, max_rounds=max_rounds)))
    return _merge(N, parts)


def _hull_polygons(H, c, tol, rtol, Zs, su, sx, scale, lps, convex=False):
    """:class:`Polygons` of walked hulls ``H`` (G, C, 2) (scaled, counter-clockwise) with the
    solutions ``Zs`` (G, C, k) (scaled) at their vertices."""
    G = H.shape[0]
    status = np.array(["ok"] * G, dtype=object)
    V, cnt, Z = _assemble(G, status, np.arange(G), H, c, tol, rtol, Zs, convex=convex)
    edges, ecount = _edges(V, cnt, status, su, sx)
    return Polygons(V * np.array([su, sx]), cnt, edges, ecount, status.astype(str), lps, 0, Z * scale)


def _compiled_polygons(kernel, cons, red, rtol):
    """The polygons of the points that the compiled walk (:mod:`cdpr.polygon._compiled`) closes
    with its certificate or proves empty, as a list of ``(points, Polygons)``, and ``red`` with only
    the others left ``ok`` (for the batched walk and the LPs)."""
    from .walk import _DUAL, _PRIMAL, _THETA0

    G, h, hp = (np.ascontiguousarray(a, dtype=float) for a in (red.G, red.h, red.hp))
    max_steps = 4 * G.shape[1] + 8
    good, XI, cnt, tol, empty = kernel.walk_points(G, h, hp, np.ascontiguousarray(red.ok), _THETA0, max_steps,
                                                   _PRIMAL, _DUAL, rtol)
    C = max(int(cnt.max()) if good.any() else 1, 1)
    XI = np.ascontiguousarray(XI[:, :C])
    su, sx = float(cons.scale[0]), float(cons.scale[1])
    V, Z, edges, ecount, kind = kernel.finish_hulls(XI, cnt, good, tol, rtol, su, sx, np.ascontiguousarray(red.z0),
                                                    np.ascontiguousarray(red.T), np.ascontiguousarray(cons.scale, dtype=float))
    rest = dataclasses.replace(red, ok=red.ok & ~good & ~empty)
    if np.all(kind == 0):
        return [(np.arange(cons.N), Polygons(V, cnt, edges, ecount, np.full(cons.N, "ok"), 0, 0, Z))], rest
    g = np.flatnonzero(kind == 0)
    parts = [(g, Polygons(V[g], cnt[g], edges[g], ecount[g], np.full(g.size, "ok"), 0, 0, Z[g]))]
    e = np.flatnonzero(empty)
    if e.size:  # certified empty by the walk's dual simplex: no LP needed to say so
        parts.append((e, _empty_polygons(e.size, cons)))
    deg = np.flatnonzero(kind == 1)
    if deg.size:
        Zs = red.z0[deg][:, None, :] + np.einsum("nkd,nsd->nsk", red.T[deg], XI[deg])
        parts.append((deg, _hull_polygons(XI[deg, :, :2], cnt[deg], tol[deg], rtol, Zs, su, sx, cons.scale, 0,
                                          convex=True)))
    return parts, rest


def _empty_polygons(n, cons, lps=0) -> Polygons:
    """:class:`Polygons` of ``n`` empty sets (in the units of ``cons``; ``lps`` solved to say so)."""
    status = np.full(n, "empty")
    edges, ecount = _edges(np.full((n, 1, 2), np.nan), np.zeros(n, dtype=int), status, float(cons.scale[0]),
                           float(cons.scale[1]))
    return Polygons(np.full((n, 1, 2), np.nan), np.zeros(n, dtype=int), edges, ecount, status, lps, 0,
                    np.full((n, 1, cons.size), np.nan))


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
