"""Path files: a round trip for every kind, hand-written files equal the Python objects, the
bad-file catalogue (one line naming the field, the value and the unit), check_path against robots."""

from __future__ import annotations

import math
from pathlib import Path as FilePath

import numpy as np
import pytest
from test_paths import CASES, IDS

import cdpr
from cdpr.paths import (Arc, Line, PathError, Polyline, Segments, Spline, Turn, check_path, load_path,
                        path_from_mapping, path_to_mapping, save_path)
from cdpr.trajectory import StraightPath

ROOT = FilePath(__file__).resolve().parents[1]
FIELDS = ("position", "tangent", "tangent_derivative", "orientation", "angular_rate", "angular_rate_derivative")


def _same(a, b):
    assert type(a) is type(b) or (isinstance(a, StraightPath) and type(b) is Line)
    assert a.length == b.length and a.d == b.d and a.unit == b.unit
    np.testing.assert_array_equal(a.stops, b.stops)
    s = np.linspace(0, a.length, 23)
    sa, sb = a.sample(s), b.sample(s)
    for f in FIELDS:
        np.testing.assert_array_equal(getattr(sa, f), getattr(sb, f), err_msg=f)


@pytest.mark.parametrize("path", [c[1] for c in CASES], ids=IDS)
def test_round_trip_through_a_file(path, tmp_path):
    f = tmp_path / "p.yaml"
    save_path(path, f)
    assert f.read_text().startswith("format: cdpr-path/1\n")
    back = load_path(f)
    _same(path, back)
    assert repr(back) == repr(path)
    assert path_to_mapping(back) == path_to_mapping(path)


def test_straight_path_saves_as_a_line(tmp_path):
    f = tmp_path / "line.yaml"
    save_path(StraightPath([1.5, 4.0], [4.0, 1.0]), f)
    _same(StraightPath([1.5, 4.0], [4.0, 1.0]), load_path(f))


HAND = {
    "line": ("type: line\nstart: [1.5, 4]\nend: [4, 1]\norientations: [0, 0.5]\n",
             Line([1.5, 4.0], [4.0, 1.0], orientations=[0.0, 0.5])),
    "arc": ("type: arc\ncenter: [2.5, 2.5]\nradius: 1.5\nstart_angle: 0.5\nend_angle: 2.5\n",
            Arc([2.5, 2.5], 1.5, 0.5, 2.5)),
    "arc3": ("type: arc\ncenter: [0, 0, 1]\nradius: 0.5\nstart_angle: 0\nend_angle: -2\nnormal: [0, 1, 1]\n"
             "orientation: [0, 0, 0.3]\n",
             Arc([0, 0, 1], 0.5, 0.0, -2.0, normal=[0, 1, 1], orientation=[0, 0, 0.3])),
    "polyline": ("type: polyline\npoints: [[1, 1], [4, 1.5], [3.5, 4]]\nblend_radius: 5e-1\n",
                 Polyline([[1, 1], [4, 1.5], [3.5, 4]], blend_radius=0.5)),
    "spline": ("type: spline\npoints:\n  - [0, 0, 0]\n  - [1, 1, 0]\n  - [2, 0, 1]\n"
               "orientations: [[0, 0, 0], [0.1, 0, 0], [0, 0.2, 0]]\n",
               Spline([[0, 0, 0], [1, 1, 0], [2, 0, 1]], orientations=[[0, 0, 0], [0.1, 0, 0], [0, 0.2, 0]])),
    "turn": ("type: turn\nposition: [2.5, 2.5]\norientations: [0, 1.5]\n", Turn([2.5, 2.5], [0.0, 1.5])),
    "segments": ("type: segments\nsegments:\n  - {type: line, start: [0, 1], end: [1, 1]}\n"
                 "  - {type: arc, center: [1, 2], radius: 1, start_angle: -1.5707963267948966, end_angle: 0}\n",
                 Segments([Line([0, 1], [1, 1]), Arc([1, 2], 1.0, -math.pi / 2, 0.0)])),
}


