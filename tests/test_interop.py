"""CASPR and WireX models: imported, then checked against computations from the files' own numbers.

For each fixture (``tests/data/interop``, written in each tool's format, the source of the numbers
cited in the file) at the model's initial pose: the structure matrix against one built here from
the XML numbers with the tool's own conventions (joint frame, centre of mass, centre of gravity);
the maximum force along a few directions against an LP built here on that matrix and solved with
``scipy.optimize.linprog``; the wrench closure status against a positive-null-vector LP. Then the
round trip of the CASPR export, and bad files through the command line (one line, exit 2).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import null_space
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

from cli_run import run_cli
from cdpr.indices import max_force
from cdpr.interop import ImportedModel, ModelFileError, export_caspr, import_caspr, import_wirex
from cdpr.kinematics import classify, structure_matrix
from cdpr.robot import Robot
from cdpr.robot_file import load_robot

DATA = Path(__file__).parent / "data" / "interop"


def _vec(text):
    return np.array([float(x) for x in text.split()])


# ------------------------------------------------------------------ independent readings of the files
def caspr_reference(name):
    """(S at q_initial, tension_min, tension_max, gravity force, plane axes) from the XML numbers."""
    b = ET.parse(DATA / f"{name}_bodies.xml").getroot()
    c = ET.parse(DATA / f"{name}_cables.xml").getroot()
    joint = b.find(".//joint")
    jtype, q = joint.get("type"), _vec(joint.get("q_initial"))
    mass = float(b.find(".//mass").text)
    com = _vec(b.find(".//com_location").text)
    cset = [s for s in c.findall("cable_set") if s.get("id") == c.get("default_cable_set")][0]
    axes = {"P_XY": [0, 1], "P_XZ": [0, 2], "PLANAR_XY": [0, 1], "PLANAR_XZ": [0, 2]}.get(jtype, [0, 1, 2])
    if jtype.startswith("PLANAR_XY"):
        R = Rotation.from_euler("z", q[2]).as_matrix()
        x = np.array([q[0], q[1], 0.0])
    elif jtype == "SPATIAL_EULER_XYZ":
        R = Rotation.from_euler("XYZ", q[3:]).as_matrix()
        x = q[:3]
    elif jtype == "P_XZ":
        R, x = np.eye(3), np.array([q[0], 0.0, q[1]])
    else:
        R, x = np.eye(3), np.array([q[0], q[1], 0.0])
    cols, lo, hi = [], [], []
    for cab in cset:
        a = _vec(cab.findall(".//location")[0].text)
        p = _vec(cab.findall(".//location")[1].text)
        if cab.get("attachment_reference") == "com":
            p = p + com  # to the joint frame
        point = x + R @ p  # world
        arm = R @ (p - com)  # from the centre of mass
        u = (a - point) / np.linalg.norm(a - point)
        if jtype.startswith("PLANAR_XY"):
            cols.append([u[0], u[1], arm[0] * u[1] - arm[1] * u[0]])
        elif jtype.startswith("P_"):
            cols.append(u[axes])
        else:
            cols.append(np.concatenate([u, np.cross(arm, u)]))
        lo.append(float(cab.find(".//force_min").text))
        hi.append(float(cab.find(".//force_max").text))
    g = np.zeros(3)
    g[2] = -9.81 * mass  # CASPR: gravity along -z
    return np.array(cols).T, np.array(lo), np.array(hi), g[axes] if len(axes) == 2 else g


def wirex_reference(name, frame_centre):
    """S at the frame centre (centre of gravity there, unrotated) from the .wcrfx numbers."""
    root = ET.parse(DATA / f"{name}.wcrfx").getroot()
    rob = root.find("robot")
    xyz = lambda e: np.array([float(e.get(k)) for k in "xyz"])  # noqa: E731
    cog = xyz(rob.find("platform/centerofgravity"))
    mass = float(rob.find("platform").get("mass"))
    origin = np.asarray(frame_centre, float) - cog  # the platform frame's origin
    cols = []
    for chain in rob.find("geometry").findall("chain"):
        a, b = xyz(chain.find("base")), xyz(chain.find("platform"))
        u = (a - origin - b) / np.linalg.norm(a - origin - b)
        cols.append(np.concatenate([u, np.cross(b - cog, u)]))
    fmax = float(root.find("winch/cable").get("f_max"))
    fmin = float(root.find("cable").get("minimum_load"))
    m = len(cols)
    return np.array(cols).T, np.full(m, fmin), np.full(m, fmax), np.array([0.0, 0.0, -9.81 * mass])


def lp_max_force(S, lo, hi, wg, d, dim):
    """max d . S_f tau with the force across d and the moment balanced (gravity included)."""
    d = np.asarray(d, float) / np.linalg.norm(d)
    Sf, Sm = S[:dim], S[dim:]
    O = null_space(d[None, :])
    A_eq = np.vstack([O.T @ Sf, Sm])
    b_eq = np.concatenate([-O.T @ wg, np.zeros(Sm.shape[0])])
    res = linprog(-(d @ Sf), A_eq=A_eq, b_eq=b_eq, bounds=list(zip(lo, hi)), method="highs")
    return -res.fun if res.status == 0 else np.nan


def lp_wrench_closure(S) -> bool:
    n, m = S.shape
    if np.linalg.matrix_rank(S) < n:
        return False
    # max t: S tau = 0, tau_i >= t, t <= 1
    c = np.zeros(m + 1)
    c[-1] = -1.0
    A_ub = np.hstack([-np.eye(m), np.ones((m, 1))])
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(m), A_eq=np.hstack([S, np.zeros((n, 1))]), b_eq=np.zeros(n),
                  bounds=[(None, None)] * m + [(None, 1.0)], method="highs")
    return res.status == 0 and -res.fun > 1e-9


CASPR_CASES = {
    # name: (expected motion, expected wrench closure at q_initial, directions)
    "planar_xy": ("planar-rigid", True, [[1, 0], [0, 1], [1, 1], [-1, 0.3]]),
    "point_xz": ("planar-point", True, [[1, 0], [0, 1], [-1, -1]]),
    "ipanema1": ("spatial-rigid", True, [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, -1, 0.5]]),
    # CoGiRo is suspended: every anchor above the platform, no wrench closure
    "cogiro": ("spatial-rigid", False, [[1, 0, 0], [0, 0, -1], [0.3, 0.2, 1]]),
}


@pytest.mark.parametrize("name", sorted(CASPR_CASES))
def test_caspr_model_at_its_initial_pose(name):
    motion, closure, directions = CASPR_CASES[name]
    model = import_caspr(DATA / f"{name}_bodies.xml", DATA / f"{name}_cables.xml")
    robot = model.robot()
    assert robot.motion == motion and not robot.has_drums and robot.ideal_drive
    pose = model.initial_pose
    S_ref, lo, hi, wg = caspr_reference(name)
    S = structure_matrix(robot, pose)
    np.testing.assert_allclose(S, S_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.gravity * robot.mass, wg, rtol=1e-15)
    np.testing.assert_array_equal(robot.tension_min, lo)
    np.testing.assert_array_equal(robot.tension_max, hi)
    dim = robot.d
    for d in directions:
        mf = max_force(robot, pose[:dim], d, orientation=pose[dim:] if robot.is_rigid else None,
                       solver="reference")
        ref = lp_max_force(S_ref, lo, hi, wg, d, dim)
        if np.isnan(ref):
            assert mf.status[0] == "infeasible"
        else:
            assert mf.status[0] == "ok"
            assert mf.force[0] == pytest.approx(ref, rel=1e-9, abs=1e-9 * hi.max())
    assert classify(robot, pose).wrench_closure is closure
    assert lp_wrench_closure(S_ref) is closure


def test_caspr_point_xz_under_gravity_and_cable_sets():
    model = import_caspr(DATA / "point_xz_bodies.xml", DATA / "point_xz_cables.xml", cable_set="4_cables")
    robot = model.robot()
    assert robot.m == 4 and robot.gravity.tolist() == [0.0, -9.81]
    # the XZ plane's coordinates are (x, z); q_min/q_max give the frame box
    assert robot.anchors[1].tolist() == [-0.5, 0.5]
    assert robot.frame_min.tolist() == [0.0, -2.0] and robot.frame_max.tolist() == [2.0, 2.0]
    assert model.initial_pose.tolist() == [1.0, 1.0]
    assert "q_initial" in model.to_yaml() or "initial pose" in model.to_yaml()
    planar = import_caspr(DATA / "planar_xy_bodies.xml", DATA / "planar_xy_cables.xml").robot()
    assert np.all(planar.gravity == 0)  # an XY model does not feel CASPR's -z gravity


def test_the_plane_of_a_caspr_model_is_a_robot_field_that_survives_a_robot_file_and_the_export(tmp_path):
    """The XZ model's plane is recorded as `plane: xz` (not read from the free-text description):
    a robot file written from the import keeps it with the description edited away, the labels
    and pose coordinates name x and z, and the export writes the P_XZ joint back."""
    import yaml

    model = import_caspr(DATA / "point_xz_bodies.xml", DATA / "point_xz_cables.xml", cable_set="4_cables")
    data = yaml.safe_load(model.to_yaml())
    assert data["plane"] == "xz"
    data["description"] = "edited by hand"
    f = tmp_path / "xz.yaml"
    f.write_text(yaml.safe_dump(data))
    robot = load_robot(f)
    assert robot.plane == robot.axis_names == "xz"
    assert robot.pose_coordinates == (("x", "m"), ("z", "m"))
    out = tmp_path / "caspr"
    export_caspr(robot, out)
    joint = ET.parse(next(out.glob("*_bodies.xml"))).find(".//joint")
    assert joint.get("type") == "P_XZ"
    back = import_caspr(next(out.glob("*_bodies.xml")), next(out.glob("*_cables.xml"))).robot()
    assert back.plane == "xz" and np.array_equal(back.anchors, robot.anchors)
    xy = import_caspr(DATA / "planar_xy_bodies.xml", DATA / "planar_xy_cables.xml").robot()
    assert xy.plane == "xy" and load_robot().plane == "xy"


def test_a_plane_xy_robot_under_gravity_exports_in_the_xz_plane_and_says_so(tmp_path):
    robot = load_robot(None, ["gravity=[0,-9.81]"])
    _, _, dropped = export_caspr(robot, tmp_path / "out")
    assert any(d.startswith("plane 'xy': written as CASPR's XZ plane") for d in dropped)
    bodies = next((tmp_path / "out").glob("*_bodies.xml"))
    assert ET.parse(bodies).find(".//joint").get("type") == "P_XZ"


@pytest.mark.parametrize("motion, plane, message", [
    ("planar-point", "xw", "plane: expected 'xy' or 'xz' or 'yz' for a planar-point robot, got 'xw'"),
    ("spatial-point", "xy", "plane: expected 'xyz' for a spatial-point robot, got 'xy'"),
])
def test_a_bad_plane_is_one_line(motion, plane, message):
    anchors = [[0, 0], [5, 0], [5, 5]] if motion == "planar-point" else [[0, 0, 0], [5, 0, 0], [0, 5, 0], [0, 0, 5]]
    with pytest.raises(Exception) as info:
        Robot(motion, anchors, 1.0, 0.1, 1e-4, 0.1, 1.0, 1.0, plane=plane)
    assert str(info.value) == message


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_caspr_orientations_against_the_tools_rotations(tmp_path):
    """A non-zero q_initial: Euler XYZ (R = Rx Ry Rz) and PLANAR_XZ (a rotation about +y)."""
    text = (DATA / "ipanema1_bodies.xml").read_text().replace('q_initial="0 0 1.0 0 0 0"',
                                                               'q_initial="0.2 -0.1 1.1 0.1 -0.2 0.3"')
    b = _write(tmp_path, "turned_bodies.xml", text)
    model = import_caspr(b, DATA / "ipanema1_cables.xml")
    robot = model.robot()
    R = Rotation.from_euler("XYZ", [0.1, -0.2, 0.3]).as_matrix()
    np.testing.assert_allclose(Rotation.from_rotvec(model.initial_pose[3:]).as_matrix(), R, atol=1e-14)
    a = np.array([-2.0, 1.5, 2.0])
    p = np.array([0.2, -0.1, 1.1]) + R @ np.array([-0.06, 0.06, 0.0])
    np.testing.assert_allclose(structure_matrix(robot, model.initial_pose)[:3, 0], (a - p) / np.linalg.norm(a - p),
                               atol=1e-14)
    # PLANAR_XZ: CASPR's R_y(theta) = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    theta = 0.4
    bx = _write(tmp_path, "xz_bodies.xml", (DATA / "planar_xy_bodies.xml").read_text()
                .replace("PLANAR_XY", "PLANAR_XZ").replace('q_initial="0.5 0.5 0"', f'q_initial="0.5 0.5 {theta}"'))
    cx = _write(tmp_path, "xz_cables.xml", (DATA / "planar_xy_cables.xml").read_text()
                .replace("0.0 1.0 0.0", "0.0 0.0 1.0").replace("1.0 1.0 0.0", "1.0 0.0 1.0")
                .replace("0.1 -0.05 0", "0.1 0 -0.05").replace("-0.1 -0.05 0", "-0.1 0 -0.05"))
    mx = import_caspr(bx, cx)
    rx = mx.robot()
    assert rx.gravity.tolist() == [0.0, -9.81]
    Ry = np.array([[math.cos(theta), 0, math.sin(theta)], [0, 1, 0], [-math.sin(theta), 0, math.cos(theta)]])
    world = np.array([0.5, 0.0, 0.5]) + Ry @ np.array([0.1, 0.0, -0.05])  # cable 3's platform point
    anchor = np.array([1.0, 0.0, 1.0])
    u = (anchor - world) / np.linalg.norm(anchor - world)
    np.testing.assert_allclose(structure_matrix(rx, mx.initial_pose)[:2, 2], u[[0, 2]], atol=1e-14)


def test_caspr_joint_reference_and_com_offset():
    """CoGiRo: attachments relative to the joint frame, the centre of mass 0.264 m above it."""
    model = import_caspr(DATA / "cogiro_bodies.xml", DATA / "cogiro_cables.xml")
    robot = model.robot()
    com = np.array([-0.034, -0.013, 0.264])
    np.testing.assert_allclose(robot.attachments[0], np.array([0.5032, -0.4928, 0.0]) - com, atol=1e-15)
    np.testing.assert_allclose(model.initial_pose[:3], np.array([0, 0, 2.0]) + com, atol=1e-15)
    np.testing.assert_allclose(robot.frame_min, np.array([-7.0, -5.0, 0.0]) + com, atol=1e-15)
    assert robot.inertia[0, 2] == 3.012 and robot.inertia[1, 2] == -1.539


# ------------------------------------------------------------------ WireX
WIREX_CASES = {
    "ipanema1": (True, [[1, 0, 0], [0, 0, 1], [0.5, -1, 0.2]], ()),
    "cogiro": (False, [[1, 0, 0], [0, 0, -1]], ("frame.min=[-7,-5,0]", "frame.max=[7,5,5]")),
}


@pytest.mark.parametrize("name", sorted(WIREX_CASES))
def test_wirex_model_at_its_initial_pose(name):
    closure, directions, overrides = WIREX_CASES[name]
    model = import_wirex(DATA / f"{name}.wcrfx", overrides=overrides)
    robot = model.robot()
    pose = model.initial_pose
    S_ref, lo, hi, wg = wirex_reference(name, pose[:3])
    np.testing.assert_allclose(structure_matrix(robot, pose), S_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.gravity * robot.mass, wg, rtol=1e-15)
    for d in directions:
        mf = max_force(robot, pose[:3], d, orientation=pose[3:], torque_limits=False, solver="reference")
        ref = lp_max_force(S_ref, lo, hi, wg, d, 3)
        if np.isnan(ref):
            assert mf.status[0] == "infeasible"
        else:
            assert mf.force[0] == pytest.approx(ref, rel=1e-9, abs=1e-9 * hi.max())
    assert classify(robot, pose).wrench_closure is closure
    assert lp_wrench_closure(S_ref) is closure


def test_wirex_drive_train():
    """The IPAnema winch: r = 0.1 m; rotor 0.001527 kg m^2 through a 3:1 gear; 2 m/s cable speed."""
    robot = import_wirex(DATA / "ipanema1.wcrfx").robot()
    assert robot.has_drums and not robot.has_torque_limits
    np.testing.assert_allclose(robot.drum_radius, 0.1)
    np.testing.assert_allclose(robot.drum_inertia, 0.001527 * 9)
    # min(6000 rad/s / 3, 2 m/s / 0.1 m)
    np.testing.assert_allclose(robot.speed_max, 20.0)
    np.testing.assert_allclose(robot.tension_max, 720.0)


def test_wirex_thesis_robot_matches_the_embedded_one():
    """The thesis robot written as a 2T .wcrfx gives the same robot as the embedded file."""
    imported = import_wirex(DATA / "thesis_planar4.wcrfx").robot()
    embedded = load_robot(None, ["defaults.torque_max=1e9"])
    for key in ("anchors", "tension_min", "tension_max", "drum_radius", "drum_inertia", "frame_min", "frame_max"):
        np.testing.assert_allclose(getattr(imported, key), getattr(embedded, key), rtol=1e-15, err_msg=key)
    assert imported.mass == embedded.mass and not imported.has_torque_limits


def test_wirex_placeholder_inertia_refused_then_given(tmp_path):
    with pytest.raises(ModelFileError, match=r"inertiatensor: only Ixx given.*--set platform.inertia"):
        import_wirex(DATA / "ipanema1_placeholder_inertia.wcrfx")
    robot = import_wirex(DATA / "ipanema1_placeholder_inertia.wcrfx", overrides=["platform.inertia=[14,14,14]"]).robot()
    np.testing.assert_array_equal(robot.inertia, np.diag([14.0, 14.0, 14.0]))


# ------------------------------------------------------------------ export and round trip
def _same_robot(a: Robot, b: Robot):
    assert a.motion == b.motion and a.cable_names == b.cable_names and a.mass == b.mass
    for key in ("anchors", "attachments", "tension_min", "tension_max", "gravity", "frame_min", "frame_max"):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key), err_msg=key)
    if a.is_rigid:
        np.testing.assert_array_equal(a.inertia, b.inertia)


@pytest.mark.parametrize("name", sorted(CASPR_CASES))
def test_import_of_the_export_gives_back_the_robot(name, tmp_path):
    robot = import_caspr(DATA / f"{name}_bodies.xml", DATA / f"{name}_cables.xml").robot()
    bodies, cables, dropped = export_caspr(robot, tmp_path)
    assert dropped == [f"description {robot.description!r}: CASPR's files have no description"]
    again = import_caspr(bodies, cables).robot()
    _same_robot(robot, again)
    assert again.name == robot.name


def test_export_reports_the_drive_train(tmp_path):
    robot = load_robot(None, ["defaults.speed_max=20", "gravity=[0,-9.81]"])
    bodies, cables, dropped = export_caspr(robot, tmp_path)
    text = " | ".join(dropped)
    for key in ("drum_radius", "drum_inertia", "torque_max", "speed_max"):
        assert key in text
    again = import_caspr(bodies, cables).robot()
    assert again.gravity.tolist() == [0.0, -9.81]  # an XZ model
    _same_robot(robot, again)
    assert not again.has_drums
    # a spatial robot without gravity cannot be held: reported
    spatial = load_robot(Path(__file__).parents[1] / "examples" / "robots" / "spatial_8_cables.yaml")
    _, _, dropped = export_caspr(spatial, tmp_path, name="s8")
    assert any(line.startswith("gravity") for line in dropped) == (not np.allclose(spatial.gravity, [0, 0, -9.81]))


# ------------------------------------------------------------------ the command line
_cli = run_cli


def test_cli_import_and_export(tmp_path, capsys):
    out = tmp_path / "ipa.yaml"
    rc, stdout, err = _cli(capsys, "import", "caspr", str(DATA / "ipanema1_bodies.xml"),
                           str(DATA / "ipanema1_cables.xml"), "--out", str(out))
    assert rc == 0 and err == "" and "initial pose: [0, 0, 1, 0, 0, 0]" in stdout
    assert load_robot(out).m == 8
    rc, stdout, _ = _cli(capsys, "index", str(out), "--start", "0,0,1", "--end", "0.5,0.2,1.2", "--points", "3")
    assert rc == 0 and "unbounded" in stdout and "ideal drive train" in stdout
    rc, stdout, _ = _cli(capsys, "export", "caspr", str(out), "--out", str(tmp_path))
    assert rc == 0 and stdout.count("dropped") == 1 and "dropped: description 'CASPR model ipanema1" in stdout
    out2 = tmp_path / "w.yaml"
    rc, stdout, err = _cli(capsys, "import", "wirex", str(DATA / "ipanema1_placeholder_inertia.wcrfx"),
                           "--out", str(out2), "--set", "platform.inertia=[14,14,14]", "--json")
    assert rc == 0 and '"motion":"spatial-rigid"' in stdout.replace(" ", "")
    assert load_robot(out2).speed_max[0] == 20.0


def _bad_cases(tmp_path):
    good_b, good_c = (DATA / "planar_xy_bodies.xml").read_text(), (DATA / "planar_xy_cables.xml").read_text()
    cases = {}

    def caspr(key, bodies=good_b, cables=good_c, extra=(), expect=""):
        b = _write(tmp_path, f"{key}_bodies.xml", bodies)
        c = _write(tmp_path, f"{key}_cables.xml", cables)
        cases[key] = (["import", "caspr", str(b), str(c), *extra], expect)

    caspr("not_xml", bodies="<bodies_system><links>", expect="not valid XML")
    caspr("wrong_root", bodies="<robot/>", expect="root element <robot>, expected <bodies_system>")
    caspr("wrong_root_cables", cables='<cable_set id="x"/>', expect="root element <cable_set>, expected <cables>")
    caspr("missing_attachment", cables=good_c.replace("""        <attachment>
          <link>1</link>
          <location>-0.125 0 0</location>
        </attachment>
