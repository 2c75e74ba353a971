"""The Examples sections of the stable modules' docstrings run, and print what they say.

Every public function of these modules carries an example (checked here too), so the reference
documentation cannot drift from the code. The printed numbers are rounded where they are not
exact; round trips are compared with ``np.allclose``.
"""

import doctest
import importlib
import inspect

import pytest

MODULES = ["cdpr", "cdpr.robot", "cdpr.robot_file", "cdpr.kinematics", "cdpr.dynamics", "cdpr.workspace",
           "cdpr.machine.pulley"]


def _public_functions(module):
    for name in getattr(module, "__all__", ()):
        obj = getattr(module, name)
        if inspect.isfunction(obj) and obj.__module__ == module.__name__:
            yield name, obj


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    tests = doctest.DocTestFinder(exclude_empty=True).find(module, name)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    report = []
    for test in sorted(tests, key=lambda t: t.name):
        runner.run(test, out=report.append)
    result = runner.summarize(verbose=False)
    assert result.attempted > 0, f"{name}: no examples found"
    assert result.failed == 0, "".join(report)


@pytest.mark.parametrize("name", MODULES)
def test_every_public_function_has_an_example(name):
    module = importlib.import_module(name)
    missing = [fname for fname, f in _public_functions(module) if ">>>" not in (f.__doc__ or "")]
    assert not missing, f"{name}: public functions without an Examples section: {missing}"
