r"""Inverse dynamics of platform and drums: tensions and motor torques for a given motion.

For each sample (pose, twist, acceleration) the cables must apply the wrench
``w = M a + h - w_g`` (:func:`cdpr.dynamics.required_wrench`), and each motor must then supply
``c_i = r_i tau_i + I_i alpha_i`` (drum equation, eq. 7-8), with the drum angular acceleration
``alpha_i = -l_ddot_i / r_i`` known from the motion, centripetal term included.

Because ``alpha`` is known, the torque limits ``-c_max <= c <= c_max`` are bounds on the tensions,
``(-c_max - I alpha) / r <= tau <= (c_max - I alpha) / r`` (docs/corrections.md; the printed eq. 36-37 of the
thesis mix units). The thesis's method puts them into its null-space LP together with the tension
limits, so its tensions always respect the motors; the other methods see only the tension limits
and their result is checked afterwards (status ``'torque_limit'``). A drum faster than its motor's
speed limit (``robot.speed_max``) is a property of the motion, not of the tensions: status
``'speed_limit'`` whatever the method.

Friction in the drive train (``robot.friction_coulomb`` ``f_c``, ``robot.friction_viscous``
``f_v``) adds ``f_v omega + f_c sign(omega)`` to each motor torque, ``omega`` the drum speed; it is
reported separately (:attr:`InverseDynamicsResult.friction_torque`) and included in ``torque``.
At rest (``omega = 0``) the Coulomb torque can be any value in ``[-f_c, f_c]``: ``friction_torque``
reports 0 there, and the torque limits are required for every value of the band, so both torque
bounds are tightened by ``f_c`` (``|r tau + I alpha| + f_c <= c_max``). With zero friction nothing
changes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics import gravity_wrench
from ..kinematics import pose_geometry, structure_matrices
from ..robot import Robot
from ._core import (
    OBJECTIVES,
    STATUS_OK,
    STATUS_SPEED_LIMIT,
    STATUS_TORQUE_LIMIT,
    as_samples,
    broadcast_samples,
    check_choice,
    limits,
)
from .distribution import TENSION_METHODS, distribute
from .._repr import result_repr

__all__ = ["inverse_dynamics", "InverseDynamicsResult", "torque_tension_bounds", "friction_torques"]

# Torques within this fraction of c_max beyond the limit still count as within it (LP tolerance).
_TORQUE_RTOL = 1e-8
# A drum slower than this [rad/s] is at rest: its Coulomb torque is anywhere in [-f_c, f_c].
REST_SPEED = 1e-12


@dataclass(frozen=True)
class InverseDynamicsResult:
    """Tensions and motor torques along a motion.

    Attributes
    ----------
    tension : ndarray, shape (N, m)
        Cable tensions [N]; NaN where no tensions were found.
    torque : ndarray, shape (N, m)
        Motor torques ``c = r tau + I alpha + friction_torque`` [N m]; NaN where ``tension`` is.
    drum_acceleration : ndarray, shape (N, m)
        Drum angular accelerations ``alpha = -l_ddot / r`` [rad/s^2] (positive reeling in).
    drum_speed : ndarray, shape (N, m)
        Drum angular velocities ``-l_dot / r`` [rad/s] (positive reeling in).
    wrench : ndarray, shape (N, n)
        Wrench the cables must apply, ``M a + h - w_g`` [N, N m].
    status : ndarray of str, shape (N,)
        ``'ok'``; ``'infeasible'`` (no tensions within the limits, and for ``'thesis'`` within
        the torque-derived bounds too); ``'torque_limit'`` (tensions found, but some torque outside
        ``[-torque_max, torque_max]``; methods that ignore the motors); ``'speed_limit'``
        (tensions and torques found, but a drum turns faster than ``speed_max``);
        ``'singular'``.
    method, objective : str
    friction_torque : ndarray, shape (N, m)
        The part of ``torque`` that overcomes friction, ``f_v omega + f_c sign(omega)`` [N m]
        (0 at rest, where the Coulomb torque is anywhere in ``[-f_c, f_c]`` and the limits are
        checked for all of it); zeros for a robot without friction.
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    tension: np.ndarray
    torque: np.ndarray
    drum_acceleration: np.ndarray
    drum_speed: np.ndarray
    wrench: np.ndarray
    status: np.ndarray
    method: str
    objective: str
    friction_torque: np.ndarray | None = None

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the samples with ``status == 'ok'``, shape (N,)."""
        return self.status == STATUS_OK

    def plot(self, time=None, ax=None, quantity: str = "torque", robot=None):
        """Plot torques (or ``quantity='tension'``) per cable; returns the Axes.

        Torques against time are drawn by :func:`cdpr.plotting.plot_torques` (fig. 32 of the
        thesis, with the limits when ``robot`` is given); anything else is a plain line plot.

        Parameters
        ----------
        time : array_like, shape (N,), optional
            Sample times [s]; the sample index when omitted.
        ax : matplotlib Axes, optional
        quantity : {'torque', 'tension'}
        robot : Robot, optional
            For the cable names and the limit lines.
        """
        if quantity not in ("torque", "tension"):
            raise ValueError(f"quantity: expected 'torque' or 'tension', got {quantity!r}")
        if quantity == "torque" and time is not None:
            from ..plotting import plot_torques

            return plot_torques(self, robot=robot, ax=ax, time=time, title=False)
        import matplotlib.pyplot as plt

        data = self.torque if quantity == "torque" else self.tension
        x = np.arange(data.shape[0]) if time is None else np.asarray(time, float)
        if ax is None:
            _, ax = plt.subplots()
        names = robot.cable_names if robot is not None else [str(i + 1) for i in range(data.shape[1])]
        for i in range(data.shape[1]):
            ax.plot(x, data[:, i], label=f"cable {names[i]}")
        ax.set_xlabel("time [s]" if time is not None else "sample")
        ax.set_ylabel("torque [N m]" if quantity == "torque" else "tension [N]")
        ax.legend()
        return ax


def _full_width(robot: Robot, x: np.ndarray) -> np.ndarray:
    """Twists or accelerations of width ``d`` (no rotation) padded to ``n``."""
    return x if x.shape[1] == robot.n else np.concatenate([x, np.zeros((x.shape[0], robot.n - x.shape[1]))], axis=1)


def _motion_terms(robot: Robot, q, v, a):
    r"""Required wrenches, drum accelerations and drum speeds of N samples at once.

    The batched :func:`cdpr.dynamics.required_wrench` (``M a + h - w_g``) and
    :func:`cdpr.dynamics.drum_accelerations` (``alpha = -(J (a, alpha_p) + b) / r``, ``b`` the
    centripetal term of the attachment points' rigid-body motion), and ``beta = S^T twist / r``.

    Returns
    -------
    wrench : ndarray, shape (N, n)
    alpha, beta : ndarray, shape (N, m)
        NaN where a cable has zero length.
    """
    d, n = robot.d, robot.n
    V, A = _full_width(robot, v), _full_width(robot, a)
    with np.errstate(all="ignore"):
        geo = pose_geometry(robot, q, check_rank=False)
        rw, L = geo.attachments, geo.cable_vectors
        S = structure_matrices(robot, q)  # NaN columns at zero lengths (pose_geometry zeroes them)
        lengths = geo.lengths
        U = L / lengths[..., None]
        lin = V[:, None, :d]
        wrench = np.zeros((geo.N, n))
        wrench[:, :d] = robot.mass * A[:, :d]
        if robot.is_rigid:
            w = V[:, d:]
            if d == 2:
                wxr = w[:, :, None] * np.stack([-rw[..., 1], rw[..., 0]], axis=-1)
                wwr = -(w[:, :, None] ** 2) * rw
                wrench[:, 2] = robot.inertia[0, 0] * A[:, 2]
            else:
                wxr = np.cross(w[:, None, :], rw)
                wwr = np.cross(w[:, None, :], wxr)
                R = geo.rotations
                Iw = R @ robot.inertia @ np.swapaxes(R, 1, 2)
                Iww = np.einsum("kij,kj->ki", Iw, w)
                wrench[:, 3:] = np.einsum("kij,kj->ki", Iw, A[:, 3:]) + np.cross(w, Iww)
            vp = lin + wxr
            normal = -np.einsum("kid,kid->ki", U, wwr)
        else:
            vp = np.broadcast_to(lin, L.shape)
            normal = 0.0
        along = np.einsum("kid,kid->ki", U, vp)
        b = (np.einsum("kid,kid->ki", vp, vp) - along**2) / lengths + normal
        l_ddot = -np.einsum("knm,kn->km", S, A) + b
        alpha = -l_ddot / robot.drum_radius
        beta = np.einsum("knm,kn->km", S, V) / robot.drum_radius
    wrench -= gravity_wrench(robot)
    return wrench, alpha, beta


def friction_torques(robot: Robot, drum_speed) -> tuple[np.ndarray, np.ndarray]:
    r"""Friction torques of the drive trains at given drum speeds, and the Coulomb band at rest.

    ``f = f_v omega + f_c sign(omega)`` where the drum turns; at rest (``|omega| <= REST_SPEED``)
    the Coulomb torque is anywhere in ``[-f_c, f_c]``: ``f`` is 0 there and ``band`` is ``f_c``.

    Parameters
    ----------
    robot : Robot
    drum_speed : array_like, shape (N, m)
        Drum angular velocities [rad/s], positive reeling in.

    Returns
    -------
    friction : ndarray, shape (N, m)
        Friction torque the motor must overcome [N m].
    band : ndarray, shape (N, m)
        Half width of the unknown Coulomb torque at rest, 0 where the drum turns [N m].
    """
    omega = np.asarray(drum_speed, dtype=float)
    rest = np.abs(omega) <= REST_SPEED
    fc = np.broadcast_to(robot.friction_coulomb, omega.shape)
    friction = robot.friction_viscous * np.where(rest, 0.0, omega) + np.where(rest, 0.0, fc * np.sign(omega))
    return friction, np.where(rest, fc, 0.0)


def torque_tension_bounds(robot: Robot, drum_acceleration, drum_speed=None) -> tuple[np.ndarray, np.ndarray]:
    r"""Tension bounds implied by the motor torque limits at known drum accelerations (and speeds).

    From ``c = r tau + I alpha + f`` and ``|c| <= c_max``:
    ``(-c_max - I alpha - f) / r <= tau <= (c_max - I alpha - f) / r``, ``f`` the friction torque
    (:func:`friction_torques`; at rest both bounds are tightened by the Coulomb band ``f_c``).

    Parameters
    ----------
    robot : Robot
    drum_acceleration : array_like, shape (N, m)
        Drum angular accelerations [rad/s^2].
    drum_speed : array_like, shape (N, m), optional
        Drum angular velocities [rad/s]; needed for a robot with friction (without it friction
        is left out).

    Returns
    -------
    lower, upper : ndarray, shape (N, m)
        Bounds on the tensions [N].
    """
    alpha = np.asarray(drum_acceleration, dtype=float)
    inertial = robot.drum_inertia * alpha
    if drum_speed is None or not robot.has_friction:
        return (-robot.torque_max - inertial) / robot.drum_radius, (robot.torque_max - inertial) / robot.drum_radius
    friction, band = friction_torques(robot, drum_speed)
    offset = inertial + friction
    return ((-robot.torque_max + band - offset) / robot.drum_radius,
            (robot.torque_max - band - offset) / robot.drum_radius)


def inverse_dynamics(
    robot: Robot,
    poses,
    twists,
    accelerations,
    method: str = "thesis",
    objective: str = "min-sum",
    solver: str | None = None,
) -> InverseDynamicsResult:
    r"""Tensions and motor torques that make the platform follow a motion.

    Parameters
    ----------
    robot : Robot
    poses : array_like, shape (N, n)
        Platform poses [m, rad] (for points ``n = d``).
    twists : array_like, shape (N, n)
        Centre-of-mass velocity [m/s] and angular velocity [rad/s], world frame.
    accelerations : array_like, shape (N, n)
        Centre-of-mass acceleration [m/s^2] and angular acceleration [rad/s^2], world frame.
    method : str
        One of :data:`TENSION_METHODS` (see :func:`distribute_tensions`). ``'thesis'`` (default)
        bounds its null-space LP by the tension limits and by the torque limits corrected for the
        drum inertia; the others use the tension limits only.
    objective : {'min-sum', 'max-sum'}
        For ``'lp'`` and ``'thesis'``: minimise or maximise the sum of the tensions.
    solver : str, optional
        LP backend (see :func:`cdpr.solvers.solve`).

    Returns
    -------
    InverseDynamicsResult
        Shapes (N, m) for tensions [N], torques [N m] and drum accelerations [rad/s^2], a status
        per sample. Infeasible samples are statuses, never exceptions.
    """
    check_choice("method", method, TENSION_METHODS)
    check_choice("objective", objective, OBJECTIVES)
    widths = sorted({robot.n, robot.d})
    N, arr = broadcast_samples(
        poses=as_samples(poses, "poses", "m, rad", widths),
        twists=as_samples(twists, "twists", "m/s, rad/s", widths),
        accelerations=as_samples(accelerations, "accelerations", "m/s^2, rad/s^2", widths),
    )
    q, v, a = (np.array(arr[k]) for k in ("poses", "twists", "accelerations"))
    return _inverse_dynamics(robot, q, v, a, method, objective, solver)


def _inverse_dynamics(robot: Robot, q, v, a, method, objective, solver, hint=None) -> InverseDynamicsResult:
    """:func:`inverse_dynamics` of checked float arrays ``q, v, a`` of shape (N, n) or (N, d), one
    N (no validation: for callers that evaluate one sample at a time, e.g. a feed-forward input).
    ``hint``: a dict kept between calls of one sample each, warm-starting the thesis LP."""
    N = q.shape[0]
    if robot.has_cable_mass:  # heavy cables: the equivalent rigid robot over these poses (cdpr.cable_mass)
        from ..cable_mass import with_cable_mass

        robot = with_cable_mass(robot, q)
    m = robot.m
    # a pose on an anchor has no cable direction; its sample ends as 'singular' and keeps NaN here
    wrench, alpha, beta = _motion_terms(robot, q, v, a)
    finite = np.all(np.isfinite(alpha), axis=1) & np.all(np.isfinite(wrench), axis=1)
    wrench = np.where(finite[:, None], wrench, 0.0)

    lo, hi = limits(robot, N)
    if method == "thesis":
        speed = np.where(finite[:, None], beta, 0.0) if robot.has_friction else None
        c_lo, c_hi = torque_tension_bounds(robot, np.where(finite[:, None], alpha, 0.0), speed)
        lo, hi = np.maximum(lo, c_lo), np.minimum(hi, c_hi)
    result = distribute(robot, q, wrench, lo, hi, method, objective, solver, hint)

    torque = robot.drum_radius * result.tension + robot.drum_inertia * alpha
    status = result.status.copy()
    limit = robot.torque_max * (1.0 + _TORQUE_RTOL)
    if robot.has_friction:
        with np.errstate(invalid="ignore"):
            friction, band = friction_torques(robot, beta)
        torque = torque + friction
        over = np.any(np.abs(torque) + band > limit, axis=1) & (status == STATUS_OK)
    else:
        friction = np.zeros_like(torque)
        over = np.any(np.abs(torque) > limit, axis=1) & (status == STATUS_OK)
    status[over] = STATUS_TORQUE_LIMIT
    with np.errstate(invalid="ignore"):
        fast = np.any(np.abs(beta) > robot.speed_max * (1.0 + _TORQUE_RTOL), axis=1) & (status == STATUS_OK)
    status[fast] = STATUS_SPEED_LIMIT
    wrench = np.where(finite[:, None], wrench, np.nan)
    friction = np.where(np.isfinite(torque), friction, np.nan)
    return InverseDynamicsResult(result.tension, torque, alpha, beta, wrench, status, method, objective, friction)
