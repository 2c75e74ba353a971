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


# ---------------------------------------------------------------------------- every path kind
def _planar_paths():
    from cdpr.paths import Arc, Line, Polyline, Segments, Spline, Turn

    return {
        "line": Line([1.5, 4.0], [4.0, 1.0]),
        "arc": Arc([2.5, 2.5], 1.2, -0.5, 2.5),
        "polyline": Polyline([[1.0, 1.0], [4.0, 1.5], [3.5, 4.0], [1.5, 3.5]]),
        "blended": Polyline([[1.0, 1.0], [4.0, 1.5], [3.5, 4.0], [1.5, 3.5]], blend_radius=0.5),
        "spline": Spline([[1.0, 1.0], [2.5, 3.5], [4.0, 2.0]]),
        "turn": Turn([2.5, 2.5], [0.0, 1.0]),
        "segments": Segments([Line([1.0, 1.0], [3.0, 1.0]), Arc([3.0, 2.0], 1.0, -np.pi / 2, 0.0),
                              Spline([[4.0, 2.0], [3.5, 3.5], [2.0, 4.0]])]),
    }


def _spatial_paths():
    from cdpr.paths import Arc, Line, Polyline, Segments, Spline, Turn

    return {
        "line": Line([-1.2, -0.6, 0.7], [1.2, 0.6, 1.3]),
        "arc": Arc([0.0, 0.0, 1.0], 0.8, 0.0, 4.0, normal=[0.0, 1.0, 1.0]),
        "polyline": Polyline([[-1.0, -1.0, 0.5], [1.0, -0.5, 1.0], [0.5, 1.0, 1.5]]),
        "spline": Spline([[-1.0, -1.0, 0.5], [0.0, 0.5, 1.2], [1.0, 0.0, 1.5]]),
        "turn": Turn([0.0, 0.0, 1.0], [[0.0, 0.0, 0.0], [0.0, 0.0, 0.5]]),
        "segments": Segments([Line([-1.0, 0.0, 1.0], [0.0, 0.0, 1.0]),
                              Arc([0.0, 0.5, 1.0], 0.5, -np.pi / 2, 0.0)]),
    }


def _spatial_robot():
    from pathlib import Path

    import cdpr

    return cdpr.load_robot(Path(__file__).resolve().parents[1] / "examples" / "robots" / "spatial_8_cables.yaml")


