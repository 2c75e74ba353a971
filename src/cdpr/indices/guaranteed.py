r"""The maximum guaranteed path acceleration in a speed range (thesis sec. 3.4), along any path.

At each point of a path (:class:`cdpr.paths.PathSample`; a straight segment at a fixed
orientation is one case), with ``u = s_ddot`` the path acceleration and ``x = s_dot^2`` the
squared path speed, the constraints of :mod:`cdpr.formulation` (full or simplified model) give:

1. LP1 at rest (``x = 0``): the largest (smallest) ``u``, under tension limits, motor torque limits
   with the drum inertia term and the whole Newton-Euler balance of the platform;
2. LP2, keeping that ``u``: the largest ``x`` (the constraint the thesis's step 10 omits). The
   constraints are linear in ``x``, so ``u`` is attainable at every speed in ``[0, sqrt(x_max)]``.
   On a curve the centripetal force and the terms in ``p''`` and ``w''`` of the cable
   accelerations make the ranges finite.

Path speeds are in m/s along an arc-length path, in rad/s along a rotation-only one (``unit``).
Gravity (``robot.gravity``) enters through the balance. Motor speed limits (``robot.speed_max``)
bound ``x``: drum ``i`` turns at ``|k_i| s_dot``; a speed range ended by them has the bit
``ACTIVE_SPEED_MAX`` on the cables that set it. The whole trade-off between ``u`` and the speed
range is :func:`cdpr.indices.acceleration_tradeoff`.

With drive-train friction LP1 takes the Coulomb band (exact at rest) and LP2 the sign of each
drum speed (exact for Coulomb friction); with viscous friction the range is where the parabola
``(sqrt(x), x)`` leaves the admissible polygon of ``(sqrt(x), x)`` at that acceleration, exactly
(:mod:`cdpr.indices._viscous_reach`; a point whose polygon is not bounded gets the conservative
iteration of :func:`cdpr.formulation.friction_reach`); the result's ``friction`` reports which,
with the passes and the convergence.

Without friction the same index can be read off the admissible ``(u, x)`` polygons of the points
instead (``method='polygon'``, :mod:`cdpr.indices._polygon_index`); the exact law check does so
with the polygons it needs anyway.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import formulation
from ..formulation import MODELS, U, X, Constraints, FrictionLines, line_sample
from ..paths import PathSample
from ..robot import Robot
from ..solvers import DEFAULT_SOLVER, STATUS_INFEASIBLE, STATUS_OPTIMAL, STATUS_UNBOUNDED, solve
from .._repr import result_repr
from .._limits import LazyRows, check_result_size

__all__ = [
    "GuaranteedAcceleration",
    "Optimum",
    "guaranteed_acceleration",
    "index_along_path",
    "direction_frame",
    "MODELS",
    "ACTIVE_TENSION_MIN",
    "ACTIVE_TENSION_MAX",
    "ACTIVE_TORQUE_MIN",
    "ACTIVE_TORQUE_MAX",
    "ACTIVE_SPEED_MAX",
    "motor_speed_cap",
]

#: Bits of :attr:`Optimum.active`, per cable.
ACTIVE_TENSION_MIN = 1
ACTIVE_TENSION_MAX = 2
ACTIVE_TORQUE_MIN = 4
ACTIVE_TORQUE_MAX = 8
ACTIVE_SPEED_MAX = 16
_ACTIVE_NAMES = {
    ACTIVE_TENSION_MIN: "tension_min",
    ACTIVE_TENSION_MAX: "tension_max",
    ACTIVE_TORQUE_MIN: "torque_min",
    ACTIVE_TORQUE_MAX: "torque_max",
    ACTIVE_SPEED_MAX: "speed_max",
}
_ACTIVE_RTOL = 1e-7


def direction_frame(direction) -> tuple[np.ndarray, np.ndarray]:
    """The unit direction ``d`` and an orthonormal basis ``O`` of the directions across it.

    Returns
    -------
    d : ndarray, shape (dim,)
    O : ndarray, shape (dim, dim - 1)
        Columns ``o1 (, o2)``; ``(d, o1, o2)`` is right-handed (the thesis's rotation ``R`` has
        rows ``d, o1, o2``).
    """
    d = np.asarray(direction, dtype=float).reshape(-1)
    nrm = np.linalg.norm(d)
    if not np.isfinite(nrm) or nrm == 0:
        raise ValueError(f"direction: must be a non-zero finite vector, got {d}")
    d = d / nrm
    if d.size == 2:
        return d, np.array([[-d[1]], [d[0]]])
    helper = np.eye(3)[int(np.argmin(np.abs(d)))]
    o1 = np.cross(d, helper)
    o1 /= np.linalg.norm(o1)
    o2 = np.cross(d, o1)
    return d, np.column_stack([o1, o2])


# ------------------------------------------------------------------------------ results
@dataclass(frozen=True)
class Optimum:
    """Tensions, torques and active limits of one family of optima along the points (the
    optimum itself is the index's ``accel_max``, ``accel_min``, ``speed_max_accel`` or
    ``speed_max_decel``).

    Attributes
    ----------
    tension : ndarray, shape (N, m)
        Cable tensions at the optimum [N].
    torque : ndarray, shape (N, m)
        Motor torques at the optimum [N m].
    active : ndarray of int, shape (N, m)
        Limits active at the optimum, bits ``ACTIVE_*``.
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    tension: np.ndarray
    torque: np.ndarray
    active: np.ndarray

    def active_names(self, i: int, cable_names) -> list[str]:
        """Readable active limits at point ``i``, like ``['1:tension_max', '3:torque_min']``."""
        out = []
        for j, name in enumerate(cable_names):
            for bit, label in _ACTIVE_NAMES.items():
                if self.active[i, j] & bit:
                    out.append(f"{name}:{label}")
        return out


