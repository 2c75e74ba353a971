"""Inverse dynamics: tensions and motor torques for a motion, checked independently.

* the drum accelerations against finite differences of the cable lengths along the law;
* the torques against the drum equation with an independently written ``l_ddot`` (docs/conventions.md);
* the thesis method against an independent HiGHS LP over tensions *and* torques;
* inverse dynamics followed by the forward dynamics of :mod:`cdpr.dynamics` reproduces the
  acceleration, over random robots of all four motion types;
* the ``cdpr torques`` command.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from cdpr.cli import main
from cdpr.dynamics import gyroscopic_term, gravity_wrench, mass_matrix, platform_acceleration
from cdpr.kinematics import cable_lengths, structure_matrix
from cdpr.robot_file import default_robot
from cdpr.tensions import TENSION_METHODS, inverse_dynamics, torque_tension_bounds
from cdpr.trajectory import StraightPath, make_law
from test_tensions import MOTIONS, assert_admissible, random_robot, well_conditioned

DURATION = 1.54


def case_study_motion(samples=201, duration=DURATION, law="poly5"):
    """The sec. 4.5 straight-line rest-to-rest motion: times, poses, twists, accelerations."""
    path = StraightPath([1.5, 4.0], [4.0, 1.0])
    lw = make_law(law, duration=duration, length=path.length)
    t = np.linspace(0.0, duration, samples)
    s, v, a = lw.evaluate(t)
    return t, path.position(s), v[:, None] * path.direction, a[:, None] * path.direction, path, lw


def point_drum_accelerations(robot, p, v, a):
    """alpha = -l_ddot / r with l_ddot = -u.a + (|v|^2 - (u.v)^2) / l (docs/conventions.md), written afresh."""
    L = robot.anchors - p
    lengths = np.linalg.norm(L, axis=1)
    u = L / lengths[:, None]
    l_ddot = -u @ a + (v @ v - (u @ v) ** 2) / lengths
    return -l_ddot / robot.drum_radius


def full_lp(robot, pose, w, alpha, sense=1.0):
    """Independent LP over x = (tau, c): S tau = w, c - r tau = I alpha, both within limits."""
    m = robot.m
    S = structure_matrix(robot, pose)
    A_eq = np.block([[S, np.zeros((robot.n, m))], [-np.diag(robot.drum_radius), np.eye(m)]])
    b_eq = np.concatenate([w, robot.drum_inertia * alpha])
    bounds = list(zip(robot.tension_min, robot.tension_max)) + list(zip(-robot.torque_max, robot.torque_max))
    res = linprog(np.r_[sense * np.ones(m), np.zeros(m)], A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs-ipm")
    return res.x if res.status == 0 else None


# ------------------------------------------------------------------------------- case study
def test_case_study_law_with_the_thesis_method():
    robot = default_robot()
    t, q, v, a, path, law = case_study_motion(samples=101)
    r = inverse_dynamics(robot, q, v, a)
    assert r.method == "thesis" and r.tension.shape == (101, 4) and r.torque.shape == (101, 4)
    assert np.all(r.status == "ok")
    for k in range(len(t)):
        # no gravity, point platform: the cables must supply m a
        assert np.allclose(r.wrench[k], robot.mass * a[k], rtol=0, atol=1e-14)
        assert_admissible(robot, q[k], robot.mass * a[k], r.tension[k])
        alpha = point_drum_accelerations(robot, q[k], v[k], a[k])
        assert np.allclose(r.drum_acceleration[k], alpha, rtol=1e-12, atol=1e-12)
        assert np.allclose(r.torque[k], robot.drum_radius * r.tension[k] + robot.drum_inertia * alpha,
                           rtol=0, atol=1e-14)
    assert np.all(np.abs(r.torque) <= robot.torque_max)


def test_drum_accelerations_match_finite_differences_of_cable_lengths():
    robot = default_robot()
    t, q, v, a, path, law = case_study_motion(samples=41)
    r = inverse_dynamics(robot, q, v, a)
    h = 1e-4
    inner = slice(1, -1)  # central differences need both neighbours inside the law
    lengths = {}
    for shift in (-h, 0.0, h):
        s, _, _ = law.evaluate(t[inner] + shift)
        lengths[shift] = np.array([cable_lengths(robot, p) for p in path.position(s)])
    l_ddot = (lengths[h] - 2 * lengths[0.0] + lengths[-h]) / h**2
    assert np.allclose(r.drum_acceleration[inner], -l_ddot / robot.drum_radius, atol=1e-4)


@pytest.mark.parametrize("objective", ["min-sum", "max-sum"])
def test_thesis_optimum_equals_independent_lp_over_tensions_and_torques(objective):
    robot = default_robot().replace(torque_max=np.full(4, 0.09))  # torque limits now bite
    t, q, v, a, *_ = case_study_motion(samples=41)
    r = inverse_dynamics(robot, q, v, a, objective=objective)
    sense = 1.0 if objective == "min-sum" else -1.0
    for k in range(len(t)):
        alpha = point_drum_accelerations(robot, q[k], v[k], a[k])
        x = full_lp(robot, q[k], robot.mass * a[k], alpha, sense)
        if x is None:
            assert r.status[k] == "infeasible"
            continue
        assert r.status[k] == "ok"
        assert r.tension[k].sum() == pytest.approx(x[:4].sum(), rel=1e-8, abs=1e-10)
        assert np.all(np.abs(r.torque[k]) <= robot.torque_max * (1 + 1e-8))
    assert np.any(r.status == "infeasible") and np.any(r.status == "ok")


def test_torque_limit_status_and_the_thesis_method_using_the_null_space():
    robot = default_robot().replace(torque_max=np.full(4, 0.09))
    t, q, v, a, *_ = case_study_motion(samples=41)
    thesis = inverse_dynamics(robot, q, v, a, method="thesis")
    for method in ("lp", "qp", "pinv", "closed-form", "improved-closed-form"):
        r = inverse_dynamics(robot, q, v, a, method=method)
        found = np.isin(r.status, ["ok", "torque_limit"])
        over = np.any(np.abs(r.torque) > robot.torque_max * (1 + 1e-8), axis=1)
        assert np.array_equal(r.status == "torque_limit", found & over), method
        # whatever another method achieves within the motors, the thesis's LP achieves too
        assert np.all(thesis.ok[r.ok]), method
    lp = inverse_dynamics(robot, q, v, a, method="lp")
    # and strictly more: it trades tension in the null space for torque margin
    assert thesis.ok.sum() > lp.ok.sum()


def test_torque_tension_bounds_are_the_drum_equation_inverted():
    robot = default_robot()
    alpha = np.array([[10.0, -20.0, 0.0, 95.0]])
    lo, hi = torque_tension_bounds(robot, alpha)
    c_lo = robot.drum_radius * lo + robot.drum_inertia * alpha
    c_hi = robot.drum_radius * hi + robot.drum_inertia * alpha
    assert np.allclose(c_lo, -robot.torque_max) and np.allclose(c_hi, robot.torque_max)


# ------------------------------------------------------------------------------- properties
@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.tuples(st.sampled_from(MOTIONS), st.integers(0, 3), st.integers(0, 2**32 - 1)))
def test_inverse_then_forward_dynamics_reproduces_the_motion(case):
    robot, pose = random_robot(*case)
    assume(well_conditioned(robot, pose))
    rng = np.random.default_rng(case[2] + 11)
    twist = 0.3 * rng.normal(size=robot.n)
    S = structure_matrix(robot, pose)
    tau = robot.tension_min + rng.uniform(0.1, 0.9, robot.m) * (robot.tension_max - robot.tension_min)
    # the acceleration that an interior tension vector produces: a solution exists
    acc = np.linalg.solve(mass_matrix(robot, pose),
                          S @ tau - gyroscopic_term(robot, pose, twist) + gravity_wrench(robot))
    for method in TENSION_METHODS:
        r = inverse_dynamics(robot, pose, twist, acc, method=method)
        if method in ("lp", "qp"):
            assert r.status[0] in ("ok", "torque_limit"), method
        if r.status[0] in ("ok", "torque_limit"):
            assert_admissible(robot, pose, r.wrench[0], r.tension[0])
            back = platform_acceleration(robot, pose, twist, r.torque[0])
            assert np.allclose(back, acc, rtol=1e-8, atol=1e-8 * max(1.0, np.max(np.abs(acc)))), method
        if method == "thesis":
            # feasible for the thesis LP exactly when the independent (tau, c) LP is
            x = full_lp(robot, pose, r.wrench[0], r.drum_acceleration[0])
            assert (x is not None) == (r.status[0] == "ok")
            if r.status[0] == "ok":
                assert np.all(np.abs(r.torque[0]) <= robot.torque_max * (1 + 1e-8))


# ------------------------------------------------------------------------------- statuses
@pytest.mark.parametrize("method", TENSION_METHODS)
def test_huge_acceleration_is_infeasible_and_singular_poses_are_flagged(method):
    robot = default_robot()
    q = np.array([[2.0, 3.0], [0.0, 0.0], [2.0, 3.0]])
    v = np.zeros((3, 2))
    a = np.array([[500.0, 0.0], [0.0, 0.0], [0.1, 0.0]])
    r = inverse_dynamics(robot, q, v, a, method=method)
    assert r.status.tolist() == ["infeasible", "singular", "ok"]
    assert np.all(np.isnan(r.tension[:2])) and np.all(np.isnan(r.torque[:2]))
    assert np.all(np.isfinite(r.torque[2]))


def test_statics_under_gravity():
    robot = default_robot().replace(gravity=[0.0, -9.81], tension_max=np.full(4, 5.0), torque_max=np.full(4, 1.0))
    pose = np.array([2.5, 3.0])
    r = inverse_dynamics(robot, pose, [0.0, 0.0], [0.0, 0.0])
    assert r.status[0] == "ok"
    assert np.allclose(r.wrench[0], [0.0, robot.mass * 9.81])
    assert_admissible(robot, pose, [0.0, robot.mass * 9.81], r.tension[0], hi=robot.tension_max)
    # at rest the drums do not accelerate, so the torques are r tau
    assert np.allclose(r.drum_acceleration, 0.0) and np.allclose(r.torque, robot.drum_radius * r.tension)


def test_bad_input_raises():
    robot = default_robot()
    with pytest.raises(ValueError, match="twists"):
        inverse_dynamics(robot, [[2, 2]], [[0, 0, 0]], [[0, 0]])
    with pytest.raises(ValueError, match="method"):
        inverse_dynamics(robot, [[2, 2]], [[0, 0]], [[0, 0]], method="nope")


# ------------------------------------------------------------------------------- command line
def test_cli_torques_json_matches_the_api(capsys):
    assert main(["torques", "--samples", "21", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "thesis" and out["objective"] == "min-sum"
    assert out["cable_names"] == ["1", "2", "3", "4"]
    t, q, v, a, *_ = case_study_motion(samples=21)
    r = inverse_dynamics(default_robot(), q, v, a)
    assert np.allclose(out["time"], t)
    assert np.allclose(np.array(out["tension"], float), r.tension, rtol=1e-12, atol=1e-15)
    assert np.allclose(np.array(out["torque"], float), r.torque, rtol=1e-12, atol=1e-15)
    assert out["status"] == r.status.tolist()


def test_cli_torques_table_and_options(capsys):
    args = ["torques", "--start", "1,1", "--end", "4,4", "--law", "trapezoid", "--duration", "3",
            "--samples", "50", "--method", "qp"]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "qp" in text and "c1 [N m]" in text
    assert len(text.splitlines()) < 40  # subsampled, not 50 rows
    assert main(["torques", "--method", "lp", "--objective", "max-sum", "--samples", "5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["objective"] == "max-sum" and len(out["status"]) == 5


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--start", "1,2,3"], "--start"),
        (["--end", "9,9"], "--end"),
        (["--duration", "-1"], "--duration"),
        (["--samples", "1"], "--samples"),
        (["--start", "2,2", "--end", "2,2"], "--end"),
    ],
)
def test_cli_torques_bad_input_is_one_line_exit_2(capsys, args, needle):
    assert main(["torques", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and needle in err


RIGID_ROBOT = """\
format: cdpr-robot/1
units: SI
name: rigid-test
motion: planar-rigid
platform: {mass: 1.0, inertia: 0.05}
defaults: {drum_radius: 0.05, drum_inertia: 1.0e-4, tension_min: 1.0, tension_max: 100.0, torque_max: 5.0}
cables:
  - {anchor: [0, 0], attachment: [-0.2, -0.1]}
  - {anchor: [4, 0], attachment: [0.2, -0.1]}
  - {anchor: [4, 3], attachment: [0.2, 0.1]}
  - {anchor: [0, 3], attachment: [-0.2, 0.1]}
  - {anchor: [2, 3], attachment: [0.0, 0.1]}
