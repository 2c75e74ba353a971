"""The admissible (u, x) polygons against support-function LPs solved by HiGHS, and the
time-optimal motion and the exact law check on them against their LP passes.

The support of the projection in a direction ``d`` is ``max d . (u, x)`` over the whole polytope of
``(u, x, tensions[, torques])``: one LP over the formulation's rows in physical units
(``Constraints.physical``), solved here by ``scipy.optimize.linprog`` independently of the library's
solver layer. The polygon's support (the largest ``d . vertex``) must equal it to 1e-9 of the
polygon's size, in random directions, at points of the case study and of random robots of every
motion type, with gravity and motor speed limits, along straight and turning paths.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from cdpr import formulation
from cdpr.law_check import check_law
from cdpr.paths import PathSample
from cdpr.polygon import admissible_polygons
from cdpr.robot import Robot
from cdpr.robot_file import default_robot
from cdpr.time_optimal import time_optimal_motion
from cdpr.trajectory import StraightPath, make_law

from strategies import MOTIONS, robots

PATH = StraightPath((1.5, 4.0), (4.0, 1.0))


def support_lp(cons, i, d, reused=False):
    """max d . (u, x) at point i by HiGHS on the physical rows: (status, value). By
    ``scipy.optimize.linprog`` (a new HiGHS model per LP), or with ``reused`` through one reused
    HiGHS model per LP size (:class:`cdpr.solvers.highs.ReusedModel`: the same solver and
    tolerances at a fraction of linprog's cost per call, held to it in tests/test_solvers.py and
    in :func:`check_supports`, which asks linprog too at some directions of every point)."""
    ph = cons.physical()
    k = cons.size
    c = np.zeros(k)
    c[:2] = -np.asarray(d)
    A_ub, b_ub = ph["A_ub"][i], ph["b_ub"][i]
    if reused:
        from cdpr.solvers.highs import ReusedModel

        A_eq, b_eq = ph["A_eq"][i], ph["b_eq"][i]
        shape = (k, A_eq.shape[0], A_ub.shape[0])
        if shape not in _MODELS:
            _MODELS[shape] = ReusedModel(*shape)
        status, _, obj = _MODELS[shape].solve(-c, A_eq, b_eq, A_ub, b_ub, ph["lower"][i], ph["upper"][i])
        return status, (obj if status == 0 else None)
    bounds = [(None if not np.isfinite(a) else a, None if not np.isfinite(b) else b)
              for a, b in zip(ph["lower"][i], ph["upper"][i])]
    res = linprog(c, A_ub=A_ub if A_ub.shape[0] else None, b_ub=b_ub if A_ub.shape[0] else None,
                  A_eq=ph["A_eq"][i], b_eq=ph["b_eq"][i], bounds=bounds, method="highs",
                  options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10})
    return res.status, (-res.fun if res.status == 0 else None)


_MODELS = {}


def support_lp_nullspace(cons, i, d):
    """max d . (u, x) at point i by HiGHS with the equality rows eliminated (``z = z0 + N y``, N an
    orthonormal basis of their null space by SVD): only inequality rows are left for HiGHS's
    feasibility tolerance. The arbiter where the direct LP disagrees: on badly conditioned robots
    HiGHS leaves the equality rows violated by ~1e-9 of their terms, which buys a support larger by
    ~1e-8 of the polygon's size (a random 3R3T robot with a 5e-3 kg m^2 principal inertia and
    attachment coordinates of 1e-324 m: 3.8e-8 beyond the polygon, which this formulation and both
    of the project's methods put at the same value to 7e-15). Returns (status, value)."""
    ph = cons.physical()
    A_eq, b_eq, A_ub, b_ub = ph["A_eq"][i], ph["b_eq"][i], ph["A_ub"][i], ph["b_ub"][i]
    lo, up = ph["lower"][i], ph["upper"][i]
    c = np.zeros(cons.size)
    c[:2] = -np.asarray(d)
    z0 = np.linalg.lstsq(A_eq, b_eq, rcond=None)[0]
    _, sv, Vt = np.linalg.svd(A_eq)
    N = Vt[int(np.sum(sv > sv[0] * 1e-13)):].T
    fl, fu = np.isfinite(lo), np.isfinite(up)
    G = np.vstack([A_ub @ N, -N[fl], N[fu]])
    h = np.concatenate([b_ub - A_ub @ z0, (z0 - lo)[fl], (up - z0)[fu]])
    res = linprog(N.T @ c, A_ub=G, b_ub=h, bounds=[(None, None)] * N.shape[1], method="highs",
                  options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10})
    return res.status, (-(c @ (z0 + N @ res.x)) if res.status == 0 else None)


