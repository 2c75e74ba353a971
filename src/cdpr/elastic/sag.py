r"""Sag of heavy cables: the elastic catenary (Irvine) between the anchor and the platform.

A cable of weight ``w = rho |g|`` per unstretched length [N/m] and axial stiffness ``EA`` [N]
hangs in the vertical plane through its two ends. With ``s0`` the unstretched (Lagrangian)
coordinate from the platform end (``s0 = 0``) to the anchor (``s0 = L0``), ``x`` horizontal
towards the anchor and ``z`` up, the horizontal tension ``H`` is constant and the vertical one is
``V(s0) = V0 + w s0``; with ``T = sqrt(H^2 + V^2)``, ``dx/ds0 = H (1/T + 1/EA)`` and
``dz/ds0 = V (1/T + 1/EA)`` integrate in closed form (Irvine 1981):

.. math::

    x(s_0) = \frac{H s_0}{EA} + \frac{H}{w}\left[\operatorname{asinh}\frac{V_0 + w s_0}{H}
             - \operatorname{asinh}\frac{V_0}{H}\right], \quad
    z(s_0) = \frac{V_0 s_0 + w s_0^2/2}{EA} + \frac{1}{w}\left[T(s_0) - T(0)\right].

Given the straight-cable model's tension ``tau`` at the platform, :func:`cable_sag` finds the
direction ``phi`` of the cable at the platform and the unstretched length ``L0`` for which the
cable, pulling the platform with ``tau`` along its end tangent, reaches the anchor. It reports how
far the straight model is off: the angle between the cable's end tangent and the chord, the true
unstretched length against the straight elastic one, and the sag. The check of this module is in
the tests: the closed form against a numerical integration of the equations above, and the
inextensible limit against the hyperbolic-cosine catenary.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics import split_pose
from ..robot import Robot

__all__ = ["catenary_end", "solve_catenary", "CableSag", "cable_sag"]


def _root1(b):
    """``b + sqrt(1 + b^2)`` without cancellation for negative ``b``."""
    q = np.sqrt(1.0 + b * b)
    return np.where(b >= 0, b + q, 1.0 / (q - b))


def catenary_end(H, V0, L0, w, EA, s0=None):
    """Position ``(x, z)`` at ``s0`` (default ``L0``) of the elastic catenary (module docstring) [m].

    The closed form is evaluated without the cancellation of its differences, so a light cable
    (``w s0 / H`` down to 1e-12 and below) gives the straight line to rounding.
    """
    s = L0 if s0 is None else np.asarray(s0, dtype=float)
    inv_ea = 0.0 if not np.isfinite(EA) else 1.0 / EA
    T0 = np.hypot(H, V0)
    Ts = np.hypot(H, V0 + w * s)
    a, b = (V0 + w * s) / H, V0 / H
    qa, qb = np.sqrt(1.0 + a * a), np.sqrt(1.0 + b * b)
    # asinh(a) - asinh(b) = log1p(X), X = (w s / H) C; (H / w) log1p(X) = s C log1p(X) / X
    C = (1.0 + (a + b) / (qa + qb)) / _root1(b)
    X = (w * s / H) * C
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(np.abs(X) > 1e-300, np.log1p(X) / np.where(X == 0, 1.0, X), 1.0)
    x = H * s * inv_ea + s * C * ratio
    # (T(s) - T(0)) / w = (2 V0 s + w s^2) / (T(s) + T(0))
    z = (V0 * s + 0.5 * w * s**2) * inv_ea + (2.0 * V0 * s + w * s**2) / (Ts + T0)
    return x, z


def solve_catenary(h: float, v: float, tension: float, w: float, EA: float):
    """End direction ``phi`` [rad] and unstretched length ``L0`` [m] of a heavy cable.

    Parameters
    ----------
    h, v : float
        Horizontal distance (> 0) and height of the anchor above the platform end [m].
    tension : float
        Tension at the platform end [N] (> 0).
    w : float
        Weight per unstretched length [N/m] (> 0).
    EA : float
        Axial stiffness [N]; ``inf`` for an inextensible cable.

    Returns
    -------
    phi : float
        Angle of the cable's tangent at the platform above the horizontal [rad]
        (``H = tension cos phi``, ``V0 = tension sin phi``).
    L0 : float
        Unstretched length [m].
    converged : bool
    """
    from scipy.optimize import root

    chord = float(np.hypot(h, v))
    stretch = 1.0 + (tension / EA if np.isfinite(EA) else 0.0)

    def residual(z):
        phi, L0 = z[0], z[1] * chord
        x, zz = catenary_end(tension * np.cos(phi), tension * np.sin(phi), L0, w, EA)
        return [(x - h) / chord, (zz - v) / chord]

    sol = root(residual, [np.arctan2(v, h), 1.0 / stretch], method="hybr", tol=1e-14)
    phi, L0 = float(sol.x[0]), float(sol.x[1] * chord)
    # judged by the residual: hybr reports "not converged" when its step test cannot reach tol
    ok = bool(np.max(np.abs(residual(sol.x))) < 1e-10 and np.cos(phi) > 0 and L0 > 0)
    return phi, L0, ok


@dataclass(frozen=True)
class CableSag:
    """How far the straight-cable model is from the heavy elastic cable, per cable.

    Attributes
    ----------
    direction : ndarray, shape (m, d)
        Unit tangent of each cable at the platform (towards the anchor), world frame.
    angle : ndarray, shape (m,)
        Angle between that tangent and the chord [rad].
    unstretched_length : ndarray, shape (m,)
        Unstretched length of the heavy cable [m].
    straight_length : ndarray, shape (m,)
        Unstretched length of the straight elastic model, ``l / (1 + tau / EA)`` [m].
    chord : ndarray, shape (m,)
        Distance attachment point - anchor [m].
    sag : ndarray, shape (m,)
        Largest distance of the cable from its chord [m].
    exceeds : ndarray of bool, shape (m,)
        Where the angle exceeds ``tolerance`` [rad] or the relative length error exceeds it.
    tolerance : float
    status : ndarray of str, shape (m,)
        ``'ok'``, ``'straight'`` (massless or vertical cable: the straight model is exact in
        direction), or ``'failed'`` (no catenary through both ends with that tension).
    """

    direction: np.ndarray
    angle: np.ndarray
    unstretched_length: np.ndarray
    straight_length: np.ndarray
    chord: np.ndarray
    sag: np.ndarray
    exceeds: np.ndarray
    tolerance: float
    status: np.ndarray


def cable_sag(robot: Robot, pose, tension, tolerance: float = 1e-3, samples: int = 201) -> CableSag:
    """The heavy elastic cables at a pose with the straight model's tensions at the platform.

    Parameters
    ----------
    robot : Robot
        ``cable_density`` [kg/m] and ``gravity`` give the cable weight; ``cable_stiffness`` [N]
        (``inf``: inextensible).
    pose : array_like, shape (n,)
    tension : array_like, shape (m,)
        Tension at the platform end of each cable [N].
    tolerance : float
        Threshold of :attr:`CableSag.exceeds` (rad, and relative length).
    samples : int
        Points along each cable to find the largest sag.

    Returns
    -------
    CableSag
    """
    p, R = split_pose(robot, pose)
    B = p + robot.attachments @ R.T
    chordv = robot.anchors - B
    chord = np.linalg.norm(chordv, axis=1)
    tau = np.asarray(tension, dtype=float).reshape(-1)
    EA = robot.cable_stiffness
    straight = chord / (1.0 + np.where(np.isfinite(EA), tau / np.where(np.isfinite(EA), EA, 1.0), 0.0))
    g = float(np.linalg.norm(robot.gravity))
    m, d = robot.m, robot.d
    direction = chordv / chord[:, None]
    angle = np.zeros(m)
    L0 = straight.copy()
    sag = np.zeros(m)
    status = np.full(m, "straight", dtype=object)
    up = -robot.gravity / g if g > 0 else None
    for i in range(m):
        w = robot.cable_density[i] * g
        if w == 0 or up is None:
            continue
        v = float(chordv[i] @ up)
        horiz = chordv[i] - v * up
        h = float(np.linalg.norm(horiz))
        if h <= 1e-12 * chord[i]:
            continue  # a vertical cable hangs straight
        e_h = horiz / h
        phi, L, ok = solve_catenary(h, v, tau[i], w, EA[i])
        if not ok:
            status[i] = "failed"
            angle[i] = L0[i] = sag[i] = np.nan
            continue
        status[i] = "ok"
        t = np.cos(phi) * e_h + np.sin(phi) * up
        direction[i] = t
        angle[i] = float(np.arccos(np.clip(t @ chordv[i] / chord[i], -1.0, 1.0)))
        L0[i] = L
        xs, zs = catenary_end(tau[i] * np.cos(phi), tau[i] * np.sin(phi), L, w, EA[i], np.linspace(0, L, samples))
        pts = np.column_stack([xs, zs])
        c = np.array([h, v]) / chord[i]
        sag[i] = float(np.max(np.abs(pts[:, 0] * c[1] - pts[:, 1] * c[0])))
    with np.errstate(invalid="ignore"):
        exceeds = (angle > tolerance) | (np.abs(L0 - straight) > tolerance * straight)
    return CableSag(direction, angle, L0, straight, chord, sag, exceeds, float(tolerance), status.astype(str))
