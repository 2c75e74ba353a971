r"""The path kinds: line, arc, polyline (sharp or blended corners), rotation in place, segments.

Each kind is an immutable :class:`~cdpr.paths.Path` whose :meth:`sample` gives the position
``p(s)`` and its exact derivatives ``p'``, ``p''`` along the arc length ``s`` [m], and the
orientation with ``w'``, ``w''`` (:mod:`cdpr.paths.orientation`). :class:`Turn` is the pure
rotation, its ``s`` the rotation angle [rad]. Every kind takes the orientation as ``orientation=``
(constant, zero by default) or ``orientations=`` (one per waypoint).

Values of ``s`` outside ``[0, length]`` extrapolate each end piece's own formula (a line goes
on straight, an arc around its circle).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._base import Path, PathError, PathSample
from ._checks import fmt, no_repeats, number, point_list, positive, readonly, shortest, show, vector
from .orientation import Orientation, orientation_value

__all__ = ["Line", "Arc", "Polyline", "Turn", "Segments"]

#: Turning angle [rad] below which a polyline's corner counts as straight (no stop, no arc).
STRAIGHT = 1e-12


# ---------------------------------------------------------------------------- pieces
class _LineGeom:
    """``p(t) = a + t u`` for ``t`` in ``[0, length]``."""

    def __init__(self, a, u, length):
        self.a, self.u, self.length = np.asarray(a, float), np.asarray(u, float), float(length)

    def __call__(self, t):
        t = np.asarray(t, dtype=float).reshape(-1)
        n = t.size
        return (self.a + t[:, None] * self.u, np.broadcast_to(self.u, (n, self.u.size)).copy(),
                np.zeros((n, self.u.size)))

    def end_tangent(self):
        return self.u


class _ArcGeom:
    """``p(t) = c + r (cos(t/r) e1 + sin(t/r) e2)``: starts at ``c + r e1`` heading along ``e2``."""

    def __init__(self, c, r, e1, e2, length):
        self.c, self.r = np.asarray(c, float), float(r)
        self.e1, self.e2, self.length = np.asarray(e1, float), np.asarray(e2, float), float(length)

    def __call__(self, t):
        th = np.asarray(t, dtype=float).reshape(-1)[:, None] / self.r
        c, s = np.cos(th), np.sin(th)
        radial = c * self.e1 + s * self.e2
        return self.c + self.r * radial, -s * self.e1 + c * self.e2, -radial / self.r


def _piecewise(offsets: np.ndarray, s: np.ndarray, pieces) -> list[np.ndarray]:
    """Evaluate ``pieces[j](s - offsets[j])`` on the piece each ``s`` falls in (ends extrapolate)."""
    if s.size == 0:
        return list(pieces[0](s))
    idx = np.clip(np.searchsorted(offsets, s, side="right") - 1, 0, len(pieces) - 1)
    out = None
    for j in np.unique(idx):
        m = idx == j
        res = pieces[j](s[m] - offsets[j])
        if out is None:
            out = [np.empty((s.size,) + np.shape(r)[1:]) for r in res]
        for o, r in zip(out, res):
            o[m] = r
    return out


class _Kind(Path):
    """Common machinery: a geometry ``_geometry(s) -> (p, p', p'')`` and an orientation."""

    def _geometry(self, s):  # pragma: no cover - every kind defines it
        raise NotImplementedError

    def sample(self, s) -> PathSample:
        """Position, orientation and their derivatives at parameter values ``s``.

        Parameters
        ----------
        s : array_like, shape (N,)
            Path parameter [m, or rad for a :class:`Turn`].

        Returns
        -------
        PathSample
        """
        s = np.atleast_1d(np.asarray(s, dtype=float)).reshape(-1)
        p, p1, p2 = self._geometry(s)
        o, w1, w2 = self._orient.evaluate(s)
        return PathSample(s, p, p1, p2, o, w1, w2)

    def position(self, s) -> np.ndarray:
        """``p(s)`` [m], shape (..., d) for ``s`` of shape (...) (the orientation is not evaluated)."""
        s = np.asarray(s, dtype=float)
        return self._geometry(s.reshape(-1))[0].reshape(*s.shape, self.d)

    @property
    def rotates(self) -> bool:
        """True when the orientation changes along the path."""
        return self._orient.rotates

    @property
    def stops(self) -> np.ndarray:
        """Parameter values where the motion must stop, ascending, ``0`` and ``length`` included."""
        return np.array(self._stops)

    @property
    def breaks(self) -> np.ndarray:
        """Parameter values where pieces meet (``p''`` or ``w''`` may jump there), ascending,
        ``0`` and ``length`` included."""
        return np.array([0.0, self.length])

    def to_mapping(self) -> dict:
        """This path as the mapping of a path file (``type`` and its keys, without ``format``)."""
        return {"type": self.kind, **self._keys(), **self._orient.mapping()}

    def _set(self, **kw):
        for k, v in kw.items():
            object.__setattr__(self, k, v)

    def _orientation_repr(self) -> str:
        return self._orient.describe()


def _list(a):
    return [float(x) for x in np.asarray(a).reshape(-1)]


# ---------------------------------------------------------------------------- line
@dataclass(frozen=True, eq=False, repr=False)
class Line(_Kind):
    """A straight segment from ``start`` to ``end``, parametrised by arc length.

    Parameters
    ----------
    start, end : array_like, shape (d,)
        End points, world frame [m]; they must differ.
    orientation : float or array_like (3,), optional
        Constant orientation [rad]: the angle (planar) or a rotation vector (spatial); zero by default.
    orientations : sequence of 2, optional
        The orientations at ``start`` and ``end``, interpolated over ``s`` (linear angle;
        ``Slerp`` in space).

    Attributes
    ----------
    length : float
        Segment length ``|end - start|`` [m].
    direction : ndarray, shape (d,)
        Unit vector from ``start`` to ``end``.
    """

    start: np.ndarray
    end: np.ndarray
    orientation: object = None
    orientations: object = None

    kind = "line"

    def __post_init__(self):
        a = vector("start", self.start, None, "m")
        items = self.end.tolist() if isinstance(self.end, np.ndarray) else self.end
        if isinstance(items, (list, tuple)) and len(items) != a.size:
            raise PathError(f"end: expected {a.size} coordinates like start [m], got {len(items)}")
        b = vector("end", self.end, a.size, "m")
        length = float(np.linalg.norm(b - a))
        if not length > 0:
            raise PathError(f"end: must differ from start = {a.tolist()} m (path length 0 m)")
        if not length > shortest(a, b):
            raise PathError(f"end: {b.tolist()} m must differ from start = {a.tolist()} m by more than "
                            f"{shortest(a, b):.3g} m (path length {length:.3g} m)")
        self._set(start=readonly(a), end=readonly(b), d=a.size, length=length,
                  direction=readonly((b - a) / length), _stops=(0.0, length))
        self._set(_orient=Orientation(self.d, [0.0, length], self.orientation, self.orientations))
        self._set(_geom=_LineGeom(a, self.direction, length))

    def _geometry(self, s):
        return self._geom(s)

    def position(self, s) -> np.ndarray:
        """Point at arc length ``s`` from ``start``.

        Parameters
        ----------
        s : float or array_like, shape (...)
            Arc length [m]; not clamped, so values outside ``[0, length]`` extrapolate the line.

        Returns
        -------
        ndarray, shape (..., d)
            Positions [m].
        """
        s = np.asarray(s, dtype=float)
        return self.start + s[..., None] * self.direction

    def _keys(self):
        return {"start": _list(self.start), "end": _list(self.end)}

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(start={self.start.tolist()}, end={self.end.tolist()}, "
                f"length={self.length:.6g} m{self._orientation_repr()})")


# ---------------------------------------------------------------------------- arc
def _plane_basis(normal, reference, d):
    """In-plane unit vectors ``(u, v)`` with ``u x v = n``: the angle is measured from ``u``."""
    if d == 2:
        if normal is not None:
            raise PathError(f"normal: a planar arc lies in the plane; leave normal out, got {show(normal)}")
        if reference is not None:
            raise PathError(f"reference: only a spatial arc takes one, got {show(reference)}")
        return np.array([1.0, 0.0]), np.array([0.0, 1.0]), None
    n = np.array([0.0, 0.0, 1.0]) if normal is None else vector("normal", normal, 3, "")
    nn = float(np.linalg.norm(n))
    if not nn > 0:
        raise PathError(f"normal: must be a non-zero vector, got {show(normal)}")
    n = n / nn
    if reference is None:
        ref = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 1 - 1e-9 else np.array([0.0, 1.0, 0.0])
    else:
        ref = vector("reference", reference, 3, "")
    u = ref - (ref @ n) * n
    if not np.linalg.norm(u) > 1e-9 * max(float(np.linalg.norm(ref)), 1e-300):
        raise PathError(f"reference: must not be parallel to the normal {fmt(n)}, got {show(reference)}")
    u = u / np.linalg.norm(u)
    return u, np.cross(n, u), n


@dataclass(frozen=True, eq=False, repr=False)
class Arc(_Kind):
    r"""A circular arc, parametrised by arc length.

    The point at angle ``theta`` is ``center + radius (cos(theta) u + sin(theta) v)``; the arc runs
    from ``start_angle`` to ``end_angle``, counter-clockwise (positive about the normal) when
    ``end_angle > start_angle``, clockwise otherwise; a sweep of more than ``2 pi`` goes round
    more than once. In the plane ``u, v`` are the world x and y axes. In space the arc lies in the
    plane through ``center`` normal to ``normal`` (default ``[0, 0, 1]``); ``u`` is ``reference``
    projected into that plane (default: the world x axis, or the world y axis when the normal is
    along x) and ``v = n x u``, so ``normal = [0, 0, 1]`` gives the planar convention.

    Parameters
    ----------
    center : array_like, shape (d,)
        Centre [m].
    radius : float
        Radius [m], > 0.
    start_angle, end_angle : float
        Angles of the two ends [rad]; they must differ.
    normal : array_like, shape (3,), optional
        Plane normal of a spatial arc (any length).
    reference : array_like, shape (3,), optional
        Direction of angle 0 in a spatial arc's plane (projected into it).
    orientation, orientations : optional
        Constant orientation, or the two end orientations (see :class:`Line`).

    Attributes
    ----------
    length : float
        ``radius * |end_angle - start_angle|`` [m].
    """

    center: np.ndarray
    radius: float
    start_angle: float
    end_angle: float
    normal: object = None
    reference: object = None
    orientation: object = None
    orientations: object = None

    kind = "arc"

    def __post_init__(self):
        c = vector("center", self.center, None, "m")
        r = positive("radius", self.radius, "m")
        a0 = number("start_angle", self.start_angle, "rad")
        a1 = number("end_angle", self.end_angle, "rad")
        if a1 == a0:
            raise PathError(f"end_angle: must differ from start_angle = {a0!r} rad (path length 0 m)")
        if not r * abs(a1 - a0) > shortest(c, r):
            raise PathError(f"end_angle: {a1:g} rad from start_angle = {a0:g} rad on radius {r:g} m is an arc of "
                            f"{r * abs(a1 - a0):.3g} m, not more than the shortest path, {shortest(c, r):.3g} m")
        given = {k: _list(vector(k, getattr(self, k), 3, "")) for k in ("normal", "reference")
                 if getattr(self, k) is not None and c.size == 3}
        u, v, n = _plane_basis(self.normal, self.reference, c.size)
        sense = 1.0 if a1 > a0 else -1.0
        length = r * abs(a1 - a0)
        e1 = np.cos(a0) * u + np.sin(a0) * v
        e2 = sense * (-np.sin(a0) * u + np.cos(a0) * v)
        self._set(center=readonly(c), radius=r, start_angle=a0, end_angle=a1, d=c.size, length=length,
                  normal=None if n is None else readonly(n), u=readonly(u), v=readonly(v), sense=sense,
                  _stops=(0.0, length), _geom=_ArcGeom(c, r, e1, e2, length), _given=given)
        if self.reference is not None:
            self._set(reference=readonly(u))
        self._set(_orient=Orientation(self.d, [0.0, length], self.orientation, self.orientations))

    def _geometry(self, s):
        return self._geom(s)

    def angle(self, s) -> np.ndarray:
        """The angle [rad] of the point at arc length ``s`` [m]."""
        return self.start_angle + self.sense * np.asarray(s, dtype=float) / self.radius

    @property
    def start(self) -> np.ndarray:
        """First point [m]."""
        return self.position(0.0)

    @property
    def end(self) -> np.ndarray:
        """Last point [m]."""
        return self.position(self.length)

    def _keys(self):
        k = {"center": _list(self.center), "radius": self.radius, "start_angle": self.start_angle,
             "end_angle": self.end_angle}
        k.update(self._given)  # as given, so that a file round trip rebuilds the same plane basis
        return k

    def __repr__(self) -> str:
        plane = "" if self.normal is None else f", normal={self.normal.tolist()}"
        return (f"Arc(center={self.center.tolist()}, radius={self.radius:g}, start_angle={self.start_angle:g}, "
                f"end_angle={self.end_angle:g}{plane}, length={self.length:.6g} m{self._orientation_repr()})")


# ---------------------------------------------------------------------------- polyline
@dataclass(frozen=True, eq=False, repr=False)
class Polyline(_Kind):
    """Straight legs through ``points``; sharp corners (stops) or corners rounded by tangent arcs.

    Without ``blend_radius`` the motion stops at every corner (``stops`` holds them; a point on
    the straight continuation of its legs is no corner). With it, each corner is replaced by the
    arc of that radius tangent to both legs, which starts ``blend_radius * tan(turn / 2)`` before
    the corner (``turn`` the angle between the legs), so the motion need not stop; a radius whose
    arcs do not fit on the legs is refused, as is a corner that reverses the direction.

    Parameters
    ----------
    points : array_like, shape (K, d)
        Waypoints [m], K >= 2, consecutive points distinct.
    blend_radius : float or array_like (K - 2,), optional
        Radius of the corner arcs [m], > 0: one for all corners or one per corner.
    orientation : optional
        Constant orientation (see :class:`Line`).
    orientations : sequence of K, optional
        One orientation per point, interpolated over ``s`` (C2 spline of the angle, or
        ``RotationSpline``/``Slerp``); a blended corner's orientation is placed at its arc's
        midpoint.

    Attributes
    ----------
    length : float
        Arc length [m].
    corners : ndarray, shape (K,)
        The parameter value [m] of each waypoint (of the arc midpoint at a blended corner).
    """

    points: np.ndarray
    blend_radius: object = None
    orientation: object = None
    orientations: object = None

    kind = "polyline"

    def __post_init__(self):
        pts = point_list("points", self.points)
        legs = no_repeats("points", pts)
        K, d = pts.shape
        dirs = np.diff(pts, axis=0) / legs[:, None]
        turn = np.zeros(K)  # turning angle at each point (0 at the ends)
        for k in range(1, K - 1):
            a, b = dirs[k - 1], dirs[k]
            turn[k] = np.arctan2(np.linalg.norm(b - (a @ b) * a), a @ b)
        if self.blend_radius is None:
            rho = None
            pieces = [_LineGeom(pts[j], dirs[j], legs[j]) for j in range(K - 1)]
            offsets = np.concatenate([[0.0], np.cumsum(legs)])
            knots = offsets.copy()
            stops = [offsets[k] for k in range(K) if k in (0, K - 1) or turn[k] > STRAIGHT]
        else:
            rho = self._radii(K)
            pieces, offsets, knots = self._blend(pts, legs, dirs, turn, rho)
            stops = [0.0, offsets[-1]]
        length = float(offsets[-1])
        self._set(points=readonly(pts), blend_radius=rho, d=d, length=length, corners=readonly(knots),
                  turns=readonly(turn), _pieces=pieces, _offsets=offsets, _stops=tuple(stops))
        self._set(_orient=Orientation(d, knots, self.orientation, self.orientations))

    def _radii(self, K):
        br = self.blend_radius
        if K < 3:
            raise PathError(f"blend_radius: a polyline of {K} points has no corner to blend, got {show(br)} m")
        if isinstance(br, (list, tuple, np.ndarray)):
            if len(br) != K - 2:
                raise PathError(f"blend_radius: expected one radius or {K - 2} (one per corner) [m], got {len(br)}")
            rho = np.array([positive(f"blend_radius.{i + 1}", x, "m") for i, x in enumerate(br)])
            return readonly(rho)
        v = number("blend_radius", br, "m")
        if not v > 0:
            raise PathError(f"blend_radius: must be > 0 m (leave it out for sharp corners), got {show(br)} m")
        return v

    @staticmethod
    def _blend(pts, legs, dirs, turn, rho):
        K = pts.shape[0]
        radius = np.zeros(K)
        radius[1:-1] = rho
        back = np.zeros(K)  # distance from each corner to its arc's tangent points
        for k in range(1, K - 1):
            if turn[k] > np.pi - 1e-9:
                raise PathError(f"points.{k + 1}: the path reverses at {fmt(pts[k])} m; no arc can round "
                                "that corner (split it into segments)")
            if turn[k] > STRAIGHT:
                back[k] = radius[k] * np.tan(turn[k] / 2)
        for j in range(K - 1):
            need = back[j] + back[j + 1]
            if need > legs[j] * (1 + 1e-12):
                k = j + 1 if back[j + 1] > 0 else j
                tans = np.tan(turn[j] / 2) * (0 < j) + np.tan(turn[j + 1] / 2) * (j + 1 < K - 1)
                value = rho if np.ndim(rho) == 0 else rho[k - 1]
                raise PathError(
                    f"blend_radius: {value:g} m too large for the corner at points.{k + 1} = {fmt(pts[k])} m "
                    f"(turn {turn[k]:.4g} rad): the arcs need {need:.6g} m of the {legs[j]:.6g} m leg from "
                    f"points.{j + 1} to points.{j + 2}; at most {legs[j] / tans:.6g} m fits")
        scale = max(1.0, float(np.abs(pts).max()))
        pieces, offsets, knots = [], [0.0], [0.0]
        s = 0.0
        for j in range(K - 1):
            straight = legs[j] - back[j] - back[j + 1]
            if straight > 1e-12 * scale:
                pieces.append(_LineGeom(pts[j] + back[j] * dirs[j], dirs[j], straight))
                s += straight
                offsets.append(s)
            k = j + 1
            if k == K - 1:
                break
            if back[k] == 0:
                knots.append(s)
                continue
            a, b = dirs[k - 1], dirs[k]
            nrm = b - (a @ b) * a
            nrm /= np.linalg.norm(nrm)
            t1 = pts[k] - back[k] * a
            centre = t1 + radius[k] * nrm
            arc_len = radius[k] * turn[k]
            pieces.append(_ArcGeom(centre, radius[k], -nrm, a, arc_len))
            knots.append(s + arc_len / 2)
            s += arc_len
            offsets.append(s)
        knots.append(s)
        return pieces, np.array(offsets), np.array(knots)

    def _geometry(self, s):
        return _piecewise(self._offsets, s, self._pieces)

    @property
    def breaks(self) -> np.ndarray:
        """Parameter values where pieces meet (legs, corner arcs), ascending, ends included."""
        return np.array(self._offsets)

    def _keys(self):
        k = {"points": [_list(p) for p in self.points]}
        if self.blend_radius is not None:
            k["blend_radius"] = float(self.blend_radius) if np.ndim(self.blend_radius) == 0 else _list(self.blend_radius)
        return k

    def __repr__(self) -> str:
        blend = "" if self.blend_radius is None else f", blend_radius={show(self.blend_radius)}"
        return (f"Polyline(<{len(self.points)} points>{blend}, length={self.length:.6g} m"
                f"{self._orientation_repr()})")


# ---------------------------------------------------------------------------- turn
@dataclass(frozen=True, eq=False, repr=False, init=False)
class Turn(_Kind):
    """A rotation in place: the position fixed, the orientation from one to another.

    The parameter ``s`` is the rotation angle [rad] (``unit = 'rad'``, ``length`` the total
    angle). In the plane the angle goes linearly from ``orientations[0]`` to ``orientations[1]``
    (the values as given: ``[0, 7]`` turns more than once); in space the platform rotates about one
    fixed axis (world frame) by the smallest angle taking the first orientation to the second
    (``Slerp``), so ``|w'| = 1``.

    Parameters
    ----------
    position : array_like, shape (d,)
        The fixed position [m].
    orientations : sequence of 2
        Start and end orientation [rad]: angles (planar) or rotation vectors (spatial); they must differ.

    Attributes
    ----------
    point : ndarray, shape (d,)
        The fixed position [m] (``position(s)`` is the method of every path).
    length : float
        Rotation angle [rad].
    axis : ndarray, shape (r,)
        ``w'``: the unit rotation axis, world frame (planar: ``[+1]`` or ``[-1]``).
    """

    point: np.ndarray
    orientations: object

    kind = "turn"
    unit = "rad"

    def __init__(self, position, orientations):
        self._set(point=position, orientations=orientations)
        p = vector("position", position, None, "m")
        d = p.size
        if not isinstance(self.orientations, (list, tuple, np.ndarray)) or len(self.orientations) != 2:
            n = len(self.orientations) if isinstance(self.orientations, (list, tuple, np.ndarray)) else None
            raise PathError(f"orientations: a turn takes 2 orientations (start, end) [rad], got "
                            f"{n if n is not None else show(self.orientations)}")
        o0 = orientation_value("orientations.1", self.orientations[0], d)
        o1 = orientation_value("orientations.2", self.orientations[1], d)
        if d == 2:
            angle = abs(float(o1[0] - o0[0]))
        else:
            from scipy.spatial.transform import Rotation

            angle = float((Rotation.from_rotvec(o0).inv() * Rotation.from_rotvec(o1)).magnitude())
        if not angle > 0:
            raise PathError(f"orientations.2: must differ from orientations.1 = {o0.tolist()} rad "
                            "(a turn of 0 rad)")
        if not angle > shortest(o0, o1):
            raise PathError(f"orientations.2: {_list(o1)} rad must differ from orientations.1 = {_list(o0)} rad "
                            f"by more than {shortest(o0, o1):.3g} rad (a turn of {angle:.3g} rad)")
        orient = Orientation(d, [0.0, angle], orientations=[o0, o1])
        self._set(point=readonly(p), orientations=readonly([o0, o1]), d=d, length=angle,
                  _stops=(0.0, angle), _orient=orient)
        self._set(axis=readonly(orient.evaluate([0.0])[1][0]))

    def _geometry(self, s):
        n = s.size
        return (np.broadcast_to(self.point, (n, self.d)).copy(), np.zeros((n, self.d)),
                np.zeros((n, self.d)))

    def to_mapping(self) -> dict:
        """This path as the mapping of a path file (``type`` and its keys, without ``format``)."""
        return {"type": "turn", "position": _list(self.point), **self._orient.mapping()}

    def __repr__(self) -> str:
        o = self.orientations[:, 0] if self.d == 2 else self.orientations
        return (f"Turn(position={self.point.tolist()}, orientations={o.tolist()}, "
                f"length={self.length:.6g} rad)")



# ---------------------------------------------------------------------------- segments
def _sample_ends(path):
    smp = path.sample(np.array([0.0, path.length]))
    return smp


def _rotation_gap(o_a, o_b, d) -> float:
    if d == 2:
        return abs(float(o_a[0] - o_b[0]))
    from scipy.spatial.transform import Rotation

    return float((Rotation.from_rotvec(np.array(o_a)).inv() * Rotation.from_rotvec(np.array(o_b))).magnitude())


@dataclass(frozen=True, eq=False, repr=False)
class Segments(_Kind):
    """Paths joined end to start, ``s`` running on through them.

    Each segment keeps its own orientation. A join must be continuous in position and orientation
    (a gap above ``1e-9`` m, relative to the coordinates' size, or ``1e-9`` rad, is refused); a
    join whose tangents ``p'`` or ``w'`` differ (by more than ``1e-9``) is a stop, as is every
    segment's own stop. All segments have the same dimension and unit (``'m'``, or ``'rad'`` for
    turns only).

    Parameters
    ----------
    segments : sequence of Path
        The pieces, at least one.

    Attributes
    ----------
    length : float
        Sum of the segments' lengths [m or rad].
    offsets : ndarray, shape (len(segments) + 1,)
        The parameter value where each segment starts, then ``length``.
    """

    segments: tuple

    kind = "segments"

    def __post_init__(self):
        segs = tuple(self.segments) if isinstance(self.segments, (list, tuple)) else None
        if not segs:
            raise PathError(f"segments: expected a non-empty list of paths, got {show(self.segments)}")
        for i, seg in enumerate(segs):
            if not isinstance(seg, Path):
                raise PathError(f"segments.{i + 1}: expected a path, got {show(seg)}")
        d, unit = segs[0].d, segs[0].unit
        for i, seg in enumerate(segs[1:], 2):
            if seg.d != d:
                raise PathError(f"segments.{i}: has {seg.d} coordinates per point, segments.1 has {d} [m]")
            if seg.unit != unit:
                raise PathError(f"segments.{i}: its s is in {seg.unit}, that of segments.1 in {unit}; "
                                "a turn cannot join a translating path (use separate paths)")
        offsets = np.concatenate([[0.0], np.cumsum([seg.length for seg in segs])])
        stops = {0.0, float(offsets[-1])}
        for i, seg in enumerate(segs):
            stops.update(float(offsets[i] + x) for x in seg.stops[1:-1])
        ends = [_sample_ends(seg) for seg in segs]
        for i in range(1, len(segs)):
            a, b = ends[i - 1], ends[i]
            pa, pb = a.position[1], b.position[0]
            scale = max(1.0, float(np.abs(pa).max()))
            gap = float(np.linalg.norm(pa - pb))
            if gap > 1e-9 * scale:
                raise PathError(f"segments.{i + 1}: starts at {fmt(pb)} m, {gap:.3g} m from the end of "
                                f"segments.{i} at {[float(x) for x in pa]} m (segments join end to start)")
            turn = _rotation_gap(a.orientation[1], b.orientation[0], d)
            if turn > 1e-9:
                raise PathError(f"segments.{i + 1}: starts at orientation {b.orientation[0].tolist()} rad, "
                                f"{turn:.3g} rad from the end of segments.{i} at "
                                f"{a.orientation[1].tolist()} rad")
            if (np.linalg.norm(a.tangent[1] - b.tangent[0]) > 1e-9
                    or np.linalg.norm(a.angular_rate[1] - b.angular_rate[0]) > 1e-9):
                stops.add(float(offsets[i]))
        stops = sorted(stops)
        self._set(segments=segs, d=d, unit=unit, length=float(offsets[-1]), offsets=readonly(offsets),
                  _stops=tuple(stops))

    def sample(self, s) -> PathSample:
        """Position, orientation and their derivatives at parameter values ``s``.

        Parameters
        ----------
        s : array_like, shape (N,)
            Path parameter [m, or rad when every segment is a :class:`Turn`].

        Returns
        -------
        PathSample
        """
        s = np.atleast_1d(np.asarray(s, dtype=float)).reshape(-1)
        fields = ("position", "tangent", "tangent_derivative", "orientation", "angular_rate",
                  "angular_rate_derivative")

        def piece(seg):
            def f(t):
                smp = seg.sample(t)
                return [getattr(smp, k) for k in fields]
            return f

        parts = _piecewise(np.asarray(self.offsets[:-1]), s, [piece(seg) for seg in self.segments])
        return PathSample(s, *parts)

    def position(self, s) -> np.ndarray:
        """``p(s)`` [m], shape (..., d) for ``s`` of shape (...)."""
        s = np.asarray(s, dtype=float)
        pieces = [lambda t, seg=seg: (seg.position(t).reshape(-1, self.d),) for seg in self.segments]
        (p,) = _piecewise(np.asarray(self.offsets[:-1]), s.reshape(-1), pieces)
        return p.reshape(*s.shape, self.d)

    @property
    def rotates(self) -> bool:
        """True when the orientation changes along the path."""
        return any(seg.rotates for seg in self.segments)

    @property
    def breaks(self) -> np.ndarray:
        """Parameter values where pieces meet (the joins and each segment's own), ascending, ends included."""
        b = [self.offsets[i] + np.asarray(getattr(seg, "breaks", [0.0, seg.length]))
             for i, seg in enumerate(self.segments)]
        return np.unique(np.concatenate(b))

    def to_mapping(self) -> dict:
        """This path as the mapping of a path file (``type`` and its keys, without ``format``)."""
        return {"type": "segments", "segments": [seg.to_mapping() for seg in self.segments]}

    def __repr__(self) -> str:
        kinds = ", ".join(getattr(seg, "kind", type(seg).__name__) for seg in self.segments)
        return f"Segments([{kinds}], length={self.length:.6g} {self.unit})"
