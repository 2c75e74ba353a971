"""Sphinx configuration: the Markdown pages of docs/ and an API reference from the numpydoc
docstrings. Build with ``make docs`` (warnings are errors)."""

import os
import sys

sys.path.insert(0, os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "src")))
os.environ.setdefault("MPLBACKEND", "Agg")

project = "cdpr"
author = "cdpr contributors"
copyright = "cdpr contributors"
try:
    from cdpr import __version__ as release
except Exception:  # the reference can still be read without an importable package
    release = ""
version = release

extensions = [
    "myst_parser",  # the pages are Markdown, readable on their own
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    # MathJax shipped with the docs extra and copied into _static/mathjax: the formulas render
    # without a network (Sphinx's default loads MathJax from a CDN)
    "sphinx-mathjax-offline",
    "numpydoc",  # Parameters / Returns / Attributes sections of the docstrings
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]

# Markdown: $...$ and $$...$$ math, anchors for the "#section" links between pages.
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3

# API reference. Members follow each module's __all__; the order is the source's.
autodoc_default_options = {"members": True, "member-order": "bysource"}
autodoc_typehints = "none"  # the numpydoc sections carry the types, shapes and units
autodoc_mock_imports = []
# numpydoc: no autosummary tables of class members (autodoc lists the documented ones), and no
# cross-referencing of the free-form type text ("ndarray, shape (N, m)").
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

html_theme = "alabaster"
html_title = "cdpr"
html_static_path = []
