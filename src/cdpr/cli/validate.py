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
    print(f"classification: {cls.actuation}, {cls.constraint} by count"
          f"; wrench closure at the frame centre: {'yes' if cls.wrench_closure else 'no'}")
    print(f"platform mass: {robot.mass:g} kg" + (
        f", inertia: {np.array2string(robot.inertia.reshape(-1), precision=6)} kg m^2" if robot.is_rigid else ""))
    print(f"gravity: {np.array2string(robot.gravity, precision=6)} m/s^2")
    print(f"frame: {np.array2string(robot.frame_min)} .. {np.array2string(robot.frame_max)} m")
    headers = ["cable", "anchor [m]"] + (["attachment [m]"] if robot.is_rigid else []) + [
        "r [m]", "I [kg m^2]", "tau_min [N]", "tau_max [N]", "c_max [N m]"] + (
        ["speed_max [rad/s]"] if robot.has_speed_limits else [])
    rows = []
    for i, name in enumerate(robot.cable_names):
        row = [name, ", ".join(f"{x:g}" for x in robot.anchors[i])]
        if robot.is_rigid:
            row.append(", ".join(f"{x:g}" for x in robot.attachments[i]))
        row += [f"{robot.drum_radius[i]:g}", f"{robot.drum_inertia[i]:g}", f"{robot.tension_min[i]:g}",
                f"{robot.tension_max[i]:g}", f"{robot.torque_max[i]:g}"]
        if robot.has_speed_limits:
            row.append(f"{robot.speed_max[i]:g}" if np.isfinite(robot.speed_max[i]) else "none")
        rows.append(row)
    print(format_table(headers, rows))
    return 0
