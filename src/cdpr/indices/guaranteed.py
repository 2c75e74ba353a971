r"""The maximum guaranteed acceleration in a speed range (thesis sec. 3.4), on two models.

At a position and a direction of motion ``d`` (the platform translates without rotating):

1. an LP at zero speed maximises (minimises) the acceleration ``a_d`` along ``d`` under tension
   limits, motor torque limits with the drum inertia term, zero acceleration across ``d`` and zero
   angular acceleration;
2. a second LP maximises ``v_d^2`` keeping that ``a_d`` (the constraint the thesis's step 10
   omits, docs/corrections.md): speed enters the torques through the centripetal term of the cable
   accelerations. Its constraints are linear in ``v_d^2``, so ``a_d`` is attainable at every speed
   in ``[0, v_max]``.

Two independent procedures build these LPs:

``model='full'`` (variables: tensions; and ``v^2``)
    ``c = Q tau + q_g - diag(I/r) b_1 v^2`` with ``Q = diag(r) + diag(I/r) S^T M^-1 S``, from the
    structure matrix, the mass matrix and the centripetal term ``b = b_1 v^2`` of
    :mod:`cdpr.kinematics` (``J = -S^T``, ``alpha = -l_ddot / r``).
``model='simplified'`` (variables: ``a_d`` or ``v^2``, tensions, torques)
    the drum equations ``c - r tau = I (k a_d + k' v^2)`` and the Lagrange equation
    ``m_rid a_d + m_rid' v^2 / 2 = k . c + m g . d`` of :mod:`cdpr.indices.simplified` in place
    of the force balance along ``d``.

Gravity (``robot.gravity``) enters both: the across-``d`` balance and ``a_d`` include ``m g``.

Motor speed limits (``robot.speed_max``, none in the thesis) bound ``v^2`` in both speed LPs: along
``d`` drum ``i`` turns at ``|u_i . d| v / r_i``, so ``v <= min_i r_i speed_max_i / |u_i . d|``
(:func:`motor_speed_cap`); a speed range ended by it has the bit ``ACTIVE_SPEED_MAX`` on the
cables that set it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..kinematics import pose_statuses
from ..robot import Robot
from ..solvers import DEFAULT_SOLVER, STATUS_INFEASIBLE, STATUS_OPTIMAL, STATUS_UNBOUNDED, LinearProgram, solve
from .simplified import _rotation, line_model
from .._repr import result_repr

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

MODELS = ("full", "simplified")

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
    """One family of optima along the points.

    Attributes
    ----------
    value : ndarray, shape (N,)
        The optimum: an acceleration [m/s^2] or the upper end of a speed range [m/s] (``inf``
        when unbounded, NaN where there is none).
    tension : ndarray, shape (N, m)
        Cable tensions at the optimum [N].
    torque : ndarray, shape (N, m)
        Motor torques at the optimum [N m].
    active : ndarray of int, shape (N, m)
        Limits active at the optimum, bits ``ACTIVE_*``.
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    value: np.ndarray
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
        Arc length from the first point [m] (along ``direction``).
    direction : ndarray, shape (d,)
    model : str
    status : ndarray of str, shape (N,)
        ``'ok'``, ``'unbounded'`` (a speed range without upper end), ``'infeasible'`` (no
        tensions hold the platform on the line, even at rest), ``'singular'``, ``'outside_frame'``.
    accel, decel : Optimum
        At zero speed: ``accel.value`` is ``a_max``, ``decel.value`` is ``a_min`` (the most
        negative acceleration, the deceleration) [m/s^2].
    accel_speed, decel_speed : Optimum
        At the upper end of each speed range: ``value`` is ``v_max`` [m/s].
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    robot: Robot = field(repr=False)
    positions: np.ndarray
    s: np.ndarray
    direction: np.ndarray
    model: str
    status: np.ndarray
    accel: Optimum
    decel: Optimum
    accel_speed: Optimum
    decel_speed: Optimum
    orientation: np.ndarray | None = None
    solver: str = "reference"

    @property
    def accel_max(self) -> np.ndarray:
        """Maximum guaranteed acceleration ``a_max`` [m/s^2], shape (N,)."""
        return self.accel.value

    @property
    def accel_min(self) -> np.ndarray:
        """Maximum guaranteed deceleration as a (negative) acceleration ``a_min`` [m/s^2]."""
        return self.decel.value

    @property
    def speed_max_accel(self) -> np.ndarray:
        """Upper end of the speed range of ``a_max`` [m/s] (``inf`` if unbounded)."""
        return self.accel_speed.value

    @property
    def speed_max_decel(self) -> np.ndarray:
        """Upper end of the speed range of ``a_min`` [m/s] (``inf`` if unbounded)."""
        return self.decel_speed.value

    def to_dict(self) -> dict:
        """The JSON view used by ``cdpr index --json``."""
        return {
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
            "active_accel": [self.accel.active_names(i, self.robot.cable_names) for i in range(len(self.s))],
            "active_decel": [self.decel.active_names(i, self.robot.cable_names) for i in range(len(self.s))],
            "active_speed_accel": [self.accel_speed.active_names(i, self.robot.cable_names) for i in range(len(self.s))],
            "active_speed_decel": [self.decel_speed.active_names(i, self.robot.cable_names) for i in range(len(self.s))],
            "status": list(self.status),
        }

    def plot(self, ax=None, which="accel"):
        """Plot the index along the points (``which``: 'accel', 'speed', 'tension_accel', ...)."""
        from ..plotting import plot_index

        return plot_index(self, ax=ax, which=which)


