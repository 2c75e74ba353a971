r"""Forward dynamics of the whole machine and the verification of a motion law (thesis sec. 4.5).

:func:`simulate` replaces the thesis's Simulink model (fig. 33): given motor torques as a function
of time it integrates the full model — platform plus drum inertias, rigid massless cables,
:func:`cdpr.dynamics.platform_acceleration` — with :func:`scipy.integrate.solve_ivp` at tight
tolerances, and reports pose, twist, acceleration and the tension each cable actually carries
(:func:`cdpr.dynamics.tensions_from_torques`). Rigid cables can only pull, so a cable whose tension
reaches zero ends the run (status ``'slack'``): past that instant the rigid-cable model would pull
with a negative tension, which no cable does. A pose leaving the frame or becoming singular ends
the run too. Leaving ``[tension_min, tension_max]`` while still taut is recorded as an event but
does not stop the run (the model stays valid; the run's status becomes ``'tension_limit'``).

:func:`verify_law` is the experiment of sec. 4.5 (figs 34-42) as a function: inverse dynamics
along a law (:func:`cdpr.tensions.inverse_dynamics`), the resulting torques applied open loop to
the forward model from the law's initial state, and desired against obtained position, speed,
acceleration and tensions.

State layout. Points: ``(p, v)``. Planar bodies: ``(p, phi, v, omega)``. Spatial bodies:
``(p, q, v, omega)`` with ``q`` a unit quaternion ``(x, y, z, w)`` and ``omega`` the angular
velocity in the world frame, ``q_dot = 1/2 (omega, 0) * q``; the quaternion is normalised whenever
it is read, and poses are reported with the rotation vector (:func:`cdpr.kinematics.split_pose`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import dynamics as _dyn
from . import kinematics as _kin
from .robot import Robot
from .trajectory import law_states

__all__ = [
    "simulate",
    "SimulationResult",
    "verify_law",
    "LawVerification",
    "FeedForwardTorque",
    "SplineTorque",
    "STATUSES",
    "TORQUE_INPUTS",
]

#: Values of :attr:`SimulationResult.status`.
STATUSES = ("ok", "tension_limit", "slack", "outside_frame", "singular", "failed")
#: How :func:`verify_law` turns inverse dynamics into a torque signal.
TORQUE_INPUTS = ("feedforward", "spline")


# ---------------------------------------------------------------------------- orientation helpers
def _quat_from_rotvec(rv: np.ndarray) -> np.ndarray:
    theta = float(np.linalg.norm(rv))
    if theta < 1e-8:
        # series of sin(theta/2)/theta keeps full precision near zero
        k = 0.5 - theta**2 / 48.0
    else:
        k = np.sin(0.5 * theta) / theta
    return np.concatenate([k * rv, [np.cos(0.5 * theta)]])


def _rotvec_from_quat(q: np.ndarray) -> np.ndarray:
    q = q / np.linalg.norm(q)
    if q[3] < 0:  # same rotation, angle in [0, pi]
        q = -q
    s = float(np.linalg.norm(q[:3]))
    angle = 2.0 * np.arctan2(s, q[3])
    if s < 1e-8:
        return 2.0 * q[:3] / q[3] * (1.0 + s**2 / (3.0 * q[3] ** 2))
    return angle * q[:3] / s


# ---------------------------------------------------------------------------- state <-> pose
def _state_size(robot: Robot) -> int:
    if robot.is_rigid and robot.d == 3:
        return 13
    return 2 * robot.n


def _pack(robot: Robot, pose, twist) -> np.ndarray:
    pose = np.asarray(pose, dtype=float).reshape(-1)
    twist = np.asarray(twist, dtype=float).reshape(-1)
    if robot.is_rigid and robot.d == 3:
        return np.concatenate([pose[:3], _quat_from_rotvec(pose[3:6]), twist])
    return np.concatenate([pose, twist])


def _unpack(robot: Robot, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if robot.is_rigid and robot.d == 3:
        return np.concatenate([y[:3], _rotvec_from_quat(y[3:7])]), y[7:13]
    n = robot.n
    return y[:n], y[n:]


def _pose_rate(robot: Robot, y: np.ndarray, twist: np.ndarray) -> np.ndarray:
    if robot.is_rigid and robot.d == 3:
        q = y[3:7] / np.linalg.norm(y[3:7])
        w = twist[3:6]
        qv, qw = q[:3], q[3]
        dq = 0.5 * np.concatenate([qw * w + np.cross(w, qv), [-w @ qv]])
        return np.concatenate([twist[:3], dq])
    return twist


def _as_vector(name: str, value, size: int, unit: str) -> np.ndarray:
    v = np.asarray(value, dtype=float).reshape(-1)
    if v.size != size:
        raise ValueError(f"{name}: expected {size} values [{unit}], got {v.size}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: non-finite value {v.tolist()} {unit}")
    return v


class _Abort(Exception):
    """Non-finite dynamics inside the integration: ends the run with status 'failed'."""


class _Model:
    """Right-hand side and event quantities, memoised on (t, y): solve_ivp evaluates every event
    function separately at the same point, and each needs the full forward dynamics."""

    def __init__(self, robot: Robot, torque):
        self.robot = robot
        self.torque = torque
        self._key = None
        self._val = None
        # torque(t) is read inside this window: between breakpoints the integrator must see one
        # side of a jump only, also at the piece's end (a law's phase switch exactly there)
        self.window = (-np.inf, np.inf)

    def eval(self, t: float, y: np.ndarray):
        key = (float(t), y.tobytes())
        if key == self._key:
            return self._val
        robot = self.robot
        pose, twist = _unpack(robot, y)
        lo, hi = self.window
        c = np.asarray(self.torque(min(max(float(t), lo), hi)), dtype=float).reshape(-1)
        # dynamics.platform_acceleration and tensions_from_torques, sharing J and b (each of
        # those would rebuild them, and this is the integrator's inner loop)
        J = _kin.jacobian(robot, pose)
        b = _kin.centripetal_term(robot, pose, twist)
        r, I = robot.drum_radius, robot.drum_inertia
        D = I / r**2
        A = _dyn.mass_matrix(robot, pose) + J.T @ (D[:, None] * J)
        rhs = -J.T @ (c / r) - J.T @ (D * b) - _dyn.gyroscopic_term(robot, pose, twist) + _dyn.gravity_wrench(robot)
        a = np.linalg.solve(A, rhs)
        alpha = -(J @ a + b) / r
        tension = (c - I * alpha) / r
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(tension))):
            raise _Abort(f"non-finite dynamics at t = {t:.9g} s")
        self._key, self._val = key, (pose, twist, c, a, tension)
        return self._val

    def rhs(self, t, y):
        pose, twist, c, a, tension = self.eval(t, y)
        return np.concatenate([_pose_rate(self.robot, y, twist), a])


def _frame_margin(robot: Robot, pose) -> float:
    p = np.asarray(pose)[: robot.d]
    span = float(np.max(robot.frame_max - robot.frame_min)) or 1.0
    # same tolerance as kinematics.in_frame, so the event and pose_status agree
    return float(np.min(np.concatenate([p - robot.frame_min, robot.frame_max - p]))) + 1e-9 * span


def _singular_margin(robot: Robot, pose) -> float:
    """Positive while the pose is regular, in the sense of kinematics.pose_status."""
    L = _kin.cable_vectors(robot, pose)
    lengths = np.linalg.norm(L, axis=1)
    scale = float(np.max(robot.frame_max - robot.frame_min)) or 1.0
    len_margin = float(np.min(lengths)) / scale - 1e-9
    if len_margin <= 0:
        return len_margin
    sv = np.linalg.svd(_kin.structure_matrix(robot, pose), compute_uv=False)
    return min(len_margin, float(sv[-1] / max(sv[0], 1e-300)) - 1e-10)


# ---------------------------------------------------------------------------- results
@dataclass(frozen=True, eq=False)
class SimulationResult:
    """A forward-dynamics run.

    Attributes
    ----------
    time : ndarray, shape (K,)
        Output times [s]; the run's last time is the end of ``t_span`` or the terminal event.
    pose : ndarray, shape (K, n)
        Poses (position [m], then angle / rotation vector [rad]). The planar angle is integrated
        as is (no wrapping); a spatial rotation vector is reported with its angle in [0, pi], so
        it jumps where the body turns past pi (the rotation itself is continuous).
    twist : ndarray, shape (K, n)
        Velocities [m/s] and angular velocities (world frame) [rad/s].
    acceleration : ndarray, shape (K, n)
        Accelerations [m/s^2, rad/s^2].
    tension : ndarray, shape (K, m)
        Tension each cable carries, from the drum equation [N]; negative values never appear
        except (to root-finding accuracy) at a terminal ``'slack'`` event.
    torque : ndarray, shape (K, m)
        Motor torques applied [N m].
    status : str
        One of :data:`STATUSES`: ``'ok'`` (ran to the end, tensions inside their limits),
        ``'tension_limit'`` (ran to the end, but some tension left ``[tension_min, tension_max]``),
        ``'slack'``, ``'outside_frame'``, ``'singular'`` (ended early at the event) or
        ``'failed'`` (the integrator gave up or the dynamics became non-finite).
    events : list of dict
        Each ``{'time': s, 'cable': name or None, 'kind': str, 'value': float}``; kinds are
        ``'slack'`` (value: tension, N), ``'tension_max'`` / ``'tension_max_end'`` (entering /
        leaving the region above ``tension_max``), ``'tension_min'`` / ``'tension_min_end'``
        (below ``tension_min``), ``'outside_frame'`` and ``'singular'`` (value: margin).
    message : str
        What happened, in words.
    nfev : int
        Right-hand-side evaluations the integrator made (a cost measure).
    """

    time: np.ndarray
    pose: np.ndarray
    twist: np.ndarray
    acceleration: np.ndarray
    tension: np.ndarray
    torque: np.ndarray
    status: str
    events: list = field(default_factory=list)
    message: str = ""
    nfev: int = 0

    @property
    def success(self) -> bool:
        """True when the run reached the end of its time span."""
        return self.status in ("ok", "tension_limit")

    def plot(self, ax=None):
        """Tensions against time, with the events marked; returns the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        ax.plot(self.time, self.tension)
        for ev in self.events:
            ax.axvline(ev["time"], color="k", lw=0.5, ls=":")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("tension [N]")
        ax.set_title(f"simulation: {self.status}")
        return ax


