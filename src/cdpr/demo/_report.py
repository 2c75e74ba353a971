"""The self-contained HTML report of the demo: key numbers, parameters, the corrections made to the
thesis's printed formulas, observations, and every figure embedded as a base64 PNG."""

from __future__ import annotations

import base64
import html
import math

__all__ = ["render_report", "CORRECTIONS"]

#: The thesis's printed formulas this computation does not copy (docs/corrections.md), as (where, what we do).
CORRECTIONS = (
    ("Eq. (15) and the dm<sub>rid</sub>/dx<sub>d</sub> formula of sec. 4.3",
     "They do not follow from eq. (13) and (54). Derived from the geometry instead: with "
     "k<sub>i</sub> = (u<sub>i</sub>&middot;d)/r<sub>i</sub>, dk<sub>i</sub>/dx<sub>d</sub> = "
     "&minus;(1 &minus; (u<sub>i</sub>&middot;d)<sup>2</sup>)/(r<sub>i</sub> l<sub>i</sub>) and "
     "dm<sub>rid</sub>/dx<sub>d</sub> = 2 &Sigma; I<sub>i</sub> k<sub>i</sub> dk<sub>i</sub>/dx<sub>d</sub> "
     "= &minus;2 &Sigma; (I<sub>i</sub>/r<sub>i</sub>) k<sub>i</sub> sin<sup>2</sup>(&theta;<sub>i</sub> &minus; &epsilon;)/l<sub>i</sub>; "
     "the printed formula has k<sub>i</sub><sup>2</sup> where k<sub>i</sub>/l<sub>i</sub> belongs. "
     "Checked against a finite difference of m<sub>rid</sub> (table below)."),
    ("Eq. (35)&ndash;(37)",
     "They mix N and N m and write I<sub>r</sub>/r<sub>r</sub><sup>2</sup> &alpha;. The torque-derived bounds on the "
     "null-space part used here are &tau;<sub>o</sub> &le; (c<sub>max</sub> &minus; I &alpha;)/r &minus; &tau;<sub>p</sub> and "
     "&tau;<sub>o</sub> &ge; (&minus;c<sub>max</sub> &minus; I &alpha;)/r &minus; &tau;<sub>p</sub>, per cable."),
    ("Sec. 3.4, step 10 (speed LP of the full model)",
     "The printed LP lists the constraint across d and the moment constraint but not "
     "p<sub>d</sub> &tau; = a<sub>d</sub>; without it the LP can overstate the speed range. It is included here "
     "(the simplified model's step 7 has it), which is why both models agree."),
    ("Eq. (9), eq. (30), eq. (47) and (49)",
     "Eq. (9) writes &alpha; = (1/r) J a + b while ch. 4 uses &alpha; = &minus;(1/r) l&#776;; used here: "
     "&alpha;<sub>i</sub> = &minus;l&#776;<sub>i</sub>/r<sub>i</sub> with l&#776; = J a + b, J = &minus;S<sup>T</sup>. "
     "Eq. (30) writes I<sub>4&times;4</sub>: it is the m&times;m identity. Eq. (47) and (49) carry a cos(2&theta;) factor "
     "that does not belong there; eq. (48) for l&#776; is right and is what is used: "
     "l&#776;<sub>i</sub> = &minus;u<sub>i</sub>&middot;a + (|v|<sup>2</sup> &minus; (u<sub>i</sub>&middot;v)<sup>2</sup>)/l<sub>i</sub>."),
    ("Objective {1 &hellip; 1} &gamma; of the null-space LP (sec. 3.5)",
     "It depends on the chosen basis of ker(S). The thesis method here minimises the sum of the tensions, "
     "which does not depend on the basis."),
    ("Platform mass m<sub>OT</sub>",
     "Not stated anywhere in the thesis. Derived from sec. 4.5 (see Parameters)."),
)


def _e(x) -> str:
    return html.escape(str(x))


def _num(x, digits=4) -> str:
    if x is None:
        return "&ndash;"
    if isinstance(x, str):
        return _e(x)
    try:
        v = float(x)
    except (TypeError, ValueError):
        return _e(x)
    if math.isnan(v):
        return "&ndash;"
    if math.isinf(v):
        return "unbounded" if v > 0 else "&minus;unbounded"
    a = abs(v)
    if a != 0 and (a < 1e-3 or a >= 1e5):
        mant, exp = f"{v:.{max(digits - 2, 1)}e}".split("e")
        return f"{mant}&times;10<sup>{int(exp)}</sup>"
    return f"{v:.{digits}g}"


