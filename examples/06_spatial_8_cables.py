"""A spatial robot: 8 cables, a rigid platform in 6 DOF, gravity (examples/robots/spatial_8_cables.yaml).

The index at the frame centre in several directions (the platform translates without rotating),
then along a straight path through the centre, with its tensions and motor torques.

    MPLBACKEND=Agg python examples/06_spatial_8_cables.py /tmp/out
"""

import os
import sys
import tempfile
from pathlib import Path

import numpy as np

import cdpr
from cdpr.kinematics import classify, default_pose

OUT = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("CDPR_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="cdpr-"))
OUT.mkdir(parents=True, exist_ok=True)
SOLVER = os.environ.get("CDPR_SOLVER")
HERE = Path(__file__).resolve().parent

robot = cdpr.load_robot(HERE / "robots" / "spatial_8_cables.yaml")
centre = 0.5 * (robot.frame_min + robot.frame_max)
print(robot, "|", classify(robot, default_pose(robot, centre)))

directions = {"+x": [1, 0, 0], "+y": [0, 1, 0], "+z (up)": [0, 0, 1], "-z (down)": [0, 0, -1], "diagonal": [1, 1, 1]}
for name, d in directions.items():
    r = cdpr.guaranteed_acceleration(robot, centre, d, solver=SOLVER)
    assert r.status[0] == "ok", (name, r.status[0])
    print(f"{name:>10}: a_max {r.accel_max[0]:7.3f} m/s^2 up to {r.speed_max_accel[0]:6.3f} m/s, "
          f"a_min {r.accel_min[0]:8.3f} m/s^2 up to {r.speed_max_decel[0]:6.3f} m/s  "
          f"[{', '.join(r.accel.active_names(0, robot.cable_names))}]")

# the earlier max-force index ignores the drums: here the torque limits bind, so it is larger
mf = cdpr.max_force(robot, centre, [1, 0, 0], solver=SOLVER)
r = cdpr.guaranteed_acceleration(robot, centre, [1, 0, 0], solver=SOLVER)
print(f"along +x at the centre: max-force index {mf.acceleration[0]:.3f} m/s^2, guaranteed (with drum inertia) "
      f"{r.accel_max[0]:.3f} m/s^2")

res = cdpr.index_along_path(robot, [-1.2, -0.6, 0.7], [1.2, 0.6, 1.3], 41, solver=SOLVER)
print(f"along the path: statuses {sorted(set(res.status))}, a_max {np.nanmin(res.accel_max):.3f} .. "
      f"{np.nanmax(res.accel_max):.3f} m/s^2")

import matplotlib.pyplot as plt  # noqa: E402

from cdpr.plotting import plot_index, plot_robot  # noqa: E402
from cdpr.trajectory import StraightPath  # noqa: E402

ax = plot_robot(robot, path=StraightPath([-1.2, -0.6, 0.7], [1.2, 0.6, 1.3]))
ax.figure.savefig(OUT / "06_spatial_robot.png")
fig, axes = plt.subplots(2, 2, figsize=(10, 7), layout="constrained")
for a, which in zip(axes.flat, ("accel", "speed_accel", "tension_accel", "torque_accel")):
    plot_index(res, ax=a, which=which)
fig.savefig(OUT / "06_spatial_index.png")
plt.close("all")
print("figures in", OUT)
