"""Forward dynamics (:mod:`.forward`) and the sec. 4.5 verification of a motion law (:mod:`.verification`)."""

from .forward import STATUSES, TORQUE_INPUTS, SimulationResult, simulate
from .verification import FeedForwardTorque, LawVerification, SplineTorque, verify_law

__all__ = [
    "simulate",
    "SimulationResult",
    "verify_law",
    "LawVerification",
    "FeedForwardTorque",
    "SplineTorque",
    "STATUSES",
    "TORQUE_INPUTS",
]
