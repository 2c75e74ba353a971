r"""Parameter sweeps: the same analysis over a grid of robot parameters, split across machines.

A sweep file (YAML, ``format: cdpr-sweep/1``) names a robot file (or the embedded one), the
parameters to vary as ``--set`` keys with their values, a straight path, and what to compute for
every combination::

    format: cdpr-sweep/1
    robot: my_robot.yaml              # optional: the embedded thesis robot
    vary:                             # every combination is a case (the first key varies slowest)
      platform.mass: [0.05, 0.08, 0.1]
      defaults.torque_max: {from: 0.1, to: 0.5, num: 5}
    path: {start: [1.5, 4], end: [4, 1]}
    law: {name: poly5, duration: 1.54}   # for 'check'
    compute: [index, check, optimal, map]
    points: 201                          # along the path (index, optimal)
    map: {resolution: 50, require_accel: 2.0}   # for 'map'

Results are one JSON object per case and line (the case number, its parameters, one scalar per
result, a status), appended and flushed as each case ends, after a first line
``{"format":"cdpr-sweep-results/1"}`` that marks the file as a results file: a file that is
neither empty nor starts with that line (or, for files written before the header existed, with a
case record) is refused, never appended to. A run is restartable: cases already in the output
file are skipped, a line cut short by a killed job is dropped, and a corrupt line elsewhere is
kept in the file, skipped and reported by its line number. A run holds an exclusive lock on its
results file (:func:`fcntl.flock`), so a second run on the same file is refused instead of
computing and writing every case again. ``shard=(i, n)`` takes the cases ``k`` with
``k % n == i``, so ``n`` jobs of a cluster array (or ``jobs`` local processes) share a sweep
without talking to each other (each with its own results file); :func:`merge_results` joins
their files. The cases can also run on Dask (``scheduler=`` a running scheduler's address, or
``workers=`` a local cluster; :mod:`cdpr.engine`): the client writes each result as it
completes, so a killed client restarts where it stopped, like a killed job.

Every case's robot is built and validated before anything is computed, so a bad value stops the
sweep at once with the case and the field named.
"""

from __future__ import annotations

import itertools
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .robot import _show

__all__ = ["SweepSpec", "SweepError", "SweepWarning", "load_sweep", "sweep_from_mapping", "sweep_cases", "run_case",
           "run_sweep", "read_results", "ResultsFile", "merge_results", "COMPUTE", "FORMAT", "RESULTS_FORMAT"]

FORMAT = "cdpr-sweep/1"
#: Most cases a sweep may have.
MAX_CASES = 1_000_000
#: The first line of a results file.
RESULTS_FORMAT = "cdpr-sweep-results/1"
_HEADER = (json.dumps({"format": RESULTS_FORMAT}, separators=(",", ":")) + "\n").encode("ascii")
#: Longest line of a results file read as a record [bytes]; a record is a few hundred bytes.
MAX_LINE = 1 << 20
#: What a sweep can compute for each case.
COMPUTE = ("index", "check", "optimal", "map")
_TOP_KEYS = {"format", "robot", "vary", "path", "law", "compute", "points", "map", "solver", "model"}


class SweepError(ValueError):
    """A bad sweep file or argument: one line naming the field and the value."""


class SweepWarning(UserWarning):
    """Lines of a results file that are not records (kept in the file, skipped)."""


