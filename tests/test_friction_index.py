"""Friction in the index, the law check, the max-force index and the time-optimal motion.

Every check is against an independent LP written here from the physics of the planar point robot
on a straight line (no rows of :mod:`cdpr.formulation`): the tensions ``tau`` balance ``m d u``
(``sum tau_i u_i = m d u``, no gravity), the drum rate ``k_i = u_i . d / r`` and its derivative
along the line by finite differences, and each motor torque
``c_i = r tau_i + I (k_i u + k_i' x) + f_v k_i sqrt(x) + f_c sign(k_i)`` within ``+-c_max``; at rest
(``x = 0``) the Coulomb torque is anywhere in the band, so ``|r tau_i + I alpha_i| + f_c <= c_max``.

* Coulomb friction: the index's ranges are exact (every sampled speed in ``[0, v]`` feasible,
  ``v (1 + 1e-6)`` infeasible), in both models;
* viscous friction: the ranges exact too (every sampled speed in ``[0, v]`` feasible, the first
  infeasible one within 1e-5 above), the parabola's first exit where its set has a gap;
* the exact law check's bounds against the LP at the law's own ``(a, v^2)``; its shortest duration
  against a bisection on ``T`` of the LP (the issue's viscous cases, and on the command line); the
  hull rule with viscous friction finite and guaranteed;
* the time-optimal motion: its grid states admissible by the LP, its passes non-increasing, and
  the forward simulation with friction within the limits;
* zero friction gives bit-for-bit today's results.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linprog

import cdpr
from cdpr.law_check import check_law
from cdpr.robot_file import load_robot
from cdpr.time_optimal import time_optimal_motion
from cdpr.trajectory import StraightPath, make_law

START, END = np.array([1.5, 4.0]), np.array([4.0, 1.0])
PATH = StraightPath(START, END)
D = (END - START) / np.linalg.norm(END - START)
TORQUE = "defaults.torque_max=0.08"  # low enough that the motors bind, so friction matters
COULOMB = ["defaults.friction_coulomb=0.01", TORQUE]
VISCOUS = ["defaults.friction_coulomb=0.01", "defaults.friction_viscous=2e-4", TORQUE]


# ---------------------------------------------------------------------------- the independent LP
def _drum_rates(robot, s, p0=START, d=D):
    """k = u . d / r at arc length s from p0 along d, and k' by central differences."""
    def k(si):
        p = p0 + si * d
        u = robot.anchors - p
        u = u / np.linalg.norm(u, axis=1, keepdims=True)
        return u @ d / robot.drum_radius, u
    h = 1e-6
    k0, u = k(s)
    dk = (k(s + h)[0] - k(s - h)[0]) / (2 * h)
    return k0, dk, u


def _lp(robot, s, x, u_acc=None, objective=0.0, p0=START, d=D):
    """Feasibility (u_acc given) or the extreme u (objective +-1) at squared speed x, at arc length
    s along the line from p0 along d; returns (feasible, u)."""
    k, dk, U = _drum_rates(robot, s, p0, d)
    m = robot.m
    r, I = robot.drum_radius, robot.drum_inertia
    fc, fv, cmax = robot.friction_coulomb, robot.friction_viscous, robot.torque_max
    if x > 0:
        fric = fc * np.sign(k) + fv * k * np.sqrt(x)
        up, lo = cmax - fric, cmax + fric
    else:
        up = lo = cmax - fc
    # variables [u, tau]; c_i - friction = r tau_i + I k_i u + I k'_i x
    A_eq = np.zeros((2, 1 + m))
    A_eq[:, 0] = -robot.mass * d
    A_eq[:, 1:] = U.T
    A_ub = np.zeros((2 * m, 1 + m))
    A_ub[:m, 0], A_ub[:m, 1:] = I * k, np.eye(m) * r
    A_ub[m:] = -A_ub[:m]
    b_ub = np.concatenate([up - I * dk * x, lo + I * dk * x])
    bounds = [(u_acc, u_acc) if u_acc is not None else (None, None)] + list(zip(robot.tension_min, robot.tension_max))
    c = np.zeros(1 + m)
    c[0] = -objective
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=np.zeros(2), bounds=bounds, method="highs")
    return res.status == 0, (res.x[0] if res.status == 0 else np.nan)


