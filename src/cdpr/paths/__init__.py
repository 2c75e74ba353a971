"""Geometric paths: lines, arcs, polylines, splines, rotations and their sequences (protocol in ``_base``)."""

from ._base import Path, PathError, PathSample

__all__ = ["Path", "PathError", "PathSample"]
