"""Package hygiene: a light import, documented public API, the layering of the modules."""

from __future__ import annotations

import ast
import importlib
import inspect
import pathlib
import subprocess
import sys

import pytest

SRC = pathlib.Path(__file__).resolve().parents[1] / "src" / "cdpr"


def test_import_loads_numpy_and_scipy_only():
    code = (
        "import sys, cdpr\n"
        "bad = [m for m in ('matplotlib', 'yaml', 'cdpr.cli', 'argparse') if m in sys.modules]\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_the_command_lines_parser_loads_no_optimiser_and_no_plotting():
    """`cdpr --help` and a mistyped option need only the parser: building it imports every
    command's module, and none of them may pull in scipy.optimize (1 s of start-up), matplotlib,
    numba or dask at import (the tensions' NNLS once did, through the inverse-dynamics module)."""
    code = (
        "import sys\n"
        "from cdpr.cli import build_parser\n"
        "build_parser().format_help()\n"
        "heavy = ('scipy.optimize', 'scipy.integrate', 'matplotlib', 'numba', 'dask', 'yaml')\n"
        "print(','.join(sorted(m for m in sys.modules if m.split('.')[0] in heavy or m.startswith(heavy))))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


PUBLIC_MODULES = [
    "cdpr", "cdpr.robot", "cdpr.robot_file", "cdpr.kinematics", "cdpr.dynamics", "cdpr.solvers",
    "cdpr.indices", "cdpr.law_check", "cdpr.trajectory", "cdpr.simulation", "cdpr.tensions", "cdpr.plotting",
    "cdpr.workspace", "cdpr.time_optimal", "cdpr.paths", "cdpr.formulation", "cdpr.polygon", "cdpr.engine",
    "cdpr.studies.orientation", "cdpr.studies.design",
]


@pytest.mark.parametrize("name", PUBLIC_MODULES)
def test_public_api_is_documented(name):
    """Every public function documents each of its parameters (numpydoc 'Parameters' names)."""
    mod = importlib.import_module(name)
    assert mod.__doc__ and len(mod.__doc__.strip()) > 40
    for attr in getattr(mod, "__all__", []):
        obj = getattr(mod, attr)
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        doc = inspect.getdoc(obj)
        assert doc, f"{name}.{attr} has no docstring"
        if inspect.isfunction(obj) and "Parameters" in doc:
            params = [p for p in inspect.signature(obj).parameters if p not in ("self", "robot")]
            section = doc.split("Parameters", 1)[1]
            for p in params:
                assert p in section, f"{name}.{attr}: parameter {p!r} undocumented"


# model (and the atomic file writer, cdpr.files, which path files use too) -> kinematics -> dynamics -> solvers -> indices / tensions -> trajectory / simulation -> io, plots, cli
LAYER = {
    "glossary": 0, "robot": 0, "_yaml": 0, "paths": 0, "kinematics": 1, "dynamics": 2, "solvers": 3, "indices": 4, "tensions": 4,
    "files": 0, "cable_mass": 2, "trajectory": 4, "formulation": 4, "polygon": 4, "law_check": 5, "simulation": 5, "workspace": 5, "time_optimal": 5, "robot_file": 6, "engine": 6, "sweep": 7, "plotting": 7, "demo": 8, "studies": 8, "cli": 9,
    "__main__": 10, "_repr": 0, "elastic": 6, "interop": 7,
    "machine": 2,  # the machine's physics, once per batch (docs/theory/pulleys.md): the analyses its clients
}


def _top(module_path: pathlib.Path) -> str:
    rel = module_path.relative_to(SRC)
    return rel.parts[0].removesuffix(".py")


def test_layers_only_import_downwards():
    for path in SRC.rglob("*.py"):
        top = _top(path)
        if top not in LAYER or top == "__init__":
            continue
        tree = ast.parse(path.read_text())
        # results' .plot() methods import the plotting layer lazily, by design (python-control style)
        lazy_plot = {id(n) for f in ast.walk(tree) if isinstance(f, ast.FunctionDef) and f.name == "plot"
                     for n in ast.walk(f)}
        for node in ast.walk(tree):
            if id(node) in lazy_plot:
                continue
            if isinstance(node, ast.ImportFrom) and node.level > 0:
                depth = len(path.relative_to(SRC).parts) - 1
                if node.level - 1 < depth:
                    continue  # sibling inside the same subpackage
                # `from ..x import y` names x; `from .. import x, y` names x and y
                targets = [node.module.split(".")[0]] if node.module else [a.name for a in node.names]
                for target in targets:
                    if target in LAYER:
                        assert LAYER[target] <= LAYER[top], f"{path.relative_to(SRC)} imports {target} (layer above)"


def test_top_level_names_load_lazily_and_are_the_modules_own():
    """Every lazy top-level name is its module's object, and ``import cdpr`` loads none of them."""
    import importlib
    import subprocess
    import sys

    import cdpr

    for name, module in cdpr._LAZY.items():
        assert getattr(cdpr, name) is getattr(importlib.import_module(f"cdpr.{module}"), name), name
    code = "import sys, cdpr; print(sorted(m for m in ('cdpr.law_check', 'cdpr.time_optimal', 'cdpr.elastic', 'cdpr.simulation', 'cdpr.trajectory') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