# ---------------------------------------------------------------------------- the index
@pytest.mark.parametrize("model", ["full", "simplified"])
def test_coulomb_index_is_exact_against_the_independent_lp(model):
    robot = load_robot(None, COULOMB)
    idx = cdpr.index_along_path(robot, START, END, 5, model=model)
    assert idx.friction["exact"] and np.all(idx.status == "ok")
    plain = cdpr.index_along_path(load_robot(None, [TORQUE]), START, END, 5, model=model)
    assert np.all(idx.accel_max <= plain.accel_max) and np.sum(idx.accel_max < plain.accel_max - 0.05) >= 3
    for i, s in enumerate(idx.s):
        for a, v in ((idx.accel_max[i], idx.speed_max_accel[i]), (idx.accel_min[i], idx.speed_max_decel[i])):
            sign = np.sign(a)
            ok, u_star = _lp(robot, s, 0.0, objective=sign)
            assert ok and u_star == pytest.approx(a, rel=1e-7)
            for f in np.linspace(0.0, 1.0, 7):
                assert _lp(robot, s, (f * v) ** 2 * (1 - 1e-9), a * (1 - 1e-9 * sign * np.sign(a)))[0], (i, f)
            assert not _lp(robot, s, (v * (1 + 1e-6)) ** 2, a)[0], (i, v)


def test_viscous_index_ranges_are_exact():
    """The viscous speed ranges are the parabola's exit from the (sqrt(x), x) polygon: every sampled
    speed in [0, v] feasible by the independent LP, and the first infeasible one within 1e-5 above
    (the linearised iteration was up to 0.6 % short)."""
    robot = load_robot(None, VISCOUS[:2])  # tension-limited accelerations: the ranges are positive
    idx = cdpr.index_along_path(robot, START, END, 5)
    assert idx.friction["exact"]  # every range from its polygon
    assert np.all(idx.friction["convergence_accel"] == 0) and np.all(idx.friction["iterations_accel"] == 1)
    gaps = []
    for i, s in enumerate(idx.s):
        for a, v in ((idx.accel_max[i], idx.speed_max_accel[i]), (idx.accel_min[i], idx.speed_max_decel[i])):
            assert 0 < v < np.inf
            for f in np.linspace(0.0, 1.0, 9):
                assert _lp(robot, s, (f * v) ** 2 * (1 - 1e-9), a * (1 - 1e-9 * np.sign(a)))[0], (i, f)
            # the first infeasible speed above v, by bisection
            lo, hi = v, 2 * v
            assert not _lp(robot, s, hi**2, a)[0]
            for _ in range(30):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if _lp(robot, s, mid**2, a)[0] else (lo, mid)
            gaps.append(hi / v - 1)
    assert max(gaps) < 1e-5, gaps


def test_viscous_index_ranges_are_exact_on_a_spatial_robot():
    """The spatial example (8 cables, 3 dof): each viscous speed range admissible just below it and
    not 1e-6 above, by an LP over the rows exact at that speed (FrictionLines.at_speeds, exact at a
    fixed x: test_line_motion_constraints_carry_friction_lines)."""
    from cdpr import formulation
    from cdpr.formulation import U, X
    from cdpr.solvers import STATUS_OPTIMAL, solve

    robot = load_robot(str(Path(__file__).parents[1] / "examples" / "robots" / "spatial_8_cables.yaml"),
                       ["defaults.friction_coulomb=0.01", "defaults.friction_viscous=2e-4"])
    idx = cdpr.index_along_path(robot, [-1.2, -0.6, 0.7], [1.2, 0.6, 1.3], 5)
    assert idx.friction["exact"] and np.all(idx.status == "ok")
    rows = formulation.model(robot, "full").with_lines(formulation.line_sample(idx.positions, idx.direction, s=idx.s))

    def feasible(i, v, u):
        c = rows(formulation.FrictionLines.at_speeds(np.array([v * v])), np.array([i]))
        return solve(c.lp(np.zeros(c.size), {U: u, X: v * v}), "reference").status[0] == STATUS_OPTIMAL

    for a, v in ((idx.accel_max, idx.speed_max_accel), (idx.accel_min, idx.speed_max_decel)):
        for i in range(5):
            inward = a[i] * (1 - 1e-9)
            assert feasible(i, 0.0, inward)
            if v[i] > 0:
                assert feasible(i, 0.5 * v[i], inward) and feasible(i, v[i] * (1 - 1e-9), inward), i
            assert not feasible(i, v[i] * (1 + 1e-6) if v[i] > 0 else 1e-4, a[i]), i  # (a zero range: any speed)


