"""The swivelling-pulley geometry of :mod:`cdpr.machine.pulley` against constructions of its own.

* The tangent point found by solving the tangency ``(B - P).(P - M) = 0`` on the pulley circle with
  a root finder, the branch and the wrap's sense taken from the cable arriving at the anchor along
  the axis (not from the module's formula), in a pulley plane built by cross products.
* Closed forms: the half and the quarter wrap, ``B`` on the axis ahead of and behind the anchor.
* The point model (radius 0) against :mod:`cdpr.kinematics`; the limit ``r -> 0``.
* ``dl/dB = -u``, ``du/dB`` and ``l_ddot = -u . B_ddot - u_dot . B_dot`` by finite differences.
* The statuses at the singular and the inside poses; the planar pulley as the spatial one in a plane.
"""

import numpy as np
import pytest
from scipy.optimize import brentq

import cdpr
from cdpr import kinematics as kin
from cdpr.machine import cable_rates, length_gradients, pulley_geometry, unit_vector_jacobians


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _centre(A, a, r, B):
    """The pulley's centre, on the side of the axis where B is, in the plane of the axis and B."""
    w = B - A
    if A.size == 3:
        return A + r * _unit(np.cross(np.cross(a, w), a))
    n = np.array([-a[1], a[0]])
    return A + r * (n if w @ n > 0 else -n)


def _reference(A, a, r, B):
    """Exit point, free length, wrap angle and drum length of one cable, by root finding.

    The pulley plane holds the axis and B: its in-plane normal of the axis is ``(a x w) x a``; the
    circle ``P(theta) = M + r (cos theta e + sin theta a)``. The cable arrives at ``A = P(pi)``
    moving along ``+a``; the sense of the wrap is the sign of ``dP/dtheta . a`` there. The exit
    point is the root of the tangency condition where ``B`` lies ahead along the cable's travel."""
    A, a, B = (np.asarray(v, dtype=float) for v in (A, a, B))
    M = _centre(A, a, r, B)
    e = (M - A) / r
    P = lambda th: M + r * (np.cos(th) * e + np.sin(th) * a)  # noqa: E731
    dP = lambda th: r * (-np.sin(th) * e + np.cos(th) * a)  # noqa: E731
    assert np.allclose(P(np.pi), A, rtol=0, atol=1e-15)
    sense = np.sign(dP(np.pi) @ a)  # the cable travels with theta increasing (+1) or decreasing (-1)
    g = lambda th: (B - P(th)) @ (P(th) - M)  # noqa: E731
    grid = np.linspace(-np.pi, np.pi, 2001)
    vals = np.array([g(th) for th in grid])
    roots = [brentq(g, grid[k], grid[k + 1], xtol=1e-15, rtol=8.9e-16, maxiter=200)
             for k in np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))]
    ahead = [th for th in roots if (B - P(th)) @ (sense * dP(th)) > 0]
    assert len(ahead) == 1, roots
    C = P(ahead[0])
    # the arc from A to C travelled in the cable's sense
    beta = ((ahead[0] - np.pi) * sense) % (2 * np.pi)
    free = np.linalg.norm(B - C)
    return C, free, beta, free + r * beta, M


def _random_cases(rng, n, dim=3):
    cases = []
    while len(cases) < n:
        A = rng.uniform(-3, 3, dim)
        a = _unit(rng.normal(size=dim))
        r = rng.uniform(0.01, 0.5)
        B = A + rng.uniform(-3, 3, dim)
        if len(cases) % 3 == 2:  # behind the pulley near its axis: the cable wraps more than half a turn
            side = _unit(rng.normal(size=dim))
            side = _unit(side - (side @ a) * a)
            B = A - r * 10 ** rng.uniform(-1, 1.2) * a + rng.uniform(0.05, 2) * r * side
        if np.linalg.norm(B - _centre(A, a, r, B)) < 1.2 * r:  # within (or at) the pulley
            continue
        cases.append((A, a, r, B))
    return cases


