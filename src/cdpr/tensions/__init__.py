r"""Tension distribution and inverse dynamics (thesis sec. 3.5).

Given the wrench the cables must apply, :func:`distribute_tensions` finds cable tensions within
their limits by one of several methods (:data:`TENSION_METHODS`): LP on the sum of tensions,
Williams & Gallina's pseudoinverse plus positive null-space part, the thesis's null-space LP,
the exact minimum-norm QP, and Pott's closed-form and improved closed-form. Given a motion,
:func:`inverse_dynamics` computes the required wrench, the tensions and the motor torques from
the drum equation; the thesis's method there also respects the motor torque limits, corrected for
drum inertia. Infeasible requests are reported per sample in a status array, never raised.

Layout: :mod:`._core` (inputs, decomposition of ``S``, statuses), :mod:`.methods` (the
algorithms on stacks of samples), :mod:`.distribution` (the public tension entry point),
:mod:`.inverse` (inverse dynamics).
"""

from .distribution import TENSION_METHODS, TensionResult, distribute_tensions
from .inverse import InverseDynamicsResult, friction_torques, inverse_dynamics, torque_tension_bounds

__all__ = [
    "distribute_tensions",
    "inverse_dynamics",
    "torque_tension_bounds",
    "friction_torques",
    "TensionResult",
    "InverseDynamicsResult",
    "TENSION_METHODS",
]
