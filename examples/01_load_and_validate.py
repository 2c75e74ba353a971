"""Load robots, check them, change a parameter, draw one.

The embedded robot is the thesis's case study (chapter 4); a robot is otherwise a YAML file
anywhere on disk (``examples/robots/spatial_8_cables.yaml``). Figures go to the folder given as
the first argument, or ``$CDPR_EXAMPLES_OUT``, or a fresh temporary folder.

    MPLBACKEND=Agg python examples/01_load_and_validate.py /tmp/out
"""

import os
import sys
import tempfile
from pathlib import Path

import numpy as np

import cdpr
from cdpr.kinematics import classify, default_pose, structure_matrix

OUT = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("CDPR_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="cdpr-"))
OUT.mkdir(parents=True, exist_ok=True)
HERE = Path(__file__).resolve().parent

# the thesis robot, embedded in the package
robot = cdpr.load_robot()
print(robot)
print("cables:", robot.cable_names, " anchors [m]:", robot.anchors.tolist())
print(f"mass {robot.mass} kg, drum radius {robot.drum_radius[0]} m, tension {robot.tension_min[0]}..{robot.tension_max[0]} N, "
      f"torque limit {robot.torque_max[0]} N m")

centre = 0.5 * (robot.frame_min + robot.frame_max)
cls = classify(robot, default_pose(robot, centre))
print("classification at the frame centre:", cls)
print("structure matrix S at (1.5, 4) m:\n", np.round(structure_matrix(robot, default_pose(robot, [1.5, 4.0])), 4))

# change parameters: on load (the same syntax as `cdpr ... --set`) or on the immutable Robot
heavy = cdpr.load_robot(None, ["platform.mass=0.2", "cables.*.torque_max=0.5"])
lighter = robot.replace(mass=0.05)
print(f"overrides: mass {heavy.mass} kg, torque limit {heavy.torque_max.tolist()} N m; replace(): {lighter.mass} kg")

# bad input raises RobotError naming the field and its unit
try:
    cdpr.load_robot(None, ["platform.mass=-1"])
except cdpr.RobotError as exc:
    print("refused:", exc)

# a spatial robot from a file
spatial = cdpr.load_robot(HERE / "robots" / "spatial_8_cables.yaml")
print(spatial, "wrench closure at the centre:",
      classify(spatial, default_pose(spatial, 0.5 * (spatial.frame_min + spatial.frame_max))).wrench_closure)

import matplotlib.pyplot as plt  # noqa: E402  (only the figures need it; headless, Agg is chosen)

from cdpr.plotting import plot_robot  # noqa: E402
from cdpr.trajectory import StraightPath  # noqa: E402

ax = plot_robot(robot, path=StraightPath([1.5, 4.0], [4.0, 1.0]))
ax.figure.savefig(OUT / "01_robot.png")
ax = plot_robot(spatial)
ax.figure.savefig(OUT / "01_spatial_robot.png")
plt.close("all")
print("figures in", OUT)
