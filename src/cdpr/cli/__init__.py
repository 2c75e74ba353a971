"""The ``cdpr`` command line.

Each sub-command lives in its own module of this package with two functions,
``register(subparsers)`` and ``run(args) -> int``, and is listed in :data:`COMMANDS`. Shared
pieces (robot arguments, vector parsing, JSON output, errors) are in :mod:`cdpr.cli.common`.

Bad input (robot files, values on the command line) ends with a one-line message on stderr and
exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys

from .common import CLIError

#: Sub-command modules, in the order ``cdpr --help`` lists them.
COMMANDS = ("validate", "index", "check", "torques", "simulate", "optimal", "map", "stiffness", "sweep", "demo")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, like every other bad input
        self.exit(2, f"cdpr: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    parser = _Parser(prog="cdpr", description="Performance of cable-driven parallel robots.")
    parser.add_argument("--version", action="version", version=f"cdpr {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"{__name__}.{name}":
                continue  # a command not written yet
            raise
        module.register(sub)
    return parser


# Options whose value is a comma-separated vector that may start with a minus sign.
_VECTOR_OPTIONS = ("--start", "--end", "--orientation", "--direction", "--x-range", "--y-range", "--level")
_NEGATIVE = re.compile(r"^-[0-9.]")


def _join_negative_vectors(argv: list[str]) -> list[str]:
    """``--start -1,-0.5,0.8`` -> ``--start=-1,-0.5,0.8``: argparse would take the value for an option."""
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if a in _VECTOR_OPTIONS and i + 1 < len(argv) and _NEGATIVE.match(argv[i + 1]):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def main(argv=None) -> int:
    from ..robot import RobotError

    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(_join_negative_vectors(argv))
    try:
        return int(args.run(args) or 0)
    except (CLIError, RobotError) as exc:
        print(f"cdpr {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"cdpr {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
