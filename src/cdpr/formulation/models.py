"""The two models that build the rows: :class:`FullModel` (Newton-Euler with the drum equations
as torque rows) and :class:`SimplifiedModel` (the one-degree-of-freedom model along the path), their
common base (the robot the rows are built for, chunking, friction lines), and the shorthands
:func:`model` and :func:`constraints` (equations in :mod:`cdpr.formulation`).
"""

from __future__ import annotations

import numpy as np

from .._reduce import sum_last
from ..robot import Robot
from .friction import FrictionLines, _with_friction
from .rows import U, X, Constraints, chunk_slices
from .scaling import _finish, _scale, _scale_from, _scale_points
from .terms import _terms

MODELS = ("full", "simplified")


def _tightened(robot: Robot, margin: float) -> Robot:
    """The robot with its limits tightened by ``margin``: a copy of the validated robot with four
    fields scaled, not validated again (a limit at the bottom of its accepted range, a
    ``torque_max`` of 1e-12 N m, falls below it once tightened; the rows only need it finite)."""
    import copy

    from ..robot import _readonly

    if not margin:
        return robot
    span = robot.tension_max - robot.tension_min
    out = copy.copy(robot)
    for key, value in (("tension_min", robot.tension_min + margin * span),
                       ("tension_max", robot.tension_max - margin * span),
                       ("torque_max", (1.0 - margin) * robot.torque_max),
                       ("speed_max", (1.0 - margin) * robot.speed_max)):
        object.__setattr__(out, key, _readonly(value))
    return out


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
            from ..cable_mass import with_cable_mass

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
        # _finish the rows C z <= c_max alone: it would scale the rows -C z <= c_max alike (the
        # same largest coefficients), so those are the finished ones negated
        A_ub, b_ub = C.copy(), cmax.copy()
        lower = np.concatenate([np.full((N, 1), -np.inf), np.zeros((N, 1)),
                                np.broadcast_to(robot.tension_min, (N, m))], axis=1)
        upper = np.concatenate([np.full((N, 1), np.inf), t.cap2[:, None],
                                np.broadcast_to(robot.tension_max, (N, m))], axis=1)
        if scale is None:
            scale = _scale(robot, t, k, float(np.ptp(sample.s)) if sample.N else 0.0)
        A_eq, b_eq, A_up, b_up, lower, upper = _finish(A_eq, b_eq, A_ub, b_ub, lower, upper, scale)
        A_ub = np.empty((N, 2 * m, k))  # [C; -C]
        A_ub[:, :m] = A_up
        np.negative(A_up, out=A_ub[:, m:])
        b_ub = np.concatenate([b_up, b_up], axis=1)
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
        m_rid = np.einsum("ni,ni->n", t.qp, t.Mqp) + sum_last(I * t.k**2)
        # d/ds of q'^T M q' is 2 q'^T M q'' (the rotation of I_w adds w'^T [w'] I_w w' - ... = 0)
        lin = robot.mass * np.einsum("nd,nd->n", sample.tangent, sample.tangent_derivative)
        if robot.is_rigid:
            w1, w2 = sample.angular_rate, sample.angular_rate_derivative
            ang = np.einsum("ni,nij,nj->n", w1, t.Iw, w2)
        else:
            ang = 0.0
        dm_rid = 2.0 * (lin + ang + sum_last(I * t.k * t.dk))
        return {"drum_rate": t.k, "drum_rate_derivative": t.dk, "reduced_mass": m_rid,
                "reduced_mass_derivative": dm_rid, "gravity_force": t.qp @ t.wg}

    def _build(self, robot, t, sample, scale=None) -> Constraints:
        red = self._reduced(robot, t, sample)
        N, m, n = t.k.shape[0], robot.m, robot.n
        I, r = robot.drum_inertia, robot.drum_radius
        k = 2 + 2 * m
        eye = np.eye(m)
        A_eq = np.zeros((N, m + n, k))  # the rows of the drums, of Lagrange and of the balance
        drum = A_eq[:, :m]  # c - r tau - I k u - I k' x = 0
        drum[:, :, U] = -I * t.k
        drum[:, :, X] = -I * t.dk
        drum[:, :, 2:2 + m] = -eye * r
        drum[:, :, 2 + m:] = eye
        lag = A_eq[:, m:m + 1]  # m_rid u + m_rid' x / 2 - k . c = q'^T w_g
        lag[:, 0, U] = red["reduced_mass"]
        lag[:, 0, X] = 0.5 * red["reduced_mass_derivative"]
        lag[:, 0, 2 + m:] = -t.k
        # the balance across the path: Newton-Euler projected on the complement of q'
        O = _complements(t.qp)
        bal = A_eq[:, m + 1:]
        bal[:, :, U] = -np.einsum("nji,ni->nj", O, t.Mqp)
        bal[:, :, X] = -np.einsum("nji,ni->nj", O, t.bias)
        bal[:, :, 2:2 + m] = O @ t.geo.structure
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


def _complements(qp: np.ndarray) -> np.ndarray:
    """Rows orthonormal to each ``q'`` (N, n), shape (N, n - 1, n): the last right singular
    vectors of ``q' / |q'|``. One SVD when every point has the same ``q'`` to the bit (a straight
    path at a constant rate), copied to every point in the layout of the batched SVD's."""
    qn = qp / np.sqrt(sum_last(qp * qp))[:, None]  # (np.linalg.norm's sum of squares)
    N = qn.shape[0]
    if N > 1 and np.all(qn.view(np.uint64) == qn[0].view(np.uint64)):
        Vt = np.broadcast_to(np.linalg.svd(qn[:1, None, :])[2], (N,) + (qn.shape[1],) * 2).copy()
    else:
        Vt = np.linalg.svd(qn[:, None, :])[2]
    return Vt[:, 1:, :]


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