@dataclass(frozen=True)
class SweepSpec:
    """A parameter sweep (see the module docstring for the file format).

    Attributes
    ----------
    robot : str or None
        Robot file; ``None`` for the embedded thesis robot.
    vary : tuple of (str, tuple)
        The ``--set`` keys and their values, in the order of the file.
    start, end : tuple of float
        The straight path [m].
    law : dict
        ``name`` and ``duration`` [s] of the law to check.
    compute : tuple of str
        A subset of :data:`COMPUTE`.
    points : int
        Points along the path.
    map_resolution : int
        Cells per side of the workspace map.
    require_accel : float
        Acceleration whose share of the map is reported [m/s^2].
    solver : str or None
    model : str
    """

    robot: str | None
    vary: tuple
    start: tuple | None
    end: tuple | None
    law: dict = field(default_factory=lambda: {"name": "poly5", "duration": 1.54})
    compute: tuple = ("index", "check")
    points: int = 201
    map_resolution: int = 50
    require_accel: float = 2.0
    solver: str | None = None
    model: str = "full"
    curve: object = None  # a cdpr.paths.Path given by `path: {file: ...}` or `path: {type: ...}`

    def path(self):
        """The sweep's path object: its curve, or the segment ``start -> end``."""
        if self.curve is not None:
            return self.curve
        from .trajectory import StraightPath

        return StraightPath(self.start, self.end)

    @property
    def size(self) -> int:
        """Number of cases."""
        return math.prod(len(v) for _, v in self.vary) if self.vary else 1


def _values(key: str, spec) -> tuple:
    where = f"vary.{key}"
    if isinstance(spec, dict):
        extra = set(spec) - {"from", "to", "num"}
        if extra or set(spec) != {"from", "to", "num"}:
            raise SweepError(f"{where}: a range needs exactly 'from', 'to' and 'num', got {sorted(spec)}")
        a, b, n = spec["from"], spec["to"], spec["num"]
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in (a, b)):
            raise SweepError(f"{where}: 'from' and 'to' must be finite numbers, got {_show(a)}, {_show(b)}")
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise SweepError(f"{where}.num: expected a whole number >= 1, got {_show(n)}")
        if n > MAX_CASES:
            raise SweepError(f"{where}.num: {n} values, more than the {MAX_CASES} cases a sweep may have")
        return tuple(float(x) for x in np.linspace(a, b, n))
    if isinstance(spec, list) and spec:
        return tuple(spec)
    raise SweepError(f"{where}: expected a non-empty list of values or {{from, to, num}}, got {_show(spec)}")


def _point(where: str, value) -> tuple:
    if not isinstance(value, list) or len(value) not in (2, 3) or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in value):
        raise SweepError(f"{where}: expected 2 or 3 finite numbers [m], got {_show(value)}")
    from .paths._checks import MAX_MAGNITUDE

    if any(abs(x) > MAX_MAGNITUDE for x in value):  # as a path file's coordinates
        raise SweepError(f"{where}: {_show(value)} m: magnitudes beyond {MAX_MAGNITUDE:g} are not accepted")
    return tuple(float(x) for x in value)


