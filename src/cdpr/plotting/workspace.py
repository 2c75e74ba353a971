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
    "frequency": "lowest natural frequency [Hz]",
    "stiffness": "stiffness along $d$ [N/m]",
}
# Colour maps: sequential for magnitudes, cyclic for an angle.
_CMAPS = {"direction_worst": "twilight", "accel_min": "viridis_r"}
#: What the colour-bar label adds when the colours are on a logarithmic scale.
LOG_SCALE = ", log scale"
# A linear scale is kept while the cells between the 2nd and the 98th percentile span at least
# this share of it; otherwise a few extreme cells (a stiffness map's corners by the anchors, where
# EA / l grows without bound) would leave all the others in one colour.
_ROBUST_SHARE = 0.5


def colour_norm(values, cyclic: bool = False):
    """The colour normalisation of a map's values, and what it adds to the colour-bar label.

    Linear over ``[min, max]`` unless the 2nd..98th percentile range covers less than half of it;
    then logarithmic over ``[min, max]`` for positive values (label ``', log scale'``), or linear
    over the percentile range with the colour bar extended both ways for values of either sign
    (label ``', colours clipped to the 2nd-98th percentile'``).

    Parameters
    ----------
    values : array_like
        The finite values of the map (any shape).
    cyclic : bool
        An angle: always linear.

    Returns
    -------
    norm : matplotlib.colors.Normalize or None
        ``None``: matplotlib's default linear scale.
    label : str
    """
    from matplotlib.colors import LogNorm, Normalize

    v = np.asarray(values, dtype=float).reshape(-1)
    v = v[np.isfinite(v)]
    if cyclic or v.size < 3:
        return None, ""
    lo, hi = float(v.min()), float(v.max())
    p2, p98 = (float(x) for x in np.percentile(v, [2.0, 98.0]))
    if not hi > lo or p98 - p2 >= _ROBUST_SHARE * (hi - lo):
        return None, ""
    if lo > 0:
        return LogNorm(lo, hi), LOG_SCALE
    return Normalize(p2, p98, clip=False), ", colours clipped to the 2nd\u201398th percentile"


def _log_levels(lo: float, hi: float) -> np.ndarray:
    """Contour levels 1, 2, 5 times the powers of ten strictly inside ``(lo, hi)`` (0 < lo < hi)."""
    k = np.arange(np.floor(np.log10(lo)), np.ceil(np.log10(hi)) + 1)
    levels = np.sort(np.outer(10.0**k, [1.0, 2.0, 5.0]).reshape(-1))
    inside = levels[(levels > lo) & (levels < hi)]
    return inside if inside.size else np.geomspace(lo, hi, 5)[1:-1]


def _level_text(v: float) -> str:
    """A contour label: three significant digits, without an exponent for ordinary numbers."""
    return np.format_float_positional(float(f"{v:.3g}"), trim="-").replace("-", "\u2212")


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
    norm, scale = colour_norm(V.compressed(), cyclic=quantity == "direction_worst")
    mesh = ax.pcolormesh(wmap.x_edges, wmap.y_edges, V, cmap=cmap, norm=norm, shading="flat", rasterized=True)
    clipped = norm is not None and scale != LOG_SCALE
    bar = ax.figure.colorbar(mesh, ax=ax, shrink=0.9, extend="both" if clipped else "neither")
    bar.set_label(MAP_LABELS.get(quantity, f"{quantity} [{wmap.units.get(quantity, '')}]") + scale)
    if scale == LOG_SCALE:  # ticks at 1, 2, 5 x 10^k in plain numbers, as the contour labels
        from matplotlib.ticker import NullFormatter

        ticks = _log_levels(norm.vmin, norm.vmax)
        bar.set_ticks(ticks, labels=[_level_text(v) for v in ticks])
        bar.ax.yaxis.set_minor_formatter(NullFormatter())
    if contours and V.count() > 4 and float(V.max() - V.min()) > 0 and quantity != "direction_worst":
        X, Y = np.meshgrid(wmap.x, wmap.y)
        levels = _log_levels(float(V.min()), float(V.max())) if scale == LOG_SCALE else 6
        cs = ax.contour(X, Y, V, levels=levels, colors="k", linewidths=0.6)
        ax.clabel(cs, fmt=_level_text, fontsize=7)
    lo, hi = robot.frame_min[[i, j]], robot.frame_max[[i, j]]
    ax.plot([lo[0], hi[0], hi[0], lo[0], lo[0]], [lo[1], lo[1], hi[1], hi[1], lo[1]], color="#555555", lw=1.0)
    for c, (A, n) in enumerate(zip(robot.anchors, robot.cable_names)):
        a = A[[i, j]]
        ax.scatter([a[0]], [a[1]], marker="^", s=36, color=st.cable_colour(c), zorder=4, clip_on=False)
        if annotate:
            st.name_anchor(ax, n, a, 0.5 * (lo + hi), st.cable_colour(c), gap=4.0, annotation_clip=False)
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
