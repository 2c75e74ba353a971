r"""The constraints of a straight motion with acceleration and speed both free.

The index of sec. 3.4 fixes one of them at a time (the acceleration at rest, then the speed range
of that acceleration); the time-optimal motion (:mod:`cdpr.time_optimal`) and the exact law check
(:func:`cdpr.law_check.check_law` with ``rule='exact'``) need the whole convex set of ``(a, v^2)``
the cables and motors allow at a position, as the linear constraints of one LP per point. Along
any path these are :class:`cdpr.formulation.Constraints`; this is the straight-line case.
"""

from __future__ import annotations

import numpy as np

from ..formulation import line_sample, model as _model_of
from ..robot import Robot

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
        Variables ``[a, x, tau]`` (full) or ``[a, x, tau, c]`` (simplified); see
        :mod:`cdpr.formulation`.
    margin : float
        Fraction by which the tension range, the torque limits and the speed caps are tightened.

    Returns
    -------
    dict
        ``A_eq`` (N, p, k), ``b_eq`` (N, p), ``A_ub`` (N, q, k), ``b_ub`` (N, q), ``lower`` and
        ``upper`` (N, k): one LP's constraints per point (any objective), ``a`` [m/s^2] and
        ``x`` [m^2/s^2] first (the arrays of :class:`cdpr.formulation.Constraints`).
    """
    robot.require_frictionless("the line-motion constraints of the law check and the time-optimal motion")
    sample = line_sample(np.atleast_2d(np.asarray(P, dtype=float)), d,
                         orientation=orientation if robot.is_rigid else None)
    return _model_of(robot, model).constraints(sample, margin).physical()