def test_viscous_friction_leaves_no_range_to_a_torque_bound_acceleration():
    """Where the largest acceleration at rest uses a motor's whole torque on the side friction
    costs, any speed adds f_v |k| sqrt(x), with infinite slope at 0: the range is exactly 0."""
    robot = load_robot(None, VISCOUS)
    idx = cdpr.index_along_path(robot, START, END, 3)
    i = 0
    assert idx.speed_max_accel[i] == 0.0
    assert not _lp(robot, idx.s[i], 1e-8, idx.accel_max[i])[0]
    assert idx.speed_max_decel[i] > 1.0


def test_max_force_with_coulomb_friction_is_the_torque_limit_less_the_band():
    from cdpr.indices import max_force

    P = np.array([[1.5, 4.0], [2.5, 2.5], [3.5, 1.5]])
    fric = max_force(load_robot(None, ["defaults.friction_coulomb=0.01", "defaults.torque_max=0.04"]), P, D)
    less = max_force(load_robot(None, ["defaults.torque_max=0.03"]), P, D)
    assert np.allclose(fric.force, less.force, rtol=1e-12)
    assert np.all(fric.force < max_force(load_robot(None, ["defaults.torque_max=0.04"]), P, D).force)


# ---------------------------------------------------------------------------- the trade-off over [0, V]
def _min_exact_max(robot, s, V, sign, speeds=41):
    """The smallest over sampled speeds in [0, V] of the extreme sign * u of the independent LP
    (an upper bound on what holds at every speed; the true minimum over [0, V] is below it)."""
    out = np.inf
    for v in np.concatenate([[0.0], V * np.linspace(0.0, 1.0, speeds)[1:] ** 2, V * np.linspace(0.0, 1.0, speeds)[1:]]):
        ok, u = _lp(robot, s, v**2, objective=sign)
        out = min(out, sign * u if ok else -np.inf)
    return out


@pytest.mark.parametrize("sets, model", [(COULOMB, "full"), (VISCOUS, "full"), (VISCOUS, "simplified"),
                                         (VISCOUS[:2], "full")])
def test_tradeoff_with_friction_against_the_independent_lp(sets, model):
    """The largest (smallest) acceleration guaranteed over [0, V]: admissible at every sampled
    speed by the independent LP (never optimistic); within 1e-4 of the smallest exact extreme at
    those speeds (exact with Coulomb friction alone, to 1e-7)."""
    from cdpr.indices import acceleration_tradeoff

    robot = load_robot(None, sets)
    V = np.array([0.0, 0.7, 2.5])
    tr = acceleration_tradeoff(robot, PATH, V, points=3, model=model)
    viscous = sets is not COULOMB
    assert tr.friction["exact"] is (not viscous) and np.all(tr.status == "ok")
    assert np.all(tr.friction["convergence_max"] <= 1e-4) and np.all(tr.friction["convergence_min"] <= 1e-4)
    if viscous and sets is VISCOUS:
        assert tr.accel_max[0, 2] < tr.accel_max[0, 0] - 0.1  # viscous friction costs acceleration here
        assert np.max(tr.friction["passes_max"]) >= 2
    for i, s in enumerate(tr.s):
        for j, v in enumerate(V):
            for sign, a in ((1.0, tr.accel_max[i, j]), (-1.0, tr.accel_min[i, j])):
                inward = a - sign * 1e-9 * abs(a)
                for x in np.concatenate([[0.0], (v * np.linspace(0.0, 1.0, 11)[1:]) ** 2, (v * 1e-3) ** 2 * np.arange(1, 3)]):
                    assert _lp(robot, s, x, inward)[0], (i, j, sign, x)
                best = _min_exact_max(robot, s, v, sign, speeds=11 if viscous else 2)
                assert sign * a <= best + 1e-9 * abs(a)
                assert best - sign * a <= (1e-4 if viscous else 1e-7) * abs(a), (i, j, sign, best, a)


def test_tradeoff_is_consistent_with_the_index():
    """Over the index's own range [0, v] the trade-off guarantees the index's acceleration: with
    Coulomb friction exactly (both exact), with viscous friction to the trade-off's own tolerance
    of 1e-4 (its answer is a lower bound; the index's range is exact)."""
    from cdpr.indices import acceleration_tradeoff

    for sets, rtol in ((COULOMB, 1e-9), (VISCOUS[:2], 1e-4)):
        robot = load_robot(None, sets)
        idx = cdpr.index_along_path(robot, START, END, 3)
        for i in range(3):
            tr = acceleration_tradeoff(robot, PATH, [idx.speed_max_accel[i]], points=3)
            assert tr.accel_max[i, 0] >= idx.accel_max[i] * (1 - rtol)
            assert tr.accel_max[i, 0] <= idx.accel_max[i] * (1 + 1e-9)  # at most the value at rest


