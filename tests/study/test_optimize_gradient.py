"""Gradient-based synthesis (issue 32, item 4): SLSQP on the exact workspace gradients finds the
optimum a brute-force grid over ``l`` finds, in m and mm, deterministically, within the bounds,
with fewer index evaluations than differential evolution on the same problem."""

import json
import tempfile

import numpy as np
import pytest

from pm_dhj import InputError
from pm_dhj.study.grid import Grid
from pm_dhj.study.optimize import (
    DesignProblem,
    evaluate_design,
    gradient_cost,
    gradient_design,
    optimize,
    optimize_design,
)
from tests.helpers import run_cli

AXIS = np.radians(np.linspace(-30, 30, 3))
GRID = Grid(y=np.array([0.0]), z=np.array([0.15]), rx=AXIS, ry=AXIS)
BOUNDS = {"l": (0.3, 0.7)}
L_TOL, GCI_TOL = 1e-3, 1e-6


def problem(**change):
    return DesignProblem("2pus-2prs", dict(change.pop("bounds", BOUNDS)), GRID, **change)


def brute_force(p, low, high):
    """The best l of a 1 mm grid over [low, high] on the closed form, refined by a 0.01 mm grid
    around it: (l, objective)."""
    with tempfile.TemporaryDirectory() as folder:
        def best(values):
            scores = [evaluate_design(p, [v], "m", folder)[0] for v in values]
            k = int(np.argmax(scores))
            return float(values[k]), float(scores[k])

        coarse, _ = best(np.linspace(low, high, int(round((high - low) / 1e-3)) + 1))
        return best(np.linspace(max(low, coarse - 1e-3), min(high, coarse + 1e-3), 201))


@pytest.fixture(scope="module")
def run():
    return gradient_design(problem(), units=("m", "mm"), budget=200, seed=0, progress=False)


@pytest.fixture(scope="module")
def reference():
    return brute_force(problem(), *BOUNDS["l"])


def test_gradient_optimum_is_the_brute_force_optimum_in_m_and_mm(run, reference):
    l_ref, gci_ref = reference
    assert 0.31 < l_ref < 0.34  # an interior optimum: the test can tell a bound from it
    for unit in ("m", "mm"):
        best = run.best[unit]
        assert abs(best["params"]["l"] - l_ref) <= L_TOL
        assert abs(best["objective"] - gci_ref) <= GCI_TOL
        assert best["objective"] >= gci_ref - 1e-9  # not worse than the grid's best
    lm, lmm = (run.best[u]["params"]["l"] for u in ("m", "mm"))
    assert abs(lm - lmm) <= 1e-6 * lm


def test_every_design_within_the_bounds_and_counts_honest(run):
    for unit in ("m", "mm"):
        ls = [entry[0]["l"] for entry in run.history[unit]]
        assert min(ls) >= BOUNDS["l"][0] and max(ls) <= BOUNDS["l"][1]
        assert len(set(ls)) == len(ls)  # each design evaluated once
        grads = run.gradient_evaluations[unit]
        assert 0 < grads <= len(ls)
        assert run.index_evaluations[unit] == pytest.approx(len(ls) + grads * gradient_cost(1, 9))


def test_optimum_at_a_bound_stays_on_it():
    # GCI falls with l beyond its optimum (about 326 mm): the best of 400..700 mm is 400 mm
    result = gradient_design(problem(bounds={"l": (0.4, 0.7)}), units="m", seed=3,
                             progress=False)
    ls = [entry[0]["l"] for entry in result.history["m"]]
    assert min(ls) >= 0.4 and max(ls) <= 0.7
    assert result.best["m"]["params"]["l"] == pytest.approx(0.4, abs=1e-6)


def test_seed_makes_the_run_deterministic():
    p = problem()
    one = gradient_design(p, units="m", seed=5, starts=2, maxiter=4, progress=False)
    two = gradient_design(p, units="m", seed=5, starts=2, maxiter=4, progress=False)
    other = gradient_design(p, units="m", seed=6, starts=2, maxiter=4, progress=False)
    assert [e[0] for e in one.history["m"]] == [e[0] for e in two.history["m"]]
    assert [e[1] for e in one.history["m"]] == [e[1] for e in two.history["m"]]
    assert one.starts["m"][0]["start"] != other.starts["m"][0]["start"]
    assert len(one.starts["m"]) == 2


def test_min_reach_constraint_rejects_designs_that_lose_poses(reference):
    # below l = 250 mm the rods cannot reach the platform: those designs are infeasible
    p = problem(bounds={"l": (0.2, 0.7)}, min_feasible=1.0, limits=True)
    result = gradient_design(p, units="m", seed=0, starts=3, progress=False)
    statuses = [entry[2] for entry in result.history["m"]]
    best = result.best["m"]
    assert best["objective"] > 0 and np.isfinite(best["objective"])
    assert abs(best["params"]["l"] - reference[0]) <= L_TOL
    for entry in result.history["m"]:
        if entry[0]["l"] < 0.25:
            assert entry[2] != "ok" and entry[1] <= 0 or entry[1] == -np.inf
    assert any(s == "ok" for s in statuses)


