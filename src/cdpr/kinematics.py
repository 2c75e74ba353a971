r"""Kinematics of a cable robot at a pose: cable vectors, structure matrix, Jacobian, cable
accelerations, forward kinematics and the classification of sec. 2.6 of the thesis.

Conventions (see :mod:`cdpr.glossary`):

* A **pose** is a vector of length ``n``: the position of the platform's centre of mass (``d``
  values, m) followed by the orientation, nothing for a point, the angle ``phi`` (rad) for a planar
  body, the rotation vector (axis times angle, rad) for a spatial body.
* A **twist** is ``(v, omega)``: the centre-of-mass velocity (m/s) and the angular velocity in the
  world frame (rad/s; a scalar in the plane). Accelerations ``(a, alpha)`` likewise.
* ``u_i`` is the unit vector from the attachment point towards the anchor, the direction cable ``i``
  pulls. The structure matrix has columns ``[u_i ; r_i x u_i]`` (eq. 4-6), with ``r_i`` the
  attachment point relative to the centre of mass in the world frame, and ``w = S tau``.
* Cable length rates ``l_dot = J twist`` with ``J = -S^T``; cable accelerations
  ``l_ddot = J (a, alpha) + b(pose, twist)`` with the centripetal term
  ``b_i = (|v_Pi|^2 - (u_i . v_Pi)^2) / l_i - u_i . (omega x (omega x r_i))``, ``v_Pi`` the
  velocity of attachment point ``i``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._reduce import all_last, any_last, sum_last
from .robot import Robot

__all__ = [
    "split_pose",
    "rotation_matrix",
    "attachment_points",
    "cable_vectors",
    "cable_lengths",
    "unit_vectors",
    "structure_matrix",
    "jacobian",
    "cable_length_rates",
    "centripetal_term",
    "cable_accelerations",
    "pose_status",
    "checked_structure_matrices",
    "pose_statuses",
    "rotation_matrices",
    "structure_matrices",
    "in_frame",
    "positions_in_frame",
    "frame_tolerance",
    "pose_geometry",
    "PoseGeometry",
    "classify",
    "forward_kinematics",
    "ForwardKinematicsResult",
    "Classification",
    "default_pose",
]


# ---------------------------------------------------------------------------- orientation
def _rotvec_to_matrix(rv: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(np.asarray(rv, dtype=float).reshape(3)).as_matrix()


def _matrix_to_rotvec(R: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(R).as_rotvec()


def _planar_rotations(phi) -> np.ndarray:
    """Rotation matrices of angles ``phi`` [rad], shape (..., 2, 2)."""
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def split_pose(robot: Robot, pose) -> tuple[np.ndarray, np.ndarray]:
    """Position and rotation matrix of a pose.

    Parameters
    ----------
    robot : Robot
    pose : array_like, shape (n,) or (d,)
        Pose vector (see module docstring). For rigid bodies a position alone (length ``d``) means
        the reference orientation.

    Returns
    -------
    position : ndarray, shape (d,)
        Centre-of-mass position [m].
    rotation : ndarray, shape (d, d)
        Platform orientation (platform frame to world frame).

    Examples
    --------
    A planar rigid platform turned by a quarter turn:

    >>> import numpy as np, cdpr
    >>> from cdpr.kinematics import split_pose
    >>> rigid = cdpr.Robot(motion="planar-rigid", anchors=[[0, 0], [5, 0], [5, 5], [0, 5]], mass=0.08,
    ...                    inertia=0.002, attachments=[[-0.1, 0], [0.1, 0], [0.1, 0], [-0.1, 0]],
    ...                    drum_radius=0.1, drum_inertia=5e-4, tension_min=0.1, tension_max=0.5,
    ...                    torque_max=0.3)
    >>> p, R = split_pose(rigid, [2.5, 2.5, np.pi / 2])
    >>> p.tolist(), np.allclose(R, [[0, -1], [1, 0]])
    ([2.5, 2.5], True)
    """
    q = np.asarray(pose, dtype=float).reshape(-1)
    d = robot.d
    if q.size == d:
        return q.copy(), np.eye(d)
    if q.size != robot.n:
        raise ValueError(f"pose: expected {robot.n} values (or {d} for a position), got {q.size}")
    p = q[:d].copy()
    if d == 2:
        return p, _planar_rotations(q[2])
    return p, _rotvec_to_matrix(q[3:6])


def rotation_matrix(robot: Robot, pose) -> np.ndarray:
    """Orientation of the platform at ``pose``, shape (d, d).

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.kinematics import rotation_matrix
    >>> rigid = cdpr.Robot(motion="planar-rigid", anchors=[[0, 0], [5, 0], [5, 5], [0, 5]], mass=0.08,
    ...                    inertia=0.002, attachments=[[-0.1, 0], [0.1, 0], [0.1, 0], [-0.1, 0]],
    ...                    drum_radius=0.1, drum_inertia=5e-4, tension_min=0.1, tension_max=0.5,
    ...                    torque_max=0.3)
    >>> np.allclose(rotation_matrix(rigid, [1.0, 2.0, np.pi]), -np.eye(2))
    True
    """
    return split_pose(robot, pose)[1]


def default_pose(robot: Robot, position) -> np.ndarray:
    """A full pose vector (length n) from a position, with the reference orientation.

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.kinematics import default_pose
    >>> rigid = cdpr.Robot(motion="planar-rigid", anchors=[[0, 0], [5, 0], [5, 5], [0, 5]], mass=0.08,
    ...                    inertia=0.002, attachments=[[-0.1, 0], [0.1, 0], [0.1, 0], [-0.1, 0]],
    ...                    drum_radius=0.1, drum_inertia=5e-4, tension_min=0.1, tension_max=0.5,
    ...                    torque_max=0.3)
    >>> default_pose(rigid, [1.0, 2.0]).tolist()
    [1.0, 2.0, 0.0]
    """
    q = np.zeros(robot.n)
    q[: robot.d] = np.asarray(position, dtype=float).reshape(-1)
    return q


# ---------------------------------------------------------------------------- geometry
def attachment_points(robot: Robot, pose) -> np.ndarray:
    """Attachment points relative to the centre of mass, world frame; shape (m, d) [m].

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.kinematics import attachment_points
    >>> rigid = cdpr.Robot(motion="planar-rigid", anchors=[[0, 0], [5, 0], [5, 5], [0, 5]], mass=0.08,
    ...                    inertia=0.002, attachments=[[-0.1, 0], [0.1, 0], [0.1, 0], [-0.1, 0]],
    ...                    drum_radius=0.1, drum_inertia=5e-4, tension_min=0.1, tension_max=0.5,
    ...                    torque_max=0.3)
    >>> r = attachment_points(rigid, [2.5, 2.5, np.pi / 2])   # a quarter turn: (-0.1, 0) -> (0, -0.1)
    >>> r.shape, np.allclose(r[:2], [[0.0, -0.1], [0.0, 0.1]])
    ((4, 2), True)
    """
    _, R = split_pose(robot, pose)
    return robot.attachments @ R.T


def cable_vectors(robot: Robot, pose) -> np.ndarray:
    """Vectors from the attachment points to the anchors, world frame; shape (m, d) [m].

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.kinematics import cable_vectors
    >>> cable_vectors(cdpr.load_robot(), [1.0, 2.0]).tolist()
    [[-1.0, -2.0], [4.0, -2.0], [4.0, 3.0], [-1.0, 3.0]]
    """
    p, R = split_pose(robot, pose)
    return robot.anchors - p - robot.attachments @ R.T


def cable_lengths(robot: Robot, pose) -> np.ndarray:
    """Straight-line cable lengths, shape (m,) [m].

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.kinematics import cable_lengths
    >>> np.round(cable_lengths(cdpr.load_robot(), [1.0, 2.0]), 4).tolist()
    [2.2361, 4.4721, 5.0, 3.1623]
    """
    return np.linalg.norm(cable_vectors(robot, pose), axis=1)


def unit_vectors(robot: Robot, pose) -> np.ndarray:
    """Unit vectors ``u_i`` from attachment point towards anchor, shape (m, d).

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.kinematics import unit_vectors
    >>> np.round(unit_vectors(cdpr.load_robot(), [1.0, 2.0]), 4).tolist()
    [[-0.4472, -0.8944], [0.8944, -0.4472], [0.8, 0.6], [-0.3162, 0.9487]]
    """
    L = cable_vectors(robot, pose)
    return L / np.linalg.norm(L, axis=1, keepdims=True)


def _cross(r: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Row-wise r x u; in the plane the scalar z component, shape (m, 1)."""
    if r.shape[1] == 2:
        return (r[:, 0] * u[:, 1] - r[:, 1] * u[:, 0])[:, None]
    return np.cross(r, u)