def _one(A, a, r, B, references=None):
    return pulley_geometry([A], [a], [r], references, np.asarray(B, dtype=float)[None, None])


def test_random_cases_match_the_tangency_solved_by_a_root_finder():
    rng = np.random.default_rng(24)
    for A, a, r, B in _random_cases(rng, 60):
        C, free, beta, length, M = _reference(A, a, r, B)
        g = _one(A, a, r, B)
        assert g.status[0, 0] == "ok"
        assert np.allclose(g.exit_points[0, 0], C, rtol=0, atol=1e-12)
        assert np.allclose(g.centres[0, 0], M, rtol=0, atol=1e-12)
        assert abs(g.free_lengths[0, 0] - free) < 1e-12
        assert abs(g.wrap_angles[0, 0] - beta) < 1e-12
        assert abs(g.lengths[0, 0] - length) < 1e-12
        assert np.allclose(g.unit_vectors[0, 0], (C - B) / np.linalg.norm(C - B), rtol=0, atol=1e-12)


def test_batch_of_poses_and_cables_equals_cable_by_cable():
    rng = np.random.default_rng(7)
    cases = _random_cases(rng, 4)
    A = np.array([c[0] for c in cases])
    a = np.array([c[1] for c in cases])
    r = np.array([c[2] for c in cases])
    r[1] = 0.0  # a cable without a pulley among them
    B = A[None] + rng.uniform(-3, 3, (5, 4, 3))
    g = pulley_geometry(A, a, r, None, B)
    assert g.lengths.shape == (5, 4) and g.exit_points.shape == (5, 4, 3)
    assert (g.status == "ok").sum() >= 15
    for n in range(5):
        for i in range(4):
            one = _one(A[i], a[i], r[i], B[n, i])
            assert one.status[0, 0] == g.status[n, i]
            if g.status[n, i] == "ok" and r[i] > 0:
                C, *_, length, _ = _reference(A[i], a[i], r[i], B[n, i])
                assert np.allclose(g.exit_points[n, i], C, rtol=0, atol=1e-12)
                assert abs(g.lengths[n, i] - length) < 1e-12
            elif g.status[n, i] == "ok":
                assert np.array_equal(g.exit_points[n, i], A[i])
                assert g.lengths[n, i] == np.sqrt(np.sum((A[i] - B[n, i]) ** 2))


def test_geometry_is_a_tangent_that_leaves_the_pulley_free():
    rng = np.random.default_rng(3)
    for A, a, r, B in _random_cases(rng, 40):
        g = _one(A, a, r, B)
        C, M = g.exit_points[0, 0], g.centres[0, 0]
        assert abs(np.linalg.norm(C - M) - r) < 1e-12
        assert abs((B - C) @ (C - M)) < 1e-12
        assert abs(g.free_lengths[0, 0] - np.linalg.norm(B - C)) < 1e-12
        assert abs((C - M) @ np.cross(a, g.radial[0, 0])) < 1e-12  # C in the pulley plane
        assert 0 <= g.wrap_angles[0, 0] < 2 * np.pi
        # the free segment keeps out of the pulley (nearest point to M at least r away)
        s = np.clip((M - C) @ (B - C) / ((B - C) @ (B - C)), 0, 1)
        assert np.linalg.norm(C + s * (B - C) - M) >= r - 1e-12


def test_half_and_quarter_wrap_in_closed_form():
    r = 0.1
    A, a = np.zeros(3), np.array([0.0, 0.0, 1.0])
    # the cable goes up, over the pulley and straight down at x = 2r: half a turn
    g = _one(A, a, r, [2 * r, 0.0, -3.0])
    assert np.allclose(g.exit_points[0, 0], [2 * r, 0, 0], rtol=0, atol=1e-15)
    assert abs(g.wrap_angles[0, 0] - np.pi) < 1e-15 and abs(g.lengths[0, 0] - (3.0 + np.pi * r)) < 1e-15
    assert np.allclose(g.unit_vectors[0, 0], [0, 0, 1], rtol=0, atol=1e-15)
    # out sideways from the top of the pulley: a quarter turn, in the direction (0, 1) of the swivel
    g = _one(A, a, r, [0.0, r + 2.0, r])
    assert np.allclose(g.exit_points[0, 0], [0, r, r], rtol=0, atol=1e-15)
    assert abs(g.wrap_angles[0, 0] - np.pi / 2) < 1e-15 and abs(g.lengths[0, 0] - (2.0 + np.pi * r / 2)) < 1e-15
    assert abs(g.swivel_angles[0, 0] - np.pi / 2) < 1e-15  # from the default reference x about z