def test_line_motion_constraints_carry_friction_lines():
    """The rows with FrictionLines.at_speeds are exact at those speeds: the largest u at each
    fixed x by linprog over the returned arrays equals the independent LP's."""
    from cdpr.formulation import FrictionLines
    from cdpr.indices import line_motion_constraints

    robot = load_robot(None, VISCOUS)
    s = np.array([0.3, 1.7, 3.2])
    x = np.array([0.0, 0.8, 4.0])
    rows = line_motion_constraints(robot, START + s[:, None] * D, D, friction=FrictionLines.at_speeds(x))
    assert rows["friction_torque"].shape == (3, robot.m, 2)
    for i in range(3):
        bounds = list(zip(rows["lower"][i], rows["upper"][i]))
        bounds[1] = (x[i], x[i])
        c = np.zeros(rows["lower"].shape[1])
        c[0] = -1.0
        res = linprog(c, A_ub=rows["A_ub"][i], b_ub=rows["b_ub"][i], A_eq=rows["A_eq"][i], b_eq=rows["b_eq"][i],
                      bounds=[(None if np.isinf(a) else a, None if np.isinf(b) else b) for a, b in bounds],
                      method="highs")
        ok, u = _lp(robot, s[i], x[i], objective=1.0)
        assert res.status == 0 and ok and res.x[0] == pytest.approx(u, rel=1e-7)


# ---------------------------------------------------------------------------- the law check
def test_exact_law_check_against_the_lp_at_the_laws_own_state():
    robot = load_robot(None, VISCOUS)
    law = make_law("poly5", duration=1.8, length=PATH.length)
    res = check_law(robot, PATH, law, samples=9, rule="exact")
    assert res.friction is not None and res.friction["exact"]
    for j in range(1, 8):
        x = res.speed[j] ** 2
        ok_hi, hi = _lp(robot, res.s[j], x, objective=1.0)
        ok_lo, lo = _lp(robot, res.s[j], x, objective=-1.0)
        assert res.accel_max[j] == pytest.approx(hi, rel=1e-7) and res.accel_min[j] == pytest.approx(lo, rel=1e-7)
        assert _lp(robot, res.s[j], x, res.accel[j])[0] == bool(lo <= res.accel[j] <= hi)
    assert res.feasible


def test_coulomb_shortest_duration_of_the_exact_rule_is_tight():
    robot = load_robot(None, COULOMB)
    law = make_law("poly5", duration=1.54, length=PATH.length)
    res = check_law(robot, PATH, law, samples=21, rule="exact")
    assert res.friction["exact"]

    def admissible(T):
        lw = make_law("poly5", duration=T, length=PATH.length)
        t = np.linspace(0, T, 21)
        s, v, a = lw.evaluate(t)
        return all(_lp(robot, s[j], v[j] ** 2, a[j])[0] for j in range(21))

    T = res.min_duration
    assert admissible(T * (1 + 1e-7)) and not admissible(T * (1 - 1e-4))
    # the index's hull rule guarantees no shorter duration than the exact rule admits
    assert check_law(robot, PATH, law, samples=21, rule="hull").min_duration >= T * (1 - 1e-9)


def test_exact_rule_reusing_the_hull_checks_index_is_the_same_check():
    robot = load_robot(None, VISCOUS)
    law = make_law("poly5", duration=1.8, length=PATH.length)
    hull = check_law(robot, PATH, law, samples=9, rule="hull")
    a = check_law(robot, PATH, law, samples=9, rule="exact")
    b = check_law(robot, PATH, law, samples=9, rule="exact", index=hull.index)
    assert b.index is hull.index and a.min_duration == b.min_duration and a.feasible == b.feasible
    for f in ("accel_max", "accel_min", "speed_limit"):
        assert np.array_equal(getattr(a, f), getattr(b, f), equal_nan=True)
    with pytest.raises(ValueError, match="^index: "):
        check_law(robot, PATH, law, samples=11, rule="exact", index=hull.index)
    with pytest.raises(ValueError, match="^index: "):
        check_law(load_robot(None, VISCOUS), PATH, law, samples=9, rule="exact", index=hull.index)


