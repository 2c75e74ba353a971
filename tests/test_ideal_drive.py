"""An ideal drive train: robot files without drums or motors (tension limits only), and partial ones
(drums without a torque limit), through every analysis.

Checked against independent computations: without drum inertia and torque limits the guaranteed
acceleration is the max-force index without torque limits (sec. 3.2), speed does not enter the
limits of a translating platform (unbounded ranges), the time-optimal motion cannot be slower than
with the motors of the thesis robot, and the reference backend (which drops rows without a limit)
agrees with the fast one.
"""

from __future__ import annotations

import numpy as np
import pytest

from cli_run import run_cli
from cdpr.indices import guaranteed_acceleration, index_along_path, max_force
from cdpr.robot import Robot, RobotError
from cdpr.robot_file import load_robot, robot_from_mapping
from cdpr.time_optimal import time_optimal_motion
from cdpr.trajectory import StraightPath

IDEAL = {
    "format": "cdpr-robot/1", "units": "SI", "name": "ideal", "motion": "planar-point",
    "platform": {"mass": 0.08},
    "defaults": {"tension_min": 0.1, "tension_max": 0.5},
    "cables": [{"anchor": [0.0, 0.0]}, {"anchor": [5.0, 0.0]}, {"anchor": [5.0, 5.0]}, {"anchor": [0.0, 5.0]}],
}


def _ideal(**defaults):
    data = {**IDEAL, "defaults": {**IDEAL["defaults"], **defaults}}
    return robot_from_mapping(data)


def test_robot_file_without_a_drive_train():
    robot = _ideal()
    assert not robot.has_drums and robot.ideal_drive
    assert not robot.has_torque_limits and not robot.has_drum_inertia and not robot.has_speed_limits
    # a drive train given for some cables only, or parts of one without drums, are refused
    partial = {**IDEAL, "cables": [dict(c) for c in IDEAL["cables"]]}
    partial["cables"][0]["drum_radius"] = 0.1
    with pytest.raises(RobotError, match=r"cables.2.drum_radius: missing, and no defaults.drum_radius \[m\]"):
        robot_from_mapping(partial)
    with pytest.raises(RobotError, match=r"cables.\*.drum_inertia: given for a robot without drums"):
        _ideal(drum_inertia=1e-3)
    with pytest.raises(RobotError, match=r"cables.\*.speed_max: given for a robot without drums"):
        _ideal(speed_max=20)
    with pytest.raises(RobotError, match=r"defaults.torque_max: non-finite value inf N m; leave the key out"):
        _ideal(drum_radius=0.1, torque_max=float("inf"))
    # drums without inertia or torque limits
    drums = _ideal(drum_radius=0.1)
    assert drums.has_drums and drums.ideal_drive and np.all(drums.drum_inertia == 0)
    # replace keeps a robot without drums without drums
    assert not robot.replace(mass=0.1).has_drums
    # the Python constructor: leaving them out is the same
    r = Robot("2T", [[0, 0], [5, 0], [5, 5], [0, 5]], 0.08, tension_min=0.1, tension_max=0.5)
    assert not r.has_drums and np.all(np.isinf(r.torque_max))


@pytest.mark.parametrize("model", ["full", "simplified"])
def test_index_without_drums_is_the_max_force_index(model):
    robot = _ideal()
    res = index_along_path(robot, [1.5, 4.0], [4.0, 1.0], 9, model=model, solver="reference")
    mf = max_force(robot, res.positions, res.direction, torque_limits=False, solver="reference")
    np.testing.assert_allclose(res.accel_max, mf.acceleration, rtol=1e-9)
    assert np.all(res.status == "unbounded") and np.all(np.isinf(res.speed_max_accel))
    assert np.all(np.isinf(res.speed_max_decel))
    assert np.all(np.isnan(res.accel.torque))  # no motors, no torques
    assert not np.any(res.accel.active & 12)  # no torque limit is ever active
    # the thesis robot's torque limits do not bind at rest (README): the same a_max
    thesis = index_along_path(load_robot(), [1.5, 4.0], [4.0, 1.0], 9, model=model, solver="reference")
    np.testing.assert_allclose(res.accel_max, thesis.accel_max, rtol=1e-9)


