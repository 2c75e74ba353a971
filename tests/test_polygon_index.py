"""The guaranteed-acceleration index read off the admissible polygons (``method='polygon'``,
``cdpr.indices._polygon_index``) against the index's own LPs (``method='lp'``), and the exact law
check that reads its index off the polygons it needs anyway against the LP check.

The tensions at an LP optimum need not be unique: the polygon's are checked to be a solution of
the constraints at the optimum (every row holds, the ``(u, x)`` is the optimum's), and compared to
the LP's (with the active limits) where the optimum's tensions are unique, which the reference LP
decides (the smallest and largest tension of each cable with ``(u, x)`` fixed at the optimum).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cdpr import formulation
from cdpr.formulation import U, X
from cdpr.indices import guaranteed_acceleration
from cdpr.indices import _polygon_index, guaranteed
from cdpr.law_check import check_law
from cdpr.polygon import admissible_polygons
from cdpr.robot_file import default_robot
from cdpr.solvers import STATUS_OPTIMAL, solve
from cdpr.trajectory import StraightPath, make_law

from motion_paths import CircleArc, TurningLine
from strategies import MOTIONS, ring_robot
from test_motion_along_paths import planar_rigid
from test_polygon import _QUIET, case_robot, check_solutions, random_robot_sample, turning_sample

PATH = StraightPath((1.5, 4.0), (4.0, 1.0))
SOLVER = "fast"
FAMILIES = (("accel", "accel_max", None), ("decel", "accel_min", None),
            ("accel_speed", "accel_max", "speed_max_accel"), ("decel_speed", "accel_min", "speed_max_decel"))


def fiber(cons, u, x):
    """Smallest and largest tension (and motor torque variable) of every cable over the solutions
    of ``cons`` with ``(u, x)`` fixed, by the reference solver; NaN where that LP fails (an
    optimum a hair outside after rounding). Shapes (N, k - 2)."""
    k = cons.size
    lo, hi = np.full((cons.N, k - 2), np.nan), np.full((cons.N, k - 2), np.nan)
    for j in range(2, k):
        e = np.eye(k)[j]
        for sign, out in ((1.0, hi), (-1.0, lo)):
            sol = solve(cons.lp(sign * e, {U: u, X: x}), SOLVER)
            out[:, j - 2] = np.where(sol.status == STATUS_OPTIMAL, sign * sol.objective, np.nan)
    return lo, hi


def compare_index(robot, sample, model):
    """The polygon index against the LP index at every point of ``sample``; returns how many
    optima had unique tensions (compared to the LP's) and how many lay inside an edge (not at a
    vertex of the polygon)."""
    lp = guaranteed_acceleration(robot, sample, model=model, method="lp")
    pg = guaranteed_acceleration(robot, sample, model=model, method="polygon")
    assert np.array_equal(lp.status, pg.status)
    cons = formulation.model(robot, model).constraints(sample)
    poly = admissible_polygons(cons)
    xsize = np.where(poly.count > 0, np.nanmax(np.abs(poly.vertices[..., 1]), axis=1, initial=0.0), 0.0)
    xsize = np.maximum(xsize, float(cons.scale[X]) * 1e-6)
    unique = inside = 0
    m, k = robot.m, cons.size
    span = robot.tension_max - robot.tension_min
    for fam, ukey, skey in FAMILIES:
        u_lp, u_pg = getattr(lp, ukey), getattr(pg, ukey)
        np.testing.assert_allclose(u_pg, u_lp, rtol=1e-9, atol=1e-12 * cons.scale[U], err_msg=ukey)
        if skey is None:
            x_lp = x_pg = np.where(np.isfinite(u_lp), 0.0, np.nan)
        else:
            x_lp, x_pg = getattr(lp, skey) ** 2, getattr(pg, skey) ** 2
            fin = np.isfinite(x_lp)
            assert np.array_equal(fin, np.isfinite(x_pg)), skey
            assert np.all(np.abs(x_pg[fin] - x_lp[fin]) <= 1e-9 * np.abs(x_lp[fin]) + 1e-9 * xsize[fin]), skey
        o_lp, o_pg = getattr(lp, fam), getattr(pg, fam)
        pts = np.flatnonzero(np.isfinite(u_pg) & np.isfinite(x_pg))
        if not pts.size:
            continue
        # a solution at the optimum: every row holds, and its (u, x) is the optimum
        Z = np.column_stack([u_pg[pts], x_pg[pts], o_pg.tension[pts]])
        if k == 2 + 2 * m:  # the simplified model's motor torque variables
            Z = np.column_stack([Z, o_pg.torque[pts]])
        c = cons.subset(pts)
        for r, i in enumerate(pts):
            check_solutions(c, r, Z[r : r + 1, :2], Z[r : r + 1])
        np.testing.assert_allclose(o_pg.torque[pts], c.torques(Z), rtol=1e-9, atol=1e-9 * np.nanmax(robot.torque_max))
        # where the optimum's tensions are unique they are the LP's, and so are the active limits
        lo, hi = fiber(c, u_pg[pts], x_pg[pts])
        width = np.max((hi - lo)[:, :m] / span, axis=1)
        one = np.flatnonzero(width <= 1e-9)
        unique += one.size
        np.testing.assert_allclose(o_pg.tension[pts[one]], o_lp.tension[pts[one]], rtol=0, atol=1e-7 * span.max())
        assert np.array_equal(o_pg.active[pts[one]], o_lp.active[pts[one]]), fam
        # the optimum on the polygon: a vertex, or inside an edge
        V = poly.vertices[pts]
        d = np.hypot((V[..., 0] - u_pg[pts, None]) / cons.scale[U], (V[..., 1] - x_pg[pts, None]) / cons.scale[X])
        inside += int(np.sum(np.nanmin(d, axis=1) > 1e-6))
    return unique, inside


@pytest.mark.parametrize("variant", ["thesis", "torque-bound", "speed-limited"])
def test_case_study_index_on_polygons_is_the_lp_index(variant):
    robot = case_robot(variant)
    sample = formulation.path_sample(PATH, np.linspace(0.0, PATH.length, 41))
    for model in ("full", "simplified"):
        unique, _ = compare_index(robot, sample, model)
        assert unique >= 41  # most optima have unique tensions: the comparison is not vacuous


def test_curved_and_rotating_paths_index_on_polygons_is_the_lp_index():
    """On an arc the speed ranges are finite and the acceleration at speed ends inside an upper edge."""
    total_inside = 0
    for robot, path in ((default_robot(), CircleArc((2.75, 2.5), 1.0, 0.0, 2.5)),
                        (planar_rigid(), CircleArc([2.0, 2.0], 0.5, -0.5, 2.5, turn=0.3)),
                        (planar_rigid(), TurningLine([1.6, 1.8], [2.4, 2.2], turn=0.8))):
        sample = formulation.path_sample(path, np.linspace(0.0, path.length, 21))
        for model in ("full", "simplified"):
            _, inside = compare_index(robot, sample, model)
            total_inside += inside
    assert total_inside > 0  # the interpolation between two vertices' solutions is exercised


def random_case(data, motion):
    robot, sample = random_robot_sample(data, motion, 5)
    for model in ("full", "simplified"):
        compare_index(robot, sample, model)


@settings(max_examples=6, derandomize=True, database=None, **_QUIET)
@given(data=st.data(), motion=st.sampled_from(MOTIONS))
def test_random_robots_index_on_polygons_is_the_lp_index(data, motion):
    random_case(data, motion)


@pytest.mark.slow
@settings(max_examples=60, derandomize=True, database=None, **_QUIET)
@given(data=st.data(), motion=st.sampled_from(MOTIONS))
def test_random_robots_index_on_polygons_is_the_lp_index_many(data, motion):
    random_case(data, motion)


# (most of the random robots above hold no platform at all: these seeded ring robots of every
# motion type do, at most of their points; seed 1 with a motor speed limit)
@pytest.mark.parametrize("motion, seed", [("2T", 1), ("2T", 2), ("1R2T", 2), ("3T", 5), ("3R3T", 1), ("3R3T", 2)])
def test_ring_robots_index_on_polygons_is_the_lp_index(motion, seed):
    rng = np.random.default_rng(seed)
    d = 3 if motion in ("3T", "3R3T") else 2
    n = {"2T": 2, "1R2T": 3, "3T": 3, "3R3T": 6}[motion]
    robot = ring_robot(rng, motion, n + 2, gravity="random", attachment_noise=0.1, torque_max_range=(0.5, 5.0))
    if seed == 1:
        robot = robot.replace(speed_max=np.full(robot.m, 30.0))
    a = rng.uniform(-0.3, 0.3, d)
    b = a + rng.uniform(-0.5, 0.5, d)
    sample = turning_sample(robot, a, b, 7, 0.4)
    for model in ("full", "simplified"):
        unique, _ = compare_index(robot, sample, model)
        assert unique >= 10


def test_degenerate_unbounded_and_infeasible_points_go_to_the_lps(monkeypatch):
    """A segment, a point, an unbounded set and a polygon without solutions are handed to the
    LPs (and give their index); an empty polygon is 'infeasible' without them."""
    robot = default_robot()
    sample = formulation.path_sample(PATH, np.linspace(0.0, PATH.length, 8))
    cons = formulation.model(robot).constraints(sample)
    poly = admissible_polygons(cons)
    status = poly.status.astype(object)
    status[1], status[2], status[3] = "segment", "point", "unbounded"
    sols = poly.solutions.copy()
    sols[4, 0] = np.nan
    import dataclasses

    marked = dataclasses.replace(poly, status=status.astype(str), solutions=sols)
    seen = []
    real = _polygon_index._lp_chunk

    def spy(robot_, cons_, solver):
        seen.append(cons_.N)
        return real(robot_, cons_, solver)

    monkeypatch.setattr(_polygon_index, "_lp_chunk", spy)
    st_, outs = _polygon_index.polygon_chunk(robot, cons, marked)
    assert seen == [4]
    st_l, outs_l = guaranteed._lp_chunk(robot, cons, None)
    assert np.array_equal(st_, st_l)
    for fam in outs:
        np.testing.assert_allclose(outs[fam]["value"], outs_l[fam]["value"], rtol=1e-9)
    # a robot whose tensions cannot hold the platform: empty polygons, 'infeasible', no LP
    weak = robot.replace(tension_min=np.full(robot.m, 100.0), tension_max=np.full(robot.m, 100.001))
    cw = formulation.model(weak).constraints(sample)
    seen.clear()
    st_w, outs_w = _polygon_index.polygon_chunk(weak, cw, admissible_polygons(cw))
    assert seen == [] and np.all(st_w == "infeasible")
    assert np.array_equal(st_w, guaranteed._lp_chunk(weak, cw, None)[0])
    assert np.all(np.isnan(outs_w["accel"]["value"]))


def test_a_real_segment_goes_to_the_lps():
    """Three tensions held within 1e-9 N of a value that balances the platform leave a segment
    along x at (nearly) one acceleration: the LPs' index."""
    robot = default_robot()
    sample = formulation.path_sample(PATH, np.linspace(1.0, 1.0 + 1e-7, 3))
    t = np.array([0.3, 0.3, 0.33716408, 0.3])  # between the optima at rest of the first point
    lo, hi = robot.tension_min.copy(), robot.tension_max.copy()
    lo[:3], hi[:3] = t[:3] - 1e-9, t[:3] + 1e-9
    robot = robot.replace(tension_min=lo, tension_max=hi)
    poly = admissible_polygons(formulation.model(robot).constraints(sample))
    assert np.all(poly.status == "segment")
    lp = guaranteed_acceleration(robot, sample, method="lp")
    pg = guaranteed_acceleration(robot, sample, method="polygon")
    assert np.all(lp.status == "ok") and np.all(lp.speed_max_accel > 1.0)
    for f in ("accel_max", "accel_min", "speed_max_accel", "speed_max_decel"):
        np.testing.assert_allclose(getattr(pg, f), getattr(lp, f), rtol=1e-12)