def test_swivel_angle_about_the_axis_from_the_reference():
    rng = np.random.default_rng(11)
    for A, a, r, B in _random_cases(rng, 30):
        ref = rng.normal(size=3)
        # a rotation taking a to z and the reference's projection to x
        e1 = _unit(ref - (ref @ a) * a)
        Rt = np.array([e1, np.cross(a, e1), a])
        q = Rt @ (B - A)
        g = _one(A, a, r, B, [ref])
        assert abs(g.swivel_angles[0, 0] - np.arctan2(q[1], q[0])) < 1e-12
        # the default reference: the world axis least aligned with a
        k = int(np.argmin(np.abs(a)))
        e1 = _unit(np.eye(3)[k] - a[k] * a)
        q = np.array([e1, np.cross(a, e1), a]) @ (B - A)
        assert abs(_one(A, a, r, B).swivel_angles[0, 0] - np.arctan2(q[1], q[0])) < 1e-12


def test_rotating_and_moving_the_whole_configuration_moves_the_geometry_with_it():
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(5)
    cases = _random_cases(rng, 6)
    A, a, r = (np.array([c[k] for c in cases]) for k in range(3))
    B = np.array([c[3] for c in cases])[None]
    ref = rng.normal(size=(6, 3))
    R, shift = Rotation.from_rotvec(rng.normal(size=3)).as_matrix(), rng.normal(size=3)
    g = pulley_geometry(A, a, r, ref, B)
    h = pulley_geometry(A @ R.T + shift, a @ R.T, r, ref @ R.T, B @ R.T + shift)
    assert np.allclose(h.exit_points, g.exit_points @ R.T + shift, rtol=0, atol=1e-12)
    assert np.allclose(h.unit_vectors, g.unit_vectors @ R.T, rtol=0, atol=1e-12)
    for field in ("lengths", "free_lengths", "wrap_angles", "swivel_angles"):
        assert np.allclose(getattr(h, field), getattr(g, field), rtol=0, atol=1e-12), field


@pytest.mark.parametrize("path", [None, "examples/robots/spatial_8_cables.yaml"])
def test_radius_zero_is_the_point_model_of_cdpr_kinematics(path):
    from pathlib import Path

    robot = cdpr.load_robot(None if path is None else Path(__file__).resolve().parents[1] / path)
    rng = np.random.default_rng(1)
    lo, hi = robot.frame_min, robot.frame_max
    poses = [kin.default_pose(robot, lo + rng.uniform(0.1, 0.9, robot.d) * (hi - lo)) for _ in range(10)]
    if robot.is_rigid:
        for q in poses:
            q[robot.d:] = rng.uniform(-0.3, 0.3, robot.rotational_dof)
    B = np.array([kin.split_pose(robot, q)[0] + kin.attachment_points(robot, q) for q in poses])
    axes = np.tile(np.eye(robot.d)[-1], (robot.m, 1))
    g = pulley_geometry(robot.anchors, axes, np.zeros(robot.m), None, B)
    geo = kin.pose_geometry(robot, poses)
    assert (g.status == "ok").all()
    exact = 0.0 if not robot.is_rigid else 1e-15  # a point platform: the same arithmetic, bit for bit
    assert np.allclose(g.lengths, geo.lengths, rtol=exact, atol=0)
    assert np.allclose(g.free_lengths, geo.lengths, rtol=exact, atol=0)
    assert np.allclose(g.unit_vectors, geo.unit_vectors, rtol=0, atol=exact)
    assert (g.exit_points == robot.anchors[None]).all()
    # its wrap angle is the cable's deflection at the anchor, from the axis to B - A
    W = B - robot.anchors[None]
    deflection = np.arccos(np.clip(W @ axes[0] / np.linalg.norm(W, axis=-1), -1, 1))
    assert np.allclose(g.wrap_angles, deflection, rtol=0, atol=1e-12)
    assert np.allclose(-length_gradients(g), geo.unit_vectors, rtol=0, atol=max(exact, 1e-15))
    # a vanishing radius converges to it: the exit point within r, the length within r (beta + 1)
    for rr in (1e-3, 1e-6, 1e-9):
        h = pulley_geometry(robot.anchors, axes, np.full(robot.m, rr), None, B)
        assert np.max(np.linalg.norm(h.exit_points - robot.anchors[None], axis=-1)) <= 2 * rr * (1 + 1e-9)
        assert np.max(np.abs(h.lengths - geo.lengths)) <= rr * (2 * np.pi + 1)
        assert np.max(np.abs(h.unit_vectors - geo.unit_vectors)) <= 10 * rr / np.min(geo.lengths)


