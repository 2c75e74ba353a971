"""Motor speed limits (``speed_max`` per cable, rad/s), against independent computations.

The index's speed ranges must be the unlimited ones capped by the slowest motor's speed along the
direction (computed here from per-pose unit vectors), on both models and both backends; the
shortest guaranteed duration of a law must be the larger of the unlimited one and the one the
motors alone allow (from the law's own drum speeds); inverse dynamics must say 'speed_limit'
exactly where a drum turns faster than its motor allows.
"""

from __future__ import annotations

import numpy as np
import pytest

from cdpr.dynamics import drum_speeds
from cdpr.indices import guaranteed_acceleration
from cdpr.kinematics import unit_vectors
from cdpr.law_check import check_law
from cdpr.robot import RobotError
from cdpr.robot_file import default_robot, load_robot
from cdpr.tensions import inverse_dynamics
from cdpr.trajectory import StraightPath, law_states, make_law

D = np.array([2.5, -3.0])


def _cap(robot, P, d):
    """min_i r_i w_i / |u_i . d| from the per-pose kinematics."""
    d = np.asarray(d, float) / np.linalg.norm(d)
    out = []
    for p in P:
        ud = np.abs(unit_vectors(robot, p) @ d)
        out.append(min((r * w / a for r, w, a in zip(robot.drum_radius, robot.speed_max, ud) if a > 0), default=np.inf))
    return np.array(out)


def test_no_limit_by_default_and_per_cable_values():
    robot = default_robot()
    assert np.all(np.isinf(robot.speed_max)) and not robot.has_speed_limits
    r = load_robot(None, ["defaults.speed_max=30", "cables.2.speed_max=12"])
    np.testing.assert_array_equal(r.speed_max, [30.0, 12.0, 30.0, 30.0])
    assert r.has_speed_limits
    with pytest.raises(RobotError, match=r"cables\.3\.speed_max: must be > 0 rad/s"):
        robot.replace(speed_max=[1.0, 1.0, 0.0, 1.0])
    with pytest.raises(RobotError, match=r"cables\.\*\.speed_max: expected 4 values \[rad/s\]"):
        robot.replace(speed_max=[1.0, 2.0])


@pytest.mark.parametrize("model", ["full", "simplified"])
@pytest.mark.parametrize("solver", ["fast", "reference"])
def test_speed_ranges_are_capped_by_the_slowest_motor(model, solver):
    free = default_robot()
    limited = free.replace(speed_max=[300.0, 120.0, 400.0, 200.0])
    # 120 points on the fast backend, the first 40 of them on the reference (one linprog call per
    # LP); both have capped and uncapped ranges
    P = np.random.default_rng(4).uniform(0.4, 4.6, (120, 2))[: 120 if solver == "fast" else 40]
    a = guaranteed_acceleration(free, P, D, model=model, solver=solver)
    b = guaranteed_acceleration(limited, P, D, model=model, solver=solver)
    cap = _cap(limited, P, D)
    np.testing.assert_array_equal(a.status, b.status)
    ok = a.status == "ok"
    # the accelerations at rest do not depend on speed limits
    np.testing.assert_allclose(b.accel_max[ok], a.accel_max[ok], rtol=1e-12)
    np.testing.assert_allclose(b.accel_min[ok], a.accel_min[ok], rtol=1e-12)
    for free_v, lim_v, opt in ((a.speed_max_accel, b.speed_max_accel, b.accel_speed),
                               (a.speed_max_decel, b.speed_max_decel, b.decel_speed)):
        expected = np.minimum(free_v[ok], cap[ok])
        np.testing.assert_allclose(lim_v[ok], expected, rtol=1e-9, atol=1e-9)
        capped = cap[ok] < free_v[ok] * (1 - 1e-6)
        assert capped.sum() >= 10 and (~capped).sum() >= 1  # both cases present
        # the cables whose motor ends the range are named, and only where it does
        names = [opt.active_names(i, limited.cable_names) for i in np.flatnonzero(ok)]
        flagged = np.array([any(n.endswith("speed_max") for n in nm) for nm in names])
        np.testing.assert_array_equal(flagged, capped)


def test_min_duration_is_the_larger_of_the_index_and_the_motors():
    free = default_robot()
    w = 8.0  # rad/s: 0.8 m/s of cable, below the unlimited speed ranges everywhere on the path
    limited = free.replace(speed_max=np.full(4, w))
    path = StraightPath((1.5, 4.0), (4.0, 1.0))
    law = make_law("poly5", duration=1.54, length=path.length)
    chk_free = check_law(free, path, law)
    chk = check_law(limited, path, law)
    assert chk_free.feasible and not chk.feasible
    assert chk.first_violation["limit"] == "speed"
    # the motors alone: |u_i . d| v(t) <= r w at every sample; v scales as 1/T
    U = np.stack([unit_vectors(limited, p) for p in chk.positions])
    cable_speed_at_T = np.max(np.abs(U @ path.direction), axis=1) * chk.speed  # at T = 1.54 s
    T_motor = float(np.max(cable_speed_at_T * law.duration / (limited.drum_radius[0] * w)))
    assert chk.min_duration == pytest.approx(max(chk_free.min_duration, T_motor), rel=1e-9)
    assert T_motor > chk_free.min_duration
    # at that duration the law is guaranteed, and its drums reach the limit
    at = check_law(limited, path, make_law("poly5", duration=chk.min_duration * (1 + 1e-9), length=path.length))
    assert at.feasible
    below = check_law(limited, path, make_law("poly5", duration=chk.min_duration * (1 - 1e-6), length=path.length))
    assert not below.feasible and below.first_violation["limit"] == "speed"


def test_inverse_dynamics_flags_drums_faster_than_their_motor():
    robot = default_robot().replace(speed_max=np.full(4, 15.0))
    path = StraightPath((1.5, 4.0), (4.0, 1.0))
    law = make_law("poly5", duration=1.54, length=path.length)
    t = np.linspace(0.0, law.duration, 61)
    q, v, a = law_states(robot, path, law, t)
    res = inverse_dynamics(robot, q, v, a)
    beta = np.stack([drum_speeds(robot, qq, vv) for qq, vv in zip(q, v)])
    np.testing.assert_allclose(res.drum_speed, beta, rtol=1e-12, atol=1e-12)
    too_fast = np.any(np.abs(beta) > 15.0, axis=1)
    assert too_fast.any() and (~too_fast).any()
    np.testing.assert_array_equal(res.status == "speed_limit", too_fast)
    # tensions and torques are still reported there: the limit is the motion's, not the cables'
    assert np.all(np.isfinite(res.torque[too_fast]))


@pytest.mark.parametrize("motion", ["1R2T", "3R3T"])
def test_drum_speeds_of_rigid_platforms_equal_the_per_pose_ones(motion):
    from strategies import ring_robot

    rng = np.random.default_rng(5)
    cables = {"1R2T": 4, "3R3T": 8}[motion]
    robot = ring_robot(rng, motion, cables, gravity="random", attachment_noise=0.1, torque_max_range=(1.0, 5.0))
    q = np.zeros((5, robot.n))
    q[:, : robot.d] = rng.uniform(-0.3, 0.3, (5, robot.d))
    q[:, robot.d :] = rng.uniform(-0.2, 0.2, (5, robot.n - robot.d))
    v = rng.normal(size=(5, robot.n))
    res = inverse_dynamics(robot, q, v, np.zeros_like(v))
    expected = np.stack([drum_speeds(robot, qq, vv) for qq, vv in zip(q, v)])
    np.testing.assert_allclose(res.drum_speed, expected, rtol=1e-12, atol=1e-12)
