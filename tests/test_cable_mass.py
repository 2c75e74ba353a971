"""Heavy cables to first order: half the weight at the platform, checked against the catenary."""

from __future__ import annotations

import numpy as np
import pytest

import cdpr
from cdpr.elastic import solve_catenary, with_cable_mass

from conftest import square_planar


@pytest.mark.parametrize("v", [-1.0, 0.5, 2.0])
def test_half_the_weight_hangs_at_the_platform_to_first_order(v):
    """The catenary's vertical force at the platform end equals the straight cable's (same
    horizontal force) minus half the cable weight, with an error of second order in the weight."""
    h, tau, EA = 3.0, 50.0, np.inf
    errs = []
    for w in (0.4, 0.2, 0.1):
        phi, L0, ok = solve_catenary(h, v, tau, w, EA)
        assert ok
        H, V0 = tau * np.cos(phi), tau * np.sin(phi)
        errs.append(V0 - (H * v / h - 0.5 * w * L0))
    errs = np.abs(errs)
    assert errs[0] < 1e-2 * 0.4 * 3.0  # far below the weight itself
    assert errs[0] / errs[1] == pytest.approx(4.0, rel=0.1) and errs[1] / errs[2] == pytest.approx(4.0, rel=0.1)


def test_equivalent_robot_adds_the_stated_masses_and_lowers_the_index():
    robot = square_planar("planar-rigid", gravity=[0.0, -9.81], mass=0.02)
    heavy = robot.replace(cable_density=np.full(4, 1e-3))
    region = np.array([[2.0, 2.0, 0.0], [3.0, 3.0, 0.0]])
    eq = with_cable_mass(heavy, region)
    lmax = np.max([[np.linalg.norm(robot.anchors[i] - q[:2] - robot.attachments[i]) for i in range(4)] for q in region], axis=0)
    assert eq.mass == pytest.approx(robot.mass + 0.5e-3 * lmax.sum(), rel=1e-12)
    assert np.allclose(eq.drum_inertia, robot.drum_inertia + 1e-3 * 0.1**2 * lmax, rtol=1e-12)
    assert eq.inertia[0, 0] == pytest.approx(
        robot.inertia[0, 0] + np.sum(0.5e-3 * lmax * np.sum(robot.attachments**2, axis=1)), rel=1e-12)
    assert with_cable_mass(robot, region) is robot
    a0 = cdpr.guaranteed_acceleration(robot, [[2.5, 2.5]], [1.0, 0.0], orientation=[0.0])
    a1 = cdpr.guaranteed_acceleration(eq, [[2.5, 2.5]], [1.0, 0.0], orientation=[0.0])
    assert a1.status[0] == "ok"
    assert a1.accel_max[0] < a0.accel_max[0]


def test_every_analysis_takes_the_cable_mass_from_the_robot():
    """A robot with cable_density gives, in the index and in inverse dynamics, what its equivalent
    rigid robot over the same poses gives."""
    from cdpr.tensions import inverse_dynamics
    from cdpr.trajectory import StraightPath, law_states, make_law

    robot = square_planar(gravity=[0.0, -9.81], mass=0.02).replace(cable_density=np.full(4, 2e-3))
    path = StraightPath([2.0, 2.0], [3.0, 2.5])
    idx = cdpr.index_along_path(robot, path.start, path.end, 5)
    s, P = path.points(5)
    eq = with_cable_mass(robot, P)
    ref = cdpr.index_along_path(eq, path.start, path.end, 5)
    assert np.allclose(idx.accel_max, ref.accel_max, rtol=1e-12)
    light = cdpr.index_along_path(robot.replace(cable_density=np.zeros(4)), path.start, path.end, 5)
    assert np.all(idx.accel_max < light.accel_max)
    law = make_law("poly5", duration=3.0, length=path.length)
    q, v, a = law_states(robot, path, law, np.linspace(0, 3.0, 7))
    inv = inverse_dynamics(robot, q, v, a)
    assert np.allclose(inv.tension, inverse_dynamics(with_cable_mass(robot, q), q, v, a).tension, rtol=1e-12)
