"""The time-optimal motion against independent computations.

The bounds on the acceleration at a state ``(s, v^2)`` are recomputed here with HiGHS from the
per-pose library functions (structure matrix, Jacobian, centripetal term, the drum equation), not
from the formulation the module uses (the full model's torque matrix, or the simplified model).
Against them: every piece of the motion is admissible at both of its ends; the motion is
bang-bang (full acceleration, one switching piece, full braking); its duration converges to the
one of an independent phase-plane integration (forward with the largest acceleration from rest,
backward with the largest braking from the end); and the forward simulation of its torques
follows it within the limits.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.optimize import linprog

from cdpr.kinematics import centripetal_term, jacobian, structure_matrix, unit_vectors
from cdpr.law_check import check_law
from cdpr.robot_file import default_robot
from cdpr.time_optimal import time_optimal_motion
from cdpr.tensions import inverse_dynamics
from cdpr.trajectory import PiecewiseLaw, StraightPath, law_states

PATH = StraightPath((1.5, 4.0), (4.0, 1.0))


def accel_bound_lp(robot, path, s, x):
    """The LP of :func:`accel_bound` at arc length s and speed^2 x: variables (a, tau) of a point
    platform, m a d = S tau + m g; the motor torques c = r tau + I alpha with
    alpha = -(J d a + b) / r within +-c_max; tension limits. Returns (A_eq, b_eq, A_ub, b_ub, lower, upper)."""
    p, d, m = path.position(s), path.direction, robot.m
    S, J = structure_matrix(robot, p), jacobian(robot, p)
    b = centripetal_term(robot, p, np.sqrt(max(x, 0.0)) * d)
    r, I, cmax = robot.drum_radius, robot.drum_inertia, robot.torque_max
    A_eq = np.hstack([-robot.mass * d[:, None], S])
    A = np.hstack([(-I * (J @ d) / r)[:, None], np.diag(r)])
    c0 = -I * b / r
    return (A_eq, -robot.mass * robot.gravity, np.vstack([A, -A]), np.r_[cmax - c0, cmax + c0],
            np.r_[-np.inf, robot.tension_min], np.r_[np.inf, robot.tension_max])


_MODELS = {}


def accel_bound(robot, path, s, x, sense):
    """Largest (sense=+1) or smallest (-1) acceleration along the path at arc length s and speed^2 x,
    by HiGHS through one reused model per LP size (thousands of these LPs per test; ``linprog``
    builds a new model each call, and :func:`accel_bound_linprog` holds the two to each other)."""
    from cdpr.solvers.highs import ReusedModel

    A_eq, b_eq, A_ub, b_ub, lo, up = accel_bound_lp(robot, path, s, x)
    shape = (A_eq.shape[1], A_eq.shape[0], A_ub.shape[0])
    if shape not in _MODELS:
        _MODELS[shape] = ReusedModel(*shape)
    model = _MODELS[shape]
    status, z, _ = model.solve(np.r_[sense, np.zeros(robot.m)], A_eq, b_eq, A_ub, b_ub, lo, up)
    assert status == 0
    return z[0]


def accel_bound_linprog(robot, path, s, x, sense):
    """:func:`accel_bound` by ``scipy.optimize.linprog`` (a new HiGHS model per call)."""
    A_eq, b_eq, A_ub, b_ub, lo, up = accel_bound_lp(robot, path, s, x)
    res = linprog(np.r_[-sense, np.zeros(robot.m)], A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq,
                  bounds=[(None, None)] + list(zip(robot.tension_min, robot.tension_max)), method="highs")
    assert res.status == 0
    return res.x[0]


def phase_plane_duration(robot, path, steps):
    """Independent time-optimal duration: Heun steps of dx/ds = 2 a_max forward from rest and of
    dx/ds = 2 a_min backward from the end; the motion follows the lower of the two curves."""
    L = path.length
    h = L / steps
    s = np.linspace(0.0, L, steps + 1)
    fwd, bwd = np.zeros(steps + 1), np.zeros(steps + 1)
    for i in range(steps):
        k1 = 2 * accel_bound(robot, path, s[i], fwd[i], 1)
        k2 = 2 * accel_bound(robot, path, s[i + 1], fwd[i] + h * k1, 1)
        fwd[i + 1] = fwd[i] + 0.5 * h * (k1 + k2)
    for i in range(steps, 0, -1):
        k1 = 2 * accel_bound(robot, path, s[i], bwd[i], -1)
        k2 = 2 * accel_bound(robot, path, s[i - 1], bwd[i] - h * k1, -1)
        bwd[i - 1] = bwd[i] - 0.5 * h * (k1 + k2)
    v = np.sqrt(np.maximum(np.minimum(fwd, bwd), 0.0))
    return float(np.sum(2 * h / (v[:-1] + v[1:]))), s, v


@pytest.fixture(scope="module", params=["thesis", "torque-bound"])
def robot(request):
    """The thesis robot (its torques stay below a third of c_max: the tension limits bind) and the
    same with c_max = 0.07 N m, where the motors bind for much of the motion."""
    robot = default_robot()
    return robot if request.param == "thesis" else robot.replace(torque_max=np.full(robot.m, 0.07))


@pytest.fixture(scope="module")
def plain(robot):
    """No margin: the optimum of the discretised problem itself."""
    return time_optimal_motion(robot, PATH, points=101, margin=0.0)


def test_the_reused_highs_bounds_are_linprogs(robot, plain):
    """accel_bound (one reused HiGHS model) against linprog at a few states of the motion, at rest
    and at speed, both senses: the reference of the tests below is linprog's answer."""
    x = plain.speed**2
    for j in (0, 17, 50, 83, 100):
        for sense in (1, -1):
            a, b = accel_bound(robot, PATH, plain.s[j], x[j], sense), accel_bound_linprog(robot, PATH, plain.s[j], x[j], sense)
            assert a == pytest.approx(b, rel=1e-9, abs=1e-12), (j, sense)