@dataclass(frozen=True)
class GuaranteedAcceleration:
    """The guaranteed-acceleration index at N points for one direction.

    Attributes
    ----------
    positions : ndarray, shape (N, d)
    s : ndarray, shape (N,)
        Path parameter [m] (arc length from the first point along a segment; rad along a
        rotation-only path).
    direction : ndarray, shape (d,) or (N, d)
        The unit direction of a straight motion, or the tangents ``p'(s)`` of a curved path.
    model : str
    status : ndarray of str, shape (N,)
        ``'ok'``; ``'unbounded'`` (a speed range without upper end); ``'infeasible'`` (no
        tensions hold the platform on the path, even at rest); ``'error'`` (an LP solver failed,
        a numerical breakdown rather than an answer: the point's values are NaN);
        ``'singular'``, ``'outside_frame'`` (the pose, :func:`cdpr.kinematics.pose_status`).
    accel_max, accel_min : ndarray, shape (N,)
        The largest path acceleration at rest, and the smallest (most negative: the largest
        deceleration) [m/s^2]; NaN where the point has none.
    speed_max_accel, speed_max_decel : ndarray, shape (N,)
        Upper ends of their speed ranges [m/s] (``inf`` when unbounded).
    accel, decel : Optimum
        Tensions, torques and active limits at ``accel_max`` and ``accel_min`` at rest.
    accel_speed, decel_speed : Optimum
        The same at the upper end of each speed range.
    orientation : ndarray or None
        The fixed orientation given, or the orientations along a rotating path [rad].
    solver : str
        LP backend used (the library's default, ``'fast'``, unless given).
    unit : str
        ``'m'`` (accelerations in m/s^2, speeds in m/s) or ``'rad'`` (rad/s^2, rad/s).
    friction : dict or None
        With drive-train friction (``None`` without): ``exact`` (True unless a viscous speed
        range fell back to the conservative iteration, see ``docs/theory/friction.md``), and per
        point ``iterations_accel`` / ``iterations_decel`` (1 where the polygon answered, else the
        passes of the viscous iteration) and ``convergence_accel`` / ``convergence_decel``
        (0 where exact, else the relative width of the iteration's final bracket).
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    robot: Robot = field(repr=False)
    positions: np.ndarray
    s: np.ndarray
    direction: np.ndarray
    model: str
    status: np.ndarray
    accel_max: np.ndarray
    accel_min: np.ndarray
    speed_max_accel: np.ndarray
    speed_max_decel: np.ndarray
    accel: Optimum
    decel: Optimum
    accel_speed: Optimum
    decel_speed: Optimum
    orientation: np.ndarray | None = None
    solver: str = DEFAULT_SOLVER
    unit: str = "m"
    friction: dict | None = None

    def to_dict(self, lazy: bool = False) -> dict:
        """The JSON view used by ``cdpr index --json``.

        With ``lazy`` the per-point lists of active limits are :class:`cdpr._limits.LazyRows`
        (made chunk by chunk while written), for results of many points.
        """
        names = self.robot.cable_names
        N = len(self.s)

        def active(opt):
            rows = lambda a, b: [opt.active_names(i, names) for i in range(a, b)]  # noqa: E731
            return LazyRows(N, rows) if lazy else rows(0, N)

        extra = {} if self.friction is None else {"friction": self.friction}
        return {**extra,
            "model": self.model,
            "direction": self.direction,
            "cable_names": list(self.robot.cable_names),
            "s": self.s,
            "position": self.positions,
            "accel_max": self.accel_max,
            "accel_min": self.accel_min,
            "speed_max_accel": self.speed_max_accel,
            "speed_max_decel": self.speed_max_decel,
            "tension_accel": self.accel.tension,
            "tension_decel": self.decel.tension,
            "torque_accel": self.accel.torque,
            "torque_decel": self.decel.torque,
            "active_accel": active(self.accel),
            "active_decel": active(self.decel),
            "active_speed_accel": active(self.accel_speed),
            "active_speed_decel": active(self.decel_speed),
            "status": list(self.status),
        }

    def plot(self, ax=None, which="accel"):
        """Plot the index along the points (``which``: 'accel', 'speed', 'tension_accel', ...)."""
        from ..plotting import plot_index

        return plot_index(self, ax=ax, which=which)


# ------------------------------------------------------------------------------ the procedure
def motor_speed_cap(robot: Robot, U: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Largest speed along ``d`` the motor speed limits allow, shape (N,) [m/s].

    Parameters
    ----------
    robot : Robot
    U : ndarray, shape (N, m, dim)
        Unit cable vectors at N points (platform to anchor).
    d : ndarray, shape (dim,)
        Unit direction of motion.

    Returns
    -------
    ndarray, shape (N,)
        ``min_i r_i speed_max_i / |u_i . d|`` [m/s]; ``inf`` without limits (or cables across ``d``).
    """
    ud = np.abs(U @ d)
    with np.errstate(divide="ignore", invalid="ignore"):
        cap = np.where(ud > 0, robot.drum_radius * robot.speed_max / ud, np.inf)
    return np.min(np.where(np.isnan(cap), np.inf, cap), axis=1)


