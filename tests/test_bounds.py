"""Bounded work and memory of the study commands (issue #29, "hangs and memory"): each estimates
its work and memory before starting and refuses above a bound in one line naming the field, the
value and what it would need (exit 2), and an accepted case near the bound runs within it (peak
memory measured in a subprocess with ``resource.getrusage``, work counted in evaluations, no
wall-clock assertions). Also the study options that gave a traceback or a wrong answer: a design
seed beyond 32 bits, a design law out of range, motor sizing at too few samples, and a robot whose
torque limit a margin tightens below its accepted range."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from cli_run import run_cli

from cdpr import _limits
from cdpr.robot_file import default_robot, load_robot
from cdpr.trajectory import StraightPath, make_law

ROOT = Path(__file__).resolve().parents[1]
SPATIAL = ROOT / "examples" / "robots" / "spatial_8_cables.yaml"
PATH = StraightPath([1.5, 4.0], [4.0, 1.0])


def _refused(capsys_or_result, *parts):
    rc, out, err = capsys_or_result
    assert rc == 2 and err.count("\n") == 1 and "Traceback" not in err and out == "", (rc, out, err)
    for part in parts:
        assert part in err, err
    return err


def _peak_rss_mb(code: str) -> float:
    """Peak resident memory [MB] of a fresh interpreter running ``code`` (it prints nothing else)."""
    prog = textwrap.dedent(code) + "\nimport resource\nprint(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\n"
    res = subprocess.run([sys.executable, "-c", prog], capture_output=True, text=True, cwd=ROOT, check=True)
    return int(res.stdout.split()[-1]) / 1024  # ru_maxrss is in kB on Linux


# ---------------------------------------------------------------------------- optimal: an accepted robot
def test_a_margin_below_the_accepted_range_still_gives_a_result(capsys):
    """``torque_max = 1e-12`` N m is accepted by validate; the 1e-3 margin tightens it to 9.99e-13,
    which was re-validated and refused. Now the motion is a result: infeasible, because at rest
    the torque limit over the drum radius (1e-11 N) is below tension_min (0.1 N)."""
    from cdpr.formulation.models import _tightened

    robot = default_robot().replace(torque_max=np.full(4, 1e-12))
    tight = _tightened(robot, 1e-3)
    assert np.array_equal(tight.torque_max, (1 - 1e-3) * robot.torque_max)
    span = robot.tension_max - robot.tension_min
    assert np.allclose(tight.tension_min, robot.tension_min + 1e-3 * span, rtol=0, atol=0)
    assert np.all(tight.torque_max / tight.drum_radius < tight.tension_min)  # nothing can hold it
    rc, out, err = run_cli(capsys, "optimal", "--set", "defaults.torque_max=1e-12", "--json")
    assert rc == 1 and err == "", err
    assert json.loads(out)["status"] == "infeasible"


# ---------------------------------------------------------------------------- design studies
def _study(tmp_path, **changes):
    import yaml

    study = {"format": "cdpr-design/1", "vary": {"defaults.drum_radius": {"min": 0.05, "max": 0.15}},
             "objective": {"kind": "max-accel", "region": {"min": [1.5, 1.5], "max": [3.5, 3.5], "points": 3}},
             "optimizer": {"maxiter": 1, "popsize": 2, "seed": 0}}
    for k, v in changes.items():
        study[k] = {**study[k], **v} if k == "optimizer" else v
    f = tmp_path / "study.yaml"
    f.write_text(yaml.safe_dump(study))
    return f


def test_design_seed_beyond_32_bits_is_refused_in_one_line(tmp_path, capsys):
    from cdpr.studies.design import load_study

    f = _study(tmp_path, optimizer={"seed": 10**29})
    _refused(run_cli(capsys, "design", str(f)), "optimizer.seed: expected a whole number from 0 to 4294967295")
    assert load_study(_study(tmp_path, optimizer={"seed": 2**32 - 1})).optimizer["seed"] == 2**32 - 1


@pytest.mark.parametrize("duration, part", [(1e10, "beyond the longest law, 1e+09 s"), (1e-6, "is too short for")])
def test_design_law_duration_out_of_range_is_refused_in_one_line(tmp_path, capsys, duration, part):
    f = _study(tmp_path, objective={"kind": "min-torque", "paths": [{"start": [1.5, 4], "end": [4, 1]}],
                                    "law": {"name": "poly5", "duration": duration}})
    _refused(run_cli(capsys, "design", str(f)), "objective.law.duration: ", part)


def test_design_region_points_beyond_the_memory_bound_are_refused_before_the_grid(tmp_path, capsys):
    """100000 points per axis of a planar region: 1e10 points, whose grid alone is 149 GiB."""
    f = _study(tmp_path, objective={"kind": "max-accel",
                                    "region": {"min": [1.5, 1.5], "max": [3.5, 3.5], "points": 100000}})
    need = (_limits.index_result_bytes(10**10, 4, 2) + 16 * 10**10) / 2**20
    _refused(run_cli(capsys, "design", str(f)), f"objective.region.points: 100000 per axis (10000000000 points of 4 "
                                                f"cables) need a result of {need:.0f} MB, more than the 640 MB")


def test_design_population_and_designs_beyond_their_bounds_are_refused(tmp_path, capsys):
    from cdpr.studies.design import MAX_DESIGNS, MAX_POPULATION

    f = _study(tmp_path, optimizer={"popsize": 10**6, "maxiter": 10})
    _refused(run_cli(capsys, "design", str(f)), "optimizer.popsize: 1000000 x 1 variables would be a population of "
             f"1000000 designs, more than the {MAX_POPULATION} a generation may take")
    f = _study(tmp_path, optimizer={"popsize": MAX_POPULATION, "maxiter": 20})
    _refused(run_cli(capsys, "design", str(f)), f"optimizer.popsize: {MAX_POPULATION} x 1 variables x 21 generations",
             f"would be {21 * MAX_POPULATION} designs, more than the {MAX_DESIGNS}")


@pytest.mark.slow
def test_a_design_search_at_the_bound_of_designs_stays_within_the_memory_bound():
    """(maxiter + 1) popsize variables = MAX_DESIGNS at the largest population, each design a
    cheap stand-in for the index (the records the search holds are what the bound is for)."""
    from cdpr.studies.design import MAX_DESIGNS, MAX_POPULATION

    mb = _peak_rss_mb(f"""
        import cdpr.studies.design as d
        d.evaluate_design = lambda study, x: {{"parameters": study.parameters(x), "objective": float(sum(x)),
                                               "value": -float(sum(x)), "status": "ok"}}
        study = d.study_from_mapping({{"format": "cdpr-design/1",
            "vary": {{"defaults.drum_radius": {{"min": 0.05, "max": 0.15}},
                      "cables.3.anchor": {{"min": [4.5, 4.5], "max": [5.5, 5.5]}},
                      "cables.4.anchor": {{"min": [-0.5, 4.5], "max": [0.5, 5.5]}}}},
            "objective": {{"kind": "max-accel", "region": {{"min": [1.5, 1.5], "max": [3.5, 3.5], "points": 2}}}},
            "optimizer": {{"maxiter": {MAX_DESIGNS // MAX_POPULATION - 1}, "popsize": {MAX_POPULATION // 5},
                           "seed": 0, "tol": 1e-12}}}})
        res = d.run_design(study)
        assert res.evaluations == {MAX_DESIGNS}, res.evaluations
    """)
    assert mb < _limits.MEMORY_BOUND / 2**20, mb


# ---------------------------------------------------------------------------- motor sizing
def test_size_refuses_too_few_samples_and_the_smallest_count_is_close_to_many_samples(capsys, tmp_path):
    """At 2 samples a poly5 law is seen at rest only (0.0224 N m, the static torque, was printed);
    at the smallest accepted count the torque is within 0.2 % of the one at 1001 samples."""
    from cdpr.studies.design import MIN_SIZING_SAMPLES, motor_sizing

    _refused(run_cli(capsys, "size", "--duration", "1.54", "--samples", "2"),
             f"--samples: 2 samples are fewer than the {MIN_SIZING_SAMPLES} motor sizing needs")
    text = (ROOT / "examples" / "designs" / "motor_sizing.yaml").read_text().replace("samples: 101", "samples: 3")
    assert "samples: 3" in text
    study = tmp_path / "s.yaml"
    study.write_text(text)
    _refused(run_cli(capsys, "design", str(study)),
             f"objective.samples: 3 samples are fewer than the {MIN_SIZING_SAMPLES} motor sizing needs")
    robot = default_robot()
    few = motor_sizing(robot, [PATH], 1.54, samples=MIN_SIZING_SAMPLES, rtol=1e-6)
    many = motor_sizing(robot, [PATH], 1.54, samples=1001, rtol=1e-6)
    assert many.torque == pytest.approx(0.09493, rel=1e-4)  # 0.0949341 (hull rule), 0.0949303 (exact)
    assert few.torque == pytest.approx(many.torque, rel=2e-3)
    assert motor_sizing(robot, [PATH], 1.54, samples=2, rtol=1e-6).torque < 0.25 * many.torque  # the old answer


def test_size_work_and_bracket_bounds_are_refused_in_one_line(capsys):
    from cdpr.studies.design import sizing_checks

    assert sizing_checks(1e-6) == 23  # the checks motor_sizing takes on the thesis path (test_design)
    _refused(run_cli(capsys, "size", "--duration", "1.54", "--samples", "1000000"),
             "--samples: 1000000 samples x 1 path(s) x about 23 law checks (rtol 1e-06) would need about 23000000 "
             "index points, more than the 1000000 a run may take; use at most 43478 samples")
    _refused(run_cli(capsys, "size", "--duration", "1.54", "--rtol", "1e-16"), "--rtol: expected a number in [1e-12, 1)")


@pytest.mark.slow
def test_a_law_check_at_the_largest_accepted_sizing_samples_stays_within_the_memory_bound():
    """A sizing's memory is one law check's (the checks run one after the other)."""
    k = _limits.WORK_POINTS // 23
    mb = _peak_rss_mb(f"""
        from cdpr.law_check import check_law
        from cdpr.robot_file import default_robot
        from cdpr.trajectory import StraightPath, make_law
        path = StraightPath([1.5, 4.0], [4.0, 1.0])
        c = check_law(default_robot(), path, make_law("poly5", duration=1.54, length=path.length), samples={k})
        assert c.feasible
    """)
    assert mb < _limits.MEMORY_BOUND / 2**20, mb


# ---------------------------------------------------------------------------- orientation workspace
@pytest.mark.parametrize("steps", [dict(), dict(tilt_steps=1), dict(tilt_steps=5, azimuth_steps=7, yaw_steps=2),
                                   dict(yaw_steps=1), dict(tilt_max=0.0), dict(yaw_max=0.0, yaw_steps=4)])
def test_orientation_count_is_the_size_of_the_set(steps):
    from cdpr.studies.orientation import orientation_count, orientation_set

    tilt, yaw = steps.pop("tilt_max", 0.05), steps.pop("yaw_max", 0.3)
    assert orientation_count(tilt, yaw, **steps) == len(orientation_set(tilt, yaw, **steps))


@pytest.mark.parametrize("args, part", [
    (["--resolution", "1000,1000,1000"], "resolution: 1000 x 1000 x 1000 positions x 27 orientations need a result of"),
    (["--tilt-steps", "1000000"], "resolution: 8 x 6 x 4 positions x 11999991 orientations need a result of"),
    (["--azimuth-steps", "1000000"], "resolution: 8 x 6 x 4 positions x 6000003 orientations"),
    (["--yaw-steps", "1000000"], "resolution: 8 x 6 x 4 positions x 9000000 orientations"),
    (["--sample", "1000000"], "resolution: 8 x 6 x 4 positions x 1000000 orientations"),
])
def test_orientation_workspace_beyond_the_memory_bound_is_refused_before_anything_is_made(capsys, args, part):
    err = _refused(run_cli(capsys, "workspace", "orientation", str(SPATIAL), *args), part)
    assert "more than the 640 MB an analysis may take (memory bound 1 GB)" in err


def test_orientation_workspace_memory_per_evaluation_is_within_its_estimate(monkeypatch, tmp_path):
    """tracemalloc's peak over the computation, summary and save of 111 000 position-orientation
    pairs (the chunks' LPs replaced by arrays of their shapes) against EVALUATION_BYTES."""
    import tracemalloc

    import cdpr.studies.orientation as so

    def fake(shared, P):
        O = shared[1]
        return np.ones((len(P), len(O)), bool), np.full((len(P), len(O)), 1.5), np.full((len(P), len(O)), "ok", "<U16")

    monkeypatch.setattr(so, "_chunk_task", fake)
    O = so.orientation_set(0.05, 0.3, tilt_steps=10)
    tracemalloc.start()
    try:
        ws = so.orientation_workspace(load_robot(SPATIAL), (10, 10, 10), O, chunk=256)
        ws.summary()
        ws.save(tmp_path / "a.npz")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert ws.evaluations == 111_000
    assert 73 * ws.evaluations < peak <= so.EVALUATION_BYTES * ws.evaluations, peak / ws.evaluations


@pytest.mark.slow
def test_an_orientation_workspace_near_the_memory_bound_stays_within_it():
    """23 x 24 x 24 positions x 219 orientations: 97 % of the result bound; LPs stood in for."""
    import cdpr.studies.orientation as so

    n = 23 * 24 * 24 * so.orientation_count(0.05, 0.3, tilt_steps=19)
    assert 0.9 * _limits.RESULT_BYTES < so.EVALUATION_BYTES * n <= _limits.RESULT_BYTES
    mb = _peak_rss_mb("""
        import os, tempfile
        import numpy as np
        import cdpr.studies.orientation as so
        from cdpr.robot_file import load_robot
        def fake(shared, P):
            O = shared[1]
            return np.ones((len(P), len(O)), bool), np.full((len(P), len(O)), 1.5), np.full((len(P), len(O)), "ok", "<U16")
        so._chunk_task = fake
        ws = so.orientation_workspace(load_robot("examples/robots/spatial_8_cables.yaml"), (23, 24, 24),
                                      so.orientation_set(0.05, 0.3, tilt_steps=19), chunk=256)
        ws.summary()
        with tempfile.TemporaryDirectory() as d:
            ws.save(os.path.join(d, "a.npz"))
    """)
    assert mb < _limits.MEMORY_BOUND / 2**20, mb


# ---------------------------------------------------------------------------- simulations
@pytest.mark.parametrize("ea, part", [
    ("1e-12", "cables.1.cable_stiffness: EA 1e-12 N stretches cable 1 to 1e+11 times its unstretched length"),
    ("1e9", "cables.1.cable_stiffness: EA 1e+09 N stretches cable 1 by 2.24e-10 of its length"),
    ("1e15", "cables.1.cable_stiffness: EA 1e+15 N stretches cable 1 by 2.24e-16 of its length"),
])
def test_elastic_simulation_with_cables_it_cannot_resolve_is_refused(capsys, ea, part):
    _refused(run_cli(capsys, "simulate", "--elastic", "--set", f"defaults.cable_stiffness={ea}"), part)


def test_elastic_simulation_beyond_the_step_bound_is_refused_and_its_estimate_is_a_lower_bound(capsys, monkeypatch):
    """The estimate is duration / max_step; the run of an accepted case takes at least that."""
    import scipy.integrate

    from cdpr.elastic import verify_law_elastic

    _refused(run_cli(capsys, "simulate", "--elastic", "--set", "defaults.cable_stiffness=1e5", "--duration", "1e3"),
             "--duration: 1000 s with integrator steps of at most 0.000755 s", "would need at least 1.33e+06 "
             f"integrator steps, more than the {_limits.MAX_STEPS}")
    robot = default_robot().replace(cable_stiffness=np.full(4, 1e4))
    law = make_law("poly5", duration=1.54, length=PATH.length)
    seen = {}
    real = scipy.integrate.solve_ivp

    def spy(*a, **kw):
        sol = real(*a, **kw)
        seen["steps"], seen["max_step"] = sol.nfev / 12, kw["max_step"]
        return sol

    monkeypatch.setattr(scipy.integrate, "solve_ivp", spy)
    verify_law_elastic(robot, PATH, law, samples=155)
    assert seen["steps"] >= 1.54 / seen["max_step"], seen


def test_rigid_simulation_beyond_the_evaluation_bound_is_refused(capsys):
    from cdpr.simulation._work import MAX_EVALUATIONS

    _refused(run_cli(capsys, "simulate", "--duration", "1e6"), "--duration: 1e+06 s against the machine's fastest "
             f"rate 1.06 rad/s", f"integrator evaluations (an inverse dynamics each), more than the {MAX_EVALUATIONS}")


def test_rigid_simulation_work_estimate_against_the_run():
    """The estimate from the linearised machine (omega_max) against the evaluations of the run, on
    the thesis robot (a 20 s law) and on the spatial one (2 s): within a factor 1.5 above."""
    from cdpr.robot_file import load_robot
    from cdpr.simulation import verify_law
    from cdpr.simulation._work import EVALUATIONS_PER_RADIAN, EVALUATIONS_START, fastest_rate

    for robot, path, T in ((default_robot(), PATH, 20.0),
                           (load_robot(SPATIAL), StraightPath([-0.3, 0, 1], [0.3, 0.2, 1.2]), 2.0)):
        law = make_law("poly5", duration=T, length=path.length)
        w = fastest_rate(robot, path, law)
        est = EVALUATIONS_START + EVALUATIONS_PER_RADIAN * w * T
        ver = verify_law(robot, path, law)
        assert ver.status == "ok"
        assert ver.simulation.nfev <= est <= 1.5 * ver.simulation.nfev, (robot.name, ver.simulation.nfev, est)



@pytest.mark.slow
def test_an_elastic_simulation_near_the_step_bound_stays_within_it():
    """EA 1e6 N (stretch 2.2e-7, above MIN_STRETCH) over a law of 95 % of the step bound: the run's
    steps within 1.25 times the bound, its memory within the memory bound."""
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(f"""
        import resource
        import numpy as np
        from cdpr import _limits
        from cdpr.elastic import verify_law_elastic
        from cdpr.elastic.simulation import _default_max_step, check_elastic_run
        from cdpr.elastic.stiffness import unstretched_lengths
        from cdpr.robot_file import default_robot
        from cdpr.tensions import inverse_dynamics
        from cdpr.trajectory import StraightPath, law_states, make_law
        robot = default_robot().replace(cable_stiffness=np.full(4, 1e6))
        path = StraightPath([1.5, 4.0], [4.0, 1.0])
        law = make_law("poly5", duration=1.0, length=path.length)
        q, v, a = law_states(robot, path, law, np.array([0.0]))
        tau0 = inverse_dynamics(robot, q, v, a).tension[0]
        h = _default_max_step(robot, unstretched_lengths(robot, q[0], tau0), robot.cable_stiffness)
        law = make_law("poly5", duration=0.95 * _limits.MAX_STEPS * h, length=path.length)
        check_elastic_run(robot, path, law)  # accepted
        ver = verify_law_elastic(robot, path, law, samples=155)
        print(ver.simulation.nfev / 12, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
    """)], capture_output=True, text=True, cwd=ROOT, check=True).stdout.split()
    steps, mb = float(out[-2]), float(out[-1])
    assert 0.95 * _limits.MAX_STEPS <= steps <= 1.25 * _limits.MAX_STEPS, steps
    assert mb < _limits.MEMORY_BOUND / 2**20, mb