# ------------------------------------------------------------------------------ geometry
@dataclass(frozen=True)
class _Geometry:
    U: np.ndarray  # (N, m, d) unit vectors attachment -> anchor
    lengths: np.ndarray  # (N, m)
    St: np.ndarray  # (N, rdof, m) moment rows of S
    R: np.ndarray  # (d, d) orientation
    rw: np.ndarray  # (m, d) attachment points, world frame


def _geometry(robot: Robot, P: np.ndarray, R: np.ndarray) -> _Geometry:
    rw = robot.attachments @ R.T
    L = robot.anchors[None, :, :] - P[:, None, :] - rw[None, :, :]
    lengths = np.linalg.norm(L, axis=2)
    with np.errstate(invalid="ignore", divide="ignore"):
        U = L / lengths[:, :, None]
    if not robot.is_rigid:
        St = np.zeros((P.shape[0], 0, robot.m))
    elif robot.d == 2:
        St = (rw[None, :, 0] * U[:, :, 1] - rw[None, :, 1] * U[:, :, 0])[:, None, :]
    else:
        St = np.cross(np.broadcast_to(rw, U.shape), U).transpose(0, 2, 1)
    return _Geometry(U, lengths, St, R, rw)


def _point_status(robot: Robot, P: np.ndarray, orientation) -> np.ndarray:
    """Per-point pose status (object array, so later statuses of any length fit)."""
    poses = np.zeros((P.shape[0], robot.n))
    poses[:, : robot.d] = P
    if robot.is_rigid and orientation is not None:
        poses[:, robot.d :] = np.asarray(orientation, dtype=float).reshape(-1)
    return pose_statuses(robot, poses).astype(object)


# ------------------------------------------------------------------------------ LP builders
def _balance_rows(robot: Robot, geo: _Geometry, O: np.ndarray):
    """Across-d force balance and zero moment: rows (N, e, m) and right-hand sides (N, e)."""
    N = geo.U.shape[0]
    across = np.einsum("dk,nmd->nkm", O, geo.U)  # O^T S_f
    rhs_across = np.broadcast_to(-robot.mass * (O.T @ robot.gravity), (N, O.shape[1]))
    rows = np.concatenate([across, geo.St], axis=1)
    rhs = np.concatenate([rhs_across, np.zeros((N, geo.St.shape[1]))], axis=1)
    return rows, rhs


