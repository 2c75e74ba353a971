"""Design studies and motor sizing: the bisection's answer checked by the law check itself
(feasible at it, not just below, the law's shortest duration equal to its own there); every logged
design re-evaluated directly with the index; the search identical serially and in processes."""

from __future__ import annotations

import json

import numpy as np
import pytest

import cdpr
from cdpr.law_check import check_law
from cdpr.studies.design import PENALTY, DesignError, motor_sizing, run_design, study_from_mapping
from cdpr.trajectory import StraightPath, make_law
from cli_run import run_cli

PATH = StraightPath((1.5, 4.0), (4.0, 1.0))

STUDY = {
    "format": "cdpr-design/1",
    "vary": {"defaults.drum_radius": {"min": 0.05, "max": 0.15}, "cables.3.anchor": {"min": [4.8, 4.8], "max": [5.2, 5.2]}},
    "objective": {"kind": "max-accel", "region": {"min": [2, 2], "max": [3, 3], "points": 2}, "directions": 4},
    "optimizer": {"maxiter": 1, "popsize": 2, "seed": 3},
}


def _check(robot, c, T, samples=101):
    r = robot.replace(torque_max=np.full(robot.m, c))
    return check_law(r, PATH, make_law("poly5", duration=T, length=PATH.length), samples=samples)


def test_motor_sizing_is_feasible_at_its_answer_and_not_just_below():
    robot = cdpr.load_robot()
    T, rtol = 1.54, 1e-4
    sz = motor_sizing(robot, [PATH], T, samples=101, rtol=rtol)
    assert sz.status == "ok" and 0 < sz.torque < 0.3  # the thesis motors (0.3 N m) are larger than needed
    at, below = _check(robot, sz.torque, T), _check(robot, sz.torque * (1 - 1e-3), T)
    assert at.feasible and not below.feasible
    assert not _check(robot, sz.lower, T).feasible and sz.lower >= sz.torque * (1 - rtol)
    # at the answer the torque binds: the law's own shortest duration is its duration
    assert at.min_duration == pytest.approx(T, rel=2e-3) and at.min_duration <= T * (1 + 1e-12)
    # a shorter law needs more torque (monotone)
    assert motor_sizing(robot, [PATH], 1.6, samples=101, rtol=1e-3).torque < sz.torque


def test_motor_sizing_and_cdpr_size_use_and_name_the_exact_rule_by_default(capsys):
    """The default rule of motor sizing is the exact one (the same torque as asking for it), the
    result carries it, and ``cdpr size`` names it beside the torque."""
    robot = cdpr.load_robot()
    default = motor_sizing(robot, [PATH], 1.54, samples=51, rtol=1e-3)
    exact = motor_sizing(robot, [PATH], 1.54, samples=51, rtol=1e-3, rule="exact")
    hull = motor_sizing(robot, [PATH], 1.54, samples=51, rtol=1e-3, rule="hull")
    assert default == exact and default.rule == "exact" and hull.rule == "hull"
    rc, out, err = run_cli(capsys, "size", "--duration", "1.54", "--samples", "51", "--rtol", "1e-3")
    assert rc == 0, err
    assert f"smallest motor torque for the 1.54 s poly5 law (exact rule): {exact.torque:.6g} N m" in out
    rc, out, err = run_cli(capsys, "size", "--duration", "1.54", "--samples", "51", "--rtol", "1e-3", "--json")
    assert rc == 0 and json.loads(out)["rule"] == "exact"


def test_motor_sizing_reports_a_law_no_torque_makes_feasible():
    robot = cdpr.load_robot()
    sz = motor_sizing(robot, [PATH], 1.3, samples=101, torque_cap=3.0)
    assert sz.status == "infeasible" and np.isnan(sz.torque) and sz.lower == 3.0
    assert not _check(robot, 3.0, 1.3).feasible  # the tension limits forbid it


def _direct_worst(params):
    robot = cdpr.load_robot(None, [f"{k}={json.dumps(v)}" for k, v in params.items()])
    P = np.array([[2, 2], [2, 3], [3, 2], [3, 3]], float)
    worst = np.inf
    for ang in np.arange(4) * np.pi / 2:  # the 4 directions of the circle, a_max only
        g = cdpr.guaranteed_acceleration(robot, P, [np.cos(ang), np.sin(ang)], solver="reference")
        assert np.all(np.isin(g.status, ("ok", "unbounded")))
        worst = min(worst, g.accel_max.min())
    return worst


