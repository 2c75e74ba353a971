"""``cdpr index``: the guaranteed-acceleration index along a path (a segment, or any path file)."""

from __future__ import annotations

import time

import numpy as np

from ..robot import _show
from .common import (
    CLIError,
    add_robot_arguments,
    check_in_frame,
    format_table,
    load_robot_from_args,
    parse_vector,
    positive_int,
    print_json,
)

DEFAULT_START = "1.5,4"
DEFAULT_END = "4,1"
# Rows shown by the text table without --all; the JSON output always has every point.
_TABLE_ROWS = 25


def add_path_arguments(p, with_points=True):
    p.add_argument("--path", default=None, metavar="FILE",
                   help="a path file (format cdpr-path/1: line, arc, polyline, spline, turn, segments); "
                        "exclusive with --start/--end")
    p.add_argument("--start", default=None, metavar="X,Y[,Z]", help=f"path start [m] (default {DEFAULT_START} in the plane)")
    p.add_argument("--end", default=None, metavar="X,Y[,Z]", help=f"path end [m] (default {DEFAULT_END} in the plane)")
    p.add_argument("--orientation", default=None, metavar="ANGLES",
                   help="fixed platform orientation of a rigid body: angle [rad] (plane) or rotation vector rx,ry,rz [rad] "
                        "(with --start/--end; a path file sets its own)")


def add_polygons_argument(p):
    p.add_argument("--polygons", action="store_true",
                   help="read the index off the admissible (u, x) polygon of each point instead of solving its LPs "
                        "(the same values to rounding; faster with the compiled kernels, cdpr[fast])")


def polygons_mode(args):
    """The context of a run with ``--polygons``: the compiled kernels whatever the batch's size
    (asked for the fast path, the second of loading them is worth it; ``CDPR_NUMBA`` still rules)."""
    import contextlib

    from .. import _numba

    return _numba.mode("on") if args.polygons else contextlib.nullcontext()


def add_solver_argument(p):
    from ..solvers import DEFAULT_SOLVER

    p.add_argument("--solver", default=None, choices=("reference", "fast"),
                   help=f"LP backend: 'fast' (batched, exact) or 'reference' (HiGHS, one call per LP) "
                        f"(default {DEFAULT_SOLVER})")


def path_from_args(robot, args):
    """Start, end (checked inside the frame and distinct) and orientation from the arguments."""
    if robot.d == 3 and (args.start is None or args.end is None):
        raise CLIError("--start/--end: a spatial robot needs both, as X,Y,Z [m]")
    start = parse_vector("--start", DEFAULT_START if args.start is None else args.start, robot.d)
    end = parse_vector("--end", DEFAULT_END if args.end is None else args.end, robot.d)
    check_in_frame(robot, "--start", start)
    check_in_frame(robot, "--end", end)
    if np.allclose(start, end, rtol=0, atol=1e-12):
        raise CLIError(f"--end: ({', '.join(f'{x:g}' for x in end)}) m coincides with --start; a path needs a length > 0 m")
    orientation = None
    if args.orientation is not None:
        if not robot.is_rigid:
            raise CLIError("--orientation: only for rigid-body platforms (this one is a point)")
        orientation = parse_vector("--orientation", args.orientation, robot.rotational_dof, "rad")
    return start, end, orientation


def path_object_from_args(robot, args):
    """The path (a path file's, or the segment of ``--start``/``--end``) and the fixed orientation.

    Returns ``(path, orientation)``; the path is checked against the robot (dimension, frame,
    a turning path only for a rigid platform) before anything is computed. A path file carries
    its own orientation, so ``--orientation`` goes only with ``--start``/``--end``.
    """
    from ..paths import PathError, check_path, load_path
    from ..trajectory import StraightPath

    if getattr(args, "path", None) is None:
        start, end, orientation = path_from_args(robot, args)
        return StraightPath(start, end), orientation
    if args.start is not None or args.end is not None:
        raise CLIError("--path: give either --path or --start/--end, not both")
    if args.orientation is not None:  # a path carries its orientation (zero unless its file says otherwise)
        raise CLIError("--orientation: not with --path; put the orientation in the path file (its orientation "
                       "key: an angle [rad] in the plane, a rotation vector [rad] in space)")
    try:
        path = load_path(args.path)
        check_path(robot, path)
    except PathError as exc:
        raise CLIError(f"--path {args.path}: {exc}") from None
    return path, None


