"""The memory bound of the batched analyses, and the refusal of a result that cannot fit in it.

The analyses batched over points (the index along a path, the workspace and stiffness maps, the
max-force index, tension distribution) work chunk by chunk
(:data:`cdpr.formulation.CHUNK_POINTS` points at a time), so their working memory does not grow
with the number of points; what grows is the result itself. A result estimated above
:data:`RESULT_BYTES` is refused before anything is computed, with one line naming the field, the
value and why, so that a whole run stays under :data:`MEMORY_BOUND`.
"""

from __future__ import annotations

__all__ = ["MEMORY_BOUND", "RESULT_BYTES", "ResultTooLarge", "index_result_bytes", "check_result_size", "LazyRows"]

#: The peak memory (resident set) a run of the command line stays under, whatever its size [bytes].
MEMORY_BOUND = 1 << 30
#: The largest result an analysis accepts to build [bytes]: the bound less the interpreter, the
#: libraries and one chunk's working memory.
RESULT_BYTES = 640 << 20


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