def structure_matrix(robot: Robot, pose) -> np.ndarray:
    r"""Structure (wrench) matrix ``S`` with columns ``[u_i ; r_i x u_i]``, shape (n, m).

    The wrench the cables apply to the platform (force [N], then moment about the centre of mass
    [N m], world frame) is ``S @ tension``.

    Examples
    --------
    At the centre of the thesis robot's frame every cable pulls along a diagonal:

    >>> import numpy as np, cdpr
    >>> from cdpr.kinematics import structure_matrix
    >>> robot = cdpr.load_robot()
    >>> S = structure_matrix(robot, [2.5, 2.5])
    >>> np.round(S, 4).tolist()
    [[-0.7071, 0.7071, 0.7071, -0.7071], [-0.7071, -0.7071, 0.7071, 0.7071]]
    >>> np.round(S @ [0.2, 0.3, 0.4, 0.2], 4).tolist()   # the wrench of these tensions [N]
    [0.2121, 0.0707]
    """
    U = unit_vectors(robot, pose)
    if not robot.is_rigid:
        return U.T.copy()
    r = attachment_points(robot, pose)
    return np.vstack([U.T, _cross(r, U).T])


def jacobian(robot: Robot, pose) -> np.ndarray:
    """Jacobian ``J = -S^T`` mapping the twist to cable length rates, shape (m, n).

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.kinematics import jacobian, structure_matrix
    >>> robot = cdpr.load_robot()
    >>> np.array_equal(jacobian(robot, [1.0, 2.0]), -structure_matrix(robot, [1.0, 2.0]).T)
    True
    """
    return -structure_matrix(robot, pose).T


