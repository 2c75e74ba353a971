"""The guaranteed-acceleration index: full against simplified model, optimality against an
independent formulation built from the per-pose library functions, feasibility of every reported
optimum, physical scaling laws, statuses."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from cdpr import dynamics, kinematics
from cdpr.indices import direction_frame, guaranteed_acceleration, index_along_path, max_force
from cdpr.robot import Robot
from cdpr.robot_file import default_robot

START, END = np.array([1.5, 4.0]), np.array([4.0, 1.0])


def random_robot(seed: int, motion: str, gravity: bool) -> Robot:
    """A well-posed random robot: anchors near the corners of a box, crossing cables."""
    rng = np.random.default_rng(seed)
    d = 2 if motion in ("2T", "1R2T") else 3
    n = {"2T": 2, "1R2T": 3, "3T": 3, "3R3T": 6}[motion]
    m = int(rng.integers(n + 1, n + 3)) if d == 2 else int(rng.integers(max(n + 1, 4), 9))
    size = rng.uniform(2.0, 6.0, d)
    corners = np.array(np.meshgrid(*[[0, 1]] * d)).reshape(d, -1).T
    anchors = np.array([corners[i % len(corners)] * size for i in range(m)]) + rng.uniform(-0.2, 0.2, (m, d)) * size
    anchors = np.clip(anchors, 0, size)
    kw = {}
    if motion in ("1R2T", "3R3T"):
        kw["attachments"] = rng.uniform(-0.15, 0.15, (m, d))
        kw["inertia"] = 0.05 if d == 2 else np.diag(rng.uniform(0.02, 0.1, 3))
    tmin = rng.uniform(0.5, 2.0)
    return Robot(
        motion=motion,
        anchors=anchors,
        mass=rng.uniform(0.5, 3.0),
        drum_radius=rng.uniform(0.03, 0.1, m),
        drum_inertia=rng.uniform(1e-4, 5e-3, m),
        tension_min=tmin,
        tension_max=tmin + rng.uniform(20, 80, m),
        torque_max=rng.uniform(2.0, 6.0, m),
        gravity=(np.eye(d)[-1] * -9.81 * 0.2) if gravity else None,
        frame_max=size,
        frame_min=np.zeros(d),
        **kw,
    )


def independent_accel_lp(robot, position, direction, sign):
    """max sign * a_d from the per-pose library functions (not the batched builders).

    Torques are affine in the tensions: c(tau) = r tau + I alpha(a(tau)), with
    a(tau) = M^-1 (S tau + w_g); linearised exactly by evaluating at the unit vectors.
    """
    pose = kinematics.default_pose(robot, position)
    S = kinematics.structure_matrix(robot, pose)
    M = dynamics.mass_matrix(robot, pose)
    wg = dynamics.gravity_wrench(robot)
    d_, O = direction_frame(direction)
    m, n, dim = robot.m, robot.n, robot.d
    zero_twist = np.zeros(n)

    def accel_of(tau):
        return np.linalg.solve(M, S @ tau + wg)

    def torque_of(tau):
        return dynamics.torques_from_tensions(robot, pose, zero_twist, accel_of(tau), tau)

    c0 = torque_of(np.zeros(m))
    C = np.column_stack([torque_of(e) - c0 for e in np.eye(m)])
    A0 = accel_of(np.zeros(m))
    A = np.column_stack([accel_of(e) - A0 for e in np.eye(m)])
    # a = A tau + A0: along d, across d zero, angular zero
    sel = np.vstack([O.T @ np.eye(n)[:dim], np.eye(n)[dim:]])
    res = linprog(
        -sign * (d_ @ A[:dim]),
        A_eq=sel @ A,
        b_eq=-(sel @ A0),
        A_ub=np.vstack([C, -C]),
        b_ub=np.concatenate([robot.torque_max - c0, robot.torque_max + c0]),
        bounds=list(zip(robot.tension_min, robot.tension_max)),
        method="highs",
    )
    if res.status != 0:
        return res.status, None
    return 0, float(d_ @ (A[:dim] @ res.x + A0[:dim]))


def check_feasible(robot, position, direction, accel, speed, tension, torque, tol=1e-8):
    """The tensions hold their limits, produce the acceleration, and the torques are right."""
    pose = kinematics.default_pose(robot, position)
    d_ = np.asarray(direction) / np.linalg.norm(direction)
    span = robot.tension_max - robot.tension_min
    assert np.all(tension >= robot.tension_min - tol * span)
    assert np.all(tension <= robot.tension_max + tol * span)
    S = kinematics.structure_matrix(robot, pose)
    M = dynamics.mass_matrix(robot, pose)
    a = np.linalg.solve(M, S @ tension + dynamics.gravity_wrench(robot))
    expected = np.zeros(robot.n)
    expected[: robot.d] = accel * d_
    assert np.allclose(a, expected, rtol=1e-9, atol=1e-9 * max(1.0, abs(accel)))
    twist = np.zeros(robot.n)
    twist[: robot.d] = speed * d_
    c = dynamics.torques_from_tensions(robot, pose, twist, expected, tension)
    assert np.allclose(c, torque, rtol=1e-9, atol=1e-9 * robot.torque_max.max())
    assert np.all(np.abs(c) <= robot.torque_max * (1 + tol))


# ------------------------------------------------------------------------------ case study
@pytest.fixture(scope="module")
def thesis():
    robot = default_robot()
    return robot, index_along_path(robot, START, END, 41, model="full"), index_along_path(robot, START, END, 41, model="simplified")


def test_case_study_full_equals_simplified(thesis):
    _, full, simp = thesis
    assert np.all(full.status == "ok") and np.all(simp.status == "ok")
    for a, b in [
        (full.accel_max, simp.accel_max),
        (full.accel_min, simp.accel_min),
        (full.speed_max_accel, simp.speed_max_accel),
        (full.speed_max_decel, simp.speed_max_decel),
    ]:
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=0)


def test_case_study_optima_feasible_and_not_beaten(thesis):
    robot, full, _ = thesis
    for i in range(0, 41, 5):
        p = full.positions[i]
        for sign, a, v, opt, spd in ((1, full.accel_max, full.speed_max_accel, full.accel, full.accel_speed),
                                     (-1, full.accel_min, full.speed_max_decel, full.decel, full.decel_speed)):
            check_feasible(robot, p, full.direction, a[i], 0.0, opt.tension[i], opt.torque[i])
            check_feasible(robot, p, full.direction, a[i], v[i], spd.tension[i], spd.torque[i])
            status, best = independent_accel_lp(robot, p, full.direction, sign)
            assert status == 0
            assert best == pytest.approx(a[i], rel=1e-9, abs=1e-12)


def test_case_study_speed_range_is_tight(thesis):
    """Just above v_max the acceleration a_max is no longer attainable (independent LP)."""
    robot, full, _ = thesis
    i = 10
    p, d_ = full.positions[i], full.direction
    for a, v in ((full.accel_max, full.speed_max_accel), (full.accel_min, full.speed_max_decel)):
        for factor, feasible in ((1.0 - 1e-6, True), (1.0 + 1e-4, False)):
            assert _attainable(robot, p, d_, a[i], v[i] * factor) == feasible


def _attainable(robot, position, direction, accel, speed):
    pose = kinematics.default_pose(robot, position)
    d_ = np.asarray(direction) / np.linalg.norm(direction)
    S = kinematics.structure_matrix(robot, pose)
    a = np.zeros(robot.n)
    a[: robot.d] = accel * d_
    twist = np.zeros(robot.n)
    twist[: robot.d] = speed * d_
    w = dynamics.required_wrench(robot, pose, twist, a)
    alpha = dynamics.drum_accelerations(robot, pose, twist, a)
    lo = np.maximum(robot.tension_min, (-robot.torque_max - robot.drum_inertia * alpha) / robot.drum_radius)
    hi = np.minimum(robot.tension_max, (robot.torque_max - robot.drum_inertia * alpha) / robot.drum_radius)
    if np.any(lo > hi):
        return False
    res = linprog(np.zeros(robot.m), A_eq=S, b_eq=w, bounds=list(zip(lo, hi)), method="highs")
    return res.status == 0


def test_case_study_max_force_index_matches_when_torques_do_not_bind(thesis):
    """At rest the torque limits do not bind on the case study, so a_max is the sec. 3.2 index."""
    robot, full, _ = thesis
    assert not np.any(full.accel.active & 12)  # no torque bit at the acceleration optimum
    mf = max_force(robot, full.positions, full.direction, torque_limits=True)
    np.testing.assert_allclose(mf.acceleration, full.accel_max, rtol=1e-9)
    mf_dec = max_force(robot, full.positions, -full.direction, torque_limits=True)
    np.testing.assert_allclose(-mf_dec.acceleration, full.accel_min, rtol=1e-9)


def test_case_study_speed_ranges_set_by_torque_limits(thesis):
    """The speed range ends where a motor torque reaches its limit (the only v-dependent rows)."""
    _, full, _ = thesis
    assert np.all(np.any(full.accel_speed.active & 12, axis=1))
    assert np.all(np.any(full.decel_speed.active & 12, axis=1))


def test_mass_scaling_when_torques_inactive():
    robot = default_robot()
    a = index_along_path(robot, START, END, 9)
    b = index_along_path(robot.replace(mass=2 * robot.mass), START, END, 9)
    assert not np.any(a.accel.active & 12) and not np.any(b.accel.active & 12)
    np.testing.assert_allclose(b.accel_max, a.accel_max / 2, rtol=1e-9)
    np.testing.assert_allclose(b.accel_min, a.accel_min / 2, rtol=1e-9)


@pytest.mark.parametrize("k", [0.5, 3.0])
def test_time_scaling_of_limits(k):
    """Forces x k^2 (tension and torque limits, gravity) => accelerations x k^2, speeds x k."""
    robot = random_robot(7, "1R2T", gravity=True)
    scaled = robot.replace(
        tension_min=robot.tension_min * k**2,
        tension_max=robot.tension_max * k**2,
        torque_max=robot.torque_max * k**2,
        gravity=robot.gravity * k**2,
    )
    P = 0.5 * (robot.frame_min + robot.frame_max) + np.array([[0.1, -0.2], [0.3, 0.1]])
    d_ = np.array([1.0, 0.4])
    a = guaranteed_acceleration(robot, P, d_)
    b = guaranteed_acceleration(scaled, P, d_)
    np.testing.assert_allclose(b.accel_max, a.accel_max * k**2, rtol=1e-9)
    np.testing.assert_allclose(b.accel_min, a.accel_min * k**2, rtol=1e-9)
    np.testing.assert_allclose(b.speed_max_accel, a.speed_max_accel * k, rtol=1e-8)
    np.testing.assert_allclose(b.speed_max_decel, a.speed_max_decel * k, rtol=1e-8)


def test_drum_scaling_leaves_index_unchanged():
    """r x s, I x s^2, c_max x s: the torques scale by s and nothing else changes."""
    robot = default_robot()
    s = 2.5
    scaled = robot.replace(drum_radius=robot.drum_radius * s, drum_inertia=robot.drum_inertia * s**2,
                           torque_max=robot.torque_max * s)
    a = index_along_path(robot, START, END, 7)
    b = index_along_path(scaled, START, END, 7)
    np.testing.assert_allclose(b.accel_max, a.accel_max, rtol=1e-9)
    np.testing.assert_allclose(b.speed_max_accel, a.speed_max_accel, rtol=1e-8)
    np.testing.assert_allclose(b.speed_max_decel, a.speed_max_decel, rtol=1e-8)


def test_heavier_drums_shrink_the_speed_range():
    robot = default_robot()
    a = index_along_path(robot, START, END, 7)
    b = index_along_path(robot.replace(drum_inertia=robot.drum_inertia * 2), START, END, 7)
    assert np.all(b.speed_max_accel < a.speed_max_accel)
    assert np.all(b.accel_max <= a.accel_max + 1e-12)


# ------------------------------------------------------------------------------ random robots
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**31 - 1),
    motion=st.sampled_from(["2T", "1R2T", "3T", "3R3T"]),
    gravity=st.booleans(),
)
def test_random_robots_full_equals_simplified_and_optimal(seed, motion, gravity):
    robot = random_robot(seed, motion, gravity)
    rng = np.random.default_rng(seed + 1)
    centre = 0.5 * (robot.frame_min + robot.frame_max)
    half = 0.5 * (robot.frame_max - robot.frame_min)
    P = centre + rng.uniform(-0.4, 0.4, (3, robot.d)) * half
    direction = rng.normal(size=robot.d)
    full = guaranteed_acceleration(robot, P, direction, model="full")
    simp = guaranteed_acceleration(robot, P, direction, model="simplified")
    np.testing.assert_array_equal(full.status, simp.status)
    ok = full.status == "ok"
    # accelerations to 1e-9 relative; speed ranges compared as v^2 (what the LPs optimise), to 1e-9
    # relative or 1e-8 m^2/s^2: v^2 enters the torque rows with coefficients I b_1 / r of ~1e-3, so
    # the LP tolerance on a torque (~1e-11 N m) moves it by ~1e-8; near a zero range v = sqrt(v^2)
    # then reads up to 1e-4 m/s
    for a, b, floor in [
        (full.accel_max, simp.accel_max, 1e-12),
        (full.accel_min, simp.accel_min, 1e-12),
        (full.speed_max_accel**2, simp.speed_max_accel**2, 1e-8),
        (full.speed_max_decel**2, simp.speed_max_decel**2, 1e-8),
    ]:
        assert np.all(np.abs(a[ok] - b[ok]) <= 1e-9 * np.abs(a[ok]) + floor)
    for i in np.flatnonzero(ok):
        for sign, a, v, opt, spd in ((1, full.accel_max, full.speed_max_accel, full.accel, full.accel_speed),
                                     (-1, full.accel_min, full.speed_max_decel, full.decel, full.decel_speed)):
            check_feasible(robot, P[i], direction, a[i], 0.0, opt.tension[i], opt.torque[i])
            check_feasible(robot, P[i], direction, a[i], v[i], spd.tension[i], spd.torque[i])
            status, best = independent_accel_lp(robot, P[i], direction, sign)
            assert status == 0
            assert best == pytest.approx(a[i], rel=1e-8, abs=1e-10)
    for i in np.flatnonzero(full.status == "infeasible"):
        assert independent_accel_lp(robot, P[i], direction, 1)[0] == 2


# ------------------------------------------------------------------------------ statuses
def test_statuses_outside_singular_infeasible():
    robot = default_robot()
    P = np.array([[6.0, 1.0], [0.0, 0.0], [2.5, 2.5]])
    res = guaranteed_acceleration(robot, P, [1.0, 0.0])
    assert list(res.status) == ["outside_frame", "singular", "ok"]
    assert np.isnan(res.accel_max[:2]).all() and np.isfinite(res.accel_max[2])
    # all four cables pull upwards: nothing balances the platform across a horizontal line
    top = Robot(motion="2T", anchors=[[0, 5], [2, 5], [3, 5], [5, 5]], mass=1.0, drum_radius=0.1,
                drum_inertia=1e-4, tension_min=0.1, tension_max=10, torque_max=2,
                frame_min=[0, 0], frame_max=[5, 5])
    res = guaranteed_acceleration(top, [[2.5, 2.0]], [1.0, 0.0])
    assert list(res.status) == ["infeasible"]
    assert independent_accel_lp(top, [2.5, 2.0], [1.0, 0.0], 1)[0] == 2


def test_path_arclength_and_direction():
    res = index_along_path(default_robot(), START, END, 5)
    assert res.s[-1] == pytest.approx(3.905124837953327)
    np.testing.assert_allclose(res.direction, (END - START) / np.linalg.norm(END - START))
    np.testing.assert_allclose(res.positions[-1], END)
    with pytest.raises(ValueError, match="model"):
        index_along_path(default_robot(), START, END, 5, model="nope")
