"""Workspace maps of the guaranteed acceleration on the embedded thesis robot.

One direction (the thesis path's, from (1.5, 4) to (4, 1) m): a_max and the upper end of its speed
range over a 60 x 60 grid. Then the worst case over 16 directions: where in the frame can the
robot guarantee 2 m/s^2 whichever way it moves?

    MPLBACKEND=Agg python examples/07_workspace_map.py /tmp/out
"""

import os
import sys
import tempfile
from pathlib import Path

import numpy as np

import cdpr

OUT = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("CDPR_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="cdpr-"))
OUT.mkdir(parents=True, exist_ok=True)
SOLVER = os.environ.get("CDPR_SOLVER")

robot = cdpr.load_robot()
d = np.subtract((4.0, 1.0), (1.5, 4.0))
one = cdpr.workspace_map(robot, d, resolution=60, solver=SOLVER)
a = one.grid("accel_max")
print(f"direction {np.round(one.direction, 4)}: a_max from {np.nanmin(a):.3f} to {np.nanmax(a):.3f} m/s^2 "
      f"over {a.size} cells ({one.compute_seconds:.2f} s); a_max >= 2 m/s^2 on "
      f"{100 * one.share_at_least('accel_max', 2.0):.1f} % of the frame")

# the map's cells are the index at their centres: check one against a direct call
r, c = 17, 41
direct = cdpr.guaranteed_acceleration(robot, [one.x[c], one.y[r]], d, solver=SOLVER)
assert abs(direct.accel_max[0] - a[r, c]) <= 1e-9 * abs(a[r, c])

worst = cdpr.workspace_map(robot, directions=16, resolution=60, solver=SOLVER)
print(f"worst of 16 directions: a value on {100 * np.mean(worst.valid):.1f} % of the cells, "
      f"2 m/s^2 guaranteed in every direction on {100 * worst.share_at_least('accel_worst', 2.0):.1f} %")

import matplotlib.pyplot as plt  # noqa: E402

for name, wmap, quantity in (("map_accel_max", one, "accel_max"), ("map_speed_max_accel", one, "speed_max_accel"),
                             ("map_accel_worst", worst, "accel_worst")):
    ax = wmap.plot(quantity)
    ax.figure.savefig(OUT / f"{name}.png")
    plt.close(ax.figure)
print(f"figures in {OUT}")
