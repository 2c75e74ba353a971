"""Data types of the solver layer: a batch of small LPs and their solutions."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from .._repr import result_repr

STATUS_OPTIMAL = 0
STATUS_INFEASIBLE = 2
STATUS_UNBOUNDED = 3
STATUS_ERROR = 4
STATUS_NAMES = {
    STATUS_OPTIMAL: "optimal",
    STATUS_INFEASIBLE: "infeasible",
    STATUS_UNBOUNDED: "unbounded",
    STATUS_ERROR: "error",
}


@dataclass(frozen=True)
class LinearProgram:
    r"""A batch of ``B`` linear programs of equal size, all maximisations.

    Each one reads::

        maximise    c . x
        subject to  A_eq x = b_eq,   A_ub x <= b_ub,   lower <= x <= upper

    Attributes
    ----------
    c : ndarray, shape (B, k)
    A_eq : ndarray, shape (B, p, k)
    b_eq : ndarray, shape (B, p)
    A_ub : ndarray, shape (B, q, k)
    b_ub : ndarray, shape (B, q)
    lower, upper : ndarray, shape (B, k)
        Variable bounds; ``-inf`` / ``inf`` where a variable is free on that side.
    """

    c: np.ndarray
    A_eq: np.ndarray
    b_eq: np.ndarray
    A_ub: np.ndarray
    b_ub: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self):
        B, k = self.c.shape
        p = self.A_eq.shape[1]
        q = self.A_ub.shape[1]
        shapes = {
            "A_eq": (self.A_eq.shape, (B, p, k)),
            "b_eq": (self.b_eq.shape, (B, p)),
            "A_ub": (self.A_ub.shape, (B, q, k)),
            "b_ub": (self.b_ub.shape, (B, q)),
            "lower": (self.lower.shape, (B, k)),
            "upper": (self.upper.shape, (B, k)),
        }
        for name, (got, want) in shapes.items():
            if got != want:
                raise ValueError(f"LinearProgram.{name}: shape {got}, expected {want}")

    @property
    def batch(self) -> int:
        return self.c.shape[0]

    @property
    def size(self) -> int:
        """Number of variables per LP."""
        return self.c.shape[1]

    def __getitem__(self, idx) -> "LinearProgram":
        idx = np.atleast_1d(np.arange(self.batch)[idx])
        return LinearProgram(*(getattr(self, f)[idx] for f in ("c", "A_eq", "b_eq", "A_ub", "b_ub", "lower", "upper")))

    def residuals(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Largest equality error and largest inequality/bound violation per LP, shape (B,)."""
        eq = np.abs(np.einsum("bpk,bk->bp", self.A_eq, x) - self.b_eq)
        ub = np.einsum("bqk,bk->bq", self.A_ub, x) - self.b_ub
        viol = np.concatenate(
            [ub, self.lower - x, x - self.upper], axis=1
        )
        viol = np.where(np.isnan(viol), 0.0, viol)
        eqmax = eq.max(axis=1) if eq.shape[1] else np.zeros(self.batch)
        return eqmax, np.maximum(viol.max(axis=1), 0.0)


@dataclass(frozen=True)
class LPSolution:
    """Solutions of a :class:`LinearProgram` batch.

    Attributes
    ----------
    status : ndarray of int, shape (B,)
        0 optimal, 2 infeasible, 3 unbounded, 4 solver error.
    x : ndarray, shape (B, k)
        Optimal points (NaN where not optimal).
    objective : ndarray, shape (B,)
        Optimal values (NaN if infeasible, +inf if unbounded).
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    status: np.ndarray
    x: np.ndarray
    objective: np.ndarray

    @property
    def ok(self) -> np.ndarray:
        return self.status == STATUS_OPTIMAL

    def status_names(self) -> list[str]:
        return [STATUS_NAMES[int(s)] for s in self.status]
