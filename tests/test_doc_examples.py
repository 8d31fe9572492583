"""Every shell example whose output a page shows runs here and prints what the page shows.

A block of a guide or of the README whose lines start with ``$ pm-dhj`` is a transcript: each
command (``\\``-continued lines joined, a ``| tail -N``, ``| head -N`` or ``| grep WORD``
applied as the shell would) runs in a folder that sees the repository's ``examples``,
``models`` and ``tests``, with standard error merged into standard output. The lines shown
under it must match the output: ``...`` stands for any number of lines, numbers agree to
1e-5 relative (pages show six significant digits; the last digit may differ between CPUs).

A transcript that cannot run here (a live server, a run of minutes) is preceded by the
comment ``<!-- example: not run (REASON) -->``, which the page must give its reason in.
"""

from __future__ import annotations

import math
import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.helpers import ROOT

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs" / "guide").glob("*.md"))]
NOT_RUN = re.compile(r"<!-- example: not run \((?P<reason>[^)]+)\) -->\s*$")
NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
PROGRESS = re.compile(r"[^\n]*\r")  # a progress bar's redrawn segments (a terminal shows none)


@dataclass(frozen=True)
class Example:
    page: Path
    line: int
    command: str
    expected: tuple[str, ...]

    @property
    def name(self) -> str:
        return f"{self.page.name}:{self.line}"


def transcripts(page: Path) -> list[Example]:
    """The runnable transcripts of ``page``, one per ``$ pm-dhj`` command."""
    lines = page.read_text().splitlines()
    examples, k, skip = [], 0, False
    while k < len(lines):
        if NOT_RUN.search(lines[k]):
            skip = True
        if lines[k].startswith("```"):
            k += 1
            block = []
            while k < len(lines) and not lines[k].startswith("```"):
                block.append((k + 1, lines[k]))
                k += 1
            if not skip:
                examples += _commands(page, block)
            skip = False
        k += 1
    return examples


def _commands(page, block):
    out, k = [], 0
    while k < len(block):
        number, text = block[k]
        if not text.startswith("$ pm-dhj"):
            k += 1
            continue
        command = text[2:]
        while command.endswith("\\") and k + 1 < len(block):
            k += 1
            command = command[:-1] + " " + block[k][1].strip()
        expected = []
        k += 1
        while k < len(block) and not block[k][1].startswith("$ "):
            expected.append(block[k][1])
            k += 1
        while expected and not expected[-1].strip():
            expected.pop()
        out.append(Example(page, number, command, tuple(expected)))
    return out


EXAMPLES = [e for page in PAGES for e in transcripts(page)]


def run(command: str, cwd: Path) -> str:
    """The command's merged output (unbuffered, so in a terminal's order), with its one
    trailing filter applied: ``tail -N``, ``head -N`` or ``grep [-E] PATTERN`` (a regular
    expression); a ``# comment`` ends the command."""
    tokens = shlex.split(command, comments=True)
    argv, pipe = (
        (tokens[: tokens.index("|")], tokens[tokens.index("|") + 1 :])
        if "|" in tokens
        else (tokens, [])
    )
    assert argv[0] == "pm-dhj"
    proc = subprocess.run(
        [sys.executable, "-m", "pm_dhj.cli", *argv[1:]],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        timeout=300,
        env={**os.environ, "COLUMNS": "100", "PYTHONUNBUFFERED": "1"},
    )
    text = proc.stdout.decode("utf-8", "replace")  # bytes: text mode would turn \r into \n
    lines = PROGRESS.sub("", text).split("\n")
    lines = lines[:-1] if lines and not lines[-1] else lines
    if pipe[:1] == ["tail"]:
        lines = lines[-int(pipe[1].lstrip("-")) :]
    elif pipe[:1] == ["head"]:
        lines = lines[: int(pipe[1].lstrip("-"))]
    elif pipe[:1] == ["grep"]:
        # grep's basic syntax takes ( ) | + ? { } literally; -E gives them their meaning
        basic = re.sub(r"([()|+?{}])", r"\\\1", pipe[-1])
        pattern = re.compile(pipe[-1] if "-E" in pipe else basic)
        lines = [s for s in lines if pattern.search(s)]
    else:
        assert not pipe, f"unsupported filter {pipe}"
    return "\n".join(lines)


def same_line(actual: str, expected: str) -> bool:
    """Equal but for their numbers, which agree to 1e-5 relative (or 1e-9 absolute)."""
    if NUMBER.split(actual) != NUMBER.split(expected):
        return False
    pairs = zip(NUMBER.findall(actual), NUMBER.findall(expected))
    return all(math.isclose(float(a), float(b), rel_tol=1e-5, abs_tol=1e-9) for a, b in pairs)


def matches(actual: list[str], expected: list[str]) -> bool:
    """``expected`` against ``actual``, with ``...`` lines matching any run of lines."""
    if not expected:
        return not actual
    head, rest = expected[0], expected[1:]
    if head.strip() == "...":
        return any(matches(actual[k:], rest) for k in range(len(actual) + 1))
    return (
        bool(actual) and same_line(actual[0].rstrip(), head.rstrip()) and matches(actual[1:], rest)
    )


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("examples")
    for name in ("examples", "models", "tests"):
        (folder / name).symlink_to(ROOT / name)
    return folder


def test_the_pages_show_examples():
    assert len(EXAMPLES) >= 10


def test_a_skipped_transcript_gives_its_reason():
    for page in PAGES:
        for line in page.read_text().splitlines():
            if "<!-- example:" in line:
                assert NOT_RUN.search(line), (page.name, line)


RUN_HERE: set = set()
"""Examples already run in this process's ``workdir`` (pytest-xdist spreads a page's examples
over workers: each has a workdir of its own)."""


def _writes(example):
    return "--out" in shlex.split(example.command, comments=True)


def _earlier_outputs(example, workdir):
    """Run the page's earlier examples that write an output folder, where this process has not
    run them: a page reads as one session (its ``pm-dhj plot`` reads the sweep above it)."""
    for before in EXAMPLES:
        if before.page == example.page and before.line < example.line:
            if _writes(before) and before.name not in RUN_HERE:
                run(before.command, workdir)
                RUN_HERE.add(before.name)


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda e: e.name)
def test_the_example_prints_what_the_page_shows(example, workdir):
    _earlier_outputs(example, workdir)
    actual = run(example.command, workdir).splitlines()
    RUN_HERE.add(example.name)
    assert matches(actual, list(example.expected)), (
        f"{example.name}: $ {example.command}\n--- shown:\n"
        + "\n".join(example.expected)
        + "\n--- printed:\n"
        + "\n".join(actual)
    )


def test_the_matcher_can_fail():
    assert matches(["a 1.000001", "b", "c 3"], ["a 1", "...", "c 3"])
    assert not matches(["a 1.1"], ["a 1"])
    assert not matches(["a", "b"], ["a"])
    assert matches(["x", "y"], ["..."])