def sweep_from_mapping(data, base_dir=None) -> SweepSpec:
    """A validated :class:`SweepSpec` from the mapping of a sweep file (robot paths relative to
    ``base_dir``)."""
    from ._yaml import file_header

    robot = file_header(data, "sweep file", _TOP_KEYS, FORMAT, base_dir, SweepError)
    vary = data.get("vary") or {}
    if not isinstance(vary, dict):
        raise SweepError(f"vary: expected a mapping of --set keys to values, got {_show(vary)}")
    vary_t = tuple((str(k), _values(str(k), v)) for k, v in vary.items())
    size = math.prod(len(v) for _, v in vary_t)
    if size > MAX_CASES:
        raise SweepError(f"vary: {size} combinations, more than the {MAX_CASES} cases a sweep may have")
    path = data.get("path")
    curve = None
    if isinstance(path, dict) and ("file" in path or "type" in path):
        curve = _curve(path, base_dir)
        start = end = None
    else:
        if not isinstance(path, dict) or set(path) != {"start", "end"}:
            raise SweepError("path: expected {start: [...], end: [...]} [m], {file: PATH_FILE} or a path "
                             f"mapping with 'type' (line, arc, polyline, spline, turn, segments), got {_show(path)}")
        start, end = _point("path.start", path["start"]), _point("path.end", path["end"])
        if len(start) != len(end):
            raise SweepError(f"path.end: {len(end)} coordinates, path.start has {len(start)}")
        if start == end:
            raise SweepError(f"path.end: {list(end)} m coincides with path.start; a path needs a length > 0 m")
    compute = data.get("compute", ["index", "check"])
    if isinstance(compute, str):
        compute = [compute]
    if not isinstance(compute, list) or not compute or any(c not in COMPUTE for c in compute):
        raise SweepError(f"compute: expected a list from {', '.join(COMPUTE)}, got {_show(compute)}")
    law = data.get("law", {"name": "poly5", "duration": 1.54})
    if not isinstance(law, dict) or set(law) - {"name", "duration"} or "duration" not in law:
        raise SweepError(f"law: expected {{name, duration}}, got {_show(law)}")
    from .trajectory import LAWS

    if law.get("name", "poly5") not in LAWS:
        raise SweepError(f"law.name: unknown motion law {_show(law.get('name'))}; expected one of {', '.join(LAWS)}")
    duration = law["duration"]
    if isinstance(duration, bool) or not isinstance(duration, (int, float)) or not duration > 0 or not math.isfinite(duration):
        raise SweepError(f"law.duration: must be a finite number > 0 s, got {_show(duration)}")
    points = data.get("points", 201)
    if isinstance(points, bool) or not isinstance(points, int) or not 3 <= points <= 1_000_000:
        raise SweepError(f"points: expected a whole number from 3 to 1000000, got {_show(points)}")
    mp = data.get("map") or {}
    if not isinstance(mp, dict) or set(mp) - {"resolution", "require_accel"}:
        raise SweepError(f"map: expected {{resolution, require_accel}}, got {_show(mp)}")
    res = mp.get("resolution", 50)
    if isinstance(res, bool) or not isinstance(res, int) or not 2 <= res <= 1000:
        raise SweepError(f"map.resolution: expected a whole number from 2 to 1000 (cells per side), got {_show(res)}")
    req = mp.get("require_accel", 2.0)
    if isinstance(req, bool) or not isinstance(req, (int, float)) or not math.isfinite(req) or req < 0:
        raise SweepError(f"map.require_accel: expected a number >= 0 m/s^2, got {_show(req)}")
    solver = data.get("solver")
    if solver not in (None, "fast", "reference"):
        raise SweepError(f"solver: expected 'fast' or 'reference', got {_show(solver)}")
    model = data.get("model", "full")
    if model not in ("full", "simplified"):
        raise SweepError(f"model: expected 'full' or 'simplified', got {_show(model)}")
    return SweepSpec(robot=robot, vary=vary_t, start=start, end=end,
                     law={"name": str(law.get("name", "poly5")), "duration": float(duration)},
                     compute=tuple(dict.fromkeys(compute)), points=points, map_resolution=res,
                     require_accel=float(req), solver=solver, model=model, curve=curve)


def _curve(path: dict, base_dir, error=SweepError, where: str = "path"):
    """A path file (relative to the sweep or study file) or an inline path mapping, as a path
    object; ``error`` (one line starting with ``where``) on a mistake."""
    from .paths import PathError, load_path, path_from_mapping

    try:
        if "file" in path:
            if set(path) != {"file"}:
                raise error(f"{where}: 'file' stands alone, got {sorted(path)}")
            f = Path(str(path["file"]))
            return load_path(f if f.is_absolute() or base_dir is None else Path(base_dir) / f)
        return path_from_mapping({"format": "cdpr-path/1", **path})
    except PathError as exc:
        raise error(f"{where}: {exc}") from None


def load_sweep(path) -> SweepSpec:
    """Read and validate a sweep file; :class:`SweepError` with one line on any mistake."""
    from ._yaml import load_yaml, read_text_file

    text = read_text_file(path, "sweep file", SweepError)
    data = load_yaml(text, f"sweep file: {path}", SweepError)
    return sweep_from_mapping(data, base_dir=Path(path).parent)


def sweep_cases(spec: SweepSpec, shard=(0, 1)) -> list[dict]:
    """The cases of a sweep (or of one shard): ``{"case": k, "parameters": {key: value}}``."""
    i, n = shard
    keys = [k for k, _ in spec.vary]
    combos = itertools.product(*(v for _, v in spec.vary)) if spec.vary else [()]
    return [{"case": k, "parameters": dict(zip(keys, combo))} for k, combo in enumerate(combos) if k % n == i]


