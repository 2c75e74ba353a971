r"""The fastest motion along a path that the robot can guarantee, at rest at every stop.

Along a path ``q(s)`` (:mod:`cdpr.paths`; a straight segment is one case) the state is the path
parameter ``s`` with ``x = s_dot^2`` and ``u = s_ddot``. At a point the set of ``(u, x)`` the cables
and motors allow is convex: the projection of the polyhedron of :mod:`cdpr.formulation` (full or
simplified model, the same set), with the motor speed limits bounding ``x``.

The motion is found by reachability analysis (TOPP-RA: Pham and Pham, IEEE T-RO 34(3), 2018) on a
grid ``s_0 = 0 < s_1 < ... < s_K = L``, with constant path acceleration ``u_i`` on each piece, so
that ``x_{i+1} = x_i + 2 (s_{i+1} - s_i) u_i``:

1. backward, the *controllable* sets ``[x_lo_i, x_hi_i]`` of the speeds from which the end can
   still be reached at rest, two LPs per grid point, from ``{0}`` at ``s_K``;
2. forward from rest, at each grid point the largest acceleration that keeps the next speed
   controllable, one LP per grid point.

The constraints hold at the grid points (collocation); between them the state moves by one piece
of constant acceleration, so the tensions there can leave their limits by an amount that shrinks
with the grid step (``cdpr.simulation.verify_law`` measures it). A path on which no motion exists
(a point where the platform cannot even be held at rest, or an end that cannot be reached at rest)
is a result with status ``'infeasible'`` and the position where that was found, not an exception.
A path with stops (``path.stops``, a corner without a common tangent) is solved piece by piece,
each from rest to rest, and the pieces are joined.

With drive-train friction the Coulomb torque is exact (the sign of each drum speed inside a piece,
the band at its ends, where the drums are at rest); viscous friction is handled by a convex-concave
iteration whose every pass is admissible and no longer than the one before (``iterations``,
``convergence``, ``pass_durations``; ``docs/theory/friction.md``).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np

from . import formulation
from .formulation import MODELS, Constraints, FrictionLines
from .polygon import Polygons, admissible_polygons, admissible_polygons_of
from .robot import Robot
from .solvers import DEFAULT_SOLVER, STATUS_OPTIMAL, STATUS_UNBOUNDED, LinearProgram, solve
from .trajectory import PiecewiseLaw, StraightPath
from ._repr import result_repr

__all__ = ["TimeOptimalMotion", "time_optimal_motion", "time_optimal_motions", "METHODS"]

#: ``'polygon'``: the reachability passes as closed forms over the admissible polygons
#: (:mod:`cdpr.polygon`); ``'lp'``: one small LP per grid point and pass (the same discretisation).
METHODS = ("polygon", "lp")

# First relative step by which a speed reached in the forward pass is lowered when rounding leaves
# its LP a hair infeasible (it sits on the boundary of the controllable set); tenfold each retry.
_SHRINK = 1e-9


@dataclass(frozen=True)
class TimeOptimalMotion:
    """The time-optimal rest-to-rest motion along a straight path.

    Attributes
    ----------
    status : str
        ``'ok'`` or ``'infeasible'`` (no rest-to-rest motion exists; see ``message``), or a pose
        status (``'singular'``, ``'outside_frame'``) of a grid point.
    message : str
    s : ndarray, shape (K + 1,)
        Grid of arc lengths [m].
    positions : ndarray, shape (K + 1, d)
    speed : ndarray, shape (K + 1,)
        Speed at the grid points [m/s].
    accel : ndarray, shape (K,)
        Acceleration of each piece [m/s^2].
    time : ndarray, shape (K + 1,)
        Time at the grid points [s].
    duration : float
        Travel time [s] (``inf`` when infeasible).
    speed_controllable : ndarray, shape (K + 1,)
        Upper end of the controllable set: the largest speed at ``s_i`` from which the end is still
        reached at rest [m/s].
    speed_limit : ndarray, shape (K + 1,)
        The largest speed at which the platform can be at ``s_i`` at all, with some admissible
        acceleration (the "maximum velocity curve") [m/s].
    tension, torque : ndarray, shape (K, m)
        Tensions [N] and motor torques [N m] at the start of each piece.
    model, solver : str
    compute_seconds : float
    method : str
        ``'polygon'`` or ``'lp'`` (:data:`METHODS`): how the passes were solved.
    unit : str
        ``'m'`` (speeds in m/s) or ``'rad'`` (rad/s, a rotation-only path).
    friction_exact : bool or None
        ``None`` without drive-train friction; True with Coulomb friction only (one pass, exact
        rows); False with viscous friction (the convex-concave iteration: every pass admissible,
        the optimum of the true rows approached from the safe side).
    iterations : int
        Passes with the rows linearised at the previous profile (0 without viscous friction).
    convergence : float
        Relative change of the duration at the last pass (0 without viscous friction).
    pass_durations : tuple of float
        The duration of each admissible pass [s], non-increasing (empty without viscous friction).
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    robot: Robot = field(repr=False)
    path: object = field(repr=False)
    status: str
    message: str
    s: np.ndarray
    positions: np.ndarray
    speed: np.ndarray
    accel: np.ndarray
    time: np.ndarray
    duration: float
    speed_controllable: np.ndarray
    speed_limit: np.ndarray
    tension: np.ndarray
    torque: np.ndarray
    model: str
    solver: str
    compute_seconds: float
    unit: str = "m"
    method: str = "polygon"
    friction_exact: bool | None = None
    iterations: int = 0
    convergence: float = 0.0
    pass_durations: tuple = ()

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def law(self) -> PiecewiseLaw:
        """The motion as a law of constant-acceleration pieces (for ``check_law``, ``verify_law``)."""
        if not self.ok:
            raise ValueError(f"status: the motion is {self.status!r}; there is no law to give")
        return PiecewiseLaw.from_knots(self.time, self.s, self.speed, self.accel)

    def to_dict(self) -> dict:
        """The JSON view of ``cdpr optimal --json``."""
        return {
            "status": self.status,
            "message": self.message,
            "model": self.model,
            "solver": self.solver,
            "method": self.method,
            "duration": self.duration,
            "s": self.s,
            "time": self.time,
            "speed": self.speed,
            "accel": self.accel,
            "speed_controllable": self.speed_controllable,
            "speed_limit": self.speed_limit,
            "tension": self.tension,
            "torque": self.torque,
            "cable_names": list(self.robot.cable_names),
            "compute_seconds": self.compute_seconds,
            **({} if self.friction_exact is None else {
                "friction": {"exact": self.friction_exact, "iterations": self.iterations,
                             "convergence": self.convergence, "pass_durations": list(self.pass_durations)}}),
        }

    def plot(self, ax=None, which: str = "phase"):
        """``which='phase'``: speed against arc length with its limits; ``'time'``: speed and
        acceleration against time."""
        from .plotting import plot_time_optimal

        return plot_time_optimal(self, ax=ax, which=which)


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


