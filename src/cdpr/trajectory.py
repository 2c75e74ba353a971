r"""Paths and motion laws along them (thesis sec. 4.5): a law is ``s(t)`` along any path.

A motion is split, as in the thesis, into a geometric *path* and a *motion law* giving the path
parameter ``s(t)`` travelled along it, with its path speed ``sd = ds/dt`` and path acceleration
``sdd``. The path is any :class:`cdpr.paths.Path` (lines, arcs, splines, rotations; the straight
segment :class:`StraightPath` is one), and :func:`law_states` turns a law along it into platform
poses, twists and accelerations, ``v = p' sd``, ``a = p' sdd + p'' sd^2``, ``omega = w' sd``,
``omega_dot = w' sdd + w'' sd^2``. Two rest-to-rest laws (``sd = 0`` at both ends) over
``[0, T]`` covering the length ``L`` are offered:

* ``'poly5'`` (:class:`Poly5Law`), the thesis's 5th-order polynomial
  :math:`s = L (10 \sigma^3 - 15 \sigma^4 + 6 \sigma^5)`, :math:`\sigma = t / T`, which also starts
  and ends at zero acceleration (peak speed :math:`1.875 L/T`, peak acceleration
  :math:`10/\sqrt{3}\, L/T^2`);
* ``'trapezoid'`` (:class:`TrapezoidLaw`), the trapezoidal speed profile: constant acceleration
  for ``accel_fraction * T``, cruise, then the mirror-image deceleration (triangular at
  ``accel_fraction = 0.5``).

A path whose motion must stop in between (``path.stops``: a polyline's corners, a join without a
common tangent) takes one rest-to-rest law per stop-to-stop piece, one after the other
(:class:`StopToStopLaw`, built by :func:`make_path_law`).

Outside ``[0, T]`` every law is at rest: ``s`` is clamped to ``0`` or ``L`` and ``v = a = 0``.
Bad parameters raise :class:`ValueError` naming the parameter, the value and the unit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .paths.kinds import Line

__all__ = [
    "law_states",
    "path_sample",
    "StraightPath",
    "MotionLaw",
    "Poly5Law",
    "TrapezoidLaw",
    "PiecewiseLaw",
    "StopToStopLaw",
    "make_law",
    "make_path_law",
    "LAWS",
]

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
#: Largest peak acceleration a motion law may have [m/s^2]; far beyond any robot, it keeps the
#: law's values (and their squares) finite.
MAX_LAW_ACCEL = 1e12
#: Longest duration of a motion law [s] (about 30 years).
MAX_LAW_DURATION = 1e9

@dataclass(frozen=True)
class MotionLaw:
    """Base of the rest-to-rest motion laws: ``duration`` [s] and ``length`` [m]."""

    duration: float
    length: float

    name = "law"

    def __post_init__(self):
        object.__setattr__(self, "duration", _positive("duration", self.duration, "s"))
        object.__setattr__(self, "length", _positive("length", self.length, "m"))
        if type(self).__post_init__ is MotionLaw.__post_init__:
            self._check_peaks()

    def _check_peaks(self):
        """Refuse a law whose peak speed or acceleration is not a finite number below
        :data:`MAX_LAW_ACCEL` (a duration of 1e-300 s: 1/T^2 overflows, or divides by zero),
        and a duration beyond :data:`MAX_LAW_DURATION`."""
        if self.duration > MAX_LAW_DURATION:
            raise ValueError(f"duration: {self.duration:g} s is beyond the longest law, {MAX_LAW_DURATION:g} s")
        try:
            v, a = float(self.peak_speed), float(self.peak_accel)
        except (ZeroDivisionError, OverflowError):
            v = a = math.inf
        except NotImplementedError:  # pragma: no cover (a law without peaks)
            return
        if not (math.isfinite(v) and math.isfinite(a) and a <= MAX_LAW_ACCEL):
            raise ValueError(f"duration: {self.duration:g} s is too short for {self.length:g} m "
                             f"(peak acceleration {a:g} m/s^2, beyond {MAX_LAW_ACCEL:g} m/s^2)")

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
        try:
            self._check_peaks()
        except ValueError as exc:
            if self.accel_time > 0 and Poly5Law(duration=self.duration, length=self.length).peak_accel <= MAX_LAW_ACCEL:
                raise ValueError(f"accel_fraction: {f:g} of {self.duration:g} s is too short an acceleration "
                                 f"phase ({str(exc).partition('(')[2][:-1]})") from None
            raise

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


@dataclass(frozen=True, eq=False)
class StopToStopLaw(MotionLaw):
    """Rest-to-rest laws, one per stop-to-stop piece of a path, run one after the other.

    Piece ``k`` covers ``pieces[k].length`` of the path from the stop
    ``stops[k] = sum(pieces[:k].length)`` in ``pieces[k].duration``, starting at the time
    ``starts[k] = sum(pieces[:k].duration)``; each piece starts and ends at rest, so the motion
    stops at every stop. ``duration`` and ``length`` are the sums over the pieces. At a time
    where two pieces meet, :meth:`evaluate` returns the state of the piece that starts there.

    Parameters
    ----------
    duration : float
        Total travel time [s]; the sum of the pieces' durations.
    length : float
        Total path length [m, or rad for a rotation-only path]; the sum of the pieces' lengths.
    pieces : tuple of MotionLaw
        The rest-to-rest law of each piece, in order.
    """

    pieces: tuple = ()

    name = "stop-to-stop"

    @classmethod
    def from_pieces(cls, pieces) -> "StopToStopLaw":
        """The law running ``pieces`` (a sequence of :class:`MotionLaw`) one after the other."""
        pieces = tuple(pieces)
        if not pieces:
            raise ValueError("pieces: need at least one law, got none")
        return cls(duration=math.fsum(p.duration for p in pieces), length=math.fsum(p.length for p in pieces),
                   pieces=pieces)

    def __post_init__(self):
        super().__post_init__()
        pieces = tuple(self.pieces)
        if not pieces or not all(isinstance(p, MotionLaw) for p in pieces):
            raise ValueError("pieces: expected a non-empty sequence of motion laws")
        T = math.fsum(p.duration for p in pieces)
        L = math.fsum(p.length for p in pieces)
        if abs(T - self.duration) > 1e-12 * T:
            raise ValueError(f"duration: {self.duration:.12g} s differs from the pieces' total {T:.12g} s")
        if abs(L - self.length) > 1e-12 * L:
            raise ValueError(f"length: {self.length:.12g} m differs from the pieces' total {L:.12g} m")
        object.__setattr__(self, "pieces", pieces)
        starts = np.concatenate([[0.0], np.cumsum([p.duration for p in pieces])[:-1]])
        stops = np.concatenate([[0.0], np.cumsum([p.length for p in pieces])])
        stops[-1] = self.length
        object.__setattr__(self, "_starts", _readonly(starts))
        object.__setattr__(self, "_stops", _readonly(stops))

    @property
    def starts(self) -> np.ndarray:
        """Start time of each piece [s], shape (K,)."""
        return self._starts

    @property
    def stops(self) -> np.ndarray:
        """Path parameter at each stop, from 0 to ``length``, shape (K + 1,)."""
        return self._stops

    def scaled(self, duration=None, length=None) -> "StopToStopLaw":
        """The same pieces, every one's duration and/or length scaled by the same factor."""
        ft = 1.0 if duration is None else _positive("duration", duration, "s") / self.duration
        fl = 1.0 if length is None else _positive("length", length, "m") / self.length
        return StopToStopLaw.from_pieces(
            p.scaled(duration=p.duration * ft if duration is not None else None,
                     length=p.length * fl if length is not None else None) for p in self.pieces)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        out = []
        for t0, p in zip(self._starts, self.pieces):
            if t0 > 0.0:
                out.append(float(t0))
            out.extend(float(t0 + b) for b in p.breakpoints)
        return tuple(out)

    @property
    def peak_speed(self) -> float:
        return max(p.peak_speed for p in self.pieces)

    @property
    def peak_accel(self) -> float:
        return max(p.peak_accel for p in self.pieces)

    def _piece(self, t):
        return np.clip(np.searchsorted(self._starts, t, side="right") - 1, 0, len(self.pieces) - 1)

    def _inside(self, t):
        t = np.asarray(t, dtype=float)
        k = self._piece(t)
        s, v, a = np.zeros(t.shape), np.zeros(t.shape), np.zeros(t.shape)
        for j in np.unique(k):
            sel = k == j
            sj, vj, aj = self.pieces[j].evaluate(t[sel] - self._starts[j])
            s[sel], v[sel], a[sel] = self._stops[j] + sj, vj, aj
        return s, v, a

    def _inside_scalar(self, t: float):
        j = int(self._piece(t))
        s, v, a = self.pieces[j].evaluate(t - float(self._starts[j]))
        return float(self._stops[j]) + s, v, a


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


