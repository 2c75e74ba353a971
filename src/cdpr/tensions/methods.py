r"""Tension distribution: cable tensions ``tau`` that produce a required wrench, ``S tau = w``,
within per-cable limits ``lo <= tau <= hi`` (thesis sec. 3.5 and the methods of the literature).

Every method works on a batch of ``N`` samples and reports, per sample, a status instead of
raising: ``'ok'``, ``'infeasible'`` (the method found no admissible tensions) or ``'singular'``
(the pose is unusable or ``S`` has lost rank). The LP-based methods build one
:class:`~cdpr.solvers.LinearProgram` batch over the samples and make a single
:func:`cdpr.solvers.solve` call, so any backend (``solver=``) applies unchanged.

With ``S^T = [Q1 N] [R; 0]`` (see :func:`cdpr.tensions._core.decompose`) the particular solution
``tau_p = S^+ w`` lies in the row space of ``S`` and ``N`` is an orthonormal null-space basis, so
every solution is ``tau = tau_p + N gamma`` and ``|tau|^2 = |tau_p|^2 + |gamma|^2``.
"""

from __future__ import annotations

import numpy as np

from ..solvers import LinearProgram, solve
from ..solvers.problem import STATUS_OPTIMAL
from ._core import Decomposition, tolerance, within

__all__ = [
    "lp_method",
    "thesis_method",
    "pinv_method",
    "qp_method",
    "closed_form_method",
    "improved_closed_form_method",
]

# Relative threshold below which the most positive null-space vector counts as not positive.
_POSITIVE_RTOL = 1e-9


def _sign(objective: str) -> float:
    """+1 to maximise the sum of tensions, -1 to minimise it (the LP layer maximises)."""
    return 1.0 if objective == "max-sum" else -1.0


def _empty_lp(B: int, k: int, p: int, q: int) -> dict:
    return dict(
        c=np.zeros((B, k)),
        A_eq=np.zeros((B, p, k)),
        b_eq=np.zeros((B, p)),
        A_ub=np.zeros((B, q, k)),
        b_ub=np.zeros((B, q)),
        lower=np.full((B, k), -np.inf),
        upper=np.full((B, k), np.inf),
    )


# ------------------------------------------------------------------------------------- LP
def lp_method(dec: Decomposition, w, lo, hi, objective, solver):
    """Minimise or maximise the sum of tensions s.t. ``S tau = w``, ``lo <= tau <= hi``.

    Parameters
    ----------
    dec : Decomposition
        Structure matrices of the ``N`` samples.
    w : ndarray, shape (N, n)
        Required wrenches [N, N m].
    lo, hi : ndarray, shape (N, m)
        Tension limits [N].
    objective : {'min-sum', 'max-sum'}
    solver : str or None
        Backend of :func:`cdpr.solvers.solve`.

    Returns
    -------
    tension : ndarray, shape (N, m)
        Tensions [N], NaN where not ``'ok'``.
    ok : ndarray of bool, shape (N,)
    """
    N, n, m = dec.S.shape
    tension = np.full((N, m), np.nan)
    ok = np.zeros(N, dtype=bool)
    # crossed limits are infeasible by inspection; some backends reject lower > upper outright
    idx = np.flatnonzero(dec.usable & np.all(lo <= hi, axis=1))
    if idx.size == 0:
        return tension, ok
    lp = _empty_lp(idx.size, m, n, 0)
    lp["c"][:] = _sign(objective)
    lp["A_eq"][:] = dec.S[idx]
    lp["b_eq"][:] = w[idx]
    lp["lower"][:] = lo[idx]
    lp["upper"][:] = hi[idx]
    sol = solve(LinearProgram(**lp), solver)
    good = sol.status == STATUS_OPTIMAL
    tau = sol.x[good]
    # LP solvers meet S tau = w only to their feasibility tolerance; the minimum-norm correction
    # S^+ (w - S tau) restores it to rounding and moves the tensions by as little as possible.
    j = idx[good]
    tau = tau + np.einsum("bmn,bn->bm", dec.pinv[j], w[j] - np.einsum("bnm,bm->bn", dec.S[j], tau))
    tension[j] = tau
    ok[j] = True
    return tension, ok


def _null_space_bounds(null, tau_p, lo, hi):
    """Rows ``N g <= hi - tau_p`` and ``-N g <= tau_p - lo``.

    An infinite limit is no constraint: its row becomes ``0 <= 0`` (LP codes reject infinite
    right-hand sides, and the batch needs the same number of rows in every LP). ``g`` itself is
    free: with finite limits the rows bound it already (``|g| = |N g|``, orthonormal columns).
    """
    A_ub = np.concatenate([null, -null], axis=1)
    b_ub = np.concatenate([hi - tau_p, tau_p - lo], axis=1)
    free = ~np.isfinite(b_ub)
    A_ub = np.where(free[:, :, None], 0.0, A_ub)
    b_ub = np.where(free, 0.0, b_ub)
    return A_ub, b_ub


