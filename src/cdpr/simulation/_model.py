r"""The equations the forward simulation integrates, and the margins its events watch.

:class:`MachineModel` evaluates the full model of platform and drums with rigid massless cables
(:func:`cdpr.dynamics.platform_acceleration` and :func:`cdpr.dynamics.tensions_from_torques`,
sharing ``J`` and ``b``) at a state, memoised on ``(t, y)``: :func:`scipy.integrate.solve_ivp`
evaluates every event function separately at the same point, and each needs the dynamics.
The torque signal is read inside a time window (:meth:`MachineModel.set_window`), so that between
two breakpoints of a piecewise input the integrator sees one side of each jump only.

Friction in the drive trains (``robot.friction_coulomb``, ``robot.friction_viscous``) enters the
drum equation ``I alpha = c - r tau - f_v omega - f_c sign(omega)``. The Coulomb term is set by a
*friction state* per drum that stays fixed while the integrator runs (so the right-hand side is
smooth) and is changed only at events: a drum slipping one way (``sign`` +1 or -1), or stuck
(``stuck``). A stuck drum with a rigid cable holds the cable length: ``alpha_i = 0``, i.e. the
constraint ``J_i a + b_i = 0`` on the platform, whose multiplier is the cable's tension; the drum's
static friction torque is then ``c_i - r_i tau_i`` and must stay inside ``[-f_c, f_c]``.
"""

from __future__ import annotations

import numpy as np

from .. import dynamics as _dyn
from .. import kinematics as _kin
from ..robot import Robot
from ._state import pose_rate, unpack

__all__ = ["MachineModel", "ModelAbort", "frame_margin", "singular_margin"]


class ModelAbort(Exception):
    """Non-finite dynamics inside the integration: ends the run with status 'failed'."""


