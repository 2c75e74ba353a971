r"""Where the tasks of a sweep, a map or a design search run: serially, in local processes, or on Dask.

One seam for every job that fans out. :func:`map_tasks` maps a picklable function over work items
and yields ``(i, result)`` as each task completes (the order of completion, not of the items):

* serially in this process (the default, ``jobs=1``);
* in ``jobs`` local processes (:mod:`multiprocessing`, spawned);
* on Dask (:mod:`dask.distributed`, the optional extra ``pip install cdpr[dask]``): a running
  scheduler at ``scheduler`` (``tcp://host:8786``, started by ``dask scheduler``, by
  dask-jobqueue on a SLURM cluster, ...), or a ``LocalCluster`` of ``workers`` processes with one
  thread each. The scheduler retries the task of a lost worker on another one; each task's result
  comes back once.

The task function and the items must be picklable (functions defined at the top level of a
module). Tasks are sized by what they cost (``batch='auto'``, what the commands use): the engine
runs the first items in the caller and times them, then packs the others into tasks of about
:data:`TASK_SECONDS` each (at least two a worker), ships data every task shares once
(``shared=``: a pool initializer, or Dask's ``scatter``), starts its workers once per command,
warmed with the modules the first items needed, and runs the job serially, saying so
(:attr:`Engine.note`), when its measured cost would not repay the workers' start
(:meth:`Engine.plan`). Results do not depend on the engine, to the bit: the
same function runs on the same items, in the caller's mode of the compiled kernels
(:mod:`cdpr._numba`).

:class:`Engine` holds the pool or the Dask client open across several maps (a design search maps
one population per generation); ``Engine(...)(func, items)`` is an ordered map, the form
:func:`scipy.optimize.differential_evolution` takes as ``workers``.

``import cdpr`` does not import this module's Dask dependency: it is imported when an engine on
Dask starts.
"""

from __future__ import annotations

import math
import sys
import time

__all__ = ["Engine", "EngineError", "Plan", "map_tasks", "Progress", "dask_available"]


#: How long a client tries to reach a running scheduler before giving up (a Dask duration).
CONNECT_TIMEOUT = "10s"

#: The length of a task the automatic batching aims at [s]: long beside a task's own cost on the
#: engine (pickling, a Dask round trip of about 16 ms), short enough to share the work out.
TASK_SECONDS = 1.0
#: The estimated start of the workers before they take tasks [s]: spawning the processes and
#: importing cdpr, numpy and scipy in them (``processes``), a Dask ``LocalCluster`` (``local``,
#: 7.3 s measured for 2 workers with cdpr imported on a loaded 2-core machine), the import in the
#: workers of a running scheduler (``scheduler``).
START_SECONDS = {"processes": 2.5, "local": 6.0, "scheduler": 1.5}
#: Added to the start when the compiled kernels are in use: numba and its cached kernels load in
#: every worker (:mod:`cdpr._numba`).
KERNEL_SECONDS = 1.0
#: The engine's own cost of a task [s] (pickling, scheduling), on top of its items.
TASK_OVERHEAD = {"processes": 0.005, "dask": 0.02}
#: The predicted speed-up below which a job runs serially (the estimates are rough: a job that
#: would gain less is not worth the risk of running slower).
MIN_SPEEDUP = 1.25
#: The automatic batching times the first two items in the caller and takes the second's time
#: (the first one imports the modules the items need: 1.8 s against 1.0 s for a case of the
#: shipped sweep on a loaded machine); only a first item longer than this [s] decides alone.
PROBE_SECONDS = 5.0


class EngineError(ValueError):
    """A bad engine option (one line naming the option and the value)."""


def dask_available() -> bool:
    """Whether :mod:`dask.distributed` can be imported."""
    import importlib.util

    return importlib.util.find_spec("dask") is not None and importlib.util.find_spec("distributed") is not None


#: The shared data a local worker process received once (its pool initializer), by token.
_SHARED: dict = {}


