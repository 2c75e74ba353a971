"""The compiled kernels (numba, the optional extra ``cdpr[fast]``) against the numpy code they
replace: the admissible polygons (the same vertices, half-planes, statuses and vertex solutions),
the time-optimal motion (the same durations, speeds and tensions), and the exact law check;
and when the kernels are used (``CDPR_NUMBA``, the command line's ``'auto'``).

The numpy walk and the support LPs are in turn held to HiGHS in ``tests/test_polygon.py``, which
runs on the compiled kernels where numba is installed and on the numpy walk in one case.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from cdpr import _numba, formulation
from cdpr.law_check import check_law
from cdpr.polygon import admissible_polygons, admissible_polygons_of
from cdpr.robot_file import default_robot
from cdpr.time_optimal import time_optimal_motion, time_optimal_motions
from cdpr.trajectory import StraightPath, make_law

from strategies import MOTIONS
from test_polygon import check_forces, check_solutions, random_robot_sample

pytest.importorskip("numba")

PATH = StraightPath((1.5, 4.0), (4.0, 1.0))


def both(f):
    """``f()`` on the numpy code and on the compiled kernels."""
    with _numba.mode("off"):
        a = f()
    with _numba.mode("on"):
        b = f()
    return a, b


def assert_same_polygons(a, b, cons, rtol=1e-11, degenerate=True):
    """The same sets: statuses, vertex counts, and the vertices (each hull may start at another
    vertex: aligned by the nearest one) to ``rtol`` of the polygon's size, the half-planes at the
    aligned vertices; the compiled walk's vertex solutions (tensions and torques) give the vertices
    and hold every row (they need not be the numpy walk's: a vertex of the polygon can be the
    image of a face of tensions, and the two walks can reach it from different bases)."""
    thin = np.isin(a.status, ("segment", "point")) | np.isin(b.status, ("segment", "point"))
    keep = np.ones(a.N, dtype=bool) if degenerate else ~thin
    assert np.array_equal(a.status[keep], b.status[keep])
    assert np.array_equal(a.count[keep], b.count[keep])
    assert np.array_equal(a.edge_count[keep], b.edge_count[keep])
    for i in np.flatnonzero(keep):
        n = int(a.count[i])
        if n == 0:
            continue
        # in the formulation's scaled (u~, x~), where both are of order one (a segment of no width
        # in u is compared at the size of the polygon, not of its width)
        A, B = a.vertices[i, :n] / cons.scale[:2], b.vertices[i, :n] / cons.scale[:2]
        k = int(np.argmin(np.abs(B - A[0]).sum(axis=1)))
        B = np.roll(B, -k, axis=0)
        assert np.all(np.abs(A - B) <= rtol * max(np.max(np.abs(A)), 1e-300)), i
        size = np.max(np.abs(a.vertices[i, :n]), axis=0)
        if a.status[i] == "ok":
            Ea, Eb = a.edges[i, :n], np.roll(b.edges[i, :n], -k, axis=0)
            scale = np.abs(Ea[:, :2]) @ size + np.abs(Ea[:, 2])
            assert np.all(np.abs(Ea[:, :2] - Eb[:, :2]) @ size + np.abs(Ea[:, 2] - Eb[:, 2])
                          <= 1e-9 * np.maximum(scale, 1e-300)), i
            check_solutions(cons, i, b.vertices[i, :n], b.solutions[i, :n])


def variant(name):
    """The case study's robot, or with weaker motors, motor speed limits, no gravity or friction."""
    robot = default_robot()
    changes = {"thesis": {}, "torque-bound": {"torque_max": np.full(robot.m, 0.07)},
               "speed-limited": {"speed_max": np.full(robot.m, 60.0)}, "gravity-off": {"gravity": np.zeros(robot.d)},
               "coulomb": {"friction_coulomb": np.full(robot.m, 0.01)},
               "viscous": {"friction_coulomb": np.full(robot.m, 0.01), "friction_viscous": np.full(robot.m, 2e-4)}}
    return robot.replace(**changes[name])


