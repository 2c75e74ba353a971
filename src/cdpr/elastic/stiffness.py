r"""Stiffness of the platform on elastic cables, and its natural frequencies.

A cable of axial stiffness ``EA`` [N] and unstretched length ``l0`` stretched to ``l`` pulls with
``tau = EA (l - l0) / l0``. At a pose and a tension distribution the unstretched lengths are
``l0 = l / (1 + tau / EA)``; holding them fixed (drums locked), a small platform displacement
``dx = (dp, dtheta)`` (``dtheta`` a small rotation vector in the world frame; an angle in the
plane) changes the cables' wrench by ``-K dx``. Per cable, with ``k_i = EA_i / l0_i`` (the axial
stiffness), ``u_i`` the unit vector, ``r_i`` the attachment point relative to the centre of mass
(world frame), ``f_i = tau_i u_i`` and ``[a]`` the cross-product matrix of ``a``,

.. math::

    A_i = k_i u_i u_i^T + \frac{\tau_i}{l_i} (I - u_i u_i^T), \qquad
    K = \sum_i \begin{bmatrix} A_i & -A_i [r_i] \\ [r_i] A_i & -[r_i] A_i [r_i] - [f_i][r_i]
    \end{bmatrix}.

The first term of ``A_i`` is the axial stiffness (``S diag(EA/l0) S^T`` summed over the cables),
the second the geometric stiffness of a tensioned string turning about its anchor, and the last
block term the change of the moment arms as the platform turns. At a static equilibrium (zero
net moment) ``K`` is symmetric. The restoring stiffness ``K`` is what the tests hold against
finite differences of the elastic cable forces.

With the drums free (motors holding constant torque, no position control), the drum angles
``beta_i`` join the coordinates: reeling in ``dbeta_i`` shortens ``l0_i`` by ``r_i dbeta_i``, so
``dtau_i = k_i dl_i + k_i (l_i / l0_i) r_i dbeta_i`` and the drum equation
``I_i beta_i'' = c_i - r_i tau_i`` adds the rows and columns of :func:`drum_coupled_stiffness`.
Free drums let the platform drift where no cable stretches: those modes have (near) zero or
negative stiffness and are reported with frequency 0 or NaN.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics import gravity_wrench, mass_matrix
from ..kinematics import split_pose, structure_matrix
from ..robot import Robot, RobotError

__all__ = [
    "unstretched_lengths",
    "elastic_tensions",
    "elastic_wrench",
    "stiffness_matrix",
    "drum_coupled_stiffness",
    "Modes",
    "natural_frequencies",
    "platform_stiffness",
]

DRUMS = ("locked", "free")


def _skew(a: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _require_elastic(robot: Robot) -> np.ndarray:
    EA = robot.cable_stiffness
    rigid = ~np.isfinite(EA)
    if rigid.any():
        name = robot.cable_names[int(np.argmax(rigid))]
        raise RobotError(f"cables.{name}.cable_stiffness: needed for a stiffness [N] (omitted means a rigid cable)")
    return EA


def _geometry3(robot: Robot, pose):
    """Cable vectors, lengths, unit vectors and world attachment offsets embedded in 3-D."""
    p, R = split_pose(robot, pose)
    rw = robot.attachments @ R.T
    L = robot.anchors - p - rw
    lengths = np.linalg.norm(L, axis=1)
    if np.any(lengths == 0):
        raise RobotError(f"pose: a cable has zero length at {np.asarray(pose).tolist()} m")
    U = L / lengths[:, None]
    if robot.d == 2:
        pad = lambda a: np.concatenate([a, np.zeros((a.shape[0], 1))], axis=1)  # noqa: E731
        return pad(U), lengths, pad(rw)
    return U, lengths, rw


def _dofs(robot: Robot) -> list:
    """Rows of the 6-dof (force, moment) wrench that the robot's coordinates use."""
    if robot.d == 2:
        return [0, 1, 5] if robot.is_rigid else [0, 1]
    return list(range(6)) if robot.is_rigid else [0, 1, 2]


def unstretched_lengths(robot: Robot, pose, tension) -> np.ndarray:
    """Unstretched cable lengths ``l0 = l / (1 + tau / EA)`` that give ``tension`` at ``pose``, shape (m,) [m]."""
    EA = _require_elastic(robot)
    _, lengths, _ = _geometry3(robot, pose)
    return lengths / (1.0 + np.asarray(tension, dtype=float) / EA)


