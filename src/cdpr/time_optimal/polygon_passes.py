"""The polygon method of the time-optimal motion: the reachability passes of one stop-to-stop piece
as closed forms over the edges of the admissible polygons (:mod:`cdpr.polygon`): the half-planes of
each piece (``_PieceRows``), the backward pass of controllable sets, the forward pass from rest
(``_rest_to_rest_polygons``), and the tensions and torques read off the polygons' vertex solutions
(``_forces_on_edges``)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import partial

import numpy as np

from .. import _numba
from ..formulation import Constraints
from ..polygon import Polygons
from .lp_passes import _piece_forces
from .result import _Piece


def _compact(mask, fill, *arrays):
    """The entries of each row of ``arrays`` (K, n) where ``mask`` holds, moved to the front and
    cut to the widest row; the rest ``fill`` (one value per array). Returns the arrays and the mask."""
    order = np.argsort(~mask, axis=1, kind="stable")
    w = max(int(mask.sum(axis=1).max()) if mask.size else 0, 1)
    order = order[:, :w]
    m = np.take_along_axis(mask, order, axis=1)
    out = [np.where(m, np.take_along_axis(a, order, axis=1), f) for a, f in zip(arrays, fill)]
    return out, m


@dataclass(frozen=True)
class _PieceRows:
    """The rows ``a u + b x <= c`` of every piece's ``(u, x)`` (point ``i`` admissible at ``(u, x)``,
    point ``i + 1`` at ``(u, x + 2 delta u)``), in the closed forms the passes need (K pieces)."""

    up: tuple  # (a, b, c) of the rows with a > 0 (upper bounds on u), (K, nu), padded a=1, b=0, c=inf
    dn: tuple  # (a, b, c) of the rows with a < 0, (K, nd), padded a=-1, b=0, c=inf
    x_lo: np.ndarray  # (K,) the range of x over the piece's polygon (inf, -inf where empty)
    x_hi: np.ndarray
    U: np.ndarray  # (K,) the size of the polygons in u and x, for the tolerance of parallel rows
    X: np.ndarray


def _piece_rows(poly: Polygons, s: np.ndarray) -> _PieceRows:
    """The half-planes of each piece (:class:`_PieceRows`) and each piece's own range of ``x``:
    Fourier-Motzkin over every pair of an upper and a lower bound on ``u``, and the rows without
    ``u``. Combinations are formed without dividing by ``a`` (``(-a_l) row_j + a_j row_l``), and a
    row whose ``a`` is below 1e-12 of its terms counts as one without ``u``."""
    delta = np.diff(s)
    E = poly.edges
    a1 = E[1:, :, 0] + 2.0 * delta[:, None] * E[1:, :, 1]
    a1 = np.where(np.abs(a1) <= 1e-12 * (np.abs(E[1:, :, 0]) + 2.0 * delta[:, None] * np.abs(E[1:, :, 1])), 0.0, a1)
    a = np.concatenate([E[:-1, :, 0], a1], axis=1)
    b = np.concatenate([E[:-1, :, 1], E[1:, :, 1]], axis=1)
    c = np.concatenate([E[:-1, :, 2], E[1:, :, 2]], axis=1)
    zero = a == 0
    with np.errstate(divide="ignore", invalid="ignore"):
        r = c / np.where(b != 0, b, 1.0)
        x_hi = np.where(zero & (b > 0), r, np.inf).min(axis=1)
        x_lo = np.where(zero & (b < 0), r, -np.inf).max(axis=1)
        x_bad = np.any(zero & (b == 0) & (c < 0), axis=1)
        (au, bu, cu), mu = _compact(a > 0, (1.0, 0.0, np.inf), a, b, c)
        (ad, bd, cd), md = _compact(a < 0, (-1.0, 0.0, np.inf), a, b, c)
        # [piece, j (upper), l (lower)]: (a_j b_l - a_l b_j) x <= a_j c_l - a_l c_j
        aj, bj, cj = au[:, :, None], bu[:, :, None], np.where(mu, cu, 0.0)[:, :, None]
        al, bl, cl = ad[:, None, :], bd[:, None, :], np.where(md, cd, 0.0)[:, None, :]
        g = aj * bl - al * bj
        h = aj * cl - al * cj
        pair = mu[:, :, None] & md[:, None, :]
        par = np.abs(g) <= 1e-12 * (np.abs(aj * bl) + np.abs(al * bj))
        r = h / np.where(g != 0, g, 1.0)
        x_hi = np.minimum(x_hi, np.where(pair & ~par & (g > 0), r, np.inf).min(axis=(1, 2), initial=np.inf))
        x_lo = np.maximum(x_lo, np.where(pair & ~par & (g < 0), r, -np.inf).max(axis=(1, 2), initial=-np.inf))
        # the size of the polygons, for the tolerance of rows that are parallel
        Us, Xs = _sizes(poly)
        size_j = np.abs(aj) * Us[:, None, None] + np.abs(bj) * Xs[:, None, None]
        size_l = np.abs(al) * Us[:, None, None] + np.abs(bl) * Xs[:, None, None]
        x_bad |= np.any(pair & par & (h < -1e-9 * (np.abs(aj) * size_l + np.abs(al) * size_j)), axis=(1, 2))
    x_lo = np.where(x_bad, np.inf, x_lo)
    return _PieceRows((au, bu, cu), (ad, bd, cd), x_lo, x_hi, Us, Xs)


def _sizes(poly: Polygons):
    """The size of each piece's two polygons in ``u`` and in ``x`` (K,), for the tolerance of
    rows that are parallel."""
    Uz = np.nanmax(np.abs(poly.vertices[..., 0]), axis=1, initial=0.0)
    Xz = np.nanmax(np.abs(poly.vertices[..., 1]), axis=1, initial=0.0)
    return np.maximum(Uz[:-1], Uz[1:]), np.maximum(Xz[:-1], Xz[1:])


def _next_terms(rows: _PieceRows, delta):
    """The bounds on ``x`` at the start of each piece that the end's range ``[lo, hi]`` gives, as
    affine functions ``alpha + beta * (hi or lo)``: ``x + 2 delta u <= hi`` against each lower bound
    on ``u`` (``(2 delta b - a) x <= 2 delta c - a hi``, ``a < 0``), ``x + 2 delta u >= lo`` against
    each upper one. Returns, per kind (upper bounds in ``hi``, in ``lo``, lower bounds in ``hi``,
    in ``lo``), ``(alpha, beta)`` (K, w) padded with ``(+-inf, 0)``, and the parallel rows:
    ``(d2 c, -a, tol)`` with ``2 delta c - a * end < -tol`` meaning no motion (padded ``tol = inf``)."""
    d2 = 2.0 * delta[:, None]
    out = []
    par_out = []
    for (a, b, c), sign in ((rows.dn, -1.0), (rows.up, 1.0)):
        live = np.isfinite(c)
        g = d2 * b - a
        r0 = d2 * np.where(live, c, 0.0)
        par = live & (np.abs(g) <= 1e-12 * (d2 * np.abs(b) + sign * a))
        with np.errstate(divide="ignore", invalid="ignore"):
            al, be = r0 / np.where(par | ~live, 1.0, g), -a / np.where(par | ~live, 1.0, g)
        upper = live & ~par & (g > 0)
        lower = live & ~par & (g < 0)
        out.append(((np.where(upper, al, np.inf), np.where(upper, be, 0.0)),
                    (np.where(lower, al, -np.inf), np.where(lower, be, 0.0))))
        tol = 1e-9 * (d2 * (sign * a * rows.U[:, None] + np.abs(b) * rows.X[:, None]) + sign * a * rows.X[:, None])
        par_out.append((np.where(par, r0, 0.0), np.where(par, -a, 0.0), np.where(par, tol, np.inf)))
    (hd, ld), (hu, lu) = out
    return hd, hu, ld, lu, par_out


def _backward(rows: _PieceRows, delta, tol):
    """The controllable sets ``[lo_i, hi_i]`` from ``{0}`` at the end; returns ``(lo, hi, fail)``
    with ``fail`` the last piece (counting from the start) whose set is empty, or -1.

    The upper ends are one sequential pass over per-piece lists (the bound of a piece is the
    smallest of affine functions of the next upper end while the lower ends stay 0); the lower
    ends and the checks follow at once over every piece, and a lower end above 0 anywhere (then
    the passes need both ends) repeats the pass with both."""
    K = delta.size
    hd, hu, ld, lu, par = _next_terms(rows, delta)
    # with lo = 0 at every end, the terms in lo are constants
    const_hi = np.minimum(rows.x_hi, hu[0].min(axis=1, initial=np.inf))
    A, B = hd[0].tolist(), hd[1].tolist()
    C = const_hi.tolist()
    hi = [0.0] * (K + 1)
    raw = [0.0] * K
    for i in range(K - 1, -1, -1):
        h = hi[i + 1]
        x = C[i]
        for al, be in zip(A[i], B[i]):
            v = al + be * h
            if v < x:
                x = v
        raw[i] = x
        hi[i] = x if x > 0.0 else 0.0
    hi = np.array(hi)
    lo_next = np.zeros(K)
    xmax = np.array(raw)
    xmin = _lower_ends(rows, ld, lu, hi[1:], lo_next)
    lo = np.zeros(K + 1)
    lo[:-1] = np.maximum(np.minimum(xmin, xmax), 0.0)
    # (a lower end of the rounding's size changes the upper ends by as little: they stand)
    if np.any(lo[:-1] > 1e-3 * tol):
        return _backward_both(rows, delta, tol, hd, hu, ld, lu, par)
    bad = (xmin > xmax + tol) | ~(xmax >= -tol) | _parallel_bad(par, hi[1:], lo_next)
    fail = int(np.flatnonzero(bad)[-1]) if bad.any() else -1
    if fail >= 0:
        hi[: fail + 1] = 0.0
        lo[: fail + 1] = 0.0
    return lo, hi, fail


def _lower_ends(rows, ld, lu, hi_next, lo_next):
    with np.errstate(invalid="ignore"):
        t1 = (ld[0] + ld[1] * hi_next[:, None]).max(axis=1, initial=-np.inf)
        t2 = (lu[0] + lu[1] * lo_next[:, None]).max(axis=1, initial=-np.inf)
    return np.maximum(rows.x_lo, np.maximum(t1, t2))


def _parallel_bad(par, hi_next, lo_next):
    (r_d, a_d, t_d), (r_u, a_u, t_u) = par
    return (np.any(r_d + a_d * hi_next[:, None] < -t_d, axis=1)
            | np.any(r_u + a_u * lo_next[:, None] < -t_u, axis=1))


def _backward_both(rows, delta, tol, hd, hu, ld, lu, par):
    """:func:`_backward` with both ends of the controllable sets in the sequential pass."""
    K = delta.size
    lists = [np.asarray(v).tolist() for v in (hd[0], hd[1], hu[0], hu[1], ld[0], ld[1], lu[0], lu[1])]
    HDa, HDb, HUa, HUb, LDa, LDb, LUa, LUb = lists
    (r_d, a_d, t_d), (r_u, a_u, t_u) = (tuple(np.asarray(v).tolist() for v in q) for q in par)
    xh, xl = rows.x_hi.tolist(), rows.x_lo.tolist()
    lo, hi = [0.0] * (K + 1), [0.0] * (K + 1)
    for i in range(K - 1, -1, -1):
        h, l_ = hi[i + 1], max(lo[i + 1], 0.0)
        xmax = min([xh[i]] + [p + q * h for p, q in zip(HDa[i], HDb[i])] + [p + q * l_ for p, q in zip(HUa[i], HUb[i])])
        xmin = max([xl[i]] + [p + q * h for p, q in zip(LDa[i], LDb[i])] + [p + q * l_ for p, q in zip(LUa[i], LUb[i])])
        if (any(r + a * h < -t for r, a, t in zip(r_d[i], a_d[i], t_d[i]))
                or any(r + a * l_ < -t for r, a, t in zip(r_u[i], a_u[i], t_u[i]))
                or xmin > xmax + tol or not xmax >= -tol):
            lo, hi = np.array(lo), np.array(hi)
            hi[: i + 1] = lo[: i + 1] = 0.0
            return lo, hi, i
        hi[i], lo[i] = max(xmax, 0.0), max(min(xmin, xmax), 0.0)
    return np.array(lo), np.array(hi), -1


def _forward(rows: _PieceRows, delta, lo, hi, tol):
    """From rest, on each piece the largest acceleration that keeps its end controllable (one
    sequential pass; the smallest upper bound on ``u`` at the speed reached); returns
    ``(x, accel, fail)`` with ``fail`` the first piece without an admissible acceleration, or -1."""
    K = delta.size
    au, bu, cu = rows.up
    with np.errstate(invalid="ignore"):
        P, Q = (cu / au).tolist(), np.where(np.isfinite(cu), -bu / au, 0.0).tolist()
    t = (0.5 / delta).tolist()
    d2 = (2.0 * delta).tolist()
    hil, lol = hi.tolist(), np.maximum(lo, 0.0).tolist()
    x = [0.0] * (K + 1)
    accel = [0.0] * K
    xs = [0.0] * K
    for i in range(K):
        xi = x[i] if x[i] < hil[i] else hil[i]
        hn, ln = hil[i + 1], lol[i + 1]
        uh = (hn - xi) * t[i]
        for p, q in zip(P[i], Q[i]):
            v = p + q * xi
            if v < uh:
                uh = v
        xs[i], accel[i] = xi, uh
        xn = xi + d2[i] * uh
        x[i + 1] = hn if xn > hn else (ln if xn < ln else xn)
    xs, accel = np.array(xs), np.array(accel)
    # the lower bounds on u at the speeds reached: an acceleration exists where they stay below
    ad, bd, cd = rows.dn
    with np.errstate(invalid="ignore"):
        ul = np.maximum((np.maximum(lo[1:], 0.0) - xs) * (0.5 / delta),
                        np.where(np.isfinite(cd), (cd - bd * xs[:, None]) / ad, -np.inf).max(axis=1, initial=-np.inf))
    bad = ul > accel + 1e-9 * (np.abs(accel) + np.abs(ul)) + tol / delta
    fail = int(np.flatnonzero(bad)[0]) if bad.any() else -1
    x = np.array(x)
    x[:-1] = xs
    return x, accel, fail


def _rest_to_rest_polygons(cons: Constraints, s: np.ndarray, solver, unit: str, poly: Polygons) -> _Piece:
    """TOPP-RA on the grid ``s`` of one piece, from rest to rest, over the admissible polygons.

    The same problem as :func:`_rest_to_rest`, each pass a closed form: the controllable set of a
    piece is the range of ``x`` over the polygon of its ``(u, x)`` (point ``i`` at ``(u, x)``,
    point ``i + 1`` at ``(u, x + 2 delta u)``) cut by the next controllable set, ``u``
    eliminated (Fourier-Motzkin over the edges, every piece at once; the recursion over the next
    set is one pass over affine functions of it); the forward acceleration the smallest upper
    bound on ``u`` at the speed reached. The tensions and torques at the start of each piece are
    those of the forward LP of :func:`_rest_to_rest` at the speeds found (:func:`_piece_forces`).
    """
    kernel = _numba.kernel("cdpr.time_optimal._compiled", points=s.size)
    if kernel is not None:
        done = _rest_to_rest_many(kernel, cons, poly, [s], [0], unit, solver)[0]
        if done is not None:
            return done
    xmax = poly.x_max()
    delta = np.diff(s)
    tol = 1e-9 * float(np.max(np.abs(xmax))) if xmax.size else 0.0
    rows = []  # the piece's half-planes, formed once the polygons are known not to be empty

    def backward():
        rows.append(_piece_rows(poly, s))
        return _backward(rows[0], delta, tol)

    pc, x, lo, hi = _passes_outcome(s, cons.m, unit, poly.status, xmax, tol, backward,
                                    lambda lo, hi: _forward(rows[0], delta, lo, hi, tol))
    if pc.status != "ok":
        return pc
    tension, torque = _forces_on_edges(cons, poly, x, pc.accel)
    lp = np.flatnonzero(np.isnan(tension).any(axis=1))
    if lp.size:
        t_lp, c_lp = _piece_forces(cons, s, x, lo, hi, solver, pieces=lp)
        tension[lp], torque[lp] = t_lp, c_lp
    return dataclasses.replace(pc, tension=tension, torque=torque)


def _passes_outcome(s, m, unit, status, xmax, tol, backward, forward):
    """The motion along one piece of grid ``s`` that both passes give, or why there is none, for
    the numpy passes and the compiled ones alike: ``backward()`` gives the controllable sets
    ``(lo, hi, fail)``, ``forward(lo, hi)`` the forward pass ``(x, accel, fail)``, each called only
    when the piece gets that far. Returns ``(piece, x, lo, hi)``: an ``'ok'`` piece still without
    its tensions and torques, or an ``'infeasible'`` one with the reason (``x`` None)."""
    K = s.size - 1
    piece = partial(_Piece.of, K, m)
    empty = np.flatnonzero(status == "empty")
    if empty.size:
        return piece("infeasible", f"the platform cannot be held at s = {s[empty[0]]:.6g} {unit}, even at rest"), \
            None, None, None
    limit = np.sqrt(np.maximum(xmax, 0.0))
    # 1. backward: controllable sets, from {0} at the end
    lo, hi, fail = backward()
    if fail >= 0:
        return piece("infeasible", f"no admissible motion reaches the end at rest from s = {s[fail]:.6g} {unit}",
                     ctrl=np.sqrt(np.maximum(hi, 0.0)), limit=limit), None, lo, hi
    ctrl = np.sqrt(hi)
    # (the passes run on rows of the polygons' size: a speed far below it carries their rounding)
    if lo[0] > 1e-9 * hi[0] + 1e-3 * tol:
        return piece("infeasible", f"the motion cannot start at rest: the slowest controllable speed at s = "
                     f"{s[0]:.6g} {unit} is {np.sqrt(lo[0]):.6g} {unit}/s", ctrl=ctrl, limit=limit), None, lo, hi
    # 2. forward from rest: the largest acceleration that keeps the end of each piece controllable
    x, accel, fail = forward(lo, hi)
    if fail >= 0:
        return piece("infeasible", f"the forward pass found no admissible acceleration at s = {s[fail]:.6g} {unit} "
                     f"(speed {np.sqrt(x[fail]):.6g} {unit}/s)", ctrl=ctrl, limit=limit), None, lo, hi
    x[K] = 0.0
    accel[K - 1] = (x[K] - x[K - 1]) / (2.0 * (s[K] - s[K - 1]))
    return piece("ok", "", speed=np.sqrt(x), accel=accel, ctrl=ctrl, limit=limit), x, lo, hi


def _forces_on_edges(cons: Constraints, poly: Polygons, x, accel):
    """Tensions and torques at the start of each piece from the polygons: ``(accel_i, x_i)`` lies
    in polygon ``i`` between the ends of its chord at ``x_i`` (each on an edge, or a vertex), whose
    solutions are those of the edge's vertices (``poly.solutions``) in proportion, and the point's
    the chord ends' in proportion. A convex combination of solutions is one (the constraints are
    linear), so the tensions and torques are admissible and give the motion; the set of them is
    not one point in general, and this is one choice (the forward LP makes another). NaN where a
    polygon has no solutions at its vertices or the point is not found in it (the compiled kernel's
    ``chord_solutions`` is the same, for many pieces at once)."""
    K = accel.size
    m = cons.m
    tension, torque = np.full((K, m), np.nan), np.full((K, m), np.nan)
    if poly.solutions is None:
        return tension, torque
    V, Z = poly.vertices[:K], poly.solutions[:K]
    cnt = poly.count[:K]
    C = V.shape[1]
    J = np.arange(C)[None, :]
    valid = (J < cnt[:, None]) & (poly.status[:K, None] == "ok")
    nxt = np.where(J + 1 < cnt[:, None], J + 1, 0)
    A, ZA = V, Z
    B = np.take_along_axis(V, nxt[:, :, None], axis=1)
    ZB = np.take_along_axis(Z, nxt[:, :, None], axis=1)
    xq = x[:K, None]
    size = np.nanmax(np.abs(V[..., 1]), axis=1, initial=0.0)[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        dx = B[..., 1] - A[..., 1]
        t = (xq - A[..., 1]) / np.where(dx != 0, dx, 1.0)
        cross = valid & (dx != 0) & (t >= 0) & (t <= 1)
        # the vertices at that speed (a horizontal edge's ends, the top or the bottom)
        at = valid & (np.abs(A[..., 1] - xq) <= 1e-12 * np.maximum(size, 1e-300))
    t = np.where(cross, t, 0.0)
    u = np.where(cross, A[..., 0] + t * (B[..., 0] - A[..., 0]), np.where(at, A[..., 0], np.nan))
    zc = np.where(cross[..., None], ZA + t[..., None] * (ZB - ZA), ZA)
    cand = cross | at
    u_lo = np.where(cand, u, np.inf)
    u_hi = np.where(cand, u, -np.inf)
    jl, jh = np.argmin(u_lo, axis=1), np.argmax(u_hi, axis=1)
    ar = np.arange(K)
    ul, uh = u_lo[ar, jl], u_hi[ar, jh]
    ok = cand.any(axis=1)
    w = np.where(uh > ul, (accel - ul) / np.where(uh > ul, uh - ul, 1.0), 0.0)
    w = np.clip(w, 0.0, 1.0)[:, None]
    z = (1.0 - w) * zc[ar, jl] + w * zc[ar, jh]
    ok &= np.all(np.isfinite(z), axis=1)
    z[:, 0], z[:, 1] = accel, x[:K]
    if ok.any():
        tension[ok] = cons.tensions(z[ok])
        torque[ok] = cons.subset(np.flatnonzero(ok)).torques(z[ok])
    return tension, torque


def _rest_to_rest_many(kernel, cons: Constraints, poly: Polygons, grids, offsets, unit: str, solver):
    """:func:`_rest_to_rest_polygons` of many pieces at once in compiled code (``kernel``,
    :mod:`cdpr.time_optimal._compiled`): piece ``p`` is the grid ``grids[p]`` at the points
    ``offsets[p] ..`` of ``cons`` and ``poly``. Returns one ``_Piece`` per piece, or None for a piece
    those passes do not take (a pose that is not ``'ok'``, a polygon not bounded, a point held at
    rest inside the piece), which the caller solves as :func:`time_optimal_motion` does."""
    N, m = cons.N, cons.m
    starts = np.asarray(offsets, dtype=np.int64)
    ends = starts + np.array([g.size for g in grids], dtype=np.int64)
    xmax = poly.x_max()
    delta = np.zeros(N)
    for a, g in zip(starts, grids):
        delta[a : a + g.size - 1] = np.diff(g)
    Us, Xs = (np.r_[v, 0.0] for v in _sizes(poly))  # per point and the next (none after the last)
    fine = (cons.status == "ok") & poly.bounded
    rest = cons.upper[:, 1] <= 0
    take = np.array([fine[a:b].all() and not rest[a + 1 : b - 1].any() for a, b in zip(starts, ends)], dtype=bool)
    tols = np.array([1e-9 * float(np.max(np.abs(xmax[a:b]))) for a, b in zip(starts, ends)])
    sel = np.flatnonzero(take)
    lo, hi, x, accel, fail_b, fail_f = kernel.passes_many(np.ascontiguousarray(poly.edges, dtype=float), delta,
                                                          starts[sel], ends[sel], Us, Xs, tols[sel])
    out = [None] * len(grids)
    speeds2 = {}  # the squared speeds of the pieces with a motion
    good = np.zeros(N, dtype=bool)  # the points whose forces are read off the polygons
    xs_f, acc_f = np.zeros(N), np.full(N, np.nan)
    for q, p in enumerate(sel):
        a, b = starts[p], ends[p]
        pc, xp, _, _ = _passes_outcome(
            grids[p], m, unit, poly.status[a:b], xmax[a:b], tols[p],
            lambda a=a, b=b, q=q: (lo[a:b], hi[a:b], fail_b[q]),
            lambda l_, h_, a=a, b=b, q=q: (x[a:b].copy(), accel[a : b - 1].copy(), fail_f[q]))
        out[p] = pc
        if pc.status == "ok":
            speeds2[p] = xp
            xs_f[a : b - 1], acc_f[a : b - 1] = xp[:-1], pc.accel
            good[a : b - 1] = True
    # the tensions and torques of every piece at once: the polygons' chords (_forces_on_edges)
    if poly.solutions is not None and good.any():
        z, found = kernel.chord_solutions(np.ascontiguousarray(poly.vertices), np.ascontiguousarray(poly.solutions),
                                          poly.count.astype(np.int64), (poly.status == "ok") & good, xs_f, acc_f)
        z = np.where(found[:, None], z, 0.0)
        tension, torque = cons.tensions(z), cons.torques(z)
        tension[~found], torque[~found] = np.nan, np.nan
    else:
        tension = torque = np.full((N, m), np.nan)
    for p in sel:
        pc = out[p]
        if pc is None or pc.status != "ok":
            continue
        a, b = starts[p], ends[p]
        t_p, c_p = tension[a : b - 1].copy(), torque[a : b - 1].copy()
        lp = np.flatnonzero(np.isnan(t_p).any(axis=1))
        if lp.size:
            c = cons.subset(np.arange(a, b))
            t_lp, c_lp = _piece_forces(c, grids[p], speeds2[p], lo[a:b], hi[a:b], solver, pieces=lp)
            t_p[lp], c_p[lp] = t_lp, c_lp
        out[p] = dataclasses.replace(pc, tension=t_p, torque=c_p)
    return out
