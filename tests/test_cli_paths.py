"""``--path FILE`` on the commands that take ``--start/--end``: same outputs, any path."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from cdpr.cli import main
from cdpr.paths import load_path
from cdpr.robot_file import default_robot

ROOT = Path(__file__).resolve().parents[1]
CIRCLE = str(ROOT / "examples" / "paths" / "circle.yaml")


def _json(capsys, argv, rc=0):
    assert main(argv) == rc
    return json.loads(capsys.readouterr().out)


@pytest.fixture
def line_file(tmp_path):
    p = tmp_path / "line.yaml"
    p.write_text("format: cdpr-path/1\ntype: line\nstart: [1.5, 4]\nend: [4, 1]\n", encoding="utf-8")
    return str(p)


def test_line_path_file_equals_start_end(capsys, line_file):
    a = _json(capsys, ["index", "--points", "21", "--json"])
    b = _json(capsys, ["index", "--path", line_file, "--points", "21", "--json"])
    for key in ("s", "position", "accel_max", "accel_min", "speed_max_accel", "speed_max_decel",
                "tension_accel", "tension_decel", "status"):
        assert np.allclose(np.array(a[key], dtype=float) if key != "status" else 0,
                           np.array(b[key], dtype=float) if key != "status" else 0, rtol=1e-12, atol=0, equal_nan=True)
        assert key != "status" or a[key] == b[key]
    ca = _json(capsys, ["check", "--json"])
    cb = _json(capsys, ["check", "--path", line_file, "--json"])
    assert cb["min_duration"] == pytest.approx(ca["min_duration"], rel=1e-12)
    assert cb["feasible"] == ca["feasible"]


def test_index_along_a_circle_equals_the_library(capsys):
    from cdpr.indices import index_along_path

    out = _json(capsys, ["index", "--path", CIRCLE, "--points", "9", "--json"])
    lib = index_along_path(default_robot(), load_path(CIRCLE), points=9)
    assert np.allclose(np.array(out["accel_max"], dtype=float), lib.accel_max, rtol=1e-12, equal_nan=True)
    assert np.allclose(np.array(out["speed_max_accel"], dtype=float), lib.speed_max_accel, rtol=1e-12, equal_nan=True)
    assert out["status"] == lib.status.tolist() and "compute_seconds" in out


def test_speed_range_tradeoff_equals_the_library(capsys):
    from cdpr.indices.tradeoff import acceleration_tradeoff

    out = _json(capsys, ["index", "--path", CIRCLE, "--points", "7", "--speed", "1.5", "--json"])
    lib = acceleration_tradeoff(default_robot(), load_path(CIRCLE), [1.5], points=7)
    assert np.allclose(np.array(out["accel_max"], dtype=float), lib.accel_max[:, 0], rtol=1e-12, equal_nan=True)
    # a speed range [0, V] asks more than the thesis pair at rest: never above the index's a_max
    idx = _json(capsys, ["index", "--path", CIRCLE, "--points", "7", "--json"])
    assert np.all(np.array(out["accel_max"], dtype=float) <= np.array(idx["accel_max"], dtype=float) + 1e-9)


def test_check_and_optimal_along_a_circle(capsys):
    from cdpr.time_optimal import time_optimal_motion

    slow = _json(capsys, ["check", "--path", CIRCLE, "--duration", "8", "--json"])
    assert slow["feasible"] and slow["min_duration"] < 8
    fast = _json(capsys, ["check", "--path", CIRCLE, "--duration", "4", "--json"], rc=1)
    assert not fast["feasible"] and fast["min_duration"] == pytest.approx(slow["min_duration"], rel=1e-9)
    opt = _json(capsys, ["optimal", "--path", CIRCLE, "--points", "61", "--json"])
    lib = time_optimal_motion(default_robot(), load_path(CIRCLE), points=61)
    assert opt["duration"] == pytest.approx(lib.duration, rel=1e-12)
    assert opt["duration"] < slow["min_duration"]  # free speed and acceleration beat the poly5 law


def test_an_arc_in_degrees_is_refused_naming_radians(capsys, tmp_path):
    """end_angle: 90 meant as degrees: 90 rad would be 90 / (2 pi) = 14.3 turns; 90 deg = pi / 2 rad."""
    from cli_run import run_cli

    deg = tmp_path / "deg.yaml"
    deg.write_text("format: cdpr-path/1\ntype: arc\ncenter: [2.5, 2.5]\nradius: 1\nstart_angle: 0\nend_angle: 90\n")
    for command in ("index", "check", "optimal"):
        rc, out, err = run_cli(capsys, command, "--path", str(deg), *(["--duration", "9"] if command == "check" else []))
        assert (rc, out) == (2, "")
        assert err.strip().splitlines() == [
            f"cdpr {command}: error: --path {deg}: end_angle: 90 rad is {90 / (2 * np.pi):.3g} turns; angles are in radians "
            f"(90 deg = {np.pi / 2:.5g} rad); for more than one turn set multi_turn: true"]


def test_bad_path_input_is_one_line_exit_2(capsys, tmp_path, line_file):
    bad = tmp_path / "bad.yaml"
    bad.write_text("format: cdpr-path/1\ntype: arc\ncenter: [2.5, 2.5]\nradius: 4\nstart_angle: 0\nend_angle: 1\n")
    for argv, part in ((["index", "--path", str(bad)], "frame"),
                       (["index", "--path", line_file, "--start", "1,1"], "not both"),
                       (["check", "--path", str(tmp_path / "missing.yaml")], "missing.yaml"),
                       (["optimal", "--path", CIRCLE, "--orientation", "0.1"], "--orientation")):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and part in err[0], (argv, err)


def test_orientation_with_a_path_file_is_one_line(capsys, line_file):
    """A path file carries its orientation: --orientation beside --path on a rigid robot reached
    the index as ValueError ('the path carries its own orientation'), with a traceback."""
    from cli_run import run_cli

    rigid = str(ROOT / "examples" / "robots" / "planar_rigid_4.yaml")
    spatial = str(ROOT / "examples" / "robots" / "spatial_8_cables.yaml")
    line3 = Path(line_file).with_name("line3.yaml")
    line3.write_text("format: cdpr-path/1\ntype: line\nstart: [0, 0, 1]\nend: [0.2, 0.1, 1]\n")
    want = ("--orientation: not with --path; put the orientation in the path file (its orientation key: an "
            "angle [rad] in the plane, a rotation vector [rad] in space)")
    for robot, path, value in ((rigid, CIRCLE, "0.1"), (rigid, line_file, "0.1"), (spatial, str(line3), "0,0,0.1")):
        for command, extra in (("index", ["--points", "5"]), ("optimal", ["--points", "5"]),
                               ("check", ["--samples", "5"]), ("simulate", ["--samples", "5"]),
                               ("size", ["--duration", "2"])):
            rc, out, err = run_cli(capsys, command, robot, "--path", path, "--orientation", value, *extra)
            assert (rc, out, err) == (2, "", f"cdpr {command}: error: {want}\n"), (command, robot, path)
    # with --start/--end it is the pose's fixed orientation, as before
    rc, out, err = run_cli(capsys, "index", rigid, "--start", "1.5,2", "--end", "2.5,2.2", "--orientation", "0.1",
                           "--points", "3")
    assert (rc, err) == (0, "")


def test_optimal_along_a_turn_prints_rad_per_second(capsys, tmp_path):
    """A turn in place is parametrised by its angle: the peak path speed and acceleration are in
    rad/s and rad/s^2 (they were printed as m/s and m/s^2), the same numbers as --json."""
    from cli_run import run_cli

    turn = tmp_path / "turn.yaml"
    turn.write_text("format: cdpr-path/1\ntype: turn\nposition: [2, 2]\norientations: [0, 0.5]\n")
    rigid = str(ROOT / "examples" / "robots" / "planar_rigid_4.yaml")
    rc, out, err = run_cli(capsys, "optimal", rigid, "--path", str(turn), "--points", "11")
    assert (rc, err) == (0, "")
    line = next(x for x in out.splitlines() if x.startswith("time-optimal duration"))
    data = _json(capsys, ["optimal", rigid, "--path", str(turn), "--points", "11", "--json"])
    assert f"peak speed {max(data['speed']):.6g} rad/s, acceleration {min(data['accel']):.6g} .. " \
           f"{max(data['accel']):.6g} rad/s^2" in line, line