def test_design_log_equals_direct_evaluations_and_the_engine_does_not_matter(tmp_path):
    study = study_from_mapping(STUDY)
    assert study.bounds == [(0.05, 0.15), (4.8, 5.2), (4.8, 5.2)]
    res = run_design(study, tmp_path / "a.jsonl")
    lines = (tmp_path / "a.jsonl").read_text().splitlines()
    assert lines[0] == '{"format":"cdpr-design-log/1"}'
    recs = [json.loads(s) for s in lines[1:]]
    assert len(recs) == res.evaluations == 12 and [r["evaluation"] for r in recs] == list(range(12))
    for r in recs[:2] + [min(recs, key=lambda r: r["objective"])]:
        assert r["value"] == pytest.approx(_direct_worst(r["parameters"]), rel=1e-6)
        assert r["objective"] == -r["value"]
    best = min(recs, key=lambda r: r["objective"])
    assert res.parameters == best["parameters"] and res.objective == best["objective"]
    lo = [b[0] for b in study.bounds]
    hi = [b[1] for b in study.bounds]
    for r in recs:
        x = [r["parameters"]["defaults.drum_radius"], *r["parameters"]["cables.3.anchor"]]
        assert np.all(np.array(x) >= lo) and np.all(np.array(x) <= hi)
    res2 = run_design(study, tmp_path / "b.jsonl", jobs=2, batch=2)  # on the workers, whatever the job's size
    assert res2.engine == "processes"
    assert (tmp_path / "b.jsonl").read_text() == (tmp_path / "a.jsonl").read_text() and res2 == res


def test_an_invalid_design_scores_the_penalty():
    from cdpr.studies.design import evaluate_design

    study = study_from_mapping({**STUDY, "vary": {"defaults.tension_min": {"min": 0.1, "max": 0.7}}})
    rec = evaluate_design(study, [0.6])  # tension_min above tension_max (0.5 N)
    assert rec["objective"] == PENALTY and rec["status"].startswith("invalid:") and rec["value"] is None


@pytest.mark.parametrize("change, match", [
    ({"vary": {"defaults.drum_radius": {"min": 0.2, "max": 0.1}}}, "min must be below max"),
    ({"colour": 1}, "colour: unknown key"),
    ({"objective": {"kind": "fastest"}}, "objective.kind"),
    ({"objective": {"kind": "min-torque", "paths": [{"start": [1, 1], "end": [2, 2]}], "law": {"duration": 2}},
      "vary": {"cables.*.torque_max": {"min": 0.1, "max": 0.2}}}, "cannot vary"),
    ({"vary": {"platform.colour": {"min": 0, "max": 1}}}, "robot:"),
    ({"optimizer": {"popsize": 0}}, "optimizer.popsize"),
])
def test_bad_study_files_name_the_field(change, match):
    with pytest.raises(DesignError, match=match):
        study_from_mapping({**STUDY, **change})


def test_command_lines(tmp_path, capsys):
    """``cdpr design`` and ``cdpr size`` in this process (run_cli): their JSON, the log, the exit statuses."""
    import yaml

    f = tmp_path / "study.yaml"
    f.write_text(yaml.safe_dump({**STUDY, "vary": {"defaults.drum_radius": {"min": 0.05, "max": 0.15}}}))
    rc, out, err = run_cli(capsys, "design", str(f), "--log", str(tmp_path / "log.jsonl"), "--json")
    assert rc == 0, err
    d = json.loads(out)
    logged = (tmp_path / "log.jsonl").read_text().splitlines()[1:]
    assert d["evaluations"] == len(logged) > 0 and d["status"] == "ok" and d["value"] > 0
    assert d["objective"] == min(json.loads(s)["objective"] for s in logged)
    rc, _, err = run_cli(capsys, "design", str(f), "--log", str(tmp_path / "log.jsonl"))
    assert rc == 2 and "--force" in err
    rc, out, _ = run_cli(capsys, "size", "--duration", "1.3", "--samples", "51", "--torque-cap", "1", "--json")
    assert rc == 1 and json.loads(out)["status"] == "infeasible"


def test_the_search_ends_in_the_study_files_words():
    """Not scipy's raw 'Maximum number of iterations has been exceeded.': the end names
    optimizer.maxiter and optimizer.tol, with a status; the counts follow from the study (popsize
    x variables designs a generation, maxiter generations after the first)."""
    study = study_from_mapping({**STUDY, "optimizer": {"maxiter": 1, "popsize": 2, "seed": 3, "tol": 1e-12}})
    res = run_design(study)
    assert res.optimizer_status == "maxiter" and res.generations == 1
    assert res.evaluations == (1 + 1) * 2 * 3
    assert res.message.startswith("stopped after 1 generation (optimizer.maxiter = 1) without converging to "
                                  "optimizer.tol = 1e-12")
    assert "Maximum number" not in res.message and res.to_dict()["optimizer_status"] == "maxiter"
    easy = run_design(study_from_mapping({**STUDY, "vary": {"defaults.drum_radius": {"min": 0.05, "max": 0.15}},
                                          "optimizer": {"maxiter": 5, "popsize": 2, "seed": 3, "tol": 1e6}}))
    assert easy.optimizer_status == "converged" and easy.generations < 5
    assert easy.message.startswith(f"converged after {easy.generations} generation")


