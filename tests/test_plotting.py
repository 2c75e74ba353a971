"""cdpr.plotting: every function returns its Axes (or Figure), labels every axis with a unit, draws
the limits and names the cables, plots the numbers it was given, and leaves matplotlib's global
state alone."""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import cdpr.plotting as P  # noqa: E402

SOLVER = "fast"
UNIT = re.compile(r"\[[^\]]+\]")


@pytest.fixture(scope="module")
def case():
    from cdpr.indices import index_along_path
    from cdpr.law_check import check_law
    from cdpr.robot_file import default_robot
    from cdpr.simulation import verify_law
    from cdpr.trajectory import StraightPath, make_law

    robot = default_robot()
    path = StraightPath([1.5, 4.0], [4.0, 1.0])
    law = make_law("poly5", duration=1.54, length=path.length)
    full = index_along_path(robot, path.start, path.end, 41, model="full", solver=SOLVER)
    simp = index_along_path(robot, path.start, path.end, 41, model="simplified", solver=SOLVER)
    check = check_law(robot, path, law, samples=61, rule="thesis", solver=SOLVER)
    ver = verify_law(robot, path, law, samples=41, solver=SOLVER)
    return {"robot": robot, "path": path, "law": law, "full": full, "simp": simp, "check": check, "ver": ver}


def _ax():
    return Figure().add_subplot()


def _labelled(ax):
    assert UNIT.search(ax.get_xlabel()), f"x label without unit: {ax.get_xlabel()!r}"
    assert UNIT.search(ax.get_ylabel()), f"y label without unit: {ax.get_ylabel()!r}"


def _legend_texts(ax):
    leg = ax.get_legend()
    return [t.get_text() for t in leg.get_texts()] if leg is not None else []


def _hlines(ax):
    """y values of horizontal lines (limits)."""
    out = []
    for line in ax.lines:
        y = np.asarray(line.get_ydata(), float)
        if y.size >= 2 and np.all(y == y[0]):
            out.append(float(y[0]))
    return out


def test_import_is_lazy():
    code = "import sys, cdpr.plotting, cdpr.demo; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_no_global_state_change(case):
    before = dict(matplotlib.rcParams)
    P.plot_index(case["full"], ax=_ax(), which="tension_accel")
    after = dict(matplotlib.rcParams)
    assert before == after


def test_plot_robot(case):
    robot = case["robot"]
    ax = P.plot_robot(robot, path=case["path"], ax=_ax(), annotate=False)
    assert isinstance(ax, Axes)
    _labelled(ax)
    assert len(ax.lines) == 1 + robot.m + 1 + 1  # frame, cables, platform, path
    texts = _legend_texts(ax)
    for name in robot.cable_names:
        assert f"cable {name}" in texts
    # cables end at the pose (the path start)
    for i in range(robot.m):
        xy = np.column_stack(ax.lines[1 + i].get_data())
        np.testing.assert_allclose(xy[0], robot.anchors[i])
        np.testing.assert_allclose(xy[1], case["path"].start)


def test_plot_robot_spatial():
    from pathlib import Path

    import cdpr

    robot = cdpr.load_robot(Path(__file__).resolve().parents[1] / "examples" / "robots" / "spatial_8_cables.yaml")
    ax = Figure().add_subplot(projection="3d")
    out = P.plot_robot(robot, ax=ax)
    assert out is ax
    assert UNIT.search(ax.get_zlabel())
    assert len(ax.lines) == 1 + robot.m + 1
    # each cable runs from its anchor to its attachment point on the platform, drawn at the
    # frame's centre without rotation: B_i = centre + b_i
    centre = 0.5 * (robot.frame_min + robot.frame_max)
    for i in range(robot.m):
        xyz = np.column_stack(ax.lines[1 + i].get_data_3d())
        np.testing.assert_allclose(xyz[0], robot.anchors[i])
        np.testing.assert_allclose(xyz[-1], centre + robot.attachments[i], atol=1e-12)


