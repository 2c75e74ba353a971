r"""Checking a motion law against the guaranteed-acceleration index (thesis sec. 4.5, figs 30-31).

A law is ``s(t)`` along a path (any :mod:`cdpr.paths` kind; a straight segment is one case). At
every sample the law's path acceleration and speed must be admissible at the point reached; the
rule says how that is read (every result names its rule):

``rule='exact'`` (default)
    Not the index but the whole convex set of ``(a, v^2)`` the cables and motors allow at the
    point (:class:`cdpr.formulation.Constraints`): the law's ``(a, v^2)`` must lie
    in it. ``accel_max`` / ``accel_min`` are then the bounds on the acceleration *at the law's
    speed* and ``speed_limit`` the largest speed at which the law's acceleration is admissible.
    The two rules below ask for ``a`` within the index's bounds of zero speed and for the speed
    within a range read off the index, which is sufficient (the index guarantees it) but not
    necessary: at speed the drums' centripetal terms can widen the bounds, and on a curved path
    the admissible set reaches far beyond the chord of the two index corners (on an arc one of
    the index's speed ranges can be zero, and the chord then falls to zero speed at that end), so
    that they can be many times too conservative there. This rule is necessary and sufficient at
    the samples.
``rule='hull'`` (guaranteed by the index alone)
    The set of attainable ``(a_d, v_d^2)`` at a position is convex (the projection of the LP's
    polyhedron). It contains ``(a_max, v)`` for ``v <= v_max,acc`` and ``(a_min, v)`` for
    ``v <= v_max,dec``, hence every point under the chord between ``(a_min, v_max,dec^2)`` and
    ``(a_max, v_max,acc^2)``: an acceleration ``a`` is guaranteed up to
    ``v^2 <= v_max,dec^2 + (v_max,acc^2 - v_max,dec^2) (a - a_min) / (a_max - a_min)``.
``rule='thesis'``
    The thesis's reading: while accelerating (``a > 0``) the speed must stay in the acceleration's
    range, while decelerating (``a < 0``) in the deceleration's, at ``a = 0`` in both. When
    ``v_max,dec < v_max,acc`` this admits speeds the chord does not guarantee. Kept to reproduce
    the thesis's figures.

Because the index depends on position only, and a law of a given shape visits the same positions
at every duration, the shortest guaranteed duration follows in closed form: with ``u = 1/T^2``
every condition is an upper bound on ``u``. For the exact rule the law's ``(a, v^2)`` at a sample
is ``u`` times that of ``T = 1``, a ray from the origin through a convex set that contains the
origin (the platform held at rest), so the largest admissible ``u`` per sample is one LP, all
samples in one batch.

With drive-train friction (``docs/theory/friction.md``) the exact rule's bounds at the law's own
speed stay exact, and so do its speed limit and shortest duration, which follow segments from
rest (with viscous friction the law at ``T / w`` has ``(u, x, sqrt(x))`` linear in ``(w, w^2)``:
the exit of a parabola from a polygon); with viscous friction the hull rule's chord is not
guaranteed and becomes "within both ranges" or under the chord of a convex inner set of one
linearisation (:func:`_viscous_inner`), whichever allows more.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _numba, formulation
from .formulation import U, X
from .indices import GuaranteedAcceleration, guaranteed_acceleration
from .indices.guaranteed import _index
from .indices._viscous_reach import viscous_reach
from .polygon import admissible_polygons
from .robot import Robot
from ._repr import result_repr
from .solvers import STATUS_OPTIMAL, STATUS_UNBOUNDED, LinearProgram, solve

__all__ = ["LawCheck", "check_law", "RULES"]

RULES = ("hull", "thesis", "exact")


@dataclass(frozen=True)
class LawCheck:
    """A law checked against the index at K samples.

    Attributes
    ----------
    time, s, speed, accel : ndarray, shape (K,)
        The law [s, m, m/s, m/s^2].
    positions : ndarray, shape (K, d)
    accel_max, accel_min : ndarray, shape (K,)
        The index at the positions reached [m/s^2].
    speed_limit : ndarray, shape (K,)
        The guaranteed speed for the law's acceleration at each sample, by ``rule`` [m/s]
        (``inf`` when unbounded, NaN where the index has none).
    feasible : bool
        Every sample within its limits (and every index point solved).
    margins : dict
        Smallest ``a_max - a``, ``a - a_min`` [m/s^2] and ``speed_limit - v`` [m/s] over the law.
    first_violation : dict or None
        ``time`` [s], ``s`` [m], ``position`` [m], ``limit`` (``'accel_max'``, ``'accel_min'``,
        ``'speed'`` or the index status where the index failed), ``value`` and ``bound``.
    min_duration : float
        Shortest duration of this law shape within the limits of ``rule`` [s]: ``inf`` when no
        duration is (a sample or limit that no scaling of the law satisfies; see
        ``first_violation``), ``0`` when nothing limits it.
    rule : str
        The rule of the check (``'exact'``, ``'hull'`` or ``'thesis'``).
    friction : dict or None
        With drive-train friction: ``exact`` (for ``rule='exact'`` True unless a viscous sample
        fell back to the conservative iteration; for the other rules True with Coulomb friction
        only); for
        ``rule='exact'`` ``iterations`` and ``convergence`` of the shortest duration (1 and 0
        where exact; else those of the fallback iteration, the largest over the samples), for the
        other rules ``speed_rule`` (``'both+inner'`` where viscous friction turns the hull rule
        into "within both ranges" or under the chord of an inner set, :func:`_viscous_inner`);
        ``None`` without friction.
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    time: np.ndarray
    s: np.ndarray
    positions: np.ndarray
    speed: np.ndarray
    accel: np.ndarray
    accel_max: np.ndarray
    accel_min: np.ndarray
    speed_limit: np.ndarray
    speed_max_accel: np.ndarray
    speed_max_decel: np.ndarray
    feasible: bool
    margins: dict
    first_violation: dict | None
    min_duration: float
    duration: float
    rule: str
    law_name: str
    index: GuaranteedAcceleration = field(repr=False)
    friction: dict | None = None

    def to_dict(self) -> dict:
        return {
            "feasible": self.feasible,
            "min_duration": self.min_duration,
            "duration": self.duration,
            "law": self.law_name,
            "rule": self.rule,
            "first_violation": self.first_violation,
            "margins": self.margins,
            "time": self.time,
            "s": self.s,
            "speed": self.speed,
            "accel": self.accel,
            "accel_max": self.accel_max,
            "accel_min": self.accel_min,
            "speed_limit": self.speed_limit,
            **({} if self.friction is None else {"friction": self.friction}),
        }

    def plot(self, ax=None, which="accel"):
        """The law against the limits (``which``: 'accel' as fig. 30, 'speed' as fig. 31)."""
        from .plotting import plot_law_check

        return plot_law_check(self, ax=ax, which=which)


