"""Examples are tests: each script in examples/ runs headless, writes its figures where told, and
prints the numbers it is for, which are checked here against an independent computation (the
reference LP backend at a few points, closed forms of the kinematics, the robot file itself).

The scripts run in this process (``runpy``, as ``__main__``, with their argument and a fresh
working directory), so their results can be read back; one runs as a separate script with no
argument and no display.
"""

from __future__ import annotations

import os
import re
import runpy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("[0-9][0-9]_*.py"))
VENV_PY = ROOT / ".venv" / "bin" / "python"
PYTHON = str(VENV_PY) if VENV_PY.exists() else sys.executable
START, END = np.array([1.5, 4.0]), np.array([4.0, 1.0])
NUM = r"([-+]?\d+(?:\.\d*)?(?:e[-+]?\d+)?)"


def test_the_numbered_examples_are_there():
    names = [p.name for p in EXAMPLES]
    assert names == ["01_load_and_validate.py", "02_index_along_path.py", "03_check_law.py", "04_torques.py",
                     "05_simulate.py", "06_spatial_8_cables.py", "07_workspace_map.py", "08_time_optimal.py",
                     "09_curved_path.py", "10_rotating_platform.py"]
    assert (ROOT / "examples" / "robots" / "spatial_8_cables.yaml").is_file()


def run_example(name, tmp_path, monkeypatch, capsys, solver=None):
    """Run ``examples/<name>`` as ``__main__`` with ``tmp_path/out`` as its argument; return its
    globals, its stdout and the figures it wrote (checked to be pictures). ``solver`` is put in
    ``$CDPR_SOLVER``; by default it is unset, as a user runs the examples (the library's default
    backend, which is also the quickest: its inverse dynamics along a law warm-start each LP
    from the last one, which naming the backend turns off)."""
    import matplotlib.pyplot as plt
    from matplotlib.image import imread

    out, cwd = tmp_path / "out", tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    monkeypatch.setattr(sys, "argv", [str(ROOT / "examples" / name), str(out)])
    if solver is None:
        monkeypatch.delenv("CDPR_SOLVER", raising=False)
    else:
        monkeypatch.setenv("CDPR_SOLVER", solver)
    g = runpy.run_path(str(ROOT / "examples" / name), run_name="__main__")
    plt.close("all")
    text = capsys.readouterr().out
    assert f"figures in {out}" in text
    pngs = {p.name: p for p in sorted(out.glob("*.png"))}
    assert pngs, f"{name} wrote no figure into {out}"
    for p in pngs.values():
        img = imread(p)
        assert img.ndim == 3 and min(img.shape[:2]) >= 200, (p.name, img.shape)
        assert float(np.mean(img[..., :3].mean(axis=2) < 0.8)) > 0.002, f"{p.name} has no ink"
    assert list(cwd.iterdir()) == [], f"{name} wrote into the working directory"
    return g, text, pngs


def grab(pattern, text):
    """The numbers of the first match of ``pattern`` (``NUM`` marks each) in ``text``: a float
    for one, a list for several."""
    m = re.search(pattern, text)
    assert m, f"no line matching {pattern!r} in:\n{text}"
    vals = [float(v) for v in m.groups()]
    return vals[0] if len(vals) == 1 else vals


def _u(robot, p):
    """Unit vectors from a point platform at ``p`` towards the anchors, shape (m, d), and lengths."""
    r = robot.anchors - np.asarray(p)
    length = np.linalg.norm(r, axis=1)
    return r / length[:, None], length


