"""``cdpr check``: a motion law against the guaranteed-acceleration index (sec. 4.5).

Exit status 0 when the law is guaranteed (``admissible`` with ``--rule exact``), 1 when it is
not (the first violation is printed: what the law needs, where, and the limit there), 2 for bad
input, so that a script or a test runner can use the answer.
"""

from __future__ import annotations

from .._numbers import parse_number
from .common import CLIError, add_robot_arguments, load_robot_from_args, positive_float, positive_int, print_json
from .index import add_path_arguments, add_solver_argument, path_object_from_args


def add_law_arguments(p):
    p.add_argument("--law", default="poly5", choices=("poly5", "trapezoid"), help="motion law (default poly5)")
    p.add_argument("--duration", default="1.54", metavar="T", help="duration of the law [s] (default 1.54)")


def law_from_args(args, path):
    """The law of ``--law``, ``--duration`` (and ``--accel-fraction`` where the command has it)
    along ``path`` (a path object, or a length [m] for a straight one)."""
    from ..trajectory import make_law, make_path_law

    duration = positive_float("--duration", args.duration, "s")
    params = {}
    fraction = getattr(args, "accel_fraction", None)
    if fraction is not None:
        if args.law != "trapezoid":
            raise CLIError("--accel-fraction: only for --law trapezoid")
        try:
            params["accel_fraction"] = parse_number(fraction)
        except ValueError:
            raise CLIError(f"--accel-fraction: expected a number in (0, 0.5], got {fraction!r}") from None
    try:
        if isinstance(path, (int, float)):
            return make_law(args.law, duration=duration, length=float(path), **params)
        return make_path_law(args.law, path, duration, **params)
    except ValueError as exc:  # the library names its parameter: name the option instead
        name, _, rest = str(exc).partition(":")
        raise CLIError(f"--{name.replace('_', '-')}: {rest.strip()}") from None


def path_and_law_from_args(robot, args):
    """The path, the platform's orientation and the law of the law commands (check, torques,
    simulate, optimal): on a path with stops inside, one rest-to-rest law per piece."""
    path, orientation = path_object_from_args(robot, args)
    return path, orientation, law_from_args(args, path)


def register(sub):
    p = sub.add_parser("check", help="check a motion law against the index; shortest guaranteed duration",
                       epilog="exit status: 0 the law is guaranteed (admissible with --rule exact), 1 it is not, "
                              "2 bad input")
    add_robot_arguments(p)
    add_path_arguments(p)
    add_law_arguments(p)
    p.add_argument("--samples", default="501", metavar="N", help="samples of the law in time (default 501)")
    p.add_argument("--model", default="full", choices=("full", "simplified"),
                   help="procedure of sec. 3.4 for the index: the full model or the simplified one-dof model "
                        "of the straight line (default full)")
    p.add_argument("--rule", default="hull", choices=("hull", "thesis", "exact"),
                   help="how speed ranges apply: 'hull' (guaranteed, default), the thesis's reading, or 'exact' (the whole admissible set of (a, v^2))")
    add_solver_argument(p)
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(run=run)


def run(args) -> int:
    from ..law_check import check_law

    robot = load_robot_from_args(args)
    samples = positive_int("--samples", args.samples, minimum=2)
    path, orientation, law = path_and_law_from_args(robot, args)
    res = check_law(robot, path, law, samples=samples, model=args.model, rule=args.rule,
                    orientation=orientation, solver=args.solver)
    if args.json:
        d = res.to_dict()
        print_json({k: d[k] for k in ("feasible", "min_duration", "duration", "law", "rule",
                                      "first_violation", "margins", "friction") if k in d})
        return 0 if res.feasible else 1
    print(f"{robot.name}: {law.name} law, {law.duration:g} s over {path.length:.4f} m ({samples} samples, {args.rule} rule)")
    word = "admissible" if args.rule == "exact" else "guaranteed"
    print(f"verdict: {'feasible' if res.feasible else 'NOT ' + word}")
    print(f"shortest {word} duration: {res.min_duration:.6g} s")
    m = {k: "" if v is None else f"{v:.6g}" for k, v in res.margins.items()}
    at = " (bounds at the law's speed)" if args.rule == "exact" else ""
    if res.margins["accel_max"] is None:  # every sample's index point infeasible
        print(f"margins{at}: none (no point of the index solved)")
    else:
        print(f"margins{at}: a_max - a >= {m['accel_max']} m/s^2, a - a_min >= {m['accel_min']} m/s^2, "
              f"speed limit - v >= {m['speed']} m/s")
    if res.first_violation:
        print("first violation: " + violation_text(res.first_violation, args.rule))
    if robot.has_friction:
        from .common import friction_note

        exact = res.friction["exact"] if res.friction else not res.index.friction or res.index.friction["exact"]
        print(friction_note(robot, exact))
    return 0 if res.feasible else 1


def violation_text(fv: dict, rule: str = "hull") -> str:
    """``the law needs a = 10.0047 m/s^2 at t = 0.303 s, s = 0.232228 m; the limit there is
    a_max = 9.99857 m/s^2``: which number is the law's and which the limit, with units."""
    where = f"t = {fv['time']:.6g} s, s = {fv['s']:.6g} m"
    if fv.get("value") is None:
        return f"at {where} the index has no value ({fv['limit']}): no acceleration is guaranteed there"
    at_speed = " at the law's speed" if rule == "exact" else ""
    if fv["limit"] in ("accel_max", "accel_min"):
        name = "a_max" if fv["limit"] == "accel_max" else "a_min"
        return (f"the law needs a = {fv['value']:.6g} m/s^2 at {where}; "
                f"the limit there{at_speed} is {name} = {fv['bound']:.6g} m/s^2")
    what = "admissible" if rule == "exact" else "guaranteed"
    return (f"the law moves at v = {fv['value']:.6g} m/s at {where}; the largest speed {what} there for "
            f"its acceleration is {fv['bound']:.6g} m/s")