""", ""), expect="attachments missing")
    caspr("unknown_cable_set", extra=("--cable-set", "nope"), expect="no <cable_set id='nope'>")
    caspr("unknown_joint", bodies=good_b.replace("PLANAR_XY", "PLANAR_XW"), expect="unknown joint type 'PLANAR_XW'")
    caspr("revolute_joint", bodies=good_b.replace('type="PLANAR_XY" q_initial="0.5 0.5 0" q_min="0.0 0.0 -3.1416" '
                                                  'q_max="1.0 1.0 3.1416"', 'type="R_Z" q_initial="0" q_min="-1" q_max="1"'),
          expect="type 'R_Z' has no motion type here")
    caspr("non_numeric_mass", bodies=good_b.replace("<mass>10</mass>", "<mass>ten</mass>"),
          expect="physical.mass: not a number: 'ten' [kg]")
    caspr("non_numeric_location", cables=good_c.replace("1.0 1.0 0.0", "1.0 one 0.0"),
          expect="attachment.location: not a number")
    caspr("short_q", bodies=good_b.replace('q_initial="0.5 0.5 0"', 'q_initial="0.5 0.5"'),
          expect="joint.q_initial: expected 3 numbers, got 2")
    two = good_b.replace("</links>", '<link_rigid num="2" name="Link 2"/></links>')
    caspr("multi_link", bodies=two, expect="2 <link_rigid> bodies: multi-link models")
    caspr("pulley", cables=good_c.replace("""        <attachment>
          <link>0</link>
          <location>0.0 0.0 0.0</location>
        </attachment>""", """        <base_rotating_pulley><link>0</link></base_rotating_pulley>"""), expect="<base_rotating_pulley> is not supported")
    caspr("spring_cable", cables=good_c.replace("cable_ideal", "cable_vsd_torsion_spring"),
          expect="<cable_vsd_torsion_spring> is not supported; only <cable_ideal> and <cable_linear_spring>")
    caspr("passive_spring", cables=good_c.replace("cable_ideal", "cable_passive_linear_spring"),
          expect="<cable_passive_linear_spring> is not supported")
    caspr("spring_without_K", cables=good_c.replace("cable_ideal", "cable_linear_spring"),
          expect="cable_set 'basic'.cable 1.properties: missing <K>")
    caspr("spring_K_zero", cables=good_c.replace("cable_ideal", "cable_linear_spring").replace(
        "<force_min>", "<K>0</K><force_min>"), expect="cable 1.K: must be > 0 N (the cable's EA), got 0 N")
    cases["no_such_file"] = (["import", "caspr", str(tmp_path / "none_bodies.xml"), str(tmp_path / "x.xml")],
                             "no such file")
    good_w = (DATA / "ipanema1.wcrfx").read_text()

    def wirex(key, text, expect, extra=()):
        w = _write(tmp_path, f"{key}.wcrfx", text)
        cases[key] = (["import", "wirex", str(w), *extra], expect)

    wirex("w_not_xml", "models version=0.31", "not valid XML")
    wirex("w_wrong_root", "<robot/>", "root element <robot>, expected <models>")
    wirex("w_non_numeric", good_w.replace('mass="25.000000"', 'mass="heavy"'), "platform.mass: not a number: 'heavy'")
    wirex("w_pattern", good_w.replace('motionpattern="3R3T"', 'motionpattern="2R3T"'), "motionpattern '2R3T' has no motion type")
    wirex("w_missing_base", good_w.replace('<base x="-2.0"', '<basis x="-2.0"', 1).replace(
        '<base x="-2" ', '<basis x="-2" ', 1), "missing <base>")
    wirex("w_placeholder", (DATA / "ipanema1_placeholder_inertia.wcrfx").read_text(), "only Ixx given")
    wirex("w_no_winch", good_w.split("    <winch")[0] + "</models>\n", "no f_max")
    return cases


def test_bad_files_one_line_exit_2(tmp_path, capsys):
    for key, (argv, expect) in _bad_cases(tmp_path).items():
        out = tmp_path / f"{key}.yaml"
        rc, stdout, err = _cli(capsys, *argv, "--out", str(out))
        assert rc == 2, (key, err)
        assert stdout == "", key
        assert err.count("\n") == 1 and "Traceback" not in err, (key, err)
        assert expect in err, (key, err)
        assert not out.exists(), key


def test_export_refuses_an_existing_file(tmp_path, capsys):
    assert _cli(capsys, "export", "caspr", "--out", str(tmp_path))[0] == 0
    rc, stdout, err = _cli(capsys, "export", "caspr", "--out", str(tmp_path))
    assert rc == 2 and "exists; use --force" in err and err.count("\n") == 1
    a_file = _write(tmp_path, "a_file.txt", "x")
    rc, stdout, err = _cli(capsys, "export", "caspr", "--out", str(a_file))
    assert rc == 2 and stdout == "" and err.count("\n") == 1 and "a_file.txt' exists and is not a folder" in err
    assert a_file.read_text() == "x"


def test_imported_model_type():
    model = import_caspr(DATA / "point_xz_bodies.xml", DATA / "point_xz_cables.xml")
    assert isinstance(model, ImportedModel)
    text = model.to_yaml()
    assert text.startswith("# Imported from CASPR") and "initial pose" in text


def test_caspr_quaternion_joint_equals_the_euler_one(tmp_path):
    """SPATIAL_QUATERNION (x y z q0 q1 q2 q3, scalar first) at the rotation of an Euler XYZ pose."""
    angles = [0.3, -0.25, 0.5]
    w_x_y_z = np.roll(Rotation.from_euler("XYZ", angles).as_quat(), 1).tolist()  # scipy: scalar last
    text = (DATA / "ipanema1_bodies.xml").read_text()
    euler = _write(tmp_path, "e_bodies.xml", text.replace('q_initial="0 0 1.0 0 0 0"',
                                                          'q_initial="0.1 0.2 1.0 ' + " ".join(map(repr, angles)) + '"'))
    quat = _write(tmp_path, "q_bodies.xml", text.replace("SPATIAL_EULER_XYZ", "SPATIAL_QUATERNION").replace(
        'q_initial="0 0 1.0 0 0 0"', 'q_initial="0.1 0.2 1.0 ' + " ".join(map(repr, w_x_y_z)) + '"').replace(
        'q_min="-4.5 -3.5 0.0 -3.1416 -3.1416 -3.1416"', 'q_min="-4.5 -3.5 0.0 -1 -1 -1 -1"').replace(
        'q_max="4.5 3.5 3.5 3.1416 3.1416 3.1416"', 'q_max="4.5 3.5 3.5 1 1 1 1"'))
    me, mq = (import_caspr(b, DATA / "ipanema1_cables.xml") for b in (euler, quat))
    np.testing.assert_allclose(mq.initial_pose, me.initial_pose, atol=1e-14)
    np.testing.assert_allclose(structure_matrix(mq.robot(), mq.initial_pose),
                               structure_matrix(me.robot(), me.initial_pose), atol=1e-14)


def test_caspr_repeated_cable_names_get_a_suffix(tmp_path):
    c = _write(tmp_path, "dup_cables.xml", (DATA / "planar_xy_cables.xml").read_text().replace('"cable 4"', '"cable 1"'))
    model = import_caspr(DATA / "planar_xy_bodies.xml", c)
    assert model.robot().cable_names == ("cable 1", "cable 2", "cable 3", "cable 1#4")
    assert any("repeats" in n for n in model.notes)


# ------------------------------------------------------------------ nothing dropped silently (issue #23)
def test_caspr_linear_spring_cables_import_as_cable_stiffness():
    """CASPR's ``<cable_linear_spring>`` has ``<K>`` with spring rate ``K / length`` (its
    ``CableModelLinearSpring.K``), so K is EA [N]: 13000 N in CASPR's 2_DoF_VSD model. At
    ``q_initial`` (0.235, 0.375), the centre of the 0.47 m x 0.75 m anchor rectangle, every cable
    has l = sqrt(0.235^2 + 0.375^2) m and, at zero tension (l0 = l), the platform's stiffness is
    sum K/l u u^T = diag(4 K 0.235^2 / l^3, 4 K 0.375^2 / l^3) (the off-diagonal terms cancel)."""
    from cdpr.elastic import stiffness_matrix

    model = import_caspr(DATA / "vsd_2dof_bodies.xml", DATA / "vsd_2dof_cables.xml", cable_set="basic_linear")
    robot = model.robot()
    assert robot.cable_stiffness.tolist() == [13000.0] * 4
    assert any("K read as cable_stiffness EA [N]" in n for n in model.notes)
    K, l = 13000.0, math.hypot(0.235, 0.375)
    hand = np.diag([4 * K * 0.235**2 / l**3, 4 * K * 0.375**2 / l**3])  # [N/m]: 33132.46..., 84368.54...
    np.testing.assert_allclose(stiffness_matrix(robot, model.initial_pose, np.zeros(4)), hand, rtol=1e-13, atol=1e-9)
    np.testing.assert_allclose(np.diag(hand), [33132.46, 84368.54], rtol=1e-6)
    # the ideal set of the same file stays rigid
    stiff = import_caspr(DATA / "vsd_2dof_bodies.xml", DATA / "vsd_2dof_cables.xml", cable_set="stiff").robot()
    assert not stiff.is_elastic


def test_caspr_refused_set_names_the_sets_that_import(tmp_path, capsys):
    bodies, cables = DATA / "vsd_2dof_bodies.xml", DATA / "vsd_2dof_cables.xml"
    with pytest.raises(ModelFileError, match=r"cable_set 'basic': <cable_vsd_torsion_spring> is not supported.*"
                                             r"the file's cable sets that import: 'basic_linear', 'stiff' "
                                             r"\(choose one with --cable-set\)$"):
        import_caspr(bodies, cables)  # the default set is the variable-stiffness one
    # a set that is refused for another reason (a cable out of the XY plane) is not offered
    import copy

    root = ET.parse(cables).getroot()
    bad = copy.deepcopy(root.findall("cable_set")[2])
    bad.set("id", "tilted")
    bad.find("cable_ideal/attachments/attachment/location").text = "0.0 0.0 0.2"  # cable 1's anchor
    root.insert(2, bad)
    text = ET.tostring(root, encoding="unicode")
    tilted = _write(tmp_path, "t_cables.xml", text)
    ids = [s.get("id") for s in ET.parse(tilted).getroot().findall("cable_set")]
    assert ids == ["basic", "basic_linear", "tilted", "stiff"]
    with pytest.raises(ModelFileError, match="cable_set 'tilted'.cable 1: the cable leaves the XY plane"):
        import_caspr(bodies, tilted, cable_set="tilted")
    rc, stdout, err = _cli(capsys, "import", "caspr", str(bodies), str(tilted), "--out", str(tmp_path / "r.yaml"))
    assert rc == 2 and stdout == "" and err.count("\n") == 1
    assert err.rstrip().endswith("the file's cable sets that import: 'basic_linear', 'stiff' (choose one with --cable-set)")
    # no set of the file imports
    only = _write(tmp_path, "o_cables.xml", cables.read_text().replace("cable_linear_spring", "cable_vsd_polynomial")
                  .replace("cable_ideal", "cable_passive_linear_spring"))
    with pytest.raises(ModelFileError, match="no other cable set of this file imports$"):
        import_caspr(bodies, only)


def test_caspr_drive_train_hint_runs_as_printed(tmp_path, capsys):
    """The import's note on adding a drive train, copied as printed after the import command."""
    import shlex

    args = ["import", "caspr", str(DATA / "point_xz_bodies.xml"), str(DATA / "point_xz_cables.xml")]
    rc, stdout, _ = _cli(capsys, *args, "--out", str(tmp_path / "a.yaml"))
    note = [line for line in stdout.splitlines() if line.startswith("note: no drums or motors")][0]
    hint = note.split("e.g. ", 1)[1].rsplit(" [", 1)[0]
    assert hint.count("--set") == 3
    rc, stdout, err = _cli(capsys, *args, *shlex.split(hint), "--out", str(tmp_path / "b.yaml"))
    assert rc == 0, err
    robot = load_robot(tmp_path / "b.yaml")
    assert robot.has_drums
    assert robot.drum_radius.tolist() == [0.05] * 3 and robot.drum_inertia.tolist() == [1e-4] * 3
    assert robot.torque_max.tolist() == [10.0] * 3