class MachineModel:
    """Right-hand side and event quantities of the machine under a torque signal.

    Parameters
    ----------
    robot : Robot
    torque : callable
        ``torque(t) -> (m,)`` motor torques [N m].
    """

    def __init__(self, robot: Robot, torque):
        self.robot = robot
        self.torque = torque
        self._key = None
        self._val = None
        self._window = (-np.inf, np.inf)
        m = robot.m
        self.friction = robot.has_friction
        #: Coulomb direction of each drum's friction (+1, -1; 0: no Coulomb term) and stuck drums.
        self.sign = np.zeros(m)
        self.stuck = np.zeros(m, dtype=bool)

    def set_friction_state(self, sign, stuck) -> None:
        """Set the drums' Coulomb directions (shape (m,), +1/-1/0) and stuck drums (bool, (m,))."""
        self.sign = np.array(sign, dtype=float)
        self.stuck = np.array(stuck, dtype=bool)
        self._key = None

    @property
    def window(self) -> tuple[float, float]:
        """The times ``(lo, hi)`` [s] the torque signal is read inside (clamped to them)."""
        return self._window

    def set_window(self, lo: float = -np.inf, hi: float = np.inf) -> None:
        """Read the torque inside ``[lo, hi]`` from now on (and forget the memoised value)."""
        self._window = (lo, hi)
        self._key = None

    def eval(self, t: float, y: np.ndarray):
        """``(pose, twist, torque, acceleration, tension, friction, drum_speed)`` at time ``t``
        and state ``y``; ``friction`` is the friction torque in each drum equation [N m] (the
        static one of a stuck drum), ``drum_speed`` ``omega = -J twist / r`` [rad/s]."""
        key = (float(t), y.tobytes())
        if key == self._key:
            return self._val
        robot = self.robot
        pose, twist = unpack(robot, y)
        lo, hi = self._window
        c = np.asarray(self.torque(min(max(float(t), lo), hi)), dtype=float).reshape(-1)
        J = _kin.jacobian(robot, pose)
        b = _kin.centripetal_term(robot, pose, twist)
        r, I = robot.drum_radius, robot.drum_inertia
        D = I / r**2
        if not self.friction:
            A = _dyn.mass_matrix(robot, pose) + J.T @ (D[:, None] * J)
            rhs = -J.T @ (c / r) - J.T @ (D * b) - _dyn.gyroscopic_term(robot, pose, twist) + _dyn.gravity_wrench(robot)
            a = np.linalg.solve(A, rhs)
            alpha = -(J @ a + b) / r
            tension = (c - I * alpha) / r
            friction = np.zeros(robot.m)
            omega = -(J @ twist) / r
        else:
            a, alpha, tension, friction, omega = self._with_friction(pose, twist, c, J, b)
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(tension))):
            raise ModelAbort(f"non-finite dynamics at t = {t:.9g} s")
        self._key, self._val = key, (pose, twist, c, a, tension, friction, omega)
        return self._val

    def _with_friction(self, pose, twist, c, J, b):
        """The dynamics with the drums' friction in the current friction state."""
        robot = self.robot
        r, I = robot.drum_radius, robot.drum_inertia
        D = I / r**2
        omega = -(J @ twist) / r
        K = self.stuck
        F = ~K
        fric = robot.friction_viscous * omega + robot.friction_coulomb * self.sign
        fric[K] = 0.0
        ce = c - fric
        JF = J[F]
        A = _dyn.mass_matrix(robot, pose) + JF.T @ (D[F][:, None] * JF)
        rhs = (-JF.T @ (ce[F] / r[F]) - JF.T @ (D[F] * b[F]) - _dyn.gyroscopic_term(robot, pose, twist)
               + _dyn.gravity_wrench(robot))
        n, k = A.shape[0], int(K.sum())
        if k == 0:
            a = np.linalg.solve(A, rhs)
            tension_K = np.zeros(0)
        else:
            JK = J[K]
            kkt = np.zeros((n + k, n + k))
            kkt[:n, :n], kkt[:n, n:], kkt[n:, :n] = A, JK.T, JK
            sol = np.linalg.solve(kkt, np.concatenate([rhs, -b[K]]))
            a, tension_K = sol[:n], sol[n:]
        alpha = -(J @ a + b) / r
        alpha[K] = 0.0
        tension = (ce - I * alpha) / r
        tension[K] = tension_K
        fric[K] = c[K] - r[K] * tension_K  # the static friction that holds the drum
        return a, alpha, tension, fric, omega

    def tension(self, t: float, y: np.ndarray, i: int) -> float:
        """Tension of cable ``i`` [N] at ``(t, y)``."""
        return float(self.eval(t, y)[4][i])

    def rhs(self, t, y):
        """``dy/dt`` for :func:`scipy.integrate.solve_ivp`."""
        pose, twist, c, a, tension, _, _ = self.eval(t, y)
        return np.concatenate([pose_rate(self.robot, y, twist), a])

    def tension_after(self, t: float, y: np.ndarray, i: int) -> float:
        """Tension of cable ``i`` a short step after ``t``, by one explicit step (only its sign
        against a limit is used: which way a direction-0 event crossed)."""
        f = self.rhs(t, y)
        h = 1e-7 * max(1.0, abs(t))
        return self.tension(t + h, y + h * f, i)


def frame_margin(robot: Robot, pose) -> float:
    """Positive while the centre of mass is inside the frame, with the tolerance of
    :func:`cdpr.kinematics.in_frame` (so the event and ``pose_status`` agree) [m]."""
    p = np.asarray(pose)[: robot.d]
    return float(np.min(np.concatenate([p - robot.frame_min, robot.frame_max - p]))) + _kin.frame_tolerance(robot)


def singular_margin(robot: Robot, pose) -> float:
    """Positive while the pose is regular, in the sense of :func:`cdpr.kinematics.pose_status`."""
    L = _kin.cable_vectors(robot, pose)
    lengths = np.linalg.norm(L, axis=1)
    # a zero cable length as kinematics.pose_status sees it: below frame_tolerance
    tol = _kin.frame_tolerance(robot)
    len_margin = (float(np.min(lengths)) - tol) / (tol * 1e9)
    if len_margin <= 0:
        return len_margin
    sv = np.linalg.svd(_kin.structure_matrix(robot, pose), compute_uv=False)
    return min(len_margin, float(sv[-1] / max(sv[0], 1e-300)) - 1e-10)


def friction_margin(model: MachineModel, t: float, y: np.ndarray, i: int) -> float:
    """Positive while drum ``i`` stays in its friction state: for a slipping drum its speed in
    the slipping direction [rad/s]; for a stuck one how far its static friction torque is inside
    the Coulomb band [N m]. A zero crossing (downwards) is a change of friction state."""
    val = model.eval(t, y)
    if model.stuck[i]:
        return float(model.robot.friction_coulomb[i] - abs(val[5][i]))
    return float(model.sign[i] * val[6][i])
