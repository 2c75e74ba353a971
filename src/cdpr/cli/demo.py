"""``cdpr demo``: the thesis's chapter 4 as figures, data (CSV, JSON) and an HTML report."""

from __future__ import annotations

import math
import sys
import time

from .common import CLIError, add_robot_arguments, load_robot_from_args
from .index import add_solver_argument

DEFAULT_OUT = "cdpr-demo"


def register(sub):
    p = sub.add_parser(
        "demo",
        help="reproduce the thesis's case study (ch. 4): every figure as PNG/SVG, CSV data, summary.json, report.html",
    )
    add_robot_arguments(p)
    p.add_argument("--out", default=DEFAULT_OUT, metavar="DIR", help=f"output folder (default {DEFAULT_OUT})")
    p.add_argument("--force", action="store_true", help="write into an existing non-empty folder (replacing our files)")
    p.add_argument("--quiet", action="store_true", help="no progress display")
    add_solver_argument(p)
    p.set_defaults(run=run)


class TerminalProgress:
    """One self-overwriting status line on a terminal: bar, step count, step name, elapsed time."""

    def __init__(self, stream=None, width: int = 24):
        self.stream = stream or sys.stderr
        self.width = width
        self.t0 = time.perf_counter()
        self._last_len = 0

    def __call__(self, done: int, total: int, message: str):
        frac = done / total if total else 1.0
        fill = int(round(self.width * frac))
        line = (f"[{'#' * fill}{'.' * (self.width - fill)}] {done:>2}/{total} "
                f"{time.perf_counter() - self.t0:6.1f} s  {message}")
        cols = 100
        try:
            import shutil

            cols = shutil.get_terminal_size((100, 20)).columns
        except Exception:  # pragma: no cover - odd terminals
            pass
        line = line[: max(cols - 1, 20)]
        pad = max(self._last_len - len(line), 0)
        self.stream.write("\r" + line + " " * pad)
        self._last_len = len(line)
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()


def run(args) -> int:
    from ..demo import OutputExistsError, run_demo
    from ..files import check_out_dir

    robot = load_robot_from_args(args)
    if not robot.has_drums:
        raise CLIError("robot: no drums (an ideal drive train); the chapter-4 pipeline draws motor torques and drum "
                       "dynamics: give defaults.drum_radius [m] (and drum_inertia, torque_max) with --set")
    try:
        check_out_dir(args.out, args.force)  # refuse before any computation
    except OSError as exc:  # exists and not empty, not a folder, not writable
        raise CLIError(f"--out: {exc}") from None
    show = not args.quiet and sys.stderr.isatty()
    progress = TerminalProgress() if show else None
    try:
        res = run_demo(args.out, robot=robot, force=args.force, progress=progress, solver=args.solver)
    except OutputExistsError as exc:
        raise CLIError(str(exc)) from None
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    s = res.summary
    f, d = s["index"]["full"], s["full_minus_simplified_max_abs"]
    h, t, e = s["law_check"]["hull"], s["law_check"]["thesis"], s["law_check"]["exact"]
    v = s["verification"]
    n_fig = len(s["figures"])
    print(f"{robot.name}: chapter 4 case study written to {res.out_dir}/ ({len(res.files)} files, {n_fig} figures, "
          f"{res.elapsed:.1f} s)")
    print(f"  a_max {f['accel_max']['smallest']['value']:.4f} .. {f['accel_max']['largest']['value']:.4f} m/s^2, "
          f"a_min {f['accel_min']['most_negative']['value']:.4f} .. {f['accel_min']['least_negative']['value']:.4f} m/s^2 "
          f"(full model); full - simplified <= {max(d['accel_max'], d['accel_min']):.2g} m/s^2")
    print(f"  shortest guaranteed duration of the poly5 law: {_shortest(h['min_duration'])} (hull rule), "
          f"{_shortest(t['min_duration'])} (thesis rule); shortest admissible: {_shortest(e['min_duration'])} "
          f"(exact rule); 1.54 s law {'feasible' if h['feasible'] else 'NOT guaranteed'} (hull rule), "
          f"{'feasible' if e['feasible'] else 'NOT admissible'} (exact rule)")
    print(f"  largest torque {s['torques']['max_abs [N m]']:.4f} N m; tracking errors: "
          f"{v['max_accel_error [m/s^2]']:.2g} m/s^2, {v['max_speed_error [m/s]']:.2g} m/s, "
          f"{v['max_position_error [m]']:.2g} m; tensions {v['min_tension [N]']:.6g} .. {v['max_tension [N]']:.6g} N")
    b = s.get("beyond_thesis")
    if b:
        o, w = b["time_optimal"], b["workspace_map"]
        print(f"  beyond the thesis: time-optimal motion along the path {o['duration [s]']:.4f} s "
              f"(the poly5 law {_shortest(o['poly5_min_duration [s]'])}, {o['poly5_rule']} rule); "
              f"a_max >= 2 m/s^2 on {100 * w['share_accel_max_at_least_2 [-]']:.1f} % of the frame")
    print(f"  report: {res.out_dir / 'report.html'}")
    return 0


def _shortest(T) -> str:
    """A shortest duration as ``1.5200 s``, or ``none`` where no duration is within the rule's limits."""
    return f"{T:.4f} s" if math.isfinite(T) else "none"
