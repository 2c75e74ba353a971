"""Pieces shared by the sub-commands: robot arguments, parsing of values, JSON output."""

from __future__ import annotations

import json
import math
import sys

import numpy as np

from .._limits import LazyRows
from .._numbers import parse_number
from ..robot import _show


class CLIError(ValueError):
    """Bad command-line input: printed as one line, exit status 2."""


def add_robot_arguments(parser):
    """``[ROBOT]`` positional and repeatable ``--set KEY=VALUE``."""
    parser.add_argument(
        "robot", nargs="?", default=None, metavar="ROBOT",
        help="robot file (YAML); the embedded thesis robot when omitted",
    )
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
        help="override a robot parameter, e.g. platform.mass=0.08 or cables.*.torque_max=0.5 (repeatable)",
    )


def load_robot_from_args(args):
    from ..robot_file import load_robot

    return load_robot(args.robot, args.overrides)


#: Largest magnitude of a vector option's entries (positions [m], angles [rad], directions).
MAX_COORDINATE = 1e6


def require_elastic(robot, what: str) -> None:
    """Refuse a robot with a rigid cable (no ``cable_stiffness``) for ``what`` needs elastic cables."""
    rigid = ~np.isfinite(robot.cable_stiffness)
    if rigid.any():
        name = robot.cable_names[int(np.argmax(rigid))]
        raise CLIError(f"cables.{name}.cable_stiffness: missing [N]; {what} needs it for every cable "
                       "(set it in the robot file or with --set defaults.cable_stiffness=EA)")


def parse_vector(option: str, text: str, size: int, unit: str = "m") -> np.ndarray:
    """Parse ``X,Y[,Z]`` into a finite vector of the given size, entries at most
    :data:`MAX_COORDINATE` in magnitude."""
    from ..robot import _show

    parts = [p for p in str(text).replace(" ", "").split(",")]
    try:
        values = [parse_number(p) for p in parts]
    except ValueError:
        raise CLIError(f"{option}: expected {size} comma-separated numbers [{unit}], got {_show(text)}") from None
    if len(values) != size:
        raise CLIError(f"{option}: expected {size} comma-separated numbers [{unit}], got {len(values)} ({_show(text)})")
    if not all(math.isfinite(v) for v in values):
        raise CLIError(f"{option}: non-finite value in {_show(text)} {unit}")
    if any(abs(v) > MAX_COORDINATE for v in values):
        raise CLIError(f"{option}: {_show(text)} {unit}: magnitudes beyond {MAX_COORDINATE:g} are not accepted")
    return np.array(values)


def check_in_frame(robot, option: str, position: np.ndarray):
    """Refuse a point outside the robot's frame box, naming the option and the box."""
    from ..kinematics import positions_in_frame

    lo, hi = robot.frame_min, robot.frame_max
    if not positions_in_frame(robot, position)[0]:
        fmt = lambda v: "(" + ", ".join(f"{x:g}" for x in v) + ")"  # noqa: E731
        raise CLIError(f"{option}: point {fmt(position)} m is outside the frame {fmt(lo)}..{fmt(hi)} m")


#: Largest count an option takes (--points, --samples, ...): beyond it the arrays do not fit.
MAX_COUNT = 1_000_000



def add_pose_arguments(p) -> None:
    """``--at X,Y[,Z]`` and ``--orientation``: one pose of the platform (:func:`pose_from_args`)."""
    p.add_argument("--at", required=True, metavar="X,Y[,Z]", help="platform position [m]")
    p.add_argument("--orientation", default=None, metavar="ANGLES",
                   help="orientation of a rigid body: angle [rad] (plane) or rotation vector rx,ry,rz [rad]")


def pose_from_args(robot, args) -> np.ndarray:
    """The pose of ``--at`` (checked inside the frame) and ``--orientation``, shape (n,)."""
    from ..kinematics import default_pose

    at = parse_vector("--at", args.at, robot.d)
    check_in_frame(robot, "--at", at)
    pose = default_pose(robot, at)
    if args.orientation is not None:
        if not robot.is_rigid:
            raise CLIError("--orientation: only for rigid-body platforms (this one is a point)")
        pose[robot.d:] = parse_vector("--orientation", args.orientation, robot.rotational_dof, "rad")
    return pose


