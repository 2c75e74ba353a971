r"""The earlier index (thesis sec. 3.2, Boschetti & Trevisani 2014): the maximum force along a
direction.

At a pose and a unit direction ``d``: maximise the cable force along ``d``, ``d . S_f tau``, with
zero net force across ``d`` and zero moment, tensions in their limits and, optionally, the motor
torque limits taken as ``tau <= c_max / r`` (the drum inertia is ignored: the platform is at rest
and the drums do not accelerate in this model). Divided by the mass it gives an acceleration.
With gravity the net force includes ``m g``: across ``d`` it must vanish, along ``d`` it adds to the
acceleration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..robot import Robot
from ..solvers import STATUS_INFEASIBLE, STATUS_OPTIMAL, LinearProgram, solve
from .guaranteed import _balance_rows, _geometry, _point_status, _subset_geo, direction_frame
from .simplified import _rotation
from .._repr import result_repr

__all__ = ["MaxForce", "max_force"]


@dataclass(frozen=True)
class MaxForce:
    """Result of :func:`max_force` at N points.

    Attributes
    ----------
    force : ndarray, shape (N,)
        Largest cable force along ``d`` [N].
    acceleration : ndarray, shape (N,)
        ``(force + m g . d) / m`` [m/s^2].
    tension : ndarray, shape (N, m)
        Tensions at the optimum [N].
    status : ndarray of str, shape (N,)
        ``'ok'``, ``'infeasible'``, ``'singular'``, ``'outside_frame'``.
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    force: np.ndarray
    acceleration: np.ndarray
    tension: np.ndarray
    status: np.ndarray
    direction: np.ndarray
    torque_limits: bool


def max_force(robot: Robot, positions, direction, *, orientation=None, torque_limits: bool = True,
              solver: str | None = None) -> MaxForce:
    """Maximum force (and acceleration) along ``direction`` at each position (sec. 3.2).

    Parameters
    ----------
    positions : array_like, shape (N, d) or (d,)
        Centre-of-mass positions [m].
    direction : array_like, shape (d,)
    orientation : array_like, optional
        Fixed orientation of a rigid platform.
    torque_limits : bool
        Cap the tensions at ``c_max / r`` (the second LP of sec. 3.2).
    solver : {'reference', 'fast'}, optional
    """
    P = np.atleast_2d(np.asarray(positions, dtype=float))
    d, O = direction_frame(direction)
    geo = _geometry(robot, P, _rotation(robot, orientation))
    status = _point_status(robot, P, orientation)
    N, m = P.shape[0], robot.m
    force = np.full(N, np.nan)
    tension = np.full((N, m), np.nan)
    idx = np.flatnonzero(status == "ok")
    if idx.size:
        U = geo.U[idx]
        A_eq, b_eq = _balance_rows(robot, _subset_geo(geo, idx), O)
        hi = robot.tension_max if not torque_limits else np.minimum(robot.tension_max, robot.torque_max / robot.drum_radius)
        n_ = idx.size
        lo = np.broadcast_to(robot.tension_min, (n_, m)).copy()
        up = np.broadcast_to(hi, (n_, m)).copy()
        lp = LinearProgram(U @ d, A_eq, b_eq, np.zeros((n_, 0, m)), np.zeros((n_, 0)), lo, up)
        sol = solve(lp, solver)
        ok = sol.status == STATUS_OPTIMAL
        force[idx[ok]] = sol.objective[ok]
        tension[idx[ok]] = sol.x[ok]
        status[idx[sol.status == STATUS_INFEASIBLE]] = "infeasible"
        status[idx[~ok & (sol.status != STATUS_INFEASIBLE)]] = "error"
        # tau_min > c_max / r leaves no tension at all
    accel = (force + robot.mass * (robot.gravity @ d)) / robot.mass
    return MaxForce(force, accel, tension, status.astype(str), d, torque_limits)

