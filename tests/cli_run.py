"""Running the command line in the test's process: ``run_cli(capsys, *argv)``."""

from __future__ import annotations

from cdpr.cli import main


def run_cli(capsys, *argv):
    """``(exit status, stdout, stderr)`` of ``cdpr ARGV`` (an argparse exit counts as its status)."""
    try:
        rc = main(list(argv))
    except SystemExit as exc:
        rc = exc.code
    out = capsys.readouterr()
    return rc, out.out, out.err
