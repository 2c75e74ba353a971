"""Performance indices: the thesis's guaranteed acceleration in a speed range on the full and the
simplified model (sec. 3.3-3.4) along any path, with the whole trade-off between acceleration and
speed range, the earlier maximum-force index (sec. 3.2), and the classical indices the thesis
recalls (sec. 2.5). Their constraints come from :mod:`cdpr.formulation`."""

from .guaranteed import (
    MODELS,
    GuaranteedAcceleration,
    Optimum,
    direction_frame,
    guaranteed_acceleration,
    index_along_path,
)
from .classical import KinematicIndices, kinematic_indices, tension_factor
from .max_force import MaxForce, max_force
from .motion import line_motion_constraints
from .simplified import LineModel, lagrange_residual, line_model
from .tradeoff import AccelerationTradeoff, acceleration_tradeoff

__all__ = [
    "MODELS",
    "GuaranteedAcceleration",
    "Optimum",
    "direction_frame",
    "guaranteed_acceleration",
    "index_along_path",
    "KinematicIndices",
    "kinematic_indices",
    "tension_factor",
    "MaxForce",
    "max_force",
    "line_motion_constraints",
    "LineModel",
    "lagrange_residual",
    "line_model",
    "AccelerationTradeoff",
    "acceleration_tradeoff",
]
