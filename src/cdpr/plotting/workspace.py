"""Workspace maps: one quantity of a :class:`cdpr.workspace.WorkspaceMap` as a colour map."""

from __future__ import annotations

import numpy as np

from . import _style as st
from ._style import styled

__all__ = ["plot_workspace_map", "MAP_LABELS"]

#: Colour-bar labels of the map quantities (units in brackets).
MAP_LABELS = {
    "accel_max": "$a_{max}$ [m/s$^2$]",
    "accel_min": "$a_{min}$ [m/s$^2$]",
    "speed_max_accel": "upper end of the speed range of $a_{max}$ [m/s]",
    "speed_max_decel": "upper end of the speed range of $a_{min}$ [m/s]",
    "max_force": "maximum force along $d$ [N]",
    "accel_worst": "least $a_{max}$ over the directions [m/s$^2$]",
    "speed_worst": "least speed range of $a_{max}$ [m/s]",
    "direction_worst": "direction of least $a_{max}$ [rad]",
}
# Colour maps: sequential for magnitudes, cyclic for an angle.
_CMAPS = {"direction_worst": "twilight", "accel_min": "viridis_r"}


@styled
def plot_workspace_map(wmap, quantity: str | None = None, ax=None, contours: bool = True, annotate: bool = True):
    """Colour map of one quantity over the grid, with the frame, the anchors and the direction.

    Parameters
    ----------
    wmap : cdpr.workspace.WorkspaceMap
    quantity : str, optional
        A key of ``wmap.values``; the first one by default.
    ax : Axes, optional
    contours : bool
        Draw labelled contour lines over the colours.
    annotate : bool
        Name the anchors that lie in (or project onto) the map's plane, draw the direction arrow
        of a one-direction map, and put a title.

    Returns
    -------
    Axes
        Cells without a value (infeasible, singular) are drawn in light grey; a legend entry
        says so when there are any.
    """
    from matplotlib.patches import Patch

    quantity = quantity or next(iter(wmap.values))
    V = np.ma.masked_invalid(wmap.grid(quantity))
    i, j = {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}[wmap.plane]
    robot = wmap.robot
    names = robot.axis_names  # a planar model in the XZ plane: its coordinates are x and z
    ax = st.new_axes(ax, figsize=(5.4, 4.4))
    import matplotlib

    cmap = matplotlib.colormaps[_CMAPS.get(quantity, "viridis")].with_extremes(bad="#DDDDDD")
    if np.isinf(V).any():  # unbounded speed ranges: drawn at the top of the scale
        fin = V[np.isfinite(V)]
        V = np.ma.masked_invalid(np.where(np.isinf(V.filled(np.nan)), fin.max() if fin.size else 0.0, V.filled(np.nan)))
    mesh = ax.pcolormesh(wmap.x_edges, wmap.y_edges, V, cmap=cmap, shading="flat", rasterized=True)
    bar = ax.figure.colorbar(mesh, ax=ax, shrink=0.9)
    bar.set_label(MAP_LABELS.get(quantity, f"{quantity} [{wmap.units.get(quantity, '')}]"))
    if contours and V.count() > 4 and float(V.max() - V.min()) > 0 and quantity != "direction_worst":
        X, Y = np.meshgrid(wmap.x, wmap.y)
        cs = ax.contour(X, Y, V, levels=6, colors="k", linewidths=0.6)
        ax.clabel(cs, fmt="%.3g", fontsize=7)
    lo, hi = robot.frame_min[[i, j]], robot.frame_max[[i, j]]
    ax.plot([lo[0], hi[0], hi[0], lo[0], lo[0]], [lo[1], lo[1], hi[1], hi[1], lo[1]], color="#555555", lw=1.0)
    for c, (A, n) in enumerate(zip(robot.anchors, robot.cable_names)):
        a = A[[i, j]]
        ax.scatter([a[0]], [a[1]], marker="^", s=36, color=st.cable_colour(c), zorder=4, clip_on=False)
        if annotate:
            off = np.sign(a - 0.5 * (lo + hi))
            ax.annotate(n, a, xytext=(7 * off[0], 7 * off[1]), textcoords="offset points", ha="center", va="center",
                        fontsize=8, fontweight="bold", color=st.cable_colour(c), annotation_clip=False)
    if annotate and wmap.direction is not None:
        d = wmap.direction[[i, j]]
        if np.linalg.norm(d) > 1e-12:
            span = float(np.max(hi - lo))
            tail = lo + 0.08 * span
            ax.annotate("", xy=tail + 0.12 * span * d / np.linalg.norm(d), xytext=tail,
                        arrowprops={"arrowstyle": "-|>", "color": "k", "lw": 1.4, "mutation_scale": 14})
            ax.annotate("$d$", tail, xytext=(-10, -4), textcoords="offset points", fontsize=9)
    if (~wmap.valid).any():
        ax.legend(handles=[Patch(facecolor="#DDDDDD", edgecolor="#999999", label="no value (infeasible, singular)")],
                  loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=7)
    # room inside the axes for the anchor names, off the spines and tick labels
    pad = (0.09 if annotate else 0.04) * float(np.max(hi - lo))
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.grid(False)
    ax.set_xlabel(f"${names[i]}$ [m]")
    ax.set_ylabel(f"${names[j]}$ [m]")
    if annotate:
        if wmap.direction is not None:
            what = f"direction ({', '.join(f'{v:.3g}' for v in wmap.direction)})"
        elif wmap.directions is not None:
            what = f"worst of {len(wmap.directions)} directions"
        else:
            what = quantity or next(iter(wmap.values))
        level = f", {'xyz'[3 - i - j]} = {wmap.level:g} m" if wmap.level is not None else ""
        ax.set_title(f"{robot.name}: {what}{level}, {wmap.model} model")
    return ax