def test_motor_sizing_says_the_tension_limits_bind_and_their_shortest_duration():
    """1.2 s along the thesis path: no torque up to 30 N m will do, because the tension limits
    bind: the shortest law they allow with the torque unbounded (check_law with torque_max = inf)
    is longer, and is feasible at the cap just above it; below the cap's reach, the cap binds."""
    robot = cdpr.load_robot()
    sz = motor_sizing(robot, [PATH], 1.2, samples=101, torque_cap=30.0)
    assert sz.status == "infeasible" and sz.binding == "tension_limits"
    free = robot.replace(torque_max=np.full(robot.m, np.inf))
    t = check_law(free, PATH, make_law("poly5", duration=1.2, length=PATH.length), samples=101).min_duration
    assert sz.min_duration_unbounded == pytest.approx(t, rel=1e-12) and 1.2 < t < 1.6
    assert _check(robot, 30.0, t * (1 + 1e-3)).feasible
    assert not check_law(free, PATH, make_law("poly5", duration=t * (1 - 1e-3), length=PATH.length),
                         samples=101).feasible
    capped = motor_sizing(robot, [PATH], 1.6, samples=101, torque_cap=0.01)
    assert capped.status == "infeasible" and capped.binding == "torque_cap"
    assert capped.min_duration_unbounded < 1.6 and _check(robot, 30.0, 1.6).feasible
    ok = motor_sizing(robot, [PATH], 1.6, samples=101, rtol=1e-3)
    assert ok.binding is None and np.isnan(ok.min_duration_unbounded)


def _path_law_feasible(robot, path, c, T, samples=51):
    from cdpr.trajectory import make_path_law

    r = robot.replace(torque_max=np.full(robot.m, c))
    return check_law(r, path, make_path_law("poly5", path, T), samples=samples).feasible


def test_size_and_design_take_a_path_file(tmp_path, capsys):
    """``cdpr size --path`` and a design's ``paths: [{file: ...}]`` size the motors along the
    circle of examples/paths: the answer is feasible along it (the law check itself) and 0.1 %
    less is not; the design's value equals motor_sizing along the loaded path."""
    import yaml

    from cdpr.paths import load_path
    from cdpr.studies.design import evaluate_design

    robot = cdpr.load_robot()
    circle = load_path("examples/paths/circle.yaml")
    rc, out, err = run_cli(capsys, "size", "--path", "examples/paths/circle.yaml", "--duration", "8",
                           "--samples", "51", "--rtol", "1e-4", "--json")
    assert rc == 0, err
    c = json.loads(out)["torque_max [N m]"]
    assert _path_law_feasible(robot, circle, c, 8.0) and not _path_law_feasible(robot, circle, c * (1 - 1e-3), 8.0)
    rc, out, err = run_cli(capsys, "size", "--path", "examples/paths/circle.yaml", "--duration", "2", "--json")
    assert rc == 1 and json.loads(out)["binding"] == "tension_limits"
    assert json.loads(out)["min_duration_unbounded_torque [s]"] > 2
    study = tmp_path / "study.yaml"
    (tmp_path / "circle.yaml").write_text(open("examples/paths/circle.yaml").read())
    study.write_text(yaml.safe_dump({
        "format": "cdpr-design/1", "vary": {"defaults.drum_radius": {"min": 0.05, "max": 0.15}},
        "objective": {"kind": "min-torque", "paths": [{"file": "circle.yaml"}], "law": {"duration": 8},
                      "samples": 51}}))
    from cdpr.studies.design import load_study

    st = load_study(study)
    rec = evaluate_design(st, [0.1])
    direct = motor_sizing(robot.replace(drum_radius=np.full(robot.m, 0.1)), [circle], 8.0, samples=51, rtol=1e-4,
                          solver="fast")
    assert rec["status"] == "ok" and rec["value"] == pytest.approx(direct.torque, rel=1e-12)
    with pytest.raises(DesignError, match=r"objective.paths\[0\]"):
        study_from_mapping({"format": "cdpr-design/1", "vary": {"defaults.drum_radius": {"min": 0.05, "max": 0.15}},
                            "objective": {"kind": "min-torque", "paths": [{"file": "nowhere.yaml"}],
                                          "law": {"duration": 8}}}, base_dir=tmp_path)
