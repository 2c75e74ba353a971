"""The warm-started thesis LP of one-sample sequences (the feed-forward input of a simulation).

Along a random walk of nearby samples, and across jumps that change the optimal vertex, the
warm-started single-sample inverse dynamics gives the same statuses, tensions and torques as the
batched inverse dynamics of all samples at once (LP solved for each), to 1e-12 of the limits;
and the warm start is really taken (most samples solve no LP).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import cdpr.tensions.methods as methods
from cdpr.robot_file import default_robot, load_robot
from cdpr.tensions import inverse_dynamics
from cdpr.tensions.inverse import _inverse_dynamics

ROBOTS = Path(__file__).resolve().parents[1] / "examples" / "robots"


def _robot(name):
    return default_robot() if name == "thesis" else load_robot(ROBOTS / f"{name}.yaml")


def _walk(robot, rng, N, step, jumps):
    """Poses, twists, accelerations along a random walk about the frame's centre, with jumps."""
    n, d = robot.n, robot.d
    lo, hi = np.asarray(robot.frame_min, float), np.asarray(robot.frame_max, float)
    centre, size = (lo + hi) / 2, hi - lo
    q = np.zeros((N, n))
    x = np.zeros(n)
    for k in range(N):
        if k in jumps:
            x = np.zeros(n)
            x[:d] = rng.uniform(-0.25, 0.25, d) * size
        x = x + step * rng.standard_normal(n) * np.r_[size, np.full(n - d, 0.5)]
        x[:d] = np.clip(x[:d], -0.3 * size, 0.3 * size)
        x[d:] = np.clip(x[d:], -0.2, 0.2)
        q[k] = x
    q[:, :d] += centre
    scale = 0.3 * float(np.max(size))
    v = scale * np.cumsum(0.05 * rng.standard_normal((N, n)), axis=0)
    a = scale * np.cumsum(0.1 * rng.standard_normal((N, n)), axis=0)
    a[list(jumps)] = scale * rng.standard_normal((len(jumps), n))
    return q, np.clip(v, -scale, scale), np.clip(a, -3 * scale, 3 * scale)


@pytest.mark.parametrize("name", ["thesis", "planar_rigid_4", "spatial_8_cables"])
@pytest.mark.parametrize("objective", ["min-sum", "max-sum"])
def test_warm_started_samples_match_the_batch(name, objective, monkeypatch):
    robot = _robot(name)
    rng = np.random.default_rng([len(name), len(objective), 11])
    N = 300
    q, v, a = _walk(robot, rng, N, 2e-4, jumps={0, 100, 200, 250})
    ref = inverse_dynamics(robot, q, v, a, objective=objective)

    solved = [0]
    real = methods.solve

    def counting(*args, **kw):
        solved[0] += 1
        return real(*args, **kw)

    monkeypatch.setattr(methods, "solve", counting)
    hint: dict = {}
    one = [_inverse_dynamics(robot, q[k:k + 1], v[k:k + 1], a[k:k + 1], "thesis", objective, None, hint)
           for k in range(N)]
    status = np.concatenate([r.status for r in one])
    np.testing.assert_array_equal(status, ref.status)
    ok = ref.status == "ok"
    assert ok.sum() >= N // 2, np.unique(ref.status, return_counts=True)
    tol = 1e-12 * float(np.max(robot.tension_max))
    np.testing.assert_allclose(np.concatenate([r.tension for r in one])[ok], ref.tension[ok], rtol=0, atol=tol)
    ttol = 1e-12 * float(np.max(robot.torque_max))
    np.testing.assert_allclose(np.concatenate([r.torque for r in one])[ok], ref.torque[ok], rtol=0, atol=ttol)
    # the warm start was taken: far fewer LPs than samples
    assert solved[0] < N // 3, solved[0]


def test_a_stale_hint_falls_back_to_the_lp():
    """Active rows that are not an optimum (a vertex of another sample far away) are refused."""
    robot = default_robot()
    rng = np.random.default_rng(7)
    q, v, a = _walk(robot, rng, 40, 0.0, jumps=set(range(40)))
    ref = inverse_dynamics(robot, q, v, a)
    for k in range(40):
        for rows in ([0, 1], [2, 6], [3, 7], [0, 4]):  # 4 and 0 are the two sides of cable 1: singular
            hint = {"active": np.array(rows)}
            r = _inverse_dynamics(robot, q[k:k + 1], v[k:k + 1], a[k:k + 1], "thesis", "min-sum", None, hint)
            assert r.status[0] == ref.status[k]
            np.testing.assert_allclose(r.tension[0], ref.tension[k], rtol=0, atol=1e-12)
