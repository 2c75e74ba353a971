"""``cdpr import caspr|wirex``: a robot file from another tool's model files."""

from __future__ import annotations

import os

from ..robot import _show
from .common import CLIError, output_file, print_json


def register(sub):
    p = sub.add_parser("import", help="write a robot file from a CASPR or WireX model",
                       description="Write a robot file from a CASPR model (bodies and cables XML) or a WireX "
                                   ".wcrfx file. The robot is validated before anything is written.")
    fmt = p.add_subparsers(dest="format", metavar="FORMAT", parser_class=type(p))
    fmt.required = True
    c = fmt.add_parser("caspr", help="a CASPR model: BODIES.xml CABLES.xml")
    c.add_argument("bodies", metavar="BODIES.xml", help="the model's *_bodies.xml")
    c.add_argument("cables", metavar="CABLES.xml", help="the model's *_cables.xml")
    c.add_argument("--cable-set", default=None, metavar="ID", help="the cable set (default: the file's default)")
    w = fmt.add_parser("wirex", help="a WireX robot: FILE.wcrfx")
    w.add_argument("file", metavar="FILE.wcrfx", help="the WireX robot file")
    for q in (c, w):
        q.add_argument("--out", required=True, metavar="ROBOT.yaml", help="the robot file to write")
        q.add_argument("--force", action="store_true", help="overwrite --out if it exists")
        q.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                       help="override a robot parameter, e.g. defaults.drum_radius=0.05 (repeatable)")
        q.add_argument("--json", action="store_true", help="one JSON object on stdout")
        q.set_defaults(run=run)


def run(args) -> int:
    from ..files import write_bytes
    from ..interop import import_caspr, import_wirex

    out = output_file("--out", args.out, args.force)
    inputs = (("BODIES.xml", args.bodies), ("CABLES.xml", args.cables)) if args.format == "caspr" else \
        (("FILE.wcrfx", args.file),)
    for label, given in inputs:  # --force would replace a model file by the robot file read from it
        if out.exists() and os.path.exists(given) and os.path.samefile(out, given):
            raise CLIError(f"--out: {_show(args.out)} is the input {label}; write the robot file elsewhere")
    if args.format == "caspr":
        model = import_caspr(args.bodies, args.cables, cable_set=args.cable_set)
        overrides = args.overrides
    else:
        model = import_wirex(args.file, overrides=args.overrides)
        overrides = ()  # already applied
    robot = model.robot(overrides)  # validated before anything is written
    text = model.to_yaml(overrides)
    if not text.strip():  # pragma: no cover
        raise CLIError("--out: nothing to write")
    write_bytes(out, text.encode("utf-8"))
    info = {
        "out": str(out),
        "name": robot.name,
        "motion": robot.motion,
        "cables": robot.m,
        "initial_pose": model.initial_pose,
        "notes": list(model.notes),
        "source": model.source,
    }
    if args.json:
        print_json(info)
        return 0
    print(f"wrote {out}: {robot.name}, {robot.motion} ({robot.shorthand}), {robot.m} cables, "
          f"mass {robot.mass:g} kg; from {model.source}")
    print("initial pose: [" + ", ".join(f"{x:.6g}" for x in model.initial_pose) + "]")
    for note in model.notes:
        print(f"note: {note}")
    return 0
