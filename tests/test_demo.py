"""``cdpr demo`` end to end: every file written, figures that are pictures, CSV numbers equal to
an independent run of the library, a self-contained report, and no data ever lost."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import re

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")

from cdpr.cli import main  # noqa: E402

# The LP backend of the module's demo run and of the tests' recomputations: None, the library's
# default (the fast backend), as `cdpr demo` runs; naming it would turn off the warm start of the
# inverse dynamics along a law and make the run slower. The small run below names it.
SOLVER = None


class _TTY(io.StringIO):
    def isatty(self):
        return True


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    """One run through the command line, its stderr a (fake) terminal so the progress shows."""
    out = tmp_path_factory.mktemp("demo") / "cdpr-demo"
    argv = ["demo", "--out", str(out)] + (["--solver", SOLVER] if SOLVER else [])
    so, se = io.StringIO(), _TTY()
    with contextlib.redirect_stdout(so), contextlib.redirect_stderr(se):
        rc = main(argv)
    assert rc == 0, se.getvalue()
    return {"out": out, "stdout": so.getvalue(), "stderr": se.getvalue(),
            "summary": json.loads((out / "summary.json").read_text())}


def _read_csv(path):
    with open(path, newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and not r[0].startswith("#")]
    return rows[0], rows[1:]


def _column(path, name):
    head, rows = _read_csv(path)
    j = head.index(name)
    return np.array([float(r[j]) for r in rows])


def test_every_expected_file_exists(demo):
    from cdpr.demo import FIGURE_STEMS

    out = demo["out"]
    numbers = {int(re.match(r"fig(\d+)", s).group(1)) for s in FIGURE_STEMS if s.startswith("fig")}
    assert numbers == set(range(12, 43)) - {33}, "figs 12-42 except 33 (the Simulink diagram)"
    assert [s for s in FIGURE_STEMS if not s.startswith("fig")] == ["new1_time_optimal", "new2_workspace_map",
                                                                      "new3_circle_index", "new4_circle_time_optimal",
                                                                      "new5_soft_cables", "new6_friction"]
    for stem in FIGURE_STEMS:
        for ext in ("png", "svg", "csv"):
            f = out / f"{stem}.{ext}"
            assert f.is_file() and f.stat().st_size > 0, f
    for name in ("summary.json", "report.html", "index_full.csv", "index_simplified.csv",
                 "fig13_accel_max_full.png", "fig25_accel_max_difference.csv", "fig40_path_obtained.svg"):
        assert (out / name).is_file(), name
    assert not [p.name for p in out.iterdir() if p.name.startswith(".") or p.suffix == ".tmp"], "temporary files left"
    assert sorted(p.name for p in out.iterdir()) == demo["summary"]["files"]
    # 37 figures as PNG, SVG and CSV, the two index tables, summary.json and report.html
    assert len(FIGURE_STEMS) == 37 and len(demo["summary"]["files"]) == 3 * 37 + 4


def test_progress_on_the_terminal_and_a_summary_on_stdout(demo):
    err = demo["stderr"]
    steps = [ln for ln in err.split("\r") if ln.strip()]
    counts = [tuple(map(int, re.search(r"(\d+)/(\d+)", ln).groups())) for ln in steps]
    done = [d for d, _ in counts]
    assert done == sorted(done) and done[0] == 0 and counts[-1][0] == counts[-1][1]
    assert "index along the path" in err and "figure fig42" in err
    assert err.endswith("\n") and err.rstrip().endswith("done")
    assert "shortest guaranteed duration" in demo["stdout"]
    assert str(demo["out"]) in demo["stdout"]


@pytest.mark.parametrize("argv,tty", [(["--quiet"], True), ([], False)])
def test_no_progress_when_quiet_or_not_a_terminal(tmp_path, monkeypatch, argv, tty):
    import cdpr.demo as demo_mod

    seen = {}

    class Stop(Exception):
        pass

    def fake_run_demo(out_dir, robot=None, force=False, progress=None, solver=None):
        seen["progress"] = progress
        raise Stop

    monkeypatch.setattr(demo_mod, "run_demo", fake_run_demo)
    err = _TTY() if tty else io.StringIO()
    with contextlib.redirect_stderr(err), pytest.raises(Stop):
        main(["demo", "--out", str(tmp_path / "o")] + argv)
    assert seen["progress"] is None
    assert err.getvalue() == ""


def test_pngs_are_pictures(demo):
    from matplotlib.image import imread

    from cdpr.demo import FIGURE_STEMS

    for stem in FIGURE_STEMS:
        f = demo["out"] / f"{stem}.png"
        assert f.stat().st_size > 15_000, f"{f.name} is suspiciously small"
        img = imread(f)
        assert img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 500, (f.name, img.shape)
        rgb = img[..., :3]
        assert float(rgb.var()) > 1e-3, f"{f.name} is nearly uniform"
        # some ink: a noticeable share of pixels far from white
        assert float(np.mean(rgb.mean(axis=2) < 0.8)) > 0.005, f.name
        svg = (demo["out"] / f"{stem}.svg").read_text()
        assert "<svg" in svg and "</svg>" in svg


def test_csv_headers_carry_units(demo):
    from cdpr.demo import FIGURE_STEMS

    for stem in FIGURE_STEMS:
        first = (demo["out"] / f"{stem}.csv").read_text().splitlines()[0]
        assert not first.startswith("#"), "the header must be the first line"
        head, rows = _read_csv(demo["out"] / f"{stem}.csv")
        assert rows, stem
        for h in head:
            if h in ("status", "item"):
                continue
            assert re.search(r"\[[^\]]+\]$", h), f"{stem}.csv: header {h!r} has no unit"


def test_csv_numbers_equal_an_independent_computation(demo):
    from cdpr.indices import index_along_path
    from cdpr.robot_file import default_robot

    robot = default_robot()
    out = demo["out"]
    full = index_along_path(robot, (1.5, 4.0), (4.0, 1.0), 201, model="full", solver=SOLVER)
    simp = index_along_path(robot, (1.5, 4.0), (4.0, 1.0), 201, model="simplified", solver=SOLVER)
    np.testing.assert_allclose(_column(out / "fig13_accel_max_full.csv", "s [m]"), full.s, rtol=0, atol=1e-15)
    np.testing.assert_allclose(_column(out / "fig13_accel_max_full.csv", "a_max [m/s^2]"), full.accel_max,
                               rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(_column(out / "fig16_accel_min_full.csv", "a_min [m/s^2]"), full.accel_min,
                               rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(_column(out / "fig15_speed_accel_full.csv", "v_max [m/s]"), full.speed_max_accel,
                               rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(_column(out / "fig19_accel_max_simplified.csv", "a_max [m/s^2]"), simp.accel_max,
                               rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(_column(out / "fig14_tension_accel_full.csv", "tension_3 [N]"), full.accel.tension[:, 2],
                               rtol=1e-9, atol=1e-9)
    diff = _column(out / "fig25_accel_max_difference.csv", "difference [m/s^2]")
    np.testing.assert_allclose(diff, _column(out / "fig25_accel_max_difference.csv", "accel_max_full [m/s^2]")
                               - _column(out / "fig25_accel_max_difference.csv", "accel_max_simplified [m/s^2]"),
                               rtol=0, atol=0)
    assert np.max(np.abs(diff)) < 1e-9  # the two models agree
    # the summary is the CSV's numbers
    s = demo["summary"]
    assert s["index"]["full"]["accel_max"]["largest"]["value"] == np.max(full.accel_max) or np.isclose(
        s["index"]["full"]["accel_max"]["largest"]["value"], np.max(full.accel_max), rtol=1e-12)


def test_law_and_simulation_csv(demo):
    from cdpr.trajectory import make_law

    out = demo["out"]
    t = _column(out / "fig29_law.csv", "t [s]")
    law = make_law("poly5", duration=1.54, length=float(np.hypot(2.5, 3.0)))
    s, v, a = law.evaluate(t)
    np.testing.assert_allclose(_column(out / "fig29_law.csv", "s [m]"), s, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(_column(out / "fig29_law.csv", "a [m/s^2]"), a, rtol=1e-13, atol=1e-12)
    err = _column(out / "fig35_tracking_accel_difference.csv", "a_desired_minus_obtained [m/s^2]")
    # along the path here; the summary's error is the norm of the whole acceleration difference
    assert 0 < np.max(np.abs(err)) <= demo["summary"]["verification"]["max_accel_error [m/s^2]"] * (1 + 1e-9)
    torque = np.column_stack([_column(out / "fig32_torques.csv", f"torque_{n} [N m]") for n in "1234"])
    assert np.max(np.abs(torque)) <= 0.3 * (1 + 1e-8)
    ten = np.column_stack([_column(out / "fig41_tracking_tension.csv", f"tension_{n}_obtained [N]") for n in "1234"])
    assert ten.min() >= 0.1 - 1e-6 and ten.max() <= 0.5 + 1e-6


def test_summary_key_numbers(demo):
    s = demo["summary"]
    assert s["robot"]["mass [kg]"] == 0.08
    for rule in ("hull", "thesis"):
        c = s["law_check"][rule]
        assert c["feasible"] is True
        assert 1.50 < c["min_duration"] < 1.54
    assert s["full_minus_simplified_max_abs"]["accel_max"] < 1e-9
    assert s["verification"]["status"] == "ok"
    assert s["verification"]["max_position_error [m]"] < 1e-6
    assert s["observations"]["torque_limits_active_at_rest"] is False
    assert s["observations"]["max_force_index_max_abs_difference [m/s^2]"] < 1e-9
    rev = {r["cable"]: r["s"] for r in s["observations"]["cable_reversals"]}
    assert set(rev) == {"1", "3"}
    corners = [c for c in s["observations"]["active_set_changes"] if c["quantity"] == "a_max"]
    assert corners and abs(corners[0]["s"] - 1.775) < 0.01  # the thesis sees it at 1.75 m
    assert ["1", "3"] in corners[0]["aligned_cables"]
    # the derived formula for dm_rid/dx_d matches its finite difference; the printed one does not
    for p in s["checks"]["reduced_mass_derivative"]:
        assert p["library"] == pytest.approx(p["finite_difference"], rel=1e-6, abs=1e-9)
        assert abs(p["printed_formula"] - p["finite_difference"]) > 1e-3


def test_report_is_self_contained(demo):
    from cdpr.demo import FIGURE_STEMS

    html = (demo["out"] / "report.html").read_text()
    assert html.startswith("<!DOCTYPE html>")
    imgs = re.findall(r"<img [^>]*src='([^']*)'", html)
    assert len(imgs) == len(FIGURE_STEMS)
    assert all(src.startswith("data:image/png;base64,") for src in imgs)
    assert not re.search(r"""(src|href)=["'](?!data:|#)""", html), "external reference in the report"
    for needle in ("0.08 kg", "Simulink", "Eq. (15)", "step 10", "cos(2&theta;)", "{1 &hellip; 1}", "Eq. (35)",
                   "I<sub>4&times;4</sub>", "Not stated", "1.75 m", "Key numbers", "Corrections"):
        assert needle in html, needle


