r"""Heavy cables in the rigid-body analyses, to first order: an equivalent robot.

Every analysis of cdpr (the index, the law check, the time-optimal motion, inverse and forward
dynamics) takes a rigid, massless-cable :class:`~cdpr.robot.Robot`. A cable of density ``rho``
[kg/m] and free length ``l`` adds, to first order in its mass,

* at the platform: half its weight (a light cable carries its weight equally at its two ends —
  the catenary's vertical end forces differ by ``rho g l``, split evenly when the sag is small)
  and an inertia no larger than half its mass (a cable swinging with the platform has the
  kinetic energy of ``rho l / 3`` at the attachment point; the axial paying out is a drum term);
* at the drum: the inertia ``rho r^2 l`` of the free cable moving along its own axis with the
  drum (the wound part is the drum's own, to be included in ``drum_inertia``).

:func:`with_cable_mass` returns the robot with these added — ``rho l / 2`` per cable as a point
mass at its attachment point (mass, centre-of-mass offset neglected, and the inertia tensor of the
point masses about the centre of mass), ``rho r^2 l`` on each drum — using the longest free length
over the positions it is given, so the equivalent robot is never lighter than the real one
anywhere in that region: its guaranteed accelerations are conservative. The model neglects the
cables' own dynamics (waves) and their sag's effect on the cable directions (:mod:`cdpr.elastic.sag`
tells where that exceeds a tolerance).
"""

from __future__ import annotations

import numpy as np

from .robot import Robot

__all__ = ["with_cable_mass", "free_lengths"]


def free_lengths(robot: Robot, poses) -> np.ndarray:
    """Free cable lengths (attachment point to anchor) at N poses, shape (N, m) [m]."""
    from .kinematics import cable_lengths

    Q = np.atleast_2d(np.asarray(poses, dtype=float))
    return np.array([cable_lengths(robot, q) for q in Q])


def with_cable_mass(robot: Robot, poses) -> Robot:
    """The equivalent rigid robot of heavy cables over the region of ``poses`` (module docstring).

    Parameters
    ----------
    robot : Robot
        ``cable_density`` [kg/m] gives the cable masses (all zero: the robot itself is returned).
    poses : array_like, shape (N, n) or (N, d)
        Poses (or positions) of the region the analysis covers; the longest free length of each
        cable over them is used.

    Returns
    -------
    Robot
        With ``mass`` increased by ``sum rho_i l_i / 2``, the drums' inertia by
        ``rho_i r_i^2 l_i`` and, for a rigid body, the inertia about the centre of mass by that of
        the point masses ``rho_i l_i / 2`` at the attachment points; ``cable_density`` zero (the
        mass is now in the rigid model).
    """
    rho = robot.cable_density
    if not np.any(rho > 0):
        return robot
    from .kinematics import default_pose

    Q = np.atleast_2d(np.asarray(poses, dtype=float))
    if Q.shape[1] == robot.d and robot.n != robot.d:
        Q = np.array([default_pose(robot, p) for p in Q])
    lmax = free_lengths(robot, Q).max(axis=0)
    share = 0.5 * rho * lmax  # kg at each attachment point
    changes = dict(
        mass=robot.mass + float(share.sum()),
        drum_inertia=robot.drum_inertia + rho * robot.drum_radius**2 * lmax,
        cable_density=np.zeros(robot.m),
    )
    if robot.is_rigid:
        a = robot.attachments
        if robot.d == 2:
            changes["inertia"] = robot.inertia + float(np.sum(share * np.sum(a * a, axis=1)))
        else:
            extra = sum(s * (float(r @ r) * np.eye(3) - np.outer(r, r)) for s, r in zip(share, a))
            changes["inertia"] = robot.inertia + extra
    return robot.replace(**changes)
