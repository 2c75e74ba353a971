"""The result of the time-optimal motion (:class:`TimeOptimalMotion`), the names of the methods that
compute it (:data:`METHODS`), and the motion along one stop-to-stop piece that both methods return
(``_Piece``)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..robot import Robot
from ..trajectory import PiecewiseLaw
from .._repr import result_repr

__all__ = ["TimeOptimalMotion", "METHODS"]

#: ``'polygon'``: the reachability passes as closed forms over the admissible polygons
#: (:mod:`cdpr.polygon`); ``'lp'``: one small LP per grid point and pass (the same discretisation).
METHODS = ("polygon", "lp")



@dataclass(frozen=True)
class TimeOptimalMotion:
    """The time-optimal rest-to-rest motion along a straight path.

    Attributes
    ----------
    status : str
        ``'ok'`` or ``'infeasible'`` (no rest-to-rest motion exists; see ``message``), or a pose
        status (``'singular'``, ``'outside_frame'``) of a grid point.
    message : str
    s : ndarray, shape (K + 1,)
        Grid of arc lengths [m].
    positions : ndarray, shape (K + 1, d)
    speed : ndarray, shape (K + 1,)
        Speed at the grid points [m/s].
    accel : ndarray, shape (K,)
        Acceleration of each piece [m/s^2].
    time : ndarray, shape (K + 1,)
        Time at the grid points [s].
    duration : float
        Travel time [s] (``inf`` when infeasible).
    speed_controllable : ndarray, shape (K + 1,)
        Upper end of the controllable set: the largest speed at ``s_i`` from which the end is still
        reached at rest [m/s].
    speed_limit : ndarray, shape (K + 1,)
        The largest speed at which the platform can be at ``s_i`` at all, with some admissible
        acceleration (the "maximum velocity curve") [m/s].
    tension, torque : ndarray, shape (K, m)
        Tensions [N] and motor torques [N m] at the start of each piece.
    model, solver : str
    compute_seconds : float
    method : str
        ``'polygon'`` or ``'lp'`` (:data:`METHODS`): how the passes were solved.
    unit : str
        ``'m'`` (speeds in m/s) or ``'rad'`` (rad/s, a rotation-only path).
    friction_exact : bool or None
        ``None`` without drive-train friction; True with Coulomb friction only (one pass, exact
        rows); False with viscous friction (the convex-concave iteration: every pass admissible,
        the optimum of the true rows approached from the safe side).
    iterations : int
        Passes with the rows linearised at the previous profile (0 without viscous friction).
    convergence : float
        Relative change of the duration at the last pass (0 without viscous friction).
    pass_durations : tuple of float
        The duration of each admissible pass [s], non-increasing (empty without viscous friction).
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    robot: Robot = field(repr=False)
    path: object = field(repr=False)
    status: str
    message: str
    s: np.ndarray
    positions: np.ndarray
    speed: np.ndarray
    accel: np.ndarray
    time: np.ndarray
    duration: float
    speed_controllable: np.ndarray
    speed_limit: np.ndarray
    tension: np.ndarray
    torque: np.ndarray
    model: str
    solver: str
    compute_seconds: float
    unit: str = "m"
    method: str = "polygon"
    friction_exact: bool | None = None
    iterations: int = 0
    convergence: float = 0.0
    pass_durations: tuple = ()

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def law(self) -> PiecewiseLaw:
        """The motion as a law of constant-acceleration pieces (for ``check_law``, ``verify_law``)."""
        if not self.ok:
            raise ValueError(f"status: the motion is {self.status!r}; there is no law to give")
        return PiecewiseLaw.from_knots(self.time, self.s, self.speed, self.accel)

    def to_dict(self) -> dict:
        """The JSON view of ``cdpr optimal --json``."""
        return {
            "status": self.status,
            "message": self.message,
            "model": self.model,
            "solver": self.solver,
            "method": self.method,
            "duration": self.duration,
            "s": self.s,
            "time": self.time,
            "speed": self.speed,
            "accel": self.accel,
            "speed_controllable": self.speed_controllable,
            "speed_limit": self.speed_limit,
            "tension": self.tension,
            "torque": self.torque,
            "cable_names": list(self.robot.cable_names),
            "compute_seconds": self.compute_seconds,
            **({} if self.friction_exact is None else {
                "friction": {"exact": self.friction_exact, "iterations": self.iterations,
                             "convergence": self.convergence, "pass_durations": list(self.pass_durations)}}),
        }

    def plot(self, ax=None, which: str = "phase"):
        """``which='phase'``: speed against arc length with its limits; ``'time'``: speed and
        acceleration against time."""
        from ..plotting import plot_time_optimal

        return plot_time_optimal(self, ax=ax, which=which)



# ------------------------------------------------------------------------------ one rest-to-rest piece
@dataclass(frozen=True)
class _Piece:
    """The motion along one stop-to-stop piece, or why there is none (``message``)."""

    status: str
    message: str
    speed: np.ndarray  # (K + 1,)
    accel: np.ndarray  # (K,)
    ctrl: np.ndarray  # (K + 1,)
    limit: np.ndarray  # (K + 1,)
    tension: np.ndarray  # (K, m)
    torque: np.ndarray  # (K, m)

    @classmethod
    def of(cls, K: int, m: int, status: str, message: str, speed=None, accel=None, ctrl=None, limit=None,
           tension=None, torque=None) -> "_Piece":
        """A piece of ``K`` steps and ``m`` cables; what is not given is NaN (a piece with no motion)."""
        def nan(given, *shape):
            return np.full(shape, np.nan) if given is None else given

        return cls(status, message, nan(speed, K + 1), nan(accel, K), nan(ctrl, K + 1), nan(limit, K + 1),
                   nan(tension, K, m), nan(torque, K, m))
