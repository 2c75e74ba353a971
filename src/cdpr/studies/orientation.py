r"""The orientation workspace of a spatial rigid robot: positions on a 3-D grid, each tested over a set
of orientations.

At every cell centre ``p`` of a grid over the frame (or a given box) and every orientation ``R_k``
of a set (:func:`orientation_set`: a grid, or a uniform sample of SO(3), within a tilt and a yaw
bound), two things are computed:

* **wrench feasibility**: tensions within ``[tension_min, min(tension_max, torque_max / r)]`` (the
  motor torque at rest is ``r tau``) that hold the platform at rest, ``S tau = (-m g, 0)``
  (:func:`cdpr.tensions.distribute_tensions`);
* the **guaranteed acceleration** worst-cased over a few directions ``d_j`` (the axes by
  default): ``min_j min(a_max(d_j), -a_min(d_j))``, the acceleration guaranteed from rest along
  every ``+-d_j`` with the platform held at ``R_k`` (:func:`cdpr.guaranteed_acceleration`), NaN
  where the index has no value.

Then per position the worst case over the orientations: ``accel_worst`` (NaN as soon as one
orientation has no index value) and ``feasible`` (held at rest at every orientation).

When no position is held at every orientation, the result says why (``empty_reason``): going
through the orientations in order (the identity first), the first one at which no position is
held at all the orientations before it and this one, and at the position that misses it least,
the tensions that hold the platform there with the smallest total excess over the limits
(an LP: ``min sum(e_lo + e_hi)`` with ``S tau = w``, ``tau_min - e_lo <= tau <= tau_max + e_hi``,
``e >= 0``): the cable with the largest excess and the limit it crosses (``tension_min``,
``tension_max``, or ``torque_max`` where ``torque_max / r`` is the lower bound of the two).

The positions are split into chunks, one task each, that run on :mod:`cdpr.engine` (serial,
local processes, or Dask); the results do not depend on the engine or the chunk size. By default
(``chunk='auto'``) the first positions are timed in the caller and the others cut into tasks of
about a second each (the robot, the orientations and the directions shipped to each worker
once), or computed serially when the workers would not repay their start; the result's
``engine_note`` says which and why. Results
as arrays (:meth:`OrientationWorkspace.save`: NumPy ``.npz``) and a figure of slices at a few
heights (:meth:`OrientationWorkspace.plot_slices`).

An orientation is a rotation vector [rad] (the pose convention of :mod:`cdpr.kinematics`). Tilt
and yaw: ``R = Rz(phi) Ry(theta) Rz(psi - phi)`` (the tilt-and-torsion angles), with ``theta``
the angle between the platform's z axis and the world's (the tilt), ``phi`` the azimuth of that
tilt and ``psi`` the torsion about the tilted axis (the yaw).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..robot import Robot

__all__ = ["OrientationWorkspace", "orientation_set", "orientation_count", "check_workspace_size",
           "orientation_workspace", "tilt_and_yaw"]

_SOLVED = ("ok", "unbounded")
#: Bytes an orientation of :func:`orientation_set` takes while the set is built (a row of Python
#: floats, the Euler angles and the rotation vectors).
ORIENTATION_BYTES = 320
#: Bytes a position-orientation pair of :func:`orientation_workspace` takes at the peak: the
#: result's arrays (feasibility, acceleration, the index status as 16 characters: 73 bytes), and
#: twice the status text again where :meth:`OrientationWorkspace.save` converts and writes it
#: (205 bytes measured with tracemalloc, the computation, summary and save of 111 000 pairs).
EVALUATION_BYTES = 224


def orientation_count(tilt_max: float, yaw_max: float, *, tilt_steps: int = 3, azimuth_steps: int = 4,
                      yaw_steps: int = 3, sample: int | None = None) -> int:
    """The number of orientations :func:`orientation_set` returns, without building them: ``sample``,
    or one for the zero tilt plus ``azimuth_steps`` per non-zero tilt, times the yaws."""
    if sample is not None:
        return int(sample)
    tilts = 1 + (int(tilt_steps) - 1) * int(azimuth_steps) if tilt_max > 0 else 1
    return tilts * (int(yaw_steps) if (yaw_max > 0 and yaw_steps > 1) else 1)


def _tilt_torsion(azimuth, tilt, yaw) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    angles = np.column_stack([azimuth, tilt, np.asarray(yaw) - np.asarray(azimuth)])
    return Rotation.from_euler("ZYZ", angles).as_rotvec()


def check_workspace_size(resolution, orientations: int) -> None:
    """Refuse (:class:`cdpr._limits.ResultTooLarge`, one line) a workspace of ``resolution`` (3 cell
    counts) over ``orientations`` orientations whose result would not fit in the memory bound
    (:data:`EVALUATION_BYTES` per position-orientation), before anything is made."""
    from .._limits import check_bytes

    nx, ny, nz = (int(n) for n in resolution)
    N = nx * ny * nz
    check_bytes("resolution", f"{nx} x {ny} x {nz} positions x {int(orientations)} orientations",
                EVALUATION_BYTES * N * int(orientations) + 24 * N, "use fewer cells or orientations")


def orientation_set(tilt_max: float, yaw_max: float, *, tilt_steps: int = 3, azimuth_steps: int = 4,
                    yaw_steps: int = 3, sample: int | None = None, seed: int = 0) -> np.ndarray:
    """A set of orientations within a tilt and a yaw bound, as rotation vectors.

    Parameters
    ----------
    tilt_max : float
        Largest angle between the platform's z axis and the world's [rad], in ``[0, pi]``.
    yaw_max : float
        Largest torsion about the (tilted) z axis, either way [rad], in ``[0, pi]``.
    tilt_steps, azimuth_steps, yaw_steps : int
        The grid: tilts ``linspace(0, tilt_max, tilt_steps)``, each non-zero tilt at
        ``azimuth_steps`` azimuths equally spaced over the turn, yaws
        ``linspace(-yaw_max, yaw_max, yaw_steps)`` (one yaw, 0, when ``yaw_max`` is 0 or
        ``yaw_steps`` is 1).
    sample : int, optional
        Instead of the grid, ``sample`` orientations drawn uniformly (Haar measure) from the part
        of SO(3) within the bounds: azimuth uniform, ``cos(tilt)`` uniform in
        ``[cos(tilt_max), 1]``, yaw uniform in ``[-yaw_max, yaw_max]``.
    seed : int
        Seed of the sample.

    Returns
    -------
    ndarray, shape (K, 3)
        Rotation vectors [rad]; the first is the identity for the grid.
    """
    from .._limits import check_bytes

    for name, v in (("tilt_max", tilt_max), ("yaw_max", yaw_max)):
        if not (np.isfinite(v) and 0.0 <= v <= np.pi):
            raise ValueError(f"{name}: expected an angle in [0, pi] rad, got {v!r}")
    if sample is not None:
        if isinstance(sample, bool) or not isinstance(sample, (int, np.integer)) or sample < 1:
            raise ValueError(f"sample: expected a whole number >= 1 of orientations, got {sample!r}")
        check_bytes("sample", f"{sample} orientations", ORIENTATION_BYTES * int(sample), "sample fewer")
        rng = np.random.default_rng(seed)
        az = rng.uniform(0.0, 2 * np.pi, sample)
        tilt = np.arccos(rng.uniform(np.cos(tilt_max), 1.0, sample))
        yaw = rng.uniform(-yaw_max, yaw_max, sample)
        return _tilt_torsion(az, tilt, yaw)
    for name, v in (("tilt_steps", tilt_steps), ("azimuth_steps", azimuth_steps), ("yaw_steps", yaw_steps)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise ValueError(f"{name}: expected a whole number >= 1, got {v!r}")
    K = orientation_count(tilt_max, yaw_max, tilt_steps=tilt_steps, azimuth_steps=azimuth_steps, yaw_steps=yaw_steps)
    check_bytes("tilt_steps x azimuth_steps x yaw_steps",
                f"{tilt_steps} x {azimuth_steps} x {yaw_steps} steps ({K} orientations)", ORIENTATION_BYTES * K,
                "use fewer steps")
    tilts = np.linspace(0.0, tilt_max, tilt_steps) if tilt_max > 0 else np.zeros(1)
    yaws = np.linspace(-yaw_max, yaw_max, yaw_steps) if (yaw_max > 0 and yaw_steps > 1) else np.zeros(1)
    rows = []
    for t in tilts:
        azimuths = [0.0] if t == 0 else np.arange(azimuth_steps) * (2 * np.pi / azimuth_steps)
        rows += [(a, t, y) for a in azimuths for y in yaws]
    rows.sort(key=lambda r: (r[1], abs(r[2]), r[0], r[2]))  # identity first
    a, t, y = np.array(rows).T
    return _tilt_torsion(a, t, y)


def tilt_and_yaw(orientations) -> tuple[np.ndarray, np.ndarray]:
    """Tilt and yaw [rad] of rotation vectors, shape (K, 3) -> two arrays (K,) (module docstring)."""
    from scipy.spatial.transform import Rotation

    R = Rotation.from_rotvec(np.atleast_2d(orientations)).as_matrix()
    tilt = np.arccos(np.clip(R[:, 2, 2], -1.0, 1.0))
    yaw = np.arctan2(R[:, 1, 0] - R[:, 0, 1], R[:, 0, 0] + R[:, 1, 1])
    return tilt, yaw


@dataclass(frozen=True)
class OrientationWorkspace:
    """Wrench feasibility and guaranteed acceleration over positions and orientations.

    Attributes
    ----------
    axes : tuple of 3 ndarray
        Cell centres along x, y, z [m], sizes ``(nx, ny, nz)``.
    positions : ndarray, shape (N, 3)
        The cell centres, x slowest, z fastest [m] (``N = nx ny nz``).
    orientations : ndarray, shape (K, 3)
        Rotation vectors [rad].
    directions : ndarray, shape (D, 3)
        Unit directions of the index (each taken both ways).
    wrench_feasible : ndarray of bool, shape (N, K)
        Held at rest within the tension and torque limits.
    accel : ndarray, shape (N, K)
        Worst guaranteed acceleration over the directions [m/s^2]; NaN where the index has no
        value for some direction.
    index_status : ndarray of str, shape (N, K)
        ``'ok'``, or the first status of the index that has no value ('infeasible', 'singular',
        'outside_frame').
    accel_worst : ndarray, shape (N,)
        Worst case over the orientations [m/s^2] (NaN if any orientation has none).
    feasible : ndarray of bool, shape (N,)
        Held at rest at every orientation.
    status : ndarray of str, shape (N,)
        ``'ok'`` (index values at every orientation and held at rest at every one),
        ``'wrench_infeasible'``, or the first index status without value.
    elapsed : float
        Wall-clock time of the computation [s], the start of the workers included (a Dask
        cluster this process connects to was started before).
    engine : str
        Where it ran: ``'serial'``, ``'processes'`` or ``'dask'``; ``cores`` its worker slots,
        ``tasks`` the tasks, ``engine_note`` how the job was cut and why
        (:attr:`cdpr.engine.Engine.note`).
    empty_reason : dict or None
        When no position is held at every orientation, why (module docstring): ``orientation``
        (its index in ``orientations``, the rotation vector [rad], tilt, azimuth and yaw [deg]),
        ``held_before`` (positions held at every orientation before it), ``position`` [m],
        ``cable``, ``limit``, ``limit_value`` [N of tension], ``tension`` [N] (what the least
        excess needs), ``excess`` [N] (that cable's) and ``total_excess`` [N]; ``None`` otherwise.
    """

    axes: tuple
    positions: np.ndarray
    orientations: np.ndarray
    directions: np.ndarray
    wrench_feasible: np.ndarray
    accel: np.ndarray
    index_status: np.ndarray
    model: str = "full"
    elapsed: float = field(default=float("nan"), compare=False)
    engine: str = field(default="serial", compare=False)
    cores: int = field(default=1, compare=False)
    tasks: int = field(default=1, compare=False)
    empty_reason: dict | None = field(default=None, compare=False)
    engine_note: str | None = field(default=None, compare=False)

    @property
    def shape(self) -> tuple:
        """``(nx, ny, nz)``."""
        return tuple(len(a) for a in self.axes)

    @property
    def accel_worst(self) -> np.ndarray:
        return np.min(self.accel, axis=1)  # NaN propagates: an orientation without value

    @property
    def feasible(self) -> np.ndarray:
        return np.all(self.wrench_feasible, axis=1)

    @property
    def status(self) -> np.ndarray:
        st = np.full(len(self.positions), "ok", dtype=object)
        bad_idx = self.index_status != "ok"
        first = np.argmax(bad_idx, axis=1)
        has = bad_idx.any(axis=1)
        st[~self.feasible] = "wrench_infeasible"
        st[has] = self.index_status[np.flatnonzero(has), first[has]]
        return st.astype(str)

    @property
    def evaluations(self) -> int:
        """Positions x orientations: the size of the study."""
        return int(self.accel.size)

    def grid(self, name: str = "accel_worst") -> np.ndarray:
        """A per-position quantity (``'accel_worst'``, ``'feasible'``, ``'status'``) as (nx, ny, nz)."""
        if name not in ("accel_worst", "feasible", "status"):
            raise ValueError(f"name: expected accel_worst, feasible or status, got {name!r}")
        return np.asarray(getattr(self, name)).reshape(self.shape)

    def summary(self) -> dict:
        aw = self.accel_worst
        fin = np.isfinite(aw)
        return {
            "positions": len(self.positions), "orientations": len(self.orientations),
            "directions": len(self.directions), "evaluations": self.evaluations,
            "share_feasible": float(np.mean(self.feasible)), "share_ok": float(np.mean(self.status == "ok")),
            "accel_worst_max [m/s^2]": float(np.max(aw[fin])) if fin.any() else None,
            "share_accel_worst_positive": float(np.mean(fin & (np.where(fin, aw, 0) > 0))),
            "elapsed [s]": self.elapsed, "engine": self.engine, "cores": self.cores, "tasks": self.tasks,
            "rate [evaluations/s/core]": self.evaluations / self.elapsed / self.cores if self.elapsed > 0 else None,
            "engine_note": self.engine_note, "empty_reason": self.empty_reason,
        }

    def arrays(self) -> dict:
        """The arrays written by :meth:`save`."""
        return {"x": self.axes[0], "y": self.axes[1], "z": self.axes[2], "positions": self.positions,
                "orientations": self.orientations, "directions": self.directions,
                "wrench_feasible": self.wrench_feasible, "accel": self.accel,
                "index_status": self.index_status.astype(str), "accel_worst": self.accel_worst,
                "feasible": self.feasible, "status": self.status}

    def save(self, path) -> None:
        """Write :meth:`arrays` to a NumPy ``.npz`` file, whole or not at all."""
        import io

        from ..files import write_bytes

        buf = io.BytesIO()
        np.savez_compressed(buf, **self.arrays())
        write_bytes(path, buf.getvalue())

    def _colour_range(self):
        """``(vmin, vmax)`` of the finite ``accel_worst`` [m/s^2], or None when it has none."""
        aw = self.accel_worst
        fin = aw[np.isfinite(aw)]
        return (float(fin.min()), float(fin.max())) if fin.size else None

    def plot(self, ax=None, level: int | None = None, *, colorbar: bool = True, vlim=None):
        """``accel_worst`` over x-y at the height index ``level`` (the middle one by default); grey
        where it has no value. The colour scale is ``vlim`` [m/s^2], the range over the whole grid
        by default (so that slices compare); no colour bar where no position has a value (the title
        says so). Returns the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(5, 4))
        nz = self.shape[2]
        level = nz // 2 if level is None else int(level)
        g = self.grid("accel_worst")[:, :, level].T
        x, y = self.axes[0], self.axes[1]
        ax.set_facecolor("0.85")
        dx = (x[1] - x[0]) / 2 if len(x) > 1 else 0.5
        dy = (y[1] - y[0]) / 2 if len(y) > 1 else 0.5
        vlim = self._colour_range() if vlim is None else vlim
        vmin, vmax = (None, None) if vlim is None else vlim
        im = ax.imshow(np.ma.masked_invalid(g), origin="lower", extent=(x[0] - dx, x[-1] + dx, y[0] - dy, y[-1] + dy),
                       aspect="equal", cmap="viridis", vmin=vmin, vmax=vmax)
        if colorbar and vlim is not None:
            ax.figure.colorbar(im, ax=ax, label="worst guaranteed acceleration [m/s$^2$]")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(f"z = {self.axes[2][level]:.3g} m" + ("" if np.isfinite(g).any() else ": no value"))
        return ax

    def plot_slices(self, levels: int = 4):
        """A figure of ``plot`` at up to ``levels`` heights, on one colour scale with one colour bar
        (none when no position has a value); the reason of an empty result (``empty_reason``) in
        the title. Returns the Figure."""
        import matplotlib.pyplot as plt

        nz = self.shape[2]
        idx = np.unique(np.linspace(0, nz - 1, min(levels, nz)).round().astype(int))
        fig, axes = plt.subplots(1, len(idx), figsize=(4.3 * len(idx) + 1.2, 4.3), squeeze=False)
        vlim = self._colour_range()
        for ax, k in zip(axes[0], idx):
            self.plot(ax=ax, level=k, colorbar=False, vlim=vlim)
        title = (f"worst guaranteed acceleration over {len(self.orientations)} orientations and "
                 f"{len(self.directions)} directions (grey: no value at some orientation)")
        if vlim is None or self.empty_reason is not None:
            import textwrap

            why = ("no value anywhere" if vlim is None else "no position held at rest at every orientation")
            why += "" if self.empty_reason is None else ": " + _reason_text(self.empty_reason)
            title += "\n" + "\n".join(textwrap.wrap(why, 40 * len(idx)))
        fig.suptitle(title, fontsize=10)
        fig.tight_layout()
        if vlim is not None:
            fig.colorbar(axes[0][0].images[0], ax=list(axes[0]), label="worst guaranteed acceleration [m/s$^2$]",
                         shrink=0.9)
        return fig


