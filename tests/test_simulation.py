"""Forward simulation and the sec. 4.5 law verification, checked against independent computations.

The torques for most tests come from a smooth tension distribution written here, not from
``cdpr.tensions``: ``tau = S^+ w + lam (I - S^+ S) 1`` along a prescribed motion, with ``lam`` a
constant large enough to keep every cable taut. Those torques make the robot follow the motion
exactly, so the simulation must reproduce it, and the tension it reports must be the prescribed
one; that also tells where a cable goes slack when ``lam`` is made to fall.
"""

import json

import numpy as np
import pytest
from scipy.integrate import simpson
from scipy.optimize import brentq

from cdpr import dynamics as dyn
from cdpr import kinematics as kin
from cdpr.robot import Robot
from cdpr.robot_file import default_robot
from cdpr.simulation import LawVerification, SimulationResult, simulate, verify_law
from cdpr.trajectory import law_states
from cdpr.trajectory import StraightPath, make_law


# ---------------------------------------------------------------------------- robots and motions
def random_robot(motion: str, rng, gravity: bool = False, **limits) -> Robot:
    """A perturbed symmetric design: near its centre ``1`` is almost in the null space of ``S``,
    so the smooth distribution above keeps every cable taut."""
    A = 2.0
    if motion in ("2T", "1R2T"):
        corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float)
        b = np.array([0.25, 0.12])
    else:
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
        b = np.array([0.3, 0.18, 0.1])
    m, d = corners.shape
    anchors = A * corners * (1 + 0.05 * rng.uniform(-1, 1, size=(m, d))) + A
    rigid = motion in ("1R2T", "3R3T")
    kw = {}
    if rigid:
        kw["attachments"] = corners * b * (1 + 0.05 * rng.uniform(-1, 1, size=(m, d)))
        kw["inertia"] = 0.02 if d == 2 else np.diag([0.02, 0.03, 0.025]) + 0.002 * np.ones((3, 3))
    g = None
    if gravity:
        g = np.zeros(d)
        g[-1] = -9.81
    return Robot(
        motion=motion, anchors=anchors, mass=rng.uniform(0.5, 2.0),
        drum_radius=rng.uniform(0.03, 0.1, m), drum_inertia=rng.uniform(1e-4, 1e-3, m),
        tension_min=limits.get("tension_min", 0.0), tension_max=limits.get("tension_max", 1e4),
        torque_max=1e4, gravity=g, **kw,
    )


class Motion:
    """Straight-line law plus (rigid bodies) a rotation about a fixed axis by a poly5 angle."""

    def __init__(self, robot, path, law, axis=None, angle=0.0):
        self.robot, self.path, self.law = robot, path, law
        self.angle = angle
        self.axis = None if axis is None else np.asarray(axis, float) / np.linalg.norm(axis)
        self.rot = make_law("poly5", duration=law.duration, length=1.0)

    def state(self, t):
        q, v, a = (x[0] for x in law_states(self.robot, self.path, self.law, [t]))
        if self.robot.is_rigid and self.angle:
            phi, dphi, ddphi = (self.angle * x for x in self.rot.evaluate(t))
            d = self.robot.d
            if d == 2:
                q[2], v[2], a[2] = phi, dphi, ddphi
            else:  # a fixed axis: omega = axis dphi and alpha = axis ddphi in the world frame
                q[3:], v[3:], a[3:] = self.axis * phi, self.axis * dphi, self.axis * ddphi
        return q, v, a


class SmoothTorque:
    """Torques of the smooth distribution along a motion; ``lam(t)`` scales the null-space part."""

    def __init__(self, motion, lam):
        self.motion, self.lam = motion, lam
        self.robot = motion.robot

    def tension(self, t):
        q, v, a = self.motion.state(t)
        S = kin.structure_matrix(self.robot, q)
        P = np.linalg.pinv(S)
        w = dyn.required_wrench(self.robot, q, v, a)
        return P @ w + self.lam(t) * (np.eye(self.robot.m) - P @ S) @ np.ones(self.robot.m)

    def __call__(self, t):
        q, v, a = self.motion.state(t)
        return dyn.torques_from_tensions(self.robot, q, v, a, self.tension(t))


def taut_lambda(motion, floor=0.5, samples=60):
    """Smallest constant lam giving tensions >= floor along the motion (None if impossible)."""
    robot = motion.robot
    worst = 0.0
    for t in np.linspace(0, motion.law.duration, samples):
        q, v, a = motion.state(t)
        S = kin.structure_matrix(robot, q)
        P = np.linalg.pinv(S)
        tp = P @ dyn.required_wrench(robot, q, v, a)
        nv = (np.eye(robot.m) - P @ S) @ np.ones(robot.m)
        if nv.min() <= 0.05:
            return None
        worst = max(worst, float(np.max((floor - tp) / nv)))
    return worst


def random_motion(motion_type, seed, gravity=False, law="poly5", rotate=True):
    rng = np.random.default_rng(seed)
    robot = random_robot(motion_type, rng, gravity=gravity)
    centre = 0.5 * (robot.frame_min + robot.frame_max)
    start = centre + rng.uniform(-0.25, 0.25, robot.d)
    end = centre + rng.uniform(-0.25, 0.25, robot.d)
    path = StraightPath(start, end)
    T = rng.uniform(0.6, 1.2)
    kw = {"accel_fraction": rng.uniform(0.2, 0.5)} if law == "trapezoid" else {}
    lw = make_law(law, duration=T, length=path.length, **kw)
    axis = rng.normal(size=3) if robot.d == 3 else None
    mo = Motion(robot, path, lw, axis=axis, angle=rng.uniform(0.05, 0.12) if rotate else 0.0)
    lam = taut_lambda(mo)
    assert lam is not None, "test design: the smooth distribution cannot keep the cables taut"
    return mo, lam


