"""The case study of thesis chapter 4, end to end: figures, data and a report from one call.

:func:`run_demo` computes, on the thesis's planar 4-cable robot (or any planar robot given):

1. the guaranteed-acceleration index along the straight path (1.5, 4) -> (4, 1) m on the full
   and on the simplified model (201 points), and their differences (figs 13-28);
2. the 1.54 s 5th-order polynomial law (fig. 29) and its check against the index under both
   readings of the speed ranges, ``'thesis'`` (the thesis's, figs 30-31) and ``'hull'`` (fig. 31
   b), and by the exact rule (the library's default, :func:`cdpr.law_check.check_law`), which
   gives the shortest duration compared with the time-optimal motion;
3. the motor torques by the thesis's inverse-dynamics method (fig. 32);
4. the forward simulation of those torques (our ``solve_ivp`` model replaces the Simulink
   diagram of fig. 33) and desired against obtained motion and tensions (figs 34-42);

and writes every figure as PNG and SVG (``fig13_accel_max_full.png``, ...), the data behind each
as CSV (headers with units), ``summary.json`` and a self-contained ``report.html``. Every file is
written whole (temporary name, then :func:`os.replace`); a non-empty output folder is refused
unless ``force``.
"""

from __future__ import annotations

import contextlib
import io
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from ..files import OutputExistsError, check_out_dir, write_bytes, write_csv, write_json, write_text
from .._repr import result_repr

__all__ = ["run_demo", "DemoResult", "OutputExistsError", "FIGURE_STEMS", "DEMO_START", "DEMO_END",
           "DEMO_DURATION", "DEMO_POINTS", "DEMO_SAMPLES"]

#: The thesis's path and law (sec. 4.4-4.5).
DEMO_START = (1.5, 4.0)
DEMO_END = (4.0, 1.0)
DEMO_DURATION = 1.54
#: Points of the index along the path, samples of the law check.
DEMO_POINTS = 201
DEMO_SAMPLES = 501
OPTIMAL_POINTS = 201  # grid of the time-optimal motion (beyond the thesis)
OPTIMAL_MARGIN = 1e-3  # the library default: limits tightened by 0.1 %
MAP_RESOLUTION = 80  # cells per side of the workspace map (beyond the thesis)
CURVE_POINTS = 201  # grid of the index and the time-optimal motion along the circle (at 101 points the
# motion between grid points leaves the tension limits on this curve: the margin covers 201)
SOFT_CABLE_STIFFNESS = 300.0  # N: EA of the soft cables the case-study law is run on (beyond the thesis)
#: Drive-train friction levels of the friction study (beyond the thesis): Coulomb f_c [N m], the
#: viscous coefficient in proportion, f_v = f_c / 50 [N m s/rad]; on the robot as given and with
#: motors four times weaker (where the torque limits bind and friction costs time).
FRICTION_LEVELS = (0.0, 0.005, 0.01, 0.02)
FRICTION_VISCOUS_RATIO = 1.0 / 50.0
FRICTION_WEAK_MOTORS = 0.25
FRICTION_POINTS = 41  # grid of the index, law check and time-optimal motion of the study (at most)
THESIS_REVERSALS = {"1": 1.75, "3": 2.4}  # m, sec. 4.4: where the thesis sees cables change configuration


def _figure_stems():
    from ._figures import FIGURES

    return tuple(f.stem for f in FIGURES)


def __getattr__(name):  # FIGURE_STEMS without loading matplotlib-facing code at import
    if name == "FIGURE_STEMS":
        return _figure_stems()
    raise AttributeError(name)


@dataclass
class DemoResult:
    """What :func:`run_demo` wrote and found.

    Attributes
    ----------
    out_dir : Path
    files : list of str
        Names of the files written, relative to ``out_dir``.
    summary : dict
        The content of ``summary.json``.
    elapsed : float
        Wall-clock time of the whole run [s].
    """

    __repr__ = result_repr  # shapes, status counts and key numbers, not whole arrays

    out_dir: Path
    files: list = field(default_factory=list)
    summary: dict = field(default_factory=dict)
    elapsed: float = 0.0


class _Progress:
    def __init__(self, callback, total):
        self.callback, self.total, self.done = callback, total, 0
        self.t0 = time.perf_counter()
        self.timings = {}
        self._current = None
        self._started = None

    def step(self, message):
        now = time.perf_counter()
        if self._current is not None:
            self.timings[self._current] = now - self._started
            self.done += 1
        self._current, self._started = message, now
        if self.callback is not None:
            self.callback(self.done, self.total, message)

    def finish(self):
        now = time.perf_counter()
        if self._current is not None:
            self.timings[self._current] = now - self._started
            self.done += 1
        self._current = None
        if self.callback is not None:
            self.callback(self.total, self.total, "done")
        return now - self.t0


