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


# ---------------------------------------------------------------------------- what the run reports (issue #23)
_STIFF = ["--set", "defaults.cable_stiffness=1e5", "--start", "2,3", "--end", "2.1,3", "--duration", "0.4"]


def test_simulate_elastic_says_why_no_vibration_is_measured_and_the_frequency_when_it_is(capsys):
    """16 output times over 0.4 s resolve up to 18.75 Hz (Nyquist), far below the axial modes
    (116 Hz and up): the run printed 'nan Hz'; it must say why, and with the output times it names
    the spectrum finds a predicted mode."""
    import json
    import re

    from cli_run import run_cli

    rc, text, _ = run_cli(capsys, "simulate", "--elastic", *_STIFF, "--samples", "16")
    assert "nan" not in text
    line = next(x for x in text.splitlines() if x.startswith("vibration in the run"))
    nyquist = 0.5 * 15 / 0.4
    assert line.startswith("vibration in the run: not measured (") and f"up to {nyquist:.4g} Hz" in line
    need = int(re.search(r"; (\d+) output times", line).group(1))
    rc, out, _ = run_cli(capsys, "simulate", "--elastic", *_STIFF, "--samples", "16", "--json")
    v = json.loads(out)
    f = np.array(v["predicted_frequencies"])
    target = f[f > 2 / 0.4][0]  # the lowest mode two periods of the run can show
    assert f"predicted {target:.4g} Hz" in line and need == int(np.ceil(4 * target * 0.4)) + 1
    assert v["simulated_frequency"] is None or not np.isfinite(v["simulated_frequency"])
    assert v["frequency_note"] in line
    # the verdict follows from the tensions printed, to the stated tolerance (0.0946 N < 0.1 N here)
    tol = v["tolerances"]["tension"]
    assert tol == pytest.approx(1e-6 * 0.5)
    outside = v["min_tension"] < 0.1 - tol or v["max_tension"] > 0.5 + tol
    assert (v["status"] == "ok") == (not outside) and (rc == 0) == (not outside)
    assert f"status: {v['status']} (" in text and f"tolerance {tol:.3g} N" in text
    rc, out, _ = run_cli(capsys, "simulate", "--elastic", *_STIFF, "--samples", str(need), "--json")
    v = json.loads(out)
    assert v["frequency_note"] == "" and np.min(np.abs(f - v["simulated_frequency"])) < 0.05 * target


def test_elastic_verification_repr_is_short_and_its_figure_title_true():
    robot = default_robot().replace(cable_stiffness=np.full(4, 1e5))
    path = StraightPath([2.0, 3.0], [2.1, 3.0])
    law = make_law("poly5", duration=0.4, length=path.length)
    ver = verify_law_elastic(robot, path, law, samples=187)
    text = repr(ver)
    assert len(text) < 2500 and text.startswith("ElasticVerification(") and "(187, 2)" in text
    assert f"max_position_error={ver.max_position_error:.6g}" in text
    f = ver.predicted_frequencies
    assert np.isfinite(ver.simulated_frequency) and f[0] < 1.0 < ver.simulated_frequency
    title = ver.plot().get_title()
    # the lowest predicted frequency is named as the lowest, the measured one as measured
    assert f"lowest natural frequency {f[0]:.4g} Hz" in title
    assert f"vibration {ver.simulated_frequency:.4g} Hz" in title and f"{ver.predicted_frequency:.4g} Hz" in title
