r"""The verification of a motion law along any path (thesis sec. 4.5, figs 34-42).

:func:`verify_law` is the experiment of sec. 4.5 as a function: inverse dynamics along a law
``s(t)`` on a path (:func:`cdpr.trajectory.law_states`, :func:`cdpr.tensions.inverse_dynamics`),
the resulting torques applied open loop to the forward model (:func:`cdpr.simulation.simulate`)
from the law's initial state, and the simulated pose against the path's pose at ``s(t)``
(position and orientation), path speed, path acceleration, tensions and torques against their
limits.

With friction in the drive trains, inverse dynamics leaves the Coulomb torque of a drum at rest
undecided (anywhere in ``[-f_c, f_c]``, its limits checked for all of it); the torques applied add
``f_c`` in the direction the drum is about to turn (the law a moment later; at the end of the
motion, the direction it came from), so a start from rest breaks the drums away
(:func:`rest_coulomb`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..robot import Robot
from ..trajectory import law_states, path_sample
from .forward import TORQUE_INPUTS, SimulationResult, simulate
from .._repr import result_repr

__all__ = ["verify_law", "LawVerification", "FeedForwardTorque", "SplineTorque", "rest_coulomb", "coulomb_switch_times"]

#: How long after a drum's reversal the open-loop input switches its Coulomb torque, as a fraction
#: of the law's duration.
SWITCH_DELAY = 1e-8


def rest_coulomb(robot: Robot, path, law, time, drum_speed, orientation=None, drum_acceleration=None) -> np.ndarray:
    r"""Correction of the Coulomb torques of inverse dynamics for an open-loop input.

    Inverse dynamics leaves the Coulomb torque of a drum at rest undecided and switches it at the
    instant a drum reverses. Applied open loop, a switch a moment before the simulated drum stops
    would pull against its motion (the tension drops by ``2 f_c / r`` at once); a moment after, the
    drum is held by static friction and breaks away when the switch comes. So the input adds
    ``f_c`` in the direction a drum at rest is about to turn, and switches the Coulomb torque of a
    reversing drum ``dt`` after the reversal (the direction at ``t - dt`` is kept).

    Parameters
    ----------
    robot : Robot
    path, law, orientation
        As :func:`verify_law`.
    time : array_like, shape (N,)
        Times [s].
    drum_speed : array_like, shape (N, m)
        Drum speeds at those times [rad/s] (:attr:`InverseDynamicsResult.drum_speed`).
    drum_acceleration : array_like, shape (N, m), optional
        Drum accelerations [rad/s^2]; when given, only drums slower than ``2 |alpha| dt`` are
        looked at ``dt`` earlier (the others cannot have reversed).

    Returns
    -------
    ndarray, shape (N, m)
        Torque to add to inverse dynamics' [N m]: ``f_c sign(omega(t + dt))`` for the drums at rest
        (``|omega| <= REST_SPEED``; ``t - dt`` when the drum does not move after ``t``),
        ``f_c (sign(omega(t - dt)) - sign(omega(t)))`` for the drums that reversed within ``dt``,
        0 otherwise; ``dt = SWITCH_DELAY`` (1e-8) of the duration.
    """
    from ..tensions.inverse import REST_SPEED, _motion_terms

    time = np.atleast_1d(np.asarray(time, float))
    beta = np.atleast_2d(np.asarray(drum_speed, float))
    out = np.zeros_like(beta)
    coulomb = robot.friction_coulomb > 0
    if not np.any(coulomb):
        return out
    T = law.duration
    dt = SWITCH_DELAY * T

    def speeds(ts):
        q, v, a = law_states(robot, path, law, np.clip(ts, 0.0, T), orientation)
        return np.nan_to_num(np.sign(_motion_terms(robot, q, v, a)[2]))

    now = np.sign(beta)
    near = coulomb & (time[:, None] > 0)
    if drum_acceleration is not None:
        alpha = np.atleast_2d(np.asarray(drum_acceleration, float))
        near &= ~(np.abs(beta) > 2.0 * np.abs(alpha) * dt + REST_SPEED)
    before = now.copy()
    look = np.flatnonzero(np.any(near, axis=1))
    if look.size:
        before[look] = speeds(time[look] - dt)
    rest = (np.abs(beta) <= REST_SPEED) & coulomb
    reversed_ = coulomb & ~rest & (before != 0) & (before != now) & (time[:, None] > 0)
    out = np.where(reversed_, robot.friction_coulomb * (before - now), 0.0)
    rows = np.flatnonzero(np.any(rest, axis=1))
    if rows.size:
        direction = speeds(time[rows] + dt)
        direction = np.where(direction == 0, before[rows], direction)
        out[rows] = np.where(rest[rows], robot.friction_coulomb * direction, out[rows])
    return out


def coulomb_switch_times(robot: Robot, path, law, time, drum_speed, orientation=None) -> list[float]:
    """Times [s] where the input of :func:`rest_coulomb` switches a reversing drum's Coulomb
    torque: each zero crossing of a drum speed with Coulomb friction between two of ``time``
    (found by Brent's method on the law's drum speed) plus ``SWITCH_DELAY`` of the duration.

    Passed to :func:`simulate` as breakpoints, so that the integrator restarts at the jumps.
    """
    from scipy.optimize import brentq

    from ..tensions.inverse import _motion_terms

    time = np.asarray(time, float)
    beta = np.asarray(drum_speed, float)
    T = law.duration
    out = []
    for i in np.flatnonzero(robot.friction_coulomb > 0):
        sgn = np.sign(beta[:, i])
        for k in np.flatnonzero(sgn[:-1] * sgn[1:] < 0):
            def speed(tt, i=i):
                q, v, a = law_states(robot, path, law, [tt], orientation)
                return float(_motion_terms(robot, q, v, a)[2][0, i])

            tr = brentq(speed, time[k], time[k + 1], xtol=1e-14 * max(T, 1.0))
            out.append(tr + SWITCH_DELAY * T)
    return sorted(out)


# ---------------------------------------------------------------------------- law verification
class FeedForwardTorque:
    """Motor torques by inverse dynamics at the law's own state at time ``t``.

    ``torque(t)`` solves the inverse dynamics of the desired state at ``t`` (for ``'thesis'`` the
    last LP's active rows are tried first and kept while they stay the unique optimum, so most
    times solve no LP; the others solve one small LP each), so the integrator sees the exact
    open-loop input of the thesis (torques as a function of time) wherever it steps; no
    interpolation error enters the comparison. :meth:`prefetch` computes the input at several
    times in one batched inverse dynamics (the forward model calls it with the stage times of
    each integrator step), so that the integrator then finds them computed.

    Parameters
    ----------
    robot : Robot
    path : cdpr.paths.Path or cdpr.trajectory.StraightPath
    law : cdpr.trajectory.MotionLaw
        As :func:`verify_law`.
    method, objective, solver
        Passed to :func:`cdpr.tensions.inverse_dynamics`.
    orientation : optional
        Constant platform orientation along a path that does not turn it
        (:func:`cdpr.trajectory.law_states`).
    """

    def __init__(self, robot, path, law, method="thesis", objective="min-sum", solver=None, orientation=None):
        self.robot, self.path, self.law, self.orientation = robot, path, law, orientation
        self.method, self.objective, self.solver = method, objective, solver
        self.calls = 0
        self._cache: dict[float, np.ndarray] = {}
        self._preset: dict[float, np.ndarray] = {}
        self._hint: dict = {}  # the LP's last active rows: the next time's LP is a nearby one
        self._fetched: dict[float, np.ndarray] = {}  # computed ahead by prefetch
        #: Inverse dynamics calls (one sample each) and batches of :meth:`prefetch`.
        self.batches = 0

    def preset(self, time, torque) -> None:
        """Remember the input at given times, computed elsewhere by the same inverse dynamics
        (e.g. :func:`verify_law`'s batch at its comparison times), so asking for it again there
        solves no LP.

        Parameters
        ----------
        time : array_like, shape (N,)
            Times [s].
        torque : array_like, shape (N, m)
            ``torque(t)`` at those times [N m], exactly as :meth:`__call__` defines it (inverse
            dynamics of the law's state, plus :func:`rest_coulomb` with the drum accelerations
            for a robot with friction).
        """
        for tk, ck in zip(np.asarray(time, float).reshape(-1), np.asarray(torque, float)):
            if np.all(np.isfinite(ck)):
                self._preset[float(tk)] = np.array(ck, dtype=float)

    def _check(self) -> None:
        """The checks of inverse_dynamics, once: the options do not change."""
        from ..tensions._core import OBJECTIVES, check_choice
        from ..tensions.distribution import TENSION_METHODS

        if not (self.calls or self.batches):
            check_choice("method", self.method, TENSION_METHODS)
            check_choice("objective", self.objective, OBJECTIVES)

    def prefetch(self, times) -> None:
        """Compute the input at the times [s] not known yet, in one batched inverse dynamics
        (the same inverse dynamics as :meth:`__call__`, the LP of each sample solved to its
        unique optimum, so the same torques to rounding), for the calls that follow.

        Parameters
        ----------
        times : sequence of float
            Times [s] inside ``[0, law.duration]``.
        """
        from ..tensions.inverse import _inverse_dynamics

        new = sorted({float(t) for t in times} - self._fetched.keys() - self._preset.keys() - self._cache.keys())
        if not new:
            return
        self._check()
        q, v, a = law_states(self.robot, self.path, self.law, new, self.orientation)
        r = _inverse_dynamics(self.robot, np.asarray(q, float), np.asarray(v, float), np.asarray(a, float),
                              self.method, self.objective, self.solver)
        self.batches += 1
        c = np.array(r.torque, dtype=float)
        if self.robot.has_friction:
            c = c + rest_coulomb(self.robot, self.path, self.law, new, r.drum_speed, self.orientation,
                                 r.drum_acceleration)
        if len(self._fetched) > 4096:  # a step asks only for its own stages again
            self._fetched.clear()
        self._fetched.update(zip(new, c))

    def __call__(self, t) -> np.ndarray:
        from ..tensions.inverse import _inverse_dynamics

        t = float(t)
        hit = self._cache.get(t)
        if hit is None:
            hit = self._preset.get(t)
        if hit is None:
            hit = self._fetched.get(t)
        if hit is not None:
            return hit
        self._check()
        q, v, a = law_states(self.robot, self.path, self.law, [t], self.orientation)
        r = _inverse_dynamics(self.robot, np.asarray(q, float), np.asarray(v, float), np.asarray(a, float),
                              self.method, self.objective, self.solver, self._hint)
        self.calls += 1
        c = np.array(r.torque[0], dtype=float)
        if self.robot.has_friction:
            c = c + rest_coulomb(self.robot, self.path, self.law, [t], r.drum_speed, self.orientation,
                                 r.drum_acceleration)[0]
        if len(self._cache) > 64:  # only the latest step's stages are ever asked again
            self._cache.clear()
        self._cache[t] = c
        return c


class SplineTorque:
    """Motor torques sampled at fixed times and interpolated by a cubic spline per cable.

    Parameters
    ----------
    time : ndarray, shape (N,)
        Sample times [s], increasing.
    torque : ndarray, shape (N, m)
        Torques at the samples [N m].
    """

    def __init__(self, time, torque):
        from scipy.interpolate import CubicSpline

        self._spline = CubicSpline(np.asarray(time, float), np.asarray(torque, float), axis=0)
        self._t0, self._t1 = float(time[0]), float(time[-1])

    def __call__(self, t) -> np.ndarray:
        return self._spline(min(max(float(t), self._t0), self._t1))


@dataclass(frozen=True, eq=False)
class LawVerification:
    """Desired against obtained motion of a law (thesis sec. 4.5, figs 34-42).

    Attributes
    ----------
    time : ndarray, shape (K,)
        Comparison times [s].
    desired_position, obtained_position : ndarray, shape (K, d)
        Centre-of-mass positions [m] (fig. 38, 40).
    desired_s, obtained_s : ndarray, shape (K,)
        Path parameter ``s(t)`` [m, or rad for a rotation-only path]; the obtained one is the
        desired one plus the pose difference projected on the path's tangent ``(p', w')`` there
        (exact on a line, first order elsewhere).
    desired_speed, obtained_speed : ndarray, shape (K,)
        Path speed [m/s] (fig. 36); the obtained one is the twist projected on ``(p', w')``.
    desired_accel, obtained_accel : ndarray, shape (K,)
        Path acceleration [m/s^2] (fig. 34); the obtained one is the acceleration less the
        curvature part ``(p'', w'') sd^2`` (at the obtained speed), projected on ``(p', w')``.
    desired_tension, obtained_tension : ndarray, shape (K, m)
        Tensions from inverse dynamics and those the cables carry in the simulation [N] (fig. 41).
    torque : ndarray, shape (K, m)
        Motor torques applied [N m] (fig. 32).
    max_position_error : float
        Largest distance between desired and obtained position [m] (fig. 39).
    max_speed_error : float
        Largest norm of the velocity difference [m/s] (fig. 37); bounds the error along the path.
    max_accel_error : float
        Largest norm of the acceleration difference [m/s^2] (fig. 35).
    max_orientation_error : float
        Largest rotation angle between desired and obtained orientation [rad]; 0 for points.
    max_tension_error : float
        Largest absolute tension difference [N] (fig. 42).
    min_tension, max_tension : float
        Extreme tensions carried in the simulation [N].
    events : list of dict
        The simulation's events (:class:`SimulationResult`).
    status : str
        ``'ok'``; an inverse-dynamics status (``'infeasible'``, ``'singular'``,
        ``'torque_limit'``, ``'speed_limit'``) of the first sample that has one; otherwise the
        simulation's status, except that a run the simulation calls ``'ok'`` is
        ``'tension_limit'`` when a tension carried at a comparison time is outside its limits by
        more than ``tolerances['tension']``, ``'torque_limit'`` when a torque applied exceeds its
        limit by more than ``tolerances['torque_ratio']``, and ``'tracking_error'`` when the
        largest position, orientation, speed or acceleration error exceeds its tolerance
        (:attr:`tolerances`). So ``'ok'`` follows from the numbers reported beside it.
    message : str
    inverse_status : ndarray of str, shape (K,)
        Inverse-dynamics status at each comparison time.
    simulation : SimulationResult or None
        The forward run. Where inverse dynamics finds no torques (an infeasible law) the run ends
        at the last comparison time before, and the obtained arrays hold NaN after it; ``None``
        when there are no torques from the start.
    torque_input : str
        How the torques were fed to the simulation (:data:`TORQUE_INPUTS`).
    desired_orientation, obtained_orientation : ndarray, shape (K, r)
        Orientation of the platform, angle (plane, ``r = 1``) or rotation vector (space,
        ``r = 3``) [rad]; ``r = 0`` for a point platform.
    max_torque_ratio : float
        Largest ``|c_i| / torque_max_i`` of the torques applied (-); at most 1 within the limits.
    within_limits : bool
        Every tension carried within ``[tension_min, tension_max]`` (to ``tolerances['tension']``)
        and every torque within ``torque_max`` (to ``tolerances['torque_ratio']``), over the whole
        comparison.
    tolerances : dict
        What the verdict allows, each in the unit of the number it bounds: ``'tension'`` [N]
        (``1e-6 max(tension_max)``, as :func:`simulate`'s events), ``'torque_ratio'`` [-] (1e-8),
        ``'position'`` [m] and ``'orientation'`` [rad] (``tracking_tol``), ``'speed'`` [m/s] and
        ``'acceleration'`` [m/s^2] (``tracking_tol`` times the law's peak, at least 1).
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    time: np.ndarray
    desired_position: np.ndarray
    obtained_position: np.ndarray
    desired_s: np.ndarray
    obtained_s: np.ndarray
    desired_speed: np.ndarray
    obtained_speed: np.ndarray
    desired_accel: np.ndarray
    obtained_accel: np.ndarray
    desired_tension: np.ndarray
    obtained_tension: np.ndarray
    torque: np.ndarray
    max_position_error: float
    max_speed_error: float
    max_accel_error: float
    max_orientation_error: float
    max_tension_error: float
    min_tension: float
    max_tension: float
    events: list
    status: str
    message: str
    inverse_status: np.ndarray
    simulation: SimulationResult | None
    torque_input: str
    desired_orientation: np.ndarray = None
    obtained_orientation: np.ndarray = None
    max_torque_ratio: float = float("nan")
    within_limits: bool = False
    tolerances: dict = None

    def plot(self, ax=None, quantity: str = "accel", difference: bool = False, x: str = "time"):
        """Desired and obtained motion (figs 34-42); returns the Axes (a Figure for ``x='both'``).

        Parameters
        ----------
        ax : matplotlib Axes, optional
        quantity : {'accel', 'speed', 'position', 'tension', 'path'}
            ``'path'`` is the motion in the plane (fig. 40).
        difference : bool
            Desired minus obtained instead of both curves.
        x : {'time', 's', 'both'}
            Abscissa: time, distance along the path, or both side by side.
        """
        from ..plotting import plot_path_obtained, plot_tracking

        if quantity == "path":
            return plot_path_obtained(self, ax=ax)
        return plot_tracking(self, ax=ax, which=quantity, difference=difference, x=x)


def verify_law(
    robot: Robot,
    path,
    law,
    *,
    method: str = "thesis",
    objective: str = "min-sum",
    samples: int | None = None,
    solver: str | None = None,
    orientation=None,
    torque_input: str = "feedforward",
    spline_samples: int | None = None,
    rtol: float = 1e-12,
    atol: float = 1e-12,
    tracking_tol: float = 1e-5,
) -> LawVerification:
    r"""Check by forward simulation that the torques of inverse dynamics make the robot follow a law.

    The experiment of thesis sec. 4.5 along any path: inverse dynamics along the law gives the
    motor torques as a function of time (fig. 32); they are applied open loop to the full model
    from the law's initial state (rest at the path's start pose), and the simulated pose is
    compared with the path's pose at ``s(t)`` (position and orientation), together with path
    speed, path acceleration and tensions (figs 34-42), and the tensions and torques with their
    limits.

    Parameters
    ----------
    robot : Robot
    path : cdpr.paths.Path or cdpr.trajectory.StraightPath
        Path in the robot's space (positions [m]); one that turns the platform needs a rigid one.
    law : cdpr.trajectory.MotionLaw
        Motion law ``s(t)`` along the path; its ``length`` must equal ``path.length``. For a path
        with inner stops, a :class:`cdpr.trajectory.StopToStopLaw`
        (:func:`cdpr.trajectory.make_path_law`).
    method, objective, solver : str
        Inverse dynamics options (:func:`cdpr.tensions.inverse_dynamics`).
    orientation : float or array_like, shape (r,), optional
        Constant orientation of a rigid platform along a path that does not turn it [rad]; the
        path's own by default.
    samples : int, optional
        Number of comparison times, evenly spaced over ``[0, law.duration]``; 155 by default
        (the thesis's 0.01 s over 1.54 s).
    torque_input : {'feedforward', 'spline'}
        ``'feedforward'`` (default) evaluates inverse dynamics at the law's state at every time the
        integrator asks for (:class:`FeedForwardTorque`): the exact open-loop input, so the errors
        are the integrator's alone. ``'spline'`` samples it at ``spline_samples`` times and
        interpolates a cubic spline (:class:`SplineTorque`). The min-sum tensions switch between
        LP vertices (a cable joining or leaving ``tension_min``), so the torques have kinks and
        jumps a spline smears: on the thesis case (rtol 1e-12, atol 1e-14) feed-forward gives
        9e-11 m/s^2 and 3e-11 N, the spline 1e-6 m/s^2 and 2e-4 N with 2001 samples, 1e-8 m/s^2
        and 8e-6 N with 8001 samples (and more LPs than feed-forward's few hundred).
    spline_samples : int, optional
        Samples for ``'spline'``; 2001 by default.
    rtol, atol : float
        Integrator tolerances (:func:`simulate`). ``rtol`` is tighter than :func:`simulate`'s
        default: on the thesis case rtol 1e-12 gives 4-6e-10 m for about 220 evaluations (each an
        inverse dynamics), rtol 1e-10 gives 2.5e-8 m for 150. An ``atol`` of 1e-14 gains little
        (2e-10 m there) and doubles the evaluations on rigid bodies.
    tracking_tol : float
        Largest tracking error the verdict ``'ok'`` allows: ``tracking_tol`` m of position and
        rad of orientation, ``tracking_tol`` times the law's peak speed and acceleration (at
        least 1 m/s, 1 m/s^2) of speed and acceleration (:attr:`LawVerification.tolerances`).
        The default 1e-5 is far above the integrator's errors with feed-forward torques
        (1e-9 m and below on the case study, with or without friction) and above the spline
        input's (1e-6 m/s^2 there).

    Returns
    -------
    LawVerification
    """
    if torque_input not in TORQUE_INPUTS:
        raise ValueError(f"torque_input: expected one of {', '.join(TORQUE_INPUTS)}, got {torque_input!r}")
    if path.d != robot.d:
        raise ValueError(f"path: a {path.d}-dimensional path for a robot moving in {robot.d} dimensions")
    if abs(law.length - path.length) > 1e-9 * path.length:
        unit = getattr(path, "unit", "m")
        raise ValueError(f"law.length: {law.length:.12g} {unit} differs from path.length = {path.length:.12g} {unit}")
    from ..tensions import inverse_dynamics

    T = law.duration
    K = 155 if samples is None else int(samples)
    if K < 2:
        raise ValueError(f"samples: need at least 2 comparison times, got {K}")
    t = np.linspace(0.0, T, K)
    q_des, v_des, a_des = law_states(robot, path, law, t, orientation)
    inv = inverse_dynamics(robot, q_des, v_des, a_des, method=method, objective=objective, solver=solver)
    inv_status = np.asarray(inv.status).astype(str)
    applied = np.asarray(inv.torque, float)
    if robot.has_friction:
        applied = applied + rest_coulomb(robot, path, law, t, inv.drum_speed, orientation)
    d, m = robot.d, robot.m
    s_des, sp_des, ac_des = (np.atleast_1d(np.asarray(x, float)) for x in law.evaluate(t))
    sample = path_sample(path, s_des)
    tangent = sample.twists(robot, 1.0)  # (p', w') per unit path speed
    curvature = sample.accelerations(robot, 1.0, 0.0)  # (p'', w'') per unit squared path speed
    tan2 = np.einsum("ij,ij->i", tangent, tangent)
    tan2 = np.where(tan2 > 0, tan2, np.nan)

    def along(x):
        return np.einsum("ij,ij->i", x, tangent) / tan2

    tracking_tol = float(tracking_tol)
    if not (np.isfinite(tracking_tol) and tracking_tol > 0):
        raise ValueError(f"tracking_tol: expected a positive number [-], got {tracking_tol!r}")
    peak_speed = float(np.max(np.linalg.norm(v_des, axis=1)))
    peak_accel = float(np.max(np.linalg.norm(a_des, axis=1)))
    tolerances = {
        "tension": 1e-6 * float(np.max(robot.tension_max)), "torque_ratio": 1e-8,
        "position": tracking_tol, "orientation": tracking_tol,
        "speed": tracking_tol * max(peak_speed, 1.0), "acceleration": tracking_tol * max(peak_accel, 1.0),
    }

    def build(sim, status, message, obtained):
        qo, vo, ao, to = obtained
        with np.errstate(invalid="ignore"):
            dq = _pose_differences(robot, q_des, qo)
            pos_err = np.linalg.norm(dq[:, :d], axis=1)
            sp_err = np.linalg.norm(vo - v_des, axis=1)
            ac_err = np.linalg.norm(ao - a_des, axis=1)
            ori_err = np.linalg.norm(dq[:, d:], axis=1) if robot.is_rigid else np.zeros(K)
            ten_err = np.abs(to - inv.tension)
            sp_obt = along(vo)
            s_obt = s_des + along(dq)
            ac_obt = along(ao - curvature * sp_obt[:, None] ** 2)

        def mx(x):
            return float(np.nanmax(x)) if np.any(np.isfinite(x)) else float("nan")

        ratio = mx(np.abs(applied) / robot.torque_max)
        tol = tolerances["tension"]
        reached = np.all(np.isfinite(to), axis=1)
        within = bool(
            np.all(reached) and np.all(to >= robot.tension_min - tol) and np.all(to <= robot.tension_max + tol)
            and ratio <= 1.0 + tolerances["torque_ratio"]
        )
        errors = {"position": mx(pos_err), "orientation": mx(ori_err), "speed": mx(sp_err), "acceleration": mx(ac_err)}
        if status == "ok":
            status, message = _verdict(robot, t, to, ratio, errors, tolerances, message)
        return LawVerification(
            time=t,
            desired_position=q_des[:, :d], obtained_position=qo[:, :d],
            desired_s=s_des, obtained_s=s_obt,
            desired_speed=sp_des, obtained_speed=sp_obt,
            desired_accel=ac_des, obtained_accel=ac_obt,
            desired_tension=np.asarray(inv.tension, float), obtained_tension=to,
            torque=applied,
            max_position_error=mx(pos_err), max_speed_error=mx(sp_err), max_accel_error=mx(ac_err),
            max_orientation_error=mx(ori_err), max_tension_error=mx(ten_err),
            min_tension=float(np.nanmin(to)) if np.any(np.isfinite(to)) else float("nan"),
            max_tension=mx(to),
            events=[] if sim is None else list(sim.events),
            status=status, message=message, inverse_status=inv_status, simulation=sim,
            torque_input=torque_input,
            desired_orientation=q_des[:, d:], obtained_orientation=qo[:, d:],
            max_torque_ratio=ratio, within_limits=within, tolerances=dict(tolerances),
        )

    # where inverse dynamics has no torques the run can only go as far as the last sample before
    bad = np.flatnonzero(~np.all(np.isfinite(inv.torque), axis=1))
    t_end = T if not bad.size else (t[bad[0] - 1] if bad[0] > 1 else None)
    if t_end is None:
        k = int(bad[0])
        nan = np.full((K, robot.n), np.nan)
        return build(None, str(inv_status[k]) if inv_status[k] != "ok" else "infeasible",
                     f"inverse dynamics has no torques at t = {t[k]:.6g} s ({inv_status[k]}); nothing simulated",
                     (nan, nan, nan, np.full((K, m), np.nan)))

    if torque_input == "feedforward":
        torque = FeedForwardTorque(robot, path, law, method=method, objective=objective, solver=solver,
                                   orientation=orientation)
        # the integrator's output is read at the comparison times: their input is already known
        known = inv.torque
        if robot.has_friction:
            known = known + rest_coulomb(robot, path, law, t, inv.drum_speed, orientation, inv.drum_acceleration)
        torque.preset(t, known)
    else:
        Ns = 2001 if spline_samples is None else int(spline_samples)
        ts = np.linspace(0.0, T, Ns)
        qs, vs, as_ = law_states(robot, path, law, ts, orientation)
        rs = inverse_dynamics(robot, qs, vs, as_, method=method, objective=objective, solver=solver)
        ctl = rs.torque
        if robot.has_friction:
            ctl = ctl + rest_coulomb(robot, path, law, ts, rs.drum_speed, orientation)
        torque = SplineTorque(ts, ctl)
    breaks = list(getattr(law, "breakpoints", ()))
    if robot.has_friction and torque_input == "feedforward":
        breaks += coulomb_switch_times(robot, path, law, t, inv.drum_speed, orientation)
    sim = simulate(robot, q_des[0], v_des[0], torque, (0.0, t_end), t_eval=t[t <= t_end], rtol=rtol, atol=atol,
                   breakpoints=breaks)

    # the run may have stopped early: compare on the times it reached, NaN after
    qo, vo, ao = (np.full((K, robot.n), np.nan) for _ in range(3))
    to = np.full((K, m), np.nan)
    idx = {float(x): j for j, x in enumerate(sim.time)}
    for k in range(K):
        j = idx.get(float(t[k]))
        if j is not None:
            qo[k], vo[k], ao[k], to[k] = sim.pose[j], sim.twist[j], sim.acceleration[j], sim.tension[j]
    status, message = sim.status, sim.message
    not_ok = np.flatnonzero(inv_status != "ok")
    if not_ok.size:
        k = int(not_ok[0])
        status = str(inv_status[k])
        unit = getattr(path, "unit", "m")
        message = (f"{_INVERSE_WHY.get(status, status)} at t = {t[k]:.6g} s (s = {s_des[k]:.6g} {unit}, path "
                   f"speed {sp_des[k]:.4g} {unit}/s, acceleration {ac_des[k]:.4g} {unit}/s^2; inverse dynamics: "
                   f"{status}); ")
        if t_end < T:
            followed = "followed the law" if sim.status == "ok" else sim.message
            message += (f"its torques were simulated up to t = {t_end:.6g} s, the last comparison time before, "
                        f"and the run {followed} (errors up to there)")
        else:
            message += f"simulation: {sim.message}"
    return build(sim, status, message, (qo, vo, ao, to))


#: What an inverse-dynamics status means, in a verification's message.
_INVERSE_WHY = {
    "infeasible": "the law asks more than the robot can give: no tensions within their limits (and the "
                  "motors' torque limits) give its motion",
    "torque_limit": "the law asks more than the motors can give: its tensions need torques beyond torque_max",
    "speed_limit": "the law turns a drum faster than its motor's speed_max",
    "singular": "the pose is singular",
}

#: Units of the tracking errors in a verdict's message.
_UNITS = {"position": "m", "orientation": "rad", "speed": "m/s", "acceleration": "m/s^2"}


def _verdict(robot: Robot, t, tension, ratio, errors, tolerances, message) -> tuple[str, str]:
    """The status and message of a run the simulation calls ``'ok'``, from the numbers reported:
    the first tension outside its limits (beyond ``tolerances['tension']``), a torque beyond its
    limit, or the largest tracking error beyond its tolerance; ``('ok', message)`` otherwise."""
    from ._events import cable_label

    tol = tolerances["tension"]
    with np.errstate(invalid="ignore"):
        low = np.where(tension < robot.tension_min - tol, robot.tension_min - tension, 0.0)
        high = np.where(tension > robot.tension_max + tol, tension - robot.tension_max, 0.0)
    worst = np.maximum(low, high)
    if np.any(worst > 0):
        k, i = np.unravel_index(int(np.argmax(worst)), worst.shape)
        side, limit = ("below", robot.tension_min[i]) if low[k, i] > 0 else ("above", robot.tension_max[i])
        return "tension_limit", (f"{cable_label(robot.cable_names[i])} carries {tension[k, i]:.6g} N at "
                                 f"t = {t[k]:.6g} s, {side} its limit {limit:g} N by more than {tol:.3g} N; "
                                 f"simulation: {message}")
    if ratio > 1.0 + tolerances["torque_ratio"]:
        return "torque_limit", (f"a torque applied reaches {ratio:.6g} of its limit (tolerance "
                                f"{tolerances['torque_ratio']:.3g}); simulation: {message}")
    for name, err in errors.items():
        if err > tolerances[name]:
            return "tracking_error", (f"max {name} error {err:.3g} {_UNITS[name]} exceeds the tolerance "
                                      f"{tolerances[name]:.3g} {_UNITS[name]}; simulation: {message}")
    return "ok", message


def _pose_differences(robot: Robot, q_des: np.ndarray, q_obt: np.ndarray) -> np.ndarray:
    """Obtained minus desired pose, shape (K, n): position difference [m], then the rotation
    taking the desired orientation to the obtained one (plane: the angle wrapped to [-pi, pi];
    space: its rotation vector, world frame) [rad]; NaN rows where ``q_obt`` is not finite."""
    d = robot.d
    out = np.full(q_des.shape, np.nan)
    out[:, :d] = q_obt[:, :d] - q_des[:, :d]
    if not robot.is_rigid:
        return out
    if d == 2:
        out[:, 2] = np.angle(np.exp(1j * (q_obt[:, 2] - q_des[:, 2])))
        return out
    from scipy.spatial.transform import Rotation

    ok = np.all(np.isfinite(q_obt), axis=1)
    if np.any(ok):
        rel = Rotation.from_rotvec(q_obt[ok, 3:]) * Rotation.from_rotvec(q_des[ok, 3:]).inv()
        out[ok, 3:] = rel.as_rotvec()
    return out
