"""Path kinds: p', p'', w', w'' against central finite differences of p(s) and R(s) for every kind
(blends, segments, rotation splines included), the arc-length parametrisation against chord sums,
closed forms of arcs, blends and turns, stops, and StraightPath as the Line kind."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from cdpr.paths import Arc, Line, Path, PathError, Polyline, Segments, Spline, Turn
from cdpr.trajectory import StraightPath

PI = math.pi


def _cases():
    """(id, path) for every kind, planar and spatial, constant and interpolated orientation."""
    rv = [[0.0, 0.0, 0.0], [0.4, -0.2, 0.3], [0.1, 0.7, -0.5], [-0.6, 0.2, 0.9], [0.3, 0.3, 0.3]]
    sq = [[1.0, 1.0], [4.0, 1.5], [3.5, 4.0], [1.5, 3.0]]
    sq3 = [[0.0, 0.0, 0.0], [1.0, 0.2, 0.1], [1.3, 1.1, 0.5], [0.2, 1.4, 0.9]]
    return [
        ("line-2d-const", Line([1.5, 4.0], [4.0, 1.0], orientation=0.3)),
        ("line-2d-turning", Line([1.5, 4.0], [4.0, 1.0], orientations=[0.2, 1.1])),
        ("line-3d-slerp", Line([0, 0, 0], [1, 2, 2], orientations=rv[1:3])),
        ("arc-2d-ccw", Arc([2.5, 2.5], 1.5, 0.5, 2.5, orientations=[0.0, -0.4])),
        ("arc-2d-cw", Arc([2.5, 2.5], 1.5, 2.0, -1.0)),
        ("arc-3d", Arc([0.1, 0.2, 0.3], 0.8, -0.3, 2.2, normal=[0.3, -0.4, 1.0], orientations=rv[2:4])),
        ("polyline-sharp", Polyline(sq, orientations=[0.0, 0.5, 0.2, 0.9])),
        ("polyline-blend", Polyline(sq, blend_radius=0.6, orientations=[0.0, 0.5, 0.2, 0.9])),
        ("polyline-blend-3d", Polyline(sq3, blend_radius=[0.2, 0.3], orientations=rv[:4])),
        ("spline-2d", Spline(sq + [[2.0, 2.0]], orientations=[0.0, 0.5, 0.2, 0.9, -0.3])),
        ("spline-3d", Spline(sq3 + [[0.5, 0.5, 0.2]], orientations=rv)),
        ("turn-2d", Turn([2.0, 2.0], [0.3, -1.2])),
        ("turn-3d", Turn([0.5, 0.5, 0.5], rv[1:3])),
        ("segments-2d", Segments([
            Line([0.0, 1.0], [1.0, 1.0], orientations=[0.0, 0.4]),
            Arc([1.0, 2.0], 1.0, -PI / 2, 0.0, orientations=[0.4, 0.6]),
            Spline([[2.0, 2.0], [2.5, 3.0], [1.5, 3.5]], orientations=[0.6, 0.1, 0.2]),
        ])),
        ("segments-3d", Segments([
            Polyline(sq3[:3], blend_radius=0.25, orientations=rv[:3]),
            Line(sq3[2], sq3[3], orientations=[rv[2], rv[4]]),
        ])),
        ("segments-turns", Segments([Turn([1.0, 1.0], [0.0, 0.5]), Turn([1.0, 1.0], [0.5, -0.3])])),
    ]


CASES = _cases()
IDS = [c[0] for c in CASES]
PATHS = [c[1] for c in CASES]


def _rot(path, s):
    smp = path.sample(s)
    if path.d == 2:
        return smp.orientation[:, 0]
    return Rotation.from_rotvec(np.array(smp.orientation))


def _fd_rate(path, s, h):
    """Angular rate per unit s from the orientation alone: planar dphi/ds; spatial the rotation
    vector of R(s+h) R(s-h)^T over 2h (world frame)."""
    a, b = _rot(path, s + h), _rot(path, s - h)
    if path.d == 2:
        return ((a - b) / (2 * h))[:, None]
    return (a * b.inv()).as_rotvec() / (2 * h)


def _interior(path, n=41, margin=2e-3):
    """Parameter values away from the pieces' joins (where p'' and w'' may jump)."""
    s = np.linspace(0, path.length, n)[1:-1]
    s = s + 0.37 * path.length / n  # off any symmetric point
    s = s[s < path.length - margin]
    b = path.breaks
    far = np.min(np.abs(s[:, None] - b[None, :]), axis=1) > margin
    return s[far]


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_tangent_and_curvature_against_finite_differences(path):
    _check_position_derivatives(path)


