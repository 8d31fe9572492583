"""Design studies rank by a unit-free index; the unit-dependent GCI(G) changes its mind."""

import json

import numpy as np
import pytest

import pm_dhj
from pm_dhj.study.designs import design_study, summarize
from tests.helpers import run_cli

GRID = {
    "z": [0.15],
    "y": [0.0],
    "rx": np.radians(np.linspace(-30, 30, 7)),
    "ry": np.radians(np.linspace(-30, 30, 7)),
}
PARAMS = {"ra": [0.1, 0.2], "rb": [0.45, 0.55], "l": [0.5, 0.7]}


@pytest.fixture(scope="module")
def study():
    return design_study("2pus-2prs", PARAMS, GRID, progress=False)


def test_gci_of_jdh_is_unit_free_and_ranks_the_same_in_both_units(study):
    m, mm = study.metrics["m"], study.metrics["mm"]
    assert len(study.designs) == 8
    assert np.allclose(m["gci_Jdh"], mm["gci_Jdh"], rtol=1e-9)
    ratio = mm["gci_G"] / m["gci_G"]  # not one factor: the unit reorders the designs
    assert np.all(ratio < 1) and ratio.max() / ratio.min() > 1.5
    assert study.best("m") == study.best("mm")
    dep = summarize(study)["unit_dependence"]
    assert dep["best_by_gci_Jdh_same_in_both_units"] and dep["gci_Jdh_max_rel_diff"] < 1e-9
    # with this workspace the conventional index prefers another design in m than in mm
    assert not dep["best_by_gci_G_same_in_both_units"]


def test_design_metrics_equal_a_sweep_of_that_design(study):
    k = 5
    design = study.design(k)
    result = pm_dhj.sweep(pm_dhj.Pm2PUS2PRS(**design), GRID, units=("m",), progress=False)
    lci = result.data["m"]["lci"]
    reach = result.data["m"]["status"] != "unreachable"
    assert study.metrics["m"]["gci_Jdh"][k] == pytest.approx(lci[reach].mean(), rel=1e-12)
    assert study.metrics["m"]["reach"][k] == pytest.approx(reach.mean())


def test_unreachable_designs_are_not_ranked():
    st = design_study(
        "2pus-2prs", {"l": [0.2, 0.7]}, GRID, units=("m",), progress=False
    )  # 0.2 < rb - ra
    assert st.metrics["m"]["reach"][0] == 0.0 and st.best("m") == 1
    assert st.best("m", min_reach=1.0) == 1


@pytest.mark.parametrize(
    "params, needle",
    [
        ({"h": [0.1]}, "'h' is no design parameter"),
        ({"ra": [-0.1]}, "positive lengths"),
        ({}, "at least one"),
    ],
)
def test_bad_design_parameters(params, needle):
    with pytest.raises(pm_dhj.InputError, match=needle):
        design_study("2pus-2prs", params, GRID, progress=False)


def test_cli_end_to_end(tmp_path):
    proc = run_cli(
        "optimize",
        "--ra",
        "100mm:200mm:2",
        "--l",
        "500mm:700mm:2",
        "--rx",
        "-30deg:30deg:5",
        "--ry",
        "-30deg:30deg:5",
        "--out",
        str(tmp_path),
        "--no-progress",
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((tmp_path / "design_summary.json").read_text())
    assert (
        summary["n_designs"] == 4
        and summary["unit_dependence"]["best_by_gci_Jdh_same_in_both_units"]
    )
    assert (tmp_path / "designs.png").stat().st_size > 10_000
    rows = (tmp_path / "designs.csv").read_text().splitlines()
    assert rows[0].startswith("ra_m,l_m,gci_Jdh_m") and len(rows) == 5
    bad = run_cli("optimize", "--model", "x.urdf", "--ra", "0.1")
    assert bad.returncode == 2 and "closed forms" in bad.stderr
