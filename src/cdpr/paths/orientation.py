r"""The platform's orientation along a path: constant, or interpolated through waypoints.

Every path kind takes either ``orientation=`` (one constant orientation; zero by default) or
``orientations=`` (one per waypoint: the two ends of a line or an arc, every point of a polyline
or a spline), placed at the waypoints' parameter values ``s_k`` and interpolated smoothly over
``s``:

* planar (the angle ``phi`` [rad]): scipy's ``CubicSpline`` of the angle, C2 (linear for two
  waypoints); the angles are used as given, so ``[0, 7]`` turns more than once;
* spatial (rotation vectors [rad], platform frame to world frame): scipy's ``Slerp`` for two
  waypoints (a rotation about one axis at a constant rate) and ``RotationSpline`` (C2 angular
  rate) for three or more.

Both scipy interpolators return angular rates in the *platform* (body) frame, ``R^T dR/ds``
(checked by finite differences in the tests); the path protocol wants the world frame, so
``w'(s) = R(s) w_body'(s)`` and, because ``d/ds (R w_b) = R (w_b x w_b + w_b') = R w_b'``,
``w''(s) = R(s) w_body''(s)``.
"""

from __future__ import annotations

import numpy as np

from ._base import PathError, orientation_dof
from ._checks import number, readonly, show, vector

__all__ = ["Orientation", "orientation_value"]


def orientation_value(name: str, value, d: int) -> np.ndarray:
    """One orientation: an angle [rad] in the plane (a number), a rotation vector [rad] in space."""
    if d == 2:
        if isinstance(value, (list, tuple, np.ndarray)) and np.size(value) == 1:
            value = value.reshape(-1)[0] if isinstance(value, np.ndarray) else value[0]
        return np.array([number(name, value, "rad")])
    return vector(name, value, 3, "rad")


class Orientation:
    """The orientation along ``s``: constant, or through waypoints at parameter values ``knots``.

    Parameters
    ----------
    d : int
        Dimension of the position space (2 or 3).
    knots : array_like, shape (K,)
        Parameter values of the waypoints, increasing [m or rad].
    orientation : float or array_like, optional
        Constant orientation: an angle [rad] (planar) or a rotation vector, shape (3,) [rad]; zero
        by default.
    orientations : sequence, optional
        One orientation per waypoint (K of them); exclusive with ``orientation``.
    """

    def __init__(self, d: int, knots, orientation=None, orientations=None):
        self.d = d
        self.r = orientation_dof(d)
        knots = np.asarray(knots, dtype=float).reshape(-1)
        if orientation is not None and orientations is not None:
            raise PathError("orientations: give either orientation (constant) or orientations "
                            f"(one per waypoint), not both; got orientation = {show(orientation)}")
        if orientations is None:
            value = np.zeros(self.r) if orientation is None else orientation_value("orientation", orientation, d)
            self.kind = "constant"
            self.values = readonly(value[None, :])
            self.knots = readonly(knots[[0, -1]])
            self._given_constant = orientation is not None
            return
        if isinstance(orientations, np.ndarray):
            orientations = list(orientations)
        if not isinstance(orientations, (list, tuple)):
            raise PathError(f"orientations: expected a list of {knots.size} orientations [rad] "
                            f"(one per waypoint), got {show(orientations)}")
        if len(orientations) != knots.size:
            raise PathError(f"orientations: expected {knots.size} (one per waypoint) [rad], got "
                            f"{len(orientations)}")
        values = np.array([orientation_value(f"orientations.{i + 1}", o, d) for i, o in enumerate(orientations)])
        self.values = readonly(values)
        self.knots = readonly(knots)
        self._given_constant = False
        if d == 2:
            from scipy.interpolate import CubicSpline

            self.kind = "spline"
            self._spline = CubicSpline(knots, values[:, 0])
            return
        from scipy.spatial.transform import Rotation, RotationSpline, Slerp

        rots = Rotation.from_rotvec(values)
        if knots.size == 2:
            self.kind = "slerp"
            self._slerp = Slerp(knots, rots)
            self._body_rate = (rots[0].inv() * rots[1]).as_rotvec() / (knots[1] - knots[0])
        else:
            self.kind = "spline"
            self._spline = RotationSpline(knots, rots)

    @property
    def rotates(self) -> bool:
        """True when the orientation changes (the waypoints differ)."""
        if self.kind == "constant":
            return False
        if self.d == 2:
            return bool(np.any(self.values != self.values[0]))
        from scipy.spatial.transform import Rotation

        rots = Rotation.from_rotvec(np.array(self.values))
        return bool(np.any((rots[0].inv() * rots).magnitude() > 0))

    def evaluate(self, s):
        """Orientation, ``w'`` and ``w''`` (world frame) at ``s``, each shape (N, r)."""
        s = np.asarray(s, dtype=float).reshape(-1)
        N = s.size
        if self.kind == "constant":
            return np.broadcast_to(self.values, (N, self.r)), np.zeros((N, self.r)), np.zeros((N, self.r))
        if self.d == 2:
            sp = self._spline
            return sp(s)[:, None], sp(s, 1)[:, None], sp(s, 2)[:, None]
        from scipy.spatial.transform import Rotation

        if self.kind == "slerp":
            lo, hi = self.knots[0], self.knots[-1]
            sc = np.clip(s, lo, hi)
            # beyond the ends: continue at the same body rate (exactly what Slerp does inside)
            rot = self._slerp(sc) * Rotation.from_rotvec((s - sc)[:, None] * self._body_rate)
            w1 = rot.apply(np.tile(self._body_rate, (N, 1)))
            return rot.as_rotvec(), np.atleast_2d(w1), np.zeros((N, 3))
        rot = self._spline(s)
        w1 = rot.apply(np.atleast_2d(self._spline(s, 1)))
        w2 = rot.apply(np.atleast_2d(self._spline(s, 2)))
        return rot.as_rotvec().reshape(N, 3), np.atleast_2d(w1), np.atleast_2d(w2)

    def mapping(self) -> dict:
        """The orientation keys of a path file (empty for the default zero orientation)."""
        if self.kind == "constant":
            if not self._given_constant:
                return {}
            v = self.values[0]
            return {"orientation": float(v[0]) if self.d == 2 else [float(x) for x in v]}
        if self.d == 2:
            return {"orientations": [float(v[0]) for v in self.values]}
        return {"orientations": [[float(x) for x in v] for v in self.values]}

    def kwargs(self) -> dict:
        """The constructor keywords that rebuild this orientation on a path kind."""
        return self.mapping()

    def describe(self) -> str:
        """A short text for ``repr``: empty for the default."""
        m = self.mapping()
        if not m:
            return ""
        k, v = next(iter(m.items()))
        return f", {k}={v}" if len(str(v)) < 60 else f", {k}=<{len(v)} waypoints>"
