r"""The constraints of a motion along a path, as linear rows in (path acceleration, squared speed).

This module is the seam between the physics and the algorithms: given a robot and a path sample
(:class:`cdpr.paths.PathSample`: ``p, p', p'', R, w', w''`` at N values of ``s``) it returns, at
each point, the linear constraints on ``z = [u, x, tau (, c)]`` with ``u = s_ddot`` the path
acceleration and ``x = s_dot^2`` the squared path speed, every limit of the cables and motors
included. The index (:mod:`cdpr.indices`), the time-optimal motion (:mod:`cdpr.time_optimal`) and
the law check (:mod:`cdpr.law_check`) only choose objectives and fix variables.

Notation at one point: ``q' = [p'; w']``, ``q'' = [p''; w'']``, ``M = diag(m 1, I_w)`` with
``I_w = R I R^T``, ``w_g = [m g; 0]``, ``r_i`` the attachment point relative to the centre of mass
(world frame), ``beta_i = p' + w' x r_i`` its velocity per unit path speed and
``gamma_i = p'' + w'' x r_i + w' x (w' x r_i)``, so that ``a_Bi = beta_i u + gamma_i x``. The
drum rate per unit path speed is ``k_i = -l_i'(s) / r_i = (u_i . beta_i) / r_i`` and its
derivative along the path ``k_i' = (u_i . gamma_i - (|beta_i|^2 - (u_i . beta_i)^2) / l_i) / r_i``,
so the drum acceleration is ``alpha_i = k_i u + k_i' x``.

:class:`FullModel` (variables ``[u, x, tau]``)
    Newton-Euler of the platform, ``S tau - M q' u - (M q'' + [0; w' x I_w w']) x = -w_g``
    (``n`` rows; no gyroscopic term in the plane), and the motor torques
    ``c = r tau + I (k u + k' x)`` within ``+-c_max`` as inequality rows.
:class:`SimplifiedModel` (variables ``[u, x, tau, c]``)
    The one-degree-of-freedom model: the drum equations ``c - r tau - I (k u + k' x) = 0``, the
    Lagrange equation ``m_rid u + m_rid' x / 2 = k . c + q'^T w_g`` with
    ``m_rid = q'^T M q' + sum I_i k_i^2`` and
    ``m_rid' = 2 (m p' . p'' + w'^T I_w w'' + sum I_i k_i k_i')`` (the term ``w'^T (dI_w/ds) w'``
    vanishes: ``dI_w/ds = [w'] I_w - I_w [w']`` and ``w'^T [w'] = 0``), and the ``n - 1``
    projections of Newton-Euler on a basis of the orthogonal complement of ``q'``. The Lagrange
    equation is the projection on ``q'`` with the drum equations substituted, so both models
    describe the same set of ``(u, x)``.

Both bound the tensions, and ``0 <= x <= cap^2`` with ``cap = min_i speed_max_i / |k_i|`` from the
motor speed limits (``inf`` without them).

Drive-train friction adds ``f_c sign(k) + f_v k sqrt(x)`` to every motor torque. The Coulomb term
is exact (the sign of ``k`` for ``s_dot > 0``, the whole band at rest); ``sqrt(x)`` is not linear,
so a robot with friction needs :class:`FrictionLines` (tangents where the term costs torque, chords
where it helps: conservative on an interval of ``x``) and the analyses iterate them
(:func:`friction_reach`; ``docs/theory/friction.md``). Without friction the rows are bit for bit
the frictionless ones.

Scaling. The solvers' tolerances are relative to the rows, so every term of a row must be of
the size its solution makes it. The LP variables are therefore ``z~ = z / scale``: ``u`` in units
of ``u_ref`` (the largest tension over ``|M q'|``, the path acceleration the cables can give, or
the torque limit over ``I |k|``, the one the motors can give the drums, whichever is lower),
``x`` in units of ``x_ref`` (the smallest of the squared speeds at which the force the curvature
needs, the drums' centripetal torque, or the motor speed limit reach the limits), both medians
along the sample (an algorithm whose ``x`` lives on another scale, as the time-optimal motion
of a heavy platform whose speeds stay far below those limits, changes it with
:meth:`Constraints.rescaled`); tensions in units of the largest tension limit and the
simplified model's torques in units of the largest torque limit (each rounded to a power of
two, so the bounds divide exactly); and each equality row is divided by its largest
coefficient, each inequality row by the power of two nearest its largest coefficient. The rows are then the same in every unit system: a robot in millimetres and
grams gives the statuses it gives in metres and kilograms.
Without it a 10^6 kg platform (``u ~ 1e-5``, a coefficient ``m``) left the tensions' terms at the
solvers' tolerance, and the time-optimal motion found no admissible acceleration half-way.
:meth:`Constraints.lp` and :meth:`Constraints.expand` take and give physical values; the arrays
are over ``z~`` (``z = scale * z~``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .kinematics import PoseGeometry, pose_geometry
from .robot import Robot
from .solvers import (DEFAULT_SOLVER, STATUS_ERROR, STATUS_INFEASIBLE, STATUS_OPTIMAL, STATUS_UNBOUNDED as _UNBOUNDED,
                      LinearProgram, LPSolution, solve)

__all__ = [
    "Constraints",
    "FullModel",
    "SimplifiedModel",
    "MODELS",
    "model",
    "constraints",
    "line_sample",
    "path_sample",
    "U",
    "X",
    "solve_feasible",
    "chunk_slices",
    "CHUNK_POINTS",
    "FrictionLines",
    "friction_reach",
]

MODELS = ("full", "simplified")
#: Points per chunk of the analyses batched over the points of a path or a grid
#: (:meth:`FullModel.chunks`): a few MB of rows per chunk, so memory stays bounded whatever N is.
CHUNK_POINTS = 4096
#: Column of the path acceleration ``u`` [unit/s^2] and of the squared path speed ``x`` [unit^2/s^2].
U, X = 0, 1


def solve_feasible(lp: LinearProgram, solver: str | None = None) -> LPSolution:
    """Solve LPs known to be feasible (an optimum of an earlier LP, or a state known admissible,
    fixed in them); where the fast backend calls one infeasible or fails, the reference backend
    solves it again.

    At such a vertex the feasible set can shrink to a point, and rounding decides; the reference
    (HiGHS) settles it. Only those LPs are solved twice.

    Parameters
    ----------
    lp : LinearProgram
    solver : {'reference', 'fast'}, optional
        The backend tried first (:data:`cdpr.solvers.DEFAULT_SOLVER` when omitted).
    """
    sol = solve(lp, solver)
    if (solver or DEFAULT_SOLVER) == "reference":
        return sol
    bad = np.flatnonzero((sol.status == STATUS_INFEASIBLE) | (sol.status == STATUS_ERROR))
    if not bad.size:
        return sol
    again = solve(lp[bad], "reference")
    status, x, obj = sol.status.copy(), sol.x.copy(), sol.objective.copy()
    status[bad], x[bad], obj[bad] = again.status, again.x, again.objective
    return LPSolution(status, x, obj)


# ------------------------------------------------------------------------------ path samples
def line_sample(positions, direction, orientation=None, s=None):
    """The :class:`cdpr.paths.PathSample` of a straight motion through ``positions`` along ``direction``.

    Parameters
    ----------
    positions : array_like, shape (N, d) or (d,)
        Centre-of-mass positions [m].
    direction : array_like, shape (d,)
        Direction of motion (normalised here); the platform translates without rotating.
    orientation : array_like, optional
        Fixed orientation of a rigid platform: angle [rad] (plane) or rotation vector [rad]
        (space); the reference orientation by default.
    s : array_like, shape (N,), optional
        Path parameter [m]; the projection on the direction from the first point by default.
    """
    from .paths import PathSample

    P = np.atleast_2d(np.asarray(positions, dtype=float))
    d = np.asarray(direction, dtype=float).reshape(-1)
    nrm = np.linalg.norm(d)
    if not np.isfinite(nrm) or nrm == 0:
        raise ValueError(f"direction: must be a non-zero finite vector, got {d}")
    if d.size != P.shape[1]:
        raise ValueError(f"direction: expected {P.shape[1]} components like the positions, got {d.size}")
    d = d / nrm
    N, dim = P.shape
    r = 1 if dim == 2 else 3
    o = np.zeros(r) if orientation is None else np.asarray(orientation, dtype=float).reshape(-1)
    if o.size != r:
        raise ValueError(f"orientation: expected {r} values [rad], got {o.size}")
    s = (P - P[0]) @ d if s is None else np.asarray(s, dtype=float)
    zero_d, zero_r = np.zeros((N, dim)), np.zeros((N, r))
    return PathSample(s, P, np.broadcast_to(d, (N, dim)), zero_d, np.broadcast_to(o, (N, r)), zero_r, zero_r)


def path_sample(path, s, orientation=None):
    """The sample of ``path`` at parameter values ``s``: a :class:`cdpr.paths.Path` (its
    ``sample``) or a straight path with ``position`` and ``direction`` (:class:`cdpr.trajectory.StraightPath`).

    Parameters
    ----------
    path : cdpr.paths.Path or cdpr.trajectory.StraightPath
    s : array_like, shape (N,)
        Path parameter [m, or rad for a rotation-only path].
    orientation : array_like, optional
        A fixed orientation [rad] for a straight path that does not turn the platform (the
        ``orientation`` argument of the analyses); refused for any other path, which carries its own.
    """
    s = np.atleast_1d(np.asarray(s, dtype=float))
    if orientation is not None:
        if not hasattr(path, "direction") or getattr(path, "rotates", False):
            raise ValueError("orientation: the path carries its own orientation; give none")
        return line_sample(path.position(s), path.direction, orientation=orientation, s=s)
    if hasattr(path, "sample"):
        return path.sample(s)
    return line_sample(path.position(s), path.direction, s=s)


# ------------------------------------------------------------------------------ the constraints
@dataclass(frozen=True)
class Constraints:
    r"""Linear constraints on ``z = [u, x, w]`` at N points, one small LP's rows per point::

        A_eq z~ = b_eq,   A_ub z~ <= b_ub,   lower <= z~ <= upper,   z = scale * z~

    ``u`` is the path acceleration, ``x`` the squared path speed (columns :data:`U`, :data:`X`);
    ``w`` the tensions (and, for the simplified model, the motor torques). :meth:`lp` builds the
    LPs from physical objectives and fixed values, :meth:`expand` gives physical solutions back,
    :meth:`physical` the arrays over ``z`` itself.

    Attributes
    ----------
    A_eq : ndarray, shape (N, p, k)
    b_eq : ndarray, shape (N, p)
    A_ub : ndarray, shape (N, q, k)
    b_ub : ndarray, shape (N, q)
    lower, upper : ndarray, shape (N, k)
        Variable bounds (``-inf`` / ``inf`` where free); ``upper[:, X] * scale[X]`` is ``cap^2``.
    torque_map : ndarray, shape (N, m, k)
        The motor torques are ``torque_map @ z`` [N m] (physical ``z``).
    drum_rate : ndarray, shape (N, m)
        ``k_i``: drum speed per unit path speed [rad per unit s].
    drum_rate_derivative : ndarray, shape (N, m)
        ``k_i'`` [rad per unit s^2].
    model : str
    status : ndarray of str, shape (N,)
        Pose status of each point (:func:`cdpr.kinematics.pose_status`); rows of a point that is
        not ``'ok'`` are meaningless.
    m : int
        Number of cables; the tensions are ``z[2 : 2 + m]``.
    scale : ndarray, shape (k,)
        The arrays above are over ``z~ = z / scale`` (module docstring): the units of ``u``,
        ``x``, the tensions and (simplified model) the motor torques.
    friction : tuple of two ndarrays, shape (N, m), or None
        With drive-train friction (:class:`FrictionLines`): the Coulomb torque of each drum
        while it turns, ``f_c sign(k)`` (0 where its sign is undecided), and the viscous
        coefficient ``f_v k`` on ``sqrt(x)``; :meth:`torques` adds both (``torque_map @ z`` is then
        the drum's net torque ``r tau + I alpha``). ``None`` without friction.
    """

    A_eq: np.ndarray
    b_eq: np.ndarray
    A_ub: np.ndarray
    b_ub: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    torque_map: np.ndarray
    drum_rate: np.ndarray
    drum_rate_derivative: np.ndarray
    model: str
    status: np.ndarray
    m: int
    scale: np.ndarray
    friction: tuple | None = None

    @property
    def N(self) -> int:
        """Number of points."""
        return self.lower.shape[0]

    @property
    def size(self) -> int:
        """Variables per point, ``k``."""
        return self.lower.shape[1]

    def subset(self, sel) -> "Constraints":
        """The constraints of the points at the indices or mask ``sel``."""
        sel = np.atleast_1d(np.arange(self.N)[sel])
        fields = ("A_eq", "b_eq", "A_ub", "b_ub", "lower", "upper", "torque_map", "drum_rate",
                  "drum_rate_derivative", "status")
        fric = None if self.friction is None else tuple(f[sel] for f in self.friction)
        return replace(self, friction=fric, **{f: getattr(self, f)[sel] for f in fields})

    def rescaled(self, column: int, value: float) -> "Constraints":
        """The same constraints with the variable ``column`` in units of ``value`` (``scale[column] = value``).

        Parameters
        ----------
        column : int
            :data:`U` or :data:`X` (or any other column).
        value : float
            The new unit of that variable, > 0.
        """
        f = float(value) / self.scale[column]
        A_eq, A_ub = self.A_eq.copy(), self.A_ub.copy()
        lower, upper = self.lower.copy(), self.upper.copy()
        A_eq[:, :, column] *= f
        A_ub[:, :, column] *= f
        lower[:, column] /= f
        upper[:, column] /= f
        A_eq, b_eq = _normalise(A_eq, self.b_eq)
        scale = self.scale.copy()
        scale[column] = float(value)
        return replace(self, A_eq=A_eq, b_eq=b_eq, A_ub=A_ub, lower=lower, upper=upper, scale=scale)

    def tensions(self, z) -> np.ndarray:
        """Cable tensions of (physical) solutions ``z`` (shape (N, k)), shape (N, m) [N]."""
        return np.asarray(z)[..., 2 : 2 + self.m]

    def torques(self, z) -> np.ndarray:
        """Motor torques of (physical) solutions ``z`` (shape (N, k)), shape (N, m) [N m].

        With friction they include the friction torques at the solution's speed (the Coulomb
        torque counted 0 at rest, where its value is undecided, as in inverse dynamics)."""
        z = np.asarray(z)
        c = np.einsum("nmk,nk->nm", self.torque_map, z)
        if self.friction is None:
            return c
        coulomb, viscous = self.friction
        x = z[..., X][:, None]
        with np.errstate(invalid="ignore"):
            return c + np.where(x > 0, coulomb, 0.0) + viscous * np.sqrt(np.maximum(x, 0.0))

    def lp(self, objective, fix: dict | None = None) -> LinearProgram:
        """The LPs of every point: maximise ``objective . z`` with the variables in ``fix`` fixed.

        Parameters
        ----------
        objective : array_like, shape (k,) or (N, k)
            Objective over the whole (physical) ``z``; entries of fixed variables are ignored. The
            LP's optimal value is ``objective . z``; its solution is over ``z~`` (:meth:`expand`).
        fix : dict, optional
            ``{column: value}``, the physical value a scalar or shape (N,); those columns are
            removed from the LP and their terms moved to the right-hand sides.
        """
        fix = fix or {}
        N, k = self.N, self.size
        c = np.broadcast_to(np.asarray(objective, dtype=float), (N, k)) * self.scale
        keep = [j for j in range(k) if j not in fix]
        b_eq, b_ub = self.b_eq.copy(), self.b_ub.copy()
        for j, val in fix.items():
            val = np.broadcast_to(np.asarray(val, dtype=float), (N,)) / self.scale[j]
            b_eq -= self.A_eq[:, :, j] * val[:, None]
            b_ub -= self.A_ub[:, :, j] * val[:, None]
        return LinearProgram(c[:, keep].copy(), self.A_eq[:, :, keep], b_eq, self.A_ub[:, :, keep], b_ub,
                             self.lower[:, keep].copy(), self.upper[:, keep].copy())

    def expand(self, x, fix: dict | None = None) -> np.ndarray:
        """Whole physical ``z`` (shape (N, k)) from the solutions ``x`` of :meth:`lp` with the same ``fix``."""
        fix = fix or {}
        x = np.asarray(x)
        z = np.empty((x.shape[0], self.size))
        keep = [j for j in range(self.size) if j not in fix]
        z[:, keep] = x * self.scale[keep]
        for j, val in fix.items():
            z[:, j] = val
        return z

    def over_speeds(self, speeds2, objective_u: float) -> LinearProgram:
        """One LP per point: maximise ``objective_u * u`` with ``u`` feasible at every squared speed
        of ``speeds2`` at once (one copy of the other variables per speed).

        Parameters
        ----------
        speeds2 : array_like, shape (J,) or (N, J)
            Squared path speeds [unit^2/s^2] (physical).
        objective_u : float
            ``1`` for the largest ``u``, ``-1`` for the smallest.

        Returns
        -------
        LinearProgram
            Variables ``[u~, w_1, ..., w_J]``, each ``w_j`` the ``k - 2`` variables at speed ``j``;
            ``u = scale[U] * u~`` (the optimal value is ``objective_u * u``).
            The bounds on ``x`` are not in it: a speed above ``sqrt(upper[:, X])`` is the
            caller's to refuse.
        """
        N, k = self.N, self.size
        x2 = np.asarray(speeds2, dtype=float)
        x2 = (np.broadcast_to(np.atleast_1d(x2), (N, x2.size)) if x2.ndim < 2 else x2) / self.scale[X]
        J = x2.shape[1]
        w = k - 2
        p, q = self.A_eq.shape[1], self.A_ub.shape[1]
        K = 1 + J * w
        A_eq = np.zeros((N, J * p, K))
        A_ub = np.zeros((N, J * q, K))
        b_eq = np.zeros((N, J * p))
        b_ub = np.zeros((N, J * q))
        for j in range(J):
            cols = slice(1 + j * w, 1 + (j + 1) * w)
            A_eq[:, j * p:(j + 1) * p, 0] = self.A_eq[:, :, U]
            A_eq[:, j * p:(j + 1) * p, cols] = self.A_eq[:, :, 2:]
            b_eq[:, j * p:(j + 1) * p] = self.b_eq - self.A_eq[:, :, X] * x2[:, j:j + 1]
            A_ub[:, j * q:(j + 1) * q, 0] = self.A_ub[:, :, U]
            A_ub[:, j * q:(j + 1) * q, cols] = self.A_ub[:, :, 2:]
            b_ub[:, j * q:(j + 1) * q] = self.b_ub - self.A_ub[:, :, X] * x2[:, j:j + 1]
        lower = np.concatenate([self.lower[:, :1]] + [self.lower[:, 2:]] * J, axis=1)
        upper = np.concatenate([self.upper[:, :1]] + [self.upper[:, 2:]] * J, axis=1)
        c = np.zeros((N, K))
        c[:, 0] = objective_u * self.scale[U]
        return LinearProgram(c, A_eq, b_eq, A_ub, b_ub, lower, upper)

    def segment(self, u0, du, dx) -> LinearProgram:
        """One LP per point: the largest ``t >= 0`` with both ends of the segment from ``(u0, 0)``
        to ``(u0 + t du, t dx)`` admissible (one copy of the other variables per end; the rows
        being linear, the whole segment is then admissible). Solutions are ``[t, w_0, w_1]``.

        Parameters
        ----------
        u0, du, dx : array_like, shape (N,)
            Physical path acceleration at the start, and the direction [unit/s^2, unit^2/s^2].
        """
        N, k = self.N, self.size
        u0 = np.broadcast_to(np.asarray(u0, dtype=float), (N,)) / self.scale[U]
        du = np.broadcast_to(np.asarray(du, dtype=float), (N,)) / self.scale[U]
        dx = np.broadcast_to(np.asarray(dx, dtype=float), (N,)) / self.scale[X]
        w = k - 2
        p, q = self.A_eq.shape[1], self.A_ub.shape[1]
        K = 1 + 2 * w
        A_eq, A_ub = np.zeros((N, 2 * p, K)), np.zeros((N, 2 * q + 1, K))
        A_eq[:, :p, 1:1 + w] = self.A_eq[:, :, 2:]
        A_eq[:, p:, 0] = self.A_eq[:, :, U] * du[:, None] + self.A_eq[:, :, X] * dx[:, None]
        A_eq[:, p:, 1 + w:] = self.A_eq[:, :, 2:]
        b0 = self.b_eq - self.A_eq[:, :, U] * u0[:, None]
        A_ub[:, :q, 1:1 + w] = self.A_ub[:, :, 2:]
        A_ub[:, q:2 * q, 0] = self.A_ub[:, :, U] * du[:, None] + self.A_ub[:, :, X] * dx[:, None]
        A_ub[:, q:2 * q, 1 + w:] = self.A_ub[:, :, 2:]
        bu = self.b_ub - self.A_ub[:, :, U] * u0[:, None]
        # the end's x = t dx within its bounds (0 <= x <= cap^2): t dx <= upper_x
        cap = self.upper[:, X]
        fin = np.isfinite(cap)
        A_ub[:, 2 * q, 0] = np.where(fin, dx, 0.0)
        b_last = np.where(fin, cap, 0.0)[:, None]
        # the start at x = 0 must lie within the bounds too (always: lower_x = 0)
        lower = np.concatenate([np.zeros((N, 1)), self.lower[:, 2:], self.lower[:, 2:]], axis=1)
        upper = np.concatenate([np.full((N, 1), np.inf), self.upper[:, 2:], self.upper[:, 2:]], axis=1)
        c = np.zeros((N, K))
        c[:, 0] = 1.0
        return LinearProgram(c, np.concatenate([A_eq], axis=1), np.concatenate([b0, b0], axis=1), A_ub,
                             np.concatenate([bu, bu, b_last], axis=1), lower, upper)

    def physical(self) -> dict:
        """The arrays over the physical ``z`` (``A_eq``, ``b_eq``, ``A_ub``, ``b_ub``, ``lower``, ``upper``);
        each row is the physical row times a positive factor (its normalisation)."""
        return {"A_eq": self.A_eq / self.scale, "b_eq": self.b_eq, "A_ub": self.A_ub / self.scale, "b_ub": self.b_ub,
                "lower": self.lower * self.scale, "upper": self.upper * self.scale}


# ------------------------------------------------------------------------------ friction
def _tangent(x0):
    """``(alpha, beta)`` of the tangent ``alpha x + beta`` of ``sqrt`` at ``x0`` (>= sqrt everywhere;
    ``(0, 0)`` at ``x0 = 0``, which is exact there only)."""
    x0 = np.asarray(x0, dtype=float)
    r = np.sqrt(np.maximum(x0, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        alpha = np.where(r > 0, 0.5 / np.where(r > 0, r, 1.0), 0.0)
    return alpha, 0.5 * r


def _chord(xa, xb):
    """``(alpha, beta)`` of the chord of ``sqrt`` on ``[xa, xb]`` (<= sqrt there); the tangent at
    ``xa`` where the interval is a point (exact there only)."""
    ra, rb = np.sqrt(np.maximum(xa, 0.0)), np.sqrt(np.maximum(xb, 0.0))
    s = ra + rb
    point = ~(rb > ra)
    ta, tb = _tangent(xa)
    with np.errstate(divide="ignore", invalid="ignore"):
        alpha = np.where(point, ta, 1.0 / np.where(point, 1.0, s))
        beta = np.where(point, tb, ra * rb / np.where(point, 1.0, s))
    return alpha, beta


@dataclass(frozen=True)
class FrictionLines:
    r"""How drive-train friction enters the rows at N points (``docs/theory/friction.md``).

    The friction torque of drum ``i`` is ``f_c sign(k_i) + f_v k_i sqrt(x)`` (``k_i`` the drum
    rate, ``x = s_dot^2``, ``s_dot >= 0``). The Coulomb term is exact: the sign of ``k_i``, or at
    rest and where ``k_i`` is zero the whole band (both torque rows tightened by ``f_c``). In a
    torque row where the viscous term costs torque ``sqrt(x)`` is replaced by its tangent at
    ``tangent`` (above it for every ``x``), where it helps by the chord on each interval of
    ``chords`` (one row per chord; below ``sqrt`` on that interval): every row is then tighter
    than the true one for ``x`` in ``[0, x_max]``, where ``x_max`` bounds ``x`` — conservative,
    exact at the tangent point and at the chords' ends.

    Attributes
    ----------
    rest : ndarray of bool, shape (N,)
        The drums are at rest (``x = 0``): the Coulomb band.
    tangent : ndarray, shape (N,)
        Tangent point of the costing rows [unit^2/s^2].
    chords : ndarray, shape (N, J, 2)
        Intervals ``[x_a, x_b]`` of the chords of the helping rows; their union must cover
        ``[0, x_max]`` [unit^2/s^2].
    x_max : ndarray, shape (N,)
        Upper bound on ``x`` [unit^2/s^2] (``inf`` allowed only without viscous friction).
    """

    rest: np.ndarray
    tangent: np.ndarray
    chords: np.ndarray
    x_max: np.ndarray

    @classmethod
    def at_rest(cls, N: int) -> "FrictionLines":
        """Every point at rest (``x = 0``): the Coulomb band, no viscous torque. Exact."""
        z = np.zeros(N)
        return cls(np.ones(N, dtype=bool), z, np.zeros((N, 1, 2)), z)

    @classmethod
    def at_speeds(cls, x) -> "FrictionLines":
        """Exact at the squared speeds ``x`` (shape (N,)), for LPs that fix ``x`` there: the
        lines pass through ``(x, sqrt(x))``; the band where ``x = 0``."""
        x = np.asarray(x, dtype=float)
        return cls(x <= 0, x.copy(), np.stack([x, x], axis=-1)[:, None, :], x.copy())

    @classmethod
    def coulomb_only(cls, N: int, rest=None) -> "FrictionLines":
        """The Coulomb torque alone (the viscous term dropped: NOT conservative with viscous
        friction; a starting point of the iterations), any ``x``."""
        z = np.zeros(N)
        return cls(np.zeros(N, dtype=bool) if rest is None else np.asarray(rest, bool), z,
                   np.zeros((N, 1, 2)), np.full(N, np.inf))

    @classmethod
    def on_range(cls, x_hi) -> "FrictionLines":
        """Conservative on ``[0, x_hi]`` (shape (N,)): the chord on it, the tangent at
        ``x_hi / 4`` (which errs by ``sqrt(x_hi) / 4`` at both ends)."""
        x_hi = np.asarray(x_hi, dtype=float)
        z = np.zeros_like(x_hi)
        return cls(np.zeros(x_hi.shape, dtype=bool), x_hi / 4.0, np.stack([z, x_hi], axis=-1)[:, None, :], x_hi)

    @classmethod
    def around(cls, x_prev, x_max, rest=None, tangent=None) -> "FrictionLines":
        """Exact at ``x_prev`` (shape (N,)), conservative on ``[0, x_max]``: the tangent at
        ``x_prev`` (or at ``tangent`` where given) and the chords on ``[0, x_prev]`` and
        ``[x_prev, x_max]`` (the convex-concave iteration of the time-optimal motion)."""
        x_prev = np.asarray(x_prev, dtype=float)
        x_max = np.maximum(np.asarray(x_max, dtype=float), x_prev)
        z = np.zeros_like(x_prev)
        chords = np.stack([np.stack([z, x_prev], axis=-1), np.stack([x_prev, x_max], axis=-1)], axis=1)
        return cls(np.zeros(x_prev.shape, dtype=bool) if rest is None else np.asarray(rest, bool),
                   x_prev.copy() if tangent is None else np.asarray(tangent, dtype=float), chords, x_max)

    def subset(self, sel) -> "FrictionLines":
        return FrictionLines(self.rest[sel], self.tangent[sel], self.chords[sel], self.x_max[sel])


def _with_friction(cons: "Constraints", robot: Robot, lines: FrictionLines) -> "Constraints":
    """``cons`` with the torque rows ``|c + f| <= c_max`` of :class:`FrictionLines` (the full
    model's torque rows replaced; the simplified model's torque bounds become rows, its ``c``
    the net drum torque ``r tau + I alpha``)."""
    N, m = cons.N, cons.m
    if lines.rest.shape != (N,):
        raise ValueError(f"friction: lines for {lines.rest.shape[0]} points, the sample has {N}")
    fc = np.asarray(robot.friction_coulomb, dtype=float)
    fv = np.asarray(robot.friction_viscous, dtype=float)
    kk = cons.drum_rate
    big = np.max(np.abs(kk), axis=1, keepdims=True)
    band = lines.rest[:, None] | (np.abs(kk) <= 1e-9 * big) | ~np.isfinite(kk)
    sgn = np.where(band, 0.0, np.sign(kk))
    c_up = np.where(band, fc, fc * sgn)  # Coulomb torque of the upper row, the worse side on the band
    c_lo = np.where(band, fc, -fc * sgn)
    v = np.where(band & (lines.rest[:, None]), 0.0, fv * np.where(np.isfinite(kk), kk, 0.0))  # f_v k
    at, bt = _tangent(lines.tangent)
    J = lines.chords.shape[1] if np.any(v != 0) else 1
    T = cons.torque_map
    cmax = np.broadcast_to(robot.torque_max, (N, m))
    rows, rhs = [], []
    for j in range(J):
        ac, bc = _chord(lines.chords[:, j, 0], lines.chords[:, j, 1])
        # upper row T z + v l(x) <= c_max - c_up: the tangent where v > 0 (it costs), else the chord
        a_u = np.where(v > 0, at[:, None], ac[:, None])
        b_u = np.where(v > 0, bt[:, None], bc[:, None])
        up = T.copy()
        up[:, :, X] += v * a_u
        # lower row -T z - v l(x) <= c_max - c_lo: the tangent where v < 0
        a_l = np.where(v < 0, at[:, None], ac[:, None])
        b_l = np.where(v < 0, bt[:, None], bc[:, None])
        lo = -T
        lo[:, :, X] -= v * a_l
        rows += [up, lo]
        rhs += [cmax - c_up - v * b_u, cmax - c_lo + v * b_l]
    A_ub = np.concatenate(rows, axis=1) * cons.scale
    b_ub = np.concatenate(rhs, axis=1)
    lower, upper = cons.lower.copy(), cons.upper.copy()
    if cons.model == "simplified":  # the torques are rows now; c is the net drum torque
        lower[:, 2 + m:], upper[:, 2 + m:] = -np.inf, np.inf
    with np.errstate(invalid="ignore", divide="ignore"):
        upper[:, X] = np.minimum(upper[:, X], np.asarray(lines.x_max, dtype=float) / cons.scale[X])
    return replace(cons, A_ub=A_ub, b_ub=b_ub, lower=lower, upper=upper, friction=(fc * sgn, v))


#: The viscous iterations of :func:`friction_reach`: largest number of passes, and the relative
#: width of the bracket at which they stop.
VISCOUS_MAX_PASSES = 40
VISCOUS_RTOL = 1e-4


def friction_reach(rows, sel, u0, du, dx, t0, solver=None, viscous: bool = True, known_feasible: bool = False) -> dict:
    r"""How far along a segment from rest the motion stays admissible with friction.

    At each point the largest ``t`` such that every point of the segment from ``(u0, 0)`` to
    ``(u0 + t du, t dx)`` (``dx > 0``) is admissible under the true rows with friction.

    Coulomb friction alone: the rows of a moving drum (the sign of ``k``) are linear, one LP over
    both ends (:meth:`Constraints.segment`) is exact for ``x > 0`` (the start, at rest, is the
    caller's: the band is tighter there). Viscous friction: for a trial ``T`` the rows are
    linearised conservatively on ``[0, T dx]`` (:meth:`FrictionLines.on_range`); the LP's answer
    ``t <= T`` is guaranteed. ``T`` is bracketed between a value whose whole segment is guaranteed
    (``t = T``) and one whose is not, by bisection in ``log T``; the answer is the largest ``t``
    found (conservative: the linearisation errs by at most a quarter of the viscous torque at
    ``T dx`` at both ends).

    Parameters
    ----------
    rows : callable
        ``rows(lines, sel)`` of :meth:`FullModel.with_lines`.
    sel : ndarray of int, shape (n,)
        The points.
    u0, du, dx : ndarray, shape (n,)
        Physical start acceleration and direction.
    t0 : ndarray, shape (n,), or None
        A first trial ``T`` (the Coulomb-only answer, say); where not finite and positive, 1
        (or the motor speed cap).
    solver : {'reference', 'fast'}, optional
        LP backend.
    viscous : bool
        False: the one exact LP.
    known_feasible : bool
        The start is known admissible (rest held): LPs the fast backend calls infeasible are
        solved again by the reference (:func:`solve_feasible`).

    Returns
    -------
    dict
        ``t`` (n,) (``inf`` unbounded, NaN infeasible), ``z`` (n, k) the physical variables at the
        segment's end, ``iterations`` (n,) and ``convergence`` (n,) (final relative bracket; 0
        when exact).
    """
    sel = np.asarray(sel)
    n = sel.size
    u0, du, dx = (np.broadcast_to(np.asarray(q, dtype=float), (n,)).copy() for q in (u0, du, dx))
    if not viscous:
        c = rows(FrictionLines.coulomb_only(n), sel)
        sol = (solve_feasible if known_feasible else solve)(c.segment(u0, du, dx), solver)
        t = np.where(sol.status == STATUS_OPTIMAL, sol.x[:, 0], np.where(sol.status == _UNBOUNDED, np.inf, np.nan))
        z = _segment_end(c, sol.x, u0, du, dx, t)
        return {"t": t, "z": z, "iterations": np.ones(n, dtype=int), "convergence": np.zeros(n)}
    base = rows(FrictionLines.coulomb_only(n), sel)
    k = base.size
    T = np.full(n, np.nan) if t0 is None else np.asarray(t0, dtype=float).copy()
    big = np.where(dx > 0, 1e6 * base.scale[X] / np.where(dx > 0, dx, 1.0), 1e6)
    T = np.where(np.isfinite(T) & (T > 0), T, np.minimum(big, 1.0))
    cap = np.where(dx > 0, base.upper[:, X] * base.scale[X] / np.where(dx > 0, dx, 1.0), np.inf)
    T = np.minimum(T, cap)
    T_first = T.copy()
    lo, hi, best = np.zeros(n), np.full(n, np.inf), np.full(n, np.nan)
    z_best = np.full((n, k), np.nan)
    its, conv = np.zeros(n, dtype=int), np.full(n, np.inf)
    active = T > 0
    for _ in range(VISCOUS_MAX_PASSES):
        a = np.flatnonzero(active)
        if not a.size:
            break
        Ta = T[a]
        c = rows(FrictionLines.on_range(Ta * dx[a]), sel[a])
        sol = solve(c.segment(u0[a], Ta * du[a], Ta * dx[a]), solver)
        its[a] += 1
        feas = sol.status == STATUS_OPTIMAL
        f = np.where(feas, np.clip(sol.x[:, 0], 0.0, 1.0), 0.0)
        val = f * Ta
        better = feas & ~(val <= best[a])
        if better.any():
            bi = a[better]
            best[bi] = val[better]
            z_best[bi] = _segment_end(c.subset(np.flatnonzero(better)), sol.x[better], u0[bi], du[bi], dx[bi], val[better])
        full = feas & (f >= 1.0 - 1e-9)
        lo[a[full]] = np.maximum(lo[a[full]], Ta[full])
        hi[a[~full]] = np.minimum(hi[a[~full]], Ta[~full])
        la, ha = lo[a], hi[a]
        nxt = np.where(np.isinf(ha), 4.0 * Ta,
                       np.where(la > 0, np.sqrt(la * np.where(np.isinf(ha), 1.0, ha)),
                                np.where(feas & (val > 0), val, Ta / 16.0)))
        T[a] = np.minimum(nxt, cap[a])
        width = np.where(la > 0, ha / np.where(la > 0, la, 1.0) - 1.0, np.inf)
        conv[a] = width
        capped = full & (Ta >= cap[a] * (1 - 1e-12))
        stop = capped | (width <= VISCOUS_RTOL) | ((la <= 0) & (Ta < 1e-12 * T_first[a]))
        stop |= np.isinf(ha) & (Ta >= big[a])  # no end in sight: unbounded
        conv[a[capped]] = 0.0
        active[a[stop]] = False
    t = np.where(np.isinf(hi) & (T >= big) & (lo > 0), np.inf, np.where(np.isnan(best), 0.0, best))
    return {"t": t, "z": z_best, "iterations": its, "convergence": conv}


def _segment_end(c, sol_x, u0, du, dx, t):
    """The physical ``z`` at the end of :meth:`Constraints.segment` solutions."""
    n, k = c.N, c.size
    w = k - 2
    z = np.full((n, k), np.nan)
    ok = np.isfinite(t)
    z[:, U] = u0 + np.where(ok, t, 0.0) * du
    z[:, X] = np.where(ok, t, 0.0) * dx
    if sol_x.shape[1] >= 1 + 2 * w:
        z[:, 2:] = np.where(ok[:, None], sol_x[:, 1 + w:1 + 2 * w], np.nan)
    z[~ok] = np.nan
    return z


# ------------------------------------------------------------------------------ shared terms
@dataclass(frozen=True)
class _Terms:
    """Per-point quantities both models share."""

    geo: PoseGeometry
    qp: np.ndarray  # (N, n) q'
    Mqp: np.ndarray  # (N, n) M q'
    bias: np.ndarray  # (N, n) M q'' + [0; w' x I_w w']
    wg: np.ndarray  # (n,) gravity wrench
    k: np.ndarray  # (N, m)
    dk: np.ndarray  # (N, m)
    cap2: np.ndarray  # (N,)
    Iw: np.ndarray | None  # (N, r, r)


def _cross(a, b):
    """Row-wise a x b on the last axis; in the plane ``a`` is the scalar rate (..., 1) and ``b`` a vector."""
    if b.shape[-1] == 2:
        return a * np.stack([-b[..., 1], b[..., 0]], axis=-1)
    return np.cross(a, b)


def _terms(robot: Robot, sample) -> _Terms:
    geo = pose_geometry(robot, sample.poses(robot))
    N, m, d = sample.N, robot.m, robot.d
    p1, p2 = sample.tangent, sample.tangent_derivative
    lin1, lin2 = robot.mass * p1, robot.mass * p2
    if robot.is_rigid:
        w1, w2 = sample.angular_rate, sample.angular_rate_derivative
        rw = geo.attachments
        if d == 2:
            Iw = np.broadcast_to(np.asarray(robot.inertia, dtype=float).reshape(1, 1), (N, 1, 1))
            ang1, ang2 = Iw[:, :, 0] * w1, Iw[:, :, 0] * w2
            W1, W2 = w1[:, None, :], w2[:, None, :]
        else:
            R = geo.rotations
            Iw = R @ np.asarray(robot.inertia, dtype=float) @ np.swapaxes(R, 1, 2)
            Iw1 = np.einsum("nij,nj->ni", Iw, w1)
            ang1 = Iw1
            ang2 = np.einsum("nij,nj->ni", Iw, w2) + np.cross(w1, Iw1)
            W1, W2 = np.broadcast_to(w1[:, None, :], rw.shape), np.broadcast_to(w2[:, None, :], rw.shape)
        beta = p1[:, None, :] + _cross(W1, rw)
        gamma = p2[:, None, :] + _cross(W2, rw) + _cross(W1, _cross(W1, rw))
        qp = np.concatenate([p1, w1], axis=1)
        Mqp = np.concatenate([lin1, ang1], axis=1)
        bias = np.concatenate([lin2, ang2], axis=1)
        wg = np.concatenate([robot.mass * robot.gravity, np.zeros(robot.rotational_dof)])
    else:
        Iw = None
        beta = np.broadcast_to(p1[:, None, :], (N, m, d))
        gamma = np.broadcast_to(p2[:, None, :], (N, m, d))
        qp, Mqp, bias = p1, lin1, lin2
        wg = robot.mass * robot.gravity
    Uv, lengths, r = geo.unit_vectors, geo.lengths, robot.drum_radius
    with np.errstate(invalid="ignore", divide="ignore"):
        ub = np.einsum("nmd,nmd->nm", Uv, beta)
        ug = np.einsum("nmd,nmd->nm", Uv, gamma)
        k = ub / r
        dk = (ug - (np.einsum("nmd,nmd->nm", beta, beta) - ub**2) / lengths) / r
        cap = np.where(np.abs(k) > 0, robot.speed_max / np.abs(k), np.inf)
    cap = np.min(np.where(np.isnan(cap), np.inf, cap), axis=1)
    bad = geo.status != "ok"
    k[bad], dk[bad], cap[bad] = 0.0, 0.0, np.inf
    return _Terms(geo, qp, Mqp, bias, wg, k, dk, cap**2, Iw)


def _scale_points(robot: Robot, t: _Terms) -> tuple[np.ndarray, np.ndarray]:
    """Per-point candidates of ``u_ref`` and ``x_ref`` (:func:`_scale`): the finite positive ones
    of the valid points, in point order."""
    ok = t.geo.status == "ok"
    if not ok.any():
        return np.zeros(0), np.zeros(0)
    F = float(np.max(robot.tension_max))
    c_max = float(np.min(robot.torque_max))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        # the acceleration the tensions give the platform, or the torques the drums, if lower
        u_pt = np.minimum(F / np.max(np.abs(t.Mqp[ok]), axis=1),
                          c_max / np.max(robot.drum_inertia * np.abs(t.k[ok]), axis=1))
        x_curve = F / np.max(np.abs(t.bias[ok]), axis=1)
        x_drum = c_max / np.max(robot.drum_inertia * np.abs(t.dk[ok]), axis=1)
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


def chunk_slices(N: int, chunk: int | None = None) -> list[slice]:
    """Consecutive slices of at most ``chunk`` (:data:`CHUNK_POINTS` by default) of ``range(N)``."""
    chunk = int(chunk or CHUNK_POINTS)
    if chunk < 1:
        raise ValueError(f"chunk: expected a whole number >= 1 (points), got {chunk}")
    return [slice(a, min(a + chunk, N)) for a in range(0, N, chunk)] or [slice(0, 0)]


def _finish(A_eq, b_eq, A_ub, b_ub, lower, upper, scale):
    """Arrays over ``z~ = z / scale``: each equality row divided by its largest coefficient over
    ``(u~, x~, w)``, then the force columns (powers of two) scaled and the row divided again by
    the power of two nearest its largest coefficient; each inequality row divided by the power
    of two nearest its largest coefficient. Every step after the first is exact, so
    a robot whose limits are near 1 in its units has the rows it had before the force units, to
    the bit, and the rows of any robot are the same in every unit system up to rounding."""
    uv = np.ones_like(scale)
    uv[U], uv[X] = scale[U], scale[X]
    A_eq, b_eq = _normalise(A_eq * uv, b_eq)
    A_eq, b_eq = _normalise(A_eq * (scale / uv), b_eq, exact=True)
    A_ub, b_ub = _normalise(A_ub * scale, b_ub, exact=True)
    return A_eq, b_eq, A_ub, b_ub, lower / scale, upper / scale


def _normalise(A, b, exact: bool = False):
    """Divide each row of ``A z = b`` by its largest coefficient (zero rows left alone); with
    ``exact``, by the power of two nearest to it (no rounding)."""
    scale = np.max(np.abs(A), axis=2) if A.shape[1] else np.ones(A.shape[:2])
    scale = np.where(np.isfinite(scale) & (scale > 0), scale, 1.0)
    if exact:
        scale = 2.0 ** np.round(np.log2(scale))
    return A / scale[:, :, None], b / scale


def _tightened(robot: Robot, margin: float) -> Robot:
    if not margin:
        return robot
    span = robot.tension_max - robot.tension_min
    return robot.replace(tension_min=robot.tension_min + margin * span, tension_max=robot.tension_max - margin * span,
                         torque_max=(1.0 - margin) * robot.torque_max, speed_max=(1.0 - margin) * robot.speed_max)


class _Model:
    name: str

    def __init__(self, robot: Robot):
        self.robot = robot

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.robot!r})"

    def constraints(self, sample, margin: float = 0.0, friction: FrictionLines | None = None) -> Constraints:
        """The constraints at every point of ``sample``.

        Parameters
        ----------
        sample : cdpr.paths.PathSample
            The path at N points.
        margin : float
            Fraction by which the tension range, the torque limits and the speed limits are
            tightened (``0``: the robot's own limits).
        friction : FrictionLines, optional
            How drive-train friction enters the torque rows; required for a robot with friction
            (ignored without: the rows are then bit for bit the frictionless ones).

        Returns
        -------
        Constraints

        Raises
        ------
        RobotError
            For a robot with drive-train friction and no ``friction`` lines (the rows would
            otherwise be optimistic).
        """
        robot = self._robot_for(sample, margin, friction)
        t = _terms(robot, sample)
        return self._friction(self._build(robot, t, sample), robot, friction)

    def chunks(self, sample, margin: float = 0.0, chunk: int | None = None, frictionless_rows: bool = False):
        """The constraints of ``sample`` chunk by chunk, so that memory stays bounded.

        Each chunk is built for the robot and with the column scales of the whole sample (the
        equivalent robot of heavy cables over every pose, the medians of :func:`_scale` over
        every point), so the rows of each point are those of :meth:`constraints` on the whole
        sample, bit for bit.

        Parameters
        ----------
        sample : cdpr.paths.PathSample
        margin : float
        chunk : int, optional
            Points per chunk (:data:`CHUNK_POINTS` by default).
        frictionless_rows : bool
            For a robot with friction: its rows without friction lines (those :meth:`with_lines`
            starts from), for a caller that replaces the torque rows itself; otherwise such a
            robot is refused as by :meth:`constraints` without lines.

        Yields
        ------
        (slice, Constraints)
            The points of the chunk in ``sample`` and their constraints.
        """
        slices = chunk_slices(sample.N, chunk)
        robot = self._robot_for(sample, margin, True if frictionless_rows else None)
        if len(slices) == 1:
            yield slices[0], self._build(robot, _terms(robot, sample), sample)
            return
        parts_u, parts_x, any_ok = [], [], False
        for sl in slices:
            t = _terms(robot, sample.subset(sl))
            u_pt, x_pt = _scale_points(robot, t)
            parts_u.append(u_pt)
            parts_x.append(x_pt)
            any_ok = any_ok or bool(np.any(t.geo.status == "ok"))
        k = 2 + robot.m if self.name == "full" else 2 + 2 * robot.m
        scale = _scale_from(robot, np.concatenate(parts_u), np.concatenate(parts_x), any_ok, k,
                            float(np.ptp(sample.s)) if sample.N else 0.0)
        del parts_u, parts_x
        for sl in slices:
            sub = sample.subset(sl)
            yield sl, self._build(robot, _terms(robot, sub), sub, scale)

    def with_lines(self, sample, margin: float = 0.0):
        """The rows of ``sample`` built once, friction added per call: a function
        ``(lines, sel=None) -> Constraints`` of the points ``sel`` (indices; all by default) with
        the :class:`FrictionLines` ``lines`` of those points (ignored without friction), for the
        iterations that change only the friction lines."""
        robot = self._robot_for(sample, margin, friction=True)
        base = self._build(robot, _terms(robot, sample), sample)
        has = self.robot.has_friction

        def rows(lines: FrictionLines, sel=None) -> Constraints:
            c = base if sel is None else base.subset(sel)
            return _with_friction(c, robot, lines) if has else c

        return rows

    def _friction(self, cons: Constraints, robot: Robot, friction) -> Constraints:
        if friction is None or not self.robot.has_friction:
            return cons
        return _with_friction(cons, robot, friction)

    def _robot_for(self, sample, margin: float, friction=None) -> Robot:
        """The robot the rows are built for: friction only with its lines (:class:`FrictionLines`),
        heavy cables as the equivalent rigid robot over the sample's poses (:mod:`cdpr.cable_mass`),
        the limits tightened by ``margin``."""
        if friction is None:
            self.robot.require_frictionless("the constraints without friction lines (cdpr.formulation.FrictionLines)")
        robot = self.robot
        if robot.has_cable_mass:
            from .cable_mass import with_cable_mass

            robot = with_cable_mass(robot, sample.poses(robot))
        return _tightened(robot, float(margin))

    def _build(self, robot, t, sample, scale=None) -> Constraints:  # pragma: no cover - abstract
        raise NotImplementedError


class FullModel(_Model):
    """Newton-Euler of the platform with the drum equations as torque rows (module docstring).

    Variables ``z = [u, x, tau]`` (``k = m + 2``); ``n`` equality rows, ``2 m`` inequality rows.

    Parameters
    ----------
    robot : Robot
    """

    name = "full"

    def _build(self, robot, t, sample, scale=None) -> Constraints:
        N, m, n = t.k.shape[0], robot.m, robot.n
        I, r = robot.drum_inertia, robot.drum_radius
        k = 2 + m
        A_eq = np.zeros((N, n, k))
        A_eq[:, :, U] = -t.Mqp
        A_eq[:, :, X] = -t.bias
        A_eq[:, :, 2:] = t.geo.structure
        b_eq = np.broadcast_to(-t.wg, (N, n)).copy()
        C = np.zeros((N, m, k))  # c = r tau + I (k u + k' x)
        C[:, :, U] = I * t.k
        C[:, :, X] = I * t.dk
        C[:, :, 2:] = np.eye(m) * r
        cmax = np.broadcast_to(robot.torque_max, (N, m))
        A_ub = np.concatenate([C, -C], axis=1)
        b_ub = np.concatenate([cmax, cmax], axis=1)
        lower = np.concatenate([np.full((N, 1), -np.inf), np.zeros((N, 1)),
                                np.broadcast_to(robot.tension_min, (N, m))], axis=1)
        upper = np.concatenate([np.full((N, 1), np.inf), t.cap2[:, None],
                                np.broadcast_to(robot.tension_max, (N, m))], axis=1)
        if scale is None:
            scale = _scale(robot, t, k, float(np.ptp(sample.s)) if sample.N else 0.0)
        A_eq, b_eq, A_ub, b_ub, lower, upper = _finish(A_eq, b_eq, A_ub, b_ub, lower, upper, scale)
        return Constraints(A_eq, b_eq, A_ub, b_ub, lower, upper, C, t.k, t.dk, self.name, t.geo.status, m, scale)


class SimplifiedModel(_Model):
    """The one-degree-of-freedom model along the path: drum, Lagrange and balance equations
    (module docstring).

    Variables ``z = [u, x, tau, c]`` (``k = 2 m + 2``); ``m + n`` equality rows.

    Parameters
    ----------
    robot : Robot
    """

    name = "simplified"

    def reduced(self, sample) -> dict:
        """The model's path quantities at every point of ``sample``.

        Parameters
        ----------
        sample : cdpr.paths.PathSample

        Returns
        -------
        dict
            ``drum_rate`` ``k`` and ``drum_rate_derivative`` ``k'`` (N, m) [rad per unit s,
            per unit s^2]; ``reduced_mass`` ``m_rid`` and ``reduced_mass_derivative`` ``m_rid'``
            (N,) [kg (m/unit s)^2 and per unit s]; ``gravity_force`` ``q'^T w_g`` (N,) [N per unit s].
        """
        t = _terms(self.robot, sample)
        return self._reduced(self.robot, t, sample)

    @staticmethod
    def _reduced(robot, t, sample) -> dict:
        I = robot.drum_inertia
        m_rid = np.einsum("ni,ni->n", t.qp, t.Mqp) + (I * t.k**2).sum(axis=1)
        # d/ds of q'^T M q' is 2 q'^T M q'' (the rotation of I_w adds w'^T [w'] I_w w' - ... = 0)
        lin = robot.mass * np.einsum("nd,nd->n", sample.tangent, sample.tangent_derivative)
        if robot.is_rigid:
            w1, w2 = sample.angular_rate, sample.angular_rate_derivative
            ang = np.einsum("ni,nij,nj->n", w1, t.Iw, w2)
        else:
            ang = 0.0
        dm_rid = 2.0 * (lin + ang + (I * t.k * t.dk).sum(axis=1))
        return {"drum_rate": t.k, "drum_rate_derivative": t.dk, "reduced_mass": m_rid,
                "reduced_mass_derivative": dm_rid, "gravity_force": t.qp @ t.wg}

    def _build(self, robot, t, sample, scale=None) -> Constraints:
        red = self._reduced(robot, t, sample)
        N, m, n = t.k.shape[0], robot.m, robot.n
        I, r = robot.drum_inertia, robot.drum_radius
        k = 2 + 2 * m
        eye = np.eye(m)
        drum = np.zeros((N, m, k))  # c - r tau - I k u - I k' x = 0
        drum[:, :, U] = -I * t.k
        drum[:, :, X] = -I * t.dk
        drum[:, :, 2:2 + m] = -eye * r
        drum[:, :, 2 + m:] = eye
        lag = np.zeros((N, 1, k))  # m_rid u + m_rid' x / 2 - k . c = q'^T w_g
        lag[:, 0, U] = red["reduced_mass"]
        lag[:, 0, X] = 0.5 * red["reduced_mass_derivative"]
        lag[:, 0, 2 + m:] = -t.k
        # the balance across the path: Newton-Euler projected on the complement of q'
        qn = t.qp / np.linalg.norm(t.qp, axis=1, keepdims=True)
        O = np.linalg.svd(qn[:, None, :])[2][:, 1:, :]  # (N, n-1, n), rows orthogonal to q'
        bal = np.zeros((N, n - 1, k))
        bal[:, :, U] = -np.einsum("nji,ni->nj", O, t.Mqp)
        bal[:, :, X] = -np.einsum("nji,ni->nj", O, t.bias)
        bal[:, :, 2:2 + m] = O @ t.geo.structure
        A_eq = np.concatenate([drum, lag, bal], axis=1)
        b_eq = np.concatenate([np.zeros((N, m)), red["gravity_force"][:, None], -O @ t.wg], axis=1)
        cmax = np.broadcast_to(robot.torque_max, (N, m))
        lower = np.concatenate([np.full((N, 1), -np.inf), np.zeros((N, 1)),
                                np.broadcast_to(robot.tension_min, (N, m)), -cmax], axis=1)
        upper = np.concatenate([np.full((N, 1), np.inf), t.cap2[:, None],
                                np.broadcast_to(robot.tension_max, (N, m)), cmax], axis=1)
        C = np.zeros((N, m, k))
        C[:, :, 2 + m:] = eye
        if scale is None:
            scale = _scale(robot, t, k, float(np.ptp(sample.s)) if sample.N else 0.0)
        A_eq, b_eq, A_ub, b_ub, lower, upper = _finish(A_eq, b_eq, np.zeros((N, 0, k)), np.zeros((N, 0)), lower,
                                                       upper, scale)
        return Constraints(A_eq, b_eq, A_ub, b_ub, lower, upper, C, t.k, t.dk,
                           self.name, t.geo.status, m, scale)


def model(robot: Robot, name: str = "full") -> FullModel | SimplifiedModel:
    """The model object called ``name`` for ``robot``.

    Parameters
    ----------
    name : {'full', 'simplified'}
    """
    if name == "full":
        return FullModel(robot)
    if name == "simplified":
        return SimplifiedModel(robot)
    raise ValueError(f"model: expected one of {', '.join(MODELS)}, got {name!r}")


def constraints(robot: Robot, sample, model_name: str = "full", margin: float = 0.0,
                friction: FrictionLines | None = None) -> Constraints:
    """Shorthand for ``model(robot, model_name).constraints(sample, margin)``.

    Parameters
    ----------
    sample : cdpr.paths.PathSample
    model_name : {'full', 'simplified'}
    margin : float
        Fraction by which the limits are tightened.
    friction : FrictionLines, optional
        Required for a robot with drive-train friction.
    """
    return model(robot, model_name).constraints(sample, margin, friction)
