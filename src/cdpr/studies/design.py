r"""Design studies: robot parameters searched within bounds for an objective, and motor sizing.

A study file (YAML, ``format: cdpr-design/1``) names a robot file (or the embedded one), fixed
``--set`` overrides, the ``--set`` keys that vary with their bounds (a number, or a vector such
as an anchor, bounded per component), the objective, and the optimiser's settings::

    format: cdpr-design/1
    robot: my_robot.yaml                  # optional: the embedded thesis robot
    set: ["platform.mass=0.08"]           # optional fixed overrides
    vary:
      defaults.drum_radius: {min: 0.05, max: 0.15}
      cables.3.anchor: {min: [4.5, 4.5], max: [5.5, 5.5]}
    objective:                            # one of the two kinds
      kind: max-accel                     # the largest worst-case guaranteed acceleration
      region: {min: [1.5, 1.5], max: [3.5, 3.5], points: 3}   # a grid of points per axis [m]
      directions: 8                       # planar: K directions of the plane; or a list of vectors
    # objective: {kind: min-torque, paths: [{start: [1.5, 4], end: [4, 1]}, {file: circle.yaml}],
    #             law: {name: poly5, duration: 1.7}, rule: exact}
    optimizer: {maxiter: 10, popsize: 6, seed: 0, tol: 0.01}
    model: full
    solver: fast

``max-accel`` maximises the worst, over the region's points and the directions, of the maximum
guaranteed acceleration from rest (:func:`cdpr.guaranteed_acceleration`; a direction and its
opposite through ``a_max`` and ``-a_min``). ``min-torque`` minimises the motor torque limit,
shared by all cables, for which the law is feasible along every path (:func:`motor_sizing`); a
path is a segment ``{start, end}``, a path file ``{file: PATH_FILE}`` (relative to the study
file) or a path mapping with ``type`` (docs/paths.md), as in a sweep file; its ``vary`` keys must
not set a torque limit. A design whose robot is invalid (a value out of its
range, a point of the region outside the frame) or has no value (an index point without value,
a law no torque makes feasible) scores :data:`PENALTY`.

The search is :func:`scipy.optimize.differential_evolution` with ``updating='deferred'`` and its
``workers`` map backed by :mod:`cdpr.engine`: each generation's designs are tasks, serially, in
local processes or on Dask, with the same result (the map keeps the order). Every evaluated
design is a line of the log (JSON lines after a ``{"format":"cdpr-design-log/1"}`` line).

Motor sizing has an exact answer by bisection: the feasibility of a law under
:func:`cdpr.law_check.check_law` is monotone in the torque limit (a larger limit only widens
the admissible set), so the smallest feasible torque is bracketed and bisected to a relative
width ``rtol``; the answer is feasible, and ``(1 - rtol)`` times it is not.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..robot import Robot, _show

__all__ = ["DesignStudy", "DesignError", "DesignResult", "MotorSizing", "load_study", "study_from_mapping",
           "evaluate_design", "run_design", "motor_sizing", "sizing_checks", "check_sizing_work", "PENALTY", "FORMAT", "LOG_FORMAT",
           "MIN_SIZING_SAMPLES", "MAX_DESIGNS", "MAX_POPULATION"]

FORMAT = "cdpr-design/1"
LOG_FORMAT = "cdpr-design-log/1"
#: Objective of a design that is invalid or has no value (the search minimises).
PENALTY = 1e6
#: The fewest samples of a law that motor sizing accepts. The law check decides at its samples
#: only, so too few miss the law's peaks: two samples of a poly5 law see it at rest only (the
#: static torque, 0.0224 N m on the thesis path for 1.54 s, against 0.0949 N m at 1001 samples);
#: at 51 samples the torque is within 0.2 % (poly5, hull and exact rules) and 2.3 % (trapezoid,
#: hull rule) of the one at 1001.
MIN_SIZING_SAMPLES = 51
#: The final bracket of each design's motor sizing (``min-torque``), relative.
_DESIGN_RTOL = 1e-4
#: The most designs a search evaluates, ``(maxiter + 1) popsize`` times the variables: each is
#: a record held for the result (about 700 bytes with 5 variables) besides its line of the log.
MAX_DESIGNS = 200_000
#: The largest population, ``popsize`` times the variables: scipy's differential evolution draws
#: each trial's parents by a permutation of the whole population, so a generation's own work grows
#: with its square (measured: 0.4 s at 2000, 5 s at 8000 designs, beside the designs' evaluation).
MAX_POPULATION = 10_000
_TOP = {"format", "robot", "set", "vary", "objective", "optimizer", "model", "solver"}
_OPT = {"maxiter": 10, "popsize": 6, "seed": 0, "tol": 0.01}
#: The narrowest final bracket of motor sizing, relative: the law check decides its bounds to
#: 1e-12 relative (:func:`cdpr.law_check.check_law`), so a narrower bracket bisects its tolerance.
MIN_RTOL = 1e-12


def sizing_checks(rtol: float) -> int:
    """Law checks a motor sizing takes, as estimated before it starts: the bisection of a bracket
    ``[c, 2c]`` down to ``rtol`` (``ceil(log2(1 / rtol))`` checks) and three to bracket (the
    robot's own torque limit, one doubling or halving, one more where a bracket is extended):
    23 for ``rtol = 1e-6``, as :func:`motor_sizing` takes on the thesis path. A torque limit far
    from the answer adds one check per factor 2 between them (at most 7 doublings to the default
    cap, 40 halvings)."""
    return math.ceil(math.log2(1.0 / rtol)) + 3


def check_sizing_work(samples: int, paths: int, rtol: float, field: str = "samples") -> None:
    """Refuse (:class:`cdpr._limits.ResultTooLarge`, one line) a sizing whose law checks would
    evaluate more than :data:`cdpr._limits.WORK_POINTS` index points: ``samples`` per path and
    check, over ``paths`` paths and :func:`sizing_checks` checks."""
    from .._limits import WORK_POINTS, check_work

    n = sizing_checks(rtol)
    check_work(field, f"{samples} samples x {paths} path(s) x about {n} law checks (rtol {rtol:g})",
               samples * paths * n, WORK_POINTS, "index points",
               f"use at most {WORK_POINTS // (paths * n)} samples or a wider rtol")


class DesignError(ValueError):
    """A bad study file: one line naming the field and the value."""


@dataclass(frozen=True)
class MotorSizing:
    """The smallest shared motor torque limit for which a law is feasible.

    Attributes
    ----------
    torque : float
        Smallest feasible torque limit found [N m] (NaN when ``status`` is not ``'ok'``); the law
        is feasible at it.
    lower : float
        A torque limit at which the law is not feasible, ``>= torque (1 - rtol)`` [N m].
    status : str
        ``'ok'``, or ``'infeasible'`` (not feasible at the largest torque tried; ``lower`` is it).
    checks : int
        Law checks evaluated.
    binding : str or None
        Where ``status`` is ``'infeasible'``, what forbids the law: ``'tension_limits'`` when it is
        not feasible even with unbounded motor torque (``min_duration_unbounded`` is longer than
        the duration), else ``'torque_cap'`` (a torque above the largest tried would do);
        ``None`` where ``status`` is ``'ok'``.
    min_duration_unbounded : float
        Where ``status`` is ``'infeasible'``: the shortest duration of the law that the tension
        limits allow with unbounded motor torque, the longest over the paths [s]
        (:attr:`cdpr.law_check.LawCheck.min_duration` with ``torque_max = inf``; ``inf`` where no
        duration is); NaN where ``status`` is ``'ok'``.
    rule : str
        The rule of the law checks (:func:`cdpr.law_check.check_law`).
    """

    torque: float
    lower: float
    status: str
    checks: int
    binding: str | None = None
    min_duration_unbounded: float = float("nan")
    rule: str = "exact"


def _law_checks(robot, paths, law_name, duration, rule, samples, model, solver, orientation=None, stop=True):
    """The law checks along ``paths`` (up to the first infeasible one when ``stop``)."""
    from ..law_check import check_law
    from ..trajectory import make_path_law

    out = []
    for path in paths:
        law = make_path_law(law_name, path, duration)
        out.append(check_law(robot, path, law, samples=samples, model=model, rule=rule, solver=solver,
                             orientation=orientation))
        if stop and not out[-1].feasible:
            break
    return out


def _law_feasible(robot, paths, law_name, duration, rule, samples, model, solver, orientation=None) -> bool:
    return all(c.feasible for c in _law_checks(robot, paths, law_name, duration, rule, samples, model, solver,
                                                orientation))


def motor_sizing(robot: Robot, paths, duration: float, *, law: str = "poly5", rule: str = "exact",
                 samples: int = 201, model: str = "full", solver: str | None = None,
                 rtol: float = 1e-6, torque_cap: float | None = None, orientation=None) -> MotorSizing:
    """The smallest motor torque limit, shared by all cables, for which a law is feasible.

    Parameters
    ----------
    robot : Robot
        Its ``torque_max`` is replaced; its value starts the bracket.
    paths : sequence of cdpr.paths.Path or cdpr.trajectory.StraightPath, or of (start, end)
        The law must be feasible along every one (rest to rest at each of a path's stops:
        :func:`cdpr.trajectory.make_path_law`).
    duration : float
        Duration of the law [s].
    law : str
        Its name (:data:`cdpr.trajectory.LAWS`).
    rule, samples, model, solver
        As for :func:`cdpr.law_check.check_law`.
    rtol : float
        Relative width of the final bracket.
    torque_cap : float, optional
        Largest torque limit tried [N m]; 100 times the robot's largest by default. Not feasible
        there: status ``'infeasible'``, and what binds (``binding``, ``min_duration_unbounded``).
    orientation : array_like, optional
        Fixed orientation of a rigid platform (:func:`cdpr.law_check.check_law`).

    Returns
    -------
    MotorSizing
        By bisection on the feasibility, monotone in the torque limit.
    """
    from ..trajectory import StraightPath

    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration: must be a finite number > 0 s, got {duration!r}")
    if not (MIN_RTOL <= rtol < 1):
        raise ValueError(f"rtol: expected a number in [{MIN_RTOL:g}, 1) (the law check's own tolerance is "
                         f"{MIN_RTOL:g} relative), got {rtol!r}")
    paths = [p if hasattr(p, "length") else StraightPath(*p) for p in paths]
    if not paths:
        raise ValueError("paths: expected at least one path")
    check_sizing_work(samples, len(paths), rtol)
    checks = 0

    def feasible(c: float) -> bool:
        nonlocal checks
        checks += 1
        return _law_feasible(robot.replace(torque_max=np.full(robot.m, c)), paths, law, duration, rule, samples,
                             model, solver, orientation)

    c0 = float(np.max(robot.torque_max))
    cap = 100 * c0 if torque_cap is None else float(torque_cap)
    if not (math.isfinite(cap) and cap > 0):
        raise ValueError(f"torque_cap: must be a finite number > 0 N m, got {torque_cap!r}")
    hi, lo = min(c0, cap), None
    while not feasible(hi):
        if hi >= cap:  # what binds: the law's shortest duration with the torque unbounded
            free = _law_checks(robot.replace(torque_max=np.full(robot.m, np.inf)), paths, law, duration, rule,
                               samples, model, solver, orientation, stop=False)
            t_min = max(c.min_duration for c in free)
            binding = "torque_cap" if all(c.feasible for c in free) else "tension_limits"
            return MotorSizing(float("nan"), hi, "infeasible", checks + len(free), binding, t_min, rule=rule)
        lo, hi = hi, min(hi * 2, cap)
    if lo is None:
        lo = hi / 2
        while feasible(lo):
            hi, lo = lo, lo / 2
            if lo < c0 * 1e-12:  # feasible with no torque at all
                return MotorSizing(hi, 0.0, "ok", checks, rule=rule)
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if feasible(mid):
            hi = mid
        else:
            lo = mid
    return MotorSizing(hi, lo, "ok", checks, rule=rule)


# ------------------------------------------------------------------------------ study files
@dataclass(frozen=True)
class DesignStudy:
    """A validated study (see the module docstring for the file format).

    Attributes
    ----------
    robot : str or None
    fixed : tuple of str
        ``--set`` overrides applied to every design.
    vary : tuple of (str, ndarray, ndarray)
        Key, lower and upper bounds (shape () for a number, (k,) for a vector).
    objective : dict
        The validated objective (``kind`` and its fields).
    optimizer : dict
        ``maxiter``, ``popsize``, ``seed``, ``tol`` of :func:`scipy.optimize.differential_evolution`.
    model, solver : str
    """

    robot: str | None
    fixed: tuple
    vary: tuple
    objective: dict
    optimizer: dict = field(default_factory=lambda: dict(_OPT))
    model: str = "full"
    solver: str | None = "fast"

    @property
    def bounds(self) -> list:
        """The search box, one ``(lo, hi)`` per variable."""
        return [(float(a), float(b)) for _, lo, hi in self.vary for a, b in zip(np.ravel(lo), np.ravel(hi))]

    def parameters(self, x) -> dict:
        """The ``--set`` values of a point of the search box: ``{key: number or list}``."""
        out, i = {}, 0
        for key, lo, _ in self.vary:
            k = int(np.size(lo))
            v = [float(t) for t in np.asarray(x, float)[i:i + k]]
            out[key] = v[0] if np.ndim(lo) == 0 else v
            i += k
        return out


def _number(where, v, positive=False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or (positive and v <= 0):
        raise DesignError(f"{where}: expected a finite number{' > 0' if positive else ''}, got {_show(v)}")
    return float(v)


def _whole(where, v, minimum, maximum=None) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
        raise DesignError(f"{where}: expected a whole number >= {minimum}, got {_show(v)}")
    if maximum is not None and v > maximum:
        raise DesignError(f"{where}: expected a whole number from {minimum} to {maximum}, got {_show(v)}")
    return v


def _vector(where, v) -> np.ndarray:
    if not isinstance(v, list) or not v:
        raise DesignError(f"{where}: expected a list of numbers, got {_show(v)}")
    return np.array([_number(f"{where}[{i}]", t) for i, t in enumerate(v)])


def _bound(key, spec):
    where = f"vary.{key}"
    if not isinstance(spec, dict) or set(spec) != {"min", "max"}:
        raise DesignError(f"{where}: expected {{min, max}}, got {_show(spec)}")
    if isinstance(spec["min"], list) or isinstance(spec["max"], list):
        lo, hi = _vector(f"{where}.min", spec["min"]), _vector(f"{where}.max", spec["max"])
        if lo.shape != hi.shape:
            raise DesignError(f"{where}.max: {hi.size} components, min has {lo.size}")
    else:
        lo, hi = np.array(_number(f"{where}.min", spec["min"])), np.array(_number(f"{where}.max", spec["max"]))
    if not np.all(lo < hi):
        raise DesignError(f"{where}: min must be below max, got {lo.tolist()} and {hi.tolist()}")
    return key, lo, hi


def _objective(spec, base_dir=None) -> dict:
    if not isinstance(spec, dict) or spec.get("kind") not in ("max-accel", "min-torque"):
        raise DesignError(f"objective.kind: expected max-accel or min-torque, got "
                          f"{_show(spec.get('kind') if isinstance(spec, dict) else spec)}")
    if spec["kind"] == "max-accel":
        extra = set(spec) - {"kind", "region", "directions", "orientation"}
        if extra:
            raise DesignError(f"objective.{sorted(extra)[0]}: unknown key for max-accel; expected region, directions")
        reg = spec.get("region")
        if not isinstance(reg, dict) or set(reg) - {"min", "max", "points"} or not {"min", "max"} <= set(reg):
            raise DesignError(f"objective.region: expected {{min, max, points}} [m], got {_show(reg)}")
        lo, hi = _vector("objective.region.min", reg["min"]), _vector("objective.region.max", reg["max"])
        if lo.shape != hi.shape or lo.size not in (2, 3) or not np.all(lo <= hi):
            raise DesignError(f"objective.region: min and max need 2 or 3 coordinates with min <= max, "
                              f"got {lo.tolist()} and {hi.tolist()}")
        pts = _whole("objective.region.points", reg.get("points", 3), 1)
        dirs = spec.get("directions", 8 if lo.size == 2 else None)
        if isinstance(dirs, int) and not isinstance(dirs, bool):
            if lo.size != 2 or dirs < 4 or dirs % 2:
                raise DesignError(f"objective.directions: a number K (an even number >= 4) is for planar regions; "
                                  f"give a list of vectors otherwise, got {_show(dirs)}")
            ang = 2 * np.pi * np.arange(dirs // 2) / dirs
            D = np.column_stack([np.cos(ang), np.sin(ang)])
        elif dirs is None:
            D = np.eye(3)
        else:
            if not isinstance(dirs, list) or not dirs:
                raise DesignError(f"objective.directions: expected K or a list of vectors, got {_show(dirs)}")
            D = np.array([_vector(f"objective.directions[{i}]", d) for i, d in enumerate(dirs)]) \
                if all(isinstance(d, list) and len(d) == lo.size for d in dirs) else None
            if D is None or not np.all(np.linalg.norm(D, axis=1) > 0):
                raise DesignError(f"objective.directions: expected non-zero vectors of {lo.size} components")
        orient = spec.get("orientation")
        orient = None if orient is None else (_vector("objective.orientation", orient) if isinstance(orient, list)
                                              else np.array([_number("objective.orientation", orient)]))
        return {"kind": "max-accel", "min": lo, "max": hi, "points": pts, "directions": D, "orientation": orient}
    extra = set(spec) - {"kind", "paths", "law", "rule", "samples"}
    if extra:
        raise DesignError(f"objective.{sorted(extra)[0]}: unknown key for min-torque; expected paths, law, rule, samples")
    paths = spec.get("paths")
    if not isinstance(paths, list) or not paths:
        raise DesignError(f"objective.paths: expected a list of {{start, end}} [m], got {_show(paths)}")
    out_paths = []
    for i, p in enumerate(paths):
        if isinstance(p, dict) and ("file" in p or "type" in p):
            from ..sweep import _curve

            out_paths.append(_curve(p, base_dir, DesignError, f"objective.paths[{i}]"))
            continue
        if not isinstance(p, dict) or set(p) != {"start", "end"}:
            raise DesignError(f"objective.paths[{i}]: expected {{start, end}} [m], {{file: PATH_FILE}} or a path "
                              f"mapping with 'type' (docs/paths.md), got {_show(p)}")
        a, b = _vector(f"objective.paths[{i}].start", p["start"]), _vector(f"objective.paths[{i}].end", p["end"])
        if a.shape != b.shape or np.array_equal(a, b):
            raise DesignError(f"objective.paths[{i}]: start and end need the same size and must differ")
        out_paths.append((a, b))
    law = spec.get("law")
    from ..law_check import RULES
    from ..trajectory import LAWS

    if not isinstance(law, dict) or set(law) - {"name", "duration"} or "duration" not in law:
        raise DesignError(f"objective.law: expected {{name, duration}}, got {_show(law)}")
    name = law.get("name", "poly5")
    if name not in LAWS:
        raise DesignError(f"objective.law.name: unknown motion law {_show(name)}; expected one of {', '.join(LAWS)}")
    rule = spec.get("rule", "exact")
    if rule not in RULES:
        raise DesignError(f"objective.rule: expected one of {', '.join(RULES)}, got {_show(rule)}")
    return {"kind": "min-torque", "paths": out_paths, "law": str(name),
            "duration": _number("objective.law.duration", law["duration"], positive=True), "rule": rule,
            "samples": _sizing_samples(spec.get("samples", 201))}


def _sizing_samples(v) -> int:
    """``objective.samples``: a whole number, at least :data:`MIN_SIZING_SAMPLES` (with the reason)."""
    k = _whole("objective.samples", v, 2)
    if k < MIN_SIZING_SAMPLES:
        raise DesignError(too_few_samples("objective.samples", k))
    return k


def too_few_samples(field: str, k: int) -> str:
    """The one-line refusal of ``k < MIN_SIZING_SAMPLES`` samples of a sizing, with the reason."""
    return (f"{field}: {k} samples are fewer than the {MIN_SIZING_SAMPLES} motor sizing needs: the law check "
            "decides at its samples only, and too few miss the law's peaks (2 samples of a poly5 law see it at "
            "rest only)")


def study_from_mapping(data, base_dir=None) -> DesignStudy:
    """A validated :class:`DesignStudy` from the mapping of a study file (robot paths relative to
    ``base_dir``)."""
    from .._yaml import file_header

    robot = file_header(data, "study file", _TOP, FORMAT, base_dir, DesignError)
    fixed = data.get("set") or []
    if not isinstance(fixed, list) or not all(isinstance(s, str) and "=" in s for s in fixed):
        raise DesignError(f"set: expected a list of KEY=VALUE overrides, got {_show(fixed)}")
    vary = data.get("vary")
    if not isinstance(vary, dict) or not vary:
        raise DesignError(f"vary: expected a mapping of --set keys to {{min, max}}, got {_show(vary)}")
    vary_t = tuple(_bound(str(k), v) for k, v in vary.items())
    objective = _objective(data.get("objective"), base_dir)
    if objective["kind"] == "min-torque":
        sized = [k for k, _, _ in vary_t if k.split(".")[-1] == "torque_max"]
        if sized:
            raise DesignError(f"vary.{sized[0]}: min-torque sizes the torque limit itself; it cannot vary")
    opt = dict(_OPT)
    given = data.get("optimizer") or {}
    if not isinstance(given, dict) or set(given) - set(_OPT):
        raise DesignError(f"optimizer: expected a mapping of {', '.join(_OPT)}, got {_show(given)}")
    for k in ("maxiter", "popsize"):
        if k in given:
            opt[k] = _whole(f"optimizer.{k}", given[k], 1)
    if "seed" in given:  # numpy's legacy seeding (scipy's differential evolution) takes 32 bits
        opt["seed"] = _whole("optimizer.seed", given["seed"], 0, 2**32 - 1)
    if "tol" in given:
        opt["tol"] = _number("optimizer.tol", given["tol"], positive=True)
    model = data.get("model", "full")
    if model not in ("full", "simplified"):
        raise DesignError(f"model: expected 'full' or 'simplified', got {_show(model)}")
    solver = data.get("solver", "fast")
    if solver not in ("fast", "reference"):
        raise DesignError(f"solver: expected 'fast' or 'reference', got {_show(solver)}")
    study = DesignStudy(robot=robot, fixed=tuple(fixed), vary=vary_t, objective=objective, optimizer=opt,
                        model=model, solver=solver)
    nvar = len(study.bounds)
    if opt["popsize"] * nvar > MAX_POPULATION:
        raise DesignError(f"optimizer.popsize: {opt['popsize']} x {nvar} variables would be a population of "
                          f"{opt['popsize'] * nvar} designs, more than the {MAX_POPULATION} a generation may take "
                          "(drawing the trial designs grows with its square); lower optimizer.popsize")
    designs = (opt["maxiter"] + 1) * opt["popsize"] * nvar
    if designs > MAX_DESIGNS:
        raise DesignError(f"optimizer.popsize: {opt['popsize']} x {nvar} variables x {opt['maxiter'] + 1} generations "
                          f"(optimizer.maxiter {opt['maxiter']} + 1) would be {designs} designs, more than the "
                          f"{MAX_DESIGNS} a search may hold (memory bound 1 GB); lower optimizer.popsize or "
                          "optimizer.maxiter")
    _check_robot(study)
    return study


def _check_robot(study: DesignStudy) -> None:
    """The robot and its fixed overrides load, and every varied key is accepted at the box's centre."""
    from ..robot import RobotError
    from ..robot_file import load_robot

    centre = np.array([(a + b) / 2 for a, b in study.bounds])
    try:
        robot = load_robot(study.robot, list(study.fixed))
        load_robot(study.robot, list(study.fixed) + _overrides(study.parameters(centre)))
    except RobotError as exc:
        raise DesignError(f"robot: {exc}") from None
    obj = study.objective
    if obj["kind"] == "min-torque":
        from ..paths import PathError, check_path
        from ..trajectory import StraightPath, make_path_law

        for i, p in enumerate(obj["paths"]):
            if isinstance(p, tuple):
                if p[0].size != robot.d:
                    raise DesignError(f"objective.paths[{i}]: {p[0].size} coordinates for the {robot.d}-D robot")
            else:
                try:
                    check_path(robot, p)
                except PathError as exc:
                    raise DesignError(f"objective.paths[{i}]: {exc}") from None
            try:  # the law along the path (its duration's range), before any design runs it
                make_path_law(obj["law"], StraightPath(*p) if isinstance(p, tuple) else p, obj["duration"])
            except ValueError as exc:
                raise DesignError(f"objective.law.{exc} (along objective.paths[{i}])") from None
        from .._limits import ResultTooLarge

        try:  # each design's sizing (rtol 1e-4: evaluate_design) within the work bound
            check_sizing_work(obj["samples"], len(obj["paths"]), _DESIGN_RTOL, "objective.samples")
        except ResultTooLarge as exc:
            raise DesignError(str(exc)) from None
        return
    size = obj["min"].size
    if size != robot.d:
        raise DesignError(f"objective: {size} coordinates for the {robot.d}-D robot")
    from .._limits import ResultTooLarge, check_bytes, index_result_bytes

    npts = int(obj["points"]) ** size  # the grid and one direction's index at it, before either is made
    try:
        check_bytes("objective.region.points", f"{obj['points']} per axis ({npts} points of {robot.m} cables)",
                    index_result_bytes(npts, robot.m, size) + 8 * size * npts, "use fewer points")
    except ResultTooLarge as exc:
        raise DesignError(str(exc)) from None


def load_study(path) -> DesignStudy:
    """Read and validate a study file; :class:`DesignError` with one line on any mistake."""
    from .._yaml import load_yaml, read_text_file

    text = read_text_file(path, "study file", DesignError)
    data = load_yaml(text, f"study file: {path}", DesignError)
    return study_from_mapping(data, base_dir=Path(path).parent)


def _overrides(params: dict) -> list[str]:
    return [f"{k}={json.dumps(v)}" for k, v in params.items()]


# ------------------------------------------------------------------------------ evaluation
def _region_points(obj) -> np.ndarray:
    axes = [np.linspace(a, b, obj["points"]) if b > a else np.array([a]) for a, b in zip(obj["min"], obj["max"])]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes))