# A warm-started vertex is accepted when every multiplier exceeds this fraction of |c|.
_VERTEX_DUAL_RTOL = 1e-9


def _vertex(A, b, c, active, tol):
    """The LP vertex ``A[active] g = b[active]`` of ``max c.g s.t. A g <= b`` (the LP layer's
    sense) if it is the unique optimum, else None.

    It is when ``g`` is feasible (within ``tol``) and the multipliers ``y`` of
    ``c = A[active]^T y`` are all strictly positive: then ``c.g' = y.A[active] g' <= c.g`` for
    every feasible ``g'``, with equality only at ``g`` (``A[active]`` square and regular).
    """
    AB = A[active]
    try:
        g = np.linalg.solve(AB, b[active])
        y = np.linalg.solve(AB.T, c)
    except np.linalg.LinAlgError:
        return None
    if not (np.all(np.isfinite(g)) and np.all(y > _VERTEX_DUAL_RTOL * max(np.linalg.norm(c), 1e-300))):
        return None
    if np.any(A @ g > b + tol):
        return None
    return g


def _active_rows(A, b, x, k):
    """The ``k`` rows of ``A x <= b`` with the smallest slack (rows that are not ``0 <= 0``)."""
    slack = np.where(np.any(A != 0.0, axis=1), b - A @ x, np.inf)
    return np.argsort(slack, kind="stable")[:k]


def thesis_method(dec: Decomposition, w, lo, hi, objective, solver, hint=None):
    r"""The thesis's method (sec. 3.5): ``tau = tau_p + N gamma`` with an LP over ``gamma``.

    ``tau_p = S^+ w``; the LP keeps ``lo - tau_p <= N gamma <= hi - tau_p``, where ``lo``/``hi``
    may already join the tension limits and the torque-derived bounds (see
    :func:`cdpr.tensions.inverse_dynamics`). The objective is the sum of the tensions,
    ``1^T tau_p + (N^T 1) . gamma``, which does not depend on the choice of basis (the thesis's
    ``{1..1} gamma`` does).

    Same arguments and returns as :func:`lp_method`. ``hint`` (a dict, one sample, default
    backend only) warm-starts a sequence of nearby LPs: it keeps the rows active at the last
    optimum (key ``'active'``), and when they still give the unique optimum (:func:`_vertex`) that
    vertex is the answer without an LP; otherwise the LP is solved and its active rows kept.
    """
    N, n, m = dec.S.shape
    k = m - n
    tension = np.full((N, m), np.nan)
    ok = np.zeros(N, dtype=bool)
    idx = np.flatnonzero(dec.usable)
    if idx.size == 0:
        return tension, ok
    tau_p = np.einsum("bmn,bn->bm", dec.pinv[idx], w[idx])
    if k == 0:
        # fully actuated: the particular solution is the only one
        tol = tolerance(lo[idx], hi[idx], tau_p)
        good = within(tau_p, lo[idx], hi[idx], tol)
        tension[idx[good]] = tau_p[good]
        ok[idx[good]] = True
        return tension, ok
    null = dec.null[idx]
    A_ub, b_ub = _null_space_bounds(null, tau_p, lo[idx], hi[idx])
    c = _sign(objective) * null.sum(axis=1)
    warm = hint is not None and N == 1 and idx.size == 1 and solver is None
    if warm and hint.get("active") is not None:
        # feasible to 1e-12 of the magnitudes: a vertex beyond that is another one's neighbour
        g = _vertex(A_ub[0], b_ub[0], c[0], hint["active"], 1e-3 * tolerance(lo[idx], hi[idx], tau_p))
        if g is not None:
            tension[idx[0]] = tau_p[0] + null[0] @ g
            ok[idx[0]] = True
            return tension, ok
    lp = _empty_lp(idx.size, k, 0, 2 * m)
    lp["c"][:] = c
    lp["A_ub"][:] = A_ub
    lp["b_ub"][:] = b_ub
    sol = solve(LinearProgram(**lp), solver)
    good = sol.status == STATUS_OPTIMAL
    if warm:
        hint["active"] = _active_rows(A_ub[0], b_ub[0], sol.x[0], k) if good[0] else None
    tension[idx[good]] = tau_p[good] + np.einsum("bmk,bk->bm", null[good], sol.x[good])
    ok[idx[good]] = True
    return tension, ok


