"""Stiffness maps and the natural frequency along a motion."""

from __future__ import annotations

import numpy as np
import pytest

from cdpr.elastic import elastic_wrench, motion_frequencies, platform_stiffness, stiffness_map, unstretched_lengths
from cdpr.robot_file import default_robot
from cdpr.trajectory import StraightPath, make_law


def _robot():
    return default_robot().replace(cable_stiffness=np.full(4, 1000.0))


def test_map_cells_equal_the_pointwise_stiffness_and_finite_differences():
    robot = _robot()
    wmap = stiffness_map(robot, direction=[1.0, 0.0], resolution=6)
    ok = wmap.status == "ok"
    assert ok.sum() >= 20  # near the middle of an edge no tensions within [0.1, 0.5] N hold the point
    assert np.all(np.isnan(wmap.grid("frequency")[~ok]))
    for j, i in np.argwhere(ok)[::7]:
        p = wmap.positions[j, i]
        res = platform_stiffness(robot, p)
        assert wmap.grid("frequency")[j, i] == pytest.approx(res.lowest, rel=1e-12)
        # stiffness along x: minus the x force change per unit x displacement, at fixed l0
        l0 = unstretched_lengths(robot, p, res.tension)
        h = 1e-7
        fx = lambda dx: elastic_wrench(robot, p + [dx, 0.0], l0)[0]  # noqa: E731
        assert wmap.grid("stiffness")[j, i] == pytest.approx(-(fx(h) - fx(-h)) / (2 * h), rel=1e-6)


def test_motion_spectrum_scales_with_the_duration():
    """A poly5 law twice as long has its spectral content at half the frequency."""
    robot = _robot()
    path = StraightPath([1.5, 4.0], [4.0, 1.0])
    fast = motion_frequencies(robot, path, make_law("poly5", duration=1.54, length=path.length), samples=201)
    slow = motion_frequencies(robot, path, make_law("poly5", duration=3.08, length=path.length), samples=201)
    assert slow.content_frequency / fast.content_frequency == pytest.approx(0.5, rel=0.03)
    assert np.all(np.isfinite(fast.frequency))
    assert fast.ratio == pytest.approx(fast.content_frequency / np.min(fast.frequency), rel=1e-12)
    assert 0 <= fast.energy_above < 1e-3 and fast.ratio < 0.5
    # the frequency at the start is the one of the start pose with the start tensions
    from cdpr.elastic import natural_frequencies
    from cdpr.tensions import inverse_dynamics
    from cdpr.trajectory import law_states

    q, v, a = law_states(robot, path, make_law("poly5", duration=1.54, length=path.length), [0.0])
    inv = inverse_dynamics(robot, q, v, a)
    f, _, _ = natural_frequencies(robot, q[0], inv.tension[0])
    assert fast.frequency[0] == pytest.approx(f[0], rel=1e-9)


def test_cli_map_frequency_and_simulate_elastic(capsys, tmp_path):
    import json

    from cdpr.cli import main

    assert main(["map", "--quantity", "frequency", "--resolution", "6", "--set", "defaults.cable_stiffness=1000",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    lib = stiffness_map(_robot(), resolution=6)
    assert np.allclose(np.array(out["values"]["frequency"], dtype=float), lib.grid("frequency"), equal_nan=True)
    assert main(["map", "--quantity", "frequency", "--resolution", "6"]) == 2  # rigid cables
    assert "cable_stiffness" in capsys.readouterr().err
    assert main(["map", "--quantity", "stiffness", "--resolution", "6", "--set", "defaults.cable_stiffness=1000"]) == 2
    assert "--direction" in capsys.readouterr().err
    # a soft cable: the rigid torques overstretch it and slacken it -> the yes/no answer is no (exit 1)
    rc = main(["simulate", "--elastic", "--set", "defaults.cable_stiffness=300", "--samples", "101", "--json"])
    res = json.loads(capsys.readouterr().out)
    assert rc == 1 and res["slack"] and res["max_tension"] > 0.5
    assert res["max_position_error"] > 1e-3


def test_cli_frequency_map_says_what_infeasible_means_at_rest(capsys):
    """A frequency map has no line of motion: its infeasible cells are those where no tensions within
    [0.1, 0.5] N hold the point at rest (an LP written here over the map's cell centres)."""
    import json

    from scipy.optimize import linprog

    from cli_run import run_cli

    robot = _robot()
    rc, out, _ = run_cli(capsys, "map", "--quantity", "frequency", "--resolution", "6",
                         "--set", "defaults.cable_stiffness=1000", "--json")
    data = json.loads(out)
    status = np.array(data["status"])
    held = np.zeros(status.shape, dtype=bool)
    for j, y in enumerate(data["y"]):
        for i, x in enumerate(data["x"]):
            u = robot.anchors - [x, y]
            S = (u / np.linalg.norm(u, axis=1)[:, None]).T
            lp = linprog(np.zeros(4), A_eq=S, b_eq=np.zeros(2), bounds=[(0.1, 0.5)] * 4, method="highs")
            held[j, i] = lp.status == 0
    np.testing.assert_array_equal(status == "infeasible", ~held)
    infeasible = int(np.sum(~held))
    assert infeasible > 0
    cells = status.reshape(-1)
    rc, out, _ = run_cli(capsys, "map", "--quantity", "frequency", "--resolution", "6",
                         "--set", "defaults.cable_stiffness=1000")
    assert rc == 0
    assert f"infeasible {infeasible}, ok {len(cells) - infeasible}" in out
    assert ("  infeasible: lp finds no tension distribution within the tension limits that holds the platform "
            "at rest here (against gravity, if any): no stiffness and no natural frequency") in out.splitlines()
    assert "line of motion" not in out and "the index" not in out
