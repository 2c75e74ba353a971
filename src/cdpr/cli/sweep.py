"""``cdpr sweep``: parameter sweeps, split across jobs and merged (see :mod:`cdpr.sweep`).

``cdpr sweep run SWEEP.yaml --out results.jsonl [--shard I/N] [--jobs J | --scheduler ADDRESS |
--workers N]`` runs the cases of a shard not yet in the results file (in local processes, or on
Dask: a running scheduler or a local cluster), with cases done / total, rate and time left on
stderr; ``cdpr sweep merge results-*.jsonl --csv table.csv`` joins the
files of the shards into one table, one row per case. On a cluster, job ``I`` of an array of
``N`` runs ``--shard I/N`` with its own ``--out``.
"""

from __future__ import annotations

from ._engine import add_engine_arguments
from .common import CLIError, output_file


def register(sub):
    p = sub.add_parser("sweep", help="parameter sweeps: run (one shard of) a sweep file, merge the results")
    inner = p.add_subparsers(dest="sweep_command", metavar="ACTION", parser_class=type(p))
    inner.required = True
    r = inner.add_parser("run", help="run the cases of a sweep file (or of one shard) not yet in --out")
    r.add_argument("spec", metavar="SWEEP", help="sweep file (YAML, format cdpr-sweep/1)")
    r.add_argument("--out", required=True, metavar="FILE", help="results file (JSON lines), created or continued")
    r.add_argument("--shard", default="0/1", metavar="I/N", help="take the cases k with k %% N == I (default 0/1)")
    add_engine_arguments(r, batch="cases")
    r.set_defaults(run=run)
    m = inner.add_parser("merge", help="join results files into one CSV table")
    m.add_argument("files", nargs="+", metavar="FILE", help="results files (JSON lines)")
    m.add_argument("--csv", required=True, metavar="FILE", help="the table to write")
    m.add_argument("--force", action="store_true", help="overwrite an existing table")
    m.set_defaults(run=merge)


def _shard(text: str) -> tuple[int, int]:
    import re

    from ..robot import _show

    # ASCII digits only: int() would also take ' 0', '0_0' and other scripts' digits
    m = re.fullmatch(r"([0-9]{1,9})/([0-9]{1,9})", str(text))
    if m is None:
        raise CLIError(f"--shard: expected I/N with whole numbers (digits 0-9), got {_show(text)}")
    i, n = int(m.group(1)), int(m.group(2))
    if n < 1 or not 0 <= i < n:
        raise CLIError(f"--shard: expected I/N with 0 <= I < N, got {_show(text)}")
    return i, n


def run(args) -> int:
    from ..engine import EngineError
    from ..sweep import SweepError, _bad_lines_message, load_sweep, run_sweep
    from ._engine import engine_options, parallel_asked, progress_for

    shard = _shard(args.shard)
    engine = engine_options(args)
    try:
        spec = load_sweep(args.spec)
        summary = run_sweep(spec, args.out, shard=shard, progress=progress_for(args, "cdpr sweep"), **engine)
    except SweepError as exc:
        raise CLIError(str(exc)) from None
    except EngineError as exc:
        raise CLIError(f"--{exc}") from None
    if summary["bad_lines"]:
        _warn(_bad_lines_message(args.out, summary["bad_lines"]))
    print(f"{args.spec}: shard {shard[0]}/{shard[1]}: {summary['cases']} of {spec.size} cases, "
          f"{summary['skipped']} already in {args.out}, {summary['ran']} run")
    if summary.get("engine") is not None and parallel_asked(engine):
        print(f"engine: {summary['engine']}")
    return 0


def _warn(message: str) -> None:
    from . import print_error

    print_error(f"cdpr sweep: warning: {message}")


def merge(args) -> int:
    from pathlib import Path

    from ..files import csv_text, write_text
    from ..sweep import SweepError, merge_results

    for f in args.files:
        if not Path(f).exists():
            raise CLIError(f"FILE: {f}: no such file")
    out = output_file("--csv", args.csv, args.force)
    try:
        records = merge_results(args.files, report=_warn)
    except SweepError as exc:
        raise CLIError(str(exc)) from None
    params = list(dict.fromkeys(k for r in records for k in r["parameters"]))
    results = list(dict.fromkeys(k for r in records for k in r["results"]))
    headers = ["case"] + params + ["status"] + results
    columns = [[r["case"] for r in records]]
    columns += [[r["parameters"].get(k, "") for r in records] for k in params]
    columns += [[r["status"] for r in records]]
    columns += [[_cell(r["results"].get(k)) for r in records] for k in results]
    write_text(out, csv_text(headers, [[str(c) if isinstance(c, list) else c for c in col] for col in columns]))
    print(f"{out}: {len(records)} cases, {len(headers)} columns")
    return 0


def _cell(v):
    if v is None:
        return float("nan")
    if v == "inf":
        return float("inf")
    return v