def run_demo(out_dir="cdpr-demo", robot=None, force: bool = False, progress=None, solver: str | None = None,
             *, points: int = DEMO_POINTS, samples: int = DEMO_SAMPLES) -> DemoResult:
    """Reproduce the thesis's chapter 4 as figures, data and a report.

    Parameters
    ----------
    out_dir : str or Path
        Output folder, created if needed. An existing non-empty folder is refused unless
        ``force`` (files of the same names are then replaced, others left alone).
    robot : Robot, optional
        A planar robot whose frame contains the path; the embedded thesis robot by default.
    force : bool
    progress : callable, optional
        ``progress(done, total, message)`` before each step and once at the end
        (``done == total``, message ``'done'``).
    solver : {'reference', 'fast'}, optional
        LP backend (the library default when omitted).
    points : int
        Points of the index along the path.
    samples : int
        Samples in time of the law check.

    Returns
    -------
    DemoResult

    Raises
    ------
    OutputExistsError
        The folder exists and is not empty, and ``force`` is false; nothing is written.
    OSError
        A file cannot be written (a full disk): when the run made the folder, the folder and
        whatever was written in it are removed; in an existing folder the files written so far
        stay (each whole).
    ValueError
        The robot is not planar, or the path leaves its frame.
    """
    out = check_out_dir(out_dir, force)
    from ..robot_file import default_robot

    robot = default_robot() if robot is None else robot
    if robot.d != 2:
        raise ValueError(f"robot: the chapter-4 case study is planar; {robot.name!r} moves in {robot.d} dimensions")
    start, end = np.array(DEMO_START), np.array(DEMO_END)
    from ..kinematics import positions_in_frame

    for label, p in (("start", start), ("end", end)):
        if not positions_in_frame(robot, p)[0]:
            raise ValueError(f"robot: the case-study path {label} {p.tolist()} m lies outside the frame "
                             f"{robot.frame_min.tolist()}..{robot.frame_max.tolist()} m")

    from ._figures import FIGURES

    n_compute = 14
    prog = _Progress(progress, n_compute + len(FIGURES) + 3)
    ctx = _compute(robot, start, end, points, samples, solver, prog)
    written: list[str] = []
    created = []  # the folders this run makes (deepest first): removed again if writing fails
    probe = out
    while not probe.exists() and probe.parent != probe:
        created.append(probe)
        probe = probe.parent
    try:
        return _write_all(out, ctx, prog, solver, written)
    except BaseException:
        if created:  # a folder of ours: nothing of a failed run is left in it
            for name in written:
                (out / name).unlink(missing_ok=True)
            for folder in created:
                try:
                    folder.rmdir()
                except OSError:
                    break
        raise


def _write_all(out, ctx, prog, solver, written) -> DemoResult:
    """Write the demo's files into ``out``, each name appended to ``written`` once it is written."""
    from ._figures import FIGURES

    import matplotlib
    from matplotlib.figure import Figure

    from ..plotting import STYLE

    figures_meta = []
    png_b64 = {}
    for spec, images in zip(FIGURES, _render_all(ctx, prog)):
        for fmt, data in images.items():
            write_bytes(out / f"{spec.stem}.{fmt}", data)
            written.append(f"{spec.stem}.{fmt}")
        png_b64[spec.stem] = images["png"]
        headers, cols = spec.data(ctx)
        # the header is the first line (no comment line: plain CSV readers take line 1 as the header);
        # the caption is in summary.json
        write_csv(out / f"{spec.stem}.csv", headers, cols)
        written.append(f"{spec.stem}.csv")
        figures_meta.append({"stem": spec.stem, "thesis_figure": spec.thesis, "caption": spec.caption,
                             "files": [f"{spec.stem}.png", f"{spec.stem}.svg", f"{spec.stem}.csv"]})

    prog.step("index tables (CSV)")
    for model in ("full", "simplified"):
        name = f"index_{model}.csv"
        h, c = _index_table(ctx.index[model])
        write_csv(out / name, h, c)
        written.append(name)

    prog.step("summary.json")
    summary = _summary(ctx, figures_meta, prog.timings, solver)
    summary["files"] = sorted(written + ["summary.json", "report.html"])
    write_json(out / "summary.json", summary)
    written.append("summary.json")

    prog.step("report.html")
    from ..files import jsonable
    from ._report import render_report

    html = render_report(jsonable(summary, keep_nonfinite=True), figures_meta, png_b64)
    write_text(out / "report.html", html)
    written.append("report.html")
    elapsed = prog.finish()
    summary["timings"]["total"] = elapsed
    # the summary on disk is rewritten with the total time (whole file again)
    write_json(out / "summary.json", summary)
    return DemoResult(out_dir=out, files=sorted(written), summary=summary, elapsed=elapsed)


