r"""Workspace maps: the performance indices on a grid of positions over a plane of the frame.

A map evaluates, at the centre of each cell of an ``nx`` x ``ny`` grid, either

* the index for **one direction** ``d`` (:func:`workspace_map` with ``direction=``): the
  guaranteed acceleration ``a_max`` and deceleration ``a_min`` with their speed ranges (thesis
  sec. 3.4, :func:`cdpr.indices.guaranteed_acceleration`) and the earlier maximum force along
  ``d`` (sec. 3.2, :func:`cdpr.indices.max_force`); or
* the **worst case over directions** (``directions=K``): at each cell the least ``a_max`` over
  ``K`` directions evenly spread over the full circle of the map's plane, and the least upper end
  of their speed ranges. Moving along ``-d`` is decelerating along ``d``
  (``a_max(-d) = -a_min(d)``, and the speed ranges agree, the centripetal term being even in the
  speed), so ``K / 2`` directions over a half circle give all ``K``.

The grid lies in a coordinate plane of the frame: ``'xy'`` for planar robots; ``'xy'``, ``'xz'``
or ``'yz'`` at a fixed ``level`` of the third coordinate for spatial ones. A rigid platform keeps
one orientation over the map. Every cell has a status (``'ok'``, ``'unbounded'`` for a speed
range without upper end, or why the index has no value there), and the values are NaN where it
has none. The worst case is a sampled minimum: the least ``a_max`` over all directions is at
most the map's value.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .indices import max_force
from .robot import Robot
from ._repr import result_repr

__all__ = ["WorkspaceMap", "workspace_map", "map_grid", "DIRECTION_QUANTITIES", "WORST_QUANTITIES", "PLANES"]

#: Quantities of a one-direction map: name -> (description, unit).
DIRECTION_QUANTITIES = {
    "accel_max": ("maximum guaranteed acceleration a_max", "m/s^2"),
    "accel_min": ("maximum guaranteed deceleration a_min", "m/s^2"),
    "speed_max_accel": ("upper end of the speed range of a_max", "m/s"),
    "speed_max_decel": ("upper end of the speed range of a_min", "m/s"),
    "max_force": ("maximum cable force along d (sec. 3.2, torque limits included)", "N"),
}
#: Quantities of a worst-case map: name -> (description, unit).
WORST_QUANTITIES = {
    "accel_worst": ("least a_max over the directions", "m/s^2"),
    "speed_worst": ("least upper end of the speed ranges of a_max over the directions", "m/s"),
    "direction_worst": ("angle of the direction of least a_max in the map plane", "rad"),
}
#: Coordinate planes a map can lie in, as indices of the two position coordinates.
PLANES = {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}
# Statuses of cells that have a value.
_VALUED = ("ok", "unbounded")


@dataclass(frozen=True)
class WorkspaceMap:
    """An index on a grid of positions.

    Attributes
    ----------
    robot : Robot
    plane : str
        ``'xy'``, ``'xz'`` or ``'yz'``.
    x, y : ndarray, shape (nx,), (ny,)
        Cell centres along the plane's first and second coordinate [m].
    x_edges, y_edges : ndarray, shape (nx + 1,), (ny + 1,)
        Cell edges [m].
    positions : ndarray, shape (ny, nx, d)
        Centre-of-mass position of each cell [m] (``level`` in the third coordinate).
    status : ndarray of str, shape (ny, nx)
        ``'ok'``, ``'unbounded'`` (a speed range without upper end), or why the index has no
        value there (``'infeasible'``, ``'singular'``, ``'outside_frame'``). In a worst-case
        map, the first such reason over the directions.
    values : dict of str to ndarray, shape (ny, nx)
        One grid per quantity (:data:`DIRECTION_QUANTITIES` or :data:`WORST_QUANTITIES`), in the
        units of :attr:`units`; NaN where the cell has no value (and ``max_force`` also where its
        own LP has no optimum), ``inf`` for a speed range without upper end.
    units : dict of str to str
    direction : ndarray, shape (d,) or None
        The unit direction of a one-direction map.
    directions : ndarray, shape (K, d) or None
        The directions of a worst-case map.
    level : float or None
        The fixed third coordinate of a spatial robot's map [m].
    model : str
    solver : str
    orientation : ndarray or None
    compute_seconds : float
        Wall time of the computation [s].
    method : str
        How the guaranteed-acceleration index was computed: ``'lp'`` or ``'polygon'``
        (:func:`workspace_map`).
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    robot: Robot = field(repr=False)
    plane: str
    x: np.ndarray
    y: np.ndarray
    x_edges: np.ndarray
    y_edges: np.ndarray
    positions: np.ndarray
    status: np.ndarray
    values: dict
    units: dict
    direction: np.ndarray | None
    directions: np.ndarray | None
    level: float | None
    model: str
    solver: str
    orientation: np.ndarray | None
    compute_seconds: float
    method: str = "lp"

    @property
    def plane_name(self) -> str:
        """The plane by its world axes: ``plane`` for a spatial robot; a planar robot's own axes
        (:attr:`Robot.axis_names`, ``'xz'`` for a model in the XZ plane) where ``plane`` is ``'xy'``."""
        return self.plane if self.robot.d == 3 else self.robot.axis_names

    @property
    def valid(self) -> np.ndarray:
        """Boolean grid of the cells with a value (status ``'ok'`` or ``'unbounded'``), shape (ny, nx)."""
        return np.isin(self.status, _VALUED)

    def grid(self, quantity: str) -> np.ndarray:
        """The grid of one quantity, shape (ny, nx), in ``units[quantity]``."""
        if quantity not in self.values:
            raise ValueError(f"quantity: {quantity!r} is not in this map; expected one of {', '.join(self.values)}")
        return self.values[quantity]

    def share_at_least(self, quantity: str, threshold: float) -> float:
        """Share of all cells (any status) where ``quantity >= threshold`` (``<=`` for a_min, whose
        values are negative: the deceleration is at least ``|threshold|``)."""
        v = self.grid(quantity)
        with np.errstate(invalid="ignore"):
            hit = (v <= -abs(threshold)) if quantity == "accel_min" else (v >= threshold)
        return float(np.mean(hit & self.valid))

    def summary(self) -> dict:
        """Per quantity: min, median and max over the cells with a value, with the unit; and the
        share of such cells."""
        out = {"cells": int(self.status.size), "share_valid": float(np.mean(self.valid)), "quantities": {}}
        for q, v in self.values.items():
            a = v[self.valid]
            fin = a[np.isfinite(a)]
            out["quantities"][q] = {
                "unit": self.units[q],
                "min": float(fin.min()) if fin.size else float("nan"),
                "median": float(np.median(fin)) if fin.size else float("nan"),
                "max": float(fin.max()) if fin.size else float("nan"),
                "unbounded_cells": int(np.sum(np.isinf(a))),
            }
        return out

    def to_dict(self) -> dict:
        """The JSON view used by ``cdpr map --json``: grids as nested lists (rows along y)."""
        return {
            "plane": self.plane,
            "level": self.level,
            "model": self.model,
            "solver": self.solver,
            "method": self.method,
            "direction": self.direction,
            "directions": self.directions,
            "x": self.x,
            "y": self.y,
            "status": self.status.tolist(),
            "values": {q: v for q, v in self.values.items()},
            "units": dict(self.units),
            "summary": self.summary(),
            "compute_seconds": self.compute_seconds,
        }

    def columns(self) -> tuple[list[str], list[np.ndarray]]:
        """One row per cell: headers (with units) and columns, for a CSV file."""
        a, b = self.plane_name
        headers = [f"{a} [m]", f"{b} [m]", "status"]
        X, Y = np.meshgrid(self.x, self.y)
        cols = [X.ravel(), Y.ravel(), self.status.ravel()]
        for q, v in self.values.items():
            headers.append(f"{q} [{self.units[q]}]")
            cols.append(v.ravel())
        return headers, cols

    def plot(self, quantity: str | None = None, ax=None, contours: bool = True):
        """Colour map of one quantity (the first by default) with the frame and anchors."""
        from .plotting import plot_workspace_map

        return plot_workspace_map(self, quantity=quantity, ax=ax, contours=contours)


