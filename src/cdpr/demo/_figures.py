"""The figures of thesis chapter 4 (figs 12-42 but 33), two beyond it, and the data behind each.

Each entry of :data:`FIGURES` names the file stem, the thesis figure, a caption, how to draw it
into a fresh matplotlib ``Figure`` and which columns its CSV holds (headers with units).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .. import plotting as P


@dataclass(frozen=True)
class FigureSpec:
    stem: str
    thesis: str
    caption: str
    draw: Callable  # (ctx, fig) -> None
    data: Callable  # (ctx) -> (headers, columns)
    size: tuple = (6.4, 3.8)
    late: tuple = ()  # the results computed last it draws on (fields of the context: curve, soft, friction)


# ------------------------------------------------------------------------------ data helpers
def _path_cols(res):
    return ["s [m]", "x [m]", "y [m]"], [res.s, res.positions[:, 0], res.positions[:, 1]]


def _index_data(model, which):
    def data(ctx):
        res = ctx.index[model]
        h, c = _path_cols(res)
        names = ctx.robot.cable_names
        if which == "accel":
            return h + ["a_max [m/s^2]", "status"], c + [res.accel_max, res.status]
        if which == "decel":
            return h + ["a_min [m/s^2]", "status"], c + [res.accel_min, res.status]
        if which in ("speed_accel", "speed_decel"):
            v = res.speed_max_accel if which == "speed_accel" else res.speed_max_decel
            a = res.accel_max if which == "speed_accel" else res.accel_min
            tag = "a_max" if which == "speed_accel" else "a_min"
            return h + [f"{tag} [m/s^2]", "v_min [m/s]", "v_max [m/s]"], c + [a, np.zeros_like(v), v]
        opt = res.accel if which == "tension_accel" else res.decel
        return (h + [f"tension_{n} [N]" for n in names] + [f"torque_{n} [N m]" for n in names],
                c + [opt.tension[:, i] for i in range(len(names))] + [opt.torque[:, i] for i in range(len(names))])

    return data


def _diff_data(which):
    attr = {"accel": "accel_max", "decel": "accel_min", "speed_accel": "speed_max_accel",
            "speed_decel": "speed_max_decel"}[which]
    unit = "m/s^2" if which in ("accel", "decel") else "m/s"

    def data(ctx):
        f, s = ctx.index["full"], ctx.index["simplified"]
        h, c = _path_cols(f)
        a, b = getattr(f, attr), getattr(s, attr)
        with np.errstate(invalid="ignore"):
            d = a - b
        return h + [f"{attr}_full [{unit}]", f"{attr}_simplified [{unit}]", f"difference [{unit}]"], c + [a, b, d]

    return data


def _law_data(ctx):
    t = ctx.law_time
    s, v, a = ctx.law.evaluate(t)
    return ["t [s]", "s [m]", "v [m/s]", "a [m/s^2]"], [t, s, v, a]


def _check_accel_data(ctx):
    ch = ctx.check["thesis"]  # the index's bounds: the same for the hull rule
    return (["t [s]", "s [m]", "a_d [m/s^2]", "a_max [m/s^2]", "a_min [m/s^2]"],
            [ch.time, ch.s, ch.accel, ch.accel_max, ch.accel_min])


def _check_speed_data(ctx):
    h, t = ctx.check["hull"], ctx.check["thesis"]
    return (["t [s]", "s [m]", "v_d [m/s]", "v_limit_thesis_rule [m/s]", "v_limit_hull_rule [m/s]",
             "v_max_accel [m/s]", "v_max_decel [m/s]"],
            [h.time, h.s, h.speed, t.speed_limit, h.speed_limit, h.speed_max_accel, h.speed_max_decel])


def _torque_data(ctx):
    v = ctx.verification
    names = ctx.robot.cable_names
    return (["t [s]", "s [m]"] + [f"torque_{n} [N m]" for n in names],
            [v.time, v.desired_s] + [v.torque[:, i] for i in range(len(names))])


_TRACK = {
    "accel": ("a", "m/s^2", "desired_accel", "obtained_accel"),
    "speed": ("v", "m/s", "desired_speed", "obtained_speed"),
    "position": ("s", "m", "desired_s", "obtained_s"),
}


def _tracking_data(which, difference):
    def data(ctx):
        v = ctx.verification
        base_h, base_c = ["t [s]", "s_desired [m]"], [v.time, v.desired_s]
        if which == "tension":
            names = ctx.robot.cable_names
            des, obt = v.desired_tension, v.obtained_tension
            if difference:
                return (base_h + [f"tension_{n}_difference [N]" for n in names],
                        base_c + [des[:, i] - obt[:, i] for i in range(len(names))])
            return (base_h + [f"tension_{n}_desired [N]" for n in names] + [f"tension_{n}_obtained [N]" for n in names],
                    base_c + [des[:, i] for i in range(len(names))] + [obt[:, i] for i in range(len(names))])
        sym, unit, d_attr, o_attr = _TRACK[which]
        des, obt = getattr(v, d_attr), getattr(v, o_attr)
        if difference:
            return base_h + [f"{sym}_desired_minus_obtained [{unit}]"], base_c + [des - obt]
        return base_h + [f"{sym}_desired [{unit}]", f"{sym}_obtained [{unit}]"], base_c + [des, obt]

    return data


def _path_obtained_data(ctx):
    v = ctx.verification
    return (["t [s]", "x_desired [m]", "y_desired [m]", "x_obtained [m]", "y_obtained [m]"],
            [v.time, v.desired_position[:, 0], v.desired_position[:, 1], v.obtained_position[:, 0],
             v.obtained_position[:, 1]])


def _robot_data(ctx):
    r, path = ctx.robot, ctx.path
    items = [f"anchor {n}" for n in r.cable_names] + ["path start", "path end"]
    pts = np.vstack([r.anchors[:, :2], path.start[None, :2], path.end[None, :2]])
    return ["item", "x [m]", "y [m]"], [items, pts[:, 0], pts[:, 1]]


# ------------------------------------------------------------------------------ drawing helpers
def _one(fig):
    return fig.add_subplot()


def _two(fig):
    return fig.subplots(1, 2, squeeze=False)


def _draw_index(model, which):
    def draw(ctx, fig):
        P.plot_index(ctx.index[model], ax=_one(fig), which=which, reversals=True)

    return draw


def _draw_diff(which):
    def draw(ctx, fig):
        P.plot_index_difference(ctx.index["full"], ctx.index["simplified"], ax=_one(fig), which=which)

    return draw


def _draw_tracking(which, difference):
    def draw(ctx, fig):
        P.plot_tracking(ctx.verification, ax=_two(fig), which=which, difference=difference, robot=ctx.robot)

    return draw




def _index_figures():
    out = []
    base = {"full": 13, "simplified": 19}
    rows = [
        ("accel", "accel_max", "Maximum guaranteed acceleration a_max along the path"),
        ("tension_accel", "tension_accel", "Tensions that give a_max (with the tension limits)"),
        ("speed_accel", "speed_accel", "Speed range [0, v_max] in which a_max is guaranteed"),
        ("decel", "accel_min", "Maximum guaranteed deceleration a_min along the path"),
        ("tension_decel", "tension_decel", "Tensions that give a_min (with the tension limits)"),
        ("speed_decel", "speed_decel", "Speed range [0, v_max] in which a_min is guaranteed"),
    ]
    for model in ("full", "simplified"):
        for k, (which, name, cap) in enumerate(rows):
            n = base[model] + k
            out.append(FigureSpec(f"fig{n}_{name}_{model}", str(n), f"{cap}, {model} model.",
                                  _draw_index(model, which), _index_data(model, which)))
    return out


def _build():
    figs = [FigureSpec("fig12_robot_path", "12",
                       "The robot (frame, anchors and cables at the start of the path) and the straight path "
                       "(1.5, 4) -> (4, 1) m; the arrow gives the direction of travel, epsilon its angle.",
                       lambda ctx, fig: P.plot_robot(ctx.robot, path=ctx.path, ax=_one(fig)), _robot_data,
                       size=(5.9, 4.4))]
    figs += _index_figures()
    diffs = [("accel", "accel_max", "a_max"), ("speed_accel", "speed_accel", "v_max of a_max"),
             ("decel", "accel_min", "a_min"), ("speed_decel", "speed_decel", "v_max of a_min")]
    for k, (which, name, cap) in enumerate(diffs):
        n = 25 + k
        figs.append(FigureSpec(f"fig{n}_{name}_difference", str(n),
                               f"Difference of {cap} between the full and the simplified model.",
                               _draw_diff(which), _diff_data(which)))
    figs.append(FigureSpec("fig29_law", "29",
                           "The 5th-order polynomial rest-to-rest law, 1.54 s, in time and along the path.",
                           lambda ctx, fig: P.plot_law(ctx.law, ax=fig.subplots(3, 2, squeeze=False, sharex="col")),
                           _law_data, size=(7.2, 7.2)))
    figs.append(FigureSpec("fig30_law_check_accel", "30",
                           "The law's acceleration a_d against a_max and a_min of the index at the positions it reaches "
                           "(thesis rule, as in the thesis; the hull rule has the same bounds, the exact rule, the "
                           "library's default, bounds a_d at the law's speed instead).",
                           lambda ctx, fig: P.plot_law_check(ctx.check["thesis"], ax=_one(fig), which="accel"),
                           _check_accel_data))
    figs.append(FigureSpec("fig31_law_check_speed", "31",
                           "The law's speed v_d against the guaranteed speed, read as the thesis does (thesis rule): "
                           "the range of a_max while accelerating, that of a_min while decelerating.",
                           lambda ctx, fig: P.plot_law_check(ctx.check["thesis"], ax=_one(fig), which="speed"),
                           _check_speed_data))
    figs.append(FigureSpec("fig31b_law_check_speed_hull", "31 (b)",
                           "As fig. 31 with the guaranteed reading (hull rule): the speed guaranteed for the law's "
                           "acceleration lies under the chord between the two ranges (cdpr.law_check).",
                           lambda ctx, fig: P.plot_law_check(ctx.check["hull"], ax=_one(fig), which="speed"),
                           _check_speed_data))
    figs.append(FigureSpec("fig32_torques", "32",
                           "Motor torques from inverse dynamics by the thesis method (sec. 3.5), with +-c_max.",
                           lambda ctx, fig: P.plot_torques(ctx.verification, ctx.robot, ax=_one(fig), x="time"),
                           _torque_data))
    track = [("accel", 34, "acceleration"), ("speed", 36, "speed"), ("position", 38, "position along the path")]
    for which, n, name in track:
        figs.append(FigureSpec(f"fig{n}_tracking_{which}", str(n),
                               f"Desired and obtained (simulated) {name}, in time and along the path.",
                               _draw_tracking(which, False), _tracking_data(which, False), size=(7.6, 3.3)))
        figs.append(FigureSpec(f"fig{n + 1}_tracking_{which}_difference", str(n + 1),
                               f"Desired minus obtained {name}, in time and along the path.",
                               _draw_tracking(which, True), _tracking_data(which, True), size=(7.6, 3.3)))
    figs.append(FigureSpec("fig40_path_obtained", "40",
                           "The path obtained in the simulation in the workspace; the arrow gives the direction of travel.",
                           lambda ctx, fig: P.plot_path_obtained(ctx.verification, ctx.robot, ax=_one(fig)),
                           _path_obtained_data, size=(5.6, 4.4)))
    figs.append(FigureSpec("fig41_tracking_tension", "41",
                           "Desired (inverse dynamics) and obtained (simulation) tensions, in time and along the path.",
                           _draw_tracking("tension", False), _tracking_data("tension", False), size=(7.6, 3.6)))
    figs.append(FigureSpec("fig42_tracking_tension_difference", "42",
                           "Desired minus obtained tensions, in time and along the path.",
                           _draw_tracking("tension", True), _tracking_data("tension", True), size=(7.6, 3.6)))
    figs += _beyond_figures()
    return tuple(figs)


def _beyond_figures():
    """Results the thesis does not have: the fastest motion along its path, a map, a curved path, soft cables."""

    def draw_optimal(ctx, fig):
        ax = P.plot_time_optimal(ctx.optimal, ax=_one(fig))
        # the two poly5 laws differ by 1.3 % in speed: the thesis's wide and pale underneath, the
        # shortest admissible one (exact rule) thin on top, in colours of their own (the limits are grey)
        shortest = ctx.law.scaled(duration=ctx.check["exact"].min_duration)
        for law, kw in ((ctx.law, {"color": "#009E73", "lw": 3.2, "alpha": 0.5, "solid_capstyle": "butt"}),
                        (shortest, {"color": "#CC79A7", "lw": 1.1})):
            t = np.linspace(0.0, law.duration, 401)
            s, v, _ = law.evaluate(t)
            what = "the thesis's" if law is ctx.law else "shortest admissible, exact rule"
            ax.plot(s, v, label=f"poly5 law, {law.duration:.2f} s ({what})", **kw)
        ax.legend(loc="upper center", fontsize=7)
        ax.set_title(f"{ctx.robot.name}: time-optimal motion against the poly5 law")

    def optimal_data(ctx):
        o = ctx.optimal
        return (["s [m]", "t [s]", "speed [m/s]", "controllable speed [m/s]", "speed limit [m/s]"],
                [o.s, o.time, o.speed, o.speed_controllable, o.speed_limit])

    def draw_map(ctx, fig):
        ax = P.plot_workspace_map(ctx.map, quantity="accel_max", ax=_one(fig))
        P_ = np.vstack([ctx.path.start, ctx.path.end])
        ax.plot(P_[:, 0], P_[:, 1], color="w", lw=2.2)
        ax.plot(P_[:, 0], P_[:, 1], color="k", lw=1.0, ls=(0, (4, 2)))

    def map_data(ctx):
        return ctx.map.columns()

    def draw_circle_index(ctx, fig):
        c = ctx.curve
        ax1, ax2 = fig.subplots(1, 2)
        c.index.plot(ax=ax1, which="accel")
        c.index.plot(ax=ax2, which="speed")
        fig.suptitle(f"{ctx.robot.name}: the index along a circle of radius {c.path.radius:g} m (path acceleration, "
                     "path speed)", fontsize=9)

    def circle_index_data(ctx):
        r = ctx.curve.index
        return (["s [m]", "x [m]", "y [m]", "a_max [m/s^2]", "a_min [m/s^2]", "v_max,acc [m/s]", "v_max,dec [m/s]"],
                [r.s, r.positions[:, 0], r.positions[:, 1], r.accel_max, r.accel_min, r.speed_max_accel,
                 r.speed_max_decel])

    def draw_circle_optimal(ctx, fig):
        c = ctx.curve
        ax = P.plot_time_optimal(c.optimal, ax=_one(fig))
        v = c.verification
        sim = "" if v is None else f"; simulated: {v.status}, position error {v.max_position_error:.1e} m"
        ax.set_title(f"time-optimal motion along the circle, {c.optimal.duration:.4g} s{sim}", fontsize=9)

    def circle_optimal_data(ctx):
        o = ctx.curve.optimal
        return (["s [m]", "t [s]", "speed [m/s]", "speed limit [m/s]"], [o.s, o.time, o.speed, o.speed_limit])

    def draw_soft(ctx, fig):
        if isinstance(ctx.soft, str):  # no rigid-model torques for the law on this robot
            ax = _one(fig)
            ax.text(0.5, 0.5, f"not run: {ctx.soft}", ha="center", va="center", transform=ax.transAxes, fontsize=8)
            ax.set_axis_off()
            return
        ax = ctx.soft.plot(ax=_one(fig))
        ax.set_title(f"case-study law on cables of EA {ctx.soft_stiffness:g} N: "
                     f"vibration {ctx.soft.simulated_frequency:.3g} Hz (predicted {ctx.soft.predicted_frequency:.3g} Hz)",
                     fontsize=9)

    def soft_data(ctx):
        if isinstance(ctx.soft, str):
            return ["t [s]", "position error [m]"], [np.zeros(0), np.zeros(0)]
        v = ctx.soft
        return (["t [s]", "position error [m]"] + [f"tension {n} [N]" for n in ctx.robot.cable_names],
                [v.simulation.time, v.position_error] + list(v.simulation.tensions.T))

    def draw_friction(ctx, fig):
        ax = _one(fig)
        rows = ctx.friction
        for tq, style in zip(sorted({r["torque_max [N m]"] for r in rows}, reverse=True), ("-", "--")):
            sel = [r for r in rows if r["torque_max [N m]"] == tq]
            fc = [r["f_c [N m]"] for r in sel]
            for key, color in (("time-optimal [s]", "#0072B2"), ("poly5 shortest, exact [s]", "#D55E00"),
                               ("poly5 shortest, hull [s]", "#009E73")):
                y = np.array([r[key] for r in sel], dtype=float)
                none = "" if np.all(np.isfinite(y)) else " (absent: no duration guaranteed)"
                ax.plot(fc, np.where(np.isfinite(y), y, np.nan), style, marker="o", ms=3, color=color,
                        label=f"{key.replace(' [s]', '')}, c_max {tq:g} N m{none}")
        ax.set_xlabel("Coulomb friction f_c [N m] (f_v = f_c / 50 N m s/rad)")
        ax.set_ylabel("duration [s]")
        ax.legend(fontsize=6, loc="upper left")
        ax.set_title(f"{ctx.robot.name}: what drive-train friction costs", fontsize=9)

    def friction_data(ctx):
        rows = ctx.friction
        keys = list(rows[0]) if rows else ["f_c [N m]"]
        return keys, [np.array([r[k] for r in rows], dtype=float) for k in keys]

    return [
        FigureSpec("new1_time_optimal", "new 1",
                   "Beyond the thesis: the time-optimal rest-to-rest motion along the path (TOPP-RA on the index's "
                   "constraints, cdpr.time_optimal), against the thesis's 1.54 s poly5 law and the poly5 law at its "
                   "shortest admissible duration by the exact rule.", draw_optimal, optimal_data),
        FigureSpec("new2_workspace_map", "new 2",
                   "Beyond the thesis: a_max over the frame for the path's direction (cdpr.workspace_map), "
                   "with the path dashed.", draw_map, map_data, size=(5.6, 4.6)),
        FigureSpec("new3_circle_index", "new 3",
                   "Beyond the thesis: the index along a circle about the frame centre (cdpr.paths.Arc): the path "
                   "acceleration guaranteed at rest and the upper end of its speed range; on a curve the centripetal "
                   "force makes the speed ranges finite, and where the best acceleration at rest holds at no speed "
                   "the range is zero ('cdpr index --path F --speed V' gives the trade-off).",
                   draw_circle_index, circle_index_data, size=(8.4, 3.6), late=("curve",)),
        FigureSpec("new4_circle_time_optimal", "new 4",
                   "Beyond the thesis: the time-optimal motion once round the circle, and the forward simulation of "
                   "its inverse-dynamics torques.", draw_circle_optimal, circle_optimal_data, late=("curve",)),
        FigureSpec("new5_soft_cables", "new 5",
                   "Beyond the thesis: the case-study law run on elastic cables (EA 300 N) with the rigid model's "
                   "torques (cdpr.elastic): the tracking error vibrates at the frequency the stiffness predicts.",
                   draw_soft, soft_data, late=("soft",)),
        FigureSpec("new6_friction", "new 6",
                   "Beyond the thesis: drive-train friction (Coulomb f_c, viscous f_v = f_c / 50) on the case study: "
                   "the time-optimal duration and the poly5 law's shortest duration by the exact and the hull rule, "
                   "with the motors as given (solid) and four times weaker (dashed; the hull rule guarantees no "
                   "duration there with viscous friction: the accelerations at rest use the whole torque, and "
                   "any speed adds viscous torque).", draw_friction, friction_data, late=("friction",)),
    ]


#: Every figure the demo writes, in thesis order.
FIGURES = _build()
