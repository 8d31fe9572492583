"""Continuous design optimization: the contract command, unit independence with J_dh (and its
absence with G), identical numbers on a 2-worker Dask LocalCluster, kept partial results."""

import json

import numpy as np
import pytest

import pm_dhj
from pm_dhj import InputError
from pm_dhj.model import MECHANISMS
from pm_dhj.reports.optimize_report import DesignLog, write_outputs
from pm_dhj.study.grid import Grid
from pm_dhj.study.optimize import (
    OBJECTIVES,
    DesignProblem,
    evaluate_design,
    minimize_design,
    optimize_design,
)
from tests.helpers import run_cli

CONTRACT = [
    "optimize",
    "--model",
    "2pus-2prs",
    "--engine",
    "analytic",
    "--param",
    "l=250mm:500mm",
    "--method",
    "de",
    "--budget",
    "200",
    "--seed",
    "1",
    "--units",
    "m,mm",
    "--rx",
    "-40deg:40deg:9",
    "--ry",
    "-40deg:40deg:9",
    "--y",
    "10mm",
    "--z",
    "150mm",
    "--limits",
    "off",
    "--objective",
    "gci_Jdh",
]
GRID = Grid(
    y=np.array([0.01]),
    z=np.array([0.15]),
    rx=np.radians(np.linspace(-40, 40, 5)),
    ry=np.radians(np.linspace(-40, 40, 5)),
)


def run(*args, cwd):
    return run_cli(*args, cwd=cwd)


@pytest.fixture(scope="module")
def contract(tmp_path_factory):
    out = tmp_path_factory.mktemp("de") / "out"
    proc = run(*CONTRACT, "--out", str(out), "--no-progress", cwd=out.parent)
    assert proc.returncode == 0, proc.stderr
    return out, json.loads((out / "design_summary.json").read_text())


def test_contract_writes_the_best_design_per_unit_and_a_loadable_urdf(contract):
    out, summary = contract
    for unit in ("m", "mm"):
        best = summary["best"][unit]
        assert 0.25 <= best["params"]["l"] <= 0.5 and 0 < best["objective"] < 1
    clm = pm_dhj.load(out / "best.urdf")
    assert clm.mobility == 4
    # best.urdf is the optimum: re-evaluated through the URDF path it scores the same
    grid = Grid(
        y=np.array([0.01]),
        z=np.array([0.15]),
        rx=np.radians(np.linspace(-40, 40, 9)),
        ry=np.radians(np.linspace(-40, 40, 9)),
    )
    poses = grid.poses().reshape(-1, 6)
    ev = pm_dhj.evaluate(clm, poses)
    gci = float(np.mean(np.where(ev.status == "ok", ev.lci_Jdh, 0.0)))
    assert gci == pytest.approx(summary["best"]["m"]["objective"], rel=1e-8)
    for name in ("designs.csv", "convergence.png", "report.md"):
        assert (out / name).exists()
    assert not (out / "designs.partial.csv").exists()
    for unit in ("m", "mm"):  # the closed form's optimum re-evaluated on the URDF path
        check = summary["engine_check"][unit]
        assert check["engine"] == "generic" and check["agrees"] and check["rel_diff"] <= 1e-8


def test_with_jdh_the_optimum_is_the_same_design_in_m_and_mm(contract):
    _, summary = contract
    m, mm = summary["best"]["m"], summary["best"]["mm"]
    assert m["params"]["l"] == pytest.approx(mm["params"]["l"], rel=1e-9)
    assert summary["unit_independence"]["same_design"] is True


def test_with_g_the_optimum_moves_with_the_unit():
    problem = DesignProblem("2pus-2prs", {"l": (0.25, 0.5), "ra": (0.15, 0.25)}, GRID, "gci_G")
    # 40 designs (were 120, 4x the time): the G optima already differ by 50 % in ra, while the
    # J_dh optima agree to the last digit; a budget only has to be large enough to tell them
    result = optimize_design(problem, budget=40, seed=1, progress=False)
    assert result.best["m"]["params"] != result.best["mm"]["params"]
    jdh = optimize_design(
        DesignProblem("2pus-2prs", problem.bounds, GRID), budget=40, seed=1, progress=False
    )
    assert jdh.best["m"]["params"] == pytest.approx(jdh.best["mm"]["params"], rel=1e-9)


