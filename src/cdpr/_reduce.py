"""Reductions over a short last axis (the cables, the coordinates or the LP columns of a batch of
points), done column by column: numpy's own reduction over such an axis runs one short loop per
row, several times slower than a few operations on whole columns once there are more than a few
dozen rows. The results are numpy's, bit for bit: a maximum or a minimum (NaN propagated as
``np.max`` does) is exact in any order but for the sign of a zero, and numpy adds, and picks
among zeros, in order over fewer than 8 terms (from 8 on, pairwise: :func:`max_last`,
:func:`min_last` and :func:`sum_last` leave those to numpy; :func:`max_abs_last` has no signed
zeros to pick among).
"""

from __future__ import annotations

import numpy as np

#: numpy's reduction costs about one step per row, ours one per column: below this many rows
#: per column numpy's is the cheaper one.
_ROWS_PER_COLUMN = 20


def _by_columns(ufunc, A: np.ndarray, absolute: bool = False, in_order: bool = False) -> np.ndarray:
    n = A.shape[-1]
    if n == 0 or A.size < _ROWS_PER_COLUMN * n * n or (in_order and n >= 8):
        return ufunc.reduce(np.abs(A) if absolute else A, axis=-1)
    # numpy's sum starts from 0.0 (so a lone -0.0 adds up to 0.0)
    out = np.abs(A[..., 0]) if absolute else (A[..., 0] + 0.0 if ufunc is np.add else A[..., 0].copy())
    col = np.empty_like(out) if absolute else None
    for j in range(1, n):
        ufunc(out, np.abs(A[..., j], out=col) if absolute else A[..., j], out=out)
    return out


def max_last(A, signed_zeros: bool = True) -> np.ndarray:
    """``np.max(A, axis=-1)``; ``signed_zeros`` as for :func:`min_last`."""
    return _by_columns(np.maximum, np.asarray(A), in_order=signed_zeros)


def min_last(A, signed_zeros: bool = True) -> np.ndarray:
    """``np.min(A, axis=-1)``; ``signed_zeros=False`` for an ``A`` known to hold no zeros (of
    either sign), whose minimum is then the same in any order."""
    return _by_columns(np.minimum, np.asarray(A), in_order=signed_zeros)


def max_abs_last(A) -> np.ndarray:
    """``np.max(np.abs(A), axis=-1)``, without the temporary ``np.abs(A)``."""
    return _by_columns(np.maximum, np.asarray(A), absolute=True)


def any_last(A) -> np.ndarray:
    """``np.any(A, axis=-1)`` of a boolean array."""
    return _by_columns(np.logical_or, np.asarray(A, dtype=bool))


def all_last(A) -> np.ndarray:
    """``np.all(A, axis=-1)`` of a boolean array."""
    return _by_columns(np.logical_and, np.asarray(A, dtype=bool))


def sum_last(A) -> np.ndarray:
    """``np.sum(A, axis=-1)``."""
    return _by_columns(np.add, np.asarray(A), in_order=True)