@pytest.mark.parametrize("name", HAND)
def test_hand_written_files_equal_the_python_paths(name, tmp_path):
    text, want = HAND[name]
    f = tmp_path / f"{name}.yaml"
    f.write_text("format: cdpr-path/1\nname: x\nunits: SI\n" + text)
    _same(load_path(f), want)


def test_example_paths_fit_the_thesis_robot():
    robot = cdpr.load_robot()
    circle = load_path(ROOT / "examples" / "paths" / "circle.yaml")
    assert isinstance(circle, Arc) and circle.radius == 1.5
    np.testing.assert_allclose(circle.center, [2.5, 2.5])
    assert circle.length == pytest.approx(3 * math.pi)
    np.testing.assert_allclose(circle.position(circle.length), circle.position(0.0), atol=1e-14)
    check_path(robot, circle)
    way = load_path(ROOT / "examples" / "paths" / "waypoints.yaml")
    assert isinstance(way, Polyline) and way.blend_radius == 0.5
    np.testing.assert_allclose(way.stops, [0.0, way.length])  # blended: no stop at the via points
    check_path(robot, way)


G = "format: cdpr-path/1\n"
LINE = G + "type: line\nstart: [1, 1]\nend: [2, 2]\n"
ARC = G + "type: arc\ncenter: [2.5, 2.5]\nradius: 1.5\nstart_angle: 0.5\nend_angle: 2.5\n"
BAD = [
    ("type: line\nstart: [1, 1]\nend: [2, 2]\n", r"^format: missing"),
    ("format: cdpr-path/2\ntype: line\n", r"^format: unsupported format 'cdpr-path/2'"),
    (G + "units: imperial\ntype: line\n", r"^units: only 'SI'"),
    (G + "start: [1, 1]\n", r"^type: missing"),
    (G + "type: circle\n", r"^type: unknown path type 'circle'; expected one of line, arc"),
    (LINE + "speed: 3\n", r"^speed: unknown key for a line path"),
    (G + "type: line\nstart: [1, 1]\n", r"^end: missing \(required for a line path\) \[m\]"),
    (G + "type: line\nstart: [1, 1]\nend: [1, 1]\n", r"^end: must differ from start = \[1.0, 1.0\] m \(path length 0 m\)"),
    (G + "type: line\nstart: [1, 1]\nend: [2, 2, 2]\n", r"^end: expected 2 coordinates like start \[m\], got 3"),
    (G + "type: line\nstart: [1, .nan]\nend: [2, 2]\n", r"^start: non-finite value in \[1, nan\] m"),
    (G + "type: line\nstart: [1, 1, 1, 1]\nend: [2, 2]\n", r"^start: expected 2 or 3 numbers \[m\], got 4"),
    (G + "type: line\nstart: one\nend: [2, 2]\n", r"^start: expected a list of 2 or 3 numbers \[m\], got 'one'"),
    (LINE + "orientation: [1, 2]\n", r"^orientation: expected a number \[rad\], got \[1, 2\]"),
    (LINE + "orientations: [0, 1, 2]\n", r"^orientations: expected 2 \(one per waypoint\) \[rad\], got 3"),
    (LINE + "orientation: 0\norientations: [0, 1]\n", r"^orientations: give either orientation"),
    (LINE + "orientations: [0, .inf]\n", r"^orientations.2: non-finite value inf rad"),
    (ARC.replace("radius: 1.5", "radius: 0"), r"^radius: must be > 0 m, got 0 m"),
    (ARC.replace("radius: 1.5", "radius: -2"), r"^radius: must be > 0 m, got -2 m"),
    (ARC.replace("radius: 1.5", "radius: big"), r"^radius: expected a number \[m\], got 'big'"),
    (ARC.replace("end_angle: 2.5", "end_angle: 0.5"), r"^end_angle: must differ from start_angle = 0.5 rad"),
    (ARC.replace("start_angle: 0.5\n", ""), r"^start_angle: missing \(required for an arc path\) \[rad\]"),
    (ARC + "normal: [0, 0, 1]\n", r"^normal: a planar arc lies in the plane"),
    (G + "type: arc\ncenter: [0, 0, 0]\nradius: 1\nstart_angle: 0\nend_angle: 1\nnormal: [0, 0, 0]\n",
     r"^normal: must be a non-zero vector"),
    (G + "type: arc\ncenter: [0, 0, 0]\nradius: 1\nstart_angle: 0\nend_angle: 1\nreference: [0, 0, 2]\n",
     r"^reference: must not be parallel to the normal"),
    (G + "type: spline\npoints: [[0, 0], [1, 1], [1, 1], [2, 0]]\n",
     r"^points.3: repeats points.2 = \[1, 1\] m \(consecutive points must differ\)"),
    (G + "type: spline\npoints: [[0, 0]]\n", r"^points: expected at least 2 points \[m\], got 1"),
    (G + "type: spline\npoints: [[0, 0], [1, 1, 1]]\n", r"^points.2: expected 2 numbers \[m\], got 3"),
    (G + "type: spline\npoints: [[0, 0], [1, 1]]\norientations: [0, 1, 2]\n",
     r"^orientations: expected 2 \(one per waypoint\) \[rad\], got 3"),
    (G + "type: polyline\npoints: [[0, 0], [1, 0], [1, 1]]\nblend_radius: 2\n",
     r"^blend_radius: 2 m too large for the corner at points.2 = \[1, 0\] m .*at most 1 m fits"),
    (G + "type: polyline\npoints: [[0, 0], [1, 0], [1, 1]]\nblend_radius: 0\n",
     r"^blend_radius: must be > 0 m \(leave it out for sharp corners\), got 0 m"),
    (G + "type: polyline\npoints: [[0, 0], [1, 0]]\nblend_radius: 0.1\n", r"^blend_radius: a polyline of 2 points has no corner"),
    (G + "type: polyline\npoints: [[0, 0], [1, 0], [1, 1], [0, 1]]\nblend_radius: [0.1]\n",
     r"^blend_radius: expected one radius or 2 \(one per corner\) \[m\], got 1"),
    (G + "type: turn\nposition: [1, 1]\n", r"^orientations: missing \(required for a turn path\) \[rad\]"),
    (G + "type: turn\nposition: [1, 1]\norientations: [0.5, 0.5]\n", r"^orientations.2: must differ from orientations.1"),
    (G + "type: turn\nposition: [1, 1]\norientations: [0, 1]\norientation: 0\n", r"^orientation: unknown key for a turn path"),
    (G + "type: segments\nsegments: []\n", r"^segments: expected a non-empty list of paths"),
    (G + "type: segments\nsegments:\n  - {type: line, start: [0, 0], end: [1, 0]}\n  - {type: arc, center: [1, 1], radius: -1, "
     "start_angle: 0, end_angle: 1}\n", r"^segments.2.radius: must be > 0 m, got -1 m"),
    (G + "type: segments\nsegments:\n  - {type: line, start: [0, 0], end: [1, 0]}\n  - {type: line, start: [1.5, 0], end: [2, 0]}\n",
     r"^segments.2: starts at \[1.5, 0\] m, 0.5 m from the end of segments.1"),
    (G + "type: segments\nsegments:\n  - {type: line, start: [0, 0], end: [1, 0]}\n  - 3\n",
     r"^segments.2: expected a mapping with a 'type', got 3"),
    (G + "type: segments\nsegments:\n  - {format: cdpr-path/1, type: line, start: [0, 0], end: [1, 0]}\n",
     r"^segments.1.format: unknown key for a line path"),
    (G + "type: segments\nsegments:\n  - {type: segments, segments: [{type: line, start: [0, 0], end: [0, 0]}]}\n",
     r"^segments.1.segments.1.end: must differ from start"),
]


