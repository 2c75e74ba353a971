"""The compiled kernels of the optional extra ``cdpr[fast]`` (numba): loaded on first use when
numba is installed, unless the environment variable ``CDPR_NO_NUMBA`` is set to anything but
``""`` or ``"0"`` (then the numpy code does the same work, as it does without numba). Each kernel
module is compiled on its first call and cached on disk next to its source.
"""

from __future__ import annotations

import importlib
import os

_LOADED: dict = {}


def enabled() -> bool:
    """Whether the compiled kernels are used (numba importable and not switched off)."""
    return kernel("cdpr.polygon._compiled") is not None


def kernel(name: str):
    """The kernel module ``name`` (``"cdpr.polygon._compiled"``), or None without numba or with
    ``CDPR_NO_NUMBA`` set."""
    if os.environ.get("CDPR_NO_NUMBA", "0") not in ("", "0"):
        return None
    if name not in _LOADED:
        try:
            _LOADED[name] = importlib.import_module(name)
        except ImportError:
            _LOADED[name] = None
    return _LOADED[name]