def make_path_law(name: str, path, duration=None, *, durations=None, **params) -> MotionLaw:
    r"""A rest-to-rest law by name along a path, stopping at every one of ``path.stops``.

    Parameters
    ----------
    name : {'poly5', 'trapezoid'}
        The law of every stop-to-stop piece (see :data:`LAWS`).
    path : cdpr.paths.Path or StraightPath
        The path; its ``stops`` (``0``, any inner stops, ``length``) split it into pieces (a path
        without ``stops`` is one piece).
    duration : float, optional
        Total travel time [s]. It is split so that every piece reaches the same peak path
        acceleration: with one law shape, the peak of piece ``k`` is ``c L_k / T_k^2``, so
        ``T_k = duration sqrt(L_k) / sum_j sqrt(L_j)``, which is also the split of the given total
        with the smallest largest peak.
    durations : array_like, shape (K,), optional
        The duration of each of the ``K`` pieces [s] instead of ``duration`` (give one of the two,
        or both when their total agrees).
    **params
        Law-specific parameters (``accel_fraction`` for the trapezoid), the same for every piece.

    Returns
    -------
    MotionLaw
        The plain law of :func:`make_law` for a path with no inner stop, else a
        :class:`StopToStopLaw`.
    """
    stops = np.asarray(getattr(path, "stops", (0.0, path.length)), dtype=float).reshape(-1)
    lengths = np.diff(stops)
    if stops.size < 2 or np.any(~np.isfinite(lengths)) or np.any(lengths <= 0):
        raise ValueError(f"path.stops: expected ascending values from 0 to the length, got {stops.tolist()}")
    K = lengths.size
    if durations is not None:
        Ts = np.asarray(durations, dtype=float).reshape(-1)
        if Ts.size != K:
            raise ValueError(f"durations: expected {K} values (one per stop-to-stop piece) [s], got {Ts.size}")
        for T in Ts:
            _positive("durations", T, "s")
        if duration is not None:
            total = _positive("duration", duration, "s")
            if abs(math.fsum(Ts) - total) > 1e-9 * total:
                raise ValueError(f"duration: {total:g} s differs from the sum of durations {math.fsum(Ts):g} s")
    elif duration is None:
        raise ValueError("duration: give the total travel time [s] or durations per piece")
    else:
        total = _positive("duration", duration, "s")
        w = np.sqrt(lengths)
        Ts = total * (w / w.sum())  # shares <= 1 first: a huge total stays finite until the law refuses it
    if K == 1:
        return make_law(name, duration=float(Ts[0]), length=float(lengths[0]), **params)
    return StopToStopLaw.from_pieces(make_law(name, duration=float(T), length=float(L), **params)
                                     for T, L in zip(Ts, lengths))