def _shortest(x, word="guaranteed", unit="") -> str:
    """A shortest duration [s] with 4 decimals (and ``unit``), or ``none`` in words where no duration is."""
    return _fixed(x, 4) + unit if x is not None and math.isfinite(float(x)) else f"none (no duration is {word})"


def _fixed(x, decimals) -> str:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return _e(x)
    return f"{v:.{decimals}f}" if math.isfinite(v) else _num(v)


_CSS = """
body{font-family:-apple-system,Segoe UI,Helvetica,Arial,sans-serif;max-width:1040px;margin:2em auto;padding:0 1em;
color:#222;line-height:1.45}
h1{font-size:1.55em;margin-bottom:.2em}h2{font-size:1.2em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.6em 0 1em 0;font-size:.92em}
th,td{border:1px solid #d0d0d0;padding:.28em .6em;text-align:left;vertical-align:top}
th{background:#f3f3f3}td.n{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
figure{margin:1.4em 0;page-break-inside:avoid}figure img{max-width:100%;border:1px solid #eee}
figcaption{font-size:.9em;color:#444;margin-top:.3em}.muted{color:#666;font-size:.9em}
code{background:#f5f5f5;padding:0 .2em}ul li{margin:.25em 0}
"""


def _key_rows(s):
    f, p = s["index"]["full"], s["index"]["simplified"]
    d = s["full_minus_simplified_max_abs"]
    ch = s["law_check"]
    v = s["verification"]
    t = s["torques"]
    rows = []
    for label, model in (("full", f), ("simplified", p)):
        rows += [
            (f"a<sub>max</sub> along the path, {label} model [m/s<sup>2</sup>]",
             f"{_num(model['accel_max']['smallest']['value'])} &hellip; {_num(model['accel_max']['largest']['value'])}",
             f"largest at x<sub>d</sub> = {_num(model['accel_max']['largest']['s'], 3)} m"),
            (f"a<sub>min</sub> along the path, {label} model [m/s<sup>2</sup>]",
             f"{_num(model['accel_min']['most_negative']['value'])} &hellip; {_num(model['accel_min']['least_negative']['value'])}",
             f"most negative at x<sub>d</sub> = {_num(model['accel_min']['most_negative']['s'], 3)} m"),
            (f"speed range of a<sub>max</sub>: v<sub>max</sub>, {label} model [m/s]",
             f"{_num(model['speed_max_accel']['smallest']['value'])} &hellip; {_num(model['speed_max_accel']['largest']['value'])}",
             "lower end 0 everywhere"),
            (f"speed range of a<sub>min</sub>: v<sub>max</sub>, {label} model [m/s]",
             f"{_num(model['speed_max_decel']['smallest']['value'])} &hellip; {_num(model['speed_max_decel']['largest']['value'])}",
             "lower end 0 everywhere"),
        ]
    rows += [
        ("largest |full &minus; simplified|: a<sub>max</sub>, a<sub>min</sub> [m/s<sup>2</sup>]",
         f"{_num(d['accel_max'])}, {_num(d['accel_min'])}", "thesis: order 10<sup>&minus;8</sup> m/s<sup>2</sup>"),
        ("largest |full &minus; simplified|: v<sub>max</sub> of a<sub>max</sub>, of a<sub>min</sub> [m/s]",
         f"{_num(d['speed_max_accel'])}, {_num(d['speed_max_decel'])}", "thesis: order 10<sup>&minus;7</sup>&ndash;10<sup>&minus;6</sup> m/s"),
        ("largest |full &minus; simplified| of the tensions at a<sub>max</sub>, a<sub>min</sub> [N]",
         f"{_num(d['tension_accel'])}, {_num(d['tension_decel'])}", ""),
        ("shortest guaranteed duration of the poly5 law, hull rule [s]", _shortest(ch["hull"]["min_duration"]),
         "1.54 s law " + ("feasible" if ch["hull"]["feasible"] else "NOT guaranteed")),
        ("shortest guaranteed duration of the poly5 law, thesis rule [s]", _shortest(ch["thesis"]["min_duration"]),
         "1.54 s law " + ("feasible" if ch["thesis"]["feasible"] else "NOT guaranteed")),
        *([("shortest admissible duration of the poly5 law, exact rule [s]", _shortest(ch["exact"]["min_duration"], "admissible"),
            "1.54 s law " + ("feasible" if ch["exact"]["feasible"] else "NOT admissible")
            + " (the library's default rule: the whole admissible set at the law's speed)")] if "exact" in ch else []),
        ("smallest margin a<sub>max</sub> &minus; a<sub>d</sub>, a<sub>d</sub> &minus; a<sub>min</sub> of the 1.54 s law [m/s<sup>2</sup>]",
         f"{_num(ch['hull']['margins']['accel_max'])}, {_num(ch['hull']['margins']['accel_min'])}",
         "the index's bounds (hull and thesis rules)"),
        ("smallest speed margin (hull rule, thesis rule) [m/s]",
         f"{_num(ch['hull']['margins']['speed'])}, {_num(ch['thesis']['margins']['speed'])}", ""),
        ("largest motor torque |c| [N m]", _num(t["max_abs [N m]"]),
         f"motor {_e(t['cable'])} at t = {_num(t['time [s]'], 3)} s, {100 * t['fraction_of_torque_max']:.1f} % of c<sub>max</sub>"),
        ("largest tracking error: acceleration [m/s<sup>2</sup>]", _num(v["max_accel_error [m/s^2]"]), "thesis: order 10<sup>&minus;7</sup>"),
        ("largest tracking error: speed [m/s]", _num(v["max_speed_error [m/s]"]), "thesis: order 10<sup>&minus;7</sup>"),
        ("largest tracking error: position [m]", _num(v["max_position_error [m]"]), "thesis: order 10<sup>&minus;7</sup>"),
        ("largest tension error [N]", _num(v["max_tension_error [N]"]), "thesis: order 10<sup>&minus;8</sup>"),
        ("tensions carried in the simulation, min &hellip; max [N]",
         f"{_num(v['min_tension [N]'], 6)} &hellip; {_num(v['max_tension [N]'], 6)}",
         f"simulation status: {_e(v['status'])}, {len(v['events'])} events"),
    ]
    b = s.get("beyond_thesis")
    if b:
        o, w = b["time_optimal"], b["workspace_map"]
        rows += [
            ("beyond the thesis: time-optimal rest-to-rest duration along the path [s]", _fixed(o["duration [s]"], 4),
             f"{o['points']} points, limits tightened by {100 * o['margin']:g} %; the poly5 law needs "
             f"{_shortest(o['poly5_min_duration [s]'], 'admissible', ' s')} by the {_e(o.get('poly5_rule', 'hull'))} rule (fig. new 1)"),
            ("beyond the thesis: share of the frame with a<sub>max</sub> &ge; 2 m/s<sup>2</sup> in the path's direction",
             f"{100 * w['share_accel_max_at_least_2 [-]']:.1f} %",
             f"{w['resolution'][0]} &times; {w['resolution'][1]} cells; a<sub>max</sub> "
             f"{_num(w['accel_max_range [m/s^2]'][0])} &hellip; {_num(w['accel_max_range [m/s^2]'][1])} m/s<sup>2</sup> (fig. new 2)"),
        ]
        fr = b.get("friction") or []
        weak = [r for r in fr if r["torque_max [N m]"] < max(q["torque_max [N m]"] for q in fr)]
        if weak:
            rows.append((
                f"beyond the thesis: time-optimal duration with drive-train friction, motors of "
                f"{_num(weak[0]['torque_max [N m]'])} N m [s]",
                " / ".join(_fixed(r["time-optimal [s]"], 4) for r in weak),
                "f<sub>c</sub> = " + " / ".join(_num(r["f_c [N m]"]) for r in weak)
                + " N m, f<sub>v</sub> = f<sub>c</sub> / 50 (fig. new 6)"))
    return rows