def _omega_cross(omega, r: np.ndarray) -> np.ndarray:
    """omega x r_i for every row of r; omega scalar in the plane."""
    if r.shape[1] == 2:
        w = float(np.asarray(omega).reshape(-1)[0])
        return w * np.column_stack([-r[:, 1], r[:, 0]])
    return np.cross(np.asarray(omega, dtype=float).reshape(3), r)


def _split_twist(robot: Robot, twist) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(twist, dtype=float).reshape(-1)
    d = robot.d
    if t.size == d:
        return t, np.zeros(robot.rotational_dof)
    if t.size != robot.n:
        raise ValueError(f"twist: expected {robot.n} values (or {d} for a translation), got {t.size}")
    return t[:d], t[d:]


def cable_length_rates(robot: Robot, pose, twist) -> np.ndarray:
    """Cable length rates ``l_dot = J twist``, shape (m,) [m/s].

    Examples
    --------
    Moving right at 1 m/s from the centre lengthens the cables of the left anchors:

    >>> import numpy as np, cdpr
    >>> from cdpr.kinematics import cable_length_rates
    >>> np.round(cable_length_rates(cdpr.load_robot(), [2.5, 2.5], [1.0, 0.0]), 4).tolist()
    [0.7071, -0.7071, -0.7071, 0.7071]
    """
    v, w = _split_twist(robot, twist)
    full = np.concatenate([v, w]) if robot.is_rigid else v
    return jacobian(robot, pose) @ full


def centripetal_term(robot: Robot, pose, twist) -> np.ndarray:
    r"""Velocity-dependent part ``b`` of the cable accelerations, shape (m,) [m/s^2].

    ``l_ddot = J (a, alpha) + b``; for a translating platform
    ``b_i = (|v|^2 - (u_i . v)^2) / l_i``.

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.kinematics import centripetal_term
    >>> np.round(centripetal_term(cdpr.load_robot(), [2.5, 2.5], [1.0, 0.0]), 4).tolist()
    [0.1414, 0.1414, 0.1414, 0.1414]
    """
    v, w = _split_twist(robot, twist)
    L = cable_vectors(robot, pose)
    lengths = np.linalg.norm(L, axis=1)
    U = L / lengths[:, None]
    if robot.is_rigid:
        r = attachment_points(robot, pose)
        vp = v + _omega_cross(w, r)
        ww_r = _omega_cross(w, _omega_cross(w, r))
        normal = -np.einsum("ij,ij->i", U, ww_r)
    else:
        vp = np.broadcast_to(v, L.shape)
        normal = 0.0
    along = np.einsum("ij,ij->i", U, vp)
    return (np.einsum("ij,ij->i", vp, vp) - along**2) / lengths + normal


def cable_accelerations(robot: Robot, pose, twist, acceleration) -> np.ndarray:
    """Cable accelerations ``l_ddot = J (a, alpha) + b``, shape (m,) [m/s^2].

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.kinematics import cable_accelerations
    >>> l_ddot = cable_accelerations(cdpr.load_robot(), [2.5, 2.5], [1.0, 0.0], [0.0, 1.0])
    >>> np.round(l_ddot, 4).tolist()
    [0.8485, 0.8485, -0.5657, -0.5657]
    """
    a, alpha = _split_twist(robot, acceleration)
    full = np.concatenate([a, alpha]) if robot.is_rigid else a
    return jacobian(robot, pose) @ full + centripetal_term(robot, pose, twist)


# ---------------------------------------------------------------------------- batches
def _poses_array(robot: Robot, poses) -> np.ndarray:
    Q = np.atleast_2d(np.asarray(poses, dtype=float))
    if Q.shape[1] == robot.d and robot.n != robot.d:
        Q = np.concatenate([Q, np.zeros((Q.shape[0], robot.n - robot.d))], axis=1)
    if Q.shape[1] != robot.n:
        raise ValueError(f"poses: expected {robot.n} values per pose (or {robot.d} for positions), got {Q.shape[1]}")
    return Q


