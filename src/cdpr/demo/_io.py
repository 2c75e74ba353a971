"""Writing that never loses data: every file is written whole under a temporary name in the same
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

__all__ = ["write_bytes", "write_text", "csv_text", "write_csv", "write_json", "check_out_dir", "OutputExistsError"]


class OutputExistsError(FileExistsError):
    """The output folder exists and is not empty (and overwriting was not asked for)."""


def check_out_dir(out_dir, force: bool) -> Path:
    """The output folder as a Path, refusing a non-empty one unless ``force``; nothing created."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise OutputExistsError(f"output folder {str(out)!r} exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not force:
        raise OutputExistsError(f"output folder {str(out)!r} exists and is not empty; use --force to overwrite")
    return out


def write_bytes(path, data: bytes) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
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


def csv_text(headers, columns, comment: str | None = None) -> str:
    """CSV text from equal-length columns; numbers written exactly (``repr``).

    ``comment`` (one line, optional) goes first as ``# ...``; headers carry units in brackets.
    """
    cols = [np.asarray(c) if not isinstance(c, list) else c for c in columns]
    n = len(cols[0]) if cols else 0
    for h, c in zip(headers, cols):
        if len(c) != n:
            raise ValueError(f"column {h!r}: {len(c)} rows, expected {n}")
    buf = io.StringIO()
    if comment:
        buf.write(f"# {comment}\n")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(headers)
    for k in range(n):
        w.writerow([_cell(c[k]) for c in cols])
    return buf.getvalue()


def write_csv(path, headers, columns, comment: str | None = None) -> Path:
    """A CSV file (:func:`csv_text`), written atomically."""
    return write_text(path, csv_text(headers, columns, comment))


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
    return write_text(path, json.dumps(jsonable(obj), indent=2, allow_nan=False) + "\n")
