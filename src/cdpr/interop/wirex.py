"""WireX robot files (``.wcrfx``): a robot file out.

The format, as WireLib (Fraunhofer IPA, A. Pott) writes and reads it (``CRobotData::getXmlNode``
and ``setXmlNode``, ``CWinchParameter::loadXML``, ``getInertiaTensorAttrib`` in
``motionPlanning/Utilities.cpp``; the model files in its ``config/robots``)::

    <models version="0.31">
      <robot name=... motionpattern="3R3T|3T|1R2T|2T">
        <geometry>
          <chain id="1" winchtype="NAME">
            <base x y z a11 ... a33 radius/>       frame point [m] (orientation, pulley radius)
            <platform x y z a11 ... a33/>          platform point, platform frame [m]
          </chain> ...
        </geometry>
        <platform mass=...>                        [kg]
          <inertiatensor Ixx Ixy Ixz Iyx Iyy Iyz Izx Izy Izz/>   about the centre of gravity [kg m^2]
          <centerofgravity x y z/>                 in the platform frame [m]
        </platform>
      </robot>
      <cable minimum_load=... .../>                [N]
      <winch name="NAME">
        <cable f_max max_velocity .../>            [N], [m/s]
        <motor inertia angular_velocity gear_ratio .../>   [kg m^2] motor side, [rad/s], motor/drum
        <drum r_drum dfriction sfriction .../>     [m]
      </winch>
    </models>

Mapping: ``3R3T`` spatial rigid body, ``3T`` spatial point, ``1R2T`` planar rigid body, ``2T``
planar point, planar ones in WireLib's xy plane. Gravity is WireLib's, 9.81 m/s^2 along -z:
spatial models get it, planar (xy) ones do not. The robot's reference point is the centre of
gravity: attachments become ``platform - centerofgravity``; a point platform (``3T``, ``2T``)
with platform points moves them onto its anchors (``a_i - b_i``, the same cable vectors at a
fixed orientation). The winch of each chain (by ``winchtype``) gives the drive train: drum radius
``r_drum``; drum inertia ``inertia * gear_ratio^2`` (the motor's rotor seen at the drum; the gear
reduces speed by ``gear_ratio``); tension limits ``[minimum_load, f_max]`` (``f_max`` is
already the motor-derived cable force, so no torque limit is set); motor speed limit at the drum
``min(angular_velocity / gear_ratio, max_velocity / r_drum)``, read in rad/s as WireLib documents
``angular_velocity`` (zero meaning unset). Friction (``dfriction``, ``sfriction``) and the base
pulley radius (WireLib's default kinematics ignores pulleys) are not modelled and noted when
non-zero. Without a ``<winch>`` for a chain the drive train is ideal and ``f_max`` must come from
an override. :attr:`ImportedModel.initial_pose` is the centre of the frame box, unrotated; the frame box is the
anchors' bounding box moved by the centre of gravity (so the platform frame's origin stays in the
anchors' box), or the one given with ``--set frame.min=[...] --set frame.max=[...]`` (a suspended robot's
anchors have a flat box).

Most of WireLib's sample files carry its writer's placeholder platform (25 kg, ``Ixx="14"``
alone, centre of gravity ``(0, 1, 0.2)``); an incomplete inertia tensor is refused with the hint
to give it with ``--set platform.inertia=[Ixx,Iyy,Izz]``.
"""

from __future__ import annotations

import math

import numpy as np

from ..robot_file import FORMAT, apply_overrides
from ._xml import ImportedModel, ModelFileError, child, number, quiet_overflow, read_xml

__all__ = ["import_wirex", "MOTION_PATTERNS", "WIREX_GRAVITY"]

