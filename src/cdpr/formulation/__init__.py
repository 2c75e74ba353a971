r"""The constraints of a motion along a path, as linear rows in (path acceleration, squared speed).

This module is the seam between the physics and the algorithms: given a robot and a path sample
(:class:`cdpr.paths.PathSample`: ``p, p', p'', R, w', w''`` at N values of ``s``) it returns, at
each point, the linear constraints on ``z = [u, x, tau (, c)]`` with ``u = s_ddot`` the path
acceleration and ``x = s_dot^2`` the squared path speed, every limit of the cables and motors
included. The index (:mod:`cdpr.indices`), the time-optimal motion (:mod:`cdpr.time_optimal`) and
the law check (:mod:`cdpr.law_check`) only choose objectives and fix variables.

Notation at one point: ``q' = [p'; w']``, ``q'' = [p''; w'']``, ``M = diag(m 1, I_w)`` with
``I_w = R I R^T``, ``w_g = [m g; 0]``, ``r_i`` the attachment point relative to the centre of mass
(world frame), ``beta_i = p' + w' x r_i`` its velocity per unit path speed and
``gamma_i = p'' + w'' x r_i + w' x (w' x r_i)``, so that ``a_Bi = beta_i u + gamma_i x``. The
drum rate per unit path speed is ``k_i = -l_i'(s) / r_i = (u_i . beta_i) / r_i`` and its
derivative along the path ``k_i' = (u_i . gamma_i - (|beta_i|^2 - (u_i . beta_i)^2) / l_i) / r_i``,
so the drum acceleration is ``alpha_i = k_i u + k_i' x``.

:class:`FullModel` (variables ``[u, x, tau]``)
    Newton-Euler of the platform, ``S tau - M q' u - (M q'' + [0; w' x I_w w']) x = -w_g``
    (``n`` rows; no gyroscopic term in the plane), and the motor torques
    ``c = r tau + I (k u + k' x)`` within ``+-c_max`` as inequality rows.
:class:`SimplifiedModel` (variables ``[u, x, tau, c]``)
    The one-degree-of-freedom model: the drum equations ``c - r tau - I (k u + k' x) = 0``, the
    Lagrange equation ``m_rid u + m_rid' x / 2 = k . c + q'^T w_g`` with
    ``m_rid = q'^T M q' + sum I_i k_i^2`` and
    ``m_rid' = 2 (m p' . p'' + w'^T I_w w'' + sum I_i k_i k_i')`` (the term ``w'^T (dI_w/ds) w'``
    vanishes: ``dI_w/ds = [w'] I_w - I_w [w']`` and ``w'^T [w'] = 0``), and the ``n - 1``
    projections of Newton-Euler on a basis of the orthogonal complement of ``q'``. The Lagrange
    equation is the projection on ``q'`` with the drum equations substituted, so both models
    describe the same set of ``(u, x)``.

Both bound the tensions, and ``0 <= x <= cap^2`` with ``cap = min_i speed_max_i / |k_i|`` from the
motor speed limits (``inf`` without them).

Drive-train friction adds ``f_c sign(k) + f_v k sqrt(x)`` to every motor torque. The Coulomb term
is exact (the sign of ``k`` for ``s_dot > 0``, the whole band at rest); ``sqrt(x)`` is not linear,
so a robot with friction needs :class:`FrictionLines` (tangents where the term costs torque, chords
where it helps: conservative on an interval of ``x``) and the time-optimal motion and the
trade-off iterate them; segments from rest are exact over ``(sqrt t, t)`` instead
(:mod:`cdpr.indices._viscous_reach`, with :func:`friction_reach` as the conservative fallback;
``docs/theory/friction.md``). Without friction the rows are bit for bit the frictionless ones.

Scaling. The solvers' tolerances are relative to the rows, so every term of a row must be of
the size its solution makes it. The LP variables are therefore ``z~ = z / scale``: ``u`` in units
of ``u_ref`` (the largest tension over ``|M q'|``, the path acceleration the cables can give, or
the torque limit over ``I |k|``, the one the motors can give the drums, whichever is lower),
``x`` in units of ``x_ref`` (the smallest of the squared speeds at which the force the curvature
needs, the drums' centripetal torque, or the motor speed limit reach the limits), both medians
along the sample (an algorithm whose ``x`` lives on another scale, as the time-optimal motion
of a heavy platform whose speeds stay far below those limits, changes it with
:meth:`Constraints.rescaled`); tensions in units of the largest tension limit and the
simplified model's torques in units of the largest torque limit (each rounded to a power of
two, so the bounds divide exactly); and each equality row is divided by its largest
coefficient, each inequality row by the power of two nearest its largest coefficient. The rows are then the same in every unit system: a robot in millimetres and
grams gives the statuses it gives in metres and kilograms.
Without it a 10^6 kg platform (``u ~ 1e-5``, a coefficient ``m``) left the tensions' terms at the
solvers' tolerance, and the time-optimal motion found no admissible acceleration half-way.
:meth:`Constraints.lp` and :meth:`Constraints.expand` take and give physical values; the arrays
are over ``z~`` (``z = scale * z~``).
"""

from __future__ import annotations

# The package holds: rows (Constraints, samples, solve_feasible, chunk_slices), terms (the
# per-point quantities), scaling (units and normalisation), friction (FrictionLines,
# friction_reach) and models (FullModel, SimplifiedModel, model, constraints), each importing
# only those before it.

from .friction import VISCOUS_MAX_PASSES, VISCOUS_RTOL, FrictionLines, friction_reach
from .models import MODELS, FullModel, SimplifiedModel, constraints, model
from .rows import U, X, Constraints, chunk_slices, line_sample, path_sample, solve_feasible

__all__ = [
    "Constraints",
    "FullModel",
    "SimplifiedModel",
    "MODELS",
    "model",
    "constraints",
    "line_sample",
    "path_sample",
    "U",
    "X",
    "solve_feasible",
    "chunk_slices",
    "CHUNK_POINTS",
    "FrictionLines",
    "friction_reach",
]

#: Points per chunk of the analyses batched over the points of a path or a grid
#: (:meth:`FullModel.chunks`): a few MB of rows per chunk, so memory stays bounded whatever N is.
CHUNK_POINTS = 4096