#: Processes drawing the figures: None for one per core (where the platform forks), 1 to draw them
#: in this process (the benchmark's serial reference; the files are the same either way).
FIGURE_WORKERS = None

# The computed context the figure workers draw from: set before forking, inherited by the workers
# (copy-on-write), so nothing large is pickled.
_RENDER_CTX = None


def _render_one(i: int) -> dict:
    """PNG and SVG bytes of figure ``i`` of FIGURES (runs in a worker or in-process)."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.image import imsave

    from ..plotting import STYLE
    from ._figures import FIGURES

    spec = FIGURES[i]
    # constrained layout already fits everything inside the figure: no second, 'tight' pass;
    # a fixed salt makes the SVG ids, hence the files, the same from run to run; the figure's own
    # colours in both files (what savefig's 'auto' gives), whatever a matplotlibrc says
    rc = {**STYLE, "savefig.bbox": "standard", "svg.hashsalt": "cdpr-demo", "savefig.facecolor": "auto",
          "savefig.edgecolor": "auto", "savefig.transparent": False}
    with matplotlib.rc_context(rc):
        fig = Figure(figsize=spec.size, layout="constrained")
        spec.draw(_RENDER_CTX, fig)
        # Drawn once, laid out once: one Agg draw at the PNG's resolution runs the constrained layout
        # and rasterises, the PNG is that raster (what savefig writes, byte for byte), and the SVG is
        # drawn on the layout it left. savefig would lay the figure out before each file, on a
        # pass of its own (two layouts and four draws per figure instead of one and two).
        canvas = FigureCanvasAgg(fig)
        screen_dpi = fig.dpi
        fig.dpi = matplotlib.rcParams["savefig.dpi"]
        canvas.draw()
        buf = io.BytesIO()
        imsave(buf, canvas.buffer_rgba(), format="png", origin="upper", dpi=fig.dpi, metadata=_metadata("png"))
        images = {"png": buf.getvalue()}
        fig.dpi = screen_dpi
    # the layout is fixed from here: no engine (the style's rc would bring constrained layout back)
    with matplotlib.rc_context({**rc, "figure.constrained_layout.use": False, "figure.autolayout": False}):
        fig.set_layout_engine(None)
        buf = io.BytesIO()
        fig.savefig(buf, format="svg", metadata=_metadata("svg"))
        images["svg"] = buf.getvalue()
    return images


def _render_late(i: int, fields: dict) -> dict:
    """Figure ``i`` in a worker forked before the results it draws on (``fields``) were computed."""
    vars(_RENDER_CTX).update(fields)
    return _render_one(i)


# The figure jobs _compute started, collected by _render_all.
_JOBS = None


class _FigureJobs:
    """The figures drawn while the computation goes on, where the platform forks.

    Drawing is matplotlib's text layout and rasterising, one core's worth per figure, so where the
    platform forks the figures are drawn by a pool of forked workers (one per core). The pool is
    forked as soon as the results most figures draw on are there (:meth:`start`, called by
    :func:`_compute` before the circle, the soft cables and the friction study), so those figures
    are drawn while the main process computes the rest; the few drawn on the rest
    (``FigureSpec.late``) get it with their job (:meth:`images`). Serially, after the computation,
    where there is no fork or one worker. The bytes are the same either way; writing stays in
    this process.
    """

    def __init__(self, prog):
        import multiprocessing
        import os

        from ._figures import FIGURES

        self.figures, self.prog = FIGURES, prog
        workers = min(FIGURE_WORKERS or os.cpu_count() or 1, len(FIGURES))
        self.workers = workers if "fork" in multiprocessing.get_all_start_methods() else 1
        self.pool, self.pending = None, {}
        self._stack = contextlib.ExitStack()
        self._stack.enter_context(_shared_math_text_parses())  # entered before forking: the workers inherit it

    def close(self):
        """The pool's workers ended, matplotlib's parser as it was."""
        global _RENDER_CTX
        _RENDER_CTX = None
        self._stack.close()

    def start(self, ctx):
        """``ctx`` holds what every figure but the late ones draws on: fork the workers, queue those."""
        global _RENDER_CTX
        if self.workers < 2:
            return self
        import multiprocessing

        import matplotlib.backends.backend_agg  # noqa: F401  loaded once, before forking
        import matplotlib.backends.backend_svg  # noqa: F401
        import matplotlib.figure  # noqa: F401

        _RENDER_CTX = ctx  # inherited by the workers (copy-on-write): nothing large is pickled
        self.pool = self._stack.enter_context(multiprocessing.get_context("fork").Pool(self.workers))
        for i, spec in enumerate(self.figures):
            if not spec.late:
                self.pending[i] = self.pool.apply_async(_render_one, (i,))
        return self

    def images(self, ctx) -> list[dict]:
        """The images of every figure, ``ctx`` complete: the late figures queued with their results."""
        global _RENDER_CTX
        if self.pool is not None:
            for i, spec in enumerate(self.figures):
                if spec.late:
                    self.pending[i] = self.pool.apply_async(_render_late, (i, {k: getattr(ctx, k) for k in spec.late}))
        _RENDER_CTX = ctx
        out = []
        for i, spec in enumerate(self.figures):
            self.prog.step(f"figure {spec.stem}")
            out.append(self.pending[i].get() if i in self.pending else _render_one(i))
        return out


def _render_all(ctx, prog) -> list[dict]:
    """Every figure's images, in FIGURES order: those the pool :func:`_compute` started has drawn
    meanwhile, the rest drawn now (see :class:`_FigureJobs`)."""
    global _JOBS
    jobs, _JOBS = _JOBS, None
    if jobs is None:
        jobs = _FigureJobs(prog)
    try:
        return jobs.images(ctx)
    finally:
        jobs.close()


@contextlib.contextmanager
def _shared_math_text_parses():
    """While the demo draws, one math-text parse cache for all of matplotlib's parsers.

    Matplotlib caches each parsed label (``'$a_{max}$ [m/s$^2$]'``, ...) per parser object, and
    every renderer makes its own parser: every saved file (its layout pass and its drawing) parses
    every label again, nearly a fifth of the drawing time. A parse depends only on the parser's
    output type (raster or vector) and the cache's key, so the calls are routed to one parser per
    type, through matplotlib's own cache: the same parses, the same bytes. Left as it is on a
    matplotlib without that private cache.
    """
    from matplotlib import mathtext

    cached = mathtext.MathTextParser.__dict__.get("_parse_cached")
    if cached is None or not hasattr(cached, "cache_info"):
        yield
        return
    one = {}

    def _parse_cached(self, *args):
        return cached(one.setdefault((type(self), getattr(self, "_output_type", None)), self), *args)

    mathtext.MathTextParser._parse_cached = _parse_cached
    try:
        yield
    finally:
        mathtext.MathTextParser._parse_cached = cached


def _metadata(fmt):
    # no dates in the files: the same inputs give the same bytes
    if fmt == "png":
        return {"Software": None}
    if fmt == "svg":
        return {"Date": None, "Creator": None}
    return None


# ------------------------------------------------------------------------------ computation
def _compute(robot, start, end, points, samples, solver, prog):
    from ..indices import guaranteed_acceleration, index_along_path, max_force
    from ..law_check import check_law
    from ..simulation import verify_law
    from ..time_optimal import time_optimal_motion
    from ..trajectory import StraightPath, make_law
    from ..workspace import workspace_map

    path = StraightPath(start, end)
    law = make_law("poly5", duration=DEMO_DURATION, length=path.length)
    index = {}
    for model in ("full", "simplified"):
        prog.step(f"index along the path, {model} model ({points} points)")
        index[model] = index_along_path(robot, start, end, points, model=model, solver=solver)
    check = {}
    for rule in ("hull", "thesis", "exact"):  # the thesis's figures by its rules; the exact rule beyond them
        prog.step(f"law check, {rule} rule ({samples} samples)")
        check[rule] = check_law(robot, path, law, samples=samples, rule=rule, solver=solver,
                                index=check["hull"].index if rule != "hull" else None)
    prog.step("inverse dynamics (thesis method) and forward simulation")
    verification = verify_law(robot, path, law, method="thesis", solver=solver)
    prog.step("max-force index (sec. 3.2) for comparison")
    full = index["full"]
    mf = max_force(robot, full.positions, path.direction, torque_limits=True, solver=solver)
    prog.step("where the active limits change along the path")
    changes = _active_set_changes(robot, full, path.direction, solver, guaranteed_acceleration)
    # beyond the thesis: the fastest motion along the path, and the index over the whole frame
    prog.step(f"time-optimal motion along the path ({OPTIMAL_POINTS} points)")
    optimal = time_optimal_motion(robot, path, points=OPTIMAL_POINTS, solver=solver, margin=OPTIMAL_MARGIN)
    prog.step(f"workspace map of the index in the path's direction ({MAP_RESOLUTION} x {MAP_RESOLUTION})")
    wmap = workspace_map(robot, path.direction, resolution=MAP_RESOLUTION, solver=solver)
    ctx = SimpleNamespace(robot=robot, path=path, law=law, index=index, check=check, verification=verification,
                          max_force=mf, changes=changes, law_time=np.linspace(0.0, law.duration, 401),
                          optimal=optimal, map=wmap, soft_stiffness=SOFT_CABLE_STIFFNESS)
    global _JOBS
    jobs = _FigureJobs(prog).start(ctx)  # all but the figures drawn on what follows are drawn from here on
    try:
        ctx.curve, ctx.soft, ctx.friction = _late_results(robot, path, law, points, solver, prog)
    except BaseException:
        jobs.close()
        raise
    _JOBS = jobs  # collected by _render_all
    return ctx


def _late_results(robot, path, law, points, solver, prog):
    """The circle, the soft cables and the friction study: computed while the pool draws."""
    curve = _curved(robot, solver, prog)
    prog.step(f"the case-study law on soft cables (EA {SOFT_CABLE_STIFFNESS:g} N), the rigid model's torques")
    from ..elastic import verify_law_elastic

    try:
        soft = verify_law_elastic(robot.replace(cable_stiffness=np.full(robot.m, SOFT_CABLE_STIFFNESS)), path, law,
                                  solver=solver, rtol=1e-8, atol=1e-10, samples=801)
    except ValueError as exc:  # the rigid model has no torques for the law on this robot: nothing to run
        soft = str(exc)
    prog.step("drive-train friction: index, shortest durations, time-optimal motion at four levels")
    friction = friction_study(robot, path, law, points=min(points, FRICTION_POINTS), solver=solver)
    return curve, soft, friction


def friction_study(robot, path, law, points: int = FRICTION_POINTS, solver=None,
                   levels=FRICTION_LEVELS) -> list[dict]:
    """What drive-train friction does to the case study: per level and torque limit, the index's
    smallest ``a_max`` and speed ranges (at the law's samples), the law's shortest duration by the hull and the exact
    rule, and the time-optimal duration (with its passes).

    Returns one dict per row (``torque_max [N m]``, ``f_c [N m]``, ``f_v [N m s/rad]``, ...).
    """
    from ..law_check import check_law
    from ..time_optimal import time_optimal_motion

    rows = []
    for scale in (1.0, FRICTION_WEAK_MOTORS):
        for fc in levels:
            if scale == 1.0 and 0.0 < fc < max(levels):
                continue  # the motors as given: no friction and the largest level only
            fv = fc * FRICTION_VISCOUS_RATIO
            r = robot.replace(torque_max=robot.torque_max * scale, friction_coulomb=np.full(robot.m, fc),
                              friction_viscous=np.full(robot.m, fv))
            hull = check_law(r, path, law, samples=points, rule="hull", solver=solver)
            idx = hull.index  # the index at the law's samples
            exact = check_law(r, path, law, samples=points, rule="exact", solver=solver, index=idx)
            opt = time_optimal_motion(r, path, points=points, solver=solver)
            rows.append({
                "torque_max [N m]": float(np.max(r.torque_max)), "f_c [N m]": fc, "f_v [N m s/rad]": fv,
                "min a_max [m/s^2]": float(np.nanmin(idx.accel_max)),
                "min v_max,acc [m/s]": float(np.nanmin(idx.speed_max_accel)),
                "min v_max,dec [m/s]": float(np.nanmin(idx.speed_max_decel)),
                "poly5 shortest, hull [s]": hull.min_duration, "poly5 shortest, exact [s]": exact.min_duration,
                "time-optimal [s]": opt.duration, "passes [-]": int(opt.iterations),
            })
    return rows


def circle_path(robot):
    """A full circle about the frame's centre, radius 0.3 of the frame's smaller side, counter-clockwise."""
    from ..paths import Arc

    centre = 0.5 * (robot.frame_min + robot.frame_max)
    radius = 0.3 * float(np.min(robot.frame_max - robot.frame_min))
    return Arc(center=centre, radius=radius, start_angle=0.0, end_angle=2 * np.pi)


def _curved(robot, solver, prog):
    """Beyond the thesis: the index and the time-optimal motion along a circle, and the forward
    simulation of the time-optimal motion's torques."""
    from ..indices import index_along_path
    from ..simulation import verify_law
    from ..time_optimal import time_optimal_motion

    circle = circle_path(robot)
    prog.step(f"index along a circle ({CURVE_POINTS} points)")
    index = index_along_path(robot, circle, points=CURVE_POINTS, solver=solver)
    prog.step(f"time-optimal motion along the circle ({CURVE_POINTS} points)")
    optimal = time_optimal_motion(robot, circle, points=CURVE_POINTS, solver=solver, margin=OPTIMAL_MARGIN)
    verification = None
    if optimal.ok:
        prog.step("forward simulation of the circle's time-optimal torques")
        verification = verify_law(robot, circle, optimal.law(), solver=solver, torque_input="feedforward",
                                  rtol=1e-10, atol=1e-12)
    return SimpleNamespace(path=circle, index=index, optimal=optimal, verification=verification)


def _active_key(opt, i, names):
    return tuple(opt.active_names(i, names))


def _active_set_changes(robot, res, direction, solver, ga, iterations: int = 12):
    """Positions where the active limits of a_max, a_min or their speed ranges change.

    Found between neighbouring grid points and refined by bisection, all brackets at once (one
    index evaluation per iteration).
    """
    names = robot.cable_names
    fams = ("accel", "decel", "accel_speed", "decel_speed")
    label = {"accel": "a_max", "decel": "a_min", "accel_speed": "v_max of a_max", "decel_speed": "v_max of a_min"}
    brackets = []  # (family, lo, hi, key before, key after)
    for fam in fams:
        opt = getattr(res, fam)
        keys = [_active_key(opt, i, names) for i in range(len(res.s))]
        for i in range(1, len(keys)):
            if keys[i] != keys[i - 1]:
                brackets.append([fam, res.s[i - 1], res.s[i], keys[i - 1], keys[i]])
    if brackets:
        for _ in range(iterations):
            mids = np.array([0.5 * (b[1] + b[2]) for b in brackets])
            r = ga(robot, res.positions[0] + np.outer(mids, res.direction), direction, solver=solver, s=mids)
            for j, b in enumerate(brackets):
                if _active_key(getattr(r, b[0]), j, names) == b[3]:
                    b[1] = mids[j]
                else:
                    b[2] = mids[j]
    step = float(res.s[1] - res.s[0]) if len(res.s) > 1 else 0.0
    out = []
    for fam, lo, hi, before, after in brackets:
        s = 0.5 * (lo + hi)
        p = res.positions[0] + s * res.direction
        out.append({"quantity": label[fam], "s": float(s), "position": p.tolist(),
                    "before": list(before), "after": list(after), "resolution [m]": step / 2 ** (iterations + 1),
                    "aligned_cables": _aligned_cables(robot, p)})
    return sorted(out, key=lambda e: (e["s"], e["quantity"]))


def _aligned_cables(robot, p, tol: float = 1e-4):
    """Pairs of cables pulling in opposite directions at ``p`` (the platform on the segment
    between their anchors, ``u_i = -u_j``): there the two can trade tension freely."""
    U = robot.anchors - p - robot.attachments
    U = U / np.linalg.norm(U, axis=1, keepdims=True)
    names = robot.cable_names
    return [[names[i], names[j]] for i in range(robot.m) for j in range(i + 1, robot.m)
            if np.linalg.norm(U[i] + U[j]) < tol]


def _index_table(res):
    names = res.robot.cable_names
    h = ["s [m]", "x [m]", "y [m]", "status", "a_max [m/s^2]", "v_max_accel [m/s]", "a_min [m/s^2]",
         "v_max_decel [m/s]"]
    c = [res.s, res.positions[:, 0], res.positions[:, 1], res.status, res.accel_max, res.speed_max_accel,
         res.accel_min, res.speed_max_decel]
    for fam, tag in (("accel", "accel"), ("decel", "decel")):
        opt = getattr(res, fam)
        h += [f"tension_{n}_{tag} [N]" for n in names] + [f"torque_{n}_{tag} [N m]" for n in names]
        c += [opt.tension[:, i] for i in range(len(names))] + [opt.torque[:, i] for i in range(len(names))]
    return h, c


# ------------------------------------------------------------------------------ summary
def _at(res_s, values, fn):
    v = np.asarray(values, float)
    ok = np.isfinite(v)
    if not ok.any():
        return {"value": float("nan"), "s": float("nan")}
    idx = np.flatnonzero(ok)
    k = idx[fn(v[ok])]
    return {"value": float(v[k]), "s": float(res_s[k])}


def _index_stats(res):
    return {
        "points": int(len(res.s)),
        "status_counts": {str(k): int(n) for k, n in zip(*np.unique(res.status, return_counts=True))},
        "accel_max": {"largest": _at(res.s, res.accel_max, np.argmax), "smallest": _at(res.s, res.accel_max, np.argmin)},
        "accel_min": {"most_negative": _at(res.s, res.accel_min, np.argmin),
                      "least_negative": _at(res.s, res.accel_min, np.argmax)},
        "speed_max_accel": {"smallest": _at(res.s, res.speed_max_accel, np.argmin),
                            "largest": _at(res.s, res.speed_max_accel, np.argmax)},
        "speed_max_decel": {"smallest": _at(res.s, res.speed_max_decel, np.argmin),
                            "largest": _at(res.s, res.speed_max_decel, np.argmax)},
    }


def _maxabs(x):
    x = np.asarray(x, float)
    return float(np.nanmax(np.abs(x))) if np.any(np.isfinite(x)) else float("nan")


def _summary(ctx, figures_meta, timings, solver):
    from .. import __version__
    from ..indices.guaranteed import ACTIVE_TORQUE_MAX, ACTIVE_TORQUE_MIN
    from ..plotting import cable_reversals

    robot, path, law = ctx.robot, ctx.path, ctx.law
    full, simp = ctx.index["full"], ctx.index["simplified"]
    v = ctx.verification
    names = list(robot.cable_names)
    with np.errstate(invalid="ignore"):
        diffs = {
            "accel_max": _maxabs(full.accel_max - simp.accel_max),
            "accel_min": _maxabs(full.accel_min - simp.accel_min),
            "speed_max_accel": _maxabs(full.speed_max_accel - simp.speed_max_accel),
            "speed_max_decel": _maxabs(full.speed_max_decel - simp.speed_max_decel),
            "tension_accel": _maxabs(full.accel.tension - simp.accel.tension),
            "tension_decel": _maxabs(full.decel.tension - simp.decel.tension),
        }
    checks = {}
    for rule, ch in ctx.check.items():
        checks[rule] = {"feasible": bool(ch.feasible), "min_duration": float(ch.min_duration),
                        "margins": ch.margins, "first_violation": ch.first_violation, "samples": int(len(ch.time))}
    torque = np.asarray(v.torque, float)
    k_peak = np.unravel_index(int(np.nanargmax(np.abs(torque))), torque.shape)
    torque_bits = ACTIVE_TORQUE_MIN | ACTIVE_TORQUE_MAX
    at_rest_torque = bool(np.any(full.accel.active & torque_bits) or np.any(full.decel.active & torque_bits))
    speed_by_torque = {
        "accel": float(np.mean(np.any(full.accel_speed.active & torque_bits, axis=1))),
        "decel": float(np.mean(np.any(full.decel_speed.active & torque_bits, axis=1))),
    }
    mf = ctx.max_force
    hull = ctx.check["hull"]
    derived_mass = robot.mass * (DEMO_DURATION / hull.min_duration) ** 2 if np.isfinite(hull.min_duration) else None
    thesis = _thesis_geometry(robot)
    reversals = cable_reversals(robot, path.start, path.direction, path.length)
    for r in reversals:
        r["thesis_s"] = THESIS_REVERSALS.get(r["cable"]) if thesis else None
    return {
        "title": "cdpr demo: thesis chapter 4 case study",
        "thesis_geometry": thesis,
        "cdpr_version": __version__,
        "python": platform.python_version(),
        "solver": solver or "library default",
        "robot": {
            "name": robot.name, "motion": robot.motion, "cables": names, "mass [kg]": robot.mass,
            "anchors [m]": robot.anchors, "drum_radius [m]": robot.drum_radius,
            "drum_inertia [kg m^2]": robot.drum_inertia, "tension_min [N]": robot.tension_min,
            "tension_max [N]": robot.tension_max, "torque_max [N m]": robot.torque_max,
            "gravity [m/s^2]": robot.gravity, "frame [m]": [robot.frame_min, robot.frame_max],
        },
        "path": {"start [m]": path.start, "end [m]": path.end, "length [m]": path.length,
                 "angle [rad]": float(np.arctan2(path.direction[1], path.direction[0]))},
        "law": {"name": law.name, "duration [s]": law.duration, "length [m]": law.length,
                "peak_speed [m/s]": law.peak_speed, "peak_accel [m/s^2]": law.peak_accel},
        "index": {"full": _index_stats(full), "simplified": _index_stats(simp)},
        "full_minus_simplified_max_abs": diffs,
        "law_check": checks,
        "torques": {
            "max_abs [N m]": float(np.nanmax(np.abs(torque))), "cable": names[k_peak[1]],
            "time [s]": float(v.time[k_peak[0]]),
            "fraction_of_torque_max": float(np.nanmax(np.abs(torque) / robot.torque_max)),
            "per_cable_max_abs [N m]": {n: float(np.nanmax(np.abs(torque[:, i]))) for i, n in enumerate(names)},
        },
        "verification": {
            "status": v.status, "message": v.message, "samples": int(len(v.time)),
            "max_position_error [m]": v.max_position_error, "max_speed_error [m/s]": v.max_speed_error,
            "max_accel_error [m/s^2]": v.max_accel_error, "max_tension_error [N]": v.max_tension_error,
            "min_tension [N]": v.min_tension, "max_tension [N]": v.max_tension, "events": v.events,
            "torque_input": v.torque_input,
        },
        "observations": {
            "cable_reversals": reversals,
            "active_set_changes": ctx.changes,
            "torque_limits_active_at_rest": at_rest_torque,
            "max_force_index_max_abs_difference [m/s^2]": _maxabs(full.accel_max - mf.acceleration),
            "speed_range_limited_by_torque_fraction": speed_by_torque,
            "mass_for_min_duration_1.54s [kg]": derived_mass,
        },
        "checks": {"reduced_mass_derivative": _dm_rid_check(robot, path)},
        "beyond_thesis": _beyond(ctx),
        "figures": figures_meta,
        "figure_33": "not reproduced: it is the Simulink block diagram of the thesis's forward model, which "
                     "cdpr.simulation (scipy solve_ivp on the full model) replaces",
        "timings": dict(timings),
    }


def _beyond(ctx) -> dict:
    """Key numbers of the two results the thesis does not have."""
    o, w = ctx.optimal, ctx.map
    amax = w.grid("accel_max")
    return {
        "time_optimal": {
            "status": o.status, "duration [s]": o.duration, "points": int(o.s.size), "margin": OPTIMAL_MARGIN,
            "peak_speed [m/s]": float(np.nanmax(o.speed)),
            "accel_range [m/s^2]": [float(np.nanmin(o.accel)), float(np.nanmax(o.accel))],
            "poly5_min_duration [s]": float(ctx.check["exact"].min_duration),
            "poly5_rule": ctx.check["exact"].rule,
        },
        "workspace_map": {
            "resolution": [int(w.x.size), int(w.y.size)], "direction": w.direction,
            "share_valid": float(np.mean(w.valid)),
            "accel_max_range [m/s^2]": [float(np.nanmin(amax)), float(np.nanmax(amax))],
            "share_accel_max_at_least_2 [-]": w.share_at_least("accel_max", 2.0),
        },
        "circle": _circle_summary(ctx.curve),
        "friction": ctx.friction,
        "soft_cables": {"cable_stiffness [N]": SOFT_CABLE_STIFFNESS, "status": ctx.soft} if isinstance(ctx.soft, str) else {
            "cable_stiffness [N]": SOFT_CABLE_STIFFNESS, "status": "ok",
            "max_position_error [m]": ctx.soft.max_position_error,
            "max_tension [N]": float(ctx.soft.simulation.tensions.max()),
            "slack": bool(ctx.soft.simulation.slack.any()),
            "simulated_frequency [Hz]": ctx.soft.simulated_frequency,
            "predicted_frequency [Hz]": ctx.soft.predicted_frequency,
        },
    }


def _circle_summary(curve) -> dict:
    idx, o, v = curve.index, curve.optimal, curve.verification
    ok = idx.status == "ok"
    out = {
        "center [m]": curve.path.center, "radius [m]": curve.path.radius, "length [m]": curve.path.length,
        "accel_max_range [m/s^2]": [float(np.nanmin(idx.accel_max[ok])), float(np.nanmax(idx.accel_max[ok]))],
        "share_zero_speed_range [-]": float(np.mean(idx.speed_max_accel[ok] <= 1e-9)),
        "time_optimal_status": o.status, "time_optimal_duration [s]": o.duration,
    }
    if v is not None:
        out.update({"simulation_status": v.status, "simulation_max_position_error [m]": v.max_position_error,
                    "simulation_tensions [N]": [v.min_tension, v.max_tension]})
    return out


def _thesis_geometry(robot) -> bool:
    """The thesis's robot up to the platform mass: only then compare with the thesis's numbers."""
    from ..robot_file import default_robot

    ref = default_robot()
    same = robot.m == ref.m and robot.d == ref.d and not robot.is_rigid
    for attr in ("anchors", "drum_radius", "drum_inertia", "tension_min", "tension_max", "torque_max", "gravity"):
        same = same and np.array_equal(getattr(robot, attr), getattr(ref, attr))
    return bool(same and tuple(robot.cable_names) == tuple(ref.cable_names))


def _dm_rid_check(robot, path, at=(0.0, 0.25, 0.5, 0.75, 1.0)):
    """dm_rid/dx_d three ways at a few points: cdpr's line model, a central finite difference of
    m_rid, and the formula printed in thesis sec. 4.3 (wrong, see docs/corrections.md)."""
    from ..indices import line_model

    d = path.direction
    s = np.asarray(at) * path.length
    P = path.position(s)
    lm = line_model(robot, P, d)
    h = 1e-6
    fd = (line_model(robot, P + h * d, d).reduced_mass - line_model(robot, P - h * d, d).reduced_mass) / (2 * h)
    U = robot.anchors[None, :, :] - P[:, None, :]
    U = U / np.linalg.norm(U, axis=2, keepdims=True)
    theta = np.arctan2(-U[..., 1], -U[..., 0])  # thesis: angle of z_i, from the anchor to the platform
    eps = float(np.arctan2(d[1], d[0]))
    k = -np.cos(theta - eps) / robot.drum_radius  # eq. 54
    printed = -2.0 * np.sum(robot.drum_inertia / robot.drum_radius * np.sin(theta - eps) ** 2 * k**2, axis=1)
    return [{"s": float(s[i]), "library": float(lm.reduced_mass_derivative[i]), "finite_difference": float(fd[i]),
             "printed_formula": float(printed[i])} for i in range(len(s))]
