"""A rigid platform that turns while it moves, and a path with a corner where it must stop.

A planar bar on 4 crossed cables (examples/robots/planar_rigid_4.yaml), in a vertical frame:

1. along a line while its angle goes from -0.4 to 0.5 rad (``cdpr.paths.Line`` with two end
   orientations), a poly5 law: inverse dynamics gives tensions and torques, the forward
   simulation of those torques follows the pose (position and angle);
2. along a polyline with a sharp corner and one orientation per point: the motion must stop at
   the corner, so the law is one poly5 per stop-to-stop piece (``make_path_law``), with the total
   duration split for one peak path acceleration on both pieces. Open loop, the angle error of
   this longer run grows exponentially (the script measures the rate).

    MPLBACKEND=Agg python examples/10_rotating_platform.py /tmp/out
"""

import os
import sys
import tempfile
from pathlib import Path

import numpy as np

import cdpr
from cdpr.paths import Line, Polyline
from cdpr.simulation import verify_law
from cdpr.trajectory import make_path_law

OUT = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("CDPR_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="cdpr-"))
OUT.mkdir(parents=True, exist_ok=True)
SOLVER = os.environ.get("CDPR_SOLVER")
HERE = Path(__file__).resolve().parent

robot = cdpr.load_robot(HERE / "robots" / "planar_rigid_4.yaml")
print(robot)

# 1. turning while moving along a line
line = Line([1.4, 1.6], [2.6, 2.4], orientations=[-0.4, 0.5])
law = make_path_law("poly5", line, duration=1.2)
ver = verify_law(robot, line, law, samples=61, solver=SOLVER)
turned = ver.obtained_orientation[-1, 0] - ver.obtained_orientation[0, 0]
print(f"line {line.length:.4f} m, turning {turned:.6f} rad in {law.duration} s: {ver.status}")
print(f"  largest errors: position {ver.max_position_error:.2e} m, angle {ver.max_orientation_error:.2e} rad")
print(f"  tensions {ver.min_tension:.3f} .. {ver.max_tension:.3f} N (limits {robot.tension_min.min():g} .. "
      f"{robot.tension_max.max():g} N), largest |torque| / limit {ver.max_torque_ratio:.3f}, "
      f"within the limits: {ver.within_limits}")
assert ver.status == "ok" and ver.within_limits
assert ver.max_position_error < 1e-6 and ver.max_orientation_error < 1e-6

# 2. a corner: stop there, one poly5 per piece
corner = Polyline([[1.4, 1.6], [2.0, 2.4], [2.6, 1.8]], orientations=[-0.4, 0.1, 0.5])
law2 = make_path_law("poly5", corner, duration=2.0)
print(f"polyline with a corner at s = {corner.stops[1]:.4f} m: pieces of "
      f"{', '.join(f'{p.duration:.4f} s' for p in law2.pieces)} (peak path accelerations "
      f"{', '.join(f'{p.peak_accel:.4f}' for p in law2.pieces)} m/s^2)")
s_stop, v_stop, _ = law2.evaluate(law2.starts[1])
print(f"  at t = {law2.starts[1]:.4f} s: s = {s_stop:.4f} m, path speed {v_stop:.1e} m/s (at rest at the corner)")
ver2 = verify_law(robot, corner, law2, samples=81, solver=SOLVER)
print(f"  simulated: {ver2.status}; position error {ver2.max_position_error:.2e} m, angle error "
      f"{ver2.max_orientation_error:.2e} rad, within the limits: {ver2.within_limits}")
assert ver2.status == "ok" and ver2.within_limits and ver2.max_position_error < 1e-6
# open loop, nothing corrects an error: the angle error grows exponentially from the integrator's
# 1e-12 (the torques of a min-sum distribution leave the bar's rotation unstable), so it is the
# length of the run, not the accuracy, that sets the 1e-6 rad at the end of this 2 s motion
err = np.abs(ver2.obtained_orientation[:, 0] - ver2.desired_orientation[:, 0])
late = ver2.time >= 0.5
rate = np.polyfit(ver2.time[late], np.log(err[late]), 1)[0]
print(f"  the angle error grows like exp({rate:.2f} t): {err[np.searchsorted(ver2.time, 1.0)]:.1e} rad at 1 s, "
      f"{err[-1]:.1e} rad at {ver2.time[-1]:g} s")
assert ver2.max_orientation_error < 1e-5

import matplotlib.pyplot as plt  # noqa: E402

from cdpr.plotting import plot_tracking  # noqa: E402

# the bar drawn every few samples along both motions, and its angle desired against obtained
bar = np.array([[-0.2, 0.0], [0.2, 0.0]])
fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 4.4))
for v, colour, name in ((ver, "C0", "line"), (ver2, "C1", "corner")):
    ax.plot(*v.desired_position.T, "k--", lw=0.8)
    ax.plot(*v.obtained_position.T, color=colour, lw=1.4, label=f"{name}: obtained")
    for k in range(0, len(v.time), 10):
        phi = v.obtained_orientation[k, 0]
        R = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
        ends = v.obtained_position[k] + bar @ R.T
        ax.plot(*ends.T, color=colour, lw=3, alpha=0.6)
    ax2.plot(v.time, v.desired_orientation[:, 0], "k--", lw=0.8)
    ax2.plot(v.time, v.obtained_orientation[:, 0], color=colour, lw=1.4, label=f"{name}: obtained")
ax.set_xlim(1.1, 2.9)
ax.set_ylim(1.3, 2.7)
ax.set_aspect("equal")
ax.set_xlabel("$x$ [m]")
ax.set_ylabel("$y$ [m]")
ax.set_title("platform along the paths (dashed: desired)")
ax.legend(fontsize=7)
ax2.set_xlabel("time [s]")
ax2.set_ylabel("platform angle [rad]")
ax2.set_title("angle: desired (dashed) and obtained")
ax2.legend(fontsize=7)
fig.tight_layout()
fig.savefig(OUT / "10_rotating_platform.png")
plot_tracking(ver, which="tension", robot=robot).savefig(OUT / "10_line_tensions.png")
plot_tracking(ver2, which="speed").savefig(OUT / "10_corner_speed.png")
plt.close("all")
print("figures in", OUT)
