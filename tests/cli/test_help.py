"""The command line explains itself: every option has help, there is --version, no markup."""

import argparse
import subprocess
import sys

import pytest

from pm_dhj import __version__
from pm_dhj.cli import build_parser


def subparsers():
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return parser, action.choices


def test_every_option_of_every_subcommand_has_help():
    parser, subs = subparsers()
    missing = [
        (name, a.option_strings or a.dest)
        for name, sub in [("pm-dhj", parser), *subs.items()]
        for a in sub._actions
        if not a.help and not isinstance(a, argparse._SubParsersAction)
    ]
    assert missing == []
    assert len(subs) == 11


def test_description_is_plain_text_and_version_is_printed():
    parser, _ = subparsers()
    assert "``" not in parser.description and ":class:" not in parser.description
    out = subprocess.run(
        [sys.executable, "-m", "pm_dhj.cli", "--version"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 0 and out.stdout.strip() == f"pm-dhj {__version__}"


@pytest.mark.parametrize("name", sorted(subparsers()[1]))
def test_help_of_each_subcommand_prints(name, capsys):
    parser, _ = subparsers()
    with pytest.raises(SystemExit) as done:
        parser.parse_args([name, "--help"])
    assert done.value.code == 0 and name in capsys.readouterr().out
