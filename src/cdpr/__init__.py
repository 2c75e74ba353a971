"""cdpr — performance of cable-driven parallel robots.

The guaranteed-acceleration-in-a-speed-range index of Bianconi (Padova, 2016) on the full and the
simplified model, the earlier max-force index, tension distribution, inverse and forward dynamics.
``import cdpr`` loads numpy and scipy only; plotting and the command line load when used.
"""

from .robot import Robot, RobotError

__version__ = "0.1.0"
__all__ = ["Robot", "RobotError", "__version__"]
