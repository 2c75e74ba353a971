r"""The geometric path: the protocol every analysis along a motion consumes.

A path is a curve ``q(s)`` in the platform's pose space over a scalar parameter ``s`` in
``[0, length]``: the arc length of the position [m] for a translating motion, or the rotation
angle [rad] for a pure rotation (the position fixed). Along it, with path speed ``sd`` and path
acceleration ``sdd``,

.. math::

    v = p'(s)\,\dot s, \quad a = p'(s)\,\ddot s + p''(s)\,\dot s^2, \quad
    \omega = w'(s)\,\dot s, \quad \dot\omega = w'(s)\,\ddot s + w''(s)\,\dot s^2,

with ``w'`` the angular velocity per unit path speed in the world frame (planar: ``d phi/ds``).
Every constraint of the index and of the time-optimal motion is then linear in
``(u, x) = (sdd, sd^2)`` at fixed ``s``.

:class:`PathSample` holds these quantities at N parameter values (batched, read-only arrays);
:class:`Path` is the abstract base of every path kind (:mod:`cdpr.paths`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

__all__ = ["Path", "PathSample", "PathError"]


class PathError(ValueError):
    """An invalid path: the message names the field, the value and the unit."""


def _readonly(a) -> np.ndarray:
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


def orientation_dof(d: int) -> int:
    """Orientation parameters of a pose in ``d`` dimensions: 1 (angle) in the plane, 3 (rotation vector) in space."""
    return 1 if d == 2 else 3


@dataclass(frozen=True)
class PathSample:
    r"""Position, orientation and their derivatives along ``s`` at N parameter values.

    Attributes
    ----------
    s : ndarray, shape (N,)
        Path parameter [m, or rad for a rotation-only path].
    position : ndarray, shape (N, d)
        ``p(s)``, centre of mass, world frame [m].
    tangent : ndarray, shape (N, d)
        ``p'(s)`` [m per unit s]; unit length where ``s`` is the arc length, zero on a pure rotation.
    tangent_derivative : ndarray, shape (N, d)
        ``p''(s)`` [m per unit s^2]; ``|p''| = 1/radius`` on an arc.
    orientation : ndarray, shape (N, r)
        Pose orientation, ``r = 1`` (angle ``phi`` [rad]) in the plane, ``r = 3`` (rotation vector
        [rad], platform frame to world frame) in space.
    angular_rate : ndarray, shape (N, r)
        ``w'(s)``: angular velocity per unit path speed, world frame [rad per unit s].
    angular_rate_derivative : ndarray, shape (N, r)
        ``w''(s)`` [rad per unit s^2].
    """

    s: np.ndarray
    position: np.ndarray
    tangent: np.ndarray
    tangent_derivative: np.ndarray
    orientation: np.ndarray
    angular_rate: np.ndarray
    angular_rate_derivative: np.ndarray

    def __post_init__(self):
        s = np.atleast_1d(np.asarray(self.s, dtype=float))
        N = s.size
        object.__setattr__(self, "s", _readonly(s))
        P = np.asarray(self.position, dtype=float).reshape(N, -1)
        d = P.shape[1]
        if d not in (2, 3):
            raise PathError(f"position: expected 2 or 3 coordinates per point [m], got {d}")
        r = orientation_dof(d)
        for name, width in (("position", d), ("tangent", d), ("tangent_derivative", d),
                            ("orientation", r), ("angular_rate", r), ("angular_rate_derivative", r)):
            a = np.asarray(getattr(self, name), dtype=float)
            a = np.broadcast_to(a.reshape(-1, width) if a.size == N * width else a, (N, width))
            object.__setattr__(self, name, _readonly(a))

    @property
    def N(self) -> int:
        """Number of parameter values."""
        return self.s.size

    @property
    def d(self) -> int:
        """Dimension of the position space (2 or 3)."""
        return self.position.shape[1]

    @property
    def rotates(self) -> bool:
        """True when the orientation changes anywhere in the sample."""
        return bool(np.any(self.angular_rate != 0) or np.any(self.angular_rate_derivative != 0))

    def rotations(self) -> np.ndarray:
        """Rotation matrices ``R(s)``, shape (N, d, d) (platform frame to world frame)."""
        if self.d == 2:
            c, s = np.cos(self.orientation[:, 0]), np.sin(self.orientation[:, 0])
            return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)
        from scipy.spatial.transform import Rotation

        return Rotation.from_rotvec(np.array(self.orientation)).as_matrix()  # scipy refuses read-only buffers

    def _check(self, robot):
        if robot.d != self.d:
            raise PathError(f"path: has {self.d} coordinates per point, the robot {robot.d} [m]")
        if not robot.is_rigid and self.rotates:
            raise PathError("path: turns the platform, but the robot's platform is a point (motion "
                            f"{robot.motion}); give a constant orientation")

    def _stack(self, robot, lin, ang) -> np.ndarray:
        self._check(robot)
        return np.concatenate([lin, ang], axis=1) if robot.is_rigid else np.array(lin)

    def poses(self, robot) -> np.ndarray:
        """Pose vectors ``[position, orientation]`` for ``robot``, shape (N, robot.n)."""
        return self._stack(robot, self.position, self.orientation)

    def twists(self, robot, speed) -> np.ndarray:
        """Platform twists ``[p' sd, w' sd]`` at path speeds ``speed`` (shape (N,) or scalar), shape (N, n)."""
        sd = np.broadcast_to(np.asarray(speed, dtype=float), (self.N,))[:, None]
        return self._stack(robot, self.tangent * sd, self.angular_rate * sd)

    def accelerations(self, robot, speed, accel) -> np.ndarray:
        """``[p' sdd + p'' sd^2, w' sdd + w'' sd^2]`` at path speeds and accelerations, shape (N, n)."""
        sd = np.broadcast_to(np.asarray(speed, dtype=float), (self.N,))[:, None]
        sdd = np.broadcast_to(np.asarray(accel, dtype=float), (self.N,))[:, None]
        lin = self.tangent * sdd + self.tangent_derivative * sd**2
        ang = self.angular_rate * sdd + self.angular_rate_derivative * sd**2
        return self._stack(robot, lin, ang)

    def subset(self, sel) -> "PathSample":
        """The sample at the indices or mask ``sel``."""
        return PathSample(*(getattr(self, f)[sel] for f in (
            "s", "position", "tangent", "tangent_derivative", "orientation", "angular_rate",
            "angular_rate_derivative")))


class Path(ABC):
    """Abstract base of every path kind.

    Subclasses set ``d`` (2 or 3), ``length`` (the range of ``s``), ``unit`` (``'m'`` or
    ``'rad'``) and ``stops`` (the parameter values where the motion must come to rest, ``0``
    and ``length`` included, ascending) and implement :meth:`sample`.
    """

    d: int
    length: float
    unit: str = "m"

    @property
    def stops(self) -> np.ndarray:
        """Parameter values where the motion must stop, ascending, ``0`` and ``length`` included."""
        return np.array([0.0, self.length])

    @abstractmethod
    def sample(self, s) -> PathSample:
        """Position, orientation and their derivatives at parameter values ``s`` (array_like, shape (N,))."""

    def position(self, s) -> np.ndarray:
        """``p(s)`` [m], shape (..., d)."""
        s = np.asarray(s, dtype=float)
        return self.sample(s.reshape(-1)).position.reshape(*s.shape, self.d)

    def grid(self, points: int) -> np.ndarray:
        """``points`` parameter values from 0 to ``length``, evenly spaced, shape (points,)."""
        points = int(points)
        if points < 2:
            raise PathError(f"points: need at least 2, got {points}")
        return np.linspace(0.0, self.length, points)

    def points(self, N: int) -> tuple[np.ndarray, np.ndarray]:
        """``N`` evenly spaced parameter values and their positions: ``(s (N,), positions (N, d))``."""
        s = self.grid(N)
        return s, self.position(s)

    @property
    def rotates(self) -> bool:
        """True when the orientation changes along the path."""
        return self.sample(self.grid(33)).rotates