def _check_position_derivatives(path):
    s = _interior(path)
    smp = path.sample(s)
    h = 1e-5
    p_fd = (path.position(s + h) - path.position(s - h)) / (2 * h)
    np.testing.assert_allclose(smp.tangent, p_fd, atol=1e-8)
    h = 1e-4
    pp_fd = (path.position(s + h) - 2 * path.position(s) + path.position(s - h)) / h**2
    np.testing.assert_allclose(smp.tangent_derivative, pp_fd, rtol=1e-5, atol=2e-5)
    # and against the difference of the tangent itself (tighter)
    h = 1e-5
    t_fd = (path.sample(s + h).tangent - path.sample(s - h).tangent) / (2 * h)
    np.testing.assert_allclose(smp.tangent_derivative, t_fd, atol=1e-7)
    if path.unit == "m":
        np.testing.assert_allclose(np.linalg.norm(smp.tangent, axis=1), 1.0, atol=1e-12)
        # p'' is normal to p' on an arc-length parametrised curve
        np.testing.assert_allclose(np.sum(smp.tangent * smp.tangent_derivative, axis=1), 0.0, atol=1e-10)
    else:
        assert np.all(smp.tangent == 0) and np.all(smp.tangent_derivative == 0)


@pytest.mark.parametrize("path", PATHS, ids=IDS)
def test_angular_rates_against_finite_differences_of_the_orientation(path):
    _check_angular_derivatives(path)


def _check_angular_derivatives(path):
    s = _interior(path)
    smp = path.sample(s)
    w_fd = _fd_rate(path, s, 1e-5)
    np.testing.assert_allclose(smp.angular_rate, w_fd, atol=1e-8)
    # w'' from the orientation alone (nested differences) and from w' (tighter)
    H = 1e-3
    ww_fd = (_fd_rate(path, s + H, 1e-4) - _fd_rate(path, s - H, 1e-4)) / (2 * H)
    np.testing.assert_allclose(smp.angular_rate_derivative, ww_fd, atol=5e-5)
    h = 1e-5
    w1_fd = (path.sample(s + h).angular_rate - path.sample(s - h).angular_rate) / (2 * h)
    np.testing.assert_allclose(smp.angular_rate_derivative, w1_fd, atol=1e-7)
    assert path.rotates == bool(np.any(np.abs(w_fd) > 1e-9))


def _chord_length(path, a, b, n):
    s = np.linspace(a, b, n + 1)
    return np.sum(np.linalg.norm(np.diff(path.position(s), axis=0), axis=1))


@pytest.mark.parametrize("path", [p for p in PATHS if p.unit == "m"], ids=[i for i, p in CASES if p.unit == "m"])
def test_s_is_the_arc_length(path):
    """The length of the curve from 0 to s (chord sums, Richardson-extrapolated) equals s."""
    for frac in (0.31, 0.77, 1.0):
        b = frac * path.length
        assert _arc_length(path, b) == pytest.approx(b, rel=1e-10, abs=1e-12)


def _arc_length(path, b, n=2000):
    """Length of the curve p([0, b]): chord sums converge as 1/n^2 on each smooth piece, so
    Richardson over n and 2n chords per piece."""
    cuts = np.unique(np.concatenate([[0.0, b], path.breaks[(path.breaks > 0) & (path.breaks < b)]]))
    est = 0.0
    for lo, hi in zip(cuts[:-1], cuts[1:]):
        l1, l2 = _chord_length(path, lo, hi, n), _chord_length(path, lo, hi, 2 * n)
        est += (4 * l2 - l1) / 3
    return est