def _every_field_robot():
    """The spatial 8-cable example with every per-cable field given, some on a few cables only."""
    return load_robot(Path(__file__).parents[1] / "examples" / "robots" / "spatial_8_cables.yaml", [
        "defaults.speed_max=20", "defaults.friction_coulomb=0.01", "cables.2.friction_viscous=1e-4",
        "cables.3.friction_viscous=2e-4", "cables.1.cable_density=0.02", "cables.5.cable_stiffness=2.5e5",
        "cables.6.cable_stiffness=3e5", "gravity=[0,0,-9.81]"])


def test_export_lists_every_field_caspr_cannot_hold(tmp_path, capsys):
    """Every field of the robot either comes back from the files (exactly) or is named under
    dropped:, with the cables concerned and their values."""
    import dataclasses

    robot = _every_field_robot()
    assert robot.has_drums and robot.has_friction and robot.has_cable_mass and robot.is_elastic
    bodies, cables, dropped = export_caspr(robot, tmp_path)
    n = robot.cable_names
    assert f"friction_coulomb 0.01 N m on cables {', '.join(map(repr, n))}: CASPR has no drive-train friction" in dropped
    assert (f"friction_viscous on cables {n[1]!r} (0.0001 N m s/rad), {n[2]!r} (0.0002 N m s/rad): "
            "CASPR has no drive-train friction") in dropped
    assert f"cable_density 0.02 kg/m on cable {n[0]!r}: CASPR's cables are massless" in dropped
    again = import_caspr(bodies, cables).robot()
    named = {line.split(" ", 1)[0] for line in dropped}
    for f in dataclasses.fields(robot):
        if f.name in named or (f.name == "has_drums" and "drum_radius" in named):
            continue
        a, b = getattr(robot, f.name), getattr(again, f.name)
        if isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b, err_msg=f.name)
        else:
            assert a == b, f.name
    assert named == {"drum_radius", "drum_inertia", "torque_max", "speed_max", "friction_coulomb", "friction_viscous",
                     "cable_density", "description"}
    assert again.has_drums is False  # said by the drum_radius line
    # a file prefix other than the robot's name renames the robot on import: said too
    bodies, cables, dropped = export_caspr(robot, tmp_path, name="other name")
    assert bodies.name == "other_name_bodies.xml"
    assert f"name {robot.name!r}: the files are named 'other_name', which an import takes as the robot's name " \
           "(the link's name attribute keeps the robot's)" in dropped
    assert import_caspr(bodies, cables).robot().name == "other_name"
    # the command line: the same lines under dropped:, and in --json
    argv = ["export", "caspr", "--out", str(tmp_path / "cli"), "--set", "defaults.friction_coulomb=0.01",
            "--set", "cables.2.cable_density=0.03"]
    rc, stdout, err = _cli(capsys, *argv)
    assert rc == 0 and err == ""
    assert "dropped: friction_coulomb 0.01 N m on cables '1', '2', '3', '4': CASPR has no drive-train friction" in stdout
    assert "dropped: cable_density 0.03 kg/m on cable '2': CASPR's cables are massless" in stdout
    rc, stdout, _ = _cli(capsys, *argv, "--json", "--force")
    import json

    got = json.loads(stdout)["dropped"]
    assert "friction_coulomb 0.01 N m on cables '1', '2', '3', '4': CASPR has no drive-train friction" in got
    assert "cable_density 0.03 kg/m on cable '2': CASPR's cables are massless" in got


