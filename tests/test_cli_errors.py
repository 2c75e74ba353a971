"""The command line on bad input: exit status 2, one line on stderr, nothing on stdout, no traceback.

Every file of the bad-robot catalogue (``tests/robots/bad/``) goes through ``cdpr validate FILE``,
and bad option values through ``cdpr validate`` / ``cdpr index``. Starting the interpreter and
importing numpy and scipy costs about a second per process, so the many cases run as separate
processes *forked* from one driver process that imported :mod:`cdpr.cli` once: each case still
gets its own process, file descriptors 1 and 2 and exit status, exactly as the ``cdpr`` console
script (``sys.exit(main())``) would. A few cases also run through the installed ``cdpr`` script
itself, to check the real entry point.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import BAD_DIR, GOOD_PLANAR_YAML, bad_catalogue

CATALOGUE = bad_catalogue()

_DRIVER = r"""
import json, os, sys, tempfile, traceback
from cdpr.cli import build_parser, main

build_parser()  # import every sub-command module once, before forking
import yaml, cdpr.robot_file, cdpr.kinematics  # noqa: E401,F401 (lazy imports of the commands, preloaded)
import gc, io, contextlib  # noqa: E401
# one warm-up run of the commands the cases use, output discarded, so their lazy imports and
# first-call set-up happen once here rather than in every child; then the heap is frozen, so a
# child's garbage collections do not touch (and copy) every page it shares with this process
for argv in (["validate", sys.argv[1]], ["index", "--points", "0"], ["optimal", "--points", "2"],
             ["check", "--duration", "0"], ["map", "--worst", "7"], ["sweep", "merge", "/nonexistent"]):
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        try:
            main(argv)
        except SystemExit:
            pass
gc.freeze()
results = {}
for key, argv in json.load(sys.stdin):
    out, err = tempfile.TemporaryFile(), tempfile.TemporaryFile()
    sys.stdout.flush(); sys.stderr.flush()
    pid = os.fork()
    if pid == 0:
        rc = 1
        try:
            os.dup2(out.fileno(), 1)
            os.dup2(err.fileno(), 2)
            sys.argv = ["cdpr", *argv]
            try:
                rc = main(argv)
            except SystemExit as exc:  # what the interpreter does with sys.exit(code)
                code = exc.code
                if code is None:
                    rc = 0
                elif isinstance(code, int):
                    rc = code
                else:
                    print(code, file=sys.stderr)
                    rc = 1
            else:
                rc = 0 if rc is None else int(rc)
        except BaseException:
            traceback.print_exc()
            rc = 1
        finally:
            try:
                sys.stdout.flush(); sys.stderr.flush()
            finally:
                os._exit(rc)
    _, status = os.waitpid(pid, 0)
    out.seek(0); err.seek(0)
    results[key] = {
        "rc": os.waitstatus_to_exitcode(status),
        "stdout": out.read().decode("utf-8", "replace"),
        "stderr": err.read().decode("utf-8", "replace"),
    }
