"""The time-optimal motion: its phase plane (speed against arc length) and its time history."""

from __future__ import annotations

import numpy as np

from . import _style as st
from ._style import styled

__all__ = ["plot_time_optimal", "TIME_OPTIMAL_VIEWS"]

#: Views of :func:`plot_time_optimal`.
TIME_OPTIMAL_VIEWS = ("phase", "time")


@styled
def plot_time_optimal(motion, ax=None, which: str = "phase"):
    """Plot a :class:`cdpr.time_optimal.TimeOptimalMotion`.

    Parameters
    ----------
    motion : TimeOptimalMotion
    ax : Axes or array of 2 Axes, optional
        One Axes for ``'phase'``, two (speed, acceleration) for ``'time'``.
    which : {'phase', 'time'}
        ``'phase'``: the speed along the path against the arc length, under the largest speed
        from which the end is still reached at rest (controllable) and the largest speed with any
        admissible acceleration; ``'time'``: speed and acceleration against time.

    Returns
    -------
    Axes (``'phase'``) or Figure (``'time'``)
    """
    if which not in TIME_OPTIMAL_VIEWS:
        raise ValueError(f"which: expected one of {', '.join(TIME_OPTIMAL_VIEWS)}, got {which!r}")
    if which == "phase":
        ax = st.new_axes(ax)
        lim = np.where(np.isfinite(motion.speed_limit), motion.speed_limit, np.nan)
        ax.plot(motion.s, lim, color=st.LIMIT, lw=0.9, ls=":", label="largest speed with an admissible acceleration")
        ax.plot(motion.s, motion.speed_controllable, color=st.SECOND, lw=1.0, ls=(0, (5, 3)),
                label="largest speed that can still stop at the end")
        ax.plot(motion.s, motion.speed, color=st.MAIN, lw=1.6,
                label=f"time-optimal motion, {motion.duration:.4f} s" if motion.ok else "no motion")
        ax.set_xlabel(st.ALONG)
        ax.set_ylabel(st.SPEED_ALONG)
        every = np.concatenate([motion.speed_controllable, motion.speed, lim])
        top = float(np.max(every[np.isfinite(every)], initial=0.0))
        ax.set_ylim(0.0, 1.25 * top if np.isfinite(top) and top > 0 else 1.0)
        ax.set_title(f"{motion.robot.name}: time-optimal motion ({motion.model} model, {motion.s.size} points)")
        st.legend(ax, loc="upper center", fontsize=7)
        return ax
    fig, axes = st.new_grid(2, 1, ax=ax, figsize=(6.4, 4.6))
    a_v, a_a = axes[0, 0], axes[1, 0]
    a_v.plot(motion.time, motion.speed, color=st.MAIN)
    a_v.set_ylabel(st.SPEED_ALONG)
    t_steps = np.repeat(motion.time, 2)[1:-1]
    a_a.plot(t_steps, np.repeat(motion.accel, 2), color=st.MAIN)
    a_a.set_ylabel(st.ACCEL_ALONG)
    a_a.set_xlabel("time [s]")
    a_v.set_title(f"{motion.robot.name}: time-optimal motion, {motion.duration:.4f} s")
    return fig
