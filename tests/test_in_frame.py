"""One in-frame rule: the kinematics, the index, the command line and the simulation's frame
event agree on a 0.3 m robot, where a tolerance of 1e-9 m (instead of 1e-9 of the frame) differs."""

from __future__ import annotations

import numpy as np
import pytest

from cdpr import kinematics
from cdpr.cli.common import CLIError, check_in_frame
from cdpr.indices import guaranteed_acceleration

from conftest import square_planar


@pytest.fixture
def small():
    return square_planar(side=0.3, mass=0.01)


def test_in_frame_tolerance_is_relative_to_the_frame(small):
    tol = kinematics.frame_tolerance(small)
    assert tol == pytest.approx(1e-9 * 0.3)
    inside, outside = np.array([0.3 + 0.5 * tol, 0.15]), np.array([0.3 + 2 * tol, 0.15])
    assert kinematics.in_frame(small, inside) and not kinematics.in_frame(small, outside)
    np.testing.assert_array_equal(kinematics.positions_in_frame(small, [inside, outside]), [True, False])
    assert kinematics.pose_status(small, inside) == "ok"
    assert kinematics.pose_status(small, outside) == "outside_frame"
    idx = guaranteed_acceleration(small, [inside, outside], [0.0, 1.0])
    assert list(idx.status[1:]) == ["outside_frame"] and idx.status[0] != "outside_frame"
    check_in_frame(small, "--start", inside)
    with pytest.raises(CLIError, match="--start"):
        check_in_frame(small, "--start", outside)


def test_simulation_frame_event_uses_the_same_rule(small):
    from cdpr.simulation._model import frame_margin

    tol = kinematics.frame_tolerance(small)
    assert frame_margin(small, np.array([0.3 + 0.5 * tol, 0.15])) > 0
    assert frame_margin(small, np.array([0.3 + 2 * tol, 0.15])) < 0
