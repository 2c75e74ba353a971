"""The vectorised kinematics (used by the batched formulations) against the per-pose functions."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import poses, robots

from cdpr import kinematics as K


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_batched_kinematics_equal_per_pose(data):
    robot = data.draw(robots())
    Q = np.array([data.draw(poses(robot)) for _ in range(4)])
    # one pose on an anchor (singular) and one outside the frame
    on_anchor = Q[0].copy()
    on_anchor[: robot.d] = robot.anchors[0] - K.rotation_matrix(robot, Q[0]) @ robot.attachments[0]
    outside = Q[1].copy()
    outside[0] = robot.frame_max[0] + 1.0
    Q = np.vstack([Q, on_anchor, outside])
    R = K.rotation_matrices(robot, Q)
    statuses = K.pose_statuses(robot, Q)
    for i, q in enumerate(Q):
        np.testing.assert_allclose(R[i], K.rotation_matrix(robot, q), atol=1e-14)
        assert statuses[i] == K.pose_status(robot, q)
    ok = statuses == "ok"
    S = K.structure_matrices(robot, Q[ok])
    for j, q in enumerate(Q[ok]):
        np.testing.assert_allclose(S[j], K.structure_matrix(robot, q), rtol=1e-13, atol=1e-14)
    _, S_all = K.checked_structure_matrices(robot, Q)
    np.testing.assert_array_equal(S_all[ok], S)
    assert np.all(S_all[~ok] == 0.0)
    assert statuses[-1] == "outside_frame"
    assert statuses[-2] in ("singular", "outside_frame")  # on an anchor; the anchor may lie on the frame's edge


def test_rank_deficient_pose_is_singular_with_zero_structure_matrix():
    """A rigid platform whose cables all meet at its centre of mass has no moment rows (rank 2 of
    3): singular, and its structure matrix zeroed like every pose that is not 'ok' (found by the
    property test above)."""
    from cdpr.robot import Robot

    robot = Robot(motion="planar-rigid", anchors=[[0, 0], [0, 1], [1, 0]], mass=1.0, drum_radius=0.125,
                  drum_inertia=0.0078125, tension_min=0.0, tension_max=1.0, torque_max=1.0,
                  attachments=np.zeros((3, 2)), inertia=1.0)
    status, S = K.checked_structure_matrices(robot, [[0.5, 0.5, 0.0], [0.3, 0.3, 0.0]])
    assert status.tolist() == ["singular", "singular"]
    assert np.linalg.matrix_rank(K.structure_matrix(robot, [0.5, 0.5, 0.0])) == 2
    assert np.all(S == 0.0)
