"""The LP method of the time-optimal motion: TOPP-RA on one stop-to-stop piece with one small LP per
grid point and pass (``_rest_to_rest``), the LPs it solves (``_point_lp``, ``_piece_lp``), and the
forward LPs of every piece in one batch (``_pieces_lp``, ``_piece_forces``) that also give the
tensions and torques where the polygon method cannot."""

from __future__ import annotations

from functools import partial

import numpy as np

from .. import formulation
from ..formulation import Constraints
from ..solvers import STATUS_OPTIMAL, STATUS_UNBOUNDED, LinearProgram, solve
from .result import _Piece

# First relative step by which a speed reached in the forward pass is lowered when rounding leaves
# its LP a hair infeasible (it sits on the boundary of the controllable set); tenfold each retry.
_SHRINK = 1e-9


# ------------------------------------------------------------------------------ LPs
def _point_lp(cons: Constraints, c) -> LinearProgram:
    """The LPs of every point of ``cons`` alone, objective ``c`` (maximised)."""
    return cons.lp(c)


def _piece_lp(cons: Constraints, i: int, delta: float, objectives, next_lo: float, next_hi: float, x_fixed=None):
    """The LPs of piece ``i`` (from point ``i`` to ``i + 1``), one per row of ``objectives``.

    Variables ``[u, x, w_i, w_i+1]``: the path acceleration of the piece, ``x`` at its start and
    the other variables (tensions, torques) at both ends; the end's ``x`` is ``x + 2 delta u``,
    which must also lie in ``[next_lo, next_hi]``. Objectives are over ``(u, x)``.
    """
    A0, A1 = cons.A_eq[i], cons.A_eq[i + 1]
    U0, U1 = cons.A_ub[i], cons.A_ub[i + 1]
    w = A0.shape[1] - 2  # tensions (and torques) per point
    k = 2 + 2 * w

    def at_end(A):
        """Rows of point i+1 in the piece's variables: x_end = x + 2 delta u."""
        out = np.zeros((A.shape[0], k))
        out[:, 0] = A[:, 0] + 2.0 * delta * A[:, 1]
        out[:, 1] = A[:, 1]
        out[:, 2 + w :] = A[:, 2:]
        return out

    def at_start(A):
        out = np.zeros((A.shape[0], k))
        out[:, : 2 + w] = A
        return out

    A_eq = np.concatenate([at_start(A0), at_end(A1)])
    b_eq = np.concatenate([cons.b_eq[i], cons.b_eq[i + 1]])
    # x_end within [0, cap^2 of the end] and within the end's controllable set
    x_end = np.zeros(k)
    x_end[0], x_end[1] = 2.0 * delta, 1.0
    hi_end = min(next_hi, cons.upper[i + 1, 1])
    A_ub = np.concatenate([at_start(U0), at_end(U1), [x_end, -x_end]])
    b_ub = np.concatenate([cons.b_ub[i], cons.b_ub[i + 1], [hi_end, -max(next_lo, 0.0)]])
    lower = np.concatenate([cons.lower[i], cons.lower[i + 1, 2:]])
    upper = np.concatenate([cons.upper[i], cons.upper[i + 1, 2:]])
    if x_fixed is not None:
        lower[1] = upper[1] = x_fixed
    objectives = np.atleast_2d(objectives)
    B = objectives.shape[0]
    c = np.zeros((B, k))
    c[:, :2] = objectives
    rep = lambda a: np.broadcast_to(a, (B,) + a.shape).copy()  # noqa: E731
    return LinearProgram(c, rep(A_eq), rep(b_eq), rep(A_ub), rep(b_ub), rep(lower), rep(upper))