def check_supports(cons, poly, points, rng, directions=24, linprog_directions=None):
    """The polygons' supports at ``points`` against the LP's in ``directions`` random directions
    each: all by linprog, or (``linprog_directions`` given) that many by linprog and the rest by
    the reused HiGHS model. Returns the number of points with a polygon checked."""
    ok = 0
    su, sx = (v if np.isfinite(v) and v > 0 else 1.0 for v in cons.scale[:2])
    for i in points:
        if cons.status[i] != "ok":  # a singular pose or one outside the frame: its status passed on
            assert poly.status[i] == cons.status[i] and poly.count[i] == 0
            continue
        st_plus, _ = support_lp(cons, i, (0.0, 1.0))
        if poly.status[i] == "empty":
            assert st_plus == 2, i
            continue
        if poly.status[i] == "unbounded":
            assert st_plus == 3, i
            continue
        assert poly.status[i] in ("ok", "segment", "point"), poly.status[i]
        V = poly.vertices[i, : poly.count[i]]
        U, X = np.max(np.abs(V[:, 0])), np.max(np.abs(V[:, 1]))
        for j in range(directions):
            phi = rng.uniform(0, 2 * np.pi)
            # a direction in the formulation's units of u and x, so both coordinates count
            d = np.array([np.cos(phi) / su, np.sin(phi) / sx])
            st_, h = support_lp(cons, i, d, reused=linprog_directions is not None and j >= linprog_directions)
            if st_ == 4:  # HiGHS: numerical difficulties (no answer to compare with)
                continue
            assert st_ == 0
            mine = float(np.max(V @ d))
            tol = 1e-8 * (abs(d[0]) * U + abs(d[1]) * X) + 1e-12 * (abs(d[0]) * su + abs(d[1]) * sx)
            if abs(mine - h) > tol and cons.A_eq.shape[1]:  # arbitrated without the equality rows
                st_, h = support_lp_nullspace(cons, i, d)
                assert st_ == 0
            # 1e-8 of the polygon's size: HiGHS's answer is itself exact only to its feasibility
            # tolerance (1e-10 on rows whose coefficients here span many orders: a random 1R2T robot
            # with attachment coordinates of 1e-308 m differed by 2.3e-9 of the support)
            # (and at least 1e-12 of the formulation's units: a set of size 1e-289 there, under a
            # tension floor of 1e-308 N, is a point at the origin, and HiGHS answers -0.0 where
            # either method's rounding leaves 4e-302)
            assert abs(mine - h) <= tol, (i, phi, mine, h)
            # the half-planes contain every vertex and their support is the LP's too
        E = poly.edges[i, : poly.edge_count[i]]
        assert np.all(E[:, :2] @ V.T <= E[:, 2:] + 1e-9 * (np.abs(E[:, :1]) * U + np.abs(E[:, 1:2]) * X))
        if poly.solutions is not None and np.all(np.isfinite(poly.solutions[i, : poly.count[i]])):
            check_solutions(cons, i, V, poly.solutions[i, : poly.count[i]])
        ok += 1
    return ok


