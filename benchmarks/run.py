"""Benchmarks of the fast LP backend against two anchors, all measured in one run.

Run from the repository root::

    .venv/bin/python benchmarks/run.py            # everything (several minutes, mostly the anchors)
    .venv/bin/python benchmarks/run.py --quick    # smaller anchor samples, a 200-point path

The two anchors solve the same LPs with the same solver, HiGHS's dual simplex:

* ``linprog``: the naive use, one :func:`scipy.optimize.linprog` call per LP (the library's
  ``'reference'`` backend, :mod:`cdpr.solvers.reference`);
* ``HiGHS reused``: HiGHS used well, through ``highspy`` with one model per LP size reused from
  LP to LP, only its data changed, warm-started (:mod:`cdpr.solvers.highs`; needs ``highspy``,
  the ``test`` extra).

Prints the machine, then: raw LP throughput on the LPs the index builds; the index along a
1000-point path on the embedded robot, and along a 1000-point circle against the straight
path; tension distribution over 10^4 poses (the embedded robot,
and the spatial 8-cable example for a 6-dof platform); a 100 x 100 grid of the index in one
direction; the time-optimal motion and a worst-case workspace map. Each line gives each anchor's
figure, the fast figure and the ratios, from this run. Where an anchor would take minutes it is
timed on an evenly spread subset and its per-LP (per-point) time is scaled, which the header of
the part says. Times are the best of a few repeats (the fast path) or one run (the anchors).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
import scipy

import cdpr.indices.guaranteed as guaranteed
from cdpr import solvers
from cdpr.indices import guaranteed_acceleration, index_along_path
from cdpr.kinematics import structure_matrix
from cdpr.robot_file import default_robot, load_robot
from cdpr.solvers import LinearProgram
from cdpr.solvers.fast import solve_fast
from cdpr.solvers.highs import solve_highs
from cdpr.solvers.reference import solve_reference
from cdpr.tensions import distribute_tensions
from cdpr.time_optimal import time_optimal_motion
from cdpr.trajectory import StraightPath
from cdpr.workspace import workspace_map

START, END = (1.5, 4.0), (4.0, 1.0)  # the thesis's path (sec. 4.5)


def machine() -> str:
    import highspy

    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    # HiGHS prints its banner on stdout when the first model is made: make it here, silenced.
    sys.stdout.flush()
    saved, null = os.dup(1), os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 1)
    try:
        highspy.Highs()
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(null)
    highs = f"{highspy.HIGHS_VERSION_MAJOR}.{highspy.HIGHS_VERSION_MINOR}.{highspy.HIGHS_VERSION_PATCH}"
    return (
        f"nproc {os.cpu_count()}, CPU {cpu}, Python {platform.python_version()}, numpy {np.__version__}, "
        f"scipy {scipy.__version__}, highspy (HiGHS) {highs}, "
        f"OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE', '(unset)')}"
    )


#: ``solver=`` name of the strong anchor inside the library's analyses (see :func:`highs_backend`).
HIGHS = "highs-reused"


def highs_backend():
    """Let every analysis of the library take ``solver=HIGHS`` (HiGHS through one reused
    ``highspy`` model per LP size) for the length of this run: each ``cdpr`` module's bound
    ``solve`` is wrapped, whatever module builds the LPs."""
    from cdpr import solvers as S

    plain = S.solve

    def solve(lp, solver=None):
        return solve_highs(lp) if solver == HIGHS else plain(lp, solver)

    for name, mod in list(sys.modules.items()):
        if name.startswith("cdpr") and getattr(mod, "solve", None) is plain:
            mod.solve = solve


def best(f, repeat=3):
    """Best wall time of ``repeat`` calls [s] and the last result."""
    t_best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        t_best = min(t_best, time.perf_counter() - t)
    return t_best, out


def once(f):
    t = time.perf_counter()
    out = f()
    return time.perf_counter() - t, out


def captured_lps(f):
    """The LPs that ``f()`` hands to the solver layer of the index module."""
    lps = []
    orig = guaranteed.solve

    def spy(lp, solver=None):
        lps.append(lp)
        return orig(lp, solver)

    guaranteed.solve = spy
    try:
        f()
    finally:
        guaranteed.solve = orig
    return lps


def spread(n_total, n_sub):
    return np.linspace(0, n_total - 1, min(n_sub, n_total)).astype(int)


def line(label, t_ref, t_highs, t_fast, unit_count, unit, note=""):
    """One result: the naive anchor (``linprog`` per LP), the strong one (HiGHS reused), fast."""
    rate = lambda t: f"{unit_count / t:9.0f} {unit}/s"  # noqa: E731
    ratio = lambda r: f"{r:5.0f}x" if r >= 10 else f"{r:5.2f}x"  # noqa: E731
    print(
        f"  {label:<44s} linprog {t_ref:8.3f} s ({rate(t_ref)})   HiGHS reused {t_highs:8.3f} s ({rate(t_highs)})"
        f"   fast {t_fast:8.4f} s ({rate(t_fast)})   fast vs linprog {ratio(t_ref / t_fast)},"
        f" vs HiGHS reused {ratio(t_highs / t_fast)}{note}"
    )


def bench_raw(robot, n_points, n_ref):
    print(f"Raw LP throughput, LPs of the index on the embedded robot ({n_points} points; anchors on {n_ref} of them):")
    for model in ("full", "simplified"):
        lps = captured_lps(lambda: index_along_path(robot, START, END, n_points, model=model, solver="fast"))
        names = ["a_max", "v_max(a_max)", "a_min", "v_max(a_min)"]
        for name, lp in zip(names, lps[:4]):
            t_fast, sol = best(lambda: solve_fast(lp))
            sub = spread(lp.batch, n_ref)
            t_ref, ref = once(lambda: solve_reference(lp[sub]))
            t_highs, hs = once(lambda: solve_highs(lp[sub]))
            same = np.all(sol.status[sub] == ref.status) and np.all(hs.status == ref.status)
            ok = ref.status == 0
            rel = np.abs(sol.objective[sub][ok] - ref.objective[ok]) / np.maximum(np.abs(ref.objective[ok]), 1e-12)
            shape = f"{model} {name} k={lp.size} p={lp.A_eq.shape[1]} q={lp.A_ub.shape[1]}"
            scale = lp.batch / sub.size
            line(shape, t_ref * scale, t_highs * scale, t_fast, lp.batch, "LP",
                 f"   statuses equal {same}, max rel diff {rel.max() if rel.size else 0:.1e}")


def bench_path(robot, points):
    print(f"Index along a {points}-point path {START} -> {END} on the embedded robot:")
    for model in ("full", "simplified"):
        t_ref, ref = once(lambda: index_along_path(robot, START, END, points, model=model, solver="reference"))
        t_highs, _ = once(lambda: index_along_path(robot, START, END, points, model=model, solver=HIGHS))
        t_fast, fast = best(lambda: index_along_path(robot, START, END, points, model=model, solver="fast"))
        dif = np.nanmax(np.abs(fast.accel_max - ref.accel_max) / np.abs(ref.accel_max))
        line(f"index_along_path model={model}", t_ref, t_highs, t_fast, points, "pt", f"   max rel diff a_max {dif:.1e}")


def circle_sample(center, radius, points):
    """A full counter-clockwise circle by arc length, ``points`` samples (built here, no path kind needed)."""
    from cdpr.paths import PathSample

    s = np.linspace(0.0, 2 * np.pi * radius, points)
    th = s / radius
    c, sn = np.cos(th), np.sin(th)
    z = np.zeros((points, 1))
    return PathSample(s, np.asarray(center) + radius * np.column_stack([c, sn]), np.column_stack([-sn, c]),
                      -np.column_stack([c, sn]) / radius, z, z, z)


def bench_curve(robot, points):
    from cdpr.formulation import line_sample

    a, b = np.array(START), np.array(END)
    line_smp = line_sample(a + np.outer(np.linspace(0, 1, points), b - a), b - a)
    center = 0.5 * (robot.frame_min + robot.frame_max)
    circ = circle_sample(center, 1.5, points)
    print(f"Index along a curved path: a circle of radius 1.5 m around the frame centre against the straight "
          f"path, {points} points, fast solver:")
    for model in ("full", "simplified"):
        t_line, _ = best(lambda: guaranteed_acceleration(robot, line_smp, model=model, solver="fast"))
        t_circ, res = best(lambda: guaranteed_acceleration(robot, circ, model=model, solver="fast"))
        ok = int(np.sum(res.status == "ok"))
        print(f"  {'model=' + model:<44s} straight {t_line:8.3f} s, circle {t_circ:8.3f} s, ratio "
              f"{t_circ / t_line:5.2f} (target <= 2; {ok} of {points} circle points 'ok')")


def bench_tensions(robot, n_poses, n_ref, label="embedded robot"):
    rng = np.random.default_rng(0)
    lo, hi = robot.frame_min, robot.frame_max
    poses = np.zeros((n_poses, robot.n))
    poses[:, : robot.d] = lo + (hi - lo) * rng.uniform(0.15, 0.85, (n_poses, robot.d))
    if robot.is_rigid:
        poses[:, robot.d :] = rng.uniform(-0.1, 0.1, (n_poses, robot.n - robot.d))
    tau = robot.tension_min + (robot.tension_max - robot.tension_min) * rng.uniform(0.1, 0.9, (n_poses, robot.m))
    S = np.stack([structure_matrix(robot, p) for p in poses])
    w = np.einsum("bnm,bm->bn", S, tau)
    print(f"Tension distribution over {n_poses} poses, {label} ({robot.motion}, {robot.m} cables; "
          f"min-sum; anchors on {n_ref} of them):")
    sub = spread(n_poses, n_ref)
    for method in ("lp", "thesis"):
        t_fast, fast = best(lambda: distribute_tensions(robot, poses, w, method=method, solver="fast"))
        t_ref, ref = once(lambda: distribute_tensions(robot, poses[sub], w[sub], method=method, solver="reference"))
        t_highs, _ = once(lambda: distribute_tensions(robot, poses[sub], w[sub], method=method, solver=HIGHS))
        same = np.all(fast.status[sub] == ref.status)
        ok = fast.ok[sub] & ref.ok
        rel = np.abs(fast.tension[sub][ok].sum(1) - ref.tension[ok].sum(1)) / np.abs(ref.tension[ok].sum(1))
        scale = n_poses / sub.size
        line(f"distribute_tensions method={method}", t_ref * scale, t_highs * scale, t_fast, n_poses, "pose",
             f"   statuses equal {same}, max rel diff of the sum {rel.max() if rel.size else 0:.1e}")
    lp = LinearProgram(
        -np.ones((n_poses, robot.m)), S, w,
        np.zeros((n_poses, 0, robot.m)), np.zeros((n_poses, 0)),
        np.broadcast_to(robot.tension_min, (n_poses, robot.m)).copy(),
        np.broadcast_to(robot.tension_max, (n_poses, robot.m)).copy(),
    )
    t_lp, _ = best(lambda: solve_fast(lp))
    print(f"  {'of which the LPs alone (solve_fast)':<44s} {t_lp:8.4f} s ({n_poses / t_lp:10.0f} LP/s)")


def bench_grid(robot, n, n_ref):
    lo, hi = robot.frame_min, robot.frame_max
    xs = np.linspace(lo[0], hi[0], n + 2)[1:-1]
    ys = np.linspace(lo[1], hi[1], n + 2)[1:-1]
    P = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
    d = np.subtract(END, START)
    u = d / np.linalg.norm(d)
    print(f"Index on a {n} x {n} grid, direction ({u[0]:.4f}, {u[1]:.4f}) (anchors on {n_ref} points):")
    sub = spread(P.shape[0], n_ref)
    t_fast, fast = best(lambda: guaranteed_acceleration(robot, P, d, solver="fast"), repeat=2)
    t_ref, ref = once(lambda: guaranteed_acceleration(robot, P[sub], d, solver="reference"))
    t_highs, _ = once(lambda: guaranteed_acceleration(robot, P[sub], d, solver=HIGHS))
    same = np.all(fast.status[sub] == ref.status)
    scale = P.shape[0] / sub.size
    line("guaranteed_acceleration grid", t_ref * scale, t_highs * scale, t_fast, P.shape[0], "pt",
         f"   statuses equal {same}")


def bench_beyond(robot, n_ref):
    """The features beyond the thesis: the time-optimal motion (sequential small LPs) and a
    worst-case workspace map (16 directions)."""
    path = StraightPath(START, END)
    print("Time-optimal motion along the thesis path, 201 points (3 LPs per point, one after the other):")
    t_ref, ref = once(lambda: time_optimal_motion(robot, path, points=201, solver="reference"))
    t_highs, hs = once(lambda: time_optimal_motion(robot, path, points=201, solver=HIGHS))
    t_fast, fast = best(lambda: time_optimal_motion(robot, path, points=201, solver="fast"), repeat=2)
    line("time_optimal_motion", t_ref, t_highs, t_fast, 201, "pt",
         f"   durations {ref.duration:.6f} / {hs.duration:.6f} / {fast.duration:.6f} s")
    print("Worst-case workspace map, 16 directions (8 solved, 8 by symmetry):")
    t_fast, wm = best(lambda: workspace_map(robot, directions=16, resolution=100, solver="fast"), repeat=1)
    print(f"  {'workspace_map 100 x 100, 16 directions':<44s} fast {t_fast:8.3f} s ({1e4 / t_fast:10.0f} cells/s)")


def _timed_command(argv):
    """Wall-clock time of ``python -m cdpr ARGV`` in a fresh interpreter (imports, the workers'
    start and the job: what a user waits for), the CPU time of it and its workers, and its
    ``engine:`` line."""
    import resource
    import subprocess

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "cdpr", *argv, "--quiet"], capture_output=True, text=True, env=env)
    took = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if r.returncode != 0:
        raise RuntimeError(f"cdpr {' '.join(argv)}: exit {r.returncode}: {r.stderr.strip()[-300:]}")
    note = [ln[len("engine: "):] for ln in r.stdout.splitlines() if ln.startswith("engine: ")]
    return took, cpu, (note[0] if note else "")


def bench_scale_out(quick: bool = False):
    """The commands that fan out, timed as a user runs them (a fresh ``python -m cdpr``, imports
    and the workers' start included): serially, with ``--jobs 2`` and with ``--workers 2`` (a Dask
    LocalCluster; needs cdpr[dask]), at the shipped sizes and at sizes of about a minute serially
    on an idle 2-core machine (``--only scale``). Each line gives the time, the speed-up over the
    serial run, the CPU time of the command and its workers (what the job costs whatever the
    machine's load: the workers' start shows there), and the engine's note (how the job was cut,
    or why it ran serially)."""
    import tempfile

    import yaml

    from cdpr.engine import dask_available
    from cdpr.studies.design import run_design, study_from_mapping

    root = Path(__file__).resolve().parents[1]
    engines = [("serial", []), ("--jobs 2", ["--jobs", "2"])]
    if dask_available():
        engines.append(("--workers 2", ["--workers", "2"]))
    else:
        print("  dask.distributed is not installed (pip install 'cdpr[dask]'): --workers is left out")
    tmp = Path(tempfile.mkdtemp(prefix="cdpr-scale-"))
    sweep = yaml.safe_load((root / "examples" / "sweeps" / "mass_and_torque.yaml").read_text())
    big = {**sweep, "vary": {**sweep["vary"], "platform.mass": {"from": 0.04, "to": 0.12, "num": 10 if quick else 35}}}
    (tmp / "big.yaml").write_text(yaml.safe_dump(big))
    spatial = str(root / "examples" / "robots" / "spatial_8_cables.yaml")
    jobs = [
        ("sweep, examples/sweeps/mass_and_torque.yaml (20 cases)",
         lambda out: ["sweep", "run", str(root / "examples" / "sweeps" / "mass_and_torque.yaml"), "--out", out]),
        (f"sweep, the same with {big['vary']['platform.mass']['num'] * 4} cases",
         lambda out: ["sweep", "run", str(tmp / "big.yaml"), "--out", out]),
        ("workspace orientation, spatial_8_cables, defaults (8 x 6 x 4 positions x 27 orientations)",
         lambda out: ["workspace", "orientation", spatial]),
        (f"workspace orientation, the same at {'10,8,6' if quick else '20,15,12'}",
         lambda out: ["workspace", "orientation", spatial, "--resolution", "10,8,6" if quick else "20,15,12"]),
    ]
    print(f"scale-out, {_load_note()}")
    rows = {}
    for k, (label, argv) in enumerate(jobs):
        print(label)
        times = {}
        for name, opts in engines:
            out = str(tmp / f"r{k}-{len(times)}.jsonl")
            took, cpu, note = _timed_command(argv(out) + opts)
            times[name] = took
            ratio = "" if name == "serial" else f" ({times['serial'] / took:.2f}x)"
            print(f"  {name:<12s} {took:7.1f} s{ratio:<9s} cpu {cpu:6.1f} s  {note}", flush=True)
        print(f"  after it: {_load_note()}")
        rows[label] = times
    study = {
        "format": "cdpr-design/1",
        "vary": {"defaults.drum_radius": {"min": 0.05, "max": 0.15},
                 "cables.3.anchor": {"min": [4.5, 4.5], "max": [5.5, 5.5]}},
        "objective": {"kind": "max-accel", "region": {"min": [1.5, 1.5], "max": [3.5, 3.5], "points": 3},
                      "directions": 8},
        "optimizer": {"maxiter": 1 if quick else 2, "popsize": 4 if quick else 8, "seed": 0},
    }
    st = study_from_mapping(study)
    print("design study, embedded robot, 3 variables, max-accel over 9 points x 8 directions "
          "(in this process: run_design's elapsed, the workers' start included)")
    times = {}
    for name, opts in [("serial", {}), ("jobs=2", {"jobs": 2}), ("workers=2", {"workers": 2})][:len(engines)]:
        r = run_design(st, None, **opts)
        times[name] = r.elapsed
        ratio = "" if name == "serial" else f" ({times['serial'] / r.elapsed:.2f}x)"
        print(f"  {name:<12s} {r.elapsed:7.1f} s{ratio}  {r.evaluations} designs, best {r.value:.4g} m/s^2  "
              f"{r.engine_note or ''}", flush=True)
    print(f"  after it: {_load_note()}")
    rows["design"] = times
    return rows


# ------------------------------------------------------------------------------ the demo
def _savefig_twice(i):
    """Figure ``i`` of the demo saved the plain way, two savefig calls (each lays the figure out
    again on a pass of its own): the reference the demo's one draw per figure is timed against."""
    import io

    import matplotlib
    from matplotlib.figure import Figure

    import cdpr.demo as D
    from cdpr.demo._figures import FIGURES
    from cdpr.plotting import STYLE

    with matplotlib.rc_context({**STYLE, "savefig.bbox": "standard", "svg.hashsalt": "cdpr-demo"}):
        fig = Figure(figsize=FIGURES[i].size, layout="constrained")
        FIGURES[i].draw(D._RENDER_CTX, fig)
        out = {}
        for fmt in ("png", "svg"):
            buf = io.BytesIO()
            fig.savefig(buf, format=fmt, metadata=D._metadata(fmt))
            out[fmt] = buf.getvalue()
    return out


