"""Kinematics on random robots of every motion type, against independent computations.

Lengths, unit vectors and the structure matrix are recomputed here from the definitions (scipy's
rotation vectors for spatial bodies); cable length rates and accelerations are checked against
central finite differences of those independent lengths along exact motions
``p(t) = p + v t + a t^2/2``, ``R(t) = exp([omega t + alpha t^2/2]) R`` (world-frame angular
velocity, so ``R' = [omega] R`` and ``R'' = ([alpha] + [omega]^2) R`` at t = 0).
"""

from __future__ import annotations

import types

import numpy as np
import pytest
from conftest import square_planar
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import nnls
from strategies import (
    accelerations, attachment_world, fd_accelerations, fd_rates, lengths_indep, poses, robot_and_pose,
    robots, rotation_of, structure_indep, twists,
)

from cdpr import kinematics as K
from cdpr.robot import Robot

SETTINGS = settings(max_examples=30, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


@st.composite
def motion_case(draw, with_acceleration):
    robot, pose = draw(robot_and_pose())
    twist = draw(twists(robot))
    acc = draw(accelerations(robot)) if with_acceleration else None
    return robot, pose, twist, acc


# ---------------------------------------------------------------------------- geometry
@SETTINGS
@given(robot_and_pose())
def test_geometry_matches_definitions(case):
    robot, pose = case
    R = rotation_of(robot, pose)
    p, R_lib = K.split_pose(robot, pose)
    np.testing.assert_allclose(p, pose[: robot.d], rtol=0, atol=0)
    np.testing.assert_allclose(R_lib, R, atol=1e-12)
    np.testing.assert_allclose(R_lib @ R_lib.T, np.eye(robot.d), atol=1e-12)
    assert np.linalg.det(R_lib) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(K.attachment_points(robot, pose), attachment_world(robot, pose), atol=1e-12)
    np.testing.assert_allclose(K.cable_lengths(robot, pose), lengths_indep(robot, pose), rtol=1e-12, atol=1e-12)
    U = K.unit_vectors(robot, pose)
    np.testing.assert_allclose(np.linalg.norm(U, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(U.T, structure_indep(robot, pose)[: robot.d], atol=1e-12)


def test_pose_conventions():
    """Planar angle counter-clockwise; rotation vector = axis times angle; a bare position = reference."""
    body = square_planar("1R2T")
    _, R = K.split_pose(body, [1.0, 2.0, np.pi / 2])
    np.testing.assert_allclose(R @ [1.0, 0.0], [0.0, 1.0], atol=1e-15)
    p, R = K.split_pose(body, [1.0, 2.0])
    np.testing.assert_array_equal(p, [1.0, 2.0])
    np.testing.assert_array_equal(R, np.eye(2))
    a = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1]], float)
    spatial = Robot("3R3T", a, 1.0, 0.1, 5e-4, 0.1, 0.5, 0.3, attachments=0.1 * (a - 0.5), inertia=[1, 2, 3])
    _, R = K.split_pose(spatial, [0.5, 0.5, 0.5, 0.0, 0.0, np.pi / 2])  # 90 deg about z
    np.testing.assert_allclose(R @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-15)
    _, R = K.split_pose(spatial, [0.5, 0.5, 0.5, 1e-14, 0.0, 0.0])  # tiny angle branch
    np.testing.assert_allclose(R, np.eye(3), atol=1e-13)
    with pytest.raises(ValueError, match="pose: expected 6 values"):
        K.split_pose(spatial, [0.5, 0.5, 0.5, 0.0])
    np.testing.assert_array_equal(K.default_pose(spatial, [0.1, 0.2, 0.3]), [0.1, 0.2, 0.3, 0, 0, 0])


@SETTINGS
@given(robot_and_pose())
def test_structure_matrix_columns_and_jacobian(case):
    robot, pose = case
    S = K.structure_matrix(robot, pose)
    assert S.shape == (robot.n, robot.m)
    np.testing.assert_allclose(S, structure_indep(robot, pose), atol=1e-12)
    np.testing.assert_array_equal(K.jacobian(robot, pose), -S.T)
    # the wrench of a tension vector is the sum of the cables' forces and moments
    tau = np.linspace(0.1, 1.0, robot.m)
    np.testing.assert_allclose(S @ tau, structure_indep(robot, pose) @ tau, atol=1e-11)


