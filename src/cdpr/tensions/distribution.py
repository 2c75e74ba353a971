"""The public entry point of tension distribution, :func:`distribute_tensions`, and its result."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..robot import Robot
from . import methods as _m
from ._core import (
    OBJECTIVES,
    STATUS_OK,
    as_samples,
    broadcast_samples,
    check_choice,
    decompose,
    limits,
    new_status,
)
from .._repr import result_repr

__all__ = ["distribute_tensions", "TensionResult", "TENSION_METHODS"]

#: Names accepted by ``method=``.
TENSION_METHODS = ("thesis", "lp", "pinv", "qp", "closed-form", "improved-closed-form")


@dataclass(frozen=True)
class TensionResult:
    """Tensions of a batch of samples.

    Attributes
    ----------
    tension : ndarray, shape (N, m)
        Cable tensions [N]; NaN where ``status`` is not ``'ok'``.
    status : ndarray of str, shape (N,)
        ``'ok'``, ``'infeasible'`` (the method found no tensions within the limits) or
        ``'singular'`` (pose outside the frame, on an anchor, or ``S`` rank-deficient).
    method : str
        The method used (one of :data:`TENSION_METHODS`).
    objective : str
        ``'min-sum'`` or ``'max-sum'``; meaningful for ``'lp'`` and ``'thesis'`` only.
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    tension: np.ndarray
    status: np.ndarray
    method: str
    objective: str

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the samples with ``status == 'ok'``, shape (N,)."""
        return self.status == STATUS_OK


def _solve(dec, w, lo, hi, method, objective, solver, hint=None):
    """Dispatch to a method; returns (tension (N, m), ok (N,))."""
    if method == "lp":
        return _m.lp_method(dec, w, lo, hi, objective, solver)
    if method == "thesis":
        return _m.thesis_method(dec, w, lo, hi, objective, solver, hint)
    if method == "pinv":
        return _m.pinv_method(dec, w, lo, hi, solver)
    if method == "qp":
        return _m.qp_method(dec, w, lo, hi)
    if method == "closed-form":
        return _m.closed_form_method(dec, w, lo, hi)
    return _m.improved_closed_form_method(dec, w, lo, hi)


def distribute(robot, poses, w, lo, hi, method, objective, solver, hint=None):
    """Checked (N, .) arrays in, a :class:`TensionResult` out; shared with inverse dynamics.
    ``hint``: warm start of ``'thesis'`` over a sequence of single samples (``thesis_method``)."""
    from ..formulation import chunk_slices

    N = poses.shape[0]
    tension = np.full((N, robot.m), np.nan)
    status = None
    for sl in chunk_slices(N):  # chunk by chunk: memory bounded whatever N is
        dec = decompose(robot, poses[sl])
        t, ok = _solve(dec, w[sl], lo[sl], hi[sl], method, objective, solver, hint)
        st = new_status(sl.stop - sl.start, dec.usable)
        st[ok] = STATUS_OK
        if status is None:
            status = np.empty(N, dtype=st.dtype) if N > sl.stop - sl.start else st
        if status is not st:
            status[sl] = st
        tension[sl] = np.where(ok[:, None], t, np.nan)
    return TensionResult(tension, status, method, objective)


def distribute_tensions(
    robot: Robot,
    poses,
    wrenches,
    method: str = "lp",
    objective: str = "min-sum",
    tension_max=None,
    solver: str | None = None,
    *,
    tension_min=None,
) -> TensionResult:
    r"""Cable tensions that apply the required wrenches, ``S tau = w``, within tension limits.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (N, n) or (n,)
        Platform poses (see :mod:`cdpr.kinematics`; for points ``n = d``).
    wrenches : array_like, shape (N, n) or (n,)
        Wrench the cables must apply at each pose: force [N], then moment about the centre of
        mass [N m], world frame. A single pose or wrench is broadcast against the other.
    method : str
        One of :data:`TENSION_METHODS`:

        ``'lp'``
            minimise / maximise the sum of tensions (an LP over the tensions);
        ``'thesis'``
            ``tau = S^+ w + N gamma`` with an LP over the null-space coordinates ``gamma``
            (thesis sec. 3.5); here only the tension limits bound it (pass ``tension_min`` /
            ``tension_max`` to add more, as :func:`inverse_dynamics` does with the torque limits);
        ``'pinv'``
            Williams & Gallina: ``S^+ w`` plus the smallest multiple of a strictly positive
            null-space vector that lifts every tension to its minimum;
        ``'qp'``
            minimum 2-norm of the tensions within the limits, solved exactly;
        ``'closed-form'``
            Pott 2009, the solution nearest to the middle of the limits;
        ``'improved-closed-form'``
            Pott 2013, the closed form with the violating cables fixed at their limits one by one.
    objective : {'min-sum', 'max-sum'}
        For ``'lp'`` and ``'thesis'``: minimise or maximise the sum of the tensions. Ignored by
        the other methods. With an infinite upper limit ``'max-sum'`` has no optimum, and the
        sample is reported ``'infeasible'``.
    tension_max : array_like, shape (N, m) or (m,), optional
        Upper tension limits [N]; ``robot.tension_max`` by default.
    solver : str, optional
        LP backend for ``'lp'``, ``'thesis'`` and ``'pinv'`` (see :func:`cdpr.solvers.solve`).
    tension_min : array_like, shape (N, m) or (m,), optional
        Lower tension limits [N]; ``robot.tension_min`` by default.

    Returns
    -------
    TensionResult
        ``tension`` shape (N, m) [N] (``N = 1`` for a single pose and wrench) and a status per
        sample. An infeasible request is a status, never an exception.

    Raises
    ------
    ValueError
        For an unknown method or objective, or arrays of the wrong shape.
    """
    check_choice("method", method, TENSION_METHODS)
    check_choice("objective", objective, OBJECTIVES)
    q = as_samples(poses, "poses", "m, rad", sorted({robot.n, robot.d}))
    w = as_samples(wrenches, "wrenches", "N, N m", (robot.n,))
    N, arr = broadcast_samples(poses=q, wrenches=w)
    lo, hi = limits(robot, N, tension_min, tension_max)
    return distribute(robot, np.array(arr["poses"]), np.array(arr["wrenches"]), lo, hi, method, objective, solver)