def _fd_cases():
    rng = np.random.default_rng(42)
    out = []
    for dim in (3, 2):
        for A, a, r, B in _random_cases(rng, 15, dim):
            out.append((A, a, r, B, rng.normal(size=dim), rng.normal(size=dim)))
    for dim in (3, 2):  # the point model through the same functions
        for A, a, _, B in _random_cases(rng, 3, dim):
            out.append((A, a, 0.0, B, rng.normal(size=dim), rng.normal(size=dim)))
    return out


def test_random_cases_cover_wraps_beyond_half_a_turn():
    wraps = [_one(*c).wrap_angles[0, 0] for c in _random_cases(np.random.default_rng(24), 60)]
    assert min(wraps) < 0.5 and max(wraps) > 4.0 and sum(w > np.pi for w in wraps) >= 15


def _scale(g):
    """The shortest length the geometry turns over (distance to the axis, free length) [m]: the
    finite differences step a small fraction of it."""
    return min(g.radial_distances[0, 0], g.free_lengths[0, 0], 1.0)


@pytest.mark.parametrize("case", range(36))
def test_length_gradient_is_minus_u_by_finite_differences(case):
    A, a, r, B, _, _ = _fd_cases()[case]
    g = _one(A, a, r, B)
    s = _scale(g)
    h = 1e-4 * s
    fd = np.array([(_one(A, a, r, B + h * e).lengths[0, 0] - _one(A, a, r, B - h * e).lengths[0, 0]) / (2 * h)
                   for e in np.eye(A.size)])
    # truncation (h/s)^2 = 1e-8, rounding 1e-16 m / h
    assert np.allclose(fd, -g.unit_vectors[0, 0], rtol=0, atol=1e-7)
    assert np.allclose(length_gradients(g)[0, 0], -g.unit_vectors[0, 0], rtol=0, atol=1e-14)


