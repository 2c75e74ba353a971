"""Hypothesis strategies for random robots, poses and motions, shared by the test modules.

Import them from any test module (``tests/`` is on ``sys.path`` under pytest)::

    from strategies import robots, robot_and_pose, poses, twists

Random robots cover the four motion types (``'2T'``, ``'1R2T'``, ``'3T'``, ``'3R3T'``) with 3..8
cables (at least ``n`` for a rigid body): anchors on the surface of a box frame, kept apart,
attachments inside a small body for rigid platforms, random masses, inertias (a random rotation of
random principal values in space), drum radii and inertias, tension and torque limits (per cable
or shared), optional gravity. Poses keep the platform well inside the frame, so cables have
lengths of the order of the frame size and derivative checks stay well conditioned.
"""

from __future__ import annotations

import numpy as np
from hypothesis import assume
from scipy.spatial.transform import Rotation
from hypothesis import strategies as st

from cdpr.robot import MOTION_ALIASES, MOTION_TYPES, Robot

__all__ = [
    "MOTIONS",
    "motions",
    "robots",
    "poses",
    "twists",
    "accelerations",
    "robot_and_pose",
    "random_rotation",
    "rotation_of",
    "pose_from",
    "attachment_world",
    "lengths_indep",
    "structure_indep",
    "moved",
    "fd_rates",
    "fd_accelerations",
]

#: The four motion types by their shorthand.
MOTIONS = ("2T", "1R2T", "3T", "3R3T")
#: Smallest gap between two anchors, as a fraction of the smallest frame side.
ANCHOR_GAP = 0.05
#: Largest attachment coordinate, as a fraction of the smallest frame side.
BODY_SIZE = 0.05
#: Poses keep this fraction of each frame side away from the frame's faces.
POSE_MARGIN = 0.2


def motions():
    """One of the four motion types (shorthand)."""
    return st.sampled_from(MOTIONS)


