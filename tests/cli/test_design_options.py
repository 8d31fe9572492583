"""``pm-dhj optimize`` takes every bundled mechanism's own design parameters by name (grid mode
``--param NAME=START:STOP:COUNT``, search modes ``--param NAME=LOW:HIGH``), checked against the
mechanism's declared parameters, over the mechanism's own default workspace."""

import csv

import numpy as np
import pytest

from pm_dhj.cli import main
from pm_dhj.engines.analytic import Delta
from pm_dhj.study.designs import design_study
from pm_dhj.study.grid import default_grid


def test_grid_mode_studies_a_deltas_forearm_by_name(tmp_path, capsys):
    out = tmp_path / "o"
    argv = ["optimize", "--model", "delta", "--param", "l2=400mm:500mm:2", "--units", "m"]
    assert main([*argv, "--out", str(out), "--no-progress"]) in (0, None)
    printed = capsys.readouterr().out
    assert "(2 designs x 507 poses)" in printed and "l2=400mm" in printed
    with open(out / "designs.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [float(r["l2_m"]) for r in rows] == pytest.approx([0.4, 0.5])
    # the independent value: the closed form with that forearm over the Delta's own grid
    grid = default_grid("delta", study="design")
    expected = design_study("delta", {"l2": [0.4, 0.5]}, grid, ("m",), progress=False)
    got = [float(r["gci_Jdh_m"]) for r in rows]
    np.testing.assert_allclose(got, expected.metrics["m"]["gci_Jdh"], rtol=1e-12)
    assert Delta(l2=0.4).l2 == 0.4


def test_an_angle_parameter_is_given_and_shown_in_degrees(tmp_path, capsys):
    argv = ["optimize", "grid", "--model", "6-ups", "--param", "beta_b=5deg:15deg:2"]
    assert main([*argv, "--units", "m", "--out", str(tmp_path / "o"), "--no-progress"]) in (
        0,
        None,
    )
    printed = capsys.readouterr().out
    assert "beta_b=5deg" in printed or "beta_b=15deg" in printed
    assert "mm" not in printed.split("best by gci_Jdh:")[1].splitlines()[0]


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--model", "delta", "--param", "l=0.4:0.5:2"], "--param l: no design parameter of delta"),
        (["--model", "2pus-2prs", "--ra", "0.2", "--param", "ra=0.2"], "--ra and --param ra"),
        (["--model", "delta", "--param", "l2"], "write NAME=START:STOP:COUNT"),
        (["--model", "delta", "--ra", "0.1:0.2:2", "--l", "0.5"], "--l: no design parameter"),
    ],
)
def test_bad_design_values_in_grid_mode_are_one_line(tmp_path, capsys, argv, needle):
    with pytest.raises(SystemExit):
        main(["optimize", *argv, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err
    assert "its parameters:" in err[0] or "write" in err[0] or "once" in err[0]


def test_search_modes_take_the_same_names(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(["optimize", "de", "--model", "delta", "--param", "l=0.4:0.5", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert "l: no design parameter of delta" in err and "l2" in err