def check_solutions(cons, i, V, Z):
    """The whole solutions at the vertices of point i: their (u, x) the vertices', and every row of
    the formulation holds, to 1e-9 of the rows' terms (over the formulation's scaled variables,
    where each equality row's largest coefficient is 1 and the variables are of order one: a
    physical row can have coefficients at rounding's size)."""
    assert np.all(np.abs(Z[:, :2] - V) <= 1e-9 * np.abs(V).max(axis=0))
    Zs = Z / cons.scale
    for A, b, kind in ((cons.A_eq[i], cons.b_eq[i], "eq"), (cons.A_ub[i], cons.b_ub[i], "ub")):
        if not A.shape[0]:
            continue
        terms = np.abs(A) @ np.abs(Zs).T + np.abs(b)[:, None]
        r = A @ Zs.T - b[:, None]
        assert np.all((np.abs(r) if kind == "eq" else r) <= 1e-9 * np.maximum(terms, 1.0)), kind
    lo, up = cons.lower[i], cons.upper[i]
    size = np.maximum(np.abs(Zs), 1.0)
    assert np.all(Zs >= lo - 1e-9 * size) and np.all(Zs <= up + 1e-9 * size)


def case_robot(variant):
    """The case study's robot (``'thesis'``), with weaker motors (``'torque-bound'``) or with motor
    speed limits (``'speed-limited'``)."""
    robot = default_robot()
    if variant == "torque-bound":
        robot = robot.replace(torque_max=np.full(robot.m, 0.07))
    elif variant == "speed-limited":
        robot = robot.replace(speed_max=np.full(robot.m, 60.0))
    return robot


@pytest.mark.parametrize("variant", ["thesis", "torque-bound", "speed-limited"])
def test_case_study_polygons_are_the_projection(variant):
    robot = case_robot(variant)
    s = np.linspace(0.0, PATH.length, 41)
    rng = np.random.default_rng(1)
    for name in ("full", "simplified"):
        cons = formulation.model(robot, name).constraints(formulation.path_sample(PATH, s), 1e-3)
        poly = admissible_polygons(cons)
        assert np.all(poly.status == "ok")
        # 24 directions at each of 11 points: 4 by linprog, 20 by the reused HiGHS model
        assert check_supports(cons, poly, range(0, 41, 4), rng, linprog_directions=4) == 11
        if variant == "speed-limited":  # the motor speed limit is an edge x = cap^2 somewhere
            cap2 = cons.upper[:, 1] * cons.scale[1]
            assert np.any(np.isclose(poly.x_max(), cap2, rtol=1e-12))


def turning_sample(robot, a, b, N, rate):
    """A straight segment from a to b along which a rigid platform turns at ``rate`` rad per m."""
    s = np.linspace(0.0, np.linalg.norm(b - a), N)
    t = (b - a) / np.linalg.norm(b - a)
    r = 1 if robot.d == 2 else 3
    w = np.zeros(r)
    w[-1] = rate if robot.is_rigid else 0.0
    return PathSample(s, a + np.outer(s, t), np.broadcast_to(t, (N, robot.d)), np.zeros((N, robot.d)),
                      np.outer(s, w), np.broadcast_to(w, (N, r)), np.zeros((N, r)))


_QUIET = dict(deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate],
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


@settings(max_examples=4, derandomize=True, database=None, **_QUIET)
@given(data=st.data(), motion=st.sampled_from(MOTIONS))
def test_random_robot_polygons_are_the_projection(data, motion):
    random_robot_case(data, motion)


# Derandomized: the same 80 robots every run, so that CI cannot meet a robot whose reference
# is itself wrong (a random 3T robot with attachments of 1e-38 m and a tension floor of 1e-308 N
# is a single point in exact arithmetic, and HiGHS's 1e-10 feasibility tolerance gives it x = 457).
@pytest.mark.slow
@settings(max_examples=80, derandomize=True, database=None, **_QUIET)
@given(data=st.data(), motion=st.sampled_from(MOTIONS))
def test_random_robot_polygons_are_the_projection_many(data, motion):
    random_robot_case(data, motion)