@pytest.mark.parametrize("name", ["thesis", "torque-bound", "speed-limited", "gravity-off"])
@pytest.mark.parametrize("model", ["full", "simplified"])
def test_case_study_polygons_equal_the_numpy_walk(name, model):
    robot = variant(name)
    s = np.linspace(0.0, PATH.length, 301)
    cons = formulation.model(robot, model).constraints(formulation.path_sample(PATH, s), 1e-3)
    a, b = both(lambda: admissible_polygons(cons))
    assert np.all(b.status == "ok") and b.lps == 0  # no seed LP: the compiled walk starts by itself
    assert a.lps > 0
    assert_same_polygons(a, b, cons)


_QUIET = dict(deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate],
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def random_case(data, motion):
    robot, smp = random_robot_sample(data, motion, 9)
    for name in ("full", "simplified"):
        cons = formulation.model(robot, name).constraints(smp)
        assert_same_polygons(*both(lambda: admissible_polygons(cons)), cons, rtol=1e-9, degenerate=False)


@settings(max_examples=8, derandomize=True, database=None, **_QUIET)
@given(data=st.data(), motion=st.sampled_from(MOTIONS))
def test_random_robot_polygons_equal_the_numpy_walk(data, motion):
    random_case(data, motion)


# Sets without area (a segment, a point) of random robots are not compared: the random robots
# include near-singular ones (a 3R3T platform with attachments 1e-7 m apart), where such a set is
# a sliver 1e-10 wide whose length is rounding's to decide: HiGHS gives different lengths on the
# formulation and on its equality-eliminated form, and so do the two walks. Derandomized, as the
# polygon tests against HiGHS are, so that CI meets the same robots every run.
@pytest.mark.slow
@settings(max_examples=100, derandomize=True, database=None, **_QUIET)
@given(data=st.data(), motion=st.sampled_from(MOTIONS))
def test_random_robot_polygons_equal_the_numpy_walk_many(data, motion):
    random_case(data, motion)


def test_empty_unbounded_and_bad_points_go_where_the_numpy_walk_sends_them():
    """Points the compiled walk does not close (nothing admissible, no bound on x, a pose outside
    the frame) get the statuses of the numpy path, and the others the same polygons."""
    from dataclasses import replace

    robot = default_robot()
    s = np.linspace(0.0, PATH.length, 13)
    sample = formulation.path_sample(PATH, s)
    cons = formulation.model(robot).constraints(sample, 1e-3)
    # tensions all but fixed to one value that cannot balance anything: empty everywhere
    weak = robot.replace(tension_min=np.full(robot.m, 100.0), tension_max=np.full(robot.m, 100.001))
    weak = formulation.model(weak).constraints(sample, 1e-3)
    # rows without x and no cap at every other point: unbounded in x there
    A_eq, A_ub, upper = cons.A_eq.copy(), cons.A_ub.copy(), cons.upper.copy()
    A_eq[::2, :, 1] = A_ub[::2, :, 1] = 0.0
    upper[::2, 1] = np.inf
    free = replace(cons, A_eq=A_eq, A_ub=A_ub, upper=upper)
    # the last points outside the frame
    long = StraightPath((1.5, 4.0), (4.0, -1.0))
    out = formulation.model(robot).constraints(formulation.path_sample(long, np.linspace(0.0, long.length, 13)), 1e-3)
    got = {}
    for name, c in (("ok", cons), ("weak", weak), ("free", free), ("out", out)):
        a, b = both(lambda: admissible_polygons(c))
        assert_same_polygons(a, b, c)
        got[name] = b.status
    assert set(got["weak"]) == {"empty"}
    assert set(got["free"][::2]) == {"unbounded"} and set(got["free"][1::2]) == {"ok"}
    assert "outside_frame" in set(got["out"]) and "ok" in set(got["out"])



