r"""Changes of the drums' friction state in a forward run: slip, reversal, stick, breakaway.

A drum with Coulomb friction ``f_c > 0`` is in one of three states, fixed between events: slipping
reeling in (``sign = +1``), slipping paying out (``sign = -1``) or stuck. The integrator watches
:func:`~._model.friction_margin`; where it crosses zero this module decides the next state from
the dynamics at that instant, the other drums' states held:

* a slipping drum reaching zero speed keeps moving the other way if, with the friction now
  opposing that way, its acceleration points that way (a *reversal*); otherwise it sticks, which
  happens exactly when the net torque on it is inside the Coulomb band (the dynamics are affine in
  its friction torque, so no value of the band moves it one way and some value holds it);
* a stuck drum whose static friction torque reaches ``+-f_c`` breaks away in that direction.

A stuck drum holds its cable's length, a constraint on the platform. Stuck drums whose cables'
Jacobian rows are dependent, or more of them than the platform has degrees of freedom, lock the
platform with statically indeterminate tensions, which the rigid-cable model cannot resolve: the
run ends with status ``'stuck'`` there (an elastic model would carry on).
"""

from __future__ import annotations

import numpy as np

from .. import kinematics as _kin
from ._model import MachineModel, ModelAbort
from ._state import unpack

__all__ = ["initial_state", "transition", "Locked"]

# A drum slower than this [rad/s] at the start is at rest.
REST_SPEED = 1e-12


class Locked(Exception):
    """No friction state the rigid-cable model can integrate (the platform is locked)."""


def _lookahead(t: float) -> float:
    return 1e-7 * max(1.0, abs(t))


def _regular(model: MachineModel, y, stuck) -> bool:
    """True when the stuck drums' constraints are independent (fewer than n, full row rank)."""
    k = int(np.sum(stuck))
    if k == 0:
        return True
    robot = model.robot
    if k >= robot.n:
        return False
    pose, _ = unpack(robot, y)
    JK = _kin.jacobian(robot, pose)[stuck]
    sv = np.linalg.svd(JK, compute_uv=False)
    return bool(sv[-1] > 1e-9 * max(sv[0], 1e-300))


def _try(model: MachineModel, t, y, sign, stuck):
    if not _regular(model, y, stuck):
        return None
    model.set_friction_state(sign, stuck)
    try:
        return model.eval(t, y)
    except (ModelAbort, np.linalg.LinAlgError):
        return None


def _settle(model: MachineModel, t, y, sign, stuck, coulomb):
    """Free the stuck drums whose static torque leaves the band, until every state is
    consistent; returns ``(sign, stuck)`` or raises :class:`Locked`."""
    for _ in range(2 * model.robot.m + 2):
        val = _try(model, t, y, sign, stuck)
        if val is None:
            raise Locked(f"stuck drums lock the platform at t = {t:.9g} s")
        static = val[5]
        out = stuck & coulomb & (np.abs(static) > model.robot.friction_coulomb * (1 + 1e-9))
        if not out.any():
            return sign, stuck
        j = int(np.argmax(np.where(out, np.abs(static) - model.robot.friction_coulomb, -np.inf)))
        stuck = stuck.copy()
        sign = sign.copy()
        stuck[j] = False
        sign[j] = np.sign(static[j])
    raise Locked(f"no consistent friction state at t = {t:.9g} s")


def initial_state(model: MachineModel, t0: float, y0):
    """The friction state at the start: drums that turn slip their way; drums at rest slip the way
    the torque sets them moving (read a tiny step ahead when it is exactly balanced), or stick.

    Returns
    -------
    sign : ndarray, shape (m,)
    stuck : ndarray of bool, shape (m,)
    """
    robot = model.robot
    coulomb = robot.friction_coulomb > 0
    m = robot.m
    sign = np.zeros(m)
    stuck = np.zeros(m, dtype=bool)
    val = _try(model, t0, y0, sign, stuck)
    if val is None:
        raise Locked("singular dynamics at the start")
    omega = val[6]
    moving = coulomb & (np.abs(omega) > REST_SPEED)
    sign[moving] = np.sign(omega[moving])
    rest = coulomb & ~moving
    if not rest.any():
        return sign, stuck
    # the way the drums at rest would go with their Coulomb torque left out, a tiny step ahead
    th = t0 + _lookahead(t0)
    val = _try(model, th, y0, sign, stuck)
    alpha = _alpha(model, th, y0)
    trial = sign.copy()
    trial[rest] = np.sign(alpha[rest])
    val = _try(model, th, y0, trial, stuck)
    alpha = _alpha(model, th, y0)
    ok = rest & (alpha * trial > 0)
    sign[ok] = trial[ok]
    stuck = rest & ~ok
    sign[stuck] = 0.0
    return _settle(model, t0, y0, sign, stuck, coulomb)


def _alpha(model: MachineModel, t, y) -> np.ndarray:
    """Drum accelerations [rad/s^2] in the current friction state."""
    robot = model.robot
    pose, twist, c, a, tension, fric, omega = model.eval(t, y)
    # from the kinematics, not the drum equation: a drum may have no inertia
    alpha = -(_kin.jacobian(robot, pose) @ a + _kin.centripetal_term(robot, pose, twist)) / robot.drum_radius
    alpha[model.stuck] = 0.0
    return alpha


def transition(model: MachineModel, t: float, y, i: int):
    """The friction state after drum ``i``'s margin reached zero at ``(t, y)``.

    Returns
    -------
    sign, stuck : ndarray
        The new state (the model is left in it).
    kind : str
        ``'stick'``, ``'reversal'`` or ``'breakaway'``.
    value : float
        The drum's static friction torque [N m] (stick), or its new direction (+1 / -1).
    """
    robot = model.robot
    coulomb = robot.friction_coulomb > 0
    sign, stuck = model.sign.copy(), model.stuck.copy()
    if stuck[i]:
        static = model.eval(t, y)[5][i]
        stuck[i] = False
        sign[i] = np.sign(static) or 1.0
        sign, stuck = _settle(model, t, y, sign, stuck, coulomb)
        model.set_friction_state(sign, stuck)
        return sign, stuck, "breakaway", float(sign[i])
    old = sign[i]
    trial = sign.copy()
    trial[i] = -old
    if _try(model, t, y, trial, stuck) is not None and _alpha(model, t, y)[i] * (-old) > 0:
        sign, stuck = _settle(model, t, y, trial, stuck, coulomb)
        model.set_friction_state(sign, stuck)
        return sign, stuck, "reversal", float(-old)
    sign[i] = 0.0
    stuck[i] = True
    sign, stuck = _settle(model, t, y, sign, stuck, coulomb)
    model.set_friction_state(sign, stuck)
    return sign, stuck, "stick", float(model.eval(t, y)[5][i])
