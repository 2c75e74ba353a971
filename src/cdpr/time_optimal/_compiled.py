"""The reachability passes of :mod:`cdpr.time_optimal.polygon_passes` compiled with numba: each
piece's range of ``x`` (Fourier-Motzkin over the pairs of its rows), the backward pass of
controllable sets and the forward pass from rest, with the rows of each piece formed from the two
polygons' half-planes as they are needed, and the same tolerances as the numpy passes.

Only imported when numba is installed (the optional extra ``cdpr[fast]``); compiled on first use
and cached on disk.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def _row(E, i, e, delta, K):
    """Row ``e`` of piece ``i``: ``(a, b, c)`` of ``a u + b x <= c`` (point ``i`` at ``(u, x)`` for
    ``e < width``, point ``i + 1`` at ``(u, x + 2 delta u)`` beyond)."""
    W = E.shape[1]
    if e < W:
        return E[i, e, 0], E[i, e, 1], E[i, e, 2]
    a0, b, c = E[i + 1, e - W, 0], E[i + 1, e - W, 1], E[i + 1, e - W, 2]
    d2 = 2.0 * delta[i]
    a = a0 + d2 * b
    if abs(a) <= 1e-12 * (abs(a0) + d2 * abs(b)):
        a = 0.0
    return a, b, c


@njit(cache=True, error_model="numpy")
def piece_ranges(E, delta, Us, Xs):
    """Each piece's range ``[x_lo, x_hi]`` of ``x`` (K,) (``x_lo = inf`` where it is empty); ``Us``,
    ``Xs`` (K,) the size of its polygons in ``u`` and ``x`` (the tolerance of parallel rows)."""
    K = delta.size
    W2 = 2 * E.shape[1]
    x_lo = np.full(K, -np.inf)
    x_hi = np.full(K, np.inf)
    for i in range(K):
        lo, hi, bad = -np.inf, np.inf, False
        for j in range(W2):
            aj, bj, cj = _row(E, i, j, delta, K)
            if aj == 0.0:
                if bj > 0.0:
                    hi = min(hi, cj / bj)
                elif bj < 0.0:
                    lo = max(lo, cj / bj)
                elif cj < 0.0:
                    bad = True
                continue
            if not aj > 0.0:
                continue
            for l in range(W2):
                al, bl, cl = _row(E, i, l, delta, K)
                if not al < 0.0:
                    continue
                g = aj * bl - al * bj
                hh = aj * cl - al * cj
                if abs(g) <= 1e-12 * (abs(aj * bl) + abs(al * bj)):
                    size_j = abs(aj) * Us[i] + abs(bj) * Xs[i]
                    size_l = abs(al) * Us[i] + abs(bl) * Xs[i]
                    if hh < -1e-9 * (abs(aj) * size_l + abs(al) * size_j):
                        bad = True
                elif g > 0.0:
                    hi = min(hi, hh / g)
                else:
                    lo = max(lo, hh / g)
        x_lo[i] = np.inf if bad else lo
        x_hi[i] = hi
    return x_lo, x_hi


@njit(cache=True, error_model="numpy")
def _ends(E, i, delta, Us, Xs, x_lo, x_hi, h, l_):
    """The range of ``x`` at the start of piece ``i`` from which the next set ``[l_, h]`` is
    reached (``x + 2 delta u`` within it, ``u`` eliminated against the piece's bounds on ``u``), and
    whether a row parallel to that condition rules every motion out."""
    W2 = 2 * E.shape[1]
    d2 = 2.0 * delta[i]
    xmax, xmin, bad = x_hi[i], x_lo[i], False
    for e in range(W2):
        a, b, c = _row(E, i, e, delta, E.shape[0] - 1)
        if a == 0.0:
            continue
        sign = 1.0 if a > 0.0 else -1.0
        end = l_ if a > 0.0 else h
        g = d2 * b - a
        r0 = d2 * c
        if abs(g) <= 1e-12 * (d2 * abs(b) + sign * a):
            tol = 1e-9 * (d2 * (sign * a * Us[i] + abs(b) * Xs[i]) + sign * a * Xs[i])
            if r0 - a * end < -tol:
                bad = True
            continue
        v = r0 / g + (-a / g) * end
        if g > 0.0:
            xmax = min(xmax, v)
        else:
            xmin = max(xmin, v)
    return xmin, xmax, bad


@njit(cache=True, error_model="numpy")
def backward(E, delta, Us, Xs, x_lo, x_hi, tol):
    """The controllable sets ``[lo_i, hi_i]`` (K + 1,) from ``{0}`` at the end and the last piece
    (from the start) whose set is empty, or -1 (:func:`polygon_passes._backward`: first with every
    lower end at 0, then with both ends where a lower end comes out above 0)."""
    K = delta.size
    lo = np.zeros(K + 1)
    hi = np.zeros(K + 1)
    xmin = np.zeros(K)
    xmax = np.zeros(K)
    par = np.zeros(K, dtype=np.bool_)
    both = False
    for i in range(K - 1, -1, -1):
        xmin[i], xmax[i], par[i] = _ends(E, i, delta, Us, Xs, x_lo, x_hi, hi[i + 1], 0.0)
        hi[i] = xmax[i] if xmax[i] > 0.0 else 0.0
    for i in range(K):
        lo[i] = max(min(xmin[i], xmax[i]), 0.0)
        if lo[i] > 1e-3 * tol:
            both = True
    if not both:
        fail = -1
        for i in range(K - 1, -1, -1):
            if xmin[i] > xmax[i] + tol or not xmax[i] >= -tol or par[i]:
                fail = i
                break
        if fail >= 0:
            for i in range(fail + 1):
                hi[i] = 0.0
                lo[i] = 0.0
        return lo, hi, fail
    lo[:] = 0.0
    hi[:] = 0.0
    for i in range(K - 1, -1, -1):
        mn, mx, bad = _ends(E, i, delta, Us, Xs, x_lo, x_hi, hi[i + 1], max(lo[i + 1], 0.0))
        if bad or mn > mx + tol or not mx >= -tol:
            for j in range(i + 1):
                hi[j] = 0.0
                lo[j] = 0.0
            return lo, hi, i
        hi[i] = max(mx, 0.0)
        lo[i] = max(min(mn, mx), 0.0)
    return lo, hi, -1


@njit(cache=True, error_model="numpy")
def forward(E, delta, lo, hi, tol):
    """From rest, on each piece the largest acceleration that keeps its end controllable: the
    squared speeds (K + 1,), the accelerations (K,) and the first piece without an admissible
    acceleration, or -1 (:func:`polygon_passes._forward`)."""
    K = delta.size
    W2 = 2 * E.shape[1]
    x = np.zeros(K + 1)
    accel = np.zeros(K)
    fail = -1
    for i in range(K):
        xi = x[i] if x[i] < hi[i] else hi[i]
        hn, ln = hi[i + 1], max(lo[i + 1], 0.0)
        uh = (hn - xi) * (0.5 / delta[i])
        ul = (ln - xi) * (0.5 / delta[i])
        for e in range(W2):
            a, b, c = _row(E, i, e, delta, K)
            if a > 0.0:
                v = c / a + (-b / a) * xi
                if v < uh:
                    uh = v
            elif a < 0.0:
                v = (c - b * xi) / a
                if v > ul:
                    ul = v
        x[i] = xi
        accel[i] = uh
        if fail < 0 and ul > uh + 1e-9 * (abs(uh) + abs(ul)) + tol / delta[i]:
            fail = i
        xn = xi + 2.0 * delta[i] * uh
        x[i + 1] = hn if xn > hn else (ln if xn < ln else xn)
    return x, accel, fail


@njit(cache=True, error_model="numpy")
def chord_solutions(V, Z, count, ok_status, x, accel):
    """The solutions ``z`` (K, k) at ``(accel_i, x_i)`` of the polygons' chords at ``x_i``
    (:func:`polygon_passes._forces_on_edges`): the vertex solutions of the chord's ends' edges in
    proportion, the ends' in proportion; and whether each was found (K,)."""
    K = accel.size
    C = V.shape[1]
    k = Z.shape[2]
    out = np.full((K, k), np.nan)
    found = np.zeros(K, dtype=np.bool_)
    zl = np.zeros(k)
    zh = np.zeros(k)
    for i in range(K):
        c = count[i]
        if not ok_status[i] or c == 0:
            continue
        size = 0.0
        for j in range(C):
            if np.isfinite(V[i, j, 1]):
                size = max(size, abs(V[i, j, 1]))
        xq = x[i]
        ul, uh = np.inf, -np.inf
        for j in range(c):
            q = j + 1 if j + 1 < c else 0
            ax, au = V[i, j, 1], V[i, j, 0]
            bx, bu = V[i, q, 1], V[i, q, 0]
            dx = bx - ax
            t = (xq - ax) / dx if dx != 0 else 0.0
            cross = dx != 0 and t >= 0.0 and t <= 1.0
            at = abs(ax - xq) <= 1e-12 * max(size, 1e-300)
            if not (cross or at):
                continue
            if cross:
                u = au + t * (bu - au)
            else:
                u = au
                t = 0.0
            if u < ul:
                ul = u
                for r in range(k):
                    zl[r] = Z[i, j, r] + t * (Z[i, q, r] - Z[i, j, r]) if cross else Z[i, j, r]
            if u > uh:
                uh = u
                for r in range(k):
                    zh[r] = Z[i, j, r] + t * (Z[i, q, r] - Z[i, j, r]) if cross else Z[i, j, r]
        if not np.isfinite(ul):
            continue
        w = (accel[i] - ul) / (uh - ul) if uh > ul else 0.0
        w = min(max(w, 0.0), 1.0)
        fin = True
        for r in range(k):
            out[i, r] = (1.0 - w) * zl[r] + w * zh[r]
            if not np.isfinite(out[i, r]):
                fin = False
        out[i, 0] = accel[i]
        out[i, 1] = x[i]
        found[i] = fin
    return out, found


@njit(cache=True, error_model="numpy")
def passes_many(E, delta, starts, ends, Us, Xs, tols):
    """Both passes of many pieces at once: piece ``p`` is the points ``starts[p] .. ends[p] - 1`` of
    the half-planes ``E`` (N, W, 3), with steps ``delta`` (N,) (``delta[i] = s_{i+1} - s_i`` inside a
    piece) and the sizes ``Us``, ``Xs`` (N,) of consecutive polygons. Returns the controllable sets
    ``lo``, ``hi`` (N,), the forward pass's squared speeds ``x`` (N,) and accelerations (N,) (NaN at
    each piece's last point), and each piece's backward and forward failure (P,) (-1: none)."""
    N = E.shape[0]
    P = starts.size
    lo = np.zeros(N)
    hi = np.zeros(N)
    x = np.zeros(N)
    accel = np.full(N, np.nan)
    fail_b = np.full(P, -1, dtype=np.int64)
    fail_f = np.full(P, -1, dtype=np.int64)
    for p in range(P):
        a, b = starts[p], ends[p]
        Ep, dp, Up, Xp = E[a:b], delta[a:b - 1], Us[a:b - 1], Xs[a:b - 1]
        x_lo, x_hi = piece_ranges(Ep, dp, Up, Xp)
        l_, h_, fb = backward(Ep, dp, Up, Xp, x_lo, x_hi, tols[p])
        lo[a:b] = l_
        hi[a:b] = h_
        fail_b[p] = fb
        if fb >= 0:
            continue
        xx, acc, ff = forward(Ep, dp, l_, h_, tols[p])
        x[a:b] = xx
        accel[a:b - 1] = acc
        fail_f[p] = ff
    return lo, hi, x, accel, fail_b, fail_f