def test_spline_arc_length_to_1e_10_and_through_its_points():
    pts = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.5], [4.0, 0.5], [2.0, -1.0]])
    sp = Spline(pts)
    from scipy.integrate import quad
    from scipy.interpolate import CubicSpline

    # an independent arc length: quad of |c'(u)| on scipy's spline over the chord parameter
    u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    c1 = CubicSpline(u, pts).derivative()
    for k in range(1, len(u)):
        total = sum(quad(lambda x: np.linalg.norm(c1(x)), u[j], u[j + 1], epsabs=1e-13, epsrel=1e-13)[0]
                    for j in range(k))
        assert sp.knots[k] == pytest.approx(total, rel=1e-12)
    np.testing.assert_allclose(sp.position(sp.knots), pts, atol=1e-12)
    # C2 at the knots: p'' has no jump
    for sk in sp.knots[1:-1]:
        a, b = sp.sample([sk - 1e-7, sk + 1e-7]).tangent_derivative
        np.testing.assert_allclose(a, b, atol=1e-5)
    # two points: the straight line
    ln = Spline([[1.0, 1.0], [4.0, 5.0]])
    assert ln.length == pytest.approx(5.0, rel=1e-14)
    np.testing.assert_allclose(ln.position(2.5), [2.5, 3.0], atol=1e-13)


def test_arc_closed_forms():
    c, r = np.array([2.5, 2.5]), 1.5
    arc = Arc(c, r, 0.5, 2.5)
    assert arc.length == pytest.approx(3.0)
    np.testing.assert_allclose(arc.position(0.0), c + r * np.array([math.cos(0.5), math.sin(0.5)]), atol=1e-15)
    np.testing.assert_allclose(arc.position(arc.length), c + r * np.array([math.cos(2.5), math.sin(2.5)]), atol=1e-14)
    np.testing.assert_allclose(arc.position(1.5), c + r * np.array([math.cos(1.5), math.sin(1.5)]), atol=1e-14)
    smp = arc.sample(np.linspace(0, arc.length, 9))
    np.testing.assert_allclose(np.linalg.norm(smp.tangent_derivative, axis=1), 1 / r, rtol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(smp.position - c, axis=1), r, rtol=1e-14)
    # counter-clockwise: the tangent is the radial direction turned +90 degrees
    radial = (smp.position - c) / r
    np.testing.assert_allclose(smp.tangent, np.stack([-radial[:, 1], radial[:, 0]], 1), atol=1e-14)
    # p'' points to the centre
    np.testing.assert_allclose(smp.tangent_derivative, -radial / r, atol=1e-14)
    cw = Arc(c, r, 2.5, 0.5)
    np.testing.assert_allclose(cw.position(np.linspace(0, 3, 7)), arc.position(np.linspace(3, 0, 7)), atol=1e-14)
    # a full circle comes back to its start
    circle = Arc(c, r, 0.0, 2 * PI)
    np.testing.assert_allclose(circle.position(circle.length), circle.position(0.0), atol=1e-14)


def test_spatial_arc_plane_and_reference():
    flat = Arc([2.5, 2.5], 1.5, 0.5, 2.5)
    up = Arc([2.5, 2.5, 1.0], 1.5, 0.5, 2.5)  # default normal z, angle from world x
    s = np.linspace(0, 3, 11)
    np.testing.assert_allclose(up.position(s)[:, :2], flat.position(s), atol=1e-14)
    np.testing.assert_allclose(up.position(s)[:, 2], 1.0)
    c, n = np.array([0.1, 0.2, 0.3]), np.array([0.3, -0.4, 1.0])
    arc = Arc(c, 0.8, -0.3, 2.2, normal=n)
    smp = arc.sample(np.linspace(0, arc.length, 13))
    n = n / np.linalg.norm(n)
    np.testing.assert_allclose((smp.position - c) @ n, 0.0, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(smp.position - c, axis=1), 0.8, rtol=1e-14)
    np.testing.assert_allclose(np.cross(smp.position - c, smp.tangent) @ n, 0.8, rtol=1e-13)  # CCW about n
    # angle 0 is the world x axis projected into the plane
    x_proj = np.array([1.0, 0, 0]) - n[0] * n
    at0 = Arc(c, 0.8, 0.0, 1.0, normal=n).position(0.0) - c
    np.testing.assert_allclose(at0 / 0.8, x_proj / np.linalg.norm(x_proj), atol=1e-14)
    # normal along x: the world y axis is the reference; an explicit reference wins
    ax = Arc([0, 0, 0], 1.0, 0.0, 1.0, normal=[2, 0, 0])
    np.testing.assert_allclose(ax.position(0.0), [0, 1, 0], atol=1e-15)
    ref = Arc([0, 0, 0], 1.0, 0.0, 1.0, normal=[0, 0, 1], reference=[0, 1, 5])
    np.testing.assert_allclose(ref.position(0.0), [0, 1, 0], atol=1e-15)