# ---------------------------------------------------------------------------- rates and accelerations
@SETTINGS
@given(motion_case(with_acceleration=False))
def test_cable_length_rates_match_finite_differences(case):
    robot, pose, twist, _ = case
    rates = K.cable_length_rates(robot, pose, twist)
    np.testing.assert_allclose(rates, fd_rates(robot, pose, twist), rtol=0, atol=2e-8)
    np.testing.assert_allclose(rates, K.jacobian(robot, pose) @ twist, atol=1e-13)


@SETTINGS
@given(motion_case(with_acceleration=False))
def test_cable_accelerations_constant_twist_match_second_differences(case):
    robot, pose, twist, _ = case
    zero = np.zeros(robot.n)
    l_ddot = K.cable_accelerations(robot, pose, twist, zero)
    np.testing.assert_allclose(l_ddot, K.centripetal_term(robot, pose, twist), atol=1e-14)
    np.testing.assert_allclose(l_ddot, fd_accelerations(robot, pose, twist), rtol=1e-6, atol=5e-6)


@SETTINGS
@given(motion_case(with_acceleration=True))
def test_cable_accelerations_with_acceleration_match_second_differences(case):
    robot, pose, twist, acc = case
    l_ddot = K.cable_accelerations(robot, pose, twist, acc)
    np.testing.assert_allclose(l_ddot, fd_accelerations(robot, pose, twist, acc), rtol=1e-6, atol=5e-6)
    # linear in the acceleration, with the Jacobian as coefficient
    np.testing.assert_allclose(
        l_ddot - K.cable_accelerations(robot, pose, twist, np.zeros(robot.n)),
        K.jacobian(robot, pose) @ acc, atol=1e-12,
    )


@SETTINGS
@given(robot_and_pose(motion=st.sampled_from(["2T", "3T"])), st.data())
def test_translation_formula_of_the_conventions(case, data):
    """Point platform: l_ddot_i = -u_i . a + (|v|^2 - (u_i . v)^2) / l_i (docs/conventions.md)."""
    robot, pose = case
    v = data.draw(twists(robot))
    a = data.draw(accelerations(robot))
    U = structure_indep(robot, pose).T
    L = lengths_indep(robot, pose)
    expected = -U @ a + (v @ v - (U @ v) ** 2) / L
    np.testing.assert_allclose(K.cable_accelerations(robot, pose, v, a), expected, atol=1e-12)


def test_translation_only_twist_for_rigid_body():
    """A twist of length d means a pure translation (zero angular velocity)."""
    body = square_planar("1R2T")
    pose = np.array([2.0, 3.0, 0.3])
    v = np.array([0.4, -0.2])
    np.testing.assert_allclose(K.cable_length_rates(body, pose, v), K.cable_length_rates(body, pose, [*v, 0.0]))
    np.testing.assert_allclose(K.centripetal_term(body, pose, v), K.centripetal_term(body, pose, [*v, 0.0]))
    np.testing.assert_allclose(K.cable_length_rates(body, pose, v), fd_rates(body, pose, [*v, 0.0]), atol=1e-8)


# ---------------------------------------------------------------------------- forward kinematics
def _same_pose(robot, a, b, atol):
    np.testing.assert_allclose(a[: robot.d], b[: robot.d], atol=atol)
    np.testing.assert_allclose(rotation_of(robot, a), rotation_of(robot, b), atol=atol)


@SETTINGS
@given(robot_and_pose(), st.data())
def test_forward_kinematics_recovers_a_pose_from_its_lengths(case, data):
    robot, pose = case
    # away from singular poses, where nearby poses have almost the same lengths
    # (and mirror solutions, for m = n, lie a distance of the order of sv_min away)
    assume(np.linalg.svd(structure_indep(robot, pose), compute_uv=False)[-1] > 5e-2)
    lengths = lengths_indep(robot, pose)
    span = float(np.min(robot.frame_max - robot.frame_min))
    # a guess near the pose (forward kinematics of a parallel robot has several solutions)
    shift = np.array([data.draw(st.floats(-0.005, 0.005)) for _ in range(robot.n)])
    guess = pose + shift * np.r_[np.full(robot.d, span), np.full(robot.rotational_dof, 2.0)]
    res = K.forward_kinematics(robot, lengths, guess=guess)
    assert res.status == "ok", res
    assert res.residual <= 1e-10
    np.testing.assert_allclose(lengths_indep(robot, res.pose), lengths, atol=1e-10)
    _same_pose(robot, res.pose, pose, atol=1e-7)