def map_grid(robot: Robot, resolution=50, x_range=None, y_range=None, plane: str = "xy", level=None):
    """Cell centres and edges of a map grid, and the positions of its cells.

    Parameters
    ----------
    robot : Robot
    resolution : int or (int, int)
        Cells along the plane's first and second coordinate (``nx, ny``), each at least 2.
    x_range, y_range : (float, float), optional
        Extent along the first and second coordinate [m]; the frame's by default. Must lie inside
        the frame.
    plane : {'xy', 'xz', 'yz'}
        ``'xy'`` only for planar robots.
    level : float, optional
        The third coordinate of a spatial robot's map [m]; the frame's middle by default.

    Returns
    -------
    x, y, x_edges, y_edges, positions, level
        ``positions`` has shape (ny, nx, d); ``level`` is None for planar robots.

    Raises
    ------
    ValueError
        Naming the argument, the value and the unit.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.workspace import map_grid
    >>> x, y, x_edges, y_edges, P, level = map_grid(cdpr.load_robot(), resolution=(5, 2))
    >>> x.tolist(), y.tolist(), P.shape, level
    ([0.5, 1.5, 2.5, 3.5, 4.5], [1.25, 3.75], (2, 5, 2), None)
    """
    if plane not in PLANES:
        raise ValueError(f"plane: expected one of {', '.join(PLANES)}, got {plane!r}")
    if robot.d == 2 and plane != "xy":
        raise ValueError(f"plane: a planar robot's map lies in 'xy', got {plane!r}")
    res = np.atleast_1d(np.asarray(resolution))
    if res.size == 1:
        res = np.repeat(res, 2)
    if res.size != 2 or not all(float(r).is_integer() and r >= 2 for r in res):
        raise ValueError(f"resolution: expected one or two whole numbers >= 2 (cells), got {resolution!r}")
    nx, ny = int(res[0]), int(res[1])
    i, j = PLANES[plane]
    lo, hi = robot.frame_min, robot.frame_max
    tol = 1e-9 * max(float(np.max(hi - lo)), 1.0)
    ranges = []
    for name, rng, k in (("x_range", x_range, i), ("y_range", y_range, j)):
        a, b = (lo[k], hi[k]) if rng is None else (float(v) for v in rng)
        if not (np.isfinite(a) and np.isfinite(b)) or a >= b:
            raise ValueError(f"{name}: expected two finite numbers, the first below the second [m], got {rng!r}")
        if a < lo[k] - tol or b > hi[k] + tol:
            raise ValueError(f"{name}: {a:g}..{b:g} m leaves the frame's {'xyz'[k]} extent {lo[k]:g}..{hi[k]:g} m")
        ranges.append((a, b))
    if robot.d == 2:
        if level is not None:
            raise ValueError("level: only for spatial robots (a planar robot's map is its whole plane)")
        third = None
    else:
        k = 3 - i - j
        third = 0.5 * (lo[k] + hi[k]) if level is None else float(level)
        if not np.isfinite(third) or third < lo[k] - tol or third > hi[k] + tol:
            raise ValueError(f"level: {third:g} m leaves the frame's {'xyz'[k]} extent {lo[k]:g}..{hi[k]:g} m")
    x_edges = np.linspace(*ranges[0], nx + 1)
    y_edges = np.linspace(*ranges[1], ny + 1)
    x = 0.5 * (x_edges[:-1] + x_edges[1:])
    y = 0.5 * (y_edges[:-1] + y_edges[1:])
    X, Y = np.meshgrid(x, y)
    P = np.zeros((ny, nx, robot.d))
    P[..., i], P[..., j] = X, Y
    if third is not None:
        P[..., 3 - i - j] = third
    return x, y, x_edges, y_edges, P, third