def _dist_to_line(p, a, b):
    u = (b - a) / np.linalg.norm(b - a)
    v = p - a
    return np.linalg.norm(v - np.outer(v @ u, u), axis=1)


@pytest.mark.parametrize("pts,rho", [
    ([[1.0, 1.0], [4.0, 1.5], [3.5, 4.0], [1.5, 3.0]], 0.6),
    ([[0.0, 0.0, 0.0], [1.0, 0.2, 0.1], [1.3, 1.1, 0.5], [0.2, 1.4, 0.9]], 0.2),
])
def test_blend_arcs_are_tangent_to_both_legs(pts, rho):
    pts = np.array(pts)
    pb = Polyline(pts, blend_radius=rho)
    sharp = Polyline(pts)
    assert pb.length < sharp.length
    np.testing.assert_allclose(pb.stops, [0.0, pb.length])
    for k in range(1, len(pts) - 1):
        a = (pts[k] - pts[k - 1]) / np.linalg.norm(pts[k] - pts[k - 1])
        b = (pts[k + 1] - pts[k]) / np.linalg.norm(pts[k + 1] - pts[k])
        theta = math.acos(np.clip(a @ b, -1, 1))
        t = rho * math.tan(theta / 2)
        # the arc of corner k runs between breaks 2k-1 and 2k (every leg keeps a straight part):
        # it leaves the incoming leg t before the corner and joins the outgoing one t after it
        s1, s2 = pb.breaks[2 * k - 1], pb.breaks[2 * k]
        assert s2 - s1 == pytest.approx(rho * theta, rel=1e-13)
        smp = pb.sample([s1, s2])
        np.testing.assert_allclose(smp.position, [pts[k] - t * a, pts[k] + t * b], atol=1e-13)
        np.testing.assert_allclose(smp.tangent, [a, b], atol=1e-13)
        # between the tangent points: a circle of radius rho, closest to the corner at its middle,
        # rho (1/cos(theta/2) - 1) from it
        inner = np.linspace(s1, s2, 401)[1:-1]
        mid = pb.sample(inner)
        np.testing.assert_allclose(np.linalg.norm(mid.tangent_derivative, axis=1), 1 / rho, rtol=1e-12)
        centre = pts[k] + (b - a) / np.linalg.norm(b - a) * rho / math.cos(theta / 2)
        np.testing.assert_allclose(np.linalg.norm(mid.position - centre, axis=1), rho, rtol=1e-12)
        gap = np.linalg.norm(pb.position(0.5 * (s1 + s2)) - pts[k])
        assert gap == pytest.approx(rho * (1 / math.cos(theta / 2) - 1), rel=1e-12)
        assert np.min(np.linalg.norm(mid.position - pts[k], axis=1)) >= gap - 1e-15
        # on the legs outside the arcs
        before = pb.position(np.linspace(max(s1 - 0.3, pb.breaks[2 * k - 2]), s1, 50))
        after = pb.position(np.linspace(s2, min(s2 + 0.3, pb.breaks[2 * k + 1]), 50))
        assert np.max(_dist_to_line(before, pts[k - 1], pts[k])) < 1e-13
        assert np.max(_dist_to_line(after, pts[k], pts[k + 1])) < 1e-13
    # p' is continuous at every join of leg and arc
    for x in pb.breaks[1:-1]:
        a, b = pb.sample([x - 1e-10, x + 1e-10]).tangent
        np.testing.assert_allclose(a, b, atol=1e-9)


def test_blend_radius_too_large_is_refused_with_the_largest_that_fits():
    pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]
    Polyline(pts, blend_radius=1.0)  # a quarter turn: t = rho, the legs of 1 m just fit
    with pytest.raises(PathError, match=r"blend_radius: 1.01 m too large .*points.2 .*at most 1 m"):
        Polyline(pts, blend_radius=1.01)
    with pytest.raises(PathError, match="reverses"):
        Polyline([[0, 0], [1, 0], [0.5, 0]], blend_radius=0.1)
    with pytest.raises(PathError, match="blend_radius.2: must be > 0"):
        Polyline([[0, 0], [1, 0], [1, 1], [2, 1]], blend_radius=[0.1, -0.1])


