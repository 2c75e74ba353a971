"""Motion along a curve: the thesis robot on a circle arc, by inverse dynamics and simulation.

A circle arc around the frame centre (``cdpr.paths.Arc``), a poly5 law ``s(t)`` along it: the
platform's acceleration gains the centripetal part ``p'' sd^2``, so the cables must pull towards
the centre while the platform moves. The script checks that the cables' net force at constant
speed is the centripetal ``m v^2 / R``, finds the shortest poly5 duration along the arc for which
inverse dynamics has tensions and torques within the limits, and simulates the torques of a law
a little slower than that, open loop: the simulated platform follows the arc.

    MPLBACKEND=Agg python examples/09_curved_path.py /tmp/out
"""

import os
import sys
import tempfile
from pathlib import Path

import numpy as np

import cdpr
from cdpr import kinematics
from cdpr.paths import Arc
from cdpr.simulation import verify_law
from cdpr.tensions import inverse_dynamics
from cdpr.trajectory import law_states, make_path_law

OUT = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("CDPR_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="cdpr-"))
OUT.mkdir(parents=True, exist_ok=True)
SOLVER = os.environ.get("CDPR_SOLVER")

robot = cdpr.load_robot()
path = Arc(center=[2.5, 2.5], radius=1.5, start_angle=0.5, end_angle=2.5)
print(f"path: {path}")

# at constant path speed v the cables' net force is m v^2 / R towards the centre
v = 0.5
smp = path.sample(path.grid(9))
res = inverse_dynamics(robot, smp.poses(robot), smp.twists(robot, v), smp.accelerations(robot, v, 0.0), solver=SOLVER)
force = np.einsum("knm,km->kn", kinematics.structure_matrices(robot, smp.poses(robot)), res.tension)
inward = np.einsum("kd,kd->k", force, (path.center - smp.position) / path.radius)
print(f"at {v} m/s: net cable force towards the centre {inward.min():.9f} .. {inward.max():.9f} N, "
      f"m v^2 / R = {robot.mass * v**2 / path.radius:.9f} N")
assert np.allclose(inward, robot.mass * v**2 / path.radius, rtol=1e-9)


def feasible(T, samples=301):
    law = make_path_law("poly5", path, duration=T)
    t = np.linspace(0.0, T, samples)
    r = inverse_dynamics(robot, *law_states(robot, path, law, t), solver=SOLVER)
    return bool(np.all(r.ok))


lo, hi = 0.5, 4.0  # infeasible, feasible [s]
assert not feasible(lo) and feasible(hi)
while hi - lo > 1e-3:
    mid = 0.5 * (lo + hi)
    lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
print(f"shortest poly5 duration along the arc with tensions and torques within the limits "
      f"(301 samples): {hi:.3f} s")

T = round(1.1 * hi, 2)
law = make_path_law("poly5", path, duration=T)
ver = verify_law(robot, path, law, samples=101, solver=SOLVER)
radius = np.linalg.norm(ver.obtained_position - path.center, axis=1)
print(f"poly5 of {T:.2f} s simulated open loop: {ver.status}; position error {ver.max_position_error:.2e} m, "
      f"distance from the centre {radius.min():.9f} .. {radius.max():.9f} m")
print(f"tensions carried {ver.min_tension:.4f} .. {ver.max_tension:.4f} N (limits "
      f"{robot.tension_min.min()} .. {robot.tension_max.max()} N), largest |torque| / limit "
      f"{ver.max_torque_ratio:.3f}, within the limits: {ver.within_limits}")
assert ver.status == "ok" and ver.within_limits and ver.max_position_error < 1e-6

import matplotlib.pyplot as plt  # noqa: E402

from cdpr.plotting import plot_path_obtained, plot_tracking  # noqa: E402

plot_path_obtained(ver, robot).figure.savefig(OUT / "09_arc_path.png")
plot_tracking(ver, which="tension", robot=robot).savefig(OUT / "09_arc_tensions.png")
ax = ver.plot(quantity="speed")
ax.figure.savefig(OUT / "09_arc_speed.png")
plt.close("all")
print("figures in", OUT)