@SETTINGS
@given(robot_and_pose(motion=st.sampled_from(["2T", "3T"])))
def test_forward_kinematics_point_from_frame_centre(case):
    """With d + 1 affinely independent anchors a point's position is unique, and the
    trilateration start makes the solve reach it (the frame centre alone can stall in a local
    minimum of the least-squares cost, see the next test)."""
    robot, pose = case
    assume(robot.m >= robot.d + 1)
    assume(np.linalg.svd(structure_indep(robot, pose), compute_uv=False)[-1] > 1e-2)
    A = robot.anchors[1:] - robot.anchors[0]
    assume(np.linalg.svd(A, compute_uv=False)[robot.d - 1] > 0.05 * float(np.min(robot.frame_max - robot.frame_min)))
    lengths = lengths_indep(robot, pose)
    res = K.forward_kinematics(robot, lengths)
    achieved = float(np.max(np.abs(lengths_indep(robot, res.pose) - lengths)))
    assert res.residual == pytest.approx(achieved, rel=1e-6, abs=1e-14)
    assert res.status == "ok"
    np.testing.assert_allclose(res.pose, pose, atol=1e-7)


def test_forward_kinematics_from_default_guess_on_the_thesis_robot(planar4):
    for p in ([1.5, 4.0], [4.0, 1.0], [2.5, 2.5], [0.3, 0.2], [4.9, 4.7]):
        res = K.forward_kinematics(planar4, lengths_indep(planar4, p))
        assert res.status == "ok", (p, res)
        np.testing.assert_allclose(res.pose, p, atol=1e-9)


def test_forward_kinematics_inconsistent_lengths(planar4):
    centre = np.array([2.5, 2.5])
    # too short to reach from opposite corners at once
    res = K.forward_kinematics(planar4, [0.5, 0.5, 0.5, 0.5])
    assert res.status == "not_converged" and res.residual > 0.1
    assert res.pose.shape == (2,)
    # consistent lengths with one of them 10 % too long: no point meets all four
    l = lengths_indep(planar4, centre)
    l[0] *= 1.1
    res = K.forward_kinematics(planar4, l)
    assert res.status == "not_converged" and res.residual > 1e-3
    # the consistent lengths themselves are fine
    assert K.forward_kinematics(planar4, lengths_indep(planar4, [1.0, 3.5])).status == "ok"
    with pytest.raises(ValueError, match="lengths: expected 4 values"):
        K.forward_kinematics(planar4, [1.0, 2.0])


# Each case runs the solver to its iteration limit from every start: a few in the fast suite,
# more in the slow one.
@settings(SETTINGS, max_examples=8)
@given(robots(), st.data())
def test_forward_kinematics_triangle_violation_not_converged(robot, data):
    """Cables i, j too short to span their anchors' distance plus the attachments' distance."""
    _triangle_violation_not_converged(robot, data)


@pytest.mark.slow
@settings(SETTINGS, max_examples=60)
@given(robots(), st.data())
def test_forward_kinematics_triangle_violation_not_converged_many(robot, data):
    _triangle_violation_not_converged(robot, data)


def _triangle_violation_not_converged(robot, data):
    i, j = max(((i, j) for i in range(robot.m) for j in range(i + 1, robot.m)),
               key=lambda ij: np.linalg.norm(robot.anchors[ij[0]] - robot.anchors[ij[1]]))
    gap = np.linalg.norm(robot.anchors[i] - robot.anchors[j]) - np.linalg.norm(robot.attachments[i] - robot.attachments[j])
    assume(gap > 0.1)
    pose = data.draw(poses(robot))
    lengths = lengths_indep(robot, pose)
    lengths[[i, j]] = 0.25 * gap
    res = K.forward_kinematics(robot, lengths, max_iter=40)
    assert res.status == "not_converged"
    assert res.residual > 0.2 * gap  # at least one of the two misses by a quarter of the gap


