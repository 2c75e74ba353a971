"""``cdpr stiffness``: platform stiffness and natural frequencies on elastic cables at one pose."""

from __future__ import annotations

import numpy as np

from .common import (CLIError, add_pose_arguments, add_robot_arguments, format_table, load_robot_from_args,
                     pose_from_args, print_json, require_elastic)

METHODS = ("lp", "thesis", "pinv", "qp", "closed-form", "improved-closed-form")


def register(sub):
    p = sub.add_parser(
        "stiffness", help="stiffness matrix and natural frequencies of the platform on elastic cables",
        description="Tensions for the platform at rest at --at (by --method), the restoring stiffness "
                    "matrix K (dw = -K dx, drums locked) and the natural frequencies [Hz]. Needs "
                    "cable_stiffness (EA, N) for every cable, e.g. --set defaults.cable_stiffness=2e5.",
        epilog="exit status: 0 the platform is held at rest at the pose (status ok: K and the frequencies "
               "printed); 1 it is not, so there is no stiffness: --method finds no tension distribution within "
               "the tension limits that holds the platform at rest there, under gravity if any (status "
               "infeasible), or the pose is singular (status singular); the status is in --json too; 2 bad input",
    )
    add_robot_arguments(p)
    add_pose_arguments(p)
    p.add_argument("--method", default="lp", choices=METHODS, help="tension distribution (default lp, minimum sum)")
    p.add_argument("--drums", default="locked", choices=("locked", "free"),
                   help="locked: drums hold the cable lengths (default); free: drums turn with their inertia "
                        "under constant motor torque (adds one mode per cable)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(run=run)


def run(args) -> int:
    from ..elastic import platform_stiffness

    robot = load_robot_from_args(args)
    require_elastic(robot, "cdpr stiffness")
    if args.drums == "free" and not np.all(robot.drum_inertia > 0):
        name = robot.cable_names[int(np.argmax(~(robot.drum_inertia > 0)))]
        raise CLIError(f"--drums free: needs a drum inertia > 0 kg m^2 on every cable; cables.{name}.drum_inertia "
                       + ("is 0 (no drums: an ideal drive train)" if not robot.has_drums else "is 0 kg m^2"))
    pose = pose_from_args(robot, args)
    res = platform_stiffness(robot, pose, method=args.method, drums=args.drums)
    if args.json:
        print_json({
            "status": res.status, "pose": res.pose, "method": res.method, "drums": res.drums,
            "tension": res.tension, "stiffness_matrix": res.stiffness_matrix,
            "frequencies": res.frequencies, "modes": res.modes, "asymmetry": res.asymmetry,
            "coordinates": [f"{name} [{unit}]" for name, unit in robot.pose_coordinates],
        })
        return _status(res)
    coords = robot.pose_coordinates
    pose = ", ".join(f"{name} {x:g} {unit}" for (name, unit), x in zip(coords, res.pose))
    print(f"pose: {pose}; tensions by {res.method}: status {res.status}")
    if res.status != "ok":
        why = _NO_STIFFNESS.get(res.status, "status {status}").format(method=res.method, status=res.status)
        print(f"{why}: no stiffness (exit status 1)")
        return _status(res)
    print(format_table(["cable", "tension [N]", "EA [N]"],
                       [[nm, f"{t:.6g}", f"{k:.6g}"] for nm, t, k in zip(robot.cable_names, res.tension, robot.cable_stiffness)]))
    units = ("[N/m]" if not robot.is_rigid else
             "[N/m; N/rad in the rotation columns, N m/m in the moment rows, N m/rad in both]")
    print(f"stiffness matrix K (dw = -K dx, dx a small displacement{' and rotation' if robot.is_rigid else ''}; "
          f"rows/columns {', '.join(name for name, _ in coords)}) {units}:")
    for row in res.stiffness_matrix:
        print("  " + "  ".join(f"{v:12.5g}" for v in row))
    print(f"natural frequencies, drums {res.drums} [Hz]: " + ", ".join(
        "nan" if not np.isfinite(f) else f"{f:.5g}" for f in res.frequencies))
    return _status(res)


#: Why a pose has no stiffness, by the status of its tension distribution.
_NO_STIFFNESS = {
    "infeasible": "{method} finds no tension distribution within the tension limits that holds the platform "
                  "at rest here",
    "singular": "a singular pose (on an anchor, or the cables lose rank)",
}


def _status(res) -> int:
    """0 when the platform is held at rest at the pose (a stiffness exists), 1 when it is not."""
    return 0 if res.status == "ok" else 1
