"""The fastest rest-to-rest motion along the thesis path, against the thesis's poly5 law.

Time-optimal motion by reachability analysis on the index's constraints (cdpr.time_optimal), its
phase plane, the shortest poly5 law (exact rule) for comparison, and the forward simulation of the
motion's inverse-dynamics torques. Then the same with slower motors (speed limit 20 rad/s).

    MPLBACKEND=Agg python examples/08_time_optimal.py /tmp/out
"""

import os
import sys
import tempfile
from pathlib import Path

import numpy as np

import cdpr
from cdpr.law_check import check_law
from cdpr.simulation import verify_law
from cdpr.time_optimal import time_optimal_motion
from cdpr.trajectory import StraightPath, make_law

OUT = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("CDPR_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="cdpr-"))
OUT.mkdir(parents=True, exist_ok=True)
SOLVER = os.environ.get("CDPR_SOLVER")

robot = cdpr.load_robot()
path = StraightPath((1.5, 4.0), (4.0, 1.0))
motion = time_optimal_motion(robot, path, points=201, solver=SOLVER)
poly5 = check_law(robot, path, make_law("poly5", duration=1.0, length=path.length), solver=SOLVER)
print(f"time-optimal: {motion.duration:.4f} s, peak speed {motion.speed.max():.3f} m/s; "
      f"poly5 at best {poly5.min_duration:.4f} s ({poly5.rule} rule)")
assert motion.ok and motion.duration < poly5.min_duration

ver = verify_law(robot, path, motion.law(), samples=201, solver=SOLVER)
print(f"forward simulation: {ver.status}, position error {ver.max_position_error:.2e} m, "
      f"tensions {ver.min_tension:.4f} .. {ver.max_tension:.4f} N")
assert ver.status == "ok"

slow = robot.replace(speed_max=np.full(robot.m, 20.0))
limited = time_optimal_motion(slow, path, points=201, solver=SOLVER)
print(f"with motors limited to 20 rad/s: {limited.duration:.4f} s (peak speed {limited.speed.max():.3f} m/s)")

import matplotlib.pyplot as plt  # noqa: E402

for name, m in (("time_optimal", motion), ("time_optimal_20rads", limited)):
    ax = m.plot()
    ax.figure.savefig(OUT / f"{name}.png")
    plt.close(ax.figure)
fig = motion.plot(which="time")
fig.savefig(OUT / "time_optimal_history.png")
plt.close(fig)
print(f"figures in {OUT}")
