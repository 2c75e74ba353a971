"""Shared fixtures: the bad-robot catalogue, small reference robots, good robot files on disk.

Hypothesis strategies for random robots live in ``tests/strategies.py`` (import them as
``from strategies import robots``).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

# The property tests draw the same examples on every run of `make test` (derandomized: a seed
# derived from each test's name), so the default suite gives the same verdict every time;
# `make test-slow` loads the 'random' profile and passes a fresh --hypothesis-seed, printed at
# its start, so the same properties also meet new examples, reproducibly.
settings.register_profile("suite", derandomize=True, database=None)
settings.register_profile("random", derandomize=False, database=None, print_blob=True)
settings.load_profile(os.environ.get("CDPR_HYPOTHESIS_PROFILE", "suite"))

TESTS = Path(__file__).resolve().parent
if str(TESTS) not in sys.path:  # so `from strategies import ...` works whatever the import mode
    sys.path.insert(0, str(TESTS))

BAD_DIR = TESTS / "robots" / "bad"
BAD_INDEX = BAD_DIR / "_expected.yaml"

#: A valid planar robot file different from the embedded one (mass 0.05 kg, torque_max 0.3 N m).
GOOD_PLANAR_YAML = """\
format: cdpr-robot/1
units: SI
name: good-planar
motion: planar-point
platform: {mass: 0.05}
defaults: {drum_radius: 0.1, drum_inertia: 5.0e-4, tension_min: 0.1, tension_max: 0.5, torque_max: 0.3}
cables:
  - {name: "1", anchor: [0.0, 0.0]}
  - {name: "2", anchor: [5.0, 0.0]}
  - {name: "3", anchor: [5.0, 5.0], torque_max: 0.2}
  - {name: "4", anchor: [0.0, 5.0]}
"""


def bad_catalogue() -> dict[str, list[str]]:
    """``{file name: [substrings of the expected message]}`` from the catalogue's index."""
    import yaml

    with open(BAD_INDEX, encoding="utf-8") as f:
        return yaml.safe_load(f)


def bad_files() -> list[str]:
    """Names of the bad robot files on disk (the index, ``_*.yaml``, excluded)."""
    return sorted(p.name for p in BAD_DIR.glob("*.yaml") if not p.name.startswith("_"))


@pytest.fixture
def good_planar_file(tmp_path) -> Path:
    """A valid 4-cable planar robot file on disk (mass 0.05 kg)."""
    p = tmp_path / "good_planar.yaml"
    p.write_text(GOOD_PLANAR_YAML, encoding="utf-8")
    return p


def square_planar(motion="planar-point", side=5.0, mass=0.08, **kwargs):
    """The thesis geometry: 4 cables from the corners of a square frame, identical drums."""
    from cdpr.robot import Robot

    anchors = np.array([[0.0, 0.0], [side, 0.0], [side, side], [0.0, side]])
    extra = {}
    if motion in ("planar-rigid", "1R2T"):
        h = 0.05 * side
        # attachments on a bar along x: the cables do not pass through the centre of mass, so the
        # moments at the centre have both signs (corner-to-corner attachments would be singular)
        extra = dict(attachments=np.array([[-h, 0.0], [h, 0.0], [h, 0.0], [-h, 0.0]]), inertia=1e-3)
    extra.update(kwargs)
    return Robot(
        motion=motion, anchors=anchors, mass=mass, drum_radius=0.1, drum_inertia=5e-4,
        tension_min=0.1, tension_max=0.5, torque_max=0.3, **extra,
    )


@pytest.fixture
def planar4():
    """Symmetric 4-cable planar point robot (the thesis case study geometry, 5 m x 5 m)."""
    return square_planar()


@pytest.fixture
def thesis_robot():
    """The embedded thesis robot (loaded from the package's robot file)."""
    from cdpr.robot_file import default_robot

    return default_robot()


#: The test files that take longest (measured with ``--durations``), longest first. Under
#: pytest-xdist's ``--dist loadfile --no-loadscope-reorder`` (``make test``) each file goes whole
#: to the next free worker in collection order, so these are collected first and the run ends on
#: short files instead of one worker finishing a long file alone (xdist's own order, by number of
#: tests, sent test_examples.py, test_engine.py and test_docs.py last). A stale list only costs
#: balance, never a test.
LONGEST_FILES = ("test_demo.py", "test_examples.py", "test_simulation.py", "test_compiled.py", "test_solvers.py",
                 "test_time_optimal.py", "test_friction_index.py", "test_engine.py", "test_docs.py",
                 "test_cli_errors.py", "test_polygon.py", "test_polygon_index.py", "test_sweep.py", "test_first_hour.py", "test_fuzz.py",
                 "test_motion_along_paths.py", "test_dimensionless.py")


def pytest_collection_modifyitems(config, items):
    if not hasattr(config, "workerinput"):  # not an xdist worker: the order does not matter
        return
    rank = {name: k for k, name in enumerate(LONGEST_FILES)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: files keep their order inside