def evaluate_design(study: DesignStudy, x) -> dict:
    """One design: ``{'parameters', 'objective' (minimised), 'value', 'status'}``.

    ``value`` is the worst guaranteed acceleration [m/s^2] (``max-accel``) or the sized torque
    [N m] (``min-torque``); ``objective`` is ``-value`` or ``value``, :data:`PENALTY` when the
    design is invalid or has no value.
    """
    from ..robot import RobotError
    from ..robot_file import load_robot

    params = study.parameters(x)
    out = {"parameters": params, "objective": PENALTY, "value": None, "status": "ok"}
    try:
        robot = load_robot(study.robot, list(study.fixed) + _overrides(params))
    except RobotError as exc:
        out["status"] = f"invalid: {exc}"
        return out
    obj = study.objective
    if obj["kind"] == "max-accel":
        from ..indices import guaranteed_acceleration

        P = _region_points(obj)
        worst = math.inf
        for d in obj["directions"]:
            g = guaranteed_acceleration(robot, P, d, orientation=obj["orientation"], model=study.model,
                                        solver=study.solver)
            ok = np.isin(g.status, ("ok", "unbounded"))
            if not ok.all():
                out["status"] = f"index {g.status[~ok][0]}"
                return out
            worst = min(worst, float(np.min(g.accel_max)), float(np.min(-g.accel_min)))
        out.update(value=worst, objective=-worst)
        return out
    from ..trajectory import StraightPath

    paths = [StraightPath(*p) if isinstance(p, tuple) else p for p in obj["paths"]]
    sz = motor_sizing(robot, paths, obj["duration"], law=obj["law"], rule=obj["rule"], samples=obj["samples"],
                      model=study.model, solver=study.solver, rtol=_DESIGN_RTOL)
    if sz.status != "ok":
        out["status"] = f"law {sz.status}"
        return out
    out.update(value=sz.torque, objective=sz.torque)
    return out


