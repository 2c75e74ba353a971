"""Robot models from other tools: CASPR's XML model folders and WireX's ``.wcrfx`` files.

:func:`~cdpr.interop.caspr.import_caspr` and :func:`~cdpr.interop.wirex.import_wirex` read a
model into an :class:`~cdpr.interop._xml.ImportedModel` (the mapping of a robot file, the
model's initial pose and notes on what was mapped or left out);
:func:`~cdpr.interop.caspr.export_caspr` writes a robot as CASPR's two XML files. Bad files raise
:class:`ModelFileError` (a :class:`~cdpr.robot.RobotError`) with a one-line message naming the
file, the element and the value. Only :mod:`xml.etree` from the standard library is used.
"""

from ._xml import ImportedModel, ModelFileError
from .caspr import export_caspr, import_caspr
from .wirex import import_wirex

__all__ = ["ImportedModel", "ModelFileError", "import_caspr", "export_caspr", "import_wirex"]
