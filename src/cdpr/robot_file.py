"""Robot files: YAML in, a validated :class:`~cdpr.robot.Robot` out.

Format (``format: cdpr-robot/1``, ``units: SI``)::

    format: cdpr-robot/1
    units: SI
    name: my-robot
    motion: planar-point          # planar-point (2T) | planar-rigid (1R2T) | spatial-point (3T) | spatial-rigid (3R3T)
    plane: xy                     # planar robots, optional: the world axes of the plane, xy (default) | xz | yz
    platform:
      mass: 0.05                  # kg
      inertia: 0.001              # kg m^2; rigid bodies only: Izz (planar), [Ixx, Iyy, Izz] or 3x3 (spatial)
    gravity: [0, -9.81]           # m/s^2, optional (default zero)
    frame: {min: [0, 0], max: [5, 5]}   # m, optional (default: bounding box of the anchors)
    defaults:                     # values shared by every cable; a cable's own value overrides
      drum_radius: 0.1            # m, optional: none at all is an ideal drive train (no drums)
      drum_inertia: 5.0e-4        # kg m^2, optional (default: massless drums)
      tension_min: 0.1            # N
      tension_max: 0.5            # N
      torque_max: 0.3             # N m, optional motor torque limit (default: none)
      speed_max: 50               # rad/s, optional motor speed limit (default: none)
      cable_stiffness: 2.0e5      # N, optional axial stiffness EA (default: rigid)
      cable_density: 0.01         # kg/m, optional linear mass density (default: massless)
      friction_coulomb: 0.01      # N m, optional Coulomb friction torque at the drum (default: 0)
      friction_viscous: 1.0e-4    # N m s/rad, optional viscous friction at the drum (default: 0)
    cables:
      - name: "1"
        anchor: [0, 0]            # m, frame exit point
        attachment: [0, 0]        # m, platform frame (rigid bodies only)

Overrides (``--set KEY=VALUE``) are applied to the mapping before validation: ``platform.mass=0.08``,
``cables.*.torque_max=0.5`` (every cable), ``cables.2.anchor=[0,5]`` (cable number 2, counting
from 1, or a cable name), ``defaults.drum_radius=0.05``. VALUE is read as YAML.

PyYAML is imported on first use only (:mod:`cdpr._yaml`), so ``import cdpr`` stays light.
"""

from __future__ import annotations

import copy
import math
from importlib import resources

from ._yaml import load_yaml, parse_yaml_mapping, read_yaml_mapping, strict_loader, yaml_module
from .robot import Robot, RobotError, _show

__all__ = ["load_robot", "robot_from_mapping", "apply_overrides", "default_robot", "DEFAULT_ROBOT_FILE", "FORMAT"]

FORMAT = "cdpr-robot/1"
DEFAULT_ROBOT_FILE = "thesis_planar4.yaml"

_TOP_KEYS = {"format", "units", "name", "description", "motion", "plane", "platform", "gravity", "frame", "defaults",
             "cables"}
_PLATFORM_KEYS = {"mass", "inertia"}
_CABLE_VALUE_KEYS = {
    "drum_radius": "m",
    "drum_inertia": "kg m^2",
    "tension_min": "N",
    "tension_max": "N",
    "torque_max": "N m",
}
# The drive train: given for every cable (directly or in defaults) or for none. None at all is an
# ideal drive train: no drums (drum_radius), massless drums (drum_inertia), no torque limit.
_CABLE_DRIVE_KEYS = ("drum_radius", "drum_inertia", "torque_max")
# Optional per-cable values: omitted means no limit.
_CABLE_OPTIONAL_KEYS = {"speed_max": "rad/s", "cable_stiffness": "N", "cable_density": "kg/m",
                        "friction_coulomb": "N m", "friction_viscous": "N m s/rad"}
# What an omitted optional value means: no speed limit, a rigid cable, a massless cable, no friction.
_CABLE_OPTIONAL_DEFAULTS = {"speed_max": math.inf, "cable_stiffness": math.inf, "cable_density": 0.0,
                            "friction_coulomb": 0.0, "friction_viscous": 0.0}