def _active(robot, tension, torque) -> np.ndarray:
    span = robot.tension_max - robot.tension_min
    act = np.zeros(tension.shape, dtype=int)
    with np.errstate(invalid="ignore"):
        act |= np.where(np.abs(tension - robot.tension_min) <= _ACTIVE_RTOL * span, ACTIVE_TENSION_MIN, 0)
        act |= np.where(np.abs(tension - robot.tension_max) <= _ACTIVE_RTOL * span, ACTIVE_TENSION_MAX, 0)
        limited = np.isfinite(robot.torque_max)  # an absent limit (inf) is never active
        act |= np.where(limited & (np.abs(torque + robot.torque_max) <= _ACTIVE_RTOL * robot.torque_max), ACTIVE_TORQUE_MIN, 0)
        act |= np.where(limited & (np.abs(torque - robot.torque_max) <= _ACTIVE_RTOL * robot.torque_max), ACTIVE_TORQUE_MAX, 0)
    return act


def _speed_active(robot, drum_rate, x) -> np.ndarray:
    """``ACTIVE_SPEED_MAX`` on the cables whose motor speed limit ends the range at ``x = sd^2``."""
    if not robot.has_speed_limits:
        return np.zeros(drum_rate.shape, dtype=int)
    drum = np.abs(drum_rate) * np.sqrt(x)[:, None]  # drum speeds at the end [rad/s]
    with np.errstate(invalid="ignore"):
        hit = np.abs(drum - robot.speed_max) <= _ACTIVE_RTOL * robot.speed_max
    return np.where(hit, ACTIVE_SPEED_MAX, 0)


