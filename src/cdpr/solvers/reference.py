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
    """One LP (maximisation); returns (status, x, objective)."""
    k = c.size
    bounds = [(None if not np.isfinite(lo) else lo, None if not np.isfinite(hi) else hi) for lo, hi in zip(lower, upper)]
    res = linprog(
        -c,
        A_ub=A_ub if A_ub.shape[0] else None,
        b_ub=b_ub if A_ub.shape[0] else None,
        A_eq=A_eq if A_eq.shape[0] else None,
        b_eq=b_eq if A_eq.shape[0] else None,
        bounds=bounds,
        method="highs-ds",
        options=_OPTIONS,
    )
    if res.status == 0:
        return STATUS_OPTIMAL, np.asarray(res.x, float), float(-res.fun)
    if res.status == 2:
        return STATUS_INFEASIBLE, np.full(k, np.nan), np.nan
    if res.status == 3:
        return STATUS_UNBOUNDED, np.full(k, np.nan), np.inf
    return STATUS_ERROR, np.full(k, np.nan), np.nan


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
