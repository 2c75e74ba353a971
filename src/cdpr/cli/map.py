"""``cdpr map``: the guaranteed-acceleration index over a grid of the workspace.

One direction (``--direction``) maps a_max, a_min, their speed ranges and the max-force index;
without it the map is the worst case over ``--worst K`` directions of the plane (default 16).
Prints a summary; ``--out`` writes the figure (.png, .svg or .pdf), ``--csv`` one row per cell,
``--json`` puts everything on stdout. Files are written whole or not at all, and an existing file
is kept unless ``--force``.

Exit status 0, or with ``--require-accel A`` 0 when every cell of the map guarantees ``A`` and 1
when some cell does not (a cell without a value does not); 2 for bad input.
"""

from __future__ import annotations


import numpy as np

from ..robot import _show
from .common import (
    require_elastic,
    CLIError,
    add_dpi_argument,
    add_robot_arguments,
    dpi_from_args,
    format_table,
    load_robot_from_args,
    FIGURE_FORMATS,
    output_file,
    parse_vector,
    positive_int,
    print_json,
    write_figure,
)
from .index import add_polygons_argument, add_solver_argument, polygons_mode

#: Most cells along one axis of a map.
MAX_RESOLUTION = 1000


def register(sub):
    from ..elastic import ELASTIC_QUANTITIES
    from ..workspace import DIRECTION_QUANTITIES, WORST_QUANTITIES

    p = sub.add_parser("map", help="workspace map of the guaranteed acceleration (one direction or the worst case)",
                       epilog="exit status: 0 done, or with --require-accel A: 0 every cell of the map guarantees A, "
                              "1 some cell does not; 2 bad input")
    add_robot_arguments(p)
    p.add_argument("--direction", default=None, metavar="DX,DY[,DZ]",
                   help="direction of motion; maps a_max, a_min, speed ranges and max force along it")
    p.add_argument("--worst", default=None, metavar="K",
                   help="worst case over K directions of the map's plane, an even number >= 4 (default 16 without --direction)")
    p.add_argument("--resolution", default="50", metavar="NX[,NY]", help="cells along x and y (default 50)")
    p.add_argument("--x-range", default=None, metavar="A,B", help="extent along the plane's first axis [m] (default: the frame)")
    p.add_argument("--y-range", default=None, metavar="A,B", help="extent along the plane's second axis [m] (default: the frame)")
    p.add_argument("--plane", default="xy", choices=("xy", "xz", "yz"), help="coordinate plane of a spatial robot's map (default xy)")
    p.add_argument("--level", default=None, metavar="C",
                   help="third coordinate of a spatial robot's map [m] (default: the frame's middle)")
    p.add_argument("--orientation", default=None, metavar="ANGLES",
                   help="fixed orientation of a rigid platform: angle [rad] (plane) or rotation vector rx,ry,rz [rad]")
    p.add_argument("--model", default="full", choices=("full", "simplified"), help="procedure of sec. 3.4 (default full)")
    add_solver_argument(p)
    add_polygons_argument(p)
    p.add_argument("--quantity", default=None, metavar="Q",
                   choices=tuple(DIRECTION_QUANTITIES) + tuple(WORST_QUANTITIES) + tuple(ELASTIC_QUANTITIES),
                   help="quantity drawn by --out: with --direction one of " + ", ".join(DIRECTION_QUANTITIES)
                        + " (default accel_max); for the worst case one of " + ", ".join(WORST_QUANTITIES)
                        + " (default accel_worst); for elastic cables " + " or ".join(ELASTIC_QUANTITIES))
    p.add_argument("--method", default="lp", metavar="M",
                   help="tension distribution at rest for --quantity frequency|stiffness (elastic cables; default lp)")
    p.add_argument("--drums", default="locked", choices=("locked", "free"),
                   help="drums locked or free (constant motor torque) for --quantity frequency (default locked)")
    p.add_argument("--require-accel", default=None, metavar="A",
                   help="also report the share of cells guaranteeing at least A [m/s^2] (a_max >= A, and a_min <= -A)")
    p.add_argument("--out", default=None, metavar="FILE", help="write the figure (.png, .svg or .pdf)")
    p.add_argument("--csv", default=None, metavar="FILE", help="write one row per cell, units in the headers")
    add_dpi_argument(p)
    p.add_argument("--force", action="store_true", help="overwrite existing --out / --csv files")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(run=run)