def _overrides(case) -> list[str]:
    return [f"{k}={json.dumps(v)}" for k, v in case["parameters"].items()]


def _robot(spec: SweepSpec, case):
    """The case's robot, validated, with the path in its space; :class:`SweepError` otherwise."""
    from .robot import RobotError
    from .robot_file import load_robot

    try:
        robot = load_robot(spec.robot, _overrides(case))
    except RobotError as exc:
        raise SweepError(f"case {case['case']} ({_label(case)}): {exc}") from None
    if spec.curve is not None:
        from .paths import PathError, check_path

        try:
            check_path(robot, spec.curve)
        except PathError as exc:
            raise SweepError(f"path: case {case['case']} ({_label(case)}): {exc}") from None
    elif len(spec.start) != robot.d:
        raise SweepError(f"path.start: {len(spec.start)} coordinates for the {robot.d}-D robot of case {case['case']}")
    return robot


def _label(case) -> str:
    return ", ".join(f"{k}={_show(v)}" for k, v in case["parameters"].items()) or "no parameters"


def run_case(spec: SweepSpec, case: dict, robot=None) -> dict:
    """The results of one case: a flat dict of scalars (SI units in the names) and a status.

    ``status`` is ``'ok'``, or the first reason a result is missing (an index point without value,
    a law that is not guaranteed is still ``'ok'``: see ``check_feasible``). ``robot`` is the
    case's robot when the caller has built it already.
    """
    from .indices import index_along_path
    from .law_check import check_law
    from .time_optimal import time_optimal_motion
    from .trajectory import make_path_law
    from .workspace import workspace_map

    robot = _robot(spec, case) if robot is None else robot
    out = {"case": case["case"], "parameters": case["parameters"], "status": "ok"}
    path = spec.path()
    res = {}
    if "index" in spec.compute:
        if spec.curve is None:
            idx = index_along_path(robot, spec.start, spec.end, spec.points, model=spec.model, solver=spec.solver)
        else:
            idx = index_along_path(robot, path, points=spec.points, model=spec.model, solver=spec.solver)
        ok = np.isin(idx.status, ("ok", "unbounded"))
        res.update({
            "index_share_ok": float(np.mean(ok)),
            "accel_max_min [m/s^2]": _min(idx.accel_max[ok]), "accel_max_max [m/s^2]": _max(idx.accel_max[ok]),
            "accel_min_max [m/s^2]": _max(idx.accel_min[ok]), "accel_min_min [m/s^2]": _min(idx.accel_min[ok]),
            "speed_max_accel_min [m/s]": _min(idx.speed_max_accel[ok]),
            "speed_max_decel_min [m/s]": _min(idx.speed_max_decel[ok]),
        })
        if not ok.all():
            out["status"] = f"index {idx.status[~ok][0]}"
    if "check" in spec.compute:
        law = make_path_law(spec.law["name"], path, spec.law["duration"])
        chk = check_law(robot, path, law, model=spec.model, solver=spec.solver)
        res.update({"check_feasible": bool(chk.feasible), "min_duration [s]": float(chk.min_duration),
                    "check_rule": chk.rule})
    if "optimal" in spec.compute:
        mo = time_optimal_motion(robot, path, points=spec.points, model=spec.model, solver=spec.solver)
        res.update({"optimal_duration [s]": float(mo.duration), "optimal_status": mo.status})
        if mo.status != "ok" and out["status"] == "ok":
            out["status"] = f"optimal {mo.status}"
    if "map" in spec.compute:
        # the map is of the path's direction at its start (the segment's direction)
        direction = path.sample([0.0]).tangent[0]
        wm = workspace_map(robot, direction, resolution=spec.map_resolution, model=spec.model, solver=spec.solver)
        res.update({"map_share_valid": float(np.mean(wm.valid)),
                    "map_share_accel_max_at_least": wm.share_at_least("accel_max", spec.require_accel),
                    "map_require_accel [m/s^2]": spec.require_accel})
    out["results"] = res
    return out


