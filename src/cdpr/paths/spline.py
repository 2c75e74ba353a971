r"""The C2 interpolating spline through waypoints, re-parametrised by its arc length.

The curve ``c(u)`` is scipy's ``CubicSpline`` (not-a-knot ends; a line through two points, a
parabola through three) over the chord-length parameter ``u`` (``u_k`` the summed distances
between consecutive points). Its arc length ``s(u) = int |c'(u)| du`` is integrated by 16-point
Gauss-Legendre quadrature on 16 sub-intervals of every knot interval, halved adaptively where a
sharp bend needs it (a table), and ``u(s)`` is
found by Newton's method on ``s(u) - s`` started from the table (``ds/du = |c'(u)|``), so ``s`` is
the true arc length to ~1e-13 relative. Then, with ``t = c'/|c'|``,

.. math::

    p(s) = c(u(s)), \quad p'(s) = t, \quad p''(s) = \frac{c'' - (t \cdot c'')\, t}{|c'|^2},

exact (chain rule), ``|p'| = 1`` and ``p''`` the curvature vector.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._base import PathError
from ._checks import fmt, no_repeats, point_list, readonly
from .kinds import _Kind, _list
from .orientation import Orientation

__all__ = ["Spline"]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
_SUB = 16  # sub-intervals per knot interval in the arc-length table


def _norm(v):
    return np.sqrt(np.einsum("...i,...i->...", v, v))


def _gauss(d1, lo, hi):
    """16-point Gauss-Legendre integrals of |c'| over [lo, hi] (arrays)."""
    nodes = 0.5 * (lo + hi)[:, None] + 0.5 * (hi - lo)[:, None] * _GL_X
    speed = _norm(d1(nodes.reshape(-1))).reshape(nodes.shape)
    return 0.5 * (hi - lo) * (speed @ _GL_W)


def _table(d1, u):
    """Table points ``ub`` (the knots ``u`` among them) and the arc length of each table interval:
    every knot interval split into ``_SUB``, then each piece halved until its Gauss-Legendre
    integral agrees with the sum over its halves to 1e-15 of the total (a near-cusp needs that)."""
    ub = np.concatenate([np.linspace(u[j], u[j + 1], _SUB + 1)[:-1] for j in range(len(u) - 1)] + [u[-1:]])
    lo, hi = ub[:-1], ub[1:]
    whole = _gauss(d1, lo, hi)
    done_lo, done_len = [], []
    total = float(whole.sum())
    for depth in range(40):
        mid = 0.5 * (lo + hi)
        left = _gauss(d1, lo, mid)
        right = _gauss(d1, mid, hi)
        ok = (np.abs(left + right - whole) <= 1e-15 * total) | (depth == 39)
        done_lo.append(lo[ok])
        done_len.append((left + right)[ok])
        if ok.all():
            break
        lo = np.concatenate([lo[~ok], mid[~ok]])
        hi = np.concatenate([mid[~ok], hi[~ok]])
        whole = np.concatenate([left[~ok], right[~ok]])
    starts, lengths = np.concatenate(done_lo), np.concatenate(done_len)
    order = np.argsort(starts)
    return np.append(starts[order], u[-1]), lengths[order]


#: Smallest speed ``|dc/du|`` of the curve along its chord-length parameter (about 1 on a smooth
#: spline): below it the spline stops and turns back (a cusp), where ``s(u)`` cannot be inverted.
MIN_SPEED = 1e-6


def _slowest(curve, u, pts) -> None:
    """Refuse a spline whose speed ``|c'(u)|`` falls below :data:`MIN_SPEED`: ``|c'|^2`` is a quartic
    on each knot interval, its minimum at an end or at a real root of ``c' . c''`` (a cubic). An
    interval where ``|c'(0)| - h max|c''|`` (``c''`` is linear: its largest norm is at an end) is
    above the limit cannot reach it and is skipped."""
    a, b, c = curve.c[0], curve.c[1], curve.c[2]  # c(t) = a t^3 + b t^2 + c t + ..., t = u - u_j
    hs = np.diff(u)
    bend = np.maximum(_norm(2 * b), _norm(6 * a * hs[:, None] + 2 * b))
    worst = (np.inf, 0, 0.0)
    for j in np.flatnonzero(_norm(c) - hs * bend < 2 * MIN_SPEED):
        h = u[j + 1] - u[j]
        aj, bj, cj = a[j], b[j], c[j]
        cubic = [18 * aj @ aj, 18 * aj @ bj, 4 * bj @ bj + 6 * aj @ cj, 2 * bj @ cj]
        roots = np.roots(cubic) if np.any(cubic) else np.array([])
        t = np.concatenate([[0.0, h], roots.real[(np.abs(roots.imag) <= 1e-12 * h) & (roots.real > 0) & (roots.real < h)]])
        speed = np.linalg.norm(3 * aj * t[:, None] ** 2 + 2 * bj * t[:, None] + cj, axis=1)
        k = int(np.argmin(speed))
        if speed[k] < worst[0]:
            worst = (float(speed[k]), j, float(t[k]))
    speed, j, t = worst
    if speed < MIN_SPEED:
        h = u[j + 1] - u[j]
        if t <= 1e-9 * h or t >= (1 - 1e-9) * h:
            k = j + 1 if t <= 1e-9 * h else j + 2
            where = f"at points.{k} = {fmt(pts[k - 1])} m"
        else:
            where = f"between points.{j + 1} and points.{j + 2}, at {fmt(curve(u[j] + t))} m"
        raise PathError(f"points: the spline through them stops and turns back {where} (|dp/du| = {speed:.3g}, "
                        f"below {MIN_SPEED:g}); move or add points, or use a polyline")


