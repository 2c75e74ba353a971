"""The compiled kernels of the optional extra ``cdpr[fast]`` (numba), and when they are used.

Each kernel module (``cdpr.polygon._compiled``, ``cdpr.time_optimal._compiled``) does the work of
numpy code beside it, to rounding, many times faster; it is compiled on its first call and cached
on disk next to its source, but loading numba and the cached kernels costs about a second per
process. So:

* ``'on'`` (the library's default): the kernels are used whenever numba is installed;
* ``'auto'`` (the command line's default): only for a batch of at least :data:`AUTO_POINTS`
  points. The choice rests on the batch alone, never on what the process ran before (whether
  numba happens to be loaded), so the same call gives the same bits in any process: serially,
  in a local worker or on Dask (:mod:`cdpr.engine` runs each task in the mode of the caller);
* ``'off'``: never (the numpy code, as without numba).

The environment variable ``CDPR_NUMBA`` (``0``/``off``, ``1``/``on``, ``auto``) overrides both
defaults; :func:`mode` sets the mode for a block of code.
"""

from __future__ import annotations

import contextlib
import contextvars
import importlib
import importlib.util
import os

#: the smallest batch for which ``'auto'`` loads the kernels (about where the second of loading
#: them is won back: the compiled walk saves about 0.1 ms a point)
AUTO_POINTS = 10_000

MODES = ("on", "auto", "off")
_ALIASES = {"1": "on", "0": "off", "on": "on", "off": "off", "auto": "auto"}
# per thread and task (a block's mode does not leak into other threads' work)
_MODE = contextvars.ContextVar("cdpr_numba_mode", default="on")
_LOADED: dict = {}


def current_mode() -> str:
    """The mode in force: ``CDPR_NUMBA`` if set, else the innermost :func:`mode` (``'on'``)."""
    env = os.environ.get("CDPR_NUMBA", "").strip().lower()
    if env:
        if env not in _ALIASES:
            raise ValueError(f"CDPR_NUMBA: expected 0, 1, on, off or auto, got {env[:20]!r}")
        return _ALIASES[env]
    return _MODE.get()


@contextlib.contextmanager
def mode(name: str):
    """Use the kernels in mode ``name`` (``'on'``, ``'auto'``, ``'off'``) inside the block."""
    if name not in MODES:
        raise ValueError(f"mode: expected one of {', '.join(MODES)}, got {name!r}")
    token = _MODE.set(name)
    try:
        yield
    finally:
        _MODE.reset(token)


def kernel(name: str, points: int | None = None):
    """The kernel module ``name`` (``"cdpr.polygon._compiled"``) for a batch of ``points`` points,
    or None where the numpy code does the work (no numba, mode ``'off'``, or mode ``'auto'`` for
    a small batch while the kernels are not loaded yet)."""
    m = current_mode()
    if m == "off":
        return None
    if m == "auto" and (points is None or points < AUTO_POINTS):
        return None
    if name not in _LOADED:
        try:
            _LOADED[name] = importlib.import_module(name)
        except ImportError:
            _LOADED[name] = None
    return _LOADED[name]


def available() -> bool:
    """Whether numba is installed (the kernels can be used), without importing it."""
    return importlib.util.find_spec("numba") is not None


def warm() -> bool:
    """Compile every kernel (into numba's cache on disk) on a small case of the embedded robot, so
    that the first real call loads them instead; False without numba."""
    if not available():
        return False

    from .law_check import check_law
    from .robot_file import default_robot
    from .time_optimal import time_optimal_motion, time_optimal_motions
    from .trajectory import StraightPath, make_law

    robot, path = default_robot(), StraightPath((1.5, 4.0), (4.0, 1.0))
    with mode("on"):
        time_optimal_motion(robot, path, points=11)
        time_optimal_motions(robot, [path, StraightPath((4.0, 1.0), (1.5, 4.0))], points=11)
        # the polygons' queries and the index read off them
        check_law(robot, path, make_law("poly5", duration=1.6, length=path.length), rule="exact", samples=11)
    return kernel("cdpr.polygon._compiled") is not None


if __name__ == "__main__":  # pragma: no cover
    print("compiled kernels cached" if warm() else "numba is not installed: the numpy code is used")
