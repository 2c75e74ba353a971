"""Robot description and robot files: the catalogue of bad files, overrides, round trips.

Every bad file in ``tests/robots/bad/`` has an entry in ``_expected.yaml`` giving substrings of
its one-line message (field, value, unit); :func:`cdpr.robot_file.load_robot` must raise
:class:`~cdpr.robot.RobotError` with such a message. The CLI side of the same catalogue is in
``test_cli_errors.py``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import yaml
from conftest import BAD_DIR, bad_catalogue, bad_files, square_planar
from hypothesis import HealthCheck, given, settings
from strategies import robots

from cdpr.robot import Robot, RobotError
from cdpr.robot_file import apply_overrides, default_robot, load_robot, read_mapping, robot_from_mapping

CATALOGUE = bad_catalogue()


# ---------------------------------------------------------------------------- the catalogue
def test_catalogue_index_matches_the_files():
    files = set(bad_files())
    indexed = set(CATALOGUE)
    assert files - indexed == set(), "bad robot files without an expected message in _expected.yaml"
    assert indexed - files == set(), "_expected.yaml names files that do not exist"
    assert len(files) >= 70
    for name, parts in CATALOGUE.items():
        assert isinstance(parts, list) and parts and all(isinstance(p, str) and p for p in parts), name


@pytest.mark.parametrize("name", sorted(CATALOGUE))
def test_bad_file_raises_robot_error_naming_field_value_unit(name):
    with pytest.raises(RobotError) as info:
        load_robot(BAD_DIR / name)
    message = str(info.value)
    assert "\n" not in message, f"message is not one line: {message!r}"
    assert len(message) < 400, message
    for part in CATALOGUE[name]:
        assert part in message, f"{part!r} not in {message!r}"


@pytest.mark.parametrize("name", sorted(CATALOGUE))
def test_bad_mapping_fails_the_same_way_without_the_file_layer(name):
    """robot_from_mapping (the layer under load_robot) gives the same message for files that parse."""
    try:
        data = read_mapping(BAD_DIR / name)
    except RobotError:
        return  # a file-level problem (not YAML, not a mapping, empty, ...): nothing below to test
    with pytest.raises(RobotError) as info:
        robot_from_mapping(data)
    with pytest.raises(RobotError) as via_file:
        load_robot(BAD_DIR / name)
    assert str(info.value) == str(via_file.value)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(RobotError, match=r"robot file: .*nowhere\.yaml: no such file"):
        load_robot(tmp_path / "nowhere.yaml")
    with pytest.raises(RobotError, match=r"robot file: .*: is a directory, not a file"):
        load_robot(tmp_path)


def test_robot_error_is_a_value_error():
    assert issubclass(RobotError, ValueError)


def test_merge_keys_are_not_duplicates(tmp_path):
    """The duplicate-key check must not reject YAML merge keys followed by an override."""
    p = tmp_path / "merge.yaml"
    p.write_text(
        "format: cdpr-robot/1\nunits: SI\nmotion: 2T\nplatform: {mass: 1.0}\n"
        "defaults: {drum_radius: 0.1, drum_inertia: 5.0e-4, tension_min: 0.1, tension_max: 0.5, torque_max: 0.3}\n"
        "cables:\n  - {anchor: [0, 0], <<: {torque_max: 0.25}, torque_max: 0.2}\n  - {anchor: [5, 0]}\n"
        "  - {anchor: [5, 5], <<: {torque_max: 0.25}}\n",
        encoding="utf-8",
    )
    robot = load_robot(p)
    np.testing.assert_array_equal(robot.torque_max, [0.2, 0.3, 0.25])


def test_exponent_without_dot_is_a_number(tmp_path):
    """YAML 1.1 (PyYAML) reads 5e-4 as a string; robot files and --set values read it as a number."""
    p = tmp_path / "exp.yaml"
    p.write_text(
        "format: cdpr-robot/1\nunits: SI\nmotion: 2T\nplatform: {mass: 8e-2}\n"
        "defaults: {drum_radius: 1E-1, drum_inertia: 5e-4, tension_min: 0, tension_max: +5e-1, torque_max: 3e-1}\n"
        "cables: [{anchor: [0, 0]}, {anchor: [5e0, 0]}, {anchor: [5, 5]}]\n",
        encoding="utf-8",
    )
    robot = load_robot(p, ["cables.*.torque_max=2e-1"])
    assert robot.mass == 0.08
    np.testing.assert_array_equal(robot.drum_inertia, [5e-4] * 3)
    np.testing.assert_array_equal(robot.drum_radius, [0.1] * 3)
    np.testing.assert_array_equal(robot.tension_max, [0.5] * 3)
    np.testing.assert_array_equal(robot.torque_max, [0.2] * 3)
    np.testing.assert_array_equal(robot.anchors[1], [5, 0])
    with pytest.raises(RobotError, match=r"platform.mass: expected a number \[kg\], got '8e-2'"):
        load_robot(p, ["platform.mass='8e-2'"])  # quoted: a string, as in the catalogue


# ---------------------------------------------------------------------------- good files, overrides
def test_good_file_loads_with_per_cable_values(good_planar_file):
    robot = load_robot(good_planar_file)
    assert robot.motion == "planar-point" and robot.shorthand == "2T"
    assert (robot.m, robot.n, robot.d) == (4, 2, 2)
    assert robot.mass == 0.05
    np.testing.assert_array_equal(robot.torque_max, [0.3, 0.3, 0.2, 0.3])
    np.testing.assert_array_equal(robot.anchors, [[0, 0], [5, 0], [5, 5], [0, 5]])
    np.testing.assert_array_equal(robot.frame_min, [0, 0])
    np.testing.assert_array_equal(robot.frame_max, [5, 5])
    assert robot.cable_names == ("1", "2", "3", "4")
    assert robot.name == "good-planar"


def test_overrides_take_effect(good_planar_file):
    robot = load_robot(good_planar_file, ["platform.mass=0.08"])
    assert robot.mass == 0.08
    robot = load_robot(good_planar_file, ["cables.*.torque_max=0.5"])
    np.testing.assert_array_equal(robot.torque_max, [0.5] * 4)
    robot = load_robot(good_planar_file, ["cables.2.anchor=[4.5, 0.5]", "cables.4.drum_radius=0.05"])
    np.testing.assert_array_equal(robot.anchors[1], [4.5, 0.5])
    np.testing.assert_array_equal(robot.drum_radius, [0.1, 0.1, 0.1, 0.05])
    # defaults apply only where a cable has no value of its own (cable 3 keeps 0.2)
    robot = load_robot(good_planar_file, ["defaults.torque_max=0.7"])
    np.testing.assert_array_equal(robot.torque_max, [0.7, 0.7, 0.2, 0.7])
    # later overrides win
    robot = load_robot(good_planar_file, ["platform.mass=1", "platform.mass=2"])
    assert robot.mass == 2.0


def test_overrides_do_not_touch_the_mapping(good_planar_file):
    data = read_mapping(good_planar_file)
    before = yaml.safe_dump(data)
    apply_overrides(data, ["platform.mass=3", "cables.*.torque_max=0.5"])
    assert yaml.safe_dump(data) == before


@pytest.mark.parametrize(
    "override, parts",
    [
        ("platform.mass", ["--set platform.mass", "KEY=VALUE"]),
        ("=3", ["--set =3", "empty key"]),
        ("cables.9.torque_max=0.5", ["--set cables.9.torque_max", "'9'"]),
        ("cables.0.torque_max=0.5", ["--set cables.0.torque_max", "'0'"]),
        ("cables.x.torque_max=0.5", ["--set cables.x.torque_max", "'x'"]),
        ("cables.1.friction=0.5", ["--set cables.1.friction", "'friction'"]),
        ("cables.1=3", ["--set cables.1", "cables.N.FIELD"]),
        ("platform.mass=[1,", ["--set platform.mass", "'[1,'", "not valid YAML"]),
        ("platform.mass.x=1", ["--set platform.mass.x", "not a mapping"]),
        ("platform.mass=-1", ["platform.mass: must be > 0 kg", "got -1 kg"]),
        ("platform.mass=heavy", ["platform.mass: expected a number [kg]", "'heavy'"]),
        ("platform.mass=", ["platform.mass: expected a number [kg]", "None"]),
        ("cables.*.tension_min=0.6", ["tension_max: must exceed tension_min = 0.6 N", "got 0.5 N"]),
        ("cables.*.anchor=[1, 1]", ["anchor: coincides with", "[1., 1.] m"]),
        ("motion=4T", ["motion: unknown motion type '4T'"]),
        ("platform.colour=red", ["platform.colour: unknown key"]),
    ],
)
def test_bad_overrides(good_planar_file, override, parts):
    with pytest.raises(RobotError) as info:
        load_robot(good_planar_file, [override])
    message = str(info.value)
    assert "\n" not in message
    for part in parts:
        assert part in message, f"{part!r} not in {message!r}"


def test_cable_selected_by_name(tmp_path):
    text = (
        "format: cdpr-robot/1\nunits: SI\nmotion: 2T\nplatform: {mass: 1.0}\n"
        "defaults: {drum_radius: 0.1, drum_inertia: 5.0e-4, tension_min: 0.1, tension_max: 0.5, torque_max: 0.3}\n"
        "cables:\n  - {name: left, anchor: [0, 0]}\n  - {name: right, anchor: [5, 0]}\n  - {name: top, anchor: [2, 5]}\n"
    )
    p = tmp_path / "named.yaml"
    p.write_text(text, encoding="utf-8")
    robot = load_robot(p, ["cables.top.torque_max=0.9", "cables.1.torque_max=0.1"])
    assert robot.cable_names == ("left", "right", "top")
    np.testing.assert_array_equal(robot.torque_max, [0.1, 0.3, 0.9])


def test_default_robot_is_the_thesis_case_study():
    robot = default_robot()
    assert robot.motion == "planar-point" and robot.m == 4
    np.testing.assert_array_equal(robot.anchors, [[0, 0], [5, 0], [5, 5], [0, 5]])
    np.testing.assert_array_equal(robot.drum_radius, [0.1] * 4)
    np.testing.assert_array_equal(robot.drum_inertia, [5e-4] * 4)
    np.testing.assert_array_equal(robot.tension_min, [0.1] * 4)
    np.testing.assert_array_equal(robot.tension_max, [0.5] * 4)
    np.testing.assert_array_equal(robot.torque_max, [0.3] * 4)
    np.testing.assert_array_equal(robot.gravity, [0, 0])
    assert robot.mass == 0.08
    assert load_robot(None).mass == robot.mass
    assert default_robot(["platform.mass=0.05"]).mass == 0.05


# ---------------------------------------------------------------------------- the Robot itself
def test_robot_is_immutable_and_arrays_read_only(planar4):
    with pytest.raises(dataclasses.FrozenInstanceError):
        planar4.mass = 1.0
    for name in ("anchors", "attachments", "drum_radius", "drum_inertia", "tension_min",
                 "tension_max", "torque_max", "gravity", "frame_min", "frame_max"):
        arr = getattr(planar4, name)
        with pytest.raises(ValueError):
            arr[0] = 1.0
    # construction copies: changing the caller's array does not change the robot
    anchors = np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]])
    r = Robot("2T", anchors, 1.0, 0.1, 5e-4, 0.1, 0.5, 0.3)
    anchors[0] = [9.0, 9.0]
    np.testing.assert_array_equal(r.anchors[0], [0, 0])


def test_replace_validates_again(planar4):
    heavier = planar4.replace(mass=2.0)
    assert heavier.mass == 2.0 and planar4.mass == 0.08
    with pytest.raises(RobotError, match=r"platform.mass: must be > 0 kg, got -1 kg"):
        planar4.replace(mass=-1.0)
    with pytest.raises(RobotError, match=r"cables.3.torque_max: must be > 0 N m, got 0 N m"):
        planar4.replace(torque_max=[0.3, 0.3, 0.0, 0.3])
    with pytest.raises(RobotError, match=r"cables.\*.drum_radius: expected 4 values \[m\]"):
        dataclasses.replace(planar4, drum_radius=[0.1, 0.1])


@pytest.mark.parametrize(
    "changes, pattern",
    [
        (dict(mass=float("nan")), r"platform.mass: non-finite value nan kg"),
        (dict(mass=True), r"platform.mass: expected a number \[kg\], got True"),
        (dict(mass="1"), r"platform.mass: expected a number \[kg\]"),
        (dict(mass=10**400), r"platform.mass: number too large"),
        (dict(anchors=[[0, 0], [5, 0], [5, float("inf")]]), r"anchors: non-finite value"),
        (dict(anchors=[[0, 0, 0], [5, 0, 0], [5, 5, 0]]), r"anchors: expected shape \(m, 2\) \[m\]"),
        (dict(anchors=[[0, 0], [5, 0], [0, 0]]), r"cables.3.anchor: coincides with cables.1.anchor"),
        (dict(motion="4T"), r"motion: unknown motion type '4T'"),
        (dict(gravity=[0, 0, -9.81]), r"gravity: expected 2 numbers \[m/s\^2\]"),
        (dict(tension_min=-1.0), r"cables.1.tension_min: must be >= 0 N, got -1 N"),
        (dict(cable_names=("a", "a", "b")), r"cable_names: names must be unique"),
        (dict(inertia=1e-3), r"platform.inertia: a planar-point platform is a point"),
        (dict(attachments=[[0.1, 0], [0, 0], [0, 0]]), r"cables.\*.attachment: a planar-point platform is a point"),
        (dict(frame_min=[0, 0], frame_max=[-1, 5]), r"frame.max: must be >= frame.min"),
        # found by fuzzing the constructor: these raised TypeError / ValueError or were accepted
        (dict(mass=None), r"platform.mass: expected a number \[kg\], got None"),
        (dict(mass=1 + 2j), r"platform.mass: expected a number \[kg\], got \(1\+2j\)"),
        (dict(anchors=[[0, 0], [5, 0], [5, 5 + 1j]]), r"anchors: expected rows of 2 numbers \[m\]"),
        (dict(drum_radius=[0.1, None, 0.1]), r"cables.\*.drum_radius: expected a number \[m\]"),
        (dict(motion=np.array(["2T"])), r"motion: unknown motion type array"),
        (dict(cable_names=3), r"cable_names: expected a sequence of strings, got 3"),
        (dict(cable_names="abc"), r"cable_names: expected a sequence of strings, got 'abc'"),
        (dict(cable_names=[[1, 2], [3]]), r"cable_names: expected a sequence of strings"),
        (dict(mass=np.eye(3)), r"platform.mass: expected a number \[kg\], got array\(\[\[1., 0., 0.\], \[0."),
    ],
)
def test_robot_constructor_errors(changes, pattern):
    base = dict(motion="2T", anchors=[[0, 0], [5, 0], [5, 5]], mass=1.0, drum_radius=0.1,
                drum_inertia=5e-4, tension_min=0.1, tension_max=0.5, torque_max=0.3)
    base.update(changes)
    with pytest.raises(RobotError, match=pattern) as info:
        Robot(**base)
    assert "\n" not in str(info.value)


def test_numpy_scalars_and_name_sequences_are_accepted():
    base = dict(motion="2T", anchors=np.array([[0, 0], [5, 0], [5, 5]], dtype=object), drum_radius=0.1,
                drum_inertia=5e-4, tension_min=0.1, tension_max=0.5, torque_max=np.float32(0.3))
    r = Robot(mass=np.int64(2), cable_names=np.array(["a", "b", "c"]), **base)
    assert r.mass == 2.0 and r.cable_names == ("a", "b", "c")
    assert Robot(mass=np.float32(0.5), cable_names=[1, 2, 3], **base).cable_names == ("1", "2", "3")


def test_rigid_needs_attachments_and_inertia():
    anchors = [[0, 0], [5, 0], [5, 5], [0, 5]]
    common = dict(anchors=anchors, mass=1.0, drum_radius=0.1, drum_inertia=5e-4, tension_min=0.1,
                  tension_max=0.5, torque_max=0.3)
    with pytest.raises(RobotError, match=r"cables.\*.attachment: missing"):
        Robot("1R2T", inertia=1e-3, **common)
    with pytest.raises(RobotError, match=r"platform.inertia: missing.*\[kg m\^2\]"):
        Robot("1R2T", attachments=np.zeros((4, 2)), **common)
    # rigid bodies may share an anchor when the attachments differ (a parallelogram pair)
    r = Robot("1R2T", attachments=[[-0.1, 0], [0.1, 0], [0.1, 0.1], [-0.1, 0.1]], inertia=1e-3,
              **{**common, "anchors": [[0, 0], [0, 0], [5, 5], [0, 5]]})
    assert r.m == 4


def test_spatial_inertia_forms():
    a = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1]], float)
    att = 0.1 * (a - 0.5)
    common = dict(anchors=a, attachments=att, mass=1.0, drum_radius=0.1, drum_inertia=5e-4,
                  tension_min=0.1, tension_max=0.5, torque_max=0.3)
    principal = Robot("3R3T", inertia=[1e-2, 2e-2, 3e-2], **common)
    np.testing.assert_array_equal(principal.inertia, np.diag([1e-2, 2e-2, 3e-2]))
    J = np.array([[2e-2, 1e-3, 0], [1e-3, 2e-2, 0], [0, 0, 1e-2]])
    full = Robot("3R3T", inertia=J, **common)
    np.testing.assert_array_equal(full.inertia, J)
    assert (full.n, full.rotational_dof, full.pose_size, full.shorthand) == (6, 3, 6, "3R3T")


# ---------------------------------------------------------------------------- round trip
def _to_mapping(robot: Robot) -> dict:
    """A robot-file mapping written independently of robot_file (per-cable values, no defaults)."""
    cables = []
    for i, name in enumerate(robot.cable_names):
        c = {"name": name, "anchor": robot.anchors[i].tolist()}
        if robot.is_rigid:
            c["attachment"] = robot.attachments[i].tolist()
        for key in ("drum_radius", "drum_inertia", "tension_min", "tension_max", "torque_max"):
            c[key] = float(getattr(robot, key)[i])
        cables.append(c)
    platform = {"mass": robot.mass}
    if robot.is_rigid:
        platform["inertia"] = float(robot.inertia[0, 0]) if robot.d == 2 else robot.inertia.tolist()
    return {
        "format": "cdpr-robot/1", "units": "SI", "name": robot.name, "motion": robot.shorthand,
        "platform": platform, "gravity": robot.gravity.tolist(),
        "frame": {"min": robot.frame_min.tolist(), "max": robot.frame_max.tolist()},
        "cables": cables,
    }


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(robots())
def test_round_trip_through_yaml(robot):
    text = yaml.safe_dump(_to_mapping(robot))
    back = robot_from_mapping(yaml.safe_load(text))
    assert back.motion == robot.motion and back.cable_names == robot.cable_names
    for name in ("anchors", "attachments", "drum_radius", "drum_inertia", "tension_min",
                 "tension_max", "torque_max", "gravity", "frame_min", "frame_max"):
        np.testing.assert_array_equal(getattr(back, name), getattr(robot, name), err_msg=name)
    assert back.mass == robot.mass
    if robot.is_rigid:
        np.testing.assert_array_equal(back.inertia, robot.inertia)


def test_square_helper_is_valid():
    assert square_planar().m == 4
    assert square_planar("1R2T").is_rigid
