"""The memory bound of the batched analyses, and the refusal of a result that cannot fit in it.

The analyses batched over points (the index along a path, the workspace and stiffness maps, the
max-force index, tension distribution) work chunk by chunk
(:data:`cdpr.formulation.CHUNK_POINTS` points at a time), so their working memory does not grow
with the number of points; what grows is the result itself. A result estimated above
:data:`RESULT_BYTES` is refused before anything is computed, with one line naming the field, the
value and why, so that a whole run stays under :data:`MEMORY_BOUND`.

The commands whose work does not scale with a result (a bisection of law checks, a design
search, an integration) estimate it before starting, in the count that costs (index points
evaluated, integrator steps), and refuse above a bound the same way (:func:`check_work`):
:data:`WORK_POINTS` index points, as many as the largest ``--points`` of one index run, and
:data:`MAX_STEPS` integrator steps.
"""

from __future__ import annotations

__all__ = ["MEMORY_BOUND", "RESULT_BYTES", "WORK_POINTS", "MAX_STEPS", "ResultTooLarge", "index_result_bytes",
           "check_result_size", "check_bytes", "check_work", "LazyRows"]

#: The peak memory (resident set) a run of the command line stays under, whatever its size [bytes].
MEMORY_BOUND = 1 << 30
#: The largest result an analysis accepts to build [bytes]: the bound less the interpreter, the
#: libraries and one chunk's working memory.
RESULT_BYTES = 640 << 20
#: The most index points (one tension-and-torque LP family each) a command evaluates in one run,
#: over all its law checks or designs: as many as the largest ``--points`` of one index run.
WORK_POINTS = 10**6
#: The most integrator steps a simulation on elastic cables takes (an estimate made before it
#: starts; a step is 12 evaluations of a right-hand side of a few small products, about 5 ms).
MAX_STEPS = 20_000


class ResultTooLarge(ValueError):
    """A result that would not fit in the memory bound (the command line's exit status 2)."""


def index_result_bytes(N: int, m: int, d: int = 3) -> int:
    """Bytes of a guaranteed-acceleration result at ``N`` points of ``m`` cables (its four families
    of tensions, torques and active limits, the values, positions and status)."""
    per_point = 4 * (2 * 8 * m + m + 8) + 8 * (1 + 2 * d) + 64
    return int(N) * per_point


def check_result_size(field: str, N: int, m: int, d: int = 3) -> None:
    """Refuse (``ValueError``, one line) ``N`` points whose result would not fit in :data:`RESULT_BYTES`."""
    need = index_result_bytes(N, m, d)
    if need > RESULT_BYTES:
        raise ResultTooLarge(f"{field}: {int(N)} points of {m} cables need a result of {need / 2**20:.0f} MB, more than "
                         f"the {RESULT_BYTES >> 20} MB an analysis may take (memory bound "
                         f"{MEMORY_BOUND >> 30} GB); use fewer points or split the path")


def check_bytes(field: str, what: str, need: float, hint: str) -> None:
    """Refuse (:class:`ResultTooLarge`, one line) a result of ``need`` bytes above :data:`RESULT_BYTES`;
    ``what`` says what holds them (``"1000 x 1000 x 1000 positions x 27 orientations"``)."""
    if need > RESULT_BYTES:
        raise ResultTooLarge(f"{field}: {what} need a result of {need / 2**20:.0f} MB, more than the "
                             f"{RESULT_BYTES >> 20} MB an analysis may take (memory bound {MEMORY_BOUND >> 30} GB); {hint}")


def check_work(field: str, what: str, need: float, bound: float, unit: str, hint: str, at_least: bool = False) -> None:
    """Refuse (:class:`ResultTooLarge`, one line) work estimated at ``need`` ``unit`` above ``bound``;
    ``what`` is the value and what it implies (``"--samples 1000000 over 23 law checks"``);
    ``at_least`` where ``need`` is a lower bound of the work."""
    if need > bound:
        def show(x):
            return f"{x:.3g}" if x >= 1e9 or x != int(x) else str(int(x))

        raise ResultTooLarge(f"{field}: {what} would need {'at least' if at_least else 'about'} {show(need)} {unit}, "
                             f"more than the {show(bound)} a "
                             f"run may take; {hint}")


class LazyRows:
    """A list of ``n`` rows made on demand by ``make(start, stop)`` (a list of rows), so that a
    per-point list of a large result (the active limits' names at each point) is streamed to the
    output chunk by chunk instead of held whole. Compares, iterates and indexes like the list."""

    def __init__(self, n: int, make):
        self._n, self._make = int(n), make

    def __len__(self) -> int:
        return self._n

    def __getitem__(self, i):
        if isinstance(i, slice):
            a, b, step = i.indices(self._n)
            rows = self._make(a, b) if b > a else []
            return rows if step == 1 else rows[::step]
        j = range(self._n)[i]
        return self._make(j, j + 1)[0]

    def __iter__(self):
        for a in range(0, self._n, 4096):
            yield from self._make(a, min(a + 4096, self._n))

    def __eq__(self, other):
        return list(self) == list(other)

    def __repr__(self) -> str:
        return f"LazyRows({self._n} rows)"

    def tolist(self) -> list:
        return list(self)
