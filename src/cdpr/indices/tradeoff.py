r"""The whole trade-off between guaranteed path acceleration and speed range, at points of a path.

The index (:mod:`cdpr.indices.guaranteed`) reports the extreme path acceleration at rest and the
speed range over which exactly that acceleration holds. On a curve the pair often degenerates:
the acceleration best at rest may hold at no positive speed at all, while a slightly smaller one
holds up to a useful speed. For a speed range ``[0, V]`` the largest path acceleration guaranteed
over all of it is one LP per point with two copies of the tensions (and torques): the same ``u``
admissible at ``x = 0`` and at ``x = V^2``. The admissible set of ``(u, x)`` is convex, so ``u`` is
then admissible at every speed in between; the smallest ``u`` (the deceleration) likewise.

With drive-train friction (``docs/theory/friction.md``) the point at rest takes the Coulomb band
and the moving speeds the sign of each drum speed: with Coulomb friction alone the rows are linear
for ``x > 0`` and tighter at rest, so the same construction (one copy at rest under the band, two
under the signs at ``0`` and ``V^2``) is exact. Viscous friction ``f_v k sqrt(x)`` is not linear:
for a fixed ``x`` the admissible ``u`` form an interval, so the answer is the minimum over
``x in [0, V^2]`` of the largest ``u`` at ``x``, which need not be at an end. ``[0, V]`` is cut
into speed intervals; on each the rows are linearised conservatively (a tangent where the term
costs torque, the chord where it helps), and two copies at the interval's ends bound its minimum
from below; exact LPs at the ends bound it from above. Intervals whose lower bound is more than
:data:`cdpr.formulation.VISCOUS_RTOL` below the upper bound are halved, up to
:data:`VISCOUS_MAX_PASSES` passes: the answer is the lower bound (conservative), and
``friction['convergence']`` the remaining relative gap to the upper bound.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import formulation
from ..formulation import MODELS, VISCOUS_RTOL, U, X, Constraints, FrictionLines
from ..paths import PathSample
from ..robot import Robot
from ..solvers import DEFAULT_SOLVER, STATUS_OPTIMAL, STATUS_UNBOUNDED, LinearProgram, solve

__all__ = ["AccelerationTradeoff", "acceleration_tradeoff"]

#: Largest number of interval-halving passes of the viscous bounds, and the first cut of ``[0, V]``.
VISCOUS_MAX_PASSES = 30
VISCOUS_FIRST_INTERVALS = 4


@dataclass(frozen=True)
class AccelerationTradeoff:
    """Guaranteed path acceleration against the speed range, at N points and J speeds.

    Attributes
    ----------
    s : ndarray, shape (N,)
        Path parameter [m, or rad for a rotation-only path].
    positions : ndarray, shape (N, d)
    speeds : ndarray, shape (J,)
        Upper ends ``V`` of the speed ranges [m/s or rad/s].
    accel_max : ndarray, shape (N, J)
        Largest path acceleration admissible at every speed in ``[0, V]`` [m/s^2 or rad/s^2];
        NaN where there is none (``V`` beyond the motor speed limit, or no tensions at all).
    accel_min : ndarray, shape (N, J)
        Smallest (most negative) such path acceleration.
    status : ndarray of str, shape (N,)
        Pose status of each point (``'ok'``, ``'singular'``, ``'outside_frame'``).
    model, solver, unit : str
    friction : dict or None
        With drive-train friction: ``exact`` (True with Coulomb friction alone), and per sign
        (``_max``, ``_min``) ``passes_*`` (N, J), the interval-halving passes, and
        ``convergence_*`` (N, J), the relative gap between the reported (conservative) value and
        the smallest exact value at the speeds evaluated (0 when exact, NaN where there is no value).
        ``None`` without friction.
    """

    robot: Robot = field(repr=False)
    s: np.ndarray
    positions: np.ndarray
    speeds: np.ndarray
    accel_max: np.ndarray
    accel_min: np.ndarray
    status: np.ndarray
    model: str
    solver: str
    unit: str = "m"
    friction: dict | None = None

    def at(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """``(accel_max, accel_min)`` against ``speeds`` at point ``i``, each shape (J,)."""
        return self.accel_max[i], self.accel_min[i]

    def plot(self, ax=None, point: int | None = None):
        """Guaranteed path acceleration against the speed range ``V``: at ``point``, or at every
        point (one line each, coloured by ``s``) when omitted
        (:func:`cdpr.plotting.plot_acceleration_tradeoff`). Returns the Axes."""
        from ..plotting import plot_acceleration_tradeoff

        return plot_acceleration_tradeoff(self, ax=ax, point=point)


def acceleration_tradeoff(robot: Robot, path, speeds, *, points: int | None = None, model: str = "full",
                          solver: str | None = None) -> AccelerationTradeoff:
    """Largest and smallest path acceleration guaranteed over each speed range ``[0, V]``.

    Parameters
    ----------
    robot : Robot
    path : cdpr.paths.Path, cdpr.trajectory.StraightPath or cdpr.paths.PathSample
        The path; a path object is sampled at ``points`` evenly spaced values of ``s``.
    speeds : array_like, shape (J,)
        Upper ends ``V >= 0`` of the speed ranges [m/s, or rad/s for a rotation-only path].
    points : int, optional
        Points along a path object (at least 2).
    model : {'full', 'simplified'}
    solver : {'reference', 'fast'}, optional

    Returns
    -------
    AccelerationTradeoff
    """
    if model not in MODELS:
        raise ValueError(f"model: expected one of {', '.join(MODELS)}, got {model!r}")
    V = np.atleast_1d(np.asarray(speeds, dtype=float))
    if V.ndim != 1 or not np.all(np.isfinite(V)) or np.any(V < 0):
        raise ValueError(f"speeds: expected finite values >= 0 [m/s], got {V.tolist()}")
    if isinstance(path, PathSample):
        sample = path
    else:
        if points is None or int(points) < 2:
            raise ValueError(f"points: need at least 2, got {points}")
        grid = path.grid(int(points)) if hasattr(path, "grid") else np.linspace(0.0, path.length, int(points))
        sample = formulation.path_sample(path, grid)
    unit = "rad" if not np.any(sample.tangent) else "m"
    if robot.has_friction:
        return _with_friction(robot, sample, V, model, solver, unit)
    N, J = sample.N, V.size
    hi, lo = np.full((N, J), np.nan), np.full((N, J), np.nan)
    status = np.empty(N, dtype=object)
    for sl, cons in formulation.model(robot, model).chunks(sample):  # bounded memory, the whole sample's rows
        status[sl] = cons.status
        ok = np.flatnonzero(cons.status == "ok")
        if ok.size:
            c = cons.subset(ok)
            rows = sl.start + ok
            for j, v in enumerate(V):
                within = v**2 <= c.upper[:, X] * c.scale[X]
                for sign, out in ((1.0, hi), (-1.0, lo)):
                    sol = solve(c.over_speeds([0.0, v**2], sign), solver)
                    good = (sol.status == STATUS_OPTIMAL) & within
                    out[rows[good], j] = sol.x[good, 0] * c.scale[U]
    return AccelerationTradeoff(robot, np.array(sample.s), np.array(sample.position), V, hi, lo,
                                status.astype(str), model, solver or DEFAULT_SOLVER, unit)


# ------------------------------------------------------------------------------ with friction
def _joint(parts, sign: float) -> LinearProgram:
    """One LP per point: the extreme ``sign * u`` admissible under every ``(constraints, x)`` of
    ``parts`` at once (``x`` physical, shape (n,); one copy of the other variables per part; the
    parts' constraints share ``u``'s scale). Solutions ``[u~, w_1, ...]``."""
    c0 = parts[0][0]
    n, w = c0.N, c0.size - 2
    K = 1 + len(parts) * w
    eqs, ubs, beq, bub = [], [], [], []
    for j, (c, x) in enumerate(parts):
        xt = np.broadcast_to(np.asarray(x, dtype=float), (n,)) / c.scale[X]
        cols = slice(1 + j * w, 1 + (j + 1) * w)
        for A, b, As, bs in ((c.A_eq, c.b_eq, eqs, beq), (c.A_ub, c.b_ub, ubs, bub)):
            M = np.zeros((n, A.shape[1], K))
            M[:, :, 0] = A[:, :, U]
            M[:, :, cols] = A[:, :, 2:]
            As.append(M)
            bs.append(b - A[:, :, X] * xt[:, None])
    lower = np.concatenate([c0.lower[:, :1]] + [c.lower[:, 2:] for c, _ in parts], axis=1)
    upper = np.concatenate([c0.upper[:, :1]] + [c.upper[:, 2:] for c, _ in parts], axis=1)
    obj = np.zeros((n, K))
    obj[:, 0] = sign * c0.scale[U]
    return LinearProgram(obj, np.concatenate(eqs, axis=1), np.concatenate(beq, axis=1),
                         np.concatenate(ubs, axis=1), np.concatenate(bub, axis=1), lower, upper)


def _value(c: Constraints, parts, sign: float, solver) -> np.ndarray:
    """The extreme ``sign * u`` of :func:`_joint` (physical): ``-inf`` where infeasible (or the
    solver failed: no guarantee), ``inf`` where unbounded."""
    sol = solve(_joint(parts, sign), solver)
    val = np.where(sol.status == STATUS_OPTIMAL, sign * sol.x[:, 0] * c.scale[U], -np.inf)
    return np.where(sol.status == STATUS_UNBOUNDED, np.inf, val)


def _interval_lines(sa, sb) -> FrictionLines:
    """Conservative on the speeds ``[sa, sb]`` (x in ``[sa^2, sb^2]``), moving drums: the chord
    on it, the tangent at the squared mean speed (the one that errs least at both ends)."""
    a, b = sa**2, sb**2
    return FrictionLines(np.zeros(sa.shape, dtype=bool), (0.5 * (sa + sb)) ** 2,
                         np.stack([a, b], axis=-1)[:, None, :], b)


def _extreme_over_range(rows, ok, v, sign, solver, viscous, u_ref):
    """The conservative extreme ``sign * u`` over ``[0, v]`` at the points ``ok``, its passes and
    relative gap to the exact values evaluated."""
    n = ok.size
    at_rest = rows(FrictionLines.at_rest(n), ok)
    upper = _value(at_rest, [(at_rest, np.zeros(n))], sign, solver)  # exact at rest
    if v == 0:
        return upper, np.ones(n, dtype=int), np.where(np.isfinite(upper), 0.0, np.nan)
    pieces = VISCOUS_FIRST_INTERVALS if viscous else 1
    edges = np.linspace(0.0, v, pieces + 1)
    pt = np.repeat(np.arange(n), pieces)
    sa, sb = np.tile(edges[:-1], n), np.tile(edges[1:], n)
    lower = upper.copy()  # the smallest lower bound of the settled intervals (and rest)
    passes = np.ones(n, dtype=int)
    for it in range(VISCOUS_MAX_PASSES if viscous else 1):
        sel = ok[pt]
        lin = rows(_interval_lines(sa, sb), sel)
        L = _value(lin, [(lin, sa**2), (lin, sb**2)], sign, solver)
        if viscous:
            ex = rows(FrictionLines.at_speeds(sb**2), sel)
            np.minimum.at(upper, pt, _value(ex, [(ex, sb**2)], sign, solver))
        else:  # the rows are exact for x > 0: the lower bound is the value
            np.minimum.at(upper, pt, L)
        passes[np.unique(pt)] = it + 1
        tol = VISCOUS_RTOL * np.maximum(np.abs(upper), 1e-3 * u_ref)
        with np.errstate(invalid="ignore"):
            settled = ~(L < upper[pt] - tol[pt])  # -inf >= -inf: no value at that point anyway
        last = it == (VISCOUS_MAX_PASSES if viscous else 1) - 1
        done = settled | last
        np.minimum.at(lower, pt[done], L[done])
        keep = ~done
        if not keep.any():
            break
        mid = 0.5 * (sa[keep] + sb[keep])
        pt = np.repeat(pt[keep], 2)
        sa = np.stack([sa[keep], mid], axis=1).reshape(-1)
        sb = np.stack([mid, sb[keep]], axis=1).reshape(-1)
    with np.errstate(invalid="ignore"):
        gap = np.where(np.isfinite(lower) & np.isfinite(upper),
                       (upper - lower) / np.maximum(np.abs(upper), 1e-3 * u_ref), np.nan)
    return lower, passes, gap


def _with_friction(robot, sample, V, model, solver, unit) -> AccelerationTradeoff:
    N, J = sample.N, V.size
    rows = formulation.model(robot, model).with_lines(sample)
    base = rows(FrictionLines.coulomb_only(N))  # the status and the motor speed cap
    viscous = bool(np.any(robot.friction_viscous > 0))
    hi, lo = np.full((N, J), np.nan), np.full((N, J), np.nan)
    its = {k: np.zeros((N, J), dtype=int) for k in ("max", "min")}
    conv = {k: np.full((N, J), np.nan) for k in ("max", "min")}
    ok = np.flatnonzero(base.status == "ok")
    if ok.size:
        cap2 = base.subset(ok).upper[:, X] * base.scale[X]
        for j, v in enumerate(V):
            vals = {}
            for sign, key in ((1.0, "max"), (-1.0, "min")):
                val, p, g = _extreme_over_range(rows, ok, float(v), sign, solver, viscous, float(base.scale[U]))
                vals[key] = sign * val
                its[key][ok, j], conv[key][ok, j] = p, g
            good = (v**2 <= cap2) & np.isfinite(vals["max"]) & np.isfinite(vals["min"]) & (vals["min"] <= vals["max"])
            hi[ok[good], j], lo[ok[good], j] = vals["max"][good], vals["min"][good]
            for key in ("max", "min"):
                conv[key][ok[~good], j] = np.nan
    fric = {"exact": not viscous, "passes_max": its["max"], "passes_min": its["min"],
            "convergence_max": conv["max"], "convergence_min": conv["min"]}
    return AccelerationTradeoff(robot, np.array(sample.s), np.array(sample.position), V, hi, lo,
                                base.status.astype(str), model, solver or DEFAULT_SOLVER, unit, fric)
