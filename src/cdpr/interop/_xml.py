"""Shared pieces of the importers: reading an XML file, numbers in elements and attributes, and
the imported model (a robot-file mapping with its initial pose and notes)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from .._numbers import parse_number
from ..robot import RobotError, _show


class ModelFileError(RobotError):
    """A model file that cannot be imported: the message names the file, the element and the value."""


#: Largest model file read [bytes]: CASPR's and WireX's model files have a few kB to a few
#: hundred kB; 4 MiB of the densest XML (``<a/>`` repeated) is a tree of about 100 MB.
MAX_MODEL_BYTES = 4 * 1024 * 1024


def read_xml(path, what: str, root_tag: str) -> ET.Element:
    """The root element of an XML file, which must be ``root_tag``.

    The file must be a regular file (not a folder, FIFO or device: the robot files' check) of at
    most :data:`MAX_MODEL_BYTES`; it is parsed in one piece (expat 2.5 scans a token that spans
    the 64 kB pieces :func:`xml.etree.ElementTree.parse` feeds it again from its start at every
    piece, so a long comment took time growing with the square of its length).

    Parameters
    ----------
    path : str or Path
    what : str
        The file's role for messages, e.g. ``'CASPR bodies file'``.
    root_tag : str
        The expected root element.

    Raises
    ------
    ModelFileError
        One line: the file cannot be read, is too large, is not valid XML (also an unknown
        encoding in its declaration) or has another root element.
    """
    from .._yaml import read_file_bytes

    data = read_file_bytes(path, what, ModelFileError, MAX_MODEL_BYTES)
    parser = ET.XMLParser()
    try:
        parser.feed(data)
        root = parser.close()
    except ET.ParseError as exc:
        from xml.parsers.expat import ErrorString

        line, col = getattr(exc, "position", (0, 0))
        why = ErrorString(exc.code) if isinstance(getattr(exc, "code", None), int) else None
        raise ModelFileError(f"{what}: {path}: not valid XML (line {line}, column {col + 1}"
                             + (f": {why})" if why else ")")) from None
    except LookupError as exc:  # encoding="klingon", or a codec that is not a text encoding
        raise ModelFileError(f"{what}: {path}: not valid XML (the declared encoding cannot be read: "
                             f"{_show(str(exc))[1:-1]})") from None
    except (ValueError, OverflowError, RecursionError) as exc:  # a multi-byte or broken codec, ...
        raise ModelFileError(f"{what}: {path}: not valid XML ({type(exc).__name__}: {_show(str(exc))[1:-1]})") from None
    if root.tag != root_tag:
        raise ModelFileError(f"{what}: {path}: root element <{_show(root.tag)[1:-1]}>, expected <{root_tag}>")
    return root


def numbers(text, where: str, count: int | None = None, unit: str = "") -> np.ndarray:
    """Whitespace-separated finite numbers of an element's text or an attribute, in the grammar
    of :func:`cdpr._numbers.parse_number` (``1_000`` and other scripts' digits are refused)."""
    unit_s = f" [{unit}]" if unit else ""
    if text is None or not str(text).strip():
        raise ModelFileError(f"{where}: missing{unit_s}")
    parts = str(text).split()
    out = []
    for part in parts:
        try:
            v = parse_number(part)
        except ValueError:
            raise ModelFileError(f"{where}: not a number: {_show(' '.join(parts))}{unit_s}") from None
        if not math.isfinite(v):
            raise ModelFileError(f"{where}: non-finite value {_show(part)}{unit_s}")
        out.append(v)
    if count is not None and len(out) != count:
        raise ModelFileError(f"{where}: expected {count} numbers{unit_s}, got {len(out)} ({_show(' '.join(parts))})")
    return np.array(out)


def number(text, where: str, unit: str = "") -> float:
    return float(numbers(text, where, 1, unit)[0])


def quiet_overflow(importer):
    """``importer`` with numpy's overflow and invalid-value warnings off: a model's numbers are
    finite, but sums and products of huge ones (a joint's translation plus its parent's location,
    an inertia moved from the joint by a far centre of mass) may not be. The robot's validation
    then refuses the infinite or NaN field in one line, where numpy would have printed a warning
    (a second line on stderr) first."""
    import functools

    @functools.wraps(importer)
    def run(*args, **kwargs):
        with np.errstate(over="ignore", invalid="ignore"):
            return importer(*args, **kwargs)

    return run


def child(elem: ET.Element, tag: str, where: str) -> ET.Element:
    """The first child ``tag`` of ``elem``, which must exist."""
    found = elem.find(tag)
    if found is None:
        raise ModelFileError(f"{where}: missing <{tag}>")
    return found


def _plain(x):
    """numpy values to plain Python for YAML."""
    if isinstance(x, np.ndarray):
        return [_plain(v) for v in x.tolist()]
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (np.floating, float)):
        return float(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    return x


@dataclass(frozen=True)
class ImportedModel:
    """A model read from another tool.

    Attributes
    ----------
    mapping : dict
        The robot-file mapping (``format: cdpr-robot/1``), before validation.
    initial_pose : ndarray, shape (n,)
        The model's initial pose: centre-of-mass position [m] and orientation (nothing, an angle
        [rad] or a rotation vector [rad]).
    notes : tuple of str
        What the import mapped in a way worth knowing, or left out.
    source : str
        The file(s) read.
    """

    mapping: dict
    initial_pose: np.ndarray
    notes: tuple = ()
    source: str = ""
    extra: dict = field(default_factory=dict, compare=False)

    def robot(self, overrides=()):
        """The validated :class:`~cdpr.robot.Robot`, with ``KEY=VALUE`` overrides applied."""
        from ..robot_file import apply_overrides, robot_from_mapping

        return robot_from_mapping(apply_overrides(self.mapping, overrides))

    def to_yaml(self, overrides=()) -> str:
        """The robot file's text: a header of comments (source, initial pose, notes), then the
        mapping (overrides applied)."""
        import yaml

        from ..robot_file import apply_overrides

        data = _plain(apply_overrides(self.mapping, overrides))
        pose = ", ".join(repr(float(x)) for x in self.initial_pose)
        lines = [f"# Imported from {self.source}", f"# initial pose (centre of mass, orientation): [{pose}]"]
        lines += [f"# note: {n}" for n in self.notes]
        body = yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=1000)
        return "\n".join(lines) + "\n" + body