@pytest.mark.parametrize("case", range(36))
def test_unit_vector_rates_and_cable_acceleration_by_finite_differences(case):
    A, a, r, B, v, acc = _fd_cases()[case]
    g = _one(A, a, r, B)
    s = _scale(g)
    l_dot, u_dot = cable_rates(g, v[None, None])
    at = lambda t: _one(A, a, r, B + v * t + 0.5 * acc * t * t)  # noqa: E731  # B(t): B'(0) = v, B''(0) = acc
    h = 1e-4 * s / np.linalg.norm(v)
    up, um = at(h), at(-h)
    # |u_dot| ~ |v|/s; truncation a relative (1e-4)^2, rounding 1e-16 / h
    assert np.allclose((up.unit_vectors - um.unit_vectors)[0, 0] / (2 * h), u_dot[0, 0], rtol=0,
                       atol=1e-6 * np.linalg.norm(v) / s)
    assert abs((up.lengths - um.lengths)[0, 0] / (2 * h) - l_dot[0, 0]) < 1e-7 * np.linalg.norm(v)
    assert abs(l_dot[0, 0] + g.unit_vectors[0, 0] @ v) < 1e-15
    assert abs(u_dot[0, 0] @ g.unit_vectors[0, 0]) < 1e-12 * np.linalg.norm(u_dot)  # u stays a unit vector
    # the cable acceleration: l_ddot = -u . B'' - u_dot . B'
    h = 1e-3 * s / np.linalg.norm(v)
    l_ddot = (at(h).lengths[0, 0] - 2 * g.lengths[0, 0] + at(-h).lengths[0, 0]) / h**2
    expected = -g.unit_vectors[0, 0] @ acc - u_dot[0, 0] @ v
    assert abs(l_ddot - expected) < 1e-4 * (v @ v / s + np.linalg.norm(acc)) + 1e-15 / h**2
    J = unit_vector_jacobians(g)[0, 0]
    assert np.allclose(J, J.T, rtol=0, atol=1e-12 / s)  # minus the Hessian of l


def test_on_the_axis_is_singular_with_the_length_still_given():
    r, A, a = 0.2, np.array([1.0, 2.0, 3.0]), _unit([1.0, -2.0, 2.0])
    # ahead of A along the axis: the cable runs straight on, no wrap
    g = _one(A, a, r, A + 1.5 * a)
    assert g.status[0, 0] == "singular"
    assert abs(g.lengths[0, 0] - 1.5) < 1e-15 and abs(g.wrap_angles[0, 0]) < 1e-15
    assert np.isnan(g.exit_points).all() and np.isnan(g.unit_vectors).all() and np.isnan(g.swivel_angles).all()
    # behind A: up, round the pulley and back to the axis, the same for every swivel
    h = 1.5
    g = _one(A, a, r, A - h * a)
    assert g.status[0, 0] == "singular"
    beta = 2 * np.pi - 2 * np.arctan2(h, r)
    assert abs(g.wrap_angles[0, 0] - beta) < 1e-14 and abs(g.lengths[0, 0] - (h + r * beta)) < 1e-14
    off = _one(A, a, r, A - h * a + 1e-7 * _unit(np.cross(a, [1.0, 0, 0])))
    assert off.status[0, 0] == "ok" and abs(off.lengths[0, 0] - g.lengths[0, 0]) < 1e-6
    assert (cable_rates(g, np.ones(3))[1] != cable_rates(g, np.ones(3))[1]).all()  # NaN: no u_dot
    # within tol of the axis, and B on the anchor
    assert _one(A, a, r, A + a + 1e-10 * _unit(np.cross(a, [0, 1.0, 0]))).status[0, 0] == "singular"
    assert _one(A, a, r, A).status[0, 0] == "singular"
    # radius 0: only B on the anchor is singular, the axis is not
    assert _one(A, a, 0.0, A - h * a).status[0, 0] == "ok"
    assert _one(A, a, 0.0, A).status[0, 0] == "singular"


def test_inside_the_pulley():
    r, A, a = 0.2, np.zeros(3), np.array([0.0, 0.0, 1.0])
    e = np.array([1.0, 0.0, 0.0])
    for B in (A + 0.5 * r * e, A + r * e + 0.3 * r * a, A + 2 * r * e):  # d < r, d < r, d = r (the rim)
        g = _one(A, a, r, B)
        assert g.status[0, 0] == "inside"
        assert np.isnan(g.lengths).all() and np.isnan(g.exit_points).all() and np.isnan(g.unit_vectors).all()
    g = _one(A, a, r, A + 2 * r * (1 + 1e-9) * e)  # just outside: a tangent of length sqrt(d^2 - r^2)
    # (d - r = 4e-10 m carries the rounding of rho - r, 6e-17 m: a relative 1e-7 of the root)
    assert g.status[0, 0] == "ok" and abs(g.free_lengths[0, 0] / (2 * r * np.sqrt(1e-9 * (1 + 1e-9))) - 1) < 1e-6
    assert np.allclose(g.unit_vectors[0, 0], [0, 0, 1], rtol=0, atol=1e-4)


