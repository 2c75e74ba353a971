"""The documentation builds without a warning: the Markdown pages of docs/ and the API reference
generated from the numpydoc docstrings (Sphinx with ``-W``, as ``make docs``).

Needs the ``docs`` extra (``make docs-deps``); without it the test is skipped, except under CI,
which installs the extra and must run it. The site is built once for the tests of this file.
"""

import importlib
import os
import pkgutil
import re
import subprocess
import sys
import zlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.docs

#: What the build needs: the docs extra of pyproject.toml (the MathJax extension's import name
#: has its dashes).
DOCS_MODULES = ("sphinx", "numpydoc", "myst_parser", "sphinx-mathjax-offline")


def _require(module: str):
    try:
        importlib.import_module(module)
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail(f"{module} is not installed: CI must install the docs extra (make docs-deps)")
        pytest.skip(f"{module} not installed (make docs-deps)")


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The HTML site, built as ``make docs`` builds it (the build's failure fails every test)."""
    for module in DOCS_MODULES:
        _require(module)
    out = tmp_path_factory.mktemp("docs") / "html"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", str(ROOT / "docs"), str(out)],
        capture_output=True, text=True, env=env, cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr[-4000:]
    return out


def test_docs_build_without_warnings(site):
    out = site
    # the reference really comes from the docstrings: functions, a parameter with its unit, examples
    api = (out / "api" / "analyses.html").read_text(encoding="utf-8")
    assert "guaranteed_acceleration" in api and "workspace_map" in api and "distribute_tensions" in api
    model = (out / "api" / "model.html").read_text(encoding="utf-8")
    assert "structure_matrix" in model and "Platform mass [kg]" in model  # Robot's Parameters
    assert "Examples" in model and "&gt;&gt;&gt;" in model
    # the Markdown pages are in, with their math rendered rather than left as dollar signs
    conventions = (out / "conventions.html").read_text(encoding="utf-8")
    assert conventions.count('class="math') > 20
    for page in ("user-guide", "corrections", "case-study", "theory/guaranteed-acceleration", "theory/time-optimal"):
        assert (out / f"{page}.html").is_file(), page


def _inventory(site: Path) -> dict[str, str]:
    """The Python objects of the built reference, from its ``objects.inv``: name -> role
    (``py:function``, ``py:module``, ...). The format: four header lines, then zlib-compressed
    lines ``name domain:role priority uri display-name``."""
    raw = (site / "objects.inv").read_bytes()
    header_end = 0
    for _ in range(4):
        header_end = raw.index(b"\n", header_end) + 1
    entries = {}
    for line in zlib.decompress(raw[header_end:]).decode("utf-8").splitlines():
        m = re.match(r"(.+?)\s+(py:\w+)\s+-?\d+\s+\S+", line)
        if m:
            entries[m.group(1)] = m.group(2)
    return entries


def _public_modules() -> list[str]:
    """Every module and package under src/cdpr whose dotted name has no part starting with ``_``."""
    import cdpr

    names = ["cdpr"]
    for info in pkgutil.walk_packages(cdpr.__path__, "cdpr."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return names


def _resolve(name: str):
    """The object a dotted inventory name stands for (None if it does not import)."""
    parts = name.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        try:
            for attr in parts[cut:]:
                obj = getattr(obj, attr)
        except AttributeError:
            return None
        return obj
    return None


def _same(documented, obj) -> bool:
    """The documented object is ``obj``; for a constant, one equal to it (a value computed on access,
    as ``cdpr.demo.FIGURE_STEMS``, is a new tuple every time)."""
    if documented is obj:
        return True
    plain = not (callable(obj) or isinstance(obj, type) or hasattr(obj, "__path__"))
    try:
        return plain and bool(documented == obj)
    except Exception:
        return False


def test_reference_has_every_public_module_and_name(site):
    """Every public module is in the API reference, and every name of its ``__all__`` is documented:
    under the module itself, or (a re-export) under another module as the same object with the
    same name (``cdpr.indices.guaranteed_acceleration`` for ``cdpr.indices.guaranteed``'s)."""
    inv = _inventory(site)
    documented_modules = {name for name, role in inv.items() if role == "py:module"}
    by_last: dict[str, list] = {}
    for name, role in inv.items():
        if role != "py:module":
            by_last.setdefault(name.rsplit(".", 1)[-1], []).append(name)
    modules = _public_modules()
    assert {"cdpr.interop", "cdpr.studies", "cdpr.engine", "cdpr.polygon", "cdpr.formulation",
            "cdpr.tensions.methods", "cdpr.paths.orientation"} <= set(modules)
    missing_modules = [m for m in modules if m not in documented_modules]
    missing_names = []
    for module_name in modules:
        module = importlib.import_module(module_name)
        for name in getattr(module, "__all__", ()):
            if inv.get(f"{module_name}.{name}", "py:module") != "py:module":
                continue
            obj = getattr(module, name)
            if not any(_same(_resolve(other), obj) for other in by_last.get(name, ())):
                missing_names.append(f"{module_name}.{name}")
    assert not missing_modules, f"public modules missing from docs/api/: {missing_modules}"
    assert not missing_names, f"names of __all__ not in the reference: {missing_names}"


def test_pages_load_no_remote_script(site):
    """The formulas render offline: no page loads a script (MathJax or any other) from the network,
    and the MathJax the pages name is in the built site, with its fonts."""
    pages = sorted(site.rglob("*.html"))
    assert len(pages) > 20
    remote, local = [], set()
    for page in pages:
        for src in re.findall(r"<script[^>]*\bsrc=\"([^\"]+)\"", page.read_text(encoding="utf-8")):
            src = src.split("?", 1)[0]  # Sphinx appends ?v=<checksum> to its static files
            if re.match(r"(https?:)?//", src):
                remote.append(f"{page.relative_to(site)}: {src}")
            elif "mathjax" in src.lower():
                local.add((page.parent / src).resolve())
    assert not remote, remote[:5]
    assert local, "no page loads MathJax"
    for script in local:
        assert script.is_file() and script.stat().st_size > 100_000, script
    fonts = list((site / "_static" / "mathjax").rglob("*.woff"))
    assert len(fonts) > 10