def _full_model_terms(robot: Robot, geo: _Geometry, d: np.ndarray):
    """Q (N, m, m), q_g (N, m) and b_1 (N, m): ``c = Q tau + q_g - diag(I/r) b_1 v^2``."""
    m = robot.m
    r, I = robot.drum_radius, robot.drum_inertia
    U = geo.U
    SMS = np.einsum("nid,njd->nij", U, U) / robot.mass  # S_f^T S_f / m
    if robot.is_rigid:
        Iw_inv = geo.R @ np.linalg.inv(robot.inertia) @ geo.R.T if robot.d == 3 else 1.0 / robot.inertia
        SMS = SMS + np.einsum("nai,ab,nbj->nij", geo.St, np.atleast_2d(Iw_inv), geo.St)
    Q = np.eye(m) * r + (I / r)[None, :, None] * SMS
    # J M^-1 w_g = -S^T (g, 0): the drums also feel the gravity-driven acceleration
    q_g = (I / r)[None, :] * np.einsum("nmd,d->nm", U, robot.gravity)
    ud = U @ d
    b1 = (1.0 - ud**2) / geo.lengths  # centripetal term per unit speed squared, v = d
    return Q, q_g, b1


def _bounds(robot: Robot, N: int):
    return np.broadcast_to(robot.tension_min, (N, robot.m)), np.broadcast_to(robot.tension_max, (N, robot.m))


def _full_accel_lp(robot, geo, d, O, sign):
    N = geo.U.shape[0]
    Q, q_g, _ = _full_model_terms(robot, geo, d)
    p_d = (geo.U @ d) / robot.mass  # a_d = p_d tau + g.d
    A_eq, b_eq = _balance_rows(robot, geo, O)
    cmax = robot.torque_max
    A_ub = np.concatenate([Q, -Q], axis=1)
    b_ub = np.concatenate([cmax - q_g, cmax + q_g], axis=1)
    lo, hi = _bounds(robot, N)
    return LinearProgram(sign * p_d, A_eq, b_eq, A_ub, b_ub, lo.copy(), hi.copy())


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


def _full_speed_lp(robot, geo, d, O, accel):
    N, m = geo.U.shape[0], robot.m
    Q, q_g, b1 = _full_model_terms(robot, geo, d)
    p_d = (geo.U @ d) / robot.mass
    rows, rhs = _balance_rows(robot, geo, O)
    A_eq = np.concatenate(
        [
            np.concatenate([np.zeros((N, 1, 1)), p_d[:, None, :]], axis=2),
            np.concatenate([np.zeros((N, rows.shape[1], 1)), rows], axis=2),
        ],
        axis=1,
    )
    b_eq = np.concatenate([(accel - robot.gravity @ d)[:, None], rhs], axis=1)
    g = ((robot.drum_inertia / robot.drum_radius)[None, :] * b1)[:, :, None]
    cmax = robot.torque_max
    A_ub = np.concatenate([np.concatenate([-g, Q], axis=2), np.concatenate([g, -Q], axis=2)], axis=1)
    b_ub = np.concatenate([cmax - q_g, cmax + q_g], axis=1)
    lo, hi = _bounds(robot, N)
    lower = np.concatenate([np.zeros((N, 1)), lo], axis=1)
    upper = np.concatenate([motor_speed_cap(robot, geo.U, d)[:, None] ** 2, hi], axis=1)
    c = np.zeros((N, 1 + m))
    c[:, 0] = 1.0
    return LinearProgram(c, A_eq, b_eq, A_ub, b_ub, lower, upper)


def _simplified_lp(robot, line, geo, O, first_coeff_drum, first_coeff_lagrange, rhs_drum, rhs_lagrange, first_bounds, sign):
    """Variables (z, tau, c); z is a_d (acceleration LP) or v^2 (speed LP)."""
    N, m = line.velocity_ratios.shape
    r = robot.drum_radius
    k = line.velocity_ratios
    eye = np.broadcast_to(np.eye(m), (N, m, m))
    drum = np.concatenate([-first_coeff_drum[:, :, None], -eye * r, eye], axis=2)  # c - r tau - coeff z = rhs
    lag = np.concatenate([first_coeff_lagrange[:, None, None], np.zeros((N, 1, m)), -k[:, None, :]], axis=2)
    rows, rhs = _balance_rows(robot, geo, O)
    bal = np.concatenate([np.zeros((N, rows.shape[1], 1)), rows, np.zeros((N, rows.shape[1], m))], axis=2)
    A_eq = np.concatenate([drum, lag, bal], axis=1)
    b_eq = np.concatenate([rhs_drum, rhs_lagrange[:, None], rhs], axis=1)
    lo, hi = _bounds(robot, N)
    cmax = np.broadcast_to(robot.torque_max, (N, m))
    first_lo, first_hi = (np.broadcast_to(np.asarray(b, dtype=float), (N,))[:, None] for b in first_bounds)
    lower = np.concatenate([first_lo, lo, -cmax], axis=1)
    upper = np.concatenate([first_hi, hi, cmax], axis=1)
    c = np.zeros((N, 1 + 2 * m))
    c[:, 0] = sign
    return LinearProgram(c, A_eq, b_eq, np.zeros((N, 0, 1 + 2 * m)), np.zeros((N, 0)), lower, upper)