def test_export_writes_cable_stiffness_as_linear_springs(tmp_path):
    robot = _every_field_robot()
    bodies, cables, dropped = export_caspr(robot, tmp_path)
    assert not any(line.startswith("cable_stiffness") for line in dropped)
    cset = ET.parse(cables).getroot().find("cable_set")
    tags = [(c.tag, c.get("name"), c.findtext("properties/K")) for c in cset]
    n = robot.cable_names
    assert tags == [("cable_ideal", n[i], None) for i in range(4)] + [
        ("cable_linear_spring", n[4], "250000.0"), ("cable_linear_spring", n[5], "300000.0")] + [
        ("cable_ideal", n[i], None) for i in range(6, 8)]
    again = import_caspr(bodies, cables).robot()
    np.testing.assert_array_equal(again.cable_stiffness, robot.cable_stiffness)  # inf where rigid
    _same_robot(robot, again)


def test_export_creates_the_folder(tmp_path, capsys):
    """``--out caspr_model/`` as in the README: the folder (and its parents) made when missing."""
    out = tmp_path / "new" / "caspr_model"
    rc, stdout, err = _cli(capsys, "export", "caspr", "--out", str(out) + "/")
    assert rc == 0 and err == ""
    files = sorted(p.name for p in out.iterdir())
    assert files == ["thesis-planar-4_bodies.xml", "thesis-planar-4_cables.xml"]
    _same_robot(load_robot(None).replace(drum_radius=None, drum_inertia=None, torque_max=None, has_drums=False),
                import_caspr(out / files[0], out / files[1]).robot())