def random_robot_sample(data, motion, points):
    """A random robot of the motion type (gravity and a motor speed limit or not) and ``points``
    points of a random straight segment well inside its frame, turning at a random rate."""
    robot = data.draw(robots(motion=motion, gravity=data.draw(st.booleans())))
    if data.draw(st.booleans()):
        robot = robot.replace(speed_max=np.full(robot.m, data.draw(st.floats(1.0, 200.0))))
    lo, hi = robot.frame_min, robot.frame_max
    f = np.array([data.draw(st.floats(0.3, 0.7)) for _ in range(2 * robot.d)]).reshape(2, -1)
    a, b = lo + f[0] * (hi - lo), lo + f[1] * (hi - lo)
    if np.linalg.norm(b - a) < 1e-3:
        b = a + 0.1 * (hi - lo)
    return robot, turning_sample(robot, a, b, points, data.draw(st.floats(-0.5, 0.5)))


def random_robot_case(data, motion):
    robot, smp = random_robot_sample(data, motion, 5)
    rng = np.random.default_rng(data.draw(st.integers(0, 2**31)))
    for name in ("full", "simplified"):
        cons = formulation.model(robot, name).constraints(smp)
        poly = admissible_polygons(cons)
        check_supports(cons, poly, range(cons.N), rng, directions=8)


def test_statuses_empty_and_unbounded():
    robot = default_robot()
    s = np.linspace(0.0, PATH.length, 5)
    # tensions all but fixed to one value that cannot balance anything: empty everywhere
    weak = robot.replace(tension_min=np.full(robot.m, 100.0), tension_max=np.full(robot.m, 100.001))
    poly = admissible_polygons(formulation.model(weak).constraints(formulation.path_sample(PATH, s)))
    assert np.all(poly.status == "empty")
    lo, hi = poly.u_range(np.zeros(5))
    assert np.all(np.isnan(lo)) and np.all(np.isnan(hi))
    # rows that do not involve x at all, and no cap: unbounded in x
    from dataclasses import replace

    cons = formulation.model(robot).constraints(formulation.path_sample(PATH, s))
    A_eq, A_ub, upper = cons.A_eq.copy(), cons.A_ub.copy(), cons.upper.copy()
    A_eq[:, :, 1] = A_ub[:, :, 1] = 0.0
    upper[:, 1] = np.inf
    free = replace(cons, A_eq=A_eq, A_ub=A_ub, upper=upper)
    poly = admissible_polygons(free)
    assert np.all(poly.status == "unbounded") and not poly.bounded.any()
    assert support_lp(free, 2, (0.0, 1.0))[0] == 3


def test_queries_against_lps():
    """The closed forms over the edges (u range at a speed, x range at an acceleration, the ray)
    against the same questions asked by LPs of the library's solver layer."""
    robot = default_robot()
    s = np.linspace(0.0, PATH.length, 21)
    cons = formulation.model(robot).constraints(formulation.path_sample(PATH, s))
    poly = admissible_polygons(cons)
    k = cons.size
    x = 0.6 * poly.x_max()
    e = np.eye(k)
    from cdpr.solvers import solve

    hi = solve(cons.lp(e[0], {1: x}), "reference").objective
    lo = -solve(cons.lp(-e[0], {1: x}), "reference").objective
    plo, phi_ = poly.u_range(x)
    np.testing.assert_allclose(phi_, hi, rtol=1e-9)
    np.testing.assert_allclose(plo, lo, rtol=1e-9)
    u = 0.5 * plo
    xm = solve(cons.lp(e[1], {0: u}), "reference").objective
    np.testing.assert_allclose(poly.x_range(u)[1], xm, rtol=1e-9)
    d = np.column_stack([0.3 * phi_, 0.5 * x])
    w = poly.ray(d)
    # at w the ray's point is on the boundary: admissible, and a hair beyond it is not
    on = poly.u_range(w * d[:, 1])
    assert np.all(on[1] >= w * d[:, 0] * (1 - 1e-9))
    beyond = (1 + 1e-6) * w
    lo2, hi2 = poly.u_range(beyond * d[:, 1])
    assert np.all(np.isnan(hi2) | (hi2 < beyond * d[:, 0]) | (lo2 > beyond * d[:, 0]))


