r"""Forward dynamics of the whole machine (replaces the thesis's Simulink model, fig. 33).

:func:`simulate` integrates the full model — platform plus drum inertias, rigid massless cables,
:func:`cdpr.dynamics.platform_acceleration` — with :func:`scipy.integrate.solve_ivp` at tight
tolerances, and reports pose, twist, acceleration and the tension each cable actually carries
(:func:`cdpr.dynamics.tensions_from_torques`). Rigid cables can only pull, so a cable whose tension
reaches zero ends the run (status ``'slack'``): past that instant the rigid-cable model would pull
with a negative tension, which no cable does. A cable whose lower limit is 0 N (as imported CASPR
models have) is slack only below ``-tension_tol``: resting on its limit, to rounding, it is taut.
A pose leaving the frame or becoming singular ends the run too. Leaving ``[tension_min,
tension_max]`` while still taut is recorded as an event but does not stop the run (the model stays
valid; the run's status becomes ``'tension_limit'``).

With friction in the drive trains the drum equations carry ``f_v omega + f_c sign(omega)``, and
each drum with Coulomb friction slips or sticks (:mod:`._friction`): a drum whose speed reaches zero
while the net torque on it is inside the Coulomb band stays stuck, holding its cable's length,
until its static friction torque reaches the band's edge. Each change is an event (``'stick'``,
``'reversal'``, ``'breakaway'``) and the integration restarts there; stuck drums that lock the
platform (statically indeterminate with rigid cables) end the run with status ``'stuck'``.

The run is put together from focused parts: the input checks here, the state vector
(:mod:`._state`: positions, the planar angle or a unit quaternion through scipy's ``Rotation``,
velocities), the equations (:mod:`._model`), the piecewise integration between breakpoints
(:func:`_integrate`, whose Runge-Kutta solver tells a batching torque signal the stage times of
each step, :func:`_batched_method`) and the events (:mod:`._events`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import kinematics as _kin
from ..robot import Robot
from .._repr import result_repr
from ._events import Events
from ._friction import Locked as _Locked
from ._friction import initial_state as _initial_friction
from ._friction import transition as _transition
from ._model import MachineModel as _Model
from ._model import ModelAbort as _Abort
from ._state import pack as _pack
from ._state import pose_rate as _pose_rate
from ._state import unpack as _unpack

__all__ = ["simulate", "SimulationResult", "STATUSES", "TORQUE_INPUTS"]

#: Values of :attr:`SimulationResult.status`.
STATUSES = ("ok", "tension_limit", "slack", "outside_frame", "singular", "stuck", "failed")
#: How :func:`verify_law` turns inverse dynamics into a torque signal.
TORQUE_INPUTS = ("feedforward", "spline")


# ---------------------------------------------------------------------------- input checks
def _as_vector(name: str, value, size: int, unit: str) -> np.ndarray:
    v = np.asarray(value, dtype=float).reshape(-1)
    if v.size != size:
        raise ValueError(f"{name}: expected {size} values [{unit}], got {v.size}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: non-finite value {v.tolist()} {unit}")
    return v


def initial_pose_size(robot: Robot, pose) -> int:
    """Accepted size of an initial pose: ``n`` or ``d`` (a position with reference orientation)."""
    size = np.asarray(pose).size
    return robot.d if size == robot.d else robot.n


@dataclass(frozen=True)
class _Inputs:
    """The checked inputs of a run."""

    t0: float
    t1: float
    pose0: np.ndarray
    twist0: np.ndarray
    tension_tol: float
    t_eval: np.ndarray | None
    cuts: tuple


def _check_inputs(robot, initial_pose, initial_twist, torque, t_span, t_eval, tension_tol, breakpoints) -> _Inputs:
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
    cuts = tuple(sorted(float(b) for b in np.atleast_1d(np.asarray(breakpoints, dtype=float)) if t0 < b < t1))
    return _Inputs(t0, t1, pose0, twist0, tol, t_eval, cuts)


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
        except (to root-finding accuracy) at a terminal ``'slack'`` event, and down to
        ``-tension_tol`` for a cable whose ``tension_min`` is below ``tension_tol`` (0 N).
    torque : ndarray, shape (K, m)
        Motor torques applied [N m].
    status : str
        One of :data:`STATUSES`: ``'ok'`` (ran to the end, tensions inside their limits),
        ``'tension_limit'`` (ran to the end, but some tension left ``[tension_min, tension_max]``),
        ``'slack'``, ``'outside_frame'``, ``'singular'`` (ended early at the event), ``'stuck'``
        (stuck drums lock the platform: friction only) or ``'failed'`` (the integrator gave up or
        the dynamics became non-finite).
    events : list of dict
        Each ``{'time': s, 'cable': name or None, 'kind': str, 'value': float}``; kinds are
        ``'slack'`` (value: tension, N), ``'tension_max'`` / ``'tension_max_end'`` (entering /
        leaving the region above ``tension_max``), ``'tension_min'`` / ``'tension_min_end'``
        (below ``tension_min``), ``'outside_frame'`` and ``'singular'`` (value: margin); with
        friction ``'stick'`` (value: the static friction torque, N m), ``'reversal'`` and
        ``'breakaway'`` (value: the new direction, +1 reeling in or -1) and ``'stuck'``.
    message : str
        What happened, in words.
    nfev : int
        Right-hand-side evaluations the integrator made (a cost measure).
    friction_torque : ndarray, shape (K, m)
        Friction torque in each drum equation [N m]: ``f_v omega + f_c sign(omega)`` while the
        drum slips, the static torque while it is stuck; zeros for a robot without friction.
    drum_speed : ndarray, shape (K, m)
        Drum angular velocities ``-J twist / r`` [rad/s], positive reeling in.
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
    friction_torque: np.ndarray | None = None
    drum_speed: np.ndarray | None = None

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


# ---------------------------------------------------------------------------- piecewise integration
@dataclass
class _Run:
    """What the integration of the pieces produced."""

    times: list = field(default_factory=list)     # output times per piece
    states: list = field(default_factory=list)    # output states per piece
    roots: list = field(default_factory=list)     # (time, event index, state, torque window, friction state)
    failure: str | None = None                    # the integrator's or the model's message
    nfev: int = 0
    modes: list = field(default_factory=list)     # friction state (sign, stuck) per piece of output
    changes: list = field(default_factory=list)   # (time, kind, cable index, value) of friction events
    locked: tuple | None = None                   # (time, state, cable index, message): status 'stuck'


_RK_METHODS = ("RK23", "RK45", "DOP853")


def _batched_method(name: str, model: _Model):
    """The :func:`solve_ivp` method ``name``, for a torque signal that batches
    (:attr:`MachineModel.batched`) a subclass of scipy's Runge-Kutta solver of that name that
    tells the model the times of a step's stages (and the dense output's extra stages) before it
    evaluates them, so that their torques are computed together. The steps, and so the
    solution, are those of the scipy method: only the order of the torque evaluations changes."""
    if not model.batched or name not in _RK_METHODS:
        return name
    from scipy import integrate

    base = getattr(integrate, name)
    # the step control of scipy's Runge-Kutta solvers (scipy.integrate._ivp.rk, private: a
    # prediction that misses only costs a batch, the values are computed when asked for anyway)
    rk = getattr(getattr(integrate, "_ivp", None), "rk", None)
    min_factor, safety = getattr(rk, "MIN_FACTOR", 0.2), getattr(rk, "SAFETY", 0.9)

    def rms(x):
        return float(np.linalg.norm(x)) / x.size ** 0.5

    def quietly(fetch):
        def run(*args):
            try:
                fetch(*args)
            except AttributeError:  # a solver without the attributes read here: no prediction
                pass
        return run

    class Batched(base):
        def __init__(self, fun, t0, y0, t_bound, **options):
            seen = []

            def first(t, y):
                f = fun(t, y)
                if len(seen) < 2:
                    seen.append(f)
                    if len(seen) == 1 and options.get("first_step") is None:
                        self._fetch_initial(t, y, f)
                return f

            super().__init__(first, t0, y0, t_bound, **options)

        @quietly
        def _fetch_initial(self, t0, y0, f0):
            """The second evaluation of scipy's ``select_initial_step`` (at ``t0 + h0``) and the
            stages of the first step for the step sizes it can choose without that evaluation
            (100 h0, the whole interval), in one batch."""
            interval = abs(self.t_bound - t0)
            if interval == 0.0:
                return
            scale = self.atol + np.abs(y0) * self.rtol
            d0, d1 = rms(y0 / scale), rms(f0 / scale)
            h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
            h0 = min(h0, interval)
            times = [t0 + h0 * self.direction]
            for h_abs in {min(100 * h0, interval, self.max_step), min(interval, self.max_step)}:
                t_new = t0 + h_abs * self.direction
                if self.direction * (t_new - self.t_bound) > 0:
                    t_new = self.t_bound
                times += self._stage_times(t0, t_new - t0)
            model.prefetch(times)

        def _stage_times(self, t, h):
            times = [t + c * h for c in self.C[1:]]
            times.append(t + h)
            times.extend(t + c * h for c in getattr(self, "C_EXTRA", ()))
            return times

        def _step_impl(self):
            self._fetch_step()
            return super()._step_impl()

        @quietly
        def _fetch_step(self):
            # the step scipy's RungeKutta._step_impl tries first: h_abs clipped, t_new clipped
            t = self.t
            min_step = 10 * np.abs(np.nextafter(t, self.direction * np.inf) - t)
            if self.h_abs > self.max_step:
                h_abs = self.max_step
            elif self.h_abs < min_step:
                h_abs = min_step
            else:
                h_abs = self.h_abs
            self._fetch(t, h_abs)

        def _fetch(self, t, h_abs):
            t_new = t + h_abs * self.direction
            if self.direction * (t_new - self.t_bound) > 0:
                t_new = self.t_bound
            h = t_new - t
            if h != 0 and np.isfinite(h):
                model.prefetch(self._stage_times(t, h))

        def _estimate_error_norm(self, K, h, scale):
            err = super()._estimate_error_norm(K, h, scale)
            if not err < 1 and np.isfinite(err) and err > 0:  # a rejected step: the retry's
                quietly(self._fetch)(self.t, np.abs(h) * max(min_factor, safety * err ** self.error_exponent))
            return err

    Batched.__name__ = Batched.__qualname__ = f"Batched{name}"
    return Batched


def _integrate(model: _Model, events: Events, y0, inp: _Inputs, options: dict) -> _Run:
    """Integrate from ``y0`` piece by piece between the breakpoints, each piece from the exact
    end state of the last; stops at a terminal event, a failure or the end of the time span."""
    from scipy.integrate import solve_ivp

    t0, t1, t_eval = inp.t0, inp.t1, inp.t_eval
    edges = [t0, *inp.cuts, t1]
    run = _Run()
    y_start = y0
    funs = events.functions
    friction = [k for k, spec in enumerate(events.specs) if spec[1] == "friction"]
    options = dict(options, method=_batched_method(options["method"], model))
    # each piece starts by reading the torque one ulp inside its start
    model.prefetch([t0] + [np.nextafter(a, np.inf) for a in edges[1:-1]], clamp=False)
    for a, b in zip(edges[:-1], edges[1:]):
        last = b == t1
        # one ulp inside the breakpoints, none at the ends of t_span
        model.set_window(a if a == t0 else np.nextafter(a, np.inf), b if last else np.nextafter(b, -np.inf))
        window = model.window
        start = a
        while True:  # sub-pieces between changes of the drums' friction state
            te_seg = None
            if t_eval is not None:
                te_seg = t_eval[((t_eval >= a) if start == a else (t_eval > start)) & ((t_eval <= b) if last else (t_eval < b))]
            try:
                # dense output rather than t_eval, so that the exact end state seeds the next piece
                sol = solve_ivp(model.rhs, (start, b), y_start, events=funs, dense_output=te_seg is not None, **options)
            except _Abort as exc:
                run.failure = str(exc)
                return run
            run.nfev += int(sol.nfev)
            if te_seg is None:
                T_seg, Y_seg = np.asarray(sol.t, float), np.asarray(sol.y, float).T
                if run.times and T_seg.size:  # the start repeats the previous end
                    T_seg, Y_seg = T_seg[1:], Y_seg[1:]
            else:
                T_seg = te_seg[te_seg <= sol.t[-1]]
                Y_seg = sol.sol(T_seg).T if T_seg.size else np.zeros((0, y0.size))
            run.times.append(T_seg)
            run.states.append(Y_seg)
            run.modes.append((model.sign.copy(), model.stuck.copy()))
            for k in range(len(funs)):
                if k in friction:
                    continue
                for te, ye in zip(sol.t_events[k], sol.y_events[k]):
                    if te > start or start == t0:  # a root exactly at a restart was found in the last piece
                        run.roots.append((float(te), k, np.asarray(ye, float), window,
                                          (model.sign.copy(), model.stuck.copy())))
            if sol.status == 1 and friction:
                tend = float(sol.t[-1])
                hit = [k for k in friction if len(sol.t_events[k]) and sol.t_events[k][-1] == tend]
                other = [k for k in range(len(funs)) if k not in friction and funs[k].terminal
                         and len(sol.t_events[k]) and sol.t_events[k][-1] <= tend]
                if hit and not other:
                    ye = np.asarray(sol.y_events[hit[0]][-1], float)
                    if not _change_friction(model, events, run, tend, ye, events.specs[hit[0]][2]):
                        return run
                    start, y_start = tend, ye
                    continue
            break
        if sol.status != 0:
            if sol.status < 0:
                run.failure = sol.message
            break
        y_start = sol.y[:, -1]
        if not last:
            # a torque jump at the breakpoint can carry an event function across zero with no
            # root inside either piece: compare its two sides here
            right = (np.nextafter(b, np.inf), np.inf)
            crossed = events.jumped(b, y_start, window, right)
            for k in crossed:
                if k in friction:
                    if not _change_friction(model, events, run, float(b), np.array(y_start), events.specs[k][2]):
                        return run
                else:
                    run.roots.append((float(b), k, np.array(y_start), right, (model.sign.copy(), model.stuck.copy())))
            if any(funs[k].terminal and k not in friction for k in crossed):
                break
    return run


def _change_friction(model, events, run, t, y, i) -> bool:
    """Move drum ``i`` to its next friction state at ``(t, y)``; False when the platform locks."""
    try:
        _, _, kind, value = _transition(model, t, y, i)
    except _Locked as exc:
        run.locked = (t, y, i, str(exc))
        return False
    run.changes.append((t, kind, i, value))
    return True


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
        A cable is slack when its tension falls to zero, or, for a cable whose ``tension_min``
        is below ``tension_tol`` (such as 0 N), when it falls below ``tension_min - tension_tol``:
        a cable resting on a lower limit of 0 N is not slack.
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
    inp = _check_inputs(robot, initial_pose, initial_twist, torque, t_span, t_eval, tension_tol, breakpoints)
    model = _Model(robot, torque)
    events = Events(robot, model, inp.tension_tol)
    y0 = _pack(robot, inp.pose0, inp.twist0)
    if model.friction:
        with np.errstate(all="ignore"):
            regular = _kin.pose_status(robot, inp.pose0) == "ok"
        if regular:
            try:
                model.set_friction_state(*_initial_friction(model, inp.t0, y0))
            except _Locked as exc:
                events.record(inp.t0, "stuck", None, 0.0)
                return _finish(robot, model, np.array([inp.t0]), y0[None, :], "stuck", str(exc), events.events, 0)
    start = events.initial(inp.t0, inp.pose0, y0)
    if start is not None:
        status, message, nfev = start
        return _finish(robot, model, np.array([inp.t0]), y0[None, :], status, message, events.events, nfev)

    options = dict(method=integrator, rtol=rtol, atol=atol, max_step=np.inf if max_step is None else float(max_step))
    run = _integrate(model, events, y0, inp, options)
    terminal = events.resolve(run.roots, inp.t0)
    if run.locked is not None and (terminal is None or terminal[1] > run.locked[0]):
        tl, yl, il, text = run.locked
        if terminal is not None:  # resolve recorded a later terminal event: drop it
            events.events.pop()
        events.record(tl, "stuck", il, 0.0)
        terminal = ("stuck", tl, yl)
    if run.changes:
        tend = terminal[1] if terminal is not None else np.inf
        last = events.events.pop() if terminal is not None else None
        for t, kind, i, value in run.changes:
            if t <= tend:
                events.record(t, kind, i, value)
        events.events.sort(key=lambda e: e["time"])
        if last is not None:
            events.events.append(last)
    status, message = events.summary(terminal, run.failure)
    if run.locked is not None and status == "stuck":
        message = f"{message}: {run.locked[3]}"

    T = np.concatenate(run.times) if run.times else np.zeros(0)
    Y = np.vstack(run.states) if run.states else np.zeros((0, y0.size))
    modes = [k for k, t in enumerate(run.times) for _ in range(t.size)]
    if terminal is not None:
        _, te, ye = terminal
        keep = T < te
        T = np.append(T[keep], te)
        Y = np.vstack([Y[keep], ye[None, :]])
        modes = [k for k, kp in zip(modes, keep) if kp] + [len(run.modes) - 1]
    if T.size == 0:
        T, Y = np.array([inp.t0]), y0[None, :]
        modes = [0] if run.modes else []
    states = [run.modes[k] for k in modes] if run.modes else None
    return _finish(robot, model, T, Y, status, message, events.events, run.nfev, states)


def _finish(robot, model, T, Y, status, message, events, nfev, states=None) -> SimulationResult:
    """The result at the output times: every quantity from the model at the full torque window
    (and, with friction, in the friction state of each output time)."""
    K, n, m = T.size, robot.n, robot.m
    model.set_window()
    pose = np.empty((K, n))
    twist = np.empty((K, n))
    acc = np.empty((K, n))
    ten = np.empty((K, m))
    tor = np.empty((K, m))
    fric = np.zeros((K, m))
    omega = np.empty((K, m))
    for k in range(K):
        if model.friction and states is not None:
            model.set_friction_state(*states[k])
        try:
            with np.errstate(all="ignore"):
                p, w, c, a, tau, f, om = model.eval(T[k], Y[k])
        except _Abort:
            p, w = _unpack(robot, Y[k])
            c = a = tau = f = om = np.full(max(n, m), np.nan)
        pose[k], twist[k] = p, w
        acc[k], ten[k], tor[k], fric[k], omega[k] = a[:n], tau[:m], c[:m], f[:m], om[:m]
    return SimulationResult(T, pose, twist, acc, ten, tor, status, events, message, nfev, fric, omega)
