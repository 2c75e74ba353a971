r"""Dynamics of the platform and of the drums (full model, thesis sec. 3.1 and 4.2).

Platform (Newton-Euler, world frame, about the centre of mass)::

    M a + h(pose, twist) = S tau + w_g,      M = blockdiag(m I, R I_body R^T)

with ``h`` the gyroscopic term ``(0, omega x I_w omega)`` and ``w_g = (m g, 0)``.

Drums (eq. 7-8 with the sign of docs/conventions.md)::

    c_i = r_i tau_i + I_i alpha_i,   alpha_i = -l_ddot_i / r_i,   beta_i = -l_dot_i / r_i

Eliminating the tensions gives the equation of motion of the whole machine, used by the forward
simulation::

    (M + J^T D J) a = -J^T diag(1/r) c - J^T D b - h + w_g,   D = diag(I_i / r_i^2)
"""

from __future__ import annotations

import numpy as np

from .kinematics import (
    _split_twist,
    centripetal_term,
    jacobian,
    split_pose,
)
from .robot import Robot

__all__ = [
    "mass_matrix",
    "gyroscopic_term",
    "gravity_wrench",
    "drum_speeds",
    "drum_accelerations",
    "torques_from_tensions",
    "tensions_from_torques",
    "required_wrench",
    "platform_acceleration",
    "kinetic_energy",
]


def _full(robot: Robot, vec) -> np.ndarray:
    a, alpha = _split_twist(robot, vec)
    return np.concatenate([a, alpha]) if robot.is_rigid else a


def mass_matrix(robot: Robot, pose) -> np.ndarray:
    """Platform mass matrix in the world frame, shape (n, n) [kg, kg m^2].

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.dynamics import mass_matrix
    >>> mass_matrix(cdpr.load_robot(), [2.5, 2.5]).tolist()
    [[0.08, 0.0], [0.0, 0.08]]
    """
    d, n = robot.d, robot.n
    M = np.zeros((n, n))
    M[:d, :d] = robot.mass * np.eye(d)
    if robot.is_rigid:
        if d == 2:
            M[2, 2] = robot.inertia[0, 0]
        else:
            _, R = split_pose(robot, pose)
            M[3:, 3:] = R @ robot.inertia @ R.T
    return M


def gyroscopic_term(robot: Robot, pose, twist) -> np.ndarray:
    """``h = (0, omega x I_w omega)``, shape (n,) [N, N m]; zero for points and in the plane.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.dynamics import gyroscopic_term
    >>> gyroscopic_term(cdpr.load_robot(), [2.5, 2.5], [1.0, 0.0]).tolist()
    [0.0, 0.0]
    """
    h = np.zeros(robot.n)
    if robot.is_rigid and robot.d == 3:
        _, w = _split_twist(robot, twist)
        Iw = mass_matrix(robot, pose)[3:, 3:]
        h[3:] = np.cross(w, Iw @ w)
    return h


def gravity_wrench(robot: Robot) -> np.ndarray:
    """Wrench of gravity about the centre of mass, shape (n,) [N, N m].

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.dynamics import gravity_wrench
    >>> gravity_wrench(cdpr.load_robot(None, ["gravity=[0,-9.81]"])).tolist()
    [0.0, -0.7848]
    """
    w = np.zeros(robot.n)
    w[: robot.d] = robot.mass * robot.gravity
    return w


def drum_speeds(robot: Robot, pose, twist) -> np.ndarray:
    """Drum angular velocities ``beta = -l_dot / r`` (positive reeling in), shape (m,) [rad/s].

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.dynamics import drum_speeds
    >>> np.round(drum_speeds(cdpr.load_robot(), [2.5, 2.5], [1.0, 0.0]), 4).tolist()
    [-7.0711, 7.0711, 7.0711, -7.0711]
    """
    return -(jacobian(robot, pose) @ _full(robot, twist)) / robot.drum_radius


def drum_accelerations(robot: Robot, pose, twist, acceleration) -> np.ndarray:
    """Drum angular accelerations ``alpha = -l_ddot / r``, shape (m,) [rad/s^2].

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.dynamics import drum_accelerations
    >>> np.round(drum_accelerations(cdpr.load_robot(), [2.5, 2.5], [1.0, 0.0], [0.0, 1.0]), 4).tolist()
    [-8.4853, -8.4853, 5.6569, 5.6569]
    """
    l_ddot = jacobian(robot, pose) @ _full(robot, acceleration) + centripetal_term(robot, pose, twist)
    return -l_ddot / robot.drum_radius


