"""``cdpr simulate``: inverse dynamics along a law, then forward simulation (thesis sec. 4.5).

Exit status 0 when the robot followed the law with tensions inside their limits (status ``ok``),
1 when the run reports anything else (slack cable, tension or torque limit, infeasible inverse
dynamics), 2 for bad input.
"""

from __future__ import annotations

import numpy as np

from ..robot import _show
from .check import add_law_arguments, path_and_law_from_args
from .common import require_elastic, CLIError, add_robot_arguments, load_robot_from_args, positive_int, print_json
from .index import add_path_arguments, add_solver_argument, describe_path


def register(sub):
    from ..tensions import TENSION_METHODS

    p = sub.add_parser(
        "simulate",
        help="torques by inverse dynamics along a law, forward simulation, desired against obtained motion",
        epilog="exit status: 0 the robot followed the law with the tensions inside their limits (status ok), "
               "1 it did not (slack cable, a tension or torque limit, infeasible inverse dynamics), 2 bad input",
    )
    add_robot_arguments(p)
    add_path_arguments(p)
    add_law_arguments(p)
    p.add_argument("--accel-fraction", default=None, metavar="F",
                   help="trapezoid law: fraction of the duration spent accelerating, in (0, 0.5] (default 1/3)")
    p.add_argument("--method", default="thesis", choices=TENSION_METHODS,
                   help="tension method of the inverse dynamics (default thesis: LP in the null space with "
                        "torque limits; see cdpr.tensions)")
    p.add_argument("--objective", default="min-sum", choices=("min-sum", "max-sum"),
                   help="objective of the LP-based tension methods (default min-sum)")
    add_solver_argument(p)
    p.add_argument("--samples", default="155", metavar="N",
                   help="comparison times over the duration (default 155, the thesis's 0.01 s)")
    p.add_argument("--torque-input", default="feedforward", choices=("feedforward", "spline"),
                   help="inverse dynamics at every integrator time (default) or a cubic spline through samples")
    p.add_argument("--elastic", action="store_true",
                   help="run the rigid model's torques on elastic cables (needs cable_stiffness for every cable): "
                        "tracking error and vibration frequency")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(run=run)


def run(args) -> int:
    from ..simulation import verify_law
    from ..simulation._events import cable_label
    from ..tensions import TENSION_METHODS

    robot = load_robot_from_args(args)
    samples = positive_int("--samples", args.samples, minimum=2)
    if args.method not in TENSION_METHODS:
        raise CLIError(f"--method: unknown tension method {_show(args.method)}; expected one of {', '.join(TENSION_METHODS)}")
    path, orientation, law = path_and_law_from_args(robot, args)
    if args.elastic:
        return _run_elastic(args, robot, path, orientation, law, samples)
    from ..simulation._work import check_law_run

    check_law_run(robot, path, law, orientation, field="--duration", torque_input=args.torque_input)  # bounded work
    ver = verify_law(robot, path, law, method=args.method, objective=args.objective, samples=samples,
                     solver=args.solver, orientation=orientation, torque_input=args.torque_input)
    rc = 0 if ver.status == "ok" else 1
    # only the LP methods have an objective (the others ignore --objective)
    objective = args.objective if args.method in ("thesis", "lp") else None
    if args.json:
        print_json({
            "time": ver.time,
            "desired_position": ver.desired_position,
            "obtained_position": ver.obtained_position,
            "desired_s": ver.desired_s,
            "obtained_s": ver.obtained_s,
            "desired_speed": ver.desired_speed,
            "obtained_speed": ver.obtained_speed,
            "desired_accel": ver.desired_accel,
            "obtained_accel": ver.obtained_accel,
            "desired_tension": ver.desired_tension,
            "obtained_tension": ver.obtained_tension,
            "torque": ver.torque,
            "max_position_error": ver.max_position_error,
            "max_speed_error": ver.max_speed_error,
            "max_accel_error": ver.max_accel_error,
            "max_orientation_error": ver.max_orientation_error,
            "max_tension_error": ver.max_tension_error,
            "min_tension": ver.min_tension,
            "max_tension": ver.max_tension,
            "events": ver.events,
            "status": ver.status,
            "message": ver.message,
            "tolerances": ver.tolerances,
            "law": {"name": law.name, "duration": law.duration, "length": law.length},
            "method": args.method,
            "objective": objective,
            "torque_input": ver.torque_input,
        })
        return rc

    print(f"{robot.name}: {law.name} law, {law.duration:g} s along {describe_path(path)}")
    print(f"inverse dynamics: {args.method}{f', {objective}' if objective else ''}; torques {ver.torque_input}; "
          f"{samples} comparison times")
    tol = ver.tolerances
    print(f"status: {ver.status} ({ver.message})")
    if ver.status in ("infeasible", "torque_limit", "speed_limit") and np.any(ver.inverse_status != "ok"):
        print("  try: a longer --duration (cdpr check, with the same path and law, gives the shortest one "
              "the index guarantees)")
    print(f"max position error: {ver.max_position_error:.3g} m (tolerance {tol['position']:.3g} m)")
    print(f"max speed error:    {ver.max_speed_error:.3g} m/s (tolerance {tol['speed']:.3g} m/s)")
    print(f"max accel error:    {ver.max_accel_error:.3g} m/s^2 (tolerance {tol['acceleration']:.3g} m/s^2)")
    if robot.is_rigid:
        print(f"max orientation error: {ver.max_orientation_error:.3g} rad (tolerance {tol['orientation']:.3g} rad)")
    print(f"max tension error:  {ver.max_tension_error:.3g} N")
    print(f"tensions carried:   {ver.min_tension:.6g} .. {ver.max_tension:.6g} N "
          f"(limits {robot.tension_min.min():g} .. {robot.tension_max.max():g} N, tolerance {tol['tension']:.3g} N)")
    with np.errstate(invalid="ignore"):
        peak = float(np.nanmax(np.abs(ver.torque) / robot.torque_max)) if np.any(np.isfinite(ver.torque)) else float("nan")
    print(f"peak |torque| / torque_max: {peak:.4g}" if robot.has_torque_limits else
          "peak |torque| / torque_max: - (no torque limit)" if robot.has_drums else
          "motor torques: none (no drums: the tensions drive the platform)")
    if ver.events:
        print("events:")
        for e in ver.events:
            cable = f" {cable_label(e['cable'])}" if e["cable"] is not None else ""
            print(f"  t = {e['time']:.9g} s: {e['kind']}{cable} ({e['value']:.6g})")
    else:
        print("events: none")
    return rc


