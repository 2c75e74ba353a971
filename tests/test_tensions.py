"""Tension distribution, checked against independent computations.

Random robots of the four motion types get a wrench that is feasible by construction
(``w = S tau*`` with ``tau*`` inside the limits); every method's answer must then satisfy
``S tau = w`` and the limits, the LP optima must equal an independent HiGHS solve of the original
problem over the tensions, the QP must equal a brute-force active-set enumeration, and the closed
forms must equal their formulas.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.linalg import null_space
from scipy.optimize import linprog, minimize

from cdpr.kinematics import structure_matrix
from cdpr.robot import MOTION_ALIASES, MOTION_TYPES, Robot
from cdpr.robot_file import default_robot
from cdpr.tensions import TENSION_METHODS, distribute_tensions

MOTIONS = ("2T", "1R2T", "3T", "3R3T")
PROPERTY = settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])


# ------------------------------------------------------------------------------- helpers
def random_robot(motion: str, extra: int, seed: int) -> tuple[Robot, np.ndarray]:
    """A random robot with ``n + extra`` cables around the origin, and a pose near the origin."""
    from strategies import ring_robot

    rng = np.random.default_rng(seed)
    d, rdof, rigid = MOTION_TYPES[MOTION_ALIASES[motion]]
    n = d + rdof
    robot = ring_robot(rng, motion, n + extra, gravity="random", attachment_noise=0.15, torque_max_range=(1.0, 10.0))
    pose = np.zeros(n)
    pose[:d] = rng.uniform(-0.5, 0.5, d)
    if rigid:
        pose[d:] = rng.uniform(-0.3, 0.3, rdof)
    return robot, pose


def feasible_wrench(robot, pose, seed):
    """A wrench some interior tension vector produces, so a solution exists."""
    rng = np.random.default_rng(seed + 1)
    tau = robot.tension_min + rng.uniform(0.05, 0.95, robot.m) * (robot.tension_max - robot.tension_min)
    return structure_matrix(robot, pose) @ tau


def assert_admissible(robot, pose, w, tau, lo=None, hi=None):
    """``S tau = w`` to 1e-9 (relative) and ``lo <= tau <= hi``."""
    lo = robot.tension_min if lo is None else lo
    hi = robot.tension_max if hi is None else hi
    S = structure_matrix(robot, pose)
    scale = max(1.0, np.max(np.abs(w)), np.max(np.abs(tau)))
    assert np.max(np.abs(S @ tau - w)) <= 1e-9 * scale
    assert np.all(tau >= lo - 1e-9 * scale) and np.all(tau <= hi + 1e-9 * scale)


def highs_sum(robot, pose, w, sense, lo=None, hi=None):
    """Independent optimum of min/max sum(tau) s.t. S tau = w, limits (HiGHS interior point)."""
    lo = robot.tension_min if lo is None else lo
    hi = robot.tension_max if hi is None else hi
    S = structure_matrix(robot, pose)
    res = linprog(
        sense * np.ones(robot.m), A_eq=S, b_eq=w, bounds=list(zip(lo, hi)), method="highs-ipm"
    )
    return (sense * res.fun) if res.status == 0 else None


def min_norm_by_enumeration(S, w, lo, hi):
    """min |tau| s.t. S tau = w, lo <= tau <= hi, by enumerating active sets.

    At the optimum at most m - n linearly independent limits are active (Caratheodory on the KKT
    multipliers), and the optimum is the minimum-norm point of the affine set they define with
    ``S tau = w``; so the best feasible candidate over all such sets is the optimum.
    """
    n, m = S.shape
    best = None
    for size in range(m - n + 1):
        for cables in itertools.combinations(range(m), size):
            for sides in itertools.product((0, 1), repeat=size):
                A = np.vstack([S] + [np.eye(m)[[i]] for i in cables])
                b = np.concatenate([w, [(lo, hi)[s][i] for i, s in zip(cables, sides)]])
                tau, *_ = np.linalg.lstsq(A, b, rcond=None)
                if np.max(np.abs(A @ tau - b)) > 1e-9 * max(1.0, np.max(np.abs(b))):
                    continue
                if np.all(tau >= lo - 1e-9) and np.all(tau <= hi + 1e-9):
                    if best is None or tau @ tau < best @ best:
                        best = tau
    return best


robots = st.tuples(st.sampled_from(MOTIONS), st.integers(0, 3), st.integers(0, 2**32 - 1))


def well_conditioned(robot, pose):
    return np.linalg.cond(structure_matrix(robot, pose)) < 1e6


# ------------------------------------------------------------------------------- properties
@PROPERTY
@given(robots)
def test_every_method_returns_admissible_tensions(case):
    robot, pose = random_robot(*case)
    assume(well_conditioned(robot, pose))
    w = feasible_wrench(robot, pose, case[2])
    for method in TENSION_METHODS:
        r = distribute_tensions(robot, pose, w, method=method)
        assert r.tension.shape == (1, robot.m) and r.status.shape == (1,)
        if method in ("lp", "thesis", "qp"):
            # complete methods: a solution exists, so they must find it
            assert r.status[0] == "ok", method
        if r.status[0] == "ok":
            assert_admissible(robot, pose, w, r.tension[0])
        else:
            assert r.status[0] == "infeasible" and np.all(np.isnan(r.tension[0]))


@PROPERTY
@given(robots, st.sampled_from(["min-sum", "max-sum"]))
def test_lp_and_thesis_optima_equal_independent_highs(case, objective):
    robot, pose = random_robot(*case)
    assume(well_conditioned(robot, pose))
    w = feasible_wrench(robot, pose, case[2])
    sense = 1.0 if objective == "min-sum" else -1.0
    ref = highs_sum(robot, pose, w, sense)
    assert ref is not None
    for method in ("lp", "thesis"):
        r = distribute_tensions(robot, pose, w, method=method, objective=objective)
        got = r.tension[0].sum()
        tol = 1e-7 * max(1.0, abs(ref))
        # feasible (checked) and no worse than the independent optimum: hence equal to it
        assert_admissible(robot, pose, w, r.tension[0])
        assert sense * (got - ref) <= tol, (method, got, ref)
        assert abs(got - ref) <= tol


@PROPERTY
@given(st.tuples(st.sampled_from(MOTIONS), st.integers(1, 2), st.integers(0, 2**32 - 1)),
       st.floats(0.0, 1.0))
def test_thesis_equals_lp_with_the_same_per_sample_bounds(case, squeeze):
    """Per-sample upper bounds (as the torque limits produce) bound both methods alike."""
    robot, pose = random_robot(*case)
    assume(well_conditioned(robot, pose))
    w = feasible_wrench(robot, pose, case[2])
    hi = robot.tension_max - squeeze * 0.5 * (robot.tension_max - robot.tension_min)
    sums = {}
    for method in ("lp", "thesis"):
        r = distribute_tensions(robot, [pose, pose], [w, w], method=method, tension_max=[robot.tension_max, hi])
        sums[method] = r.tension.sum(axis=1)
        assert r.status[0] == "ok"
        if r.status[1] == "ok":
            assert_admissible(robot, pose, w, r.tension[1], hi=hi)
    ref = highs_sum(robot, pose, w, 1.0, hi=hi)
    if ref is None:
        assert np.all(np.isnan([sums["lp"][1], sums["thesis"][1]]))
    else:
        assert sums["lp"][1] == pytest.approx(ref, rel=1e-8, abs=1e-8)
        assert sums["thesis"][1] == pytest.approx(ref, rel=1e-8, abs=1e-8)


@settings(max_examples=15, deadline=None)
@given(st.tuples(st.sampled_from(MOTIONS), st.integers(0, 2), st.integers(0, 2**32 - 1)),
       st.floats(0.0, 1.0))
def test_qp_equals_active_set_enumeration(case, shift):
    robot, pose = random_robot(*case)
    assume(well_conditioned(robot, pose))
    S = structure_matrix(robot, pose)
    # push the wrench around so that some limits are active at the minimum-norm point
    rng = np.random.default_rng(case[2] + 7)
    w = feasible_wrench(robot, pose, case[2]) + shift * rng.normal(size=robot.n) * 3.0
    r = distribute_tensions(robot, pose, w, method="qp")
    ref = min_norm_by_enumeration(S, w, robot.tension_min, robot.tension_max)
    if ref is None:
        assert r.status[0] == "infeasible"
        assert highs_sum(robot, pose, w, 1.0) is None  # and HiGHS agrees nothing is feasible
    else:
        assert r.status[0] == "ok"
        assert_admissible(robot, pose, w, r.tension[0])
        assert np.allclose(r.tension[0], ref, rtol=1e-8, atol=1e-8)


def test_qp_matches_slsqp_on_the_case_study():
    robot = default_robot()
    pose = np.array([1.2, 3.9])
    S = structure_matrix(robot, pose)
    for w in ([0.3, -0.2], [0.0, 0.0], [0.2, 0.1], [-0.2, 0.0]):
        w = np.asarray(w)
        r = distribute_tensions(robot, pose, w, method="qp")
        assert r.status[0] == "ok"
        ref = minimize(
            lambda t: t @ t, x0=np.full(4, 0.3), jac=lambda t: 2 * t, method="SLSQP",
            bounds=list(zip(robot.tension_min, robot.tension_max)),
            constraints=[{"type": "eq", "fun": lambda t: S @ t - w, "jac": lambda t: S}],
            options={"ftol": 1e-15, "maxiter": 500},
        )
        assert ref.success
        assert np.allclose(r.tension[0], ref.x, atol=1e-7)
        # exact (LDP) answer is never worse than the iterative one
        assert r.tension[0] @ r.tension[0] <= ref.x @ ref.x + 1e-12


@PROPERTY
@given(robots, st.floats(0.0, 2.0))
def test_closed_form_is_pott_formula(case, spread):
    robot, pose = random_robot(*case)
    assume(well_conditioned(robot, pose))
    rng = np.random.default_rng(case[2] + 3)
    w = feasible_wrench(robot, pose, case[2]) + spread * rng.normal(size=robot.n)
    S = structure_matrix(robot, pose)
    tm = 0.5 * (robot.tension_min + robot.tension_max)
    expect = tm + np.linalg.pinv(S) @ (w - S @ tm)
    inside = np.all(expect >= robot.tension_min - 1e-9) and np.all(expect <= robot.tension_max + 1e-9)
    r = distribute_tensions(robot, pose, w, method="closed-form")
    assert r.status[0] == ("ok" if inside else "infeasible")
    if inside:
        assert np.allclose(r.tension[0], expect, rtol=1e-10, atol=1e-10)
    # the improved closed form agrees where the plain one succeeds, and may succeed more often
    ri = distribute_tensions(robot, pose, w, method="improved-closed-form")
    if inside:
        assert ri.status[0] == "ok" and np.allclose(ri.tension[0], expect, rtol=1e-10, atol=1e-10)
    if ri.status[0] == "ok":
        assert_admissible(robot, pose, w, ri.tension[0])
        assert highs_sum(robot, pose, w, 1.0) is not None


def test_improved_closed_form_extends_closed_form_on_the_case_study():
    """Over a grid of wrenches: ok(closed form) within ok(improved) within ok(lp), strictly."""
    robot = default_robot()
    pose = np.array([1.5, 4.0])
    f = np.linspace(-0.8, 0.8, 9)
    W = np.array([[a, b] for a in f for b in f])
    ok = {m: distribute_tensions(robot, pose, W, method=m).ok
          for m in ("closed-form", "improved-closed-form", "lp")}
    assert np.all(ok["improved-closed-form"] >= ok["closed-form"])
    assert np.all(ok["lp"] >= ok["improved-closed-form"])
    assert ok["improved-closed-form"].sum() > ok["closed-form"].sum()
    r = distribute_tensions(robot, pose, W, method="improved-closed-form")
    for k in np.flatnonzero(r.ok):
        assert_admissible(robot, pose, W[k], r.tension[k])
    # in the improved form a cable off the closed-form solution sits exactly on a limit
    cf = distribute_tensions(robot, pose, W, method="closed-form")
    only = r.ok & ~cf.ok
    at_limit = np.isclose(r.tension, robot.tension_min, atol=1e-12) | np.isclose(r.tension, robot.tension_max, atol=1e-12)
    assert np.all(at_limit[only].any(axis=1))


@PROPERTY
@given(st.tuples(st.sampled_from(MOTIONS), st.just(1), st.integers(0, 2**32 - 1)))
def test_pinv_is_williams_gallina_with_the_unique_null_vector(case):
    """With m = n + 1 the positive null vector is unique up to scale: check against it."""
    robot, pose = random_robot(*case)
    assume(well_conditioned(robot, pose))
    S = structure_matrix(robot, pose)
    h = null_space(S)[:, 0]
    h = h * np.sign(h[np.argmax(np.abs(h))])
    w = feasible_wrench(robot, pose, case[2])
    r = distribute_tensions(robot, pose, w, method="pinv")
    if not np.all(h > 1e-9 * np.max(h)):
        assert r.status[0] == "infeasible"  # no wrench closure, no method
        return
    tp = np.linalg.pinv(S) @ w
    t = np.max((robot.tension_min - tp) / h)
    expect = tp + t * h
    inside = np.all(expect <= robot.tension_max + 1e-9)
    assert r.status[0] == ("ok" if inside else "infeasible")
    if inside:
        assert np.allclose(r.tension[0], expect, rtol=1e-9, atol=1e-9)
        assert np.min(r.tension[0] - robot.tension_min) == pytest.approx(0.0, abs=1e-9)


def test_pinv_on_the_case_study_lifts_the_smallest_tension_to_its_minimum():
    robot = default_robot()
    poses = np.array([[2.5, 2.5], [1.5, 4.0], [4.0, 1.0], [1.0, 1.0]])
    W = np.array([[0.1, 0.0], [0.0, -0.2], [0.1, 0.1], [0.0, 0.0]])
    r = distribute_tensions(robot, poses, W, method="pinv")
    assert np.all(r.ok)
    for k in range(len(poses)):
        S = structure_matrix(robot, poses[k])
        tp = np.linalg.pinv(S) @ W[k]
        part = r.tension[k] - tp
        assert np.allclose(S @ part, 0.0, atol=1e-12)  # the added part is homogeneous ...
        assert np.all(part > 0) or np.all(part < 0)  # ... and a (signed) positive null vector
        assert np.min(r.tension[k]) == pytest.approx(0.1, abs=1e-12)
        assert_admissible(robot, poses[k], W[k], r.tension[k])


# ------------------------------------------------------------------------------- statuses
@pytest.mark.parametrize("method", TENSION_METHODS)
def test_huge_wrench_is_infeasible_not_an_exception(method):
    robot = default_robot()
    r = distribute_tensions(robot, [[2.0, 3.0], [2.0, 3.0]], [[1e3, 0.0], [0.0, 0.0]], method=method)
    assert r.status.tolist() == ["infeasible", "ok"]
    assert np.all(np.isnan(r.tension[0])) and np.all(np.isfinite(r.tension[1]))
    assert r.method == method


@pytest.mark.parametrize("method", TENSION_METHODS)
def test_singular_poses(method):
    robot = default_robot()
    poses = [[0.0, 0.0], [6.0, 2.0], [2.5, 2.5]]  # on an anchor, outside the frame, fine
    r = distribute_tensions(robot, poses, [0.0, 0.0], method=method)
    assert r.status.tolist() == ["singular", "singular", "ok"]
    assert np.all(np.isnan(r.tension[:2]))


def test_rank_deficient_structure_matrix_is_singular():
    # spatial point robot with all anchors in the plane z = 0 and the platform in it: rank 2
    anchors = [[-3, -3, 0], [3, -3, 0], [3, 3, 0], [-3, 3, 0]]
    robot = Robot(motion="3T", anchors=anchors, mass=1.0, drum_radius=0.05, drum_inertia=1e-4,
                  tension_min=0.0, tension_max=10.0, torque_max=1.0,
                  frame_min=[-3, -3, -1], frame_max=[3, 3, 1])
    for method in TENSION_METHODS:
        r = distribute_tensions(robot, [[0.5, 0.2, 0.0], [0.5, 0.2, -0.5]], [0.0, 0.0, 1.0], method=method)
        assert r.status[0] == "singular"
        assert r.status[1] in ("ok", "infeasible")


def test_crossed_limits_are_infeasible():
    robot = default_robot()
    for method in TENSION_METHODS:
        r = distribute_tensions(robot, [2.5, 2.5], [0.0, 0.0], method=method, tension_max=np.full(4, 0.05))
        assert r.status[0] == "infeasible"


def test_thesis_objective_is_basis_free():
    """min-sum and max-sum give the extreme sums over the feasible set, whatever the basis."""
    robot = default_robot()
    pose, w = np.array([3.0, 2.0]), np.array([0.2, -0.1])
    lo = distribute_tensions(robot, pose, w, method="thesis", objective="min-sum").tension[0]
    hi = distribute_tensions(robot, pose, w, method="thesis", objective="max-sum").tension[0]
    assert lo.sum() == pytest.approx(highs_sum(robot, pose, w, 1.0), rel=1e-9)
    assert hi.sum() == pytest.approx(highs_sum(robot, pose, w, -1.0), rel=1e-9)
    assert lo.sum() < hi.sum()


def test_broadcast_of_a_single_pose_and_the_batch_is_one_call():
    robot = default_robot()
    W = np.array([[0.1, 0.0], [0.0, 0.1], [-0.1, 0.2]])
    r = distribute_tensions(robot, [2.0, 2.0], W, method="thesis")
    assert r.tension.shape == (3, 4)
    for k in range(3):
        one = distribute_tensions(robot, [2.0, 2.0], W[k], method="thesis")
        assert one.tension.shape == (1, 4)
        assert one.tension[0].sum() == pytest.approx(r.tension[k].sum(), rel=1e-10)


def test_bad_input_raises_with_the_field_name():
    robot = default_robot()
    with pytest.raises(ValueError, match="method"):
        distribute_tensions(robot, [2, 2], [0, 0], method="magic")
    with pytest.raises(ValueError, match="objective"):
        distribute_tensions(robot, [2, 2], [0, 0], objective="max")
    with pytest.raises(ValueError, match="wrenches"):
        distribute_tensions(robot, [2, 2], [0, 0, 0])
    with pytest.raises(ValueError, match="tension_max"):
        distribute_tensions(robot, [2, 2], [0, 0], tension_max=[1.0, 2.0])
    with pytest.raises(ValueError, match="samples"):
        distribute_tensions(robot, [[2, 2], [3, 3]], [[0, 0], [0, 0], [0, 0]])


@pytest.mark.parametrize("method", ["lp", "thesis", "pinv"])
def test_fast_backend_applies_unchanged(method):
    robot = default_robot()
    rng = np.random.default_rng(5)
    poses = rng.uniform(0.5, 4.5, (40, 2))
    W = rng.uniform(-0.6, 0.6, (40, 2))
    ref = distribute_tensions(robot, poses, W, method=method, solver="reference")
    fast = distribute_tensions(robot, poses, W, method=method, solver="fast")
    assert fast.status.tolist() == ref.status.tolist()
    ok = ref.ok
    assert np.allclose(fast.tension[ok].sum(axis=1), ref.tension[ok].sum(axis=1), rtol=1e-8, atol=1e-10)
    for k in np.flatnonzero(ok):
        assert_admissible(robot, poses[k], W[k], fast.tension[k])


# ------------------------------------------------------------------------------- factorisation
def test_factor_against_numpy_svd():
    """Pseudoinverse, null space and rank test of the QR factorisation against numpy's SVD,
    on random shapes and on matrices with a ratio s_min / s_max on both sides of 1e-10 (some
    inside the bracket where the QR estimate alone cannot decide)."""
    from cdpr.tensions._core import factor

    rng = np.random.default_rng(3)
    for n, m in ((2, 3), (2, 4), (3, 4), (3, 8), (6, 8), (6, 6)):
        ratios = np.concatenate([np.ones(20), 10.0 ** rng.uniform(-12, -8, 60), [0.0, 3e-11, 9e-11, 1.1e-10, 3e-10]])
        S = []
        for ratio in ratios:
            U = np.linalg.qr(rng.standard_normal((n, n)))[0]
            V = np.linalg.qr(rng.standard_normal((m, m)))[0]
            s = np.sort(10.0 ** rng.uniform(-1, 1, n))[::-1]
            if ratio != 1.0:
                s[-1] = ratio * s[0]
            S.append(U @ np.diag(s) @ V[:n] * 10.0 ** rng.uniform(-3, 3))
        S = np.array(S)
        ok, pinv, null = factor(S)
        sv = np.linalg.svd(S, compute_uv=False)
        np.testing.assert_array_equal(ok, sv[:, -1] >= 1e-10 * sv[:, 0])
        assert ok[:20].all() and not ok[-5:-2].any() and ok[-2:].all()
        for k in np.flatnonzero(ok):
            ref = np.linalg.pinv(S[k], rcond=1e-14)
            cond = sv[k, 0] / sv[k, -1]  # the perturbation bound of the pseudoinverse grows with it
            np.testing.assert_allclose(pinv[k], ref, rtol=0, atol=1e-13 * cond * np.abs(ref).max())
        assert np.all(pinv[~ok] == 0.0)
        # null space: orthonormal, annihilated by S, orthogonal to the range of S^+
        scale = np.abs(S).max(axis=(1, 2))[:, None, None]
        np.testing.assert_allclose(np.swapaxes(null, 1, 2) @ null, np.broadcast_to(np.eye(m - n), (len(S), m - n, m - n)), atol=1e-13)
        assert np.all(np.abs(S @ null) <= 1e-13 * scale)
        if ok.any():
            assert np.all(np.abs(np.swapaxes(null[ok], 1, 2) @ pinv[ok]) <= 1e-9 * np.abs(pinv[ok]).max(axis=(1, 2))[:, None, None])
