"""The time-optimal motion and the law check along curved paths and paths with stops: against an
independent phase-plane integration, against the straight pieces solved alone, and the index
along a path object against the same index from its sample."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from cdpr import kinematics
from cdpr.indices import index_along_path
from cdpr.law_check import check_law
from cdpr.paths import Path, PathSample
from cdpr.robot_file import default_robot
from cdpr.time_optimal import time_optimal_motion
from cdpr.trajectory import StraightPath


class Arc(Path):
    """A counter-clockwise arc by arc length (a stand-in written for these tests)."""

    def __init__(self, center, radius, start_angle, length):
        self.center, self.radius, self.theta0 = np.asarray(center, float), float(radius), float(start_angle)
        self.d, self.length = 2, float(length)

    def sample(self, s):
        s = np.atleast_1d(np.asarray(s, dtype=float))
        th = self.theta0 + s / self.radius
        c, sn = np.cos(th), np.sin(th)
        z = np.zeros((s.size, 1))
        return PathSample(s, self.center + self.radius * np.column_stack([c, sn]), np.column_stack([-sn, c]),
                          -np.column_stack([c, sn]) / self.radius, z, z, z)


class Corner(Path):
    """Two straight segments joined at a corner, a stop (a stand-in written for these tests)."""

    def __init__(self, a, b, c):
        self.a, self.b, self.c = (np.asarray(x, float) for x in (a, b, c))
        self.l1, self.l2 = np.linalg.norm(self.b - self.a), np.linalg.norm(self.c - self.b)
        self.d, self.length = 2, float(self.l1 + self.l2)

    @property
    def stops(self):
        return np.array([0.0, self.l1, self.length])

    def sample(self, s):
        s = np.atleast_1d(np.asarray(s, dtype=float))
        first = s < self.l1
        t1, t2 = (self.b - self.a) / self.l1, (self.c - self.b) / self.l2
        p = np.where(first[:, None], self.a + s[:, None] * t1, self.b + (s - self.l1)[:, None] * t2)
        t = np.where(first[:, None], t1, t2)
        z = np.zeros((s.size, 1))
        return PathSample(s, p, t, np.zeros_like(p), z, z, z)


def _u_range(robot, path, s, x):
    """(u_min, u_max) at (s, x) from an LP built with the per-pose kinematics: variables [u, tau],
    S tau + m g = m (p' u + p'' x), c = r tau - I l_ddot / r within +-c_max."""
    smp = path.sample([s])
    p, t, pp = smp.position[0], smp.tangent[0], smp.tangent_derivative[0]
    S = kinematics.structure_matrix(robot, p)
    m = robot.m
    v = np.sqrt(max(x, 0.0))
    l0 = kinematics.cable_accelerations(robot, p, t * v, pp * x)
    l1 = kinematics.cable_accelerations(robot, p, t * v, t + pp * x) - l0
    I, r = robot.drum_inertia * np.ones(m), robot.drum_radius * np.ones(m)
    C = np.column_stack([-I * l1 / r, np.diag(r)])
    c0 = -I * l0 / r
    A_ub = np.vstack([C, -C])
    b_ub = np.r_[robot.torque_max - c0, robot.torque_max + c0] * np.ones(2 * m)
    A_eq = np.column_stack([-robot.mass * t, S])
    b_eq = -robot.mass * robot.gravity + robot.mass * pp * x
    bounds = [(None, None)] + list(zip(robot.tension_min * np.ones(m), robot.tension_max * np.ones(m)))
    out = []
    for sign in (1.0, -1.0):
        res = linprog(np.r_[sign, np.zeros(m)], A_eq=A_eq, b_eq=b_eq, A_ub=A_ub, b_ub=b_ub, bounds=bounds,
                      method="highs")
        out.append(res.x[0] if res.status == 0 else np.nan)
    return out[0], out[1]


def _phase_plane_duration(robot, path, steps):
    """Bang-bang in the phase plane (Heun steps of dx/ds = 2 u): the largest u forwards from rest,
    the smallest u backwards from rest at the end; the motion is the lower envelope of the two."""
    s = np.linspace(0.0, path.length, steps + 1)
    h = s[1] - s[0]
    fwd, bwd = np.zeros(steps + 1), np.zeros(steps + 1)
    for i in range(steps):
        k1 = 2 * _u_range(robot, path, s[i], fwd[i])[1]
        xe = max(fwd[i] + h * k1, 0.0)
        k2 = 2 * _u_range(robot, path, s[i + 1], xe)[1]
        fwd[i + 1] = fwd[i] + 0.5 * h * (k1 + k2)
    for i in range(steps, 0, -1):
        k1 = 2 * _u_range(robot, path, s[i], bwd[i])[0]
        xe = max(bwd[i] - h * k1, 0.0)
        k2 = 2 * _u_range(robot, path, s[i - 1], xe)[0]
        bwd[i - 1] = bwd[i] - 0.5 * h * (k1 + k2)
    x = np.minimum(fwd, bwd)
    assert np.all(np.isfinite(x))
    v = np.sqrt(np.maximum(x, 0.0))
    return float(np.sum(2 * h / (v[:-1] + v[1:])))


def test_time_optimal_along_an_arc_converges_to_the_phase_plane_motion():
    robot = default_robot()
    path = Arc([2.5, 2.5], 1.5, -0.4, 0.6)
    T_ref = _phase_plane_duration(robot, path, 200)
    errs = []
    for points in (26, 101):
        mot = time_optimal_motion(robot, path, points=points, margin=0.0)
        assert mot.status == "ok", mot.message
        errs.append(abs(mot.duration - T_ref) / T_ref)
    assert errs[1] < errs[0]
    assert errs[1] < 5e-3
    # and the speed there never exceeds the largest speed with some admissible acceleration
    assert np.all(mot.speed <= mot.speed_limit * (1 + 1e-9) + 1e-12)


def test_time_optimal_with_a_stop_is_the_two_segments_joined():
    robot = default_robot()
    a, b, c = [1.5, 4.0], [3.0, 2.0], [4.0, 3.5]
    path = Corner(a, b, c)
    mot = time_optimal_motion(robot, path, points=61)
    assert mot.status == "ok", mot.message
    stop = int(np.argmin(np.abs(mot.s - path.l1)))
    assert mot.s[stop] == pytest.approx(path.l1)
    assert mot.speed[stop] == 0.0
    one = time_optimal_motion(robot, StraightPath(a, b), points=stop + 1)
    two = time_optimal_motion(robot, StraightPath(b, c), points=mot.s.size - stop)
    assert one.s.size + two.s.size - 1 == mot.s.size
    np.testing.assert_allclose(mot.duration, one.duration + two.duration, rtol=1e-6)
    # its law, checked exactly along the path, is admissible at its samples
    law = mot.law()
    chk = check_law(robot, path, law, samples=301, rule="exact")
    assert np.isfinite(chk.min_duration)


def test_law_check_along_an_arc_agrees_with_the_time_optimal_motion():
    robot = default_robot()
    path = Arc([2.5, 2.5], 1.5, -0.4, 1.2)
    mot = time_optimal_motion(robot, path, points=81)
    assert mot.status == "ok", mot.message
    chk = check_law(robot, path, mot.law(), samples=201, rule="exact")
    assert chk.feasible, chk.first_violation
    # the motion is nearly the fastest of its shape: shortening it by a few per cent breaks it
    assert chk.min_duration <= mot.duration * (1 + 1e-9)
    assert chk.min_duration > 0.9 * mot.duration


def test_index_along_a_path_object_is_the_index_of_its_sample():
    robot = default_robot()
    path = Arc([2.5, 2.5], 1.5, 0.2, 3.0)
    a = index_along_path(robot, path, 9)
    from cdpr.indices import guaranteed_acceleration

    b = guaranteed_acceleration(robot, path.sample(path.grid(9)))
    np.testing.assert_array_equal(a.accel_max, b.accel_max)
    np.testing.assert_array_equal(a.s, path.grid(9))
    # a straight path object gives today's start/end result
    line = StraightPath([1.5, 4.0], [4.0, 1.0])
    np.testing.assert_allclose(index_along_path(robot, line, 7).accel_max,
                               index_along_path(robot, [1.5, 4.0], [4.0, 1.0], 7).accel_max, rtol=1e-12)


# ------------------------------------------------------------------------------ extreme scales
@pytest.mark.parametrize("mass", [1e6, 1e-9])
def test_time_optimal_motion_of_a_very_heavy_and_a_nearly_massless_platform(mass):
    """A 10^6 kg platform (accelerations ~1e-6 m/s^2) and a 10^-9 kg one (the drums alone limit the
    motion) have admissible motions; the time-optimal one is found, and the check of a law of the
    same duration agrees. Before the formulation scaled its variables, the first stopped half-way
    (no admissible acceleration in the forward pass) and the second found no motion at all."""
    from cdpr.trajectory import make_law

    robot = default_robot().replace(mass=mass)
    path = StraightPath([1.5, 4.0], [4.0, 1.0])
    mot = time_optimal_motion(robot, path, points=61)
    assert mot.status == "ok", mot.message
    chk = check_law(robot, path, mot.law(), samples=121, rule="exact")
    assert chk.feasible, chk.first_violation
    if mass > 1:
        law = make_law("poly5", duration=5400.0, length=path.length)
        assert check_law(robot, path, law, samples=101).feasible


def test_exact_shortest_duration_of_a_nearly_massless_platform_is_the_drums_limit():
    """At 10^-9 kg the shortest admissible poly5 duration is finite, and equal to that at 10^-6 kg
    (the drums' inertia decides both; the platform's share changes it by ~1e-5)."""
    from cdpr.trajectory import make_law

    path = StraightPath([1.5, 4.0], [4.0, 1.0])
    law = make_law("poly5", duration=2.0, length=path.length)
    T = [check_law(default_robot().replace(mass=m), path, law, samples=101, rule="exact").min_duration
         for m in (1e-9, 1e-6)]
    assert np.all(np.isfinite(T))
    np.testing.assert_allclose(T[0], T[1], rtol=1e-4)


def test_the_path_kinds_give_what_the_stand_ins_give():
    """cdpr.paths.Polyline (a corner: a stop) and Arc through the analyses equal the hand-written
    stand-ins above."""
    from cdpr.paths import Arc as PathArc
    from cdpr.paths import Polyline

    robot = default_robot()
    a, b, c = [1.5, 4.0], [3.0, 2.0], [4.0, 3.5]
    poly = Polyline(points=[a, b, c])
    np.testing.assert_allclose(poly.stops, Corner(a, b, c).stops, rtol=1e-12)
    m1, m2 = (time_optimal_motion(robot, p, points=41) for p in (poly, Corner(a, b, c)))
    assert m1.status == m2.status == "ok"
    np.testing.assert_allclose(m1.duration, m2.duration, rtol=1e-9)
    arc = PathArc(center=[2.5, 2.5], radius=1.5, start_angle=0.2, end_angle=0.2 + 3.0 / 1.5)
    np.testing.assert_allclose(index_along_path(robot, arc, 9).accel_max,
                               index_along_path(robot, Arc([2.5, 2.5], 1.5, 0.2, 3.0), 9).accel_max, rtol=1e-9)