# ---------------------------------------------------------------------------- pose status
def test_pose_status_cases(planar4):
    assert K.pose_status(planar4, [2.5, 2.5]) == "ok"
    assert K.pose_status(planar4, [5.0, 2.5]) == "ok"  # on the frame's edge, not on an anchor
    assert K.pose_status(planar4, [5.5, 2.5]) == "outside_frame"
    assert K.pose_status(planar4, [-1e-3, 2.5]) == "outside_frame"
    for anchor in planar4.anchors:
        assert K.pose_status(planar4, anchor) == "singular"  # a cable of zero length
    body = square_planar("1R2T")
    h = 0.05 * 5.0
    assert K.pose_status(body, [2.5, 2.5, 0.0]) == "ok"
    # attachment (-h, 0) of cable 1 on its anchor (0, 0)
    assert K.pose_status(body, [h, 0.0, 0.0]) == "singular"
    # the same geometry with corner-to-corner attachments: every cable through the centre
    corner = body.replace(attachments=[[-h, -h], [h, -h], [h, h], [-h, h]])
    assert K.pose_status(corner, [2.5, 2.5, 0.0]) == "singular"
    assert K.pose_status(body, [2.5, 2.5 + 10.0, 0.0]) == "outside_frame"
    # two cables along one line: the structure matrix loses rank
    line = Robot("2T", [[0.0, 0.0], [5.0, 0.0]], 1.0, 0.1, 5e-4, 0.1, 0.5, 0.3,
                 frame_min=[0.0, -1.0], frame_max=[5.0, 1.0])
    assert K.pose_status(line, [2.5, 0.0]) == "singular"
    assert K.pose_status(line, [2.5, 0.5]) == "ok"


@SETTINGS
@given(robot_and_pose())
def test_pose_status_random(case):
    robot, pose = case
    sv = np.linalg.svd(structure_indep(robot, pose), compute_uv=False)
    assume(sv[-1] > 1e-6 * sv[0])
    assert K.pose_status(robot, pose) == "ok"
    outside = pose.copy()
    outside[0] = robot.frame_max[0] + 0.1 * (robot.frame_max[0] - robot.frame_min[0])
    assert K.pose_status(robot, outside) == "outside_frame"
    assert K.in_frame(robot, pose) and not K.in_frame(robot, outside)


# ---------------------------------------------------------------------------- classification
def _counts(m, n):
    actuation = {True: "fully-actuated"}.get(m == n, "redundantly-actuated" if m > n else "under-actuated")
    constraint = ("fully-constrained" if m == n + 1 else "over-constrained" if m > n + 1 else "under-constrained")
    return actuation, constraint


@pytest.mark.parametrize("m, n", [(2, 2), (3, 2), (4, 2), (3, 3), (4, 3), (6, 6), (7, 6), (8, 6), (2, 3), (5, 6)])
def test_classify_counts(m, n):
    """Sec. 2.6 by counts. A Robot refuses m < n, so the under-actuated counts use a stand-in."""
    c = K.classify(types.SimpleNamespace(m=m, n=n))
    assert (c.actuation, c.constraint) == _counts(m, n)
    assert (c.cables, c.dof, c.wrench_closure) == (m, n, None)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(robots())
def test_classify_counts_random_robots(robot):
    c = K.classify(robot)
    assert (c.actuation, c.constraint) == _counts(robot.m, robot.n)
    assert c.actuation != "under-actuated"
    assert str(c).startswith(f"{c.actuation}, {c.constraint} ({robot.m} cables, {robot.n} dof)")


def test_wrench_closure_symmetric_vs_one_sided(planar4):
    c = K.classify(planar4, [2.5, 2.5])
    assert c.wrench_closure is True
    assert (c.actuation, c.constraint) == ("redundantly-actuated", "over-constrained")
    assert "wrench closure at the pose: yes" in str(c)
    one_side = Robot("2T", [[0.0, 5.0], [5 / 3, 5.0], [10 / 3, 5.0], [5.0, 5.0]], 0.08, 0.1, 5e-4, 0.1, 0.5, 0.3,
                     frame_min=[0.0, 0.0], frame_max=[5.0, 5.0])
    c = K.classify(one_side, [2.5, 2.5])
    assert c.wrench_closure is False
    assert "wrench closure at the pose: no" in str(c)
    # a rigid body (3 dof) on the same 4 cables: the offset attachments give moments of both signs
    body = square_planar("1R2T")
    assert K.classify(body, [2.5, 2.5, 0.0]).wrench_closure is True
    # outside the frame or on an anchor there is no closure
    assert K.classify(planar4, [6.0, 2.5]).wrench_closure is False
    assert K.classify(planar4, [0.0, 0.0]).wrench_closure is False


