"""``cdpr size``: the smallest motor torque limit, shared by all cables, for which a law of a given
duration is feasible along a path (a segment ``--start``/``--end`` or any path file ``--path``, as
for ``cdpr check``; :func:`cdpr.studies.design.motor_sizing`, by bisection on the law check).
Exit 0 with the torque, 1 when no torque up to ``--torque-cap`` makes the law feasible (and then
what binds: the tension limits, with the shortest duration they allow at unbounded torque, or
the cap), 2 on bad input.
"""

from __future__ import annotations

from ..robot import _show
from .common import CLIError, add_robot_arguments, load_robot_from_args, positive_float, positive_int, print_json
from .check import add_rule_argument
from .index import add_path_arguments, add_solver_argument, path_object_from_args


def register(sub):
    s = sub.add_parser("size", help="motor sizing: the smallest torque (shared by all cables) for which a law is feasible",
                       epilog="exit status: 0 a torque makes the law feasible, 1 none up to --torque-cap does, "
                              "2 bad input")
    add_robot_arguments(s)
    add_path_arguments(s)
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
    from ..studies.design import MIN_RTOL, MIN_SIZING_SAMPLES, check_sizing_work, motor_sizing, too_few_samples

    robot = load_robot_from_args(args)
    path, orientation = path_object_from_args(robot, args)
    duration = positive_float("--duration", args.duration, "s")
    rtol = positive_float("--rtol", args.rtol, "-")
    if not MIN_RTOL <= rtol < 1:
        raise CLIError(f"--rtol: expected a number in [{MIN_RTOL:g}, 1) (the law check decides its bounds to "
                       f"{MIN_RTOL:g} relative), got {_show(args.rtol)}")
    samples = positive_int("--samples", args.samples, minimum=2)
    if samples < MIN_SIZING_SAMPLES:
        raise CLIError(too_few_samples("--samples", samples))
    check_sizing_work(samples, 1, rtol, "--samples")
    cap = None if args.torque_cap is None else positive_float("--torque-cap", args.torque_cap, "N m")
    try:
        sz = motor_sizing(robot, [path], duration, law=args.law, rule=args.rule,
                          samples=samples, model=args.model,
                          solver=args.solver, rtol=rtol, torque_cap=cap, orientation=orientation)
    except ValueError as exc:  # a law the path's pieces refuse; the message names its field
        raise CLIError(str(exc)) from None
    t_free = sz.min_duration_unbounded
    if args.json:
        print_json({"torque_max [N m]": sz.torque, "infeasible_at [N m]": sz.lower, "status": sz.status,
                    "binding": sz.binding, "min_duration_unbounded_torque [s]": None if sz.status == "ok" else t_free,
                    "checks": sz.checks, "duration [s]": duration, "law": args.law, "rule": args.rule})
    elif sz.status == "ok":
        print(f"smallest motor torque for the {duration:g} s {args.law} law ({args.rule} rule): {sz.torque:.6g} N m "
              f"(not feasible at {sz.lower:.6g} N m; {sz.checks} law checks)")
    elif sz.binding == "tension_limits":
        shortest = ("no duration of the law is feasible along this path even with unbounded torque"
                    if t_free == float("inf") else
                    f"with unbounded torque the shortest {args.law} law is {t_free:.4g} s ({args.rule} rule)")
        print(f"the {duration:g} s {args.law} law is not feasible with any torque: the tension limits bind; {shortest}")
    else:
        print(f"the {duration:g} s {args.law} law is not feasible ({args.rule} rule) with any torque up to "
              f"{sz.lower:.6g} N m (--torque-cap binds: with unbounded torque the tension limits allow {t_free:.4g} s)")
    return 0 if sz.status == "ok" else 1
