"""What a new user (and a script) meets first: exit statuses that answer yes/no, messages that name
the law's demand and the limit, help texts, no abbreviations and a suggestion for a typo, tables
that say what they leave out, short reprs, JSON for a terminal, the figures' resolution and
legends, and the README's two blocks run as they stand.

Numbers the commands print are compared with the library computed here (the law evaluated, the
index at the point, the map's grid, an LP of scipy's for an infeasible cell); the commands run in
this process (``cdpr.cli.main``) to stay cheap, except the README's blocks, which run as a user
runs them (slow ones marked).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import shutil
import struct
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

import cdpr  # noqa: E402
from cdpr.cli import build_parser, main  # noqa: E402
from cdpr.cli.common import print_json  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
SPATIAL = ROOT / "examples" / "robots" / "spatial_8_cables.yaml"


def run(argv):
    """``main(argv)`` -> (exit status, stdout, stderr); argparse's own exits included."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(argv)
        except SystemExit as exc:
            rc = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    return rc, out.getvalue(), err.getvalue()


def _parsers(parser=None, found=None):
    """Every parser of the command line: the top one, each command, each ``sweep`` action."""
    import argparse

    parser = parser or build_parser()
    found = [] if found is None else found
    found.append(parser)
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                _parsers(sub, found)
    return found


# ------------------------------------------------------------------------------ exit statuses
def test_check_exit_status_and_a_violation_named_with_units():
    from cdpr.indices import guaranteed_acceleration
    from cdpr.trajectory import StraightPath, make_law

    rc, out, err = run(["check", "--samples", "51"])
    assert rc == 0 and "verdict: feasible" in out, err
    # the index's bounds (hull rule) against the index computed here
    rc, out, err = run(["check", "--duration", "1.5", "--samples", "51", "--rule", "hull"])
    assert rc == 1 and "verdict: NOT guaranteed (hull rule)" in out and err == ""
    line = next(l for l in out.splitlines() if l.startswith("first violation:"))
    m = re.fullmatch(r"first violation: the law needs a = (\S+) m/s\^2 at t = (\S+) s, s = (\S+) m; "
                     r"the limit there is a_max = (\S+) m/s\^2", line)
    assert m, line
    need, t, s, limit = (float(x) for x in m.groups())
    # the law's acceleration at that time and the index at that place, computed here
    path = StraightPath([1.5, 4], [4, 1])
    law = make_law("poly5", duration=1.5, length=path.length)
    s_t, _, a_t = (float(np.ravel(x)[0]) for x in law.evaluate(np.array([t])))
    assert s == pytest.approx(s_t, rel=1e-5) and need == pytest.approx(a_t, rel=1e-5)
    idx = guaranteed_acceleration(cdpr.load_robot(), path.position(np.array([s_t])), path.direction)
    assert limit == pytest.approx(float(idx.accel_max[0]), rel=1e-5)
    assert need > limit
    # the same answer as JSON
    rc, out, _ = run(["check", "--duration", "1.5", "--samples", "51", "--json"])
    assert rc == 1 and json.loads(out)["feasible"] is False and json.loads(out)["rule"] == "exact"


def test_map_require_accel_answers_for_every_cell():
    base = ["map", "--direction", "2.5,-3", "--x-range", "2,3", "--y-range", "2,3", "--resolution", "3"]
    lib = cdpr.workspace_map(cdpr.load_robot(), [2.5, -3], resolution=3, x_range=(2, 3), y_range=(2, 3))
    for require in (1.0, 5.0, 100.0):
        both = (lib.grid("accel_max") >= require) & (lib.grid("accel_min") <= -require) & lib.valid
        rc, out, err = run(base + ["--require-accel", str(require)])
        assert rc == (0 if both.all() else 1), (require, out, err)
        assert f"every cell guarantees {require:g} m/s^2: {'yes' if both.all() else 'no'}" in out
    assert {run(base + ["--require-accel", r])[0] for r in ("1", "100")} == {0, 1}  # both answers seen
    assert run(base)[0] == 0  # no question asked