def _rest_to_rest(cons: Constraints, s: np.ndarray, solver, unit: str) -> _Piece:
    """TOPP-RA on the grid ``s`` of one piece, from rest to rest.

    The LPs are over the scaled ``u~, x~`` of the constraints (``x~_end = x~ + 2 delta~ u~`` with
    ``delta~ = delta scale_u / scale_x``); the results are physical.
    """
    K = s.size - 1
    su, sx = float(cons.scale[0]), float(cons.scale[1])
    m = cons.m
    piece = partial(_Piece.of, K, m)

    k = cons.size
    e_x = np.eye(k)[1]
    # the maximum velocity curve: the largest x with some admissible acceleration, every point at once
    mvc = solve(_point_lp(cons, e_x), solver)
    # unbounded: nothing in the limits depends on the speed there (no drum inertia, no speed limit)
    unbounded = mvc.status == STATUS_UNBOUNDED
    held = (mvc.status == STATUS_OPTIMAL) | unbounded
    if not held.all():
        i = int(np.flatnonzero(~held)[0])
        return piece("infeasible", f"the platform cannot be held at s = {s[i]:.6g} {unit}, even at rest")
    limit = np.where(unbounded, np.inf, np.sqrt(np.maximum(np.where(unbounded, 0.0, mvc.x[:, 1]), 0.0) * sx))
    # the speeds the motion reaches can be far below the limits (a heavy platform): x in units of
    # the squared speed the typical acceleration reaches over the piece, or of the limits if lower
    x_reach = 2.0 * su * (s[-1] - s[0])
    if x_reach < sx:
        cons = cons.rescaled(1, x_reach)
        sx = x_reach

    # 1. backward: controllable sets, from {0} at the end
    lo, hi = np.zeros(K + 1), np.zeros(K + 1)
    for i in range(K - 1, -1, -1):
        sol = solve(_piece_lp(cons, i, (s[i + 1] - s[i]) * su / sx, [[0.0, 1.0], [0.0, -1.0]], lo[i + 1], hi[i + 1]),
                    solver)
        if not np.all(sol.status == STATUS_OPTIMAL):
            return piece("infeasible", f"no admissible motion reaches the end at rest from s = {s[i]:.6g} {unit}",
                         ctrl=np.sqrt(np.maximum(hi, 0.0) * sx), limit=limit)
        hi[i], lo[i] = max(sol.x[0, 1], 0.0), max(sol.x[1, 1], 0.0)
    ctrl = np.sqrt(hi * sx)
    if lo[0] > 1e-9 * hi[0]:
        return piece("infeasible", f"the motion cannot start at rest: the slowest controllable speed at s = "
                     f"{s[0]:.6g} {unit} is {np.sqrt(lo[0] * sx):.6g} {unit}/s", ctrl=ctrl, limit=limit)

    # 2. forward from rest: on each piece the largest acceleration that keeps the end controllable
    x = np.zeros(K + 1)
    accel = np.zeros(K)
    tension, torque = np.full((K, m), np.nan), np.full((K, m), np.nan)
    for i in range(K):
        delta = (s[i + 1] - s[i]) * su / sx
        xi = min(x[i], hi[i])
        for attempt in range(5):
            sol = solve(_piece_lp(cons, i, delta, [[1.0, 0.0]], lo[i + 1], hi[i + 1], x_fixed=xi), solver)
            if sol.status[0] == STATUS_OPTIMAL:
                break
            # x_i sits on the boundary of the controllable set, where a single acceleration is left;
            # rounding can leave it a hair outside: lower it by 1e-9, 1e-8, ... relative
            f = _SHRINK * 10.0**attempt
            xi = max(xi * (1.0 - f) - f * hi[i], 0.0)
        else:
            # the fast backend at a vertex where one acceleration is left: the reference settles it
            xi = min(x[i], hi[i])
            sol = formulation.solve_feasible(_piece_lp(cons, i, delta, [[1.0, 0.0]], lo[i + 1], hi[i + 1],
                                                       x_fixed=xi), solver)
        if sol.status[0] != STATUS_OPTIMAL:
            return piece("infeasible", f"the forward pass found no admissible acceleration at s = {s[i]:.6g} {unit} "
                         f"(speed {np.sqrt(xi * sx):.6g} {unit}/s)", ctrl=ctrl, limit=limit)
        x[i] = xi
        z = sol.x[0, :k] * cons.scale
        accel[i] = z[0]
        tension[i] = cons.tensions(z[None])[0]
        torque[i] = cons.subset([i]).torques(z[None])[0]
        x[i + 1] = min(max(xi + 2.0 * delta * sol.x[0, 0], lo[i + 1]), hi[i + 1])
    # the last piece ends at rest exactly (its LP had x_K in [0, 0] within tolerance)
    x = x * sx
    x[K] = 0.0
    accel[K - 1] = (x[K] - x[K - 1]) / (2.0 * (s[K] - s[K - 1]))
    return piece("ok", "", speed=np.sqrt(x), accel=accel, ctrl=ctrl, limit=limit, tension=tension, torque=torque)