def _speed_limit2(a, a_max, a_min, vA2, vD2, rule):
    """Guaranteed v^2 for acceleration a (arrays); inf-aware."""
    if rule == "thesis":
        return np.where(a > 0, vA2, np.where(a < 0, vD2, np.minimum(vA2, vD2)))
    if rule == "both":  # within both ranges, and either one at its own end
        return np.where(a >= a_max, vA2, np.where(a <= a_min, vD2, np.minimum(vA2, vD2)))
    span = a_max - a_min
    with np.errstate(invalid="ignore", divide="ignore"):
        lam = np.where(span > 0, (a - a_min) / np.where(span > 0, span, 1.0), 1.0)
        lam = np.clip(lam, 0.0, 1.0)
        both_inf = np.isinf(vA2) & np.isinf(vD2)
        one = np.where(np.isinf(vA2), np.where(lam > 0, np.inf, vD2), np.where(np.isinf(vD2), np.where(lam < 1, np.inf, vA2), vD2 + lam * (vA2 - vD2)))
    return np.where(both_inf, np.inf, one)


def check_law(
    robot: Robot,
    path,
    law,
    *,
    samples: int = 501,
    model: str = "full",
    rule: str = "exact",
    orientation=None,
    solver: str | None = None,
    method: str = "auto",
    index: GuaranteedAcceleration | None = None,
) -> LawCheck:
    """Check a motion law along a path against the index (or the exact admissible set).

    Parameters
    ----------
    robot : Robot
    path : cdpr.paths.Path or cdpr.trajectory.StraightPath
        Any path; the law gives ``s(t)`` along it.
    law : cdpr.trajectory.MotionLaw
        Anything with ``evaluate(t) -> (s, s_dot, s_ddot)`` and ``duration``; it must end at
        ``path.length`` (for a path with stops, at rest at each stop).
    samples : int
        Number of equally spaced times in ``[0, T]`` where the law is checked (the index is
        computed at the positions reached).
    model : {'full', 'simplified'}
    rule : {'exact', 'hull', 'thesis'}
        The exact set of ``(a, v^2)`` (default), or how the index's speed ranges apply: the
        guaranteed chord ``'hull'`` or the thesis's reading ``'thesis'`` (module docstring).
    orientation : array_like, optional
        Fixed orientation of a rigid platform (see :func:`cdpr.indices.guaranteed_acceleration`).
    solver : {'reference', 'fast'}, optional
        LP backend.
    method : {'auto', 'lp', 'polygon'}
        For ``rule='exact'``: one batch of LPs per question, or the admissible ``(u, x)``
        polygon of every sample (:func:`cdpr.polygon.admissible_polygons`) and closed forms over
        its edges, and (without ``index`` and without friction) the index at the samples read
        off the same polygons (``guaranteed_acceleration(..., method='polygon')``), one set of
        constraints and polygons per chunk of samples for both; the same result to rounding
        (samples whose set is unbounded in ``x`` are answered by LPs either way). ``'auto'``
        (default) takes the polygons where the compiled walk is used (:mod:`cdpr._numba`), the
        LPs otherwise: the numpy walk is slower than the four batched LPs, the compiled one many
        times faster (``benchmarks/run.py --only topp``).
    index : GuaranteedAcceleration, optional
        The index at the law's samples, from an earlier check of the same robot, path, law,
        samples and model (its ``index``), used instead of computing it again (checking one law by
        two rules); refused unless its robot, model and positions are those of this check.
    """
    if method not in ("auto", "polygon", "lp"):
        raise ValueError(f"method: expected 'auto', 'polygon' or 'lp', got {method!r}")
    if method == "auto":
        method = "polygon" if _numba.kernel("cdpr.polygon._compiled", points=samples) is not None else "lp"
    if rule not in RULES:
        raise ValueError(f"rule: expected one of {', '.join(RULES)}, got {rule!r}")
    if samples < 2:
        raise ValueError(f"samples: need at least 2, got {samples}")
    T = law.duration
    t = np.linspace(0.0, T, samples)
    s, v, a = law.evaluate(t)
    s, v, a = (np.asarray(q, dtype=float) for q in (s, v, a))
    if abs(s[-1] - path.length) > 1e-9 * max(path.length, 1.0):
        raise ValueError(f"law: ends at s = {s[-1]:g}, the path's length is {path.length:g} {getattr(path, 'unit', 'm')}")
    sample = formulation.path_sample(path, s, orientation if robot.is_rigid else None)
    P = sample.position
    # the exact rule on polygons: the index read off the same polygons, chunk by chunk
    fused = rule == "exact" and method == "polygon" and index is None and not robot.has_friction
    if fused:
        idx, exact = _exact_with_index(robot, model, sample, a, v, solver)
    elif index is None:
        idx = guaranteed_acceleration(robot, sample, model=model, solver=solver)
    elif (index.robot is not robot or index.model != model or index.s.shape != s.shape
          or not np.array_equal(index.positions, P)):
        raise ValueError("index: not the index of this robot, model and law's samples; leave it out")
    else:
        idx = index
    vA2, vD2 = idx.speed_max_accel**2, idx.speed_max_decel**2
    solved = np.isin(idx.status, ("ok", "unbounded"))
    viscous = bool(np.any(robot.friction_viscous > 0))
    fric = None
    if rule == "exact" and robot.has_friction:
        a_max, a_min, speed_limit, u_max, fric = _exact_friction(robot, model, sample, a, v, solver, solved)
        min_duration = float("inf") if not solved.all() or u_max <= 0 else float(T / np.sqrt(u_max))
    elif rule == "exact":
        if fused:
            a_max, a_min, speed_limit, u_max = exact
        else:
            a_max, a_min, speed_limit = (np.full(sample.N, np.nan) for _ in range(3))
            u_max = np.inf
            for sl, cons in formulation.model(robot, model).chunks(sample):  # bounded memory
                am, an, sp, um = _exact(cons, a[sl], v[sl], solver, solved[sl], method)
                a_max[sl], a_min[sl], speed_limit[sl] = am, an, sp
                u_max = min(u_max, um)
        # T' = T / sqrt(u_max): no limit at all (u_max = inf) allows any duration
        min_duration = float("inf") if not solved.all() or u_max <= 0 else float(T / np.sqrt(u_max))
    else:
        a_max, a_min = idx.accel_max, idx.accel_min
        # with viscous friction the admissible set is convex at each speed, not across speeds:
        # the chord of the hull rule is not guaranteed, both ranges are (docs/theory/friction.md)
        eff = "both" if (rule == "hull" and viscous) else rule
        if robot.has_friction:
            fric = {"exact": not viscous, "speed_rule": eff}
        if eff == "both":  # and the chord of a convex inner set of one linearisation
            inner = _viscous_inner(robot, model, sample, idx, solver)
            fric["speed_rule"] = "both+inner"
            lim2 = np.maximum(_speed_limit2(a, a_max, a_min, vA2, vD2, eff), _inner_limit2(a, *inner))
            speed_limit = np.sqrt(lim2)
            min_duration = _min_duration_inner(T, a, v, a_max, a_min, vA2, vD2, inner, solved)
        else:
            speed_limit = np.sqrt(_speed_limit2(a, a_max, a_min, vA2, vD2, eff))
            min_duration = _min_duration(T, a, v, a_max, a_min, vA2, vD2, solved, eff)

    with np.errstate(invalid="ignore"):
        viol_max = a > a_max * (1 + 1e-12) + 1e-12
        viol_min = a < a_min * (1 + 1e-12) - 1e-12
        viol_speed = v > speed_limit * (1 + 1e-12) + 1e-12
        if rule == "exact" and fric is not None:
            # the bounds at the law's own speed are exact and decide; the speed limit is reported
            viol_speed = solved & np.isnan(a_max)
        elif rule == "exact":  # no acceleration at all is admissible at the law's speed
            viol_speed |= solved & np.isnan(a_max)
    bad = ~solved | viol_max | viol_min | viol_speed
    first = None
    if bad.any():
        i = int(np.argmax(bad))
        if not solved[i]:
            limit, value, bound = f"index {idx.status[i]}", None, None
        elif viol_max[i]:
            limit, value, bound = "accel_max", a[i], a_max[i]
        elif viol_min[i]:
            limit, value, bound = "accel_min", a[i], a_min[i]
        else:
            limit, value, bound = "speed", v[i], speed_limit[i]
        first = {"time": float(t[i]), "s": float(s[i]), "position": P[i].tolist(), "limit": limit,
                 "value": None if value is None else float(value), "bound": None if bound is None else float(bound)}
    with np.errstate(invalid="ignore"):
        margins = {
            "accel_max": float(np.nanmin(a_max - a)) if solved.any() else None,
            "accel_min": float(np.nanmin(a - a_min)) if solved.any() else None,
            "speed": float(np.nanmin(speed_limit - v)) if solved.any() else None,
        }
    return LawCheck(
        time=t, s=s, positions=P, speed=v, accel=a, accel_max=a_max, accel_min=a_min,
        speed_limit=speed_limit, speed_max_accel=idx.speed_max_accel, speed_max_decel=idx.speed_max_decel,
        feasible=not bad.any(), margins=margins, first_violation=first,
        min_duration=min_duration,
        duration=T, rule=rule, law_name=getattr(law, "name", "law"), index=idx, friction=fric,
    )


