"""Bounded memory: the analyses batched over points work chunk by chunk, and the result assembled
from chunks is the unchunked one bit for bit (each chunk's rows are built for the robot and the
column scales of the whole sample). A tiny chunk size (``formulation.CHUNK_POINTS``) makes a small
case cross many chunk boundaries; the reference is the same call with one chunk. Results that
cannot fit in the memory bound are refused in one line before anything is computed; long tables
and JSON are streamed in chunks and give the same text as written at once."""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest

from cdpr import formulation
from cdpr.cli import common, main
from cdpr.files import csv_chunks, csv_text
from cdpr.indices import acceleration_tradeoff, index_along_path, max_force
from cdpr.paths import Arc
from cdpr.robot_file import default_robot, load_robot
from cdpr.tensions import distribute_tensions
from cdpr.workspace import workspace_map

from pathlib import Path

SPATIAL = Path(__file__).resolve().parents[1] / "examples" / "robots" / "spatial_8_cables.yaml"


def _same(a, b):
    """Every array field of two results equal, NaN where NaN (exact, not to a tolerance)."""
    for name in ("status", "accel_max", "accel_min", "speed_max_accel", "speed_max_decel"):
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert x.shape == y.shape and np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), name
    for fam in ("accel", "decel", "accel_speed", "decel_speed"):
        for f in ("tension", "torque", "active"):
            x, y = getattr(getattr(a, fam), f), getattr(getattr(b, fam), f)
            assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), (fam, f)


def _both(monkeypatch, fn, chunk=3):
    whole = fn()
    monkeypatch.setattr(formulation, "CHUNK_POINTS", chunk)
    return whole, fn()


@pytest.mark.parametrize("model", ["full", "simplified"])
@pytest.mark.parametrize("solver", ["fast", "reference"])
def test_index_along_a_segment_chunked_is_unchunked(monkeypatch, model, solver):
    robot = default_robot()
    # one point outside the frame corner would be invalid; this segment crosses the whole frame
    whole, chunked = _both(monkeypatch, lambda: index_along_path(robot, [0.2, 4.8], [4.8, 0.3], 17, model=model,
                                                                 solver=solver))
    assert len(set(whole.status)) >= 1 and np.isfinite(whole.accel_max).sum() >= 10
    _same(whole, chunked)


def test_index_along_an_arc_of_a_heavy_cable_robot_chunked_is_unchunked(monkeypatch):
    """On a curve (finite speed ranges) and with heavy cables: the equivalent robot over the whole
    path is used by every chunk (over one chunk's poses it would be lighter)."""
    robot = default_robot().replace(cable_density=np.full(4, 5e-3))
    arc = Arc([2.5, 2.5], 1.2, 0.0, 4.0)
    whole, chunked = _both(monkeypatch, lambda: index_along_path(robot, arc, points=23), chunk=4)
    assert np.all(np.isfinite(whole.speed_max_accel[whole.status == "ok"]))
    _same(whole, chunked)


def test_spatial_index_with_orientation_chunked_is_unchunked(monkeypatch):
    robot = load_robot(SPATIAL)
    whole, chunked = _both(monkeypatch, lambda: index_along_path(robot, [-0.5, 0, 1], [0.6, 0.3, 1.2], 11,
                                                                 orientation=[0.05, 0, 0.1]))
    _same(whole, chunked)


def test_maps_tradeoff_max_force_and_tensions_chunked_are_unchunked(monkeypatch):
    robot = default_robot()
    calls = {
        "map": lambda: workspace_map(robot, [1.0, -1.0], resolution=(6, 5)),
        "worst": lambda: workspace_map(robot, directions=4, resolution=(5, 4)),
        "tradeoff": lambda: acceleration_tradeoff(robot, Arc([2.5, 2.5], 1.0, 0.0, 3.0), [0.0, 1.0, 3.0], points=13),
        "max_force": lambda: max_force(robot, np.random.default_rng(1).uniform(0.3, 4.7, (19, 2)), [0.0, 1.0]),
        "tensions": lambda: distribute_tensions(robot, np.random.default_rng(2).uniform(0.3, 4.7, (19, 2)),
                                                [0.0, 9.81 * robot.mass]),
    }
    whole = {k: f() for k, f in calls.items()}
    monkeypatch.setattr(formulation, "CHUNK_POINTS", 4)
    for k, f in calls.items():
        a, b = whole[k], f()
        if k in ("map", "worst"):
            assert a.values.keys() == b.values.keys() and np.array_equal(a.status, b.status)
            for q in a.values:
                assert np.array_equal(a.values[q], b.values[q], equal_nan=True), (k, q)
        elif k == "tradeoff":
            assert np.array_equal(a.accel_max, b.accel_max, equal_nan=True)
            assert np.array_equal(a.accel_min, b.accel_min, equal_nan=True) and np.array_equal(a.status, b.status)
        elif k == "max_force":
            assert np.array_equal(a.force, b.force, equal_nan=True) and np.array_equal(a.status, b.status)
        else:
            assert np.array_equal(a.tension, b.tension, equal_nan=True) and np.array_equal(a.status, b.status)


