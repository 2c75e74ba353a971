"""Short ``repr()`` of the result dataclasses: shapes, status counts and key numbers, never arrays.

A result holds arrays of hundreds or thousands of samples; the default dataclass ``repr`` prints
every one of them. :func:`result_repr` is the ``__repr__`` of every result class (assigned in its
body, ``__repr__ = result_repr``, which ``@dataclass`` then keeps): scalars as numbers, a numeric
array as its shape with its finite range (``<(101,) 3.5362..10.634>``, NaN and inf counted), an
array of statuses as the count of each (``<(101,) ok 99, infeasible 2>``), small vectors and dicts
as they are, nested results one level deep. Its length does not grow with the number of samples.
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["result_repr", "short"]

# Arrays and lists up to this many elements are printed whole.
_SMALL = 6
# Strings (messages) longer than this are cut.
_TEXT = 80


def result_repr(self) -> str:
    """``ClassName(field=short value, ...)`` over the fields with ``repr=True``."""
    return _dataclass(self, depth=1)


def short(value, depth: int = 0) -> str:
    """A bounded, readable rendering of one value (see the module docstring)."""
    if value is None or isinstance(value, (bool, np.bool_)):
        return repr(bool(value)) if value is not None else "None"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return _num(float(value))
    if isinstance(value, str):
        return repr(value if len(value) <= _TEXT else value[: _TEXT - 3] + "...")
    if isinstance(value, np.ndarray):
        return _array(value)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        if depth > 0 and type(value).__repr__ is not result_repr:
            text = repr(value)  # a class with a short repr of its own (Robot, a law)
            return text if len(text) <= _TEXT else f"{type(value).__name__}(...)"
        return _dataclass(value, depth - 1) if depth > 0 else f"{type(value).__name__}(...)"
    if isinstance(value, dict):
        if len(value) <= 2 * _SMALL:
            return "{" + ", ".join(f"{k!r}: {short(v, depth - 1)}" for k, v in value.items()) + "}"
        return f"<dict of {len(value)}: {', '.join(map(repr, list(value)[:_SMALL]))}, ...>"
    if isinstance(value, (list, tuple)):
        if len(value) <= _SMALL and all(np.isscalar(v) or v is None for v in value):
            inner = ", ".join(short(v) for v in value)
            return f"[{inner}]" if isinstance(value, list) else f"({inner}{',' if len(value) == 1 else ''})"
        kinds = sorted({type(v).__name__ for v in value})
        return f"<{type(value).__name__} of {len(value)} {'/'.join(kinds)}>" if value else repr(value)
    text = repr(value)
    return text if len(text) <= _TEXT else f"<{type(value).__name__}>"


def _dataclass(obj, depth: int) -> str:
    parts = [f"{f.name}={short(getattr(obj, f.name), depth)}" for f in dataclasses.fields(obj) if f.repr]
    return f"{type(obj).__name__}({', '.join(parts)})"


def _num(x: float) -> str:
    return f"{x:.6g}"


def _array(a: np.ndarray) -> str:
    shape = "(" + ", ".join(str(n) for n in a.shape) + ("," if a.ndim == 1 else "") + ")"
    if a.dtype.kind in "OUS":  # statuses, names
        flat = [str(v) for v in a.reshape(-1)]
        if len(flat) <= _SMALL and a.ndim <= 1:
            return "[" + ", ".join(repr(v) for v in flat) + "]"
        values, counts = np.unique(np.asarray(flat, dtype=object).astype(str), return_counts=True)
        order = np.argsort(-counts, kind="stable")
        return f"<{shape} " + ", ".join(f"{values[i]} {counts[i]}" for i in order) + ">"
    if a.dtype.kind == "b":
        return f"<{shape} {int(np.count_nonzero(a))} True>"
    if a.dtype.kind in "iuf":
        if a.size <= _SMALL and a.ndim <= 1:
            return "[" + ", ".join(_num(float(x)) if a.dtype.kind == "f" else str(int(x)) for x in a) + "]"
        if a.size == 0:
            return f"<{shape}>"
        x = a.astype(float, copy=False)
        fin = x[np.isfinite(x)]
        text = f"{_num(float(fin.min()))}..{_num(float(fin.max()))}" if fin.size else "no finite value"
        extra = [f"{n} {w}" for n, w in ((int(np.isnan(x).sum()), "NaN"), (int(np.isinf(x).sum()), "inf")) if n]
        return f"<{shape} {text}" + (", " + ", ".join(extra) if extra else "") + ">"
    return f"<{shape} {a.dtype}>"