def test_a_dask_local_cluster_gives_identical_numbers(tmp_path):
    serial, dask = tmp_path / "serial", tmp_path / "dask"
    small = [a if a != "200" else "40" for a in CONTRACT]
    assert run(*small, "--out", str(serial), "--no-progress", cwd=tmp_path).returncode == 0
    proc = run(*small, "--dask", "local:2", "--out", str(dask), "--no-progress", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert (serial / "designs.csv").read_text() == (dask / "designs.csv").read_text()


def test_local_worker_processes_give_identical_numbers(tmp_path):
    problem = DesignProblem("2pus-2prs", {"l": (0.25, 0.5), "ra": (0.15, 0.25)}, GRID)
    alone = optimize_design(problem, units="m", budget=30, seed=2, progress=False)
    shared = optimize_design(problem, units="m", budget=30, seed=2, progress=False, jobs=2)
    assert alone.history["m"] == shared.history["m"] and alone.best == shared.best
    assert run(*CONTRACT, "--jobs", "0", "--out", str(tmp_path / "x"), cwd=tmp_path).returncode


def test_the_stroke_objective_is_the_largest_actuator_range_in_si(tmp_path):
    problem = DesignProblem("2pus-2prs", {"l": (0.6, 0.75)}, GRID, objective="neg_stroke")
    score = evaluate_design(problem, [0.7], "mm", tmp_path)[0]
    model = MECHANISMS["2pus-2prs"].closed_form(l=0.7)
    ev = pm_dhj.evaluate(model, GRID.poses().reshape(-1, 6))
    assert np.all(ev.reachable)
    q = ev.state.q
    assert score == pytest.approx(-(q.max(axis=0) - q.min(axis=0)).max(), rel=1e-9)


def test_every_design_reaches_the_partial_log_before_an_interruption(tmp_path):
    problem = DesignProblem("2pus-2prs", {"l": (0.25, 0.5)}, GRID)
    log = DesignLog(tmp_path, problem.names)
    seen = []

    def stop_after_20(*row):
        log(*row)
        seen.append(row)
        if len(seen) == 20:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        optimize_design(
            problem, units="m", budget=100, seed=2, progress=False, on_design=stop_after_20
        )
    assert len((tmp_path / "designs.partial.csv").read_text().splitlines()) == 21


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--param", "l=500mm:250mm"], "--param: l: need 0 < LOW < HIGH"),
        (["--param", "l="], "--param 'l=': write NAME=LOW:HIGH"),
        (["--param", "q=1:2"], "--param: q: no design parameter of 2pus-2prs"),
        (["--param", "l=-1:2"], "--param: l: need 0 < LOW < HIGH"),
        (["--budget", "0"], "--budget 0"),
        (["--dask", "local:x"], "--dask 'local:x': write local:N"),
    ],
)
def test_bad_optimization_input_is_one_line(args, needle, tmp_path):
    base = [a for a in CONTRACT]
    for flag in ("--param", "--budget", "--limits"):
        if flag in args and flag in base:
            i = base.index(flag)
            del base[i : i + 2]
    proc = run(*base, *args, "--out", str(tmp_path / "o"), "--no-progress", cwd=tmp_path)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and needle in lines[0], proc.stderr


def test_the_api_refuses_an_empty_problem():
    with pytest.raises(InputError, match=r"bounds=: give at least one"):
        optimize_design(DesignProblem("2pus-2prs", {}, GRID), progress=False)


def test_every_objective_is_scored_and_written(tmp_path):
    """Each design gets every objective; worst LCI <= GCI <= share, and the mm run keeps the
    unit-free ones."""
    problem = DesignProblem("2pus-2prs", {"l": (0.25, 0.5)}, GRID, objective="worst_lci_Jdh")
    result = optimize_design(problem, units="m,mm", budget=12, seed=3, progress=False)
    for unit in ("m", "mm"):
        for _, score, status, scores in result.history[unit]:
            assert set(scores) == set(OBJECTIVES) and score == scores["worst_lci_Jdh"]
            assert scores["worst_lci_Jdh"] <= scores["gci_Jdh"] <= scores["share"] <= 1.0
    strokes = {u: np.array([h[3]["neg_stroke"] for h in result.history[u]]) for u in ("m", "mm")}
    assert np.all(strokes["m"] < 0) and np.isfinite(strokes["m"]).any()
    assert np.allclose(strokes["m"], strokes["mm"], rtol=1e-9)
    m, mm = (np.array([h[3]["gci_Jdh"] for h in result.history[u]]) for u in ("m", "mm"))
    g_m, g_mm = (np.array([h[3]["gci_G"] for h in result.history[u]]) for u in ("m", "mm"))
    assert np.allclose(m, mm, rtol=1e-9) and not np.allclose(g_m, g_mm, rtol=1e-3)
    write_outputs(result, tmp_path)
    header = (tmp_path / "designs.csv").read_text().splitlines()[0].split(",")
    assert header[-len(OBJECTIVES) :] == list(OBJECTIVES)


