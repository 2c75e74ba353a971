r"""The events of a forward run: what ends it (slack, outside the frame, singular) and what it
records on the way (tensions leaving ``[tension_min, tension_max]``).

:class:`Events` builds the event functions for :func:`scipy.integrate.solve_ivp` (terminal ones
first), checks the initial state, finds the crossings a torque jump carries at a breakpoint, and
turns the roots the integrator found into the run's time-ordered event list and terminal status.
"""

from __future__ import annotations

import numpy as np

from .. import kinematics as _kin
from ..robot import Robot
from ._model import MachineModel, ModelAbort, frame_margin, friction_margin, singular_margin

__all__ = ["Events", "TERMINAL", "LIMITS", "FRICTION", "cable_label"]

#: Kinds of the events that end a run.
TERMINAL = ("slack", "outside_frame", "singular")
#: Kinds of the events that record a tension leaving its range (``'_end'`` added when it returns).
LIMITS = ("tension_max", "tension_min")
#: Kinds of the events that change a drum's friction state (the run goes on).
FRICTION = ("stick", "reversal", "breakaway")


def cable_label(name) -> str:
    """``'cable 3'`` for a cable named ``'3'``, and ``'cable 5'`` (not ``'cable cable 5'``) for a
    cable already named ``'cable 5'`` (as CASPR and WireX imports name them)."""
    name = str(name)
    return name if name.lower().startswith("cable") else f"cable {name}"


def _event(fun, terminal: bool, direction: float):
    fun.terminal = terminal
    fun.direction = direction
    return fun


