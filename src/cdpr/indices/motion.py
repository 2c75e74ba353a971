r"""The constraints of a straight motion with acceleration and speed both free.

The index of sec. 3.4 fixes one of them at a time (the acceleration at rest, then the speed range
of that acceleration); the time-optimal motion (:mod:`cdpr.time_optimal`) and the exact law check
(:func:`cdpr.law_check.check_law` with ``rule='exact'``) need the whole convex set of ``(a, v^2)``
the cables and motors allow at a position, as the linear constraints of one LP per point.
"""

from __future__ import annotations

import numpy as np

from ..robot import Robot
from .guaranteed import _balance_rows, _full_model_terms, _geometry, direction_frame, motor_speed_cap
from .simplified import _rotation, line_model

__all__ = ["line_motion_constraints"]


def line_motion_constraints(robot: Robot, P: np.ndarray, d, *, orientation=None, model: str = "full",
                            margin: float = 0.0) -> dict:
    r"""What the cables and motors allow at N points of a straight motion, ``a`` and ``x = v^2`` free.

    Parameters
    ----------
    robot : Robot
    P : ndarray, shape (N, d)
        Centre-of-mass positions [m].
    d : array_like, shape (d,)
        Direction of motion (normalised here); the platform translates along it, no rotation.
    orientation : array_like, optional
        Fixed orientation of a rigid platform [rad].
    model : {'full', 'simplified'}
        Variables ``[a, x, tau]`` (full: torques ``Q tau + q_g - diag(I/r) b_1 x`` within
        ``+-c_max``, ``a = p_d . tau + g . d``) or ``[a, x, tau, c]`` (simplified: drum and
        Lagrange equations); both with the balance across ``d``, tension limits and
        ``0 <= x <= cap^2`` (motor speed limits).
    margin : float
        Fraction by which the tension range, the torque limits and the speed caps are tightened.

    Returns
    -------
    dict
        ``A_eq`` (N, p, k), ``b_eq`` (N, p), ``A_ub`` (N, q, k), ``b_ub`` (N, q), ``lower`` and
        ``upper`` (N, k): one LP's constraints per point (any objective), ``a`` [m/s^2] and
        ``x`` [m^2/s^2] first.
    """
    robot.require_frictionless("the line-motion constraints of the law check and the time-optimal motion")
    if margin:
        span = robot.tension_max - robot.tension_min
        robot = robot.replace(tension_min=robot.tension_min + margin * span, tension_max=robot.tension_max - margin * span,
                              torque_max=(1.0 - margin) * robot.torque_max, speed_max=(1.0 - margin) * robot.speed_max)
    N, m = P.shape[0], robot.m
    d_unit, O = direction_frame(d)
    R = _rotation(robot, orientation)
    geo = _geometry(robot, P, R)
    rows, rhs = _balance_rows(robot, geo, O)
    e = rows.shape[1]
    lo_t = np.broadcast_to(robot.tension_min, (N, m))
    hi_t = np.broadcast_to(robot.tension_max, (N, m))
    cap2 = motor_speed_cap(robot, geo.U, d_unit) ** 2
    g_d = float(robot.gravity @ d_unit)
    if model == "full":
        Q, q_g, b1 = _full_model_terms(robot, geo, d_unit)
        p_d = (geo.U @ d_unit) / robot.mass
        k = 2 + m
        A_eq = np.zeros((N, 1 + e, k))
        A_eq[:, 0, 0] = -1.0
        A_eq[:, 0, 2:] = p_d  # p_d . tau - a = -g . d
        A_eq[:, 1:, 2:] = rows
        b_eq = np.concatenate([np.full((N, 1), -g_d), rhs], axis=1)
        gx = (robot.drum_inertia / robot.drum_radius)[None, :] * b1  # torque per unit x
        A_ub = np.zeros((N, 2 * m, k))
        A_ub[:, :m, 1], A_ub[:, :m, 2:] = -gx, Q
        A_ub[:, m:, 1], A_ub[:, m:, 2:] = gx, -Q
        cmax = robot.torque_max
        b_ub = np.concatenate([cmax - q_g, cmax + q_g], axis=1)
        lower = np.concatenate([np.full((N, 1), -np.inf), np.zeros((N, 1)), lo_t], axis=1)
        upper = np.concatenate([np.full((N, 1), np.inf), cap2[:, None], hi_t], axis=1)
        torque_offset = q_g  # c = A_ub[:m] z + q_g: without a torque limit b_ub no longer holds q_g
    else:
        line = line_model(robot, P, d_unit, orientation)
        kk, dk = line.velocity_ratios, line.velocity_ratio_derivatives
        I, r = robot.drum_inertia, robot.drum_radius
        k = 2 + 2 * m
        A_eq = np.zeros((N, m + 1 + e, k))
        eye = np.eye(m)
        A_eq[:, :m, 0] = -I * kk  # c - r tau - I k a - I k' x = 0
        A_eq[:, :m, 1] = -I * dk
        A_eq[:, :m, 2 : 2 + m] = -eye * r
        A_eq[:, :m, 2 + m :] = eye
        A_eq[:, m, 0] = line.reduced_mass  # m_rid a + m_rid' x / 2 - k . c = m g . d
        A_eq[:, m, 1] = 0.5 * line.reduced_mass_derivative
        A_eq[:, m, 2 + m :] = -kk
        A_eq[:, m + 1 :, 2 : 2 + m] = rows
        b_eq = np.concatenate([np.zeros((N, m)), np.full((N, 1), line.gravity_force), rhs], axis=1)
        A_ub = np.zeros((N, 0, k))
        b_ub = np.zeros((N, 0))
        cmax = np.broadcast_to(robot.torque_max, (N, m))
        lower = np.concatenate([np.full((N, 1), -np.inf), np.zeros((N, 1)), lo_t, -cmax], axis=1)
        upper = np.concatenate([np.full((N, 1), np.inf), cap2[:, None], hi_t, cmax], axis=1)
    cons = {"A_eq": A_eq, "b_eq": b_eq, "A_ub": A_ub, "b_ub": b_ub, "lower": lower, "upper": upper}
    if model == "full":
        cons["torque_offset"] = torque_offset
    return cons