def test_optimal_verify_exit_status(monkeypatch):
    import cdpr.simulation as simulation

    from dataclasses import replace

    real, seen = simulation.verify_law, []

    def recorded(*args, **kwargs):
        seen.append(real(*args, **kwargs))
        return seen[-1]

    monkeypatch.setattr(simulation, "verify_law", recorded)
    rc, out, err = run(["optimal", "--points", "11", "--verify"])
    assert seen[0].status == "ok" and rc == 0 and "forward simulation: ok" in out, err
    # the same motion, its simulation now reporting a slack cable (one simulation is enough)
    monkeypatch.setattr(simulation, "verify_law", lambda *a, **k: replace(seen[0], status="slack"))
    rc, out, _ = run(["optimal", "--points", "11", "--verify"])
    assert rc == 1 and "forward simulation: slack" in out


def test_every_help_ends_with_the_exit_statuses():
    for p in _parsers():
        text = " ".join(p.format_help().split())  # as read, whatever the terminal's width wraps
        assert "exit status: 0" in text and "2 bad input" in text, p.prog
    for command in ("check", "simulate", "optimal", "map"):
        parser = next(p for p in _parsers() if p.prog == f"cdpr {command}")
        assert ", 1 " in parser.epilog or " 1 " in parser.epilog, parser.epilog


# ------------------------------------------------------------------------------ help texts
def test_help_names_defaults_and_choices():
    from cdpr.solvers import DEFAULT_SOLVER
    from cdpr.tensions import TENSION_METHODS
    from cdpr.elastic import ELASTIC_QUANTITIES
    from cdpr.workspace import DIRECTION_QUANTITIES, WORST_QUANTITIES

    parsers = {p.prog: p for p in _parsers()}

    def option(prog, name):
        return next(a for a in parsers[prog]._actions if name in a.option_strings)

    for prog, p in parsers.items():
        solver = [a for a in p._actions if "--solver" in a.option_strings]
        if solver:
            assert f"default {DEFAULT_SOLVER}" in solver[0].help, prog
    assert option("cdpr check", "--model").help
    assert tuple(option("cdpr simulate", "--method").choices) == tuple(TENSION_METHODS)
    q = option("cdpr map", "--quantity")
    assert set(q.choices) == set(DIRECTION_QUANTITIES) | set(WORST_QUANTITIES) | set(ELASTIC_QUANTITIES)
    assert all(name in q.help for name in q.choices)
    import argparse

    bare = [(p.prog, a.dest) for p in parsers.values() for a in p._actions
            if not a.help and not isinstance(a, argparse._SubParsersAction)]
    assert not bare, f"options without help: {bare}"


# ------------------------------------------------------------------------------ typos
def test_no_parser_takes_abbreviations():
    assert all(p.allow_abbrev is False for p in _parsers())


@pytest.mark.parametrize("argv,command,typed,meant", [
    (["index", "--pionts", "6"], "index", "--pionts", "--points"),
    (["index", "--point", "6"], "index", "--point", "--points"),   # once an abbreviation, now refused
    (["check", "--duraton=1.5"], "check", "--duraton", "--duration"),
    (["sweep", "run", "s.yaml", "--out", "r.jsonl", "--jbos", "2"], "sweep run", "--jbos", "--jobs"),
])
def test_a_typo_names_the_command_and_suggests_the_option(argv, command, typed, meant):
    rc, out, err = run(argv)
    assert rc == 2 and out == ""
    first, *usage = err.splitlines()
    assert first.startswith(f"cdpr {command}: error: ") and f"{typed!r}" in first and f"did you mean {meant!r}" in first
    assert usage and usage[0].startswith(f"usage: cdpr {command} ")
    assert "Traceback" not in err


def test_a_word_far_from_every_option_gets_no_wrong_suggestion():
    rc, _, err = run(["index", "--frobnicate"])
    assert rc == 2 and "did you mean" not in err and "'cdpr index --help' lists the options" in err


