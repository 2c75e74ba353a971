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


def _held(robot, pose):
    """Held at rest within [tension_min, min(tension_max, torque_max / r)]: a feasibility LP of its own."""
    S = structure_matrix(robot, pose)
    w = np.r_[-robot.mass * np.asarray(robot.gravity), 0, 0, 0]
    hi = np.minimum(robot.tension_max, robot.torque_max / robot.drum_radius)
    res = linprog(np.zeros(robot.m), A_eq=S, b_eq=w, bounds=list(zip(robot.tension_min, hi)), method="highs")
    return res.status == 0


def test_the_default_orientations_hold_part_of_the_shipped_robots_frame(robot):
    """The defaults (3 deg tilt, 20 deg yaw, 27 orientations, the 8 x 6 x 4 grid) hold some positions
    of examples/robots/spatial_8_cables.yaml at every orientation (none at the former 5 deg), each
    checked against an LP written here at every orientation, and one not held is refused by it too."""
    ws = orientation_workspace(robot, directions=[[0.0, 0.0, 1.0]])
    assert len(ws.orientations) == 27 and ws.shape == (8, 6, 4)
    assert 0.05 < ws.summary()["share_feasible"] < 0.5 and ws.empty_reason is None
    held = np.flatnonzero(ws.feasible)
    for i in held[:: max(1, len(held) // 4)]:
        assert all(_held(robot, np.r_[ws.positions[i], rv]) for rv in ws.orientations)
    i = np.flatnonzero(~ws.feasible)[0]
    k = np.flatnonzero(~ws.wrench_feasible[i])[0]
    assert not _held(robot, np.r_[ws.positions[i], ws.orientations[k]])


def test_an_empty_result_says_which_orientation_and_cable_limit_fail_first(robot, capsys):
    """Tilts up to 5 deg hold no position of the 4 x 3 x 2 grid: the reason names the first
    orientation at which none held so far is held, and the position, cable and limit of the least
    excess over the limits; checked with an LP of its own: held at every orientation before it,
    not held at it, and the reported tensions apply the weight and break only by the excess."""
    O = orientation_set(np.radians(5), 0.0, tilt_steps=2, azimuth_steps=4)
    ws = orientation_workspace(robot, (4, 3, 2), O, [[0.0, 0.0, 1.0]], box=([-1.0, -0.75, 0.5], [1.0, 0.75, 1.5]))
    assert not ws.feasible.any()
    why = ws.empty_reason
    k = why["orientation"]["index"]
    p = np.array(why["position [m]"])
    assert k > 0 and why["held_before"] >= 1
    assert all(_held(robot, np.r_[p, rv]) for rv in O[:k]) and not _held(robot, np.r_[p, O[k]])
    assert why["orientation"]["tilt [deg]"] == pytest.approx(5.0)
    j = list(robot.cable_names).index(why["cable"])
    lo, hi = robot.tension_min[j], min(robot.tension_max[j], robot.torque_max[j] / robot.drum_radius[j])
    assert why["limit_value [N]"] == (lo if why["limit"] == "tension_min" else hi)
    t = why["tension [N]"]
    assert why["excess [N]"] == pytest.approx(lo - t if why["limit"] == "tension_min" else t - hi, abs=1e-6)
    assert 0 < why["excess [N]"] <= why["total_excess [N]"] + 1e-9
    # relaxing only that cable's limit to the reported tension holds the platform when it is the only excess
    if why["excess [N]"] == pytest.approx(why["total_excess [N]"]):
        S = structure_matrix(robot, np.r_[p, O[k]])
        b = [(robot.tension_min[i], min(robot.tension_max[i], robot.torque_max[i] / robot.drum_radius[i]))
             for i in range(robot.m)]
        b[j] = (min(b[j][0], t - 1e-6), max(b[j][1], t + 1e-6))
        w = np.r_[-robot.mass * np.asarray(robot.gravity), 0, 0, 0]
        assert linprog(np.zeros(robot.m), A_eq=S, b_eq=w, bounds=b, method="highs").status == 0
    assert ws.summary()["empty_reason"] == why
    fig = ws.plot_slices()
    assert f"cable {why['cable']}" in fig._suptitle.get_text().replace("\n", " ")


def test_slices_share_one_colour_scale_and_bar(robot):
    ws = orientation_workspace(robot, (3, 2, 2), [[0.0, 0.0, 0.0], [0.0, 0.0, 0.3]], [[0.0, 0.0, 1.0]],
                               box=([-1.2, -0.8, 0.6], [1.2, 0.8, 1.4]))
    fig = ws.plot_slices()
    images = [ax.images[0] for ax in fig.axes if ax.images]
    assert len(images) == 2 and len(fig.axes) == 3  # two heights and one colour bar
    aw = ws.accel_worst[np.isfinite(ws.accel_worst)]
    for im in images:
        assert im.get_clim() == pytest.approx((aw.min(), aw.max()))


def test_an_empty_result_names_the_torque_limit_when_it_binds(robot):
    """A 100 kg platform is held nowhere even level: the reason is the identity (orientation 0)
    and the motor torque (torque_max / r = 350 N below tension_max = 400 N), checked by an LP of
    its own at the reported position."""
    heavy = robot.replace(mass=100.0)
    ws = orientation_workspace(heavy, (2, 2, 2), [[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]])
    why = ws.empty_reason
    assert why["orientation"]["index"] == 0 and why["held_before"] == 0
    assert why["limit"] == "torque_max" and why["limit_value [N]"] == pytest.approx(14.0 / 0.04)
    assert why["tension [N]"] > 350.0 and not _held(heavy, np.r_[why["position [m]"], 0, 0, 0])
