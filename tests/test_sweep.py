"""Parameter sweeps: cases, shards, restart after a killed job, merging; results equal to direct
library calls on the same robot."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest
from cli_run import run_cli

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
    chk = check_law(robot, path, make_law("poly5", duration=1.54, length=path.length), rule="exact")
    assert rec["results"]["min_duration [s]"] == pytest.approx(chk.min_duration, rel=1e-12)
    assert rec["results"]["check_feasible"] == chk.feasible
    assert rec["results"]["check_rule"] == "exact"  # the rule of the check is named beside its numbers
    mo = time_optimal_motion(robot, path, points=31)
    assert rec["results"]["optimal_duration [s]"] == pytest.approx(mo.duration, rel=1e-12)
    from cdpr.indices import index_along_path

    idx = index_along_path(robot, (1.5, 4.0), (4.0, 1.0), 31)
    assert rec["results"]["accel_max_max [m/s^2]"] == pytest.approx(np.max(idx.accel_max), rel=1e-12)
    assert rec["status"] == "ok"


def test_restart_skips_done_cases_and_drops_a_cut_line(spec, tmp_path):
    out = tmp_path / "r.jsonl"
    first = run_sweep(spec, out, shard=(0, 2))
    assert first == {"cases": 3, "skipped": 0, "ran": 3, "bad_lines": []}
    lines = out.read_bytes().splitlines(keepends=True)
    assert lines[0] == b'{"format":"cdpr-sweep-results/1"}\n' and len(lines) == 4
    out.write_bytes(b"".join(lines[:3]) + lines[3][:17])  # a job killed while writing case 4
    again = run_sweep(spec, out, shard=(0, 2))
    assert again == {"cases": 3, "skipped": 2, "ran": 1, "bad_lines": []}
    recs = [json.loads(x) for x in out.read_text().splitlines()[1:]]
    assert sorted(r["case"] for r in recs) == [0, 2, 4]
    clean = tmp_path / "clean.jsonl"
    run_sweep(spec, clean, shard=(0, 2))
    assert merge_results([out]) == merge_results([clean])


def test_parallel_jobs_and_shards_merge_to_the_serial_run(spec, tmp_path):
    serial = tmp_path / "serial.jsonl"
    run_sweep(spec, serial)
    parts = [tmp_path / f"p{i}.jsonl" for i in range(2)]
    run_sweep(spec, parts[0], shard=(0, 2), jobs=2, batch=1)  # on the workers, whatever the job's size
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
        ({"points": 2}, "points: expected a whole number from 3 to 1000000"),
        ({"points": 10**9}, "points: expected a whole number from 3 to 1000000, got 1000000000"),
        ({"vary": {"platform.mass": {"from": 1, "to": 2, "num": 10**9}}}, "vary.platform.mass.num: 1000000000 values"),
        ({"vary": {"platform.mass": {"from": 1, "to": 2, "num": 1000}, "platform.inertia": {"from": 1, "to": 2, "num": 1001}}},
         "vary: 1001000 combinations, more than the 1000000 cases"),
        ({"law": {"duration": -1}}, "law.duration: must be a finite number > 0 s"),
        ({"map": {"resolution": 1}}, "map.resolution: expected a whole number from 2 to 1000"),
        ({"solver": "glpk"}, "solver: expected 'fast' or 'reference'"),
        ({"law": {"name": "poly7", "duration": 1.0}}, "law.name: unknown motion law 'poly7'"),
        ({"path": {"start": [1, 1], "end": [1, 1]}}, "path.end: [1.0, 1.0] m coincides with path.start"),
    ],
)
def test_bad_sweep_files_name_the_field(change, message):
    with pytest.raises(SweepError, match=re.escape(message)):
        sweep_from_mapping({**SPEC, **change})


def test_command_line_run_and_merge(tmp_path, monkeypatch, capsys):
    """``cdpr sweep run`` per shard and ``cdpr sweep merge``, run in this process (the lock test
    below runs real processes)."""
    import yaml

    (tmp_path / "s.yaml").write_text(yaml.safe_dump({**SPEC, "compute": ["check"]}, sort_keys=False))
    monkeypatch.chdir(tmp_path)
    for shard in ("0/2", "1/2"):
        rc, _, err = run_cli(capsys, "sweep", "run", "s.yaml", "--out", f"r{shard[0]}.jsonl", "--shard", shard)
        assert rc == 0, err
    rc, _, err = run_cli(capsys, "sweep", "merge", "r0.jsonl", "r1.jsonl", "--csv", "t.csv")
    assert rc == 0, err
    rows = (tmp_path / "t.csv").read_text().splitlines()
    assert rows[0].startswith("case,platform.mass,defaults.torque_max,status,") and len(rows) == 7
    head = rows[0].split(",")
    case2 = rows[3].split(",")  # mass 0.05 kg, torque_max 0.3 N m: the thesis's motors
    assert float(case2[head.index("defaults.torque_max")]) == pytest.approx(0.3)
    T = float(case2[head.index("min_duration [s]")])
    assert T == pytest.approx(1.2017, abs=1e-4)  # 1.2017 s sqrt(m / 0.05 kg) while the torques do not bind
    rc, _, err = run_cli(capsys, "sweep", "run", "s.yaml", "--out", "x.jsonl", "--shard", "2/2")
    assert rc == 2 and err.count("\n") == 1 and "--shard" in err
    rc, _, err = run_cli(capsys, "sweep", "merge", "r0.jsonl", "--csv", "t.csv")
    assert rc == 2 and "exists; use --force" in err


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


# ---------------------------------------------------------------------------- the results file
QUICK = {"format": "cdpr-sweep/1", "vary": {"platform.mass": [0.05, 0.06, 0.07, 0.08]},
         "path": {"start": [1.5, 4], "end": [4, 1]}, "compute": ["index"], "points": 5}
HEADER = b'{"format":"cdpr-sweep-results/1"}\n'


@pytest.fixture
def quick():
    return sweep_from_mapping(QUICK)


def _cases(path) -> list[int]:
    return [json.loads(x)["case"] for x in path.read_bytes().splitlines()[1:] if x.startswith(b'{"case"')]


@pytest.mark.parametrize("content", [b"notes\n", b"notes", b'{"x":1}\n{"case":0}\n', b"[1,2]\n",
                                     bytes(range(256)) * 4, b"\n" + HEADER])
def test_an_unrelated_out_file_is_refused_and_left_untouched(quick, tmp_path, content):
    out = tmp_path / "notes.txt"
    out.write_bytes(content)
    with pytest.raises(SweepError, match=r"notes.txt: not a sweep results file .*refusing to write to it"):
        run_sweep(quick, out)
    assert out.read_bytes() == content
    with pytest.raises(SweepError, match="not a sweep results file"):
        merge_results([out])


def test_a_results_file_without_the_header_from_an_earlier_version_is_continued(quick, tmp_path):
    out = tmp_path / "old.jsonl"
    run_sweep(quick, out, shard=(0, 2))
    old = out.read_bytes()[len(HEADER):]  # what the version before the header wrote
    out.write_bytes(old)
    assert run_sweep(quick, out)["ran"] == 2
    assert out.read_bytes().startswith(old)  # continued as it was, no header put in front
    assert sorted(json.loads(x)["case"] for x in out.read_bytes().splitlines()) == [0, 1, 2, 3]
    assert [r["case"] for r in merge_results([out])] == [0, 1, 2, 3]
    empty = tmp_path / "empty.jsonl"
    empty.write_bytes(b"")  # an empty file (touch) is a new results file
    assert run_sweep(quick, empty)["ran"] == 4 and empty.read_bytes().startswith(HEADER)


def test_a_corrupt_line_keeps_every_good_line_and_is_reported_by_number(quick, tmp_path):
    clean = tmp_path / "clean.jsonl"
    run_sweep(quick, clean)
    lines = clean.read_bytes().splitlines(keepends=True)  # header, cases 0..3
    out = tmp_path / "r.jsonl"
    # line 3 (case 1) damaged in the middle, two JSON lines that are not records, an over-long line
    damaged = [lines[0], lines[1], lines[2][:40] + b"#\n", b"[1,2]\n", b'{"x":1}\n', lines[3],
               b'{"case":' + b"[" * 100000 + b"\n", lines[4]]
    out.write_bytes(b"".join(damaged))
    summary = run_sweep(quick, out)
    assert summary == {"cases": 4, "skipped": 3, "ran": 1, "bad_lines": [3, 4, 5, 7]}
    after = out.read_bytes()
    assert after.startswith(b"".join(damaged))  # nothing dropped, nothing rewritten
    assert after[len(b"".join(damaged)):] == lines[2]  # case 1 again, the same bytes as the clean run
    reports = []
    assert merge_results([out], report=reports.append) == merge_results([clean])
    assert reports == [f"{out}: lines 3, 4, 5, 7 are not sweep records (kept in the file, skipped)"]
    with pytest.warns(UserWarning, match="lines 3, 4, 5, 7 are not sweep records"):
        merge_results([out])


@pytest.mark.parametrize("special", ["/dev/null", "/dev/full", "fifo", "folder"])
def test_out_must_be_a_regular_file(quick, tmp_path, special):
    import os

    if special == "fifo":
        special = tmp_path / "fifo"
        os.mkfifo(special)
    elif special == "folder":
        special = tmp_path
    elif not os.path.exists(special):
        pytest.skip(f"no {special}")
    with pytest.raises(SweepError, match=r"not a regular file|is a directory"):
        run_sweep(quick, special)
    with pytest.raises(SweepError, match=r"not a regular file|is a directory"):
        merge_results([special])


def test_two_sweep_runs_on_one_results_file_write_each_case_once(tmp_path):
    """Two real processes: the second is refused while the first holds the lock; the file gets
    every case once."""
    import os
    import signal
    import time

    import yaml

    spec = {**QUICK, "vary": {"platform.mass": {"from": 0.05, "to": 0.1, "num": 12}}, "points": 21}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    cmd = [sys.executable, "-m", "cdpr", "sweep", "run", "s.yaml", "--out", "r.jsonl", "--quiet"]
    out = tmp_path / "r.jsonl"
    first = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not (out.exists() and out.stat().st_size > 0) and time.monotonic() < deadline:
            time.sleep(0.001)
        os.kill(first.pid, signal.SIGSTOP)  # holding the lock, part way through its cases
        assert first.poll() is None, "the first run ended before the second started: make its sweep longer"
        second = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert second.returncode == 2 and second.stdout == "", second
        assert second.stderr.count("\n") == 1 and "another sweep run is writing this results file" in second.stderr
    finally:
        os.kill(first.pid, signal.SIGCONT)
        _, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    assert sorted(_cases(out)) == list(range(12))
    third = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=300)  # the lock is gone
    assert third.returncode == 0 and "12 already in r.jsonl, 0 run" in third.stdout, third
    assert sorted(_cases(out)) == list(range(12))


def test_command_line_refuses_a_foreign_out_file_and_warns_of_bad_lines(tmp_path, monkeypatch, capsys):
    import yaml

    (tmp_path / "s.yaml").write_text(yaml.safe_dump(QUICK, sort_keys=False))
    (tmp_path / "notes.txt").write_text("notes\n")
    monkeypatch.chdir(tmp_path)
    rc, out, err = run_cli(capsys, "sweep", "run", "s.yaml", "--out", "notes.txt")
    assert rc == 2 and err.count("\n") == 1 and "not a sweep results file" in err, (rc, out, err)
    assert (tmp_path / "notes.txt").read_text() == "notes\n"
    (tmp_path / "r.jsonl").write_bytes(HEADER + b"[1,2]\n")
    rc, out, err = run_cli(capsys, "sweep", "run", "s.yaml", "--out", "r.jsonl")
    assert rc == 0, (rc, out, err)
    assert err == "cdpr sweep: warning: r.jsonl: line 2 is not a sweep record (kept in the file, skipped)\n"
    rc, out, err = run_cli(capsys, "sweep", "merge", "r.jsonl", "--csv", "t.csv")
    assert rc == 0 and err.count("\n") == 1 and "line 2" in err, (rc, out, err)
    assert len((tmp_path / "t.csv").read_text().splitlines()) == 5
    (tmp_path / "bin.jsonl").write_bytes(bytes(range(256)))
    rc, out, err = run_cli(capsys, "sweep", "merge", "bin.jsonl", "--csv", "u.csv")
    assert rc == 2 and err.count("\n") == 1 and "not a sweep results file" in err, (rc, out, err)
    assert not (tmp_path / "u.csv").exists()


def test_a_sweep_along_a_path_file_equals_the_library(tmp_path):
    """``path: {file: ...}`` (relative to the sweep file) and an inline path mapping: each case's
    numbers are the library's along that path."""
    import shutil
    from pathlib import Path

    import cdpr
    from cdpr.law_check import check_law
    from cdpr.paths import load_path
    from cdpr.sweep import load_sweep, run_case, sweep_cases
    from cdpr.trajectory import make_path_law

    root = Path(__file__).resolve().parents[1]
    shutil.copy(root / "examples" / "paths" / "circle.yaml", tmp_path / "circle.yaml")
    for path_text in ("{file: circle.yaml}",
                      "{type: arc, center: [2.5, 2.5], radius: 1.5, start_angle: 0.0, end_angle: 3.141592653589793}"):
        f = tmp_path / "s.yaml"
        f.write_text("format: cdpr-sweep/1\nvary: {platform.mass: [0.06, 0.1]}\n"
                     f"path: {path_text}\nlaw: {{name: poly5, duration: 8}}\ncompute: [index, check]\npoints: 21\n")
        spec = load_sweep(f)
        circle = spec.path()
        if "file" in path_text:
            assert circle.length == pytest.approx(load_path(tmp_path / "circle.yaml").length, rel=1e-15)
        for case in sweep_cases(spec):
            out = run_case(spec, case)
            robot = cdpr.load_robot(None, [f"platform.mass={case['parameters']['platform.mass']}"])
            idx = cdpr.index_along_path(robot, circle, points=21)
            assert out["results"]["accel_max_min [m/s^2]"] == pytest.approx(float(np.nanmin(idx.accel_max)), rel=1e-12)
            chk = check_law(robot, circle, make_path_law("poly5", circle, 8.0))
            assert out["results"]["min_duration [s]"] == pytest.approx(chk.min_duration, rel=1e-12)
    bad = tmp_path / "b.yaml"
    bad.write_text("format: cdpr-sweep/1\npath: {file: nowhere.yaml}\n")
    with pytest.raises(Exception, match="nowhere.yaml"):
        load_sweep(bad)