def test_non_empty_folder_is_refused(tmp_path, capsys):
    out = tmp_path / "taken"
    out.mkdir()
    (out / "keep.txt").write_text("precious")
    rc = main(["demo", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2
    assert str(out) in err and "--force" in err
    assert err.count("\n") == 1
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]
    assert (out / "keep.txt").read_text() == "precious"


def test_output_path_that_is_a_file_is_refused(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["demo", "--out", str(f), "--quiet"]) == 2
    assert "not a folder" in capsys.readouterr().err


def test_library_refusal_and_force_check(tmp_path):
    from cdpr.demo import OutputExistsError, run_demo
    from cdpr.files import check_out_dir

    (tmp_path / "x").write_text("1")
    with pytest.raises(OutputExistsError, match=re.escape(str(tmp_path))):
        run_demo(tmp_path)
    assert check_out_dir(tmp_path, force=True) == tmp_path
    assert check_out_dir(tmp_path / "new", force=False) == tmp_path / "new"
    assert not (tmp_path / "new").exists()  # checking creates nothing


def test_demo_refuses_a_spatial_robot(tmp_path):
    from pathlib import Path

    import cdpr
    from cdpr.demo import run_demo

    robot = cdpr.load_robot(Path(__file__).resolve().parents[1] / "examples" / "robots" / "spatial_8_cables.yaml")
    with pytest.raises(ValueError, match="planar"):
        run_demo(tmp_path / "o", robot=robot)
    assert not (tmp_path / "o").exists()


def test_atomic_write_keeps_the_old_file_when_writing_fails(tmp_path, monkeypatch):
    from cdpr import files as _io

    target = tmp_path / "data.csv"
    target.write_text("old content\n")

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(_io.os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        _io.write_csv(target, ["a [m]"], [[1.0, 2.0]])
    assert target.read_text() == "old content\n"
    assert [p.name for p in tmp_path.iterdir()] == ["data.csv"]  # no temporary file left behind


def test_csv_numbers_round_trip_exactly(tmp_path):
    from cdpr.files import write_csv

    x = np.array([0.1, 1 / 3, np.pi * 1e-17, -2.5e300, np.inf, -np.inf, np.nan])
    write_csv(tmp_path / "x.csv", ["x [m]"], [x])
    y = _column(tmp_path / "x.csv", "x [m]")
    np.testing.assert_array_equal(y, x)


def test_terminal_progress_line():
    import io

    from cdpr.cli.demo import TerminalProgress

    buf = io.StringIO()
    p = TerminalProgress(stream=buf)
    p(0, 4, "index along the path")
    p(2, 4, "figures")
    p(4, 4, "done")
    text = buf.getvalue()
    assert text.count("\r") == 3 and text.endswith("\n")
    assert " 2/4 " in text and "figures" in text


@pytest.fixture
def small_demo(monkeypatch):
    """run_demo with two figures and coarse sampling everywhere (index, law check, forward
    simulation, time-optimal grids on the line and the circle, workspace map, the soft-cable
    run at looser tolerances, the friction study at no friction only): the pipeline's
    bookkeeping, quickly. The full settings are the module's one full run (``demo``)."""
    import cdpr.demo as demo_mod
    import cdpr.elastic
    import cdpr.simulation
    from cdpr.demo import _figures

    keep = [f for f in _figures.FIGURES if f.stem in ("fig13_accel_max_full", "fig41_tracking_tension")]
    monkeypatch.setattr(_figures, "FIGURES", tuple(keep))
    monkeypatch.setattr(demo_mod, "OPTIMAL_POINTS", 21)
    monkeypatch.setattr(demo_mod, "CURVE_POINTS", 41)
    monkeypatch.setattr(demo_mod, "MAP_RESOLUTION", 8)
    verify = cdpr.simulation.verify_law
    monkeypatch.setattr(cdpr.simulation, "verify_law", lambda *a, **k: verify(*a, **{**k, "samples": 31}))
    soft = cdpr.elastic.verify_law_elastic
    monkeypatch.setattr(cdpr.elastic, "verify_law_elastic",
                        lambda *a, **k: soft(*a, **{**k, "samples": 101, "rtol": 1e-6, "atol": 1e-8}))
    study = demo_mod.friction_study
    monkeypatch.setattr(demo_mod, "friction_study", lambda *a, **k: study(*a, **{**k, "levels": (0.0,)}))

    def run(out, **kw):
        from cdpr.demo import run_demo

        return run_demo(out, solver="fast", points=21, samples=41, **kw)

    return run


def test_force_replaces_our_files_and_keeps_the_others(tmp_path, small_demo):
    out = tmp_path / "o"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    (out / "fig13_accel_max_full.png").write_bytes(b"stale")
    calls = []
    res = small_demo(out, force=True, progress=lambda d, t, m: calls.append((d, t, m)))
    assert (out / "notes.txt").read_text() == "mine"
    assert (out / "fig13_accel_max_full.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert set(res.files) == {p.name for p in out.iterdir()} - {"notes.txt"}
    done = [d for d, _, _ in calls]
    assert done == sorted(done) and calls[-1][0] == calls[-1][1] and calls[-1][2] == "done"
    assert all(t == calls[0][1] for _, t, _ in calls)
    assert res.summary["index"]["full"]["points"] == 21


def test_same_inputs_same_figure_bytes(demo, tmp_path):
    """Reproducible files: fig. 13 drawn again here from the library's index (the demo drew it in
    a worker process) equals the demo's PNG, SVG and CSV byte for byte."""
    from types import SimpleNamespace

    import cdpr.demo as demo_mod
    from cdpr.demo import DEMO_END, DEMO_POINTS, DEMO_START
    from cdpr.demo._figures import FIGURES
    from cdpr.files import write_csv
    from cdpr.indices import index_along_path
    from cdpr.robot_file import default_robot
    from cdpr.trajectory import StraightPath

    robot = default_robot()
    full = index_along_path(robot, DEMO_START, DEMO_END, DEMO_POINTS, model="full", solver=SOLVER)
    ctx = SimpleNamespace(robot=robot, path=StraightPath(DEMO_START, DEMO_END), index={"full": full})
    stem = "fig13_accel_max_full"
    i = next(i for i, f in enumerate(FIGURES) if f.stem == stem)
    demo_mod._RENDER_CTX = ctx
    try:
        images = demo_mod._render_one(i)
    finally:
        demo_mod._RENDER_CTX = None
    for fmt in ("png", "svg"):
        assert images[fmt] == (demo["out"] / f"{stem}.{fmt}").read_bytes(), fmt
    write_csv(tmp_path / f"{stem}.csv", *FIGURES[i].data(ctx))
    assert (tmp_path / f"{stem}.csv").read_bytes() == (demo["out"] / f"{stem}.csv").read_bytes()


def test_console_script_refuses_a_non_empty_folder(tmp_path):
    """The installed entry point, as a user runs it: exit 2, one line naming the folder, no traceback."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    exe = Path(sys.executable).with_name("cdpr")
    cmd = [str(exe)] if exe.exists() else ([shutil.which("cdpr")] if shutil.which("cdpr") else None)
    if cmd is None:
        cmd = [sys.executable, "-m", "cdpr"]
    (tmp_path / "old.csv").write_text("x\n")
    proc = subprocess.run(cmd + ["demo", "--out", str(tmp_path)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert str(tmp_path) in proc.stderr and "Traceback" not in proc.stderr
    assert proc.stderr.count("\n") == 1
    assert [p.name for p in tmp_path.iterdir()] == ["old.csv"]


def test_the_demo_names_the_rule_of_every_duration_and_checks_by_the_exact_rule_too(demo):
    """Figs 30-31 keep the thesis's rule (and 31 b the hull rule); the demo also checks the law by
    the exact rule, the library's default (its duration the library's), compares the time-optimal
    motion with that one and names the rule of every duration it prints."""
    from cdpr.demo import DEMO_SAMPLES
    from cdpr.law_check import check_law
    from cdpr.robot_file import default_robot
    from cdpr.trajectory import StraightPath, make_law

    robot, path = default_robot(), StraightPath((1.5, 4.0), (4.0, 1.0))
    law = make_law("poly5", duration=1.54, length=path.length)
    exact = check_law(robot, path, law, samples=DEMO_SAMPLES, rule="exact", solver=SOLVER)
    s = demo["summary"]
    assert s["law_check"]["exact"]["min_duration"] == pytest.approx(exact.min_duration, rel=1e-9)
    assert s["law_check"]["exact"]["feasible"] is exact.feasible is True
    o = s["beyond_thesis"]["time_optimal"]
    assert o["poly5_rule"] == "exact" and o["poly5_min_duration [s]"] == pytest.approx(exact.min_duration, rel=1e-9)
    out = demo["stdout"]
    for rule in ("hull", "thesis", "exact"):
        assert f"({rule} rule)" in out, out
    assert f"the poly5 law {exact.min_duration:.4f} s, exact rule" in out
    html = (demo["out"] / "report.html").read_text()
    assert "shortest admissible duration of the poly5 law, exact rule" in html and "by the exact rule (fig. new 1)" in html
    assert "(thesis rule, as in the thesis;" in html  # fig. 30's caption says whose rule it draws


def test_beyond_the_thesis_equals_the_library(demo):
    """The two extra figures' data and key numbers are the library's results at the same settings."""
    from cdpr.demo import MAP_RESOLUTION, OPTIMAL_MARGIN, OPTIMAL_POINTS
    from cdpr.robot_file import default_robot
    from cdpr.time_optimal import time_optimal_motion
    from cdpr.trajectory import StraightPath
    from cdpr.workspace import workspace_map

    robot = default_robot()
    path = StraightPath((1.5, 4.0), (4.0, 1.0))
    solver = SOLVER or None
    opt = time_optimal_motion(robot, path, points=OPTIMAL_POINTS, margin=OPTIMAL_MARGIN, solver=solver)
    b = demo["summary"]["beyond_thesis"]
    assert b["time_optimal"]["duration [s]"] == pytest.approx(opt.duration, rel=1e-12)
    assert b["time_optimal"]["duration [s]"] < b["time_optimal"]["poly5_min_duration [s]"]
    np.testing.assert_allclose(_column(demo["out"] / "new1_time_optimal.csv", "speed [m/s]"), opt.speed, rtol=1e-12)
    wmap = workspace_map(robot, path.direction, resolution=MAP_RESOLUTION, solver=solver)
    got = _column(demo["out"] / "new2_workspace_map.csv", "accel_max [m/s^2]")
    np.testing.assert_allclose(got, wmap.grid("accel_max").ravel(), rtol=1e-12)
    assert b["workspace_map"]["share_accel_max_at_least_2 [-]"] == pytest.approx(wmap.share_at_least("accel_max", 2.0))
    html = (demo["out"] / "report.html").read_text()
    assert "time-optimal rest-to-rest duration" in html and "new2_workspace_map" in html


def test_curved_path_and_soft_cables_pages(demo):
    """The circle page: the index along the circle is the library's, and the time-optimal motion's
    torques simulated forward follow it within the limits; the soft-cable page's vibration
    frequency is one the stiffness predicts (within 15 %: the pose and tensions change along the law)."""
    from cdpr.demo import CURVE_POINTS, circle_path
    from cdpr.indices import index_along_path
    from cdpr.robot_file import default_robot

    robot = default_robot()
    idx = index_along_path(robot, circle_path(robot), points=CURVE_POINTS, solver=SOLVER or None)
    np.testing.assert_allclose(_column(demo["out"] / "new3_circle_index.csv", "a_max [m/s^2]"), idx.accel_max,
                               rtol=1e-12)
    c = demo["summary"]["beyond_thesis"]["circle"]
    assert c["time_optimal_status"] == "ok" and c["simulation_status"] == "ok"
    assert c["simulation_max_position_error [m]"] < 1e-6
    lo, hi = c["simulation_tensions [N]"]
    assert lo >= robot.tension_min.min() - 1e-9 and hi <= robot.tension_max.max() + 1e-9
    soft = demo["summary"]["beyond_thesis"]["soft_cables"]
    assert soft["simulated_frequency [Hz]"] == pytest.approx(soft["predicted_frequency [Hz]"], rel=0.15)


def test_soft_cable_page_without_admissible_torques_is_a_note():
    """When the rigid model has no torques for the law (a heavier platform), the soft-cable page
    says why it was not run instead of ending the demo (the README's session runs the demo with
    platform.mass=0.1)."""
    from types import SimpleNamespace

    from matplotlib.figure import Figure

    from cdpr.demo._figures import FIGURES

    spec = next(f for f in FIGURES if f.stem == "new5_soft_cables")
    ctx = SimpleNamespace(soft="law: no admissible tensions at t = 0.2 s (status infeasible)", soft_stiffness=300.0)
    fig = Figure()
    spec.draw(ctx, fig)
    assert "not run: law: no admissible tensions" in fig.axes[0].texts[0].get_text()
    headers, cols = spec.data(ctx)
    assert headers[:2] == ["t [s]", "position error [m]"] and all(len(c) == 0 for c in cols)


def _fig13_context():
    from types import SimpleNamespace

    from cdpr.demo import DEMO_END, DEMO_POINTS, DEMO_START
    from cdpr.indices import index_along_path
    from cdpr.robot_file import default_robot
    from cdpr.trajectory import StraightPath

    robot = default_robot()
    full = index_along_path(robot, DEMO_START, DEMO_END, DEMO_POINTS, model="full", solver=SOLVER)
    return SimpleNamespace(robot=robot, path=StraightPath(DEMO_START, DEMO_END), index={"full": full})


def test_each_figure_laid_out_once_and_both_files_share_that_layout(monkeypatch):
    """No redundant rendering: one constrained-layout pass and two draws per figure (the raster at
    the PNG's resolution, then the SVG on the layout it left; two savefig calls lay the figure out
    twice and draw it four times). The PNG is what savefig writes, byte for byte, and the SVG's
    axes lie where the PNG's do (savefig's own SVG layout, from the vector renderer's text
    metrics, puts them a few tenths of a point elsewhere)."""
    import re

    from matplotlib.figure import Figure
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    import cdpr.demo as demo_mod
    from cdpr.demo._figures import FIGURES
    from cdpr.plotting import STYLE

    ctx = _fig13_context()
    i = next(i for i, f in enumerate(FIGURES) if f.stem == "fig13_accel_max_full")
    calls = {"layout": 0, "draw": 0}
    execute, draw = ConstrainedLayoutEngine.execute, Figure.draw

    def counted_execute(self, fig):
        calls["layout"] += 1
        return execute(self, fig)

    def counted_draw(self, renderer):
        calls["draw"] += 1
        return draw(self, renderer)

    monkeypatch.setattr(ConstrainedLayoutEngine, "execute", counted_execute)
    monkeypatch.setattr(Figure, "draw", counted_draw)
    monkeypatch.setattr(demo_mod, "_RENDER_CTX", ctx)
    images = demo_mod._render_one(i)
    assert calls == {"layout": 1, "draw": 2}
    monkeypatch.undo()

    # the reference: the same figure saved by savefig as PNG (its layout computed at 160 dpi)
    with matplotlib.rc_context({**STYLE, "savefig.bbox": "standard"}):
        fig = Figure(figsize=FIGURES[i].size, layout="constrained")
        FIGURES[i].draw(ctx, fig)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", metadata={"Software": None})
    assert images["png"] == buf.getvalue()
    x0, y0, x1, y1 = fig.axes[0].get_position().extents
    w, h = (72.0 * np.asarray(FIGURES[i].size)).tolist()  # SVG user units: points, y downwards
    svg = images["svg"].decode()
    m = re.search(r'<g id="axes_1">\s*<g id="patch_\d+">\s*<path d="M ([-\d.]+) ([-\d.]+)\s+L ([-\d.]+) ([-\d.]+)', svg)
    left, bottom, right = (float(m.group(k)) for k in (1, 2, 3))
    np.testing.assert_allclose([left, bottom, right], [x0 * w, h - y0 * h, x1 * w], rtol=0, atol=2e-6)


def test_figures_drawn_in_parallel_equal_the_serial_ones(tmp_path, small_demo, monkeypatch):
    """The pool of drawing processes and the serial path write the same files: the same names,
    the same CSV, PNG and SVG bytes, the same summary but for its timings. The pool is forked
    before the circle, the soft cables and the friction study are computed (the figures on the
    results before them are drawn meanwhile); the figures on those results get them with the job."""
    import multiprocessing

    import cdpr.demo as demo_mod
    from cdpr.demo import _figures

    keep = ("fig13_accel_max_full", "fig41_tracking_tension", "new4_circle_time_optimal", "new5_soft_cables",
            "new6_friction")
    monkeypatch.setattr(_figures, "FIGURES", tuple(f for f in _figures._build() if f.stem in keep))
    assert [f.late for f in _figures.FIGURES] == [(), (), ("curve",), ("soft",), ("friction",)]
    events = []
    get_context = multiprocessing.get_context
    monkeypatch.setattr(multiprocessing, "get_context", lambda method=None: (events.append(method), get_context(method))[1])
    curved = demo_mod._curved
    monkeypatch.setattr(demo_mod, "_curved", lambda *a: (events.append("circle"), curved(*a))[1])
    runs = {}
    for workers in (1, 2):
        monkeypatch.setattr(demo_mod, "FIGURE_WORKERS", workers)
        runs[workers] = small_demo(tmp_path / f"w{workers}")
    if "fork" not in multiprocessing.get_all_start_methods():
        pytest.skip("no fork on this platform: the figures are drawn in-process")
    assert events == ["circle", "fork", "circle"], "serial: no pool; two workers: forked before the circle"
    a, b = tmp_path / "w1", tmp_path / "w2"
    assert runs[1].files == runs[2].files == sorted(p.name for p in a.iterdir()) == sorted(p.name for p in b.iterdir())
    for name in runs[1].files:
        if name.endswith((".csv", ".png", ".svg")):
            assert (a / name).read_bytes() == (b / name).read_bytes(), name
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    sa.pop("timings"), sb.pop("timings")
    assert sa == sb


def test_a_failure_while_the_pool_draws_leaves_no_workers(tmp_path, small_demo, monkeypatch):
    """The computation fails after the pool was forked (in the friction study): the error comes
    through, the workers are ended and matplotlib's math-text parser is as it was."""
    import multiprocessing

    from matplotlib import mathtext

    import cdpr.demo as demo_mod

    parse = mathtext.MathTextParser.__dict__.get("_parse_cached")
    monkeypatch.setattr(demo_mod, "FIGURE_WORKERS", 2)

    def broken(*a, **k):
        assert multiprocessing.active_children(), "the pool draws while the study runs"
        raise RuntimeError("friction study failed")

    monkeypatch.setattr(demo_mod, "friction_study", broken)
    with pytest.raises(RuntimeError, match="friction study failed"):
        small_demo(tmp_path / "o")
    assert not multiprocessing.active_children()
    assert mathtext.MathTextParser.__dict__.get("_parse_cached") is parse
    assert demo_mod._JOBS is None and demo_mod._RENDER_CTX is None
