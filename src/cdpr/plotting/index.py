"""Plots of the guaranteed-acceleration index along a path (thesis figs 13-28)."""

from __future__ import annotations

import numpy as np

from . import _style as st
from ._style import styled

__all__ = ["plot_index", "plot_index_difference", "INDEX_QUANTITIES", "DIFFERENCE_QUANTITIES", "cable_reversals",
           "cable_alignments"]

#: ``which=`` values of :func:`plot_index`.
INDEX_QUANTITIES = (
    "accel", "decel", "speed_accel", "speed_decel",
    "tension_accel", "tension_decel", "torque_accel", "torque_decel",
)
#: ``which=`` values of :func:`plot_index_difference`.
DIFFERENCE_QUANTITIES = ("accel", "decel", "speed_accel", "speed_decel", "tension_accel", "tension_decel")
_ALIASES = {"speed": "speed_accel", "tension": "tension_accel", "torque": "torque_accel",
            "accel_max": "accel", "accel_min": "decel"}

_MODEL_NAME = {"full": "full model", "simplified": "simplified model"}


def _which(which, allowed):
    key = _ALIASES.get(which, which)
    if key not in allowed:
        raise ValueError(f"which: expected one of {', '.join(allowed)}, got {which!r}")
    return key


def cable_reversals(robot, start, direction, length) -> list[dict]:
    """Where each cable changes configuration along a straight path: ``u_i . d`` changes sign.

    For a point (or a non-rotating platform) the sign of ``u_i . d`` flips where the attachment
    point passes the foot of the perpendicular from the anchor to the line.

    Parameters
    ----------
    robot : Robot
    start : array_like, shape (d,)
        Start of the path (centre of mass) [m].
    direction : array_like, shape (d,)
        Direction of the path (normalised here).
    length : float
        Path length [m].

    Returns
    -------
    list of dict
        ``{'cable': name, 's': arc length [m], 'position': [m]}`` for each cable whose reversal
        lies inside ``[0, length]``, ordered by ``s``.
    """
    start = np.asarray(start, float)
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    attach = np.zeros_like(robot.anchors) if robot.attachments is None else robot.attachments
    out = []
    for i, name in enumerate(robot.cable_names):
        s = float((robot.anchors[i] - attach[i] - start) @ d)
        if 0.0 <= s <= length:
            out.append({"cable": name, "s": s, "position": (start + s * d).tolist()})
    return sorted(out, key=lambda e: e["s"])


def cable_alignments(robot, start, direction, length) -> list[dict]:
    """Where a straight path crosses the segment between two anchors (point platforms).

    There the two cables pull along one line in opposite directions (``u_i = -u_j``) and can trade
    tension freely, so the optimal tensions of the index may jump from one to the other.

    Parameters
    ----------
    robot : Robot
    start : array_like, shape (d,)
        Start of the path [m].
    direction : array_like, shape (d,)
        Direction of the path (normalised here).
    length : float
        Path length [m].

    Returns
    -------
    list of dict
        ``{'cables': (name_i, name_j), 's': arc length [m], 'position': [m]}``, ordered by ``s``;
        empty for rigid platforms with attachment points off the centre of mass.
    """
    start = np.asarray(start, float)
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    if robot.attachments is not None and np.any(robot.attachments != 0):
        return []
    A, names, out = robot.anchors, robot.cable_names, []
    from ..kinematics import frame_tolerance

    tol = frame_tolerance(robot)
    for i in range(robot.m):
        for j in range(i + 1, robot.m):
            e = A[j] - A[i]
            M = np.column_stack([d, -e])
            sol, *_ = np.linalg.lstsq(M, A[i] - start, rcond=None)
            s_, t_ = float(sol[0]), float(sol[1])
            if np.linalg.norm(M @ sol - (A[i] - start)) > tol or np.linalg.matrix_rank(M) < 2:
                continue
            if 0.0 <= s_ <= length and 0.0 < t_ < 1.0:
                out.append({"cables": (names[i], names[j]), "s": s_, "position": (start + s_ * d).tolist()})
    return sorted(out, key=lambda e: e["s"])