def _simplified_accel_lp(robot, line, geo, O, sign):
    N, m = line.velocity_ratios.shape
    I = robot.drum_inertia
    return _simplified_lp(
        robot, line, geo, O,
        first_coeff_drum=I * line.velocity_ratios,  # alpha = k a_d at rest
        first_coeff_lagrange=line.reduced_mass,  # m_rid a_d - k.c = m g.d
        rhs_drum=np.zeros((N, m)),
        rhs_lagrange=np.full(N, line.gravity_force),
        first_bounds=(-np.inf, np.inf),
        sign=sign,
    )


def _simplified_speed_lp(robot, line, geo, O, accel):
    I = robot.drum_inertia
    return _simplified_lp(
        robot, line, geo, O,
        first_coeff_drum=I * line.velocity_ratio_derivatives,  # alpha = k a_d + k' v^2
        first_coeff_lagrange=0.5 * line.reduced_mass_derivative,  # m_rid' v^2/2 - k.c = m g.d - m_rid a_d
        rhs_drum=(I * line.velocity_ratios) * accel[:, None],
        rhs_lagrange=line.gravity_force - line.reduced_mass * accel,
        first_bounds=(0.0, motor_speed_cap(robot, line.unit_vectors, line.direction) ** 2),
        sign=1.0,
    )


# ------------------------------------------------------------------------------ evaluation
def _torques_full(robot, geo, d, tension, accel, speed2):
    """Torques from the drum equation with the full-model kinematics, shape (N, m)."""
    r, I = robot.drum_radius, robot.drum_inertia
    ud = geo.U @ d
    b1 = (1.0 - ud**2) / geo.lengths
    # l_ddot = J (a d, 0) + b = -(u.d) a + b_1 v^2 ; alpha = -l_ddot / r
    alpha = (ud * accel[:, None] - b1 * speed2[:, None]) / r
    if not robot.has_drums:  # an ideal drive train has no motor torques
        return np.full(np.shape(tension), np.nan)
    return r * tension + I * alpha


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


def _speed_active(robot, U, d, v2) -> np.ndarray:
    """``ACTIVE_SPEED_MAX`` on the cables whose motor speed limit ends the range at ``v2``."""
    if not robot.has_speed_limits:
        return np.zeros(U.shape[:2], dtype=int)
    drum = np.abs(U @ d) * np.sqrt(v2)[:, None] / robot.drum_radius  # drum speeds at the end [rad/s]
    with np.errstate(invalid="ignore"):
        hit = np.abs(drum - robot.speed_max) <= _ACTIVE_RTOL * robot.speed_max
    return np.where(hit, ACTIVE_SPEED_MAX, 0)


def _empty_optimum(N, m) -> dict:
    return {
        "value": np.full(N, np.nan),
        "tension": np.full((N, m), np.nan),
        "torque": np.full((N, m), np.nan),
        "active": np.zeros((N, m), dtype=int),
    }


