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
module); each task should be coarse (a case of a sweep, a chunk of positions), since a Dask task
costs about a millisecond of scheduling. Results do not depend on the engine, to the bit: the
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

__all__ = ["Engine", "EngineError", "map_tasks", "Progress", "dask_available"]


#: How long a client tries to reach a running scheduler before giving up (a Dask duration).
CONNECT_TIMEOUT = "10s"


class EngineError(ValueError):
    """A bad engine option (one line naming the option and the value)."""


def dask_available() -> bool:
    """Whether :mod:`dask.distributed` can be imported."""
    import importlib.util

    return importlib.util.find_spec("dask") is not None and importlib.util.find_spec("distributed") is not None


def _indexed(args):
    func, i, item = args
    return i, func(item)


class _InMode:
    """``func`` run in the compiled kernels' mode of the process that submitted it
    (:mod:`cdpr._numba`): a worker's own default ('on') would otherwise pick other algorithms
    than the caller's ('auto' on the command line) and give other bits for the same case."""

    def __init__(self, func, mode: str):
        self.func, self.mode = func, mode

    def __call__(self, item):
        from . import _numba

        with _numba.mode(self.mode):
            return self.func(item)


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

    Use it as a context manager; :meth:`close` stops what it started (never a scheduler it
    connected to).
    """

    def __init__(self, jobs: int = 1, scheduler: str | None = None, workers: int | None = None):
        if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
            raise EngineError(f"jobs: expected a whole number >= 1, got {jobs!r}")
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
            raise EngineError(f"workers: expected a whole number >= 1, got {workers!r}")
        if scheduler is not None and workers is not None:
            raise EngineError("scheduler: give a scheduler address or a number of local workers, not both")
        if scheduler is not None and (not isinstance(scheduler, str) or not scheduler.strip()):
            raise EngineError(f"scheduler: expected an address such as tcp://host:8786, got {scheduler!r}")
        self.jobs, self.scheduler, self.workers = jobs, scheduler, workers
        self.kind = "dask" if (scheduler is not None or workers is not None) else ("processes" if jobs > 1 else "serial")
        self._client = self._cluster = self._pool = None
        if self.kind == "dask" and not dask_available():
            opt = "scheduler" if scheduler is not None else "workers"
            raise EngineError(f"{opt}: needs dask.distributed, which is not installed (pip install 'cdpr[dask]')")
        if scheduler is not None:
            _check_scheme(scheduler)

    # ------------------------------------------------------------------ life cycle
    def __enter__(self):
        self.start()
        return self

    def __exit__(self, *exc):
        self.close()

    def start(self) -> "Engine":
        """Connect to the scheduler or start the local cluster (Dask only; processes start lazily)."""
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

    @property
    def cores(self) -> int:
        """Worker slots: 1 serial, ``jobs`` processes, the Dask cluster's threads."""
        if self.kind == "serial":
            return 1
        if self.kind == "processes":
            return self.jobs
        self.start()
        return max(1, sum(self._client.nthreads().values()))

    # ------------------------------------------------------------------ maps
    def as_completed(self, func, items):
        """Yield ``(i, func(items[i]))`` as each task completes.

        A task that raises stops the iteration with its exception (the tasks still queued are
        cancelled when the generator is closed).
        """
        items = list(items)
        if not items:
            return
        if self.kind == "serial" or (self.kind == "processes" and len(items) == 1):
            for i, item in enumerate(items):
                yield i, func(item)
            return
        from . import _numba

        func = _InMode(func, _numba.current_mode())
        if self.kind == "processes":
            if self._pool is None:
                import multiprocessing

                self._pool = multiprocessing.get_context("spawn").Pool(self.jobs)
            yield from self._pool.imap_unordered(_indexed, [(func, i, x) for i, x in enumerate(items)])
            return
        self.start()
        from distributed import as_completed

        futures = self._client.map(func, items, pure=False)
        where = {f.key: i for i, f in enumerate(futures)}
        try:
            for fut in as_completed(futures):
                i = where[fut.key]
                yield i, fut.result()
                fut.release()
        finally:
            self._client.cancel([f for f in futures if not f.done()])

    def map(self, func, items) -> list:
        """``[func(x) for x in items]``, computed on the engine."""
        items = list(items)
        out = [None] * len(items)
        for i, r in self.as_completed(func, items):
            out[i] = r
        return out

    __call__ = map  # the ``workers=`` callable of scipy's optimisers


def map_tasks(func, items, *, jobs: int = 1, scheduler: str | None = None, workers: int | None = None):
    """Map ``func`` over ``items`` serially, in local processes or on Dask; yield ``(i, result)``
    as each task completes (see the module docstring)."""
    with Engine(jobs=jobs, scheduler=scheduler, workers=workers) as engine:
        yield from engine.as_completed(func, items)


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