def _index_values(robot: Robot, flat: np.ndarray, direction, orientation, model: str, solver, method: str = "lp"):
    """Status and the four values of the guaranteed-acceleration index at the cells ``flat``
    (shape (N, d)) along ``direction``: those of :func:`cdpr.indices.guaranteed_acceleration`,
    computed chunk by chunk and without its tensions and torques, so that a large map stays
    within the memory bound (``method`` as there). Returns ``(status (N,), values, unit direction)``."""
    from .formulation import MODELS, line_sample
    from .indices.guaranteed import _index_chunks, direction_frame, guaranteed_acceleration

    if robot.has_friction:  # the friction iterations run on the whole grid at once: not chunked
        ga = guaranteed_acceleration(robot, flat, direction, orientation=orientation, model=model, solver=solver)
        return ga.status, {"accel_max": ga.accel_max, "accel_min": ga.accel_min,
                           "speed_max_accel": ga.speed_max_accel, "speed_max_decel": ga.speed_max_decel}, ga.direction
    if model not in MODELS:
        raise ValueError(f"model: expected one of {', '.join(MODELS)}, got {model!r}")
    d, _ = direction_frame(direction)
    if d.size != robot.d:
        raise ValueError(f"direction: expected {robot.d} components, got {d.size}")
    sample = line_sample(flat, d, orientation=orientation if robot.is_rigid else None)
    N = flat.shape[0]
    status = np.empty(N, dtype=object)
    names = {"accel_max": "accel", "accel_min": "decel", "speed_max_accel": "accel_speed",
             "speed_max_decel": "decel_speed"}
    values = {q: np.full(N, np.nan) for q in names}
    for sl, st, part in _index_chunks(robot, sample, model, solver, method=method):
        status[sl] = st
        for q, family in names.items():
            values[q][sl] = part[family]["value"]
    return status.astype(str), values, d


