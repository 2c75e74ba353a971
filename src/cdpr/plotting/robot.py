"""The robot itself: frame, anchors, cables at a pose and a path (thesis fig. 12)."""

from __future__ import annotations

import numpy as np

from . import _style as st
from ._style import styled

__all__ = ["plot_robot"]


def _pose_points(robot, pose):
    """Platform attachment points in the world frame at ``pose`` (position or full pose)."""
    from ..kinematics import attachment_points, default_pose

    pose = np.asarray(pose, float).reshape(-1)
    if pose.size == robot.d and robot.n != robot.d:
        pose = default_pose(robot, pose)
    return pose, pose[: robot.d] + np.asarray(attachment_points(robot, pose), float)


def _path_points(path):
    """Where ``path`` is drawn: parameter values (an even grid of 241 with every break, stop,
    corner and knot of the path) and their positions, shapes (N,) and (N, d)."""
    L = float(path.length)
    s = [np.linspace(0.0, L, 241)]
    for name in ("breaks", "stops", "corners", "knots"):
        extra = getattr(path, name, None)
        if extra is not None:
            s.append(np.asarray(extra, dtype=float).reshape(-1))
    s = np.unique(np.clip(np.concatenate(s), 0.0, L))
    return s, np.asarray(path.position(s), dtype=float)


def _start_pose(robot, path):
    """The pose at the path's start: its position and, for a rigid platform, its orientation."""
    smp = path.sample(np.array([0.0]))
    if robot.is_rigid:
        return np.concatenate([smp.position[0], smp.orientation[0]])
    return np.array(smp.position[0])


def _path_label(path):
    if path.unit == "rad":
        return f"turn in place, {path.length:.4f} rad"
    return f"path, {path.length:.4f} m"


def _midway(path, P):
    """Point and unit direction of travel at the middle of the path (``None`` for a turn in place)."""
    if path.unit == "rad":
        return None
    smp = path.sample(np.array([0.5 * path.length]))
    t = smp.tangent[0]
    return smp.position[0], t / np.linalg.norm(t)


@styled
def plot_robot(robot, pose=None, path=None, ax=None, annotate: bool = True, title: bool = True):
    """Frame, anchors, cables at a pose and, optionally, a path with its direction of travel.

    Parameters
    ----------
    robot : Robot
    pose : array_like, optional
        Platform pose (or position) where the cables are drawn [m, rad]; the path's start (with
        its orientation), or the frame centre, by default.
    path : cdpr.paths.Path, optional
        Any path kind (line, arc, polyline, spline, turn in place, segments; a
        ``cdpr.trajectory.StraightPath`` is a line), of the robot's dimension: drawn through its
        corners and breaks with an arrow in the direction of travel at mid-length; a turn in place
        as a ring at its position. A planar straight path also gets the angle ``epsilon`` to the
        x axis.
    ax : Axes, optional
        A 2-D Axes for planar robots, a 3-D Axes (``projection='3d'``) for spatial ones.
    annotate : bool
        Name the anchors and label the path's end points.
    title : bool
        Put a short title on the plot.

    Returns
    -------
    Axes
        Lines: the frame, one per cable, the platform, then the path. The axes are named after
        the robot's coordinates (:attr:`Robot.axis_names`: ``x`` and ``z`` for a model in the XZ
        plane). A spatial robot drawn on a figure of its own gets its legend beside the axes as a
        figure legend (``ax.figure.legends``), inside the canvas; into a given Axes, an Axes legend.
    """
    if path is not None and path.d != robot.d:
        raise ValueError(f"path: has {path.d} coordinates per point, the robot {robot.d} [m]")
    if pose is None:
        pose = _start_pose(robot, path) if path is not None else 0.5 * (robot.frame_min + robot.frame_max)
    pose, B = _pose_points(robot, pose)
    if robot.d == 3:
        return _plot_spatial(robot, pose, B, path, ax, annotate, title)
    names = robot.axis_names
    ax = st.new_axes(ax, figsize=(4.8, 4.6))
    lo, hi = robot.frame_min, robot.frame_max
    ax.plot([lo[0], hi[0], hi[0], lo[0], lo[0]], [lo[1], lo[1], hi[1], hi[1], lo[1]], color="#555555", lw=1.0,
            label="frame")
    centre = 0.5 * (lo + hi)
    for i, (A, n) in enumerate(zip(robot.anchors, robot.cable_names)):
        ax.plot([A[0], B[i, 0]], [A[1], B[i, 1]], color=st.cable_colour(i), lw=1.1, label=st.cable_label(n))
        ax.scatter([A[0]], [A[1]], marker="^", s=40, color=st.cable_colour(i), zorder=4)
        if annotate:
            st.name_anchor(ax, n, A, centre, st.cable_colour(i), gap=5.0, fontsize=9)
    if robot.is_rigid:
        c = B.mean(axis=0)  # outline in angular order, whatever the order of the cables
        order = np.argsort(np.arctan2(B[:, 1] - c[1], B[:, 0] - c[0]))
        ring = np.vstack([B[order], B[order[:1]]])
        ax.plot(ring[:, 0], ring[:, 1], color="k", lw=1.2, label="platform")
    else:
        ax.plot([pose[0]], [pose[1]], "o", color="k", ms=6, label="platform")
    if path is not None:
        _planar_path(ax, path, annotate, float(np.max(hi - lo)))
    pad = 0.06 * float(np.max(hi - lo))
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_xlabel(f"${names[0]}$ [m]")
    ax.set_ylabel(f"${names[1]}$ [m]")
    if title:
        ax.set_title(f"{robot.name}: {robot.m} cables, {robot.motion}")
    st.legend(ax, fontsize=7, loc="center left", bbox_to_anchor=(1.02, 0.5))
    return ax