def test_export_that_fails_leaves_nothing(tmp_path, monkeypatch):
    """A failure while the files are written: no file, no temporary, no folder made for them."""
    import cdpr.interop.caspr as caspr_module

    def fail(src, dst):
        raise OSError(28, "No space left on device", str(dst))

    monkeypatch.setattr(caspr_module.os, "replace", fail)
    with pytest.raises(OSError, match="No space left"):
        export_caspr(load_robot(None), tmp_path / "a" / "b")
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "kept").mkdir()
    with pytest.raises(OSError):
        export_caspr(load_robot(None), tmp_path / "kept")
    assert list((tmp_path / "kept").iterdir()) == []  # an existing folder is kept, empty as it was


def test_caspr_cable_diameter_is_noted(tmp_path):
    text = (DATA / "planar_xy_cables.xml").read_text().replace(
        "<force_max>1000</force_max>", "<force_max>1000</force_max><diameter>0.002</diameter>", 2)
    model = import_caspr(DATA / "planar_xy_bodies.xml", _write(tmp_path, "d_cables.xml", text))
    assert "cable diameter (<diameter>, CASPR's interference checks) not modelled: cables cable 1, cable 2" in model.notes
    assert not any("diameter" in n for n in import_caspr(DATA / "planar_xy_bodies.xml",
                                                         DATA / "planar_xy_cables.xml").notes)
