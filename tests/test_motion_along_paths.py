"""Motion along any path: laws s(t) on curves and turning platforms, inverse dynamics with the
centripetal and angular terms, and the forward simulation following them.

The paths are written in ``tests/motion_paths.py`` (closed forms of a circle arc, a line with a
turning platform, a corner), independent of ``cdpr.paths``. Each check compares with an
independent computation: the analytic centripetal force, finite differences of the poses and of
the cable lengths in time, the law's own closed forms, the simulated motion.
"""

import math

import numpy as np
import pytest
from motion_paths import CircleArc, Corner, TurningLine
from scipy.spatial.transform import Rotation

from cdpr import kinematics as kin
from cdpr.robot import Robot
from cdpr.robot_file import default_robot, load_robot
from cdpr.simulation import verify_law
from cdpr.tensions import inverse_dynamics
from cdpr.trajectory import Poly5Law, StopToStopLaw, StraightPath, TrapezoidLaw, law_states, make_law, make_path_law

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]


def planar_rigid(gravity=True) -> Robot:
    """A 4-cable planar body whose cables cross over the platform (wrench closure while turning)."""
    corners = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], float)
    att = np.array([[0.2, -0.1], [-0.2, -0.1], [-0.2, 0.1], [0.2, 0.1]])
    return Robot(motion="planar-rigid", anchors=corners, attachments=att, mass=2.0, inertia=0.05,
                 drum_radius=0.05, drum_inertia=2e-4, tension_min=2.0, tension_max=150.0, torque_max=8.0,
                 gravity=[0.0, -9.81] if gravity else None)


def spatial():
    return load_robot(ROOT / "examples" / "robots" / "spatial_8_cables.yaml")


def spatial_turn():
    """0.2 m along a slanted line while turning 0.2 rad about a fixed tilted axis."""
    start = np.array([-0.1, -0.05, 0.95])
    return TurningLine(start, start + 0.2 * np.array([0.8, 0.36, 0.48]), turn=1.0, axis=[0.3, 0.2, 1.0],
                       rv0=[0.02, -0.03, 0.05])


# ---------------------------------------------------------------------------- centripetal force
@pytest.mark.parametrize("case", ["thesis point", "turning planar body"])
def test_circle_at_constant_speed_needs_the_centripetal_force(case):
    """At constant path speed v on a circle of radius R the cables' net force, computed from the
    tensions inverse dynamics finds, is m v^2 / R towards the centre (plus what holds gravity),
    and a body turning at a constant rate needs no moment."""
    if case == "thesis point":
        robot, path, v = default_robot(), CircleArc([2.5, 2.5], 1.2, 0.0, 2 * math.pi), 0.6
    else:
        robot, path, v = planar_rigid(), CircleArc([2.0, 2.0], 0.5, -0.5, 2.5, turn=0.3), 0.5
    s = path.grid(40)
    smp = path.sample(s)
    res = inverse_dynamics(robot, smp.poses(robot), smp.twists(robot, v), smp.accelerations(robot, v, 0.0))
    assert np.all(res.ok), res.status
    S = kin.structure_matrices(robot, smp.poses(robot))
    w = np.einsum("knm,km->kn", S, res.tension)
    inward = (path.c - smp.position) / path.R
    weight = robot.mass * (robot.gravity if robot.gravity is not None else np.zeros(2))
    expected = robot.mass * v**2 / path.R * inward - weight
    scale = robot.mass * v**2 / path.R
    np.testing.assert_allclose(w[:, :2], expected, atol=1e-9 * max(scale, np.abs(weight).max()), rtol=0)
    if robot.is_rigid:
        np.testing.assert_allclose(w[:, 2], 0.0, atol=1e-9 * scale)
    # the drums: l_ddot = -u.a + (|v|^2 - (u.v)^2) / l, with a = v^2 / R towards the centre
    if not robot.is_rigid:
        L = robot.anchors[None] - smp.position[:, None]
        ln = np.linalg.norm(L, axis=2)
        u = L / ln[..., None]
        vel = smp.tangent * v
        acc = v**2 / path.R * inward
        l_ddot = -np.einsum("kid,kd->ki", u, acc) + (v**2 - np.einsum("kid,kd->ki", u, vel) ** 2) / ln
        np.testing.assert_allclose(res.drum_acceleration, -l_ddot / robot.drum_radius, rtol=1e-12, atol=1e-12)