@pytest.mark.parametrize("variant", ["thesis", "torque-bound", "speed-limited"])
@pytest.mark.parametrize("margin", [0.0, 1e-3])
def test_time_optimal_on_polygons_equals_the_lp_passes(variant, margin):
    robot = default_robot()
    if variant == "torque-bound":
        robot = robot.replace(torque_max=np.full(robot.m, 0.07))
    elif variant == "speed-limited":
        robot = robot.replace(speed_max=np.full(robot.m, 60.0))
    a = time_optimal_motion(robot, PATH, points=41, margin=margin)
    b = time_optimal_motion(robot, PATH, points=41, margin=margin, method="lp")
    assert a.ok and b.ok and a.method == "polygon"
    assert a.duration == pytest.approx(b.duration, rel=1e-9)
    for name in ("speed", "speed_controllable", "speed_limit"):
        p, q = getattr(a, name), getattr(b, name)
        np.testing.assert_allclose(p, q, rtol=1e-9, atol=1e-9 * np.nanmax(np.abs(q)), err_msg=name)
    np.testing.assert_allclose(a.accel, b.accel, rtol=1e-9, atol=1e-9 * np.max(np.abs(b.accel)))
    # the tensions that give a motion are not unique: each method's must give it, within the limits
    for res in (a, b):
        check_forces(robot, PATH, res, margin)


def check_forces(robot, path, res, margin):
    """The tensions and torques at the start of each piece against the point platform's own
    equations, written here from the kinematics: m (d a) = S tau + m g along the straight path,
    and c = r tau + I alpha with alpha = -l_ddot / r, l_ddot = -(u_i . d) a + v^2 (1 - (u_i . d)^2) / l_i;
    the tension range and the torque limits tightened by the margin."""
    from cdpr.kinematics import structure_matrix, unit_vectors

    d = path.direction
    tol_t = 1e-9 * robot.tension_max.max()
    for i in range(res.accel.size):
        p, a, v = res.positions[i], res.accel[i], res.speed[i]
        tau = res.tension[i]
        S = structure_matrix(robot, p)
        force = S @ tau + robot.mass * robot.gravity
        np.testing.assert_allclose(force, robot.mass * a * d, atol=1e-9 * robot.tension_max.max() * robot.m)
        span = robot.tension_max - robot.tension_min
        assert np.all(tau >= robot.tension_min + margin * span - tol_t)
        assert np.all(tau <= robot.tension_max - margin * span + tol_t)
        U = unit_vectors(robot, p)
        ud = U @ d
        lengths = np.linalg.norm(robot.anchors - p, axis=1)
        l_ddot = -ud * a + v**2 * (1.0 - ud**2) / lengths
        c = robot.drum_radius * tau - robot.drum_inertia * l_ddot / robot.drum_radius
        np.testing.assert_allclose(res.torque[i], c, atol=1e-9 * robot.torque_max.max())
        assert np.all(np.abs(c) <= robot.torque_max * (1 - margin) + 1e-9 * robot.torque_max.max())


def test_time_optimal_on_polygons_equals_the_lp_passes_simplified_model_and_infeasible():
    robot = default_robot()
    a = time_optimal_motion(robot, PATH, points=31, model="simplified")
    b = time_optimal_motion(robot, PATH, points=31, model="simplified", method="lp")
    assert a.duration == pytest.approx(b.duration, rel=1e-9)
    np.testing.assert_allclose(a.speed, b.speed, rtol=1e-9, atol=1e-12)
    weak = robot.replace(tension_min=np.full(robot.m, 100.0), tension_max=np.full(robot.m, 100.001))
    a = time_optimal_motion(weak, PATH, points=11)
    b = time_optimal_motion(weak, PATH, points=11, method="lp")
    assert a.status == b.status == "infeasible" and a.message == b.message


@pytest.mark.parametrize("torque_max", [0.3, 0.07])
def test_exact_law_check_on_polygons_equals_the_lps(torque_max):
    robot = default_robot().replace(torque_max=np.full(4, torque_max))
    for duration in (1.2, 1.6, 3.0):
        law = make_law("poly5", duration=duration, length=PATH.length)
        a = check_law(robot, PATH, law, rule="exact", samples=201, method="polygon")
        b = check_law(robot, PATH, law, rule="exact", samples=201, method="lp")
        assert a.feasible == b.feasible
        assert a.min_duration == pytest.approx(b.min_duration, rel=1e-9)
        for name in ("accel_max", "accel_min", "speed_limit"):
            p, q = getattr(a, name), getattr(b, name)
            np.testing.assert_allclose(p, q, rtol=1e-9, atol=1e-9 * np.nanmax(np.abs(q)), err_msg=name)


