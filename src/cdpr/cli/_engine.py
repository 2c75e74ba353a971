"""The options of every command that fans out: ``--jobs``, ``--scheduler``, ``--workers`` (see
:mod:`cdpr.engine`), and the progress line on stderr."""

from __future__ import annotations

import sys

from .common import CLIError


def add_engine_arguments(parser, jobs: bool = True, batch: str | None = "items") -> None:
    """``--jobs J`` (local processes), ``--scheduler ADDRESS`` or ``--workers N`` (Dask), ``--batch B``
    (``batch`` the word for the items, None for no option), ``--quiet``."""
    if jobs:
        parser.add_argument("--jobs", default="1", metavar="J", help="local worker processes (default 1)")
    if batch is not None:
        parser.add_argument("--batch", default="auto", metavar="B",
                            help=f"{batch} per task, or auto (default): tasks of about a second of measured cost, "
                                 "and serially when the workers would not repay their start")
    g = parser.add_mutually_exclusive_group()
    g.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run the tasks on a running Dask scheduler, e.g. tcp://host:8786 (needs cdpr[dask])")
    g.add_argument("--workers", default=None, metavar="N",
                   help="run the tasks on a local Dask cluster of N worker processes (needs cdpr[dask])")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")


def batch_option(option: str, text, what: str = "items") -> int | str:
    """``auto`` or a whole number >= 1 (the ``what`` per task of ``option``)."""
    from ..robot import _show
    from .common import positive_int

    if text == "auto":
        return "auto"
    try:
        return positive_int(option, text)
    except CLIError:
        raise CLIError(f"{option}: expected auto or a whole number >= 1 of {what} per task, got {_show(text)}") from None


def engine_options(args) -> dict:
    """``{'jobs', 'scheduler', 'workers'}`` checked (and ``'batch'`` where the command has
    ``--batch``), for :class:`cdpr.engine.Engine`."""
    from ..engine import Engine, EngineError
    from .common import positive_int

    jobs = positive_int("--jobs", getattr(args, "jobs", "1"), maximum=256)
    workers = None if args.workers is None else positive_int("--workers", args.workers, maximum=4096)
    scheduler = args.scheduler
    if scheduler is not None and not scheduler.strip():
        raise CLIError("--scheduler: expected an address such as tcp://host:8786, got ''")
    extra = {"batch": batch_option("--batch", args.batch)} if getattr(args, "batch", None) is not None else {}
    try:
        Engine(jobs=jobs, scheduler=scheduler, workers=workers, **extra)
    except EngineError as exc:
        raise CLIError(f"--{exc}") from None
    return {"jobs": jobs, "scheduler": scheduler, "workers": workers, **extra}


def parallel_asked(engine: dict) -> bool:
    """Whether the options ask for workers (so the command says how its job ran)."""
    return engine["jobs"] > 1 or engine["scheduler"] is not None or engine["workers"] is not None


def progress_for(args, label: str, unit: str = "cases"):
    """A :class:`cdpr.engine.Progress` on stderr, or None with ``--quiet`` or when stderr is not a terminal."""
    from ..engine import Progress

    if args.quiet or not sys.stderr.isatty():
        return None
    return Progress(label, unit)