# ------------------------------------------------------------------------------ one rest-to-rest piece
@dataclass(frozen=True)
class _Piece:
    """The motion along one stop-to-stop piece, or why there is none (``message``)."""

    status: str
    message: str
    speed: np.ndarray  # (K + 1,)
    accel: np.ndarray  # (K,)
    ctrl: np.ndarray  # (K + 1,)
    limit: np.ndarray  # (K + 1,)
    tension: np.ndarray  # (K, m)
    torque: np.ndarray  # (K, m)


def _rest_to_rest(cons: Constraints, s: np.ndarray, solver, unit: str) -> _Piece:
    """TOPP-RA on the grid ``s`` of one piece, from rest to rest.

    The LPs are over the scaled ``u~, x~`` of the constraints (``x~_end = x~ + 2 delta~ u~`` with
    ``delta~ = delta scale_u / scale_x``); the results are physical.
    """
    K = s.size - 1
    su, sx = float(cons.scale[0]), float(cons.scale[1])
    m = cons.m
    nan_k, nan_k1 = np.full(K, np.nan), np.full(K + 1, np.nan)

    def piece(status, message, speed=nan_k1, accel=nan_k, ctrl=nan_k1, limit=nan_k1, tension=None, torque=None):
        return _Piece(status, message, speed, accel, ctrl, limit,
                      np.full((K, m), np.nan) if tension is None else tension,
                      np.full((K, m), np.nan) if torque is None else torque)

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


def _compact(mask, fill, *arrays):
    """The entries of each row of ``arrays`` (K, n) where ``mask`` holds, moved to the front and
    cut to the widest row; the rest ``fill`` (one value per array). Returns the arrays and the mask."""
    order = np.argsort(~mask, axis=1, kind="stable")
    w = max(int(mask.sum(axis=1).max()) if mask.size else 0, 1)
    order = order[:, :w]
    m = np.take_along_axis(mask, order, axis=1)
    out = [np.where(m, np.take_along_axis(a, order, axis=1), f) for a, f in zip(arrays, fill)]
    return out, m


@dataclass(frozen=True)
class _PieceRows:
    """The rows ``a u + b x <= c`` of every piece's ``(u, x)`` (point ``i`` admissible at ``(u, x)``,
    point ``i + 1`` at ``(u, x + 2 delta u)``), in the closed forms the passes need (K pieces)."""

    up: tuple  # (a, b, c) of the rows with a > 0 (upper bounds on u), (K, nu), padded a=1, b=0, c=inf
    dn: tuple  # (a, b, c) of the rows with a < 0, (K, nd), padded a=-1, b=0, c=inf
    x_lo: np.ndarray  # (K,) the range of x over the piece's polygon (inf, -inf where empty)
    x_hi: np.ndarray
    U: np.ndarray  # (K,) the size of the polygons in u and x, for the tolerance of parallel rows
    X: np.ndarray