def test_empty_sets_proved_by_the_walks_are_those_of_the_support_lps():
    """A grid of the case study moving along x, whose lowest row no tensions can hold: the compiled
    walk proves those sets empty by itself (no LP), the batched walk from one infeasible seed LP a
    point; both give the support LPs' statuses (HiGHS settling every infeasible LP), and the other
    points the same polygons."""
    from cdpr.polygon import _lp_polygons
    from cdpr.workspace import map_grid

    robot = default_robot()
    P = map_grid(robot, 12, None, None, "xy", None)[4].reshape(-1, 2)
    cons = formulation.model(robot).constraints(formulation.line_sample(P, np.array([1.0, 0.0])))
    ref = _lp_polygons(cons)
    empty = ref.status == "empty"
    assert 0 < empty.sum() < cons.N
    a, b = both(lambda: admissible_polygons(cons))
    assert b.lps == 0  # proved without an LP
    assert a.lps <= (cons.N - empty.sum()) // 10 + empty.sum() + 10  # one LP for each empty point, a few seeds
    for p in (a, b):
        assert np.array_equal(p.status, ref.status)
        assert np.all(p.count[empty] == 0) and np.all(p.edges[empty, 0] == (0.0, 0.0, -1.0))
        assert np.all(np.isnan(p.u_range(np.zeros(cons.N))[1][empty]))
    assert_same_polygons(a, b, cons)

def test_blocks_of_points():
    """More points than a block of the compiled walk (each block starts from the box): the same
    polygons as the numpy walk on both sides of the boundary."""
    from cdpr.polygon import _compiled

    robot = default_robot()
    N = _compiled.BLOCK + 101
    s = np.linspace(0.0, PATH.length, N)
    cons = formulation.model(robot, "simplified").constraints(formulation.path_sample(PATH, s), 1e-3)
    a, b = both(lambda: admissible_polygons(cons))
    assert np.all(b.status == "ok") and b.lps == 0
    sel = np.r_[0:50, _compiled.BLOCK - 50:_compiled.BLOCK + 50, N - 50:N]
    assert_same_polygons(a.subset(sel), b.subset(sel), cons.subset(sel))


def test_pieces_of_a_path_at_once():
    robot = default_robot()
    s = np.linspace(0.0, PATH.length, 51)
    conses = [formulation.model(robot).constraints(formulation.path_sample(PATH, s[a:b]), 1e-3)
              for a, b in ((0, 20), (20, 51))]
    pa, pb = both(lambda: admissible_polygons_of(conses))
    for a, b, c in zip(pa, pb, conses):
        assert_same_polygons(a, b, c)


def assert_same_motion(a, b, forces=True):
    """The same motion; with ``forces`` the same tensions and torques too, else (many paths at
    once, where a polygon's vertex can be reached from other bases: the tensions at a vertex are
    one choice among many) the compiled motion's forces held to the platform's equations."""
    assert a.status == b.status
    assert abs(a.duration - b.duration) <= 1e-12 * a.duration
    for f in ("speed", "accel", "speed_controllable", "speed_limit") + (("tension", "torque") if forces else ()):
        x, y = getattr(a, f), getattr(b, f)
        assert np.allclose(x, y, rtol=1e-9, atol=1e-9 * np.nanmax(np.abs(x)), equal_nan=True), f
    if not forces and b.ok:
        check_forces(b.robot, b.path, b, 1e-3)


@pytest.mark.parametrize("name", ["thesis", "torque-bound", "speed-limited", "coulomb", "viscous"])
def test_time_optimal_motion_equals_the_numpy_passes(name):
    robot = variant(name)
    a, b = both(lambda: time_optimal_motion(robot, PATH, points=201))
    assert a.status == "ok"
    assert_same_motion(a, b)


def test_time_optimal_motion_along_curves_and_many_paths_equals_the_numpy_passes():
    from pathlib import Path

    from cdpr.paths import load_path

    robot = default_robot()
    circle = load_path(Path(__file__).resolve().parents[1] / "examples" / "paths" / "circle.yaml")
    assert_same_motion(*both(lambda: time_optimal_motion(robot, circle, points=201)))
    paths = [StraightPath((x, y), (2.5, 2.5)) for x in np.linspace(0.5, 4.5, 7) for y in np.linspace(0.5, 4.5, 7)
             if (x, y) != (2.5, 2.5)]
    ma, mb = both(lambda: time_optimal_motions(robot, paths, points=41))
    for a, b in zip(ma, mb):
        assert_same_motion(a, b, forces=False)