def _evaluate(study, x):
    return evaluate_design(study, x)


class _Objective:
    """The scalar objective of a study (what the optimiser sees; the map evaluates the designs)."""

    def __init__(self, study):
        self.study = study

    def __call__(self, x):
        return evaluate_design(self.study, x)["objective"]


@dataclass(frozen=True)
class DesignResult:
    """The outcome of a design search.

    Attributes
    ----------
    parameters : dict
        The best design's ``--set`` values.
    objective : float
        Its objective (minimised); ``value`` the quantity (m/s^2 or N m), ``status`` its status.
    evaluations : int
        Designs evaluated (lines of the log).
    generations : int
    message : str
        How the search ended, in the study file's terms (:func:`_end_message`).
    optimizer_status : str
        ``'converged'`` (the standard deviation of the population's objectives at most
        ``optimizer.tol`` times the magnitude of their mean, scipy's criterion) or
        ``'maxiter'`` (stopped after ``optimizer.maxiter`` generations without converging; the best
        design found is still the one reported); ``'stopped'`` for any other end.
    elapsed : float
        Wall-clock time of the search [s], the start of the workers included (a Dask cluster this
        process connects to was started before); ``engine`` and ``cores`` where it ran,
        ``engine_note`` how the designs were cut into tasks and why (:attr:`cdpr.engine.Engine.note`).
    """

    parameters: dict
    objective: float
    value: float | None
    status: str
    evaluations: int
    generations: int
    message: str
    optimizer_status: str = "converged"
    elapsed: float = field(compare=False, default=float("nan"))
    engine: str = field(compare=False, default="serial")
    cores: int = field(compare=False, default=1)
    engine_note: str | None = field(compare=False, default=None)

    def to_dict(self) -> dict:
        return {"parameters": self.parameters, "objective": self.objective, "value": self.value,
                "status": self.status, "evaluations": self.evaluations, "generations": self.generations,
                "message": self.message, "optimizer_status": self.optimizer_status, "elapsed [s]": self.elapsed, "engine": self.engine, "cores": self.cores,
                "rate [designs/s/core]": self.evaluations / self.elapsed / self.cores if self.elapsed > 0 else None,
                "engine_note": self.engine_note}