def _exact_with_index(robot, model, sample, a, v, solver):
    """The index at the samples read off the polygons (``guaranteed_acceleration(...,
    method='polygon')``) and, on each chunk's same constraints and polygons, the exact rule's
    bounds. Returns the index and ``(a_max, a_min, speed_limit, w_max)`` as :func:`_exact` over
    all samples."""
    N = sample.N
    a_max, a_min, speed_limit = (np.full(N, np.nan) for _ in range(3))
    w_max = [np.inf]

    def exact(sl, cons, poly, status):
        solved = np.isin(status, ("ok", "unbounded"))
        a_max[sl], a_min[sl], speed_limit[sl], w = _exact(cons, a[sl], v[sl], solver, solved, "polygon", poly)
        w_max[0] = min(w_max[0], w)

    idx = _index(robot, sample, model, solver, method="polygon", each=exact)
    return idx, (a_max, a_min, speed_limit, w_max[0])


def _exact(cons, a, v, solver, solved, method="polygon", poly=None):
    """Bounds of the exact rule at the samples, and the largest admissible ``w = (T/T')^2``
    (the factor on the law's ``(u, x)`` at duration ``T``); ``poly``, where given, the polygons of
    all the points of ``cons``.

    Returns ``a_max``, ``a_min`` at the law's speed, the largest speed at the law's path
    acceleration (NaN where the sample's constraints have none) and ``w_max`` over all samples
    (``inf`` when no sample limits it).
    """
    K = cons.N
    a_max, a_min, speed = (np.full(K, np.nan) for _ in range(3))
    idx = np.flatnonzero(solved)
    if idx.size == 0:
        return a_max, a_min, speed, 0.0
    if idx.size < K:
        cons = cons.subset(idx)
    n, k = cons.N, cons.size
    x = v[idx] ** 2
    if method == "polygon":
        if poly is None:
            poly = admissible_polygons(cons, solver=solver)
        elif idx.size < K:
            poly = poly.subset(idx)
        if poly.bounded.all():
            return _exact_polygons(poly, cons, a, x, idx, a_max, a_min, speed)
    e_u, e_x = np.eye(k)[U], np.eye(k)[X]
    # at the law's speed; a speed beyond the motor speed limit leaves no acceleration at all
    within = x <= cons.upper[:, X] * cons.scale[X] * (1 + 1e-12)
    hi, lo = solve(cons.lp(e_u, {X: x}), solver), solve(cons.lp(-e_u, {X: x}), solver)
    a_max[idx] = np.where((hi.status == STATUS_OPTIMAL) & within, hi.objective, np.nan)
    a_min[idx] = np.where((lo.status == STATUS_OPTIMAL) & within, -lo.objective, np.nan)
    sp = solve(cons.lp(e_x, {U: a[idx]}), solver)
    speed[idx] = np.where(sp.status == STATUS_OPTIMAL, np.sqrt(np.maximum(sp.objective, 0.0)),
                          np.where(sp.status == STATUS_UNBOUNDED, np.inf, np.nan))
    # the ray (u, x) = w (u_1, x_1) of the law at T = 1 relative to T: a new variable w in place
    # of (u, x), with 0 <= x <= cap^2 as a row (the arrays are over the scaled u~, x~)
    a1, x1 = a[idx] / cons.scale[U], x / cons.scale[X]
    A_eq = np.concatenate([(cons.A_eq[:, :, U] * a1[:, None] + cons.A_eq[:, :, X] * x1[:, None])[:, :, None],
                           cons.A_eq[:, :, 2:]], axis=2)
    A_ub = np.concatenate([(cons.A_ub[:, :, U] * a1[:, None] + cons.A_ub[:, :, X] * x1[:, None])[:, :, None],
                           cons.A_ub[:, :, 2:]], axis=2)
    cap2 = cons.upper[:, X]
    fin = np.isfinite(cap2)
    row = np.zeros((n, 1, k - 1))
    row[:, 0, 0] = np.where(fin, x1, 0.0)
    A_ub = np.concatenate([A_ub, row], axis=1)
    b_ub = np.concatenate([cons.b_ub, np.where(fin, cap2, 0.0)[:, None]], axis=1)
    lower = np.concatenate([np.zeros((n, 1)), cons.lower[:, 2:]], axis=1)
    upper = np.concatenate([np.full((n, 1), np.inf), cons.upper[:, 2:]], axis=1)
    c = np.zeros((n, k - 1))
    c[:, 0] = 1.0
    ray = formulation.solve_feasible(LinearProgram(c, A_eq, cons.b_eq, A_ub, b_ub, lower, upper), solver)
    if np.any((ray.status != STATUS_OPTIMAL) & (ray.status != STATUS_UNBOUNDED)):
        return a_max, a_min, speed, 0.0  # a sample where even rest (w = 0) is not admissible
    w = np.where(ray.status == STATUS_OPTIMAL, ray.objective, np.inf)
    return a_max, a_min, speed, float(np.min(w))


