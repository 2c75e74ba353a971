"""``cdpr torques``: cable tensions and motor torques along a rest-to-rest motion on a path.

The inverse dynamics of sec. 3.5 and 4.5 of the thesis (fig. 32 with the default arguments): the
platform follows a motion law along the path of ``--path``, or the segment from ``--start`` to
``--end`` without rotating, and at every sample the chosen tension method (the thesis's null-space LP by default, which also
respects the motor torque limits) gives tensions, and the drum equation gives torques.
"""

from __future__ import annotations

import numpy as np

from .check import add_law_arguments, path_and_law_from_args
from .common import CLIError, add_robot_arguments, format_table, load_robot_from_args, positive_int, print_json
from .index import add_path_arguments, add_solver_argument

# Rows shown by the text table; the JSON output always has every sample.
_TABLE_ROWS = 21


def register(sub):
    from ..tensions import TENSION_METHODS

    p = sub.add_parser("torques", help="tensions and motor torques along a motion law on a path (inverse dynamics)")
    add_robot_arguments(p)
    add_path_arguments(p)
    add_law_arguments(p)
    p.add_argument("--samples", default="201", metavar="N", help="samples of the law in time (default 201)")
    p.add_argument("--method", default="thesis", choices=TENSION_METHODS,
                   help="tension distribution (default thesis: LP in the null space with torque limits)")
    p.add_argument("--objective", default="min-sum", choices=("min-sum", "max-sum"),
                   help="for lp and thesis: minimise or maximise the sum of tensions (default min-sum)")
    add_solver_argument(p)
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(run=run)


def run(args) -> int:
    from ..tensions import inverse_dynamics
    from ..trajectory import law_states

    robot = load_robot_from_args(args)
    if not robot.has_drums:
        raise CLIError("robot: no drums (an ideal drive train), so there are no motor torques; give "
                       "defaults.drum_radius [m] (and drum_inertia, torque_max) with --set, or see the tensions "
                       "with 'cdpr simulate --json'")
    samples = positive_int("--samples", args.samples, minimum=2)
    path, orientation, law = path_and_law_from_args(robot, args)
    t = np.linspace(0.0, law.duration, samples)
    poses, twists, accels = law_states(robot, path, law, t, orientation)
    res = inverse_dynamics(robot, poses, twists, accels, method=args.method, objective=args.objective,
                           solver=args.solver)
    if args.json:
        print_json({
            "time": t,
            "tension": res.tension,
            "torque": res.torque,
            "status": res.status.tolist(),
            "method": res.method,
            "objective": res.objective,
            "cable_names": list(robot.cable_names),
            **({"friction_torque": res.friction_torque} if robot.has_friction else {}),
        })
        return 0

    names = robot.cable_names
    print(f"{robot.name}: {law.name} law, {law.duration:g} s over {path.length:.4f} m, "
          f"{samples} samples; method {res.method}"
          + (f" ({res.objective})" if res.method in ("thesis", "lp") else ""))
    rows_idx = np.unique(np.linspace(0, samples - 1, min(samples, _TABLE_ROWS)).round().astype(int))
    headers = ["t [s]"] + [f"tau{c} [N]" for c in names] + [f"c{c} [N m]" for c in names] + ["status"]
    rows = []
    for k in rows_idx:
        rows.append([f"{t[k]:.4f}"] + [_num(x) for x in res.tension[k]] + [_num(x) for x in res.torque[k]]
                    + [str(res.status[k])])
    print(format_table(headers, rows))
    if len(rows_idx) < samples:
        print(f"({len(rows_idx)} of {samples} samples shown; --json gives all)")
    counts = {s: int(np.sum(res.status == s)) for s in dict.fromkeys(res.status.tolist())}
    print("status: " + ", ".join(f"{s} {c}" for s, c in counts.items()))
    if np.any(res.ok):
        print(f"largest |torque|: {np.nanmax(np.abs(res.torque[res.ok])):.6g} N m "
              f"(limit {np.max(robot.torque_max):g} N m); tensions "
              f"{np.nanmin(res.tension[res.ok]):.6g}..{np.nanmax(res.tension[res.ok]):.6g} N")
        if robot.has_friction:
            print(f"largest |friction torque|: {np.nanmax(np.abs(res.friction_torque[res.ok])):.6g} N m "
                  "(included in the torques; the limits hold for the whole Coulomb band at rest)")
    return 0


def _num(x: float) -> str:
    return "nan" if not np.isfinite(x) else f"{x:.6f}"
