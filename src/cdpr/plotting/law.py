"""Plots of a motion law, its check against the index and its motor torques (figs 29-32)."""

from __future__ import annotations

import numpy as np

from . import _style as st
from ._style import styled

__all__ = ["plot_law", "plot_law_check", "plot_torques", "LAW_QUANTITIES", "X_AXES"]

#: ``which=`` values of :func:`plot_law` (besides ``'all'``).
LAW_QUANTITIES = ("position", "speed", "accel")
#: ``x=`` values: against time, against the distance along the path, or both side by side.
X_AXES = ("time", "s", "both")


def _check_x(x, allow_both=True):
    allowed = X_AXES if allow_both else X_AXES[:2]
    if x not in allowed:
        raise ValueError(f"x: expected one of {', '.join(allowed)}, got {x!r}")


def _law_panel(ax, t, s, v, a, which, x):
    xs, xlabel = (t, st.TIME) if x == "time" else (s, st.ALONG)
    if which == "position":
        if x == "time":
            ax.plot(t, s, color=st.MAIN, label="$x_d(t)$")
            ax.set_ylabel("position $x_d$ [m]")
        else:  # position against itself says nothing: show when each point is reached
            ax.plot(s, t, color=st.MAIN, label="$t(x_d)$")
            ax.set_ylabel("time $t$ at $x_d$ [s]")
    elif which == "speed":
        ax.plot(xs, v, color=st.MAIN, label="$v_d$")
        ax.set_ylabel("speed $v_d$ [m/s]")
    else:
        ax.plot(xs, a, color=st.MAIN, label="$a_d$")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_ylabel("acceleration $a_d$ [m/s$^2$]")
    ax.set_xlabel(xlabel)
    ax.set_xlim(xs[0], xs[-1])
    return ax


@styled
def plot_law(law, ax=None, which: str = "all", x: str = "both", samples: int = 401):
    """A rest-to-rest motion law in time and along the path (fig. 29).

    Parameters
    ----------
    law : cdpr.trajectory.MotionLaw
    ax : Axes or array of Axes, optional
        One Axes for a single panel (``which`` a quantity, ``x`` 'time' or 's'); otherwise as many
        Axes as panels (3 x 2 for the default).
    which : {'all', 'position', 'speed', 'accel'}
    x : {'both', 'time', 's'}
        Against time, against the distance along the path, or both (two columns). Position
        against the distance is shown as the time at which each point is reached.
    samples : int
        Number of times in ``[0, T]``.

    Returns
    -------
    Axes (single panel) or Figure (several panels)
    """
    if which != "all" and which not in LAW_QUANTITIES:
        raise ValueError(f"which: expected 'all' or one of {', '.join(LAW_QUANTITIES)}, got {which!r}")
    _check_x(x)
    t = np.linspace(0.0, law.duration, int(samples))
    s, v, a = law.evaluate(t)
    rows = LAW_QUANTITIES if which == "all" else (which,)
    cols = ("time", "s") if x == "both" else (x,)
    if len(rows) == 1 and len(cols) == 1:
        return _law_panel(st.new_axes(ax), t, s, v, a, rows[0], cols[0])
    fig, axes = st.new_grid(len(rows), len(cols), ax, sharex="col")
    for i, q in enumerate(rows):
        for j, xx in enumerate(cols):
            _law_panel(axes[i, j], t, s, v, a, q, xx)
            if i < len(rows) - 1:
                axes[i, j].set_xlabel("")
    fig.suptitle(f"{_law_title(law)}: {law.length:.4f} m in {law.duration:g} s", fontsize=9.5)
    return fig


def _law_title(law) -> str:
    return {"poly5": "5th-order polynomial law", "trapezoid": "Trapezoidal speed law"}.get(getattr(law, "name", ""), "Motion law")


@styled
def plot_law_check(check, ax=None, which: str = "accel", x: str = "time", title: bool = True):
    """A motion law against the index at the positions it reaches (figs 30-31).

    Parameters
    ----------
    check : cdpr.law_check.LawCheck
    ax : matplotlib Axes or a pair of them (``x='both'``), optional
        Drawn into when given; a new figure otherwise.
    which : {'accel', 'speed'}
        ``'accel'``: the law's acceleration between ``a_min`` and ``a_max`` (fig. 30).
        ``'speed'``: the law's speed against the guaranteed speed of the check's rule (for
        ``'thesis'`` the acceleration range in the accelerating half and the deceleration range in
        the decelerating half, fig. 31), with both ranges drawn thin.
    x : {'time', 's', 'both'}
    title : bool
        Put a short title on the plot.

    Returns
    -------
    Axes, or Figure for ``x='both'``
        Lines (``'accel'``): ``a_d``, ``a_max``, ``a_min``, zero. (``'speed'``): ``v_d``, the
        guaranteed speed, ``v_max`` of ``a_max``, ``v_max`` of ``a_min``.
    """
    if which not in ("accel", "speed"):
        raise ValueError(f"which: expected 'accel' or 'speed', got {which!r}")
    _check_x(x)
    if x == "both":
        fig, axes = st.new_grid(1, 2, ax, figsize=(7.6, 3.2), sharex=False)
        for j, xx in enumerate(("time", "s")):
            _law_check_panel(axes[0, j], check, which, xx, title=False, legend=False)
        st.figure_legend(fig, axes[0, 1])
        if title:
            fig.suptitle(_check_title(check, which), fontsize=9.5)
        return fig
    return _law_check_panel(st.new_axes(ax), check, which, x, title)