def rotation_matrices(robot: Robot, poses) -> np.ndarray:
    """Orientations of N poses, shape (N, d, d) (vectorised :func:`rotation_matrix`).

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.kinematics import rotation_matrices
    >>> rigid = cdpr.Robot(motion="planar-rigid", anchors=[[0, 0], [5, 0], [5, 5], [0, 5]], mass=0.08,
    ...                    inertia=0.002, attachments=[[-0.1, 0], [0.1, 0], [0.1, 0], [-0.1, 0]],
    ...                    drum_radius=0.1, drum_inertia=5e-4, tension_min=0.1, tension_max=0.5,
    ...                    torque_max=0.3)
    >>> R = rotation_matrices(rigid, [[2.5, 2.5, 0.0], [2.5, 2.5, np.pi]])
    >>> R.shape, np.allclose(R[1], -np.eye(2))
    ((2, 2, 2), True)
    """
    Q = _poses_array(robot, poses)
    N, d = Q.shape[0], robot.d
    if not robot.is_rigid:
        return np.broadcast_to(np.eye(d), (N, d, d)).copy()
    if d == 2:
        return _planar_rotations(Q[:, 2])
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(Q[:, 3:6]).as_matrix().reshape(N, 3, 3)


@dataclass(frozen=True)
class PoseGeometry:
    """The cable geometry of N poses (:func:`pose_geometry`).

    Attributes
    ----------
    positions : ndarray, shape (N, d)
        Centre-of-mass positions [m].
    rotations : ndarray, shape (N, d, d)
        Platform orientations (platform frame to world frame); identity for a point platform.
    attachments : ndarray, shape (N, m, d)
        Attachment points relative to the centre of mass, world frame [m] (zero for a point).
    cable_vectors : ndarray, shape (N, m, d)
        Attachment point to anchor [m].
    lengths : ndarray, shape (N, m)
        Cable lengths [m].
    unit_vectors : ndarray, shape (N, m, d)
        ``u_i``; NaN where a cable has zero length.
    structure : ndarray, shape (N, n, m)
        Structure matrices ``[u_i; r_i x u_i]``; zero where ``status`` is not ``'ok'``.
    status : ndarray of str, shape (N,)
        :func:`pose_status` of each pose.
    """

    positions: np.ndarray
    rotations: np.ndarray
    attachments: np.ndarray
    cable_vectors: np.ndarray
    lengths: np.ndarray
    unit_vectors: np.ndarray
    structure: np.ndarray
    status: np.ndarray

    @property
    def N(self) -> int:
        """Number of poses."""
        return self.positions.shape[0]

    def subset(self, sel) -> "PoseGeometry":
        """The geometry of the poses at the indices or mask ``sel``."""
        return PoseGeometry(*(getattr(self, f)[sel] for f in (
            "positions", "rotations", "attachments", "cable_vectors", "lengths", "unit_vectors", "structure",
            "status")))


def pose_geometry(robot: Robot, poses, check_rank: bool = True) -> PoseGeometry:
    """Attachment points, cable vectors, lengths, unit vectors and structure matrices of N poses.

    The one batched geometry every formulation uses (:mod:`cdpr.formulation`, the indices, the
    tension distribution).

    Parameters
    ----------
    poses : array_like, shape (N, n) or (N, d)
        Pose vectors (a position alone means the reference orientation).
    check_rank : bool
        Also call a rank-deficient structure matrix singular (one batched SVD).

    Returns
    -------
    PoseGeometry

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.kinematics import pose_geometry
    >>> geo = pose_geometry(cdpr.load_robot(), [[1.0, 2.0], [2.5, 2.5], [6.0, 1.0]])
    >>> np.round(geo.lengths[0], 4).tolist(), geo.structure.shape, geo.status.tolist()
    ([2.2361, 4.4721, 5.0, 3.1623], (3, 2, 4), ['ok', 'ok', 'outside_frame'])
    """
    Q = _poses_array(robot, poses)
    N, d, m = Q.shape[0], robot.d, robot.m
    P = Q[:, :d]
    R = rotation_matrices(robot, Q)
    if robot.is_rigid:
        rw = robot.attachments[None] @ np.swapaxes(R, 1, 2)  # row i: R a_i
        L = robot.anchors[None] - P[:, None] - rw
    else:
        rw = np.zeros((N, m, d))
        L = robot.anchors[None] - P[:, None]  # (a point platform: no offset to subtract)
    # the norm as np.linalg.norm takes it, the root of the sum of squares (which loses precision
    # under about 1e-154 m and is zero under 1e-162 m); a zero length gives NaN, quietly
    lengths = np.sqrt(sum_last(L * L))
    with np.errstate(invalid="ignore", divide="ignore"):
        U = L / lengths[:, :, None]
    S = _structure_from(robot, rw, U)
    tol = frame_tolerance(robot)
    outside = ~positions_in_frame(robot, P)
    zero = any_last(lengths < tol)
    bad = zero | outside
    lost = np.zeros(0, dtype=int)
    if check_rank:
        good = np.flatnonzero(~bad)
        if good.size:
            lo, hi = _extreme_singular_values(S if good.size == N else S[good])
            lost = good[lo < 1e-10 * hi]
    if N and not (bad.any() or lost.size):  # every pose 'ok' (the dtype astype(str) gives)
        return PoseGeometry(P, R, rw, L, lengths, U, S, np.full(N, "ok"))
    S[bad] = 0.0
    S[lost] = 0.0
    status = np.full(N, "ok", dtype=object)
    status[zero] = "singular"
    status[lost] = "singular"
    status[outside] = "outside_frame"
    return PoseGeometry(P, R, rw, L, lengths, U, S, status.astype(str))