def desired(motion, times):
    return [np.array(x) for x in zip(*(motion.state(t) for t in times))]


# ---------------------------------------------------------------------------- inverse then forward
CASES = [
    ("2T", 1, False, "poly5"),
    ("2T", 2, True, "trapezoid"),
    ("1R2T", 3, False, "poly5"),
    ("1R2T", 4, True, "trapezoid"),
    ("3T", 5, True, "poly5"),
    ("3T", 6, False, "trapezoid"),
    ("3R3T", 7, False, "poly5"),
    ("3R3T", 8, True, "poly5"),
    ("3R3T", 9, True, "trapezoid"),
]


@pytest.mark.parametrize("motion_type, seed, gravity, law", CASES)
def test_inverse_then_forward_reproduces_the_motion(motion_type, seed, gravity, law):
    mo, lam = random_motion(motion_type, seed, gravity=gravity, law=law)
    torque = SmoothTorque(mo, lambda t: lam)
    T = mo.law.duration
    t = np.linspace(0, T, 50)
    if law == "trapezoid":  # the acceleration jumps there: compare on either side only
        t = t[np.all([np.abs(t - x) > 1e-6 for x in _jumps(mo.law)], axis=0)]
    q0, v0, _ = mo.state(0.0)
    res = simulate(mo.robot, q0, v0, torque, (0, T), t_eval=t, breakpoints=getattr(mo.law, "breakpoints", ()))
    assert res.status == "ok", res.message
    np.testing.assert_allclose(res.time, t)
    q, v, a = desired(mo, t)
    d = mo.robot.d
    np.testing.assert_allclose(res.pose[:, :d], q[:, :d], atol=1e-8, rtol=0)
    np.testing.assert_allclose(res.twist, v, atol=1e-7, rtol=0)
    np.testing.assert_allclose(res.acceleration, a, atol=1e-6, rtol=0)
    if mo.robot.is_rigid:
        for k in range(t.size):
            Rd = kin.rotation_matrix(mo.robot, q[k])
            Ro = kin.rotation_matrix(mo.robot, res.pose[k])
            assert np.abs(Rd - Ro).max() < 1e-8
        assert np.abs(q[:, d:]).max() > 0.04  # the body did rotate
    tau = np.array([torque.tension(x) for x in t])
    np.testing.assert_allclose(res.tension, tau, atol=1e-6 * max(1.0, np.abs(tau).max()), rtol=0)
    np.testing.assert_allclose(res.torque, [torque(x) for x in t], rtol=0, atol=1e-14)
    assert res.events == []


def test_breakpoints_restart_the_integrator_at_the_jumps():
    mo, lam = random_motion("2T", 51, law="trapezoid")
    torque = SmoothTorque(mo, lambda t: lam)
    T = mo.law.duration
    t = np.linspace(0, T, 41)
    t = t[np.all([np.abs(t - x) > 1e-6 for x in _jumps(mo.law)], axis=0)]
    q0, v0, _ = mo.state(0.0)
    q, v, _ = desired(mo, t)
    runs = {}
    for key, bp in (("with", mo.law.breakpoints), ("without", ())):
        res = simulate(mo.robot, q0, v0, torque, (0, T), t_eval=t, breakpoints=bp)
        assert res.status == "ok"
        runs[key] = (res.nfev, np.abs(res.pose - q).max(), np.abs(res.twist - v).max())
    assert runs["with"][0] < runs["without"][0]
    assert runs["with"][1] < 1e-9 and runs["with"][2] < 1e-9
    # the output state at a breakpoint itself is continuous across the restart
    res = simulate(mo.robot, q0, v0, torque, (0, T), t_eval=[mo.law.breakpoints[0]], breakpoints=mo.law.breakpoints)
    np.testing.assert_allclose(res.pose[0], mo.state(mo.law.breakpoints[0])[0], atol=1e-9)


def _jumps(law):
    ta = law.accel_time
    return (0.0, ta, law.duration - ta, law.duration)


# ---------------------------------------------------------------------------- energy
@pytest.mark.parametrize("motion_type, seed, gravity", [("2T", 11, True), ("1R2T", 12, True), ("3T", 13, True),
                                                        ("3R3T", 14, True), ("1R2T", 15, False)])
