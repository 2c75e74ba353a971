"""The Python sessions of README.md and docs/user-guide.md run as written against the library.

Each file's ``python`` blocks run in order in one namespace, as a reader would type them. To keep
the suite fast the grid sizes are cut (``resolution=100`` -> 8, 201 points -> 21); the calls,
arguments and attribute names are the documented ones, so a renamed function, argument or result
field fails here.
"""

import re
from pathlib import Path

import matplotlib
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
CHEAPER = ((r"resolution=100", "resolution=8"), (r"points=201", "points=21"), (r"\b201\b", "21"))


def _blocks(path: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", path.read_text(encoding="utf-8"), re.S)


@pytest.mark.parametrize("page", ["README.md", "docs/user-guide.md"])
def test_python_sessions_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the sessions write their figures into ./session/
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    blocks = _blocks(ROOT / page)
    assert blocks, f"{page}: no python blocks"
    ns: dict = {}
    try:
        for code in blocks:
            for pattern, repl in CHEAPER:
                code = re.sub(pattern, repl, code)
            exec(compile(code, page, "exec"), ns)
    finally:
        plt.close("all")
    robot = ns["robot"]
    assert robot.m == 4
    if "chk" in ns:  # README: the thesis law is guaranteed, and its shortest duration is 1.52 s
        assert ns["chk"].feasible
        assert ns["chk"].min_duration == pytest.approx(1.5200, abs=5e-4)
        assert ns["idx"].accel_max[0] == pytest.approx(10.63, abs=5e-3)
    if "c" in ns:  # user guide: the drum equation at the pose it shows
        assert np.all(np.isfinite(ns["c"]))
