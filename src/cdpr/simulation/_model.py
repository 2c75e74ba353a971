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

The model is evaluated thousands of times a run, so the evaluation is lean: the robot's constants
(anchors, attachments, drum radii and inertias, the mass matrix of a point or planar body, gravity)
are read once (:class:`_Constants`), the geometry of a state (``J``, ``b``, the cable lengths,
the mass matrix and gyroscopic term) is computed in one pass straight from the state vector (the
rotation of a spatial body from its quaternion) and memoised on ``y`` for the event functions,
and the last few evaluations are memoised. A torque signal with a ``prefetch(times)`` method (the
feed-forward input of :func:`cdpr.simulation.verify_law`, whose every value is an inverse
dynamics) is asked for all the stage times of a Runge-Kutta step at once (:meth:`MachineModel.prefetch`),
so the inverse dynamics is batched; the values are the same as one at a time.
:func:`reference` switches back to the straightforward evaluation through :mod:`cdpr.kinematics`
and :mod:`cdpr.dynamics` (for the tests that compare the two).
"""

from __future__ import annotations

import contextlib
import math

import numpy as np

from .. import dynamics as _dyn
from .. import kinematics as _kin
from ..robot import Robot
from ._state import pose_rate, unpack

__all__ = ["MachineModel", "ModelAbort", "frame_margin", "singular_margin", "reference"]

#: How many evaluations :class:`MachineModel` memoises (the events of a step are evaluated at the
#: step's end after the dense output's extra stages).
_MEMO = 8
_REFERENCE = [False]


@contextlib.contextmanager
def reference():
    """Evaluate new models the straightforward way inside the block (:mod:`cdpr.kinematics` and
    :mod:`cdpr.dynamics` at every call, no batched torques): the reference the lean evaluation
    is tested against."""
    _REFERENCE.append(True)
    try:
        yield
    finally:
        _REFERENCE.pop()


class _Constants:
    """What the evaluation reads from the robot, once per run."""

    def __init__(self, robot: Robot):
        self.d, self.n, self.m = robot.d, robot.n, robot.m
        self.rigid = robot.is_rigid
        self.spatial = robot.is_rigid and robot.d == 3
        self.anchors = np.array(robot.anchors, dtype=float)
        self.attachments = np.array(robot.attachments, dtype=float)
        self.r = np.array(robot.drum_radius, dtype=float)
        self.I = np.array(robot.drum_inertia, dtype=float)
        self.D = self.I / self.r**2
        self.Dcol = self.D[:, None]
        self.gravity = _dyn.gravity_wrench(robot)
        self.inertia = np.array(robot.inertia, dtype=float) if robot.is_rigid else None
        # the mass matrix of a point or planar body does not depend on the pose
        self.M = _dyn.mass_matrix(robot, _kin.default_pose(robot, np.zeros(robot.d)))
        self.frame_min = np.array(robot.frame_min, dtype=float)
        self.frame_max = np.array(robot.frame_max, dtype=float)
        self.frame_tol = _kin.frame_tolerance(robot)
        # a planar point platform without friction: the whole model in plain floats
        self.plain = not robot.is_rigid and not robot.has_friction and robot.d == 2
        if self.plain:
            self.lists = (self.anchors.tolist(), self.r.tolist(), self.I.tolist(), self.D.tolist(),
                          float(robot.mass), self.gravity.tolist())
            self.zeros = np.zeros(self.m)
            self.zeros.flags.writeable = False

    def point_dynamics(self, y: np.ndarray, c: np.ndarray):
        """``(twist, acceleration, tension, friction, drum_speed)`` of a planar point platform
        without friction, in plain floats: ``(m I + sum_i D_i u_i u_i^T) a = sum_i u_i (c_i / r_i
        + D_i b_i) + m g`` (``J_i = -u_i^T``, ``b_i = (|v|^2 - (u_i . v)^2) / l_i``) solved by
        Cramer's rule, then the drum equation; the formulas of
        :func:`cdpr.dynamics.platform_acceleration` and :func:`cdpr.dynamics.tensions_from_torques`."""
        anchors, r, I, D, mass, g = self.lists
        px, py, vx, vy = y.tolist()
        vv = vx * vx + vy * vy
        a00 = a11 = mass
        a01 = 0.0
        f0, f1 = g  # the gravity wrench m g
        geo = []
        for (ax, ay), ci, ri, Di in zip(anchors, c.tolist(), r, D):
            lx, ly = ax - px, ay - py
            length = math.sqrt(lx * lx + ly * ly)
            ux, uy = lx / length, ly / length
            uv = ux * vx + uy * vy
            b = (vv - uv * uv) / length
            geo.append((ux, uy, uv, b))
            f = ci / ri + Di * b
            f0 += ux * f
            f1 += uy * f
            a00 += Di * ux * ux
            a01 += Di * ux * uy
            a11 += Di * uy * uy
        det = a00 * a11 - a01 * a01
        acc0, acc1 = (f0 * a11 - a01 * f1) / det, (a00 * f1 - a01 * f0) / det
        tension, omega = [], []
        for (ux, uy, uv, b), ci, ri, Ii in zip(geo, c.tolist(), r, I):
            alpha = (ux * acc0 + uy * acc1 - b) / ri
            tension.append((ci - Ii * alpha) / ri)
            omega.append(uv / ri)
        return y[2:4], np.array([acc0, acc1]), np.array(tension), self.zeros, np.array(omega)

    def geometry(self, y: np.ndarray):
        """``(twist, J, b, lengths, M, h)`` of the state ``y``: the Jacobian (m, n), the
        centripetal term (m,), cable lengths (m,), mass matrix (n, n), gyroscopic term (n,); the
        formulas of :func:`cdpr.kinematics.jacobian`, :func:`~cdpr.kinematics.centripetal_term`,
        :func:`cdpr.dynamics.mass_matrix` and :func:`~cdpr.dynamics.gyroscopic_term`."""
        d = self.d
        p = y[:d]
        if not self.rigid:
            v = y[d:2 * d]
            L = self.anchors - p
            lengths = np.sqrt(np.einsum("ij,ij->i", L, L))
            U = L / lengths[:, None]
            along = U @ v
            b = (v @ v - along**2) / lengths
            return v, -U, b, lengths, self.M, None
        if not self.spatial:
            phi, v, w = y[2], y[3:5], y[5]
            c, s = math.cos(phi), math.sin(phi)
            B = self.attachments
            rw = np.column_stack([c * B[:, 0] - s * B[:, 1], s * B[:, 0] + c * B[:, 1]])
            L = self.anchors - p - rw
            lengths = np.sqrt(np.einsum("ij,ij->i", L, L))
            U = L / lengths[:, None]
            J = np.empty((self.m, 3))
            J[:, :2] = -U
            J[:, 2] = -(rw[:, 0] * U[:, 1] - rw[:, 1] * U[:, 0])
            wr = w * np.column_stack([-rw[:, 1], rw[:, 0]])  # omega x r
            vp = v + wr
            along = np.einsum("ij,ij->i", U, vp)
            # omega x (omega x r) = -w^2 r in the plane
            normal = w * w * np.einsum("ij,ij->i", U, rw)
            b = (np.einsum("ij,ij->i", vp, vp) - along**2) / lengths + normal
            return y[3:6], J, b, lengths, self.M, None
        q = y[3:7] / math.sqrt(float(y[3:7] @ y[3:7]))
        x, yy, z, w0 = q
        R = np.array([
            [1 - 2 * (yy * yy + z * z), 2 * (x * yy - z * w0), 2 * (x * z + yy * w0)],
            [2 * (x * yy + z * w0), 1 - 2 * (x * x + z * z), 2 * (yy * z - x * w0)],
            [2 * (x * z - yy * w0), 2 * (yy * z + x * w0), 1 - 2 * (x * x + yy * yy)],
        ])
        v, w = y[7:10], y[10:13]
        rw = self.attachments @ R.T
        L = self.anchors - p - rw
        lengths = np.sqrt(np.einsum("ij,ij->i", L, L))
        U = L / lengths[:, None]
        J = np.empty((self.m, 6))
        J[:, :3] = -U
        J[:, 3:] = -_cross_rows(rw, U)
        wr = _cross_rows(w, rw)
        vp = v + wr
        along = np.einsum("ij,ij->i", U, vp)
        normal = -np.einsum("ij,ij->i", U, _cross_rows(w, wr))
        b = (np.einsum("ij,ij->i", vp, vp) - along**2) / lengths + normal
        M = self.M.copy()
        Iw = R @ self.inertia @ R.T
        M[3:, 3:] = Iw
        h = np.zeros(6)
        h[3:] = _cross_rows(w, Iw @ w)
        return y[7:13], J, b, lengths, M, h


def _solve(A, rhs):
    """``np.linalg.solve(A, rhs)`` for one small system, through LAPACK's ``gesv`` directly (the
    routine numpy calls, the same bits, without numpy's per-call checks)."""
    from scipy.linalg.lapack import dgesv

    _, _, x, info = dgesv(A, rhs)
    if info > 0:
        raise np.linalg.LinAlgError("Singular matrix")
    return x