WIREX_GRAVITY = 9.81
MOTION_PATTERNS = {"3R3T": "spatial-rigid", "3T": "spatial-point", "1R2T": "planar-rigid", "2T": "planar-point"}
_INERTIA = (("Ixx", 0, 0), ("Ixy", 0, 1), ("Ixz", 0, 2), ("Iyx", 1, 0), ("Iyy", 1, 1), ("Iyz", 1, 2),
            ("Izx", 2, 0), ("Izy", 2, 1), ("Izz", 2, 2))


def _xyz(elem, where):
    return np.array([number(elem.get(k), f"{where}.{k}", "m") for k in "xyz"])


def _opt(elem, key, where, unit):
    """An optional numeric attribute; None when absent."""
    if elem is None or elem.get(key) is None:
        return None
    return number(elem.get(key), f"{where}.{key}", unit)


@quiet_overflow
def import_wirex(path, overrides=()) -> ImportedModel:
    """Read a WireX ``.wcrfx`` robot as a robot-file mapping.

    Parameters
    ----------
    path : str or Path
    overrides : sequence of str
        ``KEY=VALUE`` overrides of the robot file (``platform.inertia=[1,1,1]``), applied before the
        checks that need them (the inertia tensor, the tension limits).

    Raises
    ------
    ModelFileError
        One line naming the file, the element and the value (module docstring).
    """
    f = f"WireX file {path}"
    root = read_xml(path, "WireX file", "models")
    robots = root.findall("robot")
    if len(robots) != 1:
        raise ModelFileError(f"{f}: {len(robots)} <robot> elements; expected one")
    rob = robots[0]
    pattern = rob.get("motionpattern", "3R3T")  # WireLib's default
    if pattern not in MOTION_PATTERNS:
        raise ModelFileError(f"{f}: robot.motionpattern {pattern!r} has no motion type here; expected one of "
                             + ", ".join(MOTION_PATTERNS))
    motion = MOTION_PATTERNS[pattern]
    rigid, planar = motion.endswith("rigid"), motion.startswith("planar")
    geometry = child(rob, "geometry", f"{f}: robot")
    chains = geometry.findall("chain")
    if not chains:
        raise ModelFileError(f"{f}: robot.geometry: no <chain> elements")
    winches = {w.get("name"): w for w in root.findall("winch")}
    top_cable = root.find("cable")
    notes = []

    plat = rob.find("platform")
    pw = f"{f}: robot.platform"
    if plat is None:
        raise ModelFileError(f"{pw}: missing")
    mass = number(plat.get("mass"), f"{pw}.mass", "kg")
    cog_el = plat.find("centerofgravity")
    cog = np.zeros(3) if cog_el is None else _xyz(cog_el, f"{pw}.centerofgravity")
    J = None
    tensor = plat.find("inertiatensor")
    if rigid and tensor is not None:
        present = [k for k, _, _ in _INERTIA if tensor.get(k) is not None]
        missing = [k for k, _, _ in _INERTIA if tensor.get(k) is None]
        needed = ("Izz",) if planar else ("Ixx", "Iyy", "Izz")
        if not [k for k in needed if k in missing]:
            J = np.zeros((3, 3))
            for k, a, b in _INERTIA:
                if tensor.get(k) is not None:
                    J[a, b] = number(tensor.get(k), f"{pw}.inertiatensor.{k}", "kg m^2")
            for k, a, b in _INERTIA:  # an off-diagonal given once stands for both
                if tensor.get(k) is None:
                    J[a, b] = J[b, a]
        else:
            J = ("incomplete", present, missing)

    anchors, points, chain_winch = [], [], []
    for n, chain in enumerate(chains):
        cid = chain.get("id") or str(n + 1)
        cw = f"{f}: chain {cid}"
        base = child(chain, "base", cw)
        a = _xyz(base, f"{cw}.base")
        pl = chain.find("platform")
        b = np.zeros(3) if pl is None else _xyz(pl, f"{cw}.platform")
        if pl is None and rigid:
            raise ModelFileError(f"{cw}: missing <platform> (the platform point of a {pattern} robot)")
        radius = _opt(base, "radius", f"{cw}.base", "m")
        anchors.append(a)
        points.append(b)
        chain_winch.append((cid, chain.get("winchtype"), radius))
    anchors, points = np.array(anchors), np.array(points)
    if planar:
        off = np.concatenate([anchors[:, 2], points[:, 2], [cog[2]]])
        if np.any(off != 0):
            raise ModelFileError(f"{f}: a {pattern} robot moves in WireLib's xy plane, but a base, platform or "
                                 f"centre-of-gravity z is {off[np.flatnonzero(off)[0]]:g} m")
    radii = [r for _, _, r in chain_winch if r]
    if radii:
        notes.append(f"base pulley radius {max(radii):g} m not modelled: fixed exit points, as WireLib's default kinematics")

    # the drive train, chain by chain
    names, tmin, tmax, drum_r, drum_i, speed = [], [], [], [], [], []
    min_load = _opt(top_cable, "minimum_load", f"{f}: cable", "N") or 0.0
    friction = set()
    for cid, wtype, _ in chain_winch:
        names.append(cid)
        tmin.append(min_load)
        w = winches.get(wtype)
        if w is None:
            tmax.append(None)
            drum_r.append(None)
            drum_i.append(None)
            speed.append(None)
            continue
        ww = f"{f}: winch {wtype!r}"
        wc, motor, drum = w.find("cable"), w.find("motor"), w.find("drum")
        fmax = _opt(wc, "f_max", f"{ww}.cable", "N")
        tmax.append(fmax if fmax else None)
        r = _opt(drum, "r_drum", f"{ww}.drum", "m")
        if not r:
            drum_r.append(None)
            drum_i.append(None)
            speed.append(None)
            continue
        gear = _opt(motor, "gear_ratio", f"{ww}.motor", "") or 1.0
        if gear <= 0:
            raise ModelFileError(f"{ww}.motor.gear_ratio: must be > 0, got {gear:g}")
        inertia = _opt(motor, "inertia", f"{ww}.motor", "kg m^2") or 0.0
        omega = _opt(motor, "angular_velocity", f"{ww}.motor", "rad/s") or 0.0
        vmax = _opt(wc, "max_velocity", f"{ww}.cable", "m/s") or 0.0
        caps = [x for x in (omega / gear if omega > 0 else 0.0, vmax / r if vmax > 0 else 0.0) if x > 0]
        drum_inertia = inertia * gear * gear  # float ** would raise OverflowError beyond the float range
        if not math.isfinite(drum_inertia):
            raise ModelFileError(f"{ww}.motor.gear_ratio: {gear:g} makes the drum inertia inertia * gear_ratio^2 "
                                 f"({inertia:g} kg m^2 * {gear:g}^2) beyond the float range")
        drum_r.append(r)
        drum_i.append(drum_inertia)
        speed.append(min(caps) if caps else None)
        for key in ("dfriction", "sfriction"):
            if (_opt(drum, key, f"{ww}.drum", "") or 0.0) != 0:
                friction.add(f"{key} of winch {wtype!r}")
    if friction:
        notes.append("friction not modelled: " + ", ".join(sorted(friction)))
    missing_winch = sorted({wt for (_, wt, _), r in zip(chain_winch, drum_r) if r is None and wt not in winches}, key=str)
    if missing_winch:
        notes.append(f"no <winch> element for winchtype {missing_winch}: an ideal drive train for those chains")

    d = 2 if planar else 3
    if rigid:
        att = points - cog
        anch = anchors
    else:
        att = np.zeros_like(points)
        anch = anchors - points  # the same cable vectors for a platform that does not turn
        if np.any(points != 0):
            notes.append("a point platform with platform points: anchors moved by -platform (a_i - b_i)")
        if np.any(cog != 0):
            notes.append("the centre of gravity of a point platform is not used")
    lo, hi = anchors.min(axis=0), anchors.max(axis=0)
    shift = cog if rigid else np.zeros(3)
    flat = [ax for ax in range(d) if hi[ax] - lo[ax] < 0.05 * max(float(np.max(hi - lo)), 1e-12)]
    if flat:
        notes.append(f"the anchors' bounding box is flat along {'xyz'[flat[0]]} (a suspended robot?): give the "
                     "frame box with --set frame.min=[...] --set frame.max=[...]")

    platform = {"mass": mass}
    cables = []
    for k, nm in enumerate(names):
        c = {"name": nm, "anchor": anch[k, :d].tolist()}
        if rigid:
            c["attachment"] = att[k, :d].tolist()
        c["tension_min"] = tmin[k]
        if tmax[k] is not None:
            c["tension_max"] = tmax[k]
        if drum_r[k] is not None:
            c["drum_radius"], c["drum_inertia"] = drum_r[k], drum_i[k]
            if speed[k] is not None:
                c["speed_max"] = speed[k]
        cables.append(c)
    mapping = {"format": FORMAT, "units": "SI", "name": rob.get("name") or "wirex-robot",
               "description": f"WireX model {rob.get('name') or ''} ({pattern})".replace("  ", " "),
               "motion": motion, "platform": platform}
    if not planar:
        mapping["gravity"] = [0.0, 0.0, -WIREX_GRAVITY]
    mapping["frame"] = {"min": (lo + shift)[:d].tolist(), "max": (hi + shift)[:d].tolist()}
    mapping["cables"] = cables
    if any(r is not None for r in drum_r) and not all(r is not None for r in drum_r):
        raise ModelFileError(f"{f}: some chains have a winch with a drum and others not; WireX chains of one "
                             "robot need the same kind of drive train here")

    # the checks an override may satisfy: inertia tensor and tension limits
    if rigid:
        if J is None or isinstance(J, tuple):
            mapping["platform"]["inertia"] = None
        else:
            if planar:
                mapping["platform"]["inertia"] = float(J[2, 2])
            else:
                mapping["platform"]["inertia"] = J.tolist()
    applied = apply_overrides(mapping, overrides)
    if any(str(o).strip().startswith("frame.") for o in overrides):
        notes = [n for n in notes if not n.startswith("the anchors' bounding box is flat")]
    frame = applied.get("frame") or {}
    try:
        pose = 0.5 * (np.asarray(frame["min"], float) + np.asarray(frame["max"], float))
    except (KeyError, TypeError, ValueError):
        raise ModelFileError(f"{f}: frame: expected min and max of {d} numbers [m]") from None
    if pose.shape != (d,):
        raise ModelFileError(f"{f}: frame: expected min and max of {d} numbers [m]")
    if rigid:
        pose = np.concatenate([pose, np.zeros(1 if planar else 3)])
    if rigid and applied["platform"].get("inertia") is None:
        if isinstance(J, tuple):
            _, present, missing = J
            hint = "platform.inertia=IZZ" if planar else "platform.inertia=[Ixx,Iyy,Izz]"
            raise ModelFileError(
                f"{pw}.inertiatensor: only {', '.join(present) or 'no values'} given, missing {', '.join(missing)} "
                f"(WireLib's writer leaves a placeholder Ixx alone); give it with --set {hint} [kg m^2]")
        raise ModelFileError(f"{pw}: missing <inertiatensor>; give it with --set platform.inertia=... [kg m^2]")
    for k, c in enumerate(applied["cables"]):
        if c.get("tension_max") is None and "tension_max" not in (applied.get("defaults") or {}):
            raise ModelFileError(
                f"{f}: chain {names[k]}: no f_max (winchtype {chain_winch[k][1]!r} has no <winch> with "
                "<cable f_max>); give it with --set defaults.tension_max=... [N]")
    return ImportedModel(mapping=applied, initial_pose=np.asarray(pose, float), notes=tuple(notes),
                         source=f"WireX {path}", extra={"centerofgravity": cog.tolist(), "pattern": pattern})