# ------------------------------------------------------------------------------ index table
def test_index_says_what_it_shows_and_aligns_the_digits():
    rc, out, _ = run(["index"])
    assert rc == 0
    assert "(26 of 101 points shown: one in 4 and the last; --all prints every point" in out
    lines = out.splitlines()
    head = next(i for i, l in enumerate(lines) if l.lstrip().startswith("s [m]"))
    rows = [l for l in lines[head + 2:] if l and not l.startswith("(")]
    assert len(rows) == 26
    assert len({len(r) for r in rows}) == 1, "rows of different widths"
    res = cdpr.index_along_path(cdpr.load_robot(), [1.5, 4], [4, 1], 101)
    shown = list(range(0, 101, 4))
    a_max = [r.split()[3] for r in rows]  # s, "x,", "y", a_max, ...
    assert len({len(c.split(".")[1]) for c in a_max}) == 1, "ragged decimals"
    assert shown[-1] == 100  # the last point is one of every 4th
    np.testing.assert_allclose([float(c) for c in a_max], res.accel_max[shown], atol=0.5e-4 + 1e-12)
    rc, out, _ = run(["index", "--all"])
    assert rc == 0 and "points shown" not in out
    assert sum(1 for l in out.splitlines() if l.rstrip().endswith(" ok")) == 101


def test_fixed_column():
    from cdpr.cli.index import fixed_column

    assert fixed_column([10.6337, 3.5, -2.87213]) == ["10.6337", "3.5000", "-2.8721"]
    assert fixed_column([0.00123, np.nan, np.inf]) == ["0.00123000", "-", "unbounded"]
    assert fixed_column([123456789.0, 1.0]) == ["123456789", "1"]


# ------------------------------------------------------------------------------ map summary
def test_worst_map_explains_infeasible_cells_and_the_median():
    from scipy.optimize import linprog

    rc, out, _ = run(["map", "--worst", "4", "--resolution", "10"])
    assert rc == 0
    assert re.search(r"^cells: infeasible \d+, ok \d+$", out, re.M)
    assert "  infeasible: in at least one of the 4 directions, no tensions within their limits give a force" in out
    assert "(median: half of them have less, half more)" in out
    assert "  direction_worst: angle of the direction of least a_max in the map plane, from the x axis" in out
    # what the words say, checked by scipy: at an infeasible cell, for some direction d no tensions in
    # their limits give a force along d (S tau = m a d has no solution with free a)
    robot = cdpr.load_robot()
    wmap = cdpr.workspace_map(robot, None, directions=4, resolution=10)
    iy, ix = np.argwhere(wmap.status == "infeasible")[0]
    p = wmap.positions[iy, ix]
    U = robot.anchors - p
    U = (U / np.linalg.norm(U, axis=1, keepdims=True)).T  # (2, m)
    bounds = list(zip(robot.tension_min, robot.tension_max)) + [(None, None)]
    feasible = [linprog(np.zeros(robot.m + 1), A_eq=np.column_stack([U, -robot.mass * d]), b_eq=np.zeros(2),
                        bounds=bounds, method="highs").status == 0 for d in wmap.directions]
    assert not all(feasible)


# ------------------------------------------------------------------------------ repr
def test_result_reprs_stay_short_whatever_the_size():
    from cdpr.law_check import check_law
    from cdpr.trajectory import StraightPath, make_law

    robot = cdpr.load_robot()
    small = cdpr.index_along_path(robot, [1.5, 4], [4, 1], 11)
    large = cdpr.index_along_path(robot, [1.5, 4], [4, 1], 2001)
    text = repr(large)
    assert len(text) < 1500 and abs(len(text) - len(repr(small))) < 100, text  # shapes gain digits
    assert "status=<(2001,) ok 2001>" in text
    assert f"accel_max=<(2001,) {large.accel_max.min():.6g}..{large.accel_max.max():.6g}>" in text
    assert "tension=<(2001, 4) " in text and "\n" not in text
    path = StraightPath([1.5, 4], [4, 1])
    chk = check_law(robot, path, make_law("poly5", duration=1.5, length=path.length), samples=1001)
    text = repr(chk)
    assert len(text) < 1500 and "feasible=False" in text and f"min_duration={chk.min_duration:.6g}" in text
    assert "'limit': 'accel_max'" in text
    wmap = cdpr.workspace_map(robot, None, directions=4, resolution=10)
    counts = dict(zip(*np.unique(wmap.status, return_counts=True)))
    text = repr(wmap)
    assert len(text) < 1500
    assert all(f"{k} {v}" in text for k, v in counts.items()), text