def _exact_friction(robot, model, sample, a, v, solver, solved):
    """:func:`_exact` with drive-train friction (``docs/theory/friction.md``).

    The bounds on the acceleration at the law's own speed are exact (the friction torques are
    known there: the sign of each drum speed, ``sqrt(x)`` itself, the band where the law is at
    rest). The speed limit at the law's acceleration and the shortest duration follow segments
    from rest, exact for the samples in motion: with Coulomb friction only one LP each
    (:func:`cdpr.formulation.friction_reach`), with viscous friction the exit of the parabola
    ``(sqrt(t), t)`` from the polygon of ``(sqrt(t), t)`` (:mod:`cdpr.indices._viscous_reach`:
    the law at duration ``T / sqrt(t)`` has ``(u, x, sqrt(x))`` linear in ``(sqrt(t), t)``).
    """
    K = sample.N
    a_max, a_min, speed = (np.full(K, np.nan) for _ in range(3))
    idx = np.flatnonzero(solved)
    viscous = bool(np.any(robot.friction_viscous > 0))
    info = {"exact": True, "iterations": 0, "convergence": 0.0}
    if idx.size == 0:
        return a_max, a_min, speed, 0.0, info
    rows = formulation.model(robot, model).with_lines(sample)
    x = v[idx] ** 2
    c = rows(formulation.FrictionLines.at_speeds(x), idx)
    k = c.size
    e_u = np.eye(k)[U]
    cap2 = rows(formulation.FrictionLines.coulomb_only(idx.size), idx).upper[:, X] * c.scale[X]
    within = x <= cap2 * (1 + 1e-12)
    hi, lo = solve(c.lp(e_u, {X: x}), solver), solve(c.lp(-e_u, {X: x}), solver)
    a_max[idx] = np.where((hi.status == STATUS_OPTIMAL) & within, hi.objective, np.nan)
    a_min[idx] = np.where((lo.status == STATUS_OPTIMAL) & within, -lo.objective, np.nan)
    # the speed limit: the segment from (a, 0) upwards
    ai = a[idx]
    if viscous:  # exactly, on the parabola through the (sqrt(x), x) polygons
        sp = viscous_reach(rows, idx, ai, 0.0, 1.0, solver)
        info["exact"] = bool(np.all(sp["convergence"] == 0))  # (else a point left to the iteration)
    else:
        sp = formulation.friction_reach(rows, idx, ai, 0.0, 1.0, None, solver, viscous=False)
    speed[idx] = np.sqrt(np.maximum(np.where(np.isnan(sp["t"]), 0.0, sp["t"]), 0.0))
    # the shortest duration: the ray w (a, x) of the law, a segment from rest; at rest (x = 0)
    # the band and the ray in u alone (exact)
    moving = x > 0
    w = np.full(idx.size, np.inf)
    if np.any(~moving):
        r0 = np.flatnonzero(~moving)
        cr = rows(formulation.FrictionLines.at_rest(r0.size), idx[r0])
        sol = formulation.solve_feasible(cr.segment(np.zeros(r0.size), ai[r0], np.zeros(r0.size)), solver)
        w[r0] = np.where(sol.status == STATUS_OPTIMAL, sol.x[:, 0], np.where(sol.status == STATUS_UNBOUNDED, np.inf, 0.0))
    if np.any(moving):
        r1 = np.flatnonzero(moving)
        if not viscous:
            t = formulation.friction_reach(rows, idx[r1], 0.0, ai[r1], x[r1], None, solver, viscous=False,
                                           known_feasible=True)["t"]
        else:  # the ray w (a, x) is the parabola (sqrt(w), w) of viscous_reach
            second = viscous_reach(rows, idx[r1], 0.0, ai[r1], x[r1], solver)
            t = second["t"]
            info["iterations"] = int(np.max(second["iterations"]))
            cv = second["convergence"]
            info["convergence"] = float(np.max(np.where(np.isfinite(t) & (t > 0), cv, 0.0)))
            info["exact"] &= bool(np.all(second["convergence"] == 0))
        w[r1] = np.where(np.isnan(t), 0.0, t)
    return a_max, a_min, speed, float(np.min(w)), info