def test_fully_constrained_by_count_depends_on_the_pose():
    """m = n + 1 is necessary, not sufficient: outside the anchors' triangle there is no closure."""
    tri = Robot("2T", [[0.0, 0.0], [5.0, 0.0], [2.5, 5.0]], 0.08, 0.1, 5e-4, 0.1, 0.5, 0.3)
    inside = K.classify(tri, [2.5, 5 / 3])
    assert (inside.constraint, inside.wrench_closure) == ("fully-constrained", True)
    outside = K.classify(tri, [0.5, 4.5])
    assert (outside.constraint, outside.wrench_closure) == ("under-constrained", False)
    assert K.classify(tri).constraint == "fully-constrained"


def _closure_margins(S):
    """Independent, scale-free margins of wrench closure: ``(depth, farkas)``.

    The rows are normalised first (a row scaling changes neither answer). ``depth`` > 0 proves
    closure: NNLS writes ``-S 1`` as ``S y`` with ``y >= 0``, so ``x = y + 1 > 0`` is a null
    vector, and ``min x / sum x = 1 / sum x`` (0 where the residual is not zero to 1e-12
    relative). ``farkas`` > 0 proves its absence: the largest ``t`` with ``s_i . w >= t`` for
    every column and ``|w|_inf <= 1`` (a wrench direction no cable opposes). Near the boundary of
    the closure region both are near 0, whatever the robot's size."""
    from scipy.optimize import linprog

    S = S / np.linalg.norm(S, axis=1, keepdims=True)
    n, m = S.shape
    c = -S @ np.ones(m)
    y, resid = nnls(S, c, maxiter=50 * m)
    depth = 1.0 / (m + y.sum()) if resid <= 1e-12 * np.linalg.norm(c) else 0.0
    # max t  s.t.  t - s_i . w <= 0 for every column i,  -1 <= w <= 1
    res = linprog(np.r_[np.zeros(n), -1.0], A_ub=np.hstack([-S.T, np.ones((m, 1))]), b_ub=np.zeros(m),
                  bounds=[(-1, 1)] * n + [(None, None)], method="highs")
    return depth, max(0.0, -res.fun)


def _caspr_point_xz_model():
    """CASPR's Example_point_XZ, 3 cables: anchors (0, 0), (1, 2), (2, 0) in (x, z); frame 0..2 x -2..2."""
    from pathlib import Path

    from cdpr.interop import import_caspr

    data = Path(__file__).parent / "data" / "interop"
    return import_caspr(data / "point_xz_bodies.xml", data / "point_xz_cables.xml", cable_set="3_cables")


def _caspr_point_xz():
    return _caspr_point_xz_model().robot()


def _max_tension_share(S, i):
    """Independent LP: the largest share x_i of a non-negative null vector of S with sum x = 1 (0 if none)."""
    from scipy.optimize import linprog

    n, m = S.shape
    c = np.zeros(m)
    c[i] = -1.0
    res = linprog(c, A_eq=np.vstack([S, np.ones((1, m))]), b_eq=np.r_[np.zeros(n), 1.0],
                  bounds=[(0, None)] * m, method="highs")
    return -res.fun if res.status == 0 else 0.0


