"""Geometric paths: lines, arcs, polylines, splines, rotations in place and their sequences.

Every kind is an immutable :class:`Path` over a parameter ``s`` in ``[0, length]`` (the arc
length [m]; the rotation angle [rad] for a :class:`Turn`) whose :meth:`Path.sample` gives a
:class:`PathSample`: position, tangent ``p'``, ``p''``, orientation and the world-frame angular
rates ``w'``, ``w''`` per unit ``s``, all exact. Path files (YAML, ``format: cdpr-path/1``) are
read by :func:`load_path`; :func:`check_path` checks a path against a robot.
"""

from ._base import Path, PathError, PathSample
from .kinds import Arc, Line, Polyline, Segments, Turn
from .spline import Spline
from .check import check_path
from .file import load_path, path_from_mapping, path_to_mapping, save_path

__all__ = [
    "Path", "PathError", "PathSample", "Line", "Arc", "Polyline", "Spline", "Turn", "Segments",
    "load_path", "path_from_mapping", "path_to_mapping", "save_path", "check_path",
]
