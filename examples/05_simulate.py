"""Forward simulation of the law's torques: does the robot follow it? (thesis figs 34-42).

``verify_law`` runs inverse dynamics (the thesis's method), feeds the torques open loop to the
full model (scipy ``solve_ivp``, which replaces the thesis's Simulink diagram, fig. 33) and
compares desired and obtained motion and tensions. ``simulate`` integrates any torque signal.

    MPLBACKEND=Agg python examples/05_simulate.py /tmp/out
"""

import os
import sys
import tempfile
from pathlib import Path

import numpy as np

import cdpr
from cdpr.simulation import simulate, verify_law
from cdpr.trajectory import StraightPath, make_law

OUT = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("CDPR_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="cdpr-"))
OUT.mkdir(parents=True, exist_ok=True)
SOLVER = os.environ.get("CDPR_SOLVER")

robot = cdpr.load_robot()
path = StraightPath([1.5, 4.0], [4.0, 1.0])
law = make_law("poly5", duration=1.54, length=path.length)

v = verify_law(robot, path, law, method="thesis", solver=SOLVER)
print(f"status {v.status}: {v.message}")
print(f"largest errors: position {v.max_position_error:.2e} m, speed {v.max_speed_error:.2e} m/s, "
      f"acceleration {v.max_accel_error:.2e} m/s^2, tension {v.max_tension_error:.2e} N")
print(f"tensions carried: {v.min_tension:.6f} .. {v.max_tension:.6f} N (limits {robot.tension_min[0]} .. "
      f"{robot.tension_max[0]} N)")

# any torque signal: equal torques hold the platform at the centre (0.3 N in every cable); then
# motor 1 reverses its torque over 0.5 s, the platform is pulled away and cable 1 goes slack
c_hold = robot.drum_radius * 0.3


def reversing(t):
    return c_hold * np.where(np.arange(robot.m) == 0, 1.0 - 4.0 * min(t, 0.5), 1.0)


sim = simulate(robot, [2.5, 2.5], [0.0, 0.0], reversing, (0.0, 1.0))
print(f"reversing motor 1: {sim.status} ({sim.message}); events: "
      f"{[(e['kind'], e['cable'], round(e['time'], 4)) for e in sim.events]}")

import matplotlib.pyplot as plt  # noqa: E402

from cdpr.plotting import plot_path_obtained, plot_tracking  # noqa: E402

plot_tracking(v, which="accel").savefig(OUT / "05_fig34_accel.png")
plot_tracking(v, which="accel", difference=True).savefig(OUT / "05_fig35_accel_difference.png")
plot_tracking(v, which="tension", robot=robot).savefig(OUT / "05_fig41_tensions.png")
plot_path_obtained(v, robot).figure.savefig(OUT / "05_fig40_path.png")
sim.plot().figure.savefig(OUT / "05_slack.png")
plt.close("all")
print("figures in", OUT)
