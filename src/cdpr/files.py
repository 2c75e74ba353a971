"""Output files that never lose data, shared by the command line, sweeps, studies and the demo: every file is written whole under a temporary name in the same
folder, flushed to disk, then moved over the final name with :func:`os.replace` (atomic on POSIX
and Windows), so a reader sees the old file or the new one, never half of one."""

from __future__ import annotations

import csv
import io
import json
import math
import os
from pathlib import Path

import numpy as np

__all__ = ["write_bytes", "write_text", "csv_text", "csv_chunks", "write_csv", "write_json", "check_out_dir", "check_replaceable",
           "check_folder_writable", "OutputError", "OutputExistsError"]


class OutputError(OSError):
    """An output path that cannot be written (a read-only folder, a device, ...): one line."""


class OutputExistsError(OutputError, FileExistsError):
    """The output exists and may not be replaced: a non-empty folder (overwriting not asked for), or
    something that is not a regular file (a folder, device, FIFO or socket: never replaced)."""


def _show(path) -> str:
    from .robot import _show as show

    return show(str(path))


def check_replaceable(path) -> Path:
    """``path`` as a Path, refused (:class:`OutputExistsError`) when it names something other than
    a regular file: writing replaces the name, and a device or FIFO must never become a file."""
    import stat

    path = Path(path)
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return path  # nothing there (or a dangling link): a new file
    except OSError as exc:
        raise OutputError(f"{_show(path)}: cannot write ({exc.strerror or type(exc).__name__})") from None
    if stat.S_ISDIR(mode):
        raise OutputExistsError(f"{_show(path)} is a folder, expected a file name")
    if not stat.S_ISREG(mode):
        raise OutputExistsError(f"{_show(path)} exists and is not a regular file (a device, FIFO or socket); "
                                "only regular files are overwritten")
    return path


def check_folder_writable(folder, name: str = "") -> None:
    """Refuse (:class:`OutputError`) a folder where a file ``name`` cannot be created: its nearest
    existing ancestor is not a folder or not writable, or ``name`` is longer than the file system
    allows."""
    folder = Path(folder)
    probe = folder
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if not probe.is_dir():
        raise OutputError(f"{_show(probe)} is not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputError(f"folder {_show(probe)} is not writable")
    if name:
        try:
            limit = os.pathconf(probe, "PC_NAME_MAX")
        except (OSError, ValueError, AttributeError):
            limit = 255
        if len(os.fsencode(name)) + 24 > limit:  # the temporary name adds a few characters
            raise OutputError(f"{_show(name)}: file name too long ({len(os.fsencode(name))} bytes; the file system "
                              f"allows {limit}, less 24 for the temporary name)")


def check_out_dir(out_dir, force: bool) -> Path:
    """The output folder as a Path, refusing a non-empty one unless ``force``, a file, or a place
    that cannot be written; nothing created."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise OutputExistsError(f"output folder {_show(out)} exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not force:
        raise OutputExistsError(f"output folder {_show(out)} exists and is not empty; use --force to overwrite")
    check_folder_writable(out)
    return out


def write_bytes(path, data) -> Path:
    """Write ``data`` to ``path`` whole or not at all (module docstring); an existing ``path``
    must be a regular file (:func:`check_replaceable`).

    ``data`` is bytes, or an iterable of bytes written one after the other (a large table
    streamed in chunks, never held whole in memory)."""
    path = check_replaceable(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            for part in ((data,) if isinstance(data, (bytes, bytearray, memoryview)) else data):
                fh.write(part)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            tmp.unlink()
        except FileNotFoundError:
            pass
        raise
    return path


def write_text(path, text: str) -> Path:
    """Write ``text`` as UTF-8 to ``path`` (as :func:`write_bytes`: whole or not at all); returns the path."""
    return write_bytes(path, text.encode("utf-8"))


def _cell(x) -> str:
    if isinstance(x, (str, np.str_)):
        return str(x)
    if isinstance(x, (bool, np.bool_)):
        return "true" if x else "false"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    v = float(x)
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return repr(v)  # shortest string that reads back to the same double


#: Rows per chunk of a streamed table (:func:`csv_chunks`).
CSV_CHUNK_ROWS = 8192


def csv_chunks(headers, columns, comment: str | None = None, rows: int | None = None):
    """The CSV text of :func:`csv_text` as UTF-8 bytes, ``rows`` rows at a time (a generator), so
    that a table of millions of rows is written without being held whole in memory."""
    cols = [np.asarray(c) if not isinstance(c, list) else c for c in columns]
    n = len(cols[0]) if cols else 0
    for h, c in zip(headers, cols):
        if len(c) != n:
            raise ValueError(f"column {h!r}: {len(c)} rows, expected {n}")
    rows = int(rows or CSV_CHUNK_ROWS)

    def gen():
        buf = io.StringIO()
        if comment:
            buf.write(f"# {comment}\n")
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(headers)
        for a in range(0, n, rows):
            for k in range(a, min(a + rows, n)):
                w.writerow([_cell(c[k]) for c in cols])
            yield buf.getvalue().encode("utf-8")
            buf.seek(0)
            buf.truncate()
        rest = buf.getvalue()
        if rest:
            yield rest.encode("utf-8")

    return gen()


def csv_text(headers, columns, comment: str | None = None) -> str:
    """CSV text from equal-length columns; numbers written exactly (``repr``).

    ``comment`` (one line, optional) goes first as ``# ...``; headers carry units in brackets.
    """
    return b"".join(csv_chunks(headers, columns, comment)).decode("utf-8")


def write_csv(path, headers, columns, comment: str | None = None) -> Path:
    """A CSV file (:func:`csv_text`), written atomically and streamed in chunks of rows."""
    return write_bytes(path, csv_chunks(headers, columns, comment))


def jsonable(obj, keep_nonfinite: bool = False):
    """numpy to plain Python; non-finite floats to strings ('inf', '-inf', 'nan') so JSON stays valid
    (kept as floats with ``keep_nonfinite``)."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v, keep_nonfinite) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v, keep_nonfinite) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist(), keep_nonfinite)
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        if math.isfinite(v) or keep_nonfinite:
            return v
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    if isinstance(obj, (str, np.str_)):
        return str(obj)
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_json(path, obj) -> Path:
    """Write ``obj`` as indented JSON to ``path``, as :func:`write_text`: numpy arrays and scalars
    as lists and numbers, non-finite floats as the strings ``'inf'``, ``'-inf'``, ``'nan'``
    (:func:`jsonable`); returns the path."""
    return write_text(path, json.dumps(jsonable(obj), indent=2, allow_nan=False) + "\n")
