"""The command lines the documentation shows are the program's: every ``cdpr COMMAND --option``
of README.md, BENCHMARKS.md and docs/ exists in that command's parser, the exit statuses the
README and the user guide list are the ones each command's ``--help`` gives, and ``cdpr --help``
does not call straight-only a command that takes ``--path``.

The parser is the program's own (:func:`cdpr.cli.build_parser`); the texts are read as a reader
reads them: console blocks (``$ .venv/bin/cdpr ...``) and inline code spans (``cdpr ...``).
"""

import argparse
import re
import shlex
from pathlib import Path

import pytest

from cdpr.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
PAGES = sorted([ROOT / "README.md", ROOT / "BENCHMARKS.md", *(ROOT / "docs").glob("*.md"),
                *(ROOT / "docs" / "theory").glob("*.md")])


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _options(parser: argparse.ArgumentParser) -> set[str]:
    return {o for a in parser._actions for o in a.option_strings}


def _command_lines(text: str, commands=()) -> list[str]:
    """The ``cdpr ...`` command lines of a page: console lines (``$ .venv/bin/cdpr ...``, a
    trailing ``# comment`` and continuation backslashes removed) and inline code spans, those
    too that start with one of ``commands`` and an option (```map --require-accel A```)."""
    lines = []
    for block in re.findall(r"```(?:console|sh|bash)?\n(.*?)```", text, re.S):
        block = block.replace("\\\n", " ")
        for line in block.splitlines():
            m = re.match(r"\s*\$?\s*(?:\S*/)?(?:\.venv/bin/)?cdpr (.*)", line)
            if m:
                lines.append(m.group(1).split(" #", 1)[0])
    prose = re.sub(r"```.*?```", "", text, flags=re.S)
    for span in re.findall(r"`([^`]+)`", prose):  # a span may run over a line break
        span = " ".join(span.split())
        m = re.match(r"(?:\S*/)?(?:\.venv/bin/)?cdpr (.*)", span)
        if m:
            lines.append(m.group(1))
        elif span.split(" ", 1)[0] in commands and re.match(r"\S+ --", span):
            lines.append(span)
    return lines


def _unknown_options(line: str, root: argparse.ArgumentParser) -> list[str]:
    """The ``--options`` of one command line that its (sub-)command does not have."""
    try:
        words = shlex.split(line)
    except ValueError:
        words = line.split()
    parser, bad = root, []
    for i, word in enumerate(words):
        subs = _subcommands(parser)
        if word in subs and (i == 0 or parser is not root):
            parser = subs[word]
            continue
        if word.startswith("--"):
            name = word.split("=", 1)[0]
            # `--rule hull|thesis|exact`, `--a|--b`: each alternative is an option too
            for option in re.findall(r"--[a-z][a-z0-9-]*", name):
                if option not in _options(parser):
                    bad.append(f"{option} (cdpr {parser.prog.removeprefix('cdpr ')})")
    return bad


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_documented_options_exist(page):
    root = build_parser()
    commands = set(_subcommands(root))
    bad = []
    for line in _command_lines(page.read_text(encoding="utf-8"), commands):
        words = line.split()
        if not words or words[0] not in commands:
            if words and re.match(r"[a-z]+$", words[0]) and words[0] not in {"COMMAND", "X"}:
                bad.append(f"unknown command: cdpr {line}")
            continue
        bad += [f"{b}: cdpr {line}" for b in _unknown_options(line, root)]
    assert not bad, "\n".join(bad)


def _answers_no() -> set[str]:
    """The commands whose ``--help`` gives an exit status 1 (a yes/no answer that is no)."""
    names = set()

    def walk(parser, name):
        if parser.epilog and re.search(r"\b1 ", parser.epilog.split("exit status:", 1)[-1]):
            names.add(name)
        for sub, child in _subcommands(parser).items():
            walk(child, f"{name} {sub}".strip())

    for sub, child in _subcommands(build_parser()).items():
        walk(child, sub)
    return names


def _named_commands(text: str) -> set[str]:
    return {m for m in re.findall(r"`(?:cdpr )?([a-z]+(?: [a-z]+)?)(?: --[^`]*)?`", text)}


def test_help_lists_every_command_that_answers_no():
    assert _answers_no() >= {"check", "simulate", "optimal", "map", "size"}  # the tests' own anchor
    epilog = build_parser().epilog
    listed = re.search(r"1 a yes/no answer that is no \(([^)]*)\)", epilog).group(1)
    assert {w.split()[0] for w in listed.split(", ")} == _answers_no(), epilog


@pytest.mark.parametrize("page, start, end", [
    ("README.md", "**Exit status**", "2 bad input"),
    ("docs/user-guide.md", "Exit status: 0 success", "2 bad input"),
])
def test_pages_list_every_command_that_answers_no(page, start, end):
    text = (ROOT / page).read_text(encoding="utf-8")
    paragraph = text[text.index(start):]
    paragraph = paragraph[:paragraph.index(end)]
    named = {name.split()[0] for name in _named_commands(paragraph)}
    assert named == _answers_no(), paragraph


def test_help_summaries_say_path_where_the_command_takes_one():
    """``cdpr --help``'s one line per command: one that takes ``--path FILE`` (any path) is not
    described as working along a straight path only."""
    root = build_parser()
    action = next(a for a in root._actions if isinstance(a, argparse._SubParsersAction))
    summaries = {c.dest: c.help for c in action._choices_actions}
    takes_path = [name for name, sub in _subcommands(root).items() if "--path" in _options(sub)]
    assert {"index", "torques", "optimal"} <= set(takes_path)
    straight = [f"{name}: {summaries[name]}" for name in takes_path if "straight" in summaries[name]]
    assert not straight, straight
