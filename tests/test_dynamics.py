"""Dynamics of platform and drums on random robots of every motion type.

Checked against independent computations: the mass matrix and gyroscopic term from the body's
inertia rotated here with scipy (and the latter against the rate of change of the angular
momentum), drum speeds and accelerations against finite differences of the cable lengths, the
forward dynamics against the Newton-Euler and drum equations it must satisfy (forward then inverse
gives back the torques, inverse then forward gives back the acceleration), and the energy balance:
along a short exact step of the motion the forward dynamics produces, the rate of change of the
kinetic energy of platform and drums equals the motor power ``sum c_i beta_i`` plus the power of
gravity.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import square_planar
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.linalg import null_space
from scipy.spatial.transform import Rotation
from strategies import (
    accelerations, fd_accelerations, fd_rates, moved, pose_from, robot_and_pose, rotation_of, structure_indep,
    twists,
)

from cdpr import dynamics as D

SETTINGS = settings(max_examples=30, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


# ---------------------------------------------------------------------------- independent model
def inertia_world(robot, pose):
    R = rotation_of(robot, pose)
    if robot.d == 2:
        return robot.inertia.copy()  # about z, unchanged by a rotation in the plane
    return R @ robot.inertia @ R.T


def mass_matrix_indep(robot, pose):
    M = np.zeros((robot.n, robot.n))
    M[: robot.d, : robot.d] = robot.mass * np.eye(robot.d)
    if robot.is_rigid:
        M[robot.d:, robot.d:] = inertia_world(robot, pose)
    return M


def gyroscopic_indep(robot, pose, twist):
    h = np.zeros(robot.n)
    if robot.is_rigid and robot.d == 3:
        w = np.asarray(twist, float)[3:]
        h[3:] = np.cross(w, inertia_world(robot, pose) @ w)
    return h


def kinetic_energy_indep(robot, pose, twist):
    twist = np.asarray(twist, float)
    v = twist[: robot.d]
    T = 0.5 * robot.mass * v @ v
    if robot.is_rigid:
        w = twist[robot.d:]
        if robot.d == 2:
            T += 0.5 * robot.inertia[0, 0] * w[0] ** 2
        else:
            w_body = rotation_of(robot, pose).T @ w  # the body-frame inertia with the body-frame spin
            T += 0.5 * w_body @ robot.inertia @ w_body
    beta = (structure_indep(robot, pose).T @ twist) / robot.drum_radius  # -l_dot / r
    return T + 0.5 * np.sum(robot.drum_inertia * beta**2)


@st.composite
def state(draw, torque_fraction=1.0):
    robot, pose = draw(robot_and_pose())
    twist = draw(twists(robot))
    frac = np.array([draw(st.floats(-1.0, 1.0)) for _ in range(robot.m)])
    torque = torque_fraction * frac * robot.torque_max
    return robot, pose, twist, torque


def _well_conditioned(robot, pose, limit=1e-3):
    sv = np.linalg.svd(structure_indep(robot, pose), compute_uv=False)
    return sv[-1] > limit * sv[0]


# ---------------------------------------------------------------------------- mass matrix, h, gravity
@SETTINGS
@given(robot_and_pose(), st.data())
def test_mass_matrix_symmetric_positive_definite_and_rotating_with_the_body(case, data):
    robot, pose = case
    M = D.mass_matrix(robot, pose)
    np.testing.assert_allclose(M, M.T, atol=1e-15)
    assert np.linalg.eigvalsh(M).min() > 0
    np.testing.assert_allclose(M, mass_matrix_indep(robot, pose), rtol=1e-12, atol=1e-15)
    if robot.is_rigid and robot.d == 3:
        # turning the body by Q turns its world inertia by Q: M_rot(Q R) = Q M_rot(R) Q^T
        rv = np.array([data.draw(st.floats(-1.5, 1.5)) for _ in range(3)])
        Q = Rotation.from_rotvec(rv).as_matrix()
        turned = pose_from(robot, pose[:3], Q @ rotation_of(robot, pose))
        np.testing.assert_allclose(D.mass_matrix(robot, turned)[3:, 3:], Q @ M[3:, 3:] @ Q.T, atol=1e-12)
        # same eigenvalues (principal inertias) whatever the orientation
        np.testing.assert_allclose(np.linalg.eigvalsh(M[3:, 3:]), np.linalg.eigvalsh(robot.inertia), rtol=1e-10)
    if robot.is_rigid and robot.d == 2:
        turned = pose.copy()
        turned[2] += 1.0
        np.testing.assert_array_equal(D.mass_matrix(robot, turned), M)


@SETTINGS
@given(state())
def test_gyroscopic_term_is_the_rate_of_the_angular_momentum(case):
    robot, pose, twist, _ = case
    h = D.gyroscopic_term(robot, pose, twist)
    np.testing.assert_allclose(h, gyroscopic_indep(robot, pose, twist), atol=1e-12)
    if robot.is_rigid and robot.d == 3:
        # constant world spin omega: d/dt (I_w(t) omega) = omega x I_w omega
        w = twist[3:]
        dt = 1e-6
        Lp = inertia_world(robot, moved(robot, pose, twist, dt)) @ w
        Lm = inertia_world(robot, moved(robot, pose, twist, -dt)) @ w
        np.testing.assert_allclose(h[3:], (Lp - Lm) / (2 * dt), atol=1e-7)
    else:
        np.testing.assert_array_equal(h, 0.0)


@SETTINGS
@given(robot_and_pose())
def test_gravity_wrench(case):
    robot, _ = case
    w = D.gravity_wrench(robot)
    expected = np.zeros(robot.n)
    expected[: robot.d] = robot.mass * robot.gravity
    np.testing.assert_array_equal(w, expected)


# ---------------------------------------------------------------------------- drums
@SETTINGS
@given(state(), st.data())
def test_drum_speeds_and_accelerations_against_finite_differences(case, data):
    robot, pose, twist, _ = case
    acc = data.draw(accelerations(robot))
    # positive when reeling in, i.e. when the cable shortens
    np.testing.assert_allclose(D.drum_speeds(robot, pose, twist), -fd_rates(robot, pose, twist) / robot.drum_radius,
                               atol=2e-8 / robot.drum_radius.min())
    np.testing.assert_allclose(
        D.drum_accelerations(robot, pose, twist, acc), -fd_accelerations(robot, pose, twist, acc) / robot.drum_radius,
        rtol=1e-6, atol=5e-6 / robot.drum_radius.min(),
    )


@SETTINGS
@given(state(), st.data())
def test_drum_equation_both_ways(case, data):
    robot, pose, twist, torque = case
    acc = data.draw(accelerations(robot))
    tau = np.linspace(0.0, 1.0, robot.m) * robot.tension_max
    alpha = -fd_accelerations(robot, pose, twist, acc) / robot.drum_radius
    c = D.torques_from_tensions(robot, pose, twist, acc, tau)
    np.testing.assert_allclose(c, robot.drum_radius * tau + robot.drum_inertia * alpha,
                               rtol=1e-6, atol=1e-5 * robot.drum_inertia.max() / robot.drum_radius.min())
    np.testing.assert_allclose(D.tensions_from_torques(robot, pose, twist, acc, c), tau, atol=1e-12)
    np.testing.assert_allclose(
        D.torques_from_tensions(robot, pose, twist, acc, D.tensions_from_torques(robot, pose, twist, acc, torque)),
        torque, atol=1e-12,
    )


# ---------------------------------------------------------------------------- forward / inverse
@SETTINGS
@given(state(), st.data())
def test_required_wrench_is_newton_euler(case, data):
    robot, pose, twist, _ = case
    acc = data.draw(accelerations(robot))
    expected = mass_matrix_indep(robot, pose) @ acc + gyroscopic_indep(robot, pose, twist)
    expected[: robot.d] -= robot.mass * robot.gravity
    np.testing.assert_allclose(D.required_wrench(robot, pose, twist, acc), expected, rtol=1e-12, atol=1e-12)


@SETTINGS
@given(state())
def test_forward_dynamics_satisfies_newton_euler_and_drums(case):
    """Forward then inverse: the acceleration from the torques needs exactly those torques."""
    robot, pose, twist, torque = case
    assume(_well_conditioned(robot, pose))
    a = D.platform_acceleration(robot, pose, twist, torque)
    assert a.shape == (robot.n,)
    tau = D.tensions_from_torques(robot, pose, twist, a, torque)
    # Newton-Euler with the independent model: S tau + m g = M a + h
    lhs = structure_indep(robot, pose) @ tau
    lhs[: robot.d] += robot.mass * robot.gravity
    rhs = mass_matrix_indep(robot, pose) @ a + gyroscopic_indep(robot, pose, twist)
    scale = 1.0 + np.abs(lhs).max() + np.abs(rhs).max()
    np.testing.assert_allclose(lhs, rhs, atol=1e-10 * scale)
    # and the drum equation holds with the drum accelerations of that motion
    np.testing.assert_allclose(D.torques_from_tensions(robot, pose, twist, a, tau), torque, atol=1e-12)


@SETTINGS
@given(state(), st.data())
def test_inverse_then_forward_gives_back_the_acceleration(case, data):
    robot, pose, twist, _ = case
    assume(_well_conditioned(robot, pose))
    acc = data.draw(accelerations(robot))
    S = structure_indep(robot, pose)
    w = mass_matrix_indep(robot, pose) @ acc + gyroscopic_indep(robot, pose, twist)
    w[: robot.d] -= robot.mass * robot.gravity
    tau = np.linalg.lstsq(S, w, rcond=None)[0]
    N = null_space(S)
    if N.size:  # any tension set with S tau = w will do: add an arbitrary null-space part
        tau = tau + N @ np.linspace(-1.0, 2.0, N.shape[1])
    np.testing.assert_allclose(S @ tau, w, atol=1e-9 * (1 + np.abs(w).max()))
    c = D.torques_from_tensions(robot, pose, twist, acc, tau)
    a = D.platform_acceleration(robot, pose, twist, c)
    np.testing.assert_allclose(a, acc, rtol=1e-7, atol=1e-7 * (1 + np.abs(acc).max()))


def test_thesis_robot_at_rest_with_balanced_torques(planar4):
    """Equal tensions at the centre of the square balance: zero acceleration at rest."""
    pose = np.array([2.5, 2.5])
    c = D.torques_from_tensions(planar4, pose, [0, 0], [0, 0], np.full(4, 0.3))
    np.testing.assert_allclose(c, 0.1 * 0.3)
    np.testing.assert_allclose(D.platform_acceleration(planar4, pose, [0, 0], c), 0.0, atol=1e-14)
    # pulling harder on cable 3 (anchor (5, 5)) accelerates towards it, along the diagonal
    c[2] += 0.01
    a = D.platform_acceleration(planar4, pose, [0, 0], c)
    assert a[0] > 0 and a[0] == pytest.approx(a[1], rel=1e-12)


# ---------------------------------------------------------------------------- energy
@SETTINGS
@given(state())
def test_kinetic_energy_matches_definition(case):
    robot, pose, twist, _ = case
    T = D.kinetic_energy(robot, pose, twist)
    assert T >= 0
    assert T == pytest.approx(kinetic_energy_indep(robot, pose, twist), rel=1e-12, abs=1e-15)


@SETTINGS
@given(state())
def test_kinetic_energy_rate_equals_motor_and_gravity_power(case):
    robot, pose, twist, torque = case
    assume(_well_conditioned(robot, pose))
    acc = D.platform_acceleration(robot, pose, twist, torque)
    h = 1e-5

    def energy(t):
        return kinetic_energy_indep(robot, moved(robot, pose, twist, t, acc), twist + acc * t)

    rate = (energy(h) - energy(-h)) / (2 * h)
    beta = D.drum_speeds(robot, pose, twist)
    motor = torque * beta
    gravity = robot.mass * robot.gravity @ twist[: robot.d]
    power = float(np.sum(motor)) + gravity
    scale = float(np.sum(np.abs(motor))) + abs(gravity) + energy(0.0) + 1e-3
    assert rate == pytest.approx(power, abs=1e-6 * scale)


def test_energy_balance_is_sensitive():
    """Sanity check of the energy test itself: dropping the drum inertia breaks the balance."""
    robot = square_planar("1R2T", gravity=[0.0, -9.81])
    pose = np.array([2.0, 3.0, 0.2])
    twist = np.array([0.5, -0.3, 0.8])
    torque = np.array([0.2, -0.1, 0.25, 0.05])
    acc = D.platform_acceleration(robot, pose, twist, torque)
    light = robot.replace(drum_inertia=1e-12)
    wrong = D.platform_acceleration(light, pose, twist, torque)
    h = 1e-5
    e = lambda a, t: kinetic_energy_indep(robot, moved(robot, pose, twist, t, a), twist + a * t)  # noqa: E731
    power = torque @ D.drum_speeds(robot, pose, twist) + robot.mass * robot.gravity @ twist[:2]
    assert (e(acc, h) - e(acc, -h)) / (2 * h) == pytest.approx(power, rel=1e-7)
    assert abs((e(wrong, h) - e(wrong, -h)) / (2 * h) - power) > 1e-3 * abs(power)