def _check_title(check, which):
    q = "Acceleration" if which == "accel" else "Speed"
    if check.rule == "exact":
        verdict = "admissible" if check.feasible else "NOT admissible"
        return f"{q} of the {check.duration:g} s law against the admissible set at its speed (exact rule): {verdict}"
    verdict = "inside the guaranteed limits" if check.feasible else "NOT guaranteed"
    return f"{q} of the {check.duration:g} s law against the index ({check.rule} rule): {verdict}"


def _law_check_panel(ax, check, which, x, title, legend=True):
    xs, xlabel = (check.time, st.TIME) if x == "time" else (check.s, st.ALONG)
    if which == "accel":
        ax.plot(xs, check.accel, color="k", label="$a_d$ (law)")
        ax.plot(xs, st.finite(check.accel_max), color=st.MAIN, label="$a_{max}$")
        ax.plot(xs, st.finite(check.accel_min), color=st.SECOND, label="$a_{min}$ ($d_{max}$)")
        ax.fill_between(xs, st.finite(check.accel_min), st.finite(check.accel_max), color=st.MAIN, alpha=0.08, lw=0)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_ylabel(st.ACCEL_ALONG)
    else:
        ax.plot(xs, check.speed, color="k", label="$v_d$ (law)")
        ax.plot(xs, st.finite(check.speed_limit), color=st.MAIN, label=f"$v_{{max}}$ ({check.rule} rule)")
        ax.plot(xs, st.finite(check.speed_max_accel), color=st.MAIN, lw=0.9, ls=":", label="$v_{d,M}$ of $a_{max}$")
        ax.plot(xs, st.finite(check.speed_max_decel), color=st.SECOND, lw=0.9, ls="-.", label="$v_{d,M}$ of $a_{min}$")
        ax.fill_between(xs, 0.0, st.finite(check.speed_limit), color=st.MAIN, alpha=0.08, lw=0)
        ax.set_ylim(bottom=0.0)
        ax.set_ylabel(st.SPEED_ALONG)
    ax.set_xlabel(xlabel)
    ax.set_xlim(xs[0], xs[-1])
    if title:
        ax.set_title(_check_title(check, which), fontsize=8.5)
    if legend:
        st.legend(ax, fontsize=7, loc="lower left" if which == "accel" else "upper left", ncol=2 if which == "speed" else 1)
    return ax


def _torque_source(source, time):
    """Times, arc lengths and torques from a LawVerification or an InverseDynamicsResult."""
    torque = np.asarray(source.torque, float)
    if hasattr(source, "desired_s"):
        return np.asarray(source.time, float), np.asarray(source.desired_s, float), torque
    if time is None:
        raise ValueError("time: needed to plot an InverseDynamicsResult (times of its samples [s])")
    return np.asarray(time, float), None, torque


@styled
def plot_torques(source, robot=None, ax=None, x: str = "time", time=None, title: bool = True):
    """Motor torques along a motion with the limits ``+-torque_max`` (fig. 32).

    Parameters
    ----------
    source : cdpr.simulation.LawVerification or cdpr.tensions.InverseDynamicsResult
    robot : Robot, optional
        For the cable names and the torque limits (no limit lines without it).
    ax : matplotlib Axes or a pair of them (``x='both'``), optional
        Drawn into when given; a new figure otherwise.
    x : {'time', 's', 'both'}
        ``'s'`` needs a LawVerification (which knows the distance along the path).
    time : array_like, shape (N,), optional
        Sample times [s] of an InverseDynamicsResult.
    title : bool
        Put a short title on the plot.

    Returns
    -------
    Axes (one line per cable, then the two limits), or Figure for ``x='both'``
    """
    _check_x(x)
    t, s, torque = _torque_source(source, time)
    if x != "time" and s is None:
        raise ValueError("x: 's' needs a LawVerification (an InverseDynamicsResult has no path)")
    if x == "both":
        fig, axes = st.new_grid(1, 2, ax, figsize=(7.6, 3.2), sharex=False)
        _torque_panel(axes[0, 0], t, torque, robot, st.TIME, False, legend=False)
        _torque_panel(axes[0, 1], s, torque, robot, st.ALONG, False, legend=False)
        st.figure_legend(fig, axes[0, 1])
        if title:
            fig.suptitle("Motor torques from inverse dynamics (thesis method)", fontsize=9.5)
        return fig
    xs, xlabel = (t, st.TIME) if x == "time" else (s, st.ALONG)
    return _torque_panel(st.new_axes(ax), xs, torque, robot, xlabel, title)


def _torque_panel(ax, xs, torque, robot, xlabel, title, legend=True):
    names = robot.cable_names if robot is not None else tuple(str(i + 1) for i in range(torque.shape[1]))
    for i, n in enumerate(names):
        ax.plot(xs, torque[:, i], color=st.cable_colour(i), lw=st.cable_width(i, len(names)), label=f"motor {n}")
    if robot is not None:
        st.limit_lines(ax, robot.torque_max, "$c_{max}$", "N m")
        st.limit_lines(ax, -robot.torque_max, "$-c_{max}$", "N m", ls=(0, (1.5, 1.5)))
    if robot is None:
        ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(st.TORQUE)
    ax.set_xlim(xs[0], xs[-1])
    if title:
        ax.set_title("Motor torques from inverse dynamics (thesis method)")
    if legend:
        # below the axes: torque curves may fill any part of the band between the limits
        st.legend(ax, fontsize=7, ncol=6, loc="upper center", bbox_to_anchor=(0.5, -0.16))
    return ax