# ------------------------------------------------------------------------------------------------
def test_01_load_and_validate(tmp_path, monkeypatch, capsys):
    import yaml

    g, text, pngs = run_example("01_load_and_validate.py", tmp_path, monkeypatch, capsys)
    data = yaml.safe_load((ROOT / "src" / "cdpr" / "data" / "thesis_planar4.yaml").read_text())
    dflt = data["defaults"]
    mass, radius, tmin, tmax, cmax = grab(
        rf"mass {NUM} kg, drum radius {NUM} m, tension {NUM}\.\.{NUM} N, torque limit {NUM} N m", text)
    assert (mass, radius, tmin, tmax, cmax) == (data["platform"]["mass"], dflt["drum_radius"], dflt["tension_min"],
                                               dflt["tension_max"], dflt["torque_max"])
    anchors = [c["anchor"] for c in data["cables"]]
    assert f"anchors [m]: {[[float(v) for v in a] for a in anchors]}" in text
    # S at (1.5, 4) m: columns u_i, the unit vectors towards the anchors (point platform)
    block = text.split("structure matrix S at (1.5, 4) m:")[1].split("overrides")[0]
    S = np.array([float(v) for v in re.findall(NUM, block)]).reshape(2, 4)
    u, _ = _u(g["robot"], [1.5, 4.0])
    np.testing.assert_allclose(S, u.T, atol=5e-5)
    assert grab(rf"overrides: mass {NUM} kg", text) == 0.2
    assert "torque limit [0.5, 0.5, 0.5, 0.5] N m" in text and "replace(): 0.05 kg" in text
    refused = next(ln for ln in text.splitlines() if ln.startswith("refused:"))
    assert "platform.mass" in refused and "-1" in refused and "kg" in refused
    assert "wrench closure at the centre: True" in text
    assert set(pngs) == {"01_robot.png", "01_spatial_robot.png"}


def test_02_index_along_path(tmp_path, monkeypatch, capsys):
    from cdpr.indices import guaranteed_acceleration

    g, text, pngs = run_example("02_index_along_path.py", tmp_path, monkeypatch, capsys, solver="fast")
    full, simp, robot = g["full"], g["simplified"], g["robot"]
    assert grab(rf"path length {NUM} m", text) == pytest.approx(np.hypot(2.5, 3.0), abs=5e-5)
    lo, hi = grab(rf"a_max: {NUM} \.\. {NUM} m/s\^2", text)
    assert (lo, hi) == pytest.approx((np.min(full.accel_max), np.max(full.accel_max)), abs=5e-5)
    # The index at the extremes and a few other points of the path, from the reference backend
    # point by point: the printed range is the library's.
    i = np.unique([0, 25, 50, 100, int(np.argmin(full.accel_max)), int(np.argmax(full.accel_max))])
    d = END - START
    P = START + full.s[i, None] * d / np.linalg.norm(d)
    ref = guaranteed_acceleration(robot, P, d, solver="reference")
    np.testing.assert_allclose(full.accel_max[i], ref.accel_max, rtol=1e-9)
    np.testing.assert_allclose(full.accel_min[i], ref.accel_min, rtol=1e-9)
    np.testing.assert_allclose(full.speed_max_accel[i], ref.speed_max_accel, rtol=1e-6)
    # the two models agree to rounding, as printed
    da, dv = grab(rf"full - simplified: {NUM} m/s\^2, {NUM} m/s", text)
    assert da < 1e-9 and dv < 1e-6
    assert da == pytest.approx(np.max(np.abs(full.accel_max - simp.accel_max)), rel=0.01, abs=1e-17)
    one = grab(rf"at the centre along \+x: a_max = {NUM} m/s\^2", text)
    assert one == pytest.approx(guaranteed_acceleration(robot, [2.5, 2.5], [1.0, 0.0], solver="reference").accel_max[0],
                                abs=5e-5)
    assert set(pngs) == {"02_fig13_accel_max.png", "02_fig15_speed_accel.png", "02_fig14_tension.png",
                         "02_fig25_difference.png", "02_accel_decel.png"}


