"""Shared pieces of the tension computations: input checking, the per-sample decomposition of the
structure matrix (pseudoinverse and orthonormal null-space basis, one batched QR), the LP call
and the status vocabulary.

Everything here works on stacks of ``N`` samples: ``S`` has shape (N, n, m), per-cable limits
(N, m). Samples whose pose is not usable (:func:`cdpr.kinematics.pose_status` not ``'ok'``, or a
rank-deficient ``S``) are flagged once here and skipped by every method.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics import checked_structure_matrices
from ..robot import Robot

STATUS_OK = "ok"
STATUS_INFEASIBLE = "infeasible"
STATUS_SINGULAR = "singular"
STATUS_TORQUE_LIMIT = "torque_limit"
STATUS_SPEED_LIMIT = "speed_limit"
#: Width of the status strings array (fits every status above).
STATUS_DTYPE = "<U12"

OBJECTIVES = ("min-sum", "max-sum")

# Relative rank threshold on the singular values of S; the same as kinematics.pose_status.
_RANK_RTOL = 1e-10


def as_samples(value, name: str, unit: str, widths) -> np.ndarray:
    """A (N, w) float array from a (w,) or (N, w) input, w in ``widths``; bad input raises."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] not in widths:
        want = " or ".join(str(w) for w in widths)
        raise ValueError(f"{name}: expected shape (N, {want}) or ({want},) [{unit}], got shape {np.shape(value)}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: non-finite value [{unit}]")
    return a


def broadcast_samples(**arrays) -> tuple[int, dict]:
    """Broadcast (1, w) arrays against (N, w) ones; all non-singleton N must agree."""
    sizes = {a.shape[0] for a in arrays.values() if a.shape[0] != 1}
    if len(sizes) > 1:
        detail = ", ".join(f"{k}: {v.shape[0]}" for k, v in arrays.items())
        raise ValueError(f"samples: inputs have different numbers of samples ({detail})")
    N = sizes.pop() if sizes else 1
    return N, {k: np.broadcast_to(v, (N, v.shape[1])) for k, v in arrays.items()}


def limits(robot: Robot, N: int, tension_min=None, tension_max=None) -> tuple[np.ndarray, np.ndarray]:
    """Per-sample tension limits, each shape (N, m) [N]; the robot's when not given."""
    out = []
    for name, value, default in (
        ("tension_min", tension_min, robot.tension_min),
        ("tension_max", tension_max, robot.tension_max),
    ):
        v = np.asarray(default if value is None else value, dtype=float)
        try:
            v = np.broadcast_to(v, (N, robot.m))
        except ValueError:
            raise ValueError(
                f"{name}: expected shape ({N}, {robot.m}) or ({robot.m},) [N], got shape {v.shape}"
            ) from None
        if np.any(np.isnan(v)):
            raise ValueError(f"{name}: NaN value [N]")
        out.append(np.array(v, dtype=float))
    return out[0], out[1]


def check_choice(name: str, value: str, choices) -> str:
    if value not in choices:
        raise ValueError(f"{name}: unknown value {value!r}; expected one of {', '.join(choices)}")
    return value


@dataclass(frozen=True)
class Decomposition:
    """Structure matrices of a batch and what every method needs from them.

    Attributes
    ----------
    S : ndarray, shape (N, n, m)
        Structure matrices [-, m]; zero at unusable samples.
    usable : ndarray of bool, shape (N,)
        False where the pose is singular / outside the frame or ``S`` has lost rank.
    pinv : ndarray, shape (N, m, n)
        Moore-Penrose pseudoinverse ``S^+ = S^T (S S^T)^-1``.
    null : ndarray, shape (N, m, m - n)
        Orthonormal basis of the null space of ``S`` (columns), orthogonal to the range of
        ``S^+``, so ``tau_p = S^+ w`` has no null-space component.
    """

    S: np.ndarray
    usable: np.ndarray
    pinv: np.ndarray
    null: np.ndarray


def decompose(robot: Robot, poses: np.ndarray) -> Decomposition:
    """Structure matrices, pseudoinverses and null-space bases of ``N`` poses (see :func:`factor`)."""
    status, S = checked_structure_matrices(robot, poses, check_rank=False)
    full_rank, pinv, null = factor(S)
    return Decomposition(S, (status == "ok") & full_rank, pinv, null)


def factor(S: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rank test, pseudoinverse and null-space basis of a stack of structure matrices.

    One batched complete QR ``S^T = [Q1 Q2] [R; 0]`` gives all three: ``S^+ = Q1 R^-T`` and the
    null-space basis ``Q2`` (orthonormal, orthogonal to the range of ``S^+``). The rank test is
    the one of :func:`cdpr.kinematics.pose_status`, ``s_min >= 1e-10 s_max`` on the singular
    values of ``S`` (those of ``R``). It is decided from ``rho = 1 / (|R|_F |R^-1|_F)``, which
    lies in ``[s_min / (n s_max), s_min / s_max]``; the rare matrices where that bracket straddles
    the threshold get their singular values computed.

    Parameters
    ----------
    S : ndarray, shape (N, n, m), n <= m

    Returns
    -------
    full_rank : ndarray of bool, shape (N,)
    pinv : ndarray, shape (N, m, n)
        ``S^+``; zero where not ``full_rank``.
    null : ndarray, shape (N, m, m - n)
    """
    n = S.shape[1]
    Qf, R = np.linalg.qr(np.swapaxes(S, 1, 2), mode="complete")  # (N, m, m), (N, m, n)
    R = R[:, :n, :]
    rnorm = np.sqrt(np.sum(R * R, axis=(1, 2)))
    # s_min <= min |R_ii| and s_max >= |R|_F / sqrt(n): a tiny diagonal entry is singular for sure
    diag = np.abs(np.diagonal(R, axis1=1, axis2=2)).min(axis=1)
    ok = np.isfinite(rnorm) & (rnorm > 0) & (diag >= _RANK_RTOL * rnorm / np.sqrt(n))
    Rinv = np.linalg.inv(np.where(ok[:, None, None], R, np.eye(n)))
    rho = 1.0 / (np.where(ok, rnorm, 1.0) * np.sqrt(np.sum(Rinv * Rinv, axis=(1, 2))))
    doubt = np.flatnonzero(ok & (rho < _RANK_RTOL) & (n * rho >= _RANK_RTOL))
    ok &= rho >= _RANK_RTOL
    if doubt.size:
        sv = np.linalg.svd(R[doubt], compute_uv=False)
        ok[doubt] = sv[:, -1] >= _RANK_RTOL * sv[:, 0]
    pinv = np.where(ok[:, None, None], Qf[:, :, :n] @ np.swapaxes(Rinv, 1, 2), 0.0)
    return ok, pinv, Qf[:, :, n:]


def new_status(N: int, usable: np.ndarray) -> np.ndarray:
    status = np.full(N, STATUS_INFEASIBLE, dtype=STATUS_DTYPE)
    status[~usable] = STATUS_SINGULAR
    return status


def tolerance(*arrays) -> float:
    """Absolute tolerance for limit checks [N]: 1e-9 relative to the largest magnitude involved."""
    scale = max((float(np.max(np.abs(a[np.isfinite(a)]), initial=0.0)) for a in arrays), default=0.0)
    return 1e-9 * max(scale, 1e-12)


def within(tau: np.ndarray, lo: np.ndarray, hi: np.ndarray, tol: float) -> np.ndarray:
    """Per-row test ``lo - tol <= tau <= hi + tol``, shape (N,)."""
    return np.all((tau >= lo - tol) & (tau <= hi + tol), axis=-1)
