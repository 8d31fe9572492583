"""The README's two commands are the ones CI and users run."""

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()


def test_ci_runs_exactly_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    command = next(line for line in ci if "pytest" in line and not line.startswith("#"))
    assert command in README
    first_screen = "\n".join(README.splitlines()[:20])
    assert command in first_screen
    assert ".venv/bin/pm-dhj sweep" in first_screen


def test_readme_documents_every_subcommand():
    from pm_dhj.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    for name in sub.choices:
        assert f"pm-dhj {name}" in README, name