def _solve_direction(robot, geo, line, d, O, idx, sign, model, solver, out_acc, out_spd, status):
    """Acceleration LP then speed LP for the points ``idx``; fills the output dicts."""
    m = robot.m
    sub = _Geometry(geo.U[idx], geo.lengths[idx], geo.St[idx], geo.R, geo.rw)
    if model == "full":
        lp = _full_accel_lp(robot, sub, d, O, sign)
    else:
        sub_line = _subset_line(line, idx)
        lp = _simplified_accel_lp(robot, sub_line, sub, O, sign)
    sol = solve(lp, solver)
    ok = sol.status == STATUS_OPTIMAL
    bad = ~ok
    status[idx[bad & (sol.status == STATUS_INFEASIBLE)]] = "infeasible"
    status[idx[bad & (sol.status != STATUS_INFEASIBLE)]] = "error"
    if not ok.any():
        return idx[:0]
    okidx = idx[ok]
    if model == "full":
        tension = sol.x[ok]
        accel = sign * sol.objective[ok] + robot.gravity @ d
    else:
        tension = sol.x[ok, 1 : 1 + m]
        accel = sol.x[ok, 0]
    sub_ok = _Geometry(geo.U[okidx], geo.lengths[okidx], geo.St[okidx], geo.R, geo.rw)
    torque = _torques_full(robot, sub_ok, d, tension, accel, np.zeros(len(okidx)))
    out_acc["value"][okidx] = accel
    out_acc["tension"][okidx] = tension
    out_acc["torque"][okidx] = torque
    out_acc["active"][okidx] = _active(robot, tension, torque)

    # the speed range of that acceleration
    if model == "full":
        lp2 = _full_speed_lp(robot, sub_ok, d, O, accel)
    else:
        lp2 = _simplified_speed_lp(robot, _subset_line(line, okidx), sub_ok, O, accel)
    sol2 = solve(lp2, solver)
    # The acceleration sits on a vertex of the first LP; rounding can leave the second LP a hair
    # infeasible. Those are solved with the acceleration pulled inwards by delta and 2 delta
    # (delta = 1e-12 relative): v^2_max(a) is piecewise linear and concave in a, so on one piece
    # 2 v^2(a - delta) - v^2(a - 2 delta) is its value at a itself. Without the extrapolation the
    # square root would turn an O(delta) error of a zero speed range into O(sqrt(delta)).
    retry = sol2.status == STATUS_INFEASIBLE
    if retry.any():
        sol2 = _retry_speed_lp(robot, sub_ok, line, okidx, d, O, accel, sign, retry, model, solver, sol2)
    unb = sol2.status == STATUS_UNBOUNDED
    opt = sol2.status == STATUS_OPTIMAL
    status[okidx[~(unb | opt)]] = "error"
    out_spd["value"][okidx[unb]] = np.inf
    if opt.any():
        v2 = np.maximum(sol2.x[opt, 0], 0.0)
        t2 = sol2.x[opt, 1 : 1 + m]
        oi = okidx[opt]
        sub2 = _Geometry(geo.U[oi], geo.lengths[oi], geo.St[oi], geo.R, geo.rw)
        c2 = _torques_full(robot, sub2, d, t2, accel[opt], v2)
        out_spd["value"][oi] = np.sqrt(v2)
        out_spd["tension"][oi] = t2
        out_spd["torque"][oi] = c2
        out_spd["active"][oi] = _active(robot, t2, c2) | _speed_active(robot, sub2.U, d, v2)
    return okidx[unb]


def _retry_speed_lp(robot, sub_ok, line, okidx, d, O, accel, sign, retry, model, solver, sol2):
    """Re-solve the speed LPs flagged ``retry`` at two nudged accelerations and extrapolate."""
    geo_r = _subset_geo(sub_ok, retry)
    delta = 1e-12 * np.maximum(np.abs(accel[retry]), 1.0)
    sols = []
    for k in (1.0, 2.0):
        a_k = accel[retry] - sign * k * delta
        if model == "full":
            lp = _full_speed_lp(robot, geo_r, d, O, a_k)
        else:
            lp = _simplified_speed_lp(robot, _subset_line(line, okidx[retry]), geo_r, O, a_k)
        sols.append(solve(lp, solver))
    one, two = sols
    st = sol2.status.copy()
    x = sol2.x.copy()
    obj = sol2.objective.copy()
    st[retry], x[retry], obj[retry] = one.status, one.x, one.objective
    both = (one.status == STATUS_OPTIMAL) & (two.status == STATUS_OPTIMAL)
    if both.any():
        rows = np.flatnonzero(retry)[both]
        x[rows, 0] = np.maximum(2.0 * one.x[both, 0] - two.x[both, 0], 0.0)
        obj[rows] = x[rows, 0]
    return type(sol2)(st, x, obj)


def _subset_geo(geo: _Geometry, sel) -> _Geometry:
    return _Geometry(geo.U[sel], geo.lengths[sel], geo.St[sel], geo.R, geo.rw)


