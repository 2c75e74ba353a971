"""The work of a forward simulation along a law, estimated before it starts (:func:`check_law_run`).

The integrator's steps follow the machine's own time scale, not the law's: with the torques of
inverse dynamics applied open loop, the motion is the law, but the integrator resolves the
oscillations of the platform about it (the tensions' geometric stiffness against the platform's
and the drums' inertia). Linearised at a pose of the law under its torques held constant, the
dynamics ``dy/dt = A y`` have eigenvalues of largest magnitude ``omega_max``; at the tolerances of
:func:`cdpr.simulation.verify_law` (rtol 1e-12) DOP853 takes about 32 right-hand-side evaluations
per radian of ``omega_max t``: measured 32.6 on the thesis robot (``omega_max`` 1.01 rad/s,
3287 evaluations for a 100 s law) and 32.6 on examples/robots/spatial_8_cables.yaml (23.1 rad/s,
1502 for a 2 s law), plus about 200 to start.
"""

from __future__ import annotations

import numpy as np

from ..robot import Robot

#: Right-hand-side evaluations per radian of ``omega_max t`` (module docstring).
EVALUATIONS_PER_RADIAN = 32.0
#: Evaluations of a short law (the start, the law's breakpoints).
EVALUATIONS_START = 200
#: The most right-hand-side evaluations of a rigid-model simulation with feed-forward torques
#: (each solves the inverse dynamics, an LP of about 5 ms): about two minutes.
MAX_EVALUATIONS = 20_000


def fastest_rate(robot: Robot, path, law, orientation=None, points: int = 9) -> float:
    """``omega_max`` [rad/s]: the largest eigenvalue magnitude of the machine's dynamics
    linearised (central differences) at ``points`` poses of the law, under the torques of inverse
    dynamics there held constant (friction left out); 0 where inverse dynamics has no torques."""
    from ..tensions import inverse_dynamics
    from ..trajectory import law_states
    from ._model import MachineModel
    from ._state import pack

    if robot.has_friction:
        robot = robot.replace(friction_coulomb=np.zeros(robot.m), friction_viscous=np.zeros(robot.m))
    t = np.linspace(0.0, float(law.duration), points)
    q, v, a = law_states(robot, path, law, t, orientation)
    inv = inverse_dynamics(robot, q, v, a)
    best = 0.0
    for k in range(points):
        c = np.asarray(inv.torque[k], float)
        if not np.all(np.isfinite(c)):
            continue
        model = MachineModel(robot, lambda _t, c=c: c)
        y0 = pack(robot, q[k], v[k])
        n = y0.size
        A = np.zeros((n, n))
        for j in range(n):
            h = 1e-6 * max(1.0, abs(y0[j]))
            e = np.zeros(n)
            e[j] = h
            try:
                A[:, j] = (model.rhs(t[k], y0 + e) - model.rhs(t[k], y0 - e)) / (2 * h)
            except Exception:  # a pose at a singularity or outside the frame: the run reports it
                A[:, j] = 0.0
        if np.all(np.isfinite(A)):
            best = max(best, float(np.max(np.abs(np.linalg.eigvals(A)))))
    return best


def check_law_run(robot: Robot, path, law, orientation=None, field: str = "duration",
                  torque_input: str = "feedforward") -> None:
    """Refuse (:class:`cdpr._limits.ResultTooLarge`, one line) a :func:`cdpr.simulation.verify_law`
    run whose right-hand-side evaluations, estimated as ``EVALUATIONS_START +
    EVALUATIONS_PER_RADIAN omega_max duration`` (module docstring), exceed
    :data:`MAX_EVALUATIONS` (feed-forward torques, an LP each) or 12 times
    :data:`cdpr._limits.MAX_STEPS` (a spline's, cheap)."""
    from .._limits import MAX_STEPS, check_work

    w = fastest_rate(robot, path, law, orientation)
    T = float(law.duration)
    need = EVALUATIONS_START + EVALUATIONS_PER_RADIAN * w * T
    bound = MAX_EVALUATIONS if torque_input == "feedforward" else 12 * MAX_STEPS
    check_work(field, f"{T:g} s against the machine's fastest rate {w:.3g} rad/s (period {2 * np.pi / w:.3g} s)"
               if w > 0 else f"{T:g} s", need, bound,
               "integrator evaluations" + (" (an inverse dynamics each)" if torque_input == "feedforward" else ""),
               "use a shorter law")
