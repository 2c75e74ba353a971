"""The options of every command that fans out: ``--jobs``, ``--scheduler``, ``--workers`` (see
:mod:`cdpr.engine`), and the progress line on stderr."""

from __future__ import annotations

import sys

from .common import CLIError


def add_engine_arguments(parser, jobs: bool = True) -> None:
    """``--jobs J`` (local processes), ``--scheduler ADDRESS`` or ``--workers N`` (Dask), ``--quiet``."""
    if jobs:
        parser.add_argument("--jobs", default="1", metavar="J", help="local worker processes (default 1)")
    g = parser.add_mutually_exclusive_group()
    g.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run the tasks on a running Dask scheduler, e.g. tcp://host:8786 (needs cdpr[dask])")
    g.add_argument("--workers", default=None, metavar="N",
                   help="run the tasks on a local Dask cluster of N worker processes (needs cdpr[dask])")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")


def engine_options(args) -> dict:
    """``{'jobs', 'scheduler', 'workers'}`` checked, for :class:`cdpr.engine.Engine`."""
    from ..engine import Engine, EngineError
    from .common import positive_int

    jobs = positive_int("--jobs", getattr(args, "jobs", "1"), maximum=256)
    workers = None if args.workers is None else positive_int("--workers", args.workers, maximum=4096)
    scheduler = args.scheduler
    if scheduler is not None and not scheduler.strip():
        raise CLIError("--scheduler: expected an address such as tcp://host:8786, got ''")
    try:
        Engine(jobs=jobs, scheduler=scheduler, workers=workers)
    except EngineError as exc:
        raise CLIError(f"--{exc}") from None
    return {"jobs": jobs, "scheduler": scheduler, "workers": workers}


def progress_for(args, label: str, unit: str = "cases"):
    """A :class:`cdpr.engine.Progress` on stderr, or None with ``--quiet`` or when stderr is not a terminal."""
    from ..engine import Progress

    if args.quiet or not sys.stderr.isatty():
        return None
    return Progress(label, unit)
