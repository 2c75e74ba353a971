"""Workspace maps against independent per-point computations.

The map's cells must hold what :func:`guaranteed_acceleration` and :func:`max_force` give at the
cell centres (solved with the reference backend, point by point); the worst case over directions
must equal the brute-force minimum over every direction of the full circle (the map computes half
of them and takes the other half from the symmetry a_max(-d) = -a_min(d), which is checked on its
own); and the command line must write what the library computes.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from cdpr.indices import guaranteed_acceleration, max_force
from cdpr.robot_file import default_robot, load_robot
from cdpr.workspace import PLANES, map_grid, workspace_map
from conftest import TESTS

SPATIAL = TESTS.parent / "examples" / "robots" / "spatial_8_cables.yaml"


@pytest.fixture(scope="module")
def robot():
    return default_robot()


@pytest.fixture(scope="module")
def one_direction(robot):
    return workspace_map(robot, (2.5, -3.0), resolution=(13, 9))


def test_grid_cells_and_edges(robot):
    x, y, xe, ye, P, level = map_grid(robot, (4, 3), x_range=(1.0, 3.0), y_range=(0.5, 2.0))
    np.testing.assert_allclose(xe, [1.0, 1.5, 2.0, 2.5, 3.0])
    np.testing.assert_allclose(x, [1.25, 1.75, 2.25, 2.75])
    np.testing.assert_allclose(y, [0.75, 1.25, 1.75])
    assert P.shape == (3, 4, 2) and level is None
    np.testing.assert_allclose(P[2, 1], [1.75, 1.75])  # row = y index, column = x index


def test_cells_equal_the_index_at_their_centres(robot, one_direction):
    m = one_direction
    rng = np.random.default_rng(1)
    for r, c in zip(rng.integers(0, 9, 6), rng.integers(0, 13, 6)):
        p = np.array([m.x[c], m.y[r]])
        ga = guaranteed_acceleration(robot, p, (2.5, -3.0), solver="reference")
        mf = max_force(robot, p, (2.5, -3.0), solver="reference")
        assert m.status[r, c] == ga.status[0]
        for q, ref in (("accel_max", ga.accel_max), ("accel_min", ga.accel_min),
                       ("speed_max_accel", ga.speed_max_accel), ("speed_max_decel", ga.speed_max_decel),
                       ("max_force", mf.force)):
            assert m.grid(q)[r, c] == pytest.approx(float(ref[0]), rel=1e-8, abs=1e-9), q


def test_reversing_the_direction_swaps_acceleration_and_deceleration(robot):
    """a_max(-d) = -a_min(d) with the same speed range: what the worst-case map relies on."""
    P = np.random.default_rng(2).uniform(0.3, 4.7, (40, 2))
    d = np.array([0.3, 0.9])
    fwd = guaranteed_acceleration(robot, P, d, solver="reference")
    rev = guaranteed_acceleration(robot, P, -d, solver="reference")
    np.testing.assert_array_equal(fwd.status, rev.status)
    ok = fwd.status == "ok"
    assert ok.sum() > 20
    np.testing.assert_allclose(rev.accel_max[ok], -fwd.accel_min[ok], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(rev.speed_max_accel[ok], fwd.speed_max_decel[ok], rtol=1e-7)


def test_worst_case_is_the_minimum_over_the_full_circle(robot):
    K = 8
    m = workspace_map(robot, directions=K, resolution=(7, 6))
    flat = m.positions.reshape(-1, 2)
    angles = 2 * np.pi * np.arange(K) / K
    acc = np.stack([guaranteed_acceleration(robot, flat, (np.cos(a), np.sin(a))).accel_max for a in angles])
    spd = np.stack([guaranteed_acceleration(robot, flat, (np.cos(a), np.sin(a))).speed_max_accel for a in angles])
    valid = ~np.isnan(acc).any(axis=0)
    np.testing.assert_array_equal(m.valid.ravel(), valid)
    assert valid.sum() >= 20 and (~valid).sum() >= 1  # both kinds of cells present
    np.testing.assert_allclose(m.grid("accel_worst").ravel()[valid], acc[:, valid].min(axis=0), rtol=1e-9)
    np.testing.assert_allclose(m.grid("speed_worst").ravel()[valid], spd[:, valid].min(axis=0), rtol=1e-7)
    # the reported direction attains the minimum (ties between symmetric directions are common)
    reported = np.rint(m.grid("direction_worst").ravel()[valid] / (2 * np.pi / K)).astype(int) % K
    np.testing.assert_allclose(acc[reported, np.flatnonzero(valid)], acc[:, valid].min(axis=0), rtol=1e-9)
    assert np.all(np.isnan(m.grid("accel_worst").ravel()[~valid]))
    assert m.directions.shape == (K, 2)


def test_shares_and_summary(one_direction):
    m = one_direction
    a = m.grid("accel_max")
    assert m.share_at_least("accel_max", 4.0) == pytest.approx(np.mean(np.nan_to_num(a, nan=-np.inf) >= 4.0))
    amin = m.grid("accel_min")
    assert m.share_at_least("accel_min", 4.0) == pytest.approx(np.mean(np.nan_to_num(amin, nan=np.inf) <= -4.0))
    s = m.summary()
    assert s["quantities"]["accel_max"]["max"] == pytest.approx(np.nanmax(a))
    assert s["quantities"]["accel_max"]["unit"] == "m/s^2"
    headers, cols = m.columns()
    assert headers[:3] == ["x [m]", "y [m]", "status"] and "accel_max [m/s^2]" in headers
    k = headers.index("accel_max [m/s^2]")
    np.testing.assert_array_equal(cols[k], a.ravel())
    X, Y = np.meshgrid(m.x, m.y)
    np.testing.assert_array_equal(cols[0], X.ravel())


def test_spatial_map_in_a_plane_at_a_level():
    robot = load_robot(SPATIAL)
    lo, hi = robot.frame_min, robot.frame_max
    level = float(lo[1] + 0.4 * (hi[1] - lo[1]))
    m = workspace_map(robot, (1.0, 0.0, 0.5), resolution=5, plane="xz", level=level, solver="fast")
    assert m.positions.shape == (5, 5, 3)
    np.testing.assert_allclose(m.positions[..., 1], level)
    np.testing.assert_allclose(m.positions[0, :, 0], m.x)
    np.testing.assert_allclose(m.positions[:, 0, 2], m.y)
    r, c = 2, 3
    ga = guaranteed_acceleration(robot, m.positions[r, c], (1.0, 0.0, 0.5), solver="reference")
    assert m.status[r, c] == ga.status[0]
    if ga.status[0] == "ok":
        assert m.grid("accel_max")[r, c] == pytest.approx(ga.accel_max[0], rel=1e-8)
    assert set(PLANES) == {"xy", "xz", "yz"}


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"direction": None}, "either a direction or"),
        ({"direction": (1.0, 0.0), "directions": 8}, "not both"),
        ({"directions": 6.5}, "even whole number"),
        ({"directions": 2}, "even whole number"),
        ({"direction": (1.0, 0.0, 0.0)}, "direction: expected 2 components"),
        ({"direction": (1.0, 0.0), "resolution": 1}, "resolution"),
        ({"direction": (1.0, 0.0), "x_range": (2.0, 1.0)}, "x_range: expected two finite numbers"),
        ({"direction": (1.0, 0.0), "y_range": (0.0, 9.0)}, "y_range: 0..9 m leaves the frame's y extent 0..5 m"),
        ({"direction": (1.0, 0.0), "plane": "xz"}, "plane: a planar robot's map lies in 'xy'"),
        ({"direction": (1.0, 0.0), "plane": "ab"}, "plane: expected one of"),
        ({"direction": (1.0, 0.0), "level": 1.0}, "level: only for spatial robots"),
    ],
)
def test_bad_arguments_name_the_field(robot, kwargs, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)").replace(".", r"\.")):
        workspace_map(robot, **kwargs)


def test_plot_draws_the_grid(one_direction):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import QuadMesh

    ax = one_direction.plot("speed_max_accel")
    mesh = [c for c in ax.collections if isinstance(c, QuadMesh)]
    assert len(mesh) == 1
    np.testing.assert_allclose(np.asarray(mesh[0].get_array()).reshape(9, 13), one_direction.grid("speed_max_accel"))
    assert "speed range" in ax.figure.axes[-1].get_ylabel()  # the colour bar, with its unit
    plt.close(ax.figure)


def test_command_line_writes_what_the_library_computes(tmp_path, robot, capsys):
    """``cdpr map`` in this process (run_cli): its JSON, PNG and CSV are the library's map."""
    from cli_run import run_cli

    png, csv = tmp_path / "map.png", tmp_path / "map.csv"
    argv = ["map", "--direction", "2.5,-3", "--resolution", "13,9",
            "--out", str(png), "--csv", str(csv), "--json", "--require-accel", "4"]
    rc, out, err = run_cli(capsys, *argv)
    lib = workspace_map(robot, (2.5, -3.0), resolution=(13, 9))
    every = np.all((lib.grid("accel_max") >= 4) & (lib.grid("accel_min") <= -4) & lib.valid)
    assert rc == (0 if every else 1), err  # --require-accel: does every cell guarantee it?
    data = json.loads(out)
    got = np.array(data["values"]["accel_max"], dtype=float)
    np.testing.assert_allclose(got, lib.grid("accel_max"), rtol=1e-12)
    assert data["require_accel"]["share_of_cells"]["accel_max"] == pytest.approx(lib.share_at_least("accel_max", 4.0))
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    rows = [line for line in csv.read_text().splitlines() if not line.startswith("#")]
    assert len(rows) == 1 + 13 * 9
    # an existing file is kept without --force: exit 2, nothing written
    before = png.read_bytes()
    rc, out, err = run_cli(capsys, *argv[:-3], "--out", str(png))
    assert rc == 2 and "exists; use --force" in err and out == ""
    assert png.read_bytes() == before


def test_rigid_planar_platform_at_a_fixed_orientation():
    from strategies import ring_robot

    robot = ring_robot(np.random.default_rng(1), "1R2T", 5, gravity="random", attachment_noise=0.1,
                       torque_max_range=(1.0, 5.0))
    m = workspace_map(robot, (1.0, 0.3), resolution=7, orientation=0.1)
    assert m.valid.any() and (~m.valid).any()
    for r, c in ((2, 3), (3, 3), (5, 1), (0, 0)):
        ga = guaranteed_acceleration(robot, [m.x[c], m.y[r]], (1.0, 0.3), orientation=0.1, solver="reference")
        assert m.status[r, c] == ga.status[0]
        if ga.status[0] == "ok":
            assert m.grid("accel_max")[r, c] == pytest.approx(ga.accel_max[0], rel=1e-8)