_CABLE_KEYS = {"name", "anchor", "attachment", *_CABLE_VALUE_KEYS, *_CABLE_OPTIONAL_KEYS}
_FRAME_KEYS = {"min", "max"}


# The strict loader lives in ._yaml (shared with the path and sweep files); these names stay.
_yaml = yaml_module
_strict_loader = strict_loader


#: Most cables a robot file may have (a robot has a few to a few tens).
MAX_CABLES = 100
#: Longest cable name [characters].
MAX_NAME = 64


def _key(key) -> str:
    """A key as it goes into a message: itself when short and printable, else its bounded repr."""
    return key if isinstance(key, str) and len(key) <= 64 and key.isprintable() else _show(key)


def _check_keys(where: str, mapping: dict, allowed: set):
    for key in mapping:
        if key not in allowed:
            raise RobotError(f"{where}{_key(key)}: unknown key; expected one of {', '.join(sorted(allowed))}")


def _require_mapping(where: str, value):
    if not isinstance(value, dict):
        raise RobotError(f"{where}: expected a mapping, got {type(value).__name__} {_show(value)}")
    return value


def _number(where: str, value, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RobotError(f"{where}: expected a number [{unit}], got {_show(value)}")
    try:
        v = float(value)
    except OverflowError:  # a YAML integer beyond the float range; too long to print
        raise RobotError(f"{where}: number too large ({len(str(abs(value)))} digits) [{unit}]") from None
    if not math.isfinite(v):
        raise RobotError(f"{where}: non-finite value {_show(value)} {unit}")
    return v


def _optional_number(where: str, value, unit: str) -> float:
    """A limit that may be left out: infinite is refused with the hint to omit it."""
    if isinstance(value, float) and math.isinf(value) and value > 0:
        raise RobotError(f"{where}: non-finite value {_show(value)} {unit}; leave the key out for no limit")
    return _number(where, value, unit)


def _vector(where: str, value, size: int, unit: str) -> list[float]:
    if not isinstance(value, (list, tuple)):
        raise RobotError(f"{where}: expected a list of {size} numbers [{unit}], got {_show(value)}")
    if len(value) != size:
        raise RobotError(f"{where}: expected {size} numbers [{unit}], got {len(value)} ({_show(value)})")
    return [_number(f"{where}[{i}]", x, unit) for i, x in enumerate(value)]


def robot_from_mapping(data) -> Robot:
    """Build and validate a robot from the mapping of a robot file.

    Raises
    ------
    RobotError
        With a one-line message naming the field, the value and the unit.

    Examples
    --------
    >>> from cdpr.robot_file import robot_from_mapping
    >>> robot = robot_from_mapping({
    ...     "format": "cdpr-robot/1", "units": "SI", "motion": "planar-point",
    ...     "platform": {"mass": 0.08},
    ...     "defaults": {"drum_radius": 0.1, "drum_inertia": 5e-4, "tension_min": 0.1,
    ...                  "tension_max": 0.5, "torque_max": 0.3},
    ...     "cables": [{"anchor": [0, 0]}, {"anchor": [5, 0]}, {"anchor": [5, 5]}, {"anchor": [0, 5]}],
    ... })
    >>> robot.m, robot.cable_names
    (4, ('1', '2', '3', '4'))
    """
    from .robot import MOTION_ALIASES, MOTION_TYPES

    data = _require_mapping("robot file", data)
    _check_keys("", data, _TOP_KEYS)
    for key in ("format", "units", "motion", "platform", "cables"):
        if key not in data:
            raise RobotError(f"{key}: missing (required)")
    if data["format"] != FORMAT:
        raise RobotError(f"format: unsupported format {_show(data['format'])}; expected {FORMAT!r}")
    if data["units"] != "SI":
        raise RobotError(f"units: only 'SI' is supported, got {_show(data['units'])}")
    motion = data["motion"]
    if not isinstance(motion, str) or MOTION_ALIASES.get(motion, motion) not in MOTION_TYPES:
        raise RobotError(
            f"motion: unknown motion type {_show(motion)}; expected one of "
            + ", ".join(f"{k} ({a})" for a, k in MOTION_ALIASES.items())
        )
    d, rdof, rigid = MOTION_TYPES[MOTION_ALIASES.get(motion, motion)]

    platform = _require_mapping("platform", data["platform"])
    _check_keys("platform.", platform, _PLATFORM_KEYS)
    if "mass" not in platform:
        raise RobotError("platform.mass: missing (required) [kg]")
    mass = _number("platform.mass", platform["mass"], "kg")
    inertia = platform.get("inertia")
    if rigid and inertia is None:
        raise RobotError(f"platform.inertia: missing; a {motion} platform needs it [kg m^2]")
    if inertia is not None:
        if isinstance(inertia, (list, tuple)):
            flat = [x for row in inertia for x in (row if isinstance(row, (list, tuple)) else [row])]
            for x in flat:
                _number("platform.inertia", x, "kg m^2")
        else:
            _number("platform.inertia", inertia, "kg m^2")

    gravity = None
    if data.get("gravity") is not None:
        gravity = _vector("gravity", data["gravity"], d, "m/s^2")

    frame_min = frame_max = None
    if data.get("frame") is not None:
        frame = _require_mapping("frame", data["frame"])
        _check_keys("frame.", frame, _FRAME_KEYS)
        if "min" in frame:
            frame_min = _vector("frame.min", frame["min"], d, "m")
        if "max" in frame:
            frame_max = _vector("frame.max", frame["max"], d, "m")

    defaults = data.get("defaults") or {}
    defaults = _require_mapping("defaults", defaults)
    _check_keys("defaults.", defaults, set(_CABLE_VALUE_KEYS) | set(_CABLE_OPTIONAL_KEYS))
    for key, unit in {**_CABLE_VALUE_KEYS, **_CABLE_OPTIONAL_KEYS}.items():
        if key in defaults:
            check = _optional_number if key in _CABLE_OPTIONAL_KEYS or key == "torque_max" else _number
            check(f"defaults.{key}", defaults[key], unit)

    cables = data["cables"]
    if not isinstance(cables, list) or not cables:
        raise RobotError(f"cables: expected a non-empty list of cables, got {_show(cables)}")
    names, anchors, attachments = [], [], []
    values = {k: [] for k in _CABLE_VALUE_KEYS}
    optional = {k: [] for k in _CABLE_OPTIONAL_KEYS}
    if len(cables) > MAX_CABLES:
        raise RobotError(f"cables: {len(cables)} cables, more than the {MAX_CABLES} a robot may have")
    for i, cable in enumerate(cables):
        cable = _require_mapping(f"cables.{i + 1}", cable)
        if "name" in cable:
            name = cable["name"]
            if isinstance(name, bool) or not isinstance(name, (str, int)):
                raise RobotError(f"cables.{i + 1}.name: expected a string, got {_show(name)}")
            name = str(name)
            if not name or len(name) > MAX_NAME or not name.isprintable() or any(
                    "\ud800" <= ch <= "\udfff" for ch in name):
                raise RobotError(f"cables.{i + 1}.name: expected 1 to {MAX_NAME} printable characters, "
                                 f"got {_show(name)}")
        label = str(cable.get("name", i + 1))
        where = f"cables.{label}"
        _check_keys(where + ".", cable, _CABLE_KEYS)
        names.append(label)
        if "anchor" not in cable:
            raise RobotError(f"{where}.anchor: missing (required) [m]")
        anchors.append(_vector(f"{where}.anchor", cable["anchor"], d, "m"))
        if rigid:
            if "attachment" not in cable:
                raise RobotError(f"{where}.attachment: missing; a {motion} platform needs it [m]")
            attachments.append(_vector(f"{where}.attachment", cable["attachment"], d, "m"))
        elif "attachment" in cable:
            att = _vector(f"{where}.attachment", cable["attachment"], d, "m")
            if any(att):
                raise RobotError(
                    f"{where}.attachment: a {motion} platform is a point; got {att} m "
                    "(use a '-rigid' motion type for a body)"
                )
        for key, unit in _CABLE_VALUE_KEYS.items():
            check = _optional_number if key == "torque_max" else _number
            if key in cable:
                values[key].append(check(f"{where}.{key}", cable[key], unit))
            elif key in defaults:
                values[key].append(float(defaults[key]))
            elif key in _CABLE_DRIVE_KEYS:
                values[key].append(None)
            else:
                raise RobotError(f"{where}.{key}: missing, and no defaults.{key} [{unit}]")
        for key, unit in _CABLE_OPTIONAL_KEYS.items():
            if key in cable:
                optional[key].append(_optional_number(f"{where}.{key}", cable[key], unit))
            else:
                optional[key].append(float(defaults[key]) if key in defaults else _CABLE_OPTIONAL_DEFAULTS[key])
    if len(set(names)) != len(names):
        raise RobotError(f"cables: cable names must be unique, got {names}")
    for key in _CABLE_DRIVE_KEYS:
        given = [v is not None for v in values[key]]
        if not any(given):
            values[key] = None
        elif not all(given):
            i = given.index(False)
            raise RobotError(
                f"cables.{names[i]}.{key}: missing, and no defaults.{key} [{_CABLE_VALUE_KEYS[key]}] "
                f"(other cables have one; leave it out of every cable for an ideal drive train)"
            )

    return Robot(
        motion=motion,
        anchors=anchors,
        attachments=attachments if rigid else None,
        mass=mass,
        inertia=inertia,
        gravity=gravity,
        frame_min=frame_min,
        frame_max=frame_max,
        cable_names=tuple(names),
        name=str(data.get("name", "robot")),
        plane=data.get("plane"),
        description=str(data.get("description", "")),
        **values,
        speed_max=optional["speed_max"],
        cable_stiffness=optional["cable_stiffness"],
        cable_density=optional["cable_density"],
        friction_coulomb=optional["friction_coulomb"],
        friction_viscous=optional["friction_viscous"],
    )


def _parse_override(text: str):
    if "=" not in text:
        raise RobotError(f"--set {text}: expected KEY=VALUE, e.g. platform.mass=0.08")
    key, _, raw = text.partition("=")
    key = key.strip()
    if not key:
        raise RobotError(f"--set {text}: empty key")
    try:
        value = load_yaml(raw, f"--set {key}", RobotError)
    except RobotError as exc:
        if "not valid YAML" in str(exc):
            raise RobotError(f"--set {key}: value {_show(raw)} is not valid YAML") from None
        raise
    return key, value


def apply_overrides(data: dict, overrides) -> dict:
    """A copy of a robot-file mapping with ``KEY=VALUE`` overrides applied.

    Examples
    --------
    >>> from cdpr.robot_file import apply_overrides
    >>> data = {"platform": {"mass": 0.08}, "cables": [{"name": "a"}, {"name": "b"}]}
    >>> new = apply_overrides(data, ["platform.mass=0.1", "cables.*.torque_max=0.5", "cables.b.anchor=[5,0]"])
    >>> new["platform"], new["cables"][1]
    ({'mass': 0.1}, {'name': 'b', 'torque_max': 0.5, 'anchor': [5, 0]})
    >>> data["platform"]["mass"]  # the input is not changed
    0.08
    """
    data = copy.deepcopy(data)
    for text in overrides or ():
        key, value = _parse_override(text)
        parts = key.split(".")
        if parts[0] == "cables":
            if len(parts) != 3:
                raise RobotError(f"--set {key}: expected cables.N.FIELD or cables.*.FIELD")
            cables = data.get("cables")
            if not isinstance(cables, list):
                raise RobotError(f"--set {key}: the robot has no cable list to override")
            sel = parts[1]
            if sel == "*":
                targets = cables
            else:
                targets = [
                    c
                    for i, c in enumerate(cables)
                    if isinstance(c, dict) and (str(c.get("name", i + 1)) == sel)
                ]
                if not targets and sel.isdigit() and 1 <= int(sel) <= len(cables):
                    targets = [cables[int(sel) - 1]]
                if not targets:
                    raise RobotError(f"--set {key}: no cable named or numbered {_show(sel)} (cables count from 1)")
            if parts[2] not in _CABLE_KEYS:
                raise RobotError(f"--set {key}: unknown cable field {_show(parts[2])}; expected one of {', '.join(sorted(_CABLE_KEYS))}")
            for c in targets:
                if isinstance(c, dict):
                    c[parts[2]] = value
            continue
        node = data
        for p in parts[:-1]:
            if not isinstance(node, dict):
                raise RobotError(f"--set {key}: {_show(p)} is not a mapping")
            node = node.setdefault(p, {})
        if not isinstance(node, dict):
            raise RobotError(f"--set {key}: parent is not a mapping")
        node[parts[-1]] = value
    return data


def read_mapping(path=None) -> dict:
    """The raw mapping of a robot file (the embedded default when ``path`` is None).

    Examples
    --------
    >>> from cdpr.robot_file import read_mapping
    >>> data = read_mapping()
    >>> data["format"], data["motion"], len(data["cables"])
    ('cdpr-robot/1', 'planar-point', 4)
    """
    if path is None:
        text = resources.files("cdpr").joinpath("data", DEFAULT_ROBOT_FILE).read_text(encoding="utf-8")
        return parse_yaml_mapping(text, f"<embedded {DEFAULT_ROBOT_FILE}>", "robot file", RobotError)
    return read_yaml_mapping(path, "robot file", RobotError)


def load_robot(path=None, overrides=()) -> Robot:
    """Load, override and validate a robot file; the embedded thesis robot when ``path`` is None.

    The file is read as YAML (``format: cdpr-robot/1``, ``units: SI``; the module docstring gives
    the format), the overrides are applied to the mapping in order, and the result is validated
    once into an immutable :class:`~cdpr.robot.Robot`.

    Parameters
    ----------
    path : str or os.PathLike, optional
        Robot file (YAML) anywhere on disk. ``None`` (the default) loads the embedded case study
        of thesis ch. 4, ``src/cdpr/data/thesis_planar4.yaml`` (4 cables, planar point mass of
        0.08 kg, frame 5 x 5 m).
    overrides : sequence of str, optional
        ``KEY=VALUE`` overrides applied before validation, VALUE read as YAML:
        ``"platform.mass=0.1"`` [kg], ``"cables.*.torque_max=0.5"`` (every cable) [N m],
        ``"cables.2.anchor=[5,0]"`` (cable number 2 counting from 1, or a cable name) [m],
        ``"defaults.drum_radius=0.05"`` [m], ``"gravity=[0,-9.81]"`` [m/s^2]. Empty by default.

    Returns
    -------
    Robot
        The validated robot: SI units throughout, anchors ``(m, d)`` [m], per-cable limits
        ``(m,)`` (tensions [N], torques [N m], drum radii [m] and inertias [kg m^2]).

    Raises
    ------
    RobotError
        (a ``ValueError``) with a one-line message naming the field, the value and the unit: a
        missing or unreadable file, a file that is not YAML, an unknown or missing key, a vector
        of the wrong length, a non-positive mass, ``tension_min >= tension_max``, coincident
        anchors, a malformed override.

    Examples
    --------
    >>> from cdpr.robot_file import load_robot
    >>> robot = load_robot(None, ["cables.*.torque_max=0.5", "gravity=[0,-9.81]"])
    >>> robot.torque_max.tolist(), robot.gravity.tolist()
    ([0.5, 0.5, 0.5, 0.5], [0.0, -9.81])
    >>> load_robot(None, ["platform.mass=-1"])
    Traceback (most recent call last):
    ...
    cdpr.robot.RobotError: platform.mass: must be > 0 kg, got -1 kg
    """
    return robot_from_mapping(apply_overrides(read_mapping(path), overrides))


def default_robot(overrides=()) -> Robot:
    """The thesis case study (ch. 4), embedded in the package.

    Examples
    --------
    >>> from cdpr.robot_file import default_robot
    >>> robot = default_robot()
    >>> robot.name, robot.mass, robot.anchors.tolist()
    ('thesis-planar-4', 0.08, [[0.0, 0.0], [5.0, 0.0], [5.0, 5.0], [0.0, 5.0]])
    """
    return load_robot(None, overrides)