# ---------------------------------------------------------------------------- states by differences
def _rotation_rate(robot, qa, qb, h):
    """Angular velocity (world frame) from two orientations 2h apart, by the relative rotation."""
    if robot.d == 2:
        return (qb[:, 2:] - qa[:, 2:]) / (2 * h)
    return (Rotation.from_rotvec(qb[:, 3:]) * Rotation.from_rotvec(qa[:, 3:]).inv()).as_rotvec() / (2 * h)


@pytest.mark.parametrize("case", ["arc point", "arc turning body", "line turning in space", "corner"])
def test_law_states_and_drum_motion_match_finite_differences(case):
    """Twists and accelerations of law_states are the time derivatives of its poses, and the drum
    speeds and accelerations of inverse dynamics (general cable kinematics of the rigid body)
    are those of the cable lengths l(pose(t)), all by central differences in time."""
    if case == "arc point":
        robot, path = default_robot(), CircleArc([2.5, 2.5], 1.5, 0.5, 2.5)
    elif case == "arc turning body":
        robot, path = planar_rigid(), CircleArc([2.0, 2.0], 0.5, -0.5, 1.5, turn=0.8)
    elif case == "line turning in space":
        robot, path = spatial(), spatial_turn()
    else:
        robot, path = default_robot(), Corner([1.5, 4.0], [3.0, 3.0], [4.0, 1.0])
    law = make_path_law("poly5", path, duration=1.7)
    t = np.linspace(0.05, 1.65, 23)
    h = 1e-4
    q, v, a = law_states(robot, path, law, t)
    qm, vm, _ = law_states(robot, path, law, t - h)
    qp, vp, _ = law_states(robot, path, law, t + h)
    d = robot.d
    np.testing.assert_allclose(v[:, :d], (qp[:, :d] - qm[:, :d]) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(a, (vp - vm) / (2 * h), atol=1e-5)
    if robot.is_rigid:
        np.testing.assert_allclose(v[:, d:], _rotation_rate(robot, qm, qp, h), atol=1e-6)
        assert np.abs(v[:, d:]).max() > 0.05  # it does turn
    res = inverse_dynamics(robot, q, v, a)
    assert np.all(np.isfinite(res.drum_acceleration))
    lengths = [np.array([kin.cable_lengths(robot, x) for x in qq]) for qq in (qm, q, qp)]
    r = robot.drum_radius
    # truncation h^2 l''' / 6 / r reaches 4e-6 rad/s where the corner's short pieces start
    np.testing.assert_allclose(res.drum_speed, -(lengths[2] - lengths[0]) / (2 * h) / r, atol=2e-5)
    l_ddot = (lengths[2] - 2 * lengths[1] + lengths[0]) / h**2
    np.testing.assert_allclose(res.drum_acceleration, -l_ddot / r, atol=1e-4)  # rounding eps l / h^2 / r and truncation


def test_straight_path_states_are_those_of_a_line_path():
    robot = planar_rigid()
    a, b = [1.6, 1.8], [2.4, 2.2]
    law = make_law("poly5", duration=1.2, length=math.dist(a, b))
    t = np.linspace(0, 1.2, 17)
    old = law_states(robot, StraightPath(a, b), law, t, orientation=0.3)
    new = law_states(robot, TurningLine(a, b, turn=0.0, phi0=0.3), law, t)
    for x, y in zip(old, new):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match="orientation"):
        law_states(robot, TurningLine(a, b, turn=0.5), law, t, orientation=0.3)


