r"""Forward dynamics of the whole machine (replaces the thesis's Simulink model, fig. 33).

:func:`simulate` integrates the full model — platform plus drum inertias, rigid massless cables,
:func:`cdpr.dynamics.platform_acceleration` — with :func:`scipy.integrate.solve_ivp` at tight
tolerances, and reports pose, twist, acceleration and the tension each cable actually carries
(:func:`cdpr.dynamics.tensions_from_torques`). Rigid cables can only pull, so a cable whose tension
reaches zero ends the run (status ``'slack'``): past that instant the rigid-cable model would pull
with a negative tension, which no cable does. A pose leaving the frame or becoming singular ends
the run too. Leaving ``[tension_min, tension_max]`` while still taut is recorded as an event but
does not stop the run (the model stays valid; the run's status becomes ``'tension_limit'``).

State layout. Points: ``(p, v)``. Planar bodies: ``(p, phi, v, omega)``. Spatial bodies:
``(p, q, v, omega)`` with ``q`` a unit quaternion ``(x, y, z, w)`` and ``omega`` the angular
velocity in the world frame, ``q_dot = 1/2 (omega, 0) * q``; the quaternion is normalised whenever
it is read, and poses are reported with the rotation vector (:func:`cdpr.kinematics.split_pose`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import dynamics as _dyn
from .. import kinematics as _kin
from ..robot import Robot
from .._repr import result_repr

__all__ = ["simulate", "SimulationResult", "STATUSES", "TORQUE_INPUTS"]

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

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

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