def test_03_check_law(tmp_path, monkeypatch, capsys):
    from cdpr.law_check import check_law

    g, text, pngs = run_example("03_check_law.py", tmp_path, monkeypatch, capsys)
    robot, path, law = g["robot"], g["path"], g["law"]
    assert grab(rf"poly5: {NUM} s over {NUM} m", text) == [1.54, pytest.approx(path.length, abs=5e-5)]
    exact = grab(rf"exact rule: feasible=True, shortest admissible duration {NUM} s", text)
    hull = grab(rf"hull rule: feasible=True, shortest guaranteed duration {NUM} s", text)
    thesis = grab(rf"thesis rule: feasible=True, shortest guaranteed duration {NUM} s", text)
    assert 1.50 < hull < 1.54 and 1.50 < thesis < 1.54 and 1.50 < exact < 1.54
    # the shortest duration is what it says: a little longer passes the check, a little shorter fails
    for rule, T in (("hull", hull), ("exact", exact)):
        assert check_law(robot, path, law.scaled(duration=T * 1.002), samples=201, solver="fast", rule=rule).feasible
        assert not check_law(robot, path, law.scaled(duration=T * 0.998), samples=201, solver="fast", rule=rule).feasible
    assert "1.4 s (exact rule): feasible=False, first violation: {" in text
    assert g["res_fast"].first_violation is not None and not g["res_fast"].feasible
    trap = grab(rf"trapezoid 2.0 s \(exact rule\): feasible=True, shortest admissible duration {NUM} s", text)
    assert trap == pytest.approx(g["res_trap"].min_duration, abs=5e-5) and trap < 2.0
    assert set(pngs) == {"03_fig30_accel.png", "03_fig31_speed.png", "03_fig29_law.png", "03_too_fast.png"}


def test_04_torques(tmp_path, monkeypatch, capsys):
    g, text, pngs = run_example("04_torques.py", tmp_path, monkeypatch, capsys)
    robot, th, poses, twists, accels = g["robot"], g["thesis"], g["poses"], g["twists"], g["accels"]
    assert robot.gravity is None or not np.any(robot.gravity)
    # Independent of the LP: the tensions balance the platform's inertia, S tau = m a ...
    for k in range(0, len(poses), 7):
        u, length = _u(robot, poses[k])
        np.testing.assert_allclose(u.T @ th.tension[k], robot.mass * accels[k], atol=1e-9)
        # ... and the torques follow the drum equation with alpha = -l_ddot / r, l_ddot in closed form
        v, a = twists[k], accels[k]
        uv = u @ v
        l_ddot = -(u @ a) + (v @ v - uv**2) / length
        alpha = -l_ddot / robot.drum_radius
        np.testing.assert_allclose(th.torque[k], robot.drum_radius * th.tension[k] + robot.drum_inertia * alpha,
                                   atol=1e-9)
    assert np.all(np.abs(th.torque) <= robot.torque_max * (1 + 1e-9))
    assert np.all(th.tension >= robot.tension_min - 1e-9) and np.all(th.tension <= robot.tension_max + 1e-9)
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("thesis:"))
    ok, big = grab(rf"{NUM} % samples ok, largest \|torque\| {NUM} N m", line)
    assert ok == 100.0 and big == pytest.approx(np.max(np.abs(th.torque)), abs=5e-5)
    assert grab(rf"drum equation residual {NUM} N m", text) < 1e-12
    bad = grab(rf"mass 0.12 kg: {NUM} of 155 samples have no tensions", text)
    assert bad == np.count_nonzero(~g["h"].ok) and bad > 0
    assert set(pngs) == {"04_fig32_torques.png", "04_tensions.png"}