# ---------------------------------------------------------------------------- stop-to-stop laws
def test_stop_to_stop_pieces_rest_at_the_stops():
    path = Corner([1.5, 4.0], [3.0, 3.5], [4.0, 1.0])
    law = make_path_law("poly5", path, duration=2.5)
    assert isinstance(law, StopToStopLaw) and len(law.pieces) == 2
    L = np.diff(path.stops)
    # split for one peak acceleration: T_k proportional to sqrt(L_k), total kept
    np.testing.assert_allclose([p.duration for p in law.pieces], 2.5 * np.sqrt(L) / np.sqrt(L).sum(), rtol=1e-14)
    peaks = [10 / math.sqrt(3) * Lk / p.duration**2 for Lk, p in zip(L, law.pieces)]
    assert peaks[0] == pytest.approx(peaks[1], rel=1e-12) and law.peak_accel == pytest.approx(peaks[0], rel=1e-12)
    # no other split of 2.5 s has a smaller largest peak
    for f in np.linspace(0.05, 0.95, 37):
        Ts = np.array([f, 1 - f]) * 2.5
        assert max(10 / math.sqrt(3) * L / Ts**2) >= law.peak_accel * (1 - 1e-12)
    # at rest at every stop, at the stop's parameter value
    times = np.concatenate([law.starts, [law.duration]])
    s, v, a = law.evaluate(times)
    np.testing.assert_allclose(s, path.stops, rtol=0, atol=1e-14)
    np.testing.assert_allclose(v, 0.0, atol=1e-12)
    np.testing.assert_allclose(a, 0.0, atol=1e-9)
    assert law.breakpoints == (float(law.starts[1]),)
    # derivatives by differences and the integral of the speed, across the stop
    t = np.linspace(0.01, 2.49, 301)
    hh = 1e-6
    s, v, a = law.evaluate(t)
    np.testing.assert_allclose((law.evaluate(t + hh)[0] - law.evaluate(t - hh)[0]) / (2 * hh), v, atol=1e-6)
    np.testing.assert_allclose((law.evaluate(t + hh)[1] - law.evaluate(t - hh)[1]) / (2 * hh), a, atol=1e-5)
    tt = np.linspace(0, law.duration, 200001)
    assert np.trapezoid(law.evaluate(tt)[1], tt) == pytest.approx(path.length, rel=1e-9)
    # the scalar path agrees, and each piece is the law of its own stretch
    np.testing.assert_allclose(np.array([law.evaluate(x) for x in t]).T, np.array(law.evaluate(t)), atol=1e-14)
    k = t >= law.starts[1]
    np.testing.assert_allclose(s[k], L[0] + law.pieces[1].evaluate(t[k] - law.starts[1])[0], atol=1e-14)
    # law_states: the platform is at the corner, at rest, at the stop
    robot = default_robot()
    q, tw, _ = law_states(robot, path, law, [law.starts[1]])
    np.testing.assert_allclose(q[0], [3.0, 3.5], atol=1e-14)
    np.testing.assert_allclose(tw[0], 0.0, atol=1e-14)


def test_make_path_law_durations_and_errors():
    path = Corner([1.5, 4.0], [3.0, 3.5], [4.0, 1.0])
    law = make_path_law("trapezoid", path, durations=[0.7, 1.1], accel_fraction=0.25)
    assert [p.duration for p in law.pieces] == [0.7, 1.1] and law.duration == pytest.approx(1.8)
    assert all(isinstance(p, TrapezoidLaw) and p.accel_fraction == 0.25 for p in law.pieces)
    assert law.breakpoints == pytest.approx((0.175, 0.525, 0.7, 0.7 + 0.275, 0.7 + 0.825))
    half = law.scaled(duration=0.9)
    np.testing.assert_allclose(half.evaluate(np.linspace(0, 0.9, 7))[0], law.evaluate(np.linspace(0, 1.8, 7))[0])
    one = make_path_law("poly5", StraightPath([1, 1], [2, 2]), duration=1.0)
    assert isinstance(one, Poly5Law) and one == make_law("poly5", duration=1.0, length=math.sqrt(2))
    with pytest.raises(ValueError, match="durations"):
        make_path_law("poly5", path, durations=[1.0])
    with pytest.raises(ValueError, match="duration"):
        make_path_law("poly5", path, duration=2.0, durations=[1.0, 2.0])
    with pytest.raises(ValueError, match="duration"):
        make_path_law("poly5", path)
    with pytest.raises(ValueError, match="length"):
        StopToStopLaw(duration=1.0, length=5.0, pieces=(make_law("poly5", duration=1.0, length=1.0),))


