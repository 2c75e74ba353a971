"""``cdpr validate [ROBOT]``: check a robot file and describe the robot."""

from __future__ import annotations

import numpy as np

from .common import add_robot_arguments, format_table, load_robot_from_args


def register(sub):
    p = sub.add_parser("validate", help="check a robot file; print cables, motion type, classification")
    add_robot_arguments(p)
    p.set_defaults(run=run)


def run(args) -> int:
    from ..kinematics import classify, default_pose

    robot = load_robot_from_args(args)
    centre = 0.5 * (robot.frame_min + robot.frame_max)
    cls = classify(robot, default_pose(robot, centre))
    src = args.robot or "<embedded thesis robot>"
    print(f"{src}: valid")
    print(f"name: {robot.name}")
    print(f"motion: {robot.motion} ({robot.shorthand}), {robot.n} degrees of freedom, {robot.m} cables")
    relation = "=" if robot.m == robot.n + 1 else (">" if robot.m > robot.n + 1 else "<")
    print(f"classification: {cls.actuation}, {cls.constraint_by_count} by count ({robot.m} cables, {robot.n} dof: "
          f"m {relation} n + 1); wrench closure at the frame centre: {'yes' if cls.wrench_closure else 'no'}")
    if not cls.wrench_closure:
        print(f"  at the frame centre {_vector(centre)} m, {cls.reason}; so the cables do not fully constrain "
              "the platform there")
    print(f"platform mass: {robot.mass:g} kg" + (f", inertia: {_inertia(robot.inertia)} kg m^2" if robot.is_rigid else ""))
    print(f"gravity: {_vector(robot.gravity)} m/s^2")
    print(f"frame: {_vector(robot.frame_min)} .. {_vector(robot.frame_max)} m")
    headers = ["cable", "anchor [m]"] + (["attachment [m]"] if robot.is_rigid else []) + [
        "r [m]", "I [kg m^2]", "tau_min [N]", "tau_max [N]", "c_max [N m]"] + (
        ["speed_max [rad/s]"] if robot.has_speed_limits else []) + (
        ["f_c [N m]", "f_v [N m s/rad]"] if robot.has_friction else [])
    rows = []
    for i, name in enumerate(robot.cable_names):
        row = [name, ", ".join(f"{x:g}" for x in robot.anchors[i])]
        if robot.is_rigid:
            row.append(", ".join(f"{x:g}" for x in robot.attachments[i]))
        drum = robot.has_drums  # an ideal drive train has no drums: 'none', like an absent limit
        row += [f"{robot.drum_radius[i]:g}" if drum else "none", f"{robot.drum_inertia[i]:g}" if drum else "none",
                f"{robot.tension_min[i]:g}", f"{robot.tension_max[i]:g}",
                f"{robot.torque_max[i]:g}" if np.isfinite(robot.torque_max[i]) else "none"]
        if robot.has_speed_limits:
            row.append(f"{robot.speed_max[i]:g}" if np.isfinite(robot.speed_max[i]) else "none")
        if robot.has_friction:
            row += [f"{robot.friction_coulomb[i]:g}", f"{robot.friction_viscous[i]:g}"]
        rows.append(row)
    print(format_table(headers, rows))
    return 0


def _vector(v) -> str:
    """``(0, -9.81)``: plain numbers, not a numpy repr."""
    return "(" + ", ".join(f"{float(x):g}" for x in np.ravel(v)) + ")"


def _inertia(inertia) -> str:
    """A scalar (planar) as a number; a 3 x 3 tensor as its rows, ``[[Ixx, Ixy, Ixz], ...]``."""
    a = np.asarray(inertia, dtype=float)
    if a.size == 1:
        return f"{float(a.reshape(-1)[0]):g}"
    if a.size == 9:
        return "[" + ", ".join("[" + ", ".join(f"{x:g}" for x in row) + "]" for row in a.reshape(3, 3)) + "]"
    return _vector(a)
