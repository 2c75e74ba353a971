"""The result of the projection, :class:`Polygons` (the admissible ``(u, x)`` polygon of every
point of a path, as vertices, half-planes and the solutions that give the vertices), its statuses
and its queries (the range of one coordinate at the other fixed, a ray from a point, supports);
:func:`_merge` joins the polygons of disjoint sets of points into one result.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _numba

#: ``'ok'`` a polygon with area; ``'empty'`` no admissible (u, x) at all (not even held at rest);
#: ``'unbounded'`` the set has no upper bound in ``x`` (or no bound in ``u``): no motor speed
#: limit and nothing else bounding the speed there; ``'segment'`` and ``'point'`` degenerate sets
#: (area below ``rtol`` of the squared size); or the pose status of a point that is not ``'ok'``.
POLYGON_STATUSES = ("ok", "empty", "unbounded", "segment", "point")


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
        sel = _indices(sel, self.N)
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
        kernel = _numba.kernel("cdpr.polygon._compiled", points=self.N)
        if kernel is not None:
            return kernel.rays(*_arrays(self), np.ascontiguousarray(d))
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
    kernel = _numba.kernel("cdpr.polygon._compiled", points=poly.N)
    if kernel is not None:
        return kernel.intervals(*_arrays(poly), np.ascontiguousarray(t, dtype=float), along)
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


def _arrays(poly):
    """The edges and vertices of ``poly`` as the compiled queries take them (float, C order)."""
    return np.ascontiguousarray(poly.edges, dtype=float), np.ascontiguousarray(poly.vertices, dtype=float)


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


def _indices(sel, N):
    """``sel`` (indices, a mask or a slice of N points) as an array of indices."""
    a = np.asarray(sel)
    if a.dtype.kind in "iu" and a.ndim == 1:
        return a  # (an arange of all N points would cost N for every subset of a large batch)
    return np.atleast_1d(np.arange(N)[sel])