def test_infeasible_paths_fail_where_the_numpy_passes_fail():
    robot = default_robot().replace(torque_max=np.full(4, 0.01))
    a, b = both(lambda: time_optimal_motion(robot, PATH, points=51))
    assert a.status == b.status == "infeasible"
    assert a.message == b.message
    # many at once (one call of the compiled passes for all), one outside the frame among them
    paths = [PATH, StraightPath((1.0, 1.0), (2.5, 2.5)), StraightPath((1.0, 1.0), (6.0, 1.0))]
    ma, mb = both(lambda: time_optimal_motions(robot, paths, points=31))
    assert [m.status for m in ma] == [m.status for m in mb] == ["infeasible", "infeasible", "outside_frame"]
    assert [m.message for m in ma] == [m.message for m in mb]


def test_exact_law_check_on_compiled_polygons_equals_the_lps():
    robot = default_robot()
    law = make_law("poly5", duration=1.6, length=PATH.length)
    lp = check_law(robot, PATH, law, rule="exact", samples=301, method="lp")
    with _numba.mode("on"):
        auto = check_law(robot, PATH, law, rule="exact", samples=301)
    with _numba.mode("off"):
        off = check_law(robot, PATH, law, rule="exact", samples=301)
    assert abs(auto.min_duration - lp.min_duration) <= 1e-9 * lp.min_duration
    assert off.min_duration == lp.min_duration  # 'auto' without the kernels is the LPs
    for f in ("accel_max", "accel_min", "speed_limit"):
        x, y = getattr(lp, f), getattr(auto, f)
        assert np.allclose(x, y, rtol=1e-9, atol=1e-9 * np.nanmax(np.abs(x)), equal_nan=True), f



def test_polygon_queries_equal_the_numpy_queries():
    """The compiled queries (:meth:`Polygons.u_range`, ``x_range``, ``ray``) give the numpy
    queries' values bit for bit, on polygons, empty sets, unbounded and bad points, segments, and
    at speeds and accelerations inside, outside, on the vertices and NaN."""
    from dataclasses import replace

    from cdpr.polygon.result import _merge

    robot = default_robot()
    s = np.linspace(0.0, PATH.length, 41)
    cons = formulation.model(robot).constraints(formulation.path_sample(PATH, s), 1e-3)
    weak = robot.replace(tension_min=np.full(robot.m, 100.0), tension_max=np.full(robot.m, 100.001))
    weak = formulation.model(weak).constraints(formulation.path_sample(PATH, s), 1e-3)
    A_ub, upper = cons.A_ub.copy(), cons.upper.copy()
    A_eq = cons.A_eq.copy()
    A_eq[::3, :, 1] = A_ub[::3, :, 1] = 0.0
    upper[::3, 1] = np.inf
    free = replace(cons, A_eq=A_eq, A_ub=A_ub, upper=upper)
    parts = [admissible_polygons(c) for c in (cons, weak, free)]
    # a segment (x = 0 only) and a point, as the hull classifies them
    seg = replace(cons, upper=np.where(np.arange(cons.size) == 1, 0.0, cons.upper))
    parts.append(admissible_polygons(seg.subset(np.arange(5))))
    N = sum(p.N for p in parts)
    o, pieces = 0, []
    for p in parts:
        pieces.append((np.arange(o, o + p.N), p))
        o += p.N
    poly = _merge(N, pieces)
    assert {"ok", "empty", "unbounded", "segment"} <= set(poly.status)
    rng = np.random.default_rng(3)
    xmax = np.nan_to_num(poly.x_max(), nan=1.0)
    lo0, hi0 = poly.u_range(np.zeros(N))
    lo0 = np.nan_to_num(lo0, nan=0.0, posinf=0.0, neginf=0.0)
    span = np.nan_to_num(hi0 - lo0, nan=1.0, posinf=1.0, neginf=1.0) + 1.0
    vx = np.where(np.isnan(poly.vertices[:, 0, 1]), 0.0, poly.vertices[:, 0, 1])
    vu = np.where(np.isnan(poly.vertices[:, 0, 0]), 0.0, poly.vertices[:, 0, 0])
    for trial in range(4):
        x = [rng.uniform(-0.1, 1.2, N) * xmax, vx, np.full(N, np.nan), np.zeros(N)][trial]
        u = [lo0 + rng.uniform(-0.2, 1.2, N) * span, vu, np.full(N, np.nan), np.zeros(N)][trial]
        d = np.column_stack([u, np.abs(x)])
        for q in (lambda: poly.u_range(x), lambda: poly.x_range(u), lambda: poly.ray(d)):
            a, b = both(q)
            a, b = np.atleast_2d(a), np.atleast_2d(b)
            assert np.array_equal(a, b, equal_nan=True), trial
        assert np.isfinite(poly.u_range(x)[1]).any() or trial == 2