def test_hull_rule_with_viscous_friction_guarantees_its_shortest_duration():
    """With viscous friction the hull rule is "within both ranges" or under the chord of the inner
    set: the law at its shortest duration is admissible at every sample by the independent LP."""
    robot = load_robot(None, VISCOUS[:2])  # tension-limited: the ranges are positive
    law = make_law("poly5", duration=1.54, length=PATH.length)
    res = check_law(robot, PATH, law, samples=21, rule="hull")
    assert res.friction == {"exact": False, "speed_rule": "both+inner"} and np.isfinite(res.min_duration)
    T = res.min_duration * (1 + 1e-9)
    t = np.linspace(0, T, 21)
    s, v, a = make_law("poly5", duration=T, length=PATH.length).evaluate(t)
    assert all(_lp(robot, s[j], v[j] ** 2, a[j])[0] for j in range(21))


# the issue's cases: the case-study law with a light platform, Coulomb and viscous friction
LIGHT = "platform.mass=0.08"
ISSUE_CASES = [[LIGHT, "defaults.friction_coulomb=0.2", "defaults.friction_viscous=0.0005"],
               [LIGHT, "defaults.friction_coulomb=0.05", "defaults.friction_viscous=0.005"]]


def _law_admissible(robot, T, samples):
    """The poly5 law of duration T admissible at each of its samples by the independent LP."""
    t = np.linspace(0, T, samples)
    s, v, a = make_law("poly5", duration=T, length=PATH.length).evaluate(t)
    return all(_lp(robot, s[j], v[j] ** 2, a[j])[0] for j in range(samples))


def _bisect_duration(robot, samples, lo, hi, rtol=1e-5):
    """The shortest admissible duration by bisection on T with the independent LP (lo not
    admissible, hi admissible); returns the bracket."""
    assert not _law_admissible(robot, lo, samples) and _law_admissible(robot, hi, samples)
    while hi / lo - 1 > rtol:
        mid = np.sqrt(lo * hi)
        lo, hi = (lo, mid) if _law_admissible(robot, mid, samples) else (mid, hi)
    return lo, hi


@pytest.mark.parametrize("sets", ISSUE_CASES)
def test_viscous_shortest_duration_of_the_exact_rule_is_exact(sets):
    """With viscous friction the exact rule's shortest duration is the parabola's exit from the
    (sqrt(w), w) polygon of each sample: never optimistic (the law at it admissible at every sample
    by the independent LP) and within 0.1 % of the LP's bisection on T (measured: 1e-5, its
    bracket; the linearised iteration was 1.2 % and 8.8 % over)."""
    robot = load_robot(None, sets)
    law = make_law("poly5", duration=1.54, length=PATH.length)
    res = check_law(robot, PATH, law, samples=101, rule="exact")
    T = res.min_duration
    assert np.isfinite(T) and _law_admissible(robot, T * (1 + 1e-9), 101)
    lo, hi = _bisect_duration(robot, 101, 0.9 * T, 1.2 * T)
    assert T <= hi * (1 + 1e-3) and T >= lo * (1 - 1e-9)
    # the speed limit at the law's acceleration is exact too: admissible at it, not 1e-5 above
    for j in (10, 30, 50, 70):
        v = res.speed_limit[j]
        assert 0 < v < np.inf
        assert _lp(robot, res.s[j], (v * (1 - 1e-7)) ** 2, res.accel[j])[0]
        assert not _lp(robot, res.s[j], (v * (1 + 1e-5)) ** 2, res.accel[j])[0]


@pytest.mark.parametrize("sets", ISSUE_CASES)
def test_viscous_shortest_duration_on_the_command_line(capsys, sets):
    """`cdpr check --rule exact` at its 501 samples: the law at the printed shortest duration is
    admissible at every sample by the independent LP, 0.1 % shorter it is not."""
    from cli_run import run_cli

    rc, out, _ = run_cli(capsys, "check", "--rule", "exact", "--json", *sum((["--set", s] for s in sets), []))
    assert rc == 1  # the 1.54 s law is too fast
    T = json.loads(out)["min_duration"]
    robot = load_robot(None, sets)
    assert _law_admissible(robot, T * (1 + 1e-9), 501) and not _law_admissible(robot, T * (1 - 1e-3), 501)