def _extreme_singular_values(S):
    """The smallest and the largest singular value of each matrix of ``S`` (N, n, m), n <= m.

    For two rows in closed form (a LAPACK call per 2 x m matrix costs more than the arithmetic):
    ``s1 s2 = sqrt(sum of the squared 2 x 2 minors)`` (Cauchy-Binet, no cancellation between
    them) and ``s1^2 + s2^2 = |S|_F^2``; otherwise by the SVD."""
    if S.shape[1] != 2:
        sv = np.linalg.svd(S, compute_uv=False)
        return sv[:, -1], sv[:, 0]
    a, b = S[:, 0], S[:, 1]
    F = sum_last(a * a + b * b)
    # the minors a_i b_j - a_j b_i, by einsum products (faster than broadcasting) and in place
    minors = np.einsum("ni,nj->nij", a, b)
    minors -= np.einsum("ni,nj->nji", a, b)
    P = np.sqrt(0.5 * np.sum(np.square(minors, out=minors), axis=(1, 2)))  # each minor counted twice
    hi = np.sqrt(0.5 * (F + np.sqrt(np.maximum(F * F - 4.0 * P * P, 0.0))))
    with np.errstate(invalid="ignore", divide="ignore"):
        lo = np.where(hi > 0, P / np.where(hi > 0, hi, 1.0), 0.0)
    return lo, hi


def _structure_from(robot: Robot, rw, U) -> np.ndarray:
    """Structure matrices (N, n, m) from world attachment offsets and unit vectors."""
    Ut = np.swapaxes(U, 1, 2)
    if not robot.is_rigid:
        return Ut.copy()
    with np.errstate(invalid="ignore"):
        if robot.d == 2:
            mom = (rw[:, :, 0] * U[:, :, 1] - rw[:, :, 1] * U[:, :, 0])[:, None, :]
        else:
            mom = np.swapaxes(np.cross(rw, U), 1, 2)
    return np.concatenate([Ut, mom], axis=1)


def structure_matrices(robot: Robot, poses) -> np.ndarray:
    """Structure matrices of N poses, shape (N, n, m) (vectorised :func:`structure_matrix`).

    NaN columns where a cable has zero length.

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> from cdpr.kinematics import structure_matrices, structure_matrix
    >>> robot = cdpr.load_robot()
    >>> S = structure_matrices(robot, [[2.5, 2.5], [1.0, 2.0]])
    >>> S.shape, np.allclose(S[1], structure_matrix(robot, [1.0, 2.0]))
    ((2, 2, 4), True)
    """
    Q = _poses_array(robot, poses)
    R = rotation_matrices(robot, Q)
    P = Q[:, : robot.d]
    rw = robot.attachments[None] @ np.swapaxes(R, 1, 2) if robot.is_rigid else np.zeros((Q.shape[0], robot.m, robot.d))
    L = robot.anchors[None] - P[:, None] - rw
    with np.errstate(invalid="ignore", divide="ignore"):
        U = L / np.linalg.norm(L, axis=2, keepdims=True)
    return _structure_from(robot, rw, U)