class Events:
    """Event functions of a run and the events it has recorded.

    Parameters
    ----------
    robot : Robot
    model : MachineModel
    tension_tol : float
        How far [N] a tension may stray outside its limits before a limit event [N].

    Attributes
    ----------
    specs : list of (function, kind, cable index or None)
    functions : list of callable
        The event functions, in the order of ``specs`` (for ``solve_ivp(events=...)``).
    events : list of dict
        What was recorded, ``{'time', 'cable', 'kind', 'value'}``.
    """

    def __init__(self, robot: Robot, model: MachineModel, tension_tol: float):
        self.robot, self.model, self.tol = robot, model, float(tension_tol)
        m = robot.m
        # a cable is slack below zero; one whose lower limit is 0 (or within the tolerance of it)
        # only below that limit by more than the tolerance, so that a cable resting on a limit of
        # 0 N (as min-sum distributions put it) is not slack at rounding level
        self.slack_at = np.minimum(0.0, np.asarray(robot.tension_min, float) - self.tol)
        specs = []
        for i in range(m):
            specs.append((_event(lambda t, y, i=i, lo=self.slack_at[i]: model.tension(t, y, i) - lo, True, -1.0), "slack", i))
        specs.append((_event(lambda t, y: model.frame_margin(y), True, -1.0), "outside_frame", None))
        specs.append((_event(lambda t, y: model.singular_margin(y), True, -1.0), "singular", None))
        for i in range(m):
            hi, lo = robot.tension_max[i] + self.tol, robot.tension_min[i] - self.tol
            specs.append((_event(lambda t, y, i=i, hi=hi: hi - model.tension(t, y, i), False, 0.0), "tension_max", i))
            if lo > 0:
                specs.append((_event(lambda t, y, i=i, lo=lo: model.tension(t, y, i) - lo, False, 0.0), "tension_min", i))
        # a drum with Coulomb friction leaving its friction state (slip -> zero speed, stuck ->
        # static torque at the band's edge): terminal for the piece, the run restarts from there
        for i in np.flatnonzero(robot.friction_coulomb > 0) if model.friction else ():
            specs.append((_event(lambda t, y, i=int(i): friction_margin(model, t, y, i), True, -1.0), "friction", int(i)))
        self.specs = specs
        self.functions = [s[0] for s in specs]
        self.events: list[dict] = []

    def record(self, t, kind: str, i, value) -> None:
        """Append an event at time ``t`` [s] of cable index ``i`` (or None) with ``value``."""
        name = None if i is None else self.robot.cable_names[i]
        self.events.append({"time": float(t), "cable": name, "kind": kind, "value": float(value)})

    # ------------------------------------------------------------------ the start
    def initial(self, t0: float, pose0, y0) -> tuple[str, str, int] | None:
        """Check the state at the start: ``(status, message, nfev)`` when it ends the run there,
        else None (tensions already outside their range are recorded)."""
        robot, names = self.robot, self.robot.cable_names
        with np.errstate(all="ignore"):  # a pose on an anchor has no cable direction
            status0 = _kin.pose_status(robot, pose0)
        if status0 != "ok":
            with np.errstate(all="ignore"):
                margin = frame_margin(robot, pose0) if status0 == "outside_frame" else singular_margin(robot, pose0)
            self.record(t0, status0, None, margin)
            return status0, f"initial pose is {status0.replace('_', ' ')}", 0
        try:
            tension0 = self.model.eval(t0, y0)[4]
        except ModelAbort as exc:
            return "failed", str(exc), 0
        slack = np.where(self.slack_at < 0, tension0 < self.slack_at, tension0 <= 0)
        if np.any(slack):
            i = int(np.argmin(np.where(slack, tension0 - self.slack_at, np.inf)))
            self.record(t0, "slack", i, tension0[i])
            return "slack", f"{cable_label(names[i])} is slack at the start (tension {tension0[i]:.3g} N)", 1
        for i in range(robot.m):
            if tension0[i] > robot.tension_max[i] + self.tol:
                self.record(t0, "tension_max", i, tension0[i])
            if tension0[i] < robot.tension_min[i] - self.tol:
                self.record(t0, "tension_min", i, tension0[i])
        return None

    # ------------------------------------------------------------------ a torque jump
    def jumped(self, t: float, y, left: tuple, right: tuple) -> list[int]:
        """Indices of the event functions a torque jump at the breakpoint ``t`` carries across
        zero (in their direction), comparing the torque windows ``left`` and ``right``; the
        model is left reading ``right``."""
        self.model.set_window(*left)
        g_left = [f(t, y) for f in self.functions]
        self.model.set_window(*right)
        g_right = [f(t, y) for f in self.functions]
        out = []
        for k, f in enumerate(self.functions):
            down = g_left[k] > 0 >= g_right[k]
            up = g_left[k] < 0 <= g_right[k]
            if (f.direction < 0 and down) or (f.direction > 0 and up) or (f.direction == 0 and (down or up)):
                out.append(k)
        return out

    # ------------------------------------------------------------------ the roots found
    def resolve(self, roots: list, t0: float):
        """Record the roots found, in time order, up to the first terminal one.

        Parameters
        ----------
        roots : list of (time, function index, state, torque window, friction state)
            The friction state ``(sign, stuck)`` is the drums' in the piece that found the root
            (the tensions there are read in it); the model is left in the last root's.
        t0 : float
            Start of the run [s]; a terminal root there is not a crossing.

        Returns
        -------
        (kind, time, state) of the terminal event, or None.
        """
        robot, model, tol = self.robot, self.model, self.tol
        found = [r for r in roots if not (r[0] <= t0 and self.specs[r[1]][1] in TERMINAL)]
        found.sort(key=lambda r: (r[0], r[1]))  # time, then the order of the functions
        for te, k, ye, window, mode in found:
            fun, kind, i = self.specs[k]
            model.set_window(*window)  # the torque as the piece that found the root saw it
            if model.friction:  # and the drums' friction state
                model.set_friction_state(*mode)
            if kind in LIMITS:
                tension = model.tension(te, ye, i)
                # solve_ivp does not say which way a direction-0 event crossed: look just after it
                # (after a jump too, where the tension at te is already the far side's)
                later = model.tension_after(te, ye, i)
                if kind == "tension_max":
                    entering = later > robot.tension_max[i] + tol
                else:
                    entering = later < robot.tension_min[i] - tol
                self.record(te, kind if entering else kind + "_end", i, tension)
                continue
            value = model.tension(te, ye, i) if kind == "slack" else float(fun(te, ye))
            self.record(te, kind, i, value)
            if fun.terminal:
                return kind, te, ye
        return None

    def summary(self, terminal, failed: str | None) -> tuple[str, str]:
        """The run's ``(status, message)`` from the terminal event (or None) and a failure."""
        if failed is not None:
            return "failed", f"integrator failed: {failed}"
        if terminal is None:
            limited = any(e["kind"] in LIMITS for e in self.events)
            return ("tension_limit" if limited else "ok"), "reached the end of the time span" + (
                "; tensions left their limits (see events)" if limited else "")
        ev = self.events[-1]
        return ev["kind"], f"{ev['kind'].replace('_', ' ')} at t = {ev['time']:.9g} s" + (
            f", {cable_label(ev['cable'])}" if ev["cable"] is not None else "")
