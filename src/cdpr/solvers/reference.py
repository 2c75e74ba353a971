"""Reference backend: HiGHS through :func:`scipy.optimize.linprog`, one call per LP."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from .problem import STATUS_ERROR, STATUS_INFEASIBLE, STATUS_OPTIMAL, STATUS_UNBOUNDED, LinearProgram, LPSolution

# Tight tolerances: results are compared across models and backends to 1e-9 relative.
_OPTIONS = {
    "primal_feasibility_tolerance": 1e-10,
    "dual_feasibility_tolerance": 1e-10,
    "presolve": True,
}


def solve_one(c, A_eq, b_eq, A_ub, b_ub, lower, upper):
    """One LP (maximisation); returns (status, x, objective).

    HiGHS's presolve can misreport a feasible LP as infeasible, or an unbounded one as
    "infeasible or unbounded" (HiGHS issues 1530, 2511; seen in the fast-vs-reference tests), so
    any answer other than optimal or unbounded is checked again with presolve off.
    """
    # a row with an infinite right-hand side (a limit that is absent: no torque limit) binds
    # nothing; linprog refuses it
    absent = np.isposinf(b_ub)
    if absent.any():
        A_ub, b_ub = A_ub[~absent], b_ub[~absent]
    status, x, obj = _solve_one(c, A_eq, b_eq, A_ub, b_ub, lower, upper, presolve=True)
    if status in (STATUS_INFEASIBLE, STATUS_ERROR):
        status, x, obj = _solve_one(c, A_eq, b_eq, A_ub, b_ub, lower, upper, presolve=False)
    return status, x, obj


def _solve_one(c, A_eq, b_eq, A_ub, b_ub, lower, upper, presolve):
    k = c.size
    # Column equilibration, x = y / scale: HiGHS's own scaling is not enough for the speed LPs,
    # whose v^2 column has coefficients of ~1e-5 (I dk/dx); there it stopped at a vertex with
    # v^2 = 8 m^2/s^2 instead of 651 (equality residual 6e-9, within its tolerances).
    cols = np.concatenate([np.abs(A_eq), np.abs(A_ub)], axis=0)
    scale = cols.max(axis=0) if cols.shape[0] else np.ones(k)
    scale = np.where(scale > 0, scale, 1.0)
    lo, hi = lower * scale, upper * scale
    bounds = [(None if not np.isfinite(a) else a, None if not np.isfinite(b) else b) for a, b in zip(lo, hi)]
    # the objective in units of its largest coefficient: the optimum is the same, and HiGHS fails
    # ("Not Set") on an objective of 3e8 (the squared speed of a robot in millimetres) that it
    # solves at 3e2
    cy = c / scale
    cmax = float(np.max(np.abs(cy))) if cy.size else 0.0
    if np.isfinite(cmax) and cmax > 0:
        cy = cy / cmax
    res = linprog(
        -cy,
        A_ub=A_ub / scale if A_ub.shape[0] else None,
        b_ub=b_ub if A_ub.shape[0] else None,
        A_eq=A_eq / scale if A_eq.shape[0] else None,
        b_eq=b_eq if A_eq.shape[0] else None,
        bounds=bounds,
        method="highs-ds",
        options={**_OPTIONS, "presolve": presolve},
    )
    if res.status == 0:
        x = polish_vertex(np.asarray(res.x, float) / scale, A_eq, b_eq, A_ub, b_ub, lower, upper)
        return STATUS_OPTIMAL, x, float(c @ x)
    if res.status == 2:
        return STATUS_INFEASIBLE, np.full(k, np.nan), np.nan
    if res.status == 3:
        return STATUS_UNBOUNDED, np.full(k, np.nan), np.inf
    return STATUS_ERROR, np.full(k, np.nan), np.nan


def polish_vertex(x, A_eq, b_eq, A_ub, b_ub, lower, upper, active_rtol=1e-7):
    """Move a simplex answer exactly onto the constraints it has active.

    HiGHS stops once its (scaled) feasibility tolerances hold, which can leave a vertex off by
    ~1e-8 where a constraint row has a small coefficient (the v^2 column of the speed LP, for
    one). The smallest correction that satisfies every active row exactly is a least-squares step;
    it is kept only if the result still satisfies every constraint (to 1e-12 relative).
    """
    k = x.size
    rows, rhs = [A_eq], [b_eq]
    scale_ub = np.abs(A_ub) @ np.abs(x) + np.abs(b_ub) + 1.0 if A_ub.shape[0] else np.zeros(0)
    if A_ub.shape[0]:
        act = np.abs(A_ub @ x - b_ub) <= active_rtol * scale_ub
        rows.append(A_ub[act])
        rhs.append(b_ub[act])
    eye = np.eye(k)
    for bound in (lower, upper):
        fin = np.isfinite(bound)
        at = fin & (np.abs(x - np.where(fin, bound, 0.0)) <= active_rtol * (np.abs(np.where(fin, bound, 0.0)) + 1.0))
        rows.append(eye[at])
        rhs.append(bound[at])
    A = np.vstack(rows)
    b = np.concatenate(rhs)
    if A.shape[0] == 0:
        return x
    step, *_ = np.linalg.lstsq(A, b - A @ x, rcond=None)
    y = x + step
    tol = 1e-12
    if A_eq.shape[0] and np.any(np.abs(A_eq @ y - b_eq) > tol * (np.abs(A_eq) @ np.abs(y) + np.abs(b_eq) + 1.0)):
        return x
    if A_ub.shape[0] and np.any(A_ub @ y - b_ub > tol * (np.abs(A_ub) @ np.abs(y) + np.abs(b_ub) + 1.0)):
        return x
    with np.errstate(invalid="ignore"):
        if np.any(y < lower - tol * (np.abs(lower) + 1.0)) or np.any(y > upper + tol * (np.abs(upper) + 1.0)):
            return x
    return y


def solve_reference(lp: LinearProgram) -> LPSolution:
    B, k = lp.c.shape
    status = np.empty(B, dtype=int)
    x = np.full((B, k), np.nan)
    obj = np.full(B, np.nan)
    for b in range(B):
        status[b], x[b], obj[b] = solve_one(
            lp.c[b], lp.A_eq[b], lp.b_eq[b], lp.A_ub[b], lp.b_ub[b], lp.lower[b], lp.upper[b]
        )
    return LPSolution(status, x, obj)