def _mark_reversals(ax, result):
    lines = []
    s = result.s
    length = float(s[-1] - s[0]) if s.size else 0.0
    for ev in cable_alignments(result.robot, result.positions[0], result.direction, length):
        x = ev["s"] + float(s[0])
        line = ax.axvline(x, color="#777777", lw=0.7, ls="-.", zorder=0, gid="alignment")
        lines.append(line)
        a, b = ev["cables"]
        ax.annotate(f"cables {a}, {b} aligned", xy=(x, 0.03), xycoords=("data", "axes fraction"),
                    xytext=(-2, 0), textcoords="offset points", ha="right", va="bottom", rotation=90,
                    fontsize=6.5, color="#555555")
    for ev in cable_reversals(result.robot, result.positions[0], result.direction, length):
        x = ev["s"] + float(s[0])
        lines.append(ax.axvline(x, color="#777777", lw=0.7, ls=":", zorder=0, gid="reversal"))
        ax.annotate(f"{st.cable_label(ev['cable'])}: $u \\cdot d$ = 0", xy=(x, 0.97), xycoords=("data", "axes fraction"),
                    xytext=(-2, 0), textcoords="offset points", ha="right", va="top", rotation=90,
                    fontsize=6.5, color="#555555")
    return lines


@styled
def plot_index(result, ax=None, which: str = "accel", reversals: bool = False, title: bool = True):
    """Plot the guaranteed-acceleration index along the path.

    Parameters
    ----------
    result : cdpr.indices.GuaranteedAcceleration
    ax : matplotlib Axes, optional
        Drawn into when given; a new figure otherwise.
    which : str
        ``'accel'`` (``a_max``, fig. 13/19), ``'decel'`` (``a_min``, fig. 16/22),
        ``'speed_accel'`` / ``'speed_decel'`` (the speed range ``[0, v_max]`` of ``a_max`` /
        ``a_min``, fig. 15/18/21/24), ``'tension_accel'`` / ``'tension_decel'`` (the tensions at
        the optimum, with the tension limits, fig. 14/17/20/23), ``'torque_accel'`` /
        ``'torque_decel'`` (motor torques at the optimum, with ``+-torque_max``).
    reversals : bool
        Mark with dotted vertical lines where a cable changes configuration (``u_i . d = 0``), and
        with dash-dotted ones where two cables are aligned (:func:`cable_alignments`).
    title : bool
        Put a short title naming the quantity and the model.

    Returns
    -------
    matplotlib Axes
        Lines, in order: the quantity (one per cable for tensions and torques), then the limits,
        then the reversal markers.
    """
    key = _which(which, INDEX_QUANTITIES)
    ax = st.new_axes(ax)
    robot = result.robot
    s = result.s
    model = _MODEL_NAME.get(result.model, result.model)
    if key in ("accel", "decel"):
        y = result.accel_max if key == "accel" else result.accel_min
        label = r"$a_{max}$" if key == "accel" else r"$a_{min}$ (deceleration)"
        ax.plot(s, st.finite(y), color=st.MAIN, label=label)
        ax.set_ylabel(st.ACCEL)
        ax.axhline(0.0, color="k", lw=0.6)
        name = "Maximum guaranteed acceleration" if key == "accel" else "Maximum guaranteed deceleration"
    elif key in ("speed_accel", "speed_decel"):
        v = st.finite(result.speed_max_accel if key == "speed_accel" else result.speed_max_decel)
        ax.plot(s, v, color=st.MAIN, label=r"$v_{d,M}$ (upper end)")
        ax.plot(s, np.zeros_like(s), color=st.SECOND, lw=1.0, label=r"$v_{d,m}$ = 0 (lower end)")
        ax.fill_between(s, 0.0, v, color=st.MAIN, alpha=0.12, lw=0, label="guaranteed range")
        ax.set_ylabel(st.SPEED_ALONG)
        unb = np.isinf(result.speed_max_accel if key == "speed_accel" else result.speed_max_decel)
        if unb.any():
            ax.text(0.02, 0.95, f"unbounded at {int(unb.sum())} points", transform=ax.transAxes, va="top", fontsize=7)
        ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
        of = r"$a_{max}$" if key == "speed_accel" else r"$a_{min}$"
        name = f"Speed range of {of}"
    else:
        opt = result.accel if key.endswith("_accel") else result.decel
        data = opt.tension if key.startswith("tension") else opt.torque
        for i, cname in enumerate(robot.cable_names):
            ax.plot(s, st.finite(data[:, i]), color=st.cable_colour(i), lw=st.cable_width(i, robot.m),
                    label=st.cable_label(cname))
        if key.startswith("tension"):
            st.limit_lines(ax, robot.tension_min, r"$\tau_{min}$", "N")
            st.limit_lines(ax, robot.tension_max, r"$\tau_{max}$", "N", ls=(0, (1.5, 1.5)))
            ax.set_ylabel(st.TENSION)
            name = "Tensions giving " + (r"$a_{max}$" if key.endswith("_accel") else r"$a_{min}$")
        else:
            st.limit_lines(ax, robot.torque_max, r"$c_{max}$", "N m")
            st.limit_lines(ax, -robot.torque_max, r"$-c_{max}$", "N m", ls=(0, (1.5, 1.5)))
            ax.set_ylabel(st.TORQUE)
            name = "Motor torques giving " + (r"$a_{max}$" if key.endswith("_accel") else r"$a_{min}$")
    if reversals:
        _mark_reversals(ax, result)
    ax.set_xlabel(st.ALONG)
    ax.set_xlim(s[0], s[-1])
    if title:
        ax.set_title(f"{name} ({model})")
    st.legend(ax, ncol=2 if key.startswith(("tension", "torque")) else 1, fontsize=7)
    return ax


