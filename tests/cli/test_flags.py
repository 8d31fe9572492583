"""Library errors name API parameters; the CLI shows its own flags (one table, cli/flags.py)."""

import ast
import re

import pytest

import pm_dhj
from pm_dhj.cli.flags import FLAGS, flag_message
from pm_dhj.core.errors import InputError
from pm_dhj.study.optimize import check_seed
from tests.helpers import ROOT, run_cli

FLAG = re.compile(r"(?<![\w-])--?[a-z][a-z-]*")
# the Meshcat server is a child process the library starts with its own argv
CHILD_ARGV = {"pm_dhj/viz/meshcat_server.py", "pm_dhj/viz/viewer.py"}


def _raised_texts(tree):
    for node in ast.walk(tree):
        if isinstance(node, ast.Raise) and node.exc is not None:
            for part in ast.walk(node.exc):
                if isinstance(part, ast.Constant) and isinstance(part.value, str):
                    yield node.lineno, part.value


def test_no_library_error_names_a_flag():
    found = []
    for path in sorted((ROOT / "pm_dhj").rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        if rel.startswith("pm_dhj/cli/") or rel in CHILD_ARGV:
            continue
        for line, text in _raised_texts(ast.parse(path.read_text())):
            if FLAG.search(text.replace("pm-dhj", "")):
                found.append(f"{rel}:{line}: {text!r}")
    assert not found, "\n".join(found)


def test_every_parameter_maps_to_a_real_flag():
    from pm_dhj.cli import build_parser

    parser = build_parser()
    options = set()
    for action in parser._actions:
        for sub in getattr(action, "choices", None) or {}:
            for option in action.choices[sub]._actions:
                options.update(option.option_strings)
    missing = sorted(set(FLAGS.values()) - options)
    assert not missing, missing


def test_the_library_names_the_parameter():
    with pytest.raises(InputError) as info:
        pm_dhj.load("nosuchmodel")
    assert info.value.param == "model"
    assert str(info.value).startswith("model='nosuchmodel'") and "--" not in str(info.value)
    with pytest.raises(InputError, match=r"^seed=-1: ") as info:
        check_seed(-1)
    assert flag_message(info.value).startswith("--seed -1: ")


def test_a_bare_parameter_becomes_the_bare_flag():
    exc = InputError("axes=: give at least one joint", param="axes")
    assert flag_message(exc) == "--joint: give at least one joint"
    untouched = InputError("model='x': the file's axes= attribute", param="model")
    assert flag_message(untouched) == "--model 'x': the file's axes= attribute"


@pytest.mark.parametrize(
    "args, shown",
    [
        (["jacobian", "--model", "nosuchmodel", "--pose", "z=0.1"], "--model 'nosuchmodel': no"),
        (["sweep", "--out", ""], "--out: the output folder is empty"),
        (["optimize", "--method", "de", "--param", "l=0.2:0.3", "--seed", "-1"], "--seed -1: give"),
    ],
)
def test_the_cli_shows_its_flags(args, shown, tmp_path):
    proc = run_cli(*args, cwd=tmp_path)
    assert proc.returncode == 2
    assert shown in proc.stderr and "=" not in proc.stderr.split(":")[1], proc.stderr
