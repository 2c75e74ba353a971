"""Output files that never lose data, shared by the command line, sweeps, studies and the demo: every file is written whole under a temporary name in the same
folder, flushed to disk, then moved over the final name with :func:`os.replace` (atomic on POSIX
and Windows), so a reader sees the old file or the new one, never half of one.

The temporary is ``.<name>.<pid>.tmp`` beside the file, removed on any failure (a full disk, an
interrupt). A process killed outright (``kill -9``, a power cut) cannot remove it; the next write
of the same name does: a temporary of that name whose writer is gone (no process holds its lock,
:func:`clean_stale`) is deleted before the new one is made. Where :mod:`fcntl` does not exist
(Windows) nothing is cleaned. A name replaced is replaced as a name: a symbolic link is replaced
by the new file, never written through, and a name ending in ``/`` (a folder) is refused.
A file written as a run goes (a log, :class:`GrowingFile`) follows the same rules: it takes its
name only once it holds something."""

from __future__ import annotations

import csv
import io
import json
import math
import os
from pathlib import Path

import numpy as np

__all__ = ["write_bytes", "write_text", "csv_text", "csv_chunks", "write_csv", "write_json", "check_out_dir", "check_replaceable",
           "check_folder_writable", "clean_stale", "GrowingFile", "OutputError", "OutputExistsError"]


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

    if isinstance(path, str) and path.endswith(("/", os.sep)):  # Path() would drop the slash
        raise OutputExistsError(f"{_show(path)} ends with '/', which names a folder; expected a file name")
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


def _temporary(path: Path) -> Path:
    return path.with_name(f".{path.name}.{os.getpid()}.tmp")


def _lock(fd) -> bool:
    """An exclusive lock on the open file ``fd`` without waiting: True when taken (or when the
    platform has no :mod:`fcntl`, where nothing is cleaned), False when another process holds it."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    except OSError:  # a file system without locks
        return True
    return True


def clean_stale(path) -> list[Path]:
    """Delete the temporaries ``.<name>.<pid>.tmp`` of ``path`` left by writers that were killed
    (module docstring); returns those deleted.

    A temporary is a writer's until it is moved over the name: the writer holds an exclusive
    lock on it (:func:`fcntl.flock`) while it writes, which the system releases when the process
    ends however it ends. A temporary whose lock can be taken has no writer left and is deleted;
    one still locked is being written and is left alone. Only regular files of exactly that name
    pattern are touched, symbolic links never followed. Without :mod:`fcntl` nothing is deleted.
    """
    import re
    import stat

    try:
        import fcntl  # noqa: F401 - without locks a live writer cannot be told from a dead one
    except ImportError:  # pragma: no cover - Windows
        return []
    path = Path(path)
    folder = path.parent
    pattern = re.compile(r"\." + re.escape(path.name) + r"\.[0-9]+\.tmp")
    removed = []
    try:
        names = [e.name for e in os.scandir(folder) if pattern.fullmatch(e.name)]
    except OSError:
        return removed
    for name in names:
        stale = folder / name
        try:
            fd = os.open(stale, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0))
        except OSError:
            continue  # gone already, a link, or not ours to read
        try:
            if stat.S_ISREG(os.fstat(fd).st_mode) and _lock(fd):
                os.unlink(stale)
                removed.append(stale)
        except OSError:
            pass
        finally:
            os.close(fd)
    return removed


def _create_temporary(path: Path):
    """The temporary of ``path`` created and locked: ``(Path, file descriptor)``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    clean_stale(path)
    tmp = _temporary(path)
    flags = os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_BINARY", 0)
    for _ in range(3):
        fd = os.open(tmp, flags, 0o666)
        _lock(fd)
        try:  # a cleaner may have taken it between its creation and the lock: then make it again
            named, held = os.stat(tmp, follow_symlinks=False), os.fstat(fd)
            if (named.st_dev, named.st_ino) == (held.st_dev, held.st_ino):
                return tmp, fd
        except FileNotFoundError:
            pass
        os.close(fd)
    raise OutputError(f"{_show(tmp)}: cannot create the temporary file (removed as soon as it is made)")


def _remove(tmp) -> None:
    try:
        os.unlink(tmp)
    except FileNotFoundError:
        pass


def write_bytes(path, data) -> Path:
    """Write ``data`` to ``path`` whole or not at all (module docstring); an existing ``path``
    must be a regular file (:func:`check_replaceable`).

    ``data`` is bytes, or an iterable of bytes written one after the other (a large table
    streamed in chunks, never held whole in memory)."""
    path = check_replaceable(path)
    tmp, fd = _create_temporary(path)
    try:
        with os.fdopen(fd, "wb") as fh:
            for part in ((data,) if isinstance(data, (bytes, bytearray, memoryview)) else data):
                fh.write(part)
            fh.flush()
            os.fsync(fh.fileno())
            os.replace(tmp, path)  # still locked: a cleaner never takes a temporary being moved
    except BaseException as exc:
        _remove(tmp)
        if isinstance(exc, OSError) and not isinstance(exc, OutputError):  # a full disk: name the file
            raise OutputError(f"{_show(path)}: cannot write ({exc.strerror or exc})") from None
        raise
    return path


class GrowingFile:
    """A text file written as a run goes (a log of JSON lines), that takes its name only once it
    holds something.

    :meth:`write` collects text; :meth:`flush` writes it to disk. The first flush writes to the
    temporary of :func:`write_bytes` and moves it over ``path`` (:func:`os.replace`); later
    flushes append to the same file under its name. Until then an old file of that name is
    untouched: a run that fails, is interrupted or killed before its first flush leaves the old
    file as it was (and no temporary, or one that the next write cleans, :func:`clean_stale`).
    A flush that fails (a full disk) cuts the file back to what the last one wrote, so it always
    ends with a whole flush, and raises :class:`OutputError` naming the file.

    Use as a context manager: on leaving it the rest is flushed and the file closed; on an
    exception the unflushed text is dropped, and the temporary removed if it never took the name.
    """

    def __init__(self, path):
        self.path = check_replaceable(path)
        self._tmp, self._fd = _create_temporary(self.path)
        self._placed = False
        self._good = 0  # bytes on disk after the last flush
        self._parts: list[str] = []

    def write(self, text: str) -> None:
        self._parts.append(text)

    def flush(self) -> None:
        """Write what :meth:`write` collected and sync it to disk; the first call gives the file its name."""
        data = "".join(self._parts).encode("utf-8")
        self._parts.clear()
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(self._fd, view):]
            os.fsync(self._fd)
            if not self._placed:
                os.replace(self._tmp, self.path)
                self._placed = True
            self._good += len(data)
        except BaseException as exc:  # a full disk, an interrupt in the middle
            try:
                os.ftruncate(self._fd, self._good)  # no part of a failed flush is kept
                os.lseek(self._fd, self._good, os.SEEK_SET)
            except OSError:
                pass
            if not isinstance(exc, OSError):
                raise
            raise OutputError(f"{_show(self.path)}: cannot write ({exc.strerror or exc})") from None

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
            if not self._placed:
                _remove(self._tmp)

    def __enter__(self):
        return self

    def __exit__(self, kind, exc, tb):
        try:
            if kind is None:
                self.flush()
        finally:
            self.close()
        return False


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
