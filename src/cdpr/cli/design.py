"""``cdpr design``: a design search over robot parameters within the bounds of a study file (see
:mod:`cdpr.studies.design`); motor sizing alone is ``cdpr size``.

``cdpr design STUDY.yaml --log designs.jsonl`` runs differential evolution over the study's box,
each generation's designs as tasks (serially, ``--jobs`` local processes, or Dask with
``--scheduler`` / ``--workers``), every evaluated design a line of the log; prints the best
design.
"""

from __future__ import annotations

from ._engine import add_engine_arguments
from .common import CLIError, output_file


def register(sub):
    p = sub.add_parser("design", help="design search over robot parameters within the bounds of a study file")
    p.add_argument("study", metavar="STUDY", help="study file (YAML, format cdpr-design/1)")
    p.add_argument("--log", default=None, metavar="FILE", help="log of every evaluated design (JSON lines)")
    p.add_argument("--force", action="store_true", help="overwrite an existing --log")
    p.add_argument("--json", action="store_true", help="the result as one JSON object on stdout")
    add_engine_arguments(p, batch="designs")
    p.set_defaults(run=run)


def run(args) -> int:
    from pathlib import Path

    from ..engine import EngineError
    from ..studies.design import DesignError, load_study, run_design
    from ._engine import engine_options, parallel_asked, progress_for
    from .common import print_json

    if not Path(args.study).exists():
        raise CLIError(f"STUDY: {args.study}: no such file")
    engine = engine_options(args)
    log = output_file("--log", args.log, args.force)
    try:
        study = load_study(args.study)
        res = run_design(study, log, progress=progress_for(args, "cdpr design", "designs"), **engine)
    except DesignError as exc:
        raise CLIError(str(exc)) from None
    except EngineError as exc:
        raise CLIError(f"--{exc}") from None
    d = res.to_dict()
    if args.json:
        print_json(d)
        return 0
    unit = ("m/s^2 (worst guaranteed acceleration)" if study.objective["kind"] == "max-accel"
            else f"N m (motor torque, {study.objective['rule']} rule)")
    print(f"{args.study}: {res.evaluations} designs in {res.generations} generations, {res.elapsed:.3g} s on "
          f"{res.cores} core(s) ({res.engine}); {res.message}")
    print("best: " + ", ".join(f"{k}={_fmt(v)}" for k, v in res.parameters.items()))
    print(f"value: {'none' if res.value is None else format(res.value, '.6g')} {unit}; status {res.status}")
    if res.engine_note is not None and parallel_asked(engine):
        print(f"engine: {res.engine_note}")
    if log is not None:
        print(f"log: {log}")
    return 0


def _fmt(v):
    return "[" + ", ".join(f"{x:.6g}" for x in v) + "]" if isinstance(v, list) else f"{v:.6g}"
