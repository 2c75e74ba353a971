"""The column-by-column reductions of cdpr._reduce against numpy's own reductions, bit for bit
(signs of zeros, NaN and infinities included), for every short length and both sides of the
few-rows threshold."""

import numpy as np
import pytest

from cdpr import _reduce

SPECIAL = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, -5e-324, 1e308, -1e308])


def _arrays(rng, rows, n):
    A = rng.normal(size=(rows, n)) * 10.0 ** rng.integers(-12, 12, size=(rows, n))
    mask = rng.random((rows, n)) < 0.15
    A[mask] = rng.choice(SPECIAL, size=int(mask.sum()))
    return A


def _same(a, b):
    return a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a, b, equal_nan=a.dtype.kind == "f") and (
        a.dtype.kind != "f" or np.array_equal(np.signbit(a), np.signbit(b)))


@pytest.mark.parametrize("rows", [1, 5, 63, 64, 300])
@pytest.mark.parametrize("n", list(range(1, 13)))
def test_reductions_are_numpys(rows, n):
    rng = np.random.default_rng(1000 * rows + n)
    for shape in ((rows, n), (rows, 3, n)):
        A = _arrays(rng, int(np.prod(shape[:-1])), n).reshape(shape)
        zeros = np.where(rng.random(shape) < 0.5, 0.0, -0.0)  # rows of signed zeros only
        for X in (A, zeros):
            with np.errstate(all="ignore"):  # inf - inf, overflow: both sides alike
                assert _same(_reduce.sum_last(X), np.sum(X, axis=-1))
            assert _same(_reduce.max_last(X), np.max(X, axis=-1))
            assert _same(_reduce.min_last(X), np.min(X, axis=-1))
            assert _same(_reduce.max_abs_last(X), np.max(np.abs(X), axis=-1))
            B = X > 0
            assert _same(_reduce.any_last(B), np.any(B, axis=-1))
            assert _same(_reduce.all_last(B), np.all(B, axis=-1))


def test_views_and_empty_rows():
    A = np.arange(24.0).reshape(4, 6)[:, ::2] - 7.0  # a strided view
    assert _same(_reduce.max_abs_last(A), np.max(np.abs(A), axis=-1))
    E = np.zeros((0, 5))
    assert _same(_reduce.max_last(E), np.max(E, axis=-1))
    assert _same(_reduce.sum_last(np.zeros((100, 0))), np.sum(np.zeros((100, 0)), axis=-1))


@pytest.mark.parametrize("n", [3, 8, 11])
def test_any_order_without_zeros(n):
    rng = np.random.default_rng(n)
    A = np.abs(_arrays(rng, 500, n))
    A[A == 0] = 1.0
    A[:, 0] *= np.where(rng.random(500) < 0.5, -1.0, 1.0)
    assert _same(_reduce.min_last(A, signed_zeros=False), np.min(A, axis=-1))
    assert _same(_reduce.max_last(A, signed_zeros=False), np.max(A, axis=-1))
