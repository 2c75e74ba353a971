"""The lean forward model and the batched feed-forward input against the straightforward ones.

:mod:`cdpr.simulation._model` evaluates the machine from per-robot constants in one pass over the
state vector, and asks a feed-forward torque signal for all the stage times of an integrator step
at once; :func:`cdpr.simulation._model.reference` switches back to the evaluation through
:mod:`cdpr.kinematics` and :mod:`cdpr.dynamics` one call at a time, with the torques computed
one time at a time. The two must give the same runs to the integrator's tolerance: the same
statuses and events, the same trajectories and tensions.
"""

import numpy as np
import pytest
from motion_paths import CircleArc, TurningLine

from cdpr.robot import Robot
from cdpr.robot_file import default_robot, load_robot
from cdpr.simulation import simulate, verification, verify_law
from cdpr.simulation._model import MachineModel, reference
from cdpr.simulation._state import pack, state_size
from cdpr.trajectory import StraightPath, make_law, make_path_law

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
FRICTION = ["defaults.friction_coulomb=0.01", "defaults.friction_viscous=2e-4"]


def planar_rigid() -> Robot:
    corners = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], float)
    att = np.array([[0.2, -0.1], [-0.2, -0.1], [-0.2, 0.1], [0.2, 0.1]])
    return Robot(motion="planar-rigid", anchors=corners, attachments=att, mass=2.0, inertia=0.05,
                 drum_radius=0.05, drum_inertia=2e-4, tension_min=2.0, tension_max=150.0, torque_max=8.0,
                 gravity=[0.0, -9.81])


def spatial() -> Robot:
    return load_robot(ROOT / "examples" / "robots" / "spatial_8_cables.yaml")


def _case(name):
    if name == "case study":
        path = StraightPath((1.5, 4.0), (4.0, 1.0))
        return default_robot(), path, make_law("poly5", duration=1.54, length=path.length), {}
    if name == "friction":
        path = StraightPath((1.5, 4.0), (4.0, 1.0))
        return (load_robot(None, FRICTION), path, make_law("poly5", duration=1.54, length=path.length),
                dict(samples=31, rtol=1e-10, atol=1e-12))
    if name == "rigid planar":
        path = TurningLine([1.6, 1.8], [2.4, 2.2], turn=0.8)
        return planar_rigid(), path, make_path_law("poly5", path, duration=1.5), dict(samples=21)
    if name == "spatial 8 cables":
        start = np.array([-0.1, -0.05, 0.95])
        path = TurningLine(start, start + 0.2 * np.array([0.8, 0.36, 0.48]), turn=1.0, axis=[0.3, 0.2, 1.0],
                           rv0=[0.02, -0.03, 0.05])
        return spatial(), path, make_path_law("poly5", path, duration=0.6), dict(samples=11, rtol=1e-10)
    if name == "arc":
        path = CircleArc([2.5, 2.5], 1.5, 0.5, 2.5)
        return default_robot(), path, make_law("poly5", duration=3.0, length=path.length), dict(samples=31)
    raise KeyError(name)


def _same_events(got, want, tol):
    """The same events at the same times to ``tol`` [s] (two cables crossing a limit at the same
    instant may come in either order)."""
    key = lambda e: (e["kind"], str(e["cable"]), e["time"])  # noqa: E731
    assert [(e["kind"], e["cable"]) for e in sorted(got, key=key)] == [(e["kind"], e["cable"]) for e in sorted(want, key=key)]
    for a, b in zip(sorted(got, key=key), sorted(want, key=key)):
        assert a["time"] == pytest.approx(b["time"], abs=tol)
    assert got[-1]["kind"] == want[-1]["kind"] if got else not want


CASES = ["case study", "friction", "rigid planar", "spatial 8 cables", "arc"]


@pytest.mark.parametrize("name", CASES)
def test_verification_agrees_with_the_reference_model(name):
    """verify_law with the lean model and batched torques against the reference evaluation: the
    same status and events, trajectories and tensions equal far inside the verdict's tolerances."""
    robot, path, law, kw = _case(name)
    new = verify_law(robot, path, law, **kw)
    with reference():
        ref = verify_law(robot, path, law, **kw)
    assert new.status == ref.status, (new.message, ref.message)
    _same_events(new.events, ref.events, 1e-9)
    assert new.status == "ok", new.message
    ok = np.isfinite(ref.obtained_position[:, 0])
    assert np.array_equal(ok, np.isfinite(new.obtained_position[:, 0]))
    scale = max(1.0, float(np.max(np.abs(ref.desired_accel))))
    # the runs take the same steps; they differ by rounding (measured: 5e-12 m, 2e-10 m/s,
    # 2e-9 m/s^2 and 7e-11 N at most over these cases)
    assert new.simulation.nfev == ref.simulation.nfev
    np.testing.assert_allclose(new.obtained_position[ok], ref.obtained_position[ok], rtol=0, atol=1e-10)
    np.testing.assert_allclose(new.obtained_orientation[ok], ref.obtained_orientation[ok], rtol=0, atol=1e-10)
    np.testing.assert_allclose(new.obtained_speed[ok], ref.obtained_speed[ok], rtol=0, atol=1e-9)
    np.testing.assert_allclose(new.obtained_accel[ok], ref.obtained_accel[ok], rtol=0, atol=1e-8 * scale)
    np.testing.assert_allclose(new.obtained_tension[ok], ref.obtained_tension[ok], rtol=0,
                               atol=1e-9 * float(np.max(robot.tension_max)))
    np.testing.assert_allclose(new.torque, ref.torque, rtol=0, atol=1e-12 * float(np.max(robot.torque_max)))
    # the errors the verdict reads stay of the reference's size
    assert new.max_position_error <= ref.max_position_error + 1e-9


