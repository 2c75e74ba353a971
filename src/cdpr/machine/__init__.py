"""The machine layer: the physics of the machine (the cable paths from the winches over the pulleys
to the platform, the structure matrix, the body terms, the drive train) computed once for a batch
of poses, with every analysis as its client.

Its first building block is :mod:`cdpr.machine.pulley`, the geometry of a swivelling pulley at a
cable exit over batches of attachment points (numpy only). The analyses do not use it yet: the
robot file has no pulley keys until the integration, so that no analysis silently ignores a
pulley (docs/theory/pulleys.md).

``import cdpr.machine`` loads numpy only.
"""

from .pulley import (
    PULLEY_STATUSES,
    PulleyGeometry,
    cable_rates,
    length_gradients,
    pulley_geometry,
    unit_vector_jacobians,
)

__all__ = [
    "PULLEY_STATUSES",
    "PulleyGeometry",
    "cable_rates",
    "length_gradients",
    "pulley_geometry",
    "unit_vector_jacobians",
]