def _warm(modules) -> int:
    """Import ``modules`` (names) in a worker before it takes tasks; those that fail are left to
    the task (which raises its own error). Returns how many were imported."""
    import importlib

    n = 0
    for name in modules:
        try:
            importlib.import_module(name)
            n += 1
        except Exception:  # noqa: BLE001 - a worker without an optional module: the task says so
            pass
    return n


def _init_process(modules, shared) -> None:
    """A local worker's initializer: the modules the tasks need, and the data they share."""
    _warm(modules)
    _SHARED.update(shared)


def _modules_in_use() -> list[str]:
    """The modules a worker should import before its first task: those of cdpr and scipy that
    this process has imported (the first items ran here), and the compiled kernels it loaded."""
    from . import _numba

    pattern = ("cdpr.", "scipy.")
    names = [m for m in sys.modules if m.startswith(pattern) and not any(p.startswith("_") for p in m.split("."))
             and not m.startswith(("cdpr.cli", "cdpr.plotting"))]
    names += [m for m, mod in _numba._LOADED.items() if mod is not None]
    return sorted(set(names))


class _Batch:
    """A task: ``func`` over a batch of items, in the caller's mode of the compiled kernels
    (:mod:`cdpr._numba`; a worker's own default, 'on', would otherwise pick other algorithms than
    the caller's, 'auto' on the command line, and give other bits for the same case), with the
    shared data first when there is some (``token``: the copy a local worker received once;
    ``shared``: the data itself, or a Dask future resolved on the worker)."""

    def __init__(self, func, mode: str, token=None):
        self.func, self.mode, self.token = func, mode, token

    def __call__(self, batch, shared=None):
        from . import _numba

        start, items = batch[0], batch[1]
        if self.token is not None:
            shared = _SHARED[self.token] if len(batch) < 3 else batch[2]
        with _numba.mode(self.mode):
            if self.token is None and shared is None:
                return start, [self.func(x) for x in items]
            return start, [self.func(shared, x) for x in items]


class Plan:
    """How a job runs: ``batch`` items a task, in parallel or serially, and why (:attr:`note`).

    Attributes
    ----------
    items : int
        Items still to run when the plan was made.
    seconds : float
        The measured cost of one item [s].
    batch : int
        Items per task.
    parallel : bool
        Whether the items run on the workers (else in the caller, serially).
    serial_seconds, parallel_seconds : float
        The predicted times of both [s] (the parallel one with the workers' start).
    note : str
        One sentence saying how the job runs and why.
    """

    def __init__(self, items, seconds, batch, parallel, serial_seconds, parallel_seconds, note):
        self.items, self.seconds, self.batch, self.parallel = items, seconds, batch, parallel
        self.serial_seconds, self.parallel_seconds, self.note = serial_seconds, parallel_seconds, note

    def __repr__(self) -> str:
        return f"Plan(batch={self.batch}, parallel={self.parallel}, note={self.note!r})"


#: The Dask transports a scheduler address may name; ``host:port`` alone means tcp.
SCHEMES = ("tcp", "tls", "ws", "wss", "ucx", "inproc")


def _first_line(exc) -> str:
    text = str(exc).strip().splitlines()
    return text[0][:200] if text else ""


def _check_scheme(address: str) -> None:
    """Refuse, before anything runs, an address whose transport cannot work here: an unknown
    scheme, TLS without Dask's TLS settings, UCX without its package."""
    scheme = address.split("://", 1)[0].lower() if "://" in address else "tcp"
    if scheme not in SCHEMES:
        raise EngineError(f"scheduler: unknown transport {scheme!r} in {address!r}; expected one of "
                          + ", ".join(f"{x}://" for x in SCHEMES))
    if scheme in ("tls", "wss"):
        import dask

        if not dask.config.get("distributed.comm.tls.client.cert", None):
            raise EngineError(f"scheduler: {address!r} needs Dask's TLS settings (distributed.comm.tls.ca-file, "
                              "distributed.comm.tls.client.cert and .key in the Dask configuration), and none is set")
    if scheme == "ucx":
        import importlib.util

        if importlib.util.find_spec("distributed_ucxx") is None:
            raise EngineError(f"scheduler: {address!r} needs UCX (pip install distributed-ucxx), which is not installed")