ROBOTS = {
    "point": default_robot,
    "point with gravity": lambda: load_robot(None, ["gravity=[0.3,-9.81]"]),
    "friction": lambda: load_robot(None, FRICTION),
    "rigid planar": planar_rigid,
    "spatial": spatial,
}


@pytest.mark.parametrize("kind", list(ROBOTS))
def test_lean_dynamics_equal_the_reference_formulas(kind):
    """At random states (and, with friction, random friction states with stuck drums) the lean
    evaluation gives the accelerations, tensions, friction torques and drum speeds of the
    evaluation through cdpr.kinematics and cdpr.dynamics, to rounding; so do the event margins."""
    robot = ROBOTS[kind]()
    rng = np.random.default_rng(7)
    lo, hi = robot.frame_min, robot.frame_max
    c = rng.uniform(0.2, 0.8, robot.m) * robot.torque_max
    model = MachineModel(robot, lambda t: c)
    with reference():
        ref = MachineModel(robot, lambda t: c)
    assert not model.reference and ref.reference
    for k in range(20):
        pos = lo + (hi - lo) * rng.uniform(0.3, 0.7, robot.d)
        rot = rng.uniform(-0.4, 0.4, robot.n - robot.d)
        y = pack(robot, np.concatenate([pos, rot]), rng.normal(0, 0.5, robot.n))
        assert y.size == state_size(robot)
        if robot.has_friction:
            stuck = np.zeros(robot.m, bool)  # none or one drum stuck (the platform not locked)
            stuck[rng.integers(robot.m)] = k % 2 == 1
            sign = np.where(stuck, 0.0, rng.choice([-1.0, 1.0], robot.m))
            model.set_friction_state(sign, stuck)
            ref.set_friction_state(sign, stuck)
        got, want = model.eval(float(k), y), ref.eval(float(k), y)
        for g, w in zip(got, want):
            np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e-12 * max(1.0, float(np.max(np.abs(w)))))
        np.testing.assert_allclose(model.rhs(float(k), y), ref.rhs(float(k), y), rtol=1e-12, atol=1e-13)
        assert model.frame_margin(y) == pytest.approx(ref.frame_margin(y), rel=1e-12, abs=1e-15)
        assert model.singular_margin(y) == pytest.approx(ref.singular_margin(y), rel=1e-9, abs=1e-15)


class _Counting(verification.FeedForwardTorque):
    """The feed-forward input, counting the times it is asked for."""

    asked = 0

    def __call__(self, t):
        type(self).asked += 1
        return super().__call__(t)


def test_feedforward_torques_are_computed_a_step_at_a_time(monkeypatch):
    """The integrator tells the feed-forward input each step's stage times before it evaluates
    them: inverse dynamics runs about once per step (one batch), not once per evaluation, and no
    time the integrator asks for is computed alone."""
    made = []

    class Counting(_Counting):
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            made.append(self)

    monkeypatch.setattr(verification, "FeedForwardTorque", Counting)
    robot, path, law, kw = _case("case study")
    ver = verify_law(robot, path, law, **kw)
    assert ver.status == "ok", ver.message
    torque = made[-1]
    sim = ver.simulation
    steps = (sim.nfev - 2) // 15  # DOP853: 12 stages and 3 for the dense output a step, 2 to start
    assert torque.calls == 0  # every time asked for was in a batch
    assert torque.batches <= steps + 2
    assert Counting.asked >= sim.nfev  # and it was asked at every evaluation


