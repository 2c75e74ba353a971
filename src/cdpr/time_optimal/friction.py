"""Drive-train friction in the time-optimal motion: the Coulomb pass with the exact signs (and the
band where the drums rest), then the convex-concave iteration for viscous friction
(``_friction_passes``, :data:`FRICTION_MAX_PASSES`, :data:`FRICTION_RTOL`;
``docs/theory/friction.md``)."""

from __future__ import annotations

import numpy as np

from ..formulation import FrictionLines
from .result import TimeOptimalMotion

__all__ = ["FRICTION_MAX_PASSES", "FRICTION_RTOL"]

#: The convex-concave iteration of the time-optimal motion with viscous friction: largest number
#: of passes, and the relative change of the duration at which it stops.
FRICTION_MAX_PASSES = 8
FRICTION_RTOL = 1e-4


def _duration(pieces, grids) -> float:
    return float(sum(np.sum(2.0 * np.diff(g) / (pc.speed[:-1] + pc.speed[1:])) for pc, g in zip(pieces, grids)))


def _friction_passes(provider, samples, grids, margin, solve_pieces):
    """The pieces with drive-train friction (``docs/theory/friction.md``), and the result fields.

    Every grid point inside a piece has ``s_dot > 0``: the sign of each drum speed is that of its
    drum rate, the Coulomb torque a constant offset; at a piece's ends the drums are at rest, the
    whole band (and no viscous torque). Coulomb friction alone: one pass, exact. With viscous
    friction the rows of pass ``j + 1`` are linearised at the profile ``x_j`` of pass ``j``
    (:meth:`cdpr.formulation.FrictionLines.around`: the tangent where the term costs torque, the
    chords on ``[0, x_j]`` and ``[x_j, x_max]`` where it helps), conservative on ``[0, x_max]`` and
    exact at ``x_j``: each pass is admissible, and the previous profile is admissible in the next
    one, so the durations do not increase. The first linearisation is at the Coulomb-only profile
    (which itself is not admissible and is not returned); ``x_max`` is four times the squared
    speed limit of that pass.

    A grid point inside a piece is at rest only if no motion through it at a positive speed is
    admissible (its controllable set or speed limit is ``{0}``); its rows, those of a moving drum,
    would then be used at ``x = 0``, where the Coulomb torque is the whole band. Every pass checks
    for such points and solves again with them at rest (the band, ``x`` held at 0 with viscous
    friction) until none is left moving: the rows of every point are those of its state.
    """
    rows = [provider.with_lines(smp, margin) for smp in samples]
    ends = []
    for g in grids:
        e = np.zeros(g.size, dtype=bool)
        e[0] = e[-1] = True
        ends.append(e)

    def settled(make_lines, rest):
        """The pieces with ``rest`` grown by the interior points they stop at, and that ``rest``."""
        while True:
            pieces = solve_pieces([r(make_lines(i, e)) for i, (r, e) in enumerate(zip(rows, rest))])
            if isinstance(pieces, TimeOptimalMotion):
                return pieces, rest
            grown = [e | (pc.speed == 0.0) for e, pc in zip(rest, pieces)]
            if all(np.array_equal(a, b) for a, b in zip(grown, rest)):
                return pieces, rest
            rest = grown

    pieces, rest = settled(lambda i, e: FrictionLines.coulomb_only(e.size, rest=e), ends)
    robot = provider.robot
    if not np.any(robot.friction_viscous > 0) or isinstance(pieces, TimeOptimalMotion):
        return pieces, {"friction_exact": True}
    x_max = []
    for pc in pieces:
        lim2 = pc.limit**2
        top = float(np.max(pc.speed**2)) if pc.speed.size else 1.0
        x_max.append(np.where(np.isfinite(lim2), 4.0 * lim2, 16.0 * max(top, 1e-300)))
    prev, durations, change = pieces, [], np.inf
    for _ in range(FRICTION_MAX_PASSES):
        xps = [pc.speed**2 for pc in prev]

        def lines(i, e, xps=xps):
            # at rest: the band; inside a piece (x = 0 in the previous pass, or stopped at in this
            # one) x is held at 0 there (a piece's ends are at rest by construction)
            xp = np.where(e, 0.0, xps[i])
            floor = 1e-6 * max(float(np.max(xp)), 1e-300)
            held = e & ~ends[i]
            return FrictionLines.around(xp, np.where(held, 0.0, x_max[i]), rest=e, tangent=np.maximum(xp, floor))

        new, _ = settled(lines, [e | (x == 0.0) for e, x in zip(ends, xps)])
        if isinstance(new, TimeOptimalMotion):
            if not durations:
                return new, {}
            break  # keep the last admissible pass
        T = _duration(new, grids)
        if durations:
            change = abs(durations[-1] - T) / T
        durations.append(T)
        prev = new
        if change <= FRICTION_RTOL:
            break
    return prev, {"friction_exact": False, "iterations": len(durations),
                  "convergence": float(change) if len(durations) > 1 else float("nan"),
                  "pass_durations": tuple(durations)}