def _check_drawn_path(kind, path, V):
    """The drawn vertices V (N, d) against facts of the path written from its definition."""
    if kind == "turn":  # a turn in place: one marker at its position
        np.testing.assert_allclose(V, [path.point], rtol=0, atol=1e-12)
        return
    # the whole path, not only its ends: the drawn length is the path's length
    drawn = float(np.sum(np.linalg.norm(np.diff(V, axis=0), axis=1)))
    assert drawn == pytest.approx(path.length, rel=1e-4)
    if kind == "line":
        np.testing.assert_allclose(V[[0, -1]], [path.start, path.end], rtol=0, atol=1e-12)
        off = (V - path.start) - np.outer((V - path.start) @ path.direction, path.direction)
        assert np.abs(off).max() < 1e-12
    elif kind == "arc":
        c, r = path.center, path.radius
        u, v = (np.array([1.0, 0.0]), np.array([0.0, 1.0])) if path.d == 2 else (path.u, path.v)
        ends = [c + r * (np.cos(a) * u + np.sin(a) * v) for a in (path.start_angle, path.end_angle)]
        np.testing.assert_allclose(V[[0, -1]], ends, rtol=0, atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(V - c, axis=1), r, rtol=1e-12)
        if path.d == 3:
            assert np.abs((V - c) @ path.normal).max() < 1e-12
    elif kind in ("polyline", "spline"):
        # through every waypoint (a sharp corner is not cut, a spline passes through its points)
        for p in path.points:
            assert np.min(np.linalg.norm(V - p, axis=1)) < 1e-9
        if kind == "polyline":  # and every vertex on a leg
            a, b = path.points[:-1], path.points[1:]
            for q in V:
                t = np.clip(np.einsum("kd,kd->k", q - a, b - a) / np.einsum("kd,kd->k", b - a, b - a), 0, 1)
                assert np.min(np.linalg.norm(a + t[:, None] * (b - a) - q, axis=1)) < 1e-12
    # every vertex is a point of the path: its position at the nearest arc length of a fine grid
    s = np.linspace(0.0, path.length, 200_001)
    P = path.position(s)
    step = path.length / 200_000
    for q in V[:: max(1, len(V) // 40)]:
        assert np.min(np.linalg.norm(P - q, axis=1)) < step


@pytest.mark.parametrize("kind", list(_planar_paths()))
def test_plot_robot_draws_any_planar_path(case, kind):
    robot = case["robot"]
    path = _planar_paths()[kind]
    ax = P.plot_robot(robot, path=path, ax=_ax())
    V = np.column_stack(ax.lines[1 + robot.m + 1].get_data())
    _check_drawn_path(kind, path, V)
    assert f" {path.length:.4f} {path.unit}" in _legend_texts(ax)[-1]
    # the cables end at the path's start
    start = path.position(0.0)
    for i in range(robot.m):
        np.testing.assert_allclose(np.column_stack(ax.lines[1 + i].get_data())[1], start, atol=1e-12)
    if kind != "turn":  # the arrow points along the direction of travel at mid-length
        arrows = [a for a in ax.texts if getattr(a, "arrow_patch", None) is not None and a.get_text() == ""]
        assert len(arrows) == 1
        head, tail = np.asarray(arrows[0].xy, float), np.asarray(arrows[0].xyann, float)
        t = path.sample([0.5 * path.length]).tangent[0]
        assert (head - tail) @ t > 0.99 * np.linalg.norm(head - tail)


@pytest.mark.parametrize("kind", list(_spatial_paths()))
def test_plot_robot_draws_any_spatial_path(kind):
    robot = _spatial_robot()
    path = _spatial_paths()[kind]
    ax = P.plot_robot(robot, path=path, ax=Figure().add_subplot(projection="3d"))
    V = np.column_stack(ax.lines[1 + robot.m + 1].get_data_3d())
    _check_drawn_path(kind, path, V)
    assert f" {path.length:.4f} {path.unit}" in _legend_texts(ax)[-1]


def test_plot_robot_refuses_a_path_of_another_dimension(case):
    with pytest.raises(ValueError, match=r"^path: has 3 coordinates per point, the robot 2"):
        P.plot_robot(case["robot"], path=_spatial_paths()["line"], ax=_ax())


@pytest.mark.parametrize("style", [False, True])
def test_spatial_robot_legend_inside_the_canvas_and_off_the_axes(style):
    """Saved as the CLI and the examples do (plain savefig), or with the project's settings: the
    legend lies inside the saved canvas and overlaps neither the 3-D axes nor their labels."""
    import io

    import matplotlib.pyplot as plt

    robot = _spatial_robot()
    ax = P.plot_robot(robot, path=_spatial_paths()["line"])
    fig = ax.figure
    with matplotlib.rc_context(P.STYLE if style else {}):
        fig.savefig(io.BytesIO(), format="png")
    legends = fig.legends + [leg for leg in [ax.get_legend()] if leg is not None]
    assert len(legends) == 1
    texts = [t.get_text() for t in legends[0].get_texts()]
    assert texts[1:1 + robot.m] == [f"cable {n}" for n in robot.cable_names]
    renderer = fig.canvas.get_renderer()
    box = legends[0].get_window_extent(renderer)
    canvas = fig.bbox
    assert canvas.x0 - 0.5 <= box.x0 and box.x1 <= canvas.x1 + 0.5
    assert canvas.y0 - 0.5 <= box.y0 and box.y1 <= canvas.y1 + 0.5
    # no axis label or tick label of the axes under the legend
    texts = [a for axis in (ax.xaxis, ax.yaxis, ax.zaxis) for a in (axis.label, *axis.get_ticklabels())
             if a.get_visible() and a.get_text()]
    assert texts and not [a.get_text() for a in texts if box.overlaps(a.get_window_extent(renderer))]
    plt.close(fig)


def test_xz_model_is_labelled_x_and_z(tmp_path, capsys):
    """A CASPR model in the XZ plane (joint P_XZ) has coordinates x and z: its figures say so."""
    from pathlib import Path

    from cdpr.interop.caspr import import_caspr
    from cdpr.robot_file import robot_from_mapping
    from cdpr.simulation import verify_law
    from cdpr.trajectory import StraightPath, make_law
    from cdpr.workspace import workspace_map

    data = Path(__file__).resolve().parent / "data" / "interop"
    imported = import_caspr(data / "point_xz_bodies.xml", data / "point_xz_cables.xml")
    robot = robot_from_mapping(imported.mapping)
    assert "joint P_XZ" in robot.description and robot.axis_names == "xz"
    ax = P.plot_robot(robot, ax=_ax())
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("$x$ [m]", "$z$ [m]")
    # CASPR names its cables 'cable 1', ...: the legend says so once
    assert robot.cable_names == ("cable 1", "cable 2", "cable 3")
    assert _legend_texts(ax)[1:4] == ["cable 1", "cable 2", "cable 3"]
    wmap = workspace_map(robot, direction=[1.0, 0.0], resolution=4)
    ax = P.plot_workspace_map(wmap, ax=_ax())
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("$x$ [m]", "$z$ [m]")
    assert wmap.columns()[0][:2] == ["x [m]", "z [m]"] and wmap.plane_name == "xz"
    path = StraightPath([0.5, -0.5], [1.5, 0.5])
    ver = verify_law(robot, path, make_law("poly5", duration=2.0, length=path.length), samples=11)
    ax = P.plot_path_obtained(ver, robot, ax=_ax())
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("$x$ [m]", "$z$ [m]")
    # the command: imported to a robot file, its map says "xz plane" and writes x, z columns
    from cdpr.cli import main

    main(["import", "caspr", str(data / "point_xz_bodies.xml"), str(data / "point_xz_cables.xml"),
          "--out", str(tmp_path / "xz.yaml")])
    assert main(["map", str(tmp_path / "xz.yaml"), "--resolution", "4", "--csv", str(tmp_path / "xz.csv")]) == 0
    assert "worst of 16 directions in the xz plane" in capsys.readouterr().out
    header = [ln for ln in (tmp_path / "xz.csv").read_text().splitlines() if not ln.startswith("#")][0]
    assert header.startswith("x [m],z [m],status")
    # the thesis robot and a spatial one keep their axes
    from cdpr.robot_file import default_robot

    assert default_robot().axis_names == "xy" and _spatial_robot().axis_names == "xyz"


# ---------------------------------------------------------------------------- colour scales of maps
def _mesh(ax):
    from matplotlib.collections import QuadMesh

    (mesh,) = [c for c in ax.collections if isinstance(c, QuadMesh)]
    return mesh


def test_stiffness_map_colours_on_a_log_scale():
    """The stiffness EA/l grows without bound by the anchors: a few corner cells would take most
    of a linear scale. The cells' own 2nd..98th percentile range is less than half of
    [min, max] here, so the colours are logarithmic over [min, max] and the colour bar says so."""
    from matplotlib.colors import LogNorm

    from cdpr.elastic import stiffness_map
    from cdpr.robot_file import default_robot

    robot = default_robot().replace(cable_stiffness=np.full(4, 1000.0))
    wmap = stiffness_map(robot, direction=[1.0, 0.0], resolution=16)
    k = wmap.grid("stiffness")
    k = k[np.isfinite(k)]
    p2, p98 = np.percentile(k, [2, 98])
    assert p98 - p2 < 0.5 * (k.max() - k.min())  # the corner cells dominate a linear scale
    ax = wmap.plot("stiffness", ax=_ax())
    mesh = _mesh(ax)
    assert isinstance(mesh.norm, LogNorm)
    assert (mesh.norm.vmin, mesh.norm.vmax) == (k.min(), k.max())
    bar = mesh.colorbar
    assert bar.ax.get_ylabel() == "stiffness along $d$ [N/m], log scale"
    # the frequency (about the square root of the stiffness) spreads evenly: linear
    ax = wmap.plot("frequency", ax=_ax())
    assert type(_mesh(ax).norm).__name__ == "Normalize"
    assert _mesh(ax).colorbar.ax.get_ylabel() == "lowest natural frequency [Hz]"


def test_colour_norm_robust_range_for_values_of_either_sign():
    from matplotlib.colors import LogNorm

    from cdpr.plotting.workspace import colour_norm

    rng = np.random.default_rng(1)
    v = rng.uniform(-1.0, 1.0, 500)
    assert colour_norm(v) == (None, "")  # evenly spread: matplotlib's linear scale
    v[:3] = [40.0, 55.0, -30.0]  # three extreme cells
    norm, label = colour_norm(v)
    assert (norm.vmin, norm.vmax) == tuple(np.percentile(v, [2, 98]))
    assert "clipped to the 2nd" in label
    norm, label = colour_norm(np.r_[rng.uniform(1.0, 2.0, 500), 80.0, 95.0])
    assert isinstance(norm, LogNorm) and (norm.vmin, norm.vmax) == pytest.approx((1.0, 95.0), rel=1e-2)
    assert colour_norm(v, cyclic=True) == (None, "")


# ---------------------------------------------------------------------------- time-optimal figure
def test_time_optimal_title_counts_the_points_asked_for(tmp_path, capsys):
    """Three equal legs share the 200 steps of 201 points as 67 + 67 + 66 (each share is 66.67,
    rounded up on its own it gave 202 points): the grid, the title and the command agree."""
    import json

    from cdpr.cli import main
    from cdpr.paths import Polyline
    from cdpr.robot_file import default_robot
    from cdpr.time_optimal import time_optimal_motion

    corners = [[1.0, 1.0], [4.0, 1.0], [4.0, 4.0], [1.0, 4.0]]
    path = Polyline(corners)
    motion = time_optimal_motion(default_robot(), path, points=201)
    assert motion.s.size == 201
    np.testing.assert_allclose(motion.s[[0, 67, 134, 200]], [0.0, 3.0, 6.0, 9.0], rtol=0, atol=1e-12)  # the stops
    ax = P.plot_time_optimal(motion, ax=_ax())
    assert re.search(r"\b(\d+) points\)", ax.get_title()).group(1) == "201"
    (tmp_path / "square.yaml").write_text("format: cdpr-path/1\ntype: polyline\npoints: " + json.dumps(corners) + "\n")
    fig = tmp_path / "optimal.png"
    assert main(["optimal", "--path", str(tmp_path / "square.yaml"), "--points", "201", "--out", str(fig)]) == 0
    assert ", 201 points," in capsys.readouterr().out
    assert main(["optimal", "--path", str(tmp_path / "square.yaml"), "--points", "201", "--json"]) == 0
    assert len(json.loads(capsys.readouterr().out)["s"]) == 201


# ---------------------------------------------------------------------------- trade-off figure
def test_tradeoff_plot_in_the_house_style():
    """Units as in every other figure (m/s$^2$ in mathtext, not ASCII m/s^2), the house fonts and
    colours, the curves the result's numbers."""
    from cdpr.indices import acceleration_tradeoff
    from cdpr.paths import Arc
    from cdpr.robot_file import default_robot

    tr = acceleration_tradeoff(default_robot(), Arc([2.5, 2.5], 1.5, 0.0, 1.0), [0.0, 1.0, 2.0, 4.0], points=3)
    ax = tr.plot(point=1)  # a figure of its own, made in the house style
    assert ax.get_xlabel() == "upper end $V$ of the speed range [m/s]"
    assert ax.get_ylabel() == "guaranteed path acceleration [m/s$^2$]"
    _labelled(ax)
    np.testing.assert_array_equal(ax.lines[0].get_xdata(), tr.speeds)
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), tr.accel_max[1])
    np.testing.assert_array_equal(ax.lines[1].get_ydata(), tr.accel_min[1])
    assert (ax.lines[0].get_color(), ax.lines[1].get_color()) == ("#0072B2", "#D55E00")  # the house colours
    assert ax.xaxis.label.get_fontsize() == P.STYLE["axes.labelsize"]
    assert ax.lines[0].get_linewidth() == P.STYLE["lines.linewidth"]
    # every point: one colour per point along the path, with a colour bar of s
    ax = tr.plot(ax=_ax())
    assert len(ax.lines) == 2 * 3 + 1
    bar = [c for c in ax.figure.axes if c.get_label() == "<colorbar>"]
    assert len(bar) == 1 and bar[0].get_ylabel() == "position along the path $s$ [m]"
    for i in range(3):
        np.testing.assert_array_equal(ax.lines[2 * i].get_ydata(), tr.accel_max[i])
    assert len({ax.lines[2 * i].get_color() for i in range(3)}) == 3
    import matplotlib.pyplot as plt

    plt.close("all")