# ---------------------------------------------------------------------------- inverse then forward
def _followed(ver, robot, tol=1e-7):
    assert ver.status == "ok", ver.message
    assert ver.within_limits and ver.max_torque_ratio <= 1.0
    assert ver.max_position_error <= tol and ver.max_orientation_error <= tol
    assert np.nanmax(np.abs(ver.obtained_s - ver.desired_s)) <= tol
    assert np.nanmax(np.abs(ver.obtained_speed - ver.desired_speed)) <= 10 * tol
    tol_t = 1e-6 * robot.tension_max.max()
    assert ver.min_tension >= robot.tension_min.min() - tol_t and ver.max_tension <= robot.tension_max.max() + tol_t


def test_inverse_then_forward_follows_a_circle_arc():
    robot = default_robot()
    path = CircleArc([2.5, 2.5], 1.5, 0.5, 2.5)
    law = make_law("poly5", duration=3.0, length=path.length)
    ver = verify_law(robot, path, law, samples=31)
    _followed(ver, robot)
    radius = np.linalg.norm(ver.obtained_position - path.c, axis=1)
    np.testing.assert_allclose(radius, 1.5, atol=1e-7)  # on the circle, far from the chord
    assert ver.obtained_position[15] @ [0, 1] > 3.9


def test_inverse_then_forward_turns_a_planar_body_along_a_line():
    robot = planar_rigid()
    path = TurningLine([1.6, 1.8], [2.4, 2.2], turn=0.8)
    law = make_path_law("poly5", path, duration=1.5)
    ver = verify_law(robot, path, law, samples=21)
    _followed(ver, robot)
    np.testing.assert_allclose(ver.obtained_orientation[-1], 0.8 * path.length, atol=1e-7)


def test_inverse_then_forward_turns_a_spatial_body_about_an_axis():
    robot = spatial()
    path = spatial_turn()
    law = make_path_law("poly5", path, duration=0.6)
    ver = verify_law(robot, path, law, samples=11, rtol=1e-10)
    _followed(ver, robot)
    total = Rotation.from_rotvec(ver.obtained_orientation[-1]) * Rotation.from_rotvec(path.rv0).inv()
    np.testing.assert_allclose(total.as_rotvec(), 1.0 * path.length * path.axis, atol=1e-7)


def test_verify_law_rejects_a_law_of_another_length():
    path = CircleArc([2.5, 2.5], 1.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="law.length"):
        verify_law(default_robot(), path, make_law("poly5", duration=1.0, length=2.0))


# ---------------------------------------------------------------------------- the library's path kinds
def test_the_path_kinds_give_the_states_of_the_test_paths():
    """cdpr.paths.Arc and Line (with end orientations) move the platform as the closed forms here."""
    from cdpr.paths import Arc, Line

    t = np.linspace(0, 1.7, 29)
    cases = [
        (default_robot(), Arc(center=[2.5, 2.5], radius=1.5, start_angle=0.5, end_angle=2.5),
         CircleArc([2.5, 2.5], 1.5, 0.5, 2.5)),
        (default_robot(), Arc(center=[2.5, 2.5], radius=1.0, start_angle=2.0, end_angle=-1.0),
         CircleArc([2.5, 2.5], 1.0, 2.0, -1.0)),
        (planar_rigid(), Line([1.6, 1.8], [2.4, 2.2], orientations=[0.3, 0.3 + 0.8 * math.sqrt(0.8)]),
         TurningLine([1.6, 1.8], [2.4, 2.2], turn=0.8, phi0=0.3)),
    ]
    sp = spatial_turn()
    r1 = (Rotation.from_rotvec(sp.length * sp.turn * sp.axis) * Rotation.from_rotvec(sp.rv0)).as_rotvec()
    cases.append((spatial(), Line(sp.a, sp.a + sp.length * sp.u, orientations=[sp.rv0, r1]), sp))
    for robot, kind, mine in cases:
        law = make_law("poly5", duration=1.7, length=mine.length)
        for x, y in zip(law_states(robot, kind, law, t), law_states(robot, mine, law, t)):
            np.testing.assert_allclose(x, y, rtol=0, atol=1e-12)