def test_short_renders_arrays_by_shape_range_and_counts():
    from cdpr._repr import short

    assert short(np.array([0.6, -0.8])) == "[0.6, -0.8]"
    assert short(np.array([1.0, np.nan, np.inf, 3.0] * 5)) == "<(20,) 1..3, 5 NaN, 5 inf>"
    assert short(np.array(["ok"] * 7 + ["infeasible"] * 3, dtype=object)) == "<(10,) ok 7, infeasible 3>"
    assert short(np.zeros((3, 4), bool)) == "<(3, 4) 0 True>"
    assert short(list(range(100))) == "<list of 100 int>"


# ------------------------------------------------------------------------------ validate
def test_validate_prints_plain_numbers():
    rc, out, _ = run(["validate"])
    assert rc == 0 and "gravity: (0, 0) m/s^2" in out and "frame: (0, 0) .. (5, 5) m" in out
    rc, out, _ = run(["validate", str(SPATIAL)])
    robot = cdpr.load_robot(SPATIAL)
    assert rc == 0
    rows = re.search(r"inertia: \[(\[.*\])\] kg m\^2", out).group(1)
    got = np.array([[float(x) for x in r.strip("[]").split(",")] for r in rows.split("], [")])
    np.testing.assert_allclose(got, np.asarray(robot.inertia).reshape(3, 3), rtol=1e-6)
    assert "array(" not in out and "[0. 0.]" not in out


# ------------------------------------------------------------------------------ JSON on a terminal
def test_json_is_indented_on_a_terminal_and_one_line_in_a_pipe():
    data = {"time": np.linspace(0, 1, 40), "tension": np.full((3, 4), 0.1), "status": ["ok"] * 3, "x": np.nan}
    pipe = io.StringIO()
    print_json(data, pipe)
    assert pipe.getvalue().count("\n") == 1
    master, slave = os.openpty()
    try:
        with os.fdopen(slave, "w", closefd=False) as tty:
            assert tty.isatty()
            print_json(data, tty)
        text = os.read(master, 1 << 16).decode().replace("\r\n", "\n")
    finally:
        os.close(master)
        os.close(slave)
    assert json.loads(text) == json.loads(pipe.getvalue())
    lines = text.splitlines()
    assert 8 < len(lines) < 30 and lines[1].startswith('  "time": [') and max(map(len, lines)) <= 100
    assert '    [0.1, 0.1, 0.1, 0.1],' in lines


# ------------------------------------------------------------------------------ figures
def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


def test_dpi_option(tmp_path):
    base = ["map", "--direction", "1,0", "--resolution", "4", "--force"]
    for name, extra in (("default", []), ("d80", ["--dpi", "80"])):
        assert run(base + ["--out", str(tmp_path / f"{name}.png")] + extra)[0] == 0
    w, h = _png_size(tmp_path / "default.png")  # 160 dpi: twice 80's
    w80, h80 = _png_size(tmp_path / "d80.png")
    assert w / w80 == pytest.approx(2, rel=0.03) and h / h80 == pytest.approx(2, rel=0.03)
    assert w > 700  # 160 dpi, not matplotlib's 100
    assert run(base + ["--out", str(tmp_path / "x.png"), "--dpi", "0"])[0] == 2