def _min(a) -> float:
    a = a[np.isfinite(a)]
    return float(a.min()) if a.size else float("nan")


def _max(a) -> float:
    a = a[np.isfinite(a)]
    return float(a.max()) if a.size else float("nan")


def _is_record(rec) -> bool:
    return (isinstance(rec, dict) and isinstance(rec.get("case"), int) and not isinstance(rec["case"], bool)
            and rec["case"] >= 0 and isinstance(rec.get("parameters"), dict) and isinstance(rec.get("status"), str)
            and isinstance(rec.get("results"), dict))


@dataclass(frozen=True)
class ResultsFile:
    """What :func:`read_results` found in a results file.

    Attributes
    ----------
    records : list of dict
        The case records, in file order (empty when read with ``keep=False``).
    cases : set of int
        Their case numbers.
    bad_lines : tuple of int
        Numbers (from 1) of the lines that are not records: kept in the file, skipped.
    header : bool
        The file starts with the ``cdpr-sweep-results/1`` line (files of earlier versions do not).
    good_bytes : int
        Length of the file without a last line cut short by a killed job.
    """

    records: list
    cases: set
    bad_lines: tuple
    header: bool
    good_bytes: int


def _lines(fh):
    """(line, complete) for each line of a binary file, at most :data:`MAX_LINE` bytes kept of each."""
    while True:
        line = fh.readline(MAX_LINE + 1)
        if not line:
            return
        if len(line) > MAX_LINE and not line.endswith(b"\n"):  # over-long: skip to its end
            while True:
                more = fh.readline(MAX_LINE)
                if not more or more.endswith(b"\n"):
                    break
            yield b"", bool(more)  # never a record
            continue
        yield line, line.endswith(b"\n")


def _parse(line: bytes):
    try:
        return json.loads(line)
    except (ValueError, RecursionError):  # not JSON, not UTF-8, nested too deep
        return None


def _read(fh, name: str, keep: bool = True) -> ResultsFile:
    records, cases, bad = [], set(), []
    header, good_bytes, n = False, 0, 0
    for n, (line, complete) in enumerate(_lines(fh), 1):
        if not complete:  # the last line, without its newline: cut short by a killed job
            if n == 1 and not (_HEADER.startswith(line) or line.startswith(b'{"case":')):
                raise SweepError(f"{name}: not a sweep results file (its only line is neither the "
                                 f"{RESULTS_FORMAT} header nor a case record); refusing to write to it")
            break
        rec = _parse(line)
        if n == 1:
            header = line == _HEADER or (isinstance(rec, dict) and rec.get("format") == RESULTS_FORMAT)
            if not header and not _is_record(rec):
                raise SweepError(f"{name}: not a sweep results file (line 1 is neither the {RESULTS_FORMAT} "
                                 "header nor a case record); refusing to write to it")
        good_bytes = fh.tell()
        if n == 1 and header:
            continue
        if _is_record(rec):
            cases.add(rec["case"])
            if keep:
                records.append(rec)
        elif line.strip() and not (isinstance(rec, dict) and rec.get("format") == RESULTS_FORMAT):
            bad.append(n)  # blank lines and the header of a concatenated file are no loss
    return ResultsFile(records=records, cases=cases, bad_lines=tuple(bad), header=header, good_bytes=good_bytes)


def _bad_lines_message(name: str, bad) -> str:
    shown = ", ".join(str(n) for n in bad[:10]) + (f" and {len(bad) - 10} more" if len(bad) > 10 else "")
    what = f"lines {shown} are not sweep records" if len(bad) > 1 else f"line {shown} is not a sweep record"
    return f"{name}: {what} (kept in the file, skipped)"


