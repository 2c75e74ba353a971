"""``cdpr size``: the smallest motor torque limit, shared by all cables, for which a law of a given
duration is feasible along a straight path (:func:`cdpr.studies.design.motor_sizing`, by
bisection on the law check). Exit 0 with the torque, 1 when no torque up to ``--torque-cap`` makes
the law feasible, 2 on bad input.
"""

from __future__ import annotations

from ..robot import _show
from .common import CLIError, add_robot_arguments, load_robot_from_args, positive_float, positive_int, print_json
from .check import add_rule_argument
from .index import add_solver_argument, path_from_args


def register(sub):
    s = sub.add_parser("size", help="motor sizing: the smallest torque (shared by all cables) for which a law is feasible",
                       epilog="exit status: 0 a torque makes the law feasible, 1 none up to --torque-cap does, "
                              "2 bad input")
    add_robot_arguments(s)
    s.add_argument("--start", default=None, metavar="X,Y[,Z]", help="path start [m] (default: the thesis path)")
    s.add_argument("--end", default=None, metavar="X,Y[,Z]", help="path end [m]")
    s.add_argument("--duration", required=True, metavar="T", help="duration of the law [s]")
    s.add_argument("--law", default="poly5", choices=("poly5", "trapezoid"), help="motion law (default poly5)")
    add_rule_argument(s)
    s.add_argument("--samples", default="201", metavar="K", help="samples of the law (default 201)")
    s.add_argument("--rtol", default="1e-6", metavar="R", help="relative width of the final bracket (default 1e-6)")
    s.add_argument("--torque-cap", default=None, metavar="C", help="largest torque tried [N m] (default 100 x the robot's)")
    s.add_argument("--model", default="full", choices=("full", "simplified"), help="procedure of the index (default full)")
    add_solver_argument(s)
    s.add_argument("--json", action="store_true", help="one JSON object on stdout")
    s.set_defaults(run=run)


def run(args) -> int:
    from ..studies.design import motor_sizing
    from ..trajectory import StraightPath

    args.orientation = None
    robot = load_robot_from_args(args)
    start, end, _ = path_from_args(robot, args)
    duration = positive_float("--duration", args.duration, "s")
    rtol = positive_float("--rtol", args.rtol, "-")
    if rtol >= 1:
        raise CLIError(f"--rtol: expected a number in (0, 1), got {_show(args.rtol)}")
    cap = None if args.torque_cap is None else positive_float("--torque-cap", args.torque_cap, "N m")
    sz = motor_sizing(robot, [StraightPath(start, end)], duration, law=args.law, rule=args.rule,
                      samples=positive_int("--samples", args.samples, minimum=2), model=args.model,
                      solver=args.solver, rtol=rtol, torque_cap=cap)
    if args.json:
        print_json({"torque_max [N m]": sz.torque, "infeasible_at [N m]": sz.lower, "status": sz.status,
                    "checks": sz.checks, "duration [s]": duration, "law": args.law, "rule": args.rule})
    elif sz.status == "ok":
        print(f"smallest motor torque for the {duration:g} s {args.law} law ({args.rule} rule): {sz.torque:.6g} N m "
              f"(not feasible at {sz.lower:.6g} N m; {sz.checks} law checks)")
    else:
        print(f"the {duration:g} s {args.law} law is not feasible ({args.rule} rule) with any torque up to "
              f"{sz.lower:.6g} N m")
    return 0 if sz.status == "ok" else 1