def _exact_polygons(poly, cons, a, x, idx, a_max, a_min, speed):
    """:func:`_exact` over the admissible polygons of the samples ``idx`` (closed forms over the edges)."""
    cap2 = cons.upper[:, X] * cons.scale[X]
    within = x <= cap2 * (1 + 1e-12)
    # at the law's speed (a speed a hair above the cap but within 1e-12 is on it)
    lo, hi = poly.u_range(np.where(within, np.minimum(x, cap2), x))
    a_max[idx] = np.where(within, hi, np.nan)
    a_min[idx] = np.where(within, lo, np.nan)
    _, xh = poly.x_range(a[idx])
    speed[idx] = np.sqrt(np.maximum(xh, 0.0))
    if np.any(poly.status == "empty"):
        return a_max, a_min, speed, 0.0
    w = poly.ray(np.column_stack([a[idx], x]))
    return a_max, a_min, speed, float(np.min(w))


#: Tries of the hull rule's inner set, each on a range ``[0, X]`` 16 times shorter.
INNER_TRIES = 4


def _viscous_inner(robot, model, sample, idx, solver):
    r"""The hull rule's convex inner set with viscous friction (``docs/theory/friction.md``).

    At each sample the rows of the moving drums are linearised once on ``[0, X]``,
    ``X = max(v_max,acc^2, v_max,dec^2)`` of the index (where both are zero the same of the
    Coulomb-only ranges, any ``X > 0`` being valid) (:meth:`FrictionLines.on_range`: the chord
    where the viscous term helps, the tangent at ``X / 4`` where it costs). Those rows are tighter
    than the true ones for every ``x`` in ``[0, X]``, so their admissible set ``S_L`` (convex, a
    projection) lies in the true set for ``x > 0``; the index of ``S_L`` (LP1 at ``x = 0``, LP2 the
    largest ``x`` keeping it) gives four points of ``S_L`` and, by convexity, the quadrilateral under
    their chord; with the top of ``S_L`` (its largest ``x`` and the ``u`` there), the triangle
    of it and the two ends at rest (it covers a fast sample where the quadrilateral's ranges are
    zero: a saturated motor at the ends, as in the true set). Where the quadrilateral holds no
    neighbourhood of rest (the tangent's excess at
    ``x = 0``, ``f_v |k| sqrt(X) / 4``, too large) ``X`` is tried 16 times shorter, up to
    :data:`INNER_TRIES` times. Returns ``(a_max, a_min, v_acc^2, v_dec^2, u_top, x_top)`` of
    ``S_L`` (K,) (NaN where there is none: ``X`` zero or not finite, or ``S_L`` empty at rest)."""
    from .indices.guaranteed import _extreme

    K = sample.N
    out = [np.full(K, np.nan) for _ in range(6)]
    X2 = np.maximum(idx.speed_max_accel, idx.speed_max_decel) ** 2
    rows = formulation.model(robot, model).with_lines(sample)
    zero = np.flatnonzero(np.isin(idx.status, ("ok", "unbounded")) & (X2 == 0))
    if zero.size:  # both ranges zero: the Coulomb-only ranges (the viscous term dropped) as X
        rest = rows(formulation.FrictionLines.at_rest(zero.size), zero)
        moving = rows(formulation.FrictionLines.coulomb_only(zero.size), zero)
        for sign in (1.0, -1.0):
            sp = _extreme(robot, rest, sign, solver, moving).speed["value"]
            X2[zero] = np.maximum(X2[zero], np.where(np.isnan(sp), 0.0, sp) ** 2)
    sel = np.flatnonzero(np.isin(idx.status, ("ok", "unbounded")) & np.isfinite(X2) & (X2 > 0))
    if not sel.size:
        return tuple(out)
    for _ in range(INNER_TRIES):  # where S_L holds no neighbourhood of rest, a shorter [0, X]
        cons = rows(formulation.FrictionLines.on_range(X2[sel]), sel)
        for j, sign in ((0, 1.0), (1, -1.0)):
            ext = _extreme(robot, cons, sign, solver)
            good = ext.status == "ok"
            out[j][sel] = np.where(good, ext.accel["value"], np.nan)
            out[2 + j][sel] = np.where(good, np.minimum(ext.speed["value"] ** 2, X2[sel]), np.nan)
        top = solve(cons.lp(np.eye(cons.size)[X]), solver)  # the top of S_L: the largest x, its u
        z = np.where((top.status == STATUS_OPTIMAL)[:, None], cons.expand(top.x), np.nan)
        out[4][sel], out[5][sel] = z[:, U], np.minimum(z[:, X], X2[sel])
        with np.errstate(invalid="ignore"):
            poor = ~((out[0][sel] > 0) & (out[1][sel] < 0) & ((out[2][sel] > 0) | (out[3][sel] > 0)))
        sel = sel[poor]
        if not sel.size:
            break
        X2[sel] /= 16.0
    return tuple(out)


