"""NSGA-II Pareto fronts of design objectives (pymoo): non-dominated, unit-free, written out."""

import csv
import json

import numpy as np
import pytest

from pm_dhj.cli import main
from pm_dhj.core.errors import InputError
from pm_dhj.study.grid import Grid
from pm_dhj.study.optimize import DesignProblem
from pm_dhj.study.pareto import check_objectives, pareto_design

GRID = Grid(
    y=np.array([0.01]),
    z=np.array([0.1, 0.2]),
    rx=np.radians(np.linspace(-50, 50, 5)),
    ry=np.radians(np.linspace(-50, 50, 5)),
)


def dominates(a, b):
    return all(x >= y for x, y in zip(a, b)) and any(x > y for x, y in zip(a, b))


def test_the_front_is_non_dominated_and_the_same_in_m_and_mm():
    problem = DesignProblem("2pus-2prs", {"l": (0.25, 0.5), "ra": (0.1, 0.3)}, GRID)
    objectives = ("gci_Jdh", "worst_lci_Jdh")
    result = pareto_design(problem, objectives, ("m", "mm"), budget=40, seed=4, progress=False)
    for unit in ("m", "mm"):
        assert len(result.history[unit]) == 40 and result.front[unit]
        every = [[h[3][o] for o in objectives] for h in result.history[unit]]
        for item in result.front[unit]:
            point = [item["scores"][o] for o in objectives]
            assert not any(dominates(other, point) for other in every)
    front_m = np.array([list(f["params"].values()) for f in result.front["m"]])
    front_mm = np.array([list(f["params"].values()) for f in result.front["mm"]])
    assert front_m.shape == front_mm.shape and np.allclose(front_m, front_mm, rtol=1e-9)


@pytest.mark.parametrize("text", ["gci_Jdh", "gci_Jdh,nope", "share,share", ""])
def test_objectives_must_be_two_or_more_known_ones(text):
    with pytest.raises(InputError, match="two or more distinct"):
        check_objectives(text)


def test_cli_writes_the_front(tmp_path, capsys):
    out = tmp_path / "front"
    args = ["optimize", "--model", "2pus-2prs", "--method", "nsga2", "--objectives"]
    args += ["gci_Jdh,gci_G", "--param", "l=250mm:500mm", "--budget", "16", "--units", "m"]
    args += ["--rx", "-40deg:40deg:3", "--ry", "-40deg:40deg:3", "--z", "150mm"]
    assert main(args + ["--out", str(out), "--no-progress"]) == 0
    summary = json.loads((out / "design_summary.json").read_text())
    assert summary["objectives"] == ["gci_Jdh", "gci_G"] and summary["evaluations"]["m"] == 16
    rows = list(csv.DictReader(open(out / "pareto.csv")))
    assert len(rows) == len(summary["pareto"]["m"]) >= 1
    assert {"designs.csv", "pareto.png", "best.urdf", "report.md"} <= {
        p.name for p in out.iterdir()
    }
    assert "Pareto front" in capsys.readouterr().out