def _event(fun, terminal: bool, direction: float):
    fun.terminal = terminal
    fun.direction = direction
    return fun


def simulate(
    robot: Robot,
    initial_pose,
    initial_twist,
    torque,
    t_span,
    *,
    t_eval=None,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    max_step: float | None = None,
    integrator: str = "DOP853",
    tension_tol: float | None = None,
    breakpoints=(),
) -> SimulationResult:
    r"""Integrate the full model (platform, drums, rigid massless cables) under given torques.

    Parameters
    ----------
    robot : Robot
    initial_pose : array_like, shape (n,) or (d,)
        Starting pose (position [m], orientation [rad]; a position alone means the reference
        orientation).
    initial_twist : array_like, shape (n,) or (d,)
        Starting velocity [m/s] and angular velocity (world frame) [rad/s].
    torque : callable
        ``torque(t) -> array_like, shape (m,)``: motor torques [N m] at time ``t`` [s].
    t_span : (float, float)
        Start and end time [s].
    t_eval : array_like, shape (K,), optional
        Output times inside ``t_span``; the integrator's own steps when omitted. A terminal event
        adds its own time as the last output.
    rtol, atol : float
        Integrator tolerances (relative, absolute in SI units of the state).
    max_step : float, optional
        Largest step [s]; unlimited by default.
    integrator : {'DOP853', 'Radau', 'RK45', 'LSODA', 'BDF'}
        :func:`scipy.integrate.solve_ivp` method. The model is not stiff (rigid cables are
        eliminated), so the explicit DOP853 is the default.
    tension_tol : float, optional
        How far [N] a tension may stray outside ``[tension_min, tension_max]`` before an event is
        recorded, so that a tension resting on a limit (as min-sum distributions do) does not flood
        the events with crossings at rounding level. ``1e-6 * max(tension_max)`` by default.
        The slack threshold is exactly zero.
    breakpoints : sequence of float, optional
        Times [s] where ``torque`` jumps (e.g. :attr:`cdpr.trajectory.MotionLaw.breakpoints`);
        the integration restarts there from the continuous state instead of locating the jump
        by rejected steps, which is both faster and more accurate. Inside a piece ``torque`` is
        read one ulp inside its ends, so each piece sees one side of each jump; an event whose
        function the jump itself carries across zero is reported at the breakpoint.

    Returns
    -------
    SimulationResult

    Notes
    -----
    The equation integrated is :func:`cdpr.dynamics.platform_acceleration`,
    ``(M + J^T D J) a = -J^T diag(1/r) c - J^T D b - h + w_g``. Terminal events (slack,
    outside the frame, singular) are :func:`solve_ivp` events located by root finding on the dense
    output; a state that already violates them at ``t_span[0]`` ends the run there.
    """
    from scipy.integrate import solve_ivp

    t0, t1 = (float(x) for x in t_span)
    if not (np.isfinite(t0) and np.isfinite(t1) and t1 > t0):
        raise ValueError(f"t_span: expected (start, end) with end > start [s], got {t_span!r}")
    n, m = robot.n, robot.m
    pose0 = _as_vector("initial_pose", initial_pose, initial_pose_size(robot, initial_pose), "m, rad")
    if pose0.size == robot.d:
        pose0 = _kin.default_pose(robot, pose0)
    tw = np.asarray(initial_twist, dtype=float).reshape(-1)
    twist0 = _as_vector("initial_twist", tw, robot.d if tw.size == robot.d else n, "m/s, rad/s")
    if twist0.size != n:
        twist0 = np.concatenate([twist0, np.zeros(n - twist0.size)])
    if not callable(torque):
        raise ValueError("torque: expected a callable t -> (m,) motor torques [N m]")
    c0 = np.asarray(torque(t0), dtype=float).reshape(-1)
    if c0.size != m:
        raise ValueError(f"torque: torque(t) must return {m} values [N m], got {c0.size}")
    tol = 1e-6 * float(np.max(robot.tension_max)) if tension_tol is None else float(tension_tol)
    if t_eval is not None:
        t_eval = np.asarray(t_eval, dtype=float).reshape(-1)
        if t_eval.size and (t_eval.min() < t0 - 1e-12 * max(1.0, abs(t0)) or t_eval.max() > t1 + 1e-12 * max(1.0, abs(t1))):
            raise ValueError(f"t_eval: times must lie inside t_span = ({t0:g}, {t1:g}) s")
        t_eval = np.clip(t_eval, t0, t1)

    model = _Model(robot, torque)
    names = robot.cable_names
    y0 = _pack(robot, pose0, twist0)

    # --- events: (function, kind, cable index or None), terminal ones first
    specs = []
    for i in range(m):
        specs.append((_event(lambda t, y, i=i: model.eval(t, y)[4][i], True, -1.0), "slack", i))
    specs.append((_event(lambda t, y: _frame_margin(robot, _unpack(robot, y)[0]), True, -1.0), "outside_frame", None))
    specs.append((_event(lambda t, y: _singular_margin(robot, _unpack(robot, y)[0]), True, -1.0), "singular", None))
    for i in range(m):
        hi, lo = robot.tension_max[i] + tol, robot.tension_min[i] - tol
        specs.append((_event(lambda t, y, i=i, hi=hi: hi - model.eval(t, y)[4][i], False, 0.0), "tension_max", i))
        if lo > 0:
            specs.append((_event(lambda t, y, i=i, lo=lo: model.eval(t, y)[4][i] - lo, False, 0.0), "tension_min", i))
    funs = [s[0] for s in specs]

    events: list[dict] = []

    def record(t, kind, i, value):
        events.append({"time": float(t), "cable": None if i is None else names[i], "kind": kind, "value": float(value)})

    # --- the state at t0 may already end the run, or start outside the tension range
    status, message = None, ""
    with np.errstate(all="ignore"):  # a pose on an anchor has no cable direction
        status0 = _kin.pose_status(robot, pose0)
    if status0 != "ok":
        with np.errstate(all="ignore"):
            margin = _frame_margin(robot, pose0) if status0 == "outside_frame" else _singular_margin(robot, pose0)
        record(t0, status0, None, margin)
        return _finish(robot, model, np.array([t0]), y0[None, :], status0,
                       f"initial pose is {status0.replace('_', ' ')}", events, 0)
    try:
        _, _, _, _, tension0 = model.eval(t0, y0)
    except _Abort as exc:
        return _finish(robot, model, np.array([t0]), y0[None, :], "failed", str(exc), events, 0)
    if np.any(tension0 <= 0):
        i = int(np.argmin(tension0))
        record(t0, "slack", i, tension0[i])
        return _finish(robot, model, np.array([t0]), y0[None, :], "slack",
                       f"cable {names[i]} is slack at the start (tension {tension0[i]:.3g} N)", events, 1)
    for i in range(m):
        if tension0[i] > robot.tension_max[i] + tol:
            record(t0, "tension_max", i, tension0[i])
        if tension0[i] < robot.tension_min[i] - tol:
            record(t0, "tension_min", i, tension0[i])

    # --- integrate piece by piece between the breakpoints
    cuts = sorted(float(b) for b in np.atleast_1d(np.asarray(breakpoints, dtype=float)) if t0 < b < t1)
    edges = [t0] + cuts + [t1]
    seg_t, seg_y, t_events, y_events = [], [], [[] for _ in funs], [[] for _ in funs]
    sol_status, sol_message, nfev = 0, "", 0
    y_start = y0
    for a, b in zip(edges[:-1], edges[1:]):
        last = b == t1
        te_seg = None
        # one ulp inside the breakpoints, none at the ends of t_span
        model.window = (a if a == t0 else np.nextafter(a, np.inf), b if last else np.nextafter(b, -np.inf))
        model._key = None
        if t_eval is not None:
            te_seg = t_eval[(t_eval >= a) & ((t_eval <= b) if last else (t_eval < b))]
        try:
            # dense output rather than t_eval, so that the exact end state seeds the next piece
            sol = solve_ivp(
                model.rhs, (a, b), y_start, method=integrator, rtol=rtol, atol=atol,
                max_step=np.inf if max_step is None else float(max_step), events=funs,
                dense_output=te_seg is not None,
            )
        except _Abort as exc:
            sol_status, sol_message = -1, str(exc)
            break
        nfev += int(sol.nfev)
        if te_seg is None:
            T_seg, Y_seg = np.asarray(sol.t, float), np.asarray(sol.y, float).T
            if seg_t and T_seg.size:  # the start repeats the previous end
                T_seg, Y_seg = T_seg[1:], Y_seg[1:]
        else:
            T_seg = te_seg[te_seg <= sol.t[-1]]
            Y_seg = sol.sol(T_seg).T if T_seg.size else np.zeros((0, y0.size))
        seg_t.append(T_seg)
        seg_y.append(Y_seg)
        for k in range(len(funs)):
            for te, ye in zip(sol.t_events[k], sol.y_events[k]):
                if te > a or a == t0:  # a root exactly at a restart was found in the last piece
                    t_events[k].append((float(te), model.window))
                    y_events[k].append(np.asarray(ye, float))
        if sol.status != 0:
            sol_status, sol_message = sol.status, sol.message
            break
        y_start = sol.y[:, -1]
        if not last:
            # a torque jump at the breakpoint can carry an event function across zero with no
            # root inside either piece: compare its two sides here
            g_left = np.array([f(b, y_start) for f in funs])
            model.window, model._key = (np.nextafter(b, np.inf), np.inf), None
            g_right = np.array([f(b, y_start) for f in funs])
            jumped = False
            for k, f in enumerate(funs):
                down = g_left[k] > 0 >= g_right[k]
                up = g_left[k] < 0 <= g_right[k]
                if (f.direction < 0 and down) or (f.direction > 0 and up) or (f.direction == 0 and (down or up)):
                    t_events[k].append((float(b), model.window))
                    y_events[k].append(np.array(y_start))
                    jumped = jumped or f.terminal
            if jumped:
                break

    # --- events in time order; the solver lists them per function
    found = []
    for k, (fun, kind, i) in enumerate(specs):
        for (te, window), ye in zip(t_events[k], y_events[k]):
            if te <= t0 and kind in ("slack", "outside_frame", "singular"):
                continue  # a root at the start itself is not a crossing
            found.append((te, k, ye, window))
    found.sort(key=lambda e: e[0])
    terminal_y = None
    for te, k, ye, window in found:
        _, kind, i = specs[k]
        model.window, model._key = window, None  # the torque as the piece that found the root saw it
        value = float(specs[k][0](te, ye))
        if kind in ("tension_max", "tension_min"):
            tension = model.eval(te, ye)[4][i]
            # solve_ivp does not say which way a direction-0 event crossed: look just after it
            # (after a jump too, where the tension at te is already the far side's)
            later = _tension_after(model, te, ye, i)
            if kind == "tension_max":
                entering = later > robot.tension_max[i] + tol
            else:
                entering = later < robot.tension_min[i] - tol
            record(te, kind if entering else kind + "_end", i, tension)
        else:
            if kind == "slack":
                value = model.eval(te, ye)[4][i]
            record(te, kind, i, value)
            if specs[k][0].terminal:
                status = kind
                terminal_y = (te, ye)
                break

    if sol_status == -1:
        status, message = "failed", f"integrator failed: {sol_message}"
    elif status is None:
        limit_kinds = {"tension_max", "tension_min"}
        status = "tension_limit" if any(e["kind"] in limit_kinds for e in events) else "ok"
        message = "reached the end of the time span" + (
            "; tensions left their limits (see events)" if status == "tension_limit" else "")
    else:
        ev = events[-1]
        message = f"{ev['kind'].replace('_', ' ')} at t = {ev['time']:.9g} s" + (
            f", cable {ev['cable']}" if ev["cable"] is not None else "")

    T = np.concatenate(seg_t) if seg_t else np.zeros(0)
    Y = np.vstack(seg_y) if seg_y else np.zeros((0, y0.size))
    if terminal_y is not None:
        te, ye = terminal_y
        keep = T < te
        T, Y = T[keep], Y[keep]
        T = np.append(T, te)
        Y = np.vstack([Y, ye[None, :]]) if Y.size else ye[None, :]
    if T.size == 0:
        T, Y = np.array([t0]), y0[None, :]
    return _finish(robot, model, T, Y, status, message, events, nfev)