@dataclass(frozen=True, eq=False, repr=False)
class Spline(_Kind):
    """A C2 cubic spline through ``points``, parametrised by arc length.

    Parameters
    ----------
    points : array_like, shape (K, d)
        Waypoints [m], K >= 2, consecutive points distinct; the curve passes through each.
    orientation : optional
        Constant orientation (see :class:`~cdpr.paths.Line`).
    orientations : sequence of K, optional
        One orientation per point, placed at the point's arc length and interpolated over ``s``.

    Attributes
    ----------
    length : float
        Arc length [m].
    knots : ndarray, shape (K,)
        Arc length [m] at each waypoint.
    """

    points: np.ndarray
    orientation: object = None
    orientations: object = None

    kind = "spline"

    def __post_init__(self):
        from scipy.interpolate import CubicHermiteSpline, CubicSpline

        pts = point_list("points", self.points)
        legs = no_repeats("points", pts)
        u = np.concatenate([[0.0], np.cumsum(legs)])
        curve = CubicSpline(u, pts, axis=0)
        _slowest(curve, u, pts)
        d1, d2 = curve.derivative(1), curve.derivative(2)
        self._set(_c=curve, _d1=d1, _d2=d2)
        ub, seg = _table(d1, u)
        S = np.concatenate([[0.0], np.cumsum(seg)])
        knots = S[np.searchsorted(ub, u)]
        # the first guess of u(s): the cubic Hermite interpolant of the table (du/ds = 1/|c'|)
        guess = CubicHermiteSpline(S, ub, 1.0 / _norm(d1(ub)), extrapolate=True)
        self._set(_guess=guess)
        self._set(points=readonly(pts), d=pts.shape[1], length=float(S[-1]), knots=readonly(knots),
                  _u=readonly(u), _ub=readonly(ub), _S=readonly(S), _stops=(0.0, float(S[-1])))
        self._set(_orient=Orientation(self.d, knots, self.orientation, self.orientations))

    def _arclength(self, u: np.ndarray) -> np.ndarray:
        """``s(u)``: the table value at the sub-interval start plus a Gauss-Legendre integral."""
        j = np.clip(np.searchsorted(self._ub, u, side="right") - 1, 0, self._ub.size - 2)
        a = self._ub[j]
        nodes = 0.5 * (a + u)[:, None] + 0.5 * (u - a)[:, None] * _GL_X
        speed = _norm(self._d1(nodes.reshape(-1))).reshape(nodes.shape)
        return self._S[j] + 0.5 * (u - a) * (speed @ _GL_W)

    def parameter(self, s) -> np.ndarray:
        """The chord-length parameter ``u(s)`` [m] at arc lengths ``s`` [m] (Newton on the arc length)."""
        s = np.asarray(s, dtype=float).reshape(-1)
        inside = (s >= 0) & (s <= self.length)
        # beyond the ends, start from the straight continuation (|c'| ~ 1 there)
        u = np.where(inside, self._guess(np.clip(s, 0, self.length)),
                     np.where(s < 0, s, self._ub[-1] + (s - self.length)))
        tol = 1e-14 * max(self.length, 1.0)
        for _ in range(30):
            r = self._arclength(u) - s
            step = r / _norm(self._d1(u))
            u = u - step
            if np.all(np.abs(step) <= tol):
                break
        return u

    def _geometry(self, s):
        u = self.parameter(s)
        p, c1, c2 = self._c(u), self._d1(u), self._d2(u)
        sp = _norm(c1)[:, None]
        t = c1 / sp
        p2 = (c2 - np.sum(t * c2, axis=1, keepdims=True) * t) / sp**2
        return p, t, p2

    def _keys(self):
        return {"points": [_list(p) for p in self.points]}

    def __repr__(self) -> str:
        return f"Spline(<{len(self.points)} points>, length={self.length:.6g} m{self._orientation_repr()})"