def test_spatial_robot_on_polygons_equals_the_lp_passes():
    """The 8-cable spatial robot under gravity: support points a hair off the face x >= 0 once left
    near-coincident vertices whose line cut the polygon (the full model's duration 1e-3 long)."""
    from pathlib import Path

    from cdpr.robot_file import load_robot

    robot = load_robot(Path(__file__).resolve().parents[1] / "examples" / "robots" / "spatial_8_cables.yaml")
    path = StraightPath((-1.2, -0.6, 0.7), (1.2, 0.6, 1.3))
    a = time_optimal_motion(robot, path, points=41)
    b = time_optimal_motion(robot, path, points=41, method="lp")
    assert a.duration == pytest.approx(b.duration, rel=1e-9)
    np.testing.assert_allclose(a.speed, b.speed, rtol=1e-9, atol=1e-9 * b.speed.max())


def test_path_with_stops_polygons_of_all_pieces_at_once():
    """A corner (two rest-to-rest pieces): the polygons of both pieces' grids come from one call
    and are those of each piece alone; the motion equals the LP passes'."""
    from motion_paths import Corner

    from cdpr.polygon import admissible_polygons_of

    robot = default_robot()
    path = Corner([1.0, 1.0], [3.5, 3.0], [4.0, 1.0])
    a = time_optimal_motion(robot, path, points=41)
    b = time_optimal_motion(robot, path, points=41, method="lp")
    assert a.ok and b.ok
    assert a.duration == pytest.approx(b.duration, rel=1e-9)
    np.testing.assert_allclose(a.speed, b.speed, rtol=1e-9, atol=1e-9 * b.speed.max())
    prov = formulation.model(robot)
    conses = [prov.constraints(path.sample(np.linspace(lo + 1e-9, hi - 1e-9, n)), 1e-3)
              for lo, hi, n in ((0.0, path.L1, 9), (path.L1, path.length, 7))]
    both = admissible_polygons_of(conses)
    rng = np.random.default_rng(3)
    for cons, poly in zip(conses, both):
        alone = admissible_polygons(cons)
        assert poly.N == cons.N and np.all(poly.count == alone.count)
        for _ in range(8):
            phi = rng.uniform(0, 2 * np.pi)
            d = np.array([np.cos(phi) / cons.scale[0], np.sin(phi) / cons.scale[1]])
            np.testing.assert_allclose(poly.support(d), alone.support(d), rtol=1e-12,
                                       atol=1e-12 * np.abs(alone.support(d)).max())
        assert check_supports(cons, poly, range(cons.N), rng, directions=6) == cons.N