def _demo_process(workers, out_dir):
    """One ``cdpr demo`` in a fresh process (imports included), ``FIGURE_WORKERS = workers``:
    wall time [s], the summary's computation steps and figure steps [s]."""
    import json
    import subprocess

    code = ("import sys, cdpr.demo as d; d.FIGURE_WORKERS = %r; d.run_demo(sys.argv[1], force=True)" % workers)
    t = time.perf_counter()
    subprocess.run([sys.executable, "-c", code, str(out_dir)], check=True)
    wall = time.perf_counter() - t
    timings = json.loads((Path(out_dir) / "summary.json").read_text())["timings"]
    figures = sum(v for k, v in timings.items() if k.startswith("figure "))
    return wall, timings["total"] - figures, figures


def bench_demo(quick: bool = False):
    """``cdpr demo`` whole, and its figures alone (``--only demo``).

    The figures alone: the 37 figures drawn serially in this process from one computed context,
    by the demo (one draw per figure for both files) and by two savefig calls, alternating, best
    of 3 (wall and CPU time; the PNGs are the same bytes). The whole demo: fresh processes as a user
    runs it, figures drawn by a pool of one worker per core (drawn while the last results are
    computed) and serially, alternating, best of 3 (1 with ``--quick``); the summary's computation
    and figure steps beside (with the pool the figure steps are waits). Compare on the same machine
    in the same run: the load average is printed.
    """
    import tempfile

    import cdpr.demo as D
    from cdpr.demo._figures import FIGURES

    load = lambda: " ".join(open("/proc/loadavg").read().split()[:3]) if os.path.exists("/proc/loadavg") else "n/a"  # noqa: E731
    robot = default_robot()
    ctx = D._compute(robot, np.array(D.DEMO_START), np.array(D.DEMO_END), D.DEMO_POINTS, D.DEMO_SAMPLES, None,
                     D._Progress(None, 100))
    D._RENDER_CTX = ctx
    ways = {"one draw per figure (the demo)": D._render_one, "two savefig calls": _savefig_twice}
    rows = {k: (np.inf, np.inf) for k in ways}
    try:
        with D._shared_math_text_parses():
            for i in range(len(FIGURES)):  # warm: fonts, the math-text parses
                D._render_one(i)
            for _ in range(3):
                for label, f in ways.items():
                    w, c = time.perf_counter(), time.process_time()
                    for i in range(len(FIGURES)):
                        f(i)
                    w, c = time.perf_counter() - w, time.process_time() - c
                    rows[label] = (min(rows[label][0], w), min(rows[label][1], c))
    finally:
        D._RENDER_CTX = None
    print(f"the demo's {len(FIGURES)} figures as PNG and SVG, serially in one process, best of 3 (load {load()})")
    for label, (w, c) in rows.items():
        print(f"  {label:<32s} {w:7.2f} s wall {c:7.2f} s CPU")
    ref, new = rows["two savefig calls"], rows["one draw per figure (the demo)"]
    print(f"    two savefig calls / one draw: {ref[0] / new[0]:.2f}x wall, {ref[1] / new[1]:.2f}x CPU")

    repeat = 1 if quick else 3
    runs = {None: [], 1: []}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeat):
            for workers in runs:
                runs[workers].append(_demo_process(workers, Path(tmp) / f"w{workers}"))
    print(f"cdpr demo, whole, fresh processes, best of {repeat} (load {load()})")
    for workers, r in runs.items():
        wall, comp, figs = min(r)
        label = f"figures in a pool of {os.cpu_count()}" if workers is None else "figures drawn serially"
        print(f"  {label:<32s} {wall:7.2f} s wall (computation steps {comp:6.2f} s, figure steps {figs:6.2f} s); "
              f"all: {', '.join(f'{x[0]:.1f}' for x in r)} s")
    print(f"    serial / pool: {min(runs[1])[0] / min(runs[None])[0]:.2f}x")