@pytest.mark.parametrize("objective", ["gci_G", "share", "neg_stroke"])
def test_objective_without_gradient_refused(objective):
    with pytest.raises(InputError, match=rf"^objective='{objective}': no exact gradient") as info:
        gradient_design(problem(objective=objective), progress=False)
    assert info.value.param == "objective"


def test_parameter_without_derivative_refused():
    p = DesignProblem("3-prs", {"rb": (0.1, 0.2)}, None)
    with pytest.raises(InputError, match="bounds=: rb: no exact derivative") as info:
        gradient_design(p, progress=False)
    assert info.value.param == "bounds"
    with pytest.raises(InputError, match="starts=0"):
        gradient_design(problem(), starts=0, progress=False)


def test_a_kink_or_a_flat_start_is_said_not_stepped_over():
    # the symmetric grid ties two actuators' LTI terms: GTI has no derivative there
    gti = gradient_design(problem(objective="gti"), units="m", progress=False)
    assert gti.starts["m"][0]["message"].startswith("stopped: no derivative of gti")
    assert gti.best["m"]["objective"] > 0
    # the grid's poses at rx = 0 are singular for every l: the worst LCI is 0, flat
    flat = gradient_design(problem(objective="worst_lci_Jdh"), units="m", progress=False)
    assert flat.starts["m"][0]["message"].startswith("not searched")
    assert flat.gradient_evaluations["m"] == 0


def test_optimize_takes_the_method():
    result = optimize(problem(), method="gradient", units="m", maxiter=2, progress=False)
    assert result.gradient_evaluations["m"] >= 1
    with pytest.raises(InputError, match="method='newton'"):
        optimize(problem(), method="newton")


def test_fewer_index_evaluations_than_differential_evolution(run, reference):
    """DE on the same problem, at its default budget (200): its evaluations, against the
    gradient search's index evaluations (designs + gradients x their cost). Measured here:
    195 against 48 (seed 0), 4.1 times; the issue's target of 10 times is not met (docs)."""
    de = optimize_design(problem(), units="m", budget=200, seed=0, progress=False)
    de_count = de.best["m"]["evaluations"]
    assert abs(de.best["m"]["params"]["l"] - reference[0]) <= L_TOL  # DE finds it too
    ratio = de_count / run.index_evaluations["m"]
    assert ratio >= 4.0, (de_count, run.index_evaluations["m"])


def test_cli_gradient_mode(tmp_path):
    out = tmp_path / "out"
    args = ["optimize", "gradient", "--param", "l=300mm:700mm", "--rx", "-30deg:30deg:3",
            "--ry", "-30deg:30deg:3", "--no-progress", "--out", str(out)]
    done = run_cli(*args)
    assert done.returncode == 0, done.stderr
    assert "[mm] index evaluations:" in done.stdout
    summary = json.loads((out / "design_summary.json").read_text())
    assert summary["method"] == "gradient"
    for unit in ("m", "mm"):
        assert summary["gradient_evaluations"][unit] >= 1
        assert summary["index_evaluations"][unit] > summary["best"][unit]["evaluations"]
    bad = run_cli(*args[:-1], str(tmp_path / "bad"), "--objective", "gci_G")
    assert bad.returncode != 0
    lines = bad.stderr.strip().splitlines()
    assert len(lines) == 1 and "--objective 'gci_G': no exact gradient" in lines[0]
    assert not (tmp_path / "bad").exists()


def test_report_counts_of_de_are_its_designs(tmp_path):
    from pm_dhj.reports.optimize_report import write_outputs

    de = optimize_design(problem(), units="m", budget=12, seed=0, progress=False)
    summary = write_outputs(de, tmp_path / "de")
    assert summary["index_evaluations"] == {"m": float(len(de.history["m"]))}
    assert summary["gradient_evaluations"] == {"m": 0}
    assert "Index evaluations" in (tmp_path / "de" / "report.md").read_text()


@pytest.mark.parametrize("unit", ["m", "mm"])
def test_the_gradient_stepped_on_is_the_objective_s_derivative(unit):
    """Against central differences of the objective itself (closed form, SI step), in m and
    mm: the gradient is per m in both."""
    from pm_dhj.study.optimize.gradient import objective_gradient

    p = problem(bounds={"l": (0.3, 0.7), "ra": (0.15, 0.25)})
    value, grad = objective_gradient(p, {"l": 0.36, "ra": 0.2}, unit)
    with tempfile.TemporaryDirectory() as folder:
        def at(l, ra):
            return evaluate_design(p, [l, ra], "m", folder)[0]

        h = 1e-6
        fd = np.array([(at(0.36 + h, 0.2) - at(0.36 - h, 0.2)) / (2 * h),
                       (at(0.36, 0.2 + h) - at(0.36, 0.2 - h)) / (2 * h)])
        assert value == pytest.approx(at(0.36, 0.2), rel=1e-10)
    np.testing.assert_allclose(grad, fd, rtol=1e-5)
