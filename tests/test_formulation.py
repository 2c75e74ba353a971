"""The formulation along any path: its rows against the per-pose kinematics and dynamics, the
simplified model's path quantities against finite differences, the full model against the
simplified one on curves and rotating platforms, the index on a circle against an independent LP
and the centripetal force, the trade-off against single-speed LPs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

from cdpr import dynamics, kinematics
from cdpr.formulation import U, X, FullModel, SimplifiedModel, constraints, line_sample
from cdpr.indices import acceleration_tradeoff, guaranteed_acceleration
from cdpr.paths import PathSample
from cdpr.robot_file import default_robot, load_robot
from cdpr.solvers import solve

from conftest import square_planar

SPATIAL = Path(__file__).resolve().parents[1] / "examples" / "robots" / "spatial_8_cables.yaml"


# ------------------------------------------------------------------------------ samples by hand
def circle(center, radius, theta0, s, phi=None):
    """A counter-clockwise circle by arc length; ``phi(s) -> (phi, phi', phi'')`` turns the platform."""
    s = np.asarray(s, dtype=float)
    th = theta0 + s / radius
    c, sn = np.cos(th), np.sin(th)
    p = np.asarray(center) + radius * np.column_stack([c, sn])
    t = np.column_stack([-sn, c])
    n = -np.column_stack([c, sn]) / radius
    f, f1, f2 = (np.zeros_like(s),) * 3 if phi is None else phi(s)
    return PathSample(s, p, t, n, f[:, None], f1[:, None], f2[:, None])


def quadratic_angle(a, b, c):
    return lambda s: (a + b * s + c * s**2, b + 2 * c * s, 2 * c * np.ones_like(s))


def spatial_turn(s, start, direction, curve=0.0):
    """A spatial motion (a straight line, bent in z by ``curve``) while the platform turns about
    two axes, one carried by the other: R(s) = Ra(t1(s)) Rb(t2(s)); w' and w'' in closed form."""
    s = np.asarray(s, dtype=float)
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    p = np.asarray(start) + s[:, None] * d + curve * np.outer(s**2, [0, 0, 1.0])
    t = np.broadcast_to(d, p.shape) + curve * np.outer(2 * s, [0, 0, 1.0])
    tt = curve * np.outer(2 * np.ones_like(s), [0, 0, 1.0])
    a, b = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    t1, t1d, t1dd = 0.4 * s + 0.3 * s**2, 0.4 + 0.6 * s, 0.6 * np.ones_like(s)
    t2, t2d, t2dd = 0.1 - 0.5 * s, -0.5 * np.ones_like(s), np.zeros_like(s)
    Ra = Rotation.from_rotvec(t1[:, None] * a)
    Rb = Rotation.from_rotvec(t2[:, None] * b)
    R = Ra * Rb
    bw = Ra.apply(b)  # the second axis in the world frame
    w1 = t1d[:, None] * a + t2d[:, None] * bw
    # d(bw)/ds = t1' a x bw
    w2 = t1dd[:, None] * a + t2dd[:, None] * bw + t2d[:, None] * t1d[:, None] * np.cross(a, bw)
    return PathSample(s, p, t, tt, R.as_rotvec(), w1, w2)


def rigid_planar():
    return square_planar("planar-rigid", mass=0.08)


# ------------------------------------------------------------------------------ rows vs dynamics
def _check_rows_against_dynamics(robot, sample):
    """At random (u, x, tensions): each equality row's residual is a fixed positive multiple of
    the Newton-Euler residual from cdpr.dynamics (rows are scaled), and the torques are those of
    dynamics.torques_from_tensions (the drum equation with the library's cable accelerations)."""
    cons = FullModel(robot).constraints(sample)
    poses = sample.poses(robot)
    rng = np.random.default_rng(1)
    for i in range(sample.N):
        ratios = []
        for _ in range(3):
            u, x = rng.uniform(-2, 2), rng.uniform(0, 2)
            tau = rng.uniform(robot.tension_min, robot.tension_max)
            z = np.concatenate([[u, x], tau])
            twist = sample.twists(robot, np.sqrt(x))[i]
            acc = sample.accelerations(robot, np.sqrt(x), u)[i]
            ne = kinematics.structure_matrix(robot, poses[i]) @ tau - dynamics.required_wrench(robot, poses[i], twist, acc)
            row = cons.physical()["A_eq"][i] @ z - cons.b_eq[i]
            ratios.append(row / ne)
            c_ref = dynamics.torques_from_tensions(robot, poses[i], twist, acc, tau)
            np.testing.assert_allclose(cons.torque_map[i] @ z, c_ref, rtol=1e-10, atol=1e-12)
        ratios = np.array(ratios)
        assert np.all(ratios > 0)
        np.testing.assert_allclose(ratios, np.broadcast_to(ratios[0], ratios.shape), rtol=1e-7)


@pytest.mark.parametrize("case", ["circle_point", "circle_rigid", "spatial"])
def test_rows_are_newton_euler_and_drum_equations(case):
    if case == "circle_point":
        robot, sample = default_robot(), circle([2.5, 2.5], 1.2, 0.3, np.linspace(0, 3, 4))
    elif case == "circle_rigid":
        robot, sample = rigid_planar(), circle([2.5, 2.5], 1.0, 0.3, np.linspace(0, 3, 4), quadratic_angle(0.1, 0.7, -0.2))
    else:
        robot, sample = load_robot(SPATIAL), spatial_turn(np.linspace(0, 0.8, 4), [-0.4, -0.2, 0.9], [1, 0.5, 0.2], 0.3)
    _check_rows_against_dynamics(robot, sample)


# ------------------------------------------------------------------------------ simplified quantities
@pytest.mark.parametrize("case", ["circle_rigid", "spatial"])
def test_simplified_path_quantities_against_finite_differences(case):
    if case == "circle_rigid":
        robot = rigid_planar()
        make = lambda s: circle([2.5, 2.5], 1.0, 0.3, s, quadratic_angle(0.1, 0.7, -0.2))  # noqa: E731
    else:
        robot = load_robot(SPATIAL)
        make = lambda s: spatial_turn(s, [-0.4, -0.2, 0.9], [1, 0.5, 0.2], 0.3)  # noqa: E731
    model = SimplifiedModel(robot)
    s = np.array([0.2, 0.5, 0.9])
    h = 1e-5
    red, up, dn = (model.reduced(make(s + e)) for e in (0.0, h, -h))
    # k = -l'(s) / r from the cable lengths of the library
    L = lambda ss: np.array([kinematics.cable_lengths(robot, q) for q in make(ss).poses(robot)])  # noqa: E731
    np.testing.assert_allclose(red["drum_rate"], -(L(s + h) - L(s - h)) / (2 * h) / robot.drum_radius,
                               rtol=1e-7, atol=1e-8)
    np.testing.assert_allclose(red["drum_rate_derivative"], (up["drum_rate"] - dn["drum_rate"]) / (2 * h),
                               rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(red["reduced_mass_derivative"], (up["reduced_mass"] - dn["reduced_mass"]) / (2 * h),
                               rtol=1e-6, atol=1e-9)
    # m_rid from the kinetic energy at unit path speed: 2 T = q'^T M q' + sum I k^2
    smp = make(s)
    for i, pose in enumerate(smp.poses(robot)):
        qp = smp.twists(robot, 1.0)[i]
        M = dynamics.mass_matrix(robot, pose)
        ref = qp @ M @ qp + np.sum(robot.drum_inertia * red["drum_rate"][i] ** 2)
        np.testing.assert_allclose(red["reduced_mass"][i], ref, rtol=1e-12)


# ------------------------------------------------------------------------------ full vs simplified
def _agree(robot, sample):
    full = guaranteed_acceleration(robot, sample, model="full")
    simp = guaranteed_acceleration(robot, sample, model="simplified")
    assert np.all(full.status == simp.status)
    assert np.any(full.status == "ok")
    # speeds compared squared: they are square roots of LP optima, and a zero range (the
    # acceleration best at rest holds at no speed) comes out as x ~ 1e-13, a speed ~ 1e-7
    for q, f in (("accel_max", 1), ("accel_min", 1), ("speed_max_accel", 2), ("speed_max_decel", 2)):
        a, b = getattr(full, q) ** f, getattr(simp, q) ** f
        fin = np.isfinite(a)
        assert np.array_equal(fin, np.isfinite(b)), q
        np.testing.assert_allclose(a[fin], b[fin], rtol=1e-9, atol=1e-9 * np.max(np.abs(a[fin]), initial=1.0), err_msg=q)
    return full


def test_full_and_simplified_agree_on_a_circle():
    robot = default_robot()
    idx = _agree(robot, circle([2.5, 2.5], 1.5, 0.0, np.linspace(0, 2 * np.pi * 1.5, 25)))
    # on a curve the speed ranges are finite
    ok = idx.status == "ok"
    assert np.all(np.isfinite(idx.speed_max_accel[ok]))


def test_full_and_simplified_agree_on_a_rotating_planar_platform():
    robot = rigid_planar()
    _agree(robot, circle([2.5, 2.5], 1.0, 0.3, np.linspace(0, 4, 17), quadratic_angle(0.1, 0.7, -0.2)))
    # a line with a linearly changing angle
    P = np.linspace([1.5, 2.0], [3.5, 3.0], 9)
    s = np.linalg.norm(P - P[0], axis=1)
    d = (P[-1] - P[0]) / s[-1]
    smp = PathSample(s, P, np.broadcast_to(d, P.shape), np.zeros_like(P), (0.2 + 0.3 * s)[:, None],
                     np.full((9, 1), 0.3), np.zeros((9, 1)))
    _agree(robot, smp)


def test_full_and_simplified_agree_on_a_turning_spatial_platform():
    robot = load_robot(SPATIAL)
    _agree(robot, spatial_turn(np.linspace(0, 0.8, 9), [-0.4, -0.2, 0.9], [1, 0.5, 0.2], 0.3))


def test_rotation_only_path_reports_rad_per_second():
    robot = rigid_planar()
    s = np.linspace(0, 1.0, 5)
    P = np.broadcast_to([2.5, 2.5], (5, 2))
    smp = PathSample(s, P, np.zeros((5, 2)), np.zeros((5, 2)), s[:, None], np.ones((5, 1)), np.zeros((5, 1)))
    idx = _agree(robot, smp)
    assert idx.unit == "rad"


# ------------------------------------------------------------------------------ independent LPs
def test_straight_line_matches_an_independent_linprog():
    """max u at rest along a line: linprog over the tensions with the library's S, M and torques."""
    robot = default_robot()
    P = np.array([[1.7, 3.6], [3.0, 2.2]])
    d = np.array([2.5, -3.0]) / np.hypot(2.5, -3.0)
    idx = guaranteed_acceleration(robot, P, d)
    for i, p in enumerate(P):
        S = kinematics.structure_matrix(robot, p)
        m = robot.m
        # variables [a, tau]: S tau + m g = m a d ; c = r tau + I (-l_ddot / r) with l_ddot = -(u.d) a
        ud = S.T @ d
        A_eq = np.column_stack([-robot.mass * d, S])
        C = np.column_stack([robot.drum_inertia * ud / robot.drum_radius, np.diag(robot.drum_radius)])
        res = linprog(np.r_[-1.0, np.zeros(m)], A_eq=A_eq, b_eq=-robot.mass * robot.gravity,
                      A_ub=np.vstack([C, -C]), b_ub=np.r_[robot.torque_max, robot.torque_max] * np.ones(2 * m),
                      bounds=[(None, None)] + list(zip(robot.tension_min * np.ones(m), robot.tension_max * np.ones(m))),
                      method="highs")
        assert res.status == 0
        np.testing.assert_allclose(idx.accel_max[i], res.x[0], rtol=1e-9)


def test_circle_max_speed_at_zero_path_acceleration_and_the_centripetal_force():
    """On a circle at constant speed (u = 0): the largest speed equals an LP built from the
    per-pose kinematics (cable accelerations) and dynamics, and the tensions found give the
    platform exactly the centripetal force m v^2 / R towards the centre."""
    robot = default_robot()
    Rad, c = 1.5, np.array([2.5, 2.5])
    smp = circle(c, Rad, 0.4, np.array([0.0, 1.0, 2.5, 4.0]))
    cons = constraints(robot, smp)
    e = np.zeros(cons.size)
    e[X] = 1.0
    sol = solve(cons.lp(e, {U: 0.0}))
    assert np.all(sol.status == 0)
    z = cons.expand(sol.x, {U: 0.0})
    m = robot.m
    for i in range(smp.N):
        p, t, pp = smp.position[i], smp.tangent[i], smp.tangent_derivative[i]
        S = kinematics.structure_matrix(robot, p)
        # per unit x: cable accelerations at speed 1 along t with acceleration p''
        lddot = kinematics.cable_accelerations(robot, p, t, pp)
        C_x = robot.drum_inertia * (-lddot / robot.drum_radius)
        A_eq = np.column_stack([-robot.mass * pp, S])
        C = np.column_stack([C_x, np.diag(robot.drum_radius * np.ones(m))])
        res = linprog(np.r_[-1.0, np.zeros(m)], A_eq=A_eq, b_eq=-robot.mass * robot.gravity,
                      A_ub=np.vstack([C, -C]), b_ub=np.r_[robot.torque_max, robot.torque_max] * np.ones(2 * m),
                      bounds=[(0, None)] + list(zip(robot.tension_min * np.ones(m), robot.tension_max * np.ones(m))),
                      method="highs")
        assert res.status == 0
        np.testing.assert_allclose(z[i, X], res.x[0], rtol=1e-8)
        # the cables and gravity give the centripetal force m v^2 / R towards the centre
        v2 = z[i, X]
        force = S @ cons.tensions(z)[i] + robot.mass * robot.gravity
        inward = (c - p) / Rad
        np.testing.assert_allclose(force, robot.mass * v2 / Rad * inward, rtol=1e-9, atol=1e-12)


def test_tradeoff_against_single_speed_lps():
    """The largest u over [0, V] is the smallest over x in [0, V^2] of the largest u at speed x."""
    robot = default_robot()
    smp = circle([2.5, 2.5], 1.5, 0.0, np.array([0.5, 2.0, 3.5]))
    idx = guaranteed_acceleration(robot, smp)
    V = np.array([0.0, 0.3, 0.6, 1.0])
    tr = acceleration_tradeoff(robot, smp, V)
    np.testing.assert_allclose(tr.accel_max[:, 0], idx.accel_max, rtol=1e-9)
    np.testing.assert_allclose(tr.accel_min[:, 0], idx.accel_min, rtol=1e-9)
    cons = constraints(robot, smp)
    e = np.zeros(cons.size)
    e[U] = 1.0
    for j, v in enumerate(V[1:], start=1):
        xs = np.linspace(0.0, v**2, 7)
        best_hi = np.full(smp.N, np.inf)
        best_lo = np.full(smp.N, -np.inf)
        for x in xs:
            hi, lo = solve(cons.lp(e, {X: x})), solve(cons.lp(-e, {X: x}))
            best_hi = np.minimum(best_hi, np.where(hi.status == 0, hi.objective, -np.inf))
            best_lo = np.maximum(best_lo, np.where(lo.status == 0, -lo.objective, np.inf))
        ok = np.isfinite(best_hi) & (best_hi >= best_lo)
        np.testing.assert_allclose(tr.accel_max[ok, j], best_hi[ok], rtol=1e-8, atol=1e-9)
        np.testing.assert_allclose(tr.accel_min[ok, j], best_lo[ok], rtol=1e-8, atol=1e-9)
        assert np.all(np.isnan(tr.accel_max[~ok, j]))
    # the guaranteed acceleration can only fall as the range grows
    assert np.all(np.diff(np.nan_to_num(tr.accel_max, nan=-np.inf), axis=1) <= 1e-9)


def test_tradeoff_plot_draws_the_curve():
    import matplotlib

    matplotlib.use("Agg")
    robot = default_robot()
    tr = acceleration_tradeoff(robot, circle([2.5, 2.5], 1.5, 0.0, np.array([1.0])), [0.0, 0.5, 1.0])
    ax = tr.plot(point=0)
    xs, ys = ax.lines[0].get_data()
    np.testing.assert_allclose(ys, tr.accel_max[0])
    np.testing.assert_allclose(xs, tr.speeds)


def test_line_sample_is_todays_straight_index():
    robot = default_robot()
    P = np.linspace([1.5, 4.0], [4.0, 1.0], 7)
    d = P[-1] - P[0]
    a = guaranteed_acceleration(robot, P, d)
    b = guaranteed_acceleration(robot, line_sample(P, d))
    np.testing.assert_array_equal(a.accel_max, b.accel_max)
    np.testing.assert_array_equal(a.speed_max_decel, b.speed_max_decel)
