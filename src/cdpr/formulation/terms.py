"""The per-point quantities both models share: the pose geometry along a sample, ``q'``,
``M q'``, the bias ``M q'' + [0; w' x I_w w']``, the gravity wrench, the drum rates ``k`` and ``k'``
and the motor speed cap (notation of :mod:`cdpr.formulation`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._reduce import min_last
from ..kinematics import PoseGeometry, pose_geometry
from ..robot import Robot


@dataclass(frozen=True)
class _Terms:
    """Per-point quantities both models share."""

    geo: PoseGeometry
    qp: np.ndarray  # (N, n) q'
    Mqp: np.ndarray  # (N, n) M q'
    bias: np.ndarray  # (N, n) M q'' + [0; w' x I_w w']
    wg: np.ndarray  # (n,) gravity wrench
    k: np.ndarray  # (N, m)
    dk: np.ndarray  # (N, m)
    cap2: np.ndarray  # (N,)
    Iw: np.ndarray | None  # (N, r, r)


def _cross(a, b):
    """Row-wise a x b on the last axis; in the plane ``a`` is the scalar rate (..., 1) and ``b`` a vector."""
    if b.shape[-1] == 2:
        return a * np.stack([-b[..., 1], b[..., 0]], axis=-1)
    return np.cross(a, b)


def _terms(robot: Robot, sample) -> _Terms:
    geo = pose_geometry(robot, sample.poses(robot))
    N, m, d = sample.N, robot.m, robot.d
    p1, p2 = sample.tangent, sample.tangent_derivative
    lin1, lin2 = robot.mass * p1, robot.mass * p2
    if robot.is_rigid:
        w1, w2 = sample.angular_rate, sample.angular_rate_derivative
        rw = geo.attachments
        if d == 2:
            Iw = np.broadcast_to(np.asarray(robot.inertia, dtype=float).reshape(1, 1), (N, 1, 1))
            ang1, ang2 = Iw[:, :, 0] * w1, Iw[:, :, 0] * w2
            W1, W2 = w1[:, None, :], w2[:, None, :]
        else:
            R = geo.rotations
            Iw = R @ np.asarray(robot.inertia, dtype=float) @ np.swapaxes(R, 1, 2)
            Iw1 = np.einsum("nij,nj->ni", Iw, w1)
            ang1 = Iw1
            ang2 = np.einsum("nij,nj->ni", Iw, w2) + np.cross(w1, Iw1)
            W1, W2 = np.broadcast_to(w1[:, None, :], rw.shape), np.broadcast_to(w2[:, None, :], rw.shape)
        beta = p1[:, None, :] + _cross(W1, rw)
        gamma = p2[:, None, :] + _cross(W2, rw) + _cross(W1, _cross(W1, rw))
        qp = np.concatenate([p1, w1], axis=1)
        Mqp = np.concatenate([lin1, ang1], axis=1)
        bias = np.concatenate([lin2, ang2], axis=1)
        wg = np.concatenate([robot.mass * robot.gravity, np.zeros(robot.rotational_dof)])
    else:
        Iw = None
        beta = np.broadcast_to(p1[:, None, :], (N, m, d))
        gamma = np.broadcast_to(p2[:, None, :], (N, m, d))
        qp, Mqp, bias = p1, lin1, lin2
        wg = robot.mass * robot.gravity
    Uv, lengths, r = geo.unit_vectors, geo.lengths, robot.drum_radius
    with np.errstate(invalid="ignore", divide="ignore"):
        ub = np.einsum("nmd,nmd->nm", Uv, beta)
        ug = np.einsum("nmd,nmd->nm", Uv, gamma)
        k = ub / r
        dk = (ug - (np.einsum("nmd,nmd->nm", beta, beta) - ub**2) / lengths) / r
        if robot.has_speed_limits:
            ak = np.abs(k)
            cap = np.where(ak > 0, robot.speed_max / ak, np.inf)
            # caps are > 0 (NaN, of inf / inf, made inf): no signed zeros, any order is numpy's
            cap = min_last(np.where(np.isnan(cap), np.inf, cap), signed_zeros=False)
        else:
            cap = np.full(N, np.inf)
    bad = geo.status != "ok"
    if bad.any():
        k[bad], dk[bad], cap[bad] = 0.0, 0.0, np.inf
    return _Terms(geo, qp, Mqp, bias, wg, k, dk, cap**2, Iw)