class Engine:
    """An open engine: serial, local processes, or a Dask client.

    Parameters
    ----------
    jobs : int
        Local worker processes (1: serial, in this process). Ignored on Dask.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``).
    workers : int, optional
        Start a Dask ``LocalCluster`` with this many worker processes (one thread each).
    batch : int or 'auto'
        Items per task: a whole number (every job on the workers asked for, whatever its size),
        or ``'auto'``: sized by the measured cost of the first items (:meth:`plan`), and the
        job run serially when the workers would not repay their start (:attr:`note` says so).
    unit : str
        What the items are, in :attr:`note` (``'cases'``, ``'designs'``).

    Use it as a context manager; :meth:`close` stops what it started (never a scheduler it
    connected to). The workers start once, at the first map that needs them, and serve every
    later map of the engine (a design search maps one population per generation).

    Attributes
    ----------
    note : str or None
        How the last job ran and why (the plan's sentence), once a map has run.
    """

    def __init__(self, jobs: int = 1, scheduler: str | None = None, workers: int | None = None,
                 batch: int | str = 1, unit: str = "items"):
        if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
            raise EngineError(f"jobs: expected a whole number >= 1, got {jobs!r}")
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
            raise EngineError(f"workers: expected a whole number >= 1, got {workers!r}")
        if scheduler is not None and workers is not None:
            raise EngineError("scheduler: give a scheduler address or a number of local workers, not both")
        if scheduler is not None and (not isinstance(scheduler, str) or not scheduler.strip()):
            raise EngineError(f"scheduler: expected an address such as tcp://host:8786, got {scheduler!r}")
        if batch != "auto" and (isinstance(batch, bool) or not isinstance(batch, int) or batch < 1):
            raise EngineError(f"batch: expected a whole number >= 1 of items per task or 'auto', got {batch!r}")
        self.jobs, self.scheduler, self.workers, self.batch, self.unit = jobs, scheduler, workers, batch, unit
        self.kind = "dask" if (scheduler is not None or workers is not None) else ("processes" if jobs > 1 else "serial")
        self._client = self._cluster = self._pool = None
        self._plan = None  # the plan of batch='auto', made at the first map and kept for the later ones
        self._serial = False  # the plan chose to run serially
        self._followed = False  # the caller made the plan and cut the items into tasks itself
        self._shared = {}  # id(shared data) -> (the data, its token or Dask future)
        self._modules = None  # what the workers imported before their first task
        self._warmed = False  # the Dask workers there imported them
        self.note = None
        if self.kind == "dask" and not dask_available():
            opt = "scheduler" if scheduler is not None else "workers"
            raise EngineError(f"{opt}: needs dask.distributed, which is not installed (pip install 'cdpr[dask]')")
        if scheduler is not None:
            _check_scheme(scheduler)

    # ------------------------------------------------------------------ life cycle
    def __enter__(self):
        if self.batch != "auto" or self.scheduler is not None:  # a scheduler out of reach: said before any work
            self.start()
        return self

    def __exit__(self, *exc):
        self.close()

    def start(self) -> "Engine":
        """Connect to the scheduler or start the local cluster (Dask only; processes start at the
        first map)."""
        if self.kind != "dask" or self._client is not None:
            return self
        from distributed import Client, LocalCluster

        if self.scheduler is not None:
            try:
                self._client = Client(self.scheduler, timeout=CONNECT_TIMEOUT)
            except Exception as exc:  # whatever the comm layer raises (OSError, TimeoutError, TypeError of a
                # transport set up wrongly, ...): one line, never a traceback
                raise EngineError(f"scheduler: cannot connect to {self.scheduler!r} "
                                  f"({type(exc).__name__}: {_first_line(exc)})") from None
        else:
            self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                         dashboard_address=":0")  # any free port: no warning about 8787
            self._client = Client(self._cluster)
        return self

    def close(self) -> None:
        """Stop the pool, the client and a local cluster this engine started."""
        if self._pool is not None:
            self._pool.terminate()
            self._pool.join()
            self._pool = None
        if self._client is not None:
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None
        self._shared, self._warmed = {}, False

    @property
    def cores(self) -> int:
        """Worker slots: 1 serial (or a job the plan ran serially), ``jobs`` processes, the Dask
        cluster's threads (a local cluster's ``workers`` before it starts)."""
        if self.kind == "serial" or self._serial:
            return 1
        if self.kind == "processes":
            return self.jobs
        if self._client is None and self.workers is not None:
            return self.workers
        self.start()
        return max(1, sum(self._client.nthreads().values()))

    @property
    def used(self) -> str:
        """Where the tasks ran: ``'serial'`` (asked, or chosen by the plan), ``'processes'``, ``'dask'``."""
        return "serial" if self._serial else self.kind

    # ------------------------------------------------------------------ planning
    def _start_seconds(self) -> float:
        """The estimated start of the workers still to come [s]."""
        if self.kind == "processes":
            start = 0.0 if self._pool is not None else START_SECONDS["processes"]
        elif self.scheduler is not None:
            start = 0.0 if self._modules is not None else START_SECONDS["scheduler"]
        else:
            start = 0.0 if self._client is not None else START_SECONDS["local"]
        from . import _numba

        if start and any(mod is not None for mod in _numba._LOADED.values()):
            start += KERNEL_SECONDS
        return start

    def plan(self, items: int, seconds: float, cores: int | None = None, *, call: float = 0.0,
             serial_batch: int | None = None, unit: str | None = None) -> Plan:
        """How ``items`` items of ``seconds`` each [s] would best run on this engine.

        Tasks of about :data:`TASK_SECONDS` (at least two a worker); in parallel only when the
        predicted time, the workers' start (:data:`START_SECONDS`, none once they run) and each
        task's cost (:data:`TASK_OVERHEAD`) included, beats the serial time by
        :data:`MIN_SPEEDUP` at least.

        ``call`` [s] is a fixed cost of each call over a batch of items, whatever its size (the
        orientation workspace's tension distributions and index problems are set up once a call
        and orientation): a task then takes enough items for that cost to be a quarter of it at
        most, and serially ``serial_batch`` items a call (all in one by default). ``unit`` names
        the items in the note (the engine's ``unit`` by default).
        """
        unit = self.unit if unit is None else unit
        pending = False
        if cores is None and self.kind == "dask" and self.scheduler is not None:
            self.start()
            cores = sum(self._client.nthreads().values())
            # a cluster whose workers are still queued (a batch system): the job goes to them, in
            # tasks sized for one worker, rather than to the machine the client runs on
            pending = cores == 0
            cores = max(cores, 1)
        cores = self.cores if cores is None else cores
        seconds = max(float(seconds), 1e-6)
        call = max(float(call), 0.0)
        batch = max(1, math.ceil(max(TASK_SECONDS - call, 3.0 * call) / seconds))
        batch = max(1, min(batch, math.ceil(items / (2 * cores))))
        tasks = math.ceil(items / batch) if items else 0
        serial = items * seconds + call * (math.ceil(items / (serial_batch or max(items, 1))) if items else 0)
        start = self._start_seconds()
        per_task = TASK_OVERHEAD["processes" if self.kind == "processes" else "dask"] + call
        parallel = start + (items * seconds + tasks * per_task) / cores + 0.5 * (call + batch * seconds)  # the tail
        who = (f"{cores} worker{'s' * (cores != 1)}")
        each = f"~{_sec(seconds)}" + (f" (and ~{_sec(call)} a call)" if call else "")
        if self.kind == "serial":
            return Plan(items, seconds, items or 1, False, serial, serial, "serial (one process)")
        if pending:
            note = (f"{items} {unit} of {each} in {tasks} tasks of {batch} on the scheduler's workers "
                    "(none had joined when the tasks were cut)")
            return Plan(items, seconds, batch, True, serial, parallel, note)
        if cores > 1 and serial >= MIN_SPEEDUP * parallel:
            note = (f"{items} {unit} of {each} in {tasks} tasks of {batch} on {who}: ~{_sec(parallel)} "
                    f"predicted against ~{_sec(serial)} serially")
            return Plan(items, seconds, batch, True, serial, parallel, note)
        why = (f"the ~{_sec(start)} start of {who}" if start else f"the spread over {who}")
        note = (f"ran serially: {items} {unit} of {each} (~{_sec(serial)} in all) would not repay {why} "
                f"(~{_sec(parallel)} predicted in parallel; a speed-up of {MIN_SPEEDUP:g}x at least is asked)")
        return Plan(items, seconds, batch, False, serial, parallel, note)

    def follow(self, plan: Plan) -> None:
        """Run the later maps as ``plan`` says (a caller that timed its items itself, cut them into
        ``plan.batch``-sized tasks and maps those one a task): serially if it says so."""
        self._plan, self._serial, self.note, self._followed = plan, not plan.parallel, plan.note, True

    # ------------------------------------------------------------------ maps
    def as_completed(self, func, items, *, shared=None, total: int | None = None):
        """Yield ``(i, func(items[i]))`` (``func(shared, items[i])`` with ``shared``) as each
        item completes.

        Parameters
        ----------
        func : callable
            Picklable (defined at the top level of a module).
        items : iterable
        shared : object, optional
            Data every item needs (a robot, a study): shipped to each worker once (a pool
            initializer, Dask's ``scatter``), not with every task.
        total : int, optional
            With ``batch='auto'``, the items the whole command will map on this engine (a design
            search's generations), for the decision to run serially; ``len(items)`` by default.

        A task that raises stops the iteration with its exception (the tasks still queued are
        cancelled when the generator is closed).
        """
        items = list(items)
        if not items:
            return
        call = func if shared is None else (lambda x: func(shared, x))
        first = 0
        if self.batch == "auto" and self.kind != "serial" and self._plan is None:
            # time the first items here: their results are kept, and their imports warm the workers
            spent, took = 0.0, None
            while first < min(2, len(items)) and spent < PROBE_SECONDS:
                t = time.perf_counter()
                result = call(items[first])
                took = time.perf_counter() - t
                spent += took
                yield first, result
                first += 1
            rest = max((len(items) if total is None else total) - first, len(items) - first)
            self._plan = self.plan(rest, took)
            self._serial = not self._plan.parallel
            self.note = self._plan.note
        if self.kind == "serial" or self._serial or (self.kind == "processes" and len(items) - first == 1):
            if self.note is None:
                self.note = "serial (one process)" if self.kind == "serial" else "serial (one item)"
            for i in range(first, len(items)):
                yield i, call(items[i])
            return
        if self.batch != "auto":
            batch = self.batch
        elif self._followed:  # each item is a task the caller sized
            batch = 1
        else:
            batch = max(1, min(self._plan.batch, math.ceil((len(items) - first) / (2 * self.cores))))
        starts = list(range(first, len(items), batch))
        if self.batch != "auto" and self._plan is None:
            self.note = (f"{len(items)} {self.unit} in {len(starts)} task{'s' * (len(starts) != 1)} of {batch} "
                         f"on {self.cores} worker{'s' * (self.cores != 1)}")
        yield from self._run(func, items, starts, batch, shared)

    def _run(self, func, items, starts, batch, shared):
        from . import _numba

        mode = _numba.current_mode()
        if self._modules is None:
            self._modules = _modules_in_use()
        if self.kind == "processes":
            token, inline = None, False
            if shared is not None:
                if id(shared) in self._shared:  # the pool's workers hold it
                    token = self._shared[id(shared)][1]
                elif self._pool is None:  # the pool starts with it
                    token = f"{id(self)}-{len(self._shared)}"
                    self._shared[id(shared)] = (shared, token)
                else:  # a pool started with other data: this one goes with its tasks
                    token, inline = "inline", True
            task = _Batch(func, mode, token)
            if self._pool is None:
                import multiprocessing

                first = {token: shared} if token is not None else {}
                self._pool = multiprocessing.get_context("spawn").Pool(
                    self.jobs, initializer=_init_process, initargs=(self._modules, first))
            args = [(s, items[s:s + batch]) + ((shared,) if token is not None and inline else ()) for s in starts]
            for start, results in self._pool.imap_unordered(task, args):
                yield from enumerate(results, start)
            return
        self.start()
        from distributed import as_completed

        if not self._warmed:
            self._client.run(_warm, self._modules)  # the workers there now; a later one imports as it goes
            self._warmed = True
        extra = []
        if shared is not None:
            if id(shared) not in self._shared:
                # in a list: scatter would take a dict's items for named data of their own
                [fut] = self._client.scatter([shared], broadcast=True, hash=False)
                self._shared[id(shared)] = (shared, fut)
            extra = [self._shared[id(shared)][1]] * len(starts)
        task = _Batch(func, mode)
        args = [(s, items[s:s + batch]) for s in starts]
        futures = self._client.map(task, args, *([extra] if extra else []), pure=False)
        try:
            for fut in as_completed(futures):
                start, results = fut.result()
                fut.release()
                yield from enumerate(results, start)
        finally:
            self._client.cancel([f for f in futures if not f.done()])

    def map(self, func, items, *, shared=None, total: int | None = None) -> list:
        """``[func(x) for x in items]`` (``func(shared, x)`` with ``shared``), computed on the engine."""
        items = list(items)
        out = [None] * len(items)
        for i, r in self.as_completed(func, items, shared=shared, total=total):
            out[i] = r
        return out

    __call__ = map  # the ``workers=`` callable of scipy's optimisers