def test_cli_optimal_method(capsys):
    """``cdpr optimal --method`` runs either method, says which (text and JSON), and both give the
    same duration; an unknown method is bad input (exit 2, no traceback). The runs that succeed go
    in this process (the same ``main`` the console script calls, without an interpreter's start
    and import per run); the bad input runs in its own process, where a traceback would show."""
    import json
    import subprocess
    import sys

    from cli_run import run_cli

    out = {}
    for method in ("polygon", "lp"):
        rc, stdout, stderr = run_cli(capsys, "optimal", "--points", "21", "--method", method, "--json")
        assert rc == 0, stderr
        out[method] = json.loads(stdout)
        assert out[method]["method"] == method
    assert out["polygon"]["duration"] == pytest.approx(out["lp"]["duration"], rel=1e-9)
    rc, stdout, _ = run_cli(capsys, "optimal", "--points", "21", "--method", "lp")
    assert rc == 0 and "lp method" in stdout
    proc = subprocess.run([sys.executable, "-m", "cdpr", "optimal", "--method", "simplex"], capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and "--method" in proc.stderr


def test_many_paths_at_once_equal_one_at_a_time():
    """time_optimal_motions: the constraints and polygons of every path's grid points in one call
    each; every motion (a corner with a stop among them) equals time_optimal_motion's alone."""
    from motion_paths import Corner

    from cdpr.time_optimal import time_optimal_motions

    robot = default_robot()
    paths = [StraightPath((1.0, 1.0), (2.5, 2.5)), PATH, Corner([1.0, 1.0], [3.5, 3.0], [4.0, 1.0]),
             StraightPath((4.0, 4.0), (2.5, 2.5))]
    many = time_optimal_motions(robot, paths, points=31)
    assert len(many) == len(paths)
    for p, a in zip(paths, many):
        b = time_optimal_motion(robot, p, points=31)
        assert a.ok and b.ok and a.method == "polygon"
        assert a.duration == pytest.approx(b.duration, rel=1e-9)
        np.testing.assert_allclose(a.speed, b.speed, rtol=1e-9, atol=1e-9 * b.speed.max())
    assert time_optimal_motions(robot, []) == []


def test_badly_conditioned_spatial_robot_against_the_eliminated_lp():
    """A random 3R3T robot on which HiGHS, given the equality rows, answers a support 3.8e-8 of the
    polygon's size too large (its equality rows violated by 7e-10 of their terms): with those rows
    eliminated HiGHS agrees with the polygon to 1e-12 in every direction checked."""
    att = np.array([[5e-324, 1e-10, -1.18662226e-2], [2.61270216e-2, -4.4e-79, 6.51650479e-3],
                    [5.65259522e-2, 2.7e-117, 5.99609848e-2], [5.52827472e-2, 0.0, -2.43291665e-2],
                    [1.84736363e-2, 5.36250992e-2, -4.14015970e-2], [2.54072671e-2, -5.64981246e-2, 0.0],
                    [-5.46115967e-2, 1e-5, -5.68684001e-2]])
    anchors = np.array([[4.76784749, 0.852169205, 0.117103333], [6.7e-45, 3.39144717, 0.0],
                        [9.3e-106, 0.0, 0.153061907], [2.06765360, 1.97960669, 1.30114814],
                        [4.19178642, 0.0, 0.310418011], [1.98280835, 0.0, 0.0], [1.22887802, 0.0, 0.975861107]])
    inertia = np.array([[0.582544406, -1.03177996e-3, 5.83378197e-6], [-1.03177996e-3, 0.495766677, 4.89687955e-6],
                        [5.83378197e-6, 4.89687955e-6, 5.00000011e-3]])
    robot = Robot(motion="spatial-rigid", anchors=anchors, mass=3.1020577354524894, drum_radius=0.04,
                  drum_inertia=0.00070766, tension_min=0.54433264, tension_max=7.58346122, torque_max=5.0,
                  attachments=att, inertia=inertia, frame_min=np.zeros(3),
                  frame_max=np.array([4.76784749, 3.40867682, 1.30114814]))
    lo, hi = robot.frame_min, robot.frame_max
    a = lo + np.array([0.6812348028332091, 0.5922874763733239, 0.31718577857480873]) * (hi - lo)
    b = lo + np.array([0.5457646863218463, 0.39259374136075, 0.4749777183543077]) * (hi - lo)
    smp = turning_sample(robot, a, b, 5, 0.014834927510397056)
    cons = formulation.model(robot, "full").constraints(smp)
    poly = admissible_polygons(cons)
    assert list(poly.status) == ["empty"] * 3 + ["ok"] * 2
    su, sx = cons.scale[:2]
    for i in (3, 4):
        V = poly.vertices[i, : poly.count[i]]
        for phi in np.linspace(0.0, 2 * np.pi, 13)[:-1]:
            d = np.array([np.cos(phi) / su, np.sin(phi) / sx])
            st_, h = support_lp_nullspace(cons, i, d)
            assert st_ == 0
            assert abs(np.max(V @ d) - h) <= 1e-12 * np.max(np.abs(V @ d)) + 1e-14, (i, phi)