# ---------------------------------------------------------------------------- states
def path_sample(path, s):
    """Path quantities at parameter values ``s`` for any path, a :class:`StraightPath` included.

    Parameters
    ----------
    path : cdpr.paths.Path or StraightPath
    s : array_like, shape (N,)
        Path parameter [m, or rad for a rotation-only path].

    Returns
    -------
    cdpr.paths.PathSample
        ``path.sample(s)``; for a straight segment without it, the line at the reference
        orientation (``p' = direction``, ``p'' = 0``, no rotation).
    """
    s = np.atleast_1d(np.asarray(s, dtype=float))
    if hasattr(path, "sample"):
        return path.sample(s)
    from .paths import PathSample

    d = path.d
    r = 1 if d == 2 else 3
    return PathSample(s=s, position=path.position(s), tangent=path.direction, tangent_derivative=np.zeros(d),
                      orientation=np.zeros(r), angular_rate=np.zeros(r), angular_rate_derivative=np.zeros(r))


def law_states(robot, path, law, t, orientation=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Poses, twists and accelerations of a motion law along a path.

    With ``(s, sd, sdd)`` the law at ``t``: pose ``(p(s), orientation(s))``, twist
    ``(p' sd, w' sd)``, acceleration ``(p' sdd + p'' sd^2, w' sdd + w'' sd^2)``
    (:class:`cdpr.paths.PathSample`).

    Parameters
    ----------
    robot : Robot
    path : cdpr.paths.Path or cdpr.trajectory.StraightPath
        A path in the robot's space (``path.d == robot.d``); a path that turns the platform needs
        a rigid one.
    law : cdpr.trajectory.MotionLaw
        ``s(t)`` along the path (``law.length == path.length``).
    t : array_like, shape (K,)
        Times [s].
    orientation : float or array_like, shape (r,), optional
        Constant orientation of a rigid platform along a path that does not turn it: angle
        (plane) or rotation vector [rad], replacing the path's; the path's own by default.

    Returns
    -------
    poses, twists, accelerations : ndarray, shape (K, n)
        Pose [m, rad], twist [m/s, rad/s] and acceleration [m/s^2, rad/s^2] (world frame), each
        with ``n = d`` columns for a point platform.
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    s, v, a = (np.atleast_1d(np.asarray(x, dtype=float)) for x in law.evaluate(t))
    sample = path_sample(path, s)
    poses = sample.poses(robot)
    if orientation is not None and robot.is_rigid:
        o = np.asarray(orientation, dtype=float).reshape(-1)
        if o.size != robot.rotational_dof:
            raise ValueError(f"orientation: expected {robot.rotational_dof} values [rad], got {o.size}")
        if sample.rotates or bool(getattr(path, "rotates", False)):
            raise ValueError("orientation: the path turns the platform, so it sets the orientation; "
                             f"got a constant {o.tolist()} rad too")
        poses = np.array(poses)
        poses[:, robot.d:] = o
    return poses, sample.twists(robot, v), sample.accelerations(robot, v, a)
