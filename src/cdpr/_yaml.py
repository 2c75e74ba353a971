"""Strict YAML reading shared by the robot, path and sweep files.

A SafeLoader that reads a file to mean one thing: it refuses duplicate keys, anchors and aliases,
explicit tags, deep nesting and YAML 1.1's odd number forms (``1:20``, ``0x10``, ``1_000``), and
reads YAML 1.2 floats such as ``5e-4``; and the reading of one file (a regular file of bounded
size) into a top-level mapping with one-line errors (the file name, the line and column of a YAML
error). PyYAML is imported on first use only, so ``import cdpr`` stays light.
"""

from __future__ import annotations

import math
from pathlib import Path

from ._numbers import NUMBER_FORMS, PLAIN_FLOAT, PLAIN_INT
from .robot import _show

__all__ = ["yaml_module", "strict_loader", "load_yaml", "read_text_file", "read_file_bytes", "read_yaml_mapping",
           "parse_yaml_mapping", "file_header", "NUMBER_FORMS", "MAX_DEPTH", "MAX_FILE_BYTES"]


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
# The number forms a file may use: plain decimal integers (no leading zero: YAML 1.1 reads 010 as
# 8) and decimal fractions with an optional exponent; .inf / .nan are read and then refused by
# the field that gets them. YAML 1.1's 0x10, 0b101, 0o17, 010, 1_000 and 1:20 (sexagesimal,
# 80) are refused rather than read as numbers nobody meant.
# (PLAIN_INT, PLAIN_FLOAT: the grammar of cdpr._numbers, shared with the command line and the
# XML model readers.)
#: Deepest nesting of lists and mappings a robot or sweep file may have (a robot file needs 4).
MAX_DEPTH = 32
#: Largest robot or sweep file read [bytes].
MAX_FILE_BYTES = 256 * 1024
_LOADER = None


def strict_loader():
    """A SafeLoader for robot and sweep files.

    It refuses duplicate keys (PyYAML silently keeps the last one), anchors and aliases (``&a``,
    ``*a``: a file of a few kB could expand to gigabytes), explicit tags (``!!int``, ``!!map``,
    ``!!python/...``), nesting deeper than :data:`MAX_DEPTH`, and YAML 1.1 number forms other than
    plain decimal and exponent ones; it reads YAML 1.2 floats such as ``5e-4``. Every refusal is a
    :class:`yaml.MarkedYAMLError` of the subclass ``Refused`` with the line and column.
    """
    global _LOADER
    if _LOADER is not None:
        return _LOADER
    import re

    yaml = yaml_module()
    plain_int, plain_float = re.compile(PLAIN_INT + r"\Z"), re.compile(r"(?:" + PLAIN_FLOAT + r")\Z")

    class Refused(yaml.MarkedYAMLError):
        """Valid YAML that a robot or sweep file may not use."""

    def refuse(what, mark, hint=""):
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        return Refused(None, None, f"{what}{at}{hint}", None)

    class StrictLoader(yaml.SafeLoader):
        _depth = 0

        def compose_node(self, parent, index):
            event = self.peek_event()
            if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None) is not None:
                name = _show(event.anchor)[1:-1]
                raise refuse(f"YAML anchors and aliases (&{name}, *{name}) are not accepted", event.start_mark,
                             "; write the values out")
            if getattr(event, "tag", None) is not None:
                tag = _show(event.tag.replace("tag:yaml.org,2002:", "!!"))[1:-1]
                raise refuse(f"YAML tags ({tag}) are not accepted", event.start_mark, "; write plain values")
            if self._depth >= MAX_DEPTH:
                raise refuse(f"lists and mappings nested more than {MAX_DEPTH} levels deep", event.start_mark)
            self._depth += 1
            try:
                return super().compose_node(parent, index)
            finally:
                self._depth -= 1

        def construct_mapping(self, node, deep=False):
            seen = set()
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue  # '<<: {...}' then explicit keys is an override, not a duplicate
                key = self.construct_object(key_node, deep=deep)
                try:
                    duplicate = key in seen
                    seen.add(key)
                except TypeError:  # an unhashable key: let PyYAML report it
                    break
                if duplicate:
                    raise refuse(f"duplicate key {_show(key)}", key_node.start_mark)
            return super().construct_mapping(node, deep=deep)

        def _number(self, node, pattern):
            text = self.construct_scalar(node)
            if not pattern.match(text):
                raise refuse(f"number {_show(text)}", node.start_mark, f": {NUMBER_FORMS}; quote it if it is text")
            return text

        def construct_yaml_int(self, node):
            return int(self._number(node, plain_int))

        def construct_yaml_float(self, node):
            text = self._number(node, plain_float).lower()
            if text.endswith(".inf"):
                return -math.inf if text.startswith("-") else math.inf
            return math.nan if text == ".nan" else float(text)

    StrictLoader.add_constructor("tag:yaml.org,2002:int", StrictLoader.construct_yaml_int)
    StrictLoader.add_constructor("tag:yaml.org,2002:float", StrictLoader.construct_yaml_float)
    StrictLoader.add_implicit_resolver(
        "tag:yaml.org,2002:float", re.compile(_FLOAT_1_2, re.X), list("-+0123456789.")
    )
    StrictLoader.Refused = Refused
    _LOADER = StrictLoader
    return StrictLoader