def _empty_optimum(N, m) -> dict:
    return {
        "value": np.full(N, np.nan),
        "tension": np.full((N, m), np.nan),
        "torque": np.full((N, m), np.nan),
        "active": np.zeros((N, m), dtype=np.int8),
    }


@dataclass(frozen=True)
class _Extreme:
    """The optimum of one sign at the points of a :class:`~cdpr.formulation.Constraints`."""

    status: np.ndarray  # 'ok', 'unbounded', 'infeasible', 'error'
    accel: dict
    speed: dict


def _unit_vector(k: int, j: int, sign: float = 1.0) -> np.ndarray:
    e = np.zeros(k)
    e[j] = sign
    return e


def _extreme(robot: Robot, cons: Constraints, sign: float, solver, cons2: Constraints | None = None) -> _Extreme:
    """LP1: the extreme path acceleration at rest; LP2: the largest squared speed keeping it
    (over ``cons2`` where given: the rows of a moving robot with friction, ``cons`` those at rest)."""
    N, m = cons.N, robot.m
    accel, speed = _empty_optimum(N, m), _empty_optimum(N, m)
    rest = {X: 0.0}
    sol = solve(cons.lp(_unit_vector(cons.size, U, sign), rest), solver)
    status = np.where(sol.status == STATUS_OPTIMAL, "ok",
                      np.where(sol.status == STATUS_INFEASIBLE, "infeasible", "error")).astype(object)
    ok = np.flatnonzero(sol.status == STATUS_OPTIMAL)
    if not ok.size:
        return _Extreme(status, accel, speed)
    c_ok = cons.subset(ok)
    z = c_ok.expand(sol.x[ok], rest)
    u = z[:, U]
    tension, torque = c_ok.tensions(z), c_ok.torques(z)
    accel["value"][ok], accel["tension"][ok] = u, tension
    accel["torque"][ok] = torque if robot.has_drums else np.nan  # an ideal drive train has no motor torques
    accel["active"][ok] = _active(robot, tension, torque)

    e_x = _unit_vector(cons.size, X)
    if cons2 is not None:
        c_ok = cons2.subset(ok)
    sol2 = solve(c_ok.lp(e_x, {U: u}), solver)
    st2, x2 = sol2.status.copy(), sol2.x.copy()
    # The acceleration sits on a vertex of the first LP; rounding can leave the second LP a hair
    # infeasible. Those are solved with the acceleration pulled inwards by delta and 2 delta
    # (delta = 1e-12 relative): x_max(u) is piecewise linear and concave in u, so on one piece
    # 2 x(u - delta) - x(u - 2 delta) is its value at u itself. Without the extrapolation the
    # square root would turn an O(delta) error of a zero speed range into O(sqrt(delta)).
    retry = np.flatnonzero(st2 == STATUS_INFEASIBLE)
    if retry.size:
        c_r, u_r = c_ok.subset(retry), u[retry]
        delta = 1e-12 * np.where(u_r != 0, np.abs(u_r), 1.0)
        one, two = (solve(c_r.lp(e_x, {U: u_r - sign * f * delta}), solver) for f in (1.0, 2.0))
        # still infeasible (the fast backend at a degenerate vertex): the reference settles it
        still = np.flatnonzero((one.status != STATUS_OPTIMAL) & (one.status != STATUS_UNBOUNDED))
        if still.size:
            again = formulation.solve_feasible(c_ok.subset(retry[still]).lp(e_x, {U: u[retry[still]]}), solver)
            one.status[still], one.x[still] = again.status, again.x
            two.status[still] = STATUS_INFEASIBLE  # no extrapolation: the value at u itself
        st2[retry], x2[retry] = one.status, one.x
        both = (one.status == STATUS_OPTIMAL) & (two.status == STATUS_OPTIMAL)
        rows = retry[both]
        x2[rows, 0] = np.maximum(2.0 * one.x[both, 0] - two.x[both, 0], 0.0)
    unb = st2 == STATUS_UNBOUNDED
    opt = st2 == STATUS_OPTIMAL
    status[ok[~(unb | opt)]] = "error"
    status[ok[unb]] = "unbounded"
    speed["value"][ok[unb]] = np.inf
    if opt.any():
        oi = np.flatnonzero(opt)
        c2 = c_ok.subset(oi)
        z2 = c2.expand(x2[oi], {U: u[oi]})
        xs = np.maximum(z2[:, X], 0.0)
        t2, q2 = c2.tensions(z2), c2.torques(z2)
        rows = ok[oi]
        speed["value"][rows], speed["tension"][rows] = np.sqrt(xs), t2
        speed["torque"][rows] = q2 if robot.has_drums else np.nan
        speed["active"][rows] = _active(robot, t2, q2) | _speed_active(robot, c2.drum_rate, xs)
    return _Extreme(status, accel, speed)


