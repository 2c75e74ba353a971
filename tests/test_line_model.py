"""The simplified model of a straight-line motion (``cdpr.indices.line_model``) on random robots.

Checked against independent computations: the velocity ratios ``k_i = beta_i / v_d`` against
finite differences of the cable lengths along the motion (drum angle positive reeling in), their
derivative ``dk_i/dx_d`` and the derivative of the reduced mass against central differences of
the model itself along the line, the reduced mass against the kinetic energy of platform and drums
(``T = m_rid v_d^2 / 2``), and the Lagrange equation against the force balance along ``d`` it
must reduce to once the drum equations hold (docs/theory/models.md).
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import fd_rates, robot_and_pose

from cdpr import dynamics as D
from cdpr.indices import lagrange_residual, line_model

SETTINGS = settings(max_examples=25, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def _direction(draw, d):
    v = np.array(draw(st.lists(st.floats(-1, 1), min_size=d, max_size=d)))
    n = np.linalg.norm(v)
    return v / n if n > 0.1 else np.eye(d)[0]


def _at(robot, pose, d, s):
    """The line model at ``pose`` moved by ``s`` along ``d`` (orientation fixed)."""
    q = np.asarray(pose, float)
    orientation = q[robot.d:] if robot.is_rigid else None
    return line_model(robot, (q[: robot.d] + s * d)[None], d, orientation)


@SETTINGS
@given(robot_and_pose(), st.data())
def test_velocity_ratios_and_derivatives_against_finite_differences(case, data):
    robot, pose = case
    d = _direction(data.draw, robot.d)
    model = _at(robot, pose, d, 0.0)
    twist = np.zeros(robot.n)
    twist[: robot.d] = d  # v_d = 1 m/s, no rotation
    k_fd = -fd_rates(robot, pose, twist) / robot.drum_radius
    np.testing.assert_allclose(model.velocity_ratios[0], k_fd, rtol=1e-6, atol=1e-6 / robot.drum_radius.min())
    h = 1e-5
    plus, minus = _at(robot, pose, d, h), _at(robot, pose, d, -h)
    dk = (plus.velocity_ratios[0] - minus.velocity_ratios[0]) / (2 * h)
    np.testing.assert_allclose(model.velocity_ratio_derivatives[0], dk, rtol=1e-5, atol=1e-6)
    dm = (plus.reduced_mass[0] - minus.reduced_mass[0]) / (2 * h)
    np.testing.assert_allclose(model.reduced_mass_derivative[0], dm, rtol=1e-5, atol=1e-9)
    # kinetic energy of platform and drums at v_d = 1 m/s is m_rid / 2
    np.testing.assert_allclose(D.kinetic_energy(robot, pose, twist), 0.5 * model.reduced_mass[0], rtol=1e-12)


@SETTINGS
@given(robot_and_pose(gravity=True), st.data())
def test_lagrange_equation_is_the_force_balance_along_d(case, data):
    robot, pose = case
    d = _direction(data.draw, robot.d)
    model = _at(robot, pose, d, 0.0)
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    tau = rng.uniform(robot.tension_min, robot.tension_max)
    a, v = rng.uniform(-5, 5), rng.uniform(0, 3)
    k, dk = model.velocity_ratios[0], model.velocity_ratio_derivatives[0]
    c = robot.drum_radius * tau + robot.drum_inertia * (k * a + dk * v**2)  # drum equations
    force_along_d = model.unit_vectors[0] @ d @ tau
    expected = robot.mass * a - force_along_d - robot.mass * robot.gravity @ d
    got = lagrange_residual(model, [a], [v], c[None])[0]
    scale = robot.mass * abs(a) + np.abs(tau).sum() + robot.mass * np.linalg.norm(robot.gravity) + 1.0
    assert abs(got - expected) <= 1e-10 * scale
