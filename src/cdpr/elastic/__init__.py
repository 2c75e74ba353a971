"""Elastic and heavy cables: platform stiffness, natural frequencies, cable sag, elastic simulation."""

from .sag import CableSag, cable_sag, catenary_end, solve_catenary
from .stiffness import (
    Modes,
    drum_coupled_stiffness,
    elastic_tensions,
    elastic_wrench,
    natural_frequencies,
    platform_stiffness,
    stiffness_matrix,
    unstretched_lengths,
)

__all__ = [
    "CableSag",
    "cable_sag",
    "catenary_end",
    "solve_catenary",
    "Modes",
    "drum_coupled_stiffness",
    "elastic_tensions",
    "elastic_wrench",
    "natural_frequencies",
    "platform_stiffness",
    "stiffness_matrix",
    "unstretched_lengths",
]
