"""Results do not depend on the unit system: one robot in SI and the same robot with lengths and
masses scaled by 10^3 and 10^-3 (every dimensional field scaled consistently, the time unit kept)
give the same dimensionless results — the index (accelerations and speeds over the length unit,
tensions over the force unit), the same statuses, on both models with both solvers; the law
check's shortest duration and the time-optimal duration (the time unit is unchanged, so the
same seconds).

With length factor ``L`` and mass factor ``M``: positions, frame, gravity [m/s^2] and drum radii
scale by ``L``; mass by ``M``; inertias [kg m^2] by ``M L^2``; tensions [N] by ``M L``; torques
[N m] by ``M L^2``; cable density [kg/m] by ``M / L``; motor speeds [rad/s] stay.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cdpr.indices import index_along_path
from cdpr.law_check import check_law
from cdpr.robot_file import default_robot, load_robot
from cdpr.time_optimal import time_optimal_motion
from cdpr.trajectory import StraightPath, make_law

ROOT = Path(__file__).resolve().parents[1]
SCALES = [(1e3, 1.0), (1e-3, 1.0), (1.0, 1e3), (1.0, 1e-3), (1e3, 1e-3), (1e-3, 1e3)]


def scaled(robot, L, M):
    """The same robot in units where lengths are ``L`` times and masses ``M`` times larger."""
    ch = dict(anchors=robot.anchors * L, mass=robot.mass * M, gravity=robot.gravity * L,
              frame_min=robot.frame_min * L, frame_max=robot.frame_max * L,
              tension_min=robot.tension_min * M * L, tension_max=robot.tension_max * M * L)
    if robot.has_drums:
        ch.update(drum_radius=robot.drum_radius * L, drum_inertia=robot.drum_inertia * M * L**2,
                  torque_max=robot.torque_max * M * L**2)
    if robot.is_rigid:
        ch.update(attachments=robot.attachments * L, inertia=np.asarray(robot.inertia) * M * L**2)
    if robot.cable_density is not None and np.any(robot.cable_density > 0):
        ch.update(cable_density=robot.cable_density * M / L)
    return robot.replace(**ch)


CASES = {
    "thesis": (default_robot, [1.5, 4.0], [4.0, 1.0], None),
    "rigid": (lambda: load_robot(ROOT / "examples" / "robots" / "planar_rigid_4.yaml"), [1.0, 1.2], [3.0, 2.5], 0.1),
    "spatial": (lambda: load_robot(ROOT / "examples" / "robots" / "spatial_8_cables.yaml"), [-0.4, -0.2, 0.9],
                [0.5, 0.3, 1.2], [0.05, -0.05, 0.1]),
}


def _index(robot, case, L, model, solver):
    _, a, b, o = CASES[case]
    return index_along_path(robot, np.asarray(a) * L, np.asarray(b) * L, 9, orientation=o, model=model, solver=solver)


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("model", ["full", "simplified"])
@pytest.mark.parametrize("solver", ["fast", "reference"])
def test_index_is_the_same_in_every_unit_system(case, model, solver):
    si = CASES[case][0]()
    ref = _index(si, case, 1.0, model, solver)
    assert np.isin(ref.status, ("ok", "unbounded")).sum() >= 5, ref.status
    for L, M in SCALES:
        res = _index(scaled(si, L, M), case, L, model, solver)
        where = f"{case} {model} {solver} L={L:g} M={M:g}"
        assert list(res.status) == list(ref.status), where
        for name, unit in (("accel_max", L), ("accel_min", L), ("speed_max_accel", L), ("speed_max_decel", L)):
            a, b = getattr(res, name) / unit, getattr(ref, name)
            assert np.allclose(a, b, rtol=1e-7, atol=1e-9 * np.nanmax(np.abs(b[np.isfinite(b)])), equal_nan=True), \
                (where, name, a, b)
        t = res.accel.tension / (M * L)
        assert np.allclose(t, ref.accel.tension, rtol=1e-6, atol=1e-7 * np.max(si.tension_max), equal_nan=True), where


@pytest.mark.parametrize("case", ["thesis", "rigid"])
def test_law_check_and_time_optimal_duration_are_the_same_in_every_unit_system(case):
    make, a, b, o = CASES[case]
    si = make()
    out = {}
    for L, M in [(1.0, 1.0)] + SCALES:
        robot = scaled(si, L, M)
        path = StraightPath(np.asarray(a) * L, np.asarray(b) * L)
        law = make_law("poly5", duration=1.0, length=path.length)
        chk = check_law(robot, path, law, samples=41, orientation=o)
        opt = time_optimal_motion(robot, path, points=41, orientation=o)
        out[(L, M)] = (chk.min_duration, opt.duration, opt.status)
    base = out[(1.0, 1.0)]
    assert np.isfinite(base[0]) and np.isfinite(base[1])
    for key, (t_check, t_opt, status) in out.items():
        assert status == base[2], (key, out)
        assert t_check == pytest.approx(base[0], rel=1e-7), (key, out)
        assert t_opt == pytest.approx(base[1], rel=1e-6), (key, out)