def _cell_centres(lo: float, hi: float, n: int) -> np.ndarray:
    return lo + (np.arange(n) + 0.5) * (hi - lo) / n


def _least_excess(S: np.ndarray, w: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """Tensions with ``S tau = w`` and the smallest total excess over ``[lo, hi]`` [N]: ``min
    sum(e_lo + e_hi)``, ``lo - e_lo <= tau <= hi + e_hi``, ``e >= 0`` (HiGHS). Returns ``(tau,
    e_lo, e_hi)``, or None when ``S tau = w`` has no solution at all."""
    from scipy.optimize import linprog

    n, m = S.shape
    I, Z = np.eye(m), np.zeros((m, m))
    res = linprog(np.r_[np.zeros(m), np.ones(2 * m)],
                  A_ub=np.block([[-I, -I, Z], [I, Z, -I]]), b_ub=np.r_[-lo, hi],
                  A_eq=np.hstack([S, np.zeros((n, 2 * m))]), b_eq=w,
                  bounds=[(None, None)] * m + [(0, None)] * (2 * m), method="highs")
    if res.status != 0:
        return None
    return res.x[:m], res.x[m:2 * m], res.x[2 * m:]


def _azimuth(orientation) -> float:
    """Azimuth of the tilt of the platform's z axis [rad] (module docstring)."""
    from scipy.spatial.transform import Rotation

    R = Rotation.from_rotvec(orientation).as_matrix()
    return float(np.arctan2(R[1, 2], R[0, 2]))


def _empty_reason(robot: Robot, P: np.ndarray, O: np.ndarray, feas: np.ndarray) -> dict:
    """Why no position of ``P`` (N, 3) is held at every orientation of ``O`` (K, 3), from the
    wrench feasibility ``feas`` (N, K) (module docstring)."""
    from ..kinematics import structure_matrix

    alive = np.ones(len(P), bool)
    k = 0
    for k in range(len(O)):
        if not (alive & feas[:, k]).any():
            break
        alive &= feas[:, k]
    candidates = np.flatnonzero(alive)
    w = np.zeros(6)
    if robot.gravity is not None:
        w[:3] = -robot.mass * np.asarray(robot.gravity, float)
    lo = np.broadcast_to(np.asarray(robot.tension_min, float), (robot.m,))
    tmax = np.broadcast_to(np.asarray(robot.tension_max, float), (robot.m,))
    ttor = np.broadcast_to(np.asarray(robot.torque_max / robot.drum_radius, float), (robot.m,))
    hi = np.minimum(tmax, ttor)
    best = None
    for i in candidates:
        try:
            S = structure_matrix(robot, np.r_[P[i], O[k]])
        except ValueError:  # outside the frame or on an anchor
            continue
        if not np.all(np.isfinite(S)):
            continue
        sol = _least_excess(S, w, lo, hi)
        if sol is not None and (best is None or sol[1].sum() + sol[2].sum() < best[1]):
            best = (i, sol[1].sum() + sol[2].sum(), sol)
    tilt, yaw = tilt_and_yaw(O[k])
    out = {"orientation": {"index": int(k), "rotation_vector [rad]": O[k].tolist(),
                           "tilt [deg]": float(np.degrees(tilt[0])), "azimuth [deg]": float(np.degrees(_azimuth(O[k]))),
                           "yaw [deg]": float(np.degrees(yaw[0]))},
           "held_before": int(alive.sum()) if k > 0 else 0}
    if best is None:
        out.update(position=None, cable=None, limit="no tensions hold the platform (singular or outside the frame)")
        return out
    i, total, (tau, e_lo, e_hi) = best
    j = int(np.argmax(np.maximum(e_lo, e_hi)))
    if e_lo[j] >= e_hi[j]:
        limit, value = "tension_min", float(lo[j])
    else:
        limit, value = ("torque_max" if ttor[j] < tmax[j] else "tension_max"), float(hi[j])
    out.update({"position [m]": P[i].tolist(), "cable": robot.cable_names[j], "limit": limit,
                "limit_value [N]": value, "tension [N]": float(tau[j]),
                "excess [N]": float(max(e_lo[j], e_hi[j])), "total_excess [N]": float(total)})
    return out


def _reason_text(reason: dict) -> str:
    """One sentence of :func:`_empty_reason`'s result."""
    o = reason["orientation"]
    at = (f"orientation {o['index']} (tilt {o['tilt [deg]']:.3g} deg, azimuth {o['azimuth [deg]']:.3g} deg, "
          f"yaw {o['yaw [deg]']:.3g} deg)")
    if o["index"] == 0:
        head = f"no position is held at {at}"
    else:
        head = f"the {reason['held_before']} position(s) held up to {at} are not held there"
    if reason.get("cable") is None:
        return f"{head}: {reason['limit']}"
    p = ", ".join(f"{v:.3g}" for v in reason["position [m]"])
    word = "below" if reason["limit"] == "tension_min" else "above"
    limit = reason["limit"] + (" / drum_radius" if reason["limit"] == "torque_max" else "")
    return (f"{head}; the one that misses least, at ({p}) m, needs cable {reason['cable']} at {reason['tension [N]']:.4g} N, "
            f"{word} its {limit} of {reason['limit_value [N]']:.4g} N (total excess over the limits "
            f"{reason['total_excess [N]']:.3g} N)")


#: The blocks of positions the automatic chunking computes and times first in the caller, when
#: there are more than :data:`SERIAL_CHUNK` (the second block one serial call; the first one the
#: serial calls' remainder instead where that is at most half a call).
PROBE_POSITIONS = (16, 256)
#: Positions per call when the study runs serially: few calls (each sets up its problems once an
#: orientation), arrays of a few megabytes.
SERIAL_CHUNK = 256


def _chunk_task(shared, P):
    """One task: a chunk of positions ``P`` over every orientation and direction; ``shared`` the
    robot, orientations, directions, model and solver (shipped to a worker once)."""
    from ..indices import guaranteed_acceleration
    from ..tensions import distribute_tensions

    robot, orientations, directions, model, solver = shared
    N, K = len(P), len(orientations)
    wrench = np.zeros(6)
    if robot.gravity is not None:
        wrench[:3] = -robot.mass * np.asarray(robot.gravity, float)
    tmax = np.minimum(robot.tension_max, robot.torque_max / robot.drum_radius)
    feas = np.zeros((N, K), bool)
    acc = np.full((N, K), np.nan)
    status = np.full((N, K), "ok", dtype="<U16")
    for k, rv in enumerate(orientations):
        poses = np.hstack([P, np.tile(rv, (N, 1))])
        feas[:, k] = distribute_tensions(robot, poses, wrench, tension_max=tmax, solver=solver).ok
        worst = np.full(N, np.inf)
        for d in directions:
            g = guaranteed_acceleration(robot, P, d, orientation=rv, model=model, solver=solver)
            ok = np.isin(g.status, _SOLVED)
            first = ~ok & (status[:, k] == "ok")
            status[first, k] = g.status[first]
            worst = np.minimum(worst, np.where(ok, np.minimum(g.accel_max, -g.accel_min), np.nan))
        acc[:, k] = worst
    return feas, acc, status


def orientation_workspace(robot: Robot, resolution=(8, 6, 4), orientations=None, directions=None, *, box=None,
                          chunk: int | str = "auto", model: str = "full", solver: str | None = "fast", jobs: int = 1,
                          scheduler: str | None = None, workers: int | None = None,
                          progress=None) -> OrientationWorkspace:
    """Wrench feasibility and the worst guaranteed acceleration over a grid and a set of orientations.

    Parameters
    ----------
    robot : Robot
        A spatial rigid robot (``motion: spatial-rigid``).
    resolution : int or (int, int, int)
        Cells along x, y, z of ``box``.
    orientations : array_like, shape (K, 3), optional
        Rotation vectors [rad]; :func:`orientation_set` ``(pi/60, pi/9)`` (3 deg tilt, 20 deg yaw,
        3 x 4 x 3 grid: 27 orientations) by default (examples/robots/spatial_8_cables.yaml holds
        8.3 % of its frame's 8 x 6 x 4 cells at all of them; at a 5 deg tilt, none).
    directions : array_like, shape (D, 3), optional
        Directions of the index (normalised; each taken both ways through a_max and a_min); the
        three axes by default.
    box : (array_like, array_like), optional
        Lower and upper corners of the grid [m]; the robot's frame by default.
    chunk : int or 'auto'
        Positions per task; ``'auto'``: the first positions timed here, the others in tasks of
        about a second each, or serially when the workers would not repay their start
        (:meth:`cdpr.engine.Engine.plan`).
    model, solver
        As for :func:`cdpr.guaranteed_acceleration` (``solver`` also for the tensions).
    jobs, scheduler, workers
        The engine (:class:`cdpr.engine.Engine`).
    progress : callable, optional
        ``progress(done, total)`` in tasks after each one.

    Returns
    -------
    OrientationWorkspace
    """
    from ..engine import Engine, Plan, _sec

    if robot.motion != "spatial-rigid":
        raise ValueError(f"robot: the orientation workspace needs a spatial-rigid robot, got {robot.motion!r}")
    res = (resolution,) * 3 if np.isscalar(resolution) else tuple(resolution)
    if len(res) != 3 or any(isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1 for n in res):
        raise ValueError(f"resolution: expected 3 whole numbers >= 1 (cells along x, y, z), got {resolution!r}")
    if chunk != "auto" and (isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or chunk < 1):
        raise ValueError(f"chunk: expected a whole number >= 1 of positions per task or 'auto', got {chunk!r}")
    lo, hi = (robot.frame_min, robot.frame_max) if box is None else (np.asarray(box[0], float), np.asarray(box[1], float))
    if lo.shape != (3,) or hi.shape != (3,) or not np.all(lo < hi):
        raise ValueError(f"box: expected two corners [m] with min < max on every axis, got {lo.tolist()}, {hi.tolist()}")
    O = orientation_set(np.pi / 60, np.pi / 9) if orientations is None else np.atleast_2d(np.asarray(orientations, float))
    if O.ndim != 2 or O.shape[1] != 3 or not np.all(np.isfinite(O)):
        raise ValueError(f"orientations: expected finite rotation vectors, shape (K, 3) [rad], got shape {O.shape}")
    D = np.eye(3) if directions is None else np.atleast_2d(np.asarray(directions, float))
    norms = np.linalg.norm(D, axis=1) if D.ndim == 2 else np.zeros(0)
    if D.ndim != 2 or D.shape[1] != 3 or not np.all(norms > 0) or not np.all(np.isfinite(norms)):
        raise ValueError(f"directions: expected non-zero finite vectors, shape (D, 3), got shape {D.shape}")
    D = D / norms[:, None]
    check_workspace_size(res, len(O))
    axes = tuple(_cell_centres(lo[i], hi[i], res[i]) for i in range(3))
    P = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    shared = (robot, O, D, model, solver)
    feas = np.zeros((len(P), len(O)), bool)
    acc = np.full((len(P), len(O)), np.nan)
    status = np.full((len(P), len(O)), "ok", dtype="<U16")
    t0 = time.perf_counter()
    # 'auto': no local cluster started before the plan says it is worth it
    with Engine(jobs=jobs, scheduler=scheduler, workers=workers, batch="auto" if chunk == "auto" else 1) as engine:
        done, took = 0, []
        if chunk == "auto" and engine.kind != "serial" and len(P) <= SERIAL_CHUNK:
            # one call: its set-up (about a second an orientation set, whatever the positions)
            # would be paid again by every task, so workers cannot share it at a gain
            t = time.perf_counter()
            feas[:], acc[:], status[:] = _chunk_task(shared, P)
            took.append((len(P), time.perf_counter() - t))
            done = len(P)
            engine.follow(Plan(0, 0.0, 1, False, 0.0, 0.0,
                               f"ran serially: {len(P)} positions in one call ({_sec(took[0][1])}); a job of at most "
                               f"{SERIAL_CHUNK} positions is one call, whose set-up every task of the workers would "
                               "pay again"))
            chunk = SERIAL_CHUNK
        elif chunk == "auto" and engine.kind != "serial":
            # two blocks here, timed: a call costs a + b n for n positions (its set-up per
            # orientation, a, outweighs b at a few positions); the first block also imports what
            # the calls need, which only makes b look smaller (the plan then leans to serial). Where
            # the serial calls' remainder is at most half a call, it is the first block, so that a
            # job the plan keeps serial makes no more calls than a serial run (a first block
            # closer in size to the second would leave b to the noise of the two times)
            rest = len(P) - (math.ceil(len(P) / SERIAL_CHUNK) - 1) * SERIAL_CHUNK
            first = rest if rest <= SERIAL_CHUNK // 2 else PROBE_POSITIONS[0]
            for size in (first, PROBE_POSITIONS[1]):
                t = time.perf_counter()
                sl = slice(done, min(done + size, len(P)))
                feas[sl], acc[sl], status[sl] = _chunk_task(shared, P[sl])
                took.append((sl.stop - sl.start, time.perf_counter() - t))
                done = sl.stop
            (n1, t1), (n2, t2) = took
            per = max(t2 - t1, 0.02 * t2) / max(n2 - n1, 1)
            call = max(t2 - n2 * per, 0.0)
            if done < len(P):
                plan = engine.plan(len(P) - done, per, call=call, serial_batch=SERIAL_CHUNK, unit="positions")
            else:
                plan = Plan(0, per, 1, False, 0.0, 0.0,
                            f"ran serially: {len(P)} positions in two calls, of {n1} and {n2} ({_sec(t1 + t2)}): "
                            "the two that time the job were all of it")
            engine.follow(plan)
            chunk = plan.batch if plan.parallel else SERIAL_CHUNK
        elif chunk == "auto":
            chunk = SERIAL_CHUNK
        starts = list(range(done, len(P), chunk))
        items = [P[s:s + chunk] for s in starts]
        probed = len(took)
        for n, (i, (f, a, s)) in enumerate(engine.as_completed(_chunk_task, items, shared=shared), 1):
            sl = slice(starts[i], starts[i] + len(f))
            feas[sl], acc[sl], status[sl] = f, a, s
            if progress is not None:
                progress(probed + n, probed + len(items))
        cores, kind, note = engine.cores, engine.used, engine.note
    elapsed = time.perf_counter() - t0
    reason = None if feas.all(axis=1).any() else _empty_reason(robot, P, O, feas)
    return OrientationWorkspace(axes=axes, positions=P, orientations=O, directions=D, wrench_feasible=feas,
                                accel=acc, index_status=status, model=model, elapsed=elapsed,
                                engine=kind, cores=cores, tasks=probed + len(items), empty_reason=reason,
                                engine_note=note)