def _range(option: str, text):
    if text is None:
        return None
    v = parse_vector(option, text, 2)
    if v[0] >= v[1]:
        raise CLIError(f"{option}: the first value must be below the second, got {_show(text)} m")
    return v


def _number(option: str, text, unit: str) -> float | None:
    if text is None:
        return None
    return float(parse_vector(option, text, 1, unit)[0])


def run(args) -> int:
    from ..workspace import DIRECTION_QUANTITIES, WORST_QUANTITIES, workspace_map

    robot = load_robot_from_args(args)
    # every argument is checked before anything is computed or written
    if args.direction is not None and args.worst is not None:
        raise CLIError("--worst: give either --direction or --worst, not both")
    direction = None
    if args.direction is not None:
        direction = parse_vector("--direction", args.direction, robot.d, "-")
        if not np.any(direction):
            raise CLIError(f"--direction: must be a non-zero vector, got {_show(args.direction)}")
    worst = None if direction is not None else positive_int("--worst", "16" if args.worst is None else args.worst, minimum=4, maximum=360)
    if worst is not None and worst % 2:
        raise CLIError(f"--worst: expected an even number of directions (they come in opposite pairs), got {worst}")
    parts = str(args.resolution).split(",")
    if len(parts) not in (1, 2):
        raise CLIError(f"--resolution: expected NX or NX,NY (whole numbers >= 2), got {_show(args.resolution)}")
    resolution = [positive_int("--resolution", t, minimum=2, maximum=MAX_RESOLUTION) for t in parts]
    orientation = None
    if args.orientation is not None:
        if not robot.is_rigid:
            raise CLIError("--orientation: only for rigid-body platforms (this one is a point)")
        orientation = parse_vector("--orientation", args.orientation, robot.rotational_dof, "rad")
    from ..elastic import ELASTIC_QUANTITIES

    elastic = args.quantity in ELASTIC_QUANTITIES
    if elastic:
        return _run_elastic(args, robot, direction, resolution, orientation)
    quantities = DIRECTION_QUANTITIES if direction is not None else WORST_QUANTITIES
    quantity = args.quantity or ("accel_max" if direction is not None else "accel_worst")
    if quantity not in quantities:
        raise CLIError(f"--quantity: {_show(quantity)} is not in this map; expected one of {', '.join(quantities)}")
    require = _number("--require-accel", args.require_accel, "m/s^2")
    if require is not None and require < 0:
        raise CLIError(f"--require-accel: expected a number >= 0 m/s^2, got {_show(args.require_accel)}")
    dpi = dpi_from_args(args)
    out = output_file("--out", args.out, args.force, FIGURE_FORMATS)
    csv_path = output_file("--csv", args.csv, args.force)
    if out is not None and csv_path is not None and out.resolve() == csv_path.resolve():
        raise CLIError("--csv: the same file as --out")
    try:
        with polygons_mode(args):
            wmap = workspace_map(
                robot, direction, directions=worst, resolution=resolution if len(resolution) == 2 else resolution[0],
                x_range=_range("--x-range", args.x_range), y_range=_range("--y-range", args.y_range), plane=args.plane,
                level=_number("--level", args.level, "m"), orientation=orientation, model=args.model,
                solver=args.solver, method="polygon" if args.polygons else "lp",
            )
    except ValueError as exc:  # the grid against the frame, named by the library's argument
        raise CLIError(_option_name(str(exc))) from None
    shares = {}
    if require is not None:
        if direction is not None:
            shares = {"accel_max": wmap.share_at_least("accel_max", require),
                      "accel_min": wmap.share_at_least("accel_min", require)}
            both = (wmap.grid("accel_max") >= require) & (wmap.grid("accel_min") <= -require) & wmap.valid
            shares["both"] = float(np.mean(both))
        else:
            shares = {"accel_worst": wmap.share_at_least("accel_worst", require)}
    table = _csv_bytes(wmap) if csv_path is not None else None  # built before anything is written
    if out is not None:
        write_figure(wmap.plot(quantity), out, dpi=dpi)
    if table is not None:
        from ..files import write_bytes

        write_bytes(csv_path, table)
    if args.json:
        data = wmap.to_dict()
        if require is not None:
            data["require_accel"] = {"value": require, "share_of_cells": shares}
        print_json(data)
        return _status(shares)
    _print_summary(robot, wmap, require, shares, out, csv_path)
    return _status(shares)


