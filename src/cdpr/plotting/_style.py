"""One house style for every figure, applied as a matplotlib ``rc_context`` around each call.

Nothing here changes matplotlib's global state at import: :data:`STYLE` is a plain dict, and
:func:`styled` wraps a plotting function so that its artists are created inside
``matplotlib.rc_context(STYLE)``. Colours are fixed per cable (colour-blind-safe Okabe-Ito
palette), desired quantities are dashed and obtained ones solid, limits are thin dark dashes.
"""

from __future__ import annotations

import functools
import os
import sys

import numpy as np

#: rcParams used for every figure of :mod:`cdpr.plotting` (a paper-like look).
STYLE = {
    "figure.figsize": (6.4, 3.8),
    "figure.dpi": 100,
    "savefig.dpi": 160,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.05,
    "font.size": 9.0,
    "axes.titlesize": 9.5,
    "axes.labelsize": 9.0,
    "legend.fontsize": 8.0,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "mathtext.fontset": "dejavusans",
    "axes.grid": True,
    "grid.linewidth": 0.5,
    "grid.alpha": 0.4,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.linewidth": 0.8,
    "axes.formatter.limits": (-3, 4),
    "axes.formatter.use_mathtext": False,  # mathtext tick labels cost ~5 ms each to lay out
    "axes.formatter.useoffset": False,
    "lines.linewidth": 1.4,
    "legend.frameon": False,
    "legend.handlelength": 2.2,
    "svg.fonttype": "none",
    "figure.constrained_layout.use": True,
}

#: Colour of the cable with index ``i`` is ``CABLE_COLOURS[i % len(CABLE_COLOURS)]``.
CABLE_COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#882255", "#444444")
#: The main curve of a single-quantity plot, and a second one.
MAIN = "#0072B2"
SECOND = "#D55E00"
LIMIT = "#333333"
LIMIT_KW = {"color": LIMIT, "lw": 0.9, "ls": (0, (5, 3)), "zorder": 1.5}
# obtained wide and pale underneath, desired dashed on top: where they agree both stay visible
DESIRED_KW = {"ls": (0, (4, 2.5)), "lw": 1.2, "zorder": 3}
OBTAINED_KW = {"ls": "-", "lw": 3.0, "alpha": 0.45, "zorder": 2, "solid_capstyle": "butt"}

# Axis labels, with units in brackets (one wording everywhere).
TIME = "time $t$ [s]"
ALONG = "distance along the path $x_d$ [m]"
ACCEL = "acceleration [m/s$^2$]"
SPEED = "speed [m/s]"
SPEED_ALONG = "speed along the path $v_d$ [m/s]"
ACCEL_ALONG = "acceleration along the path $a_d$ [m/s$^2$]"
TENSION = "tension [N]"
TORQUE = "torque [N m]"
POSITION = "position along the path $x_d$ [m]"


def cable_colour(i: int) -> str:
    return CABLE_COLOURS[i % len(CABLE_COLOURS)]


def cable_label(name) -> str:
    """A cable's legend entry: ``'cable 1'`` for the name ``'1'``, a name that already says
    'cable' (``'cable 1'`` of a CASPR model) as it is."""
    name = str(name)
    return name if name.lower().startswith("cable") else f"cable {name}"


def cable_width(i: int, m: int) -> float:
    """Line width of cable ``i`` of ``m``: decreasing, so curves lying on each other stay visible."""
    return 1.0 + 1.6 * (m - 1 - i) / max(m - 1, 1)


def _ensure_backend():
    """Agg when there is no display and nobody chose a backend (only before pyplot loads)."""
    import matplotlib

    if "matplotlib.pyplot" in sys.modules or os.environ.get("MPLBACKEND"):
        return matplotlib
    headless = sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    if headless:
        matplotlib.use("Agg")
    return matplotlib


def styled(func):
    """Decorator: run a plotting function inside ``matplotlib.rc_context(STYLE)``.

    Parameters
    ----------
    func : callable
        A function that creates matplotlib artists.
    """

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        mpl = _ensure_backend()
        with mpl.rc_context(STYLE):
            return func(*args, **kwargs)

    return wrapper


def new_axes(ax=None, projection=None, figsize=None):
    """``ax`` itself, or a new Axes on a new pyplot figure (so it shows in notebooks)."""
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=figsize)
    return fig.add_subplot(projection=projection)


def new_grid(rows: int, cols: int, ax=None, figsize=None, sharex="col"):
    """A (rows, cols) array of Axes: the given ones (any array-like of that size) or new ones."""
    if ax is not None:
        axes = np.asarray(ax, dtype=object)
        if axes.size != rows * cols:
            raise ValueError(f"ax: expected {rows * cols} Axes for this multi-panel plot, got {axes.size}")
        axes = axes.reshape(rows, cols)
        return axes[0, 0].figure, axes
    import matplotlib.pyplot as plt

    if figsize is None:
        figsize = (3.4 * cols + 0.4, 2.3 * rows + 0.6)
    fig, axes = plt.subplots(rows, cols, figsize=figsize, squeeze=False, sharex=sharex)
    return fig, axes


def name_anchor(ax, name, point, centre, colour, gap=8.0, fontsize=8, **kw):
    """Write an anchor's name ``gap`` points beside it, away from the frame's ``centre``: the text
    ends (or starts) there, so a long name ('cable 1') does not run over the anchor and its cable."""
    off = np.sign(np.asarray(point, float) - np.asarray(centre, float))
    ha = {-1.0: "right", 0.0: "center", 1.0: "left"}[float(off[0])]
    va = {-1.0: "top", 0.0: "center", 1.0: "bottom"}[float(off[1])]
    return ax.annotate(name, point, xytext=(gap * off[0], gap * off[1]), textcoords="offset points", ha=ha, va=va,
                       fontsize=fontsize, fontweight="bold", color=colour, **kw)


def limit_lines(ax, values, label, unit, fmt="{:g}", **kw):
    """Horizontal dashed lines at the distinct limit values; one legend entry per value."""
    vals = np.unique(np.asarray(values, dtype=float).reshape(-1))
    vals = vals[np.isfinite(vals)]
    style = dict(LIMIT_KW)
    style.update(kw)
    lines = []
    for v in vals:
        text = fmt.format(v).replace("-", "\u2212")  # a typographic minus, like the tick labels
        lines.append(ax.axhline(v, label=f"{label} = {text} {unit}", **style))
        style.pop("label", None)
    return lines


def finite(a) -> np.ndarray:
    """``a`` as floats with ``inf`` replaced by NaN (gaps in a plot rather than spikes)."""
    a = np.array(a, dtype=float, copy=True)
    a[~np.isfinite(a)] = np.nan
    return a


def sci_if_small(ax, axis="y"):
    """Scientific tick labels (powers of ten) for very small numbers, e.g. model differences."""
    ax.ticklabel_format(axis=axis, style="sci", scilimits=(-3, 4), useMathText=True)


def legend(ax, **kw):
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        kw.setdefault("loc", "best")
        ax.legend(**kw)


def figure_legend(fig, ax, ncol=None, **kw):
    """One legend for a multi-panel figure, below the panels (outside the data)."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
    kw.setdefault("fontsize", 7)
    if ncol is None:
        ncol = min(len(handles), 6)
    return fig.legend(handles, labels, loc="outside lower center", ncol=ncol, **kw)
