"""Heavy cables: Irvine's elastic catenary against a numerical integration and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from cdpr.elastic.sag import cable_sag, catenary_end, solve_catenary

from conftest import square_planar


def _integrate(H, V0, L0, w, EA):
    """dx/ds0 = H (1/T + 1/EA), dz/ds0 = V (1/T + 1/EA), V = V0 + w s0: the cable's equilibrium, integrated."""
    inv = 0.0 if not np.isfinite(EA) else 1.0 / EA

    def f(s, y):
        V = V0 + w * s
        T = np.hypot(H, V)
        return [H * (1 / T + inv), V * (1 / T + inv)]

    sol = solve_ivp(f, (0.0, L0), [0.0, 0.0], rtol=1e-12, atol=1e-14)
    return sol.y[:, -1]


@pytest.mark.parametrize("EA", [np.inf, 5e3, 2e2])
@pytest.mark.parametrize("v", [-1.5, 0.0, 2.0])
def test_solved_cable_reaches_the_anchor_by_integration(EA, v):
    h, tau, w = 3.0, 40.0, 2.0
    phi, L0, ok = solve_catenary(h, v, tau, w, EA)
    assert ok
    x, z = _integrate(tau * np.cos(phi), tau * np.sin(phi), L0, w, EA)
    assert x == pytest.approx(h, abs=1e-9) and z == pytest.approx(v, abs=1e-9)
    assert np.allclose(catenary_end(tau * np.cos(phi), tau * np.sin(phi), L0, w, EA), (x, z), atol=1e-9)


def test_inextensible_limit_is_the_cosh_catenary():
    """EA = inf: z(x) = a (cosh((x - x0)/a) - cosh(x0/a)), length a (sinh((h - x0)/a) + sinh(x0/a))."""
    h, v, tau, w = 4.0, 1.0, 25.0, 3.0
    phi, L0, ok = solve_catenary(h, v, tau, w, np.inf)
    assert ok
    H, V0 = tau * np.cos(phi), tau * np.sin(phi)
    a = H / w
    x0 = -a * np.arcsinh(V0 / H)  # the lowest point: slope sinh((x - x0)/a) = V0/H at x = 0
    z_end = a * (np.cosh((h - x0) / a) - np.cosh(x0 / a))
    length = a * (np.sinh((h - x0) / a) + np.sinh(x0 / a))
    assert z_end == pytest.approx(v, abs=1e-10)
    assert length == pytest.approx(L0, rel=1e-12)


def test_small_sag_parabola():
    """A level, taut, light cable sags by w h^2 / (8 H) at mid span (the parabola)."""
    h, tau, w = 2.0, 500.0, 0.05
    phi, L0, ok = solve_catenary(h, 0.0, tau, w, np.inf)
    H, V0 = tau * np.cos(phi), tau * np.sin(phi)
    xs, zs = catenary_end(H, V0, L0, w, np.inf, np.linspace(0, L0, 2001))
    assert -zs.min() == pytest.approx(w * h**2 / (8 * H), rel=1e-4)


def test_robot_sag_vanishes_with_density_and_is_flagged():
    robot = square_planar(gravity=[0.0, -9.81], mass=0.01, cable_stiffness=1e4)
    pose = np.array([2.5, 2.5])
    tau = np.array([0.3, 0.3, 0.4, 0.4])
    light = cable_sag(robot.replace(cable_density=np.full(4, 1e-9)), pose, tau)
    heavy = cable_sag(robot.replace(cable_density=np.full(4, 2e-3)), pose, tau)
    none = cable_sag(robot, pose, tau)
    assert np.all(none.status == "straight") and np.all(none.angle == 0)
    assert np.all(light.status == "ok") and np.all(light.angle < 1e-6) and not light.exceeds.any()
    assert np.all(heavy.angle > light.angle) and heavy.exceeds.all()
    # the straight model's unstretched length is recovered as the weight goes to zero
    assert np.allclose(light.unstretched_length, light.straight_length, rtol=1e-6)
    # the tangent at the platform leans down from the chord (the cable hangs below it)
    chord_dir = (robot.anchors - pose) / np.linalg.norm(robot.anchors - pose, axis=1)[:, None]
    assert np.all(heavy.direction[:, 1] < chord_dir[:, 1])
