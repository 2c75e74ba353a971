"""The one grammar of numbers written as text: robot, path and sweep files (through the strict
YAML reader), command-line options and the numbers of imported XML models.

Plain ASCII decimal integers and fractions with an optional exponent (``80``, ``0.08``, ``-.5``,
``5e-4``, ``1E3``), and infinity and NaN (``inf``, ``.inf``, ``Infinity``, ``nan``, any case,
``.inf`` and ``.nan`` being YAML's spelling), which the field that gets one refuses where it is
meaningless. Python's :func:`float` also reads ``1_000``, ``' 5 '``, full-width ``１２`` and
Arabic-Indic ``٣``: a value the files would refuse would then mean a number on the command line
and in a model file. Nothing here imports anything beyond :mod:`re`.
"""

from __future__ import annotations

import re

__all__ = ["PLAIN_INT", "PLAIN_FLOAT", "NUMBER_FORMS", "parse_number"]

#: A plain decimal integer (no leading zero: YAML 1.1 reads 010 as 8), as a regular expression.
PLAIN_INT = r"[-+]?(?:0|[1-9][0-9]*)"
_DECIMAL = r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?"
#: A decimal fraction with an optional exponent, or YAML's infinity and NaN.
PLAIN_FLOAT = _DECIMAL + r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)"
#: The hint of a refused number.
NUMBER_FORMS = "only plain decimal and exponent forms are accepted (e.g. 80, 0.08, 5e-4)"

# the same decimals; infinity and NaN also as Python writes them (a file of another tool, a shell)
_TEXT_NUMBER = re.compile(_DECIMAL + r"|[-+]?\.?(?:inf|infinity|nan)", re.IGNORECASE | re.ASCII)


def parse_number(text) -> float:
    """The float that ``text`` writes in the grammar above.

    Parameters
    ----------
    text : str
        The number as written: no spaces, ASCII digits only.

    Returns
    -------
    float
        Possibly infinite or NaN (``inf``, ``nan``, or a value beyond the float range such as
        ``1e400``): the caller refuses those where they are meaningless.

    Raises
    ------
    ValueError
        ``text`` is not a string of this grammar (``1_000``, ``' 5'``, ``٣``, ``0x10``, ...).

    Examples
    --------
    >>> parse_number("5e-4"), parse_number("-.5"), parse_number(".inf")
    (0.0005, -0.5, inf)
    >>> parse_number("1_000")
    Traceback (most recent call last):
    ValueError: not a number: '1_000'
    """
    if not isinstance(text, str) or _TEXT_NUMBER.fullmatch(text) is None:
        raise ValueError(f"not a number: {text!r}"[:200])
    body = text.lstrip("+-")
    if body[:1] == "." and body[1:2].isalpha():  # YAML's .inf and .nan
        text = text.replace(".", "", 1)
    return float(text)
