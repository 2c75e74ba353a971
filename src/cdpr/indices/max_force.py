r"""The earlier index (thesis sec. 3.2, Boschetti & Trevisani 2014): the maximum force along a
direction.

At a pose and a unit direction ``d``: maximise the cable force along ``d``, ``d . S_f tau``, with
zero net force across ``d`` and zero moment, tensions in their limits and, optionally, the motor
torque limits taken as ``tau <= c_max / r`` (the drum inertia is ignored: the platform is at rest
and the drums do not accelerate in this model; with drive-train friction ``tau <= (c_max - f_c) / r``,
the drums being at rest and their Coulomb torque anywhere in ``[-f_c, f_c]``: the worse side).
Divided by the mass it gives an acceleration.
With gravity the net force includes ``m g``: across ``d`` it must vanish, along ``d`` it adds to the
acceleration.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..formulation import U, X, FullModel, line_sample
from ..robot import Robot
from ..solvers import STATUS_INFEASIBLE, STATUS_OPTIMAL, solve
from .guaranteed import direction_frame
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
        ``'ok'``; ``'infeasible'`` (no tensions in their limits balance the platform across
        ``d``); ``'error'`` (the LP solver failed: a numerical breakdown, never an answer);
        ``'singular'``, ``'outside_frame'`` (the pose, :func:`cdpr.kinematics.pose_status`).
    direction : ndarray, shape (d,)
        The unit direction.
    torque_limits : bool
        Whether the tensions were capped at ``c_max / r``.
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
    d, _ = direction_frame(direction)
    sample = line_sample(P, d, orientation=orientation if robot.is_rigid else None)
    # at rest the Coulomb torque of a drum is anywhere in [-f_c, f_c]: the torque limit leaves
    # the tension (c_max - f_c) / r (the worse side; no viscous torque at rest); the rows are the
    # frictionless ones, their torque rows replaced below
    N, m = P.shape[0], robot.m
    status = np.empty(N, dtype=object)
    accel = np.full(N, np.nan)
    tension = np.full((N, m), np.nan)
    hi = robot.tension_max if not torque_limits else np.minimum(
        robot.tension_max, (robot.torque_max - robot.friction_coulomb) / robot.drum_radius)
    # bounded memory; the rows of the whole sample
    for sl, cons in FullModel(robot).chunks(sample, frictionless_rows=True):
        st = cons.status.astype(object)
        idx = np.flatnonzero(st == "ok")
        if idx.size:
            # Newton-Euler at rest with the platform accelerating along d only: the largest u; the
            # torque rows give way to tau <= c_max / r (no drum inertia in this index)
            c = cons.subset(idx)
            upper = c.upper.copy()
            upper[:, 2:] = hi / c.scale[2:]  # the arrays are over the scaled tensions
            c = replace(c, A_ub=c.A_ub[:, :0], b_ub=c.b_ub[:, :0], upper=upper)
            e_u = np.zeros(c.size)
            e_u[U] = 1.0
            sol = solve(c.lp(e_u, {X: 0.0}), solver)
            ok = sol.status == STATUS_OPTIMAL
            z = c.expand(np.where(ok[:, None], sol.x, np.nan), {X: 0.0})
            rows = sl.start + idx
            accel[rows[ok]] = z[ok, U]
            tension[rows[ok]] = c.tensions(z)[ok]
            st[idx[sol.status == STATUS_INFEASIBLE]] = "infeasible"
            st[idx[~ok & (sol.status != STATUS_INFEASIBLE)]] = "error"
            # tau_min > c_max / r leaves no tension at all
        status[sl] = st
    force = robot.mass * accel - robot.mass * (robot.gravity @ d)
    return MaxForce(force, accel, tension, status.astype(str), d, torque_limits)
