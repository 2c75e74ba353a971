"""Drive-train friction in the rows: :class:`FrictionLines` (how the viscous ``sqrt(x)`` is
replaced by tangents and chords, conservatively), the torque rows with friction
(:func:`_with_friction`) and :func:`friction_reach`, a segment from rest: one exact LP with
Coulomb friction, with viscous friction the bracketed iteration of linearised segment LPs
(conservative; the index and the law check take the exact :mod:`cdpr.indices._viscous_reach`,
which falls back to it) (``docs/theory/friction.md``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .._reduce import max_abs_last
from ..robot import Robot
from ..solvers import STATUS_OPTIMAL, STATUS_UNBOUNDED as _UNBOUNDED, solve
from .rows import U, X, Constraints, solve_feasible


# ------------------------------------------------------------------------------ friction
def _tangent(x0):
    """``(alpha, beta)`` of the tangent ``alpha x + beta`` of ``sqrt`` at ``x0`` (>= sqrt everywhere;
    ``(0, 0)`` at ``x0 = 0``, which is exact there only)."""
    x0 = np.asarray(x0, dtype=float)
    r = np.sqrt(np.maximum(x0, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        alpha = np.where(r > 0, 0.5 / np.where(r > 0, r, 1.0), 0.0)
    return alpha, 0.5 * r


def _chord(xa, xb):
    """``(alpha, beta)`` of the chord of ``sqrt`` on ``[xa, xb]`` (<= sqrt there); the tangent at
    ``xa`` where the interval is a point (exact there only)."""
    ra, rb = np.sqrt(np.maximum(xa, 0.0)), np.sqrt(np.maximum(xb, 0.0))
    s = ra + rb
    point = ~(rb > ra)
    ta, tb = _tangent(xa)
    with np.errstate(divide="ignore", invalid="ignore"):
        alpha = np.where(point, ta, 1.0 / np.where(point, 1.0, s))
        beta = np.where(point, tb, ra * rb / np.where(point, 1.0, s))
    return alpha, beta


@dataclass(frozen=True)
class FrictionLines:
    r"""How drive-train friction enters the rows at N points (``docs/theory/friction.md``).

    The friction torque of drum ``i`` is ``f_c sign(k_i) + f_v k_i sqrt(x)`` (``k_i`` the drum
    rate, ``x = s_dot^2``, ``s_dot >= 0``). The Coulomb term is exact: the sign of ``k_i``, or at
    rest and where ``k_i`` is zero the whole band (both torque rows tightened by ``f_c``). In a
    torque row where the viscous term costs torque ``sqrt(x)`` is replaced by its tangent at
    ``tangent`` (above it for every ``x``), where it helps by the chord on each interval of
    ``chords`` (one row per chord; below ``sqrt`` on that interval): every row is then tighter
    than the true one for ``x`` in ``[0, x_max]``, where ``x_max`` bounds ``x`` — conservative,
    exact at the tangent point and at the chords' ends.

    Attributes
    ----------
    rest : ndarray of bool, shape (N,)
        The drums are at rest (``x = 0``): the Coulomb band.
    tangent : ndarray, shape (N,)
        Tangent point of the costing rows [unit^2/s^2].
    chords : ndarray, shape (N, J, 2)
        Intervals ``[x_a, x_b]`` of the chords of the helping rows; their union must cover
        ``[0, x_max]`` [unit^2/s^2].
    x_max : ndarray, shape (N,)
        Upper bound on ``x`` [unit^2/s^2] (``inf`` allowed only without viscous friction).
    """

    rest: np.ndarray
    tangent: np.ndarray
    chords: np.ndarray
    x_max: np.ndarray

    @classmethod
    def at_rest(cls, N: int) -> "FrictionLines":
        """Every point at rest (``x = 0``): the Coulomb band, no viscous torque. Exact."""
        z = np.zeros(N)
        return cls(np.ones(N, dtype=bool), z, np.zeros((N, 1, 2)), z)

    @classmethod
    def at_speeds(cls, x) -> "FrictionLines":
        """Exact at the squared speeds ``x`` (shape (N,)), for LPs that fix ``x`` there: the
        lines pass through ``(x, sqrt(x))``; the band where ``x = 0``."""
        x = np.asarray(x, dtype=float)
        return cls(x <= 0, x.copy(), np.stack([x, x], axis=-1)[:, None, :], x.copy())

    @classmethod
    def coulomb_only(cls, N: int, rest=None) -> "FrictionLines":
        """The Coulomb torque alone (the viscous term dropped: NOT conservative with viscous
        friction; a starting point of the iterations), any ``x``."""
        z = np.zeros(N)
        return cls(np.zeros(N, dtype=bool) if rest is None else np.asarray(rest, bool), z,
                   np.zeros((N, 1, 2)), np.full(N, np.inf))

    @classmethod
    def on_range(cls, x_hi) -> "FrictionLines":
        """Conservative on ``[0, x_hi]`` (shape (N,)): the chord on it, the tangent at
        ``x_hi / 4`` (which errs by ``sqrt(x_hi) / 4`` at both ends)."""
        x_hi = np.asarray(x_hi, dtype=float)
        z = np.zeros_like(x_hi)
        return cls(np.zeros(x_hi.shape, dtype=bool), x_hi / 4.0, np.stack([z, x_hi], axis=-1)[:, None, :], x_hi)

    @classmethod
    def around(cls, x_prev, x_max, rest=None, tangent=None) -> "FrictionLines":
        """Exact at ``x_prev`` (shape (N,)), conservative on ``[0, x_max]``: the tangent at
        ``x_prev`` (or at ``tangent`` where given) and the chords on ``[0, x_prev]`` and
        ``[x_prev, x_max]`` (the convex-concave iteration of the time-optimal motion)."""
        x_prev = np.asarray(x_prev, dtype=float)
        x_max = np.maximum(np.asarray(x_max, dtype=float), x_prev)
        z = np.zeros_like(x_prev)
        chords = np.stack([np.stack([z, x_prev], axis=-1), np.stack([x_prev, x_max], axis=-1)], axis=1)
        return cls(np.zeros(x_prev.shape, dtype=bool) if rest is None else np.asarray(rest, bool),
                   x_prev.copy() if tangent is None else np.asarray(tangent, dtype=float), chords, x_max)

    def subset(self, sel) -> "FrictionLines":
        return FrictionLines(self.rest[sel], self.tangent[sel], self.chords[sel], self.x_max[sel])


def _with_friction(cons: "Constraints", robot: Robot, lines: FrictionLines) -> "Constraints":
    """``cons`` with the torque rows ``|c + f| <= c_max`` of :class:`FrictionLines` (the full
    model's torque rows replaced; the simplified model's torque bounds become rows, its ``c``
    the net drum torque ``r tau + I alpha``)."""
    N, m = cons.N, cons.m
    if lines.rest.shape != (N,):
        raise ValueError(f"friction: lines for {lines.rest.shape[0]} points, the sample has {N}")
    fc = np.asarray(robot.friction_coulomb, dtype=float)
    fv = np.asarray(robot.friction_viscous, dtype=float)
    kk = cons.drum_rate
    big = max_abs_last(kk)[:, None]
    band = lines.rest[:, None] | (np.abs(kk) <= 1e-9 * big) | ~np.isfinite(kk)
    sgn = np.where(band, 0.0, np.sign(kk))
    c_up = np.where(band, fc, fc * sgn)  # Coulomb torque of the upper row, the worse side on the band
    c_lo = np.where(band, fc, -fc * sgn)
    v = np.where(band & (lines.rest[:, None]), 0.0, fv * np.where(np.isfinite(kk), kk, 0.0))  # f_v k
    at, bt = _tangent(lines.tangent)
    J = lines.chords.shape[1] if np.any(v != 0) else 1
    T = cons.torque_map
    cmax = np.broadcast_to(robot.torque_max, (N, m))
    rows, rhs = [], []
    for j in range(J):
        ac, bc = _chord(lines.chords[:, j, 0], lines.chords[:, j, 1])
        # upper row T z + v l(x) <= c_max - c_up: the tangent where v > 0 (it costs), else the chord
        a_u = np.where(v > 0, at[:, None], ac[:, None])
        b_u = np.where(v > 0, bt[:, None], bc[:, None])
        up = T.copy()
        up[:, :, X] += v * a_u
        # lower row -T z - v l(x) <= c_max - c_lo: the tangent where v < 0
        a_l = np.where(v < 0, at[:, None], ac[:, None])
        b_l = np.where(v < 0, bt[:, None], bc[:, None])
        lo = -T
        lo[:, :, X] -= v * a_l
        rows += [up, lo]
        rhs += [cmax - c_up - v * b_u, cmax - c_lo + v * b_l]
    A_ub = np.concatenate(rows, axis=1)
    A_ub *= cons.scale
    b_ub = np.concatenate(rhs, axis=1)
    lower, upper = cons.lower.copy(), cons.upper.copy()
    if cons.model == "simplified":  # the torques are rows now; c is the net drum torque
        lower[:, 2 + m:], upper[:, 2 + m:] = -np.inf, np.inf
    with np.errstate(invalid="ignore", divide="ignore"):
        upper[:, X] = np.minimum(upper[:, X], np.asarray(lines.x_max, dtype=float) / cons.scale[X])
    return replace(cons, A_ub=A_ub, b_ub=b_ub, lower=lower, upper=upper, friction=(fc * sgn, v))


#: The viscous iterations of :func:`friction_reach`: largest number of passes, and the relative
#: width of the bracket at which they stop.
VISCOUS_MAX_PASSES = 40
VISCOUS_RTOL = 1e-4


def friction_reach(rows, sel, u0, du, dx, t0, solver=None, viscous: bool = True, known_feasible: bool = False) -> dict:
    r"""How far along a segment from rest the motion stays admissible with friction.

    At each point the largest ``t`` such that every point of the segment from ``(u0, 0)`` to
    ``(u0 + t du, t dx)`` (``dx > 0``) is admissible under the true rows with friction.

    Coulomb friction alone: the rows of a moving drum (the sign of ``k``) are linear, one LP over
    both ends (:meth:`Constraints.segment`) is exact for ``x > 0`` (the start, at rest, is the
    caller's: the band is tighter there). Viscous friction: for a trial ``T`` the rows are
    linearised conservatively on ``[0, T dx]`` (:meth:`FrictionLines.on_range`); the LP's answer
    ``t <= T`` is guaranteed. ``T`` is bracketed between a value whose whole segment is guaranteed
    (``t = T``) and one whose is not, by bisection in ``log T``; the answer is the largest ``t``
    found (conservative: the linearisation errs by at most a quarter of the viscous torque at
    ``T dx`` at both ends).

    Parameters
    ----------
    rows : callable
        ``rows(lines, sel)`` of :meth:`FullModel.with_lines`.
    sel : ndarray of int, shape (n,)
        The points.
    u0, du, dx : ndarray, shape (n,)
        Physical start acceleration and direction.
    t0 : ndarray, shape (n,), or None
        A first trial ``T`` (the Coulomb-only answer, say); where not finite and positive, 1
        (or the motor speed cap).
    solver : {'reference', 'fast'}, optional
        LP backend.
    viscous : bool
        False: the one exact LP.
    known_feasible : bool
        The start is known admissible (rest held): LPs the fast backend calls infeasible are
        solved again by the reference (:func:`solve_feasible`).

    Returns
    -------
    dict
        ``t`` (n,) (``inf`` unbounded, NaN infeasible), ``z`` (n, k) the physical variables at the
        segment's end, ``iterations`` (n,) and ``convergence`` (n,) (final relative bracket; 0
        when exact).
    """
    sel = np.asarray(sel)
    n = sel.size
    u0, du, dx = (np.broadcast_to(np.asarray(q, dtype=float), (n,)).copy() for q in (u0, du, dx))
    if not viscous:
        c = rows(FrictionLines.coulomb_only(n), sel)
        sol = (solve_feasible if known_feasible else solve)(c.segment(u0, du, dx), solver)
        t = np.where(sol.status == STATUS_OPTIMAL, sol.x[:, 0], np.where(sol.status == _UNBOUNDED, np.inf, np.nan))
        z = _segment_end(c, sol.x, u0, du, dx, t)
        return {"t": t, "z": z, "iterations": np.ones(n, dtype=int), "convergence": np.zeros(n)}
    base = rows(FrictionLines.coulomb_only(n), sel)
    k = base.size
    T = np.full(n, np.nan) if t0 is None else np.asarray(t0, dtype=float).copy()
    big = np.where(dx > 0, 1e6 * base.scale[X] / np.where(dx > 0, dx, 1.0), 1e6)
    T = np.where(np.isfinite(T) & (T > 0), T, np.minimum(big, 1.0))
    cap = np.where(dx > 0, base.upper[:, X] * base.scale[X] / np.where(dx > 0, dx, 1.0), np.inf)
    T = np.minimum(T, cap)
    T_first = T.copy()
    lo, hi, best = np.zeros(n), np.full(n, np.inf), np.full(n, np.nan)
    z_best = np.full((n, k), np.nan)
    its, conv = np.zeros(n, dtype=int), np.full(n, np.inf)
    active = T > 0
    for _ in range(VISCOUS_MAX_PASSES):
        a = np.flatnonzero(active)
        if not a.size:
            break
        Ta = T[a]
        c = rows(FrictionLines.on_range(Ta * dx[a]), sel[a])
        sol = solve(c.segment(u0[a], Ta * du[a], Ta * dx[a]), solver)
        its[a] += 1
        feas = sol.status == STATUS_OPTIMAL
        f = np.where(feas, np.clip(sol.x[:, 0], 0.0, 1.0), 0.0)
        val = f * Ta
        better = feas & ~(val <= best[a])
        if better.any():
            bi = a[better]
            best[bi] = val[better]
            z_best[bi] = _segment_end(c.subset(np.flatnonzero(better)), sol.x[better], u0[bi], du[bi], dx[bi], val[better])
        full = feas & (f >= 1.0 - 1e-9)
        lo[a[full]] = np.maximum(lo[a[full]], Ta[full])
        hi[a[~full]] = np.minimum(hi[a[~full]], Ta[~full])
        la, ha = lo[a], hi[a]
        nxt = np.where(np.isinf(ha), 4.0 * Ta,
                       np.where(la > 0, np.sqrt(la * np.where(np.isinf(ha), 1.0, ha)),
                                np.where(feas & (val > 0), val, Ta / 16.0)))
        T[a] = np.minimum(nxt, cap[a])
        width = np.where(la > 0, ha / np.where(la > 0, la, 1.0) - 1.0, np.inf)
        conv[a] = width
        capped = full & (Ta >= cap[a] * (1 - 1e-12))
        stop = capped | (width <= VISCOUS_RTOL) | ((la <= 0) & (Ta < 1e-12 * T_first[a]))
        stop |= np.isinf(ha) & (Ta >= big[a])  # no end in sight: unbounded
        conv[a[capped]] = 0.0
        active[a[stop]] = False
    t = np.where(np.isinf(hi) & (T >= big) & (lo > 0), np.inf, np.where(np.isnan(best), 0.0, best))
    return {"t": t, "z": z_best, "iterations": its, "convergence": conv}


def _segment_end(c, sol_x, u0, du, dx, t):
    """The physical ``z`` at the end of :meth:`Constraints.segment` solutions."""
    n, k = c.N, c.size
    w = k - 2
    z = np.full((n, k), np.nan)
    ok = np.isfinite(t)
    z[:, U] = u0 + np.where(ok, t, 0.0) * du
    z[:, X] = np.where(ok, t, 0.0) * dx
    if sol_x.shape[1] >= 1 + 2 * w:
        z[:, 2:] = np.where(ok[:, None], sol_x[:, 1 + w:1 + 2 * w], np.nan)
    z[~ok] = np.nan
    return z