def test_every_piece_is_admissible_at_both_ends_and_the_motion_is_bang_bang(robot, plain):
    assert plain.ok
    x = plain.speed**2
    up, down = [], []
    for i in range(plain.accel.size):
        a = plain.accel[i]
        amax = min(accel_bound(robot, PATH, plain.s[j], x[j], 1) for j in (i, i + 1))
        amin = max(accel_bound(robot, PATH, plain.s[j], x[j], -1) for j in (i, i + 1))
        assert amin - 1e-9 <= a <= amax + 1e-9, (i, amin, a, amax)
        up.append(abs(amax - a) <= 1e-9 * abs(amax))
        down.append(abs(a - amin) <= 1e-9 * abs(amin))
    up, down = np.array(up), np.array(down)
    if robot.torque_max[0] < 0.1:  # the motors bind: a torque at its limit somewhere
        assert np.nanmax(np.abs(plain.torque)) == pytest.approx(robot.torque_max[0], rel=1e-9)
    # full acceleration, then full braking, with at most one piece in between (the switch)
    first_down = int(np.argmax(down))
    assert up[: first_down - 1].all() and down[first_down:].all()
    assert first_down - np.flatnonzero(up)[-1] <= 2
    assert plain.speed[0] == 0.0 and plain.speed[-1] == 0.0


def test_duration_converges_to_the_phase_plane_integration(robot):
    T_ref, s_ref, v_ref = phase_plane_duration(robot, PATH, 200)
    coarse = time_optimal_motion(robot, PATH, points=101, margin=0.0)
    fine = time_optimal_motion(robot, PATH, points=401, margin=0.0)
    err_coarse, err_fine = (m.duration / T_ref - 1.0 for m in (coarse, fine))
    assert 0.0 < err_fine < err_coarse  # from above (constraints at both ends of each piece), converging
    assert err_fine < 1.5e-3
    v_fine = np.interp(s_ref, fine.s, fine.speed)
    assert np.max(np.abs(v_fine - v_ref)) < 0.02 * np.max(v_ref)
    # the thesis's poly5 law, the fastest the index guarantees for that shape, is slower
    from cdpr.trajectory import make_law

    poly5 = check_law(robot, PATH, make_law("poly5", duration=1.0, length=PATH.length))
    assert poly5.min_duration > fine.duration


def test_models_and_backends_agree(robot):
    ref = time_optimal_motion(robot, PATH, points=41, solver="reference")
    for model, solver in (("full", "fast"), ("simplified", "fast"), ("simplified", "reference")):
        other = time_optimal_motion(robot, PATH, points=41, model=model, solver=solver)
        assert other.duration == pytest.approx(ref.duration, rel=1e-9), (model, solver)
        np.testing.assert_allclose(other.speed, ref.speed, rtol=1e-7, atol=1e-9)


def test_the_law_is_the_motion_and_the_simulation_follows_it(robot):
    from cdpr.simulation import verify_law

    motion = time_optimal_motion(robot, PATH, points=61)  # default margin
    law = motion.law()
    assert isinstance(law, PiecewiseLaw) and law.duration == pytest.approx(motion.duration)
    s, v, _ = law.evaluate(motion.time)
    np.testing.assert_allclose(s, motion.s, atol=1e-12)
    np.testing.assert_allclose(v, motion.speed, atol=1e-12)
    # admissible at every sample, between the grid points too: inverse dynamics (tension and torque
    # limits) finds tensions everywhere. (check_law is no test here: it asks for a in
    # [a_min, a_max] of zero speed, a sufficient condition; at speed the drums' centripetal terms
    # let the motors brake harder, and the time-optimal motion uses that.)
    t = np.linspace(0.0, law.duration, 801)
    inv = inverse_dynamics(robot, *law_states(robot, PATH, law, t))
    assert np.all(inv.status == "ok"), np.unique(inv.status)
    # and the simulation of its inverse-dynamics torques follows it with the tensions in their limits
    ver = verify_law(robot, PATH, law, samples=301)
    assert ver.status == "ok", ver.message
    assert ver.max_position_error < 1e-8
    assert robot.tension_min.min() - 1e-9 <= ver.min_tension and ver.max_tension <= robot.tension_max.max() + 1e-9