def _cross_rows(a, b):
    """Row-wise cross product of (k, 3) arrays (either may be one vector of shape (3,))."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


class ModelAbort(Exception):
    """Non-finite dynamics inside the integration: ends the run with status 'failed'."""


class MachineModel:
    """Right-hand side and event quantities of the machine under a torque signal.

    Parameters
    ----------
    robot : Robot
    torque : callable
        ``torque(t) -> (m,)`` motor torques [N m]; one with a method ``prefetch(times)`` is told
        the times it is about to be asked for (:meth:`prefetch`).
    """

    def __init__(self, robot: Robot, torque):
        self.robot = robot
        self.torque = torque
        self.reference = _REFERENCE[-1]
        self.const = _Constants(robot)
        self._memo: dict = {}
        self._geo: dict = {}
        self._window = (-np.inf, np.inf)
        m = robot.m
        self.friction = robot.has_friction
        #: Coulomb direction of each drum's friction (+1, -1; 0: no Coulomb term) and stuck drums.
        self.sign = np.zeros(m)
        self.stuck = np.zeros(m, dtype=bool)
        fetch = getattr(torque, "prefetch", None)
        #: Whether the torque signal takes :meth:`prefetch` (the integrator then batches its stages).
        self.batched = callable(fetch) and not self.reference

    def set_friction_state(self, sign, stuck) -> None:
        """Set the drums' Coulomb directions (shape (m,), +1/-1/0) and stuck drums (bool, (m,))."""
        self.sign = np.array(sign, dtype=float)
        self.stuck = np.array(stuck, dtype=bool)
        self._memo.clear()

    @property
    def window(self) -> tuple[float, float]:
        """The times ``(lo, hi)`` [s] the torque signal is read inside (clamped to them)."""
        return self._window

    def set_window(self, lo: float = -np.inf, hi: float = np.inf) -> None:
        """Read the torque inside ``[lo, hi]`` from now on (and forget the memoised values)."""
        self._window = (lo, hi)
        self._memo.clear()

    def prefetch(self, times, clamp: bool = True) -> None:
        """Tell the torque signal the times [s] it will be asked for next (clamped to the window
        unless ``clamp`` is False), so that it computes them together; nothing for a signal
        without ``prefetch``."""
        if not self.batched:
            return
        if clamp:
            lo, hi = self._window
            times = [min(max(float(t), lo), hi) for t in times]
        self.torque.prefetch(times)

    def geometry(self, y: np.ndarray):
        """:meth:`_Constants.geometry` of ``y``, memoised on the last few states."""
        key = y.tobytes()
        geo = self._geo.get(key)
        if geo is None:
            if len(self._geo) >= _MEMO:
                self._geo.clear()
            geo = self._geo[key] = self.const.geometry(y)
        return geo

    def dynamics(self, t: float, y: np.ndarray):
        """``(twist, torque, acceleration, tension, friction, drum_speed)`` at ``(t, y)``, memoised
        (:meth:`eval` without the pose)."""
        key = (float(t), y.tobytes())
        val = self._memo.get(key)
        if val is not None:
            return val
        if self.reference:
            val = self._reference(t, y)[1:]
        else:
            lo, hi = self._window
            c = np.asarray(self.torque(min(max(float(t), lo), hi)), dtype=float).reshape(-1)
            k = self.const
            plain = k.plain
            if plain:
                try:
                    twist, a, tension, friction, omega = k.point_dynamics(y, c)
                except ZeroDivisionError:  # on an anchor: the arrays' NaN, as the reference
                    plain = False
            if not plain:
                twist, J, b, _, M, h = self.geometry(y)
            if plain:
                pass
            elif not self.friction:
                JT = J.T
                A = M + JT @ (k.Dcol * J)
                rhs = -(JT @ (c / k.r)) - JT @ (k.D * b)
                if h is not None:  # the gyroscopic term, in the order of the reference
                    rhs = rhs - h
                a = _solve(A, rhs + k.gravity)
                alpha = -(J @ a + b) / k.r
                tension = (c - k.I * alpha) / k.r
                friction = np.zeros(k.m)
                omega = -(J @ twist) / k.r
            else:
                a, alpha, tension, friction, omega = self._with_friction(twist, c, J, b, M, h)
            if not (np.isfinite(a).all() and np.isfinite(tension).all()):
                raise ModelAbort(f"non-finite dynamics at t = {t:.9g} s")
            val = (twist, c, a, tension, friction, omega)
        if len(self._memo) >= _MEMO:
            self._memo.clear()
        self._memo[key] = val
        return val

    def eval(self, t: float, y: np.ndarray):
        """``(pose, twist, torque, acceleration, tension, friction, drum_speed)`` at time ``t``
        and state ``y``; ``friction`` is the friction torque in each drum equation [N m] (the
        static one of a stuck drum), ``drum_speed`` ``omega = -J twist / r`` [rad/s]."""
        return (unpack(self.robot, y)[0], *self.dynamics(t, y))

    def _reference(self, t: float, y: np.ndarray):
        """:meth:`eval` the straightforward way, through :mod:`cdpr.kinematics` and
        :mod:`cdpr.dynamics` (the reference of the lean evaluation)."""
        robot = self.robot
        pose, twist = unpack(robot, y)
        lo, hi = self._window
        c = np.asarray(self.torque(min(max(float(t), lo), hi)), dtype=float).reshape(-1)
        J = _kin.jacobian(robot, pose)
        b = _kin.centripetal_term(robot, pose, twist)
        r, I = robot.drum_radius, robot.drum_inertia
        D = I / r**2
        M = _dyn.mass_matrix(robot, pose)
        if not self.friction:
            A = M + J.T @ (D[:, None] * J)
            rhs = -J.T @ (c / r) - J.T @ (D * b) - _dyn.gyroscopic_term(robot, pose, twist) + _dyn.gravity_wrench(robot)
            a = np.linalg.solve(A, rhs)
            alpha = -(J @ a + b) / r
            tension = (c - I * alpha) / r
            friction = np.zeros(robot.m)
            omega = -(J @ twist) / r
        else:
            a, alpha, tension, friction, omega = self._with_friction(twist, c, J, b, M, _dyn.gyroscopic_term(robot, pose, twist))
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(tension))):
            raise ModelAbort(f"non-finite dynamics at t = {t:.9g} s")
        return pose, twist, c, a, tension, friction, omega

    def _with_friction(self, twist, c, J, b, M, h):
        """The dynamics with the drums' friction in the current friction state (``h``: the
        gyroscopic term, None where it is zero)."""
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
        A = M + JF.T @ (D[F][:, None] * JF)
        rhs = -JF.T @ (ce[F] / r[F]) - JF.T @ (D[F] * b[F])
        if h is not None:
            rhs = rhs - h
        rhs = rhs + self.const.gravity
        n, k = A.shape[0], int(K.sum())
        if k == 0:
            a = np.linalg.solve(A, rhs) if self.reference else _solve(A, rhs)
            tension_K = np.zeros(0)
        else:
            JK = J[K]
            kkt = np.zeros((n + k, n + k))
            kkt[:n, :n], kkt[:n, n:], kkt[n:, :n] = A, JK.T, JK
            sol = (np.linalg.solve if self.reference else _solve)(kkt, np.concatenate([rhs, -b[K]]))
            a, tension_K = sol[:n], sol[n:]
        alpha = -(J @ a + b) / r
        alpha[K] = 0.0
        tension = (ce - I * alpha) / r
        tension[K] = tension_K
        fric[K] = c[K] - r[K] * tension_K  # the static friction that holds the drum
        return a, alpha, tension, fric, omega

    def tension(self, t: float, y: np.ndarray, i: int) -> float:
        """Tension of cable ``i`` [N] at ``(t, y)``."""
        return float(self.dynamics(t, y)[3][i])

    def rhs(self, t, y):
        """``dy/dt`` for :func:`scipy.integrate.solve_ivp`."""
        twist, c, a, tension, _, _ = self.dynamics(t, y)
        if self.const.spatial:
            return np.concatenate([pose_rate(self.robot, y, twist), a])
        return np.concatenate([twist, a])

    def tension_after(self, t: float, y: np.ndarray, i: int) -> float:
        """Tension of cable ``i`` a short step after ``t``, by one explicit step (only its sign
        against a limit is used: which way a direction-0 event crossed)."""
        f = self.rhs(t, y)
        h = 1e-7 * max(1.0, abs(t))
        return self.tension(t + h, y + h * f, i)

    def frame_margin(self, y: np.ndarray) -> float:
        """:func:`frame_margin` of the state ``y`` (its position is its first ``d`` entries)."""
        if self.reference:
            return frame_margin(self.robot, unpack(self.robot, y)[0])
        k = self.const
        p = y[: k.d]
        return float(min(np.min(p - k.frame_min), np.min(k.frame_max - p))) + k.frame_tol

    def singular_margin(self, y: np.ndarray) -> float:
        """:func:`singular_margin` of the state ``y``, from its memoised geometry (the singular
        values of ``J = -S^T`` are those of ``S``)."""
        if self.reference:
            return singular_margin(self.robot, unpack(self.robot, y)[0])
        _, J, _, lengths, _, _ = self.geometry(y)
        tol = self.const.frame_tol
        len_margin = (float(np.min(lengths)) - tol) / (tol * 1e9)
        if len_margin <= 0:
            return len_margin
        sv = np.linalg.svd(J, compute_uv=False)
        return min(len_margin, float(sv[-1] / max(sv[0], 1e-300)) - 1e-10)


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
    val = model.dynamics(t, y)
    if model.stuck[i]:
        return float(model.robot.friction_coulomb[i] - abs(val[4][i]))
    return float(model.sign[i] * val[5][i])