def _unit(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def random_rotation(draw, d: int) -> np.ndarray:
    """A random rotation matrix (d = 2 or 3), drawn through hypothesis."""
    if d == 2:
        phi = draw(_unit(-np.pi, np.pi))
        c, s = np.cos(phi), np.sin(phi)
        return np.array([[c, -s], [s, c]])
    q = np.array([draw(_unit(-1.0, 1.0)) for _ in range(4)])
    assume(np.linalg.norm(q) > 0.1)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _point_on_box(draw, size: np.ndarray) -> np.ndarray:
    d = size.size
    face_axis = draw(st.integers(0, d - 1))
    face_side = draw(st.integers(0, 1))
    x = np.array([draw(_unit(0.0, 1.0)) for _ in range(d)]) * size
    x[face_axis] = face_side * size[face_axis]
    return x


@st.composite
def robots(draw, motion=None, min_cables=None, max_cables=8, gravity=None, per_cable=None):
    """A random valid :class:`~cdpr.robot.Robot`.

    Parameters
    ----------
    motion : str or strategy of str, optional
        Shorthand or full name (or a strategy drawing one); any of the four when omitted.
    min_cables, max_cables : int
        Cable count range; the lower end is at least 3 and at least the degrees of freedom.
    gravity : bool, optional
        Force gravity on (``True``) or off (``False``); random when omitted.
    per_cable : bool, optional
        Drum and limit values per cable (``True``) or shared scalars (``False``); random if omitted.
    """
    if motion is None:
        motion = draw(motions())
    elif isinstance(motion, st.SearchStrategy):
        motion = draw(motion)
    full = MOTION_ALIASES.get(motion, motion)
    d, r, rigid = MOTION_TYPES[full]
    n = d + r
    lo = max(3, n, min_cables or 0)
    m = draw(st.integers(lo, max(lo, max_cables)))

    size = np.array([draw(_unit(1.0, 5.0)) for _ in range(d)])
    gap = ANCHOR_GAP * size.min()
    anchors = []
    for _ in range(m):
        a = _point_on_box(draw, size)
        assume(all(np.linalg.norm(a - b) > gap for b in anchors))
        anchors.append(a)
    anchors = np.array(anchors)

    attachments = None
    inertia = None
    mass = draw(_unit(0.05, 5.0))
    if rigid:
        half = BODY_SIZE * size.min()
        attachments = np.array([[draw(_unit(-half, half)) for _ in range(d)] for _ in range(m)])
        if d == 2:
            inertia = draw(_unit(1e-4, 1.0))
        else:
            principal = np.array([draw(_unit(1e-3, 1.0)) for _ in range(3)])
            Q = random_rotation(draw, 3)
            inertia = Q @ np.diag(principal) @ Q.T
            inertia = 0.5 * (inertia + inertia.T)

    if per_cable is None:
        per_cable = draw(st.booleans())
    k = m if per_cable else 1

    def values(lo_, hi_):
        v = np.array([draw(_unit(lo_, hi_)) for _ in range(k)])
        return v if per_cable else float(v[0])

    tension_min = values(0.0, 1.0)
    tension_max = np.asarray(tension_min) + np.asarray(values(0.1, 10.0))
    if not per_cable:
        tension_max = float(tension_max)

    g = None
    if gravity is None:
        gravity = draw(st.booleans())
    if gravity:
        g = np.zeros(d)
        g[-1] = -9.81

    return Robot(
        motion=motion,
        anchors=anchors,
        mass=mass,
        drum_radius=values(0.02, 0.2),
        drum_inertia=values(1e-5, 1e-2),
        tension_min=tension_min,
        tension_max=tension_max,
        torque_max=values(0.1, 5.0),
        attachments=attachments,
        inertia=inertia,
        gravity=g,
        frame_min=np.zeros(d),
        frame_max=size,
        name=f"random-{motion}-{m}",
    )


def rotation_of(robot: Robot, pose) -> np.ndarray:
    """Rotation matrix of a pose computed independently of :mod:`cdpr.kinematics`."""
    q = np.asarray(pose, float)
    if not robot.is_rigid:
        return np.eye(robot.d)
    if robot.d == 2:
        c, s = np.cos(q[2]), np.sin(q[2])
        return np.array([[c, -s], [s, c]])
    return Rotation.from_rotvec(q[3:6]).as_matrix()


def pose_from(robot: Robot, position, rotation=None) -> np.ndarray:
    """A pose vector from a position and a rotation matrix (planar angle / rotation vector)."""
    position = np.asarray(position, float)
    if not robot.is_rigid:
        return position.copy()
    if robot.d == 2:
        return np.concatenate([position, [np.arctan2(rotation[1, 0], rotation[0, 0])]])
    return np.concatenate([position, Rotation.from_matrix(rotation).as_rotvec()])


@st.composite
def poses(draw, robot: Robot, margin: float = POSE_MARGIN, max_angle: float = np.pi * 0.9):
    """A pose well inside the frame: position ``margin`` of each side from the faces."""
    lo, hi = robot.frame_min, robot.frame_max
    span = hi - lo
    p = np.array([draw(_unit(lo[k] + margin * span[k], hi[k] - margin * span[k])) for k in range(robot.d)])
    if not robot.is_rigid:
        return p
    if robot.d == 2:
        return np.concatenate([p, [draw(_unit(-max_angle, max_angle))]])
    axis = np.array([draw(_unit(-1.0, 1.0)) for _ in range(3)])
    assume(np.linalg.norm(axis) > 0.1)
    angle = draw(_unit(0.0, max_angle))
    return np.concatenate([p, axis / np.linalg.norm(axis) * angle])


@st.composite
def twists(draw, robot: Robot, speed: float = 1.0, spin: float = 2.0):
    """A twist ``(v, omega)``: components of v in [-speed, speed] m/s, omega in [-spin, spin] rad/s."""
    v = [draw(_unit(-speed, speed)) for _ in range(robot.d)]
    w = [draw(_unit(-spin, spin)) for _ in range(robot.rotational_dof)]
    return np.array(v + w)


def accelerations(robot: Robot, linear: float = 3.0, angular: float = 5.0):
    """An acceleration ``(a, alpha)`` with bounded components [m/s^2, rad/s^2]."""
    return twists(robot, speed=linear, spin=angular)


@st.composite
def robot_and_pose(draw, motion=None, **robot_kwargs):
    """A random robot and a pose well inside its frame."""
    robot = draw(robots(motion=motion, **robot_kwargs))
    return robot, draw(poses(robot))


# ---------------------------------------------------------------------------- independent model
# Geometry recomputed from the definitions (not through cdpr.kinematics), for tests to compare
# against, and exact motions for finite differences.
def attachment_world(robot, pose):
    return robot.attachments @ rotation_of(robot, pose).T


def lengths_indep(robot, pose):
    q = np.asarray(pose, float)
    P = q[: robot.d] + attachment_world(robot, pose)
    return np.linalg.norm(robot.anchors - P, axis=1)


def structure_indep(robot, pose):
    """Columns: force and moment (about the centre of mass) of a unit tension in each cable."""
    q = np.asarray(pose, float)
    cols = []
    for i in range(robot.m):
        r = attachment_world(robot, pose)[i]
        P = q[: robot.d] + r
        f = (robot.anchors[i] - P) / np.linalg.norm(robot.anchors[i] - P)
        if not robot.is_rigid:
            cols.append(f)
        elif robot.d == 2:
            cols.append(np.concatenate([f, [np.cross(np.append(r, 0), np.append(f, 0))[2]]]))
        else:
            cols.append(np.concatenate([f, np.cross(r, f)]))
    return np.array(cols).T


def moved(robot, pose, twist, t, acc=None):
    """Pose at time t along the exact motion with twist (and acceleration) at t = 0."""
    d = robot.d
    q = np.asarray(pose, float)
    tw = np.asarray(twist, float)
    ac = np.zeros(robot.n) if acc is None else np.asarray(acc, float)
    p = q[:d] + tw[:d] * t + 0.5 * ac[:d] * t**2
    if not robot.is_rigid:
        return p
    theta = tw[d:] * t + 0.5 * ac[d:] * t**2
    if d == 2:
        return np.concatenate([p, [q[2] + theta[0]]])
    R = Rotation.from_rotvec(theta).as_matrix() @ rotation_of(robot, pose)
    return pose_from(robot, p, R)


def fd_rates(robot, pose, twist, h=1e-6):
    return (lengths_indep(robot, moved(robot, pose, twist, h)) - lengths_indep(robot, moved(robot, pose, twist, -h))) / (2 * h)


def fd_accelerations(robot, pose, twist, acc=None, h=2e-4):
    lp = lengths_indep(robot, moved(robot, pose, twist, h, acc))
    l0 = lengths_indep(robot, pose)
    lm = lengths_indep(robot, moved(robot, pose, twist, -h, acc))
    return (lp - 2 * l0 + lm) / h**2


def ring_robot(rng, motion: str, m: int, *, gravity, attachment_noise: float, torque_max_range) -> Robot:
    """A random robot with ``m`` cables around the origin (anchors 2..6 m away, frame +-10 m).

    Shared by the tension-distribution and solver tests (seeded numpy, not hypothesis, so a case
    is one seed). ``gravity``: True / False, or ``'random'`` to draw it.
    """
    d, rdof, rigid = MOTION_TYPES[MOTION_ALIASES.get(motion, motion)]
    radius = rng.uniform(2.0, 6.0, m)
    if d == 2:
        ang = 2 * np.pi * (np.arange(m) + rng.uniform(-0.3, 0.3, m)) / m
        dirs = np.column_stack([np.cos(ang), np.sin(ang)])
    else:
        dirs = rng.normal(size=(m, 3))
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    kw = {}
    if rigid:
        kw["attachments"] = 0.3 * dirs + attachment_noise * rng.normal(size=(m, d))
        if d == 2:
            kw["inertia"] = rng.uniform(0.01, 0.2)
        else:
            Qm, _ = np.linalg.qr(rng.normal(size=(3, 3)))
            kw["inertia"] = Qm @ np.diag(rng.uniform(0.01, 0.2, 3)) @ Qm.T
            kw["inertia"] = 0.5 * (kw["inertia"] + kw["inertia"].T)
    tmin = rng.uniform(0.0, 1.0, m)
    return Robot(
        motion=motion,
        anchors=radius[:, None] * dirs,
        mass=rng.uniform(0.5, 5.0),
        drum_radius=rng.uniform(0.02, 0.1, m),
        drum_inertia=rng.uniform(1e-5, 1e-3, m),
        tension_min=tmin,
        tension_max=tmin + rng.uniform(5.0, 50.0, m),
        torque_max=rng.uniform(*torque_max_range, m),
        gravity=(rng.choice([0.0, 9.81]) if gravity == "random" else (9.81 if gravity else 0.0))
        * np.r_[np.zeros(d - 1), -1.0],
        frame_min=np.full(d, -10.0),
        frame_max=np.full(d, 10.0),
        **kw,
    )
