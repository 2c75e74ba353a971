r"""Straight-line paths and rest-to-rest motion laws along them (thesis sec. 4.5).

A motion is split, as in the thesis, into a geometric *path* (here a straight segment,
:class:`StraightPath`, traversed without rotating the platform) and a *motion law* giving the arc
length ``s(t)`` travelled along it, with its speed ``v = ds/dt`` and acceleration ``a = dv/dt``.
Two laws are offered, both rest to rest (``v = 0`` at both ends) over ``[0, T]`` and covering the
length ``L``:

* ``'poly5'`` (:class:`Poly5Law`), the thesis's 5th-order polynomial
  :math:`s = L (10 \sigma^3 - 15 \sigma^4 + 6 \sigma^5)`, :math:`\sigma = t / T`, which also starts
  and ends at zero acceleration (peak speed :math:`1.875 L/T`, peak acceleration
  :math:`10/\sqrt{3}\, L/T^2`);
* ``'trapezoid'`` (:class:`TrapezoidLaw`), the trapezoidal speed profile: constant acceleration
  for ``accel_fraction * T``, cruise, then the mirror-image deceleration (triangular at
  ``accel_fraction = 0.5``).

Outside ``[0, T]`` every law is at rest: ``s`` is clamped to ``0`` or ``L`` and ``v = a = 0``.
Bad parameters raise :class:`ValueError` naming the parameter, the value and the unit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .paths.kinds import Line

__all__ = ["law_states", "StraightPath", "MotionLaw", "Poly5Law", "TrapezoidLaw", "PiecewiseLaw", "make_law", "LAWS"]

#: Names accepted by :func:`make_law`.
LAWS = ("poly5", "trapezoid")


def _positive(name: str, value, unit: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number [{unit}], got {value!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"{name}: must be a finite number > 0 {unit}, got {value!r} {unit}")
    return v


def _readonly(a) -> np.ndarray:
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


# ---------------------------------------------------------------------------- path
class StraightPath(Line):
    """A straight segment from ``start`` to ``end``, parametrised by arc length.

    The :class:`cdpr.paths.Line` path kind under its original name (same attributes, methods and
    results), traversed at a constant orientation unless ``orientation``/``orientations`` say otherwise.

    Parameters
    ----------
    start, end : array_like, shape (d,)
        End points, world frame [m]; they must differ.
    orientation, orientations : optional
        As for :class:`cdpr.paths.Line`.

    Attributes
    ----------
    length : float
        Segment length ``|end - start|`` [m].
    direction : ndarray, shape (d,)
        Unit vector from ``start`` to ``end``.
    """


# ---------------------------------------------------------------------------- laws
@dataclass(frozen=True)
class MotionLaw:
    """Base of the rest-to-rest motion laws: ``duration`` [s] and ``length`` [m]."""

    duration: float
    length: float

    name = "law"

    def __post_init__(self):
        object.__setattr__(self, "duration", _positive("duration", self.duration, "s"))
        object.__setattr__(self, "length", _positive("length", self.length, "m"))

    def evaluate(self, t):
        """Arc length, speed and acceleration along the path at time ``t``.

        Parameters
        ----------
        t : float or array_like, shape (K,)
            Time [s]; outside ``[0, duration]`` the law is at rest (``s`` clamped to 0 or
            ``length``, speed and acceleration zero).

        Returns
        -------
        s : float or ndarray, shape (K,)
            Arc length travelled [m].
        v : float or ndarray, shape (K,)
            Speed along the path [m/s].
        a : float or ndarray, shape (K,)
            Acceleration along the path [m/s^2].
        """
        T = self.duration
        if np.ndim(t) == 0:  # scalar fast path: integrators call this once per stage
            x = float(t)
            if x < 0.0:
                return 0.0, 0.0, 0.0
            if x > T:
                return float(self.length), 0.0, 0.0
            s, v, a = self._inside_scalar(x)
            return float(s), float(v), float(a)
        t_arr = np.asarray(t, dtype=float)
        inside = (t_arr >= 0.0) & (t_arr <= T)
        tc = np.clip(t_arr, 0.0, T)
        s, v, a = self._inside(tc)
        s = np.where(t_arr > T, self.length, np.where(t_arr < 0.0, 0.0, s))
        v = np.where(inside, v, 0.0)
        a = np.where(inside, a, 0.0)
        return s, v, a

    def _inside(self, t):  # pragma: no cover - abstract
        raise NotImplementedError

    def _inside_scalar(self, t: float):
        return self._inside(t)

    def scaled(self, duration=None, length=None) -> "MotionLaw":
        """The same law shape with a new ``duration`` [s] and/or ``length`` [m]."""
        import dataclasses

        changes = {}
        if duration is not None:
            changes["duration"] = duration
        if length is not None:
            changes["length"] = length
        return dataclasses.replace(self, **changes)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Times inside ``(0, duration)`` where the acceleration jumps [s].

        An integrator fed with torques that follow this law should restart there rather than
        find the jump by step rejections (:func:`cdpr.simulation.simulate`, ``breakpoints=``).
        """
        return ()

    @property
    def peak_speed(self) -> float:
        """Largest speed along the path [m/s] (closed form)."""
        raise NotImplementedError  # pragma: no cover

    @property
    def peak_accel(self) -> float:
        """Largest acceleration magnitude along the path [m/s^2] (closed form)."""
        raise NotImplementedError  # pragma: no cover


