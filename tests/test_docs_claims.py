"""Statements of the docs checked against the program: what ``import cdpr`` loads, and the sweep
examples (where they write, and the path file a sweep file can name)."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]

#: The heavy packages a statement about ``import cdpr`` may name (import name -> how docs say it).
HEAVY = {"numpy": "numpy", "scipy": "scipy", "matplotlib": "matplotlib", "yaml": "PyYAML", "numba": "numba",
         "highspy": "highspy", "dask": "dask"}


def _loaded_by_import_cdpr() -> set[str]:
    code = ("import sys, cdpr, json; "
            f"print(json.dumps(sorted(m for m in {sorted(HEAVY)!r} if m in sys.modules)))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                          env={"PYTHONPATH": str(ROOT / "src"), "PATH": "/usr/bin:/bin"})
    return {HEAVY[m] for m in json.loads(proc.stdout)}


def test_import_cdpr_loads_what_the_docs_say():
    """Every "`import cdpr` loads X [and Y] only" of README.md, the user guide and the package's
    docstring names exactly the packages a fresh ``import cdpr`` has loaded."""
    loaded = _loaded_by_import_cdpr()
    assert "numpy" in loaded
    claims = []
    for page in ("README.md", "docs/user-guide.md", "src/cdpr/__init__.py"):
        text = " ".join((ROOT / page).read_text(encoding="utf-8").split())
        for said in re.findall(r"`+import cdpr`+ loads ([A-Za-z, ]+?) only", text):
            claims.append((page, {w for w in re.split(r",\s*|\s+and\s+", said) if w}))
    assert len(claims) >= 4, claims
    wrong = [(page, named) for page, named in claims if named != loaded]
    assert not wrong, f"import cdpr loads {sorted(loaded)}; the docs say {wrong}"


def _console_lines(page: str, command: str) -> list[str]:
    text = (ROOT / page).read_text(encoding="utf-8")
    lines = []
    for block in re.findall(r"```console\n(.*?)```", text, re.S):
        lines += [line for line in block.splitlines() if command in line]
    return lines


@pytest.mark.parametrize("page", ["README.md", "docs/user-guide.md"])
def test_sweep_examples_write_under_session(page):
    """The sweeps a reader copies from the README or the user guide write their results under the
    git-ignored ``session/`` folder, not into the repository's root."""
    lines = _console_lines(page, "cdpr sweep ")
    assert lines
    outputs = [w for line in lines for w in re.findall(r"--(?:out|csv) (\S+)", line)]
    assert outputs
    assert all(o.startswith("session/") for o in outputs), outputs
    ignored = (ROOT / ".gitignore").read_text(encoding="utf-8").split()
    assert "session/" in ignored or "/session/" in ignored


def test_user_guide_sweep_file_with_a_path_file_runs():
    """The user guide's sweep file, with its ``path: {file: ...}`` line in place of the straight path
    (relative to the sweep file, as in examples/sweeps/), reads the path file it names and runs a
    case along it: the circle of examples/paths/circle.yaml, 2 pi 1.5 m long."""
    from cdpr.paths import load_path
    from cdpr.sweep import run_case, sweep_cases, sweep_from_mapping

    text = (ROOT / "docs/user-guide.md").read_text(encoding="utf-8")
    block = next(b for b in re.findall(r"```yaml\n(.*?)```", text, re.S) if "cdpr-sweep/1" in b)
    lines = block.splitlines()
    file_line = next(line for line in lines if re.match(r"#\s*path:\s*\{file:", line))
    lines = [line for line in lines if not line.startswith("path:") and line != file_line]
    lines.append(file_line.lstrip("# "))
    data = yaml.safe_load("\n".join(lines))
    base = ROOT / "examples" / "sweeps"
    assert (base / data["path"]["file"]).is_file()
    data.update(compute=["index"], points=11)
    spec = sweep_from_mapping(data, base_dir=base)
    circle = load_path(base / data["path"]["file"])
    assert spec.path().length == pytest.approx(2 * np.pi * 1.5, rel=1e-12)
    assert spec.path().length == pytest.approx(circle.length, rel=1e-12)
    result = run_case(spec, sweep_cases(spec)[0])
    assert result["status"] == "ok", result
    # the path written in place that the text beside the file shows: half that circle
    inline = re.search(r"`path:` is .*?\(`(\{type: arc[^`]*\})`", " ".join(text.split())).group(1)
    spec = sweep_from_mapping({**data, "path": yaml.safe_load(inline)}, base_dir=base)
    assert spec.path().length == pytest.approx(1.5 * 3.14, rel=1e-12)


def test_benchmarks_raw_table_has_the_lp_shapes_the_index_builds(monkeypatch):
    """BENCHMARKS.md's raw LP table names the LPs the index hands to the solver layer on the
    embedded robot (a_max, its speed range, a_min, its speed range, per model) by their shape:
    k variables, p equality rows, q inequality rows. Those shapes are read off the LPs themselves."""
    import cdpr
    from cdpr.indices import guaranteed, index_along_path

    text = (ROOT / "BENCHMARKS.md").read_text(encoding="utf-8")
    table = text[text.index("## Raw LP throughput"):text.index("## End to end")]
    rows = re.findall(r"^\| (full|simplified), (a_max|v_max of a_max|a_min|v_max of a_min) +\| (\d+) \| (\d+) \| (\d+) \|",
                      table, re.M)
    assert len(rows) == 8, rows
    robot = cdpr.load_robot()
    for model in ("full", "simplified"):
        lps = []
        solve = guaranteed.solve
        monkeypatch.setattr(guaranteed, "solve", lambda lp, solver=None: lps.append(lp) or solve(lp, solver))
        index_along_path(robot, [1.5, 4], [4, 1], 5, model=model, solver="fast")
        monkeypatch.setattr(guaranteed, "solve", solve)
        built = [(lp.size, lp.A_eq.shape[1], lp.A_ub.shape[1]) for lp in lps[:4]]
        documented = [tuple(int(v) for v in row[2:]) for row in rows if row[0] == model]
        assert documented == built, (model, documented, built)