def checked_structure_matrices(robot: Robot, poses, check_rank: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """:func:`pose_statuses` and the structure matrices of N poses, from one geometry pass.

    Parameters
    ----------
    poses : array_like, shape (N, n) or (N, d)
    check_rank : bool
        Also call a rank-deficient structure matrix singular (one batched SVD); callers that
        decompose ``S`` themselves test its rank on their own factorisation.

    Returns
    -------
    status : ndarray of str, shape (N,)
    S : ndarray, shape (N, n, m)
        Structure matrices [-, m]; zero where ``status`` is not ``'ok'``.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.kinematics import checked_structure_matrices
    >>> status, S = checked_structure_matrices(cdpr.load_robot(), [[2.5, 2.5], [6.0, 1.0]])
    >>> status.tolist(), bool((S[1] == 0).all())
    (['ok', 'outside_frame'], True)
    """
    geo = pose_geometry(robot, poses, check_rank)
    return geo.status, geo.structure


def pose_statuses(robot: Robot, poses, check_rank: bool = True) -> np.ndarray:
    """:func:`pose_status` of N poses at once, shape (N,) of str.

    Parameters
    ----------
    poses : array_like, shape (N, n) or (N, d)
    check_rank : bool
        Also call a rank-deficient structure matrix singular (one batched SVD).

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.kinematics import pose_statuses
    >>> pose_statuses(cdpr.load_robot(), [[2.5, 2.5], [6.0, 1.0], [0.0, 0.0]]).tolist()
    ['ok', 'outside_frame', 'singular']
    """
    return checked_structure_matrices(robot, poses, check_rank)[0]


# ---------------------------------------------------------------------------- pose checks
def frame_tolerance(robot: Robot, tol: float = 1e-9) -> float:
    """How far outside the frame box a point still counts as inside: ``tol`` times the frame's
    largest side [m] (``tol`` m for a frame of zero size). The one rule of every in-frame test.

    Parameters
    ----------
    tol : float
        Relative tolerance.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.kinematics import frame_tolerance
    >>> frame_tolerance(cdpr.load_robot())   # a 5 m frame
    5e-09
    """
    span = float(np.max(robot.frame_max - robot.frame_min))
    return tol * (span if span > 0 else 1.0)


def positions_in_frame(robot: Robot, positions, tol: float = 1e-9) -> np.ndarray:
    """True where a centre-of-mass position lies inside the frame box, shape (N,).

    Parameters
    ----------
    positions : array_like, shape (N, d) or (d,)
        Positions [m].
    tol : float
        Relative tolerance (:func:`frame_tolerance`).

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.kinematics import positions_in_frame
    >>> positions_in_frame(cdpr.load_robot(), [[2.5, 2.5], [5.0 + 4e-9, 1.0], [5.0 + 6e-9, 1.0]]).tolist()
    [True, True, False]
    """
    P = np.atleast_2d(np.asarray(positions, dtype=float))
    t = frame_tolerance(robot, tol)
    return all_last((P >= robot.frame_min - t) & (P <= robot.frame_max + t))


def in_frame(robot: Robot, pose, tol: float = 1e-9) -> bool:
    """True when the platform's centre of mass lies inside the frame box (:func:`positions_in_frame`).

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.kinematics import in_frame
    >>> robot = cdpr.load_robot()
    >>> in_frame(robot, [2.5, 2.5]), in_frame(robot, [6.0, 1.0])
    (True, False)
    """
    p, _ = split_pose(robot, pose)
    return bool(positions_in_frame(robot, p, tol)[0])


def pose_status(robot: Robot, pose) -> str:
    """``'ok'``, ``'outside_frame'`` or ``'singular'`` for a pose.

    Singular means a cable of zero length (the platform on an anchor) or a structure matrix that
    has lost rank (smallest singular value below 1e-10 of the largest), where no wrench analysis
    is meaningful. Outside the frame wins over singular.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.kinematics import pose_status
    >>> robot = cdpr.load_robot()
    >>> pose_status(robot, [2.5, 2.5]), pose_status(robot, [0.0, 0.0])
    ('ok', 'singular')
    """
    return str(pose_statuses(robot, np.asarray(pose, dtype=float).reshape(1, -1))[0])


# ---------------------------------------------------------------------------- classification
@dataclass(frozen=True)
class Classification:
    """Sec. 2.6 of the thesis: actuation and constraint by the counts of cables and dof.

    ``wrench_closure`` (at a pose) says whether the cables can balance any wrench with positive
    tensions: ``S`` of full rank with a strictly positive vector in its null space. ``constraint``
    is the count's class, except that ``m = n + 1`` cables without wrench closure at the pose are
    ``'under-constrained'`` there (the count is necessary, not sufficient);
    :attr:`constraint_by_count` is the count's class alone, and ``reason`` says why a pose has no
    wrench closure.
    """

    actuation: str  # 'fully-actuated' | 'redundantly-actuated' | 'under-actuated'
    constraint: str  # 'fully-constrained' | 'over-constrained' | 'under-constrained'
    cables: int
    dof: int
    wrench_closure: bool | None = None
    reason: str | None = None  # why there is no wrench closure at the pose (None when there is)

    @property
    def constraint_by_count(self) -> str:
        """``'fully-constrained'`` (m = n + 1), ``'over-constrained'`` (more) or ``'under-constrained'``."""
        m, n = self.cables, self.dof
        return "fully-constrained" if m == n + 1 else ("over-constrained" if m > n + 1 else "under-constrained")

    def __str__(self) -> str:
        s = f"{self.actuation}, {self.constraint} ({self.cables} cables, {self.dof} dof)"
        if self.wrench_closure is not None:
            s += ", wrench closure at the pose: " + ("yes" if self.wrench_closure else "no")
            if self.reason:
                s += f" ({self.reason})"
        return s


def _has_positive_null_vector(S: np.ndarray) -> bool:
    from scipy.optimize import linprog

    n, m = S.shape
    if np.linalg.matrix_rank(S) < n or m <= n:
        return False
    # max t s.t. S x = 0, x_i >= t, sum x = 1: positive optimum <=> strictly positive null vector
    c = np.zeros(m + 1)
    c[-1] = -1.0
    A_eq = np.vstack([np.hstack([S, np.zeros((n, 1))]), np.hstack([np.ones((1, m)), [[0.0]]])])
    b_eq = np.concatenate([np.zeros(n), [1.0]])
    A_ub = np.hstack([-np.eye(m), np.ones((m, 1))])
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(m), A_eq=A_eq, b_eq=b_eq,
                  bounds=[(0, None)] * m + [(None, None)], method="highs")
    return bool(res.status == 0 and -res.fun > 1e-12)