def _piece_rows(poly: Polygons, s: np.ndarray) -> _PieceRows:
    """The half-planes of each piece (:class:`_PieceRows`) and each piece's own range of ``x``:
    Fourier-Motzkin over every pair of an upper and a lower bound on ``u``, and the rows without
    ``u``. Combinations are formed without dividing by ``a`` (``(-a_l) row_j + a_j row_l``), and a
    row whose ``a`` is below 1e-12 of its terms counts as one without ``u``."""
    delta = np.diff(s)
    E = poly.edges
    a1 = E[1:, :, 0] + 2.0 * delta[:, None] * E[1:, :, 1]
    a1 = np.where(np.abs(a1) <= 1e-12 * (np.abs(E[1:, :, 0]) + 2.0 * delta[:, None] * np.abs(E[1:, :, 1])), 0.0, a1)
    a = np.concatenate([E[:-1, :, 0], a1], axis=1)
    b = np.concatenate([E[:-1, :, 1], E[1:, :, 1]], axis=1)
    c = np.concatenate([E[:-1, :, 2], E[1:, :, 2]], axis=1)
    zero = a == 0
    with np.errstate(divide="ignore", invalid="ignore"):
        r = c / np.where(b != 0, b, 1.0)
        x_hi = np.where(zero & (b > 0), r, np.inf).min(axis=1)
        x_lo = np.where(zero & (b < 0), r, -np.inf).max(axis=1)
        x_bad = np.any(zero & (b == 0) & (c < 0), axis=1)
        (au, bu, cu), mu = _compact(a > 0, (1.0, 0.0, np.inf), a, b, c)
        (ad, bd, cd), md = _compact(a < 0, (-1.0, 0.0, np.inf), a, b, c)
        # [piece, j (upper), l (lower)]: (a_j b_l - a_l b_j) x <= a_j c_l - a_l c_j
        aj, bj, cj = au[:, :, None], bu[:, :, None], np.where(mu, cu, 0.0)[:, :, None]
        al, bl, cl = ad[:, None, :], bd[:, None, :], np.where(md, cd, 0.0)[:, None, :]
        g = aj * bl - al * bj
        h = aj * cl - al * cj
        pair = mu[:, :, None] & md[:, None, :]
        par = np.abs(g) <= 1e-12 * (np.abs(aj * bl) + np.abs(al * bj))
        r = h / np.where(g != 0, g, 1.0)
        x_hi = np.minimum(x_hi, np.where(pair & ~par & (g > 0), r, np.inf).min(axis=(1, 2), initial=np.inf))
        x_lo = np.maximum(x_lo, np.where(pair & ~par & (g < 0), r, -np.inf).max(axis=(1, 2), initial=-np.inf))
        # the size of the polygons, for the tolerance of rows that are parallel
        Uz = np.nanmax(np.abs(poly.vertices[..., 0]), axis=1, initial=0.0)
        Xz = np.nanmax(np.abs(poly.vertices[..., 1]), axis=1, initial=0.0)
        Us, Xs = np.maximum(Uz[:-1], Uz[1:]), np.maximum(Xz[:-1], Xz[1:])
        size_j = np.abs(aj) * Us[:, None, None] + np.abs(bj) * Xs[:, None, None]
        size_l = np.abs(al) * Us[:, None, None] + np.abs(bl) * Xs[:, None, None]
        x_bad |= np.any(pair & par & (h < -1e-9 * (np.abs(aj) * size_l + np.abs(al) * size_j)), axis=(1, 2))
    x_lo = np.where(x_bad, np.inf, x_lo)
    return _PieceRows((au, bu, cu), (ad, bd, cd), x_lo, x_hi, Us, Xs)


def _next_terms(rows: _PieceRows, delta):
    """The bounds on ``x`` at the start of each piece that the end's range ``[lo, hi]`` gives, as
    affine functions ``alpha + beta * (hi or lo)``: ``x + 2 delta u <= hi`` against each lower bound
    on ``u`` (``(2 delta b - a) x <= 2 delta c - a hi``, ``a < 0``), ``x + 2 delta u >= lo`` against
    each upper one. Returns, per kind (upper bounds in ``hi``, in ``lo``, lower bounds in ``hi``,
    in ``lo``), ``(alpha, beta)`` (K, w) padded with ``(+-inf, 0)``, and the parallel rows:
    ``(d2 c, -a, tol)`` with ``2 delta c - a * end < -tol`` meaning no motion (padded ``tol = inf``)."""
    d2 = 2.0 * delta[:, None]
    out = []
    par_out = []
    for (a, b, c), sign in ((rows.dn, -1.0), (rows.up, 1.0)):
        live = np.isfinite(c)
        g = d2 * b - a
        r0 = d2 * np.where(live, c, 0.0)
        par = live & (np.abs(g) <= 1e-12 * (d2 * np.abs(b) + sign * a))
        with np.errstate(divide="ignore", invalid="ignore"):
            al, be = r0 / np.where(par | ~live, 1.0, g), -a / np.where(par | ~live, 1.0, g)
        upper = live & ~par & (g > 0)
        lower = live & ~par & (g < 0)
        out.append(((np.where(upper, al, np.inf), np.where(upper, be, 0.0)),
                    (np.where(lower, al, -np.inf), np.where(lower, be, 0.0))))
        tol = 1e-9 * (d2 * (sign * a * rows.U[:, None] + np.abs(b) * rows.X[:, None]) + sign * a * rows.X[:, None])
        par_out.append((np.where(par, r0, 0.0), np.where(par, -a, 0.0), np.where(par, tol, np.inf)))
    (hd, ld), (hu, lu) = out
    return hd, hu, ld, lu, par_out


def _backward(rows: _PieceRows, delta, tol):
    """The controllable sets ``[lo_i, hi_i]`` from ``{0}`` at the end; returns ``(lo, hi, fail)``
    with ``fail`` the last piece (counting from the start) whose set is empty, or -1.

    The upper ends are one sequential pass over per-piece lists (the bound of a piece is the
    smallest of affine functions of the next upper end while the lower ends stay 0); the lower
    ends and the checks follow at once over every piece, and a lower end above 0 anywhere (then
    the passes need both ends) repeats the pass with both."""
    K = delta.size
    hd, hu, ld, lu, par = _next_terms(rows, delta)
    # with lo = 0 at every end, the terms in lo are constants
    const_hi = np.minimum(rows.x_hi, hu[0].min(axis=1, initial=np.inf))
    A, B = hd[0].tolist(), hd[1].tolist()
    C = const_hi.tolist()
    hi = [0.0] * (K + 1)
    raw = [0.0] * K
    for i in range(K - 1, -1, -1):
        h = hi[i + 1]
        x = C[i]
        for al, be in zip(A[i], B[i]):
            v = al + be * h
            if v < x:
                x = v
        raw[i] = x
        hi[i] = x if x > 0.0 else 0.0
    hi = np.array(hi)
    lo_next = np.zeros(K)
    xmax = np.array(raw)
    xmin = _lower_ends(rows, ld, lu, hi[1:], lo_next)
    lo = np.zeros(K + 1)
    lo[:-1] = np.maximum(np.minimum(xmin, xmax), 0.0)
    # (a lower end of the rounding's size changes the upper ends by as little: they stand)
    if np.any(lo[:-1] > 1e-3 * tol):
        return _backward_both(rows, delta, tol, hd, hu, ld, lu, par)
    bad = (xmin > xmax + tol) | ~(xmax >= -tol) | _parallel_bad(par, hi[1:], lo_next)
    fail = int(np.flatnonzero(bad)[-1]) if bad.any() else -1
    if fail >= 0:
        hi[: fail + 1] = 0.0
        lo[: fail + 1] = 0.0
    return lo, hi, fail


