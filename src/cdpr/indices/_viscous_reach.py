r"""How far a segment from rest stays admissible with viscous friction, exactly: the parabola
through the admissible polygon of ``(sqrt t, t)`` (``docs/theory/friction.md``).

Along the segment from ``(u0, 0)`` to ``(u0 + t du, t dx)`` (``dx > 0``) the rows of a moving
drum are linear in ``u``, ``x`` and the viscous term ``f_v k sqrt(x)``. With ``sigma = sqrt(t)``
they are ``u = u0 + sigma^2 du``, ``x = sigma^2 dx``, ``sqrt(x) = sigma sqrt(dx)``: linear in
``(sigma, zeta) = (sigma, sigma^2)`` and the tensions. The admissible ``(sigma, zeta)`` are a
convex polygon ``Q`` (the projection of that polytope, :func:`cdpr.polygon.admissible_polygons`),
and the segment is admissible up to ``t`` exactly where the arc of the parabola
``zeta = sigma^2`` from the origin up to ``sqrt(t)`` lies in ``Q``: on each edge
``a sigma + b zeta <= c`` of ``Q`` the arc leaves at the first positive root of
``b sigma^2 + a sigma - c`` (closed form), and the answer is the smallest over the edges.

The set of ``sigma`` on the parabola within ``Q`` need not be an interval: an edge with ``b < 0``
(a larger ``t`` helps that row through ``u`` and ``x``) and ``a > 0`` (the viscous torque costs)
is left at its first root and entered again at its second. The answer is the first exit, the
end of the piece that starts at rest: every ``t`` below it is admissible (what a guaranteed speed
range and a shortest duration above which every duration is admissible need).

The variables are ``zeta' = t / t_ref`` and ``sigma' = sqrt(zeta')`` (the parabola is
``zeta' = sigma'^2`` for every ``t_ref``), with ``t_ref`` the Coulomb-only answer (one exact LP)
so that the polygon is of order one in both near the answer: with ``x~`` itself (``t_ref`` the
formulation's unit of ``x`` over ``dx``) a law's first sample, where ``x`` is tiny and ``u`` is
not, gives a polygon too thin to be told from a segment. ``x~`` is capped by the motor speed
limit, or by ``1e6`` (``t`` then ``inf`` where the arc reaches it, as
:func:`cdpr.formulation.friction_reach`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..formulation import U, X, FrictionLines, friction_reach
from ..polygon import admissible_polygons
from ._polygon_index import _edge_frame, _solution_at

#: The largest scaled squared speed looked at where nothing else bounds it (``t`` is then ``inf``).
BIG = 1e6

#: A row of the polygon may be crossed by this much of its size (the vertices' rounding).
TOL = 1e-12

#: A viscous torque that stays below this fraction of its row's size (the norm of its other
#: coefficients plus the right-hand side) over the whole range of ``sigma'`` is not kept as a
#: coefficient of ``sigma'``: its largest value is taken off the row's right-hand side instead
#: (conservative, the answer moves by about that fraction). Kept, such a column (1e-12 N m s/rad
#: gives 1e-8 of the row) is scaled up by the LP solvers' column scaling until the polygon is a
#: sliver in their variables (0 m/s, or an overflow at 1e-300, where the answer is 22.4 m/s).
NEGLIGIBLE = 1e-7


def _parabola_rows(c0, u0, du, dx, t_ref):
    """The rows of ``c0`` (moving drums' Coulomb rows, no viscous term: ``FrictionLines.coulomb_only``)
    over ``[sigma', zeta', w]`` instead of ``[u~, x~, w]``, ``zeta' = t / t_ref = sigma'^2`` (the
    parabola is the same for every ``t_ref`` (N,) > 0; the caller's estimate of the answer, so that
    the polygon is of order one in both), with the viscous term on ``sigma'``. Returns the new
    :class:`~cdpr.formulation.Constraints` and the cap of ``zeta'`` (N,)."""
    su, sx = c0.scale[U], c0.scale[X]
    m = c0.m
    if c0.A_ub.shape[1] != 2 * m:
        raise ValueError("viscous_reach: expected the torque rows of one chord (FrictionLines.coulomb_only)")
    fu = (t_ref * du / su)[:, None]  # u~ per unit zeta'
    fx = (t_ref * dx / sx)[:, None]  # x~ per unit zeta'
    b_eq = c0.b_eq - c0.A_eq[:, :, U] * (u0 / su)[:, None]
    b_ub = c0.b_ub - c0.A_ub[:, :, U] * (u0 / su)[:, None]
    A_eq, A_ub = c0.A_eq.copy(), c0.A_ub.copy()
    A_eq[:, :, X] = c0.A_eq[:, :, X] * fx + c0.A_eq[:, :, U] * fu
    A_ub[:, :, X] = c0.A_ub[:, :, X] * fx + c0.A_ub[:, :, U] * fu
    A_eq[:, :, U] = 0.0
    # the torque rows of _with_friction with one chord: the m upper rows, then the m lower ones;
    # the viscous torque f_v k sqrt(x) = f_v k sqrt(t_ref dx) sigma' enters them with + and -
    v = c0.friction[1] * np.sqrt(t_ref * dx)[:, None]
    cap = np.minimum(np.where(np.isfinite(c0.upper[:, X]), c0.upper[:, X], BIG), BIG) / fx[:, 0]
    # a negligible viscous torque (NEGLIGIBLE): its largest value over sigma' <= sqrt(cap) off the
    # right-hand sides (the upper row carries + v sigma', the lower one - v sigma')
    top = v * np.sqrt(cap)[:, None]
    size = np.sqrt((A_ub[:, :, 1:] ** 2).sum(axis=2)) + np.abs(b_ub)
    tiny = np.abs(top) <= NEGLIGIBLE * np.minimum(size[:, :m], size[:, m:])
    b_ub[:, :m] -= np.where(tiny, np.maximum(top, 0.0), 0.0)
    b_ub[:, m:] -= np.where(tiny, np.maximum(-top, 0.0), 0.0)
    v = np.where(tiny, 0.0, v)
    A_ub[:, :, U] = 0.0
    A_ub[:, :m, U] = v
    A_ub[:, m:, U] = -v
    lower, upper = c0.lower.copy(), c0.upper.copy()
    lower[:, U], lower[:, X] = 0.0, 0.0
    upper[:, U], upper[:, X] = np.sqrt(cap), cap
    scale = c0.scale.copy()
    scale[U] = scale[X] = 1.0
    return replace(c0, A_eq=A_eq, b_eq=b_eq, A_ub=A_ub, b_ub=b_ub, lower=lower, upper=upper, scale=scale,
                   friction=None), cap


def parabola_exit(edges, vertices):
    """The first ``sigma >= 0`` where the parabola ``(sigma, sigma^2)`` leaves each polygon
    ``{a sigma + b zeta <= c}`` (``edges`` (N, E, 3), ``vertices`` (N, V, 2)), shape (N,): 0 where
    the origin is outside (by more than ``TOL`` of the polygon's size), ``inf`` where it never
    leaves. A row is violated when by more than ``TOL`` of the polygon's size (the vertices' rounding),
    and an exit below 1e-6 of the polygon's extent in ``sigma`` is counted at 0 (conservative)."""
    a, b, c = edges[..., 0], edges[..., 1], edges[..., 2]
    size = np.nanmax(np.abs(vertices), axis=(1, 2), initial=0.0)[:, None]
    tol = TOL * np.hypot(a, b) * np.maximum(size, 1e-300)
    outside = np.any(c < -tol, axis=1)
    ce = np.maximum(c, 0.0) + tol
    disc = a * a + 4.0 * b * ce
    root = np.sqrt(np.maximum(disc, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        # a > 0: the first root 2c / (a + sqrt(disc)) (b > 0: the only positive one; b < 0: the
        # smaller of two, none when disc < 0); a <= 0: g decreases first, the positive root when b > 0
        pos = np.where(disc >= 0, 2.0 * ce / (a + root), np.inf)
        neg = np.where(b > 0, (root - a) / (2.0 * np.where(b > 0, b, 1.0)), np.inf)
        r = np.where(a > 0, pos, neg)
    r = np.where(np.isnan(r), np.inf, r)
    s = r.min(axis=1) if r.shape[1] else np.full(a.shape[0], np.inf)
    extent = np.nanmax(np.abs(vertices[..., 0]), axis=1, initial=0.0)
    s = np.where(s <= 1e-6 * extent, 0.0, s)
    return np.where(outside, 0.0, s)


def viscous_reach(rows, sel, u0, du, dx, solver=None) -> dict:
    """:func:`cdpr.formulation.friction_reach` with viscous friction, exactly (module docstring).

    Parameters
    ----------
    rows : callable
        ``rows(lines, sel)`` of :meth:`cdpr.formulation.FullModel.with_lines`.
    sel : ndarray of int, shape (n,)
        The points.
    u0, du, dx : ndarray, shape (n,)
        Physical start acceleration and direction (``dx > 0``; points with ``dx <= 0`` go to
        :func:`~cdpr.formulation.friction_reach`).
    solver : {'reference', 'fast'}, optional
        LP backend of the polygons (and of the points left to the iteration).

    Returns
    -------
    dict
        As :func:`~cdpr.formulation.friction_reach`: ``t`` (n,) (``inf`` unbounded, 0 where even
        the start is not admissible), ``z`` (n, k) the physical variables at the segment's end,
        ``iterations`` (1 where the polygon answered) and ``convergence`` (0 there). A point whose
        polygon is not bounded (:attr:`cdpr.polygon.Polygons.bounded`) gets the conservative
        iteration of :func:`~cdpr.formulation.friction_reach`.
    """
    sel = np.asarray(sel)
    n = sel.size
    u0, du, dx = (np.broadcast_to(np.asarray(q, dtype=float), (n,)).copy() for q in (u0, du, dx))
    c0 = rows(FrictionLines.coulomb_only(n), sel)
    k = c0.size
    t = np.zeros(n)
    z = np.full((n, k), np.nan)
    its, conv = np.ones(n, dtype=int), np.zeros(n)
    good = dx > 0
    gi = np.flatnonzero(good)
    if gi.size:
        # the scale: the Coulomb-only answer (one exact LP), else t with x at the formulation's unit
        first = friction_reach(rows, sel[gi], u0[gi], du[gi], dx[gi], None, solver, viscous=False)["t"]
        t_ref = np.where(np.isfinite(first) & (first > 0), first, c0.scale[X] / dx[gi])
        cons, cap = _parabola_rows(c0.subset(gi), u0[gi], du[gi], dx[gi], t_ref)
        poly = admissible_polygons(cons, solver=solver)
        ok = poly.bounded & (cons.status == "ok")
        s = np.where(ok, parabola_exit(poly.edges, poly.vertices), 0.0)
        top = np.sqrt(cap)
        capped = s >= top * (1 - 1e-12)
        s = np.minimum(s, top)
        zeta = s * s
        unb = capped & (cap * t_ref * dx[gi] / c0.scale[X] >= BIG * (1 - 1e-12))
        tt = np.where(unb, np.inf, zeta * t_ref)
        t[gi] = tt
        have = ok & ~unb & (poly.count > 0) & (poly.solutions is not None)
        if poly.solutions is not None and have.any():
            h = np.flatnonzero(have)
            sub = poly.subset(h)
            zz = _solution_at(sub, _edge_frame(sub, (1.0, 1.0)), np.column_stack([s[h], zeta[h]]), (1.0, 1.0))
            r = gi[h]
            z[r, 2:] = zz[:, 2:]
            z[r, U] = u0[r] + tt[h] * du[r]
            z[r, X] = tt[h] * dx[r]
        left = np.flatnonzero(~ok)
        if left.size:
            good[gi[left]] = False
    rest = np.flatnonzero(~good)
    if rest.size:
        r = friction_reach(rows, sel[rest], u0[rest], du[rest], dx[rest], None, solver)
        t[rest], z[rest], its[rest], conv[rest] = r["t"], r["z"], r["iterations"], r["convergence"]
    return {"t": t, "z": z, "iterations": its, "convergence": conv}
