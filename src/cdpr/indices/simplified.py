r"""The simplified model of a straight-line motion (thesis sec. 3.3, 4.3), derived anew.

A platform that translates without rotating along a unit direction ``d`` has one degree of
freedom, the arc length ``x_d``. Every attachment point moves with the platform velocity
``v = v_d d``, so drum ``i`` turns at ``beta_i = -l_dot_i / r_i = (u_i . d) v_d / r_i``:

* velocity ratios ``k_i = beta_i / v_d = (u_i . d) / r_i`` [rad/m];
* their derivative along the line, from ``du_i/dx_d = -(d - (u_i . d) u_i) / l_i``:
  ``dk_i/dx_d = -(1 - (u_i . d)^2) / (r_i l_i)`` [rad/m^2];
* reduced mass ``m_rid = m + sum_i I_i k_i^2`` [kg] and
  ``dm_rid/dx_d = 2 sum_i I_i k_i dk_i/dx_d`` [kg/m];
* drum accelerations ``alpha_i = k_i a_d + (dk_i/dx_d) v_d^2``;
* the Lagrange equation with kinetic energy ``T = m_rid v_d^2 / 2`` and the generalised force of
  the motor torques ``sum k_i c_i`` and of gravity ``m g . d``::

      m_rid a_d + (1/2) (dm_rid/dx_d) v_d^2 = sum_i k_i c_i + m g . d

The thesis prints ``dm_rid/dx_d = -2 (I_r / r_r) sum sin^2(theta_i - eps) k_i^2`` (sec. 4.3), which
has ``k_i^2`` where ``k_i / l_i`` belongs; with ``k_i = -cos(theta_i - eps) / r_r`` the expression
above reads ``dm_rid/dx_d = 2 (I_r / r_r^2) sum cos(theta_i - eps) sin^2(theta_i - eps) / l_i``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics import pose_geometry
from ..robot import Robot
from .._repr import result_repr

__all__ = ["LineModel", "line_model", "lagrange_residual"]


@dataclass(frozen=True)
class LineModel:
    """The simplified model at N points of a line.

    Attributes
    ----------
    direction : ndarray, shape (d,)
        Unit direction of motion.
    velocity_ratios : ndarray, shape (N, m)
        ``k_i`` [rad/m].
    velocity_ratio_derivatives : ndarray, shape (N, m)
        ``dk_i/dx_d`` [rad/m^2].
    reduced_mass : ndarray, shape (N,)
        ``m_rid`` [kg].
    reduced_mass_derivative : ndarray, shape (N,)
        ``dm_rid/dx_d`` [kg/m].
    unit_vectors : ndarray, shape (N, m, d)
        Cable directions (attachment to anchor) at the points.
    moment_arms : ndarray, shape (N, m, d) or None
        Attachment points relative to the centre of mass, world frame (rigid bodies).
    gravity_force : float
        ``m g . d`` [N].
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    direction: np.ndarray
    velocity_ratios: np.ndarray
    velocity_ratio_derivatives: np.ndarray
    reduced_mass: np.ndarray
    reduced_mass_derivative: np.ndarray
    unit_vectors: np.ndarray
    lengths: np.ndarray
    moment_arms: np.ndarray | None
    gravity_force: float


def line_model(robot: Robot, positions, direction, orientation=None) -> LineModel:
    """Velocity ratios, reduced mass and its derivative at points of a line.

    Parameters
    ----------
    positions : array_like, shape (N, d)
        Centre-of-mass positions [m].
    direction : array_like, shape (d,)
        Direction of motion (normalised here).
    orientation : array_like, optional
        The fixed orientation of a rigid platform (angle [rad] in the plane, rotation vector in
        space); the reference orientation by default.
    """
    P = np.atleast_2d(np.asarray(positions, dtype=float))
    dvec = np.asarray(direction, dtype=float).reshape(-1)
    dvec = dvec / np.linalg.norm(dvec)
    poses = np.zeros((P.shape[0], robot.n))
    poses[:, : robot.d] = P
    if robot.is_rigid and orientation is not None:
        poses[:, robot.d :] = np.asarray(orientation, dtype=float).reshape(-1)
    geo = pose_geometry(robot, poses, check_rank=False)
    rw, lengths, U = geo.attachments, geo.lengths, geo.unit_vectors
    ud = U @ dvec
    r = robot.drum_radius
    I = robot.drum_inertia
    k = ud / r
    dk = -(1.0 - ud**2) / (r * lengths)
    m_rid = robot.mass + (I * k**2).sum(axis=1)
    dm_rid = 2.0 * (I * k * dk).sum(axis=1)
    return LineModel(
        direction=dvec,
        velocity_ratios=k,
        velocity_ratio_derivatives=dk,
        reduced_mass=m_rid,
        reduced_mass_derivative=dm_rid,
        unit_vectors=U,
        lengths=lengths,
        moment_arms=rw if robot.is_rigid else None,
        gravity_force=float(robot.mass * robot.gravity @ dvec),
    )


def lagrange_residual(model: LineModel, accel, speed, torque) -> np.ndarray:
    """``m_rid a_d + dm_rid/dx_d v_d^2 / 2 - k . c - m g . d`` per point, shape (N,) [N]."""
    accel = np.asarray(accel, float)
    speed = np.asarray(speed, float)
    return (
        model.reduced_mass * accel
        + 0.5 * model.reduced_mass_derivative * speed**2
        - np.einsum("nm,nm->n", model.velocity_ratios, np.atleast_2d(torque))
        - model.gravity_force
    )
