"""Check a motion law against its limits; the shortest duration within them (sec. 4.5).

The thesis's law is a 5th-order polynomial over 1.54 s along (1.5, 4) -> (4, 1) m. Three rules:
'exact' (the whole admissible set at the law's speed, the default), and the two readings of the
index's speed ranges, 'hull' (guaranteed) and 'thesis' (the thesis's figs 30-31, drawn here). A
faster law is refused, with the first violation named.

    MPLBACKEND=Agg python examples/03_check_law.py /tmp/out
"""

import os
import sys
import tempfile
from pathlib import Path

import cdpr
from cdpr.law_check import check_law
from cdpr.trajectory import StraightPath, make_law

OUT = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("CDPR_EXAMPLES_OUT") or tempfile.mkdtemp(prefix="cdpr-"))
OUT.mkdir(parents=True, exist_ok=True)
SOLVER = os.environ.get("CDPR_SOLVER")

robot = cdpr.load_robot()
path = StraightPath([1.5, 4.0], [4.0, 1.0])
law = make_law("poly5", duration=1.54, length=path.length)
print(f"{law.name}: {law.duration} s over {path.length:.4f} m, peak speed {law.peak_speed:.3f} m/s, "
      f"peak acceleration {law.peak_accel:.3f} m/s^2")

for rule in ("exact", "hull", "thesis"):
    res = check_law(robot, path, law, samples=201, rule=rule, solver=SOLVER)
    word = "admissible" if rule == "exact" else "guaranteed"
    print(f"{rule:>6} rule: feasible={res.feasible}, shortest {word} duration {res.min_duration:.4f} s, "
          f"margins {({k: round(v, 4) for k, v in res.margins.items()})}")

fast = law.scaled(duration=1.4)
res_fast = check_law(robot, path, fast, samples=201, solver=SOLVER)
print(f"1.4 s ({res_fast.rule} rule): feasible={res_fast.feasible}, first violation: {res_fast.first_violation}")

trap = make_law("trapezoid", duration=2.0, length=path.length, accel_fraction=0.3)
res_trap = check_law(robot, path, trap, samples=201, solver=SOLVER)
print(f"trapezoid 2.0 s ({res_trap.rule} rule): feasible={res_trap.feasible}, "
      f"shortest admissible duration {res_trap.min_duration:.4f} s")

import matplotlib.pyplot as plt  # noqa: E402

from cdpr.plotting import plot_law  # noqa: E402

res = check_law(robot, path, law, samples=201, rule="thesis", solver=SOLVER)  # the thesis's figures, its rule
res.plot(which="accel").figure.savefig(OUT / "03_fig30_accel.png")
res.plot(which="speed").figure.savefig(OUT / "03_fig31_speed.png")
plot_law(law).savefig(OUT / "03_fig29_law.png")
res_fast.plot(which="accel").figure.savefig(OUT / "03_too_fast.png")
plt.close("all")
print("figures in", OUT)
