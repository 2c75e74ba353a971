"""Path files: YAML in, a validated :class:`~cdpr.paths.Path` out (and back).

Format (``format: cdpr-path/1``; SI units, angles in rad)::

    format: cdpr-path/1
    type: arc                     # line | arc | polyline | spline | turn | segments
    center: [2.5, 2.5]            # m
    radius: 1.5                   # m
    start_angle: 0.5              # rad
    end_angle: 2.5                # rad, counter-clockwise when end_angle > start_angle
    orientation: 0.0              # optional: constant angle (planar) or rotation vector (spatial)
    multi_turn: false             # optional: true lets the angles go beyond one turn (2 pi rad)

The keys of each type (optional ones in brackets; every type but ``turn`` and ``segments`` also
takes ``[orientation]`` or ``[orientations]``, one per waypoint):

* ``line``: ``start``, ``end``;
* ``arc``: ``center``, ``radius``, ``start_angle``, ``end_angle``, ``[normal]``, ``[reference]``
  (spatial arcs only, see :class:`~cdpr.paths.Arc`);
* ``polyline``: ``points``, ``[blend_radius]`` (one number, or one per corner);
* ``spline``: ``points``;
* ``turn``: ``position``, ``orientations`` (start and end);
* ``segments``: ``segments``, a list of mappings of the types above (without ``format``),
  joined end to start.

Every angle of a file stays within one turn (:data:`TURN` rad, with :data:`TURN_SLACK` rad of
slack for a rounded ``2 pi``) unless the path mapping says ``multi_turn: true`` (a ``segments``
mapping says it for all its pieces): an arc's ``start_angle``, ``end_angle`` and its sweep
``end_angle - start_angle``; a planar orientation and the change between consecutive
orientations (a ``turn``'s rotation); the angle of a spatial rotation vector. So ``end_angle: 90``
written in degrees is refused (``90 rad is 14.3 turns``), not drawn 14 times round.

Optional ``name``, ``description`` and ``units: SI`` at the top. Bad files raise a one-line
:class:`~cdpr.paths.PathError` naming the field (``segments.2.radius``; list items count from 1),
the value and the unit.
"""

from __future__ import annotations

import math

import numpy as np

from ._base import Path, PathError
from ._checks import show
from .kinds import Arc, Line, Polyline, Segments, Turn
from .spline import Spline

__all__ = ["load_path", "path_from_mapping", "path_to_mapping", "save_path", "FORMAT", "PATH_TYPES", "TURN"]

FORMAT = "cdpr-path/1"

_ORIENT = ("orientation", "orientations")
#: For each type: its class, required keys with their units, optional keys with their units.
PATH_TYPES = {
    "line": (Line, {"start": "m", "end": "m"}, {"orientation": "rad", "orientations": "rad"}),
    "arc": (Arc, {"center": "m", "radius": "m", "start_angle": "rad", "end_angle": "rad"},
            {"normal": "", "reference": "", "orientation": "rad", "orientations": "rad"}),
    "polyline": (Polyline, {"points": "m"}, {"blend_radius": "m", "orientation": "rad", "orientations": "rad"}),
    "spline": (Spline, {"points": "m"}, {"orientation": "rad", "orientations": "rad"}),
    "turn": (Turn, {"position": "m", "orientations": "rad"}, {}),
    "segments": (Segments, {"segments": ""}, {}),
}
_TOP_KEYS = {"format", "units", "name", "description"}
#: The key that lets the angles of a path mapping (and of its segments) go beyond one turn.
MULTI_TURN = "multi_turn"
#: One turn [rad]: the most any angle of a path file may measure without ``multi_turn: true``.
TURN = 2 * math.pi
#: Slack over :data:`TURN` [rad], so that a rounded 2 pi (6.2832) is one turn.
TURN_SLACK = 1e-4


def _a(kind: str) -> str:
    return ("an " if kind[0] in "aeiou" else "a ") + kind


def _angle_text(value) -> str:
    return f"{value:g}" if np.ndim(value) == 0 else "[" + ", ".join(f"{x:g}" for x in np.ravel(value)) + "]"


def _beyond_a_turn(path) -> str | None:
    """The first angle of ``path`` (not of its segments) beyond one turn, as a message, or None.

    The angles: an arc's two ends and its sweep; the planar orientations and their changes from
    one waypoint to the next; the angle (length) of a spatial rotation vector.
    """
    checks = []  # (field, value as written [rad], the angle it measures [rad], "from ..." or "")
    if isinstance(path, Arc):
        a0, a1 = path.start_angle, path.end_angle
        checks += [("start_angle", a0, a0, ""), ("end_angle", a1, a1, ""),
                   ("end_angle", a1, a1 - a0, f" from start_angle = {a0:g} rad")]
    orient = getattr(path, "_orient", None)
    if orient is not None and (orient.kind != "constant" or orient.mapping()):
        values = np.asarray(orient.values, dtype=float)
        names = ["orientation"] if orient.kind == "constant" else [f"orientations.{k + 1}" for k in range(len(values))]
        for k, (name, v) in enumerate(zip(names, values)):
            if v.size == 1:
                checks.append((name, float(v[0]), float(v[0]), ""))
                if k:
                    checks.append((name, float(v[0]), float(v[0] - values[k - 1][0]),
                                   f" from {names[k - 1]} = {values[k - 1][0]:g} rad"))
            else:
                checks.append((name, v, float(np.linalg.norm(v)), ""))
    for name, value, angle, frm in checks:
        if abs(angle) > TURN + TURN_SLACK:
            rotation = "a rotation of " if np.ndim(value) else ""
            turns = abs(angle) / TURN
            turns = f"{turns:.3g}" if turns >= 1.01 else f"{turns:.6g}"  # never a bare "1 turns"
            return (f"{name}: {_angle_text(value)} rad is {rotation}{turns} turns{frm}; angles "
                    f"are in radians ({_angle_text(value)} deg = {_angle_text(np.radians(value))} rad); "
                    f"for more than one turn set {MULTI_TURN}: true")
    return None


