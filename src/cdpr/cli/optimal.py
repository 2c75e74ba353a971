"""``cdpr optimal``: the time-optimal rest-to-rest motion along a path (``--path``, or a line).

Prints the duration and, for comparison, the shortest duration of the thesis's poly5 law by the
rule of ``--rule`` (:func:`cdpr.law_check.check_law`; the exact rule by default, named in the
output); ``--method`` chooses how the passes are solved (``polygon``: over the exact
admissible polygons, the default; ``lp``: one small LP per grid point, the same result);
``--verify`` feeds the motion's torques to the forward simulation, ``--out`` draws the phase
plane, ``--json`` puts the motion on stdout. Exit status 0 when a motion exists (and, with
``--verify``, the simulation followed it with the tensions inside their limits), 1 when none does
or the simulation did not follow it (its status and the reason are printed), 2 for bad input.
"""

from __future__ import annotations

import numpy as np

from .._numbers import parse_number
from ..robot import _show
from .common import (
    FIGURE_FORMATS,
    CLIError,
    add_dpi_argument,
    add_robot_arguments,
    dpi_from_args,
    load_robot_from_args,
    output_file,
    positive_int,
    print_json,
    write_figure,
)
from .check import add_rule_argument, shortest_text
from .index import add_path_arguments, add_solver_argument, describe_path, path_object_from_args


#: Largest ``--points`` of ``cdpr optimal`` (memory bound, README "Memory").
MAX_OPTIMAL_POINTS = 50_000


def register(sub):
    p = sub.add_parser("optimal", help="time-optimal rest-to-rest motion along a path (TOPP-RA)",
                       epilog="exit status: 0 a motion exists (with --verify: and the simulation followed it), "
                              "1 none exists (or the simulation did not follow it), 2 bad input")
    add_robot_arguments(p)
    add_path_arguments(p)
    p.add_argument("--points", default="201", metavar="N", help="grid points along the path (default 201)")
    p.add_argument("--model", default="full", choices=("full", "simplified"), help="constraint model (default full)")
    p.add_argument("--method", default="polygon", choices=("polygon", "lp"),
                   help="polygon: the admissible (u, x) polygons of every grid point, then both passes in closed "
                        "form; lp: one small LP per grid point and pass (the same result; default polygon)")
    add_solver_argument(p)
    add_rule_argument(p)
    p.add_argument("--margin", default="1e-3", metavar="F",
                   help="fraction by which every limit is tightened, in [0, 0.5) (default 1e-3)")
    p.add_argument("--verify", action="store_true", help="simulate the motion's torques forward and report the errors")
    p.add_argument("--out", default=None, metavar="FILE", help="write the phase-plane figure (.png, .svg or .pdf)")
    add_dpi_argument(p)
    p.add_argument("--force", action="store_true", help="overwrite an existing --out file")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(run=run)