def _planar_path(ax, path, annotate, span):
    s, P = _path_points(path)
    start, end = P[0], P[-1]
    if path.unit == "rad":  # a turn in place: a ring at the fixed position
        ax.plot(P[:1, 0], P[:1, 1], "o", mfc="none", mec="k", mew=1.6, ms=11, label=_path_label(path))
        return
    ax.plot(P[:, 0], P[:, 1], color="k", lw=1.8, label=_path_label(path))
    straight = hasattr(path, "direction")
    if straight:
        a, b = start + 0.35 * (end - start), start + 0.65 * (end - start)
    else:  # the arrow head alone, on the curve at mid-length
        mid, t = _midway(path, P)
        a, b = mid - 0.02 * span * t, mid + 0.02 * span * t
    ax.annotate("", xy=b, xytext=a, arrowprops={"arrowstyle": "-|>", "color": "k", "lw": 1.8, "mutation_scale": 18})
    if not annotate:
        return
    ax.annotate(f"start ({start[0]:g}, {start[1]:g})", start, xytext=(-4, 8),
                textcoords="offset points", ha="right", fontsize=8)
    ax.annotate(f"end ({end[0]:g}, {end[1]:g})", end, xytext=(4, -12),
                textcoords="offset points", ha="left", fontsize=8)
    if straight:
        eps = float(np.arctan2(path.direction[1], path.direction[0]))
        r = 0.12 * span
        from matplotlib.patches import Arc

        th = sorted([0.0, np.degrees(eps)])
        ax.add_patch(Arc(start, 2 * r, 2 * r, theta1=th[0], theta2=th[1], color="#555555", lw=0.8))
        ax.plot([start[0], start[0] + 1.3 * r], [start[1]] * 2, color="#555555", lw=0.6, ls=":")
        mid = np.radians(0.5 * (th[0] + th[1]))
        ax.annotate(f"$\\epsilon$ = {eps:.4f} rad", start + 1.05 * r * np.array([np.cos(mid), np.sin(mid)]),
                    xytext=(4, 0), textcoords="offset points", fontsize=8, va="center")


def _plot_spatial(robot, pose, B, path, ax, annotate, title):
    own = ax is None  # a figure of its own: the legend goes beside the axes, in the layout
    ax = st.new_axes(ax, projection="3d", figsize=(6.4, 4.8))
    lo, hi = robot.frame_min, robot.frame_max
    # the 12 edges of the frame box as one line (NaN breaks)
    xs, ys, zs = [], [], []
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    for i in range(8):
        for j in range(i + 1, 8):
            if np.count_nonzero(corners[i] != corners[j]) == 1:
                for c, arr in zip(corners[[i, j]].T, (xs, ys, zs)):
                    arr.extend(list(c) + [np.nan])
    ax.plot(xs, ys, zs, color="#888888", lw=0.8, label="frame")
    for i, (A, n) in enumerate(zip(robot.anchors, robot.cable_names)):
        ax.plot([A[0], B[i, 0]], [A[1], B[i, 1]], [A[2], B[i, 2]], color=st.cable_colour(i), lw=1.0, label=st.cable_label(n))
        if annotate:
            ax.text(A[0], A[1], A[2], f" {n}", fontsize=7, color=st.cable_colour(i))
    if robot.is_rigid:
        from scipy.spatial import ConvexHull

        try:
            hull = ConvexHull(B)
            edges = set()
            for simplex in hull.simplices:
                for a in range(3):
                    e = tuple(sorted((simplex[a], simplex[(a + 1) % 3])))
                    edges.add(e)
            px, py, pz = [], [], []
            for a, b in sorted(edges):
                for c, arr in zip(B[[a, b]].T, (px, py, pz)):
                    arr.extend(list(c) + [np.nan])
            ax.plot(px, py, pz, color="k", lw=0.9, label="platform")
        except Exception:  # flat or degenerate attachment sets: just the points
            ax.plot(B[:, 0], B[:, 1], B[:, 2], "k.", label="platform")
    else:
        ax.plot([pose[0]], [pose[1]], [pose[2]], "ko", ms=5, label="platform")
    if path is not None:
        s, P = _path_points(path)
        if path.unit == "rad":  # a turn in place
            ax.plot(P[:1, 0], P[:1, 1], P[:1, 2], "o", mfc="none", mec="k", mew=1.6, ms=11, label=_path_label(path))
        else:
            ax.plot(P[:, 0], P[:, 1], P[:, 2], color="k", lw=1.8, label=_path_label(path))
            mid, t = _midway(path, P)
            arrow = 0.12 * float(np.max(hi - lo)) * t
            ax.quiver(*(mid - 0.5 * arrow), *arrow, color="k", arrow_length_ratio=0.5, lw=1.4)
    ax.set_xlabel("$x$ [m]")
    ax.set_ylabel("$y$ [m]")
    ax.set_zlabel("$z$ [m]", labelpad=2)
    try:
        ax.set_box_aspect(tuple(np.maximum(hi - lo, 1e-9)))
    except Exception:  # old matplotlib
        pass
    if title:
        ax.set_title(f"{robot.name}: {robot.m} cables, {robot.motion}")
    if own and ax.figure.get_layout_engine() is not None:
        # beside the axes, where the layout keeps room for it: an Axes legend placed outside a 3-D
        # Axes is left out of the layout and runs over the z label or off the canvas
        handles, labels = ax.get_legend_handles_labels()
        ax.figure.legend(handles, labels, fontsize=7, loc="outside right upper")
    else:
        st.legend(ax, fontsize=6.5, loc="upper left", bbox_to_anchor=(1.05, 1.0))
    return ax