def _robot_table(s):
    r = s["robot"]
    head = ("<tr><th>cable</th><th>anchor [m]</th><th>r [m]</th><th>I [kg m<sup>2</sup>]</th>"
            "<th>&tau;<sub>min</sub> [N]</th><th>&tau;<sub>max</sub> [N]</th><th>c<sub>max</sub> [N m]</th></tr>")
    rows = []
    for i, n in enumerate(r["cables"]):
        a = ", ".join(f"{x:g}" for x in r["anchors [m]"][i])
        rows.append(f"<tr><td>{_e(n)}</td><td>({a})</td><td class=n>{r['drum_radius [m]'][i]:g}</td>"
                    f"<td class=n>{r['drum_inertia [kg m^2]'][i]:g}</td><td class=n>{r['tension_min [N]'][i]:g}</td>"
                    f"<td class=n>{r['tension_max [N]'][i]:g}</td><td class=n>{r['torque_max [N m]'][i]:g}</td></tr>")
    return "<table>" + head + "".join(rows) + "</table>"


def _observations(s):
    o = s["observations"]
    items = []
    rev = o["cable_reversals"]
    if rev:
        parts = []
        for r in rev:
            th = f" (the thesis: {r['thesis_s']:g} m)" if r.get("thesis_s") is not None else ""
            parts.append(f"cable {_e(r['cable'])} at x<sub>d</sub> = {r['s']:.4f} m, point "
                         f"({r['position'][0]:.3f}, {r['position'][1]:.3f}) m{th}")
        items.append("<b>Where each cable changes configuration</b> (u<sub>i</sub>&middot;d changes sign, the cable "
                     "stops helping the motion and starts resisting it, or the reverse): " + "; ".join(parts) +
                     ". The other cables keep their sign along the whole path."
                     + (" (The thesis's 2.4 m for cable 3 is close to the abscissa x of its reversal point rather than "
                        "to the distance along the path; this is a reading, the thesis does not say which it meant.)"
                        if s.get("thesis_geometry") else ""))
    ch = [c for c in o["active_set_changes"] if c["quantity"] in ("a_max", "a_min")]
    if ch:
        parts = []
        for c in ch:
            gone = sorted(set(c["before"]) - set(c["after"]))
            new = sorted(set(c["after"]) - set(c["before"]))
            al = "".join(f"; there cables {a} and {b} are aligned (u<sub>{a}</sub> = &minus;u<sub>{b}</sub>: the platform "
                         f"crosses the line joining their anchors)" for a, b in c.get("aligned_cables", []))
            parts.append(f"{c['quantity']} at x<sub>d</sub> = {c['s']:.4f} m, point ({c['position'][0]:.4f}, "
                         f"{c['position'][1]:.4f}) m (limits leaving: {_e(', '.join(gone) or '-')}; "
                         f"entering: {_e(', '.join(new) or '-')}){al}")
        items.append("<b>Corners of a<sub>max</sub> and a<sub>min</sub></b> sit where the set of active limits changes: "
                     + "; ".join(parts) + "." + (" The thesis sees the visible corner at x<sub>d</sub> = 1.75 m, which "
                     "this reproduces, and explains it by cable 1 changing configuration; but u<sub>1</sub>&middot;d changes "
                     "sign elsewhere (above). What happens at the corner is an exchange of the limits between two cables "
                     "that pull along one line." if s.get("thesis_geometry") else ""))
    sp = [c for c in o["active_set_changes"] if c["quantity"].startswith("v_max") and not c.get("aligned_cables")]
    if sp:
        items.append("<b>Barely visible corners</b>" + (" (the thesis reports one at 2.4 m, for cable 3)"
                     if s.get("thesis_geometry") else "") + " appear here only in the speed ranges, where the cable whose torque limit bounds the speed changes: " + "; ".join(
                         f"{_e(c['quantity'])} at x<sub>d</sub> = {c['s']:.4f} m "
                         f"({_e(', '.join(sorted(set(c['before']) - set(c['after']))))} &rarr; "
                         f"{_e(', '.join(sorted(set(c['after']) - set(c['before']))))})" for c in sp) + ".")
    mfd = o["max_force_index_max_abs_difference [m/s^2]"]
    if not o["torque_limits_active_at_rest"]:
        items.append("<b>Torque limits do not bind at rest</b> with these parameters: no torque limit is active at "
                     "a<sub>max</sub> or a<sub>min</sub>, so a<sub>max</sub> equals the earlier max-force index of sec. 3.2 "
                     f"divided by the mass (largest difference {_num(mfd)} m/s<sup>2</sup>); the drum inertia does not "
                     "change a<sub>max</sub> either, as long as the torques it adds stay inside their limits.")
    else:
        items.append("<b>Torque limits bind at rest</b> at some points: there the drum inertia lowers a<sub>max</sub> "
                     f"below the earlier max-force index of sec. 3.2 (largest difference {_num(mfd)} m/s<sup>2</sup>).")
    f = o["speed_range_limited_by_torque_fraction"]
    rb = s["robot"]
    cmax, rtmax = min(rb["torque_max [N m]"]), max(r * t for r, t in zip(rb["drum_radius [m]"], rb["tension_max [N]"]))
    full = s["index"]["full"]
    v_lo = min(full["speed_max_accel"]["smallest"]["value"], full["speed_max_decel"]["smallest"]["value"])
    v_hi = max(full["speed_max_accel"]["largest"]["value"], full["speed_max_decel"]["largest"]["value"])
    items.append("<b>The speed ranges come from the torque limits</b>, through the centripetal term "
                 "(|v|<sup>2</sup> &minus; (u<sub>i</sub>&middot;v)<sup>2</sup>)/l<sub>i</sub> of the cable accelerations that the "
                 f"drums must follow: a torque limit is active at the upper end of the range at {100 * f['accel']:.0f} % of "
                 f"the points for a<sub>max</sub> and {100 * f['decel']:.0f} % for a<sub>min</sub>. With c<sub>max</sub> = {cmax:g} N m "
                 f"against r &tau;<sub>max</sub> = {rtmax:g} N m the ranges are wide ({_num(v_lo, 3)}&ndash;{_num(v_hi, 3)} m/s), "
                 f"far above the law's peak speed of {s['law']['peak_speed [m/s]']:.3f} m/s.")
    t = s["torques"]
    items.append(f"<b>Torques of the 1.54 s law</b> peak at {t['max_abs [N m]']:.4f} N m "
                 f"({100 * t['fraction_of_torque_max']:.1f} % of c<sub>max</sub>)."
                 + (" The thesis's fig. 32 has two torques reaching c<sub>max</sub>; with this mass the law is "
                    "limited by the tension limits (through a<sub>max</sub>), not by the motors."
                    if s.get("thesis_geometry") and t["fraction_of_torque_max"] < 0.99 else ""))
    dm = s.get("checks", {}).get("reduced_mass_derivative")
    if dm:
        rows = "".join(f"<tr><td class=n>{p['s']:.3f}</td><td class=n>{_num(p['library'], 6)}</td>"
                       f"<td class=n>{_num(p['finite_difference'], 6)}</td><td class=n>{_num(p['printed_formula'], 6)}</td></tr>"
                       for p in dm)
        items.append("<b>dm<sub>rid</sub>/dx<sub>d</sub> [kg/m]</b>: derived formula against a central finite difference "
                     "of m<sub>rid</sub> and the formula printed in sec. 4.3:"
                     "<table><tr><th>x<sub>d</sub> [m]</th><th>derived (cdpr)</th><th>finite difference</th>"
                     f"<th>printed</th></tr>{rows}</table>")
    return "<ul>" + "".join(f"<li>{i}</li>" for i in items) + "</ul>"


