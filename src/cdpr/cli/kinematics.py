"""``cdpr kinematics``: the cable geometry at one pose: per cable the length, the free length, the
wrap and swivel angles of its pulley, the exit point and the unit vector, and the structure matrix.

Robot files have no pulleys yet (they come with the machine layer's integration,
docs/theory/pulleys.md), so every cable leaves from its anchor: the free length is the length,
the wrap angle 0, the swivel angle null and the exit point the anchor, computed by
:mod:`cdpr.kinematics` (the point model).
"""

from __future__ import annotations

import numpy as np

from .common import add_pose_arguments, add_robot_arguments, format_table, load_robot_from_args, pose_from_args, print_json


#: A structure matrix whose smallest singular value is below this fraction of its largest has lost
#: rank: the pose is singular (the rule of :func:`cdpr.kinematics.pose_status`).
RANK_TOLERANCE = 1e-10


def register(sub):
    p = sub.add_parser(
        "kinematics", help="cable lengths, exit points, unit vectors and the structure matrix at a pose",
        description="The cable geometry at the pose --at (and --orientation): per cable its length from the "
                    "exit point to the platform, its free length, the wrap angle and the swivel angle of its pulley, "
                    "the exit point and the unit vector u (from the attachment point towards the exit point, the "
                    "direction the cable pulls), then the structure matrix S (columns [u; r x u], wrench = S "
                    "tension) and the status of the pose. Robot files have no pulleys yet: every cable leaves "
                    "from its anchor (free length = length, wrap angle 0, swivel angle null).",
        epilog="exit status: 0 the geometry of the pose, whatever its status: ok, or singular (a cable of zero "
               "length, the platform on its anchor, whose unit vector is null, or a structure matrix that loses "
               "rank, its smallest singular value below 1e-10 of its largest); the status is printed and in --json; "
               "this command answers no yes/no question, so its status never makes the exit status; "
               "2 bad input (a pose outside the frame included)",
    )
    add_robot_arguments(p)
    add_pose_arguments(p)
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(run=run)


def cable_geometry(robot, pose) -> dict:
    """The geometry of ``pose`` as the command reports it (point model: no pulleys).

    Returns
    -------
    dict
        ``status`` (``'ok'`` or ``'singular'``), ``reason`` (why singular, else None),
        ``singular_value_ratio`` (the structure matrix's smallest singular value over its largest;
        None where a cable has zero length), ``tolerances`` (``zero_length`` [m],
        ``singular_value_ratio``: the rules of the status), and arrays:
        ``length``, ``free_length``, ``wrap_angle`` (m,) [m, m, rad], ``swivel_angle`` (m,)
        (NaN: no pulley), ``exit_point``, ``unit_vector`` (m, d) [m, -], ``structure_matrix``
        (n, m) (NaN columns for a cable of zero length).
    """
    from ..kinematics import frame_tolerance, pose_geometry, structure_matrices

    geo = pose_geometry(robot, pose[None])
    lengths = geo.lengths[0]
    status = str(geo.status[0])
    S = structure_matrices(robot, pose[None])[0]
    zero_length = frame_tolerance(robot)
    ratio = None
    if np.all(np.isfinite(S)):
        sv = np.linalg.svd(S, compute_uv=False)
        ratio = float(sv[-1] / sv[0]) if sv[0] > 0 else 0.0
    reason = None
    if status == "singular":
        zero = lengths < zero_length
        if zero.any():
            names = [robot.cable_names[i] for i in np.flatnonzero(zero)]
            reason = (f"cable{'s' if len(names) > 1 else ''} {', '.join(names)} of zero length, below "
                      f"{zero_length:g} m (the platform on {'their anchors' if len(names) > 1 else 'its anchor'}): "
                      "no unit vector")
        else:
            reason = (f"the structure matrix loses rank: its smallest singular value is {ratio:.3g} of its largest, "
                      f"below {RANK_TOLERANCE:g}")
    m = robot.m
    return {
        "status": status,
        "reason": reason,
        "singular_value_ratio": ratio,
        "tolerances": {"zero_length": zero_length, "singular_value_ratio": RANK_TOLERANCE},
        "length": lengths,
        "free_length": lengths.copy(),
        "wrap_angle": np.zeros(m),
        "swivel_angle": np.full(m, np.nan),
        "exit_point": robot.anchors.copy(),
        "unit_vector": geo.unit_vectors[0],
        "structure_matrix": S,
    }


def _structure_rows(robot) -> list[str]:
    """The names of the structure matrix's rows: forces (per newton of tension), then moments [m]."""
    rows = [f"force {c}" for c in robot.plane]
    if robot.is_rigid:
        rows += ["moment"] if robot.d == 2 else [f"moment {c}" for c in "xyz"]
    return rows


def run(args) -> int:
    robot = load_robot_from_args(args)
    pose = pose_from_args(robot, args)
    res = cable_geometry(robot, pose)
    if args.json:
        print_json({
            "status": res["status"], "reason": res["reason"], "pose": pose,
            "singular_value_ratio": res["singular_value_ratio"], "tolerances": res["tolerances"],
            "coordinates": [f"{name} [{unit}]" for name, unit in robot.pose_coordinates],
            "pulleys": False,
            "cables": [{"name": name, "length": res["length"][i], "free_length": res["free_length"][i],
                        "wrap_angle": res["wrap_angle"][i], "swivel_angle": res["swivel_angle"][i],
                        "exit_point": res["exit_point"][i], "unit_vector": res["unit_vector"][i]}
                       for i, name in enumerate(robot.cable_names)],
            "structure_matrix": res["structure_matrix"],
            "structure_rows": _structure_rows(robot),
        })
        return 0
    coords = ", ".join(f"{name} {x:g} {unit}" for (name, unit), x in zip(robot.pose_coordinates, pose))
    status = res["status"] + (f": {res['reason']}" if res["reason"] else "")
    print(f"pose: {coords}; status {status}")
    if res["singular_value_ratio"] is not None and res["status"] == "ok":
        print(f"structure matrix: smallest singular value {res['singular_value_ratio']:.3g} of the largest "
              f"(singular below {RANK_TOLERANCE:g}); no cable shorter than {res['tolerances']['zero_length']:g} m")
    print("no pulleys: every cable leaves from its anchor (free length = length, wrap angle 0, no swivel)")
    vec = lambda v: "(" + ", ".join("nan" if not np.isfinite(x) else f"{x:.6g}" for x in v) + ")"  # noqa: E731
    axes = ",".join(robot.plane)
    print(format_table(
        ["cable", "length [m]", "free length [m]", "wrap [rad]", "swivel [rad]", f"exit point ({axes}) [m]",
         f"unit vector u ({axes})"],
        [[name, f"{res['length'][i]:.6g}", f"{res['free_length'][i]:.6g}", f"{res['wrap_angle'][i]:g}", "-",
          vec(res["exit_point"][i]), vec(res["unit_vector"][i])] for i, name in enumerate(robot.cable_names)]))
    print(f"structure matrix S (wrench = S tension; columns the cables {', '.join(robot.cable_names)}; "
          f"force rows per newton{', moment rows [m]' if robot.is_rigid else ''}):")
    for name, row in zip(_structure_rows(robot), res["structure_matrix"]):
        print(f"  {name:>9}  " + "  ".join("      nan" if not np.isfinite(v) else f"{v:9.5g}" for v in row))
    return 0