def describe_path(path) -> str:
    """``(1.5, 4) -> (4, 1) m`` for a segment, ``arc, 3.1416 m`` for any other path."""
    from ..trajectory import StraightPath

    if isinstance(path, StraightPath):
        fmt = lambda v: "(" + ", ".join(f"{x:g}" for x in np.round(v, 6)) + ")"  # noqa: E731
        return f"{fmt(path.start)} -> {fmt(path.end)} m"
    stops = len(path.stops) - 2
    return f"{path.kind} path, {path.length:.6g} {path.unit}" + (f", {stops} stop(s) inside" if stops > 0 else "")


def register(sub):
    p = sub.add_parser("index", help="maximum guaranteed acceleration and speed ranges along a path (--path, or --start to --end)")
    add_robot_arguments(p)
    add_path_arguments(p)
    p.add_argument("--points", default="101", metavar="N", help="number of points on the path (default 101)")
    p.add_argument("--all", action="store_true", help=f"print every point (default: about {_TABLE_ROWS} evenly spaced)")
    p.add_argument("--model", default="full", choices=("full", "simplified"), help="procedure of sec. 3.4 (default full)")
    p.add_argument("--speed", default=None, metavar="V",
                   help="instead of the thesis pair: the largest and smallest path acceleration guaranteed over "
                        "the whole speed range [0, V] [m/s, or rad/s on a rotation-only path]")
    add_solver_argument(p)
    add_polygons_argument(p)
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(run=run)