# ------------------------------------------------------------------------ Williams & Gallina
def positive_null_vectors(dec: Decomposition, solver=None):
    """The most positive unit-sum null-space vector of each ``S`` (an LP batch).

    Solves ``max t  s.t.  S h = 0, sum(h) = 1, h_i >= t, h >= 0`` and projects ``h`` onto the
    null space so that ``S h = 0`` holds to rounding.

    Returns
    -------
    h : ndarray, shape (N, m)
        NaN where ``S`` has no strictly positive null vector (no wrench closure).
    found : ndarray of bool, shape (N,)
    """
    N, n, m = dec.S.shape
    h = np.full((N, m), np.nan)
    found = np.zeros(N, dtype=bool)
    idx = np.flatnonzero(dec.usable)
    if idx.size == 0 or m == n:
        return h, found
    lp = _empty_lp(idx.size, m + 1, n + 1, m)
    lp["c"][:, m] = 1.0
    lp["A_eq"][:, :n, :m] = dec.S[idx]
    lp["A_eq"][:, n, :m] = 1.0
    lp["b_eq"][:, n] = 1.0
    lp["A_ub"][:, :, :m] = -np.eye(m)
    lp["A_ub"][:, :, m] = 1.0
    lp["lower"][:] = np.r_[np.zeros(m), -1.0]
    lp["upper"][:] = 1.0
    sol = solve(LinearProgram(**lp), solver)
    good = sol.status == STATUS_OPTIMAL
    x = sol.x[good, :m]
    Nb = dec.null[idx[good]]
    x = np.einsum("bmk,bk->bm", Nb, np.einsum("bmk,bm->bk", Nb, x))
    positive = x.min(axis=1) > _POSITIVE_RTOL * np.abs(x).max(axis=1)
    j = idx[good][positive]
    h[j] = x[positive]
    found[j] = True
    return h, found


def pinv_method(dec: Decomposition, w, lo, hi, solver=None):
    """Williams & Gallina: ``tau = S^+ w + t h`` with ``h`` a strictly positive null vector.

    ``t`` is the smallest multiple that brings every tension to ``>= lo``,
    ``t = max_i (lo_i - tau_p,i) / h_i`` (negative when ``tau_p`` is already above the limits,
    which lowers the tensions until one reaches its minimum). Infeasible when no positive null
    vector exists or a tension then exceeds ``hi``.

    Same arguments and returns as :func:`lp_method` (no objective: the method has none).
    """
    N, n, m = dec.S.shape
    tension = np.full((N, m), np.nan)
    ok = np.zeros(N, dtype=bool)
    h, found = positive_null_vectors(dec, solver)
    idx = np.flatnonzero(found)
    if idx.size == 0:
        return tension, ok
    tau_p = np.einsum("bmn,bn->bm", dec.pinv[idx], w[idx])
    t = np.max((lo[idx] - tau_p) / h[idx], axis=1)
    tau = tau_p + t[:, None] * h[idx]
    good = within(tau, lo[idx], hi[idx], tolerance(lo[idx], hi[idx], tau))
    tension[idx[good]] = tau[good]
    ok[idx[good]] = True
    return tension, ok


# ------------------------------------------------------------------------------ minimum norm
def least_distance(G: np.ndarray, h: np.ndarray):
    r"""Least-distance programming: ``min |x|  s.t.  G x >= h`` (Lawson & Hanson, ch. 23).

    Solved exactly through the non-negative least-squares problem
    ``min |E u - f|, u >= 0`` with ``E = [G^T; h^T]``, ``f = (0, .., 0, 1)``: the constraints are
    inconsistent when the residual ``r = E u - f`` vanishes, otherwise ``x = -r[:k] / r[k]``.

    Parameters
    ----------
    G : ndarray, shape (q, k)
    h : ndarray, shape (q,)

    Returns
    -------
    x : ndarray, shape (k,) or None
        The minimiser; None when the constraints are inconsistent.
    """
    from scipy.optimize import nnls  # here, not at import: the command line's parser loads this module

    q, k = G.shape
    E = np.vstack([G.T, h[None, :]])
    f = np.zeros(k + 1)
    f[k] = 1.0
    u, _ = nnls(E, f, maxiter=50 * (q + k + 1))
    r = E @ u - f
    # |r|^2 = -r[k] = 1 / (1 + |x|^2); with h scaled to O(1) a consistent system has |r| far
    # from zero unless |x| is huge, which the caller's check of G x >= h then catches.
    if -r[k] <= 1e-14:
        return None
    return -r[:k] / r[k]


