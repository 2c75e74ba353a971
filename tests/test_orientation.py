"""The orientation workspace against a direct loop (one position, orientation and direction at a
time, the reference LP solver), the wrench feasibility against an LP written here, and the
orientation sets against their tilt and yaw bounds."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

import cdpr
from cdpr.kinematics import structure_matrix
from cdpr.studies.orientation import orientation_set, orientation_workspace, tilt_and_yaw

ROBOT = "examples/robots/spatial_8_cables.yaml"


@pytest.fixture(scope="module")
def robot():
    return cdpr.load_robot(ROBOT)


@pytest.fixture(scope="module")
def tiny(robot):
    O = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.3], [0.05, 0.0, 0.0], [0.0, 0.12, 0.0]])
    D = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 1.0]])
    ws = orientation_workspace(robot, (3, 2, 2), O, D, box=([-1.2, -0.8, 0.6], [1.2, 0.8, 1.4]), chunk=5)
    return ws, O, D


def test_orientation_sets_stay_within_their_bounds():
    tmax, ymax = np.radians(15), np.radians(30)
    for O in (orientation_set(tmax, ymax), orientation_set(tmax, ymax, sample=200, seed=3)):
        R = Rotation.from_rotvec(O).as_matrix()
        tilt = np.degrees(np.arccos(np.clip(R[:, 2, 2], -1, 1)))  # angle of the platform's z axis
        assert tilt.max() <= 15 + 1e-9
        t, y = tilt_and_yaw(O)
        np.testing.assert_allclose(np.degrees(t), tilt, atol=1e-9)
        assert np.abs(y).max() <= ymax + 1e-9
    O = orientation_set(tmax, ymax)  # 1 + 4 azimuths x 2 tilts, times 3 yaws
    assert O.shape == (27, 3) and np.all(O[0] == 0)
    t, y = tilt_and_yaw(O)
    np.testing.assert_allclose(sorted(set(np.round(np.degrees(t), 9))), [0, 7.5, 15])
    np.testing.assert_allclose(sorted(set(np.round(np.degrees(y), 9))), [-30, 0, 30])
    # the sample is uniform: the z axis's cos(tilt) uniform in [cos 15deg, 1], mean in the middle
    s = orientation_set(tmax, ymax, sample=4000, seed=1)
    c = np.cos(tilt_and_yaw(s)[0])
    assert abs(c.mean() - (1 + np.cos(tmax)) / 2) < 4 * (1 - np.cos(tmax)) / np.sqrt(12 * 4000)


def test_equals_a_direct_loop_with_the_reference_solver(robot, tiny):
    ws, O, D = tiny
    assert ws.positions.shape == (12, 3) and ws.tasks == 3
    Dn = D / np.linalg.norm(D, axis=1, keepdims=True)
    tmax = np.minimum(robot.tension_max, robot.torque_max / robot.drum_radius)
    w = np.r_[-robot.mass * robot.gravity, 0, 0, 0]
    for n, p in enumerate(ws.positions):
        for k, rv in enumerate(O):
            values, solved = [], True
            for d in Dn:
                g = cdpr.guaranteed_acceleration(robot, p, d, orientation=rv, solver="reference")
                solved &= g.status[0] in ("ok", "unbounded")
                values += [g.accel_max[0], -g.accel_min[0]]
            if solved:
                assert ws.accel[n, k] == pytest.approx(min(values), rel=1e-6, abs=1e-8)
                assert ws.index_status[n, k] == "ok"
            else:
                assert np.isnan(ws.accel[n, k]) and ws.index_status[n, k] != "ok"
            # static wrench feasibility: an LP written here, on S from the kinematics
            S = structure_matrix(robot, np.r_[p, rv])
            lp = linprog(np.ones(robot.m), A_eq=S, b_eq=w, bounds=list(zip(robot.tension_min, tmax)), method="highs")
            assert ws.wrench_feasible[n, k] == (lp.status == 0)
    assert ws.wrench_feasible.any() and not ws.wrench_feasible.all()  # the test sees both answers
    assert np.isfinite(ws.accel).any() and np.isnan(ws.accel).any()
    # held at rest: zero acceleration is attainable, so a_min <= 0 <= a_max along every direction
    both = ws.wrench_feasible & np.isfinite(ws.accel)
    assert both.any() and np.all(ws.accel[both] >= -1e-7)
    # per position: the worst over the orientations
    np.testing.assert_array_equal(ws.accel_worst, ws.accel.min(axis=1))
    np.testing.assert_array_equal(ws.feasible, ws.wrench_feasible.all(axis=1))


def test_chunks_and_local_processes_give_the_same_arrays(robot, tiny):
    ws, O, D = tiny
    other = orientation_workspace(robot, (3, 2, 2), O, D, box=([-1.2, -0.8, 0.6], [1.2, 0.8, 1.4]), chunk=4, jobs=2)
    assert other.tasks == 3 and other.engine == "processes"
    for name, a in ws.arrays().items():
        np.testing.assert_array_equal(other.arrays()[name], a, err_msg=name)


def test_save_and_plot(robot, tiny, tmp_path):
    ws, _, _ = tiny
    ws.save(tmp_path / "ws.npz")
    with np.load(tmp_path / "ws.npz") as z:
        np.testing.assert_array_equal(z["accel"], ws.accel)
        np.testing.assert_array_equal(z["status"], ws.status)
        assert z["accel_worst"].shape == (12,)
    fig = ws.plot_slices()
    assert len(fig.axes) >= 2  # two heights (and their colour bars)


def test_refuses_a_planar_robot_and_bad_arguments(robot):
    with pytest.raises(ValueError, match="spatial-rigid"):
        orientation_workspace(cdpr.load_robot(), 2)
    with pytest.raises(ValueError, match="resolution"):
        orientation_workspace(robot, (2, 2))
    with pytest.raises(ValueError, match="tilt_max"):
        orientation_set(4.0, 0.1)


def test_command_line(tmp_path, capsys):
    """``cdpr workspace orientation`` in this process (run_cli): its JSON counts; a planar robot is bad input."""
    import json

    from cli_run import run_cli

    rc, out, err = run_cli(capsys, "workspace", "orientation", ROBOT, "--resolution", "2,1,1", "--tilt-steps", "1",
                           "--yaw-steps", "2", "--yaw-max", "0.2", "--out", str(tmp_path / "w.npz"), "--json")
    assert rc == 0, err
    s = json.loads(out)
    assert s["positions"] == 2 and s["orientations"] == 2 and s["evaluations"] == 4
    rc, out, err = run_cli(capsys, "workspace", "orientation", "--resolution", "2,2,2")
    assert rc == 2 and "spatial-rigid" in err and err.count("\n") == 1 and out == ""
