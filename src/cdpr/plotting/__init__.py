"""Figures of the library: the robot, the index along a path, laws, torques and tracking.

Every function takes ``ax=None`` (draws into a new pyplot figure when omitted) and returns the
Axes, or the Figure for a multi-panel plot. All of them draw in one style (:data:`STYLE`, applied
with ``matplotlib.rc_context`` around each call, never by changing matplotlib's global settings),
put units in brackets on every axis, draw the limits that apply (tension and torque limits,
``a_max`` / ``a_min``) and name the cables in the legends (``robot.cable_names``).

matplotlib is imported by this package only, and only when a function is called; without a
display (and without ``MPLBACKEND``) the Agg backend is selected.

==========================  ==================================================  ==============
function                    what                                                thesis figure
==========================  ==================================================  ==============
plot_robot                  frame, anchors, cables at a pose, path with arrow   12
plot_index                  a_max, a_min, speed ranges, tensions, torques       13-24
plot_index_difference       full minus simplified model                         25-28
plot_law                    motion law in time and along the path               29
plot_law_check              law against the index (accel / speed)               30-31
plot_torques                motor torques with +-torque_max                     32
plot_tracking               desired vs obtained, and their difference           34-39, 41-42
plot_path_obtained          path followed in the plane                          40
plot_workspace_map          an index over a grid of the workspace               (new)
plot_time_optimal           time-optimal motion: phase plane, time history      (new)
plot_acceleration_tradeoff  guaranteed acceleration against speed range         (new)
==========================  ==================================================  ==============
"""

from ._style import CABLE_COLOURS, STYLE, styled
from .index import (
    DIFFERENCE_QUANTITIES,
    INDEX_QUANTITIES,
    cable_alignments,
    cable_reversals,
    plot_index,
    plot_index_difference,
)
from .law import LAW_QUANTITIES, plot_law, plot_law_check, plot_torques
from .robot import plot_robot
from .tracking import TRACKING_QUANTITIES, plot_path_obtained, plot_tracking
from .time_optimal import TIME_OPTIMAL_VIEWS, plot_time_optimal
from .workspace import MAP_LABELS, plot_workspace_map
from .tradeoff import plot_acceleration_tradeoff

__all__ = [
    "STYLE",
    "CABLE_COLOURS",
    "styled",
    "plot_robot",
    "plot_index",
    "plot_index_difference",
    "plot_law",
    "plot_law_check",
    "plot_torques",
    "plot_tracking",
    "plot_path_obtained",
    "plot_workspace_map",
    "plot_time_optimal",
    "plot_acceleration_tradeoff",
    "TIME_OPTIMAL_VIEWS",
    "MAP_LABELS",
    "cable_reversals",
    "cable_alignments",
    "INDEX_QUANTITIES",
    "DIFFERENCE_QUANTITIES",
    "LAW_QUANTITIES",
    "TRACKING_QUANTITIES",
]
