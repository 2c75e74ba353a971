"""The law check of sec. 4.5: verdicts, margins, the shortest guaranteed duration, and the
hull rule against an independent feasibility test at the samples."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from cdpr.law_check import check_law
from cdpr.robot_file import default_robot
from cdpr.trajectory import StraightPath, make_law
from cli_run import run_cli
from test_indices import _attainable

PATH = StraightPath([1.5, 4.0], [4.0, 1.0])


@pytest.fixture(scope="module")
def thesis_check():
    law = make_law("poly5", duration=1.54, length=PATH.length)
    return check_law(default_robot(), PATH, law, samples=201, rule="hull")


def test_thesis_law_is_guaranteed_with_derived_mass(thesis_check):
    c = thesis_check
    assert c.feasible and c.first_violation is None
    assert 1.50 < c.min_duration < 1.54  # "practically the maximum performance" (sec. 4.5)
    assert c.margins["accel_max"] > 0 and c.margins["accel_min"] > 0 and c.margins["speed"] > 0
    np.testing.assert_allclose(c.margins["accel_max"], np.min(c.accel_max - c.accel))


@pytest.mark.parametrize("rule", ["hull", "thesis"])
@pytest.mark.parametrize("law_name", ["poly5", "trapezoid"])
def test_min_duration_is_the_boundary(rule, law_name):
    robot = default_robot()
    law = make_law(law_name, duration=2.0, length=PATH.length)
    T = check_law(robot, PATH, law, samples=151, rule=rule).min_duration
    assert np.isfinite(T) and T > 0
    at = check_law(robot, PATH, law.scaled(duration=T * (1 + 1e-9)), samples=151, rule=rule)
    below = check_law(robot, PATH, law.scaled(duration=T * (1 - 1e-4)), samples=151, rule=rule)
    assert at.feasible
    assert not below.feasible
    assert below.first_violation["limit"] in ("accel_max", "accel_min", "speed")


def test_first_violation_reports_time_and_limit():
    robot = default_robot()
    law = make_law("poly5", duration=1.0, length=PATH.length)
    c = check_law(robot, PATH, law, samples=201)
    fv = c.first_violation
    assert not c.feasible and fv["limit"] == "accel_max"
    i = int(np.argmax(c.accel > c.accel_max))
    assert fv["time"] == pytest.approx(c.time[i])
    np.testing.assert_allclose(fv["position"], PATH.position(c.s[i]))


def test_hull_rule_speeds_are_attainable(thesis_check):
    """Every (a, v) the hull rule admits is attainable by an independent LP at that position."""
    c = thesis_check
    robot = default_robot()
    for i in range(5, 200, 23):
        assert _attainable(robot, c.positions[i], PATH.direction, c.accel[i], c.speed_limit[i] * (1 - 1e-7))


def test_cli_check_json(capsys):
    rc, out, err = run_cli(capsys, "check", "--json")
    assert rc == 0, err
    data = json.loads(out)
    assert set(data) >= {"feasible", "min_duration", "first_violation", "margins"}
    assert data["feasible"] is True and data["first_violation"] is None


def test_cli_index_json_keys_and_values(capsys):
    rc, out, err = run_cli(capsys, "index", "--points", "5", "--json")
    assert rc == 0, err
    data = json.loads(out)
    for key in ("s", "position", "accel_max", "accel_min", "speed_max_accel", "speed_max_decel",
                "tension_accel", "tension_decel", "status", "compute_seconds"):
        assert key in data
    from cdpr.indices import index_along_path

    ref = index_along_path(default_robot(), [1.5, 4], [4, 1], 5)
    np.testing.assert_allclose(data["accel_max"], ref.accel_max, rtol=1e-12)
    np.testing.assert_allclose(data["tension_decel"], ref.decel.tension, rtol=1e-12)
    assert all(a < 0 for a in data["accel_min"])


def test_cli_vector_options_take_negative_values(capsys, monkeypatch):
    """``--start -1,-0.5,0.8`` is a value, not an unknown option (argparse alone refuses it)."""
    monkeypatch.chdir(__import__("pathlib").Path(__file__).parents[1])
    rc, out, err = run_cli(capsys, "index", "examples/robots/spatial_8_cables.yaml",
                           "--start", "-1,-0.5,0.8", "--end", "1,0.5,1.2", "--points", "3", "--json")
    assert rc == 0, err
    data = json.loads(out)
    np.testing.assert_allclose(data["position"][0], [-1, -0.5, 0.8])
    assert all(s == "ok" for s in data["status"])


@pytest.mark.parametrize("torque_max", [0.3, 0.07])
def test_exact_rule_against_inverse_dynamics(torque_max):
    """The exact rule's shortest duration: the index's rules are sufficient, so it is no longer;
    at it inverse dynamics (tension and torque limits, the drum equation directly) finds tensions
    at every sample, and a hair below it does not."""
    from cdpr.tensions import inverse_dynamics
    from cdpr.trajectory import law_states

    robot = default_robot().replace(torque_max=np.full(4, torque_max))
    path = StraightPath((1.5, 4.0), (4.0, 1.0))
    law = make_law("poly5", duration=1.54, length=path.length)
    hull = check_law(robot, path, law, rule="hull")
    exact = check_law(robot, path, law, rule="exact")
    simplified = check_law(robot, path, law, rule="exact", model="simplified")
    assert exact.min_duration <= hull.min_duration * (1 + 1e-12)
    assert simplified.min_duration == pytest.approx(exact.min_duration, rel=1e-9)
    for factor, ok in ((1 + 1e-9, True), (1 - 1e-6, False)):
        at = law.scaled(duration=exact.min_duration * factor)
        chk = check_law(robot, path, at, rule="exact")
        inv = inverse_dynamics(robot, *law_states(robot, path, at, chk.time))
        assert chk.feasible is ok and bool(np.all(inv.status == "ok")) is ok, (factor, np.unique(inv.status))
    # the bounds at the law's speed contain the law's acceleration exactly where the check says so
    assert np.all(exact.accel_min <= exact.accel_max)


def test_exact_rule_accepts_the_time_optimal_motion_where_the_index_rules_do_not():
    from cdpr.time_optimal import time_optimal_motion

    robot = default_robot().replace(torque_max=np.full(4, 0.07))
    path = StraightPath((1.5, 4.0), (4.0, 1.0))
    law = time_optimal_motion(robot, path, points=81).law()
    assert not check_law(robot, path, law, samples=801, rule="hull").feasible
    assert check_law(robot, path, law, samples=801, rule="exact").feasible


# ------------------------------------------------------------------ the exact rule is the default
def curved_path():
    """A line, a quarter arc of radius 1.5 m about the frame's centre and a line, tangent at both
    joins (no stop inside): the index's speed range of a_min is zero on the arc."""
    from cdpr.paths import Arc, Line, Segments

    return Segments([Line([1.0, 1.0], [2.5, 1.0]), Arc([2.5, 2.5], 1.5, -np.pi / 2, 0.0), Line([4.0, 2.5], [4.0, 4.0])])