def _index_friction(robot: Robot, sample, model: str, solver):
    """The index of a robot with drive-train friction (the viscous iterations run over the whole
    sample at once: not chunked). Returns ``(status, outs, fric, idx)``."""
    N, m = sample.N, robot.m
    fric = None
    if robot.has_friction:
        rows = formulation.model(robot, model).with_lines(sample)
        cons_all = rows(FrictionLines.at_rest(N))  # LP1: the Coulomb band at rest, exact
        moving_all = rows(FrictionLines.coulomb_only(N))  # LP2 with the sign of each drum speed
        viscous = bool(np.any(robot.friction_viscous > 0))
        fric = {"exact": True, "iterations": {}, "convergence": {}}
    else:
        cons_all = formulation.model(robot, model).constraints(sample)
    status = cons_all.status.astype(object)
    outs = {k: _empty_optimum(N, m) for k in ("accel", "decel", "accel_speed", "decel_speed")}
    idx = np.flatnonzero(status == "ok")
    if idx.size:
        cons = cons_all.subset(idx)
        unbounded = np.zeros(idx.size, dtype=bool)
        for sign, a_key, s_key in ((1.0, "accel", "accel_speed"), (-1.0, "decel", "decel_speed")):
            if fric is None:
                ext = _extreme(robot, cons, sign, solver)
            else:
                ext = _extreme(robot, cons, sign, solver, moving_all.subset(idx))
                if viscous:  # exact where the (sqrt(x), x) polygons answered (one pass, convergence 0)
                    its, conv = _viscous_range(robot, rows, idx, ext, solver)
                    fric["iterations"][s_key], fric["convergence"][s_key] = its, conv
                    fric["exact"] = bool(fric["iterations"] and all(
                        np.all(np.nan_to_num(c, nan=0.0) == 0) for c in fric["convergence"].values()))
            for key, part in ((a_key, ext.accel), (s_key, ext.speed)):
                for f, v in part.items():
                    outs[key][f][idx] = v
            failed = np.isin(ext.status, ("infeasible", "error")) & (status[idx] == "ok")
            status[idx[failed]] = ext.status[failed]
            unbounded |= ext.status == "unbounded"
        status[idx[unbounded & (status[idx] == "ok")]] = "unbounded"
    return status, outs, fric, idx


_FAMILIES = ("accel", "decel", "accel_speed", "decel_speed")