def render_report(summary: dict, figures: list, png: dict) -> str:
    """The report as one HTML string (no external files needed)."""
    s = summary
    key = "".join(f"<tr><td>{a}</td><td class=n>{b}</td><td class=muted>{c}</td></tr>" for a, b, c in _key_rows(s))
    o = s["observations"]
    mass = s["robot"]["mass [kg]"]
    hull = s["law_check"]["hull"]
    m154 = o.get("mass_for_min_duration_1.54s [kg]")
    need = (hull["min_duration"] / s["law"]["duration [s]"]) ** 2 if math.isfinite(hull["min_duration"]) else float("nan")
    mass_text = (
        f"<p><b>Platform mass m<sub>OT</sub> = {mass:g} kg (derived).</b> The thesis does not state it. Sec. 4.5 says its "
        "1.54 s law asks &ldquo;practically the maximum performance&rdquo; of the robot. The binding limit of the law is "
        "a<sub>max</sub> near the start, set by the tension limits (the torques do not bind), so a<sub>max</sub> scales as "
        "1/m and the shortest guaranteed duration as &radic;m. This run gives a shortest guaranteed duration (hull rule) of "
        f"{_shortest(hull['min_duration'], unit=' s')} at m = {mass:g} kg, so the duration equals 1.54 s at m = "
        f"{_num(m154, 4)} kg; {mass:g} kg is the round value just below, for which the 1.54 s law needs "
        f"{100 * need:.1f} % of the guaranteed acceleration at its tightest point "
        "(see <code>src/cdpr/data/thesis_planar4.yaml</code>).</p>")
    corr = "".join(f"<li><b>{a}.</b> {b}</li>" for a, b in CORRECTIONS)
    figs = []
    for f in figures:
        data = base64.b64encode(png[f["stem"]]).decode("ascii")
        figs.append(f"<figure id='{_e(f['stem'])}'><img alt='{_e(f['stem'])}' src='data:image/png;base64,{data}'>"
                    f"<figcaption><b>Fig. {_e(f['thesis_figure'])}</b> ({_e(f['stem'])}). {_e(f['caption'])} "
                    f"Data: <code>{_e(f['stem'])}.csv</code>.</figcaption></figure>")
    toc = " &middot; ".join(f"<a href='#{_e(f['stem'])}'>{_e(f['thesis_figure'])}</a>" for f in figures)
    path = s["path"]
    law = s["law"]
    timings = s.get("timings", {})
    tim = "".join(f"<tr><td>{_e(k)}</td><td class=n>{v:.2f}</td></tr>" for k, v in timings.items()
                  if not k.startswith("figure "))
    fig_time = sum(v for k, v in timings.items() if k.startswith("figure "))
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{_e(s['title'])}</title>
<meta name="viewport" content="width=device-width, initial-scale=1"><style>{_CSS}</style></head><body>
<h1>The case study of chapter 4, reproduced</h1>
<p class=muted>Bianconi, <i>Un modello semplificato per la valutazione delle prestazioni di robot a cavi</i>, Padova 2016,
ch. 4 &mdash; computed by cdpr {_e(s['cdpr_version'])} (Python {_e(s['python'])}, LP solver: {_e(s['solver'])}).</p>
<p>Planar robot with a point platform, 4 cables from the corners of a 5 m &times; 5 m frame, no gravity, no friction, massless
rigid cables, identical drums. Straight path ({path['start [m]'][0]:g}, {path['start [m]'][1]:g}) &rarr;
({path['end [m]'][0]:g}, {path['end [m]'][1]:g}) m, length {path['length [m]']:.4f} m, angle {path['angle [rad]']:.4f} rad;
the guaranteed-acceleration index on the full and on the simplified model at {s['index']['full']['points']} points; the
{law['duration [s]']:g} s 5th-order polynomial rest-to-rest law (peak speed {law['peak_speed [m/s]']:.3f} m/s, peak
acceleration {law['peak_accel [m/s^2]']:.3f} m/s<sup>2</sup>) checked against it, its torques by the thesis's
inverse-dynamics method and their forward simulation.</p>