def elastic_tensions(robot: Robot, pose, unstretched) -> np.ndarray:
    """Tensions of elastic cables of unstretched lengths ``unstretched`` at ``pose``, shape (m,) [N].

    A cable shorter than its unstretched length is slack (zero tension).
    """
    EA = _require_elastic(robot)
    _, lengths, _ = _geometry3(robot, pose)
    l0 = np.asarray(unstretched, dtype=float)
    return EA * np.maximum(lengths - l0, 0.0) / l0


def elastic_wrench(robot: Robot, pose, unstretched) -> np.ndarray:
    """Wrench ``S tau`` of the elastic cables on the platform, shape (n,) [N, N m]."""
    return structure_matrix(robot, pose) @ elastic_tensions(robot, pose, unstretched)


def stiffness_matrix(robot: Robot, pose, tension) -> np.ndarray:
    r"""Restoring stiffness of the platform at fixed unstretched lengths (drums locked), shape (n, n).

    Parameters
    ----------
    robot : Robot
        Every cable needs a finite ``cable_stiffness``.
    pose : array_like, shape (n,)
        Platform pose [m, rad].
    tension : array_like, shape (m,)
        Cable tensions at the pose [N] (they set the unstretched lengths and the geometric term).

    Returns
    -------
    ndarray, shape (n, n)
        ``K`` with ``dw = -K dx`` [N/m, N/rad, N m/m, N m/rad] (module docstring); ``dx`` a small
        displacement and rotation (world frame).
    """
    EA = _require_elastic(robot)
    tau = np.asarray(tension, dtype=float).reshape(-1)
    U, lengths, rw = _geometry3(robot, pose)
    l0 = lengths / (1.0 + tau / EA)
    k_axial = EA / l0
    K = np.zeros((6, 6))
    eye = np.eye(3)
    for i in range(robot.m):
        u, r = U[i], rw[i]
        uu = np.outer(u, u)
        A = k_axial[i] * uu + (tau[i] / lengths[i]) * (eye - uu)
        Rx, Fx = _skew(r), _skew(tau[i] * u)
        K[:3, :3] += A
        K[:3, 3:] += -A @ Rx
        K[3:, :3] += Rx @ A
        K[3:, 3:] += -Rx @ A @ Rx - Fx @ Rx
    idx = _dofs(robot)
    return K[np.ix_(idx, idx)]


def drum_coupled_stiffness(robot: Robot, pose, tension) -> np.ndarray:
    r"""Restoring stiffness of platform and drums together (drums free), shape (n + m, n + m).

    Coordinates ``(x, beta)``: the platform displacement and the drum angles (positive reeling in)
    [rad]. Blocks ``[[K, -S diag(k' r)], [-diag(r k) S^T, diag(r^2 k')]]`` with ``k = EA/l0`` and
    ``k' = k l / l0`` (module docstring); slightly non-symmetric, by the factor ``l / l0``.
    """
    EA = _require_elastic(robot)
    tau = np.asarray(tension, dtype=float).reshape(-1)
    K = stiffness_matrix(robot, pose, tau)
    S = structure_matrix(robot, pose)
    _, lengths, _ = _geometry3(robot, pose)
    l0 = lengths / (1.0 + tau / EA)
    k = EA / l0
    kb = k * lengths / l0
    r = robot.drum_radius
    n, m = robot.n, robot.m
    out = np.zeros((n + m, n + m))
    out[:n, :n] = K
    out[:n, n:] = -S * (kb * r)[None, :]
    out[n:, :n] = -(r * k)[:, None] * S.T
    out[n:, n:] = np.diag(r**2 * kb)
    return out


@dataclass(frozen=True)
class Modes:
    """Natural frequencies and mode shapes at one pose.

    Attributes
    ----------
    status : str
        ``'ok'``; ``'infeasible'`` when no tension distribution exists at the pose (then the arrays
        are NaN); ``'singular'`` for a singular pose.
    pose : ndarray, shape (n,)
    tension : ndarray, shape (m,)
        The tension distribution used [N].
    stiffness_matrix : ndarray, shape (n, n)
        Restoring stiffness, drums locked (:func:`stiffness_matrix`).
    frequencies : ndarray, shape (k,)
        Natural frequencies [Hz], ascending; ``k = n`` (drums locked) or ``n + m`` (drums free).
        0 for a neutral mode, NaN for an unstable one (negative stiffness).
    modes : ndarray, shape (k, k)
        Mode shapes as columns (platform coordinates first, then drum angles when free),
        mass-normalised.
    drums : {'locked', 'free'}
    method : str
        Tension distribution method.
    asymmetry : float
        ``|K - K^T| / |K|`` of the matrix the eigenproblem used (0 at an equilibrium, drums locked).
    """

    status: str
    pose: np.ndarray
    tension: np.ndarray
    stiffness_matrix: np.ndarray
    frequencies: np.ndarray
    modes: np.ndarray
    drums: str
    method: str
    asymmetry: float

    @property
    def lowest(self) -> float:
        """The lowest positive natural frequency [Hz] (NaN when none)."""
        f = self.frequencies[np.isfinite(self.frequencies) & (self.frequencies > 0)]
        return float(f[0]) if f.size else float("nan")


