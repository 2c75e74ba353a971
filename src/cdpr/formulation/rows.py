"""The linear rows of a motion at N points, and the samples they are built from.

:class:`Constraints` holds the rows over ``z = [u, x, w]`` (columns :data:`U`, :data:`X`) with the
LPs an analysis builds from them; :func:`line_sample` and :func:`path_sample` give the
:class:`cdpr.paths.PathSample` of a straight motion or of any path; :func:`solve_feasible` solves
LPs known to be feasible; :func:`chunk_slices` cuts N points into chunks of
:data:`cdpr.formulation.CHUNK_POINTS`. The physics of the rows is in :mod:`cdpr.formulation.models`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .._reduce import max_abs_last
from ..solvers import DEFAULT_SOLVER, STATUS_ERROR, STATUS_INFEASIBLE, LinearProgram, LPSolution, solve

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
    from ..paths import PathSample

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
        sel = _indices(sel, self.N)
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


def chunk_slices(N: int, chunk: int | None = None) -> list[slice]:
    """Consecutive slices of at most ``chunk`` (:data:`CHUNK_POINTS` by default) of ``range(N)``."""
    # read through the package: CHUNK_POINTS lives there, and a change to it (a test's, a user's) counts
    from .. import formulation

    chunk = int(chunk or formulation.CHUNK_POINTS)
    if chunk < 1:
        raise ValueError(f"chunk: expected a whole number >= 1 (points), got {chunk}")
    return [slice(a, min(a + chunk, N)) for a in range(0, N, chunk)] or [slice(0, 0)]


def _normalise(A, b, exact: bool = False, in_place: bool = False):
    """Divide each row of ``A z = b`` by its largest coefficient (zero rows left alone); with
    ``exact``, by the power of two nearest to it (no rounding). ``in_place``: into ``A`` and ``b``
    themselves (arrays of the caller's own)."""
    scale = max_abs_last(A) if A.shape[1] else np.ones(A.shape[:2])
    scale = np.where(np.isfinite(scale) & (scale > 0), scale, 1.0)
    if exact:
        scale = 2.0 ** np.round(np.log2(scale))
    if in_place:
        np.divide(A, scale[:, :, None], out=A)
        np.divide(b, scale, out=b)
        return A, b
    return A / scale[:, :, None], b / scale


def _indices(sel, N):
    """``sel`` (indices, a mask or a slice of N points) as an array of indices."""
    a = np.asarray(sel)
    if a.dtype.kind in "iu" and a.ndim == 1:
        return a  # (an arange of all N points would cost N for every subset of a large batch)
    return np.atleast_1d(np.arange(N)[sel])