def test_motor_speed_limits_cap_the_motion(robot):
    w = 12.0  # rad/s
    limited = robot.replace(speed_max=np.full(4, w))
    free = time_optimal_motion(robot, PATH, points=81)
    motion = time_optimal_motion(limited, PATH, points=81, margin=1e-3)
    assert motion.ok and motion.duration > free.duration
    U = np.stack([unit_vectors(limited, p) for p in motion.positions])
    drum = np.abs(U @ PATH.direction) * motion.speed[:, None] / limited.drum_radius
    assert drum.max() <= w * (1 - 1e-3) * (1 + 1e-9)
    assert drum.max() >= 0.99 * w * (1 - 1e-3)  # the limit binds


def test_a_platform_that_cannot_be_held_is_a_status(robot):
    heavy = robot.replace(gravity=[0.0, -9.81], mass=1.0)
    motion = time_optimal_motion(heavy, PATH, points=21)
    assert motion.status == "infeasible" and "cannot be held at s = " in motion.message
    assert np.isinf(motion.duration) and np.all(np.isnan(motion.speed))
    with pytest.raises(ValueError, match="status"):
        motion.law()
    outside = time_optimal_motion(robot, StraightPath((1.0, 1.0), (6.0, 1.0)), points=21)
    assert outside.status == "outside_frame" and "s = " in outside.message


@pytest.mark.parametrize(
    "kwargs, message",
    [({"points": 2}, "points: expected a whole number >= 3"), ({"margin": 0.6}, "margin: expected a fraction"),
     ({"model": "exact"}, "model: expected one of")],
)
def test_bad_arguments_name_the_field(robot, kwargs, message):
    with pytest.raises(ValueError, match=message):
        time_optimal_motion(robot, PATH, **kwargs)
    with pytest.raises(ValueError, match="path: a 3-D path for a 2-D robot"):
        time_optimal_motion(robot, StraightPath((0, 0, 0), (1, 1, 1)))


def test_command_line_json_equals_the_library(capsys):
    """``cdpr optimal --json`` (run in this process: the ``main`` the console script calls; the
    exit statuses and the absence of tracebacks in a process of its own are tests/test_cli_errors.py's
    and test_polygon.py's test_cli_optimal_method) against the library."""
    from cli_run import run_cli

    robot = default_robot()
    rc, out, err = run_cli(capsys, "optimal", "--points", "41", "--json")
    assert rc == 0, err
    data = json.loads(out)
    lib = time_optimal_motion(robot, PATH, points=41)
    assert data["status"] == "ok" and data["duration"] == pytest.approx(lib.duration, rel=1e-12)
    np.testing.assert_allclose(data["speed"], lib.speed, rtol=1e-12, atol=1e-15)
    assert data["poly5_min_duration"] > data["duration"]


def test_plot_views(plain):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ax = plain.plot()
    lines = ax.get_lines()
    np.testing.assert_allclose(lines[-1].get_ydata(), plain.speed)
    assert "[m/s]" in ax.get_ylabel()
    fig = plain.plot(which="time")
    assert len(fig.axes) == 2
    plt.close("all")
    with pytest.raises(ValueError, match="which"):
        plain.plot(which="energy")


def test_spatial_rigid_platform_under_gravity():
    """The 8-cable spatial robot (6 dof, gravity): both models give the same motion, and the
    forward simulation of its torques follows it with the tensions inside their limits."""
    from pathlib import Path

    from cdpr.robot_file import load_robot
    from cdpr.simulation import verify_law

    robot = load_robot(Path(__file__).resolve().parents[1] / "examples" / "robots" / "spatial_8_cables.yaml")
    path = StraightPath((-1.2, -0.6, 0.7), (1.2, 0.6, 1.3))
    full = time_optimal_motion(robot, path, points=41)
    simp = time_optimal_motion(robot, path, points=41, model="simplified")
    assert full.ok and simp.ok and np.any(robot.gravity != 0)
    assert simp.duration == pytest.approx(full.duration, rel=1e-9)
    ver = verify_law(robot, path, full.law(), samples=81)
    assert ver.status == "ok", ver.message
    assert robot.tension_min.min() - 1e-6 <= ver.min_tension and ver.max_tension <= robot.tension_max.max() + 1e-6
    assert ver.max_position_error < 1e-8