def _status(shares: dict) -> int:
    """0, or with --require-accel: 0 when every cell meets it, 1 when some cell does not."""
    if not shares:
        return 0
    key = "both" if "both" in shares else "accel_worst"
    return 0 if shares[key] >= 1.0 else 1


def _run_elastic(args, robot, direction, resolution, orientation) -> int:
    """``--quantity frequency|stiffness``: the elastic platform over the grid (cdpr.elastic.stiffness_map)."""
    from ..elastic import stiffness_map
    from ..tensions import TENSION_METHODS

    require_elastic(robot, f"--quantity {args.quantity}")
    if args.worst is not None or args.require_accel is not None or args.polygons:
        raise CLIError(f"--quantity {args.quantity}: --worst, --require-accel and --polygons are for the acceleration maps")
    if args.quantity == "stiffness" and direction is None:
        raise CLIError("--quantity stiffness: needs --direction (the stiffness d^T K d along it)")
    if args.method not in TENSION_METHODS:
        raise CLIError(f"--method: expected one of {', '.join(TENSION_METHODS)}, got {_show(args.method)}")
    dpi = dpi_from_args(args)
    out = output_file("--out", args.out, args.force, FIGURE_FORMATS)
    csv_path = output_file("--csv", args.csv, args.force)
    try:
        wmap = stiffness_map(
            robot, direction, resolution=resolution if len(resolution) == 2 else resolution[0],
            x_range=_range("--x-range", args.x_range), y_range=_range("--y-range", args.y_range), plane=args.plane,
            level=_number("--level", args.level, "m"), orientation=orientation, method=args.method,
            drums=args.drums, solver=args.solver,
        )
    except ValueError as exc:
        raise CLIError(_option_name(str(exc))) from None
    table = _csv_bytes(wmap) if csv_path is not None else None
    if out is not None:
        write_figure(wmap.plot(args.quantity), out, dpi=dpi)
    if table is not None:
        from ..files import write_bytes

        write_bytes(csv_path, table)
    if args.json:
        print_json(wmap.to_dict())
        return 0
    words = {**_STATUS_WORDS, **{k: v.format(method=args.method) for k, v in _ELASTIC_STATUS_WORDS.items()}}
    _print_summary(robot, wmap, None, {}, out, csv_path, words)
    return 0


def _option_name(message: str) -> str:
    """The library's argument names as the command's options (``x_range: ...`` -> ``--x-range: ...``)."""
    for name in ("x_range", "y_range", "level", "plane", "resolution", "direction", "directions"):
        if message.startswith(name + ":"):
            option = "--worst" if name == "directions" else "--" + name.replace("_", "-")
            return option + message[len(name):]
    return message


def _csv_bytes(wmap):
    """The table's bytes in chunks of rows (checked now, formatted while written)."""
    from ..files import csv_chunks

    headers, cols = wmap.columns()
    return csv_chunks(headers, cols, comment=_caption(wmap))


def _caption(wmap) -> str:
    if wmap.direction is not None:
        what = f"direction {np.round(wmap.direction, 6).tolist()}"
    elif wmap.directions is not None:
        what = f"worst of {len(wmap.directions)} directions in the {wmap.plane_name} plane"
    else:
        what = f"{wmap.plane_name} plane"
    level = f", level {wmap.level:g} m" if wmap.level is not None else ""
    on = ", index on polygons" if wmap.method == "polygon" else ""
    return f"cdpr map: {wmap.robot.name}, {what}{level}, {wmap.model} model, {wmap.solver} solver{on}"