def _always_slack(S: np.ndarray) -> np.ndarray:
    """Cables slack in every non-negative null vector of ``S`` (every set of tensions >= 0 with zero
    net wrench), shape (m,) of bool: all of them when there is no such set but zero.

    One LP: max sum z with 0 <= z_i <= 1, z <= x, S x = 0, x >= 0; the null vectors form a cone, so
    a cable that some null vector pulls gets z_i = 1.
    """
    from scipy.optimize import linprog

    n, m = S.shape
    c = np.concatenate([np.zeros(m), -np.ones(m)])
    A_ub = np.hstack([-np.eye(m), np.eye(m)])
    A_eq = np.hstack([S, np.zeros((n, m))])
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(m), A_eq=A_eq, b_eq=np.zeros(n),
                  bounds=[(0, None)] * m + [(0, 1)] * m, method="highs")
    if res.status != 0:
        return np.ones(m, dtype=bool)
    return res.x[m:] < 0.5


def _no_closure_reason(robot: Robot, pose) -> str:
    """Why ``pose`` has no wrench closure, in words (the pose is known to have none)."""
    m, n = robot.m, robot.n
    status = pose_status(robot, pose)
    if status == "outside_frame":
        return "the pose is outside the frame"
    if status == "singular":
        return "singular pose: the platform is on an anchor or the cable directions lose rank"
    if m <= n:
        return f"{m} cables cannot balance each other on {n} dof: it takes at least n + 1 = {n + 1}"
    slack = _always_slack(structure_matrix(robot, pose))
    names = [str(x) if str(x).lower().startswith("cable") else f"cable {x}" for x in robot.cable_names]
    point = not robot.is_rigid
    if slack.all():
        return ("all the cables pull to one side, so no set of positive tensions has zero net wrench"
                + ("; the point lies outside the convex hull of the anchors" if point else ""))

    def listed(which):
        chosen = [nm for nm, k in zip(names, slack) if k == which]
        return chosen[0] if len(chosen) == 1 else ", ".join(chosen[:-1]) + " and " + chosen[-1]

    return (f"{listed(True)} {'is' if slack.sum() == 1 else 'are'} slack in every set of tensions with zero "
            "net wrench" + (f", as the point lies on the boundary of the anchors' convex hull, on the face of "
                            f"the anchors of {listed(False)}" if point else ""))


def classify(robot: Robot, pose=None) -> Classification:
    """Classify the robot (sec. 2.6); with a pose, also test wrench closure there.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.kinematics import classify
    >>> print(classify(cdpr.load_robot(), [2.5, 2.5]))
    redundantly-actuated, over-constrained (4 cables, 2 dof), wrench closure at the pose: yes
    """
    m, n = robot.m, robot.n
    actuation = "fully-actuated" if m == n else ("redundantly-actuated" if m > n else "under-actuated")
    constraint = "fully-constrained" if m == n + 1 else ("over-constrained" if m > n + 1 else "under-constrained")
    wc = reason = None
    if pose is not None:
        wc = pose_status(robot, pose) == "ok" and _has_positive_null_vector(structure_matrix(robot, pose))
        if not wc:
            reason = _no_closure_reason(robot, pose)
        if constraint == "fully-constrained" and not wc:
            # m = n + 1 is necessary, not sufficient (sec. 2.6): the pose decides
            constraint = "under-constrained"
    return Classification(actuation, constraint, m, n, wc, reason)


# ---------------------------------------------------------------------------- forward kinematics
@dataclass(frozen=True)
class ForwardKinematicsResult:
    """Pose found from cable lengths.

    Attributes
    ----------
    pose : ndarray, shape (n,)
    status : str
        ``'ok'`` or ``'not_converged'``.
    residual : float
        Largest ``|l(pose) - l_target|`` [m].
    iterations : int
    """

    pose: np.ndarray
    status: str
    residual: float
    iterations: int


