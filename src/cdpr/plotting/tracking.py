"""Desired against obtained motion of a simulated law (thesis figs 34-42)."""

from __future__ import annotations

import numpy as np

from . import _style as st
from ._style import styled

__all__ = ["plot_tracking", "plot_path_obtained", "TRACKING_QUANTITIES"]

#: ``which=`` values of :func:`plot_tracking`.
TRACKING_QUANTITIES = ("accel", "speed", "position", "tension")

_LABEL = {
    "accel": (st.ACCEL_ALONG, "a_d", "m/s$^2$", "acceleration"),
    "speed": (st.SPEED_ALONG, "v_d", "m/s", "speed"),
    "position": (st.POSITION, "x_d", "m", "position"),
    "tension": (st.TENSION, r"\tau", "N", "tensions"),
}
_ATTR = {"accel": "accel", "speed": "speed", "position": "s", "tension": "tension"}
# The verification's largest error of each quantity (norm of the whole vector, all samples).
_WHOLE = {"accel": "max_accel_error", "speed": "max_speed_error", "position": "max_position_error"}


def _data(v, which):
    attr = _ATTR[which]
    return np.asarray(getattr(v, "desired_" + attr), float), np.asarray(getattr(v, "obtained_" + attr), float)


@styled
def plot_tracking(verification, ax=None, which: str = "accel", difference: bool = False, x: str = "both",
                  robot=None, title: bool = True):
    """Desired and obtained motion, or their difference, in time and along the path.

    Parameters
    ----------
    verification : cdpr.simulation.LawVerification
    ax : matplotlib Axes or a pair of them (``x='both'``), optional
        Drawn into when given; a new figure otherwise.
    which : {'accel', 'speed', 'position', 'tension'}
        Acceleration (fig. 34/35), speed (36/37), position along the path (38/39), tensions
        (41/42).
    difference : bool
        Plot desired minus obtained (figs 35, 37, 39, 42) instead of both curves.
    x : {'both', 'time', 's'}
        Against time, against the (desired) distance along the path, or both side by side.
    robot : Robot, optional
        Cable names and tension limits for ``which='tension'``.
    title : bool
        Put a short title on the plot.

    Returns
    -------
    Axes, or Figure for ``x='both'``
        Lines per panel: desired and obtained (per cable for tensions, desired first), then
        the tension limits; for ``difference`` one line (per cable) and the zero line.
    """
    if which not in TRACKING_QUANTITIES:
        raise ValueError(f"which: expected one of {', '.join(TRACKING_QUANTITIES)}, got {which!r}")
    if x not in ("time", "s", "both"):
        raise ValueError(f"x: expected 'time', 's' or 'both', got {x!r}")
    name = _LABEL[which][3]
    head = (f"Desired minus obtained {name}" if difference else f"Desired and obtained {name}")
    if x == "both":
        fig, axes = st.new_grid(1, 2, ax, figsize=(7.6, 3.2), sharex=False)
        _panel(axes[0, 0], verification, which, difference, "time", robot, legend=False)
        _panel(axes[0, 1], verification, which, difference, "s", robot, legend=False)
        st.figure_legend(fig, axes[0, 1], ncol=5 if which == "tension" else None)
        if title:
            fig.suptitle(head + " (forward simulation of the law)", fontsize=9.5)
        return fig
    ax = _panel(st.new_axes(ax), verification, which, difference, x, robot)
    if title:
        ax.set_title(head)
    return ax


def _panel(ax, v, which, difference, x, robot, legend=True):
    xs, xlabel = (v.time, st.TIME) if x == "time" else (v.desired_s, st.ALONG)
    des, obt = _data(v, which)
    ylabel, sym, unit, _ = _LABEL[which]
    if which == "tension":
        m = des.shape[1]
        names = robot.cable_names if robot is not None else tuple(str(i + 1) for i in range(m))
        if difference:
            for i, n in enumerate(names):
                ax.plot(xs, des[:, i] - obt[:, i], color=st.cable_colour(i), lw=st.cable_width(i, m), label=st.cable_label(n))
            ax.axhline(0.0, color="k", lw=0.6)
            ax.set_ylabel(r"$\tau_{des} - \tau_{obt}$ [N]")
            st.sci_if_small(ax)
        else:
            for i, n in enumerate(names):
                ax.plot(xs, des[:, i], color=st.cable_colour(i), label=st.cable_label(n) + " desired", **st.DESIRED_KW)
            for i, n in enumerate(names):
                ax.plot(xs, obt[:, i], color=st.cable_colour(i), label=st.cable_label(n) + " obtained", **st.OBTAINED_KW)
            if robot is not None:
                st.limit_lines(ax, robot.tension_min, r"$\tau_{min}$", "N")
                st.limit_lines(ax, robot.tension_max, r"$\tau_{max}$", "N", ls=(0, (1.5, 1.5)))
            ax.set_ylabel(ylabel)
    elif difference:
        err = des - obt
        # the number the verification reports (as summary.json, the report and `cdpr simulate` do):
        # the largest error of the whole vector, of which the curve is the component along the path
        whole = getattr(v, _WHOLE[which])
        ax.plot(xs, err, color=st.MAIN,
                label=f"along the path; largest error of the whole vector: {whole:.2g} {unit}")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_ylabel(f"${sym}$ desired $-$ obtained [{unit}]")
        st.sci_if_small(ax)
    else:
        ax.plot(xs, des, color="k", label="desired", **st.DESIRED_KW)
        ax.plot(xs, obt, color=st.MAIN, label="obtained", **st.OBTAINED_KW)
        ax.set_ylabel(ylabel)
    ax.set_xlabel(xlabel)
    ax.set_xlim(xs[0], xs[-1])
    if legend:
        ncol = 2 if which == "tension" and not difference else 1
        st.legend(ax, fontsize=7 if which != "tension" else 6.5, ncol=ncol)
    return ax


