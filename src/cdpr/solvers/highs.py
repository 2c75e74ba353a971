"""HiGHS used well: one ``highspy`` model per LP size, reused from LP to LP, only the data changed.

The reference backend (:mod:`cdpr.solvers.reference`) calls :func:`scipy.optimize.linprog` once
per LP, which re-validates the input, builds a new HiGHS model and throws it away every time:
about a millisecond of wrapper per LP, far more than HiGHS needs for an LP of a few variables.
Here the LPs of one size go through one ``highspy.Highs`` object: the model is built once, and
for each LP its costs, bounds, row bounds and matrix are replaced and HiGHS's dual simplex starts
from the previous LP's basis. The answers are those of the reference: the same solver, the same
tolerances, the same column equilibration and the same polishing of the vertex. It is the fast
reference path of the tests (the large randomized comparison of the fast backend) and the strong
anchor of the benchmarks; it needs the optional package ``highspy`` (the ``test`` extra),
imported when this module is.
"""

from __future__ import annotations

import numpy as np

from .problem import STATUS_ERROR, STATUS_INFEASIBLE, STATUS_OPTIMAL, STATUS_UNBOUNDED, LinearProgram, LPSolution
from .reference import polish_vertex

import highspy  # noqa: E402  (optional: the test extra)

_TOLERANCES = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}


def _model_status(h) -> int:
    ms = h.getModelStatus()
    M = highspy.HighsModelStatus
    if ms == M.kOptimal:
        return STATUS_OPTIMAL
    if ms == M.kInfeasible:
        return STATUS_INFEASIBLE
    if ms == M.kUnbounded:
        return STATUS_UNBOUNDED
    return STATUS_ERROR


class ReusedModel:
    """One HiGHS model for LPs of ``k`` variables, ``p`` equality and ``q`` inequality rows.

    :meth:`solve` replaces the model's data with one LP's and solves it, warm-started from the
    basis of the LP before. Presolve is off (it would discard that basis, and it is where HiGHS
    misreports feasible LPs as infeasible, HiGHS issues 1530 and 2511); an LP whose answer is
    neither optimal, infeasible nor unbounded is solved again from a cold start.
    """

    def __init__(self, k: int, p: int, q: int):
        self.k, self.p, self.q = k, p, q
        h = highspy.Highs()
        h.setOptionValue("output_flag", False)
        h.setOptionValue("solver", "simplex")
        h.setOptionValue("simplex_strategy", 1)  # dual simplex, as the reference's 'highs-ds'
        h.setOptionValue("presolve", "off")
        h.setOptionValue("threads", 1)
        for name, value in _TOLERANCES.items():
            h.setOptionValue(name, value)
        h.changeObjectiveSense(highspy.ObjSense.kMaximize)
        h.addVars(k, np.zeros(k), np.zeros(k))
        self.h = h
        self._cols = np.arange(k, dtype=np.int32)
        self._rows = np.arange(p + q, dtype=np.int32)
        self._row_lo = np.full(p + q, -highspy.kHighsInf)
        self._row_hi = np.empty(p + q)
        self._has_rows = False

    def solve(self, c, A_eq, b_eq, A_ub, b_ub, lower, upper):
        """One LP (maximisation), the reference's arguments; returns ``(status, x, objective)``."""
        h, k, p = self.h, self.k, self.p
        # The reference's column equilibration, x = y / scale (see reference._solve_one).
        A = np.concatenate([A_eq, A_ub], axis=0)
        scale = np.abs(A).max(axis=0) if A.shape[0] else np.ones(k)
        scale = np.where(scale > 0, scale, 1.0)
        A = A / scale
        inf = highspy.kHighsInf
        lo = np.where(np.isfinite(lower), lower * scale, -inf)
        hi = np.where(np.isfinite(upper), upper * scale, inf)
        h.changeColsCost(k, self._cols, c / scale)
        h.changeColsBounds(k, self._cols, lo, hi)
        nrow = self._rows.size
        if nrow:
            self._row_lo[:p] = b_eq
            self._row_hi[:p] = b_eq
            self._row_hi[p:] = b_ub
            if self._has_rows:
                h.deleteRows(nrow, self._rows)
            nz = A != 0.0
            starts = np.concatenate([[0], np.cumsum(nz.sum(axis=1))[:-1]]).astype(np.int32)
            index = np.nonzero(nz)[1].astype(np.int32)
            h.addRows(nrow, self._row_lo, self._row_hi, index.size, starts, index, A[nz])
            self._has_rows = True
        h.run()
        status = _model_status(h)
        if status == STATUS_ERROR:
            h.clearSolver()  # cold start
            h.run()
            status = _model_status(h)
        if status == STATUS_OPTIMAL:
            y = np.asarray(h.getSolution().col_value, float)
            x = polish_vertex(y / scale, A_eq, b_eq, A_ub, b_ub, lower, upper)
            return status, x, float(c @ x)
        if status == STATUS_UNBOUNDED:
            return status, np.full(k, np.nan), np.inf
        return status, np.full(k, np.nan), np.nan


#: One model per LP size, kept between calls: a caller solving one small LP at a time (the
#: time-optimal motion) reuses it too.
_MODELS: dict[tuple[int, int, int], ReusedModel] = {}


def solve_highs(lp: LinearProgram) -> LPSolution:
    """Solve a batch of LPs (maximisation) with HiGHS through one reused ``highspy`` model.

    Parameters
    ----------
    lp : LinearProgram
        ``B`` LPs of ``k`` variables.

    Returns
    -------
    LPSolution
        Status codes, shape (B,); optimal points, shape (B, k), NaN where not optimal; objective
        values, shape (B,), ``inf`` where unbounded. The reference's answers, LP by LP.
    """
    B, k = lp.c.shape
    shape = (k, lp.A_eq.shape[1], lp.A_ub.shape[1])
    model = _MODELS.get(shape)
    if model is None:
        model = _MODELS[shape] = ReusedModel(*shape)
    status = np.empty(B, dtype=int)
    x = np.full((B, k), np.nan)
    obj = np.full(B, np.nan)
    for b in range(B):
        status[b], x[b], obj[b] = model.solve(
            lp.c[b], lp.A_eq[b], lp.b_eq[b], lp.A_ub[b], lp.b_ub[b], lp.lower[b], lp.upper[b]
        )
    return LPSolution(status, x, obj)