def _run(code, env_value):
    env = dict(os.environ)
    env.pop("CDPR_NUMBA", None)
    if env_value is not None:
        env["CDPR_NUMBA"] = env_value
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)


def test_command_line_loads_numba_only_for_large_batches():
    """A small ``cdpr optimal`` runs on numpy (no second of loading numba), ``CDPR_NUMBA=1``
    makes it compiled, with the same duration; an unknown value is one line and exit 2."""
    code = ("import sys, json, io, contextlib\nfrom cdpr.cli import main\nbuf = io.StringIO()\n"
            "with contextlib.redirect_stdout(buf):\n    rc = main(['optimal', '--points', '51', '--json'])\n"
            "print(json.dumps({'rc': rc, 'numba': 'numba' in sys.modules, "
            "'T': json.loads(buf.getvalue())['duration']}))")
    runs = {v: _run(code, v) for v in (None, "1", "0")}
    out = {v: json.loads(r.stdout.strip().splitlines()[-1]) for v, r in runs.items()}
    assert out[None]["rc"] == 0 and not out[None]["numba"]
    assert out["1"]["numba"] and not out["0"]["numba"]
    assert abs(out["1"]["T"] - out[None]["T"]) <= 1e-12 * out[None]["T"] and out["0"]["T"] == out[None]["T"]
    bad = subprocess.run([sys.executable, "-m", "cdpr", "optimal", "--points", "11"], capture_output=True, text=True,
                         env={**os.environ, "CDPR_NUMBA": "fast"}, timeout=300)
    assert bad.returncode == 2
    assert bad.stderr.strip().count("\n") == 0 and "CDPR_NUMBA" in bad.stderr and "Traceback" not in bad.stderr


def test_modes():
    with _numba.mode("off"):
        assert _numba.kernel("cdpr.polygon._compiled", points=10**6) is None
    with _numba.mode("auto"):
        # numba is loaded in this process by now (the tests above); auto still decides by the
        # batch alone, so that a call gives the same bits whatever ran before it
        assert "numba" in sys.modules
        assert _numba.kernel("cdpr.polygon._compiled", points=2) is None
        assert _numba.kernel("cdpr.polygon._compiled", points=_numba.AUTO_POINTS) is not None
    with pytest.raises(ValueError, match="mode"):
        with _numba.mode("fast"):
            pass


def test_a_block_mode_stays_in_its_thread():
    """``mode`` is per thread: a block switching the kernels off does not switch them off for work
    another thread does meanwhile."""
    import threading

    seen = {}
    inside, done = threading.Event(), threading.Event()

    def other():
        inside.wait(10)
        seen["other"] = _numba.current_mode()
        done.set()

    t = threading.Thread(target=other)
    t.start()
    with _numba.mode("off"):
        inside.set()
        done.wait(10)
        seen["here"] = _numba.current_mode()
    t.join(10)
    assert seen == {"other": "on", "here": "off"} and _numba.current_mode() == "on"
