"""Path files: YAML in, a validated :class:`~cdpr.paths.Path` out (and back).

Format (``format: cdpr-path/1``; SI units, angles in rad)::

    format: cdpr-path/1
    type: arc                     # line | arc | polyline | spline | turn | segments
    center: [2.5, 2.5]            # m
    radius: 1.5                   # m
    start_angle: 0.5              # rad
    end_angle: 2.5                # rad, counter-clockwise when end_angle > start_angle
    orientation: 0.0              # optional: constant angle (planar) or rotation vector (spatial)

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

Optional ``name``, ``description`` and ``units: SI`` at the top. Bad files raise a one-line
:class:`~cdpr.paths.PathError` naming the field (``segments.2.radius``; list items count from 1),
the value and the unit.
"""

from __future__ import annotations

from ._base import Path, PathError
from ._checks import show
from .kinds import Arc, Line, Polyline, Segments, Turn
from .spline import Spline

__all__ = ["load_path", "path_from_mapping", "path_to_mapping", "save_path", "FORMAT", "PATH_TYPES"]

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


def _a(kind: str) -> str:
    return ("an " if kind[0] in "aeiou" else "a ") + kind


def _build(data, where: str) -> Path:
    if not isinstance(data, dict):
        raise PathError(f"{where or 'path'}: expected a mapping with a 'type', got {show(data)}")
    pre = f"{where}." if where else ""
    if "type" not in data:
        raise PathError(f"{pre}type: missing (required); expected one of {', '.join(PATH_TYPES)}")
    kind = data["type"]
    if not isinstance(kind, str) or kind not in PATH_TYPES:
        raise PathError(f"{pre}type: unknown path type {show(kind)}; expected one of {', '.join(PATH_TYPES)}")
    cls, required, optional = PATH_TYPES[kind]
    allowed = {"type", *required, *optional} | (_TOP_KEYS if not where else set())
    for key in data:
        if key not in allowed:
            raise PathError(f"{pre}{key}: unknown key for {_a(kind)} path; expected one of "
                            f"{', '.join(sorted(allowed - _TOP_KEYS - {'type'}))}")
    for key, unit in required.items():
        if key not in data:
            raise PathError(f"{pre}{key}: missing (required for {_a(kind)} path)" + (f" [{unit}]" if unit else ""))
    kwargs = {k: data[k] for k in (*required, *optional) if k in data}
    if kind == "segments":
        items = data["segments"]
        if not isinstance(items, list) or not items:
            raise PathError(f"{pre}segments: expected a non-empty list of paths, got {show(items)}")
        kwargs["segments"] = [_build(item, f"{pre}segments.{i + 1}") for i, item in enumerate(items)]
    try:
        return cls(**kwargs)
    except PathError as exc:
        if not pre:
            raise
        raise PathError(f"{pre}{exc}") from None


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
    return {"format": FORMAT, **to_mapping()}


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
