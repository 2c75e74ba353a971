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
from dataclasses import dataclass

import numpy as np

from .. import _numba, formulation
from ..formulation import MODELS
from ..polygon import admissible_polygons, admissible_polygons_of
from ..robot import Robot
from ..solvers import DEFAULT_SOLVER
from ..trajectory import StraightPath
from .friction import FRICTION_MAX_PASSES, FRICTION_RTOL, _duration, _friction_passes  # noqa: F401 (re-exported)
from .lp_passes import _SHRINK, _piece_forces, _piece_lp, _pieces_lp, _point_lp, _rest_to_rest  # noqa: F401
from .polygon_passes import (_PieceRows, _backward, _forces_on_edges, _forward, _next_terms,  # noqa: F401
                             _piece_rows, _rest_to_rest_many, _rest_to_rest_polygons)
from .result import METHODS, TimeOptimalMotion, _Piece  # noqa: F401 (re-exported)

__all__ = ["TimeOptimalMotion", "time_optimal_motion", "time_optimal_motions", "METHODS"]


def _grids(length: float, stops: np.ndarray, points: int) -> list[np.ndarray]:
    """One grid per stop-to-stop piece, ``points`` values in all (more only where 3 a piece need more)."""
    stops = np.asarray(stops, dtype=float)
    spans = np.diff(stops)
    if stops.size == 2:
        return [np.linspace(0.0, length, points)]
    K = max(points - 1, 2 * spans.size)
    # K steps shared in proportion to the spans (largest remainders), at least 2 a piece: the
    # grid has exactly ``points`` values (rounding each share on its own could give one more)
    share = K * spans / length
    per = np.floor(share).astype(int)
    order = np.argsort(-(share - per), kind="stable")
    per[order[: K - per.sum()]] += 1
    while np.any(per < 2):
        short, long = int(np.argmin(per)), int(np.argmax(per))
        per[short] += 1
        per[long] -= 1
    return [np.linspace(a, b, k + 1) for a, b, k in zip(stops[:-1], stops[1:], per)]


#: A step of the motion whose speeds at both ends are below this fraction of the largest
#: controllable speed counts as one at rest (it would take a million times longer than a step
#: at full speed, or forever)
_STALL = 1e-6


def _stalled_step(speed: np.ndarray) -> int:
    """The first step ``i`` whose speeds at both ends, ``speed[i]`` and ``speed[i + 1]`` (K + 1,),
    are at most :data:`_STALL` of the largest speed of the motion (at rest), or -1."""
    top = float(np.max(speed)) if speed.size else 0.0
    slow = speed <= _STALL * top
    both = np.flatnonzero(slow[:-1] & slow[1:])
    return int(both[0]) if both.size else -1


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
        ``status`` ``'ok'`` with the motion, or why there is none: ``'grid_too_coarse'`` where
        the forward pass comes to rest at two neighbouring grid points although faster speeds
        are controllable there (a step at rest takes unbounded time; more ``points`` are needed).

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
            margin=None, done=None) -> TimeOptimalMotion:
    """Both passes of every piece of ``job`` over its constraints ``conses`` (and polygons
    ``polys``, computed here when not given; ``done``, the pieces already solved, None where
    not), and the pieces joined; with drive-train friction the passes of
    :func:`_friction_passes` over the rows of ``provider`` (``conses`` unused)."""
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
        for g, c, poly, pre in zip(grids, conses, polys, done or [None] * len(grids)):
            if pre is not None:
                pc = pre
            elif poly is not None and poly.bounded.all():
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
    stalled = _stalled_step(speed)
    if stalled >= 0:
        # the greedy forward pass (the largest acceleration at the speed reached) is the optimum
        # on a fine grid; on a coarse one the speed a step reaches can fall as the speed at its
        # start rises, and the pass can arrive at rest inside a piece: a step between two points
        # at rest takes unbounded time, a duration no finer grid agrees with
        i = stalled
        held = max(ctrl[i], ctrl[i + 1]) <= _STALL * np.max(ctrl)
        why = ("the platform can only be held at rest there" if held else
               f"on this grid of {K + 1} points the forward pass comes to rest there although speeds up to "
               f"{max(ctrl[i], ctrl[i + 1]):.6g} {unit}/s are controllable: more points are needed")
        return result("infeasible" if held else "grid_too_coarse",
                      f"no motion in finite time: the speed is {speed[i]:.3g} and {speed[i + 1]:.3g} {unit}/s at "
                      f"s = {s[i]:.6g} and {s[i + 1]:.6g} {unit}; {why}", speed=speed, ctrl=ctrl, limit=limit)
    dt = 2.0 * np.diff(s) / (speed[:-1] + speed[1:])
    times = np.concatenate([[0.0], np.cumsum(dt)])
    where = f" with {len(grids) - 1} stop(s) on the way" if len(grids) > 1 else ""
    return result("ok", f"time-optimal motion in {times[-1]:.6g} s over {path.length:.6g} {unit}{where}",
                  speed=speed, accel=accel, times=times, duration=times[-1], ctrl=ctrl, limit=limit,
                  tension=tension, torque=torque)


def _concatenate_samples(samples):
    from ..paths import PathSample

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
    grids = [g for job in jobs for g in job.grids]
    offsets = np.cumsum([0] + [g.size for g in grids[:-1]])
    kernel = _numba.kernel("cdpr.time_optimal._compiled", points=cons.N)
    # with the compiled kernels, the passes of every piece in one call
    done = (_rest_to_rest_many(kernel, cons, poly, grids, offsets, jobs[0].unit, solver) if kernel is not None
            else [None] * len(grids))
    out, o, q = [], 0, 0
    for job in jobs:
        conses, polys = [], []
        for smp in job.samples:
            sel = np.arange(o, o + smp.s.size)
            conses.append(cons.subset(sel))
            polys.append(poly.subset(sel))
            o += smp.s.size
        n = len(job.samples)
        out.append(_finish(robot, job, conses, model, solver, "polygon", t0, polys, done=done[q : q + n]))
        q += n
    return out
