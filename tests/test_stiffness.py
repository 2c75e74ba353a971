"""Stiffness and natural frequencies on elastic cables, against finite differences and closed forms."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from cdpr.dynamics import gravity_wrench, mass_matrix
from cdpr.elastic import (
    drum_coupled_stiffness,
    elastic_tensions,
    elastic_wrench,
    natural_frequencies,
    platform_stiffness,
    stiffness_matrix,
    unstretched_lengths,
)
from cdpr.kinematics import split_pose, structure_matrix
from cdpr.robot import RobotError
from cdpr.robot_file import load_robot

from conftest import square_planar

SPATIAL = Path(__file__).resolve().parents[1] / "examples" / "robots" / "spatial_8_cables.yaml"


def _displaced(robot, pose, dx):
    """The pose moved by dx = (dp, dtheta): a small world-frame rotation composed on the left."""
    q = np.array(pose, dtype=float)
    d = robot.d
    q[:d] += dx[:d]
    if robot.is_rigid:
        if d == 2:
            q[2] += dx[2]
        else:
            q[3:] = (Rotation.from_rotvec(dx[3:]) * Rotation.from_rotvec(q[3:])).as_rotvec()
    return q


def _fd_stiffness(robot, pose, l0, h=1e-7):
    n = robot.n
    K = np.zeros((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        wp = elastic_wrench(robot, _displaced(robot, pose, e), l0)
        wm = elastic_wrench(robot, _displaced(robot, pose, -e), l0)
        K[:, j] = -(wp - wm) / (2 * h)
    return K


def _robots():
    rng = np.random.default_rng(3)
    out = []
    for motion in ("planar-point", "planar-rigid"):
        r = square_planar(motion, cable_stiffness=[800.0, 1200.0, 1000.0, 900.0])
        pose = np.array([1.7, 3.1] + ([0.2] if r.is_rigid else []))
        out.append((r, pose, rng.uniform(0.15, 0.45, r.m)))
    sp = load_robot(SPATIAL, ["defaults.cable_stiffness=2.0e5"])
    out.append((sp, np.array([0.2, -0.1, 1.1, 0.05, -0.08, 0.1]), rng.uniform(30, 300, sp.m)))
    pt = sp.replace(motion="spatial-point", attachments=None, inertia=None)
    out.append((pt, np.array([0.3, 0.2, 0.9]), rng.uniform(30, 300, pt.m)))
    return out


@pytest.mark.parametrize("case", range(4), ids=["2T", "1R2T", "3R3T", "3T"])
def test_stiffness_matrix_matches_finite_differences(case):
    """K = -dw/dx at fixed unstretched lengths, any tensions (not only an equilibrium)."""
    robot, pose, tau = _robots()[case]
    l0 = unstretched_lengths(robot, pose, tau)
    assert np.allclose(elastic_tensions(robot, pose, l0), tau, rtol=1e-12)
    K = stiffness_matrix(robot, pose, tau)
    K_fd = _fd_stiffness(robot, pose, l0)
    assert np.allclose(K, K_fd, rtol=1e-5, atol=1e-6 * np.abs(K).max())


def test_axial_part_is_S_diag_S_transpose():
    """With zero tension only the axial term is left: K = S diag(EA/l) S^T."""
    robot, pose, _ = _robots()[1]
    tau = np.zeros(robot.m)
    S = structure_matrix(robot, pose)
    _, R = split_pose(robot, pose)
    lengths = np.linalg.norm(robot.anchors - pose[:2] - robot.attachments @ R.T, axis=1)
    expected = S @ np.diag(robot.cable_stiffness / lengths) @ S.T
    assert np.allclose(stiffness_matrix(robot, pose, tau), expected, rtol=1e-12)


def test_one_cable_string_stiffness():
    """A point on two opposite cables along x: k_x = 2 EA/l0, k_y = 2 tau / l (a taut string)."""
    from cdpr.robot import Robot

    robot = Robot(motion="planar-point", anchors=[[0, 0], [2, 0], [1, 1], [1, -1]], mass=1.0,
                  drum_radius=0.1, drum_inertia=1e-4, tension_min=0.0, tension_max=100.0, torque_max=50.0,
                  cable_stiffness=[1000.0, 1000.0, 500.0, 500.0])
    pose = np.array([1.0, 0.0])
    tau = np.array([10.0, 10.0, 0.0, 0.0])
    K = stiffness_matrix(robot, pose, tau)
    l0 = 1.0 / (1 + 10.0 / 1000.0)
    assert K[0, 0] == pytest.approx(2 * 1000.0 / l0, rel=1e-12)
    assert K[1, 1] == pytest.approx(2 * 500.0 + 2 * 10.0 / 1.0, rel=1e-12)
    assert K[0, 1] == pytest.approx(0.0, abs=1e-9)


def test_symmetric_at_equilibrium_and_frequencies_from_eigh():
    """At a static tension distribution K is symmetric; omega^2 solve K phi = omega^2 M phi."""
    robot = load_robot(SPATIAL, ["defaults.cable_stiffness=2.0e5"])
    pose = np.array([0.1, 0.2, 1.0, 0.02, 0.03, -0.05])
    res = platform_stiffness(robot, pose, method="lp")
    assert res.status == "ok"
    S = structure_matrix(robot, pose)
    assert np.allclose(S @ res.tension, -gravity_wrench(robot), atol=1e-7)
    K = res.stiffness_matrix
    assert res.asymmetry < 1e-9
    M = mass_matrix(robot, pose)
    w2 = (2 * np.pi * res.frequencies) ** 2
    for j in range(robot.n):
        phi = res.modes[:, j]
        assert np.allclose(K @ phi, w2[j] * (M @ phi), rtol=1e-7, atol=1e-7 * np.abs(K).max() * np.abs(phi).max())
    assert np.all(np.diff(res.frequencies) >= 0)
    assert np.allclose(res.modes.T @ M @ res.modes, np.eye(robot.n), atol=1e-9)


def test_point_mass_frequency_closed_form():
    """A mass on two collinear cables: f = sqrt(2 EA / (l0 m)) / 2 pi along them."""
    from cdpr.robot import Robot

    robot = Robot(motion="planar-point", anchors=[[0, 0], [2, 0], [1, 1], [1, -1]], mass=0.5,
                  drum_radius=0.1, drum_inertia=1e-4, tension_min=0.0, tension_max=100.0, torque_max=50.0,
                  cable_stiffness=1000.0)
    pose = np.array([1.0, 0.0])
    tau = np.array([5.0, 5.0, 5.0, 5.0])
    f, _, _ = natural_frequencies(robot, pose, tau)
    l0 = 1.0 / (1 + 5.0 / 1000.0)
    k = 2 * 1000.0 / l0 + 2 * 5.0 / 1.0  # axial pair plus the string pair across
    assert np.allclose(f, np.sqrt(k / 0.5) / (2 * np.pi), rtol=1e-12)


def test_free_drums_coupled_stiffness_matches_finite_differences():
    """Drums free: the coupled matrix against finite differences of cable forces and drum torques."""
    robot, pose, tau = _robots()[1]
    l0 = unstretched_lengths(robot, pose, tau)
    Kc = drum_coupled_stiffness(robot, pose, tau)
    n, m, r = robot.n, robot.m, robot.drum_radius

    def forces(z):
        q = _displaced(robot, pose, z[:n])
        l0z = l0 - r * z[n:]  # reeling in shortens the free cable
        t = elastic_tensions(robot, q, l0z)
        return np.concatenate([structure_matrix(robot, q) @ t, -r * t])  # platform wrench, drum torques

    h = 1e-7
    Kfd = np.zeros_like(Kc)
    for j in range(n + m):
        e = np.zeros(n + m)
        e[j] = h
        Kfd[:, j] = -(forces(e) - forces(-e)) / (2 * h)
    assert np.allclose(Kc, Kfd, rtol=1e-5, atol=1e-6 * np.abs(Kc).max())


def test_free_drums_have_more_modes_and_softer():
    robot = square_planar(cable_stiffness=1000.0)
    res_l = platform_stiffness(robot, [2.0, 3.0], drums="locked")
    res_f = platform_stiffness(robot, [2.0, 3.0], drums="free")
    assert res_l.frequencies.size == 2 and res_f.frequencies.size == 6
    # constant-torque drums cannot be stiffer than locked ones (Rayleigh: more freedom, lower first mode)
    assert res_f.lowest <= res_l.lowest + 1e-12


def test_rigid_cables_are_refused():
    with pytest.raises(RobotError, match=r"cables\.1\.cable_stiffness"):
        stiffness_matrix(square_planar(), [2.0, 2.0], np.full(4, 0.2))


def test_infeasible_tensions_are_a_status():
    robot = square_planar(cable_stiffness=1000.0, gravity=[0.0, -9.81], mass=10.0)
    res = platform_stiffness(robot, [2.5, 2.5])
    assert res.status == "infeasible"
    assert np.all(np.isnan(res.frequencies))


def test_cli_stiffness_json_equals_library(capsys):
    """``cdpr stiffness --json`` gives the library's numbers; a rigid cable is bad input (exit 2)."""
    import json

    from cdpr.cli import main
    from cdpr.robot_file import default_robot

    assert main(["stiffness", "--at", "2,3", "--set", "defaults.cable_stiffness=1000", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    lib = platform_stiffness(default_robot().replace(cable_stiffness=np.full(4, 1000.0)), [2.0, 3.0])
    assert out["status"] == "ok"
    assert np.allclose(out["stiffness_matrix"], lib.stiffness_matrix, rtol=1e-12)
    assert np.allclose(out["frequencies"], lib.frequencies, rtol=1e-12)
    assert np.allclose(out["tension"], lib.tension, rtol=1e-12)
    assert main(["stiffness", "--at", "2,3"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cable_stiffness" in err[0]
    assert main(["stiffness", "--at", "9,3", "--set", "defaults.cable_stiffness=1000"]) == 2
    assert "outside the frame" in capsys.readouterr().err


def _held_at_rest(anchors, point, lo, hi):
    """Independent LP: tensions in [lo, hi] with zero net force on a point without gravity."""
    from scipy.optimize import linprog

    u = np.asarray(anchors, float) - np.asarray(point, float)
    S = (u / np.linalg.norm(u, axis=1)[:, None]).T
    res = linprog(np.zeros(len(anchors)), A_eq=S, b_eq=np.zeros(2), bounds=list(zip(lo, hi)), method="highs")
    return res.status == 0


def test_cli_stiffness_at_a_pose_not_held_at_rest_exits_1(capsys):
    """No tension within [0.1, 0.5] N holds the thesis point at (2.5, 0.3) (the LP above): no stiffness,
    the yes/no answer 'is the platform held here' is no, exit 1, the status in --json; (2, 3) is held."""
    import json

    from cli_run import run_cli
    from cdpr.robot_file import default_robot

    robot = default_robot()
    lo, hi = robot.tension_min, robot.tension_max
    assert not _held_at_rest(robot.anchors, [2.5, 0.3], lo, hi) and _held_at_rest(robot.anchors, [2.0, 3.0], lo, hi)
    ea = ("--set", "defaults.cable_stiffness=1000")
    rc, out, err = run_cli(capsys, "stiffness", "--at", "2.5,0.3", *ea)
    assert (rc, err) == (1, "")
    assert "status infeasible" in out and "no stiffness" in out
    rc, out, _ = run_cli(capsys, "stiffness", "--at", "2.5,0.3", *ea, "--json")
    assert rc == 1 and json.loads(out)["status"] == "infeasible"
    assert run_cli(capsys, "stiffness", "--at", "2,3", *ea, "--json")[0] == 0
    rc, out, _ = run_cli(capsys, "stiffness", "--at", "0,0", *ea)  # on an anchor
    assert rc == 1 and "status singular" in out
    rc, out, _ = run_cli(capsys, "stiffness", "--help")
    assert rc == 0 and "1 it is not" in " ".join(out.split())


def test_cli_stiffness_names_the_unit_of_each_coordinate(capsys):
    """A point has metres only; a planar rigid body adds phi [rad]; the rows/columns of K say which."""
    from cli_run import run_cli

    rc, out, _ = run_cli(capsys, "stiffness", "--at", "2,3", "--set", "defaults.cable_stiffness=1000")
    assert rc == 0
    assert out.splitlines()[0] == "pose: x 2 m, y 3 m; tensions by lp: status ok"
    assert "rows/columns x, y) [N/m]:" in out and "rad" not in out
    rigid = str(SPATIAL.parent / "planar_rigid_4.yaml")
    rc, out, _ = run_cli(capsys, "stiffness", rigid, "--at", "2,2", "--orientation", "0.1",
                         "--set", "defaults.cable_stiffness=1e5")
    assert rc == 0
    assert out.splitlines()[0] == "pose: x 2 m, y 2 m, phi 0.1 rad; tensions by lp: status ok"
    assert "rows/columns x, y, phi)" in out
    rc, out, _ = run_cli(capsys, "stiffness", str(SPATIAL), "--at", "0,0,1", "--set", "defaults.cable_stiffness=1e5")
    assert out.splitlines()[0].startswith("pose: x 0 m, y 0 m, z 1 m, rx 0 rad, ry 0 rad, rz 0 rad;")
