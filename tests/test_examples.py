"""Examples are tests: every script in examples/ runs headless and writes its figures where told."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from cdpr.solvers import available_solvers

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("[0-9][0-9]_*.py"))
VENV_PY = ROOT / ".venv" / "bin" / "python"
PYTHON = str(VENV_PY) if VENV_PY.exists() else sys.executable


def test_the_numbered_examples_are_there():
    names = [p.name for p in EXAMPLES]
    assert names == ["01_load_and_validate.py", "02_index_along_path.py", "03_check_law.py", "04_torques.py",
                     "05_simulate.py", "06_spatial_8_cables.py", "07_workspace_map.py", "08_time_optimal.py",
                     "09_curved_path.py", "10_rotating_platform.py"]
    assert (ROOT / "examples" / "robots" / "spatial_8_cables.yaml").is_file()


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_runs_headless(script, tmp_path):
    out = tmp_path / "out"
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONHASHSEED="0")
    env.pop("DISPLAY", None)
    if "fast" in available_solvers():
        env["CDPR_SOLVER"] = "fast"  # the examples' numbers do not depend on it; the time does
    proc = subprocess.run([PYTHON, str(script), str(out)], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, f"{script.name} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-4000:]}"
    assert "Traceback" not in proc.stderr
    pngs = sorted(out.glob("*.png"))
    assert pngs, f"{script.name} wrote no figure into {out}"
    assert all(p.stat().st_size > 5000 for p in pngs)
    assert list(cwd.iterdir()) == [], f"{script.name} wrote into the working directory"


def test_example_uses_env_var_when_no_argument(tmp_path):
    out = tmp_path / "env-out"
    env = dict(os.environ, MPLBACKEND="Agg", CDPR_EXAMPLES_OUT=str(out))
    proc = subprocess.run([PYTHON, str(ROOT / "examples" / "01_load_and_validate.py")], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert (out / "01_robot.png").is_file()