def _inner_limit2(a, aL_max, aL_min, vL_A2, vL_D2, u_top, x_top):
    """The squared speed the inner quadrilateral or triangle guarantees at acceleration ``a``
    (-inf outside both)."""
    inside = (a <= aL_max) & (a >= aL_min)
    with np.errstate(invalid="ignore", divide="ignore"):
        lim = _speed_limit2(a, aL_max, aL_min, vL_A2, vL_D2, "hull")
        left = np.where(u_top > aL_min, x_top * (a - aL_min) / (u_top - aL_min), x_top)
        right = np.where(aL_max > u_top, x_top * (aL_max - a) / (aL_max - u_top), x_top)
        tri = np.where(a <= u_top, left, right)
    lim = np.fmax(lim, tri)
    return np.where(inside & ~np.isnan(lim), lim, -np.inf)


def _ray_limits(a, v2, a_max, a_min, vA2, vD2, chord):
    """Per sample, the largest ``u >= 0`` with ``(u a, u v2)`` in the set of the rule (the
    quadrilateral under the chord, or, ``chord`` False, "within both ranges"), shape (K,): the
    ray from rest through a convex set holding rest leaves it once. 0 where rest itself is out
    (NaN bounds)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(a > 0, a_max / a, np.where(a < 0, a_min / a, np.inf))
        u = np.where((a == 0) & ~((a_min <= 0) & (a_max >= 0)), 0.0, u)
        if chord:
            span = a_max - a_min
            slope = np.where(span > 0, (vA2 - vD2) / np.where(span > 0, span, 1.0), 0.0)
            coef = v2 - slope * a
            rhs = vD2 - slope * a_min
            u = np.minimum(u, np.where(coef > 0, np.maximum(rhs, 0.0) / coef, np.inf))
        else:
            lim = np.minimum(vA2, vD2)
            u = np.minimum(u, np.where(v2 > 0, lim / np.where(v2 > 0, v2, 1.0), np.inf))
    u = np.where(np.isnan(u) | (a_max < 0) | (a_min > 0), 0.0, u)
    return np.maximum(u, 0.0)


def _ray_polygon(V, a, v2):
    """Per sample the largest ``u >= 0`` with ``u (a, v2)`` in the convex polygon of the
    counter-clockwise vertices ``V`` (K, n, 2), shape (K,); 0 where the origin is outside it or a
    vertex is NaN."""
    A, B = V, np.roll(V, -1, axis=1)
    e = B - A
    with np.errstate(invalid="ignore", divide="ignore"):
        ed = e[..., 0] * v2[:, None] - e[..., 1] * a[:, None]  # cross(e, d)
        eA = e[..., 0] * A[..., 1] - e[..., 1] * A[..., 0]  # cross(e, A): <= 0 with the origin inside
        lim = np.where(ed < 0, eA / np.where(ed < 0, ed, 1.0), np.inf)
        u = lim.min(axis=1)
        scale = np.nanmax(np.abs(V), axis=(1, 2), initial=0.0) ** 2
        out = np.any(eA > 1e-12 * scale[:, None], axis=1) | np.any(np.isnan(V), axis=(1, 2))
    return np.where(out, 0.0, np.maximum(u, 0.0))


def _min_duration_inner(T, a, v, a_max, a_min, vA2, vD2, inner, solved) -> float:
    """:func:`_min_duration` of the viscous hull rule: at each sample the ray leaves the union
    of "within both ranges" and the inner quadrilateral (both convex, holding rest) at the larger
    of its two exits, and the acceleration stays within the index's bounds."""
    if not solved.all():
        return float("inf")
    v2 = v**2
    both = _ray_limits(a, v2, a_max, a_min, vA2, vD2, chord=False)
    quad = _ray_limits(a, v2, *inner[:4], chord=True)  # 0 where there is no inner set (NaN)
    aL_max, aL_min, _, _, u_top, x_top = inner
    tri = _ray_polygon(np.stack([np.column_stack([aL_min, np.zeros_like(a)]), np.column_stack([aL_max, np.zeros_like(a)]),
                                 np.column_stack([u_top, x_top])], axis=1), a, v2)
    quad = np.maximum(quad, tri)
    accel = _ray_limits(a, np.zeros_like(v2), a_max, a_min, vA2, vD2, chord=False)
    u = np.minimum(accel, np.maximum(both, quad))
    u_max = float(np.min(u)) if u.size else np.inf
    if not np.isfinite(u_max) or u_max <= 0:
        return 0.0 if not np.isfinite(u_max) else float("inf")
    return float(T / np.sqrt(u_max))