@pytest.mark.parametrize("sets", ISSUE_CASES)
def test_viscous_hull_rule_is_finite_and_guaranteed(sets):
    """The hull rule with viscous friction: the index's ranges alone ("within both ranges") give
    no duration where a torque-bound acceleration has a zero range (the first case: it was inf);
    the chord of the inner set of one linearisation does. The law at the hull's shortest
    duration is admissible at every sample by the independent LP, and so is every sample's
    (a, speed_limit) within the index's accelerations; never shorter than the exact rule."""
    robot = load_robot(None, sets)
    law = make_law("poly5", duration=1.54, length=PATH.length)
    res = check_law(robot, PATH, law, samples=101, rule="hull")
    exact = check_law(robot, PATH, law, samples=101, rule="exact", index=res.index)
    T = res.min_duration
    # measured: 7.5 % and 11.5 % above the exact rule (the index's ranges alone: inf and 25 %)
    assert np.isfinite(T) and exact.min_duration * (1 - 1e-9) <= T <= 1.15 * exact.min_duration
    assert _law_admissible(robot, T * (1 + 1e-9), 101)
    for j in range(1, 100, 7):
        a, v = res.accel[j], res.speed_limit[j]
        if res.accel_min[j] <= a <= res.accel_max[j] and v > 0:
            assert _lp(robot, res.s[j], (v * (1 - 1e-9)) ** 2, a)[0], j


def test_viscous_hull_rule_is_finite_where_the_inner_quadrilateral_has_no_range():
    """f_c = 0.26 N m, f_v = 0.004 N m s/rad: the inner set's own extremes are saturated too (its
    quadrilateral's ranges are 0 in mid-motion), and the triangle up to the inner set's top keeps
    the hull rule finite (measured 51.5 s, the exact rule 10.44 s; the quadrilateral alone gave
    1e8 s, the index's ranges alone none): the law at it admissible at every sample by the
    independent LP, and every sample's speed limit within the index's accelerations."""
    robot = load_robot(None, [LIGHT, "defaults.friction_coulomb=0.26", "defaults.friction_viscous=0.004"])
    law = make_law("poly5", duration=1.54, length=PATH.length)
    res = check_law(robot, PATH, law, samples=101, rule="hull")
    T = res.min_duration
    assert np.isfinite(T) and T < 100 and _law_admissible(robot, T * (1 + 1e-9), 101)
    for j in range(1, 100, 3):
        a, v = res.accel[j], res.speed_limit[j]
        if res.accel_min[j] <= a <= res.accel_max[j] and v > 0:
            assert _lp(robot, res.s[j], (v * (1 - 1e-9)) ** 2, a)[0], j


def test_parabola_exit_is_the_end_of_the_piece_from_rest():
    """The parabola (sigma, sigma^2) within a polygon need not be an interval: an edge with b < 0
    and a > 0 (here sigma - zeta <= 0.1) is left at its first root and entered again at its
    second. parabola_exit gives the first exit, checked against the parabola sampled densely;
    and each kind of edge (b > 0, b = 0, a <= 0, an edge through the origin) against the same."""
    from cdpr.indices._viscous_reach import parabola_exit

    box = [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [1.0, 0.0, 3.0], [0.0, 1.0, 9.0]]  # the quadrant, sigma <= 3
    cases = {"gap": [1.0, -1.0, 0.1], "convex": [0.5, 1.0, 2.0], "linear": [2.0, 0.0, 3.0],
             "decreasing": [-1.0, -0.5, 0.5], "through 0": [-1.0, 1.0, 0.0]}
    sig = np.linspace(0.0, 3.0, 300001)
    for name, edge in cases.items():
        E = np.array([box + [edge]])
        V = np.array([[[0.0, 0.0], [3.0, 0.0], [3.0, 9.0], [0.0, 9.0]]])
        got = parabola_exit(E, V)[0]
        inside = np.all(E[0, :, 0, None] * sig + E[0, :, 1, None] * sig**2 <= E[0, :, 2, None] + 1e-12, axis=0)
        first_out = sig[np.argmin(inside)] if not inside.all() else np.inf
        want = min(first_out, 3.0)
        assert got == pytest.approx(want, abs=2e-5), name
    # the gap: out on (0.1127, 0.8873), in again after it; the exit is the first root
    # (to the 1e-12 of the polygon's size a row may be crossed by)
    assert parabola_exit(np.array([box + [cases["gap"]]]), V)[0] == pytest.approx((1 - np.sqrt(0.6)) / 2, rel=1e-6)


