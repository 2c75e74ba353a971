"""``cdpr kinematics --at``: the cable geometry of a pose, against :mod:`cdpr.kinematics` and against
the geometry written out here (anchors minus world attachment points, ``[u; r x u]``)."""

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import cdpr
from cdpr import kinematics as kin
from cli_run import run_cli

ROOT = Path(__file__).resolve().parents[1]
SPATIAL = str(ROOT / "examples" / "robots" / "spatial_8_cables.yaml")
RIGID = str(ROOT / "examples" / "robots" / "planar_rigid_4.yaml")


def _json(capsys, *argv):
    rc, out, err = run_cli(capsys, "kinematics", *argv, "--json")
    assert rc == 0 and err == "", err
    return json.loads(out)


def _by_hand(robot, position, orientation):
    """Lengths, unit vectors and structure matrix from the robot's numbers alone."""
    if robot.d == 3:
        R = Rotation.from_rotvec(orientation).as_matrix()
    else:
        c, s = np.cos(orientation[0]), np.sin(orientation[0])
        R = np.array([[c, -s], [s, c]])
    r = robot.attachments @ R.T
    L = robot.anchors - position - r
    lengths = np.linalg.norm(L, axis=1)
    U = L / lengths[:, None]
    if robot.d == 3:
        moments = np.cross(r, U)
    else:
        moments = (r[:, 0] * U[:, 1] - r[:, 1] * U[:, 0])[:, None]
    return lengths, U, np.vstack([U.T, moments.T])


def _check(doc, robot, lengths, U, S):
    cables = doc["cables"]
    assert [c["name"] for c in cables] == list(robot.cable_names)
    got = lambda key: np.array([c[key] for c in cables], dtype=float)  # noqa: E731
    assert np.allclose(got("length"), lengths, rtol=0, atol=1e-14)
    assert np.array_equal(got("free_length"), got("length"))  # no pulleys
    assert np.array_equal(got("wrap_angle"), np.zeros(robot.m))
    assert all(c["swivel_angle"] is None for c in cables)
    assert np.array_equal(got("exit_point"), robot.anchors)
    assert np.allclose(got("unit_vector"), U, rtol=0, atol=1e-14)
    assert np.allclose(np.array(doc["structure_matrix"], dtype=float), S, rtol=0, atol=1e-14)
    assert doc["pulleys"] is False


def test_embedded_robot_against_kinematics_and_closed_form(capsys):
    robot = cdpr.load_robot()
    doc = _json(capsys, "--at", "1,2")
    assert doc["status"] == "ok" and doc["reason"] is None and doc["pose"] == [1.0, 2.0]
    # the anchors (0,0), (5,0), (5,5), (0,5) seen from (1, 2)
    _check(doc, robot, np.sqrt([5.0, 20.0, 25.0, 10.0]),
           np.array([[-1, -2], [4, -2], [4, 3], [-1, 3]]) / np.sqrt([5.0, 20.0, 25.0, 10.0])[:, None],
           kin.structure_matrix(robot, [1.0, 2.0]))
    assert np.array_equal(np.array([c["length"] for c in doc["cables"]]), kin.cable_lengths(robot, [1.0, 2.0]))
    assert np.array_equal(np.array([c["unit_vector"] for c in doc["cables"]]), kin.unit_vectors(robot, [1.0, 2.0]))
    assert doc["structure_rows"] == ["force x", "force y"]
    # the status follows from the printed numbers and their tolerances
    sv = np.linalg.svd(kin.structure_matrix(robot, [1.0, 2.0]), compute_uv=False)
    assert abs(doc["singular_value_ratio"] - sv[-1] / sv[0]) < 1e-15
    assert doc["tolerances"] == {"zero_length": kin.frame_tolerance(robot), "singular_value_ratio": 1e-10}


