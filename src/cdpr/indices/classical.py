r"""The classical indices the thesis recalls (sec. 2.5), for comparison with the new one.

For a cable robot the Jacobian ``J = -S^T`` is ``m x n`` (tall), so the manipulability of eq. (1),
written there as ``sqrt(det(J J^T))``, is computed as ``sqrt(det(J^T J))`` (the product of the
singular values; ``J J^T`` is singular whenever ``m > n``). These kinematic indices ignore that
cables only pull; the tension factor does not.

Poses are full pose vectors (or positions, with the reference orientation).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics import gravity_wrench
from ..kinematics import pose_statuses, structure_matrices
from ..robot import Robot
from ..solvers import STATUS_OPTIMAL, LinearProgram, solve
from .._repr import result_repr

__all__ = ["KinematicIndices", "kinematic_indices", "tension_factor"]


@dataclass(frozen=True)
class KinematicIndices:
    """Singular-value indices of the Jacobian at N poses.

    Attributes
    ----------
    manipulability : ndarray, shape (N,)
        ``sqrt(det(J^T J))`` (units mix m and rad for rigid bodies).
    condition_number : ndarray, shape (N,)
        ``sigma_max / sigma_min`` of ``J``, in ``[1, inf]``.
    reverse_condition_number : ndarray, shape (N,)
        ``sigma_min / sigma_max``, in ``[0, 1]`` (RCN, eq. 3).
    min_singular_value : ndarray, shape (N,)
        ``sigma_min`` (MSV).
    status : ndarray of str, shape (N,)
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    manipulability: np.ndarray
    condition_number: np.ndarray
    reverse_condition_number: np.ndarray
    min_singular_value: np.ndarray
    status: np.ndarray


def _poses(robot: Robot, poses) -> np.ndarray:
    Q = np.atleast_2d(np.asarray(poses, dtype=float))
    if Q.shape[1] not in (robot.d, robot.n):
        raise ValueError(f"poses: expected {robot.n} values per pose (or {robot.d} for positions), got {Q.shape[1]}")
    return Q


def kinematic_indices(robot: Robot, poses) -> KinematicIndices:
    """Manipulability, condition number, RCN and minimum singular value (sec. 2.5).

    Parameters
    ----------
    poses : array_like, shape (N, n) or (N, d)
        Pose vectors, or positions with the reference orientation [m, rad].
    """
    Q = _poses(robot, poses)
    N = Q.shape[0]
    out = {k: np.full(N, np.nan) for k in ("mu", "cn", "rcn", "msv")}
    status = pose_statuses(robot, Q)
    idx = np.flatnonzero(status == "ok")
    if idx.size:
        # J = -S^T has the singular values of S
        sv = np.linalg.svd(structure_matrices(robot, Q[idx]), compute_uv=False)
        out["mu"][idx] = np.prod(sv, axis=1)
        out["msv"][idx] = sv[:, -1]
        out["cn"][idx] = sv[:, 0] / sv[:, -1]
        out["rcn"][idx] = sv[:, -1] / sv[:, 0]
    return KinematicIndices(out["mu"], out["cn"], out["rcn"], out["msv"], status)


def tension_factor(robot: Robot, poses, *, solver: str | None = None):
    r"""Tension factor: the best ratio ``min(tau) / max(tau)`` in static equilibrium (sec. 2.5).

    Maximises the ratio over all tensions with ``S tau + w_g = 0`` (Charnes-Cooper form: with
    ``y = tau / max(tau)`` and ``z = 1 / max(tau)``, maximise ``t`` s.t. ``S y + w_g z = 0``,
    ``t <= y_i <= 1``, ``z >= 0``). Without gravity this is the homogeneous problem of Pham et al.
    Tension limits are not imposed: it is a measure of how well the cables share the load.

    Parameters
    ----------
    poses : array_like, shape (N, n) or (N, d)
    solver : {'reference', 'fast'}, optional

    Returns
    -------
    tf : ndarray, shape (N,)
        In ``[0, 1]``; 0 where no positive equilibrium exists; NaN at singular poses or outside the frame.
    status : ndarray of str, shape (N,)
    """
    Q = _poses(robot, poses)
    N, m, n = Q.shape[0], robot.m, robot.n
    status = pose_statuses(robot, Q).astype(object)
    tf = np.full(N, np.nan)
    idx = np.flatnonzero(status == "ok")
    if idx.size:
        wg = gravity_wrench(robot)
        k = m + 2  # y (m), t, z
        B = idx.size
        A_eq = np.zeros((B, n, k))
        A_eq[:, :, :m] = structure_matrices(robot, Q[idx])
        A_eq[:, :, m + 1] = wg
        A_ub = np.zeros((B, m, k))
        A_ub[:, :, :m] = -np.eye(m)
        A_ub[:, :, m] = 1.0  # t - y_i <= 0
        lower = np.concatenate([np.zeros(m), [-np.inf, 0.0]])
        upper = np.concatenate([np.ones(m), [np.inf, np.inf]])
        c = np.zeros(k)
        c[m] = 1.0
        lp = LinearProgram(
            np.tile(c, (B, 1)), A_eq, np.zeros((B, n)), A_ub, np.zeros((B, m)),
            np.tile(lower, (B, 1)), np.tile(upper, (B, 1)),
        )
        sol = solve(lp, solver)
        ok = sol.status == STATUS_OPTIMAL
        tf[idx[ok]] = np.clip(sol.objective[ok], 0.0, 1.0)
        status[idx[~ok]] = "error"
    return tf, status.astype(str)
