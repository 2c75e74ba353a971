"""``cdpr check``: a motion law against the guaranteed-acceleration index (sec. 4.5).

Exit status 0 when the law is admissible by the rule of ``--rule`` (the exact rule by default;
``guaranteed`` by the index's rules ``hull`` and ``thesis``), 1 when it is not (the first
violation is printed: what the law needs, where, and the limit there), 2 for bad input, so that a
script or a test runner can use the answer. The verdict and the shortest duration name the rule.
"""

from __future__ import annotations

import math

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


def add_rule_argument(p):
    """``--rule`` of the commands that check a law (default the exact rule; the choices are
    :data:`cdpr.law_check.RULES`, not imported here to keep the parser light)."""
    p.add_argument("--rule", default="exact", choices=("exact", "hull", "thesis"),
                   help="'exact' (the whole admissible set of (a, v^2) at the law's speed; default), or the index's "
                        "speed ranges read as the guaranteed chord 'hull' or as the thesis reads them 'thesis' "
                        "(both can be far too conservative on curved paths)")


def rule_word(rule: str) -> str:
    """What a law within the limits of ``rule`` is: ``admissible`` (exact rule) or ``guaranteed``."""
    return "admissible" if rule == "exact" else "guaranteed"


def shortest_text(res, name: str | None = None) -> str:
    """The shortest duration of a :class:`cdpr.law_check.LawCheck`'s law shape in words, naming the
    rule: ``shortest admissible duration of the poly5 law (exact rule): 1.52004 s``, or that none
    (``min_duration`` infinite) or any (zero: nothing limits it) is."""
    word, law = rule_word(res.rule), name or f"the {res.law_name} law"
    T = res.min_duration
    if not math.isfinite(T):
        return (f"no duration of {law} is {word} ({res.rule} rule): at no duration does this law shape stay "
                "within the limits at every sample")
    if T <= 0:
        return f"every duration of {law} is {word} ({res.rule} rule): nothing limits this law shape"
    return f"shortest {word} duration of {law} ({res.rule} rule): {T:.6g} s"


#: How much slower than itself a law with no duration within its rule's limits is checked again,
#: to say where it leaves them however slowly it runs (its speeds 10^-4, accelerations 10^-8 times).
SLOWER = 1e4


def where_no_duration(robot, path, law, res, **kw) -> str:
    """Where a law shape with no duration within ``res.rule``'s limits leaves them however slowly
    it runs: the first violation of the same shape at :data:`SLOWER` times its duration (the
    same samples and positions), in words; ``''`` when that law is within them (no single sample
    is to blame) or cannot be made. ``kw``: the other arguments of the check."""
    from ..law_check import check_law

    try:
        slow = check_law(robot, path, law.scaled(duration=law.duration * SLOWER), rule=res.rule, **kw)
    except ValueError:
        return ""
    fv = slow.first_violation
    if fv is None:
        return ""
    at = f"even at {SLOWER:g} times its duration it leaves them first at s = {fv['s']:.6g} m, "
    if fv.get("value") is None:
        return at + f"where the index has no value ({fv['limit']})"
    if fv["limit"] in ("accel_max", "accel_min"):
        name = "a_max" if fv["limit"] == "accel_max" else "a_min"
        return at + f"where it needs a = {fv['value']:.6g} m/s^2 against {name} = {fv['bound']:.6g} m/s^2"
    return (at + f"where the largest speed {rule_word(res.rule)} for its acceleration is {fv['bound']:.6g} m/s "
            f"(the law's {fv['value']:.6g} m/s)")


def register(sub):
    p = sub.add_parser("check", help="check a motion law against its limits (exact rule) or the index; shortest duration",
                       epilog="exit status: 0 the law is admissible by --rule (guaranteed with hull, thesis), 1 it is not, "
                              "2 bad input")
    add_robot_arguments(p)
    add_path_arguments(p)
    add_law_arguments(p)
    p.add_argument("--samples", default="501", metavar="N", help="samples of the law in time (default 501)")
    p.add_argument("--model", default="full", choices=("full", "simplified"),
                   help="procedure of sec. 3.4 for the index: the full model or the simplified one-dof model "
                        "of the straight line (default full)")
    add_rule_argument(p)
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
    word = rule_word(args.rule)
    print(f"verdict: {'feasible' if res.feasible else 'NOT ' + word} ({args.rule} rule)")
    if math.isinf(res.min_duration):
        where = where_no_duration(robot, path, law, res, samples=samples, model=args.model,
                                  orientation=orientation, solver=args.solver)
        print(shortest_text(res) + (f"; {where}" if where else ""))
    else:
        print(shortest_text(res))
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


def violation_text(fv: dict, rule: str = "exact") -> str:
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
