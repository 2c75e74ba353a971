r"""The fastest rest-to-rest motion along a straight path that the robot can guarantee.

Along a straight path (no rotation) the state is the arc length ``s`` with ``x = v^2`` and
``a = dv/dt``. At a position the set of ``(a, x)`` the cables and motors can produce is convex:
it is the projection of the polyhedron of the index's LPs (thesis sec. 3.4), now with both ``a``
and ``x`` free,

``model='full'`` (variables ``a, x, tau``)
    ``a = p_d . tau + g . d``, zero force across ``d`` and zero moment, tension limits, and the
    torque rows ``-c_max <= Q tau + q_g - diag(I/r) b_1 x <= c_max``;
``model='simplified'`` (variables ``a, x, tau, c``)
    the drum equations ``c - r tau = I (k a + k' x)``, the Lagrange equation
    ``m_rid a + m_rid' x / 2 = k . c + m g . d``, the same balance and limits;

and the motor speed limits bound ``x`` (:func:`cdpr.indices.guaranteed.motor_speed_cap`).

The motion is found by reachability analysis (TOPP-RA: Pham and Pham, IEEE T-RO 34(3), 2018) on a
grid ``s_0 = 0 < s_1 < ... < s_K = L``, with constant acceleration ``a_i`` on each piece, so that
``x_{i+1} = x_i + 2 (s_{i+1} - s_i) a_i``:

1. backward, the *controllable* sets ``[x_lo_i, x_hi_i]`` of the speeds from which the end can
   still be reached at rest, two LPs per grid point, from ``{0}`` at ``s_K``;
2. forward from rest, at each grid point the largest acceleration that keeps the next speed
   controllable, one LP per grid point.

The constraints hold at the grid points (collocation); between them the state moves by one piece
of constant acceleration, so the tensions there can leave their limits by an amount that shrinks
with the grid step (``cdpr.simulation.verify_law`` measures it). A path on which no motion exists
(a point where the platform cannot even be held at rest, or an end that cannot be reached at rest)
is a result with status ``'infeasible'`` and the position where that was found, not an exception.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np

from .kinematics import pose_statuses
from .indices.motion import line_motion_constraints
from .robot import Robot
from .solvers import DEFAULT_SOLVER, STATUS_OPTIMAL, STATUS_UNBOUNDED, LinearProgram, solve
from .trajectory import PiecewiseLaw, StraightPath
from ._repr import result_repr

__all__ = ["TimeOptimalMotion", "time_optimal_motion"]

MODELS = ("full", "simplified")
# Relative step by which a speed reached in the forward pass is lowered when rounding leaves its LP
# a hair infeasible (it sits on the boundary of the controllable set).
_SHRINK = 1e-9


@dataclass(frozen=True)
class TimeOptimalMotion:
    """The time-optimal rest-to-rest motion along a straight path.

    Attributes
    ----------
    status : str
        ``'ok'`` or ``'infeasible'`` (no rest-to-rest motion exists; see ``message``), or a pose
        status (``'singular'``, ``'outside_frame'``) of a grid point.
    message : str
    s : ndarray, shape (K + 1,)
        Grid of arc lengths [m].
    positions : ndarray, shape (K + 1, d)
    speed : ndarray, shape (K + 1,)
        Speed at the grid points [m/s].
    accel : ndarray, shape (K,)
        Acceleration of each piece [m/s^2].
    time : ndarray, shape (K + 1,)
        Time at the grid points [s].
    duration : float
        Travel time [s] (``inf`` when infeasible).
    speed_controllable : ndarray, shape (K + 1,)
        Upper end of the controllable set: the largest speed at ``s_i`` from which the end is still
        reached at rest [m/s].
    speed_limit : ndarray, shape (K + 1,)
        The largest speed at which the platform can be at ``s_i`` at all, with some admissible
        acceleration (the "maximum velocity curve") [m/s].
    tension, torque : ndarray, shape (K, m)
        Tensions [N] and motor torques [N m] at the start of each piece.
    model, solver : str
    compute_seconds : float
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    robot: Robot = field(repr=False)
    path: StraightPath = field(repr=False)
    status: str
    message: str
    s: np.ndarray
    positions: np.ndarray
    speed: np.ndarray
    accel: np.ndarray
    time: np.ndarray
    duration: float
    speed_controllable: np.ndarray
    speed_limit: np.ndarray
    tension: np.ndarray
    torque: np.ndarray
    model: str
    solver: str
    compute_seconds: float

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def law(self) -> PiecewiseLaw:
        """The motion as a law of constant-acceleration pieces (for ``check_law``, ``verify_law``)."""
        if not self.ok:
            raise ValueError(f"status: the motion is {self.status!r}; there is no law to give")
        return PiecewiseLaw.from_knots(self.time, self.s, self.speed, self.accel)

    def to_dict(self) -> dict:
        """The JSON view of ``cdpr optimal --json``."""
        return {
            "status": self.status,
            "message": self.message,
            "model": self.model,
            "solver": self.solver,
            "duration": self.duration,
            "s": self.s,
            "time": self.time,
            "speed": self.speed,
            "accel": self.accel,
            "speed_controllable": self.speed_controllable,
            "speed_limit": self.speed_limit,
            "tension": self.tension,
            "torque": self.torque,
            "cable_names": list(self.robot.cable_names),
            "compute_seconds": self.compute_seconds,
        }

    def plot(self, ax=None, which: str = "phase"):
        """``which='phase'``: speed against arc length with its limits; ``'time'``: speed and
        acceleration against time."""
        from .plotting import plot_time_optimal

        return plot_time_optimal(self, ax=ax, which=which)


