r"""The guaranteed-acceleration index read off the admissible ``(u, x)`` polygons of the points
(:func:`cdpr.polygon.admissible_polygons`) instead of solving its LPs.

On the polygon of a point the index's two LPs are closed forms: LP1's largest (smallest) ``u`` at
rest is the upper (lower) end of the polygon's ``u`` range at ``x = 0``, and LP2's largest ``x``
keeping that ``u`` the upper end of its ``x`` range there (the top of a vertical right edge, a
point of an upper edge, or 0 where the polygon narrows above the vertex). Both optima are points
of the polygon's boundary: a vertex, or a point of the edge between two vertices, so the convex
combination of the whole solutions ``z = [u, x, tensions(, torques)]`` of those two vertices
(:attr:`cdpr.polygon.Polygons.solutions`) is a solution of the constraints at the optimum, and
the tensions and torques at it are an optimal solution of the LP (the one the LP reports where
the LP's optimum is unique). The active limits follow from them as for the LPs.

A point whose polygon is not known exactly with its solutions (unbounded in ``x``, vertices
without solutions, a segment or a single point, no ``u`` at rest) is handed to the LPs
(:func:`cdpr.indices.guaranteed._lp_chunk`). Robots with drive-train friction do not come here:
their rows depend on the speed's sign and the viscous terms, and the callers take the LPs of
:func:`cdpr.indices.guaranteed._index_friction`.
"""

from __future__ import annotations

import numpy as np

from ..formulation import U, X, Constraints
from ..polygon import Polygons
from ..robot import Robot
from .guaranteed import _FAMILIES, _active, _empty_optimum, _lp_chunk, _speed_active


def polygon_chunk(robot: Robot, cons: Constraints, poly: Polygons, solver=None):
    """The index at the points of ``cons`` from their polygons ``poly``, as :func:`_lp_chunk`.

    Parameters
    ----------
    robot : Robot
        Without drive-train friction.
    cons : cdpr.formulation.Constraints
        The constraints at N points (the rows the index's LPs would solve).
    poly : cdpr.polygon.Polygons
        ``admissible_polygons(cons)``.
    solver : {'reference', 'fast'}, optional
        LP backend of the points handed to the LPs.

    Returns
    -------
    status : ndarray of object, shape (N,)
        ``'ok'``, ``'infeasible'``, ``'unbounded'``, ``'error'`` or the pose status.
    outs : dict
        ``outs[family][field]``: families ``accel``, ``decel``, ``accel_speed``, ``decel_speed``;
        fields ``value`` (N,), ``tension``, ``torque``, ``active`` (N, m).
    """
    n, m = cons.N, robot.m
    outs = {k: _empty_optimum(n, m) for k in _FAMILIES}
    st = cons.status.astype(object)
    pose_ok = st == "ok"
    st[pose_ok & (poly.status == "empty")] = "infeasible"  # not even at rest
    sols = poly.solutions
    J = np.arange(poly.vertices.shape[1])[None, :] < poly.count[:, None]
    known = pose_ok & (poly.status == "ok") & (poly.count >= 3)
    if sols is not None:
        known &= np.all(np.isfinite(sols).all(axis=2) | ~J, axis=1)
    else:
        known[:] = False
    if known.any():
        lo, hi = poly.u_range(np.zeros(n))
        _, xa = poly.x_range(hi)
        _, xd = poly.x_range(lo)
        known &= np.isfinite(lo) & np.isfinite(hi) & np.isfinite(xa) & np.isfinite(xd)
    if known.any():
        every = bool(known.all())
        g = slice(None) if every else np.flatnonzero(known)
        pg, cg = (poly, cons) if every else (poly.subset(g), cons.subset(g))
        frame = _edge_frame(pg, cons.scale[:2])
        # the four optima at once (a leading axis of families): (u, 0) and (u, x_max) of each sign
        keys = ("accel", "accel_speed", "decel", "decel_speed")
        xsa, xsd = np.maximum(xa[g], 0.0), np.maximum(xd[g], 0.0)
        zero = np.zeros_like(xsa)
        P = np.stack([np.column_stack([u, x]) for u, x in ((hi[g], zero), (hi[g], xsa), (lo[g], zero), (lo[g], xsd))])
        z = _solution_at(pg, frame, P, cons.scale[:2])
        tension = cg.tensions(z)
        torque = np.stack([cg.torques(zf) for zf in z])
        act = _active(robot, tension, torque)
        act[1] |= _speed_active(robot, cg.drum_rate, xsa)
        act[3] |= _speed_active(robot, cg.drum_rate, xsd)
        for f, key in enumerate(keys):
            out = outs[key]
            out["value"][g] = P[f, :, 0] if f % 2 == 0 else np.sqrt(P[f, :, 1])
            out["tension"][g] = tension[f]
            out["torque"][g] = torque[f] if robot.has_drums else np.nan
            out["active"][g] = act[f]
    # the rest by the LPs: unbounded, degenerate, left to the support LPs, no u at rest
    rest = np.flatnonzero(pose_ok & ~known & (st == "ok"))
    if rest.size:
        st_r, outs_r = _lp_chunk(robot, cons.subset(rest), solver)
        st[rest] = st_r
        for key, fields in outs_r.items():
            for f, v in fields.items():
                outs[key][f][rest] = v
    return st, outs


def _edge_frame(poly: Polygons, scale):
    """The edges of every polygon in the formulation's units ``scale`` of ``u`` and ``x`` (where
    both are of order one): start points, directions, squared lengths (N, C), the index of each
    edge's end vertex, and which edges exist."""
    cnt = poly.count
    C = poly.vertices.shape[1]
    au, ax = poly.vertices[:, :, 0] / scale[0], poly.vertices[:, :, 1] / scale[1]
    Jc = np.arange(C)[None, :]
    nxt = np.where(Jc + 1 < cnt[:, None], Jc + 1, 0)
    r = np.arange(cnt.size)[:, None]
    eu, ex = au[r, nxt] - au, ax[r, nxt] - ax
    return au, ax, eu, ex, eu * eu + ex * ex, nxt, Jc < cnt[:, None]


def _solution_at(poly: Polygons, frame, P: np.ndarray, scale) -> np.ndarray:
    """A whole physical solution ``z`` (..., N, k) at the boundary point ``P`` (..., N, 2) of each
    polygon (any leading axes: several points per polygon): the convex combination of the
    solutions at the ends of the edge nearest to ``P`` (``frame`` from :func:`_edge_frame`), with
    ``(u, x)`` set to ``P`` itself."""
    au, ax, eu, ex, L2, nxt, valid = frame
    qu, qx = P[..., :1] / scale[0], P[..., 1:] / scale[1]
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.clip(((qu - au) * eu + (qx - ax) * ex) / L2, 0.0, 1.0)
    t = np.where(L2 > 0, t, 0.0)
    du, dx = au + t * eu - qu, ax + t * ex - qx
    d2 = du * du + dx * dx
    j = np.argmin(np.where(valid & ~np.isnan(d2), d2, np.inf), axis=-1)
    r = np.broadcast_to(np.arange(P.shape[-2]), j.shape)
    tj = np.take_along_axis(t, j[..., None], axis=-1)
    Z = poly.solutions
    z = (1.0 - tj) * Z[r, j] + tj * Z[r, nxt[r, j]]
    z[..., U], z[..., X] = P[..., 0], P[..., 1]
    return z