def torques_from_tensions(robot: Robot, pose, twist, acceleration, tension) -> np.ndarray:
    """Motor torques from the drum equation ``c = r tau + I alpha``, shape (m,) [N m].

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.dynamics import torques_from_tensions
    >>> c = torques_from_tensions(cdpr.load_robot(), [2.5, 2.5], [0.0, 0.0], [1.0, 0.0], [0.2, 0.3, 0.3, 0.2])
    >>> np.round(c, 5).tolist()
    [0.01646, 0.03354, 0.03354, 0.01646]
    """
    alpha = drum_accelerations(robot, pose, twist, acceleration)
    return robot.drum_radius * np.asarray(tension, float) + robot.drum_inertia * alpha


def tensions_from_torques(robot: Robot, pose, twist, acceleration, torque) -> np.ndarray:
    """Cable tensions from the drum equation, ``tau = (c - I alpha) / r``, shape (m,) [N].

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.dynamics import tensions_from_torques, torques_from_tensions
    >>> robot, state = cdpr.load_robot(), ([2.5, 2.5], [0.0, 0.0], [1.0, 0.0])
    >>> c = torques_from_tensions(robot, *state, [0.2, 0.3, 0.3, 0.2])
    >>> np.round(tensions_from_torques(robot, *state, c), 9).tolist()
    [0.2, 0.3, 0.3, 0.2]
    """
    alpha = drum_accelerations(robot, pose, twist, acceleration)
    return (np.asarray(torque, float) - robot.drum_inertia * alpha) / robot.drum_radius


def required_wrench(robot: Robot, pose, twist, acceleration) -> np.ndarray:
    """Wrench the cables must apply for a motion: ``M a + h - w_g``, shape (n,) [N, N m].

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.dynamics import required_wrench
    >>> required_wrench(cdpr.load_robot(), [2.5, 2.5], [0.0, 0.0], [1.0, 0.0]).tolist()
    [0.08, 0.0]
    """
    return (
        mass_matrix(robot, pose) @ _full(robot, acceleration)
        + gyroscopic_term(robot, pose, twist)
        - gravity_wrench(robot)
    )


def platform_acceleration(robot: Robot, pose, twist, torque) -> np.ndarray:
    """Forward dynamics of platform and drums: acceleration from motor torques, shape (n,).

    Solves ``(M + J^T D J) a = -J^T diag(1/r) c - J^T D b - h + w_g`` (module docstring).

    Examples
    --------
    Tensions that produce an acceleration, their torques, and that acceleration back:

    >>> import numpy as np, cdpr
    >>> from cdpr.dynamics import platform_acceleration, required_wrench, torques_from_tensions
    >>> from cdpr.tensions import distribute_tensions
    >>> robot, pose, twist, accel = cdpr.load_robot(), [1.0, 2.0], [0.5, 0.0], [1.0, 0.0]
    >>> tau = distribute_tensions(robot, pose, required_wrench(robot, pose, twist, accel)).tension[0]
    >>> c = torques_from_tensions(robot, pose, twist, accel, tau)
    >>> np.allclose(platform_acceleration(robot, pose, twist, c), accel)
    True
    """
    J = jacobian(robot, pose)
    r, I = robot.drum_radius, robot.drum_inertia
    D = I / r**2
    b = centripetal_term(robot, pose, twist)
    A = mass_matrix(robot, pose) + J.T @ (D[:, None] * J)
    rhs = -J.T @ (np.asarray(torque, float) / r) - J.T @ (D * b) - gyroscopic_term(robot, pose, twist)
    rhs = rhs + gravity_wrench(robot)
    return np.linalg.solve(A, rhs)


def kinetic_energy(robot: Robot, pose, twist) -> float:
    """Kinetic energy of platform and drums [J].

    Examples
    --------
    Platform ``0.08 * 1^2 / 2`` plus four drums at ``sqrt(50)`` rad/s:

    >>> import cdpr
    >>> from cdpr.dynamics import kinetic_energy
    >>> round(kinetic_energy(cdpr.load_robot(), [2.5, 2.5], [1.0, 0.0]), 6)
    0.09
    """
    t = _full(robot, twist)
    beta = drum_speeds(robot, pose, twist)
    return 0.5 * float(t @ mass_matrix(robot, pose) @ t) + 0.5 * float(np.sum(robot.drum_inertia * beta**2))