def test_friction_robot_polygon_method_is_the_lp_index():
    robot = default_robot().replace(friction_coulomb=np.full(4, 0.01))
    sample = formulation.path_sample(PATH, np.linspace(0.0, PATH.length, 5))
    lp = guaranteed_acceleration(robot, sample, method="lp")
    pg = guaranteed_acceleration(robot, sample, method="polygon")
    for f in ("accel_max", "accel_min", "speed_max_accel", "speed_max_decel"):
        np.testing.assert_array_equal(getattr(pg, f), getattr(lp, f))
    with pytest.raises(ValueError, match="method"):
        guaranteed_acceleration(robot, sample, method="simplex")


def same_check(a, b):
    assert a.feasible == b.feasible
    assert a.min_duration == pytest.approx(b.min_duration, rel=1e-9)
    for name in ("accel_max", "accel_min", "speed_limit"):
        p, q = getattr(a, name), getattr(b, name)
        np.testing.assert_allclose(p, q, rtol=1e-9, atol=1e-9 * np.nanmax(np.abs(q)), err_msg=name)
    # the index's speed ranges as squared speeds (a zero range is zero to rounding in x, which a
    # square root would make 1e-7 m/s)
    for name in ("speed_max_accel", "speed_max_decel"):
        p, q = getattr(a, name) ** 2, getattr(b, name) ** 2
        np.testing.assert_allclose(p, q, rtol=1e-9, atol=1e-9 * np.nanmax(q), err_msg=name)
    for key, q in b.margins.items():
        assert a.margins[key] == pytest.approx(q, rel=1e-9, abs=1e-9), key
    assert (a.first_violation is None) == (b.first_violation is None)
    if b.first_violation is not None:
        fa, fb = a.first_violation, b.first_violation
        assert fa["time"] == fb["time"] and fa["limit"] == fb["limit"]
        for key in ("value", "bound"):
            assert (fa[key] is None and fb[key] is None) or fa[key] == pytest.approx(fb[key], rel=1e-9, abs=1e-9)
    assert np.array_equal(a.index.status, b.index.status)