def _open_regular(path: Path, write: bool):
    """An open binary file of ``path`` (created when ``write``), refused unless a regular file."""
    import stat

    flags = (os.O_RDWR | os.O_CREAT) if write else os.O_RDONLY
    try:
        fd = os.open(path, flags | getattr(os, "O_NONBLOCK", 0), 0o666)
    except IsADirectoryError:
        raise SweepError(f"{path}: is a directory, expected a results file") from None
    except OSError as exc:
        raise SweepError(f"{path}: cannot {'write' if write else 'read'} ({exc.strerror or type(exc).__name__})") \
            from None
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise SweepError(f"{path}: not a regular file (a device, FIFO or socket); a results file must be one")
    return os.fdopen(fd, "r+b" if write else "rb")


def read_results(path, keep: bool = True) -> ResultsFile:
    """Read a results file: its records, and the numbers of the lines that are not records.

    Raises
    ------
    SweepError
        When ``path`` is not a regular file, or not a results file at all (line 1 neither the
        ``cdpr-sweep-results/1`` header nor a case record).
    """
    with _open_regular(Path(path), write=False) as fh:
        return _read(fh, str(path), keep)


def _lock(fh, name: str) -> None:
    """An exclusive lock on the open results file, held until it is closed; refused when another
    process holds it. Where :mod:`fcntl` does not exist (Windows), no lock is taken."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover
        return
    try:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        raise SweepError(f"{name}: another sweep run is writing this results file (it is locked); "
                         "wait for it to end, or give this run its own results file") from None
    except OSError:  # a file system without locks: run unlocked, as before
        return


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, float) and not math.isfinite(obj):
        return None if math.isnan(obj) else ("inf" if obj > 0 else "-inf")
    return obj


def _work(spec, item):
    return run_case(spec, *item)


def run_sweep(spec: SweepSpec, out, shard=(0, 1), jobs: int = 1, progress=None, *, scheduler: str | None = None,
              workers: int | None = None, batch: int | str = "auto") -> dict:
    """Run the cases of a shard not yet in ``out``, appending one JSON line per case.

    Parameters
    ----------
    spec : SweepSpec
    out : str or Path
        Results file (JSON lines after a header line); created, or continued.
    shard : (int, int)
        ``(i, n)``: this job takes the cases ``k % n == i``.
    jobs : int
        Local worker processes.
    scheduler : str, optional
        Address of a running Dask scheduler: the cases run on its workers (:mod:`cdpr.engine`).
    workers : int, optional
        Run the cases on a Dask ``LocalCluster`` of this many worker processes.
    batch : int or 'auto'
        Cases per task; ``'auto'``: sized by the measured cost of the first cases, and the sweep
        run serially when the workers would not repay their start (:class:`cdpr.engine.Engine`).
    progress : callable, optional
        Called as ``progress(done, total)`` after each case.

    Returns
    -------
    dict
        ``cases`` (of the shard), ``skipped`` (already done), ``ran``, ``bad_lines`` (numbers of
        the lines of ``out`` that are not records: kept, skipped); where workers were asked for,
        ``engine``: how the cases ran and why (:attr:`cdpr.engine.Engine.note`; None when none ran).

    Raises
    ------
    SweepError
        A bad case (before anything is written); ``out`` not a regular file, not a results file,
        locked by another run, or not writable.
    cdpr.engine.EngineError
        A bad engine option, Dask not installed, or a scheduler that cannot be reached (before
        anything is computed).

    A run that fails or is interrupted before its first case is recorded (a scheduler out of
    reach, a full disk) removes the results file it created; a file that existed is kept, less
    any line it could not write whole.

    Results are written as they complete, in any order; a merge sorts them by case.
    """
    i, n = shard
    if not (isinstance(n, int) and n >= 1 and isinstance(i, int) and 0 <= i < n):
        raise SweepError(f"shard: expected I/N with 0 <= I < N, got {i}/{n}")
    if not (isinstance(jobs, int) and jobs >= 1):
        raise SweepError(f"jobs: expected a whole number >= 1, got {_show(jobs)}")
    from .engine import Engine

    Engine(jobs=jobs, scheduler=scheduler, workers=workers, batch=batch)  # the options checked before any file is touched
    cases = sweep_cases(spec, shard)
    robots = {case["case"]: _robot(spec, case) for case in cases}  # all valid before anything runs
    if isinstance(out, str) and out.endswith(("/", os.sep)):  # Path() would drop the slash
        raise SweepError(f"{_show(out)} ends with '/', which names a folder; expected a results file name")
    out = Path(out)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise SweepError(f"{out}: cannot create its folder ({exc.strerror or type(exc).__name__})") from None
    existed = out.exists()
    fh = _open_regular(out, write=True)
    ran = 0
    leave_nothing = locked = False
    note = None
    try:
        _lock(fh, str(out))
        locked = True  # (refused when another run holds the file: then it is that run's)
        try:
            found = _read(fh, str(out), keep=False)
        except SweepError:
            fh.close()
            if not existed:
                out.unlink(missing_ok=True)
            raise
        todo = [c for c in cases if c["case"] not in found.cases]

        end = found.good_bytes  # the records are written past the buffer of fh, straight to its descriptor

        def write(data: bytes):
            nonlocal end
            fd = fh.fileno()
            try:
                view = memoryview(data)
                while view:
                    view = view[os.write(fd, view):]
                os.fsync(fd)
            except OSError as exc:
                try:  # no part of a record that could not be written whole is kept
                    os.ftruncate(fd, end)
                    os.lseek(fd, end, os.SEEK_SET)
                except OSError:
                    pass
                raise SweepError(f"{out}: cannot write ({exc.strerror or type(exc).__name__}) after {ran} of "
                                 f"{len(todo)} cases; run again to continue") from None
            end += len(data)

        fh.truncate(found.good_bytes)  # a last line cut short by a killed job
        fh.seek(found.good_bytes)
        if found.good_bytes == 0:
            write(_HEADER)
        if todo:  # no engine (no cluster) started for a finished sweep
            with Engine(jobs=min(jobs, len(todo)), scheduler=scheduler, workers=workers, batch=batch,
                        unit="cases") as engine:
                results = engine.as_completed(_work, [(c, robots[c["case"]]) for c in todo], shared=spec)
                try:
                    for _, rec in results:  # in the order they complete; the merge sorts
                        write((json.dumps(_jsonable(rec), separators=(",", ":")) + "\n").encode("utf-8"))
                        ran += 1
                        if progress is not None:
                            progress(ran, len(todo))
                finally:
                    results.close()
                note = engine.note
    except BaseException:  # the engine did not start, a full disk, an interrupt before the first case:
        leave_nothing = locked and not existed and ran == 0  # no file of ours is left with no record in it
        raise
    finally:
        if leave_nothing:
            out.unlink(missing_ok=True)  # still locked: no other run has taken the file meanwhile
        fh.close()  # releases the lock
    summary = {"cases": len(cases), "skipped": len(cases) - len(todo), "ran": ran, "bad_lines": list(found.bad_lines)}
    if jobs > 1 or scheduler is not None or workers is not None:
        summary["engine"] = note  # how the cases ran on the workers asked for, or why serially
    return summary


def merge_results(files, report=None) -> list[dict]:
    """The records of several results files, one per case (sorted by case number).

    Lines that are not records are skipped and reported, one message per file, to
    ``report(message)`` (default: a :class:`SweepWarning`).

    Raises
    ------
    SweepError
        When a file is not a results file, or a case appears twice with different results.
    """
    import warnings

    by_case = {}
    for f in files:
        found = read_results(f)
        if found.bad_lines:
            msg = _bad_lines_message(str(f), list(found.bad_lines))
            if report is None:
                warnings.warn(msg, SweepWarning, stacklevel=2)
            else:
                report(msg)
        for rec in found.records:
            k = rec["case"]
            if k in by_case and by_case[k] != rec:
                raise SweepError(f"{f}: case {k} appears twice with different results")
            by_case[k] = rec
    return [by_case[k] for k in sorted(by_case)]
