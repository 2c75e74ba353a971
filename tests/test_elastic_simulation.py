"""The elastic-cable simulation: free vibration at the predicted frequencies, convergence to rigid cables."""

from __future__ import annotations

import numpy as np
import pytest

from cdpr.elastic import elastic_tensions, natural_frequencies, simulate_elastic, unstretched_lengths, verify_law_elastic
from cdpr.robot_file import default_robot
from cdpr.tensions import distribute_tensions
from cdpr.trajectory import StraightPath, make_law


def _crossing_frequency(t, y):
    """Frequency [Hz] from the mean spacing of the zero crossings of a sampled sinusoid."""
    s = np.sign(y)
    i = np.flatnonzero(s[1:] != s[:-1])
    tc = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    return 1.0 / (2.0 * np.mean(np.diff(tc)))


@pytest.mark.parametrize("mode", [2, 5])
def test_free_vibration_at_the_predicted_drums_free_frequency(mode):
    """Start on one mode of (platform, drums) with the motors holding their static torques:
    the motion is that mode's sinusoid, at the frequency of the stiffness matrix (1e-4: the
    eigenproblem uses the symmetric part of a matrix asymmetric by tau/EA ~ 1e-5)."""
    robot = default_robot().replace(cable_stiffness=np.full(4, 1000.0))
    pose = np.array([2.0, 3.0])
    tau = distribute_tensions(robot, pose, np.zeros(2)).tension[0]
    f, modes, _ = natural_frequencies(robot, pose, tau, drums="free")
    phi = modes[:, mode]
    eps = 1e-6 / np.abs(phi[:2]).max()
    l0 = unstretched_lengths(robot, pose, tau)
    pose0 = pose + eps * phi[:2]
    tau0 = elastic_tensions(robot, pose0, l0 - robot.drum_radius * eps * phi[2:])  # the drums' share of the mode
    T = 3.0 / f[mode]
    hold = robot.drum_radius * tau
    sim = simulate_elastic(robot, lambda t: hold, pose0, np.zeros(2), tau0, T, t_eval=np.linspace(0, T, 3001),
                           rtol=1e-10, atol=1e-14)
    assert sim.status == "ok"
    y = (sim.poses - pose) @ phi[:2]
    assert _crossing_frequency(sim.time, y) == pytest.approx(f[mode], rel=1e-4)


def test_converges_to_the_rigid_motion_as_EA_grows():
    """The rigid model's torques on elastic cables: the tracking error falls like 1/EA."""
    path = StraightPath([2.0, 3.0], [3.0, 2.0])
    law = make_law("poly5", duration=1.2, length=path.length)
    errs = []
    for EA in (1e3, 1e4):
        robot = default_robot().replace(cable_stiffness=np.full(4, EA))
        ver = verify_law_elastic(robot, path, law, rtol=1e-8, atol=1e-10, torque_samples=801, samples=201)
        assert ver.simulation.status == "ok"
        errs.append(ver.max_position_error)
    assert errs[0] < 2e-3
    assert 5.0 < errs[0] / errs[1] < 20.0
