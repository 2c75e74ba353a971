"""Strict YAML reading shared by the robot, path and sweep files.

A SafeLoader that refuses duplicate keys and reads YAML 1.2 floats such as ``5e-4``, and the
reading of one file into a top-level mapping with one-line errors (the file name, the line and
column of a YAML error). PyYAML is imported on first use only, so ``import cdpr`` stays light.
"""

from __future__ import annotations

import re
from pathlib import Path

__all__ = ["yaml_module", "strict_loader", "read_yaml_mapping", "parse_yaml_mapping"]


def yaml_module():
    """The PyYAML module, imported on first use."""
    import yaml

    return yaml


# YAML 1.2 floats: PyYAML follows YAML 1.1, where 5e-4 and 1E3 (no dot) are strings, so
# `drum_inertia: 5e-4` or `--set platform.mass=8e-2` would be refused as "not a number".
_FLOAT_1_2 = r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$"""
_LOADER = None


def strict_loader():
    """A SafeLoader that refuses duplicate keys (PyYAML silently keeps the last one) and reads
    YAML 1.2 floats such as ``5e-4``."""
    global _LOADER
    if _LOADER is not None:
        return _LOADER
    yaml = yaml_module()

    class StrictLoader(yaml.SafeLoader):
        def construct_mapping(self, node, deep=False):
            seen = set()
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue  # '<<: *base' then explicit keys is an override, not a duplicate
                key = self.construct_object(key_node, deep=deep)
                try:
                    duplicate = key in seen
                    seen.add(key)
                except TypeError:  # an unhashable key: let PyYAML report it
                    break
                if duplicate:
                    mark = key_node.start_mark
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {key!r}", mark
                    )
            return super().construct_mapping(node, deep=deep)

    StrictLoader.add_implicit_resolver(
        "tag:yaml.org,2002:float", re.compile(_FLOAT_1_2, re.X), list("-+0123456789.")
    )
    _LOADER = StrictLoader
    return StrictLoader


def parse_yaml_mapping(text: str, where: str, label: str, error=ValueError) -> dict:
    """The top-level mapping of YAML ``text``; ``error(f"{label}: {where}: ...")`` otherwise.

    Parameters
    ----------
    text : str
        The YAML document.
    where : str
        Its name in messages (the file name).
    label : str
        What it is, e.g. ``'robot file'``.
    error : type
        The exception class raised (a ValueError subclass).
    """
    yaml = yaml_module()
    try:
        data = yaml.load(text, Loader=strict_loader())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None)
        if problem and str(problem).startswith("duplicate key"):
            raise error(f"{label}: {where}: {problem}{at}") from None
        why = f" ({' '.join(str(problem).split())})" if problem else ""
        raise error(f"{label}: {where}: not valid YAML{at}{why}") from None
    if data is None:
        raise error(f"{label}: {where}: empty (no YAML mapping in the file)")
    if not isinstance(data, dict):
        raise error(f"{label}: {where}: expected a mapping at the top level, got {type(data).__name__}")
    return data


def read_yaml_mapping(path, label: str, error=ValueError) -> dict:
    """The top-level mapping of the YAML file ``path``; one-line ``error`` for a missing,
    unreadable or invalid file.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    label : str
        What it is, e.g. ``'path file'``.
    error : type
        The exception class raised (a ValueError subclass).
    """
    p = Path(path)
    if not p.exists():
        raise error(f"{label}: {path}: no such file")
    if p.is_dir():
        raise error(f"{label}: {path}: is a directory, not a file")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{label}: {path}: cannot read ({exc.__class__.__name__})") from None
    return parse_yaml_mapping(text, str(path), label, error)
