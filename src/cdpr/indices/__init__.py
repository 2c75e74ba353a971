"""Performance indices: the thesis's guaranteed acceleration in a speed range on the full and the
simplified model (sec. 3.3-3.4) and the earlier maximum-force index (sec. 3.2)."""

from .guaranteed import (
    MODELS,
    GuaranteedAcceleration,
    Optimum,
    direction_frame,
    guaranteed_acceleration,
    index_along_path,
)
from .max_force import MaxForce, max_force
from .simplified import LineModel, lagrange_residual, line_model

__all__ = [
    "MODELS",
    "GuaranteedAcceleration",
    "Optimum",
    "direction_frame",
    "guaranteed_acceleration",
    "index_along_path",
    "MaxForce",
    "max_force",
    "LineModel",
    "lagrange_residual",
    "line_model",
]
