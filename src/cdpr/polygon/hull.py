"""From the vertices of convex hulls (scaled ``(u~, x~)``, counter-clockwise, one hull per point)
to the arrays of :class:`~cdpr.polygon.result.Polygons`: near-collinear vertices dropped, the
degenerate sets (a segment, a point) classified, the signed areas and the half-planes of the
edges in physical units; shared by the parametric walk and the support LPs.
"""

from __future__ import annotations

import numpy as np

# the supports that start every polygon, counter-clockwise: +u, +x, -u, -x
_START = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])


def _assemble(N, status, g, Vg, c_g, tol, rtol, Zg=None, convex=False):
    """The hulls ``Vg`` (G, C, 2) of the points ``g`` (scaled, counter-clockwise) as the vertex
    arrays of all N points, near-collinear vertices dropped (unless ``convex``: done already) and
    degenerate sets classified (``status`` updated in place); with ``Zg`` (G, C, k), the solutions
    that go with the vertices (NaN for degenerate sets), returned third."""
    cnt = np.zeros(N, dtype=int)
    if not convex:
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