def test_three_cables_on_two_dof_are_fully_constrained_by_count_and_the_pose_says_why_not():
    """m = n + 1: fully constrained by count. The frame centre (1, 0) lies on the line of the anchors
    (0, 0) and (2, 0): cable 2 pulls along +z, cables 1 and 3 along -x and +x, so S x = 0 forces
    x_2 = 0 (the row z of S is (0, 1, 0)): no wrench closure there, cable 2 the one always slack."""
    robot = _caspr_point_xz()
    assert (robot.m, robot.n) == (3, 2)
    S = K.structure_matrix(robot, [1.0, 0.0])
    np.testing.assert_allclose(S, [[-1.0, 0.0, 1.0], [0.0, 1.0, 0.0]], atol=1e-15)
    centre = K.classify(robot, [1.0, 0.0])
    assert centre.constraint_by_count == "fully-constrained" and centre.wrench_closure is False
    assert centre.constraint == "under-constrained"  # at this pose
    assert centre.reason == ("cable 2 is slack in every set of tensions with zero net wrench, as the point lies on "
                             "the boundary of the anchors' convex hull, on the face of the anchors of cable 1 and "
                             "cable 3")
    inside = K.classify(robot, [1.0, 0.5])
    assert (inside.constraint, inside.wrench_closure, inside.reason) == ("fully-constrained", True, None)
    below = K.classify(robot, [1.0, -1.0])  # every cable pulls upwards
    assert below.constraint_by_count == "fully-constrained" and below.wrench_closure is False
    assert below.reason.endswith("; the point lies outside the convex hull of the anchors")
    assert K.classify(robot, [0.0, 0.0]).reason.startswith("singular pose")


@pytest.mark.parametrize("which", ["xz", "thesis"])
def test_the_always_slack_cables_against_one_lp_per_cable(which):
    import cdpr

    robot = _caspr_point_xz() if which == "xz" else cdpr.load_robot()
    lo, hi = robot.frame_min, robot.frame_max
    seen = set()
    for x in np.linspace(lo[0], hi[0], 7):  # the frame's edges too: the thesis anchors' hull is the frame
        for y in np.linspace(lo[1], hi[1], 9):
            if K.pose_status(robot, [x, y]) != "ok":
                continue
            S = K.structure_matrix(robot, [x, y])
            want = np.array([_max_tension_share(S, i) < 1e-9 for i in range(robot.m)])
            np.testing.assert_array_equal(K._always_slack(S), want, err_msg=f"{which} at {(x, y)}")
            seen.add(int(want.sum()))
    # inside (none slack), on an edge (two for the thesis square, one for the triangle), outside (all)
    assert seen == ({0, 1, 3} if which == "xz" else {0, 2})


def test_cli_validate_names_the_count_and_the_cause(capsys, tmp_path):
    from cli_run import run_cli

    f = tmp_path / "xz.yaml"
    f.write_text(_caspr_point_xz_model().to_yaml())
    rc, out, err = run_cli(capsys, "validate", str(f))
    assert (rc, err) == (0, "")
    lines = out.splitlines()
    assert lines[3] == ("classification: redundantly-actuated, fully-constrained by count (3 cables, 2 dof: "
                        "m = n + 1); wrench closure at the frame centre: no")
    assert lines[4] == ("  at the frame centre (1, 0) m, cable 2 is slack in every set of tensions with zero net "
                        "wrench, as the point lies on the boundary of the anchors' convex hull, on the face of the "
                        "anchors of cable 1 and cable 3; so the cables do not fully constrain the platform there")
    assert "under-constrained" not in out
    rc, out, _ = run_cli(capsys, "validate")
    assert ("classification: redundantly-actuated, over-constrained by count (4 cables, 2 dof: m > n + 1); "
            "wrench closure at the frame centre: yes") in out.splitlines()


def _positively_spanning(S, tol):
    """Independent test: every +-e_k is a non-negative combination of the columns (nnls)."""
    n = S.shape[0]
    worst = 0.0
    for k in range(n):
        for sign in (1.0, -1.0):
            _, resid = nnls(S, sign * np.eye(n)[k])
            worst = max(worst, resid)
    return worst


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(robot_and_pose())
def test_wrench_closure_random_against_nnls(case):
    """classify's closure against NNLS (closure) and a separating direction (none), on cases at
    least 1e-6 from the boundary by both scale-free margins. Within that band the answer is a
    matter of the threshold: a planar body with five cables whose attachments all sit at the
    origin but two, at (-0.03125, 0) and (0, 1e-13) m, has closure by a hair (its positive null
    vector needs one tension about 1e11 times another), which classify, at its documented depth
    threshold of 1e-12, calls no; an absolute 1e-9 on the NNLS residual called it closure."""
    robot, pose = case
    S = structure_indep(robot, pose)
    assume(np.linalg.svd(S, compute_uv=False)[-1] > 1e-3)
    depth, farkas = _closure_margins(S)
    assume(depth > 1e-6 or farkas > 1e-6)  # away from the boundary of the closure region
    assert not (depth > 0 and farkas > 0)  # the two proofs exclude each other
    assert K.classify(robot, pose).wrench_closure is bool(depth > 1e-6)