def test_05_simulate(tmp_path, monkeypatch, capsys):
    g, text, pngs = run_example("05_simulate.py", tmp_path, monkeypatch, capsys)
    robot, v, sim = g["robot"], g["v"], g["sim"]
    assert text.startswith("status ok")
    pos, spd, acc, ten = grab(rf"position {NUM} m, speed {NUM} m/s, acceleration {NUM} m/s\^2, tension {NUM} N", text)
    assert pos < 1e-8 and spd < 1e-8 and acc < 1e-7 and ten < 1e-8
    assert pos == pytest.approx(v.max_position_error, rel=0.01)
    # the obtained motion ends where the path does, at rest, every tension inside the limits
    np.testing.assert_allclose(v.obtained_position[-1], END, atol=1e-8)
    assert abs(v.obtained_speed[-1]) < 1e-7
    lo, hi = grab(rf"tensions carried: {NUM} \.\. {NUM} N", text)
    assert lo >= 0.1 - 1e-9 and hi <= 0.5 + 1e-9
    np.testing.assert_allclose([lo, hi], [v.obtained_tension.min(), v.obtained_tension.max()], atol=5e-7)
    # the reversing motor: cable 1 reaches its least tension, then goes slack, the platform
    # pulled away from its anchor
    assert [e["kind"] for e in sim.events if e["cable"] == "1"] == ["tension_min", "slack"], sim.events
    slack = [e for e in sim.events if e["kind"] == "slack"]
    assert [e["cable"] for e in slack] == ["1"]
    for e in sim.events:
        assert f"('{e['kind']}', '{e['cable']}', {round(e['time'], 4)})" in text
    # the run stops there, cable 1's tension down to zero, the other three still pulling
    assert sim.status == "slack" and sim.time[-1] == pytest.approx(slack[0]["time"], abs=1e-9)
    assert abs(sim.tension[-1, 0]) <= 1e-9 and np.all(sim.tension[-1, 1:] > 0.1)
    _, l_start = _u(robot, sim.pose[0, :2])
    _, l_end = _u(robot, sim.pose[-1, :2])
    assert l_end[0] > l_start[0]
    assert set(pngs) == {"05_fig34_accel.png", "05_fig35_accel_difference.png", "05_fig41_tensions.png",
                         "05_fig40_path.png", "05_slack.png"}


def test_06_spatial_8_cables(tmp_path, monkeypatch, capsys):
    import cdpr

    g, text, pngs = run_example("06_spatial_8_cables.py", tmp_path, monkeypatch, capsys)
    robot, centre = g["robot"], g["centre"]
    assert robot.m == 8 and robot.n == 6
    for name, d in g["directions"].items():
        a_max, v_a, a_min, v_d = grab(
            rf"{re.escape(name)}: a_max +{NUM} m/s\^2 up to +{NUM} m/s, a_min +{NUM} m/s\^2 up to +{NUM} m/s", text)
        ref = cdpr.guaranteed_acceleration(robot, centre, d, solver="reference")
        assert ref.status[0] == "ok"
        np.testing.assert_allclose([a_max, a_min], [ref.accel_max[0], ref.accel_min[0]], atol=5e-4)
        np.testing.assert_allclose([v_a, v_d], [ref.speed_max_accel[0], ref.speed_max_decel[0]], atol=5e-4)
    mf, ga = grab(rf"max-force index {NUM} m/s\^2, guaranteed \(with drum inertia\) {NUM} m/s\^2", text)
    ref = cdpr.max_force(robot, centre, [1, 0, 0], solver="reference")
    assert mf == pytest.approx(ref.acceleration[0], abs=5e-4) and mf > ga
    lo, hi = grab(rf"along the path: statuses .*, a_max {NUM} \.\. {NUM} m/s\^2", text)
    res = g["res"]
    assert (lo, hi) == (pytest.approx(np.nanmin(res.accel_max), abs=5e-4), pytest.approx(np.nanmax(res.accel_max), abs=5e-4))
    assert lo < hi
    # the path's points, from the reference backend one by one: the printed range is the index's
    a, b = np.array([-1.2, -0.6, 0.7]), np.array([1.2, 0.6, 1.3])
    k = np.array([0, 20, 40, int(np.nanargmin(res.accel_max)), int(np.nanargmax(res.accel_max))])
    ref = cdpr.guaranteed_acceleration(robot, a + (b - a) * (res.s[k, None] / np.linalg.norm(b - a)), b - a,
                                       solver="reference")
    np.testing.assert_allclose(res.accel_max[k], ref.accel_max, rtol=1e-9)
    assert set(pngs) == {"06_spatial_robot.png", "06_spatial_index.png"}


