"""CASPR model folders: a bodies file and a cables file in, a robot file out, and back.

The format, as CASPR's loaders read it (``SystemModelBodies``, ``BodyModelRigid``,
``JointBase``, ``SystemModelCables``, ``CableModelIdeal``, ``CableAttachmentPoint``):

* ``<bodies_system><links><link_rigid num name>`` with ``<joint type q_initial q_min q_max/>``,
  ``<physical>`` (``<mass>``, ``<com_location>``, ``<end_location>``, ``<inertia ref="com|joint">``
  with ``<Ixx> <Iyy> <Izz> <Ixy> <Ixz> <Iyz>``) and ``<parent><num><location>``; the joint frame
  sits at the parent location plus the joint's translation, the centre of mass at
  ``com_location`` in the link frame; an inertia about the joint is moved to the centre of mass.
* ``<cables default_cable_set=...><cable_set id=...>`` of ``<cable_ideal name
  attachment_reference="com|joint">`` (or ``<cable_linear_spring>``, whose ``<properties>`` add
  ``<K>``: CASPR's spring rate is ``K / length``, so ``K`` is the cable's EA [N], imported as
  ``cable_stiffness``) with ``<properties><force_min><force_max>`` and
  ``<attachments>`` of two ``<attachment><link>0|1</link><location>x y z</location>``: link 0 a
  point of the base frame (the anchor), link 1 a point of the platform relative to its centre of
  mass (``com``) or to the joint frame (``joint``).

Joint types map to motion types: ``P_XY``, ``P_XZ`` planar point; ``PLANAR_XY``, ``PLANAR_XZ``,
``PLANAR_YZ`` planar rigid body; ``T_XYZ`` spatial point; ``SPATIAL_EULER_XYZ`` (``Rx Ry Rz``) and
``SPATIAL_QUATERNION`` (``x y z q0 q1 q2 q3``, scalar first) spatial rigid body. A planar model's
coordinates are its plane's two axes in order (``xz``: x then z); ``PLANAR_XZ`` turns about +y, so
its angle is the opposite of the planar angle here (which turns x towards the second axis). CASPR
applies gravity, 9.81 m/s^2, along -z of the base frame: models in an XZ or YZ plane and spatial
models get it, XY models do not. ``q_min``/``q_max`` (translations) give the frame box of the
centre of mass; ``q_initial`` gives :attr:`ImportedModel.initial_pose`. CASPR models have no
drums or motors: the robot has an ideal drive train (tension limits only).

Refused, with a message naming the element: multi-link models (MCDM/HCDM), joints without a
motion type here (revolute, universal, spherical, ...), pulleys (``base_rotating_pulley``),
cables other than ``cable_ideal`` and ``cable_linear_spring`` (passive springs, variable
stiffness, muscles), cables with more than two attachments, cables that leave the plane of a
planar joint. A refused cable set's message ends with the file's cable sets that do import.
"""

from __future__ import annotations

import math
import os
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..robot import _show
from ..robot_file import FORMAT
from ._xml import ImportedModel, ModelFileError, child, number, numbers, quiet_overflow, read_xml

__all__ = ["import_caspr", "export_caspr", "JOINT_TYPES", "CASPR_GRAVITY"]

#: The import's example of a drive train added on the command line (one ``--set`` per key).
DRIVE_TRAIN_HINT = "--set defaults.drum_radius=0.05 --set defaults.drum_inertia=1e-4 --set defaults.torque_max=10"

#: CASPR's gravity constant [m/s^2], along -z of the base frame.
CASPR_GRAVITY = 9.81

#: joint type -> (motion type, plane or orientation kind, number of q values)
JOINT_TYPES = {
    "P_XY": ("planar-point", "xy", 2),
    "P_XZ": ("planar-point", "xz", 2),
    "PLANAR_XY": ("planar-rigid", "xy", 3),
    "PLANAR_XZ": ("planar-rigid", "xz", 3),
    "PLANAR_YZ": ("planar-rigid", "yz", 3),
    "T_XYZ": ("spatial-point", None, 3),
    "SPATIAL_EULER_XYZ": ("spatial-rigid", "euler", 6),
    "SPATIAL_QUATERNION": ("spatial-rigid", "quaternion", 7),
}
# CASPR joint types that have no motion type here (one body on a fixed point or an axis)
_OTHER_JOINTS = ("R_X", "R_Y", "R_Z", "R_AXIS", "U_XY", "U_YZ", "U_XZ", "P_X", "P_AXIS", "S_EULER_XYZ",
                 "S_FIXED_XYZ", "S_QUATERNION")