def test_statuses_in_a_batch():
    A, a = np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]])
    B = np.array([[[1.0, 0, -1]], [[0, 0, -1]], [[0.25, 0, 0]]])
    assert pulley_geometry(A, a, [0.2], None, B).status[:, 0].tolist() == ["ok", "singular", "inside"]


def test_planar_pulley_is_the_spatial_one_in_the_plane():
    rng = np.random.default_rng(9)
    for A, a, r, B in _random_cases(rng, 30, dim=2):
        g = _one(A, a, r, B)
        C, free, beta, length, _ = _reference(A, a, r, B)
        assert g.status[0, 0] == "ok"
        assert np.allclose(g.exit_points[0, 0], C, rtol=0, atol=1e-12)
        assert abs(g.lengths[0, 0] - length) < 1e-12 and abs(g.wrap_angles[0, 0] - beta) < 1e-12
        assert np.isnan(g.swivel_angles[0, 0])  # a planar pulley does not swivel
        emb = lambda v: np.append(v, 0.0)  # noqa: E731
        s = _one(emb(A), emb(a), r, emb(B))
        assert np.allclose(s.exit_points[0, 0], emb(g.exit_points[0, 0]), rtol=0, atol=1e-12)
        assert np.allclose(s.unit_vectors[0, 0], emb(g.unit_vectors[0, 0]), rtol=0, atol=1e-12)
        for field in ("lengths", "free_lengths", "wrap_angles"):
            assert abs(getattr(s, field)[0, 0] - getattr(g, field)[0, 0]) < 1e-12, field
    # on the axis line: singular (the side of the pulley flips there)
    assert _one([0.0, 0.0], [0.0, 1.0], 0.1, [0.0, -2.0]).status[0, 0] == "singular"
    # the pulley sits on B's side of the axis
    left, right = _one([0.0, 0.0], [0.0, 1.0], 0.1, [-1.0, -2.0]), _one([0.0, 0.0], [0.0, 1.0], 0.1, [1.0, -2.0])
    assert left.centres[0, 0].tolist() == [-0.1, 0.0] and right.centres[0, 0].tolist() == [0.1, 0.0]
    assert abs(left.lengths[0, 0] - right.lengths[0, 0]) < 1e-15


@pytest.mark.parametrize("kwargs, message", [
    (dict(axes=[[0.0, 0.0, 2.0]]), "axes[0]: must be a unit vector"),
    (dict(radii=[-0.1]), "radii[0]: must be >= 0 m"),
    (dict(references=[[0.0, 0.0, 3.0]]), "references[0]: parallel to the pulley axis"),
    (dict(B=[[[1.0, 0.0]]]), "B: expected shape (N, 1, 3)"),
    (dict(anchors=[[0.0, np.nan, 0.0]]), "anchors: non-finite value"),
    (dict(axes=[[0.0, 1.0]]), "axes: expected shape (1, 3)"),
])
def test_bad_input_names_the_field(kwargs, message):
    args = dict(anchors=[[0.0, 0.0, 0.0]], axes=[[0.0, 0.0, 1.0]], radii=[0.1], references=None, B=[[[1.0, 0.0, -1.0]]])
    args.update(kwargs)
    with pytest.raises(ValueError) as err:
        pulley_geometry(**args)
    assert message in str(err.value)
    with pytest.raises(ValueError, match="planar pulley does not swivel"):
        pulley_geometry([[0.0, 0.0]], [[0.0, 1.0]], [0.1], [[1.0, 0.0]], [[[1.0, -1.0]]])


def test_import_cdpr_machine_loads_numpy_only():
    import subprocess
    import sys

    code = "import sys, cdpr.machine; print(sorted(m for m in ('scipy', 'matplotlib', 'yaml') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