def test_coulomb_reference_duration_is_unchanged():
    """Coulomb friction alone was exact before the viscous work and stays so: 2.018314 s."""
    robot = load_robot(None, [LIGHT, "defaults.friction_coulomb=0.25"])
    law = make_law("poly5", duration=1.54, length=PATH.length)
    assert check_law(robot, PATH, law, rule="exact").min_duration == pytest.approx(2.018314, abs=5e-7)


# ---------------------------------------------------------------------------- the time-optimal motion
def _grid_admissible(robot, motion, rtol=1e-6):
    """Each piece's (u_i, x_i) and (u_i, x_i+1) by the LP, the limits eased by rtol (collocation
    with the motion's own margin of 1e-3 inside)."""
    eased = robot.replace(torque_max=robot.torque_max * (1 + rtol), tension_max=robot.tension_max * (1 + rtol),
                          tension_min=robot.tension_min * (1 - rtol))
    x = motion.speed**2
    for i, u in enumerate(motion.accel):
        for j in (i, i + 1):
            if not _lp(eased, motion.s[j], x[j], u)[0]:
                return False
    return True


def test_time_optimal_with_coulomb_friction_is_one_exact_pass():
    robot = load_robot(None, COULOMB)
    m = time_optimal_motion(robot, PATH, points=31)
    assert m.ok and m.friction_exact and m.iterations == 0
    assert m.duration > time_optimal_motion(load_robot(None, [TORQUE]), PATH, points=31).duration
    assert _grid_admissible(robot, m)


def test_time_optimal_with_viscous_friction_passes_and_forward_simulation():
    from cdpr.simulation import verify_law

    robot = load_robot(None, VISCOUS)
    m = time_optimal_motion(robot, PATH, points=31)
    assert m.ok and m.friction_exact is False
    T = np.array(m.pass_durations)
    assert m.iterations == T.size >= 2 and np.all(np.diff(T) <= 1e-12 * T[0])
    assert m.duration == pytest.approx(T[-1], rel=1e-12)
    assert m.convergence <= 1e-4
    assert _grid_admissible(robot, m)
    coulomb = time_optimal_motion(robot.replace(friction_viscous=np.zeros(4)), PATH, points=31)
    assert m.duration > coulomb.duration  # viscous friction costs time here
    v = verify_law(robot, PATH, m.law(), samples=31)
    # within the limits at every comparison time but the last, where the tensions follow the
    # desired ones to 1e-6; at the last one (docs/theory/friction.md) a simulated drum stops about
    # 1e-9 s before T, while the open-loop torque still decelerates it: it reverses, its Coulomb
    # torque flips, and the tensions of that instant are off by less than 2 f_c / r
    ten = v.obtained_tension
    span = robot.tension_max - robot.tension_min
    assert np.all(ten[:-1] >= robot.tension_min - 1e-7 * span) and np.all(ten[:-1] <= robot.tension_max + 1e-7 * span)
    assert np.max(np.abs(ten[:-1] - v.desired_tension[:-1])) < 1e-6
    T_end = v.time[-1]
    late = [e for e in v.events if e["kind"] in ("reversal", "stick") and e["time"] > T_end - 1e-6]
    assert late and all(T_end - 1e-8 < e["time"] < T_end for e in late)
    assert np.max(np.abs(ten[-1] - v.desired_tension[-1])) < 2 * np.max(robot.friction_coulomb / robot.drum_radius)
    assert v.max_position_error < 1e-7 and v.max_torque_ratio <= 1.0 + 1e-9


@pytest.mark.parametrize("sets", [COULOMB, VISCOUS])
def test_time_optimal_with_friction_through_a_stop(sets):
    """A polyline with a corner: the motion stops there (x = 0 inside the path), where the
    Coulomb torque is the whole band. Every grid state, the corner's from both legs, is admissible
    by the independent LP on its leg (the band at x = 0); no other point is at rest."""
    from cdpr.paths import Polyline

    robot = load_robot(None, sets)
    corner = np.array([3.5, 3.0])
    legs = [(START, corner), (corner, END)]
    path = Polyline([START, corner, END])
    m = time_optimal_motion(robot, path, points=25)
    assert m.ok and m.friction_exact is (sets is COULOMB)
    L1 = float(np.linalg.norm(corner - START))
    stop = int(np.argmin(np.abs(m.s - L1)))
    assert m.s[stop] == pytest.approx(L1) and m.speed[stop] == 0.0
    inside = np.ones(m.s.size, dtype=bool)
    inside[[0, stop, -1]] = False
    assert np.all(m.speed[inside] > 0)
    eased = robot.replace(torque_max=robot.torque_max * (1 + 1e-6), tension_max=robot.tension_max * (1 + 1e-6),
                          tension_min=robot.tension_min * (1 - 1e-6))
    x = m.speed**2
    for i, u in enumerate(m.accel):
        a, b = legs[0] if i < stop else legs[1]
        d = (b - a) / np.linalg.norm(b - a)
        s0 = 0.0 if i < stop else L1
        for j in (i, i + 1):
            assert _lp(eased, m.s[j] - s0, x[j], u, p0=a, d=d)[0], (i, j)
    # the band at the corner matters: the Coulomb signs there (x > 0 rows at x = 0) admit more
    assert m.duration > time_optimal_motion(load_robot(None, [TORQUE]), path, points=25).duration