def _sec(seconds: float) -> str:
    if seconds < 0.1:
        return f"{seconds * 1e3:.2g} ms"
    return f"{seconds:.2g} s" if seconds < 10 else f"{seconds:.0f} s"


def map_tasks(func, items, *, jobs: int = 1, scheduler: str | None = None, workers: int | None = None,
              batch: int | str = 1, shared=None):
    """Map ``func`` over ``items`` serially, in local processes or on Dask; yield ``(i, result)``
    as each item completes (see the module docstring)."""
    with Engine(jobs=jobs, scheduler=scheduler, workers=workers, batch=batch) as engine:
        yield from engine.as_completed(func, items, shared=shared)


class Progress:
    """Cases done / total, rate and time left, on one line of a terminal (stderr).

    Call it as ``progress(done, total)``; it redraws at most every ``every`` seconds and always
    at the end.
    """

    def __init__(self, label: str, unit: str = "cases", stream=None, every: float = 0.5):
        self.label, self.unit, self.every = label, unit, every
        self.stream = sys.stderr if stream is None else stream
        self.t0 = time.monotonic()
        self._last = -math.inf

    def __call__(self, done: int, total: int) -> None:
        now = time.monotonic()
        if done < total and now - self._last < self.every:
            return
        self._last = now
        elapsed = now - self.t0
        rate = done / elapsed if elapsed > 0 else float("nan")
        eta = (total - done) / rate if rate > 0 else float("nan")
        text = (f"\r{self.label}: {done}/{total} {self.unit}, {rate:.3g}/s, "
                f"{_clock(elapsed)} elapsed, {_clock(eta)} left  ")
        print(text, end="" if done < total else "\n", file=self.stream, flush=True)


def _clock(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "--:--"
    s = int(round(seconds))
    h, rem = divmod(s, 3600)
    return f"{h}:{rem // 60:02d}:{rem % 60:02d}" if h else f"{rem // 60:02d}:{rem % 60:02d}"