@dataclass(frozen=True)
class Poly5Law(MotionLaw):
    r"""The thesis's rest-to-rest polynomial law (sec. 4.5).

    :math:`s = L (10 \sigma^3 - 15 \sigma^4 + 6 \sigma^5)` with :math:`\sigma = t/T`: speed and
    acceleration are zero at both ends, so the required torques start and end continuously.

    Parameters
    ----------
    duration : float
        Travel time ``T`` [s].
    length : float
        Path length ``L`` [m].
    """

    name = "poly5"

    def _inside(self, t):
        T, L = self.duration, self.length
        x = t / T
        s = L * x**3 * (10.0 + x * (-15.0 + 6.0 * x))
        v = (L / T) * x**2 * (30.0 + x * (-60.0 + 30.0 * x))
        a = (L / T**2) * x * (60.0 + x * (-180.0 + 120.0 * x))
        return s, v, a

    @property
    def peak_speed(self) -> float:
        return 1.875 * self.length / self.duration

    @property
    def peak_accel(self) -> float:
        return 10.0 / math.sqrt(3.0) * self.length / self.duration**2


@dataclass(frozen=True)
class TrapezoidLaw(MotionLaw):
    """Trapezoidal speed profile: accelerate, cruise, decelerate (mirror image).

    With ``t_a = accel_fraction * T`` the cruise speed is ``V = L / (T - t_a)`` and the
    acceleration ``A = V / t_a``. The acceleration jumps at ``0``, ``t_a``, ``T - t_a`` and ``T``;
    at a jump :meth:`evaluate` returns the value of the phase that starts there (``a(0) = A``,
    ``a(t_a) = 0``), and ``a(T) = -A`` on the closed interval, zero after it.

    Parameters
    ----------
    duration : float
        Travel time ``T`` [s].
    length : float
        Path length ``L`` [m].
    accel_fraction : float
        Fraction of ``T`` spent accelerating, in ``(0, 0.5]`` (dimensionless); ``0.5`` gives a
        triangular profile.
    """

    accel_fraction: float = 1.0 / 3.0

    name = "trapezoid"

    def __post_init__(self):
        super().__post_init__()
        try:
            f = float(self.accel_fraction)
        except (TypeError, ValueError):
            raise ValueError(f"accel_fraction: expected a number in (0, 0.5] [-], got {self.accel_fraction!r}") from None
        if not (0.0 < f <= 0.5):
            raise ValueError(f"accel_fraction: must lie in (0, 0.5] (fraction of the duration, -), got {f:g}")
        object.__setattr__(self, "accel_fraction", f)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        ta = self.accel_time
        return (ta,) if ta == self.duration - ta else (ta, self.duration - ta)

    @property
    def accel_time(self) -> float:
        """Duration of the acceleration phase ``t_a`` [s]."""
        return self.accel_fraction * self.duration

    @property
    def peak_speed(self) -> float:
        return self.length / (self.duration - self.accel_time)

    @property
    def peak_accel(self) -> float:
        return self.peak_speed / self.accel_time

    def _inside(self, t):
        T, L = self.duration, self.length
        ta = self.accel_time
        V, A = self.peak_speed, self.peak_accel
        up = t < ta
        down = t > T - ta
        s_up = 0.5 * A * t**2
        s_cruise = 0.5 * A * ta**2 + V * (t - ta)
        s_down = L - 0.5 * A * (T - t) ** 2
        s = np.where(up, s_up, np.where(down, s_down, s_cruise))
        v = np.where(up, A * t, np.where(down, A * (T - t), V))
        a = np.where(up, A, np.where(down, -A, 0.0))
        return s, v, a

    def _inside_scalar(self, t: float):
        T, L = self.duration, self.length
        ta = self.accel_time
        V, A = self.peak_speed, self.peak_accel
        if t < ta:
            return 0.5 * A * t * t, A * t, A
        if t > T - ta:
            return L - 0.5 * A * (T - t) ** 2, A * (T - t), -A
        return 0.5 * A * ta * ta + V * (t - ta), V, 0.0


