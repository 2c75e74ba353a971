r"""The whole trade-off between guaranteed path acceleration and speed range, at points of a path.

The index (:mod:`cdpr.indices.guaranteed`) reports the extreme path acceleration at rest and the
speed range over which exactly that acceleration holds. On a curve the pair often degenerates:
the acceleration best at rest may hold at no positive speed at all, while a slightly smaller one
holds up to a useful speed. For a speed range ``[0, V]`` the largest path acceleration guaranteed
over all of it is one LP per point with two copies of the tensions (and torques): the same ``u``
admissible at ``x = 0`` and at ``x = V^2``. The admissible set of ``(u, x)`` is convex, so ``u`` is
then admissible at every speed in between; the smallest ``u`` (the deceleration) likewise.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import formulation
from ..formulation import MODELS, U, X
from ..paths import PathSample
from ..robot import Robot
from ..solvers import DEFAULT_SOLVER, STATUS_OPTIMAL, solve

__all__ = ["AccelerationTradeoff", "acceleration_tradeoff"]


@dataclass(frozen=True)
class AccelerationTradeoff:
    """Guaranteed path acceleration against the speed range, at N points and J speeds.

    Attributes
    ----------
    s : ndarray, shape (N,)
        Path parameter [m, or rad for a rotation-only path].
    positions : ndarray, shape (N, d)
    speeds : ndarray, shape (J,)
        Upper ends ``V`` of the speed ranges [m/s or rad/s].
    accel_max : ndarray, shape (N, J)
        Largest path acceleration admissible at every speed in ``[0, V]`` [m/s^2 or rad/s^2];
        NaN where there is none (``V`` beyond the motor speed limit, or no tensions at all).
    accel_min : ndarray, shape (N, J)
        Smallest (most negative) such path acceleration.
    status : ndarray of str, shape (N,)
        Pose status of each point (``'ok'``, ``'singular'``, ``'outside_frame'``).
    model, solver, unit : str
    """

    robot: Robot = field(repr=False)
    s: np.ndarray
    positions: np.ndarray
    speeds: np.ndarray
    accel_max: np.ndarray
    accel_min: np.ndarray
    status: np.ndarray
    model: str
    solver: str
    unit: str = "m"

    def at(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """``(accel_max, accel_min)`` against ``speeds`` at point ``i``, each shape (J,)."""
        return self.accel_max[i], self.accel_min[i]

    def plot(self, ax=None, point: int | None = None):
        """Guaranteed path acceleration against the speed range ``V``: at ``point``, or at every
        point (one line each) when omitted. Returns the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        pts = range(len(self.s)) if point is None else [int(point)]
        for i in pts:
            label = f"s = {self.s[i]:.3g} {self.unit}"
            line, = ax.plot(self.speeds, self.accel_max[i], label=None if point is None else "largest " + label)
            ax.plot(self.speeds, self.accel_min[i], color=line.get_color(), linestyle="--",
                    label=None if point is None else "smallest " + label)
        ax.axhline(0.0, color="0.6", linewidth=0.8)
        ax.set_xlabel(f"speed range upper end V [{self.unit}/s]")
        ax.set_ylabel(f"guaranteed path acceleration [{self.unit}/s^2]")
        if point is not None:
            ax.legend()
        return ax


def acceleration_tradeoff(robot: Robot, path, speeds, *, points: int | None = None, model: str = "full",
                          solver: str | None = None) -> AccelerationTradeoff:
    """Largest and smallest path acceleration guaranteed over each speed range ``[0, V]``.

    Parameters
    ----------
    robot : Robot
    path : cdpr.paths.Path, cdpr.trajectory.StraightPath or cdpr.paths.PathSample
        The path; a path object is sampled at ``points`` evenly spaced values of ``s``.
    speeds : array_like, shape (J,)
        Upper ends ``V >= 0`` of the speed ranges [m/s, or rad/s for a rotation-only path].
    points : int, optional
        Points along a path object (at least 2).
    model : {'full', 'simplified'}
    solver : {'reference', 'fast'}, optional

    Returns
    -------
    AccelerationTradeoff
    """
    robot.require_frictionless("the acceleration trade-off over speed ranges")
    if model not in MODELS:
        raise ValueError(f"model: expected one of {', '.join(MODELS)}, got {model!r}")
    V = np.atleast_1d(np.asarray(speeds, dtype=float))
    if V.ndim != 1 or not np.all(np.isfinite(V)) or np.any(V < 0):
        raise ValueError(f"speeds: expected finite values >= 0 [m/s], got {V.tolist()}")
    if isinstance(path, PathSample):
        sample = path
    else:
        if points is None or int(points) < 2:
            raise ValueError(f"points: need at least 2, got {points}")
        grid = path.grid(int(points)) if hasattr(path, "grid") else np.linspace(0.0, path.length, int(points))
        sample = formulation.path_sample(path, grid)
    N, J = sample.N, V.size
    hi, lo = np.full((N, J), np.nan), np.full((N, J), np.nan)
    status = np.empty(N, dtype=object)
    for sl, cons in formulation.model(robot, model).chunks(sample):  # bounded memory, the whole sample's rows
        status[sl] = cons.status
        ok = np.flatnonzero(cons.status == "ok")
        if ok.size:
            c = cons.subset(ok)
            rows = sl.start + ok
            for j, v in enumerate(V):
                within = v**2 <= c.upper[:, X] * c.scale[X]
                for sign, out in ((1.0, hi), (-1.0, lo)):
                    sol = solve(c.over_speeds([0.0, v**2], sign), solver)
                    good = (sol.status == STATUS_OPTIMAL) & within
                    out[rows[good], j] = sol.x[good, 0] * c.scale[U]
    unit = "rad" if not np.any(sample.tangent) else "m"
    return AccelerationTradeoff(robot, np.array(sample.s), np.array(sample.position), V, hi, lo,
                                status.astype(str), model, solver or DEFAULT_SOLVER, unit)