def _lp_chunk(robot: Robot, cons_all: Constraints, solver):
    """The index at the points of ``cons_all`` by the batched LPs (:func:`_extreme`, both signs):
    ``(status, outs)`` with ``outs[family][field]`` arrays over the points (families
    ``accel``, ``decel``, ``accel_speed``, ``decel_speed``; fields ``value``, ``tension``,
    ``torque``, ``active``)."""
    n, m = cons_all.N, robot.m
    outs = {k: _empty_optimum(n, m) for k in _FAMILIES}
    st = cons_all.status.astype(object)
    idx = np.flatnonzero(st == "ok")
    if idx.size:
        cons = cons_all.subset(idx)
        unbounded = np.zeros(idx.size, dtype=bool)
        for sign, a_key, s_key in ((1.0, "accel", "accel_speed"), (-1.0, "decel", "decel_speed")):
            ext = _extreme(robot, cons, sign, solver)
            for key, part in ((a_key, ext.accel), (s_key, ext.speed)):
                for f, v in part.items():
                    outs[key][f][idx] = v
            failed = np.isin(ext.status, ("infeasible", "error")) & (st[idx] == "ok")
            st[idx[failed]] = ext.status[failed]
            unbounded |= ext.status == "unbounded"
        st[idx[unbounded & (st[idx] == "ok")]] = "unbounded"
    return st, outs


def _index_chunks(robot: Robot, sample, model: str, solver, chunk: int | None = None, method: str = "lp",
                  each=None):
    """The index chunk by chunk (:meth:`cdpr.formulation.FullModel.chunks`: the same rows as on the
    whole sample): yields ``(slice, status, outs)`` with ``outs[family][field]`` the chunk's arrays
    (:func:`_lp_chunk`); with ``method='polygon'`` read off the admissible polygons of each chunk
    (:func:`cdpr.indices._polygon_index.polygon_chunk`). ``each(slice, cons, polygons, status)``,
    where given, is called on every chunk first (for other work on the same rows and polygons:
    the exact law check; ``polygons`` is None with the LPs)."""
    if method == "polygon":
        from ..polygon import admissible_polygons
        from ._polygon_index import polygon_chunk
    for sl, cons_all in formulation.model(robot, model).chunks(sample, chunk=chunk):
        poly = None
        if method == "polygon":
            poly = admissible_polygons(cons_all, solver=solver)
            st, outs = polygon_chunk(robot, cons_all, poly, solver)
        else:
            st, outs = _lp_chunk(robot, cons_all, solver)
        if each is not None:
            each(sl, cons_all, poly, st)
        del cons_all, poly
        yield sl, st, outs


def _index(robot: Robot, sample, model: str, solver, orientation=None, direction=None,
           chunk: int | None = None, method: str = "lp", each=None) -> GuaranteedAcceleration:
    """The index at every point of a :class:`cdpr.paths.PathSample`, assembled from chunks
    (without friction; ``each`` as for :func:`_index_chunks`)."""
    N, m = sample.N, robot.m
    check_result_size("points", N, m, sample.d)
    fric = idx = None
    if robot.has_friction:
        status, outs, fric, idx = _index_friction(robot, sample, model, solver)
    else:
        status = np.empty(N, dtype=object)
        outs = {k: _empty_optimum(N, m) for k in _FAMILIES}
        for sl, st, part in _index_chunks(robot, sample, model, solver, chunk, method, each):
            status[sl] = st
            for key, fields in part.items():
                for f, v in fields.items():
                    outs[key][f][sl] = v
    if direction is None:
        tan = sample.tangent
        direction = tan[0] if np.allclose(tan, tan[:1], rtol=0, atol=1e-15) else tan
    if orientation is None and robot.is_rigid and np.any(sample.orientation != 0):
        orientation = sample.orientation
    return GuaranteedAcceleration(
        robot=robot,
        positions=np.array(sample.position),
        s=np.array(sample.s),
        direction=np.asarray(direction, dtype=float),
        model=model,
        status=status.astype(str),
        orientation=None if orientation is None else np.asarray(orientation, float),
        solver=solver or DEFAULT_SOLVER,
        unit="rad" if not np.any(sample.tangent) else "m",
        accel_max=outs["accel"].pop("value"),
        accel_min=outs["decel"].pop("value"),
        speed_max_accel=outs["accel_speed"].pop("value"),
        speed_max_decel=outs["decel_speed"].pop("value"),
        friction=None if fric is None else _friction_report(fric, idx, N),
        **{k: Optimum(**v) for k, v in outs.items()},
    )


