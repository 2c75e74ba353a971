"""``cdpr workspace orientation``: the orientation workspace of a spatial rigid robot (see
:mod:`cdpr.studies.orientation`).

Positions on a 3-D grid of the frame, each tested over a set of orientations (a grid, or
``--sample K`` uniform orientations, within ``--tilt-max`` and ``--yaw-max``): held at rest within
the tension and torque limits, and the guaranteed acceleration worst-cased over the orientations
and the three axes. Chunks of positions are the tasks, run serially, in ``--jobs`` local
processes or on Dask (``--scheduler`` / ``--workers``). Prints a summary (size, time, rate per
core), and when no position is held at every orientation, why (the orientation and the cable
limit that fail first: :mod:`cdpr.studies.orientation`); ``--out`` writes the arrays (.npz),
``--figure`` slices at a few heights on one colour scale, ``--json`` the summary on stdout.
"""

from __future__ import annotations

import math

from .._numbers import parse_number
from ..robot import _show
from ._engine import add_engine_arguments
from .common import CLIError, FIGURE_FORMATS, add_robot_arguments, load_robot_from_args, output_file


def register(sub):
    p = sub.add_parser("workspace", help="workspace studies that fan out: the orientation workspace of a 6-dof robot")
    inner = p.add_subparsers(dest="workspace_command", metavar="ACTION", parser_class=type(p))
    inner.required = True
    o = inner.add_parser("orientation", help="positions on a 3-D grid over a set of orientations (spatial rigid robots)")
    add_robot_arguments(o)
    o.add_argument("--resolution", default="8,6,4", metavar="NX,NY,NZ", help="cells along x, y, z (default 8,6,4)")
    o.add_argument("--tilt-max", default="0.0524", metavar="RAD", help="largest tilt of the platform's z axis [rad] (default 0.0524: 3 deg)")
    o.add_argument("--yaw-max", default="0.349", metavar="RAD", help="largest yaw about it, either way [rad] (default 0.349: 20 deg)")
    o.add_argument("--tilt-steps", default="3", metavar="N", help="tilts of the grid, from 0 (default 3)")
    o.add_argument("--azimuth-steps", default="4", metavar="N", help="azimuths of each non-zero tilt (default 4)")
    o.add_argument("--yaw-steps", default="3", metavar="N", help="yaws of the grid (default 3)")
    o.add_argument("--sample", default=None, metavar="K", help="K uniformly sampled orientations instead of the grid")
    o.add_argument("--seed", default="0", metavar="S", help="seed of --sample (default 0)")
    o.add_argument("--chunk", default="auto", metavar="P",
                   help="positions per task, or auto (default): tasks of about a second of measured cost, "
                        "and serially when the workers would not repay their start")
    o.add_argument("--model", default="full", choices=("full", "simplified"), help="procedure of the index (default full)")
    o.add_argument("--solver", default="fast", choices=("reference", "fast"), help="LP backend (default fast)")
    add_engine_arguments(o, batch=None)
    o.add_argument("--out", default=None, metavar="FILE", help="write the arrays (.npz)")
    o.add_argument("--figure", default=None, metavar="FILE", help="write slices at a few heights (.png, .svg or .pdf)")
    o.add_argument("--force", action="store_true", help="overwrite existing --out / --figure files")
    o.add_argument("--json", action="store_true", help="the summary as one JSON object on stdout")
    o.set_defaults(run=run)


def _angle(option: str, text) -> float:
    try:
        v = parse_number(text)
    except ValueError:
        raise CLIError(f"{option}: expected an angle [rad], got {_show(text)}") from None
    if not (math.isfinite(v) and 0 <= v <= math.pi):
        raise CLIError(f"{option}: expected an angle in [0, pi] rad, got {_show(text)}")
    return v


def run(args) -> int:
    from ..engine import EngineError
    from ..studies.orientation import (_reason_text, check_workspace_size, orientation_count, orientation_set,
                                       orientation_workspace)
    from ._engine import batch_option, engine_options, parallel_asked, progress_for
    from .common import positive_int, print_json, write_figure

    robot = load_robot_from_args(args)
    if robot.motion != "spatial-rigid":
        raise CLIError(f"ROBOT: the orientation workspace needs a spatial-rigid robot, this one is {robot.motion}")
    parts = str(args.resolution).split(",")
    if len(parts) != 3:
        raise CLIError(f"--resolution: expected NX,NY,NZ (whole numbers >= 1), got {_show(args.resolution)}")
    res = tuple(positive_int("--resolution", t) for t in parts)
    tilt, yaw = _angle("--tilt-max", args.tilt_max), _angle("--yaw-max", args.yaw_max)
    sample = None if args.sample is None else positive_int("--sample", args.sample)
    steps = dict(tilt_steps=positive_int("--tilt-steps", args.tilt_steps),
                 azimuth_steps=positive_int("--azimuth-steps", args.azimuth_steps),
                 yaw_steps=positive_int("--yaw-steps", args.yaw_steps), sample=sample)
    check_workspace_size(res, orientation_count(tilt, yaw, **steps))  # before the orientations are made
    O = orientation_set(tilt, yaw, **steps, seed=positive_int("--seed", args.seed, minimum=0))
    chunk = batch_option("--chunk", args.chunk, "positions")
    engine = engine_options(args)
    out = output_file("--out", args.out, args.force, (".npz",))
    fig_path = output_file("--figure", args.figure, args.force, FIGURE_FORMATS)
    try:
        ws = orientation_workspace(robot, res, O, chunk=chunk, model=args.model, solver=args.solver,
                                   progress=progress_for(args, "cdpr workspace orientation", "tasks"), **engine)
    except EngineError as exc:
        raise CLIError(f"--{exc}") from None
    s = ws.summary()
    if out is not None:
        ws.save(out)
    if fig_path is not None:
        write_figure(ws.plot_slices(), fig_path)
    if args.json:
        print_json(s)
        return 0
    best = s["accel_worst_max [m/s^2]"]
    print(f"{robot.name}: {s['positions']} positions x {s['orientations']} orientations = {s['evaluations']} "
          f"evaluations (x {s['directions']} directions of the index, both ways), {s['tasks']} tasks")
    print(f"held at rest at every orientation: {100 * s['share_feasible']:.1f} % of the positions; "
          f"worst guaranteed acceleration > 0: {100 * s['share_accel_worst_positive']:.1f} %"
          + ("" if best is None else f", at best {best:.4g} m/s^2"))
    rate = s["rate [evaluations/s/core]"]
    print(f"{s['elapsed [s]']:.3g} s on {s['cores']} core(s) ({s['engine']})"
          + ("" if rate is None else f": {rate:.3g} position-orientations per second per core"))
    if ws.engine_note is not None and parallel_asked(engine):
        print(f"engine: {ws.engine_note}")
    if ws.empty_reason is not None:
        print(f"why none is held at every orientation: {_reason_text(ws.empty_reason)}")
    for name, path in (("arrays", out), ("figure", fig_path)):
        if path is not None:
            print(f"{name}: {path}")
    return 0
