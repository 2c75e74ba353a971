"""No numpy RuntimeWarning reaches a user on accepted input: representative commands on the
embedded robot, the examples and robots at the edges of the accepted ranges run in-process with
RuntimeWarning as an error (the fuzz test, ``test_fuzz.py``, does the same on mutated input).
A command that ends in 0 or 1 prints nothing on stderr; the same commands through the installed
script with ``-W error::RuntimeWarning`` are checked for two of them."""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from cdpr.cli import main

ROOT = Path(__file__).resolve().parents[1]
RIGID = str(ROOT / "examples" / "robots" / "planar_rigid_4.yaml")
SPATIAL = str(ROOT / "examples" / "robots" / "spatial_8_cables.yaml")
SP = ["--start=0,0,1", "--end=0.3,0.2,1.1"]
EDGES = ["platform.mass=1e-9", "platform.mass=1e6", "cables.*.tension_min=0", "cables.*.tension_min=1e-300",
         "defaults.speed_max=1e6", "cables.1.anchor=[0, 1e-17]", "defaults.torque_max=1e-12",
         "defaults.drum_inertia=0", "defaults.drum_inertia=1e3", "gravity=[0,-9.81]", "defaults.speed_max=1e-3"]

COMMANDS = [
    ["index", "--points=21"],
    ["index", "--points=21", "--model=simplified"],
    ["index", "--points=11", "--solver=reference"],
    ["index", "--points=11", "--speed=2"],
    ["index", RIGID, "--points=11", "--start=1,1", "--end=3,3", "--orientation=0.2"],
    ["index", SPATIAL, "--points=7"] + SP,
    ["index", SPATIAL, "--points=7", "--model=simplified"] + SP,
    ["check", "--samples=21"],
    ["check", "--samples=21", "--rule=exact"],
    ["check", "--samples=21", "--law=trapezoid"],
    ["torques", "--samples=21"],
    ["torques", RIGID, "--samples=11", "--start=1,1", "--end=3,3", "--duration=2"],
    ["optimal", "--points=41"],
    ["map", "--resolution=5", "--direction=1,-1"],
    ["map", "--resolution=4", "--worst=4"],
    ["map", SPATIAL, "--resolution=3", "--direction=1,0,0"],
    ["stiffness", SPATIAL, "--at=0,0,1", "--set=defaults.cable_stiffness=1e5"],
    ["validate", SPATIAL],
    ["kinematics", "--at=0,0"],  # the platform on an anchor: a unit vector of 0/0, reported as null
    ["kinematics", SPATIAL, "--at=0,0,1", "--orientation=0.1,0,0", "--json"],
] + [["index", "--points=11", f"--set={e}"] for e in EDGES] + [["check", "--samples=11", f"--set={e}"] for e in EDGES[:6]] \
  + [["optimal", "--points=31", f"--set={e}"] for e in EDGES[:3]] + [["index", "--points=11", "--model=simplified",
                                                                      f"--set={e}"] for e in EDGES[:5]]


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = main(argv)
    return rc, err.getvalue()


@pytest.mark.parametrize("argv", COMMANDS, ids=lambda a: " ".join(x.rsplit("/", 1)[-1] for x in a)[:80])
def test_accepted_input_gives_no_runtime_warning(argv):
    rc, err = _run(argv)
    assert rc in (0, 1) and err == "", err


@pytest.mark.parametrize("argv, message", [
    (["torques", "--samples=5", "--duration=1e308"], "--duration: 1e+308 s is beyond the longest law"),  # overflowed
    (["check", "--samples=5", "--duration=1e308"], "--duration: 1e+308 s is beyond the longest law"),
])
def test_refusals_give_no_runtime_warning_either(argv, message):
    rc, err = _run(argv)
    assert rc == 2 and err.count("\n") == 1 and message in err, err


@pytest.mark.parametrize("argv", [["index", "--points=5", "--set=platform.mass=1e-9"],
                                  ["check", "--samples=5", "--set=defaults.torque_max=1e-12"]])
def test_the_script_with_runtime_warnings_as_errors(argv):
    p = subprocess.run([sys.executable, "-W", "error::RuntimeWarning", "-m", "cdpr"] + argv, capture_output=True,
                       timeout=300, env={**os.environ, "PYTHONWARNINGS": "error::RuntimeWarning"})
    assert p.returncode in (0, 1) and p.stderr == b"", p.stderr[-2000:]