def _run_elastic(args, robot, path, orientation, law, samples) -> int:
    """``--elastic``: the law's rigid-model torques on elastic cables (cdpr.elastic.verify_law_elastic)."""
    from ..elastic import verify_law_elastic
    from ..elastic.simulation import check_elastic_run

    if not np.all(robot.drum_inertia > 0):  # elastic cables: the drums' own dynamics, I beta'' = c - r tau
        name = robot.cable_names[int(np.argmax(~(robot.drum_inertia > 0)))]
        raise CLIError(f"--elastic: needs a drum inertia > 0 kg m^2 on every cable; cables.{name}.drum_inertia "
                       + ("is 0 (no drums: an ideal drive train)" if not robot.has_drums else "is 0 kg m^2"))
    require_elastic(robot, "--elastic")
    if orientation is not None:
        raise CLIError("--orientation: not supported with --elastic yet (the platform starts at the reference orientation)")
    check_elastic_run(robot, path, law, method=args.method, solver=args.solver, field="--duration")  # bounded work
    try:
        ver = verify_law_elastic(robot, path, law, method=args.method, samples=max(samples, 2), solver=args.solver)
    except ValueError as exc:
        print(f"cdpr simulate: {exc}")
        return 1
    sim = ver.simulation
    slack = bool(sim.slack.any())
    tol = 1e-6 * float(np.max(robot.tension_max))  # as the rigid run's verdict (verify_law)
    within = bool(np.all(sim.tensions <= robot.tension_max + tol) and np.all(sim.tensions >= robot.tension_min - tol))
    status = sim.status if within or sim.status != "ok" else "tension_limit"
    rc = 0 if status == "ok" else 1
    if args.json:
        print_json({
            "time": sim.time, "desired_position": ver.desired[:, : robot.d], "obtained_position": sim.poses[:, : robot.d],
            "obtained_tension": sim.tensions, "max_position_error": ver.max_position_error,
            "min_tension": float(sim.tensions.min()), "max_tension": float(sim.tensions.max()), "slack": slack,
            "predicted_frequencies": ver.predicted_frequencies, "simulated_frequency": ver.simulated_frequency,
            "frequency_note": ver.frequency_note,
            "status": status, "message": sim.message, "tolerances": {"tension": tol},
            "law": {"name": law.name, "duration": law.duration, "length": law.length}, "method": args.method,
            "cable_stiffness": robot.cable_stiffness,
        })
        return rc
    print(f"{robot.name}: {law.name} law, {law.duration:g} s over {path.length:.6g} m, elastic cables "
          f"(EA {', '.join(f'{k:g}' for k in robot.cable_stiffness)} N), the rigid model's torques")
    print(f"status: {status} (run: {sim.status}; tensions {'within' if within else 'OUTSIDE'} their limits"
          f"{'; a cable went slack' if slack else ''})")
    print(f"max position error: {ver.max_position_error:.3g} m")
    print(f"tensions carried:   {sim.tensions.min():.6g} .. {sim.tensions.max():.6g} N "
          f"(limits {robot.tension_min.min():g} .. {robot.tension_max.max():g} N, tolerance {tol:.3g} N)")
    print("natural frequencies at the start, drums free [Hz]: "
          + ", ".join(f"{f:.4g}" for f in ver.predicted_frequencies))
    if np.isfinite(ver.simulated_frequency):
        print(f"vibration in the run: {ver.simulated_frequency:.4g} Hz (nearest predicted {ver.predicted_frequency:.4g} Hz)")
    else:
        print(f"vibration in the run: not measured ({ver.frequency_note}; --samples sets the output times)")
    return rc