<h2>Key numbers</h2>
<table><tr><th>quantity</th><th>value</th><th>note</th></tr>{key}</table>

<h2>Parameters</h2>
{_robot_table(s)}
{mass_text}
<p>Motion: {_e(s['robot']['motion'])}; gravity {_e(s['robot']['gravity [m/s^2]'])} m/s<sup>2</sup>. Index: {s['index']['full']['points']}
equally spaced points; law check: {hull['samples']} samples in time under the &lsquo;hull&rsquo; rule (guaranteed: the speed
allowed for an acceleration lies under the chord between the two ranges) and the &lsquo;thesis&rsquo; rule (the range of
a<sub>max</sub> while accelerating, that of a<sub>min</sub> while decelerating); simulation: {s['verification']['samples']}
comparison times (the thesis's 0.01 s step), torques fed forward ({_e(s['verification']['torque_input'])}), DOP853 at
rtol 10<sup>&minus;10</sup>, atol 10<sup>&minus;12</sup>.</p>

<h2>Corrections to the thesis's printed formulas</h2>
<p>This computation derives every quantity from one set of conventions (u<sub>i</sub> from the platform towards the anchor,
S = [u<sub>i</sub>], J = &minus;S<sup>T</sup>, drum angle positive reeling in) and does not copy these printed formulas:</p>
<ul>{corr}</ul>

<h2>Observations</h2>
{_observations(s)}

<h2>Figures</h2>
<p>Numbered as in the thesis. Fig. 33 of the thesis, the Simulink block diagram of the forward dynamics, is not reproduced:
the forward model here is <code>cdpr.simulation.simulate</code> (scipy <code>solve_ivp</code> on the full model of platform and
drums with rigid, massless cables), which replaces it. Fig. 31 (b) adds the guaranteed (hull) reading of the speed ranges.</p>
<p class=muted>{toc}</p>
{''.join(figs)}

<h2>Run</h2>
<table><tr><th>step</th><th>time [s]</th></tr>{tim}<tr><td>figures (PNG + SVG + CSV)</td><td class=n>{fig_time:.2f}</td></tr></table>
<p class=muted>Every figure is also written as PNG and SVG, the data behind it as CSV with units in the headers, and all
numbers of this page in <code>summary.json</code>.</p>
</body></html>
"""