def test_sharp_polyline_stops_at_its_corners_only():
    pts = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [3.0, 1.0]]
    p = Polyline(pts)
    assert p.length == pytest.approx(4.0)
    np.testing.assert_allclose(p.stops, [0.0, 2.0, 3.0, 4.0])  # (1, 0) is on a straight line
    np.testing.assert_allclose(p.position(p.stops), [[0, 0], [2, 0], [2, 1], [3, 1]], atol=1e-15)
    np.testing.assert_allclose(p.corners, [0, 1, 2, 3, 4])


def test_segments_stops_gaps_and_orientation():
    a = Line([0.0, 1.0], [1.0, 1.0])
    b = Arc([1.0, 2.0], 1.0, -PI / 2, 0.0)  # tangent to a at (1, 1)
    c = Line([2.0, 2.0], [2.0, 3.0])  # tangent to b at (2, 2)
    d = Line([2.0, 3.0], [0.0, 3.0])  # a corner
    seg = Segments([a, b, c, d])
    assert seg.length == pytest.approx(4 + PI / 2)
    np.testing.assert_allclose(seg.stops, [0.0, 2 + PI / 2, seg.length])
    np.testing.assert_allclose(seg.offsets, [0, 1, 1 + PI / 2, 2 + PI / 2, seg.length])
    np.testing.assert_allclose(seg.position([0.5, 1 + PI / 4, 3 + PI / 2]),
                               [[0.5, 1.0], [1 + math.sin(PI / 4), 2 - math.cos(PI / 4)], [1.0, 3.0]], atol=1e-14)
    with pytest.raises(PathError, match=r"segments.2: starts at \[1.1, 1\] m, 0.1 m from the end of segments.1"):
        Segments([a, Line([1.1, 1.0], [2.0, 1.0])])
    with pytest.raises(PathError, match="segments.2: starts at orientation"):
        Segments([a, Line([1.0, 1.0], [2.0, 1.0], orientation=0.2)])
    with pytest.raises(PathError, match="segments.2: has 3 coordinates"):
        Segments([a, Line([1.0, 1.0, 0.0], [2.0, 1.0, 0.0])])
    with pytest.raises(PathError, match="segments.2: its s is in rad"):
        Segments([a, Turn([1.0, 1.0], [0.0, 1.0])])
    # the same tangent, but the platform's turning rate jumps: a stop
    turning = Segments([Line([0, 0], [1, 0]), Line([1, 0], [2, 0], orientations=[0.0, 1.0])])
    np.testing.assert_allclose(turning.stops, [0.0, 1.0, 2.0])
    smooth = Segments([Line([0, 0], [1, 0]), Line([1, 0], [2, 0])])
    np.testing.assert_allclose(smooth.stops, [0.0, 2.0])
    # inner stops of a segment carry over
    inner = Segments([Polyline([[0, 0], [1, 0], [1, 1]]), Line([1, 1], [1, 2])])
    np.testing.assert_allclose(inner.stops, [0.0, 1.0, 3.0])


def test_orientation_waypoints_are_met_and_rates_world_frame():
    rv = np.array([[0.0, 0.0, 0.0], [0.4, -0.2, 0.3], [0.1, 0.7, -0.5], [-0.6, 0.2, 0.9]])
    pts = [[0.0, 0.0, 0.0], [1.0, 0.2, 0.1], [1.3, 1.1, 0.5], [0.2, 1.4, 0.9]]
    for path in (Spline(pts, orientations=rv), Polyline(pts, orientations=rv)):
        knots = path.knots if isinstance(path, Spline) else path.corners
        got = Rotation.from_rotvec(np.array(path.sample(knots).orientation))
        assert np.all((got.inv() * Rotation.from_rotvec(rv)).magnitude() < 1e-12)
    # two waypoints: one axis at a constant rate (Slerp)
    line = Line([0, 0, 0], [1, 2, 2], orientations=rv[1:3])
    smp = line.sample(np.linspace(0, 3, 7))
    np.testing.assert_allclose(smp.angular_rate, np.tile(smp.angular_rate[0], (7, 1)), atol=1e-14)
    rel = Rotation.from_rotvec(rv[2]) * Rotation.from_rotvec(rv[1]).inv()  # world-frame increment
    np.testing.assert_allclose(smp.angular_rate[0], rel.as_rotvec() / 3, atol=1e-14)
    np.testing.assert_allclose(smp.angular_rate_derivative, 0.0)
    # planar: the angle by a C2 cubic spline, linear for two waypoints
    lp = Line([0, 0], [2, 0], orientations=[0.2, 1.0])
    np.testing.assert_allclose(lp.sample([0.0, 0.5, 2.0]).orientation[:, 0], [0.2, 0.4, 1.0], atol=1e-15)
    np.testing.assert_allclose(lp.sample([0.7]).angular_rate, [[0.4]])
    assert not Line([0, 0], [1, 0], orientation=0.3).rotates
    assert not Polyline([[0, 0], [1, 0], [1, 1]], orientations=[0.3, 0.3, 0.3]).rotates


