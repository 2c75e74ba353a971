"""The units of the LP variables and the normalisation of the rows (the scaling paragraph of
:mod:`cdpr.formulation`): the reference path acceleration and squared speed from the sample
(medians of per-point candidates), the tension and torque units (powers of two), and
:func:`_finish`, which gives a model's rows over the scaled variables ``z~ = z / scale``.
"""

from __future__ import annotations

import numpy as np

from .._reduce import max_abs_last
from ..robot import Robot
from .rows import U, X, _normalise
from .terms import _Terms


def _scale_points(robot: Robot, t: _Terms) -> tuple[np.ndarray, np.ndarray]:
    """Per-point candidates of ``u_ref`` and ``x_ref`` (:func:`_scale`): the finite positive ones
    of the valid points, in point order."""
    ok = t.geo.status == "ok"
    if not ok.any():
        return np.zeros(0), np.zeros(0)
    if ok.all():
        ok = slice(None)  # (views, not copies)
    F = float(np.max(robot.tension_max))
    c_max = float(np.min(robot.torque_max))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        # the acceleration the tensions give the platform, or the torques the drums, if lower
        u_pt = np.minimum(F / max_abs_last(t.Mqp[ok]), c_max / max_abs_last(robot.drum_inertia * t.k[ok]))
        x_curve = F / max_abs_last(t.bias[ok])
        x_drum = c_max / max_abs_last(robot.drum_inertia * t.dk[ok])
    x_pt = np.minimum(np.minimum(x_curve, x_drum), t.cap2[ok])
    return u_pt[np.isfinite(u_pt) & (u_pt > 0)], x_pt[np.isfinite(x_pt) & (x_pt > 0)]


def _power_of_two(v: float) -> float:
    """The power of two nearest to ``v`` (> 0, finite) in ratio: dividing by it is exact."""
    return float(2.0 ** np.round(np.log2(v)))


def _force_units(robot: Robot, k: int) -> np.ndarray:
    """Scales of the tension columns (the largest finite tension limit) and, in the simplified
    model, of the torque columns (the largest finite torque limit, or that tension on the
    largest drum), each rounded to a power of two; ones elsewhere."""
    m = robot.m
    scale = np.ones(k)
    tmax = robot.tension_max[np.isfinite(robot.tension_max) & (robot.tension_max > 0)]
    F = float(np.max(tmax)) if tmax.size else 1.0
    scale[2:2 + m] = _power_of_two(F)
    if k == 2 + 2 * m:
        cmax = robot.torque_max[np.isfinite(robot.torque_max) & (robot.torque_max > 0)]
        r = robot.drum_radius if robot.drum_radius is not None else np.ones(m)
        C = float(np.max(cmax)) if cmax.size else F * float(np.max(r))
        scale[2 + m:] = _power_of_two(C if C > 0 and np.isfinite(C) else 1.0)
    return scale


def _scale_from(robot: Robot, u_pt, x_pt, any_ok: bool, k: int, span: float) -> np.ndarray:
    """Column scales from the per-point candidates of the whole sample (:func:`_scale_points`)."""
    if not any_ok:
        return _force_units(robot, k)
    F = float(np.max(robot.tension_max))
    u_ref = float(np.median(u_pt)) if u_pt.size else F / robot.mass
    side = float(np.max(robot.frame_max - robot.frame_min))
    x_ref = float(np.median(x_pt)) if x_pt.size else 2.0 * u_ref * (span if span > 0 else (side if side > 0 else 1.0))
    scale = _force_units(robot, k)
    scale[U], scale[X] = u_ref, x_ref
    return scale


def _scale(robot: Robot, t: _Terms, k: int, span: float) -> np.ndarray:
    """Column scales ``u_ref`` and ``x_ref`` (module docstring): medians over the sample of the
    acceleration the largest tension gives, and of the smallest of the squared speeds at which
    the curvature's force, the drums' centripetal torque or the motor speed limit reach their
    limits."""
    u_pt, x_pt = _scale_points(robot, t)
    return _scale_from(robot, u_pt, x_pt, bool(np.any(t.geo.status == "ok")), k, span)


def _finish(A_eq, b_eq, A_ub, b_ub, lower, upper, scale):
    """Arrays over ``z~ = z / scale``: each equality row divided by its largest coefficient over
    ``(u~, x~, w)``, then the force columns (powers of two) scaled and the row divided again by
    the power of two nearest its largest coefficient; each inequality row divided by the power
    of two nearest its largest coefficient. Every step after the first is exact, so
    a robot whose limits are near 1 in its units has the rows it had before the force units, to
    the bit, and the rows of any robot are the same in every unit system up to rounding.

    In place: the arrays are the model's own, just built (a fresh array per step would cost
    more in first touches of new memory than the arithmetic)."""
    uv = np.ones_like(scale)
    uv[U], uv[X] = scale[U], scale[X]
    A_eq[:, :, U] *= uv[U]  # A_eq * uv: the other columns are times 1
    A_eq[:, :, X] *= uv[X]
    _normalise(A_eq, b_eq, in_place=True)
    A_eq *= scale / uv
    _normalise(A_eq, b_eq, exact=True, in_place=True)
    A_ub *= scale
    _normalise(A_ub, b_ub, exact=True, in_place=True)
    lower /= scale
    upper /= scale
    return A_eq, b_eq, A_ub, b_ub, lower, upper