# ------------------------------------------------------------------------------ LPs
def _point_lp(cons: dict, idx, c) -> LinearProgram:
    """The LPs of the points ``idx`` alone, objective ``c`` (maximised)."""
    idx = np.atleast_1d(idx)
    lower, upper = cons["lower"][idx], cons["upper"][idx]
    return LinearProgram(np.broadcast_to(c, lower.shape).copy(), cons["A_eq"][idx], cons["b_eq"][idx],
                         cons["A_ub"][idx], cons["b_ub"][idx], lower.copy(), upper.copy())


def _piece_lp(cons: dict, i: int, delta: float, objectives, next_lo: float, next_hi: float, x_fixed=None):
    """The LPs of piece ``i`` (from point ``i`` to ``i + 1``), one per row of ``objectives``.

    Variables ``[a, x, w_i, w_i+1]``: the acceleration of the piece, ``x`` at its start and the
    other variables (tensions, torques) at both ends; the end's speed is ``x + 2 delta a``, which
    must also lie in ``[next_lo, next_hi]``. Objectives are over ``(a, x)``.
    """
    A0, A1 = cons["A_eq"][i], cons["A_eq"][i + 1]
    U0, U1 = cons["A_ub"][i], cons["A_ub"][i + 1]
    w = A0.shape[1] - 2  # tensions (and torques) per point
    k = 2 + 2 * w

    def at_end(A):
        """Rows of point i+1 in the piece's variables: x_end = x + 2 delta a."""
        out = np.zeros((A.shape[0], k))
        out[:, 0] = A[:, 0] + 2.0 * delta * A[:, 1]
        out[:, 1] = A[:, 1]
        out[:, 2 + w :] = A[:, 2:]
        return out

    def at_start(A):
        out = np.zeros((A.shape[0], k))
        out[:, : 2 + w] = A
        return out

    A_eq = np.concatenate([at_start(A0), at_end(A1)])
    b_eq = np.concatenate([cons["b_eq"][i], cons["b_eq"][i + 1]])
    # x_end within [0, cap^2 of the end] and within the end's controllable set
    x_end = np.zeros(k)
    x_end[0], x_end[1] = 2.0 * delta, 1.0
    hi_end = min(next_hi, cons["upper"][i + 1, 1])
    A_ub = np.concatenate([at_start(U0), at_end(U1), [x_end, -x_end]])
    b_ub = np.concatenate([cons["b_ub"][i], cons["b_ub"][i + 1], [hi_end, -max(next_lo, 0.0)]])
    lower = np.concatenate([cons["lower"][i], cons["lower"][i + 1, 2:]])
    upper = np.concatenate([cons["upper"][i], cons["upper"][i + 1, 2:]])
    if x_fixed is not None:
        lower[1] = upper[1] = x_fixed
    objectives = np.atleast_2d(objectives)
    B = objectives.shape[0]
    c = np.zeros((B, k))
    c[:, :2] = objectives
    rep = lambda a: np.broadcast_to(a, (B,) + a.shape).copy()  # noqa: E731
    return LinearProgram(c, rep(A_eq), rep(b_eq), rep(A_ub), rep(b_ub), rep(lower), rep(upper))