def test_turn_is_a_rotation_about_a_fixed_axis():
    o0, o1 = np.array([0.4, -0.2, 0.3]), np.array([0.1, 0.7, -0.5])
    t = Turn([0.5, 0.5, 0.5], [o0, o1])
    assert t.unit == "rad"
    rel = Rotation.from_rotvec(o1) * Rotation.from_rotvec(o0).inv()
    assert t.length == pytest.approx(rel.magnitude(), rel=1e-14)
    np.testing.assert_allclose(t.axis, rel.as_rotvec() / rel.magnitude(), atol=1e-14)
    s = np.linspace(0, t.length, 5)
    smp = t.sample(s)
    np.testing.assert_allclose(smp.position, np.tile([0.5, 0.5, 0.5], (5, 1)))
    np.testing.assert_allclose(smp.angular_rate, np.tile(t.axis, (5, 1)), atol=1e-14)
    want = Rotation.from_rotvec(np.outer(s, t.axis)) * Rotation.from_rotvec(o0)
    assert np.all((want.inv() * Rotation.from_rotvec(np.array(smp.orientation))).magnitude() < 1e-12)
    p = Turn([2.0, 2.0], [0.3, -1.2])
    assert p.length == pytest.approx(1.5) and p.axis.tolist() == [-1.0]
    np.testing.assert_allclose(p.sample([0.0, 1.5]).orientation[:, 0], [0.3, -1.2], atol=1e-15)
    with pytest.raises(PathError, match="orientations.2: must differ"):
        Turn([1, 1], [0.5, 0.5])
    with pytest.raises(PathError, match="orientations: a turn takes 2"):
        Turn([1, 1], [0.5])


def test_straight_path_is_the_line_kind():
    sp = StraightPath([1.5, 4.0], [4.0, 1.0])
    ln = Line([1.5, 4.0], [4.0, 1.0])
    assert isinstance(sp, Line) and isinstance(sp, Path)
    assert repr(sp).startswith("StraightPath(start=[1.5, 4.0], end=[4.0, 1.0], length=3.90512 m")
    s = np.linspace(0, ln.length, 11)
    a, b = sp.sample(s), ln.sample(s)
    for f in ("position", "tangent", "tangent_derivative", "orientation", "angular_rate"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f))
    np.testing.assert_array_equal(sp.position(s), sp.start + s[:, None] * sp.direction)
    np.testing.assert_array_equal(a.tangent, np.tile(sp.direction, (11, 1)))
    assert not sp.rotates and sp.unit == "m"
    np.testing.assert_allclose(sp.stops, [0.0, sp.length])
    with pytest.raises(AttributeError):
        sp.start = np.zeros(2)


def test_sample_fits_the_protocol_for_every_kind():
    for path in PATHS:
        smp = path.sample(path.grid(7))
        r = 1 if path.d == 2 else 3
        assert smp.position.shape == (7, path.d) and smp.orientation.shape == (7, r)
        assert smp.s[0] == 0 and smp.s[-1] == path.length
        st = path.stops
        assert st[0] == 0 and st[-1] == path.length and np.all(np.diff(st) > 0)
        # rotation matrices agree with the orientation parameters
        R = smp.rotations()
        np.testing.assert_allclose(R @ np.swapaxes(R, 1, 2), np.broadcast_to(np.eye(path.d), R.shape), atol=1e-12)
        # position(s) is the sample's position, for any shape of s (and beyond the ends)
        x = np.linspace(-0.1, path.length + 0.1, 12)
        np.testing.assert_array_equal(path.position(x), path.sample(x).position)
        assert path.position(x.reshape(3, 4)).shape == (3, 4, path.d) and path.position(0.5).shape == (path.d,)
        # paths pickle (process pools) and keep their samples
        back = pickle.loads(pickle.dumps(path)).sample(path.grid(7))
        for f in ("position", "tangent_derivative", "orientation", "angular_rate_derivative"):
            np.testing.assert_array_equal(getattr(back, f), getattr(smp, f))


