"""The solver layer: every linear program the library builds goes through :func:`solve`.

Formulations (indices, tension distribution) build a :class:`LinearProgram` batch, a stack of
small LPs of the same size, and never call an LP code directly. Backends are interchangeable:

* ``'reference'`` — HiGHS (dual simplex) through :func:`scipy.optimize.linprog`, one call per LP;
  the plain path the others are tested against.
* ``'fast'`` — batched exact solution in numpy (see :mod:`cdpr.solvers.fast`).
  Every LP it cannot decide (status ``error``: its own optimality check failed, or an
  infeasibility it could not prove) is solved again by the reference, here in :func:`solve`, so
  every client gets the same guarantee.
"""

from __future__ import annotations

from .problem import STATUS_INFEASIBLE, STATUS_OPTIMAL, STATUS_UNBOUNDED, STATUS_ERROR, LinearProgram, LPSolution

__all__ = [
    "LinearProgram",
    "LPSolution",
    "solve",
    "DEFAULT_SOLVER",
    "SOLVERS",
    "STATUS_OPTIMAL",
    "STATUS_INFEASIBLE",
    "STATUS_UNBOUNDED",
    "STATUS_ERROR",
    "with_fallback",
]

#: The batched exact backend, held to the reference on every status and to 1e-9 on the optimum
#: (tests/test_solvers.py, 10^5 random LPs and the LPs of random robots; BENCHMARKS.md).
DEFAULT_SOLVER = "fast"


#: Names accepted by ``solver=``.
SOLVERS = ("reference", "fast")


def solve(lp: LinearProgram, solver: str | None = None) -> LPSolution:
    """Solve a batch of LPs (maximisation) with the named backend.

    Parameters
    ----------
    lp : LinearProgram
    solver : {'reference', 'fast'}, optional
        Backend; :data:`DEFAULT_SOLVER` when omitted.

    Returns
    -------
    LPSolution
        Per-LP status codes, optimal points and objective values. Infeasible and unbounded
        problems are statuses, not exceptions.
    """
    solver = DEFAULT_SOLVER if solver is None else solver
    if solver == "reference":
        from .reference import solve_reference

        return solve_reference(lp)
    if solver == "fast":
        from .fast import solve_fast

        return with_fallback(lp, solve_fast(lp, fallback=False))
    raise ValueError(f"solver: unknown solver {solver!r}; expected one of {', '.join(SOLVERS)}")


def with_fallback(lp: LinearProgram, sol: LPSolution) -> LPSolution:
    """``sol`` with every LP of status ``error`` solved again by the reference backend (HiGHS).

    Parameters
    ----------
    lp : LinearProgram
        The batch ``sol`` solves.
    sol : LPSolution

    Returns
    -------
    LPSolution
        ``sol`` where it has an answer, the reference's answer elsewhere; objective values
        recomputed from ``x`` for the LPs replaced.
    """
    import numpy as np

    bad = np.flatnonzero(sol.status == STATUS_ERROR)
    if bad.size == 0:
        return sol
    from .reference import solve_reference

    ref = solve_reference(lp[bad])
    status, x, objective = sol.status.copy(), sol.x.copy(), sol.objective.copy()
    status[bad], x[bad], objective[bad] = ref.status, ref.x, ref.objective
    return LPSolution(status, x, objective)
