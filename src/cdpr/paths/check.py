"""A path against a robot: the dimension, a rotation the platform cannot make, the frame."""

from __future__ import annotations

import numpy as np

from ._base import Path, PathError
from ._checks import fmt

__all__ = ["check_path"]


def check_path(robot, path: Path, points: int = 2001) -> None:
    """Refuse a path the robot cannot follow geometrically.

    Checks that the path has the robot's dimension, that it does not turn a point platform, and
    that it stays inside the robot's frame (the box ``robot.frame_min .. robot.frame_max``),
    sampled at ``points`` evenly spaced values of ``s`` plus the path's stops and joins.

    Parameters
    ----------
    robot : cdpr.robot.Robot
        The robot.
    path : Path
        Any path kind.
    points : int
        Number of evenly spaced samples for the frame check (>= 2).

    Raises
    ------
    PathError
        One line naming the problem, with the ``s`` and the point that leaves the frame.
    """
    if path.d != robot.d:
        raise PathError(f"path: has {path.d} coordinates per point, the robot ({robot.motion}) {robot.d} [m]")
    if not robot.is_rigid and path.rotates:
        raise PathError(f"path: turns the platform, but the robot's platform is a point (motion {robot.motion}); "
                        "give a constant orientation")
    s = np.unique(np.concatenate([path.grid(points), path.stops,
                                  np.asarray(getattr(path, "breaks", [0.0, path.length]), dtype=float)]))
    p = path.position(s)
    lo, hi = np.asarray(robot.frame_min, dtype=float), np.asarray(robot.frame_max, dtype=float)
    tol = 1e-12 * max(1.0, float(np.abs(np.concatenate([lo, hi])).max()))
    out = np.any((p < lo - tol) | (p > hi + tol), axis=1)
    if np.any(out):
        i = int(np.argmax(out))
        axis = int(np.argmax(np.maximum(lo - p[i], p[i] - hi)))
        name = "xyz"[axis]
        bound = f"< {lo[axis]:.6g}" if p[i, axis] < lo[axis] else f"> {hi[axis]:.6g}"
        raise PathError(f"path: leaves the robot's frame {fmt(lo)} .. {fmt(hi)} m at s = {s[i]:.6g} {path.unit}, "
                        f"point {fmt(p[i])} m ({name} = {p[i, axis]:.6g} {bound} m)")
