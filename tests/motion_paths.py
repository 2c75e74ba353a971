"""Small paths written for the tests (independent of the path kinds of ``cdpr.paths``): a circle
arc, a line with a turning platform (plane and space) and a corner of two lines (a stop)."""

from __future__ import annotations

import numpy as np

from cdpr.paths import Path, PathSample


class CircleArc(Path):
    """Planar arc ``p = c + R (cos th, sin th)``, ``th = th0 + s / R``, arc length ``s``;
    optionally the platform angle turns with it, ``phi = phi0 + turn * s``."""

    d = 2

    def __init__(self, center, radius, start_angle, end_angle, phi0=0.0, turn=0.0):
        self.c = np.asarray(center, float)
        self.R, self.th0 = float(radius), float(start_angle)
        self.sign = 1.0 if end_angle > start_angle else -1.0
        self.length = abs(end_angle - start_angle) * self.R
        self.phi0, self.turn = float(phi0), float(turn)

    def sample(self, s):
        s = np.atleast_1d(np.asarray(s, float))
        th = self.th0 + self.sign * s / self.R
        e = np.stack([np.cos(th), np.sin(th)], -1)
        t = self.sign * np.stack([-np.sin(th), np.cos(th)], -1)
        return PathSample(s=s, position=self.c + self.R * e, tangent=t, tangent_derivative=-e / self.R,
                          orientation=(self.phi0 + self.turn * s)[:, None], angular_rate=self.turn,
                          angular_rate_derivative=0.0)


class TurningLine(Path):
    """Straight line from ``start`` to ``end`` (arc length ``s``) while the platform turns about
    the fixed world axis ``axis`` (space) by ``turn`` rad per metre, from the rotation ``rv0``;
    in the plane the angle is ``phi0 + turn * s``."""

    def __init__(self, start, end, turn, axis=None, rv0=None, phi0=0.0):
        self.a, b = np.asarray(start, float), np.asarray(end, float)
        self.d = self.a.size
        self.length = float(np.linalg.norm(b - self.a))
        self.u = (b - self.a) / self.length
        self.turn = float(turn)
        self.axis = None if axis is None else np.asarray(axis, float) / np.linalg.norm(axis)
        self.rv0 = np.zeros(3) if rv0 is None else np.asarray(rv0, float)
        self.phi0 = phi0

    def sample(self, s):
        from scipy.spatial.transform import Rotation

        s = np.atleast_1d(np.asarray(s, float))
        pos = self.a + s[:, None] * self.u
        if self.d == 2:
            ori, rate = (self.phi0 + self.turn * s)[:, None], self.turn
        else:  # R(s) = Rot(axis, turn s) R0: omega = axis * turn * sd in the world frame
            ori = (Rotation.from_rotvec(np.outer(self.turn * s, self.axis)) * Rotation.from_rotvec(self.rv0)).as_rotvec()
            rate = self.turn * self.axis
        return PathSample(s=s, position=pos, tangent=self.u, tangent_derivative=0.0, orientation=ori,
                          angular_rate=rate, angular_rate_derivative=0.0)


class Corner(Path):
    """Two straight segments ``a -> b -> c`` joined at a corner, where the motion must stop."""

    def __init__(self, a, b, c):
        self.p = [np.asarray(x, float) for x in (a, b, c)]
        self.d = self.p[0].size
        self.L1 = float(np.linalg.norm(self.p[1] - self.p[0]))
        self.L2 = float(np.linalg.norm(self.p[2] - self.p[1]))
        self.length = self.L1 + self.L2

    @property
    def stops(self):
        return np.array([0.0, self.L1, self.length])

    def sample(self, s):
        s = np.atleast_1d(np.asarray(s, float))
        u1 = (self.p[1] - self.p[0]) / self.L1
        u2 = (self.p[2] - self.p[1]) / self.L2
        first = (s < self.L1)[:, None]
        pos = np.where(first, self.p[0] + s[:, None] * u1, self.p[1] + (s - self.L1)[:, None] * u2)
        tan = np.where(first, u1, u2)
        r = 1 if self.d == 2 else 3
        return PathSample(s=s, position=pos, tangent=tan, tangent_derivative=0.0, orientation=np.zeros(r),
                          angular_rate=0.0, angular_rate_derivative=0.0)
