"""Classical indices (sec. 2.5) against closed forms and independent computations."""

import numpy as np
import pytest
from scipy.linalg import null_space

from cdpr import kinematics
from cdpr.indices import kinematic_indices, tension_factor
from cdpr.robot import Robot
from cdpr.robot_file import default_robot


def test_tension_factor_symmetric_centre_is_one():
    tf, st = tension_factor(default_robot(), [[2.5, 2.5], [1.5, 4.0]])
    assert list(st) == ["ok", "ok"]
    assert tf[0] == pytest.approx(1.0, abs=1e-12)
    assert 0 < tf[1] < 1


def test_tension_factor_three_cables_equals_null_vector_ratio():
    robot = Robot(motion="2T", anchors=[[0, 0], [4, 0], [1, 3]], mass=1, drum_radius=0.1, drum_inertia=1e-4,
                  tension_min=0.1, tension_max=10, torque_max=1)
    p = np.array([1.6, 1.1])
    h = null_space(kinematics.structure_matrix(robot, p))[:, 0]
    h = h * np.sign(h.sum())
    assert np.all(h > 0)
    tf, _ = tension_factor(robot, [p])
    assert tf[0] == pytest.approx(h.min() / h.max(), rel=1e-9)


def test_tension_factor_with_gravity_bounded_by_homogeneous():
    """Gravity only adds a particular solution: the ratio can't beat the best over all scalings."""
    robot = default_robot()
    heavy = robot.replace(gravity=[0.0, -9.81])
    p = [[2.0, 3.0]]
    tf0, _ = tension_factor(robot, p)
    tf1, _ = tension_factor(heavy, p)
    assert 0 <= tf1[0] <= 1
    # brute force: best ratio over tau = tau_p + N g on a grid of g
    S = kinematics.structure_matrix(heavy, p[0])
    w = -heavy.mass * heavy.gravity
    tp = np.linalg.pinv(S) @ w
    N = null_space(S)
    g = np.linspace(-5, 5, 201)
    G = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    T = tp + G @ N.T
    pos = np.all(T > 0, axis=1)
    brute = np.max(T[pos].min(1) / T[pos].max(1))
    assert tf1[0] >= brute - 1e-9
    assert tf1[0] <= max(tf0[0], brute) + 1e-3


def test_kinematic_indices_against_svd_and_statuses():
    robot = default_robot()
    res = kinematic_indices(robot, [[2.0, 3.0], [0.0, 0.0], [7.0, 1.0]])
    assert list(res.status) == ["ok", "singular", "outside_frame"]
    sv = np.linalg.svd(kinematics.jacobian(robot, [2.0, 3.0]), compute_uv=False)
    J = kinematics.jacobian(robot, [2.0, 3.0])
    assert res.manipulability[0] == pytest.approx(np.sqrt(np.linalg.det(J.T @ J)), rel=1e-12)
    assert res.reverse_condition_number[0] == pytest.approx(sv[-1] / sv[0])
    assert res.condition_number[0] * res.reverse_condition_number[0] == pytest.approx(1.0)
    assert res.min_singular_value[0] == pytest.approx(sv[-1])
    # at the centre of the square frame the four unit vectors are isotropic
    centre = kinematic_indices(robot, [[2.5, 2.5]])
    assert centre.reverse_condition_number[0] == pytest.approx(1.0)