def test_a_map_is_the_index_of_its_cells():
    """The map's chunked values without tensions are the index's own at the cells."""
    from cdpr.indices import guaranteed_acceleration

    robot = default_robot()
    wmap = workspace_map(robot, [1.0, 0.5], resolution=(4, 3))
    ga = guaranteed_acceleration(robot, wmap.positions.reshape(-1, 2), [1.0, 0.5])
    assert np.array_equal(wmap.values["accel_max"].ravel(), np.where(np.isin(ga.status, ("ok", "unbounded")),
                                                                     ga.accel_max, np.nan), equal_nan=True)


def test_a_result_that_cannot_fit_is_refused_in_one_line_before_computing(capsys):
    robot = load_robot(SPATIAL)
    with pytest.raises(ValueError, match=r"^points: 10000000 points of 8 cables need a result of \d+ MB, more than the "
                                         r"640 MB an analysis may take \(memory bound 1 GB\)"):
        index_along_path(robot, [-0.5, 0, 1], [0.5, 0, 1], 10**7)
    rc = main(["index", str(SPATIAL), "--start", "0,0,1", "--end", "0.1,0,1", "--points", "1000000"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "points: 1000000 points of 8 cables need a result of" in err, err


def test_streamed_csv_and_json_are_the_text_written_at_once(monkeypatch):
    cols = [np.linspace(0, 1, 11), np.array([np.nan, np.inf] + [1.5] * 9), ["ok"] * 11]
    whole = csv_text(["a [m]", "b", "status"], cols, comment="c")
    assert b"".join(csv_chunks(["a [m]", "b", "status"], cols, comment="c", rows=3)).decode() == whole
    assert whole.splitlines()[2] == "0.0,nan,ok" and len(whole.splitlines()) == 13

    def run():
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            assert main(["index", "--points", "23", "--json"]) == 0
        out = json.loads(buf.getvalue())
        out.pop("compute_seconds")
        return out

    once = run()
    monkeypatch.setattr(common, "JSON_CHUNK_ROWS", 4)
    streamed = run()
    assert streamed == once
    res = index_along_path(default_robot(), [1.5, 4], [4, 1], 23)
    assert once["active_accel"] == res.to_dict()["active_accel"] == list(res.to_dict(lazy=True)["active_accel"])
    assert once["accel_max"] == res.accel_max.tolist()


@pytest.mark.parametrize("method", ["lp", "polygon"])
def test_law_check_exact_rule_chunked_is_unchunked(monkeypatch, method):
    from cdpr.law_check import check_law
    from cdpr.trajectory import StraightPath, make_law

    path = StraightPath([1.5, 4.0], [4.0, 1.0])
    law = make_law("poly5", duration=1.6, length=path.length)
    whole, chunked = _both(monkeypatch, lambda: check_law(default_robot(), path, law, samples=23, rule="exact",
                                                          method=method), chunk=5)
    # the LPs answer each sample alone (bit for bit); the polygons' batched walk of bases
    # rounds with the batch (to 1e-12 here)
    rtol = 0.0 if method == "lp" else 1e-12
    assert np.isfinite(whole.min_duration)
    assert whole.min_duration == pytest.approx(chunked.min_duration, rel=rtol, abs=0)
    for name in ("accel_max", "accel_min", "speed_limit"):
        assert np.allclose(getattr(whole, name), getattr(chunked, name), rtol=rtol, atol=0, equal_nan=True), name


def test_optimal_refuses_a_grid_beyond_the_memory_bound(capsys):
    """The time-optimal motion is not chunked (it holds every grid point's constraints): its grid
    is capped where it would leave the memory bound."""
    rc = main(["optimal", "--points", "50001"])
    err = capsys.readouterr().err
    assert rc == 2 and err == "cdpr optimal: error: --points: 50001 is more than the 50000 this option accepts\n", err