def initial_pose_size(robot: Robot, pose) -> int:
    """Accepted size of an initial pose: ``n`` or ``d`` (a position with reference orientation)."""
    size = np.asarray(pose).size
    return robot.d if size == robot.d else robot.n


def _tension_after(model: _Model, te, ye, i) -> float:
    """Tension of cable i a short step after te, by one explicit step (only the sign matters)."""
    f = model.rhs(te, ye)
    h = 1e-7 * max(1.0, abs(te))
    y2 = ye + h * f
    return float(model.eval(te + h, y2)[4][i])


def _finish(robot, model, T, Y, status, message, events, nfev) -> SimulationResult:
    K, n, m = T.size, robot.n, robot.m
    model.window = (-np.inf, np.inf)
    model._key = None
    pose = np.empty((K, n))
    twist = np.empty((K, n))
    acc = np.empty((K, n))
    ten = np.empty((K, m))
    tor = np.empty((K, m))
    for k in range(K):
        try:
            with np.errstate(all="ignore"):
                p, w, c, a, tau = model.eval(T[k], Y[k])
        except _Abort:
            p, w = _unpack(robot, Y[k])
            c = a = tau = np.full(max(n, m), np.nan)
        pose[k], twist[k] = p, w
        acc[k], ten[k], tor[k] = a[:n], tau[:m], c[:m]
    return SimulationResult(T, pose, twist, acc, ten, tor, status, events, message, nfev)