def test_07_workspace_map(tmp_path, monkeypatch, capsys):
    import cdpr

    g, text, pngs = run_example("07_workspace_map.py", tmp_path, monkeypatch, capsys)
    robot, one, worst, d = g["robot"], g["one"], g["worst"], g["d"]
    a = one.grid("accel_max")
    assert a.shape == (60, 60)
    lo, hi, cells = grab(rf"a_max from {NUM} to {NUM} m/s\^2 over {NUM} cells", text)
    assert (lo, hi, cells) == (pytest.approx(np.nanmin(a), abs=5e-4), pytest.approx(np.nanmax(a), abs=5e-4), 3600)
    share = grab(rf"a_max >= 2 m/s\^2 on {NUM} % of the frame", text)
    assert share == pytest.approx(100 * np.mean(np.nan_to_num(a, nan=-np.inf) >= 2.0), abs=0.05)
    # cells are the index at their centres, by the reference backend, one direction and the worst
    # of the 16 (the least a_max over the directions)
    rng = np.random.default_rng(7)
    rc = [(int(np.nanargmin(a)) // 60, int(np.nanargmin(a)) % 60)] + [tuple(rng.integers(0, 60, 2)) for _ in range(3)]
    P = np.array([[one.x[c], one.y[r]] for r, c in rc])
    ref = cdpr.guaranteed_acceleration(robot, P, d, solver="reference")
    np.testing.assert_allclose([a[r, c] for r, c in rc], ref.accel_max, rtol=1e-9)
    w = worst.grid("accel_worst")
    assert worst.directions.shape == (16, 2)
    per_dir = np.array([cdpr.guaranteed_acceleration(robot, P[1:3], dk, solver="reference").accel_max
                        for dk in worst.directions])
    np.testing.assert_allclose([w[r, c] for r, c in rc[1:3]], per_dir.min(axis=0), rtol=1e-9)
    every = grab(rf"2 m/s\^2 guaranteed in every direction on {NUM} %", text)
    assert every == pytest.approx(100 * np.mean(np.nan_to_num(w, nan=-np.inf) >= 2.0), abs=0.05)
    assert every < share
    assert set(pngs) == {"map_accel_max.png", "map_speed_max_accel.png", "map_accel_worst.png"}


def test_08_time_optimal(tmp_path, monkeypatch, capsys):
    g, text, pngs = run_example("08_time_optimal.py", tmp_path, monkeypatch, capsys)
    robot, motion, limited = g["robot"], g["motion"], g["limited"]
    t_opt, v_peak, t_poly5 = grab(rf"time-optimal: {NUM} s, peak speed {NUM} m/s; poly5 at best {NUM} s \(exact rule\)", text)
    assert t_opt == pytest.approx(motion.duration, abs=5e-5) and t_opt < t_poly5 < 1.54
    for m in (motion, limited):
        # The duration from the phase plane: constant path acceleration between grid points, so
        # each step takes 2 ds / (v_i + v_i+1), independently of how the library timed it.
        s, v = m.s, m.speed
        assert v[0] == 0 and v[-1] == 0 and np.all(v[1:-1] > 0)
        np.testing.assert_allclose(np.sum(2 * np.diff(s) / (v[:-1] + v[1:])), m.duration, rtol=1e-9)
    assert "forward simulation: ok" in text
    # with motors limited to 20 rad/s: every drum within 20 rad/s along the motion (l_dot = -u.p' sd,
    # drum speed = |l_dot| / r), the limit reached, the motion slower
    t_lim = grab(rf"with motors limited to 20 rad/s: {NUM} s", text)
    assert t_lim == pytest.approx(limited.duration, abs=5e-5) and t_lim > t_opt
    tangent = (END - START) / np.linalg.norm(END - START)
    drum = np.array([np.abs(_u(robot, p)[0] @ tangent) * sd for p, sd in zip(limited.positions, limited.speed)])
    drum /= robot.drum_radius
    assert drum.max() <= 20.0 * (1 + 1e-6) and drum.max() >= 20.0 * 0.999
    assert set(pngs) == {"time_optimal.png", "time_optimal_20rads.png", "time_optimal_history.png"}


def test_09_curved_path(tmp_path, monkeypatch, capsys):
    g, text, pngs = run_example("09_curved_path.py", tmp_path, monkeypatch, capsys)
    robot, path, res, smp, v = g["robot"], g["path"], g["res"], g["smp"], g["v"]
    # the net cable force towards the centre from the unit vectors in closed form: m v^2 / R
    inward = [(_u(robot, p)[0].T @ t) @ (path.center - p) / path.radius for p, t in zip(smp.position, res.tension)]
    np.testing.assert_allclose(inward, robot.mass * v**2 / path.radius, rtol=1e-9)
    lo, hi, mv2r = grab(rf"net cable force towards the centre {NUM} \.\. {NUM} N, m v\^2 / R = {NUM} N", text)
    assert mv2r == pytest.approx(robot.mass * v**2 / path.radius, abs=5e-10) and lo <= mv2r + 1e-9 <= hi + 2e-9
    # the shortest duration: feasible there, not 2 ms below
    T_min = grab(rf"within the limits \(301 samples\): {NUM} s", text)
    assert g["feasible"](T_min) and not g["feasible"](T_min - 2e-3)
    # the simulated platform stays on the arc
    ver = g["ver"]
    radius = np.linalg.norm(ver.obtained_position - path.center, axis=1)
    assert np.max(np.abs(radius - path.radius)) < 1e-6
    r_lo, r_hi = grab(rf"distance from the centre {NUM} \.\. {NUM} m", text)
    assert (r_lo, r_hi) == (pytest.approx(radius.min(), abs=1e-9), pytest.approx(radius.max(), abs=1e-9))
    assert set(pngs) == {"09_arc_path.png", "09_arc_tensions.png", "09_arc_speed.png"}


def test_10_rotating_platform(tmp_path, monkeypatch, capsys):
    g, text, pngs = run_example("10_rotating_platform.py", tmp_path, monkeypatch, capsys)
    ver, ver2, line, corner = g["ver"], g["ver2"], g["line"], g["corner"]
    # the line: from (1.4, 1.6) to (2.6, 2.4) m, the bar turning from -0.4 to 0.5 rad
    length, turned = grab(rf"line {NUM} m, turning {NUM} rad", text)
    assert length == pytest.approx(np.hypot(1.2, 0.8), abs=5e-5) and turned == pytest.approx(0.9, abs=1e-6)
    np.testing.assert_allclose(ver.obtained_position[-1], [2.6, 2.4], atol=1e-6)
    np.testing.assert_allclose(ver.obtained_orientation[[0, -1], 0], [-0.4, 0.5], atol=1e-6)
    # the corner: two pieces filling the 2 s, at rest at the corner (2.0, 2.4) m
    pieces = [float(v) for v in re.findall(rf"{NUM} s", text.split("pieces of")[1].split("(peak")[0])]
    assert len(pieces) == 2 and sum(pieces) == pytest.approx(2.0, abs=1e-4)
    s_stop, v_stop = grab(rf"s = {NUM} m, path speed {NUM} m/s", text)
    assert s_stop == pytest.approx(np.hypot(0.6, 0.8), abs=5e-5) and abs(v_stop) < 1e-9
    k = int(np.argmin(np.abs(ver2.time - g["law2"].starts[1])))
    np.testing.assert_allclose(ver2.obtained_position[k], [2.0, 2.4], atol=1e-3)
    np.testing.assert_allclose(ver2.obtained_position[-1], [2.6, 1.8], atol=1e-6)
    assert set(pngs) == {"10_rotating_platform.png", "10_line_tensions.png", "10_corner_speed.png"}


def test_example_runs_as_a_script_with_no_argument_and_no_display(tmp_path):
    """As a user runs it: a separate interpreter, no display, no argument (the folder from the
    environment), nothing written into the working directory."""
    out = tmp_path / "env-out"
    env = dict(os.environ, MPLBACKEND="Agg", CDPR_EXAMPLES_OUT=str(out))
    env.pop("DISPLAY", None)
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    proc = subprocess.run([PYTHON, str(ROOT / "examples" / "01_load_and_validate.py")], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    assert sorted(p.name for p in out.iterdir()) == ["01_robot.png", "01_spatial_robot.png"]
    assert list(cwd.iterdir()) == []
