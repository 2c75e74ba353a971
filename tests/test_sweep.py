"""Parameter sweeps: cases, shards, restart after a killed job, merging; results equal to direct
library calls on the same robot."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from cdpr.law_check import check_law
from cdpr.robot_file import load_robot
from cdpr.sweep import SweepError, load_sweep, merge_results, run_case, run_sweep, sweep_cases, sweep_from_mapping
from cdpr.time_optimal import time_optimal_motion
from cdpr.trajectory import StraightPath, make_law

SPEC = {
    "format": "cdpr-sweep/1",
    "vary": {"platform.mass": [0.05, 0.08], "defaults.torque_max": {"from": 0.1, "to": 0.3, "num": 3}},
    "path": {"start": [1.5, 4], "end": [4, 1]},
    "compute": ["index", "check", "optimal"],
    "points": 31,
}


@pytest.fixture
def spec():
    return sweep_from_mapping(SPEC)


def test_cases_are_the_product_first_key_slowest(spec):
    cases = sweep_cases(spec)
    assert spec.size == 6 and [c["case"] for c in cases] == list(range(6))
    np.testing.assert_allclose([list(c["parameters"].values()) for c in cases],
                               [[0.05, 0.1], [0.05, 0.2], [0.05, 0.3], [0.08, 0.1], [0.08, 0.2], [0.08, 0.3]])
    assert list(cases[0]["parameters"]) == ["platform.mass", "defaults.torque_max"]
    shards = [sweep_cases(spec, (i, 4)) for i in range(4)]
    ids = sorted(c["case"] for s in shards for c in s)
    assert ids == list(range(6))  # a partition: every case once


def test_a_case_equals_the_library_on_the_same_robot(spec):
    case = sweep_cases(spec)[4]  # mass 0.08, torque_max 0.2
    rec = run_case(spec, case)
    robot = load_robot(None, ["platform.mass=0.08", "defaults.torque_max=0.2"])
    path = StraightPath((1.5, 4.0), (4.0, 1.0))
    chk = check_law(robot, path, make_law("poly5", duration=1.54, length=path.length))
    assert rec["results"]["min_duration [s]"] == pytest.approx(chk.min_duration, rel=1e-12)
    assert rec["results"]["check_feasible"] == chk.feasible
    mo = time_optimal_motion(robot, path, points=31)
    assert rec["results"]["optimal_duration [s]"] == pytest.approx(mo.duration, rel=1e-12)
    from cdpr.indices import index_along_path

    idx = index_along_path(robot, (1.5, 4.0), (4.0, 1.0), 31)
    assert rec["results"]["accel_max_max [m/s^2]"] == pytest.approx(np.max(idx.accel_max), rel=1e-12)
    assert rec["status"] == "ok"


def test_restart_skips_done_cases_and_drops_a_cut_line(spec, tmp_path):
    out = tmp_path / "r.jsonl"
    first = run_sweep(spec, out, shard=(0, 2))
    assert first == {"cases": 3, "skipped": 0, "ran": 3}
    lines = out.read_bytes().splitlines(keepends=True)
    out.write_bytes(b"".join(lines[:2]) + lines[2][:17])  # a job killed while writing case 4
    again = run_sweep(spec, out, shard=(0, 2))
    assert again == {"cases": 3, "skipped": 2, "ran": 1}
    recs = [json.loads(x) for x in out.read_text().splitlines()]
    assert sorted(r["case"] for r in recs) == [0, 2, 4]
    clean = tmp_path / "clean.jsonl"
    run_sweep(spec, clean, shard=(0, 2))
    assert merge_results([out]) == merge_results([clean])


def test_parallel_jobs_and_shards_merge_to_the_serial_run(spec, tmp_path):
    serial = tmp_path / "serial.jsonl"
    run_sweep(spec, serial)
    parts = [tmp_path / f"p{i}.jsonl" for i in range(2)]
    run_sweep(spec, parts[0], shard=(0, 2), jobs=2)
    run_sweep(spec, parts[1], shard=(1, 2))
    assert merge_results(parts) == merge_results([serial])
    assert [r["case"] for r in merge_results(parts)] == list(range(6))


def test_a_bad_value_stops_the_sweep_before_anything_is_written(tmp_path):
    bad = sweep_from_mapping({**SPEC, "vary": {"platform.mass": [0.08, -1.0]}})
    out = tmp_path / "r.jsonl"
    with pytest.raises(SweepError, match=r"case 1 \(platform.mass=-1.0\): platform.mass: must be > 0 kg"):
        run_sweep(bad, out)
    assert not out.exists()
    spatial_path = sweep_from_mapping({**SPEC, "path": {"start": [1, 1, 1], "end": [2, 2, 2]}})
    with pytest.raises(SweepError, match="path.start: 3 coordinates for the 2-D robot of case 0"):
        run_sweep(spatial_path, out)
    assert not out.exists()


@pytest.mark.parametrize(
    "change, message",
    [
        ({"format": "x"}, "format: expected 'cdpr-sweep/1'"),
        ({"colour": 1}, "colour: unknown key"),
        ({"vary": {"platform.mass": []}}, "vary.platform.mass: expected a non-empty list"),
        ({"vary": {"platform.mass": {"from": 1, "to": 2}}}, "vary.platform.mass: a range needs exactly"),
        ({"vary": {"platform.mass": {"from": 1, "to": 2, "num": 0}}}, "vary.platform.mass.num: expected a whole number >= 1"),
        ({"path": {"start": [1, 2]}}, "path: expected"),
        ({"path": {"start": [1, "a"], "end": [2, 2]}}, "path.start: expected 2 or 3 finite numbers"),
        ({"compute": ["speed"]}, "compute: expected a list from index, check, optimal, map"),
        ({"points": 2}, "points: expected a whole number >= 3"),
        ({"law": {"duration": -1}}, "law.duration: must be a finite number > 0 s"),
        ({"map": {"resolution": 1}}, "map.resolution: expected a whole number >= 2"),
        ({"solver": "glpk"}, "solver: expected 'fast' or 'reference'"),
        ({"law": {"name": "poly7", "duration": 1.0}}, "law.name: unknown motion law 'poly7'"),
        ({"path": {"start": [1, 1], "end": [1, 1]}}, "path.end: [1.0, 1.0] m coincides with path.start"),
    ],
)
def test_bad_sweep_files_name_the_field(change, message):
    with pytest.raises(SweepError, match=re.escape(message)):
        sweep_from_mapping({**SPEC, **change})


def test_command_line_run_and_merge(tmp_path):
    import yaml

    (tmp_path / "s.yaml").write_text(yaml.safe_dump({**SPEC, "compute": ["check"]}, sort_keys=False))
    py = [sys.executable, "-m", "cdpr", "sweep"]
    for shard in ("0/2", "1/2"):
        p = subprocess.run(py + ["run", "s.yaml", "--out", f"r{shard[0]}.jsonl", "--shard", shard], cwd=tmp_path,
                           capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr
    p = subprocess.run(py + ["merge", "r0.jsonl", "r1.jsonl", "--csv", "t.csv"], cwd=tmp_path, capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    rows = (tmp_path / "t.csv").read_text().splitlines()
    assert rows[0].startswith("case,platform.mass,defaults.torque_max,status,") and len(rows) == 7
    head = rows[0].split(",")
    case2 = rows[3].split(",")  # mass 0.05 kg, torque_max 0.3 N m: the thesis's motors
    assert float(case2[head.index("defaults.torque_max")]) == pytest.approx(0.3)
    T = float(case2[head.index("min_duration [s]")])
    assert T == pytest.approx(1.2017, abs=1e-4)  # 1.2017 s sqrt(m / 0.05 kg) while the torques do not bind
    bad = subprocess.run(py + ["run", "s.yaml", "--out", "x.jsonl", "--shard", "2/2"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "--shard" in bad.stderr
    again = subprocess.run(py + ["merge", "r0.jsonl", "--csv", "t.csv"], cwd=tmp_path, capture_output=True, text=True)
    assert again.returncode == 2 and "exists; use --force" in again.stderr


def test_load_sweep_reads_yaml_and_resolves_the_robot_path(tmp_path):
    (tmp_path / "s.yaml").write_text("format: cdpr-sweep/1\nrobot: r.yaml\npath: {start: [1, 1], end: [2, 2]}\n")
    spec = load_sweep(tmp_path / "s.yaml")
    assert spec.robot == str(tmp_path / "r.yaml") and spec.size == 1
    (tmp_path / "bad.yaml").write_text("format: [\n")
    with pytest.raises(SweepError, match="not valid YAML"):
        load_sweep(tmp_path / "bad.yaml")


def test_the_example_sweep_file_is_valid():
    from pathlib import Path

    spec = load_sweep(Path(__file__).resolve().parents[1] / "examples" / "sweeps" / "mass_and_torque.yaml")
    assert spec.size == 20 and spec.compute == ("index", "check", "optimal", "map") and spec.robot is None
    cases = sweep_cases(spec)
    np.testing.assert_allclose(sorted({c["parameters"]["platform.mass"] for c in cases}), [0.04, 0.06, 0.08, 0.1, 0.12])