@pytest.mark.parametrize("path, at, orientation", [
    (SPATIAL, "0.3,-0.2,1.1", "0.1,-0.2,0.05"),
    (SPATIAL, "-1,-0.5,1", None),  # a negative first coordinate after --at
    (RIGID, "1.5,2", "0.3"),
])
def test_rigid_robots_against_kinematics_and_by_hand(capsys, path, at, orientation):
    robot = cdpr.load_robot(path)
    args = [path, "--at", at] + ([] if orientation is None else ["--orientation", orientation])
    doc = _json(capsys, *args)
    position = np.array([float(x) for x in at.split(",")])
    angles = np.zeros(robot.rotational_dof) if orientation is None else np.array([float(x) for x in orientation.split(",")])
    pose = np.concatenate([position, angles])
    assert doc["status"] == "ok" and np.allclose(doc["pose"], pose, rtol=0, atol=0)
    _check(doc, robot, *_by_hand(robot, position, angles))
    S = kin.structure_matrix(robot, pose)
    assert np.array_equal(np.array(doc["structure_matrix"]), S)
    assert np.array_equal(np.array([c["length"] for c in doc["cables"]]), kin.cable_lengths(robot, pose))
    assert len(doc["structure_rows"]) == robot.n and doc["coordinates"][-1].endswith("[rad]")


def test_platform_on_an_anchor_is_a_singular_result_not_an_error(capsys):
    doc = _json(capsys, "--at", "0,0")
    assert doc["status"] == "singular" and "cable 1 of zero length" in doc["reason"]
    first = doc["cables"][0]
    assert first["length"] == 0.0 and first["unit_vector"] == [None, None]
    assert doc["structure_matrix"][0][0] is None and doc["structure_matrix"][0][1] == 1.0
    rc, out, err = run_cli(capsys, "kinematics", "--at", "0,0")
    assert rc == 0 and err == "" and "status singular: cable 1 of zero length" in out


def test_structure_matrix_that_loses_rank_is_singular(capsys):
    # every anchor on the x axis, the platform on it too: every cable pulls along x (rank 1)
    doc = _json(capsys, "--at", "1,0", "--set", "cables.3.anchor=[4,0]", "--set", "cables.4.anchor=[2,0]")
    assert doc["status"] == "singular" and "loses rank" in doc["reason"]
    assert doc["singular_value_ratio"] < doc["tolerances"]["singular_value_ratio"]
    assert np.array_equal(np.array(doc["structure_matrix"]), [[-1.0, 1.0, 1.0, 1.0], [0.0, 0.0, 0.0, 0.0]])


def test_text_output_prints_the_numbers(capsys):
    rc, out, err = run_cli(capsys, "kinematics", "--at", "1,2")
    assert rc == 0 and err == ""
    assert out.startswith("pose: x 1 m, y 2 m; status ok\nstructure matrix: smallest singular value 0.853 of the "
                          "largest (singular below 1e-10); no cable shorter than 5e-09 m\n")
    row = next(line for line in out.splitlines() if line.split()[:1] == ["2"])
    assert row.split()[:4] == ["2", "4.47214", "4.47214", "0"] and "(5, 0)" in row and "(0.894427, -0.447214)" in row
    assert "force x   -0.44721    0.89443        0.8   -0.31623" in out


@pytest.mark.parametrize("argv, message", [
    (["--at", "6,1"], "--at: point (6, 1) m is outside the frame (0, 0)..(5, 5) m"),
    (["--at", "1"], "--at: expected 2 comma-separated numbers [m], got 1"),
    (["--at", "1,nan"], "--at: non-finite value"),
    (["--at", "1,2", "--orientation", "0.1"], "--orientation: only for rigid-body platforms"),
    ([SPATIAL, "--at", "0,0,1", "--orientation", "0.1,0"], "--orientation: expected 3 comma-separated numbers [rad]"),
])
def test_bad_pose_is_one_line_and_exit_2(capsys, argv, message):
    rc, out, err = run_cli(capsys, "kinematics", *argv)
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("cdpr kinematics: error: ") and message in err, err


def test_help_gives_the_exit_statuses(capsys):
    rc, out, _ = run_cli(capsys, "kinematics", "--help")
    assert rc == 0
    text = " ".join(out.split())
    assert "exit status: 0 the geometry of the pose, whatever its status" in text and "2 bad input" in text
