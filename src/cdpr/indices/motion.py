r"""The constraints of a straight motion with acceleration and speed both free.

The index of sec. 3.4 fixes one of them at a time (the acceleration at rest, then the speed range
of that acceleration); the time-optimal motion (:mod:`cdpr.time_optimal`) and the exact law check
(:func:`cdpr.law_check.check_law` with ``rule='exact'``) need the whole set of ``(a, v^2)`` the
cables and motors allow at a position. They take it from :mod:`cdpr.formulation` along any path;
this is the straight-line case as plain arrays over the physical variables, for a user's own LPs.

Drive-train friction makes that set non-linear (``f_v k sqrt(x)``; the Coulomb band at rest, the
sign of each drum speed once moving), so no one set of linear rows describes it: with friction the
caller says how the rows carry it (``friction``, a :class:`cdpr.formulation.FrictionLines`: exact at
rest or at given speeds, conservative on a range), and a robot with friction without them is
refused rather than given rows friction would make optimistic.
"""

from __future__ import annotations

import numpy as np

from ..formulation import FrictionLines, line_sample, model as _model_of
from ..robot import Robot

__all__ = ["line_motion_constraints"]


def line_motion_constraints(robot: Robot, P: np.ndarray, d, *, orientation=None, model: str = "full",
                            margin: float = 0.0, friction: FrictionLines | None = None) -> dict:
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
    friction : cdpr.formulation.FrictionLines, optional
        How drive-train friction enters the torque rows at the N points (module docstring);
        required for a robot with friction, ignored without.

    Returns
    -------
    dict
        ``A_eq`` (N, p, k), ``b_eq`` (N, p), ``A_ub`` (N, q, k), ``b_ub`` (N, q), ``lower`` and
        ``upper`` (N, k): one LP's constraints per point (any objective), ``a`` [m/s^2] and
        ``x`` [m^2/s^2] first (the arrays of :class:`cdpr.formulation.Constraints`). With
        friction the torque rows bound the motor torque, friction included (as ``friction``
        linearises it), and ``friction_torque`` (N, m, 2) gives the friction torque the rows
        count at a solution: ``[coulomb, viscous]`` with the torque ``coulomb + viscous * sqrt(x)``
        (the Coulomb term 0 where the band applies: both rows are then tightened by ``f_c``).

    Raises
    ------
    RobotError
        A robot with friction and no ``friction`` lines.
    """
    if friction is None:
        robot.require_frictionless("line_motion_constraints without friction lines (its friction argument)")
    sample = line_sample(np.atleast_2d(np.asarray(P, dtype=float)), d,
                         orientation=orientation if robot.is_rigid else None)
    cons = _model_of(robot, model).constraints(sample, margin, friction)
    out = cons.physical()
    if cons.friction is not None:
        out["friction_torque"] = np.stack(cons.friction, axis=-1)
    return out