def natural_frequencies(robot: Robot, pose, tension, drums: str = "locked"):
    r"""Natural frequencies [Hz] and mass-normalised modes of the platform on elastic cables.

    Parameters
    ----------
    robot, pose, tension
        As for :func:`stiffness_matrix`.
    drums : {'locked', 'free'}
        ``'locked'``: the drums hold the unstretched lengths (a stiff position control), ``n``
        modes of the platform; ``'free'``: the drums turn with their inertia under constant motor
        torque, ``n + m`` modes of platform and drums.

    Returns
    -------
    frequencies : ndarray, shape (k,)
        Ascending [Hz]; 0 for a neutral mode, NaN for an unstable one.
    modes : ndarray, shape (k, k)
        Columns, mass-normalised (``phi^T M phi = 1``).
    asymmetry : float
        Relative asymmetry of the stiffness matrix (the symmetric part is used).
    """
    import scipy.linalg

    if drums not in DRUMS:
        raise ValueError(f"drums: expected one of {', '.join(DRUMS)}, got {drums!r}")
    M = mass_matrix(robot, pose)
    if drums == "locked":
        K = stiffness_matrix(robot, pose, tension)
    else:
        K = drum_coupled_stiffness(robot, pose, tension)
        M = scipy.linalg.block_diag(M, np.diag(robot.drum_inertia))
    nrm = np.linalg.norm(K)
    asym = float(np.linalg.norm(K - K.T) / nrm) if nrm > 0 else 0.0
    lam, vec = scipy.linalg.eigh(0.5 * (K + K.T), M)
    scale = max(float(np.max(np.abs(lam))), np.finfo(float).tiny)
    lam = np.where(np.abs(lam) <= 1e-12 * scale, 0.0, lam)
    with np.errstate(invalid="ignore"):
        freq = np.where(lam >= 0, np.sqrt(np.maximum(lam, 0.0)) / (2 * np.pi), np.nan)
    return freq, vec, asym


def platform_stiffness(robot: Robot, pose, *, method: str = "lp", objective: str = "min-sum",
                       drums: str = "locked", solver: str | None = None) -> Modes:
    """Tensions for the static pose by ``method``, then the stiffness and the natural frequencies.

    Parameters
    ----------
    robot : Robot
    pose : array_like, shape (n,) or (d,)
        Pose [m, rad] (a position alone means the reference orientation).
    method, objective : str
        Tension distribution (:func:`cdpr.tensions.distribute_tensions`) for the static wrench
        ``-w_g`` (the platform at rest under gravity, if any).
    drums : {'locked', 'free'}
    solver : str, optional
        LP backend of the tension distribution.

    Returns
    -------
    Modes
        An infeasible distribution or a singular pose is a status, not an exception.
    """
    from ..kinematics import default_pose
    from ..tensions import distribute_tensions

    _require_elastic(robot)
    q = np.asarray(pose, dtype=float).reshape(-1)
    if q.size == robot.d and robot.n != robot.d:
        q = default_pose(robot, q)
    if q.size != robot.n:
        raise ValueError(f"pose: expected {robot.n} values [m, rad], got {q.size}")
    res = distribute_tensions(robot, q, -gravity_wrench(robot), method=method, objective=objective, solver=solver)
    status = str(res.status[0])
    n = robot.n
    k = n + (robot.m if drums == "free" else 0)
    if status != "ok":
        nan = np.full((n, n), np.nan)
        return Modes(status, q, res.tension[0], nan, np.full(k, np.nan), np.full((k, k), np.nan), drums, method, float("nan"))
    tau = res.tension[0]
    freq, vec, asym = natural_frequencies(robot, q, tau, drums)
    return Modes("ok", q, tau, stiffness_matrix(robot, q, tau), freq, vec, drums, method, asym)