@pytest.mark.parametrize("fall", [0.0, 1.5])
def test_a_plain_torque_signal_gives_the_reference_run(fall):
    """A torque callable without prefetch (simulate's own input) is simply called: the lean model
    runs the integration of the reference one (same steps, same result to rounding), here to
    the end and to a slack cable (the terminal event at the same time)."""
    robot = default_robot()
    c0 = np.array([0.05, 0.03, 0.05, 0.04])
    torque = lambda t: c0 * (1 + 0.3 * np.sin(5 * t)) * np.array([1.0, 1.0 - fall * t, 1.0, 1.0])  # noqa: E731
    t = np.linspace(0, 1.0, 51)
    new = simulate(robot, [2.5, 2.5], [0.0, 0.0], torque, (0, 1.0), t_eval=t)
    with reference():
        ref = simulate(robot, [2.5, 2.5], [0.0, 0.0], torque, (0, 1.0), t_eval=t)
    assert new.status == ref.status == ("slack" if fall else "tension_limit"), new.message
    _same_events(new.events, ref.events, 1e-12)
    assert new.events[-1]["kind"] == ("slack" if fall else "tension_max_end")
    assert new.nfev == ref.nfev and new.time.size == ref.time.size
    np.testing.assert_allclose(new.time, ref.time, rtol=0, atol=1e-12)
    np.testing.assert_allclose(new.pose, ref.pose, rtol=0, atol=1e-12)
    np.testing.assert_allclose(new.tension, ref.tension, rtol=0, atol=1e-12)


@pytest.mark.parametrize("kind", ["point", "rigid planar", "spatial"])
def test_elastic_simulation_agrees_with_the_reference_model(kind):
    """The elastic-cable model evaluated from the lean geometry against its straightforward
    right-hand side (cdpr.kinematics, cdpr.dynamics, cdpr.elastic one call at a time): the same
    motion, drum angles and tensions to the integrator's tolerance, here through a vibration
    excited by motor torques that differ from the static ones."""
    from cdpr.elastic import simulate_elastic
    from cdpr.tensions import distribute_tensions

    robot = {"point": default_robot, "rigid planar": planar_rigid, "spatial": spatial}[kind]()
    robot = robot.replace(cable_stiffness=np.full(robot.m, 2e3 if kind == "point" else 2e5))
    lo, hi = robot.frame_min, robot.frame_max
    pose = np.zeros(robot.n)
    pose[: robot.d] = lo + (hi - lo) * np.linspace(0.45, 0.55, robot.d)
    pose[robot.d:] = 0.05
    tau = distribute_tensions(robot, pose, -robot.mass * robot.gravity if robot.d == robot.n else
                              np.concatenate([-robot.mass * robot.gravity, np.zeros(robot.n - robot.d)])).tension[0]
    assert np.all(np.isfinite(tau))
    hold = robot.drum_radius * tau
    torque = lambda t: hold * (1 + 0.2 * np.sin(7 * t) * np.linspace(1, -1, robot.m))  # noqa: E731
    twist = np.full(robot.n, 0.01)
    T, t = 0.3, np.linspace(0, 0.3, 61)
    new = simulate_elastic(robot, torque, pose, twist, tau, T, t_eval=t)
    with reference():
        ref = simulate_elastic(robot, torque, pose, twist, tau, T, t_eval=t)
    assert new.status == ref.status == "ok", new.message
    assert np.abs(new.poses[-1] - pose).max() > 1e-4  # it did move
    np.testing.assert_allclose(new.poses, ref.poses, rtol=0, atol=1e-9)
    np.testing.assert_allclose(new.twists, ref.twists, rtol=0, atol=1e-8)
    np.testing.assert_allclose(new.drum_angles, ref.drum_angles, rtol=0, atol=1e-8)
    np.testing.assert_allclose(new.tensions, ref.tensions, rtol=0, atol=1e-8 * max(1.0, float(np.abs(ref.tensions).max())))


def test_limit_events_are_read_in_the_friction_state_of_their_piece():
    """A tension limit crossed while the drums are in one friction state is recorded with the
    tension of that state: at the root the tension is the threshold (``tension_min - tol`` or
    ``tension_max + tol``) to the root finder's accuracy, even where the drums change state
    later in the run (here they reverse, stick and break away near the end of the case study)."""
    robot, path, law, _ = _case("friction")
    ver = verify_law(robot, path, law)  # 155 comparison times, rtol 1e-12: the CLI's run
    assert ver.status == "ok", ver.message
    tol = 1e-6 * float(np.max(robot.tension_max))
    limits = [e for e in ver.events if e["kind"].startswith(("tension_min", "tension_max"))]
    friction = [e for e in ver.events if e["kind"] in ("stick", "reversal", "breakaway")]
    assert limits and friction and max(e["time"] for e in friction) > min(e["time"] for e in limits)
    names = list(robot.cable_names)
    for e in limits:
        i = names.index(e["cable"])
        edge = robot.tension_min[i] - tol if e["kind"].startswith("tension_min") else robot.tension_max[i] + tol
        assert e["value"] == pytest.approx(edge, abs=1e-9), e
