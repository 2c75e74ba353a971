"""The ``cdpr`` command line.

Each sub-command lives in its own module of this package with two functions,
``register(subparsers)`` and ``run(args) -> int``, and is listed in :data:`COMMANDS`. Shared
pieces (robot arguments, vector parsing, JSON output, errors) are in :mod:`cdpr.cli.common`.

Bad input (robot files, values on the command line) ends with a one-line message on stderr and
exit status 2, never a traceback; a malformed command line (an unknown option, a missing
argument) adds the usage of the (sub-)command after that line, and an unknown option is matched
against the command's own options to suggest the closest. No option may be abbreviated, so that
a script never depends on an abbreviation that a new option would make ambiguous.

Exit status: 0 success (or a yes/no answer that is yes), 1 a yes/no answer that is no
(``check``, ``simulate``, ``optimal``, ``map --require-accel``, ``size``, ``stiffness``), 2 bad input.
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import re
import sys

from .common import CLIError

#: Sub-command modules, in the order ``cdpr --help`` lists them.
COMMANDS = ("validate", "kinematics", "index", "check", "torques", "simulate", "optimal", "map", "stiffness", "sweep", "workspace",
            "design", "size", "demo", "import_model", "export_model")


#: The exit statuses, as every ``--help`` ends.
EXIT_STATUS = "exit status: 0 success, 2 bad input"


class _Parser(argparse.ArgumentParser):
    """No abbreviations; errors as one line naming the (sub-)command, then its usage, exit 2."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        kwargs.setdefault("epilog", EXIT_STATUS)
        super().__init__(*args, **kwargs)

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n{self.format_usage()}")


def _innermost(parser, namespace):
    """The (sub-)parser that parsed the end of the command line: ``cdpr sweep run`` -> its parser."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            chosen = action.choices.get(getattr(namespace, action.dest, None) or "")
            if chosen is not None:
                return _innermost(chosen, namespace)
    return parser


def _unrecognized(parser, extras: list[str]) -> str:
    """``unrecognized option '--pionts'; did you mean '--points'?`` (the closest of the command's own)."""
    options = [o for a in parser._actions for o in a.option_strings if o.startswith("--")]
    hints = []
    for word in extras:
        if word.startswith("-") and not _NEGATIVE.match(word):
            name = word.split("=", 1)[0]
            close = difflib.get_close_matches(name, options, n=1, cutoff=0.6)
            hints.append((name, close[0] if close else None))
    if len(extras) == 1 and hints:
        name, close = hints[0]
        hint = f"did you mean {close!r}?" if close else f"'{parser.prog} --help' lists the options"
        return f"unrecognized option {name!r}; {hint}"
    said = [f"{name!r}: did you mean {close!r}?" for name, close in hints if close]
    return f"unrecognized arguments: {' '.join(extras)}" + (f" ({'; '.join(said)})" if said else "")


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    parser = _Parser(
        prog="cdpr", description="Performance of cable-driven parallel robots.",
        epilog="exit status: 0 success (or a yes/no answer that is yes), 1 a yes/no answer that is "
               "no (check, simulate, optimal, map --require-accel, size, stiffness), 2 bad input",
    )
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
_VECTOR_OPTIONS = ("--at", "--start", "--end", "--orientation", "--direction", "--x-range", "--y-range", "--level")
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


#: Longest error line printed [characters]; values in messages are cut well before this.
MAX_MESSAGE = 1000


def print_error(text: str, stream=None) -> None:
    """Print a message as one line on stderr: line breaks become spaces, the line is cut to
    :data:`MAX_MESSAGE` characters, and characters the terminal cannot encode (a lone surrogate
    in a file name, ...) are written as backslash escapes instead of raising."""
    stream = sys.stderr if stream is None else stream
    encoding = getattr(stream, "encoding", None) or "utf-8"
    text = " ".join(str(text).split()).encode(encoding, "backslashreplace").decode(encoding, "replace")
    if len(text) > MAX_MESSAGE:
        text = text[:MAX_MESSAGE - 3] + "..."
    stream.write(text + "\n")
    stream.flush()


def main(argv=None) -> int:
    from .._limits import ResultTooLarge
    from ..robot import RobotError

    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    args, extras = parser.parse_known_args(_join_negative_vectors(argv))
    if extras:
        target = _innermost(parser, args)
        target.error(_unrecognized(target, extras))
    from .. import _numba

    try:
        _numba.current_mode()
    except ValueError as exc:  # CDPR_NUMBA set to nonsense
        print_error(f"cdpr {args.command}: error: {exc}")
        return 2
    try:
        # a command is one process: the compiled kernels only where they win back their loading
        with _numba.mode("auto"):
            return int(args.run(args) or 0)
    except (CLIError, RobotError, ResultTooLarge) as exc:
        print_error(f"cdpr {args.command}: error: {exc}")
        return 2
    except BrokenPipeError:
        return 0
    except OSError as exc:  # a file that cannot be read or written (a full disk, ...): one line, no traceback
        where = f"{exc.filename}: " if exc.filename else ""
        print_error(f"cdpr {args.command}: error: {where}{exc.strerror or exc}")
        return 2
    except KeyboardInterrupt:
        print(f"cdpr {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