def _friction_report(fric, idx, N) -> dict:
    out = {"exact": fric["exact"]}
    for key in ("iterations", "convergence"):
        for s_key in ("accel_speed", "decel_speed"):
            full = np.zeros(N, dtype=int) if key == "iterations" else np.full(N, np.nan)
            if s_key in fric[key]:
                full[idx] = fric[key][s_key]
            elif key == "iterations":
                full[idx] = 1
            else:
                full[idx] = 0.0
            out[f"{key}_{s_key.split('_')[0]}"] = full
    return out


def _viscous_range(robot: Robot, rows, idx, ext: _Extreme, solver):
    """The guaranteed speed range of each optimum of ``ext`` with viscous friction, in place of
    its Coulomb-only LP2 (:func:`cdpr.formulation.friction_reach` along ``x`` at the optimum's
    acceleration). Returns the passes and the final relative bracket per point."""
    n = idx.size
    sp = ext.speed
    u = ext.accel["value"][idx]
    its, conv = np.zeros(n, dtype=int), np.full(n, np.nan)
    todo = np.flatnonzero(np.isin(ext.status, ("ok", "unbounded")) & np.isfinite(u))
    if not todo.size:
        return its, conv
    from ._viscous_reach import viscous_reach  # (it imports this module)

    r = viscous_reach(rows, idx[todo], u[todo], 0.0, 1.0, solver)
    its[todo], conv[todo] = r["iterations"], r["convergence"]
    xs = r["t"]
    rows_i = idx[todo]
    sp["value"][rows_i] = np.sqrt(xs)
    fin = np.isfinite(xs)
    z = np.where(np.isnan(r["z"]), 0.0, r["z"])
    at = rows(FrictionLines.at_speeds(np.where(fin, xs, 0.0)), rows_i)
    t2, q2 = at.tensions(z), at.torques(z)
    have = fin & np.isfinite(r["z"][:, -1])
    sp["tension"][rows_i] = np.where(have[:, None], t2, np.nan)
    sp["torque"][rows_i] = np.where(have[:, None], q2, np.nan) if robot.has_drums else np.nan
    sp["active"][rows_i] = np.where(have[:, None], _active(robot, t2, q2) | _speed_active(robot, at.drum_rate,
                                                                                           np.where(fin, xs, 0.0)), 0)
    st = ext.status[todo]
    ext.status[todo] = np.where((st == "unbounded") & fin, "ok", np.where(~fin, "unbounded", st))
    return its, conv


def guaranteed_acceleration(
    robot: Robot, positions, direction=None, *, orientation=None, model: str = "full", solver: str | None = None,
    s=None, method: str = "lp"
) -> GuaranteedAcceleration:
    r"""Maximum guaranteed path acceleration and deceleration with their speed ranges.

    Parameters
    ----------
    robot : Robot
    positions : array_like, shape (N, d) or (d,), or cdpr.paths.PathSample
        Centre-of-mass positions [m] of a straight motion along ``direction``; or the sample of
        any path (then ``direction``, ``orientation`` and ``s`` are taken from it).
    direction : array_like, shape (d,)
        Direction of motion ``d`` (normalised here); the platform translates along it without
        rotating.
    orientation : array_like, optional
        Fixed orientation of a rigid platform: angle [rad] (plane) or rotation vector [rad]
        (space); the reference orientation by default.
    model : {'full', 'simplified'}
        Which formulation gives the constraints (:mod:`cdpr.formulation`); both describe the
        same set.
    solver : {'reference', 'fast'}, optional
        LP backend (:mod:`cdpr.solvers`).
    s : array_like, shape (N,), optional
        Arc lengths to store with the result [m]; the projection on ``d`` from the first point by
        default.
    method : {'lp', 'polygon'}
        ``'lp'`` (default): the two batched LPs of each sign. ``'polygon'``: read off the admissible
        ``(u, x)`` polygon of each point (:func:`cdpr.polygon.admissible_polygons`: LP1 the ends of
        its ``u`` range at ``x = 0``, LP2 the top of its ``x`` range there, the tensions a convex
        combination of the solutions at two vertices), the same index to rounding, faster with
        the compiled kernels (:mod:`cdpr._numba`); points whose polygon is unbounded or
        degenerate, and robots with drive-train friction, are computed by the LPs either way. Where
        the LP's optimal tensions are not unique the two may report different optimal tensions.

    Returns
    -------
    GuaranteedAcceleration
        Never raises on an infeasible point: each point has a status.
    """
    if model not in MODELS:
        raise ValueError(f"model: expected one of {', '.join(MODELS)}, got {model!r}")
    if method not in ("lp", "polygon"):
        raise ValueError(f"method: expected 'lp' or 'polygon', got {method!r}")
    if isinstance(positions, PathSample):
        if direction is not None or orientation is not None or s is not None:
            raise ValueError("direction: a path sample carries its own direction, orientation and s; give none")
        return _index(robot, positions, model, solver, method=method)
    if direction is None:
        raise ValueError("direction: missing; a straight motion needs its direction")
    P = np.atleast_2d(np.asarray(positions, dtype=float))
    if P.shape[1] != robot.d:
        raise ValueError(f"positions: expected {robot.d} coordinates per point [m], got {P.shape[1]}")
    d, _ = direction_frame(direction)
    if d.size != robot.d:
        raise ValueError(f"direction: expected {robot.d} components, got {d.size}")
    if orientation is not None and not robot.is_rigid:
        orientation = None
    sample = line_sample(P, d, orientation=orientation if robot.is_rigid else None, s=s)
    return _index(robot, sample, model, solver, orientation=orientation, direction=d, method=method)