@pytest.mark.parametrize("which,lines", [
    ("accel", 2), ("decel", 2), ("speed_accel", 2), ("speed_decel", 2),
    ("tension_accel", 4 + 2), ("tension_decel", 4 + 2), ("torque_accel", 4 + 2), ("torque_decel", 4 + 2),
])
def test_plot_index(case, which, lines):
    res = case["full"]
    ax = P.plot_index(res, ax=_ax(), which=which)
    assert isinstance(ax, Axes)
    _labelled(ax)
    assert len(ax.lines) == lines
    if which.startswith("tension"):
        assert sorted(_hlines(ax)) == [0.1, 0.5]
        assert all(f"cable {n}" in _legend_texts(ax) for n in case["robot"].cable_names)
    if which.startswith("torque"):
        assert sorted(_hlines(ax)) == [-0.3, 0.3]
    # the curves are the result's numbers against s, one per cable for tensions and torques
    # (inf, an unbounded speed, drawn as a gap)
    for line, y in zip(ax.lines, _index_curves(res, which)):
        np.testing.assert_array_equal(line.get_xdata(), res.s)
        np.testing.assert_array_equal(line.get_ydata(), np.where(np.isfinite(y), y, np.nan))
    if which.startswith("speed"):  # the range's lower end, 0 m/s
        np.testing.assert_array_equal(ax.lines[1].get_ydata(), np.zeros_like(res.s))
    if which.startswith(("tension", "torque")):  # what is drawn lies within the limits drawn
        drawn = np.column_stack([ln.get_ydata() for ln in ax.lines[:4]])
        lo, hi = (0.1, 0.5) if which.startswith("tension") else (-0.3, 0.3)
        assert np.nanmin(drawn) >= lo - 1e-9 and np.nanmax(drawn) <= hi + 1e-9


def _index_curves(res, which):
    """The arrays plot_index(which=...) draws first, from the result's fields."""
    if which in ("accel", "decel"):
        return [res.accel_max if which == "accel" else res.accel_min]
    if which.startswith("speed"):
        return [res.speed_max_accel if which == "speed_accel" else res.speed_max_decel]
    opt = res.accel if which.endswith("_accel") else res.decel
    data = opt.tension if which.startswith("tension") else opt.torque
    return list(data.T)


def test_plot_index_reversals_mark_cables(case):
    ax = P.plot_index(case["full"], ax=_ax(), which="accel", reversals=True)
    marks = [ln for ln in ax.lines if ln.get_gid() == "reversal"]
    aligned = [ln for ln in ax.lines if ln.get_gid() == "alignment"]
    # the path crosses the diagonal from anchor 1 to anchor 3 at (2.6364, 2.6364) m: x = y on the line
    start, d = case["path"].start, case["path"].direction
    k = (start[1] - start[0]) / (d[0] - d[1])
    assert [a.get_xdata()[0] for a in aligned] == pytest.approx([k])
    al = P.cable_alignments(case["robot"], start, d, case["path"].length)
    assert [e["cables"] for e in al] == [("1", "3")]
    # cables 3 and 1 change configuration on this path (u.d = 0), at the foot of the perpendicular
    d = case["path"].direction
    expected = sorted(float((case["robot"].anchors[i] - case["path"].start) @ d) for i in (0, 2))
    np.testing.assert_allclose(sorted(m.get_xdata()[0] for m in marks), expected)


def test_plot_index_via_result_method(case):
    ax = case["full"].plot(ax=_ax(), which="speed")
    assert "speed" in ax.get_ylabel()


@pytest.mark.parametrize("which,lines", [("accel", 2), ("decel", 2), ("speed_accel", 2), ("speed_decel", 2),
                                         ("tension_accel", 5), ("tension_decel", 5)])
def test_plot_index_difference(case, which, lines):
    ax = P.plot_index_difference(case["full"], case["simp"], ax=_ax(), which=which)
    _labelled(ax)
    assert len(ax.lines) == lines
    # the curves are full minus simplified, quantity by quantity (per cable for the tensions)
    full, simp = case["full"], case["simp"]
    for line, a, b in zip(ax.lines, _index_curves(full, which), _index_curves(simp, which)):
        np.testing.assert_array_equal(line.get_xdata(), full.s)
        d = a - b
        np.testing.assert_allclose(line.get_ydata(), np.where(np.isfinite(d), d, np.nan), rtol=0, atol=0)