def _lower_ends(rows, ld, lu, hi_next, lo_next):
    with np.errstate(invalid="ignore"):
        t1 = (ld[0] + ld[1] * hi_next[:, None]).max(axis=1, initial=-np.inf)
        t2 = (lu[0] + lu[1] * lo_next[:, None]).max(axis=1, initial=-np.inf)
    return np.maximum(rows.x_lo, np.maximum(t1, t2))


def _parallel_bad(par, hi_next, lo_next):
    (r_d, a_d, t_d), (r_u, a_u, t_u) = par
    return (np.any(r_d + a_d * hi_next[:, None] < -t_d, axis=1)
            | np.any(r_u + a_u * lo_next[:, None] < -t_u, axis=1))


def _backward_both(rows, delta, tol, hd, hu, ld, lu, par):
    """:func:`_backward` with both ends of the controllable sets in the sequential pass."""
    K = delta.size
    lists = [np.asarray(v).tolist() for v in (hd[0], hd[1], hu[0], hu[1], ld[0], ld[1], lu[0], lu[1])]
    HDa, HDb, HUa, HUb, LDa, LDb, LUa, LUb = lists
    (r_d, a_d, t_d), (r_u, a_u, t_u) = (tuple(np.asarray(v).tolist() for v in q) for q in par)
    xh, xl = rows.x_hi.tolist(), rows.x_lo.tolist()
    lo, hi = [0.0] * (K + 1), [0.0] * (K + 1)
    for i in range(K - 1, -1, -1):
        h, l_ = hi[i + 1], max(lo[i + 1], 0.0)
        xmax = min([xh[i]] + [p + q * h for p, q in zip(HDa[i], HDb[i])] + [p + q * l_ for p, q in zip(HUa[i], HUb[i])])
        xmin = max([xl[i]] + [p + q * h for p, q in zip(LDa[i], LDb[i])] + [p + q * l_ for p, q in zip(LUa[i], LUb[i])])
        if (any(r + a * h < -t for r, a, t in zip(r_d[i], a_d[i], t_d[i]))
                or any(r + a * l_ < -t for r, a, t in zip(r_u[i], a_u[i], t_u[i]))
                or xmin > xmax + tol or not xmax >= -tol):
            lo, hi = np.array(lo), np.array(hi)
            hi[: i + 1] = lo[: i + 1] = 0.0
            return lo, hi, i
        hi[i], lo[i] = max(xmax, 0.0), max(min(xmin, xmax), 0.0)
    return np.array(lo), np.array(hi), -1


def _forward(rows: _PieceRows, delta, lo, hi, tol):
    """From rest, on each piece the largest acceleration that keeps its end controllable (one
    sequential pass; the smallest upper bound on ``u`` at the speed reached); returns
    ``(x, accel, fail)`` with ``fail`` the first piece without an admissible acceleration, or -1."""
    K = delta.size
    au, bu, cu = rows.up
    with np.errstate(invalid="ignore"):
        P, Q = (cu / au).tolist(), np.where(np.isfinite(cu), -bu / au, 0.0).tolist()
    t = (0.5 / delta).tolist()
    d2 = (2.0 * delta).tolist()
    hil, lol = hi.tolist(), np.maximum(lo, 0.0).tolist()
    x = [0.0] * (K + 1)
    accel = [0.0] * K
    xs = [0.0] * K
    for i in range(K):
        xi = x[i] if x[i] < hil[i] else hil[i]
        hn, ln = hil[i + 1], lol[i + 1]
        uh = (hn - xi) * t[i]
        for p, q in zip(P[i], Q[i]):
            v = p + q * xi
            if v < uh:
                uh = v
        xs[i], accel[i] = xi, uh
        xn = xi + d2[i] * uh
        x[i + 1] = hn if xn > hn else (ln if xn < ln else xn)
    xs, accel = np.array(xs), np.array(accel)
    # the lower bounds on u at the speeds reached: an acceleration exists where they stay below
    ad, bd, cd = rows.dn
    with np.errstate(invalid="ignore"):
        ul = np.maximum((np.maximum(lo[1:], 0.0) - xs) * (0.5 / delta),
                        np.where(np.isfinite(cd), (cd - bd * xs[:, None]) / ad, -np.inf).max(axis=1, initial=-np.inf))
    bad = ul > accel + 1e-9 * (np.abs(accel) + np.abs(ul)) + tol / delta
    fail = int(np.flatnonzero(bad)[0]) if bad.any() else -1
    x = np.array(x)
    x[:-1] = xs
    return x, accel, fail