_PLANES = {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}
_NORMAL = {"xy": 2, "xz": 1, "yz": 0}
# the planar angle here turns the plane's first axis towards its second; CASPR's PLANAR_XZ is a
# rotation about +y, which turns x towards -z
_ANGLE_SIGN = {"xy": 1.0, "xz": -1.0, "yz": 1.0}
#: CASPR's cable models that import: rigid (``cable_ideal``) and linearly elastic
#: (``cable_linear_spring``, ``<K>`` = EA [N], CASPR's spring rate being ``K / length``)
_CABLE_MODELS = ("cable_ideal", "cable_linear_spring")
_INERTIA_TAGS = ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")
_OUT_OF_PLANE_TOL = 1e-9


def _rotation(kind: str, angles: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    if kind == "euler":
        return Rotation.from_euler("XYZ", angles).as_matrix()
    q0, q1, q2, q3 = angles
    if not np.linalg.norm(angles) > 0:
        raise ModelFileError("joint.q_initial: the quaternion q0 q1 q2 q3 is zero")
    return Rotation.from_quat([q1, q2, q3, q0]).as_matrix()


def _rotvec(R: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(R).as_rotvec()


@quiet_overflow
def import_caspr(bodies, cables, cable_set: str | None = None) -> ImportedModel:
    """Read a CASPR model (bodies file, cables file) as a robot-file mapping.

    Parameters
    ----------
    bodies, cables : str or Path
        The ``*_bodies.xml`` and ``*_cables.xml`` files of a CASPR model folder.
    cable_set : str, optional
        The ``<cable_set id>`` to use; the file's ``default_cable_set`` by default.

    Returns
    -------
    ImportedModel
        ``initial_pose`` is the centre of mass at ``q_initial``.

    Raises
    ------
    ModelFileError
        One line naming the file, the element and the value (module docstring); when the chosen
        cable set is refused, the line ends with the file's cable sets that do import.
    """
    return _import_caspr(bodies, cables, cable_set, others=True)


#: Most other cable sets tried for the hint of a refused one (CASPR's models have a few).
MAX_HINT_SETS = 100


def _set_imports(bodies, cables, cable_set: str, roots) -> bool:
    """Whether ``cable_set`` of the file imports as a valid robot (``roots``: the files as read)."""
    from ..robot import RobotError

    try:
        _import_caspr(bodies, cables, cable_set, others=False, roots=roots).robot()
    except RobotError:
        return False
    return True


def _read_cable_set(cset, cw: str, kind, jtype: str, base, com, rigid: bool, notes: list):
    """The cables of one ``<cable_set>``: names, anchors and attachments (in the plane for a
    planar joint), tension limits [N] and axial stiffnesses EA [N] (``inf``: ideal cable)."""
    anchors, atts, tmin, tmax, names, stiffness, diameters = [], [], [], [], [], [], []
    seen = set()
    for n, cab in enumerate(cset):
        if cab.tag not in _CABLE_MODELS:
            raise ModelFileError(f"{cw}: <{cab.tag}> is not supported; only " + " and ".join(
                f"<{t}>" for t in _CABLE_MODELS) + " (driven cables, rigid or linearly elastic)")
        name = cab.get("name") or str(n + 1)
        if name in seen:  # CASPR does not require unique names; a robot file does
            notes.append(f"cable name {name!r} repeats: cable {n + 1} is named {name + f'#{n + 1}'!r}")
            name = f"{name}#{n + 1}"
        seen.add(name)
        w = f"{cw}.{name}"
        aref = cab.get("attachment_reference")
        if aref not in ("com", "joint"):
            raise ModelFileError(f"{w}: attachment_reference {aref!r}; expected 'com' or 'joint'")
        props = child(cab, "properties", w)
        tmin.append(number(child(props, "force_min", w + ".properties").text, f"{w}.force_min", "N"))
        tmax.append(number(child(props, "force_max", w + ".properties").text, f"{w}.force_max", "N"))
        if cab.tag == "cable_linear_spring":  # CASPR's spring rate is K / length: K is EA [N]
            k = number(child(props, "K", w + ".properties").text, f"{w}.K", "N")
            if not k > 0:
                raise ModelFileError(f"{w}.K: must be > 0 N (the cable's EA), got {k:g} N")
            stiffness.append(k)
        else:
            stiffness.append(math.inf)
        points = {}
        for att in child(cab, "attachments", w):
            if att.tag != "attachment":
                raise ModelFileError(f"{w}: <{att.tag}> is not supported; only <attachment> points (no pulleys)")
            linknum = number(child(att, "link", w + ".attachment").text, f"{w}.attachment.link")
            if linknum not in (0.0, 1.0) or linknum in points:
                raise ModelFileError(f"{w}: attachments on links {sorted(points) + [linknum]}; a cable here runs "
                                     "from the base (link 0) to the platform (link 1) only")
            points[linknum] = numbers(child(att, "location", w + ".attachment").text, f"{w}.attachment.location", 3, "m")
        if set(points) != {0.0, 1.0}:
            raise ModelFileError(f"{w}: attachments missing: expected one on link 0 (base) and one on link 1 "
                                 f"(platform), got links {sorted(int(k) for k in points)}")
        anchor = points[0.0]
        att_com = points[1.0] - (com if aref == "joint" else 0.0)
        if kind in _PLANES:
            normal = _NORMAL[kind]
            off = anchor[normal] - (base[normal] + com[normal] + att_com[normal])
            if abs(off) > _OUT_OF_PLANE_TOL:
                raise ModelFileError(f"{w}: the cable leaves the {kind.upper()} plane of joint {jtype} by {off:g} m "
                                     f"(anchor {'xyz'[normal]} = {anchor[normal]:g} m)")
            ii = list(_PLANES[kind])
            anchors.append(anchor[ii])
            atts.append(att_com[ii])
        else:
            anchors.append(anchor)
            atts.append(att_com)
        if props.find("diameter") is not None:
            diameters.append(name)
        names.append(name)
    if not anchors:
        raise ModelFileError(f"{cw}: no cables")
    if diameters:
        notes.append("cable diameter (<diameter>, CASPR's interference checks) not modelled: cables "
                     + ", ".join(diameters))
    if not rigid:
        atts_nz = [a for a in atts if np.any(a != 0)]
        if atts_nz:
            raise ModelFileError(f"{cw}: a platform attachment is not at the centre of mass {atts_nz[0].tolist()} m, "
                                 f"but joint {jtype} is a point (no rotation)")
    return names, anchors, atts, tmin, tmax, stiffness


def _import_caspr(bodies, cables, cable_set, others: bool, roots=None) -> ImportedModel:
    bfile, cfile = f"CASPR bodies file {bodies}", f"CASPR cables file {cables}"
    if roots is None:  # read once: the hint of a refused cable set tries the others on the same roots
        roots = (read_xml(bodies, "CASPR bodies file", "bodies_system"), read_xml(cables, "CASPR cables file", "cables"))
    broot, croot = roots
    notes = []

    links = child(broot, "links", bfile)
    items = list(links)
    for it in items:
        if it.tag != "link_rigid":
            raise ModelFileError(f"{bfile}: <{it.tag}> in <links>: only <link_rigid> bodies are supported")
    if len(items) != 1:
        raise ModelFileError(
            f"{bfile}: {len(items)} <link_rigid> bodies: multi-link models (MCDM/HCDM) are not supported, "
            "only a single platform (SCDM)"
        )
    link = items[0]
    lw = f"{bfile}: link_rigid"
    joint = child(link, "joint", lw)
    jtype = joint.get("type")
    if jtype not in JOINT_TYPES:
        if jtype in _OTHER_JOINTS:
            raise ModelFileError(f"{lw}.joint: type {jtype!r} has no motion type here; expected one of "
                                 + ", ".join(JOINT_TYPES))
        raise ModelFileError(f"{lw}.joint: unknown joint type {jtype!r}; expected one of " + ", ".join(JOINT_TYPES))
    motion, kind, nq = JOINT_TYPES[jtype]
    q = {key: numbers(joint.get(key), f"{lw}.joint.{key}", nq) for key in ("q_initial", "q_min", "q_max")}
    if np.any(q["q_max"] < q["q_min"]):
        raise ModelFileError(f"{lw}.joint.q_max: must be >= q_min = {q['q_min'].tolist()}, got {q['q_max'].tolist()}")

    phys = child(link, "physical", lw)
    pw = f"{lw}.physical"
    mass = number(child(phys, "mass", pw).text, f"{pw}.mass", "kg")
    com = numbers(child(phys, "com_location", pw).text, f"{pw}.com_location", 3, "m")
    inertia_el = child(phys, "inertia", pw)
    ref = inertia_el.get("ref")
    if ref not in ("com", "joint"):
        raise ModelFileError(f"{pw}.inertia: ref {ref!r}; expected 'com' or 'joint'")
    vals = {t: number(child(inertia_el, t, f"{pw}.inertia").text, f"{pw}.inertia.{t}", "kg m^2") for t in _INERTIA_TAGS}
    J = np.array([[vals["Ixx"], vals["Ixy"], vals["Ixz"]],
                  [vals["Ixy"], vals["Iyy"], vals["Iyz"]],
                  [vals["Ixz"], vals["Iyz"], vals["Izz"]]])
    if ref == "joint":  # CASPR moves it to the centre of mass (parallel axes)
        J = J - mass * (float(com @ com) * np.eye(3) - np.outer(com, com))
    parent = link.find("parent")
    base = np.zeros(3)
    if parent is not None:
        num = parent.find("num")
        if num is not None and number(num.text, f"{lw}.parent.num") != 0:
            raise ModelFileError(f"{lw}.parent.num: {num.text.strip()!r}; a single platform hangs from the base (0)")
        loc = parent.find("location")
        if loc is not None:
            base = numbers(loc.text, f"{lw}.parent.location", 3, "m")

    # the pose at q_initial, the frame box from q_min / q_max (translations)
    if kind in _PLANES:
        t_idx = [0, 1]
        R0 = np.eye(3)
        if motion == "planar-rigid":
            theta = _ANGLE_SIGN[kind] * q["q_initial"][2]  # the planar angle here
            c, s = math.cos(theta), math.sin(theta)
            i, j = _PLANES[kind]
            R0 = np.eye(3)
            R0[i, i], R0[i, j], R0[j, i], R0[j, j] = c, -s, s, c  # turns axis i towards axis j
        trans = np.zeros(3)
        for k, axis in enumerate(_PLANES[kind]):
            trans[axis] = q["q_initial"][k]
    else:
        t_idx = [0, 1, 2]
        trans = q["q_initial"][:3]
        R0 = np.eye(3) if kind is None else _rotation(kind, q["q_initial"][3:])
    com_world = base + trans + R0 @ com

    # cables
    sets = croot.findall("cable_set")
    ids = [s.get("id") for s in sets]
    want = cable_set if cable_set is not None else croot.get("default_cable_set")
    if want is None:
        if len(sets) != 1:
            raise ModelFileError(f"{cfile}: no default_cable_set; choose one of {_show(ids)} with --cable-set")
        want = ids[0]
    chosen = [s for s in sets if s.get("id") == want]
    if not chosen:
        raise ModelFileError(f"{cfile}: no <cable_set id={_show(want)}>; the file has {_show(ids)}")
    cw = f"{cfile}: cable_set {want!r}"
    rigid = motion.endswith("rigid")
    try:
        names, anchors, atts, tmin, tmax, stiffness = _read_cable_set(chosen[0], cw, kind, jtype, base, com, rigid, notes)
    except ModelFileError as exc:
        if not others:
            raise
        tried = [i for i in dict.fromkeys(ids) if i != want][:MAX_HINT_SETS]
        good = [i for i in tried if _set_imports(bodies, cables, i, roots)]
        hint = (f"the file's cable sets that import: {', '.join(repr(i) for i in good)} (choose one with --cable-set)"
                if good else "no other cable set of this file imports")
        if len(set(ids) - {want}) > len(tried):
            hint += f" (of the first {len(tried)} other sets; the file has {len(set(ids) - {want})})"
        raise ModelFileError(f"{exc}; {hint}") from None
    if any(math.isfinite(k) for k in stiffness):
        notes.append("<cable_linear_spring> K read as cable_stiffness EA [N]: CASPR's spring rate K/l takes the "
                     "current length l, cdpr's EA/l0 the unstretched one (they differ by the strain tension/EA)")

    platform = {"mass": mass}
    if kind in _PLANES:
        ii = list(_PLANES[kind])
        lo = base[ii] + com[ii] + q["q_min"][t_idx]
        hi = base[ii] + com[ii] + q["q_max"][t_idx]
        pose = com_world[ii]
        gravity = [0.0, -CASPR_GRAVITY] if kind in ("xz", "yz") else None
        if rigid:
            platform["inertia"] = float(J[_NORMAL[kind], _NORMAL[kind]])
            pose = np.concatenate([pose, [_ANGLE_SIGN[kind] * q["q_initial"][2]]])
            if any(abs(x) > 0 for x in com[ii]) and abs(q["q_initial"][2]) > 0:
                notes.append("the frame box is the joint's q_min/q_max shifted by com_location at zero angle")
            notes.append(f"joint angle limits [{q['q_min'][2]:g}, {q['q_max'][2]:g}] rad not modelled")
    else:
        lo = base + com + q["q_min"][:3]
        hi = base + com + q["q_max"][:3]
        pose = com_world
        gravity = [0.0, 0.0, -CASPR_GRAVITY]
        if rigid:
            platform["inertia"] = J.tolist()
            pose = np.concatenate([pose, _rotvec(R0)])
            notes.append("joint orientation limits (q_min/q_max) not modelled")
    if not rigid and np.any(J != 0):
        notes.append("the link's inertia tensor is not used: the platform is a point")
    notes.append("no drums or motors in a CASPR model: an ideal drive train (tension limits only); add them "
                 "with one --set per key, e.g. " + DRIVE_TRAIN_HINT + " [m, kg m^2, N m]")
    cables_out = []
    for k in range(len(names)):
        c = {"name": names[k], "anchor": anchors[k].tolist()}
        if rigid:
            c["attachment"] = atts[k].tolist()
        c["tension_min"], c["tension_max"] = tmin[k], tmax[k]
        if math.isfinite(stiffness[k]):
            c["cable_stiffness"] = stiffness[k]
        cables_out.append(c)
    stem = Path(bodies).name
    stem = stem[: -len("_bodies.xml")] if stem.endswith("_bodies.xml") else Path(bodies).stem
    mapping = {
        "format": FORMAT,
        "units": "SI",
        "name": stem,
        "description": f"CASPR model {stem}, joint {jtype}, cable set {want}",
        "motion": motion,
        **({"plane": kind} if kind in _PLANES else {}),
        "platform": platform,
    }
    if gravity is not None:
        mapping["gravity"] = gravity
    mapping["frame"] = {"min": lo.tolist(), "max": hi.tolist()}
    mapping["cables"] = cables_out
    return ImportedModel(mapping=mapping, initial_pose=np.asarray(pose, float), notes=tuple(notes),
                         source=f"CASPR {bodies} + {cables} (cable set {want})",
                         extra={"q_initial": q["q_initial"].tolist(), "joint": jtype, "cable_set": want})


# ------------------------------------------------------------------------------ export
def _fmt(values) -> str:
    return " ".join(repr(float(v)) for v in np.atleast_1d(values))


def _element(parent, tag, text=None, **attrs):
    e = ET.SubElement(parent, tag, {k: str(v) for k, v in attrs.items()})
    if text is not None:
        e.text = text
    return e


#: Per-cable fields CASPR's cables cannot hold: (field, unit, the cables that have one, why).
_NOT_HELD = (
    ("drum_radius", "m", lambda v: np.ones(v.shape, bool), "CASPR has no drums"),
    ("drum_inertia", "kg m^2", lambda v: v > 0, "CASPR has no drums"),
    ("torque_max", "N m", np.isfinite, "CASPR has no motors"),
    ("speed_max", "rad/s", np.isfinite, "CASPR has no motors"),
    ("friction_coulomb", "N m", lambda v: v > 0, "CASPR has no drive-train friction"),
    ("friction_viscous", "N m s/rad", lambda v: v > 0, "CASPR has no drive-train friction"),
    ("cable_density", "kg/m", lambda v: v > 0, "CASPR's cables are massless"),
)


def _on_cables(robot, values, mask, unit: str) -> str:
    """``0.01 N m on cables '1', '2'`` (one value) or ``on cables '1' (0.01 N m), '2' (0.02 N m)``."""
    idx = np.flatnonzero(mask)
    vals = [float(values[i]) for i in idx]
    cables = "cable" if len(idx) == 1 else "cables"
    if len(set(vals)) == 1:
        return f"{vals[0]!r} {unit} on {cables} " + ", ".join(repr(robot.cable_names[i]) for i in idx)
    return "on cables " + ", ".join(f"{robot.cable_names[i]!r} ({v!r} {unit})" for i, v in zip(idx, vals))


def export_caspr(robot, out_dir, *, name: str | None = None, force: bool = False):
    """Write a robot as a CASPR model: ``NAME_bodies.xml`` and ``NAME_cables.xml`` in ``out_dir``.

    Parameters
    ----------
    robot : Robot
    out_dir : str or Path
        The folder of the two files; created, with its parents, when missing (and removed again
        when the files cannot be written). Other files in it are left alone.
    name : str, optional
        The model name (file prefix); the robot's name by default.
    force : bool
        Overwrite the two files when they exist.

    Returns
    -------
    bodies, cables : Path
    dropped : list of str
        What CASPR's files cannot hold, one line per field naming the cables concerned and their
        values: drums, motors, drive-train friction, cable mass, a gravity other than CASPR's, the
        description, a name the file prefix changes.

    Notes
    -----
    A planar robot goes to the XY plane (``P_XY``/``PLANAR_XY``) without gravity, to the XZ plane
    with gravity ``(0, -9.81)``; a spatial robot to ``T_XYZ``/``SPATIAL_EULER_XYZ``. The frame
    box becomes ``q_min``/``q_max`` (rotations ``-pi..pi``), its centre ``q_initial``. A cable
    with a finite ``cable_stiffness`` becomes a ``<cable_linear_spring>`` whose ``<K>`` is that EA
    [N] (CASPR's spring rate is ``K / length``), the others ``<cable_ideal>``. Both files are
    written whole or not at all: files ``force`` replaces keep a second name until both new files
    are in place, and are put back when the second cannot be.
    """
    from ..files import OutputError, check_folder_writable, check_replaceable

    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ModelFileError(f"--out: {str(out_dir)!r} exists and is not a folder")
    stem = "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in (name or robot.name)) or "robot"
    paths = out / f"{stem}_bodies.xml", out / f"{stem}_cables.xml"
    try:
        check_folder_writable(out, paths[0].name)
        for p in paths:
            check_replaceable(p)  # a folder or device of that name is refused even with force
    except OutputError as exc:
        raise ModelFileError(f"--out: {exc}") from None
    for p in paths:
        if p.exists() and not force:
            raise ModelFileError(f"--out: {str(p)!r} exists; use --force to overwrite")
    dropped = []
    g = robot.gravity
    if robot.is_planar:
        # CASPR applies gravity along -z in every model: a plane holding z has it, the XY plane none
        with_gravity = np.allclose(g, [0.0, -CASPR_GRAVITY], rtol=0, atol=1e-12)
        plane = robot.plane
        if plane == "yz" and not robot.is_rigid:  # CASPR has PLANAR_YZ but no P_YZ
            plane = "xz" if with_gravity else "xy"
            dropped.append(f"plane 'yz': CASPR has no P_YZ joint; written as its {plane.upper()} plane")
        elif plane == "xy" and with_gravity:
            plane = "xz"
            dropped.append(f"plane 'xy': written as CASPR's XZ plane, where the gravity {g.tolist()} m/s^2 is "
                           "CASPR's own, along -z (an import reads it back as plane 'xz')")
        if plane == "xy" and np.any(g != 0):
            dropped.append(f"gravity {g.tolist()} m/s^2: CASPR applies {CASPR_GRAVITY} m/s^2 along -z only; "
                           "written in the XY plane, without gravity")
        elif plane != "xy" and not with_gravity:
            dropped.append(f"gravity {g.tolist()} m/s^2: CASPR always applies {CASPR_GRAVITY} m/s^2 along -z, "
                           f"the second axis of the {plane.upper()} plane")
        jtype = ("PLANAR_" if robot.is_rigid else "P_") + plane.upper()
        ii = list(_PLANES[plane])

        def embed(v):
            e = np.zeros(3)
            e[ii] = v
            return e
    else:
        jtype = "SPATIAL_EULER_XYZ" if robot.is_rigid else "T_XYZ"
        if not np.allclose(g, [0.0, 0.0, -CASPR_GRAVITY], rtol=0, atol=1e-12):
            dropped.append(f"gravity {g.tolist()} m/s^2: CASPR always applies {CASPR_GRAVITY} m/s^2 along -z")

        def embed(v):
            return np.asarray(v, float)
    for key, unit, where, why in _NOT_HELD:
        values = getattr(robot, key)
        mask = where(values) & (robot.has_drums if key == "drum_radius" else True)
        if np.any(mask):
            dropped.append(f"{key} {_on_cables(robot, values, mask, unit)}: {why}")
    if robot.description:
        dropped.append(f"description {robot.description!r}: CASPR's files have no description")
    if stem != robot.name:
        dropped.append(f"name {robot.name!r}: the files are named {stem!r}, which an import takes as the robot's "
                       "name (the link's name attribute keeps the robot's)")

    lo, hi = robot.frame_min, robot.frame_max
    centre = 0.5 * (lo + hi)
    nrot = {"P_XY": 0, "P_XZ": 0, "T_XYZ": 0}.get(jtype, 1 if robot.is_planar else 3)
    q_init = np.concatenate([centre, np.zeros(nrot)])
    q_min = np.concatenate([lo, np.full(nrot, -math.pi)])
    q_max = np.concatenate([hi, np.full(nrot, math.pi)])

    broot = ET.Element("bodies_system")
    links = _element(broot, "links")
    link = _element(links, "link_rigid", num=1, name=robot.name)
    _element(link, "joint", type=jtype, q_initial=_fmt(q_init), q_min=_fmt(q_min), q_max=_fmt(q_max))
    phys = _element(link, "physical")
    _element(phys, "mass", repr(float(robot.mass)))
    _element(phys, "com_location", "0.0 0.0 0.0")
    _element(phys, "end_location", "0.0 0.0 0.0")
    J = np.zeros((3, 3))
    if robot.is_rigid and robot.is_planar:
        J = np.eye(3) * float(robot.inertia[0, 0])  # only the moment about the plane's normal acts
    elif robot.is_rigid:
        J = robot.inertia
    inertia = _element(phys, "inertia", ref="com")
    for tag, (a, b) in zip(_INERTIA_TAGS, ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))):
        _element(inertia, tag, repr(float(J[a, b])))
    parent = _element(link, "parent")
    _element(parent, "num", "0")
    _element(parent, "location", "0.0 0.0 0.0")

    croot = ET.Element("cables", default_cable_set="cdpr")
    cset = _element(croot, "cable_set", id="cdpr")
    for i, cname in enumerate(robot.cable_names):
        elastic = math.isfinite(robot.cable_stiffness[i])
        cab = _element(cset, "cable_linear_spring" if elastic else "cable_ideal", name=cname,
                       attachment_reference="com")
        props = _element(cab, "properties")
        if elastic:  # CASPR's K is EA [N]: its spring rate is K / length
            _element(props, "K", repr(float(robot.cable_stiffness[i])))
        _element(props, "force_min", repr(float(robot.tension_min[i])))
        _element(props, "force_max", repr(float(robot.tension_max[i])))
        atts = _element(cab, "attachments")
        for linknum, point in ((0, robot.anchors[i]), (1, robot.attachments[i])):
            a = _element(atts, "attachment")
            _element(a, "link", str(linknum))
            _element(a, "location", _fmt(embed(point)))

    texts = []
    for root in (broot, croot):
        ET.indent(root)
        texts.append('<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n")
    created = []  # the folders made here, removed again if the files cannot be written
    probe = out
    while not probe.exists():
        created.append(probe)
        probe = probe.parent
    tmps, kept, replaced = [], {}, []
    try:
        out.mkdir(parents=True, exist_ok=True)
        for p, text in zip(paths, texts):
            fd, tmp = tempfile.mkstemp(dir=out, prefix=f".{p.name}.", suffix=".tmp")
            tmps.append(tmp)
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())
        for p, tmp in zip(paths, tmps):  # a file --force replaces: a second name for it until both are in
            if p.exists():
                try:
                    os.link(p, tmp + ".old")
                except OSError:  # no hard links here (vfat, ...): replaced without a way back
                    continue
                kept[p] = tmp + ".old"
        for p, tmp in zip(paths, tmps):
            os.replace(tmp, p)
            replaced.append(p)
    except BaseException:
        for p in replaced:  # the first file is in and the second failed: the first goes back as it was
            if p in kept:
                os.replace(kept.pop(p), p)
            else:
                os.unlink(p)
        for tmp in tmps + list(kept.values()):
            if os.path.exists(tmp):
                os.unlink(tmp)
        for folder in created:  # deepest first; only the folders made here, if still empty
            try:
                folder.rmdir()
            except OSError:
                break
        raise
    for keep in kept.values():
        os.unlink(keep)
    return paths[0], paths[1], dropped