def test_wrench_along_a_spatial_turn_is_the_rate_of_momentum():
    """Newton-Euler along the path: the cables' force is m dv/dt - m g and their moment the rate
    of the angular momentum R I R^T omega, both by central differences of the law's states."""
    robot, path = spatial(), spatial_turn()
    law = make_path_law("poly5", path, duration=0.6)
    t = np.linspace(0.02, 0.58, 15)
    h = 1e-5
    q, v, a = law_states(robot, path, law, t)
    res = inverse_dynamics(robot, q, v, a)
    assert np.all(res.ok), res.status
    w = np.einsum("knm,km->kn", kin.structure_matrices(robot, q), res.tension)

    def momentum(tt):
        qq, vv, _ = law_states(robot, path, law, tt)
        R = Rotation.from_rotvec(qq[:, 3:]).as_matrix()
        Iw = R @ robot.inertia @ np.swapaxes(R, 1, 2)
        return robot.mass * vv[:, :3], np.einsum("kij,kj->ki", Iw, vv[:, 3:])

    (pm, hm), (pp, hp) = momentum(t - h), momentum(t + h)
    np.testing.assert_allclose(w[:, :3], (pp - pm) / (2 * h) - robot.mass * robot.gravity, atol=1e-6)
    np.testing.assert_allclose(w[:, 3:], (hp - hm) / (2 * h), atol=1e-7)
    assert np.abs(w[:, 3:]).max() > 1e-2  # the turn does need a moment


def test_inverse_then_forward_turns_a_body_in_place():
    """A rotation-only path (s the angle, rad): obtained s and path speed from the angular part."""
    from cdpr.paths import Turn

    robot = planar_rigid()
    path = Turn([2.0, 2.1], orientations=[0.1, 0.6])
    law = make_path_law("poly5", path, duration=0.8)
    ver = verify_law(robot, path, law, samples=11)
    _followed(ver, robot)
    np.testing.assert_allclose(ver.obtained_s, ver.desired_s, atol=1e-7)
    np.testing.assert_allclose(ver.obtained_orientation[:, 0], 0.1 + ver.desired_s, atol=1e-7)
    np.testing.assert_allclose(ver.obtained_position, [[2.0, 2.1]] * 11, atol=1e-7)


def test_batched_motion_terms_equal_the_per_pose_dynamics():
    """inverse_dynamics computes wrenches and drum motion for all samples at once; they equal
    cdpr.dynamics' per-pose required_wrench, drum_accelerations and drum_speeds."""
    from cdpr import dynamics as dyn

    rng = np.random.default_rng(5)
    for robot in (default_robot(), planar_rigid(), spatial()):
        N = 25
        centre = 0.5 * (robot.frame_min + robot.frame_max)
        q = np.zeros((N, robot.n))
        q[:, :robot.d] = centre + 0.2 * rng.uniform(-1, 1, (N, robot.d))
        if robot.is_rigid:
            q[:, robot.d:] = rng.uniform(-0.4, 0.4, (N, robot.rotational_dof))
        v, a = rng.normal(size=(N, robot.n)), rng.normal(size=(N, robot.n))
        res = inverse_dynamics(robot, q, v, a, method="pinv")
        for k in range(N):
            np.testing.assert_allclose(res.wrench[k], dyn.required_wrench(robot, q[k], v[k], a[k]), rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(res.drum_acceleration[k], dyn.drum_accelerations(robot, q[k], v[k], a[k]),
                                       rtol=1e-12, atol=1e-11)
            np.testing.assert_allclose(res.drum_speed[k], dyn.drum_speeds(robot, q[k], v[k]), rtol=1e-12, atol=1e-12)
        # positions only (d columns): the reference orientation, no rotation
        if robot.is_rigid:
            res_d = inverse_dynamics(robot, q[:, :robot.d], v[:, :robot.d], a[:, :robot.d], method="pinv")
            q0 = np.concatenate([q[:, :robot.d], np.zeros((N, robot.rotational_dof))], axis=1)
            z = np.zeros((N, robot.rotational_dof))
            ref = inverse_dynamics(robot, q0, np.concatenate([v[:, :robot.d], z], 1),
                                   np.concatenate([a[:, :robot.d], z], 1), method="pinv")
            np.testing.assert_allclose(res_d.drum_acceleration, ref.drum_acceleration, rtol=1e-13, atol=1e-13)
            np.testing.assert_allclose(res_d.wrench, ref.wrench, rtol=1e-13, atol=1e-13)