# ------------------------------------------------------------------------------ time-optimal motion
def _toppra_on_polygons(s, poly):
    """toppra (seidel) given the admissible polygons as its canonical linear constraint
    ``a u + b x + c <= 0`` at every grid point, with the rows of both ends of each piece (the
    project's discretisation). Returns a function running its whole solve, and the duration of its answer."""
    import toppra
    from toppra.constraint import DiscretizationType, LinearConstraint

    E = poly.edges
    # rows loosened by 1e-12 of their terms over the polygon: the seidel solver reports a point
    # where two rows meet exactly (x_{i+1} >= 0 and x_K = 0) as infeasible
    size = np.nanmax(np.abs(poly.vertices), axis=1)
    slack = 1e-12 * (np.abs(E[:, :, 0]) * size[:, :1] + np.abs(E[:, :, 1]) * size[:, 1:])
    a0, b0, c0 = E[:, :, 0], E[:, :, 1], -(E[:, :, 2] + slack)
    # the rows of both ends of each piece in (u_i, x_i), x_{i+1} = x_i + 2 delta u_i, written out
    # here: toppra's seidel path ignores the Interpolation setting (measured: the same duration)
    d = np.diff(s)[:, None]
    a = np.concatenate([a0, np.vstack([a0[1:] + 2.0 * d * b0[1:], a0[-1:]])], axis=1)
    b = np.concatenate([b0, np.vstack([b0[1:], b0[-1:]])], axis=1)
    c = np.concatenate([c0, np.vstack([c0[1:], c0[-1:]])], axis=1)
    n_rows = a.shape[1]

    class PolygonConstraint(LinearConstraint):
        def __init__(self):
            super().__init__()
            self.identical = True
            self.set_discretization_type(DiscretizationType.Collocation)

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            return a, b, c, np.eye(n_rows), np.zeros(n_rows), None, None

    path = toppra.SplineInterpolator(s, s[:, None])
    con = PolygonConstraint()

    def run():
        inst = toppra.algorithm.TOPPRA([con], path, gridpoints=s, solver_wrapper="seidel")
        sdd, sd, _, _ = inst.compute_parameterization(0.0, 0.0, return_data=True)
        return sd

    def duration(sd):
        return float(np.sum(2.0 * np.diff(s) / (sd[:-1] + sd[1:])))

    return run, duration


