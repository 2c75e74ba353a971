"""The orientation workspace: the worst guaranteed acceleration over x-y at some heights."""

from __future__ import annotations

import numpy as np

from . import _style as st
from ._style import styled

__all__ = ["plot_orientation_slices"]

ACCEL_WORST = "worst guaranteed acceleration [m/s$^2$]"


def _heights(nz: int, levels) -> np.ndarray:
    """Height indices: ``levels`` of them evenly spread (an int), or the given ones."""
    if np.ndim(levels) == 0:
        count = int(levels)
        if count < 1:
            raise ValueError(f"levels: expected a whole number >= 1 of heights, got {levels!r}")
        return np.unique(np.linspace(0, nz - 1, min(count, nz)).round().astype(int))
    idx = np.asarray(levels, dtype=int).reshape(-1)
    if idx.size == 0 or np.any((idx < 0) | (idx >= nz)):
        raise ValueError(f"levels: expected height indices in 0..{nz - 1}, got {np.asarray(levels).tolist()}")
    return idx


@styled
def plot_orientation_slices(ows, levels=4, ax=None, title: bool = True):
    """``accel_worst`` of an orientation workspace over x-y at a few heights, in one colour scale.

    Every slice is drawn with the same colours for the same acceleration (the scale runs from the
    least to the largest value of the slices drawn) and one colour bar serves them all; cells
    without a value (no index value at some orientation) are light grey.

    Parameters
    ----------
    ows : cdpr.studies.OrientationWorkspace
    levels : int or sequence of int
        How many heights, evenly spread over the grid's z cells (4 by default; fewer when the grid
        has fewer), or the z indices themselves.
    ax : Axes or sequence of Axes, optional
        One per slice; a new figure of one row by default.
    title : bool
        Put the height over each slice and, on a figure of its own, a title over it.

    Returns
    -------
    Figure
        One image per slice (``AxesImage``), all with the same ``norm``, and one colour bar.
    """
    from matplotlib.colors import Normalize

    import matplotlib

    idx = _heights(ows.shape[2], levels)
    fig, axes = st.new_grid(1, idx.size, ax=ax, figsize=(2.9 * idx.size + 1.1, 3.3), sharex=False)
    axes = axes[0]
    grid = ows.grid("accel_worst")
    drawn = grid[:, :, idx]
    finite = drawn[np.isfinite(drawn)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    norm = Normalize(lo, hi if hi > lo else lo + 1.0)
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad="#DDDDDD")
    x, y, z = ows.axes
    dx = (x[1] - x[0]) / 2 if len(x) > 1 else 0.5
    dy = (y[1] - y[0]) / 2 if len(y) > 1 else 0.5
    extent = (x[0] - dx, x[-1] + dx, y[0] - dy, y[-1] + dy)
    images = []
    for a, k in zip(axes, idx):
        images.append(a.imshow(np.ma.masked_invalid(grid[:, :, k].T), origin="lower", extent=extent,
                               aspect="equal", cmap=cmap, norm=norm, interpolation="nearest"))
        a.grid(False)
        a.set_xlabel("$x$ [m]")
        if title:
            a.set_title(f"$z$ = {z[k]:.3g} m")
    axes[0].set_ylabel("$y$ [m]")
    for a in axes[1:]:
        a.tick_params(labelleft=False)
    bar = fig.colorbar(images[0], ax=list(axes), shrink=0.85)
    bar.set_label(ACCEL_WORST)
    if title and ax is None:
        fig.suptitle(f"worst guaranteed acceleration over {len(ows.orientations)} orientations and "
                     f"{len(ows.directions)} directions (grey: no value at some orientation)")
    return fig