def _rest_to_rest_polygons(cons: Constraints, s: np.ndarray, solver, unit: str, poly: Polygons) -> _Piece:
    """TOPP-RA on the grid ``s`` of one piece, from rest to rest, over the admissible polygons.

    The same problem as :func:`_rest_to_rest`, each pass a closed form: the controllable set of a
    piece is the range of ``x`` over the polygon of its ``(u, x)`` (point ``i`` at ``(u, x)``,
    point ``i + 1`` at ``(u, x + 2 delta u)``) cut by the next controllable set, ``u``
    eliminated (Fourier-Motzkin over the edges, every piece at once; the recursion over the next
    set is one pass over affine functions of it); the forward acceleration the smallest upper
    bound on ``u`` at the speed reached. The tensions and torques at the start of each piece are
    those of the forward LP of :func:`_rest_to_rest` at the speeds found (:func:`_piece_forces`).
    """
    K = s.size - 1
    m = cons.m
    nan_k, nan_k1 = np.full(K, np.nan), np.full(K + 1, np.nan)

    def piece(status, message, speed=nan_k1, accel=nan_k, ctrl=nan_k1, limit=nan_k1, tension=None, torque=None):
        return _Piece(status, message, speed, accel, ctrl, limit,
                      np.full((K, m), np.nan) if tension is None else tension,
                      np.full((K, m), np.nan) if torque is None else torque)

    empty = np.flatnonzero(poly.status == "empty")
    if empty.size:
        return piece("infeasible", f"the platform cannot be held at s = {s[empty[0]]:.6g} {unit}, even at rest")
    xmax = poly.x_max()
    limit = np.sqrt(np.maximum(xmax, 0.0))
    delta = np.diff(s)
    rows = _piece_rows(poly, s)
    tol = 1e-9 * float(np.max(np.abs(xmax))) if xmax.size else 0.0

    # 1. backward: controllable sets, from {0} at the end
    lo, hi, fail = _backward(rows, delta, tol)
    if fail >= 0:
        return piece("infeasible", f"no admissible motion reaches the end at rest from s = {s[fail]:.6g} {unit}",
                     ctrl=np.sqrt(np.maximum(hi, 0.0)), limit=limit)
    ctrl = np.sqrt(hi)
    # (the passes run on rows of the polygons' size: a speed far below it carries their rounding)
    if lo[0] > 1e-9 * hi[0] + 1e-3 * tol:
        return piece("infeasible", f"the motion cannot start at rest: the slowest controllable speed at s = "
                     f"{s[0]:.6g} {unit} is {np.sqrt(lo[0]):.6g} {unit}/s", ctrl=ctrl, limit=limit)

    # 2. forward from rest: the largest acceleration that keeps the end of each piece controllable
    x, accel, fail = _forward(rows, delta, lo, hi, tol)
    if fail >= 0:
        return piece("infeasible", f"the forward pass found no admissible acceleration at s = {s[fail]:.6g} {unit} "
                     f"(speed {np.sqrt(x[fail]):.6g} {unit}/s)", ctrl=ctrl, limit=limit)
    x[K] = 0.0
    accel[K - 1] = (x[K] - x[K - 1]) / (2.0 * (s[K] - s[K - 1]))
    tension, torque = _forces_on_edges(cons, poly, x, accel)
    lp = np.flatnonzero(np.isnan(tension).any(axis=1))
    if lp.size:
        t_lp, c_lp = _piece_forces(cons, s, x, lo, hi, solver, pieces=lp)
        tension[lp], torque[lp] = t_lp, c_lp
    return piece("ok", "", speed=np.sqrt(x), accel=accel, ctrl=ctrl, limit=limit, tension=tension, torque=torque)