@pytest.mark.parametrize("variant", ["thesis", "torque-bound", "speed-limited"])
def test_exact_check_with_the_index_off_its_polygons_is_the_lp_check(variant):
    robot = case_robot(variant)
    for duration in (1.2, 1.6, 3.0):  # infeasible, feasible, slow
        law = make_law("poly5", duration=duration, length=PATH.length)
        a = check_law(robot, PATH, law, rule="exact", samples=201, method="polygon")
        b = check_law(robot, PATH, law, rule="exact", samples=201, method="lp")
        same_check(a, b)


@pytest.mark.parametrize("case", ["arc", "turning body"])
def test_exact_check_on_a_curve_and_chunked_is_the_lp_check(monkeypatch, case):
    if case == "arc":
        robot, path, T = default_robot(), CircleArc((2.75, 2.5), 1.0, 0.0, 2.5), 2.5
    else:
        robot, path, T = planar_rigid(), TurningLine([1.6, 1.8], [2.4, 2.2], turn=0.8), 1.0
    law = make_law("poly5", duration=T, length=path.length)
    b = check_law(robot, path, law, rule="exact", samples=101, method="lp")
    monkeypatch.setattr(formulation, "CHUNK_POINTS", 40)  # three chunks
    a = check_law(robot, path, law, rule="exact", samples=101, method="polygon")
    same_check(a, b)