def test_wrench_closure_by_a_hair_is_excluded_by_the_margins():
    """The case the absolute NNLS margin decided against classify: a planar body with five
    cables, attachments at the origin but (-0.03125, 0) and (0, 1e-13) m. A positive null vector
    exists (NNLS finds one to the last bit), but its depth min x / sum x is about 1e-12: within
    both scale-free margins of the boundary, so the random test no longer draws it, and classify
    calls it no by its threshold."""
    anchors = [[1.0, 0.0623495791498756], [0.0, 0.8526328384806567], [0.0, 0.2600974477372232],
               [1.0, 0.5094958815215094], [0.510888884466533, 1.0]]
    attachments = np.zeros((5, 2))
    attachments[1], attachments[2] = [-0.03125, 0.0], [0.0, 1e-13]
    robot = Robot("1R2T", anchors, 1.0, 0.1, 5e-4, 0.1, 0.5, 0.3, attachments=attachments, inertia=0.01)
    pose = [0.25, 0.5, 0.0]
    S = structure_indep(robot, pose)
    assert max(nnls(S, sign * np.eye(3)[k])[1] for k in range(3) for sign in (1.0, -1.0)) < 1e-9
    depth, farkas = _closure_margins(S)
    assert 0.0 < depth < 1e-10 and farkas < 1e-10
    assert K.classify(robot, pose).wrench_closure is False


def test_forward_kinematics_escapes_the_local_minimum_of_the_frame_centre():
    """From (0.4, 0.8) Levenberg-Marquardt stalls in a local minimum (residual 0.059 m); given
    that as the guess, the other starts (trilateration, centre, spread) still find the pose."""
    robot = Robot(motion="2T", anchors=[[0, 1], [0.25, 1], [0.5, 0]], mass=1, drum_radius=0.1,
                  drum_inertia=1e-4, tension_min=0.1, tension_max=1, torque_max=1)
    p = np.array([0.219, 0.219])
    fk = K.forward_kinematics(robot, K.cable_lengths(robot, p), guess=[0.4, 0.8])
    assert fk.status == "ok"
    np.testing.assert_allclose(fk.pose, p, atol=1e-10)
    stalled = K._fk_from(robot, K.cable_lengths(robot, p), np.array([0.4, 0.8]), 1e-12, 100)
    assert stalled.status == "not_converged" and stalled.residual > 1e-3


def test_extreme_singular_values_in_closed_form_equal_the_svd():
    """The rank check of pose_geometry: two-row structure matrices in closed form (Cauchy-Binet),
    against numpy's SVD on random and nearly rank-deficient matrices of every size of entry; the
    same decision at the 1e-10 threshold."""
    from cdpr.kinematics import _extreme_singular_values

    rng = np.random.default_rng(7)
    S = rng.normal(size=(3000, 2, 6)) * 10.0 ** rng.uniform(-3, 3, (3000, 1, 1))
    S[:1000, 1] = S[:1000, 0] * rng.normal(size=(1000, 1)) + 10.0 ** rng.uniform(-16, -4, (1000, 1)) * S[:1000, 1]
    S[1000:1010] = 0.0
    lo, hi = _extreme_singular_values(S)
    sv = np.linalg.svd(S, compute_uv=False)
    np.testing.assert_allclose(hi, sv[:, 0], rtol=1e-13)
    assert np.all(np.abs(lo - sv[:, 1]) <= 1e-13 * sv[:, 0])
    far = np.abs(sv[:, 1] / np.where(sv[:, 0] > 0, sv[:, 0], 1.0) - 1e-10) > 1e-12
    assert np.array_equal((lo < 1e-10 * hi)[far], (sv[:, 1] < 1e-10 * sv[:, 0])[far])
    lo3, hi3 = _extreme_singular_values(S[:, :, :3].transpose(0, 2, 1)[:, :2])  # any (N, 2, m) works
    sv3 = np.linalg.svd(S[:, :, :3].transpose(0, 2, 1)[:, :2], compute_uv=False)
    np.testing.assert_allclose(hi3, sv3[:, 0], rtol=1e-13)