def test_drums_without_torque_limit_fast_against_reference():
    """Drum inertia and a speed limit, no torque limit: the LPs have rows without a right-hand side."""
    robot = _ideal(drum_radius=0.1, drum_inertia=5e-4, speed_max=40.0)
    P = np.array([[1.5, 4.0], [2.5, 2.5], [4.0, 1.0]])
    fast = guaranteed_acceleration(robot, P, [1, -1.2], solver="fast")
    ref = guaranteed_acceleration(robot, P, [1, -1.2], solver="reference")
    assert list(fast.status) == list(ref.status) == ["ok"] * 3
    np.testing.assert_allclose(fast.accel_max, ref.accel_max, rtol=1e-9)
    np.testing.assert_allclose(fast.speed_max_accel, ref.speed_max_accel, rtol=1e-7)
    # the speed limit ends every range: v = r speed_max / max |u . d|
    d = np.array([1, -1.2]) / np.linalg.norm([1, -1.2])
    U = robot.anchors[None] - P[:, None]
    U /= np.linalg.norm(U, axis=2, keepdims=True)
    np.testing.assert_allclose(ref.speed_max_accel, 0.1 * 40.0 / np.abs(U @ d).max(axis=1), rtol=1e-9)


def test_time_optimal_without_drums():
    path = StraightPath([1.5, 4.0], [4.0, 1.0])
    ideal = time_optimal_motion(_ideal(), path, points=41)
    thesis = time_optimal_motion(load_robot(), path, points=41)
    assert ideal.status == "ok" and np.all(np.isinf(ideal.speed_limit))
    assert np.all(np.isnan(ideal.torque))
    # fewer limits: never slower; the thesis robot's motors barely bind here
    assert ideal.duration <= thesis.duration * (1 + 1e-9)
    assert ideal.duration == pytest.approx(thesis.duration, rel=1e-3)


_cli = run_cli


def test_commands_on_a_robot_without_drums(tmp_path, capsys):
    import yaml

    f = tmp_path / "ideal.yaml"
    f.write_text(yaml.safe_dump(IDEAL))
    rc, out, _ = _cli(capsys, "validate", str(f))
    assert rc == 0 and "none" in out
    rc, out, _ = _cli(capsys, "index", str(f), "--points", "3")
    assert rc == 0 and "unbounded: without drum inertia" in out
    rc, out, _ = _cli(capsys, "check", str(f))
    assert rc == 0 and "feasible" in out
    rc, out, _ = _cli(capsys, "optimal", str(f), "--points", "41")
    assert rc == 0 and "status: ok" in out
    rc, out, _ = _cli(capsys, "simulate", str(f), "--samples", "21")
    assert rc == 0 and "no drums" in out
    rc, out, _ = _cli(capsys, "map", str(f), "--direction", "1,0", "--resolution", "4")
    assert rc == 0 and "unbounded 16" in out
    rc, out, err = _cli(capsys, "torques", str(f))
    assert rc == 2 and out == "" and err.count("\n") == 1 and "no drums" in err
    rc, out, _ = _cli(capsys, "stiffness", str(f), "--at", "2,3", "--set", "defaults.cable_stiffness=2e5")
    assert rc == 0 and "natural frequencies" in out
    for argv in (["stiffness", str(f), "--at", "2,3", "--drums", "free", "--set", "defaults.cable_stiffness=2e5"],
                 ["simulate", str(f), "--elastic", "--set", "defaults.cable_stiffness=2e5"],
                 ["demo", str(f), "--out", str(tmp_path / "demo")]):
        rc, out, err = _cli(capsys, *argv)
        assert rc == 2 and out == "" and err.count("\n") == 1 and "no drums" in err, (argv, err)
    assert not (tmp_path / "demo").exists()