def index_along_path(
    robot: Robot, start, end=None, points: int | None = None, *, orientation=None, model: str = "full",
    solver: str | None = None, method: str = "lp"
) -> GuaranteedAcceleration:
    """The index at ``points`` equally spaced points of a path.

    Parameters
    ----------
    robot : Robot
    start : array_like, shape (d,), or cdpr.paths.Path
        Start of a straight segment [m] (then ``end`` is its end); or a path of any kind (then
        the second positional argument, ``end``, may give ``points``).
    end : array_like, shape (d,), optional
        End of the segment [m].
    points : int
        Number of points (at least 2), evenly spaced in the path parameter ``s``.
    orientation : array_like, optional
        Fixed orientation of a rigid platform on a straight segment [rad].
    model : {'full', 'simplified'}
    solver : {'reference', 'fast'}, optional
    method : {'lp', 'polygon'}
        As :func:`guaranteed_acceleration`: its LPs, or read off the admissible polygons.

    Returns
    -------
    GuaranteedAcceleration
        Along a segment ``s`` is the arc length from ``start`` [m]; along a path its parameter.
    """
    if hasattr(start, "sample") or hasattr(start, "direction"):
        path = start
        if points is None:
            points = end
        elif end is not None:
            raise ValueError("end: a path is given; give points only")
        if points is None or int(points) < 2:
            raise ValueError(f"points: need at least 2, got {points}")
        check_result_size("points", int(points), robot.m, robot.d)  # before the path is sampled
        if hasattr(path, "grid"):
            s_grid = path.grid(int(points))
        else:
            s_grid = np.linspace(0.0, path.length, int(points))
        sample = formulation.path_sample(path, s_grid, orientation if robot.is_rigid else None)
        return guaranteed_acceleration(robot, sample, model=model, solver=solver, method=method)
    start = np.asarray(start, dtype=float).reshape(-1)
    end = np.asarray(end, dtype=float).reshape(-1)
    if points is None or points < 2:
        raise ValueError(f"points: need at least 2, got {points}")
    check_result_size("points", int(points), robot.m, robot.d)  # before the points are made
    length = float(np.linalg.norm(end - start))
    if length == 0:
        raise ValueError("end: coincides with start; a path needs a length > 0 m")
    s = np.linspace(0.0, length, points)
    P = start + np.outer(s / length, end - start)
    return guaranteed_acceleration(robot, P, end - start, orientation=orientation, model=model, solver=solver, s=s,
                                   method=method)