def positive_int(option: str, text: str, minimum: int = 1, maximum: int = MAX_COUNT) -> int:
    """A whole number from ``minimum`` to ``maximum``, written with the digits 0-9 only (``int``
    would also take ' 5', '1_000' and other scripts' digits)."""
    import re

    from ..robot import _show

    if not isinstance(text, str) or re.fullmatch(r"[-+]?[0-9]{1,30}", text) is None:
        raise CLIError(f"{option}: expected a whole number >= {minimum}, got {_show(text)}")
    v = int(text)
    if v < minimum:
        raise CLIError(f"{option}: expected a whole number >= {minimum}, got {v}")
    if v > maximum:
        raise CLIError(f"{option}: {v} is more than the {maximum} this option accepts")
    return v


def positive_float(option: str, text: str, unit: str) -> float:
    try:
        v = parse_number(text)
    except ValueError:
        raise CLIError(f"{option}: expected a number [{unit}], got {_show(text)}") from None
    if not math.isfinite(v) or v <= 0:
        raise CLIError(f"{option}: must be a finite number > 0 {unit}, got {_show(text)}")
    return v


#: Suffixes accepted for figure files.
FIGURE_FORMATS = (".png", ".svg", ".pdf")


def output_file(option: str, text, force: bool, formats=None):
    """The Path of an output file option, refused before any computation when it cannot be written:
    a wrong suffix (``formats``), a folder or a name ending in ``/``, a device or FIFO (``force``
    overwrites regular files only), an existing file without ``force``, a missing or read-only folder, a name too long.
    ``None`` when the option is not given."""
    from pathlib import Path

    from ..files import OutputError, check_folder_writable, check_replaceable
    from ..robot import _show

    if text is None:
        return None
    path = Path(text)
    if formats and path.suffix.lower() not in formats:
        raise CLIError(f"{option}: {_show(text)} has no figure suffix; expected one of {', '.join(formats)}")
    try:
        check_replaceable(str(text))  # a folder (or a name ending in '/'), device or FIFO: refused even with --force
    except OutputError as exc:
        raise CLIError(f"{option}: {exc}") from None
    if path.exists() and not force:
        raise CLIError(f"{option}: {_show(text)} exists; use --force to overwrite")
    if not path.parent.exists():
        raise CLIError(f"{option}: folder {_show(str(path.parent))} does not exist")
    try:
        check_folder_writable(path.parent, path.name)
    except OutputError as exc:
        raise CLIError(f"{option}: {exc}") from None
    return path


#: Resolution of the figures the commands write [dots per inch]: the demo's.
DEFAULT_DPI = 160


def add_dpi_argument(parser):
    parser.add_argument("--dpi", default=str(DEFAULT_DPI), metavar="DPI",
                        help=f"resolution of a PNG figure [dots per inch] (default {DEFAULT_DPI}, as the demo's)")


def dpi_from_args(args) -> float:
    dpi = positive_float("--dpi", args.dpi, "dots per inch")
    if not 10 <= dpi <= 2000:
        raise CLIError(f"--dpi: expected 10..2000 dots per inch, got {_show(args.dpi)}")
    return dpi


def write_figure(artist, path, dpi: float = DEFAULT_DPI) -> None:
    """Write the figure of an Axes (or a Figure) to ``path`` whole or not at all, then close it.

    The format follows the suffix; ``dpi`` sets the resolution of raster output (PNG, and the
    rasterised colour maps inside SVG and PDF). The files carry no date or software stamp, so the
    same inputs give the same bytes.
    """
    import io

    import matplotlib.pyplot as plt

    from ..files import write_bytes

    fig = getattr(artist, "figure", artist)
    fmt = str(path).rsplit(".", 1)[-1].lower()
    metadata = {"png": {"Software": None}, "svg": {"Date": None}, "pdf": {"CreationDate": None}}.get(fmt, {})
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, metadata=metadata, dpi=dpi)
    plt.close(fig)
    write_bytes(path, buf.getvalue())