def test_plot_index_difference_needs_same_points(case):
    from cdpr.indices import index_along_path

    other = index_along_path(case["robot"], (1.5, 4.0), (4.0, 1.0), 11, solver=SOLVER)
    with pytest.raises(ValueError, match="same points"):
        P.plot_index_difference(case["full"], other, ax=_ax())


def test_plot_law(case):
    fig = P.plot_law(case["law"])
    assert isinstance(fig, Figure)
    axes = fig.get_axes()
    assert len(axes) == 6
    for ax in axes:
        assert UNIT.search(ax.get_ylabel())
    assert all(UNIT.search(ax.get_xlabel()) for ax in axes[-2:])
    ax = P.plot_law(case["law"], ax=_ax(), which="speed", x="time")
    _labelled(ax)
    assert len(ax.lines) == 1
    assert max(ax.lines[0].get_ydata()) == pytest.approx(case["law"].peak_speed, rel=1e-4)
    ax = P.plot_law(case["law"], ax=_ax(), which="accel", x="s")
    _labelled(ax)
    assert len(ax.lines) == 2
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.mark.parametrize("which", ["accel", "speed"])
def test_plot_law_check(case, which):
    ch = case["check"]
    ax = P.plot_law_check(ch, ax=_ax(), which=which)
    _labelled(ax)
    assert len(ax.lines) == 4
    if which == "accel":
        np.testing.assert_array_equal(ax.lines[1].get_ydata(), ch.accel_max)
        np.testing.assert_array_equal(ax.lines[2].get_ydata(), ch.accel_min)
    fig = P.plot_law_check(ch, which=which, x="both")
    assert isinstance(fig, Figure) and len(fig.get_axes()) == 2
    import matplotlib.pyplot as plt

    plt.close("all")


def test_plot_torques(case):
    ver, robot = case["ver"], case["robot"]
    ax = P.plot_torques(ver, robot, ax=_ax())
    _labelled(ax)
    assert len(ax.lines) == robot.m + 2
    assert sorted(_hlines(ax)) == [-0.3, 0.3]
    assert all(f"motor {n}" in _legend_texts(ax) for n in robot.cable_names)
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), ver.torque[:, 0])
    ax = P.plot_torques(ver, None, ax=_ax(), x="s")
    assert len(ax.lines) == robot.m + 1


@pytest.mark.parametrize("which,difference,lines", [
    ("accel", False, 2), ("accel", True, 2), ("speed", False, 2), ("speed", True, 2),
    ("position", False, 2), ("position", True, 2), ("tension", False, 2 * 4 + 2), ("tension", True, 4 + 1),
])
def test_plot_tracking(case, which, difference, lines):
    ver = case["ver"]
    ax = P.plot_tracking(ver, ax=_ax(), which=which, difference=difference, x="time", robot=case["robot"])
    assert isinstance(ax, Axes)
    _labelled(ax)
    assert len(ax.lines) == lines
    if which == "accel" and difference:
        np.testing.assert_array_equal(ax.lines[0].get_ydata(), ver.desired_accel - ver.obtained_accel)
    fig = P.plot_tracking(ver, which=which, difference=difference, robot=case["robot"])
    assert isinstance(fig, Figure) and len(fig.get_axes()) == 2
    assert "distance along the path" in fig.get_axes()[1].get_xlabel()
    import matplotlib.pyplot as plt

    plt.close("all")


def test_plot_path_obtained(case):
    ver, robot = case["ver"], case["robot"]
    ax = P.plot_path_obtained(ver, ax=_ax())
    _labelled(ax)
    assert len(ax.lines) == 4
    np.testing.assert_array_equal(ax.lines[0].get_xdata(), ver.obtained_position[:, 0])
    ax = P.plot_path_obtained(ver, robot, ax=_ax())
    assert len(ax.lines) == 4 + 1 + robot.m


@pytest.mark.parametrize("call", [
    lambda c: P.plot_index(c["full"], ax=_ax(), which="nope"),
    lambda c: P.plot_tracking(c["ver"], ax=_ax(), which="nope"),
    lambda c: P.plot_law_check(c["check"], ax=_ax(), which="tension"),
    lambda c: P.plot_law(c["law"], ax=_ax(), x="space"),
])
def test_bad_choices_name_the_parameter(case, call):
    with pytest.raises(ValueError, match=r"^(which|x):"):
        call(case)