def _forces_on_edges(cons: Constraints, poly: Polygons, x, accel):
    """Tensions and torques at the start of each piece from the polygons: ``(accel_i, x_i)`` lies
    in polygon ``i`` between the ends of its chord at ``x_i`` (each on an edge, or a vertex), whose
    solutions are those of the edge's vertices (``poly.solutions``) in proportion, and the point's
    the chord ends' in proportion. A convex combination of solutions is one (the constraints are
    linear), so the tensions and torques are admissible and give the motion; the set of them is
    not one point in general, and this is one choice (the forward LP makes another). NaN where a
    polygon has no solutions at its vertices or the point is not found in it."""
    K = accel.size
    m = cons.m
    tension, torque = np.full((K, m), np.nan), np.full((K, m), np.nan)
    if poly.solutions is None:
        return tension, torque
    V, Z = poly.vertices[:K], poly.solutions[:K]
    cnt = poly.count[:K]
    C = V.shape[1]
    J = np.arange(C)[None, :]
    valid = (J < cnt[:, None]) & (poly.status[:K, None] == "ok")
    nxt = np.where(J + 1 < cnt[:, None], J + 1, 0)
    A, ZA = V, Z
    B = np.take_along_axis(V, nxt[:, :, None], axis=1)
    ZB = np.take_along_axis(Z, nxt[:, :, None], axis=1)
    xq = x[:K, None]
    size = np.nanmax(np.abs(V[..., 1]), axis=1, initial=0.0)[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        dx = B[..., 1] - A[..., 1]
        t = (xq - A[..., 1]) / np.where(dx != 0, dx, 1.0)
        cross = valid & (dx != 0) & (t >= 0) & (t <= 1)
        # the vertices at that speed (a horizontal edge's ends, the top or the bottom)
        at = valid & (np.abs(A[..., 1] - xq) <= 1e-12 * np.maximum(size, 1e-300))
    t = np.where(cross, t, 0.0)
    u = np.where(cross, A[..., 0] + t * (B[..., 0] - A[..., 0]), np.where(at, A[..., 0], np.nan))
    zc = np.where(cross[..., None], ZA + t[..., None] * (ZB - ZA), ZA)
    cand = cross | at
    u_lo = np.where(cand, u, np.inf)
    u_hi = np.where(cand, u, -np.inf)
    jl, jh = np.argmin(u_lo, axis=1), np.argmax(u_hi, axis=1)
    ar = np.arange(K)
    ul, uh = u_lo[ar, jl], u_hi[ar, jh]
    ok = cand.any(axis=1)
    w = np.where(uh > ul, (accel - ul) / np.where(uh > ul, uh - ul, 1.0), 0.0)
    w = np.clip(w, 0.0, 1.0)[:, None]
    z = (1.0 - w) * zc[ar, jl] + w * zc[ar, jh]
    ok &= np.all(np.isfinite(z), axis=1)
    z[:, 0], z[:, 1] = accel, x[:K]
    if ok.any():
        tension[ok] = cons.tensions(z[ok])
        torque[ok] = cons.subset(np.flatnonzero(ok)).torques(z[ok])
    return tension, torque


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


def _grids(length: float, stops: np.ndarray, points: int) -> list[np.ndarray]:
    """One grid per stop-to-stop piece, about ``points`` values in all, at least 3 per piece."""
    stops = np.asarray(stops, dtype=float)
    spans = np.diff(stops)
    if stops.size == 2:
        return [np.linspace(0.0, length, points)]
    K = max(points - 1, 2 * spans.size)
    per = np.maximum(2, np.round(K * spans / length).astype(int))
    return [np.linspace(a, b, k + 1) for a, b, k in zip(stops[:-1], stops[1:], per)]


#: The convex-concave iteration of the time-optimal motion with viscous friction: largest number
#: of passes, and the relative change of the duration at which it stops.
FRICTION_MAX_PASSES = 8
FRICTION_RTOL = 1e-4


def _duration(pieces, grids) -> float:
    return float(sum(np.sum(2.0 * np.diff(g) / (pc.speed[:-1] + pc.speed[1:])) for pc, g in zip(pieces, grids)))


def _friction_passes(provider, samples, grids, margin, solve_pieces):
    """The pieces with drive-train friction (``docs/theory/friction.md``), and the result fields.

    Every grid point inside a piece has ``s_dot > 0``: the sign of each drum speed is that of its
    drum rate, the Coulomb torque a constant offset; at a piece's ends the drums are at rest, the
    whole band (and no viscous torque). Coulomb friction alone: one pass, exact. With viscous
    friction the rows of pass ``j + 1`` are linearised at the profile ``x_j`` of pass ``j``
    (:meth:`cdpr.formulation.FrictionLines.around`: the tangent where the term costs torque, the
    chords on ``[0, x_j]`` and ``[x_j, x_max]`` where it helps), conservative on ``[0, x_max]`` and
    exact at ``x_j``: each pass is admissible, and the previous profile is admissible in the next
    one, so the durations do not increase. The first linearisation is at the Coulomb-only profile
    (which itself is not admissible and is not returned); ``x_max`` is four times the squared
    speed limit of that pass.

    A grid point inside a piece is at rest only if no motion through it at a positive speed is
    admissible (its controllable set or speed limit is ``{0}``); its rows, those of a moving drum,
    would then be used at ``x = 0``, where the Coulomb torque is the whole band. Every pass checks
    for such points and solves again with them at rest (the band, ``x`` held at 0 with viscous
    friction) until none is left moving: the rows of every point are those of its state.
    """
    rows = [provider.with_lines(smp, margin) for smp in samples]
    ends = []
    for g in grids:
        e = np.zeros(g.size, dtype=bool)
        e[0] = e[-1] = True
        ends.append(e)

    def settled(make_lines, rest):
        """The pieces with ``rest`` grown by the interior points they stop at, and that ``rest``."""
        while True:
            pieces = solve_pieces([r(make_lines(i, e)) for i, (r, e) in enumerate(zip(rows, rest))])
            if isinstance(pieces, TimeOptimalMotion):
                return pieces, rest
            grown = [e | (pc.speed == 0.0) for e, pc in zip(rest, pieces)]
            if all(np.array_equal(a, b) for a, b in zip(grown, rest)):
                return pieces, rest
            rest = grown

    pieces, rest = settled(lambda i, e: FrictionLines.coulomb_only(e.size, rest=e), ends)
    robot = provider.robot
    if not np.any(robot.friction_viscous > 0) or isinstance(pieces, TimeOptimalMotion):
        return pieces, {"friction_exact": True}
    x_max = []
    for pc in pieces:
        lim2 = pc.limit**2
        top = float(np.max(pc.speed**2)) if pc.speed.size else 1.0
        x_max.append(np.where(np.isfinite(lim2), 4.0 * lim2, 16.0 * max(top, 1e-300)))
    prev, durations, change = pieces, [], np.inf
    for _ in range(FRICTION_MAX_PASSES):
        xps = [pc.speed**2 for pc in prev]

        def lines(i, e, xps=xps):
            # at rest: the band; inside a piece (x = 0 in the previous pass, or stopped at in this
            # one) x is held at 0 there (a piece's ends are at rest by construction)
            xp = np.where(e, 0.0, xps[i])
            floor = 1e-6 * max(float(np.max(xp)), 1e-300)
            held = e & ~ends[i]
            return FrictionLines.around(xp, np.where(held, 0.0, x_max[i]), rest=e, tangent=np.maximum(xp, floor))

        new, _ = settled(lines, [e | (x == 0.0) for e, x in zip(ends, xps)])
        if isinstance(new, TimeOptimalMotion):
            if not durations:
                return new, {}
            break  # keep the last admissible pass
        T = _duration(new, grids)
        if durations:
            change = abs(durations[-1] - T) / T
        durations.append(T)
        prev = new
        if change <= FRICTION_RTOL:
            break
    return prev, {"friction_exact": False, "iterations": len(durations),
                  "convergence": float(change) if len(durations) > 1 else float("nan"),
                  "pass_durations": tuple(durations)}


# ------------------------------------------------------------------------------ the algorithm
def time_optimal_motion(
    robot: Robot,
    path,
    *,
    points: int = 201,
    orientation=None,
    model: str = "full",
    solver: str | None = None,
    margin: float = 1e-3,
    method: str = "polygon",
) -> TimeOptimalMotion:
    """The fastest motion along a path within every limit (TOPP-RA), at rest at every stop.

    Parameters
    ----------
    robot : Robot
    path : cdpr.paths.Path, cdpr.trajectory.StraightPath or (start, end)
        The path (a pair of points is a straight segment [m]). Along a path with stops
        (``path.stops``) each stop-to-stop piece is solved from rest to rest and the pieces are
        joined.
    points : int
        Grid points along the whole path, ``K + 1`` (at least 3; at least 3 per piece); the error
        in the duration shrinks about in proportion to the grid step.
    orientation : array_like, optional
        Fixed orientation of a rigid platform along a straight segment [rad].
    model : {'full', 'simplified'}
        Which formulation gives the constraints (:mod:`cdpr.formulation`); both describe the same set.
    solver : {'reference', 'fast'}, optional
        LP backend.
    margin : float
        Fraction by which the tension range, the torque limits and the motor speed limits are
        tightened (default 1e-3): the constraints hold at both ends of every piece, and the margin
        absorbs what the motion can lose between them. ``0`` gives the plain optimum on the grid.
    method : {'polygon', 'lp'}
        ``'polygon'`` (default): the admissible ``(u, x)`` polygon of every grid point at once
        (:func:`cdpr.polygon.admissible_polygons`), then both passes in closed form over its edges;
        ``'lp'``: one small LP per grid point and pass. The same problem, the same result to
        rounding; a piece where some polygon is unbounded in ``x`` (no speed limit binds there)
        is solved by LPs.

    Returns
    -------
    TimeOptimalMotion
        ``status`` ``'ok'`` with the motion, or why there is none.

    Raises
    ------
    ValueError
        For bad arguments (a path of the wrong dimension, fewer than 3 points, unknown model).
    """
    t0 = _time.perf_counter()
    job = _prepare(robot, path, points, orientation, model, margin, method)
    provider = formulation.model(robot, model)
    if robot.has_friction:
        return _finish(robot, job, None, model, solver, method, t0, provider=provider, margin=float(margin))
    conses = [provider.constraints(smp, margin) for smp in job.samples]
    return _finish(robot, job, conses, model, solver, method, t0)


@dataclass(frozen=True)
class _Job:
    """One path's grids and samples (:func:`_prepare`)."""

    path: object
    unit: str
    grids: list
    samples: list
    s: np.ndarray
    positions: np.ndarray


def _prepare(robot, path, points, orientation, model, margin, method) -> _Job:
    """The arguments checked, and the path's grids (one per stop-to-stop piece) and samples."""
    if model not in MODELS:
        raise ValueError(f"model: expected one of {', '.join(MODELS)}, got {model!r}")
    if method not in METHODS:
        raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
    if not (hasattr(path, "sample") or isinstance(path, StraightPath)):
        path = StraightPath(*path)
    if path.d != robot.d:
        raise ValueError(f"path: a {path.d}-D path for a {robot.d}-D robot")
    if int(points) != points or points < 3:
        raise ValueError(f"points: expected a whole number >= 3, got {points!r}")
    margin = float(margin)
    if not (0.0 <= margin < 0.5):
        raise ValueError(f"margin: expected a fraction in [0, 0.5), got {margin!r}")
    unit = getattr(path, "unit", "m")
    stops = np.asarray(getattr(path, "stops", [0.0, path.length]), dtype=float)
    grids = _grids(path.length, stops, int(points))
    samples = []
    for g in grids:
        sg = g
        if len(grids) > 1:
            # sample each piece just inside its stops: at a corner the path's derivatives jump
            eps = 1e-10 * (g[-1] - g[0])
            sg = g.copy()
            sg[0], sg[-1] = g[0] + eps, g[-1] - eps
        samples.append(formulation.path_sample(path, sg, orientation if robot.is_rigid else None))
    s = np.concatenate([grids[0]] + [g[1:] for g in grids[1:]])
    P = np.concatenate([samples[0].position] + [smp.position[1:] for smp in samples[1:]])
    return _Job(path, unit, grids, samples, s, P)


def _finish(robot, job: _Job, conses, model, solver, method, t0, polys=None, provider=None,
            margin=None) -> TimeOptimalMotion:
    """Both passes of every piece of ``job`` over its constraints ``conses`` (and polygons
    ``polys``, computed here when not given), and the pieces joined; with drive-train friction
    the passes of :func:`_friction_passes` over the rows of ``provider`` (``conses`` unused)."""
    path, unit, grids, s, P = job.path, job.unit, job.grids, job.s, job.positions
    m = robot.m
    K = s.size - 1
    nan_k, nan_k1 = np.full(K, np.nan), np.full(K + 1, np.nan)
    fric = {}

    def result(status, message, speed=nan_k1, accel=nan_k, times=nan_k1, duration=np.inf, ctrl=nan_k1,
               limit=nan_k1, tension=None, torque=None):
        return TimeOptimalMotion(
            robot=robot, path=path, status=status, message=message, s=s, positions=P, speed=speed, accel=accel,
            time=times, duration=float(duration), speed_controllable=ctrl, speed_limit=limit,
            tension=np.full((K, m), np.nan) if tension is None else tension,
            torque=np.full((K, m), np.nan) if torque is None else torque,
            model=model, solver=solver or DEFAULT_SOLVER, compute_seconds=_time.perf_counter() - t0, unit=unit,
            method=method, **fric,
        )

    def solve_pieces(conses, polys=None):
        """The rest-to-rest pieces over the constraints ``conses``; a failed result or the pieces."""
        for g, c in zip(grids, conses):
            bad = np.flatnonzero(c.status != "ok")
            if bad.size:
                i = int(bad[0])
                return result(str(c.status[i]), f"the path's point at s = {g[i]:.6g} {unit} is {c.status[i]}")
        if polys is None:
            # the polygons of every piece's grid points in one call; a piece with a point held at
            # rest inside (x in [0, 0]) has a degenerate polygon there: LPs for that piece
            polys = [None] * len(conses)
            if method == "polygon":
                want = [i for i, c in enumerate(conses) if not np.any(c.upper[1:-1, 1] <= 0)]
                for i, p in zip(want, admissible_polygons_of([conses[i] for i in want], solver=solver) if want else []):
                    polys[i] = p
        out = []
        for g, c, poly in zip(grids, conses, polys):
            if poly is not None and poly.bounded.all():
                pc = _rest_to_rest_polygons(c, g, solver, unit, poly)
            else:
                pc = _rest_to_rest(c, g, solver, unit)
            if pc.status != "ok":
                return result(pc.status, pc.message)
            out.append(pc)
        return out

    if not robot.has_friction:
        pieces = solve_pieces(conses, polys)
    else:
        pieces, more = _friction_passes(provider, job.samples, grids, margin, solve_pieces)
        fric.update(more)
    if isinstance(pieces, TimeOptimalMotion):
        return pieces

    def join(name, knots=True):
        parts = [getattr(pc, name) for pc in pieces]
        return np.concatenate([parts[0]] + [p[1:] for p in parts[1:]]) if knots else np.concatenate(parts)

    speed, ctrl = join("speed"), join("ctrl")
    limit = join("limit")
    accel = join("accel", knots=False)
    tension, torque = join("tension", knots=False), join("torque", knots=False)
    if not robot.has_drums:  # an ideal drive train has no motor torques
        torque = np.full_like(torque, np.nan)
    dt = 2.0 * np.diff(s) / (speed[:-1] + speed[1:])
    times = np.concatenate([[0.0], np.cumsum(dt)])
    where = f" with {len(grids) - 1} stop(s) on the way" if len(grids) > 1 else ""
    return result("ok", f"time-optimal motion in {times[-1]:.6g} s over {path.length:.6g} {unit}{where}",
                  speed=speed, accel=accel, times=times, duration=times[-1], ctrl=ctrl, limit=limit,
                  tension=tension, torque=torque)


def _concatenate_samples(samples):
    from .paths import PathSample

    names = ("s", "position", "tangent", "tangent_derivative", "orientation", "angular_rate", "angular_rate_derivative")
    return PathSample(*(np.concatenate([getattr(smp, n) for smp in samples], axis=0) for n in names))


def time_optimal_motions(
    robot: Robot,
    paths,
    *,
    points: int = 201,
    orientation=None,
    model: str = "full",
    solver: str | None = None,
    margin: float = 1e-3,
) -> list[TimeOptimalMotion]:
    """:func:`time_optimal_motion` along many paths (the polygon method), the constraints and the
    admissible polygons of all their grid points each computed in one call: what a map of the
    time-optimal duration needs.

    Parameters
    ----------
    robot : Robot
    paths : sequence of paths
        Each as :func:`time_optimal_motion` takes it.
    points, orientation, model, solver, margin
        As :func:`time_optimal_motion`, the same for every path.

    Returns
    -------
    list of TimeOptimalMotion
        One per path, in order, each what :func:`time_optimal_motion` gives (to rounding: the
        formulation's units of ``u`` and ``x`` are those of all the paths' points together);
        ``compute_seconds`` is the time of the whole batch up to that motion.
    """
    t0 = _time.perf_counter()
    if robot.has_friction:  # the friction passes linearise each path's rows at its own profile
        return [time_optimal_motion(robot, p, points=points, orientation=orientation, model=model, solver=solver,
                                    margin=margin) for p in paths]
    jobs = [_prepare(robot, p, points, orientation, model, margin, "polygon") for p in paths]
    if not jobs:
        return []
    samples = [smp for job in jobs for smp in job.samples]
    cons = formulation.model(robot, model).constraints(_concatenate_samples(samples), margin)
    poly = admissible_polygons(cons, solver=solver)
    out, o = [], 0
    for job in jobs:
        conses, polys = [], []
        for smp in job.samples:
            sel = np.arange(o, o + smp.s.size)
            conses.append(cons.subset(sel))
            polys.append(poly.subset(sel))
            o += smp.s.size
        out.append(_finish(robot, job, conses, model, solver, "polygon", t0, polys))
    return out