def _min_duration(T, a, v, a_max, a_min, vA2, vD2, solved, rule) -> float:
    """Smallest T' with the same law shape inside every limit.

    At duration T' the law is ``a' = a (T/T')^2``, ``v' = v T/T'``. With ``u = (T/T')^2``:
    ``a u <= a_max``, ``a u >= a_min``, ``v^2 u <= limit^2(a u)``; every one an upper bound on
    ``u`` for the hull rule (the chord is linear in ``a``) and for the thesis rule.
    """
    if not solved.all():
        return float("inf")
    u_max = np.inf
    with np.errstate(divide="ignore", invalid="ignore"):
        pos, neg = a > 0, a < 0
        if np.any(pos & (a_max <= 0)) or np.any(neg & (a_min >= 0)):
            return float("inf")
        if np.any((a == 0) & ((a_max < 0) | (a_min > 0))):
            return float("inf")
        if pos.any():
            u_max = min(u_max, float(np.min(a_max[pos] / a[pos])))
        if neg.any():
            u_max = min(u_max, float(np.min(a_min[neg] / a[neg])))
        v2 = v**2
        if rule in ("thesis", "both"):
            lim = np.where(pos, vA2, np.where(neg, vD2, np.minimum(vA2, vD2))) if rule == "thesis" else np.minimum(vA2, vD2)
            m = (v2 > 0) & np.isfinite(lim)
            if m.any():
                u_max = min(u_max, float(np.min(lim[m] / v2[m])))
        else:
            # v^2 u <= vD2 + (vA2 - vD2) (a u - a_min) / span  <=>  u (v^2 - slope a) <= vD2 - slope a_min
            fin = np.isfinite(vA2) & np.isfinite(vD2) & (v2 > 0)
            span = a_max - a_min
            slope = np.where(fin & (span > 0), (vA2 - vD2) / np.where(span > 0, span, 1.0), 0.0)
            coef = v2 - slope * a
            rhs = vD2 - slope * a_min
            m = fin & (coef > 0)
            if m.any():
                u_max = min(u_max, float(np.min(rhs[m] / coef[m])))
            # where one range is unbounded the chord is unbounded except at that end point
            half = (np.isinf(vA2) ^ np.isinf(vD2)) & (v2 > 0)
            if half.any():
                at_end = np.where(np.isinf(vA2), a_min, a_max)
                fin_v2 = np.where(np.isinf(vA2), vD2, vA2)
                # only the end point itself is limited: a u == at_end
                hit = half & np.isclose(a * u_max, at_end)
                if hit.any():
                    u_max = min(u_max, float(np.min(fin_v2[hit] / v2[hit])))
    if not np.isfinite(u_max) or u_max <= 0:
        return 0.0 if not np.isfinite(u_max) else float("inf")
    return float(T / np.sqrt(u_max))