def test_time_optimal_point_at_rest_inside_a_piece_gets_the_band(monkeypatch):
    """A piece whose motion stops at an interior grid point (made to here: the first solution of
    the Coulomb pass and of the first viscous pass report a stop at point 5) is solved again with
    the Coulomb band there (the rows' Coulomb torque undecided, reported 0), and with viscous
    friction x held at 0 there (then by LPs: the polygon would be degenerate)."""
    import dataclasses

    import cdpr.time_optimal as to

    seen = []

    def spying(real):
        def spy(cons, *args):
            pc = real(cons, *args)
            seen.append(cons)
            if len(seen) in (1, 3):
                speed = pc.speed.copy()
                speed[5] = 0.0
                pc = dataclasses.replace(pc, speed=speed)
            return pc
        return spy

    for name in ("_rest_to_rest_polygons", "_rest_to_rest"):
        monkeypatch.setattr(to, name, spying(getattr(to, name)))
    robot = load_robot(None, VISCOUS)
    m = time_optimal_motion(robot, PATH, points=11)
    assert m.ok and len(seen) >= 5
    assert np.all(seen[0].friction[0][5] != 0) and np.all(seen[1].friction[0][5] == 0)  # signs, then the band
    assert np.all(seen[1].friction[0][[4, 6]] != 0) and np.isinf(seen[1].upper[5, 1])  # Coulomb pass: x free
    assert np.all(seen[3].friction[0][5] == 0) and seen[3].upper[5, 1] == 0.0 and seen[3].upper[4, 1] > 0


# ---------------------------------------------------------------------------- zero friction
def test_zero_friction_is_bit_for_bit_today():
    plain = load_robot(None, [TORQUE])
    zero = load_robot(None, [TORQUE, "defaults.friction_coulomb=0", "defaults.friction_viscous=0"])
    for model in ("full", "simplified"):
        a, b = (cdpr.index_along_path(r, START, END, 5, model=model) for r in (plain, zero))
        assert b.friction is None
        for f in ("accel_max", "accel_min", "speed_max_accel", "speed_max_decel"):
            assert np.array_equal(getattr(a, f), getattr(b, f), equal_nan=True)
        assert np.array_equal(a.accel_speed.torque, b.accel_speed.torque, equal_nan=True)
    law = make_law("poly5", duration=1.54, length=PATH.length)
    for rule in ("hull", "exact"):
        a, b = (check_law(r, PATH, law, samples=11, rule=rule) for r in (plain, zero))
        assert a.min_duration == b.min_duration and np.array_equal(a.speed_limit, b.speed_limit, equal_nan=True)
        assert b.friction is None
    a, b = (time_optimal_motion(r, PATH, points=21) for r in (plain, zero))
    assert np.array_equal(a.speed, b.speed) and np.array_equal(a.torque, b.torque) and b.friction_exact is None


# ---------------------------------------------------------------------------- command line
def test_command_line_with_friction(capsys):
    from cdpr.cli import main

    sets = sum((["--set", s] for s in VISCOUS), [])
    assert main(["index", "--points", "3", "--json"] + sets) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["friction"]["exact"] is True and len(out["friction"]["iterations_decel"]) == 3
    assert main(["check", "--rule", "exact", "--samples", "11", "--json"] + sets) in (0, 1)
    out = json.loads(capsys.readouterr().out)
    assert out["friction"]["exact"] is True
    assert main(["optimal", "--points", "21", "--json"] + sets) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["friction"]["iterations"] >= 2 and out["friction"]["pass_durations"][-1] == pytest.approx(out["duration"], rel=1e-12)
    assert main(["optimal", "--points", "21"] + sets) == 0
    assert "passes, durations" in capsys.readouterr().out
