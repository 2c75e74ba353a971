"""The documentation builds without a warning: the Markdown pages of docs/ and the API reference
generated from the numpydoc docstrings (Sphinx with ``-W``, as ``make docs``).

Needs the ``docs`` extra (``make docs-deps``); without it the test is skipped, except under CI,
which installs the extra and must run it.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.docs


def _require(module: str):
    try:
        __import__(module)
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail(f"{module} is not installed: CI must install the docs extra (make docs-deps)")
        pytest.skip(f"{module} not installed (make docs-deps)")


def test_docs_build_without_warnings(tmp_path):
    for module in ("sphinx", "numpydoc", "myst_parser"):
        _require(module)
    out = tmp_path / "html"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", str(ROOT / "docs"), str(out)],
        capture_output=True, text=True, env=env, cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr[-4000:]
    # the reference really comes from the docstrings: functions, a parameter with its unit, examples
    api = (out / "api" / "analyses.html").read_text(encoding="utf-8")
    assert "guaranteed_acceleration" in api and "workspace_map" in api and "distribute_tensions" in api
    model = (out / "api" / "model.html").read_text(encoding="utf-8")
    assert "structure_matrix" in model and "Platform mass [kg]" in model  # Robot's Parameters
    assert "Examples" in model and "&gt;&gt;&gt;" in model
    # the Markdown pages are in, with their math rendered rather than left as dollar signs
    conventions = (out / "conventions.html").read_text(encoding="utf-8")
    assert conventions.count('class="math') > 20
    for page in ("user-guide", "corrections", "case-study", "theory/guaranteed-acceleration", "theory/time-optimal"):
        assert (out / f"{page}.html").is_file(), page