# ---------------------------------------------------------------------------- law verification
class FeedForwardTorque:
    """Motor torques by inverse dynamics at the law's own state at time ``t``.

    ``torque(t)`` solves the inverse dynamics of the desired state at ``t`` (one small LP for the
    LP-based methods), so the integrator sees the exact open-loop input of the thesis (torques as
    a function of time) wherever it steps; no interpolation error enters the comparison.

    Parameters
    ----------
    robot, path, law
        As :func:`verify_law`.
    method, objective, solver
        Passed to :func:`cdpr.tensions.inverse_dynamics`.
    orientation : optional
        Fixed platform orientation (:func:`cdpr.trajectory.law_states`).
    """

    def __init__(self, robot, path, law, method="thesis", objective="min-sum", solver=None, orientation=None):
        self.robot, self.path, self.law, self.orientation = robot, path, law, orientation
        self.method, self.objective, self.solver = method, objective, solver
        self.calls = 0
        self._cache: dict[float, np.ndarray] = {}

    def __call__(self, t) -> np.ndarray:
        from .tensions import inverse_dynamics

        t = float(t)
        hit = self._cache.get(t)
        if hit is not None:
            return hit
        q, v, a = law_states(self.robot, self.path, self.law, [t], self.orientation)
        r = inverse_dynamics(self.robot, q, v, a, method=self.method, objective=self.objective, solver=self.solver)
        self.calls += 1
        c = np.array(r.torque[0], dtype=float)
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
        Arc length along the path, the obtained one projected on the path [m].
    desired_speed, obtained_speed : ndarray, shape (K,)
        Speed along the path [m/s] (fig. 36).
    desired_accel, obtained_accel : ndarray, shape (K,)
        Acceleration along the path [m/s^2] (fig. 34).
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
        ``'torque_limit'``) of the first sample that has one; otherwise the simulation's status.
    message : str
    inverse_status : ndarray of str, shape (K,)
        Inverse-dynamics status at each comparison time.
    simulation : SimulationResult or None
        The forward run. Where inverse dynamics finds no torques (an infeasible law) the run ends
        at the last comparison time before, and the obtained arrays hold NaN after it; ``None``
        when there are no torques from the start.
    torque_input : str
        How the torques were fed to the simulation (:data:`TORQUE_INPUTS`).
    """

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
        from .plotting import plot_path_obtained, plot_tracking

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
) -> LawVerification:
    r"""Check by forward simulation that the torques of inverse dynamics make the robot follow a law.

    The experiment of thesis sec. 4.5: inverse dynamics along the law gives the motor torques as a
    function of time (fig. 32); they are applied open loop to the full model from the law's initial
    state (rest at ``path.start``, reference orientation), and desired and obtained position,
    speed, acceleration and tensions are compared (figs 34-42).

    Parameters
    ----------
    robot : Robot
    path : cdpr.trajectory.StraightPath
        Straight path in the robot's space [m]; the platform does not rotate along it.
    law : cdpr.trajectory.MotionLaw
        Motion law along the path; its ``length`` should equal ``path.length``.
    method, objective, solver : str
        Inverse dynamics options (:func:`cdpr.tensions.inverse_dynamics`).
    orientation : float or array_like, shape (r,), optional
        Fixed orientation of a rigid platform along the path [rad]; reference by default.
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
        inverse-dynamics LP), rtol 1e-10 gives 2.5e-8 m for 150. An ``atol`` of 1e-14 gains little
        (2e-10 m there) and doubles the evaluations on rigid bodies.

    Returns
    -------
    LawVerification
    """
    if torque_input not in TORQUE_INPUTS:
        raise ValueError(f"torque_input: expected one of {', '.join(TORQUE_INPUTS)}, got {torque_input!r}")
    if path.d != robot.d:
        raise ValueError(f"path: a {path.d}-dimensional path for a robot moving in {robot.d} dimensions")
    if abs(law.length - path.length) > 1e-9 * path.length:
        raise ValueError(f"law.length: {law.length:.12g} m differs from path.length = {path.length:.12g} m")
    from .tensions import inverse_dynamics

    T = law.duration
    K = 155 if samples is None else int(samples)
    if K < 2:
        raise ValueError(f"samples: need at least 2 comparison times, got {K}")
    t = np.linspace(0.0, T, K)
    q_des, v_des, a_des = law_states(robot, path, law, t, orientation)
    inv = inverse_dynamics(robot, q_des, v_des, a_des, method=method, objective=objective, solver=solver)
    inv_status = np.asarray(inv.status).astype(str)
    d, m = robot.d, robot.m
    s_des, sp_des, ac_des = (np.asarray(x, float) for x in law.evaluate(t))

    def build(sim, status, message, obtained):
        qo, vo, ao, to = obtained
        u = path.direction
        with np.errstate(invalid="ignore"):
            pos_err = np.linalg.norm(qo[:, :d] - q_des[:, :d], axis=1)
            sp_err = np.linalg.norm(vo - v_des, axis=1)
            ac_err = np.linalg.norm(ao - a_des, axis=1)
            ori_err = _orientation_errors(robot, q_des, qo)
            ten_err = np.abs(to - inv.tension)

        def mx(x):
            return float(np.nanmax(x)) if np.any(np.isfinite(x)) else float("nan")

        return LawVerification(
            time=t,
            desired_position=q_des[:, :d], obtained_position=qo[:, :d],
            desired_s=s_des, obtained_s=(qo[:, :d] - path.start) @ u,
            desired_speed=sp_des, obtained_speed=vo[:, :d] @ u,
            desired_accel=ac_des, obtained_accel=ao[:, :d] @ u,
            desired_tension=np.asarray(inv.tension, float), obtained_tension=to,
            torque=np.asarray(inv.torque, float),
            max_position_error=mx(pos_err), max_speed_error=mx(sp_err), max_accel_error=mx(ac_err),
            max_orientation_error=mx(ori_err), max_tension_error=mx(ten_err),
            min_tension=float(np.nanmin(to)) if np.any(np.isfinite(to)) else float("nan"),
            max_tension=mx(to),
            events=[] if sim is None else list(sim.events),
            status=status, message=message, inverse_status=inv_status, simulation=sim,
            torque_input=torque_input,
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
    else:
        Ns = 2001 if spline_samples is None else int(spline_samples)
        ts = np.linspace(0.0, T, Ns)
        qs, vs, as_ = law_states(robot, path, law, ts, orientation)
        rs = inverse_dynamics(robot, qs, vs, as_, method=method, objective=objective, solver=solver)
        torque = SplineTorque(ts, rs.torque)
    sim = simulate(robot, q_des[0], v_des[0], torque, (0.0, t_end), t_eval=t[t <= t_end], rtol=rtol, atol=atol,
                   breakpoints=getattr(law, "breakpoints", ()))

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
        message = f"inverse dynamics: {inv_status[k]} from t = {t[k]:.6g} s; simulation"
        message += f" (stopped at {t_end:.6g} s): " if t_end < T else ": "
        message += sim.message
    return build(sim, status, message, (qo, vo, ao, to))


def _orientation_errors(robot: Robot, q_des: np.ndarray, q_obt: np.ndarray) -> np.ndarray:
    K = q_des.shape[0]
    if not robot.is_rigid:
        return np.zeros(K)
    if robot.d == 2:
        return np.abs(np.angle(np.exp(1j * (q_obt[:, 2] - q_des[:, 2]))))
    out = np.full(K, np.nan)
    for k in range(K):
        if np.all(np.isfinite(q_obt[k])):
            Rd = _kin.split_pose(robot, q_des[k])[1]
            Ro = _kin.split_pose(robot, q_obt[k])[1]
            c = 0.5 * (np.trace(Rd.T @ Ro) - 1.0)
            # arccos loses half the digits near zero: take the angle from the skew part too
            skew = Rd.T @ Ro - Ro.T @ Rd
            sn = 0.5 * np.linalg.norm([skew[2, 1], skew[0, 2], skew[1, 0]])
            out[k] = float(np.arctan2(sn, c))
    return out