def _torques(robot, cons, i, z, model):
    """Tensions and torques of the LP solution ``z`` at point ``i``."""
    m = robot.m
    tension = z[2 : 2 + m]
    if model == "simplified":
        return tension, z[2 + m :]
    # c = Q tau + q_g - diag(I/r) b_1 x: the first m inequality rows are c - c_max <= 0
    A = cons["A_ub"][i, :m]
    torque = A @ z + cons["torque_offset"][i]
    return tension, (np.full(m, np.nan) if not robot.has_drums else torque)


# ------------------------------------------------------------------------------ the algorithm
def time_optimal_motion(
    robot: Robot,
    path,
    *,
    points: int = 201,
    orientation=None,
    model: str = "full",
    solver: str | None = None,
    margin: float = 1e-3,
) -> TimeOptimalMotion:
    """The fastest rest-to-rest motion along a straight path within every limit (TOPP-RA).

    Parameters
    ----------
    robot : Robot
    path : cdpr.trajectory.StraightPath or (start, end)
        The straight path [m]; the platform translates along it without rotating.
    points : int
        Grid points along the path, ``K + 1`` (at least 3); the error in the duration shrinks
        about in proportion to the grid step.
    orientation : array_like, optional
        Fixed orientation of a rigid platform [rad].
    model : {'full', 'simplified'}
        Which formulation gives the constraints (module docstring); both describe the same set.
    solver : {'reference', 'fast'}, optional
        LP backend.
    margin : float
        Fraction by which the tension range, the torque limits and the motor speed limits are
        tightened (default 1e-3): the constraints hold at both ends of every piece, and the margin
        absorbs what the motion can lose between them. ``0`` gives the plain optimum on the grid.

    Returns
    -------
    TimeOptimalMotion
        ``status`` ``'ok'`` with the motion, or why there is none.

    Raises
    ------
    ValueError
        For bad arguments (a path of the wrong dimension, fewer than 3 points, unknown model).
    """
    t0 = _time.perf_counter()
    if model not in MODELS:
        raise ValueError(f"model: expected one of {', '.join(MODELS)}, got {model!r}")
    if not isinstance(path, StraightPath):
        path = StraightPath(*path)
    if path.d != robot.d:
        raise ValueError(f"path: a {path.d}-D path for a {robot.d}-D robot")
    if int(points) != points or points < 3:
        raise ValueError(f"points: expected a whole number >= 3, got {points!r}")
    margin = float(margin)
    if not (0.0 <= margin < 0.5):
        raise ValueError(f"margin: expected a fraction in [0, 0.5), got {margin!r}")
    K = int(points) - 1
    s, P = path.points(K + 1)
    m = robot.m
    nan_k, nan_k1 = np.full(K, np.nan), np.full(K + 1, np.nan)

    def result(status, message, speed=nan_k1, accel=nan_k, times=nan_k1, duration=np.inf, ctrl=nan_k1,
               limit=nan_k1, tension=None, torque=None):
        return TimeOptimalMotion(
            robot=robot, path=path, status=status, message=message, s=s, positions=P, speed=speed, accel=accel,
            time=times, duration=float(duration), speed_controllable=ctrl, speed_limit=limit,
            tension=np.full((K, m), np.nan) if tension is None else tension,
            torque=np.full((K, m), np.nan) if torque is None else torque,
            model=model, solver=solver or DEFAULT_SOLVER, compute_seconds=_time.perf_counter() - t0,
        )

    poses = np.zeros((P.shape[0], robot.n))
    poses[:, : robot.d] = P
    if robot.is_rigid and orientation is not None:
        poses[:, robot.d :] = np.asarray(orientation, dtype=float).reshape(-1)
    pose_status = pose_statuses(robot, poses)
    bad = np.flatnonzero(pose_status != "ok")
    if bad.size:
        i = int(bad[0])
        return result(str(pose_status[i]), f"the path's point at s = {s[i]:.6g} m is {pose_status[i]}")
    cons = line_motion_constraints(robot, P, path.direction, orientation=orientation, model=model, margin=margin)
    k = cons["A_eq"].shape[2]
    e_x = np.eye(k)[1]

    # the maximum velocity curve: the largest x with some admissible acceleration, every point at once
    mvc = solve(_point_lp(cons, np.arange(K + 1), e_x), solver)
    # unbounded: nothing in the limits depends on the speed there (no drum inertia, no speed limit)
    unbounded = mvc.status == STATUS_UNBOUNDED
    held = (mvc.status == STATUS_OPTIMAL) | unbounded
    if not held.all():
        i = int(np.flatnonzero(~held)[0])
        return result("infeasible", f"the platform cannot be held at s = {s[i]:.6g} m, even at rest")
    limit = np.where(unbounded, np.inf, np.sqrt(np.maximum(np.where(unbounded, 0.0, mvc.x[:, 1]), 0.0)))

    # 1. backward: controllable sets, from {0} at the end
    lo, hi = np.zeros(K + 1), np.zeros(K + 1)
    for i in range(K - 1, -1, -1):
        sol = solve(_piece_lp(cons, i, s[i + 1] - s[i], [[0.0, 1.0], [0.0, -1.0]], lo[i + 1], hi[i + 1]), solver)
        if not np.all(sol.status == STATUS_OPTIMAL):
            return result("infeasible", f"no admissible motion reaches the end at rest from s = {s[i]:.6g} m",
                          ctrl=np.sqrt(np.maximum(hi, 0.0)), limit=limit)
        hi[i], lo[i] = max(sol.x[0, 1], 0.0), max(sol.x[1, 1], 0.0)
    ctrl = np.sqrt(hi)
    if lo[0] > 1e-9 * max(hi[0], 1e-12):
        return result("infeasible", f"the motion cannot start at rest: the slowest controllable speed at s = 0 is "
                      f"{np.sqrt(lo[0]):.6g} m/s", ctrl=ctrl, limit=limit)

    # 2. forward from rest: on each piece the largest acceleration that keeps the end controllable
    x = np.zeros(K + 1)
    accel = np.zeros(K)
    tension, torque = np.full((K, m), np.nan), np.full((K, m), np.nan)
    for i in range(K):
        delta = s[i + 1] - s[i]
        xi = min(x[i], hi[i])
        for _ in range(4):
            sol = solve(_piece_lp(cons, i, delta, [[1.0, 0.0]], lo[i + 1], hi[i + 1], x_fixed=xi), solver)
            if sol.status[0] == STATUS_OPTIMAL:
                break
            # x_i sits on the boundary of the controllable set; rounding can leave it a hair outside
            xi = max(xi * (1.0 - _SHRINK) - _SHRINK * hi[i], 0.0)
        else:
            return result("infeasible", f"the forward pass found no admissible acceleration at s = {s[i]:.6g} m "
                          f"(speed {np.sqrt(xi):.6g} m/s)", ctrl=ctrl, limit=limit)
        x[i] = xi
        z = sol.x[0]
        accel[i] = z[0]
        tension[i], torque[i] = _torques(robot, cons, i, z[:k], model)
        x[i + 1] = min(max(xi + 2.0 * delta * z[0], lo[i + 1]), hi[i + 1])
    # the last piece ends at rest exactly (its LP had x_K in [0, 0] within tolerance)
    x[K] = 0.0
    accel[K - 1] = (x[K] - x[K - 1]) / (2.0 * (s[K] - s[K - 1]))
    speed = np.sqrt(x)
    dt = 2.0 * np.diff(s) / (speed[:-1] + speed[1:])
    times = np.concatenate([[0.0], np.cumsum(dt)])
    return result("ok", f"time-optimal motion in {times[-1]:.6g} s over {path.length:.6g} m", speed=speed,
                  accel=accel, times=times, duration=times[-1], ctrl=ctrl, limit=limit, tension=tension,
                  torque=torque)