def test_exact_check_keeps_a_given_index():
    robot = default_robot()
    law = make_law("poly5", duration=1.6, length=PATH.length)
    first = check_law(robot, PATH, law, rule="hull", samples=51)
    again = check_law(robot, PATH, law, rule="exact", samples=51, method="polygon", index=first.index)
    assert again.index is first.index
    same_check(again, check_law(robot, PATH, law, rule="exact", samples=51, method="lp"))


def test_index_on_the_numpy_walks_polygons_is_the_lp_index():
    from cdpr import _numba

    sample = formulation.path_sample(PATH, np.linspace(0.0, PATH.length, 21))
    with _numba.mode("off"):
        unique, _ = compare_index(case_robot("torque-bound"), sample, "full")
    assert unique >= 21


@pytest.mark.parametrize("variant", ["thesis", "speed-limited"])
def test_workspace_map_on_polygons_is_the_lp_map(variant):
    """Both kinds of map (one direction, the worst case over directions) with the index read off
    the polygons equal the LP maps: the statuses, every value to 1e-9 of its largest, and the worst
    direction wherever no other direction comes within 1e-9 of it (along the axes the grid has
    cells where no tension holds the platform: empty sets, proved so without an LP)."""
    from cdpr.workspace import workspace_map

    robot = case_robot(variant)
    for kw in ({"direction": [1.0, 0.0]}, {"directions": 4}):
        a = workspace_map(robot, resolution=12, method="lp", **kw)
        b = workspace_map(robot, resolution=12, method="polygon", **kw)
        assert (a.method, b.method) == ("lp", "polygon")
        assert np.array_equal(a.status, b.status)
        assert (a.status != "ok").any() and (a.status == "ok").any()
        for k, x in a.values.items():
            y = b.values[k]
            if k == "direction_worst":
                continue
            scale = np.nanmax(np.abs(np.where(np.isfinite(x), x, np.nan)))
            assert np.array_equal(np.isnan(x), np.isnan(y)) and np.array_equal(np.isinf(x), np.isinf(y)), k
            fin = np.isfinite(x)
            assert np.all(np.abs(x[fin] - y[fin]) <= 1e-9 * scale), k
        if "direction_worst" in a.values:
            # the polygons' worst direction of each cell gives the LPs' worst value there (where two
            # directions tie to rounding either may be named)
            one = {q: workspace_map(robot, [np.cos(q), np.sin(q)], resolution=12, method="lp").values
                   for q in (0.0, np.pi / 2)}
            th = b.values["direction_worst"]
            ok = np.isfinite(th) & np.isfinite(a.values["accel_worst"])
            assert ok.any()
            for i in zip(*np.nonzero(ok)):
                q = float(th[i])
                base = q if q < np.pi - 1e-12 else q - np.pi
                key = min(one, key=lambda t: abs(t - base))
                v = one[key]["accel_max"][i] if q < np.pi - 1e-12 else -one[key]["accel_min"][i]
                assert abs(v - a.values["accel_worst"][i]) <= 1e-9 * np.nanmax(np.abs(a.values["accel_worst"])), i
    with pytest.raises(ValueError, match="method"):
        workspace_map(robot, [1.0, 0.0], resolution=4, method="polygons")