def test_motor_work_equals_energy_change(motion_type, seed, gravity):
    """Work of the motors, integral of c . beta, equals the change of kinetic plus potential
    energy; torques here are not from any inverse dynamics, so the motion is whatever it is."""
    mo, lam = random_motion(motion_type, seed, gravity=gravity)
    robot = mo.robot
    base = SmoothTorque(mo, lambda t: lam)
    rng = np.random.default_rng(seed)
    c0 = base(0.0)  # holds the platform at rest (poly5 starts with zero acceleration)
    amp = 0.2 * np.abs(c0) * rng.uniform(0.5, 1, robot.m)
    w = rng.uniform(3, 9, robot.m)
    torque = lambda t: c0 + amp * np.sin(w * t)  # noqa: E731
    q0, v0, _ = mo.state(0.0)
    if robot.is_rigid:
        v0 = v0.copy()
        v0[robot.d:] = rng.uniform(-0.15, 0.15, robot.rotational_dof)  # start spinning
    T = mo.law.duration
    t = np.linspace(0, T, 601)
    res = simulate(robot, q0, v0, torque, (0, T), t_eval=t)
    t = res.time
    assert t.size > 300, res.message
    assert np.abs(res.pose[-1, : robot.d] - q0[: robot.d]).max() > 1e-3  # it did move
    power = np.array([res.torque[k] @ dyn.drum_speeds(robot, res.pose[k], res.twist[k]) for k in range(t.size)])
    work = simpson(power, x=t)
    ke = [dyn.kinetic_energy(robot, res.pose[k], res.twist[k]) for k in (0, -1)]
    pe = [-robot.mass * robot.gravity @ res.pose[k, : robot.d] for k in (0, -1)]
    change = (ke[1] - ke[0]) + (pe[1] - pe[0])
    scale = simpson(np.abs(power), x=t) + abs(pe[1] - pe[0])
    assert abs(work - change) <= 1e-8 * scale, (work, change, scale)
    if gravity:
        assert abs(pe[1] - pe[0]) > 1e-3 * scale  # gravity did take part
    # the drum speeds are -l_dot / r: cross-check against finite differences of the cable lengths
    k = t.size // 2
    h = t[k + 1] - t[k - 1]
    l_dot = (kin.cable_lengths(robot, res.pose[k + 1]) - kin.cable_lengths(robot, res.pose[k - 1])) / h
    beta = dyn.drum_speeds(robot, res.pose[k], res.twist[k])
    np.testing.assert_allclose(beta, -l_dot / robot.drum_radius, rtol=0, atol=1e-4 * np.abs(beta).max())


# ---------------------------------------------------------------------------- events
@pytest.mark.parametrize("motion_type, seed", [("2T", 21), ("1R2T", 22), ("3R3T", 23)])
def test_slack_event_where_the_tension_falls_below_its_zero_limit(motion_type, seed):
    mo, lam = random_motion(motion_type, seed, gravity=True)
    T = mo.law.duration
    falling = lambda t: lam * (1.2 - 1.4 * t / T)  # noqa: E731  taut at first, slack before T
    torque = SmoothTorque(mo, falling)
    # the cables' lower limit is 0 N: a cable is slack below it by more than the tolerance
    assert np.all(mo.robot.tension_min == 0)
    slack_at = -1e-6 * mo.robot.tension_max.max()
    # independent: where does the prescribed tension first reach that, and in which cable?
    grid = np.linspace(0, T, 401)
    low = np.array([torque.tension(x).min() for x in grid])
    j = int(np.argmax(low <= slack_at))
    assert j > 0
    t_star = brentq(lambda x: torque.tension(x).min() - slack_at, grid[j - 1], grid[j], xtol=1e-14)
    cable = mo.robot.cable_names[int(np.argmin(torque.tension(t_star + 1e-9)))]
    q0, v0, _ = mo.state(0.0)
    res = simulate(mo.robot, q0, v0, torque, (0, T), t_eval=np.linspace(0, T, 101))
    assert res.status == "slack"
    ev = [e for e in res.events if e["kind"] == "slack"]
    assert len(ev) == 1 and ev[0]["cable"] == cable
    assert ev[0]["time"] == pytest.approx(t_star, abs=1e-7)
    assert abs(ev[0]["value"] - slack_at) < 1e-8
    assert res.time[-1] == pytest.approx(t_star, abs=1e-7)
    assert np.all(res.time[:-1] < t_star)
    assert np.all(res.tension[:-1] > slack_at)
    assert res.tension[-1].min() == pytest.approx(slack_at, abs=1e-8)
    assert cable in res.message


def test_tension_max_is_recorded_and_the_run_goes_on():
    mo, lam = random_motion("2T", 31, gravity=False)
    torque = SmoothTorque(mo, lambda t: lam)
    T = mo.law.duration
    grid = np.linspace(0, T, 2001)
    tau = np.array([torque.tension(x) for x in grid])
    i = int(np.argmax(tau.max(axis=0) - tau.min(axis=0)))  # the cable whose tension varies most
    limit = 0.5 * (tau[:, i].max() + tau[:, i].min())
    robot = mo.robot.replace(tension_max=np.where(np.arange(mo.robot.m) == i, limit, 1e4))
    mo.robot = torque.robot = robot
    tol = 1e-6 * robot.tension_max.max()
    crossings = grid[np.flatnonzero(np.diff(np.sign(tau[:, i] - limit - tol)) != 0)]
    q0, v0, _ = mo.state(0.0)
    res = simulate(robot, q0, v0, torque, (0, T), t_eval=grid[::20])
    assert res.status == "tension_limit" and res.time[-1] == pytest.approx(T)
    evs = [e for e in res.events if e["kind"].startswith("tension_max")]
    assert len(evs) == crossings.size >= 1
    for e, tc in zip(evs, crossings):
        assert e["cable"] == robot.cable_names[i]
        assert abs(e["time"] - tc) <= grid[1] - grid[0]
        assert e["value"] == pytest.approx(limit + tol, abs=1e-9)
    above = tau[0, i] > limit + tol
    assert evs[0]["kind"] == ("tension_max_end" if above else "tension_max")