"""


def test_cli_torques_on_a_rigid_body_with_fixed_orientation(tmp_path, capsys):
    from cdpr.robot_file import load_robot

    path = tmp_path / "rigid.yaml"
    path.write_text(RIGID_ROBOT)
    args = ["torques", str(path), "--start", "1,1", "--end", "3,2", "--duration", "2", "--samples", "9",
            "--orientation", "0.1", "--json"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    robot = load_robot(str(path))
    tension = np.array(out["tension"], float)
    assert tension.shape == (9, 5) and out["status"] == ["ok"] * 9
    # the cables hold the rotation still while the platform translates: no net moment
    lw = make_law("poly5", duration=2.0, length=np.hypot(2.0, 1.0))
    s, _, acc = lw.evaluate(np.array(out["time"]))
    direction = np.array([2.0, 1.0]) / np.hypot(2.0, 1.0)
    for k in range(9):
        pose = np.r_[np.array([1.0, 1.0]) + s[k] * direction, 0.1]
        w = np.r_[robot.mass * acc[k] * direction, 0.0]
        assert_admissible(robot, pose, w, tension[k])


def test_result_plot_returns_axes():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    robot = default_robot()
    t, q, v, a, *_ = case_study_motion(samples=11)
    r = inverse_dynamics(robot, q, v, a)
    ax = r.plot(time=t, robot=robot)
    assert len(ax.get_lines()) >= 4 and "N m" in ax.get_ylabel()
    assert np.allclose(ax.get_lines()[0].get_ydata(), r.torque[:, 0])
    ax = r.plot(quantity="tension", robot=robot)
    assert "N" in ax.get_ylabel() and len(ax.get_lines()) == 4
    plt.close("all")
