"""``pm-dhj optimize MODE``: each mode's parser shows its own options only, and the written
form ``pm-dhj optimize --method MODE ...`` (a contract) keeps working with the same results."""

import json

import pytest

from pm_dhj.cli import build_parser
from tests.helpers import run_cli

OWN = {
    "grid": {"--param", "--ra", "--rb", "--l", "--h"},
    "de": {"--param", "--budget", "--seed", "--engine", "--objective", "--jobs", "--dask"},
    "minimize": {"--param", "--budget", "--seed", "--engine", "--objective"},
    "nsga2": {"--param", "--budget", "--seed", "--engine", "--objectives", "--jobs", "--dask"},
}
COMMON = {"--model", "--rx", "--ry", "--y", "--z", "--units", "--selection", "--min-reach"}


def _mode_options(mode):
    optimize = next(
        a for a in build_parser(only="optimize")._actions if getattr(a, "choices", None)
    ).choices["optimize"]
    modes = next(a for a in optimize._actions if getattr(a, "dest", "") == "mode").choices
    return {o for a in modes[mode]._actions for o in a.option_strings}


@pytest.mark.parametrize("mode", sorted(OWN))
def test_a_mode_shows_only_its_options(mode):
    options = _mode_options(mode)
    others = set().union(*OWN.values()) - OWN[mode]
    assert OWN[mode] | COMMON <= options and not options & others and "--method" not in options


def test_mode_and_method_give_the_same_designs(tmp_path):
    args = ["--param", "l=0.25:0.4", "--budget", "6", "--units", "m", "--no-progress"]
    by_mode = run_cli("optimize", "--out", str(tmp_path / "a"), "de", *args)
    by_flag = run_cli("optimize", "--method", "de", *args, "--out", str(tmp_path / "b"))
    assert by_mode.returncode == 0 and by_flag.returncode == 0, by_mode.stderr + by_flag.stderr
    a, b = ((tmp_path / d / "designs.csv").read_text() for d in "ab")
    assert a == b and len(a.splitlines()) > 3  # the same run: one seed, one code path
    summary = json.loads((tmp_path / "a" / "design_summary.json").read_text())
    assert "de" in json.dumps(summary)


def test_a_mode_refuses_another_modes_options_and_a_contradiction():
    wrong = run_cli("optimize", "minimize", "--jobs", "2")
    assert wrong.returncode == 2 and "unrecognized arguments: --jobs 2" in wrong.stderr
    both = run_cli("optimize", "--method", "grid", "de", "--param", "l=0.25:0.4")
    assert both.returncode == 2 and "contradicts" in both.stderr