@pytest.mark.parametrize("terminal", [False, True])
def test_an_event_carried_by_a_torque_jump_is_found_at_the_breakpoint(terminal):
    """The trapezoid's acceleration jump makes the tensions jump at t_a: a limit between the two
    sides is crossed at t_a exactly, with no root inside either integration piece."""
    mo, lam = random_motion("2T", 61, law="trapezoid")
    torque = SmoothTorque(mo, lambda t: lam)
    ta = mo.law.breakpoints[0]
    before, after = torque.tension(np.nextafter(ta, -1)), torque.tension(ta)
    i = int(np.argmax(np.abs(after - before)))
    q0, v0, _ = mo.state(0.0)
    T = mo.law.duration
    if terminal:
        # shift cable i's torque so that its tension drops from positive to negative at t_a
        shift = mo.robot.drum_radius[i] * 0.5 * (before[i] + after[i])
        sign = 1.0 if after[i] < before[i] else -1.0
        assert sign > 0, "test design: pick a cable whose tension falls at the jump"
        c = lambda t: torque(t) - shift * np.eye(mo.robot.m)[i]  # noqa: E731
        res = simulate(mo.robot, q0, v0, c, (0, T), breakpoints=mo.law.breakpoints)
        assert res.status == "slack" and res.events[-1]["time"] == ta and res.events[-1]["cable"] == mo.robot.cable_names[i]
        assert res.time[-1] == ta
        return
    limit = 0.5 * (before[i] + after[i])
    robot = mo.robot.replace(tension_max=np.where(np.arange(mo.robot.m) == i, limit, 1e4))
    res = simulate(robot, q0, v0, torque, (0, T), breakpoints=mo.law.breakpoints)
    at_jump = [e for e in res.events if e["time"] == ta]
    assert len(at_jump) == 1 and at_jump[0]["cable"] == robot.cable_names[i]
    assert at_jump[0]["kind"] == ("tension_max" if after[i] > before[i] else "tension_max_end")


def test_leaving_the_frame_ends_the_run():
    robot = default_robot().replace(frame_min=[1.0, 1.0], frame_max=[4.0, 4.0], tension_min=0.0,
                                    tension_max=100.0, torque_max=100.0)
    path = StraightPath([2.5, 2.5], [4.5, 2.5])
    law = make_law("poly5", duration=2.0, length=path.length)
    mo = Motion(robot, path, law)
    lam = taut_lambda(Motion(robot, StraightPath([2.5, 2.5], [3.9, 2.5]), law))
    torque = SmoothTorque(mo, lambda t: lam)
    t_exit = brentq(lambda t: law.evaluate(t)[0] - 1.5, 0.0, 2.0, xtol=1e-14)  # x = 4 m
    assert min(torque.tension(t_exit)) > 0
    res = simulate(robot, [2.5, 2.5], [0, 0], torque, (0, 2.0))
    assert res.status == "outside_frame"
    assert res.events[-1]["kind"] == "outside_frame"
    assert res.events[-1]["time"] == pytest.approx(t_exit, abs=1e-6)
    assert res.pose[-1, 0] == pytest.approx(4.0, abs=1e-6)


def test_no_torque_at_rest_is_slack_at_once_and_bad_input_raises():
    robot = default_robot()
    res = simulate(robot, [2.0, 3.0], [0, 0], lambda t: np.zeros(4), (0, 1))
    assert res.status == "slack" and res.time.tolist() == [0.0] and res.events[0]["time"] == 0.0
    assert isinstance(res, SimulationResult) and not res.success
    out = simulate(robot, [0.0, 0.0], [0, 0], lambda t: np.ones(4), (0, 1))
    assert out.status == "singular" or out.status == "outside_frame"
    with pytest.raises(ValueError, match="torque"):
        simulate(robot, [2.0, 3.0], [0, 0], lambda t: np.ones(3), (0, 1))
    with pytest.raises(ValueError, match="t_span"):
        simulate(robot, [2.0, 3.0], [0, 0], lambda t: np.ones(4), (1, 0))
    with pytest.raises(ValueError, match="initial_twist"):
        simulate(robot, [2.0, 3.0], [0, 0, 0], lambda t: np.ones(4), (0, 1))


def test_constant_torque_matches_a_hand_integration():
    """Point platform on the thesis robot under constant torques: compare with a plain RK4 of
    the equations written out here (M + J^T D J) a = -J^T c / r - J^T D b."""
    robot = default_robot()
    c = np.array([0.03, 0.02, 0.035, 0.025])

    def f(y):
        p, v = y[:2], y[2:]
        L = robot.anchors - p
        ln = np.linalg.norm(L, axis=1)
        u = L / ln[:, None]
        J = -u
        b = (v @ v - (u @ v) ** 2) / ln
        D = robot.drum_inertia / robot.drum_radius**2
        A = robot.mass * np.eye(2) + J.T @ (D[:, None] * J)
        return np.concatenate([v, np.linalg.solve(A, -J.T @ (c / robot.drum_radius) - J.T @ (D * b))])

    y = np.array([2.0, 3.0, 0.1, -0.2])
    h, T = 5e-4, 0.5
    for _ in range(int(round(T / h))):
        k1 = f(y); k2 = f(y + h / 2 * k1); k3 = f(y + h / 2 * k2); k4 = f(y + h * k3)  # noqa: E702
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    res = simulate(robot, [2.0, 3.0], [0.1, -0.2], lambda t: c, (0, T), t_eval=[T])
    assert res.status in ("ok", "tension_limit"), res.message
    np.testing.assert_allclose(res.pose[-1], y[:2], atol=1e-10)
    np.testing.assert_allclose(res.twist[-1], y[2:], atol=1e-10)