def _print_summary(robot, wmap, require, shares, out, csv_path, words=None):
    ny, nx = wmap.status.shape
    print(f"{_caption(wmap)}; {nx} x {ny} cells ({wmap.compute_seconds:.3f} s)")
    s = wmap.summary()
    statuses, counts = np.unique(wmap.status, return_counts=True)
    print("cells: " + ", ".join(f"{st} {c}" for st, c in zip(statuses, counts)))
    directions = getattr(wmap, "directions", None) if wmap.direction is None else None
    words = _STATUS_WORDS if words is None else words
    for st in statuses:
        if st in words:
            some = (f"in at least one of the {len(directions)} directions, "
                    if directions is not None and st in _PER_DIRECTION else "")
            print(f"  {st}: {some}{words[st]}")
    valid = int(np.sum(wmap.valid))
    print(f"over the {valid} cells with a value (median: half of them have less, half more):")
    rows = [[q, v["unit"], _f(v["min"]), _f(v["median"]), _f(v["max"])] for q, v in s["quantities"].items()]
    print(format_table(["quantity", "unit", "min", "median", "max"], rows))
    for q in s["quantities"]:
        print(f"  {q}: {_describe(q, wmap)}")
    from .index import unbounded_note

    note = unbounded_note(robot, wmap.status)
    if note:
        print(note)
    if require is not None:
        for k, v in shares.items():
            what = {"accel_max": f"a_max >= {require:g} m/s^2", "accel_min": f"a_min <= {-require:g} m/s^2",
                    "both": "both", "accel_worst": f"a_max >= {require:g} m/s^2 in every direction"}[k]
            print(f"share of cells with {what}: {100 * v:.1f} %")
        key = "both" if "both" in shares else "accel_worst"
        print(f"every cell guarantees {require:g} m/s^2: {'yes' if shares[key] >= 1.0 else 'no'}"
              f" (exit status {0 if shares[key] >= 1.0 else 1})")
    for label, path in (("figure", out), ("table", csv_path)):
        if path is not None:
            print(f"{label}: {path}")


#: What each cell status of an acceleration map means, in words.
_STATUS_WORDS = {
    "ok": "the index has a value",
    "unbounded": "a speed range has no upper end",
    "infeasible": "no tensions within their limits give a force along the line of motion, not even at rest "
                  "(near the frame's edges the minimum tensions pull across it): no acceleration is guaranteed",
    "singular": "the platform sits on an anchor or the cables lose rank: no wrench analysis is meaningful",
    "outside_frame": "the cell lies outside the robot's frame",
}
#: The cell statuses of a frequency or stiffness map (no line of motion there: the platform at rest).
_ELASTIC_STATUS_WORDS = {
    "ok": "the platform is held at rest: stiffness and natural frequencies have a value",
    "infeasible": "{method} finds no tension distribution within the tension limits that holds the platform at "
                  "rest here (against gravity, if any): no stiffness and no natural frequency",
    "singular": "the platform sits on an anchor or the cables lose rank: no stiffness",
}
# Statuses of a worst-case map that come from some of its directions.
_PER_DIRECTION = ("infeasible", "unbounded")


def _describe(quantity: str, wmap) -> str:
    from ..elastic import ELASTIC_QUANTITIES
    from ..workspace import DIRECTION_QUANTITIES, WORST_QUANTITIES

    known = {**DIRECTION_QUANTITIES, **WORST_QUANTITIES, **ELASTIC_QUANTITIES}
    text = known[quantity][0] if quantity in known else quantity
    if quantity == "direction_worst":
        a, b = wmap.plane_name
        text += f", from the {a} axis towards the {b} axis (the median of an angle is only a rough summary)"
    return text


def _f(x) -> str:
    if np.isnan(x):
        return "-"
    return f"{x:.6g}"