def qp_method(dec: Decomposition, w, lo, hi):
    r"""Minimum 2-norm tensions within limits, exactly: an LDP over the null-space coordinates.

    With ``tau = tau_p + N g`` and ``tau_p`` orthogonal to the null space,
    ``|tau|^2 = |tau_p|^2 + |g|^2``, so the QP is ``min |g|  s.t.  lo - tau_p <= N g <= hi - tau_p``,
    solved by :func:`least_distance` (finite active-set NNLS, no tolerance-driven iteration).

    Same arguments and returns as :func:`lp_method` (no objective, no LP).
    """
    N, n, m = dec.S.shape
    k = m - n
    tension = np.full((N, m), np.nan)
    ok = np.zeros(N, dtype=bool)
    for b in np.flatnonzero(dec.usable):
        tau_p = dec.pinv[b] @ w[b]
        tol = tolerance(lo[b], hi[b], tau_p)
        if k == 0:
            tau = tau_p
        else:
            Nb = dec.null[b]
            G = np.vstack([Nb, -Nb])
            rhs = np.concatenate([lo[b] - tau_p, tau_p - hi[b]])
            finite = np.isfinite(rhs)  # an infinite upper limit is no constraint
            scale = max(float(np.max(np.abs(rhs[finite]), initial=0.0)), 1e-300)
            g = least_distance(G[finite], rhs[finite] / scale)
            if g is None:
                continue
            tau = tau_p + Nb @ (g * scale)
        if within(tau[None], lo[b][None], hi[b][None], tol)[0]:
            tension[b] = tau
            ok[b] = True
    return tension, ok


# ------------------------------------------------------------------------------ closed form
def closed_form_method(dec: Decomposition, w, lo, hi):
    r"""Pott's closed form (2009): ``tau = tau_m + S^+ (w - S tau_m)``, ``tau_m = (lo + hi) / 2``.

    The solution of ``S tau = w`` nearest (2-norm) to the middle of the limits; infeasible when it
    leaves them. Same arguments and returns as :func:`lp_method`.
    """
    N, n, m = dec.S.shape
    tension = np.full((N, m), np.nan)
    ok = np.zeros(N, dtype=bool)
    idx = np.flatnonzero(dec.usable)
    if idx.size == 0:
        return tension, ok
    tm = 0.5 * (lo[idx] + hi[idx])
    resid = w[idx] - np.einsum("bnm,bm->bn", dec.S[idx], tm)
    tau = tm + np.einsum("bmn,bn->bm", dec.pinv[idx], resid)
    good = within(tau, lo[idx], hi[idx], tolerance(lo[idx], hi[idx], tau)) & np.all(np.isfinite(tau), axis=1)
    tension[idx[good]] = tau[good]
    ok[idx[good]] = True
    return tension, ok


def improved_closed_form_method(dec: Decomposition, w, lo, hi):
    r"""Pott's improved closed form (2013).

    Apply the closed form to the free cables; while some tension leaves its limits, fix the most
    violating cable at the limit it crossed, move its contribution to the wrench and repeat with
    the others. Infeasible when fewer free cables than degrees of freedom remain or their
    structure matrix loses rank. Same arguments and returns as :func:`lp_method`.
    """
    N, n, m = dec.S.shape
    tension = np.full((N, m), np.nan)
    ok = np.zeros(N, dtype=bool)
    for b in np.flatnonzero(dec.usable):
        S, lob, hib = dec.S[b], lo[b], hi[b]
        if not np.all(lob <= hib) or not np.all(np.isfinite(lob + hib)):
            continue  # the middle of the range is undefined
        tol = tolerance(lob, hib)
        tau = 0.5 * (lob + hib)
        free = np.ones(m, dtype=bool)
        while True:
            if free.sum() < n:
                break
            Sf = S[:, free]
            sv = np.linalg.svd(Sf, compute_uv=False)
            if sv[-1] < 1e-10 * sv[0]:
                break
            # wrench left for the free cables once the fixed ones pull at their limits
            wf = w[b] - S[:, ~free] @ tau[~free]
            tm = 0.5 * (lob[free] + hib[free])
            tau[free] = tm + np.linalg.pinv(Sf) @ (wf - Sf @ tm)
            viol = np.where(free, np.maximum(lob - tau, tau - hib), -np.inf)
            i = int(np.argmax(viol))
            if viol[i] <= tol:
                tension[b] = tau
                ok[b] = True
                break
            tau[i] = lob[i] if tau[i] < lob[i] else hib[i]
            free[i] = False
    return tension, ok