def _load_note():
    """The machine's load while measuring: the load average and the time of one element of a
    plain numpy product of 20 000 elements (about 0.5-1 ns on an idle core)."""
    import os

    x = np.random.default_rng(0).random((1000, 20))
    t, _ = best(lambda: [x * x for _ in range(200)], repeat=3)
    la = os.getloadavg()
    return f"load average {la[0]:.1f} / {la[1]:.1f} / {la[2]:.1f}, numpy {t / 200 / x.size * 1e9:.2f} ns an element"


class _lp_polygons_instead:
    """Within the block, every polygon comes from the support LPs refined edge by edge (the method
    the walk replaces): the "before" of the same run."""

    def __enter__(self):
        import cdpr.polygon as P

        self.P, self.saved = P, P.admissible_polygons
        P.admissible_polygons = P._lp_polygons

    def __exit__(self, *exc):
        self.P.admissible_polygons = self.saved


def bench_topp(robot, quick=False):
    """Time-optimal motion at 201 and 1001 points (compiled kernels, the numpy walk, the support
    LPs' polygons, the LP passes), the exact law check at 1000 samples, toppra on the same
    polygons, a map of the time-optimal duration and workspace maps of the index by its LPs and
    on polygons; the ratios from this run."""
    from cdpr import _numba, formulation
    from cdpr.law_check import check_law, _exact
    from cdpr.polygon import admissible_polygons, _lp_polygons
    from cdpr.time_optimal import _rest_to_rest_polygons, time_optimal_motion, time_optimal_motions
    from cdpr.trajectory import StraightPath, make_law

    path = StraightPath(START, END)
    try:
        import toppra  # noqa: F401
    except ImportError:
        toppra = None
    jit = _numba.available()
    def on():
        return _numba.mode("on" if jit else "off")

    def off():
        return _numba.mode("off")

    print(f"Time-optimal motion along {START} -> {END} on the embedded robot (margin 1e-3, fast solver); "
          f"compiled kernels {'(numba, warm: loaded and compiled before timing)' if jit else 'not installed'}; "
          f"toppra {'seidel, on the same polygons' if toppra else 'not installed'}; {_load_note()}:")
    if jit:
        with on():  # load the kernels (about a second a process)
            time_optimal_motion(robot, path, points=11)
            time_optimal_motions(robot, [path, path], points=11)

    def timed(mode, f, repeat=3):
        with mode():
            return best(f, repeat=repeat)

    for N in (201, 1001):
        s = np.linspace(0.0, path.length, N)
        t_job, mo = timed(on, lambda: time_optimal_motion(robot, path, points=N), repeat=5)
        t_np, mo_np = timed(off, lambda: time_optimal_motion(robot, path, points=N))
        with _lp_polygons_instead(), off():
            t_old, mo_old = best(lambda: time_optimal_motion(robot, path, points=N), repeat=1)
        t_cons, cons = best(lambda: formulation.model(robot).constraints(formulation.path_sample(path, s), 1e-3), repeat=5)
        t_pg, poly = timed(on, lambda: admissible_polygons(cons), repeat=5)
        t_pg_np, poly_np = timed(off, lambda: admissible_polygons(cons))
        t_pass, _ = timed(on, lambda: _rest_to_rest_polygons(cons, s, None, "m", poly), repeat=5)
        t_pass_np, _ = timed(off, lambda: _rest_to_rest_polygons(cons, s, None, "m", poly))
        if quick and N > 201:
            t_lp, lp = None, None
        else:
            t_lp, lp = once(lambda: time_optimal_motion(robot, path, points=N, method="lp"))
        rel = max(abs(m_.duration - mo.duration) / mo.duration for m_ in (mo_np, mo_old))
        print(f"  {N} points, whole job (robot to duration): compiled {t_job * 1e3:7.1f} ms, numpy walk "
              f"{t_np * 1e3:7.1f} ms ({t_np / t_job:.1f}x), support-LP polygons {t_old * 1e3:7.1f} ms "
              f"({t_old / t_job:.1f}x); duration {mo.duration:.12g} s (others within {rel:.1e})")
        print(f"    of which constraints {t_cons * 1e3:.1f} ms; polygons compiled {t_pg * 1e3:.1f} ms "
              f"({t_pg / N * 1e6:.1f} us a point, {poly.lps} LPs, {np.mean(poly.count):.2f} vertices a point), "
              f"numpy walk {t_pg_np * 1e3:.1f} ms ({poly_np.lps} LPs, {t_pg_np / t_pg:.1f}x); passes with the "
              f"tensions compiled {t_pass * 1e3:.1f} ms, numpy {t_pass_np * 1e3:.1f} ms ({t_pass_np / t_pass:.1f}x)")
        if lp is not None:
            print(f"    LP method: whole job {t_lp * 1e3:8.1f} ms, duration {lp.duration:.12g} s"
                  f"   ratio {t_lp / t_job:.0f}x the compiled job, rel diff {abs(mo.duration - lp.duration) / lp.duration:.1e}")
        if toppra is not None:
            run, dur = _toppra_on_polygons(s, poly)
            t_tp, sd = best(run, repeat=5)
            T_tp = dur(sd)
            print(f"    toppra solve alone (polygons given) {t_tp * 1e3:8.1f} ms, duration {T_tp:.12g} s "
                  f"(rel diff {abs(T_tp - mo.duration) / mo.duration:.1e}); the project's passes alone "
                  f"(polygons given) / toppra {t_pass / t_tp:.2f}x, whole job / toppra {t_job / t_tp:.2f}x")
    law = make_law("poly5", duration=1.6, length=path.length)
    tt = np.linspace(0.0, law.duration, 1000)
    sl, vl, al = law.evaluate(tt)
    lcons = formulation.model(robot).constraints(formulation.path_sample(path, sl))
    solved = np.ones(1000, dtype=bool)
    t_e1 = t_e0 = t_e2 = np.inf
    for _ in range(5):  # alternating, the best of each (the compiled one three calls in a row: warm)
        with on():
            t_e1 = min(t_e1, best(lambda: _exact(lcons, al, vl, None, solved, "polygon"), repeat=3)[0])
        with off():
            t_e0 = min(t_e0, once(lambda: _exact(lcons, al, vl, None, solved, "polygon"))[0])
        t_e2 = min(t_e2, once(lambda: _exact(lcons, al, vl, None, solved, "lp"))[0])
    t_ex, ex = timed(on, lambda: check_law(robot, path, law, rule="exact", samples=1000), repeat=10)
    t_exl, exl = best(lambda: check_law(robot, path, law, rule="exact", samples=1000, method="lp"), repeat=2)
    lsample = formulation.path_sample(path, sl)
    t_il, _ = best(lambda: guaranteed_acceleration(robot, lsample, method="lp"), repeat=3)
    t_ip, _ = timed(on, lambda: guaranteed_acceleration(robot, lsample, method="polygon"), repeat=3)
    print(f"  exact law check, 1000 samples: the exact rule's part alone (constraints given) on compiled polygons "
          f"{t_e1 * 1e3:.1f} ms, on the numpy walk's {t_e0 * 1e3:.1f} ms, by 4 batched LPs {t_e2 * 1e3:.1f} ms "
          f"({t_e2 / t_e1:.1f}x the compiled); whole check_law (with the index at the samples, read off the same "
          f"polygons) {t_ex * 1e3:.1f} ms compiled, {t_exl * 1e3:.1f} ms LP; shortest duration "
          f"{ex.min_duration:.12g} s vs {exl.min_duration:.12g} s")
    print(f"    the index alone at those samples (constraints included): by its LPs {t_il * 1e3:.1f} ms, read off "
          f"compiled polygons {t_ip * 1e3:.1f} ms ({t_il / t_ip:.1f}x)")
    # a workspace map of the time-optimal duration to a fixed point, every path's points in one batch
    g = 12 if quick else 50
    pts = 51
    center = 0.5 * (robot.frame_min + robot.frame_max)
    xs = np.linspace(robot.frame_min[0] + 0.2, robot.frame_max[0] - 0.2, g)
    ys = np.linspace(robot.frame_min[1] + 0.2, robot.frame_max[1] - 0.2, g)
    paths = [StraightPath((x, y), tuple(center)) for x in xs for y in ys
             if np.hypot(x - center[0], y - center[1]) > 1e-6]
    with on():
        t_map, motions = once(lambda: time_optimal_motions(robot, paths, points=pts))
    with off():
        t_map_np, motions_np = once(lambda: time_optimal_motions(robot, paths, points=pts))
    T = np.array([m_.duration for m_ in motions])
    T_np = np.array([m_.duration for m_ in motions_np])
    fin = np.isfinite(T)
    few = paths[:: max(1, len(paths) // 8)][:8]
    with on():
        t_one, ones = once(lambda: [time_optimal_motion(robot, p_, points=pts) for p_ in few])
    diff = max(abs(a_.duration - motions[paths.index(p_)].duration) / a_.duration for a_, p_ in zip(ones, few))
    print(f"  map of the time-optimal duration to the frame centre, {g} x {g} = {len(paths)} paths of {pts} points: "
          f"compiled {t_map:.2f} s batched, numpy walk {t_map_np:.2f} s ({t_map_np / t_map:.1f}x; "
          f"{np.sum(fin)} motions, {T[fin].min():.3f} .. {T[fin].max():.3f} s, the two within "
          f"{np.nanmax(np.abs(T_np[fin] - T[fin]) / T[fin]):.1e}); compiled one path at a time "
          f"{t_one / len(few) * 1e3:.1f} ms a path, batched vs alone rel diff {diff:.1e}")
    try:
        import highspy
    except ImportError:
        return
    # one small LP (a piece of the forward pass): highspy with a reused model against the batched fast solver
    from cdpr.time_optimal import _piece_lp
    from cdpr.solvers import solve

    delta = (s[1] - s[0]) * cons.scale[0] / cons.scale[1]
    lp = _piece_lp(cons, N // 3, delta, [[1.0, 0.0]], 0.0, np.inf, x_fixed=0.1)
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    inf = highspy.kHighsInf
    A = np.vstack([lp.A_eq[0], lp.A_ub[0]])
    rl = np.concatenate([lp.b_eq[0], np.full(lp.A_ub.shape[1], -inf)])
    ru = np.concatenate([lp.b_eq[0], np.where(np.isfinite(lp.b_ub[0]), lp.b_ub[0], inf)])
    k = lp.size
    h.addVars(k, np.where(np.isfinite(lp.lower[0]), lp.lower[0], -inf), np.where(np.isfinite(lp.upper[0]), lp.upper[0], inf))
    h.changeColsCost(k, np.arange(k, dtype=np.int32), -lp.c[0])
    for r in range(A.shape[0]):
        nz = np.flatnonzero(A[r])
        h.addRow(rl[r], ru[r], nz.size, nz.astype(np.int32), A[r, nz])

    def hs(xv):
        h.changeColBounds(1, xv, xv)
        h.run()
        return h.getInfo().objective_function_value

    reps = 200
    xs_ = 0.1 * (1 + 1e-3 * np.arange(reps))
    t0 = time.perf_counter()
    for xv in xs_:
        hs(xv)
    t_h = (time.perf_counter() - t0) / reps
    t0 = time.perf_counter()
    for xv in xs_[:50]:
        lp1 = _piece_lp(cons, N // 3, delta, [[1.0, 0.0]], 0.0, np.inf, x_fixed=xv)
        sol = solve(lp1, "fast")
    t_f = (time.perf_counter() - t0) / 50
    print(f"  one piece LP (k={k}): highspy, reused model {t_h * 1e3:.3f} ms; fast solver, one LP a call "
          f"{t_f * 1e3:.3f} ms (ratio {t_f / t_h:.1f}x); objectives {-hs(xs_[-1]):.9g} vs {sol.objective[0]:.9g}")
    # workspace maps of the guaranteed-acceleration index, its LPs against the polygons
    n = 30 if quick else 100
    for kw, what in (({"direction": [1.0, -1.0]}, "one direction (with its max-force LPs)"),
                     ({"directions": 8}, "worst of 8 directions")):
        t_l, a = best(lambda: workspace_map(robot, resolution=n, method="lp", **kw), repeat=1)
        t_p, b = timed(on, lambda: workspace_map(robot, resolution=n, method="polygon", **kw), repeat=2)
        diff = max(float(np.nanmax(np.abs(np.where(np.isfinite(a.values[q]), a.values[q] - b.values[q], 0.0))))
                   for q in a.values if q != "direction_worst")
        print(f"  workspace_map {n} x {n}, {what}: index by its LPs {t_l:.2f} s, read off compiled polygons "
              f"{t_p:.2f} s ({t_l / t_p:.1f}x); values within {diff:.1e}, statuses "
              f"{'equal' if np.array_equal(a.status, b.status) else 'DIFFERENT'}")


def bench_simulation(robot):
    """The law verification (inverse dynamics, then the forward simulation of its torques) of
    ``cdpr simulate`` (the poly5 law, 1.54 s) and ``cdpr optimal --verify`` (the time-optimal law of
    201 points, 200 pieces), against the reference evaluation of the forward model
    (:func:`cdpr.simulation._model.reference`: kinematics and dynamics one call at a time, inverse
    dynamics one pose at a time inside the right-hand side), with the largest difference of the
    two runs' trajectories and tensions; and the elastic-cable run of ``cdpr simulate --elastic``
    (EA 2000 N) against its straightforward right-hand side."""
    from cdpr.simulation import verify_law
    from cdpr.simulation._model import reference
    from cdpr.trajectory import make_law

    path = StraightPath(START, END)
    laws = [("cdpr simulate: poly5 1.54 s", make_law("poly5", duration=1.54, length=path.length)),
            ("cdpr optimal --verify: 201-point law", time_optimal_motion(robot, path, points=201, margin=1e-3).law())]
    print(f"Law verification along the thesis path, lean model against the reference ({_load_note()}):")
    for label, law in laws:
        t_new, new = best(lambda: verify_law(robot, path, law), repeat=3)

        def ref_run():
            with reference():
                return verify_law(robot, path, law)

        t_ref, ref = best(ref_run, repeat=2 if "optimal" in label else 3)
        dpos = float(np.max(np.abs(new.obtained_position - ref.obtained_position)))
        dten = float(np.max(np.abs(new.obtained_tension - ref.obtained_tension)))
        print(f"  {label:<40s} reference {t_ref:7.3f} s   lean {t_new:7.3f} s   {t_ref / t_new:5.1f}x   "
              f"nfev {new.simulation.nfev} / {ref.simulation.nfev}, status {new.status} / {ref.status}, "
              f"differences {dpos:.1e} m, {dten:.1e} N")
    from cdpr.elastic import verify_law_elastic

    elastic = robot.replace(cable_stiffness=np.full(robot.m, 2000.0))
    law = laws[0][1]
    t_new, new = best(lambda: verify_law_elastic(elastic, path, law), repeat=2)

    def ref_elastic():
        with reference():
            return verify_law_elastic(elastic, path, law)

    t_ref, ref = best(ref_elastic, repeat=2)
    dpos = float(np.max(np.abs(new.simulation.poses - ref.simulation.poses)))
    print(f"  {'cdpr simulate --elastic: EA 2000 N':<40s} reference {t_ref:7.3f} s   lean {t_new:7.3f} s   "
          f"{t_ref / t_new:5.1f}x   nfev {new.simulation.nfev} / {ref.simulation.nfev}, max position error "
          f"{new.max_position_error:.6e} / {ref.max_position_error:.6e} m, poses within {dpos:.1e} m")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="smaller anchor samples (300 LPs or poses, a 200-point path) for a loaded machine")
    ap.add_argument("--only", choices=("raw", "path", "curve", "tensions", "grid", "beyond", "topp", "sim", "scale", "demo"),
                    default=None,
                    help="run one part only")
    args = ap.parse_args(argv)
    n_ref = 300 if args.quick else 2000
    robot = default_robot()
    highs_backend()
    print(machine())
    print(f"command: .venv/bin/python {' '.join(sys.argv)}")
    print(f"load average at start: {' '.join(open('/proc/loadavg').read().split()[:3]) if os.path.exists('/proc/loadavg') else 'n/a'}")
    print(f"default solver: {solvers.DEFAULT_SOLVER}")
    spatial = load_robot(Path(__file__).resolve().parents[1] / "examples" / "robots" / "spatial_8_cables.yaml")
    parts = {
        "raw": lambda: bench_raw(robot, 10_000, n_ref),
        "path": lambda: bench_path(robot, 200 if args.quick else 1000),
        "curve": lambda: bench_curve(robot, 1000),
        "tensions": lambda: (bench_tensions(robot, 10_000, n_ref), print(),
                             bench_tensions(spatial, 10_000, n_ref, label="examples/robots/spatial_8_cables.yaml")),
        "grid": lambda: bench_grid(robot, 100, n_ref // 2),
        "beyond": lambda: bench_beyond(robot, n_ref),
        "scale": lambda: bench_scale_out(args.quick),
        "topp": lambda: bench_topp(robot, quick=args.quick),
        "sim": lambda: bench_simulation(robot),
        "demo": lambda: bench_demo(args.quick),
    }
    for name, run in parts.items():
        if args.only == name or (args.only is None and name not in ("scale", "demo")):  # scale, demo: only on request
            print()
            run()


if __name__ == "__main__":
    main()