def load_yaml(text: str, where: str, error=ValueError):
    """The data of a robot or sweep file's text, read with :func:`strict_loader`.

    Any problem (not YAML, a refused construct, a value PyYAML cannot build) raises ``error`` with
    one line: ``{where}: ...`` and the line and column where known.
    """
    yaml = yaml_module()
    loader = strict_loader()
    try:
        return yaml.load(text, Loader=loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = " ".join(str(getattr(exc, "problem", None) or "").split())
        if isinstance(exc, loader.Refused):
            raise error(f"{where}: {problem}{at}") from None
        why = f" ({problem})" if problem else ""
        raise error(f"{where}: not valid YAML{at}{why}") from None
    except (ValueError, TypeError, IndexError, KeyError, OverflowError, RecursionError) as exc:
        # PyYAML's constructors on odd input (an impossible date such as 2001-13-45, ...)
        raise error(f"{where}: not valid YAML ({type(exc).__name__}: {_show(str(exc))[1:-1]})") from None


def read_text_file(path, what: str, error=ValueError, limit: int = MAX_FILE_BYTES) -> str:
    """The UTF-8 text of a regular file of at most ``limit`` bytes; ``error`` with one line otherwise
    (missing, a folder, a FIFO or device, too large, not UTF-8, unreadable)."""
    data = read_file_bytes(path, what, error, limit)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise error(f"{what}: {path}: cannot read (UnicodeDecodeError: not UTF-8 text)") from None


def read_file_bytes(path, what: str, error=ValueError, limit: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes; ``error`` with one line otherwise
    (missing, a folder, a FIFO or device, too large, unreadable). A FIFO is refused before it is
    opened (and opened without blocking), so a reader never waits for a writer."""
    import os
    import stat

    p = Path(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise error(f"{what}: {path}: no such file") from None
    except OSError as exc:
        raise error(f"{what}: {path}: cannot read ({exc.strerror or type(exc).__name__})") from None
    if stat.S_ISDIR(st.st_mode):
        raise error(f"{what}: {path}: is a directory, not a file")
    if not stat.S_ISREG(st.st_mode):
        raise error(f"{what}: {path}: not a regular file (a device, FIFO or socket)")
    if st.st_size > limit:
        raise error(f"{what}: {path}: {st.st_size} bytes, more than the {limit} a {what} may have")
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
                raise error(f"{what}: {path}: not a regular file (a device, FIFO or socket)")
            data = fh.read(limit + 1)
    except OSError as exc:
        raise error(f"{what}: {path}: cannot read ({exc.strerror or type(exc).__name__})") from None
    if len(data) > limit:
        raise error(f"{what}: {path}: more than the {limit} bytes a {what} may have")
    return data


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
    data = load_yaml(text, f"{label}: {where}", error)
    if data is None:
        raise error(f"{label}: {where}: empty (no YAML mapping in the file)")
    if not isinstance(data, dict):
        raise error(f"{label}: {where}: expected a mapping at the top level, got {type(data).__name__}")
    return data


def read_yaml_mapping(path, label: str, error=ValueError) -> dict:
    """The top-level mapping of the YAML file ``path``; one-line ``error`` for a missing,
    unreadable, special (FIFO, device), too large or invalid file.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    label : str
        What it is, e.g. ``'path file'``.
    error : type
        The exception class raised (a ValueError subclass).
    """
    return parse_yaml_mapping(read_text_file(path, label, error), str(path), label, error)


def file_header(data, label: str, keys, fmt: str, base_dir=None, error=ValueError):
    """The robot file named by a sweep or study file's mapping, after checking its top level.

    The checks every such file shares: a mapping at the top level, no key outside ``keys``,
    ``format`` equal to ``fmt``, and ``robot`` absent or a file name (taken relative to
    ``base_dir`` unless absolute).

    Parameters
    ----------
    data : object
        The file's data as read (a mapping when valid).
    label : str
        What the file is, e.g. ``'sweep file'``.
    keys : set of str
        The top-level keys the file may have.
    fmt : str
        The value ``format`` must have, e.g. ``'cdpr-sweep/1'``.
    base_dir : str or pathlib.Path, optional
        The folder a relative robot file name is taken from; as given when None.
    error : type
        The exception class raised (a ValueError subclass), with one line naming the field.

    Returns
    -------
    str or None
        The robot file's path, or None when the file names none (the embedded robot).
    """
    if not isinstance(data, dict):
        raise error(f"{label}: expected a mapping at the top level, got {type(data).__name__}")
    unknown = set(map(str, data)) - set(keys)
    if unknown:
        raise error(f"{_show(sorted(unknown)[0])[1:-1]}: unknown key; expected one of {', '.join(sorted(keys))}")
    if data.get("format") != fmt:
        raise error(f"format: expected {fmt!r}, got {_show(data.get('format'))}")
    robot = data.get("robot")
    if robot is None:
        return None
    if not isinstance(robot, str):
        raise error(f"robot: expected a file name, got {_show(robot)}")
    p = Path(robot)
    return str(p if p.is_absolute() or base_dir is None else Path(base_dir) / p)