def _end_message(res, opt) -> tuple[str, str]:
    """``(optimizer_status, message)`` of scipy's differential evolution result ``res``, in the
    study file's terms (``optimizer.maxiter``, ``optimizer.tol``) instead of scipy's text."""
    n = int(res.nit)
    if res.success:
        return "converged", (f"converged after {n} generation{'s' * (n != 1)} (the spread of the population's "
                             f"objectives within optimizer.tol = {opt['tol']:g} times their mean)")
    if n < opt["maxiter"]:  # not a case this module's call can reach (no callback, no maxfun)
        return "stopped", f"stopped after {n} generation{'s' * (n != 1)} without converging ({res.message})"
    return "maxiter", (f"stopped after {n} generation{'s' * (n != 1)} (optimizer.maxiter = {opt['maxiter']}) "
                       f"without converging to optimizer.tol = {opt['tol']:g}; the best design found is reported, "
                       "raise optimizer.maxiter to search further")


def run_design(study: DesignStudy, log=None, *, jobs: int = 1, scheduler: str | None = None,
               workers: int | None = None, batch: int | str = "auto", progress=None) -> DesignResult:
    """Search the study's box with differential evolution, the designs of each generation mapped on
    the engine; every evaluated design appended to ``log`` (a path or an open text file).

    Parameters
    ----------
    study : DesignStudy
    log : str, Path or file, optional
        The log of evaluated designs (JSON lines), written as each generation ends. A path is
        written as :class:`cdpr.files.GrowingFile`: an old file of that name (or the symbolic
        link of that name) is replaced only once the first generation is on disk, so a run that
        fails or is stopped before it leaves the old log untouched.
    jobs, scheduler, workers
        The engine (:class:`cdpr.engine.Engine`), started once for every generation.
    batch : int or 'auto'
        Designs per task; ``'auto'``: sized by the measured cost of the first designs, and the
        search run serially when the workers would not repay their start.
    progress : callable, optional
        ``progress(done, total)`` in designs after each generation (``total`` the largest number
        the optimiser may evaluate).

    Returns
    -------
    DesignResult
    """
    from scipy.optimize import differential_evolution

    from ..engine import Engine
    from ..files import GrowingFile
    from ..sweep import _jsonable

    opt = study.optimizer
    bounds = study.bounds
    total = (opt["maxiter"] + 1) * opt["popsize"] * len(bounds)
    own = log is not None and not hasattr(log, "write")
    # a log of ours replaces an old one only once the first generation is on disk (GrowingFile)
    fh = GrowingFile(log) if own else log
    seen = []
    try:
        if fh is not None:
            fh.write(json.dumps({"format": LOG_FORMAT}, separators=(",", ":")) + "\n")
        t0 = time.perf_counter()
        with Engine(jobs=jobs, scheduler=scheduler, workers=workers, batch=batch, unit="designs") as engine:

            def mapper(func, xs):  # scipy's ordered map: the designs of one generation
                xs = [np.asarray(x, float) for x in xs]
                recs = engine.map(_evaluate, xs, shared=study, total=total - len(seen))
                for rec in recs:
                    rec = {"evaluation": len(seen), **rec}
                    seen.append(rec)
                    if fh is not None:
                        fh.write(json.dumps(_jsonable(rec), separators=(",", ":")) + "\n")
                if fh is not None:
                    fh.flush()
                if progress is not None:
                    progress(min(len(seen), total), total)
                return [r["objective"] for r in recs]

            res = differential_evolution(_Objective(study), bounds, workers=mapper, updating="deferred",
                                         polish=False, maxiter=opt["maxiter"], popsize=opt["popsize"],
                                         seed=opt["seed"], tol=opt["tol"], init="latinhypercube")
            cores, kind, note = engine.cores, engine.used, engine.note
        if own:
            fh.flush()
    finally:
        if own and fh is not None:
            fh.close()
    best = min(seen, key=lambda r: r["objective"])  # greedy selection keeps it: res.fun == its objective
    ostatus, msg = _end_message(res, opt)
    return DesignResult(parameters=best["parameters"], objective=float(best["objective"]), value=best["value"],
                        status=best["status"], evaluations=len(seen), generations=int(res.nit),
                        message=msg, optimizer_status=ostatus,
                        elapsed=time.perf_counter() - t0, engine=kind, cores=cores, engine_note=note)