CURVED_YAML = """format: cdpr-path/1
type: segments
segments:
  - {type: line, start: [1.0, 1.0], end: [2.5, 1.0]}
  - {type: arc, center: [2.5, 2.5], radius: 1.5, start_angle: -1.5707963267948966, end_angle: 0.0}
  - {type: line, start: [4.0, 2.5], end: [4.0, 4.0]}
"""


def test_the_default_rule_is_exact_and_on_a_curve_much_shorter_than_the_index_rules():
    """On the line + quarter arc + line the default check is the exact rule's (the same numbers as
    ``rule='exact'``); its shortest duration is what inverse dynamics (tension and torque limits at
    every sample, an independent LP) allows, to 1e-4, and the hull rule's is over 1.5 times longer,
    the thesis rule's infinite (the arc's zero speed range of a_min)."""
    from cdpr.tensions import inverse_dynamics
    from cdpr.trajectory import law_states, make_path_law

    robot, path = default_robot(), curved_path()
    law = make_path_law("poly5", path, 3.0)
    default = check_law(robot, path, law, samples=201)
    exact = check_law(robot, path, law, samples=201, rule="exact")
    hull = check_law(robot, path, law, samples=201, rule="hull")
    thesis = check_law(robot, path, law, samples=201, rule="thesis")
    assert default.rule == "exact" and f"rule='exact'" in repr(default)
    assert default.min_duration == exact.min_duration and default.feasible == exact.feasible
    np.testing.assert_array_equal(default.speed_limit, exact.speed_limit)
    assert 2.0 < exact.min_duration < 3.0 and exact.feasible  # the 3 s law is admissible ...
    assert hull.min_duration > 1.5 * exact.min_duration and not hull.feasible  # ... not guaranteed by the index
    assert thesis.min_duration == np.inf and not thesis.feasible
    for factor, ok in ((1 + 1e-4, True), (1 - 1e-4, False)):
        at = law.scaled(duration=exact.min_duration * factor)
        inv = inverse_dynamics(robot, *law_states(robot, path, at, np.linspace(0.0, at.duration, 201)))
        assert bool(np.all(inv.status == "ok")) is ok, (factor, np.unique(inv.status))


def test_the_figure_of_a_check_names_its_rule():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    law = make_law("poly5", duration=1.54, length=PATH.length)
    for rule in ("exact", "hull", "thesis"):
        chk = check_law(default_robot(), PATH, law, samples=21, rule=rule)
        for which in ("accel", "speed"):
            assert f"({rule} rule)" in chk.plot(which=which).get_title(), (rule, which)
    plt.close("all")


