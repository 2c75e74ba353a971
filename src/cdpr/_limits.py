"""The memory bound of the batched analyses, and the refusal of a result that cannot fit in it.

The analyses batched over points (the index along a path, the workspace and stiffness maps, the
max-force index, tension distribution) work chunk by chunk
(:data:`cdpr.formulation.CHUNK_POINTS` points at a time), so their working memory does not grow
with the number of points; what grows is the result itself. A result estimated above
:data:`RESULT_BYTES` is refused before anything is computed, with one line naming the field, the
value and why, so that a whole run stays under :data:`MEMORY_BOUND`.
"""

from __future__ import annotations

__all__ = ["MEMORY_BOUND", "RESULT_BYTES", "index_result_bytes", "check_result_size"]

#: The peak memory (resident set) a run of the command line stays under, whatever its size [bytes].
MEMORY_BOUND = 1 << 30
#: The largest result an analysis accepts to build [bytes]: the bound less the interpreter, the
#: libraries and one chunk's working memory.
RESULT_BYTES = 640 << 20


def index_result_bytes(N: int, m: int, d: int = 3) -> int:
    """Bytes of a guaranteed-acceleration result at ``N`` points of ``m`` cables (its four families
    of tensions, torques and active limits, the values, positions and status)."""
    per_point = 4 * (2 * 8 * m + m + 8) + 8 * (1 + 2 * d) + 64
    return int(N) * per_point


def check_result_size(field: str, N: int, m: int, d: int = 3) -> None:
    """Refuse (``ValueError``, one line) ``N`` points whose result would not fit in :data:`RESULT_BYTES`."""
    need = index_result_bytes(N, m, d)
    if need > RESULT_BYTES:
        raise ValueError(f"{field}: {int(N)} points of {m} cables need a result of {need / 2**20:.0f} MB, more than "
                         f"the {RESULT_BYTES >> 20} MB an analysis may take (memory bound "
                         f"{MEMORY_BOUND >> 30} GB); use fewer points or split the path")