@pytest.mark.parametrize("text,pattern", BAD, ids=[f"bad{i}" for i in range(len(BAD))])
def test_bad_path_catalogue(text, pattern, tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    with pytest.raises(PathError, match=pattern) as info:
        load_path(f)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("text,pattern", [
    ("type: [line\n", r"^path file: .*bad.yaml: not valid YAML at line"),
    ("", r"^path file: .*: empty"),
    ("- 1\n- 2\n", r"^path file: .*: expected a mapping at the top level, got list"),
    (LINE + "end: [3, 3]\n", r"^path file: .*: duplicate key 'end' at line 5"),
])
def test_bad_yaml(text, pattern, tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    with pytest.raises(PathError, match=pattern):
        load_path(f)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(PathError, match="path file: .*nope.yaml: no such file"):
        load_path(tmp_path / "nope.yaml")
    with pytest.raises(PathError, match="is a directory"):
        load_path(tmp_path)
    with pytest.raises(PathError, match="top level"):
        path_from_mapping([1, 2])


# ---------------------------------------------------------------------------- angles beyond one turn
def _turns_message(field, value, turns, frm=""):
    """The refusal, with the numbers computed here: ``value / 2 pi`` turns and ``value`` deg in rad."""
    return (f"{field}: {value:g} rad is {turns:.3g} turns{frm}; angles are in radians "
            f"({value:g} deg = {value * math.pi / 180:g} rad); for more than one turn set multi_turn: true")


TURN_CASES = [
    # end_angle: 90 written in degrees: 90 / (2 pi) = 14.32 turns, 90 deg = pi / 2 rad
    (ARC.replace("end_angle: 2.5", "end_angle: 90").replace("start_angle: 0.5", "start_angle: 0"),
     _turns_message("end_angle", 90, 90 / (2 * math.pi))),
    (ARC.replace("start_angle: 0.5", "start_angle: 400"), _turns_message("start_angle", 400, 400 / (2 * math.pi))),
    # both ends within a turn, the sweep of 8 rad not
    (ARC.replace("start_angle: 0.5", "start_angle: -4").replace("end_angle: 2.5", "end_angle: 4"),
     _turns_message("end_angle", 4, 8 / (2 * math.pi), " from start_angle = -4 rad")),
    (G + "type: turn\nposition: [1, 1]\norientations: [0, 90]\n",
     _turns_message("orientations.2", 90, 90 / (2 * math.pi))),
    (G + "type: turn\nposition: [1, 1]\norientations: [-4, 4]\n",
     _turns_message("orientations.2", 4, 8 / (2 * math.pi), " from orientations.1 = -4 rad")),
    (LINE + "orientation: 180\n", _turns_message("orientation", 180, 180 / (2 * math.pi))),
    (G + "type: polyline\npoints: [[0, 0], [1, 0], [1, 1]]\norientations: [0, -6, 6]\n",
     _turns_message("orientations.3", 6, 12 / (2 * math.pi), " from orientations.2 = -6 rad")),
    (G + "type: segments\nsegments:\n  - {type: line, start: [0, 0], end: [1, 0]}\n"
     "  - {type: arc, center: [1, 1], radius: 1, start_angle: -14.137166941154069, end_angle: 0}\n",  # -pi/2 - 4 pi
     "segments.2." + _turns_message("start_angle", -14.137166941154069, 2.25)),
]


@pytest.mark.parametrize("text,message", TURN_CASES, ids=[f"turns{i}" for i in range(len(TURN_CASES))])
def test_an_angle_beyond_one_turn_is_refused_unless_asked_for(text, message, tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text(text)
    with pytest.raises(PathError) as info:
        load_path(f)
    assert str(info.value) == message
    # asked for explicitly (on the path, or on the segments for all their pieces): taken as written
    f.write_text(text + "multi_turn: true\n")
    path = load_path(f)
    if isinstance(path, Arc):
        assert path.length == pytest.approx(1.5 * abs(path.end_angle - path.start_angle), rel=1e-15)
    mapping = path_to_mapping(path)
    assert (mapping["segments"][-1] if isinstance(path, Segments) else mapping)["multi_turn"] is True
    save_path(path, tmp_path / "again.yaml")  # the file written gets back the path, multi_turn and all
    _same(path, load_path(tmp_path / "again.yaml"))


def test_a_spatial_rotation_vector_beyond_one_turn(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text(G + "type: turn\nposition: [1, 1, 1]\norientations: [[0, 0, 0], [0, 0, 90]]\n")
    with pytest.raises(PathError, match=r"^orientations.2: \[0, 0, 90\] rad is a rotation of 14.3 turns; angles are "
                                        r"in radians \(\[0, 0, 90\] deg = \[0, 0, 1.5708\] rad\); for more than one "
                                        r"turn set multi_turn: true$"):
        load_path(f)


def test_one_turn_is_not_refused(tmp_path):
    """A full circle (2 pi, or 6.2832 rounded up: TURN_SLACK) needs no multi_turn; 6.2834 does."""
    for end in ("6.283185307179586", "-6.283185307179586", "6.2832"):
        f = tmp_path / "p.yaml"
        f.write_text(ARC.replace("start_angle: 0.5", "start_angle: 0").replace("end_angle: 2.5", f"end_angle: {end}"))
        assert load_path(f).length == pytest.approx(1.5 * abs(float(end)), rel=1e-15)
        assert "multi_turn" not in path_to_mapping(load_path(f))
    f.write_text(ARC.replace("start_angle: 0.5", "start_angle: 0").replace("end_angle: 2.5", "end_angle: 6.2834"))
    with pytest.raises(PathError, match=r"^end_angle: 6.2834 rad is 1.00003 turns"):
        load_path(f)
    f.write_text(ARC + "multi_turn: yes please\n")
    with pytest.raises(PathError, match=r"^multi_turn: expected true or false, got 'yes please'$"):
        load_path(f)


def test_python_paths_beyond_a_turn_save_with_multi_turn(tmp_path):
    """The Python classes take any angle; their file says multi_turn, so that it loads back."""
    for path in (Turn([1.0, 1.0], [0.0, 7.0]), Arc([2.5, 2.5], 1.0, 0.0, 20.0),
                 Segments([Line([0.0, 1.0], [1.0, 1.0]), Arc([1.0, 2.0], 1.0, -math.pi / 2, 10.0)])):
        f = tmp_path / "p.yaml"
        save_path(path, f)
        assert "multi_turn: true" in f.read_text()
        _same(path, load_path(f))


def test_check_path_against_robots():
    planar = cdpr.load_robot()  # thesis robot: planar point, frame [0, 5]^2
    spatial = cdpr.load_robot(ROOT / "examples" / "robots" / "spatial_8_cables.yaml")
    check_path(planar, Arc([2.5, 2.5], 2.5, 0.0, 2 * math.pi))  # touches the frame, stays in
    with pytest.raises(PathError, match=r"path: has 3 coordinates per point, the robot \(planar-point\) 2"):
        check_path(planar, Line([1, 1, 1], [2, 2, 2]))
    with pytest.raises(PathError, match="path: turns the platform, but the robot's platform is a point"):
        check_path(planar, Line([1, 1], [2, 2], orientations=[0.0, 0.3]))
    check_path(planar, Line([1, 1], [2, 2], orientation=0.3))  # constant: fine on a point platform
    # an arc through the middle of the frame whose far side bulges out: the first s outside is named
    arc = Arc([2.5, 2.5], 2.0, -0.5 * math.pi, 0.5 * math.pi)
    check_path(planar, arc)
    out = Arc([2.5, 3.0], 2.1, -0.5 * math.pi, 0.5 * math.pi)  # starts at y = 0.9, reaches y = 5.1
    with pytest.raises(PathError) as info:
        check_path(planar, out, points=2001)
    msg = str(info.value)
    s_first = out.length * (math.pi / 2 + math.asin(2.0 / 2.1)) / math.pi  # where y = 5 first
    s_named = float(msg.split("at s = ")[1].split()[0])
    assert s_named == pytest.approx(s_first, abs=out.length / 2000 + 1e-6)
    assert "leaves the robot's frame [0, 0] .. [5, 5] m" in msg and "y = 5.0" in msg and "> 5 m" in msg
    # spatial: a rigid platform may turn; a line leaving the box is refused
    check_path(spatial, Turn([0.0, 0.0, 1.0], [[0, 0, 0], [0, 0, 0.5]]))
    with pytest.raises(PathError, match=r"at s = 0 m, point \[-3, 0, 1\] m \(x = -3 < -2 m\)"):
        check_path(spatial, Line([-3.0, 0.0, 1.0], [0.0, 0.0, 1.0]))
    with pytest.raises(PathError, match="points: need at least 2"):
        check_path(spatial, Line([0.0, 0.0, 1.0], [0.1, 0.0, 1.0]), points=1)


@pytest.mark.parametrize("end,message", [
    ("[3, [1, 2]]", r"^end: expected a list of 2 numbers \[m\], got \[3, \[1, 2\]\]$"),
    ("[3, a]", r"^end: expected a list of 2 numbers \[m\], got \[3, 'a'\]$"),
    ("[3, {a: 1}]", r"^end: expected a list of 2 numbers \[m\], got \[3, \{'a': 1\}\]$"),
    ("[3, " + "9" * 400 + "]", r"^end: number too large \[m\]$"),
])
def test_a_coordinate_that_is_no_number_is_one_line(end, message, tmp_path):
    """A list, a string, a mapping or a 400-digit integer as a line's end coordinate (it reached
    numpy as ValueError, TypeError and OverflowError); the same inside segments, named by its place."""
    f = tmp_path / "p.yaml"
    f.write_text(G + f"type: line\nstart: [1, 2]\nend: {end}\n")
    with pytest.raises(PathError, match=message):
        load_path(f)
    f.write_text(G + f"type: segments\nsegments:\n  - {{type: line, start: [1, 2], end: {end}}}\n")
    with pytest.raises(PathError, match="^segments.1." + message[1:]):
        load_path(f)


def test_a_spline_that_doubles_back_is_refused_naming_where(tmp_path):
    """[1,1] -> [2,2] -> [1,1]: the not-a-knot spline through three points is the parabola in the
    chord length u that turns back at the middle point (|c'| = 0 there). [1,1] -> [3,3] -> [2,2]
    lies on the diagonal: with q the distance along it, q(u) = alpha u^2 + beta u through
    (0, 0), (2 sqrt2, 2 sqrt2), (3 sqrt2, sqrt2) has alpha = -sqrt2/3, beta = 7/3 and turns back at
    q* = -beta^2 / (4 alpha) = 49 / (12 sqrt2), the point 1 + q*/sqrt2 = 1 + 49/24 on each axis,
    between the first two points. Both gave infinite dp/ds (dydx must contain only finite values)."""
    f = tmp_path / "p.yaml"
    f.write_text(G + "type: spline\npoints: [[1, 1], [2, 2], [1, 1]]\n")
    with pytest.raises(PathError, match=r"^points: the spline through them stops and turns back at points.2 = "
                                        r"\[2, 2\] m \(\|dp/du\| = 0, below 1e-06\); move or add points"):
        load_path(f)
    with pytest.raises(PathError, match=r"turns back at points.5 = \[1, 1\] m"):
        Spline([[1, 1], [2, 2], [3, 3], [2, 2], [1, 1]])
    with pytest.raises(PathError) as info:
        Spline([[1, 1], [3, 3], [2, 2]])
    msg = str(info.value)
    assert "turns back between points.1 and points.2, at [" in msg
    at = [float(x) for x in msg.split(", at [")[1].split("]")[0].split(",")]
    np.testing.assert_allclose(at, [1 + 49 / 24] * 2, rtol=1e-5)
    # in space too, and a spline that loops back to a point it passed (no cusp) is a path
    with pytest.raises(PathError, match="turns back at points.2"):
        Spline([[0, 0, 1], [0.5, 0.2, 1.1], [0, 0, 1]])
    loop = Spline([[1, 1], [2, 2], [3, 1], [2, 2]])
    s = np.linspace(0, loop.length, 201)
    assert np.all(np.isfinite(loop.sample(s).tangent_derivative))
    np.testing.assert_allclose(np.linalg.norm(loop.sample(s).tangent, axis=1), 1, atol=1e-12)


@pytest.mark.parametrize("text,message", [
    (G + "type: line\nstart: [1, 2]\nend: [1, 2.0000000000000004]\n",
     r"^end: \[1.0, 2.0000000000000004\] m must differ from start = \[1.0, 2.0\] m by more than 2e-12 m "
     r"\(path length 4.44e-16 m\)$"),
    (ARC.replace("radius: 1.5", "radius: 1e-300"),
     r"^end_angle: 2.5 rad from start_angle = 0.5 rad on radius 1e-300 m is an arc of 2e-300 m, not more "
     r"than the shortest path, 2.5e-12 m$"),
    (ARC.replace("end_angle: 2.5", "end_angle: 0.5000000000000001"), r"^end_angle: .* is an arc of 1.67e-16 m"),
    (G + "type: turn\nposition: [2.5, 2.5]\norientations: [0, 1e-300]\n",
     r"^orientations.2: \[1e-300\] rad must differ from orientations.1 = \[0.0\] rad by more than 1e-12 rad "
     r"\(a turn of 1e-300 rad\)$"),
])
def test_a_path_shorter_than_its_numbers_resolve_is_refused(text, message, tmp_path, capsys):
    """The shortest line, arc or turn is 1e-12 of its largest number (at least 1), as for the legs
    of a polyline or a spline: an arc of 1e-300 m reached the time-optimal solver with a grid
    step of 5e-303 m (overflow in its row norms)."""
    from cli_run import run_cli

    f = tmp_path / "p.yaml"
    f.write_text(text)
    with pytest.raises(PathError, match=message):
        load_path(f)
    rigid = str(ROOT / "examples" / "robots" / "planar_rigid_4.yaml")
    rc, out, err = run_cli(capsys, "optimal", rigid, "--path", str(f), "--points", "5")
    assert (rc, out, err.count("\n")) == (2, "", 1) and f"--path {f}: " in err


def test_python_paths_refuse_a_huge_integer_orientation_in_one_line():
    """An orientation given as a one-element array of Python integers (dtype object) was converted
    with numpy first: OverflowError for a 400-digit integer. Each reader names the field."""
    big = 10**400
    for make, message in ((lambda: Line([0, 0], [1, 0], orientation=np.array([big], dtype=object)),
                           r"^orientation: number too large \[rad\]$"),
                          (lambda: Line([0, 0], [1, 0], orientations=[0, np.array([big], dtype=object)]),
                           r"^orientations.2: number too large \[rad\]$"),
                          (lambda: Turn([0, 0], [np.array([big], dtype=object), 1]),
                           r"^orientations.1: number too large \[rad\]$")):
        with pytest.raises(PathError, match=message):
            make()
    assert Line([0, 0], [1, 0], orientation=np.array([0.25])).sample([0.5]).orientation[0, 0] == 0.25
