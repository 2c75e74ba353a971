"""``cdpr export caspr``: a robot file as another tool's model files."""

from __future__ import annotations

from .common import add_robot_arguments, load_robot_from_args, print_json


def register(sub):
    p = sub.add_parser("export", help="write a robot as a CASPR model",
                       description="Write a robot as CASPR's two XML files (NAME_bodies.xml, NAME_cables.xml); "
                                   "cable_stiffness becomes CASPR's linear-spring K; what CASPR cannot hold (drums, motors, "
                                   "friction, cable mass, ...) is listed as dropped, per field with its cables.")
    fmt = p.add_subparsers(dest="format", metavar="FORMAT", parser_class=type(p))
    fmt.required = True
    c = fmt.add_parser("caspr", help="CASPR's bodies and cables XML files")
    add_robot_arguments(c)
    c.add_argument("--out", required=True, metavar="DIR", help="the folder for the two files (created with its parents if missing)")
    c.add_argument("--name", default=None, help="the model name, the files' prefix (default: the robot's name)")
    c.add_argument("--force", action="store_true", help="overwrite the two files if they exist")
    c.add_argument("--json", action="store_true", help="one JSON object on stdout")
    c.set_defaults(run=run)


def run(args) -> int:
    from ..interop import export_caspr

    robot = load_robot_from_args(args)
    bodies, cables, dropped = export_caspr(robot, args.out, name=args.name, force=args.force)
    if args.json:
        print_json({"bodies": str(bodies), "cables": str(cables), "dropped": dropped})
        return 0
    print(f"wrote {bodies} and {cables}")
    for line in dropped:
        print(f"dropped: {line}")
    return 0