def test_every_function_that_takes_a_rule_defaults_to_the_exact_one():
    import inspect

    from cdpr.studies.design import motor_sizing

    for fn in (check_law, motor_sizing):
        assert inspect.signature(fn).parameters["rule"].default == "exact", fn.__name__


def test_cli_check_names_the_rule_and_its_default_is_exact(capsys, tmp_path):
    """``cdpr check`` on the curved path: the exact rule by default, named in the verdict and the
    duration (equal to the library's to the 6 digits printed); ``--json`` names it too."""
    from cdpr.trajectory import make_path_law

    f = tmp_path / "curve.yaml"
    f.write_text(CURVED_YAML)
    rc, out, err = run_cli(capsys, "check", "--path", str(f), "--duration", "3", "--samples", "201")
    assert rc == 0, err
    T = check_law(default_robot(), curved_path(), make_path_law("poly5", curved_path(), 3.0), samples=201,
                  rule="exact").min_duration
    assert "verdict: feasible (exact rule)" in out
    assert f"shortest admissible duration of the poly5 law (exact rule): {T:.6g} s" in out
    rc, out, err = run_cli(capsys, "check", "--path", str(f), "--duration", "3", "--samples", "201", "--json")
    data = json.loads(out)
    assert rc == 0 and data["rule"] == "exact" and data["min_duration"] == pytest.approx(T, rel=1e-12)
    rc, out, err = run_cli(capsys, "check", "--path", str(f), "--duration", "3", "--samples", "201", "--rule", "hull")
    assert rc == 1 and "verdict: NOT guaranteed (hull rule)" in out and "shortest guaranteed duration of the poly5 law (hull rule)" in out


def test_cli_check_says_in_words_that_no_duration_is_guaranteed(capsys, tmp_path):
    """Where no duration of the law shape is within the rule's limits (the thesis rule on the arc),
    the text says so instead of ``inf s``; ``--json`` gives null, as for every non-finite number."""
    f = tmp_path / "curve.yaml"
    f.write_text(CURVED_YAML)
    argv = ["check", "--path", str(f), "--duration", "3", "--samples", "201", "--rule", "thesis"]
    rc, out, err = run_cli(capsys, *argv)
    assert rc == 1, err
    assert "inf" not in out
    assert "no duration of the poly5 law is guaranteed (thesis rule)" in out
    assert "first violation: " in out
    # where it leaves the limits however slowly it runs: a sample of the law where the index's speed
    # range for the sign of its acceleration is zero (to the LPs' rounding, below 1e-6 m/s) while
    # the 3 s law moves at over 0.1 m/s
    from cdpr.trajectory import make_path_law

    m = re.search(r"even at 10000 times its duration it leaves them first at s = (\S+) m, where the largest "
                  r"speed guaranteed for its acceleration is (\S+) m/s", out)
    assert m, out
    s_at, bound = float(m.group(1)), float(m.group(2))
    chk = check_law(default_robot(), curved_path(), make_path_law("poly5", curved_path(), 3.0), samples=201,
                    rule="thesis")
    k = int(np.argmin(np.abs(chk.s - s_at)))
    assert chk.s[k] == pytest.approx(s_at, rel=1e-5)
    vr = chk.speed_max_accel[k] if chk.accel[k] > 0 else chk.speed_max_decel[k]
    assert 0 <= bound < 1e-6 and 0 <= vr < 1e-6 and chk.speed[k] > 0.1
    rc, out, err = run_cli(capsys, *argv, "--json")
    data = json.loads(out)
    assert rc == 1 and data["min_duration"] is None and data["rule"] == "thesis" and data["feasible"] is False


def test_cli_optimal_names_the_rule_of_the_poly5_comparison(capsys, tmp_path):
    """``cdpr optimal`` compares with the poly5 law's shortest duration by the exact rule (default)
    and says so; by the thesis rule on the arc it says that no duration is guaranteed, not ``inf``."""
    from cdpr.trajectory import make_path_law

    f = tmp_path / "curve.yaml"
    f.write_text(CURVED_YAML)
    T = check_law(default_robot(), curved_path(), make_path_law("poly5", curved_path(), 1.0)).min_duration
    rc, out, err = run_cli(capsys, "optimal", "--path", str(f), "--points", "51")
    assert rc == 0, err
    assert f"the poly5 law needs at least {T:.6g} s by the exact rule" in out
    rc, out, err = run_cli(capsys, "optimal", "--path", str(f), "--points", "51", "--json")
    data = json.loads(out)
    assert data["poly5_rule"] == "exact" and data["poly5_min_duration"] == pytest.approx(T, rel=1e-12)
    rc, out, err = run_cli(capsys, "optimal", "--path", str(f), "--points", "51", "--rule", "thesis")
    assert rc == 0, err
    assert "no duration of the poly5 law is guaranteed (thesis rule)" in out and "inf" not in out