def run(args) -> int:
    from ..law_check import check_law
    from ..time_optimal import time_optimal_motion
    from ..trajectory import make_path_law

    robot = load_robot_from_args(args)
    path, orientation = path_object_from_args(robot, args)
    # the time-optimal motion holds its constraints at every grid point at once (about 15 kB a
    # point): 50000 points stay within the 1 GB memory bound
    points = positive_int("--points", args.points, minimum=3, maximum=MAX_OPTIMAL_POINTS)
    try:
        margin = parse_number(args.margin)
    except ValueError:
        raise CLIError(f"--margin: expected a number in [0, 0.5) [-], got {_show(args.margin)}") from None
    if not (0.0 <= margin < 0.5):
        raise CLIError(f"--margin: expected a fraction in [0, 0.5) [-], got {_show(args.margin)}")
    dpi = dpi_from_args(args)
    out = output_file("--out", args.out, args.force, FIGURE_FORMATS)
    motion = time_optimal_motion(robot, path, points=points, orientation=orientation, model=args.model,
                                 solver=args.solver, margin=margin, method=args.method)
    poly5 = check_law(robot, path, make_path_law("poly5", path, 1.0), orientation=orientation,
                      solver=args.solver, rule=args.rule)
    verification, hint = None, ""
    if args.verify and motion.ok:
        from ..simulation import verify_law

        verification = verify_law(robot, path, motion.law(), orientation=orientation, solver=args.solver)
        hint = _between_grid_points(robot, path, motion, verification, orientation, args.solver, margin)
    if out is not None:
        write_figure(motion.plot(), out, dpi=dpi)
    if args.json:
        data = motion.to_dict()
        data["poly5_min_duration"] = poly5.min_duration  # null where no duration is within the rule's limits
        data["poly5_rule"] = poly5.rule
        if verification is not None:
            data["verification"] = _verification(verification, hint)
        print_json(data)
        return _status(motion, verification)
    print(f"{robot.name}: {describe_path(path)}, "
          f"{args.model} model, {points} points, margin {margin:g}, {motion.method} method "
          f"({motion.compute_seconds:.2f} s)")
    print(f"status: {motion.status} ({motion.message})")
    if motion.ok:
        u = motion.unit  # the path parameter's: m, or rad for a turn in place
        print(f"time-optimal duration: {motion.duration:.6g} s; peak speed {np.max(motion.speed):.6g} {u}/s, "
              f"acceleration {np.min(motion.accel):.6g} .. {np.max(motion.accel):.6g} {u}/s^2")
        T5 = poly5.min_duration
        if np.isfinite(T5) and T5 > 0:
            print(f"the poly5 law needs at least {T5:.6g} s by the {poly5.rule} rule "
                  f"({100 * (T5 / motion.duration - 1):.1f} % longer)")
        else:
            print(shortest_text(poly5, "the poly5 law"))
    if motion.friction_exact is not None:
        from .common import friction_note

        line = friction_note(robot, motion.friction_exact)
        if not motion.friction_exact:
            line += (f"; {motion.iterations} passes, durations "
                     + ", ".join(f"{T:.6g}" for T in motion.pass_durations) + f" s, last change {motion.convergence:.2g}")
        print(line)
    if verification is not None:
        v = _verification(verification, hint)
        tol = v["tolerances"]
        print(f"forward simulation: {v['status']} ({v['message']})")
        print(f"  max position error {v['max_position_error']:.3g} m (tolerance {tol['position']:.3g} m), "
              f"max accel error {v['max_accel_error']:.3g} m/s^2 (tolerance {tol['acceleration']:.3g} m/s^2)")
        print(f"  tensions {v['min_tension']:.6g} .. {v['max_tension']:.6g} N "
              f"(limits {np.min(robot.tension_min):g} .. {np.max(robot.tension_max):g} N, "
              f"tolerance {tol['tension']:.3g} N)")
        if v["hint"]:
            print(f"  why: {v['hint']}")
    if out is not None:
        print(f"figure: {out}")
    return _status(motion, verification)


def _status(motion, verification) -> int:
    """0 a motion exists (and the simulation, when asked for, followed it), 1 otherwise."""
    if not motion.ok:
        return 1
    return 0 if verification is None or verification.status == "ok" else 1


def _between_grid_points(robot, path, motion, ver, orientation, solver, margin) -> str:
    """Why inverse dynamics finds no torques along a time-optimal motion, in words ('' when it
    does): the first comparison time without them, the grid points around it (the motion holds
    its limits at the grid points only), the limit exceeded there, and what to try."""
    from ..simulation._events import cable_label
    from ..tensions import inverse_dynamics
    from ..trajectory import law_states

    bad = np.flatnonzero(np.asarray(ver.inverse_status) != "ok")
    if not bad.size:
        return ""
    k = int(bad[0])
    t, s = float(ver.time[k]), float(ver.desired_s[k])
    i = int(np.clip(np.searchsorted(motion.s, s, side="right") - 1, 0, motion.s.size - 2))
    unit = motion.unit
    where = (f"at t = {t:.6g} s (s = {s:.6g} {unit}, between grid points {i} and {i + 1} at "
             f"{motion.s[i]:.6g} and {motion.s[i + 1]:.6g} {unit})")
    q, v, a = law_states(robot, path, motion.law(), [t], orientation)
    limit = "the tension and torque limits"
    lifted = robot.replace(tension_max=np.full(robot.m, 1e3 * float(np.max(robot.tension_max))))
    res = inverse_dynamics(lifted, q, v, a, solver=solver)
    if res.status[0] == "ok":
        j = int(np.argmax(res.tension[0] - robot.tension_max))
        limit = (f"the tension limits (with tension_max lifted, the min-sum tensions put "
                 f"{cable_label(robot.cable_names[j])} at {res.tension[0, j]:.4g} N, limit {robot.tension_max[j]:g} N)")
    elif robot.has_torque_limits and inverse_dynamics(robot.replace(torque_max=np.inf), q, v, a,
                                                      solver=solver).status[0] == "ok":
        limit = "the torque limits"
    return (f"inverse dynamics ({ver.inverse_status[k]}) finds no admissible tensions {where}: the time-optimal "
            f"motion holds its limits at its {motion.s.size} grid points only (tightened by the margin "
            f"{margin:g}), and between these two {limit} are exceeded; try more --points or a larger --margin")


def _verification(ver, hint: str = "") -> dict:
    return {
        "status": ver.status,
        "message": ver.message,
        "max_position_error": ver.max_position_error,
        "max_speed_error": ver.max_speed_error,
        "max_accel_error": ver.max_accel_error,
        "min_tension": ver.min_tension,
        "max_tension": ver.max_tension,
        "tolerances": ver.tolerances,
        "hint": hint,
    }