XACRO = pm_dhj.model.registry.MODELS_DIR.parent / "xacro" / "pm_2pus_2prs.urdf.xacro"


def test_a_users_parametric_xacro_is_optimized_on_the_urdf_path(tmp_path):
    small = ["--rx", "-30deg:30deg:3", "--ry", "-30deg:30deg:3", "--y", "10mm", "--z", "150mm"]
    common = ["optimize", "--model", str(XACRO), "--method", "de", "--seed", "1", *small]
    out = tmp_path / "xacro"
    args = [*common, "--engine", "generic", "--param", "l=600mm:750mm", "--budget", "10"]
    proc = run(*args, "--units", "m", "--out", str(out), "--no-progress", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "design_summary.json").read_text())
    best = summary["best"]["m"]
    assert 0.6 <= best["params"]["l"] <= 0.75 and summary["engine_check"] is None
    clm = pm_dhj.load(out / "best.urdf")  # the xacro expanded with the best args
    grid = Grid(
        y=np.array([0.01]),
        z=np.array([0.15]),
        rx=np.radians([-30.0, 0.0, 30.0]),
        ry=np.radians([-30.0, 0.0, 30.0]),
    )
    ev = pm_dhj.evaluate(clm, grid.poses().reshape(-1, 6), limits=False)
    gci = float(np.mean(np.where(ev.status == "ok", ev.lci_Jdh, 0.0)))
    assert gci == pytest.approx(best["objective"], rel=1e-9)
    for extra, needle in [
        (["--engine", "generic", "--param", "ghost=1:2"], "no design parameter"),
        (["--engine", "analytic", "--param", "l=600mm:750mm"], "a xacro has no closed form"),
    ]:
        proc = run(*common, *extra, "--out", str(tmp_path / "bad"), cwd=tmp_path)
        assert proc.returncode != 0 and needle in proc.stderr, proc.stderr


def test_the_whole_workspace_constraint_rejects_designs_that_reach_less(tmp_path):
    grid = Grid(y=np.array([0.0, 0.1, 0.2, 0.3]), z=np.array([0.15]), rx=[0.1], ry=[0.1])
    free = DesignProblem("2pus-2prs", {"l": (0.25, 0.9)}, grid)
    strict = DesignProblem("2pus-2prs", {"l": (0.25, 0.9)}, grid, min_feasible=1.0)
    short = evaluate_design(strict, [0.5], "m", tmp_path)
    assert short[0] == -np.inf and short[1].startswith("infeasible: 0.75 of the required")
    assert evaluate_design(free, [0.5], "m", tmp_path)[0] > 0  # partly reachable: it scores
    result = optimize_design(strict, units="m", budget=20, seed=1, progress=False)
    best = result.best["m"]["params"]["l"]
    assert evaluate_design(strict, [best], "m", tmp_path)[2]["feasible"] == 1.0
    far = DesignProblem("2pus-2prs", {"l": (0.25, 0.5)}, Grid(y=[2.0], z=[0.15], rx=[0], ry=[0]))
    out = write_outputs(
        optimize_design(far, units="m", budget=10, seed=1, progress=False), tmp_path
    )
    assert "no design of the bounds reaches" in out["workspace"]["m"]["verdict"]


def test_scipys_bounded_minimize_is_the_local_single_objective_method():
    bounds = {"l": (0.25, 0.5), "ra": (0.15, 0.25)}
    jdh = minimize_design(DesignProblem("2pus-2prs", bounds, GRID), budget=40, progress=False)
    for unit in ("m", "mm"):
        best, history = jdh.best[unit], jdh.history[unit]
        assert len(history) <= 40 and best["objective"] == max(h[1] for h in history)
        assert all(lo <= best["params"][n] <= hi for n, (lo, hi) in bounds.items())
    assert jdh.best["m"]["params"] == pytest.approx(jdh.best["mm"]["params"], rel=1e-6)
    g = minimize_design(
        DesignProblem("2pus-2prs", bounds, GRID, "gci_G"), budget=40, progress=False
    )
    assert g.best["m"]["params"] != pytest.approx(g.best["mm"]["params"], rel=1e-3)
