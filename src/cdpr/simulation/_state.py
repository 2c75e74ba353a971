r"""The integrator's state vector and the pose and twist it encodes.

Points: ``(p, v)``. Planar bodies: ``(p, phi, v, omega)``. Spatial bodies: ``(p, q, v, omega)``
with ``q`` a unit quaternion ``(x, y, z, w)`` (scipy's :class:`~scipy.spatial.transform.Rotation`
order) and ``omega`` the angular velocity in the world frame, ``q_dot = 1/2 (omega, 0) * q``; the
quaternion is normalised whenever it is read (by ``Rotation.from_quat``), and poses are reported
with the rotation vector, its angle in ``[0, pi]`` (:func:`cdpr.kinematics.split_pose`).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..robot import Robot

__all__ = ["state_size", "pack", "unpack", "pose_rate"]


def _quaternion_state(robot: Robot) -> bool:
    return robot.is_rigid and robot.d == 3


def state_size(robot: Robot) -> int:
    """Length of the state vector: 13 for a spatial body, ``2 n`` otherwise."""
    return 13 if _quaternion_state(robot) else 2 * robot.n


def pack(robot: Robot, pose, twist) -> np.ndarray:
    """State vector from a pose (shape (n,)) and a twist (shape (n,)), shape (state_size,)."""
    pose = np.asarray(pose, dtype=float).reshape(-1)
    twist = np.asarray(twist, dtype=float).reshape(-1)
    if _quaternion_state(robot):
        return np.concatenate([pose[:3], Rotation.from_rotvec(pose[3:6]).as_quat(), twist])
    return np.concatenate([pose, twist])


def unpack(robot: Robot, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pose (shape (n,)) and twist (shape (n,)) of a state vector."""
    if _quaternion_state(robot):
        return np.concatenate([y[:3], Rotation.from_quat(y[3:7]).as_rotvec()]), y[7:13]
    n = robot.n
    return y[:n], y[n:]


def pose_rate(robot: Robot, y: np.ndarray, twist: np.ndarray) -> np.ndarray:
    """Time derivative of the pose part of the state: ``v`` (and ``omega`` or ``q_dot``)."""
    if _quaternion_state(robot):
        q = y[3:7] / np.linalg.norm(y[3:7])
        w = twist[3:6]
        qv, qw = q[:3], q[3]
        # (omega, 0) * q, the quaternion product, halved
        wxq = np.array([w[1] * qv[2] - w[2] * qv[1], w[2] * qv[0] - w[0] * qv[2], w[0] * qv[1] - w[1] * qv[0]])
        dq = 0.5 * np.concatenate([qw * w + wxq, [-w @ qv]])
        return np.concatenate([twist[:3], dq])
    return twist
