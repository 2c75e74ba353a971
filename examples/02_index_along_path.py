"""The maximum guaranteed acceleration in a speed range along a straight path (thesis sec. 3.4, 4.4).

Computed on the full and on the simplified model, which agree to rounding; the figures are the
thesis's figs 13, 15 and 25.

    MPLBACKEND=Agg python examples/02_index_along_path.py /tmp/out
"""

import os
import sys
import tempfile
from pathlib import Path

import numpy as np

import cdpr

OUT = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("CDPR_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="cdpr-"))
OUT.mkdir(parents=True, exist_ok=True)
SOLVER = os.environ.get("CDPR_SOLVER")  # None: the library's default LP backend

robot = cdpr.load_robot()
start, end = (1.5, 4.0), (4.0, 1.0)
full = cdpr.index_along_path(robot, start, end, 101, model="full", solver=SOLVER)
simplified = cdpr.index_along_path(robot, start, end, 101, model="simplified", solver=SOLVER)

print(f"path length {full.s[-1]:.4f} m, statuses: {sorted(set(full.status))}")
print(f"a_max: {np.min(full.accel_max):.4f} .. {np.max(full.accel_max):.4f} m/s^2")
print(f"a_min: {np.min(full.accel_min):.4f} .. {np.max(full.accel_min):.4f} m/s^2")
print(f"speed range of a_max: [0, {np.min(full.speed_max_accel):.3f} .. {np.max(full.speed_max_accel):.3f}] m/s")
print(f"full - simplified: {np.max(np.abs(full.accel_max - simplified.accel_max)):.2e} m/s^2, "
      f"{np.max(np.abs(full.speed_max_accel - simplified.speed_max_accel)):.2e} m/s")
i = 0
print("limits active at the start for a_max:", full.accel.active_names(i, robot.cable_names))
print("limits active at the upper end of its speed range:", full.accel_speed.active_names(i, robot.cable_names))

# one point, any direction
one = cdpr.guaranteed_acceleration(robot, [2.5, 2.5], [1.0, 0.0], solver=SOLVER)
print(f"at the centre along +x: a_max = {one.accel_max[0]:.4f} m/s^2 for speeds up to {one.speed_max_accel[0]:.3f} m/s")

import matplotlib.pyplot as plt  # noqa: E402

from cdpr.plotting import plot_index, plot_index_difference  # noqa: E402

for which, name in (("accel", "fig13_accel_max"), ("speed_accel", "fig15_speed_accel"), ("tension_accel", "fig14_tension")):
    ax = full.plot(which=which)  # the result knows how to show itself
    ax.figure.savefig(OUT / f"02_{name}.png")
ax = plot_index_difference(full, simplified, which="accel")
ax.figure.savefig(OUT / "02_fig25_difference.png")
fig, axes = plt.subplots(1, 2, figsize=(9, 3.5), layout="constrained")
plot_index(full, ax=axes[0], which="accel")
plot_index(full, ax=axes[1], which="decel")
fig.savefig(OUT / "02_accel_decel.png")
plt.close("all")
print("figures in", OUT)
