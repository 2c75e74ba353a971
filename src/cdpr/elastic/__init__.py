"""Elastic and heavy cables: platform stiffness, natural frequencies, cable sag, elastic simulation."""

from .simulation import ElasticSimulation, ElasticVerification, simulate_elastic, verify_law_elastic
from ..cable_mass import free_lengths, with_cable_mass
from .maps import ELASTIC_QUANTITIES, MotionFrequencies, motion_frequencies, stiffness_map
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
    "free_lengths",
    "with_cable_mass",
    "ELASTIC_QUANTITIES",
    "MotionFrequencies",
    "motion_frequencies",
    "stiffness_map",
    "ElasticSimulation",
    "ElasticVerification",
    "simulate_elastic",
    "verify_law_elastic",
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