def _pieces_lp(cons: Constraints, delta, next_lo, next_hi, x_fixed) -> LinearProgram:
    """The forward LPs of every piece at once (the LP of :func:`_piece_lp` with ``x`` fixed and the
    objective ``u``), over the scaled variables: ``delta``, ``next_lo``, ``next_hi``, ``x_fixed``
    shape (K,)."""
    K = delta.size
    k = cons.size
    w = k - 2
    k2 = 2 + 2 * w

    def at_start(A):
        out = np.zeros(A.shape[:2] + (k2,))
        out[:, :, :k] = A
        return out

    def at_end(A):
        out = np.zeros(A.shape[:2] + (k2,))
        out[:, :, 0] = A[:, :, 0] + 2.0 * delta[:, None] * A[:, :, 1]
        out[:, :, 1] = A[:, :, 1]
        out[:, :, k:] = A[:, :, 2:]
        return out

    A_eq = np.concatenate([at_start(cons.A_eq[:-1]), at_end(cons.A_eq[1:])], axis=1)
    b_eq = np.concatenate([cons.b_eq[:-1], cons.b_eq[1:]], axis=1)
    x_end = np.zeros((K, 1, k2))
    x_end[:, 0, 0], x_end[:, 0, 1] = 2.0 * delta, 1.0
    hi_end = np.minimum(next_hi, cons.upper[1:, 1])
    A_ub = np.concatenate([at_start(cons.A_ub[:-1]), at_end(cons.A_ub[1:]), x_end, -x_end], axis=1)
    b_ub = np.concatenate([cons.b_ub[:-1], cons.b_ub[1:], hi_end[:, None], -np.maximum(next_lo, 0.0)[:, None]],
                          axis=1)
    lower = np.concatenate([cons.lower[:-1], cons.lower[1:, 2:]], axis=1)
    upper = np.concatenate([cons.upper[:-1], cons.upper[1:, 2:]], axis=1)
    lower[:, 1] = upper[:, 1] = x_fixed
    c = np.zeros((K, k2))
    c[:, 0] = 1.0
    return LinearProgram(c, A_eq, b_eq, A_ub, b_ub, lower, upper)


def _piece_forces(cons: Constraints, s, x, lo, hi, solver, pieces=None):
    """Tensions and torques at the start of each piece (or of the ``pieces``): the forward LPs at
    the speeds ``x`` (physical), all in one batch."""
    su, sx = float(cons.scale[0]), float(cons.scale[1])
    x_reach = 2.0 * su * (s[-1] - s[0])
    if x_reach < sx:
        cons = cons.rescaled(1, x_reach)
        sx = x_reach
    K = s.size - 1
    k = cons.size
    pieces = np.arange(K) if pieces is None else np.asarray(pieces)
    delta = np.diff(s) * su / sx
    lp = _pieces_lp(cons, delta, lo[1:] / sx, hi[1:] / sx, x[:-1] / sx)
    sol = formulation.solve_feasible(lp[pieces], solver)
    ok = sol.status == STATUS_OPTIMAL
    z = np.full((pieces.size, k), np.nan)
    z[ok] = sol.x[ok, :k] * cons.scale
    z[:, 1] = x[pieces]
    sub = cons.subset(pieces)
    tension = np.where(ok[:, None], cons.tensions(z), np.nan)
    torque = np.where(ok[:, None], sub.torques(np.where(np.isnan(z), 0.0, z)), np.nan)
    return tension, torque