json.dump(results, sys.__stdout__)
"""

#: Bad command-line values: id -> (argv, substrings of the message).
BAD_OPTIONS = {
    "set-no-equals": (["validate", "--set", "platform.mass"], ["--set platform.mass", "KEY=VALUE"]),
    "set-empty-key": (["validate", "--set", "=0.08"], ["--set =0.08", "empty key"]),
    "set-unknown-cable": (["validate", "--set", "cables.9.torque_max=0.5"], ["--set cables.9.torque_max", "'9'"]),
    "set-unknown-cable-name": (["validate", "--set", "cables.left.torque_max=0.5"], ["--set cables.left.torque_max", "'left'"]),
    "set-unknown-cable-field": (["validate", "--set", "cables.1.friction=0.1"], ["--set cables.1.friction", "'friction'"]),
    "set-bad-yaml": (["validate", "--set", "platform.mass=[1,"], ["--set platform.mass", "'[1,'", "not valid YAML"]),
    "set-bad-yaml-colon": (["validate", "--set", "platform.mass=: :"], ["--set platform.mass", "not valid YAML"]),
    "set-not-a-number": (["validate", "--set", "cables.*.torque_max=abc"], ["cables.1.torque_max: expected a number [N m]", "'abc'"]),
    "set-invalid-value": (["validate", "--set", "platform.mass=-1"], ["platform.mass: must be > 0 kg", "-1 kg"]),
    "set-nan": (["validate", "--set", "platform.mass=.nan"], ["platform.mass: non-finite value nan kg"]),
    "set-unknown-key": (["validate", "--set", "platform.colour=red"], ["platform.colour: unknown key"]),
    "points-zero": (["index", "--points", "0"], ["--points", "got 0"]),
    "points-one": (["index", "--points", "1"], ["--points", ">= 2", "got 1"]),
    "points-negative": (["index", "--points", "-5"], ["--points", "got -5"]),
    "points-not-a-number": (["index", "--points", "many"], ["--points", "'many'"]),
    "points-fraction": (["index", "--points", "2.5"], ["--points", "'2.5'"]),
    "start-three-values": (["index", "--start", "1,2,3"], ["--start", "2 comma-separated numbers [m]", "got 3", "'1,2,3'"]),
    "start-one-value": (["index", "--start", "1"], ["--start", "2 comma-separated numbers [m]", "got 1"]),
    "start-not-numeric": (["index", "--start", "a,b"], ["--start", "numbers [m]", "'a,b'"]),
    "start-trailing-comma": (["index", "--end", "4,1,"], ["--end", "numbers [m]", "'4,1,'"]),
    "start-empty": (["index", "--start", ""], ["--start", "numbers [m]", "''"]),
    "end-empty": (["index", "--end", ""], ["--end", "numbers [m]", "''"]),
    "start-nan": (["index", "--start", "1,nan"], ["--start", "non-finite", "'1,nan'", "m"]),
    "start-outside-frame": (["index", "--start", "10,10"], ["--start", "(10, 10) m", "outside the frame", "(0, 0)..(5, 5) m"]),
    "end-outside-frame": (["index", "--end", "2,-0.5"], ["--end", "(2, -0.5) m", "outside the frame"]),
    "end-equals-start": (["index", "--start", "1.5,4", "--end", "1.5,4"], ["--end", "coincides with --start", "m"]),
    "orientation-on-point": (["index", "--orientation", "0.1"], ["--orientation", "point"]),
    "check-start-outside": (["check", "--start=-1,2"], ["--start", "(-1, 2) m", "outside the frame"]),
    "check-duration-zero": (["check", "--duration", "0"], ["--duration", "0"]),
    "map-zero-direction": (["map", "--direction", "0,0"], ["--direction", "non-zero", "'0,0'"]),
    "map-direction-size": (["map", "--direction", "1,0,0"], ["--direction", "2 comma-separated numbers", "got 3"]),
    "map-direction-and-worst": (["map", "--direction", "1,0", "--worst", "8"], ["--worst", "not both"]),
    "map-worst-odd": (["map", "--worst", "7"], ["--worst", "even", "7"]),
    "map-worst-small": (["map", "--worst", "2"], ["--worst", ">= 4", "got 2"]),
    "map-resolution-one": (["map", "--resolution", "1"], ["--resolution", ">= 2", "got 1"]),
    "map-resolution-three": (["map", "--resolution", "10,10,10"], ["--resolution", "NX or NX,NY", "'10,10,10'"]),
    "map-range-inverted": (["map", "--x-range", "3,1"], ["--x-range", "below the second", "'3,1'"]),
    "map-range-outside": (["map", "--y-range=-1,2"], ["--y-range", "-1..2 m", "frame's y extent 0..5 m"]),
    "map-level-planar": (["map", "--level", "1"], ["--level", "only for spatial robots"]),
    "map-plane-planar": (["map", "--plane", "xz"], ["--plane", "planar robot", "'xz'"]),
    "map-quantity": (["map", "--quantity", "accel_max"], ["--quantity", "'accel_max'", "accel_worst"]),
    "map-require-negative": (["map", "--require-accel=-1"], ["--require-accel", ">= 0 m/s^2", "'-1'"]),
    "map-out-suffix": (["map", "--out", "map.txt"], ["--out", "'map.txt'", ".png, .svg, .pdf"]),
    "map-out-folder-missing": (["map", "--out", "/nonexistent/map.png"], ["--out", "folder", "does not exist"]),
    "map-orientation-point": (["map", "--orientation", "0.1"], ["--orientation", "point"]),
    "optimal-margin-big": (["optimal", "--margin", "0.7"], ["--margin", "[0, 0.5)", "'0.7'"]),
    "optimal-margin-text": (["optimal", "--margin", "some"], ["--margin", "expected a number", "'some'"]),
    "optimal-points-two": (["optimal", "--points", "2"], ["--points", ">= 3", "got 2"]),
    "optimal-out-suffix": (["optimal", "--out", "fig.jpeg"], ["--out", "'fig.jpeg'", ".png"]),
    "optimal-start-outside": (["optimal", "--start", "7,1"], ["--start", "(7, 1) m", "outside the frame"]),
    "sweep-no-action": (["sweep"], ["required", "ACTION"]),
    "sweep-missing-file": (["sweep", "run", "/nonexistent/s.yaml", "--out", "r.jsonl"], ["sweep file", "/nonexistent/s.yaml", "no such file"]),
    "sweep-shard-text": (["sweep", "run", "s.yaml", "--out", "r.jsonl", "--shard", "half"], ["--shard", "I/N", "'half'"]),
    "sweep-jobs-zero": (["sweep", "run", "s.yaml", "--out", "r.jsonl", "--jobs", "0"], ["--jobs", ">= 1", "got 0"]),
    "sweep-merge-missing": (["sweep", "merge", "/nonexistent/r.jsonl", "--csv", "t.csv"], ["/nonexistent/r.jsonl", "no such file"]),
    "unknown-command": (["fly"], ["invalid choice", "'fly'"]),
    "two-robot-files": (["validate", "a.yaml", "b.yaml"], ["unrecognized arguments", "b.yaml"]),
    "missing-file": (["validate", "/nonexistent/robot.yaml"], ["robot file", "/nonexistent/robot.yaml", "no such file"]),
    "directory": (["validate", str(BAD_DIR)], ["robot file", "is a directory"]),
}


def _run_forked(cases: dict[str, list[str]], cwd: Path, warm_up: Path) -> dict:
    """Each case's (exit status, stdout, stderr), the driver warmed up on the robot file ``warm_up``."""
    payload = json.dumps([[k, v] for k, v in cases.items()])
    proc = subprocess.run(
        [sys.executable, "-c", _DRIVER, str(warm_up)], input=payload, capture_output=True, text=True, cwd=cwd,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


@pytest.fixture(scope="module")
def good_file(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("cli") / "good_planar.yaml"
    p.write_text(GOOD_PLANAR_YAML, encoding="utf-8")
    return p


@pytest.fixture(scope="module")
def results(good_file) -> dict:
    """All forked CLI cases, run once for the module."""
    cases = {f"file:{name}": ["validate", str(BAD_DIR / name)] for name in CATALOGUE}
    cases.update({f"opt:{k}": argv for k, (argv, _) in BAD_OPTIONS.items()})
    g = str(good_file)
    cases.update({
        "good:plain": ["validate", g],
        "good:mass": ["validate", g, "--set", "platform.mass=0.08"],
        "good:torque": ["validate", g, "--set", "cables.*.torque_max=0.5"],
        "good:both": ["validate", g, "--set", "cables.*.torque_max=0.5", "--set", "platform.mass=0.08"],
        "good:exponent": ["validate", g, "--set", "platform.mass=8e-2", "--set", "cables.2.torque_max=1E-1"],
    })
    return _run_forked(cases, good_file.parent, good_file)


def _assert_one_line_error(res: dict, command: str, parts: list[str]):
    assert res["rc"] == 2, res
    assert res["stdout"] == "", res
    assert "Traceback" not in res["stderr"], res["stderr"]
    lines = res["stderr"].splitlines()
    # a malformed command line (argparse's errors) adds the command's usage after the one line
    if len(lines) > 1 and lines[1].startswith("usage: cdpr"):
        assert all(l.startswith(" ") for l in lines[2:]), res["stderr"]
        lines = lines[:1]
    assert len(lines) == 1 and res["stderr"].endswith("\n"), res["stderr"]
    line = lines[0]
    assert line.startswith(f"cdpr {command}: error: ") or line.startswith("cdpr: error: "), line
    for part in parts:
        assert part in line, f"{part!r} not in {line!r}"


@pytest.mark.parametrize("name", sorted(CATALOGUE))
def test_validate_bad_file(results, name):
    _assert_one_line_error(results[f"file:{name}"], "validate", CATALOGUE[name])


@pytest.mark.parametrize("case", sorted(BAD_OPTIONS))
def test_bad_option_value(results, case):
    argv, parts = BAD_OPTIONS[case]
    _assert_one_line_error(results[f"opt:{case}"], argv[0], parts)


def _table(stdout: str) -> dict[str, list[str]]:
    """The per-cable table of ``cdpr validate``: {header: column}."""
    lines = stdout.splitlines()
    start = next(i for i, l in enumerate(lines) if l.strip().startswith("cable"))
    headers = [h.strip() for h in lines[start].split("  ") if h.strip()]
    rows = [l.split() for l in lines[start + 2:] if l.strip()]
    # anchors print as "x, y": re-join the comma-split cell
    cols = {h: [] for h in headers}
    for r in rows:
        cells = [r[0], " ".join(r[1:3])] + r[3:]
        for h, c in zip(headers, cells):
            cols[h].append(c)
    return cols


def test_good_overrides_take_effect(results, good_file):
    plain, mass, torque, both = (results[f"good:{k}"] for k in ("plain", "mass", "torque", "both"))
    for res in (plain, mass, torque, both):
        assert res["rc"] == 0 and res["stderr"] == "", res
        assert f"{good_file}: valid" in res["stdout"]
    assert "platform mass: 0.05 kg" in plain["stdout"]
    assert "platform mass: 0.08 kg" in mass["stdout"] and "platform mass: 0.05 kg" not in mass["stdout"]
    assert _table(plain["stdout"])["c_max [N m]"] == ["0.3", "0.3", "0.2", "0.3"]
    assert _table(torque["stdout"])["c_max [N m]"] == ["0.5"] * 4
    assert _table(mass["stdout"])["c_max [N m]"] == ["0.3", "0.3", "0.2", "0.3"]
    assert _table(both["stdout"])["c_max [N m]"] == ["0.5"] * 4 and "platform mass: 0.08 kg" in both["stdout"]
    exponent = results["good:exponent"]
    assert exponent["rc"] == 0 and "platform mass: 0.08 kg" in exponent["stdout"], exponent
    assert _table(exponent["stdout"])["c_max [N m]"] == ["0.3", "0.1", "0.2", "0.3"]
    assert "redundantly-actuated, over-constrained" in plain["stdout"]
    assert "wrench closure at the frame centre: yes" in plain["stdout"]


def _cdpr_command() -> list[str]:
    script = Path(sys.executable).parent / "cdpr"
    if script.exists():
        return [str(script)]
    found = shutil.which("cdpr")
    return [found] if found else [sys.executable, "-m", "cdpr"]


def test_installed_entry_point(good_file):
    """The real console script, as a user runs it (three cases, run concurrently: each process pays
    the full interpreter start)."""
    cases = {
        "bad-file": (["validate", str(BAD_DIR / "inertia_not_positive_definite.yaml")],
                     CATALOGUE["inertia_not_positive_definite.yaml"]),
        "points": (["index", "--points", "0"], BAD_OPTIONS["points-zero"][1]),
    }
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    procs = {
        k: subprocess.Popen(_cdpr_command() + argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env)
        for k, (argv, _) in cases.items()
    }
    good = subprocess.Popen(_cdpr_command() + ["validate", str(good_file), "--set", "platform.mass=0.08"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    for k, p in procs.items():
        out, err = p.communicate(timeout=120)
        argv, parts = cases[k]
        _assert_one_line_error({"rc": p.returncode, "stdout": out, "stderr": err}, argv[0], parts)
    out, err = good.communicate(timeout=120)
    assert good.returncode == 0 and err == "" and "platform mass: 0.08 kg" in out