def test_map_anchor_labels_inside_the_axes():
    from cdpr.plotting import plot_workspace_map

    robot = cdpr.load_robot()
    ax = plot_workspace_map(cdpr.workspace_map(robot, [1, 0], resolution=4))
    fig = ax.figure
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    box = ax.get_window_extent(renderer)
    from matplotlib.text import Annotation

    labels = [t for t in ax.texts if isinstance(t, Annotation) and t.get_text() in robot.cable_names]
    assert len(labels) == robot.m
    ticks = [t.get_window_extent(renderer) for t in ax.get_xticklabels() + ax.get_yticklabels() if t.get_text()]
    for t in labels:
        b = t.get_window_extent(renderer)
        assert box.x0 < b.x0 and b.x1 < box.x1 and box.y0 < b.y0 and b.y1 < box.y1, t.get_text()
        assert not any(b.overlaps(k) for k in ticks), t.get_text()
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_time_optimal_figure_legend_and_curves_distinct():
    from matplotlib.colors import to_rgba
    from matplotlib.figure import Figure

    from cdpr.demo._figures import FIGURES
    from cdpr.law_check import check_law
    from cdpr.time_optimal import time_optimal_motion
    from cdpr.trajectory import StraightPath, make_law

    robot = cdpr.load_robot()
    path = StraightPath([1.5, 4], [4, 1])
    law = make_law("poly5", duration=1.54, length=path.length)
    ctx = SimpleNamespace(robot=robot, path=path, law=law, check={"exact": check_law(robot, path, law, samples=101)},
                          optimal=time_optimal_motion(robot, path, points=21))
    spec = next(f for f in FIGURES if f.stem == "new1_time_optimal")
    fig = Figure(figsize=spec.size)
    spec.draw(ctx, fig)
    ax = fig.axes[0]
    lines = {ln.get_label(): ln for ln in ax.lines}
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert len(set(labels)) == len(labels) == 5
    looks = {(to_rgba(ln.get_color(), ln.get_alpha()), str(ln.get_linestyle()), ln.get_linewidth())
             for ln in (lines[k] for k in labels)}
    assert len(looks) == 5, "two legend entries drawn alike"
    thesis = next(k for k in labels if k.startswith("poly5 law, 1.54 s"))
    shortest = next(k for k in labels if k.startswith(f"poly5 law, {ctx.check['exact'].min_duration:.2f} s"))
    assert "exact rule" in shortest  # the rule of the shortest duration is named
    a, b = lines[thesis], lines[shortest]
    assert to_rgba(a.get_color()) != to_rgba(b.get_color()) and a.get_linewidth() > 2 * b.get_linewidth()
    assert a.get_zorder() <= b.get_zorder()  # the wide pale one underneath


def test_tracking_difference_legend_quotes_the_verification():
    from cdpr.plotting import plot_tracking
    from cdpr.simulation import verify_law
    from cdpr.trajectory import StraightPath, make_law

    robot = cdpr.load_robot()
    path = StraightPath([1.5, 4], [4, 1])
    ver = verify_law(robot, path, make_law("poly5", duration=1.54, length=path.length), samples=21)
    for which, attr, unit in (("accel", "max_accel_error", "m/s$^2$"), ("speed", "max_speed_error", "m/s"),
                              ("position", "max_position_error", "m")):
        fig = plot_tracking(ver, which=which, difference=True)
        labels = [t.get_text() for t in fig.legends[0].get_texts()]
        assert labels == [f"along the path; largest error of the whole vector: {getattr(ver, attr):.2g} {unit}"]
        import matplotlib.pyplot as plt

        plt.close(fig)


# ------------------------------------------------------------------------------ the README
def _blocks(kind: str) -> list[str]:
    return re.findall(rf"```{kind}\n(.*?)```", README.read_text(encoding="utf-8"), re.S)


def _session_commands() -> list[str]:
    block = next(b for b in _blocks("console") if "cdpr validate" in b and "mkdir" in b)
    return [line[2:] for line in block.splitlines() if line.startswith("$ ")]


