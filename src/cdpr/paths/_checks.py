"""Validation of path parameters: one-line :class:`PathError` messages naming the field, the
value and the unit, shared by every path kind and the path file reader."""

from __future__ import annotations

import math

import numpy as np

from ._base import PathError


def readonly(a) -> np.ndarray:
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


def show(value) -> str:
    """A short rendering of a user value for messages."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def fmt(v) -> str:
    """A vector [m] for messages."""
    return "[" + ", ".join(f"{x:.6g}" for x in np.asarray(v, dtype=float).reshape(-1)) + "]"


#: Largest magnitude of a path's numbers (coordinates and lengths [m], angles [rad], the entries of
#: a normal): the limit of the command line's vectors and of a robot file's coordinates. Far
#: beyond any robot, and small enough that the lengths, squares and products a path forms stay
#: finite (1e308 overflowed in the norms and reached the index as inf and nan).
MAX_MAGNITUDE = 1e6


def _too_large(name: str, value, unit: str) -> PathError:
    return PathError(f"{name}: {show(value)}{' ' + unit if unit else ''}: magnitudes beyond {MAX_MAGNITUDE:g} "
                     "are not accepted")


def _is_number(x) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, (bool, np.bool_))


def number(name: str, value, unit: str) -> float:
    """A finite number."""
    if isinstance(value, np.ndarray) and value.size == 1 and value.ndim <= 1:
        value = value.reshape(-1)[0]
    if not _is_number(value):
        raise PathError(f"{name}: expected a number [{unit}], got {show(value)}")
    try:
        v = float(value)
    except OverflowError:
        raise PathError(f"{name}: number too large [{unit}]") from None
    if not math.isfinite(v):
        raise PathError(f"{name}: non-finite value {show(value)} {unit}")
    if abs(v) > MAX_MAGNITUDE:
        raise _too_large(name, value, unit)
    return v


def positive(name: str, value, unit: str) -> float:
    v = number(name, value, unit)
    if not v > 0:
        raise PathError(f"{name}: must be > 0 {unit}, got {show(value)} {unit}")
    return v


def vector(name: str, value, size, unit: str) -> np.ndarray:
    """A finite vector of ``size`` numbers (2 or 3 when ``size`` is None); ``unit`` may be empty."""
    want = "2 or 3" if size is None else str(size)
    bracket = f" [{unit}]" if unit else ""
    if isinstance(value, np.ndarray):
        items = value.tolist() if value.ndim == 1 else None
    elif isinstance(value, (list, tuple)):
        items = list(value)
    else:
        items = None
    if items is None or not all(_is_number(x) for x in items):
        raise PathError(f"{name}: expected a list of {want} numbers{bracket}, got {show(value)}")
    if (size is None and len(items) not in (2, 3)) or (size is not None and len(items) != size):
        raise PathError(f"{name}: expected {want} numbers{bracket}, got {len(items)} ({show(value)})")
    try:
        a = np.array(items, dtype=float)
    except OverflowError:
        raise PathError(f"{name}: number too large{bracket}") from None
    if not np.all(np.isfinite(a)):
        raise PathError(f"{name}: non-finite value in {show(value)}{' ' + unit if unit else ''}")
    if np.any(np.abs(a) > MAX_MAGNITUDE):
        raise _too_large(name, value, unit)
    return a


def point_list(name: str, value, unit: str = "m", minimum: int = 2) -> np.ndarray:
    """A list of points of one dimension (2 or 3), shape (K, d)."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)):
        raise PathError(f"{name}: expected a list of points [{unit}], got {show(value)}")
    if len(value) < minimum:
        raise PathError(f"{name}: expected at least {minimum} points [{unit}], got {len(value)}")
    first = vector(f"{name}.1", value[0], None, unit)
    rows = [first] + [vector(f"{name}.{i + 1}", v, first.size, unit) for i, v in enumerate(value[1:], 1)]
    return np.array(rows)


#: Shortest length [m] of a path or a leg (or angle [rad] of a turn), relative to the size of the
#: numbers that define it (at least 1): the resolution of those numbers. A path of 1e-300 m
#: reached the solvers with a grid step of 5e-303 m, whose inverse squares overflow.
RESOLUTION = 1e-12


def shortest(*values) -> float:
    """The shortest length (or angle) :data:`RESOLUTION` allows beside the numbers ``values``."""
    return RESOLUTION * max(1.0, *(float(np.abs(np.asarray(v, dtype=float)).max()) for v in values))


def no_repeats(name: str, pts: np.ndarray, unit: str = "m") -> np.ndarray:
    """Lengths of the legs between consecutive points, refusing a point equal to the previous one."""
    legs = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    tol = shortest(pts)
    for i, leg in enumerate(legs):
        if not leg > tol:
            raise PathError(f"{name}.{i + 2}: repeats {name}.{i + 1} = {fmt(pts[i])} {unit} "
                            "(consecutive points must differ)")
    return legs