# ---------------------------------------------------------------------------- thesis sec. 4.5
@pytest.fixture(scope="module")
def thesis_verification():
    robot = default_robot()
    path = StraightPath([1.5, 4.0], [4.0, 1.0])
    law = make_law("poly5", duration=1.54, length=path.length)
    return robot, verify_law(robot, path, law)


def test_thesis_law_is_followed(thesis_verification):
    robot, ver = thesis_verification
    assert isinstance(ver, LawVerification)
    assert ver.status == "ok", ver.message
    assert ver.max_position_error <= 1e-7
    assert ver.max_speed_error <= 1e-7
    assert ver.max_accel_error <= 1e-7
    assert ver.max_tension_error <= 1e-7
    tol = 1e-6 * robot.tension_max.max()
    assert ver.min_tension >= robot.tension_min.min() - tol
    assert ver.max_tension <= robot.tension_max.max() + tol
    assert np.all(np.abs(ver.torque) <= robot.torque_max * (1 + 1e-8))
    assert np.all(ver.inverse_status == "ok") and ver.events == []
    # the desired side is the law itself
    assert ver.time[-1] == pytest.approx(1.54)
    np.testing.assert_allclose(ver.desired_position[-1], [4.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(ver.obtained_position[-1], [4.0, 1.0], atol=1e-7)
    assert ver.desired_speed.max() == pytest.approx(1.875 * 3.905124837953327 / 1.54, rel=1e-4)
    # errors computed here from the arrays agree with the reported maxima
    assert np.abs(ver.obtained_s - ver.desired_s).max() <= ver.max_position_error * (1 + 1e-12)
    assert np.abs(ver.obtained_accel - ver.desired_accel).max() <= ver.max_accel_error * (1 + 1e-12)
    # the obtained tensions are what the drum equation gives from the obtained motion
    k = 77
    p, v = ver.obtained_position[k], ver.simulation.twist[k]
    a = ver.simulation.acceleration[k]
    np.testing.assert_allclose(
        ver.obtained_tension[k], dyn.tensions_from_torques(robot, p, v, a, ver.torque[k]), atol=1e-9)


def test_infeasible_law_is_simulated_up_to_where_torques_exist():
    robot = default_robot()
    path = StraightPath([1.5, 4.0], [4.0, 1.0])
    law = make_law("poly5", duration=1.0, length=path.length)  # too fast for the motors
    ver = verify_law(robot, path, law, samples=101)
    assert ver.status == "infeasible" and "infeasible" in ver.message
    k = int(np.argmax(ver.inverse_status != "ok"))
    assert k > 1
    assert np.all(np.isfinite(ver.obtained_position[:k])) and np.all(np.isnan(ver.obtained_position[k:]))
    assert ver.simulation.time[-1] == pytest.approx(ver.time[k - 1])
    assert ver.max_position_error < 1e-9


@pytest.mark.parametrize("motion_type, seed, law", [("2T", 41, "trapezoid"), ("3R3T", 44, "poly5")])
def test_verify_law_random_robots(motion_type, seed, law):
    """Inverse dynamics of cdpr.tensions (thesis method) then forward simulation reproduces a
    random law on a random robot, with the tensions inside their limits."""
    rng = np.random.default_rng(seed)
    robot = random_robot(motion_type, rng, gravity=seed % 2 == 0, tension_min=0.5, tension_max=500.0)
    centre = 0.5 * (robot.frame_min + robot.frame_max)
    path = StraightPath(centre + rng.uniform(-0.3, 0.3, robot.d), centre + rng.uniform(-0.3, 0.3, robot.d))
    lw = make_law(law, duration=rng.uniform(0.8, 1.5), length=path.length)
    orientation = rng.uniform(-0.05, 0.05, robot.rotational_dof) if robot.is_rigid else None
    ver = verify_law(robot, path, lw, samples=21, orientation=orientation)
    assert ver.status == "ok", ver.message
    scale = max(1.0, float(np.abs(ver.desired_tension).max()))
    assert ver.max_position_error < 1e-8 and ver.max_speed_error < 1e-7 and ver.max_accel_error < 1e-6
    assert ver.max_orientation_error < 1e-8
    assert ver.max_tension_error < 1e-7 * scale
    assert ver.min_tension >= 0.5 - 1e-6 and ver.max_tension <= 500.0 + 1e-6
    np.testing.assert_allclose(ver.obtained_position[-1], path.end, atol=1e-8)
    if robot.is_rigid:  # the fixed orientation was held
        np.testing.assert_allclose(ver.simulation.pose[:, robot.d:], np.broadcast_to(orientation, (ver.time.size, robot.rotational_dof)), atol=1e-8)


def test_plots_draw_headless():
    """The result's own plots (Agg, no display) draw the result's arrays: desired and obtained
    against time for each quantity, the path in the plane, the simulated tensions."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    robot = default_robot()
    path = StraightPath([1.5, 4.0], [4.0, 1.0])
    ver = verify_law(robot, path, make_law("trapezoid", duration=3.0, length=path.length), samples=11)
    for q, attr in (("position", "s"), ("speed", "speed"), ("accel", "accel")):
        ax = ver.plot(quantity=q)
        desired, obtained = ax.lines[0], ax.lines[1]
        for line in (desired, obtained):
            np.testing.assert_array_equal(line.get_xdata(), ver.time)
        np.testing.assert_array_equal(desired.get_ydata(), getattr(ver, "desired_" + attr))
        np.testing.assert_array_equal(obtained.get_ydata(), getattr(ver, "obtained_" + attr))
        diff = ver.plot(quantity=q, difference=True).lines[0]
        np.testing.assert_array_equal(diff.get_ydata(), getattr(ver, "desired_" + attr) - getattr(ver, "obtained_" + attr))
    ax = ver.plot(quantity="tension")
    m = robot.m
    for i in range(m):  # desired per cable, then obtained per cable
        np.testing.assert_array_equal(ax.lines[i].get_ydata(), ver.desired_tension[:, i])
        np.testing.assert_array_equal(ax.lines[m + i].get_ydata(), ver.obtained_tension[:, i])
    ax = ver.plot(quantity="path")
    np.testing.assert_array_equal(np.column_stack(ax.lines[0].get_data()), ver.obtained_position)
    np.testing.assert_array_equal(np.column_stack(ax.lines[1].get_data()), ver.desired_position)
    ax = ver.simulation.plot()
    assert len(ax.lines) == robot.m
    for i, line in enumerate(ax.lines):
        np.testing.assert_array_equal(line.get_xdata(), ver.simulation.time)
        np.testing.assert_array_equal(line.get_ydata(), ver.simulation.tension[:, i])
    plt.close("all")


# ---------------------------------------------------------------------------- command line
def test_cli_simulate_json(capsys):
    from cdpr.cli import main

    rc = main(["simulate", "--json", "--samples", "31"])
    out = capsys.readouterr().out
    assert rc == 0
    data = json.loads(out)
    for key in ("time", "desired_position", "obtained_position", "desired_speed", "obtained_speed",
                "desired_accel", "obtained_accel", "desired_tension", "obtained_tension",
                "max_position_error", "max_speed_error", "max_accel_error", "max_tension_error",
                "min_tension", "events", "status"):
        assert key in data
    assert data["status"] == "ok" and len(data["time"]) == 31
    assert data["max_position_error"] <= 1e-7
    assert np.array(data["obtained_tension"]).shape == (31, 4)


def test_cli_simulate_text_and_errors(capsys):
    from cdpr.cli import main

    # too fast for the motors: inverse dynamics fails early, the run stops there, exit status 1
    assert main(["simulate", "--samples", "21", "--law", "trapezoid", "--duration", "1"]) == 1
    out = capsys.readouterr().out
    assert "position error" in out and "status: infeasible" in out
    assert main(["simulate", "--start", "1,2,3"]) == 2
    err = capsys.readouterr().err
    assert "--start" in err and len(err.strip().splitlines()) == 1
    assert main(["simulate", "--duration", "-1"]) == 2
    assert "--duration" in capsys.readouterr().err


def test_integrated_model_is_the_dynamics_module():
    """The simulation's inner loop shares J and b between acceleration and tensions; it must
    equal dynamics.platform_acceleration and dynamics.tensions_from_torques."""
    from cdpr.simulation.forward import _Model, _pack

    for k, mt in enumerate(("2T", "1R2T", "3T", "3R3T")):
        rng = np.random.default_rng(100 + k)
        robot = random_robot(mt, rng, gravity=True)
        q = kin.default_pose(robot, 0.5 * (robot.frame_min + robot.frame_max) + rng.uniform(-0.3, 0.3, robot.d))
        if robot.is_rigid:
            q[robot.d:] = rng.uniform(-0.5, 0.5, robot.rotational_dof)
        v = rng.normal(size=robot.n)
        c = rng.uniform(-1, 1, robot.m)
        pose, twist, _, a, tau = _Model(robot, lambda t: c).eval(0.0, _pack(robot, q, v))[:5]
        np.testing.assert_allclose(pose, q, atol=1e-14)
        np.testing.assert_allclose(twist, v, atol=0)
        np.testing.assert_allclose(a, dyn.platform_acceleration(robot, q, v, c), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(tau, dyn.tensions_from_torques(robot, q, v, a, c), rtol=1e-12, atol=1e-12)


def test_quaternion_state_uses_the_world_angular_velocity():
    """R_dot R^T = [omega]x for the world-frame omega, checked by finite differences of the
    orientation the state encodes; and the rotation-vector conversions against scipy."""
    from scipy.spatial.transform import Rotation

    from cdpr.simulation.forward import _pack, _pose_rate, _unpack

    rng = np.random.default_rng(71)
    robot = random_robot("3R3T", rng)
    for _ in range(5):
        rv = rng.normal(size=3) * rng.uniform(0.1, 3.0)
        q = np.concatenate([[2.0, 2.0, 2.0], rv])
        w = rng.normal(size=3)
        y = _pack(robot, q, np.concatenate([np.zeros(3), w]))
        qs = Rotation.from_rotvec(rv).as_quat()  # (x, y, z, w) too; q and -q are one rotation
        assert min(np.abs(y[3:7] - qs).max(), np.abs(y[3:7] + qs).max()) < 1e-14
        pose, _ = _unpack(robot, y)
        np.testing.assert_allclose(kin.rotation_matrix(robot, pose), Rotation.from_rotvec(rv).as_matrix(), atol=1e-13)
        h = 1e-6
        dy = np.concatenate([_pose_rate(robot, y, np.concatenate([np.zeros(3), w])), np.zeros(6)])
        Rp = kin.rotation_matrix(robot, _unpack(robot, y + h * dy)[0])
        Rm = kin.rotation_matrix(robot, _unpack(robot, y - h * dy)[0])
        R = kin.rotation_matrix(robot, pose)
        W = (Rp - Rm) / (2 * h) @ R.T
        np.testing.assert_allclose(W, [[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]], atol=1e-8)
    tiny = np.array([1e-10, -2e-10, 3e-11])
    np.testing.assert_allclose(_unpack(robot, _pack(robot, np.concatenate([[2, 2, 2], tiny]), np.zeros(6)))[0][3:],
                               tiny, rtol=1e-12, atol=0)


def test_radau_agrees_and_a_bad_torque_fails_cleanly():
    mo, lam = random_motion("2T", 81)
    torque = SmoothTorque(mo, lambda t: lam)
    T = mo.law.duration
    q0, v0, _ = mo.state(0.0)
    a = simulate(mo.robot, q0, v0, torque, (0, T / 2), t_eval=[T / 2])
    b = simulate(mo.robot, q0, v0, torque, (0, T / 2), t_eval=[T / 2], integrator="Radau", rtol=1e-8, atol=1e-10)
    assert a.status == b.status == "ok"
    np.testing.assert_allclose(a.pose, b.pose, atol=1e-7)
    np.testing.assert_allclose(a.pose[0], mo.state(T / 2)[0], atol=1e-9)
    bad = simulate(mo.robot, q0, v0, lambda t: torque(t) * (np.nan if t > 0.5 * T else 1.0), (0, T))
    assert bad.status == "failed" and "non-finite" in bad.message


def test_every_public_parameter_is_documented():
    """python-control's idea: each parameter of a public function appears in its docstring."""
    import inspect

    import cdpr.simulation as sim_mod
    import cdpr.trajectory as traj_mod

    missing = []
    for mod in (sim_mod, traj_mod):
        for name in mod.__all__:
            obj = getattr(mod, name)
            if not callable(obj):
                continue
            target = obj.__init__ if inspect.isclass(obj) and "__init__" in vars(obj) else obj
            doc = (obj.__doc__ or "") + (target.__doc__ or "")
            try:
                params = inspect.signature(target).parameters
            except (TypeError, ValueError):
                continue
            for p in params:
                if p in ("self", "args", "kwargs", "params") or p.startswith("_"):
                    continue
                if p not in doc:
                    missing.append(f"{mod.__name__}.{name}({p})")
    assert not missing, missing


# ---------------------------------------------------------------------------- the verdict
def _verdict_from_numbers(v, robot):
    """'ok' exactly when every reported number is within its stated tolerance."""
    tol = v["tolerances"]
    return (v["min_tension"] >= robot.tension_min.min() - tol["tension"]
            and v["max_tension"] <= robot.tension_max.max() + tol["tension"]
            and v["max_position_error"] <= tol["position"] and v["max_speed_error"] <= tol["speed"]
            and v["max_accel_error"] <= tol["acceleration"])


@pytest.mark.parametrize("argv", [(), ("--torque-input", "spline"), ("--set", "defaults.tension_min=0")])
def test_simulate_verdict_follows_from_the_numbers_it_prints(capsys, argv):
    from cli_run import run_cli

    from cdpr.robot_file import load_robot

    sets = [a for a in argv if "=" in a]
    robot = load_robot(None, sets)
    rc, out, _ = run_cli(capsys, "simulate", *argv, "--json")
    v = json.loads(out)
    assert v["tolerances"]["tension"] == pytest.approx(1e-6 * robot.tension_max.max())
    assert (v["status"] == "ok") == _verdict_from_numbers(v, robot) and rc == (0 if v["status"] == "ok" else 1)
    if argv[:1] == ("--set",):
        # issue #23: a cable resting on its lower limit of 0 N is not slack (it stopped at t = 0)
        assert v["status"] == "ok" and v["time"][-1] == pytest.approx(1.54), v["message"]


def test_verify_law_tracking_tolerance_decides_the_verdict():
    robot = default_robot()
    path = StraightPath([1.5, 4.0], [4.0, 1.0])
    law = make_law("poly5", duration=1.54, length=path.length)
    ver = verify_law(robot, path, law, samples=31)
    assert ver.status == "ok" and 0 < ver.max_position_error < 1e-8
    tight = verify_law(robot, path, law, samples=31, tracking_tol=0.5 * ver.max_position_error)
    assert tight.status == "tracking_error" and "max position error" in tight.message
    assert tight.tolerances["position"] == 0.5 * ver.max_position_error < tight.max_position_error


def test_slack_at_the_start_names_an_imported_cable_once():
    """A cable named 'cable 5' (CASPR, WireX) is 'cable 5' in the message, not 'cable cable 5'; a
    cable at its lower limit of 0 N is not slack, one below it is."""
    robot = default_robot().replace(cable_names=[f"cable {k}" for k in range(1, 5)], tension_min=0.0)
    push = simulate(robot, [2.0, 3.0], [0, 0], lambda t: np.array([0.0, 0.0, -1e-3, 0.0]), (0, 1))
    # the tension of the drum equation with the platform's acceleration from Newton's equation
    c = np.array([0.0, 0.0, -1e-3, 0.0])
    a = dyn.platform_acceleration(robot, [2.0, 3.0], [0, 0], c)
    tau = dyn.tensions_from_torques(robot, [2.0, 3.0], [0, 0], a, c)
    assert int(np.argmin(tau)) == 2 and tau[2] < 0  # the most negative is reported
    assert push.status == "slack" and push.time.tolist() == [0.0]
    assert push.events[0]["value"] == pytest.approx(tau[2], rel=1e-9)
    assert push.message == f"cable 3 is slack at the start (tension {tau[2]:.3g} N)"
    rest = simulate(robot, [2.0, 3.0], [0, 0], lambda t: np.zeros(4), (0, 1))
    # no gravity, no torque: the platform stays at rest with every cable at its limit of 0 N
    assert rest.status == "ok" and np.all(rest.tension == 0) and np.all(rest.pose == [2.0, 3.0])


@pytest.mark.parametrize("method, objective", [("qp", None), ("pinv", None), ("thesis", "max-sum")])
def test_simulate_names_an_objective_only_for_the_methods_that_have_one(capsys, method, objective):
    """Issue #23: 'simulate --method qp' said 'qp, min-sum'; the 2-norm QP has no sum objective."""
    from cli_run import run_cli

    argv = ("simulate", "--method", method, "--objective", "max-sum", "--samples", "11")
    rc, text, _ = run_cli(capsys, *argv)
    line = next(x for x in text.splitlines() if x.startswith("inverse dynamics:"))
    assert line.startswith(f"inverse dynamics: {method}{', ' + objective if objective else ''};"), line
    rc, out, _ = run_cli(capsys, *argv, "--json")
    assert json.loads(out)["objective"] == objective


def _no_tensions_within_limits(robot, path, law, t):
    """Independent: no tensions in [tension_min, tension_max] give the law's wrench at time t
    (an LP written from Newton's equation S tau = M a - w_g of a point platform)."""
    from scipy.optimize import linprog

    q, v, a = law_states(robot, path, law, [t])
    S = kin.structure_matrix(robot, q[0])
    w = robot.mass * a[0] - robot.mass * (robot.gravity if robot.gravity is not None else 0.0)
    res = linprog(np.zeros(robot.m), A_eq=S, b_eq=w, bounds=list(zip(robot.tension_min, robot.tension_max)),
                  method="highs")
    return res.status == 2  # infeasible


def test_simulate_too_fast_a_law_says_where_and_why(capsys, tmp_path):
    """Issue #23: a polyline in 3 s said 'infeasible (... reached the end of the time span)'."""
    import re

    from cli_run import run_cli

    from cdpr.paths import load_path
    from cdpr.trajectory import make_path_law

    f = tmp_path / "poly.yaml"
    f.write_text("format: cdpr-path/1\nname: poly\ntype: polyline\npoints: [[1, 1], [4, 1.5], [3.5, 4], [1.5, 3.5]]\n")
    rc, text, _ = run_cli(capsys, "simulate", "--path", str(f), "--duration", "3")
    status = next(x for x in text.splitlines() if x.startswith("status:"))
    assert rc == 1 and status.startswith("status: infeasible (the law asks more than the robot can give")
    assert "reached the end of the time span" not in status and "try: a longer --duration" in text
    t = float(re.search(r"at t = ([0-9.e-]+) s \(s = ", status).group(1))
    t_end = float(re.search(r"simulated up to t = ([0-9.e-]+) s", status).group(1))
    rc, out, _ = run_cli(capsys, "simulate", "--path", str(f), "--duration", "3", "--json")
    v = json.loads(out)
    times = np.array(v["time"])
    k = int(np.argmin(np.abs(times - t)))
    assert times[k] == pytest.approx(t, rel=1e-5) and times[k - 1] == pytest.approx(t_end, rel=1e-5)
    assert f"acceleration {v['desired_accel'][k]:.4g} m/s^2" in status
    robot, path = default_robot(), load_path(f)
    law = make_path_law("poly5", path, 3.0)
    assert _no_tensions_within_limits(robot, path, law, times[k])
    assert not _no_tensions_within_limits(robot, path, law, times[k - 1])


def test_optimal_verify_says_which_grid_points_and_limit(capsys):
    """Issue #23: 'optimal --path circle --points 101 --verify' said 'infeasible' with no reason."""
    import re

    from cli_run import run_cli

    from cdpr.paths import load_path

    argv = ("optimal", "--path", "examples/paths/circle.yaml", "--points", "101", "--verify")
    rc, text, _ = run_cli(capsys, *argv)
    why = next(x for x in text.splitlines() if x.startswith("  why: "))
    assert rc == 1 and "forward simulation: infeasible" in text
    m = re.search(r"at t = ([0-9.e-]+) s \(s = ([0-9.e-]+) m, between grid points (\d+) and (\d+)", why)
    t, s, i, j = float(m.group(1)), float(m.group(2)), int(m.group(3)), int(m.group(4))
    rc, out, _ = run_cli(capsys, *argv, "--json")
    data = json.loads(out)
    grid = np.array(data["s"])
    assert grid.size == 101 and j == i + 1 and grid[i] < s < grid[j]  # between, not on, the grid points
    assert data["verification"]["hint"] == why[len("  why: "):]
    assert "tension limits" in why and "try more --points or a larger --margin" in why
    # independent: the law of the printed knots has no tensions within the limits at t
    from cdpr.trajectory import PiecewiseLaw

    law = PiecewiseLaw.from_knots(np.array(data["time"]), grid, np.array(data["speed"]), np.array(data["accel"]))
    assert _no_tensions_within_limits(default_robot(), load_path("examples/paths/circle.yaml"), law, t)
    # and the advice works: twice the points, the same motion is followed
    rc, text, _ = run_cli(capsys, "optimal", "--path", "examples/paths/circle.yaml", "--points", "201", "--verify")
    assert rc == 0 and "forward simulation: ok" in text