def forward_kinematics(robot: Robot, lengths, guess=None, tol: float = 1e-12, max_iter: int = 100):
    """Pose from cable lengths by damped Gauss-Newton (Levenberg-Marquardt) on ``l(pose) = lengths``.

    Uses the analytic Jacobian (``dl = J dx`` for a small twist displacement ``dx``), so each
    step costs one least-squares solve. The equations can have several solutions and local
    minima, so the solver starts from ``guess`` (when given), then from the trilateration of
    the lengths (exact for a point platform with consistent lengths), the frame centre and a
    fixed set of points spread over the frame, and returns the first start that converges (or
    the best residual, with status ``'not_converged'``). With redundant cables the lengths must be
    consistent; the residual says how well they were met.

    Parameters
    ----------
    lengths : array_like, shape (m,)
        Target cable lengths [m].
    guess : array_like, shape (n,), optional
        First starting pose (a position alone means the reference orientation).
    tol : float
        Convergence threshold on the largest length error, relative to the longest cable
        (absolute below 1 m).
    max_iter : int
        Iteration limit per start.

    Examples
    --------
    The pose back from the lengths it gives:

    >>> import numpy as np, cdpr
    >>> from cdpr.kinematics import cable_lengths, forward_kinematics
    >>> robot = cdpr.load_robot()
    >>> fk = forward_kinematics(robot, cable_lengths(robot, [1.0, 2.0]))
    >>> fk.status, np.round(fk.pose, 6).tolist()
    ('ok', [1.0, 2.0])
    """
    target = np.asarray(lengths, dtype=float).reshape(-1)
    if target.shape != (robot.m,):
        raise ValueError(f"lengths: expected {robot.m} values [m], got {target.size}")
    thresh = tol * max(1.0, float(np.max(target)))
    best = None
    iterations = 0
    for q0 in _fk_starts(robot, target, guess):
        res = _fk_from(robot, target, q0, thresh, max_iter)
        iterations += res.iterations
        if best is None or res.residual < best.residual:
            best = res
        if res.status == "ok":
            break
    return ForwardKinematicsResult(best.pose, best.status, best.residual, iterations)


def _fk_starts(robot: Robot, target, guess):
    if guess is not None:
        q = np.array(guess, dtype=float).reshape(-1)
        yield default_pose(robot, q) if q.size == robot.d else q
    # trilateration: |c_i - p|^2 = l_i^2 with c_i = a_i - b_i, differences against cable 0 are linear
    c = robot.anchors - robot.attachments
    A = 2.0 * (c[1:] - c[0])
    rhs = np.sum(c[1:] ** 2, axis=1) - np.sum(c[0] ** 2) - target[1:] ** 2 + target[0] ** 2
    if np.linalg.matrix_rank(A) == robot.d:
        yield default_pose(robot, np.linalg.lstsq(A, rhs, rcond=None)[0])
    lo, hi = robot.frame_min, robot.frame_max
    yield default_pose(robot, 0.5 * (lo + hi))
    rng = np.random.default_rng(0)  # fixed: the same lengths always give the same answer
    for u in rng.uniform(0.1, 0.9, (12, robot.d)):
        yield default_pose(robot, lo + u * (hi - lo))


def _fk_from(robot: Robot, target, q, thresh, max_iter) -> "ForwardKinematicsResult":
    p, R = split_pose(robot, q)
    lam = 1e-6
    for it in range(max_iter):
        qv = _compose(robot, p, R)
        err = cable_lengths(robot, qv) - target
        res = float(np.max(np.abs(err)))
        if res <= thresh:
            return ForwardKinematicsResult(qv, "ok", res, it)
        J = jacobian(robot, qv)
        A = J.T @ J + lam * np.eye(robot.n) * max(np.trace(J.T @ J) / robot.n, 1e-12)
        dx = -np.linalg.solve(A, J.T @ err)
        p_new, R_new = _step(robot, p, R, dx)
        err_new = cable_lengths(robot, _compose(robot, p_new, R_new)) - target
        if np.linalg.norm(err_new) < np.linalg.norm(err):
            p, R = p_new, R_new
            lam = max(lam / 10, 1e-12)
        else:
            lam *= 10
            if lam > 1e8:
                break
    qv = _compose(robot, p, R)
    res = float(np.max(np.abs(cable_lengths(robot, qv) - target)))
    return ForwardKinematicsResult(qv, "ok" if res <= thresh else "not_converged", res, max_iter)


def _step(robot: Robot, p, R, dx):
    d = robot.d
    p_new = p + dx[:d]
    if not robot.is_rigid:
        return p_new, R
    if d == 2:
        return p_new, _planar_rotations(dx[2]) @ R
    return p_new, _rotvec_to_matrix(dx[3:6]) @ R


def _compose(robot: Robot, p, R) -> np.ndarray:
    if not robot.is_rigid:
        return p.copy()
    if robot.d == 2:
        return np.concatenate([p, [np.arctan2(R[1, 0], R[0, 0])]])
    return np.concatenate([p, _matrix_to_rotvec(R)])