def _random_points(rng, d):
    """3 to 6 points, legs of 0.3 m or more, turning by less than 2 rad at each (no near-cusps)."""
    while True:
        pts = rng.uniform(0, 2, (rng.integers(3, 7), d))
        steps = np.diff(pts, axis=0)
        legs = np.linalg.norm(steps, axis=1)
        cos = np.sum(steps[1:] * steps[:-1], axis=1) / (legs[1:] * legs[:-1])
        if legs.min() > 0.3 and np.all(cos > math.cos(2.0)):
            return pts


def _random_orientations(rng, d, k):
    return list(rng.uniform(-1.5, 1.5, k)) if d == 2 else list(rng.normal(0, 0.8, (k, 3)))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(12))
def test_random_paths_against_finite_differences(seed):
    rng = np.random.default_rng(seed)
    d = 2 + seed % 2
    pts = _random_points(rng, d)
    rho = 0.5
    while True:
        try:
            blended = Polyline(pts, blend_radius=rho, orientations=_random_orientations(rng, d, len(pts)))
            break
        except PathError as exc:
            assert "too large" in str(exc) or "reverses" in str(exc)
            if "reverses" in str(exc):
                pytest.skip("a reversing corner")
            rho /= 2
    spline = Spline(pts, orientations=_random_orientations(rng, d, len(pts)))
    end = spline.sample([spline.length])
    tail = Line(end.position[0], end.position[0] + end.tangent[0], orientation=end.orientation[0])
    joined = Segments([spline, tail])
    # a common tangent, but the platform stops turning at the join: a stop there
    assert joined.stops.tolist() == [0.0, spline.length, joined.length]
    plain = Segments([Spline(pts), Line(end.position[0], end.position[0] + end.tangent[0])])
    assert plain.stops.tolist() == [0.0, plain.length]
    for path in (blended, spline, joined, Polyline(pts)):
        _check_position_derivatives(path)
        _check_angular_derivatives(path)
    for path in (blended, Polyline(pts)):
        assert _arc_length(path, path.length) == pytest.approx(path.length, rel=1e-10)
    # the spline's length: scipy's quad of |c'(u)| over the chord-length parameter
    from scipy.integrate import quad
    from scipy.interpolate import CubicSpline

    u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    c1 = CubicSpline(u, pts).derivative()
    total = sum(quad(lambda x: np.linalg.norm(c1(x)), u[j], u[j + 1], epsabs=1e-13, epsrel=1e-13, limit=200)[0]
                for j in range(len(u) - 1))
    assert spline.length == pytest.approx(total, rel=1e-11)


def test_scipy_rotation_spline_rates_are_in_the_body_frame():
    """The fact the world-frame conversion rests on: RotationSpline's first and second derivatives
    are R^T dR/dt and its derivative (platform frame), not the world-frame rate."""
    from scipy.spatial.transform import RotationSpline

    rots = Rotation.from_rotvec([[0.0, 0.0, 0.0], [0.4, -0.2, 0.3], [0.1, 0.7, -0.5], [-0.6, 0.2, 0.9]])
    sp = RotationSpline([0.0, 1.0, 2.5, 3.0], rots)
    t, h = np.array([0.7, 1.9, 2.8]), 1e-5

    def body(x):
        return (sp(x - h).inv() * sp(x + h)).as_rotvec() / (2 * h)

    def world(x):
        return (sp(x + h) * sp(x - h).inv()).as_rotvec() / (2 * h)

    np.testing.assert_allclose(sp(t, 1), body(t), atol=1e-8)
    assert np.max(np.abs(sp(t, 1) - world(t))) > 0.1
    H = 1e-3
    np.testing.assert_allclose(sp(t, 2), (body(t + H) - body(t - H)) / (2 * H), atol=1e-5)
