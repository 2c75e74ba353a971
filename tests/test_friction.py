"""Friction in the drive trains (Coulomb and viscous), checked against independent computations.

* robot files: shared defaults, per-cable overrides, zero by default, bad values named;
* inverse dynamics: the friction torques against a direct per-sample evaluation from
  :func:`cdpr.dynamics.drum_speeds`, the torques against the drum equation, the Coulomb band at rest
  against an independent HiGHS LP with the tightened torque bounds;
* zero friction gives bit-for-bit today's inverse dynamics and simulation;
* forward dynamics: the acceleration while slipping against :func:`cdpr.dynamics.platform_acceleration`
  with the friction moved into the torque; a stuck drum's static torque against the closed form,
  its cable length held, Newton's equation with the stuck cable's tension; the motors' work
  against kinetic + potential energy + the friction losses;
* inverse then forward with friction follows the case-study law within the limits, the drums
  reversing where the cable lengths are smallest (closed form).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import simpson
from scipy.optimize import brentq, linprog

import cdpr
from cdpr import dynamics as dyn
from cdpr import kinematics as kin
from cdpr.robot import RobotError
from cdpr.robot_file import load_robot
from cdpr.simulation import simulate, verify_law
from cdpr.simulation.verification import FeedForwardTorque
from cdpr.tensions import inverse_dynamics
from cdpr.trajectory import StraightPath, law_states, make_law

FRICTION = ["defaults.friction_coulomb=0.01", "defaults.friction_viscous=2e-4"]


def case_study(samples=41, duration=1.54):
    path = StraightPath([1.5, 4.0], [4.0, 1.0])
    law = make_law("poly5", duration=duration, length=path.length)
    t = np.linspace(0.0, duration, samples)
    return path, law, t


# ---------------------------------------------------------------------------- the robot
def test_robot_file_friction_defaults_overrides_and_errors():
    plain = load_robot()
    assert np.array_equal(plain.friction_coulomb, np.zeros(4)) and np.array_equal(plain.friction_viscous, np.zeros(4))
    assert not plain.has_friction
    robot = load_robot(None, ["defaults.friction_coulomb=0.02", "cables.3.friction_coulomb=0.05",
                              "cables.*.friction_viscous=1e-3"])
    assert robot.friction_coulomb.tolist() == [0.02, 0.02, 0.05, 0.02]
    assert robot.friction_viscous.tolist() == [1e-3] * 4
    assert robot.has_friction
    with pytest.raises(RobotError, match=r"^cables\.2\.friction_coulomb: must be >= 0 N m .*got -0\.1 N m$"):
        load_robot(None, ["cables.2.friction_coulomb=-0.1"])
    with pytest.raises(RobotError, match=r"^defaults\.friction_viscous: expected a number \[N m s/rad\]"):
        load_robot(None, ["defaults.friction_viscous=abc"])
    with pytest.raises(RobotError, match="friction_viscous"):
        plain.replace(friction_viscous=[0, 0, np.nan, 0])


# ---------------------------------------------------------------------------- inverse dynamics
@pytest.mark.parametrize("method", ["thesis", "lp", "qp"])
def test_friction_torques_against_a_direct_evaluation(method):
    robot = load_robot(None, FRICTION + ["cables.2.friction_coulomb=0.004"])
    path, law, t = case_study()
    q, v, a = law_states(robot, path, law, t)
    res = inverse_dynamics(robot, q, v, a, method=method)
    assert np.all(res.status == "ok")
    for k in range(t.size):
        omega = dyn.drum_speeds(robot, q[k], v[k])
        rest = np.abs(omega) <= 1e-12
        direct = robot.friction_viscous * omega + robot.friction_coulomb * np.sign(omega)
        direct[rest] = 0.0
        np.testing.assert_allclose(res.friction_torque[k], direct, rtol=1e-12, atol=1e-15)
        c = dyn.torques_from_tensions(robot, q[k], v[k], a[k], res.tension[k]) + direct
        np.testing.assert_allclose(res.torque[k], c, rtol=1e-12, atol=1e-14)
        band = np.where(rest, robot.friction_coulomb, 0.0)
        assert np.all(np.abs(res.torque[k]) + band <= robot.torque_max * (1 + 1e-8))
    assert np.all(res.friction_torque[[0, -1]] == 0)  # the start and the end are at rest
    assert np.all(np.abs(res.friction_torque[1:-1]) >= robot.friction_coulomb)  # every drum turns between
    # friction costs torque: the thesis method's torques differ from the frictionless ones by it
    if method == "lp":
        plain = inverse_dynamics(load_robot(), q, v, a, method=method)
        np.testing.assert_allclose(res.tension, plain.tension, rtol=0, atol=1e-12)  # tension limits only
        np.testing.assert_allclose(res.torque - plain.torque, res.friction_torque, rtol=0, atol=1e-12)


def _independent_rest_lp(robot, pose, band):
    """HiGHS over (tau, c): S tau = 0 at rest, c = r tau, |c| <= c_max - band, tension limits."""
    m = robot.m
    S = kin.structure_matrix(robot, pose)
    A_eq = np.block([[S, np.zeros((robot.n, m))], [-np.diag(robot.drum_radius), np.eye(m)]])
    b_eq = np.zeros(robot.n + m)
    bounds = list(zip(robot.tension_min, robot.tension_max)) + [(-(cm - f), cm - f) for cm, f in zip(robot.torque_max, band)]
    return linprog(np.r_[np.ones(m), np.zeros(m)], A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs").status == 0


@pytest.mark.parametrize("fc, feasible", [(0.001, True), (0.0015, True), (0.003, False), (0.02, False)])
def test_at_rest_the_torque_limits_hold_for_the_whole_coulomb_band(fc, feasible):
    # at rest at the centre c = r tau >= r tension_min = 0.01 N m; with torque_max 0.0125 the band
    # of the Coulomb torque decides: 0.01 + fc <= 0.0125 or not (the min-sum tensions sit at 0.1 N)
    robot = load_robot(None, [f"defaults.friction_coulomb={fc}", "defaults.torque_max=0.0125"])
    pose = np.array([2.5, 2.5])
    res = inverse_dynamics(robot, pose, [0.0, 0.0], [0.0, 0.0], method="thesis")
    assert _independent_rest_lp(robot, pose, robot.friction_coulomb) is feasible
    assert (res.status[0] == "ok") is feasible
    # a method blind to the motors finds the tensions and is told the torques do not hold
    lp = inverse_dynamics(robot, pose, [0.0, 0.0], [0.0, 0.0], method="lp")
    assert lp.status[0] == ("ok" if feasible else "torque_limit")
    assert np.all(lp.friction_torque == 0)
    # the frictionless robot is feasible there: the band alone makes the difference
    assert inverse_dynamics(robot.replace(friction_coulomb=None), pose, [0, 0], [0, 0]).status[0] == "ok"


def test_zero_friction_is_bit_for_bit_today():
    plain = load_robot()
    zero = load_robot(None, ["defaults.friction_coulomb=0", "defaults.friction_viscous=0"])
    assert not zero.has_friction
    path, law, t = case_study(samples=61)
    q, v, a = law_states(plain, path, law, t)
    for method in ("thesis", "lp"):
        r0 = inverse_dynamics(plain, q, v, a, method=method)
        r1 = inverse_dynamics(zero, q, v, a, method=method)
        for name in ("tension", "torque", "drum_acceleration", "drum_speed", "wrench"):
            assert np.array_equal(getattr(r0, name), getattr(r1, name), equal_nan=True), name
        assert np.array_equal(r0.status, r1.status)
        assert np.all(r1.friction_torque == 0)
    runs = [simulate(rb, q[0], v[0], FeedForwardTorque(rb, path, law), (0.0, 0.3), t_eval=t[t <= 0.3], rtol=1e-9)
            for rb in (plain, zero)]
    for name in ("time", "pose", "twist", "acceleration", "tension", "torque"):
        assert np.array_equal(getattr(runs[0], name), getattr(runs[1], name)), name
    assert runs[0].status == runs[1].status == "ok" and runs[0].nfev == runs[1].nfev
    assert np.all(runs[1].friction_torque == 0)


# ---------------------------------------------------------------------------- forward dynamics
def _one_drum_robot(fc=0.01, fv=1e-4):
    """The thesis robot with friction on drum 1 only (a per-cable value)."""
    return load_robot(None, [f"cables.1.friction_coulomb={fc}", f"cables.1.friction_viscous={fv}"])


def test_a_drum_at_rest_inside_the_band_holds_with_the_closed_form_static_torque():
    robot = _one_drum_robot()
    pose = np.array([2.5, 2.5])  # equal tensions balance at the centre
    c_eq = robot.drum_radius * 0.3
    delta = 0.6 * robot.friction_coulomb[0]
    torque = lambda t: c_eq + np.array([delta, 0, 0, 0])  # noqa: E731
    res = simulate(robot, pose, [0.0, 0.0], torque, (0.0, 0.5), t_eval=np.linspace(0, 0.5, 11))
    assert res.status == "ok", res.message
    np.testing.assert_allclose(res.pose, np.tile(pose, (11, 1)), rtol=0, atol=1e-12)  # held at rest
    np.testing.assert_allclose(res.friction_torque[:, 0], delta, rtol=1e-9)  # static friction = the excess
    np.testing.assert_allclose(res.tension, 0.3, rtol=1e-9)
    assert res.events == []


def test_slip_stick_and_the_stuck_constraint():
    robot = _one_drum_robot()
    fc, fv = robot.friction_coulomb[0], robot.friction_viscous[0]
    pose = np.array([2.5, 2.5])
    c_eq = robot.drum_radius * 0.3
    t1, T = 0.2, 1.2
    # drum 1 is pushed 2 f_c past balance until t1, then left at balance: it slips, decelerates
    # under its friction and sticks when it stops (the net torque on it is then inside the band);
    # drum 2 pulls a little more after t1, so the platform goes on moving about anchor 1
    torque = lambda t: c_eq + (np.array([2 * fc, 0, 0, 0]) if t < t1 else np.array([0, 2e-3, 0, 0]))  # noqa: E731
    t = np.linspace(0, T, 241)
    res = simulate(robot, pose, [0.0, 0.0], torque, (0.0, T), t_eval=t, breakpoints=[t1])
    kinds = [(e["kind"], e["cable"]) for e in res.events]
    assert kinds[0] == ("stick", "1"), res.events
    t_stick = res.events[0]["time"]
    assert t1 < t_stick < T
    slipping = (res.time > 0) & (res.time < t_stick)
    stuck = res.time > t_stick + 1e-9
    assert slipping.sum() > 10 and stuck.sum() > 10
    omega = np.array([dyn.drum_speeds(robot, p, w) for p, w in zip(res.pose, res.twist)])
    np.testing.assert_allclose(res.drum_speed, omega, rtol=1e-12, atol=1e-15)
    assert np.all(omega[slipping, 0] > 0)  # reeling in until it sticks
    plain = robot.replace(friction_coulomb=None, friction_viscous=None)
    for k in np.flatnonzero(slipping):
        f = fv * omega[k] + fc * np.sign(omega[k])
        f[1:] = 0.0
        np.testing.assert_allclose(res.friction_torque[k], f, rtol=1e-12, atol=1e-15)
        a = dyn.platform_acceleration(plain, res.pose[k], res.twist[k], res.torque[k] - f)
        np.testing.assert_allclose(res.acceleration[k], a, rtol=1e-9, atol=1e-12)
    lengths = np.array([kin.cable_lengths(robot, p) for p in res.pose])
    l_stick = lengths[np.argmax(stuck), 0]
    assert np.ptp(lengths[stuck, 0]) < 1e-9  # the stuck drum holds its cable's length
    assert np.ptp(lengths[stuck, 1]) > 1e-4  # while the platform moves on
    assert abs(lengths[0, 0] - l_stick) > 1e-4
    for k in np.flatnonzero(stuck):
        assert abs(res.friction_torque[k, 0]) <= fc * (1 + 1e-9)
        np.testing.assert_allclose(res.friction_torque[k, 0], res.torque[k, 0] - robot.drum_radius[0] * res.tension[k, 0])
        # Newton with every cable's tension, the stuck one's from the constraint
        w = dyn.required_wrench(robot, res.pose[k], res.twist[k], res.acceleration[k])
        np.testing.assert_allclose(kin.structure_matrix(robot, res.pose[k]) @ res.tension[k], w, rtol=1e-8, atol=1e-10)
        # the free drums' equations
        alpha = dyn.drum_accelerations(robot, res.pose[k], res.twist[k], res.acceleration[k])
        c = robot.drum_radius * res.tension[k] + robot.drum_inertia * alpha + res.friction_torque[k]
        np.testing.assert_allclose(c[1:], res.torque[k, 1:], rtol=1e-8, atol=1e-10)


def test_breakaway_when_the_static_torque_leaves_the_band():
    robot = _one_drum_robot()
    fc = robot.friction_coulomb[0]
    c_eq = robot.drum_radius * 0.3
    ramp = lambda t: c_eq + np.array([-3 * fc * t, 0, 0, 0])  # noqa: E731  static torque -3 fc t
    res = simulate(robot, [2.5, 2.5], [0.0, 0.0], ramp, (0.0, 0.6), t_eval=np.linspace(0, 0.6, 61))
    ev = [e for e in res.events if e["kind"] in ("stick", "reversal", "breakaway")]
    assert ev and ev[0]["kind"] == "breakaway" and ev[0]["cable"] == "1" and ev[0]["value"] == -1.0
    assert ev[0]["time"] == pytest.approx(1.0 / 3.0, abs=1e-8)  # -3 fc t reaches -fc
    before = res.time < ev[0]["time"]
    np.testing.assert_allclose(res.friction_torque[before, 0], -3 * fc * res.time[before], rtol=1e-8, atol=1e-15)
    assert np.all(res.drum_speed[res.time > ev[0]["time"] + 1e-6, 0] < 0)  # paying out after it


def test_stuck_drums_that_lock_the_platform_end_the_run():
    robot = load_robot(None, ["defaults.friction_coulomb=0.01"])
    c_eq = robot.drum_radius * 0.3
    res = simulate(robot, [2.5, 2.5], [0.0, 0.0], lambda t: c_eq, (0.0, 0.5))
    assert res.status == "stuck" and "lock" in res.message
    assert res.time.tolist() == [0.0] and res.events[-1]["kind"] == "stuck"
    assert not res.success


@pytest.mark.parametrize("gravity", [False, True])
def test_motor_work_equals_energy_change_plus_friction_losses(gravity):
    sets = FRICTION + ["cables.2.friction_viscous=1e-3", "defaults.tension_max=5"] + (["gravity=[0,-9.81]"] if gravity else [])
    robot = load_robot(None, sets)
    pose0 = np.array([2.3, 2.6])
    twist0 = np.array([0.4, -0.25])  # every drum turns from the start
    S = kin.structure_matrix(robot, pose0)
    w0 = -dyn.gravity_wrench(robot)
    tau0 = np.linalg.lstsq(S, w0, rcond=None)[0] + 0.6 * (np.eye(4) - np.linalg.pinv(S) @ S) @ np.ones(4)
    rng = np.random.default_rng(7)
    amp, freq = 0.2 * robot.drum_radius * tau0 * rng.uniform(0.5, 1, 4), rng.uniform(3, 9, 4)
    torque = lambda t: robot.drum_radius * tau0 + amp * np.sin(freq * t)  # noqa: E731
    T = 0.25
    t = np.linspace(0, T, 2501)
    res = simulate(robot, pose0, twist0, torque, (0, T), t_eval=t)
    assert res.success, res.message
    # drums stick, slip and reverse on the way: the balance holds across the changes
    assert {e["kind"] for e in res.events} & {"stick", "reversal", "breakaway"}
    omega = np.array([dyn.drum_speeds(robot, p, w) for p, w in zip(res.pose, res.twist)])
    work = simpson(np.einsum("km,km->k", res.torque, omega), x=res.time)
    slipping = np.abs(omega) > 1e-9
    f_direct = robot.friction_viscous * omega + robot.friction_coulomb * np.sign(omega)
    np.testing.assert_allclose(res.friction_torque[slipping], f_direct[slipping], rtol=1e-12, atol=1e-15)
    assert np.all(np.abs(res.friction_torque[~slipping]) <= robot.friction_coulomb[np.nonzero(~slipping)[1]] * (1 + 1e-9))
    loss = simpson(np.einsum("km,km->k", res.friction_torque, omega), x=res.time)
    ke = [dyn.kinetic_energy(robot, res.pose[k], res.twist[k]) for k in (0, -1)]
    pe = [-robot.mass * robot.gravity @ res.pose[k] for k in (0, -1)]
    change = (ke[1] - ke[0]) + (pe[1] - pe[0])
    assert loss > 0.05 * abs(work)  # friction takes a real share
    assert abs(work - change - loss) <= 1e-6 * (abs(work) + loss), (work, change, loss)
    # and without the losses the balance fails: they are not negligible
    assert abs(work - change) > 1e-3 * abs(work)


# ---------------------------------------------------------------------------- inverse then forward
def _reversal_time(robot, path, law, i):
    """Where cable i is shortest on the line (foot of the perpendicular), mapped to time by the law."""
    s_star = float((robot.anchors[i] - path.start) @ path.direction)
    if not 0 < s_star < path.length:
        return None
    return brentq(lambda x: float(law.evaluate(x)[0]) - s_star, 0.0, law.duration, xtol=1e-14)


def test_inverse_then_forward_with_friction_follows_the_case_study():
    robot = load_robot(None, FRICTION)
    path, law, _ = case_study()
    ver = verify_law(robot, path, law, method="thesis", samples=31, rtol=1e-10, atol=1e-12)
    assert ver.status == "ok" and ver.within_limits, ver.message
    assert ver.max_position_error < 1e-7 and ver.max_tension_error < 1e-7
    assert ver.max_torque_ratio <= 1.0
    rev = [e for e in ver.events if e["kind"] in ("stick", "reversal", "breakaway")]
    expected = {robot.cable_names[i]: _reversal_time(robot, path, law, i) for i in range(robot.m)}
    expected = {k: v for k, v in expected.items() if v is not None}
    assert sorted(e["cable"] for e in rev) == sorted(expected)  # cables 1 and 3
    for e in rev:
        assert e["kind"] == "reversal"
        assert e["time"] == pytest.approx(expected[e["cable"]], abs=1e-6)
    # friction is real here: the torques differ from the frictionless ones by up to f_c + f_v omega
    plain = verify_law(cdpr.load_robot(), path, law, method="thesis", samples=31, torque_input="spline",
                       spline_samples=401, rtol=1e-8)
    assert np.max(np.abs(ver.torque - plain.torque)) > 0.9 * robot.friction_coulomb[0]


def test_rows_without_friction_lines_refuse_a_robot_with_it(capsys):
    """The constraint rows have no one linear form with friction: asked for without
    FrictionLines they refuse (one line naming the cable and the value) rather than be optimistic."""
    from cdpr.cli import main
    from cdpr.indices import acceleration_tradeoff, line_motion_constraints
    from cdpr.formulation import constraints, line_sample

    robot = load_robot(None, ["cables.3.friction_viscous=1e-3"])
    path, law, _ = case_study()
    sample = line_sample([[2.0, 3.0]], [1.0, -1.0])
    for call in (lambda: line_motion_constraints(robot, np.array([[2.0, 3.0]]), [1.0, -1.0]),
                 lambda: constraints(robot, sample)):
        with pytest.raises(RobotError, match=r"^cables\.3\.friction_viscous: 0\.001 N m s/rad, but .*set it to 0"):
            call()
    # the trade-off over speed ranges models friction now (tests/test_friction_index.py)
    assert main(["index", "--points", "3", "--speed", "1", "--set", "defaults.friction_coulomb=0.01"]) == 0
    out = capsys.readouterr().out
    assert "friction: f_c 0.01..0.01 N m" in out and "exact" in out
    # zero friction is no friction: the analyses run, bit for bit
    zero = load_robot(None, ["defaults.friction_coulomb=0"])
    assert np.array_equal(acceleration_tradeoff(zero, path, [1.0], points=5).accel_max,
                          acceleration_tradeoff(load_robot(), path, [1.0], points=5).accel_max)
    assert acceleration_tradeoff(zero, path, [1.0], points=5).friction is None
    a, b = (line_motion_constraints(r, np.array([[2.0, 3.0]]), [1.0, -1.0]) for r in (zero, load_robot()))
    assert all(np.array_equal(a[key], b[key]) for key in a) and "friction_torque" not in a


# ---------------------------------------------------------------------------- the verdict and its numbers
def test_optimal_verify_verdict_follows_from_the_tensions_it_prints(capsys):
    """Issue #23: with friction and a 2 % margin the time-optimal motion's simulation ends with
    cable 1 at 0.033 N (limit 0.1 N) and an acceleration error of 2.4 m/s^2 at the end; the
    verdict was 'ok' (exit 0). It must follow from the numbers printed, with the tolerance stated."""
    import json

    from cli_run import run_cli

    sets = ["--set", "defaults.friction_coulomb=0.02", "--set", "defaults.friction_viscous=2e-4",
            "--set", "cables.1.torque_max=0.075"]
    rc, out, _ = run_cli(capsys, "optimal", *sets, "--verify", "--margin", "0.02", "--json")
    v = json.loads(out)["verification"]
    tol = v["tolerances"]
    assert tol["tension"] == pytest.approx(1e-6 * 0.5)  # the robot's tension_max is 0.5 N
    outside = v["min_tension"] < 0.1 - tol["tension"] or v["max_tension"] > 0.5 + tol["tension"]
    off = v["max_position_error"] > tol["position"] or v["max_accel_error"] > tol["acceleration"]
    assert outside and off  # the case of the issue: both are beyond their tolerances
    assert v["status"] != "ok" and rc == 1
    rc, text, _ = run_cli(capsys, "optimal", *sets, "--verify", "--margin", "0.02")
    assert rc == 1 and f"forward simulation: {v['status']}" in text
    assert "tolerance 5e-07 N" in text and "below its limit 0.1 N" in text