@styled
def plot_index_difference(full, simplified, ax=None, which: str = "accel", title: bool = True):
    """Difference full minus simplified model of one index quantity along the path (figs 25-28).

    Parameters
    ----------
    full, simplified : cdpr.indices.GuaranteedAcceleration
        The index at the same points on the two models.
    ax : matplotlib Axes, optional
        Drawn into when given; a new figure otherwise.
    which : {'accel', 'decel', 'speed_accel', 'speed_decel', 'tension_accel', 'tension_decel'}
    title : bool
        Put a short title on the plot.

    Returns
    -------
    matplotlib Axes
        One line (one per cable for tensions).
    """
    key = _which(which, DIFFERENCE_QUANTITIES)
    if full.s.shape != simplified.s.shape or not np.allclose(full.s, simplified.s):
        raise ValueError("simplified: the two results must be at the same points along the path")
    ax = st.new_axes(ax)
    s = full.s
    if key.startswith("tension"):
        a = full.accel if key.endswith("_accel") else full.decel
        b = simplified.accel if key.endswith("_accel") else simplified.decel
        diff = a.tension - b.tension
        for i, cname in enumerate(full.robot.cable_names):
            ax.plot(s, diff[:, i], color=st.cable_colour(i), lw=st.cable_width(i, full.robot.m), label=st.cable_label(cname))
        ax.set_ylabel(r"$\Delta\tau$ [N]")
        name = "tensions"
    else:
        attr = {"accel": "accel_max", "decel": "accel_min", "speed_accel": "speed_max_accel",
                "speed_decel": "speed_max_decel"}[key]
        with np.errstate(invalid="ignore"):
            diff = getattr(full, attr) - getattr(simplified, attr)
        sym = {"accel": r"a_{max}", "decel": r"a_{min}", "speed_accel": r"v_{d,M}", "speed_decel": r"v_{d,M}"}[key]
        unit = "m/s$^2$" if key in ("accel", "decel") else "m/s"
        big = np.nanmax(np.abs(diff)) if np.any(np.isfinite(diff)) else np.nan
        ax.plot(s, st.finite(diff), color=st.MAIN, label=f"max $|\\Delta|$ = {big:.2g} {unit}")
        # the spacing of doubles at the values' size: differences within it are rounding
        vals = np.abs(st.finite(getattr(full, attr)))
        if np.any(np.isfinite(vals)):
            ulp = float(np.spacing(np.nanmax(vals)))
            ax.axhspan(-ulp, ulp, color="#999999", alpha=0.18, lw=0, label=f"$\\pm$1 ulp of the values ({ulp:.1g} {unit})")
        ax.set_ylabel(f"$\\Delta {sym}$ [{unit}]")
        name = {"accel": r"$a_{max}$", "decel": r"$a_{min}$", "speed_accel": r"$v_{d,M}$ of $a_{max}$",
                "speed_decel": r"$v_{d,M}$ of $a_{min}$"}[key]
    ax.axhline(0.0, color="k", lw=0.6)
    st.sci_if_small(ax)
    ax.set_xlabel(st.ALONG)
    ax.set_xlim(s[0], s[-1])
    if title:
        ax.set_title(f"Full minus simplified model: {name}")
    st.legend(ax, fontsize=7)
    return ax