def _arrow(ax, P, colour, at=0.5):
    """An arrow head on the polyline ``P`` (K, 2) at the fraction ``at`` of its samples, pointing
    along the polyline there (its local direction, so it sits on a curve as on a line)."""
    P = P[np.all(np.isfinite(P), axis=1)]
    if len(P) < 3:
        return
    i = min(max(int(at * (len(P) - 1)), 1), len(P) - 2)
    ax.annotate("", xy=P[i + 1], xytext=P[i - 1],
                arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 1.4, "mutation_scale": 16})


def _cross_track(obt, des) -> float:
    """Largest distance of the obtained positions (K, 2) from the desired path, each measured
    across the path's local direction at the desired position of the same time [m] (on a line
    the distance from the line; on a curve exact to first order in the error)."""
    if len(des) < 2:
        return float("nan")
    tangent = np.gradient(des, axis=0)
    norm = np.linalg.norm(tangent, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        tangent = np.where(norm > 0, tangent / norm, 0.0)
        off = obt - des
        across = off - np.einsum("kd,kd->k", off, tangent)[:, None] * tangent
        dist = np.linalg.norm(across, axis=1)
    return float(np.nanmax(dist)) if np.any(np.isfinite(dist)) else float("nan")


@styled
def plot_path_obtained(verification, robot=None, ax=None, title: bool = True):
    """The path the platform followed in the plane, with the direction of travel (fig. 40).

    Parameters
    ----------
    verification : cdpr.simulation.LawVerification
    robot : Robot, optional
        Draws the frame and the anchors, and names the axes after its coordinates
        (:attr:`Robot.axis_names`; ``x``, ``y`` without it).
    ax : matplotlib Axes, optional
        Drawn into when given; a new figure otherwise.
    title : bool
        Put a short title on the plot.

    Returns
    -------
    Axes
        Lines: obtained path, desired path, start and end markers (then the frame and one
        marker per anchor when ``robot`` is given).
    """
    des = np.asarray(verification.desired_position, float)
    obt = np.asarray(verification.obtained_position, float)
    if des.shape[1] != 2:
        raise ValueError("verification: plot_path_obtained draws planar motions (2 coordinates)")
    ax = st.new_axes(ax, figsize=(4.6, 4.4))
    ax.plot(obt[:, 0], obt[:, 1], color=st.MAIN, lw=1.6, label="obtained")
    ax.plot(des[:, 0], des[:, 1], color="k", label="desired", **st.DESIRED_KW)
    ax.plot(obt[:1, 0], obt[:1, 1], "o", color=st.MAIN, ms=5, label="start")
    ok = np.flatnonzero(np.all(np.isfinite(obt), axis=1))
    last = obt[ok[-1]] if ok.size else des[-1]
    ax.plot([last[0]], [last[1]], "s", color=st.MAIN, ms=5, label="end")
    _arrow(ax, obt, st.MAIN)
    if robot is not None:
        _frame(ax, robot)
    # deviation from the desired path (a line or a curve), which no plot at this scale can show
    across = _cross_track(obt, des)
    with np.errstate(invalid="ignore"):
        end_err = float(np.linalg.norm(last - des[-1]))
    ax.text(1.03, 0.30, f"largest distance\nfrom the path: {across:.2g} m\n\nend point error:\n{end_err:.2g} m",
            transform=ax.transAxes, fontsize=7, va="top", ha="left")
    names = robot.axis_names if robot is not None else "xy"  # x and z for a model in the XZ plane
    ax.set_xlabel(f"${names[0]}$ [m]")
    ax.set_ylabel(f"${names[1]}$ [m]")
    if robot is not None:
        lo, hi = robot.frame_min[:2], robot.frame_max[:2]
        pad = 0.06 * float(np.max(hi - lo))
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_aspect("equal")
    else:
        ax.set_aspect("equal", adjustable="datalim")
    if title:
        ax.set_title("Path obtained in the workspace")
    st.legend(ax, fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return ax


def _frame(ax, robot):
    lo, hi = robot.frame_min[:2], robot.frame_max[:2]
    ax.plot([lo[0], hi[0], hi[0], lo[0], lo[0]], [lo[1], lo[1], hi[1], hi[1], lo[1]], color="#888888", lw=0.8,
            label="frame")
    for i, (A, n) in enumerate(zip(robot.anchors, robot.cable_names)):
        ax.plot([A[0]], [A[1]], "^", color=st.cable_colour(i), ms=6, clip_on=False)
        st.name_anchor(ax, n, A[:2], 0.5 * (lo + hi), st.cable_colour(i), gap=4.0)
