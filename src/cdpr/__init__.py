"""cdpr — performance of cable-driven parallel robots.

The guaranteed-acceleration-in-a-speed-range index of Bianconi (Padova, 2016) on the full and the
simplified model, the earlier max-force index, tension distribution, inverse and forward dynamics.

``import cdpr`` loads numpy only; scipy loads with the first analysis that needs it, PyYAML with
the first robot file, matplotlib with the first plot, the command line when it runs.

Layers (each imports only the ones above it)::

    robot, glossary              the immutable description
    kinematics -> dynamics       functions of (robot, pose, twist, ...)
    solvers                      the LP layer (reference HiGHS, fast batched)
    indices, tensions            formulations: guaranteed acceleration, max force; distribution
    trajectory, law_check,       motion laws, their check against the index,
    simulation, workspace        forward dynamics, maps of the index over the workspace
    robot_file, plotting, demo,  input/output
    cli
"""

from .indices import guaranteed_acceleration, index_along_path, max_force
from .robot import Robot, RobotError
from .workspace import workspace_map

__version__ = "0.1.0"


def load_robot(path=None, overrides=()):
    """Load a robot file (the embedded thesis robot when ``path`` is None); see :mod:`cdpr.robot_file`.

    Examples
    --------
    >>> import cdpr
    >>> robot = cdpr.load_robot()
    >>> robot
    Robot(name='thesis-planar-4', motion='planar-point', m=4, n=2, mass=0.08 kg)
    >>> cdpr.load_robot(None, ["platform.mass=0.1"]).mass
    0.1
    """
    from .robot_file import load_robot as _load

    return _load(path, overrides)


#: What a user needs most, importable from the top (``cdpr.check_law``, ``cdpr.Arc``, ...); each
#: loads its module on first use, so ``import cdpr`` stays light.
_LAZY = {
    "acceleration_tradeoff": "indices.tradeoff",
    "check_law": "law_check",
    "time_optimal_motion": "time_optimal",
    "distribute_tensions": "tensions",
    "inverse_dynamics": "tensions",
    "verify_law": "simulation",
    "simulate": "simulation",
    "StraightPath": "trajectory",
    "make_law": "trajectory",
    "make_path_law": "trajectory",
    "law_states": "trajectory",
    "Line": "paths",
    "Arc": "paths",
    "Polyline": "paths",
    "Spline": "paths",
    "Turn": "paths",
    "Segments": "paths",
    "load_path": "paths",
    "check_path": "paths",
    "FullModel": "formulation",
    "SimplifiedModel": "formulation",
    "structure_matrix": "kinematics",
    "classify": "kinematics",
    "platform_stiffness": "elastic",
    "cable_sag": "elastic",
    "with_cable_mass": "elastic",
}


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'cdpr' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "Robot",
    "RobotError",
    "load_robot",
    "guaranteed_acceleration",
    "index_along_path",
    "max_force",
    "workspace_map",
    "__version__",
    *_LAZY,
]