def test_readme_session_writes_only_into_its_folder_and_may_be_rerun():
    lines = _session_commands()
    assert lines[0].startswith("mkdir -p ")
    folder = lines[0].split("#")[0].split()[-1]
    assert folder == "session"
    for line in lines[1:]:
        cmd = line.split("#")[0]
        written = re.findall(r"(?:--out|--csv)\s+(\S+)|>\s*(\S+)", cmd)
        for out, redirect in written:
            target = out or redirect
            assert target.startswith(f"{folder}/"), line
            if out:
                assert "--force" in cmd.split(), f"not re-runnable without --force: {line}"
    ignored = (ROOT / ".gitignore").read_text().split()
    assert f"{folder}/" in ignored or f"/{folder}/" in ignored


def _cdpr_script() -> str:
    script = Path(sys.executable).parent / "cdpr"
    return str(script) if script.exists() else (shutil.which("cdpr") or f"{sys.executable} -m cdpr")


def _expected_status(line: str) -> int:
    comment = line.partition("#")[2]
    return 1 if "exit status 1" in comment else 0


@pytest.mark.slow
def test_readme_session_runs_twice(tmp_path):
    """The README's first session, line by line in a shell, twice in the same folder: every
    command ends with the status the README gives it, the second run as the first."""
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONWARNINGS": "ignore"}
    for attempt in (1, 2):
        for line in _session_commands():
            cmd = line.replace(".venv/bin/cdpr", _cdpr_script())
            proc = subprocess.run(["bash", "-c", cmd], cwd=tmp_path, capture_output=True, text=True, env=env,
                                  timeout=900)
            assert proc.returncode == _expected_status(line), (attempt, line, proc.stderr[-2000:])
            assert "Traceback" not in proc.stderr
    assert (tmp_path / "session" / "amax.png").exists() and (tmp_path / "session" / "my-run" / "report.html").exists()


def _python_block() -> str:
    return next(b for b in _blocks("python") if "import cdpr" in b and "print(" in b)


def _run_script(code: str, cwd: Path) -> str:
    (cwd / "first.py").write_text(code, encoding="utf-8")
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, "first.py"], cwd=cwd, capture_output=True, text=True, env=env, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Traceback" not in proc.stderr
    return proc.stdout


def test_readme_python_block_runs_as_a_script_small(tmp_path):
    """The README's script with small grids (the sizes are its only change): it runs, prints each
    key number and writes its figures."""
    code = _python_block()
    small = code.replace("201, model=", "11, model=").replace("resolution=50", "resolution=6")
    small = small.replace("time_optimal_motion(robot, path, points=201)", "time_optimal_motion(robot, path, points=11)")
    assert small.count("11") >= 2 and "resolution=6" in small
    out = _run_script(small, tmp_path)
    for key in ("a_max ", "1.54 s poly5 law admissible (exact rule): True; shortest duration",
                "simulation ok: largest acceleration error", "% of the frame", "time-optimal motion:",
                "TimeOptimalMotion(status='ok'"):
        assert key in out, out
    assert all((tmp_path / "session" / f).stat().st_size > 5000 for f in ("index.png", "map.png", "optimal.png"))
    assert max(map(len, out.splitlines())) < 1500  # no whole arrays


@pytest.mark.slow
def test_readme_python_block_prints_the_readmes_numbers(tmp_path):
    """The README's script as it stands prints the numbers the README and docs/ quote."""
    out = _run_script(_python_block(), tmp_path)
    assert "a_max 3.5362 .. 10.6337 m/s^2, a_min -10.8846 .. -2.8721 m/s^2" in out
    assert "admissible (exact rule): True; shortest duration 1.5200 s" in out
    assert "time-optimal motion: 1.2616 s" in out
    quoted = " ".join(f.read_text(encoding="utf-8") for f in [README, *sorted((ROOT / "docs").rglob("*.md"))])
    assert "1.5200 s" in quoted and "1.2616 s" in quoted