def to_jsonable(obj):
    """numpy arrays and scalars to lists and floats; non-finite numbers to null."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, (np.ndarray, LazyRows)):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    return obj


#: Rows per chunk of a long array or row list streamed by :func:`print_json`.
JSON_CHUNK_ROWS = 4096


def _is_rows(v) -> bool:
    return isinstance(v, LazyRows) or (isinstance(v, np.ndarray) and v.ndim >= 1 and len(v) > JSON_CHUNK_ROWS)


def print_json(obj, stream=None):
    """``obj`` as JSON: one line into a pipe or file, indented for a person when ``stream`` is a
    terminal (numbers and short lists of numbers stay on one line each).

    Into a pipe or file, the long arrays and row lists (:class:`cdpr._limits.LazyRows`) of a
    mapping are written :data:`JSON_CHUNK_ROWS` rows at a time, so a result of a million points is
    never held whole as Python lists; the text is the same as written at once."""
    stream = stream or sys.stdout
    try:
        tty = stream.isatty()
    except (AttributeError, ValueError):
        tty = False
    if tty:
        stream.write(_pretty_json(to_jsonable(obj)))
    elif isinstance(obj, dict) and any(_is_rows(v) for v in obj.values()):
        dump = lambda v: json.dumps(to_jsonable(v), indent=None, separators=(",", ":"))  # noqa: E731
        stream.write("{")
        for n, (k, v) in enumerate(obj.items()):
            stream.write(("," if n else "") + json.dumps(str(k)) + ":")
            if not _is_rows(v):
                stream.write(dump(v))
                continue
            stream.write("[")
            for a in range(0, len(v), JSON_CHUNK_ROWS):
                part = dump(v[a:a + JSON_CHUNK_ROWS])
                stream.write(("," if a else "") + part[1:-1])
            stream.write("]")
        stream.write("}")
    else:
        json.dump(to_jsonable(obj), stream, indent=None, separators=(",", ":"))
    stream.write("\n")


def _pretty_json(obj, level: int = 0, width: int = 100) -> str:
    """Indented JSON where each list of scalars (a row of numbers) is kept on one line when it fits,
    and wrapped at ``width`` otherwise."""
    pad, inner = "  " * level, "  " * (level + 1)
    if isinstance(obj, dict):
        if not obj:
            return "{}"
        items = [f"{inner}{json.dumps(k)}: {_pretty_json(v, level + 1, width)}" for k, v in obj.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(obj, list):
        if not obj:
            return "[]"
        if all(not isinstance(v, (dict, list)) for v in obj):
            words = [json.dumps(v) for v in obj]
            one = "[" + ", ".join(words) + "]"
            if len(pad) + len(one) <= width:
                return one
            lines, line = [], ""
            for w in words:
                if line and len(inner) + len(line) + len(w) + 2 > width:
                    lines.append(inner + line.rstrip())
                    line = ""
                line += w + ", "
            lines.append(inner + line.rstrip(", "))
            return "[\n" + "\n".join(lines) + "\n" + pad + "]"
        return "[\n" + ",\n".join(inner + _pretty_json(v, level + 1, width) for v in obj) + "\n" + pad + "]"
    return json.dumps(obj)


def format_table(headers, rows) -> str:
    """A plain aligned text table."""
    cells = [[str(h) for h in headers]] + [[str(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def friction_note(robot, exact) -> str | None:
    """One line on the drive-train friction an analysis modelled (None without friction)."""
    if not robot.has_friction:
        return None
    fc, fv = robot.friction_coulomb, robot.friction_viscous
    how = "exact" if exact else "conservative (viscous term linearised, docs/theory/friction.md)"
    return (f"friction: f_c {np.min(fc):g}..{np.max(fc):g} N m, f_v {np.min(fv):g}..{np.max(fv):g} N m s/rad; "
            f"{how}")