def _plane_directions(robot: Robot, plane: str, angles: np.ndarray) -> np.ndarray:
    """Unit directions at ``angles`` [rad] from the plane's first axis, shape (K, d)."""
    i, j = PLANES[plane]
    D = np.zeros((angles.size, robot.d))
    D[:, i], D[:, j] = np.cos(angles), np.sin(angles)
    return D


def workspace_map(
    robot: Robot,
    direction=None,
    *,
    directions: int | None = None,
    resolution=50,
    x_range=None,
    y_range=None,
    plane: str = "xy",
    level=None,
    orientation=None,
    model: str = "full",
    solver: str | None = None,
    method: str = "lp",
) -> WorkspaceMap:
    """The guaranteed-acceleration index (and the max-force index) over a grid of positions.

    Parameters
    ----------
    robot : Robot
    direction : array_like, shape (d,), optional
        Direction of motion of a one-direction map (normalised here).
    directions : int, optional
        Instead of ``direction``: the worst case over this many directions evenly spread over the
        circle of the map's plane (an even number >= 4; module docstring).
    resolution, x_range, y_range, plane, level
        The grid (:func:`map_grid`).
    orientation : array_like, optional
        Fixed orientation of a rigid platform [rad].
    model : {'full', 'simplified'}
        Model of the guaranteed-acceleration LPs.
    solver : {'reference', 'fast'}, optional
        LP backend.
    method : {'lp', 'polygon'}
        How the guaranteed-acceleration index is computed at each cell
        (:func:`cdpr.indices.guaranteed_acceleration`): its batched LPs (default), or read off the
        admissible ``(u, x)`` polygon of each cell (the same values to rounding; faster with the
        compiled kernels, ``cdpr[fast]``). The max-force index is an LP either way.

    Returns
    -------
    WorkspaceMap
        Never raises on an infeasible cell: each cell has a status.

    Raises
    ------
    ValueError
        For bad arguments (neither or both of ``direction`` and ``directions``, a zero direction,
        a grid outside the frame, ...), naming the argument.

    Examples
    --------
    The guaranteed acceleration towards the lower right on a 4 x 4 grid of the thesis robot:

    >>> import numpy as np, cdpr
    >>> wmap = cdpr.workspace_map(cdpr.load_robot(), [1.0, -1.0], resolution=4)
    >>> wmap.grid("accel_max").shape, wmap.units["accel_max"], bool(wmap.valid.all())
    ((4, 4), 'm/s^2', True)
    >>> round(float(np.max(wmap.grid("accel_max"))), 2)   # largest a_max on the grid [m/s^2]
    12.5
    """
    import time

    from .solvers import DEFAULT_SOLVER

    if (direction is None) == (directions is None):
        raise ValueError("direction: give either a direction or a number of directions (directions=K), not both or neither")
    if method not in ("lp", "polygon"):
        raise ValueError(f"method: expected 'lp' or 'polygon', got {method!r}")
    x, y, xe, ye, P, third = map_grid(robot, resolution, x_range, y_range, plane, level)
    ny, nx = P.shape[:2]
    flat = P.reshape(-1, robot.d)
    t0 = time.perf_counter()
    if direction is not None:
        d = np.asarray(direction, dtype=float).reshape(-1)
        if d.size != robot.d:
            raise ValueError(f"direction: expected {robot.d} components, got {d.size}")
        status, values, unit_d = _index_values(robot, flat, d, orientation, model, solver, method)
        mf = max_force(robot, flat, d, orientation=orientation, solver=solver)
        values["max_force"] = np.where(mf.status == "ok", mf.force, np.nan)
        units = {q: u for q, (_, u) in DIRECTION_QUANTITIES.items()}
        dirs = None
    else:
        K = int(directions)
        if K != directions or K < 4 or K % 2:
            raise ValueError(f"directions: expected an even whole number >= 4, got {directions!r}")
        angles = np.pi * np.arange(K // 2) / (K // 2)  # half circle; the other half by symmetry
        half = _plane_directions(robot, plane, angles)
        N = flat.shape[0]
        acc = np.full((K, N), np.nan)
        spd = np.full((K, N), np.nan)
        status = np.full(N, "ok", dtype=object)
        for k, d in enumerate(half):
            ga_status, ga, _ = _index_values(robot, flat, d, orientation, model, solver, method)
            acc[k], spd[k] = ga["accel_max"], ga["speed_max_accel"]
            acc[k + K // 2], spd[k + K // 2] = -ga["accel_min"], ga["speed_max_decel"]  # along -d
            first = (status == "ok") & (ga_status != "ok")
            status[first] = ga_status[first]
            del ga
        ok = np.isin(status, _VALUED)
        worst = np.argmin(np.where(np.isnan(acc), np.inf, acc), axis=0)
        cols = np.arange(N)
        all_angles = np.concatenate([angles, angles + np.pi])
        values = {
            "accel_worst": np.where(ok, acc[worst, cols], np.nan),
            "speed_worst": np.where(ok, np.min(np.where(np.isnan(spd), np.inf, spd), axis=0), np.nan),
            "direction_worst": np.where(ok, all_angles[worst], np.nan),
        }
        status = status.astype(str)
        units = {q: u for q, (_, u) in WORST_QUANTITIES.items()}
        unit_d, dirs = None, _plane_directions(robot, plane, all_angles)
    elapsed = time.perf_counter() - t0
    valued = np.isin(status, _VALUED)
    values = {q: np.where(valued, v, np.nan).reshape(ny, nx) for q, v in values.items()}
    return WorkspaceMap(
        robot=robot,
        plane=plane,
        x=x,
        y=y,
        x_edges=xe,
        y_edges=ye,
        positions=P,
        status=np.asarray(status, dtype=str).reshape(ny, nx),
        values=values,
        units=units,
        direction=unit_d,
        directions=dirs,
        level=third,
        model=model,
        solver=solver or DEFAULT_SOLVER,
        orientation=None if orientation is None else np.asarray(orientation, float),
        compute_seconds=elapsed,
        method=method,
    )