def run(args) -> int:
    from ..indices import index_along_path
    from ..trajectory import StraightPath

    robot = load_robot_from_args(args)
    path, orientation = path_object_from_args(robot, args)
    points = positive_int("--points", args.points, minimum=2)
    if args.speed is not None:
        if args.polygons:
            raise CLIError("--polygons: not with --speed (the trade-off over a speed range is solved by its LPs)")
        return _run_speed(args, robot, path, orientation, points)
    method = "polygon" if args.polygons else "lp"
    t0 = time.perf_counter()
    with polygons_mode(args):
        if isinstance(path, StraightPath):
            res = index_along_path(robot, path.start, path.end, points, orientation=orientation, model=args.model,
                                   solver=args.solver, method=method)
        else:
            res = index_along_path(robot, path, points=points, orientation=orientation, model=args.model,
                                   solver=args.solver, method=method)
    elapsed = time.perf_counter() - t0
    note = unbounded_note(robot, res.status)
    if args.json:
        out = res.to_dict(lazy=True)  # per-point lists made while written
        out["compute_seconds"] = elapsed
        if note:
            out["note"] = note
        print_json(out)
        return 0
    print(f"{robot.name}: guaranteed acceleration along {describe_path(path)}, "
          f"{args.model} model, {points} points ({elapsed:.3f} s)")
    step = 1 if args.all else max(1, points // _TABLE_ROWS)
    shown = list(range(0, points, step)) + ([points - 1] if (points - 1) % step else [])
    columns = [
        fixed_column(res.s[shown]),
        [", ".join(c) for c in zip(*(fixed_column(res.positions[shown, k]) for k in range(res.positions.shape[1])))],
        fixed_column(res.accel_max[shown]), fixed_column(res.speed_max_accel[shown]),
        fixed_column(res.accel_min[shown]), fixed_column(res.speed_max_decel[shown]),
        [str(res.status[i]) for i in shown],
    ]
    print(format_table(["s [m]", "position [m]", "a_max [m/s^2]", "v_max,acc [m/s]", "a_min [m/s^2]",
                        "v_max,dec [m/s]", "status"], list(zip(*columns))))
    if len(shown) < points:
        print(f"({len(shown)} of {points} points shown: one in {step} and the last; --all prints every point, "
              f"--json gives all with tensions and torques)")
    if note:
        print(note)
    if res.friction is not None:
        _print_friction(robot, res.friction, ("iterations_accel", "iterations_decel"), "passes per speed range")
    return 0


def _print_friction(robot, friction, counts, what) -> None:
    """Print the friction line: the friction note, and when friction was not solved exactly the
    most passes its iteration took (the largest of ``friction[counts[0]]`` and
    ``friction[counts[1]]``, each pass named ``what``)."""
    from .common import friction_note

    extra = ""
    if not friction["exact"]:
        its = np.concatenate([friction[counts[0]], friction[counts[1]]])
        extra = f"; up to {int(np.max(its))} {what}"
    print(friction_note(robot, friction["exact"]) + extra)


def _run_speed(args, robot, path, orientation, points) -> int:
    """``--speed V``: the acceleration guaranteed over the whole speed range [0, V] at each point."""
    from ..indices.tradeoff import acceleration_tradeoff

    if orientation is not None:
        raise CLIError("--speed: with --orientation not supported yet; put the orientation in a path file")
    V = float(parse_vector("--speed", args.speed, 1, "m/s")[0])
    if not V >= 0:
        raise CLIError(f"--speed: expected a speed >= 0 [m/s], got {_show(args.speed)}")
    t0 = time.perf_counter()
    res = acceleration_tradeoff(robot, path, [V], points=points, model=args.model, solver=args.solver)
    elapsed = time.perf_counter() - t0
    if args.json:
        print_json({"s": res.s, "position": res.positions, "speed": V, "accel_max": res.accel_max[:, 0],
                    "accel_min": res.accel_min[:, 0], "status": res.status, "unit": res.unit,
                    "model": res.model, "solver": res.solver, "compute_seconds": elapsed,
                    **({"friction": {k: (v[:, 0] if isinstance(v, np.ndarray) else v) for k, v in res.friction.items()}}
                       if res.friction is not None else {})})
        return 0
    u = res.unit
    print(f"{robot.name}: path acceleration guaranteed at every speed in [0, {V:g}] {u}/s along "
          f"{describe_path(path)}, {args.model} model, {points} points ({elapsed:.3f} s)")
    step = 1 if args.all else max(1, points // _TABLE_ROWS)
    shown = list(range(0, points, step)) + ([points - 1] if (points - 1) % step else [])
    columns = [fixed_column(res.s[shown]), fixed_column(res.accel_max[shown, 0]), fixed_column(res.accel_min[shown, 0]),
               [str(res.status[i]) for i in shown]]
    print(format_table([f"s [{u}]", f"largest [{u}/s^2]", f"smallest [{u}/s^2]", "status"], list(zip(*columns))))
    if len(shown) < points:
        print(f"({len(shown)} of {points} points shown; --all prints every point; '-': no acceleration holds "
              f"over the whole range there)")
    if res.friction is not None:
        _print_friction(robot, res.friction, ("passes_max", "passes_min"), "interval-halving passes")
    return 0


def fixed_column(values, digits: int = 6) -> list[str]:
    """One column of numbers with the same count of decimals, so that the points line up: enough
    for ``digits`` significant digits of the largest finite magnitude (``-`` for NaN, ``unbounded``
    for ``inf``)."""
    v = np.asarray(values, dtype=float)
    fin = np.abs(v[np.isfinite(v)])
    top = float(fin.max()) if fin.size else 0.0
    whole = int(np.floor(np.log10(top))) + 1 if top > 0 else 1  # digits before the point (<= 0 below 0.1)
    decimals = min(max(digits - whole, 0), 12)
    out = []
    for x in v:
        if np.isnan(x):
            out.append("-")
        elif np.isinf(x):
            out.append("unbounded" if x > 0 else "-unbounded")
        else:
            out.append(f"{x:.{decimals}f}")
    return out


def unbounded_note(robot, status) -> str:
    """Why speed ranges are unbounded, or '' when none is."""
    if not np.any(np.asarray(status) == "unbounded"):
        return ""
    if not (robot.has_drum_inertia or robot.has_speed_limits):
        return ("unbounded: without drum inertia and motor speed limits (an ideal drive train) speed does not "
                "enter the limits of a translating platform; add drums and motors with --set "
                "defaults.drum_radius=R --set defaults.drum_inertia=I --set defaults.torque_max=C")
    return "unbounded: no torque or speed limit ends that speed range"