@dataclass(frozen=True, eq=False)
class PiecewiseLaw(MotionLaw):
    """A rest-to-rest law of constant-acceleration pieces, from tabulated knots.

    Piece ``i`` runs from ``times[i]`` to ``times[i + 1]`` with acceleration ``accels[i]``,
    starting at ``positions[i]`` and ``speeds[i]``; the time-optimal motions of
    :mod:`cdpr.time_optimal` are laws of this kind. ``duration`` and ``length`` follow from the
    knots.

    Parameters
    ----------
    times : array_like, shape (K + 1,)
        Knot times, increasing from 0 [s].
    positions : array_like, shape (K + 1,)
        Arc length at the knots, from 0 to the length [m].
    speeds : array_like, shape (K + 1,)
        Speed at the knots, zero at both ends [m/s].
    accels : array_like, shape (K,)
        Acceleration of each piece [m/s^2].
    """

    times: np.ndarray = None
    positions: np.ndarray = None
    speeds: np.ndarray = None
    accels: np.ndarray = None

    name = "piecewise"

    @classmethod
    def from_knots(cls, times, positions, speeds, accels) -> "PiecewiseLaw":
        """The law through the given knots (see the class parameters)."""
        t = np.asarray(times, dtype=float)
        return cls(duration=float(t[-1] - t[0]), length=float(np.asarray(positions, float)[-1]),
                   times=t, positions=positions, speeds=speeds, accels=accels)

    def __post_init__(self):
        super().__post_init__()
        t, s, v, a = (np.asarray(x, dtype=float) for x in (self.times, self.positions, self.speeds, self.accels))
        if t.ndim != 1 or t.size < 2 or s.shape != t.shape or v.shape != t.shape or a.shape != (t.size - 1,):
            raise ValueError("times: expected K + 1 knot times, positions and speeds and K accelerations")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(s)) and np.all(np.isfinite(v)) and np.all(np.isfinite(a))):
            raise ValueError("times: the knots must be finite")
        if t[0] != 0.0 or np.any(np.diff(t) <= 0.0):
            raise ValueError(f"times: must increase from 0 s, got {t[:3]}...")
        for name, value in (("times", t), ("positions", s), ("speeds", v), ("accels", a)):
            object.__setattr__(self, name, _readonly(value))

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return tuple(float(x) for x in self.times[1:-1])

    @property
    def peak_speed(self) -> float:
        return float(np.max(np.abs(self.speeds)))

    @property
    def peak_accel(self) -> float:
        return float(np.max(np.abs(self.accels)))

    def _inside(self, t):
        t = np.asarray(t, dtype=float)
        i = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, self.accels.size - 1)
        dt = t - self.times[i]
        a = self.accels[i]
        return self.positions[i] + self.speeds[i] * dt + 0.5 * a * dt * dt, self.speeds[i] + a * dt, a

    def _inside_scalar(self, t: float):
        s, v, a = self._inside(np.array([t]))
        return float(s[0]), float(v[0]), float(a[0])


_CLASSES = {"poly5": Poly5Law, "trapezoid": TrapezoidLaw}


def make_law(name: str, *, duration, length, **params) -> MotionLaw:
    """Build a motion law by name.

    Parameters
    ----------
    name : {'poly5', 'trapezoid'}
        The law (see :data:`LAWS`).
    duration : float
        Travel time [s], > 0.
    length : float
        Path length [m], > 0.
    **params
        Law-specific parameters: ``accel_fraction`` (trapezoid, in (0, 0.5]).

    Returns
    -------
    MotionLaw
    """
    key = str(name).strip().lower()
    if key not in _CLASSES:
        raise ValueError(f"law: unknown motion law {name!r}; expected one of {', '.join(LAWS)}")
    cls = _CLASSES[key]
    allowed = {"accel_fraction"} if cls is TrapezoidLaw else set()
    extra = set(params) - allowed
    if extra:
        raise ValueError(f"{sorted(extra)[0]}: not a parameter of the {key} law")
    return cls(duration=duration, length=length, **params)


# ---------------------------------------------------------------------------- states
def law_states(robot, path, law, t, orientation=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Poses, twists and accelerations of a motion law along a straight path, no rotation.

    Parameters
    ----------
    robot : Robot
    path : cdpr.trajectory.StraightPath
        A path in the robot's space (``path.d == robot.d``).
    law : cdpr.trajectory.MotionLaw
    t : array_like, shape (K,)
        Times [s].
    orientation : float or array_like, shape (r,), optional
        Fixed orientation of a rigid platform: angle (plane) or rotation vector [rad]; the
        reference orientation by default.

    Returns
    -------
    poses, twists, accelerations : ndarray, shape (K, n)
        Position [m] with the fixed orientation; velocity [m/s] and acceleration [m/s^2]
        along ``path.direction``, zero angular velocity and acceleration.
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    s, v, a = law.evaluate(t)
    K, n, d = t.size, robot.n, robot.d
    poses, twists, accs = np.zeros((K, n)), np.zeros((K, n)), np.zeros((K, n))
    poses[:, :d] = path.position(s)
    if orientation is not None and robot.is_rigid:
        o = np.asarray(orientation, dtype=float).reshape(-1)
        if o.size != robot.rotational_dof:
            raise ValueError(f"orientation: expected {robot.rotational_dof} values [rad], got {o.size}")
        poses[:, d:] = o
    twists[:, :d] = np.asarray(v)[:, None] * path.direction
    accs[:, :d] = np.asarray(a)[:, None] * path.direction
    return poses, twists, accs