def _subset_line(line, idx):
    from dataclasses import replace

    return replace(
        line,
        velocity_ratios=line.velocity_ratios[idx],
        velocity_ratio_derivatives=line.velocity_ratio_derivatives[idx],
        reduced_mass=line.reduced_mass[idx],
        reduced_mass_derivative=line.reduced_mass_derivative[idx],
        unit_vectors=line.unit_vectors[idx],
        lengths=line.lengths[idx],
        moment_arms=None if line.moment_arms is None else line.moment_arms[idx],
    )


def guaranteed_acceleration(
    robot: Robot, positions, direction, *, orientation=None, model: str = "full", solver: str | None = None, s=None
) -> GuaranteedAcceleration:
    r"""Maximum guaranteed acceleration and deceleration with their speed ranges.

    Parameters
    ----------
    robot : Robot
    positions : array_like, shape (N, d) or (d,)
        Centre-of-mass positions [m].
    direction : array_like, shape (d,)
        Direction of motion ``d`` (normalised here); the platform translates along it without
        rotating.
    orientation : array_like, optional
        Fixed orientation of a rigid platform: angle [rad] (plane) or rotation vector [rad]
        (space); the reference orientation by default.
    model : {'full', 'simplified'}
        Which procedure of sec. 3.4 builds the LPs (module docstring).
    solver : {'reference', 'fast'}, optional
        LP backend (:mod:`cdpr.solvers`).
    s : array_like, shape (N,), optional
        Arc lengths to store with the result [m]; the projection on ``d`` from the first point by
        default.

    Returns
    -------
    GuaranteedAcceleration
        Never raises on an infeasible point: each point has a status.
    """
    robot.require_frictionless("the guaranteed-acceleration index")
    if model not in MODELS:
        raise ValueError(f"model: expected one of {', '.join(MODELS)}, got {model!r}")
    P = np.atleast_2d(np.asarray(positions, dtype=float))
    if P.shape[1] != robot.d:
        raise ValueError(f"positions: expected {robot.d} coordinates per point [m], got {P.shape[1]}")
    d, O = direction_frame(direction)
    if d.size != robot.d:
        raise ValueError(f"direction: expected {robot.d} components, got {d.size}")
    R = _rotation(robot, orientation)
    N, m = P.shape[0], robot.m
    geo = _geometry(robot, P, R)
    status = _point_status(robot, P, orientation)
    line = line_model(robot, P, d, orientation) if model == "simplified" else None
    outs = {k: _empty_optimum(N, m) for k in ("accel", "decel", "accel_speed", "decel_speed")}
    idx = np.flatnonzero(status == "ok")
    unbounded = []
    if idx.size:
        for sign, a_key, s_key in ((1.0, "accel", "accel_speed"), (-1.0, "decel", "decel_speed")):
            unbounded.append(
                _solve_direction(robot, geo, line, d, O, idx, sign, model, solver, outs[a_key], outs[s_key], status)
            )
    for u in unbounded:
        status[u[status[u] == "ok"]] = "unbounded"
    if s is None:
        s = (P - P[0]) @ d
    return GuaranteedAcceleration(
        robot=robot,
        positions=P,
        s=np.asarray(s, dtype=float),
        direction=d,
        model=model,
        status=status.astype(str),
        orientation=None if orientation is None else np.asarray(orientation, float),
        solver=solver or DEFAULT_SOLVER,
        **{k: Optimum(**v) for k, v in outs.items()},
    )


def index_along_path(
    robot: Robot, start, end, points: int, *, orientation=None, model: str = "full", solver: str | None = None
) -> GuaranteedAcceleration:
    """The index at ``points`` equally spaced points of the segment from ``start`` to ``end``.

    The direction of motion is ``end - start``; ``s`` is the arc length from ``start`` [m].
    """
    start = np.asarray(start, dtype=float).reshape(-1)
    end = np.asarray(end, dtype=float).reshape(-1)
    if points < 2:
        raise ValueError(f"points: need at least 2, got {points}")
    length = float(np.linalg.norm(end - start))
    if length == 0:
        raise ValueError("end: coincides with start; a path needs a length > 0 m")
    s = np.linspace(0.0, length, points)
    P = start + np.outer(s / length, end - start)
    return guaranteed_acceleration(robot, P, end - start, orientation=orientation, model=model, solver=solver, s=s)
