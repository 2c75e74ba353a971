"""Tensions and motor torques along the law by inverse dynamics (thesis sec. 3.5, fig. 32).

The thesis's method bounds its null-space LP by the tension limits and by the torque limits
corrected for the drum inertia; the other methods see only the tension limits, and their torques
are checked afterwards.

    MPLBACKEND=Agg python examples/04_torques.py /tmp/out
"""

import os
import sys
import tempfile
from pathlib import Path

import numpy as np

import cdpr
from cdpr.tensions import TENSION_METHODS, inverse_dynamics
from cdpr.trajectory import StraightPath, law_states, make_law

OUT = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("CDPR_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="cdpr-"))
OUT.mkdir(parents=True, exist_ok=True)
SOLVER = os.environ.get("CDPR_SOLVER")

robot = cdpr.load_robot()
path = StraightPath([1.5, 4.0], [4.0, 1.0])
law = make_law("poly5", duration=1.54, length=path.length)
t = np.linspace(0.0, law.duration, 155)  # the thesis's 0.01 s step
poses, twists, accels = law_states(robot, path, law, t)

for method in TENSION_METHODS:
    r = inverse_dynamics(robot, poses, twists, accels, method=method, solver=SOLVER)
    ok = r.ok.mean()
    print(f"{method:>22}: {100 * ok:5.1f} % samples ok, largest |torque| {np.nanmax(np.abs(r.torque)):.4f} N m, "
          f"tensions {np.nanmin(r.tension):.4f} .. {np.nanmax(r.tension):.4f} N")

thesis = inverse_dynamics(robot, poses, twists, accels, method="thesis", solver=SOLVER)
# the drum equation holds exactly: c = r tau + I alpha
resid = thesis.torque - (robot.drum_radius * thesis.tension + robot.drum_inertia * thesis.drum_acceleration)
print(f"drum equation residual {np.max(np.abs(resid)):.1e} N m; torque limit {robot.torque_max[0]} N m")

# a heavier platform needs more: where do the limits stop it?
heavy = robot.replace(mass=0.12)
h = inverse_dynamics(heavy, poses, twists, accels, method="thesis", solver=SOLVER)
bad = np.flatnonzero(~h.ok)
print(f"mass 0.12 kg: {len(bad)} of {len(t)} samples have no tensions within the limits"
      + (f", the first at t = {t[bad[0]]:.3f} s ({h.status[bad[0]]})" if len(bad) else ""))

import matplotlib.pyplot as plt  # noqa: E402

from cdpr.plotting import plot_torques  # noqa: E402

ax = plot_torques(thesis, robot, time=t)
ax.figure.savefig(OUT / "04_fig32_torques.png")
ax = thesis.plot(time=t, quantity="tension", robot=robot)
ax.figure.savefig(OUT / "04_tensions.png")
plt.close("all")
print("figures in", OUT)