def _build(data, where: str, multi_turn: bool = False) -> Path:
    if not isinstance(data, dict):
        raise PathError(f"{where or 'path'}: expected a mapping with a 'type', got {show(data)}")
    pre = f"{where}." if where else ""
    if "type" not in data:
        raise PathError(f"{pre}type: missing (required); expected one of {', '.join(PATH_TYPES)}")
    kind = data["type"]
    if not isinstance(kind, str) or kind not in PATH_TYPES:
        raise PathError(f"{pre}type: unknown path type {show(kind)}; expected one of {', '.join(PATH_TYPES)}")
    cls, required, optional = PATH_TYPES[kind]
    allowed = {"type", MULTI_TURN, *required, *optional} | (_TOP_KEYS if not where else set())
    for key in data:
        if key not in allowed:
            raise PathError(f"{pre}{key}: unknown key for {_a(kind)} path; expected one of "
                            f"{', '.join(sorted(allowed - _TOP_KEYS - {'type'}))}")
    for key, unit in required.items():
        if key not in data:
            raise PathError(f"{pre}{key}: missing (required for {_a(kind)} path)" + (f" [{unit}]" if unit else ""))
    if MULTI_TURN in data:
        if not isinstance(data[MULTI_TURN], bool):
            raise PathError(f"{pre}{MULTI_TURN}: expected true or false, got {show(data[MULTI_TURN])}")
        multi_turn = multi_turn or data[MULTI_TURN]
    kwargs = {k: data[k] for k in (*required, *optional) if k in data}
    if kind == "segments":
        items = data["segments"]
        if not isinstance(items, list) or not items:
            raise PathError(f"{pre}segments: expected a non-empty list of paths, got {show(items)}")
        kwargs["segments"] = [_build(item, f"{pre}segments.{i + 1}", multi_turn) for i, item in enumerate(items)]
    try:
        path = cls(**kwargs)
    except PathError as exc:
        if not pre:
            raise
        raise PathError(f"{pre}{exc}") from None
    problem = None if multi_turn else _beyond_a_turn(path)
    if problem is not None:
        raise PathError(pre + problem)
    return path


def _mark_multi_turn(path, mapping: dict) -> dict:
    """``mapping`` with ``multi_turn: true`` on each piece whose angles go beyond one turn."""
    if isinstance(path, Segments):
        for seg, sub in zip(path.segments, mapping["segments"]):
            _mark_multi_turn(seg, sub)
    elif _beyond_a_turn(path) is not None:
        mapping[MULTI_TURN] = True
    return mapping


def path_from_mapping(data) -> Path:
    """Validate the mapping of a path file and build its path.

    Parameters
    ----------
    data : dict
        The file's top-level mapping (``format``, ``type`` and the type's keys).

    Returns
    -------
    Path

    Raises
    ------
    PathError
        One line naming the field, the value and the unit.
    """
    if not isinstance(data, dict):
        raise PathError(f"path file: expected a mapping at the top level, got {type(data).__name__}")
    if "format" not in data:
        raise PathError(f"format: missing (required); expected {FORMAT!r}")
    if data["format"] != FORMAT:
        raise PathError(f"format: unsupported format {show(data['format'])}; expected {FORMAT!r}")
    if "units" in data and data["units"] != "SI":
        raise PathError(f"units: only 'SI' is supported, got {show(data['units'])}")
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise PathError(f"{key}: expected a string, got {show(data[key])}")
    return _build(data, "")


def load_path(file) -> Path:
    """Read and validate a path file.

    Parameters
    ----------
    file : str or pathlib.Path
        The YAML path file (module docstring).

    Returns
    -------
    Path

    Raises
    ------
    PathError
        A missing, unreadable or invalid file, or an invalid path, in one line.
    """
    from .._yaml import read_yaml_mapping

    return path_from_mapping(read_yaml_mapping(file, "path file", PathError))


def path_to_mapping(path: Path) -> dict:
    """The mapping of a path file for ``path``, ``format`` first (:func:`path_from_mapping` inverts it).

    Parameters
    ----------
    path : Path
        Any path kind of :mod:`cdpr.paths` (``StraightPath`` included).
    """
    to_mapping = getattr(path, "to_mapping", None)
    if to_mapping is None:
        raise PathError(f"path: a {type(path).__name__} has no path-file form")
    return {"format": FORMAT, **_mark_multi_turn(path, to_mapping())}


def save_path(path: Path, file) -> None:
    """Write ``path`` as a path file (floats in full precision, so :func:`load_path` gives it back).

    Parameters
    ----------
    path : Path
        Any path kind of :mod:`cdpr.paths`.
    file : str or pathlib.Path
        Where to write: replaced whole or not at all (:func:`cdpr.files.write_bytes`).
    """
    from .._yaml import yaml_module
    from ..files import write_text

    text = yaml_module().safe_dump(path_to_mapping(path), sort_keys=False, default_flow_style=None)
    write_text(file, text)
