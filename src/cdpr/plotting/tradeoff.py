"""The trade-off between guaranteed path acceleration and speed range (:mod:`cdpr.indices.tradeoff`)."""

from __future__ import annotations

from . import _style as st
from ._style import styled

__all__ = ["plot_acceleration_tradeoff"]


def tradeoff_labels(unit: str) -> tuple[str, str]:
    """The axis labels (speed range, acceleration) for a path parameter in ``unit`` ('m' or 'rad')."""
    return (f"upper end $V$ of the speed range [{unit}/s]", f"guaranteed path acceleration [{unit}/s$^2$]")


@styled
def plot_acceleration_tradeoff(tradeoff, ax=None, point: int | None = None):
    """Largest and smallest path acceleration guaranteed over ``[0, V]``, against ``V``.

    Parameters
    ----------
    tradeoff : cdpr.indices.AccelerationTradeoff
    ax : Axes, optional
    point : int, optional
        The point of the path to draw; every point by default, coloured by its position along the
        path (with a colour bar).

    Returns
    -------
    Axes
        Lines: per point drawn the largest (solid) then the smallest (dashed) acceleration against
        ``tradeoff.speeds`` (NaN, no value, as gaps), then the zero line.
    """
    from matplotlib.lines import Line2D

    ax = st.new_axes(ax)
    unit = tradeoff.unit
    V = tradeoff.speeds
    name = tradeoff.robot.name
    if point is not None:
        i = int(point)
        hi, lo = tradeoff.at(i)
        ax.plot(V, st.finite(hi), color=st.MAIN, label="largest, at every speed in $[0, V]$")
        ax.plot(V, st.finite(lo), color=st.SECOND, ls=(0, (5, 3)), label="smallest, at every speed in $[0, V]$")
        where = f"$s$ = {tradeoff.s[i]:.4g} {unit}"
        ax.set_title(f"{name}: guaranteed path acceleration at {where} ({tradeoff.model} model)")
        st.legend(ax, fontsize=7)
    else:
        import matplotlib
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize

        s = tradeoff.s
        norm = Normalize(float(s.min()), float(s.max()) if s.max() > s.min() else float(s.min()) + 1.0)
        cmap = matplotlib.colormaps["viridis"]
        for i in range(s.size):
            colour = cmap(norm(s[i]))
            ax.plot(V, st.finite(tradeoff.accel_max[i]), color=colour, lw=1.1)
            ax.plot(V, st.finite(tradeoff.accel_min[i]), color=colour, lw=1.1, ls=(0, (5, 3)))
        bar = ax.figure.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax, shrink=0.9)
        bar.set_label(f"position along the path $s$ [{unit}]")
        ax.legend(handles=[Line2D([], [], color="k", lw=1.1, label="largest, at every speed in $[0, V]$"),
                           Line2D([], [], color="k", lw=1.1, ls=(0, (5, 3)), label="smallest")], fontsize=7,
                  loc="best")
        ax.set_title(f"{name}: guaranteed path acceleration over $[0, V]$ at {s.size} points "
                     f"({tradeoff.model} model)")
    ax.axhline(0.0, color=st.LIMIT, lw=0.6, zorder=1)
    xlabel, ylabel = tradeoff_labels(unit)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    return ax