def test_command_line_polygons_gives_the_lp_numbers(capsys):
    import json

    from cli_run import run_cli

    runs = {}
    for extra in ((), ("--polygons",)):
        rc, out, err = run_cli(capsys, "map", "--direction", "1,0", "--resolution", "10", "--json", *extra)
        assert rc == 0, err
        runs[extra] = json.loads(out)
    a, b = runs[()], runs[("--polygons",)]
    assert (a["method"], b["method"]) == ("lp", "polygon")
    for k in ("accel_max", "accel_min", "speed_max_accel", "speed_max_decel"):
        x, y = (np.array(r["values"][k], dtype=float) for r in (a, b))
        assert np.allclose(x, y, rtol=1e-9, atol=1e-9 * np.nanmax(np.abs(x)), equal_nan=True), k
    rc, out, _ = run_cli(capsys, "index", "--points", "11", "--json", "--polygons")
    rc0, out0, _ = run_cli(capsys, "index", "--points", "11", "--json")
    assert rc == rc0 == 0
    x, y = json.loads(out), json.loads(out0)
    assert np.allclose(x["accel_max"], y["accel_max"], rtol=1e-9) and np.allclose(x["speed_max_accel"], y["speed_max_accel"], rtol=1e-9)
    rc, out, err = run_cli(capsys, "index", "--polygons", "--speed", "1")
    assert rc == 2 and "--polygons" in err and "Traceback" not in err and out == ""
