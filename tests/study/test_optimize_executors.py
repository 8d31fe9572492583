"""Every optimization driver evaluates on one ``concurrent.futures.Executor`` and gives the
numbers of the in-process run; study never imports reports (TYPE_CHECKING imports counted);
the local worker pool's processes end with the block; the default workspace follows the
mechanism's own motion."""

import ast
import os
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from pm_dhj.cli import build_parser
from pm_dhj.cli.optimize import workspace_from_args
from pm_dhj.core.processes import worker_executor
from pm_dhj.reports.stats import finite_stats
from pm_dhj.study.grid import Grid, default_grid
from pm_dhj.study.optimize import (
    DesignProblem,
    minimize_design,
    optimize_design,
    population_plan,
)
from pm_dhj.study.pareto import pareto_design
from tests.helpers import ROOT

GRID = Grid(
    y=np.array([0.01]),
    z=np.array([0.15]),
    rx=np.radians(np.linspace(-40, 40, 3)),
    ry=np.radians(np.linspace(-40, 40, 3)),
)
PROBLEM = DesignProblem("2pus-2prs", {"l": (0.25, 0.5), "ra": (0.15, 0.25)}, GRID)


class CountingExecutor(ThreadPoolExecutor):
    """A thread pool that counts the tasks submitted to it and the threads that ran them."""

    def __init__(self):
        super().__init__(max_workers=2)
        self.submits = 0
        self.threads = set()

    def submit(self, fn, /, *args, **kwargs):
        self.submits += 1

        def task():
            self.threads.add(threading.get_ident())
            return fn(*args, **kwargs)

        return super().submit(task)


DRIVERS = {
    "de": lambda **how: optimize_design(PROBLEM, budget=24, seed=3, progress=False, **how),
    "minimize": lambda **how: minimize_design(PROBLEM, budget=12, progress=False, **how),
    "nsga2": lambda **how: pareto_design(PROBLEM, budget=16, seed=3, progress=False, **how),
}


@pytest.mark.parametrize("driver", sorted(DRIVERS))
def test_every_driver_runs_on_a_given_executor_with_the_same_numbers(driver):
    alone = DRIVERS[driver]()
    with CountingExecutor() as executor:
        shared = DRIVERS[driver](executor=executor)
    designs = sum(len(h) for h in shared.history.values())
    assert designs > 0 and shared.history == alone.history
    assert executor.submits >= len(shared.history) and executor.submits <= designs
    assert threading.get_ident() not in executor.threads  # the designs ran in its threads
    if driver == "nsga2":
        assert shared.front == alone.front
    else:
        assert shared.best == alone.best


def test_a_generation_is_split_in_chunks_tasks():
    with CountingExecutor() as executor:
        result = optimize_design(
            PROBLEM, units="m", budget=24, seed=3, progress=False, executor=executor, chunks=3
        )
    popsize, _ = population_plan(24, 2)  # DE's population: popsize x 2 parameters
    generations = len(result.history["m"]) // (2 * popsize)
    assert generations > 1 and len(result.history["m"]) == 2 * popsize * generations
    assert executor.submits == 3 * generations


def _imports(path):
    """Every module an import of ``path`` names, TYPE_CHECKING blocks and functions included."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module


def test_no_study_module_imports_the_reports():
    found = [
        (path.relative_to(ROOT).as_posix(), name)
        for path in sorted((ROOT / "pm_dhj" / "study").rglob("*.py"))
        for name in _imports(path)
        if name == "pm_dhj.reports" or name.startswith("pm_dhj.reports.")
    ]
    assert found == []


def test_the_local_workers_end_with_an_interrupted_block():
    with pytest.raises(KeyboardInterrupt):
        with worker_executor(2) as pool:
            pids = set(pool.map(_pid, range(8)))
            processes = list(pool._processes.values())
            raise KeyboardInterrupt
    assert pids and os.getpid() not in pids
    assert processes and not any(p.is_alive() for p in processes)


def _pid(_):
    return os.getpid()


def _parsed(*argv):
    return build_parser(only="optimize").parse_args(["optimize", *argv])


def test_the_default_workspace_is_the_mechanisms_own_motion():
    delta = workspace_from_args(_parsed("de", "--model", "delta"))
    expected = default_grid("delta", study="design")
    assert set(expected.coords) >= {"x", "y", "z"} and expected.size > 100
    assert delta.coords == expected.coords and delta.size == expected.size
    np.testing.assert_allclose(delta.poses(), expected.poses(), rtol=1e-12, atol=0)
    # a flag given: the coordinates given, the others at the home (as pm-dhj sweep)
    flags = ("--z", "300mm", "--x", "-50mm:50mm:5", "--y", "-50mm:50mm:5")
    narrowed = workspace_from_args(_parsed("de", "--model", "delta", *flags))
    assert narrowed.values_of("z").tolist() == [0.3] and narrowed.size == 25
    # a mechanism whose motion drives rx and ry keeps the rx/ry grid at y 0 and its home z
    pus = workspace_from_args(_parsed("de", "--model", "2pus-2prs"))
    assert pus.coords == ("y", "z", "rx", "ry") and pus.shape == (1, 1, 13, 13)
    np.testing.assert_allclose(pus.rx, np.radians(np.linspace(-30, 30, 13)), rtol=1e-12)
    assert pus.y.tolist() == [0.0] and pus.z.tolist() == [0.15]


def test_finite_stats_skip_what_is_not_finite():
    assert finite_stats(np.array([np.nan, 3.0, np.inf, 1.0, 2.0])) == {
        "min": 1.0,
        "median": 2.0,
        "max": 3.0,
    }
    assert finite_stats(np.array([np.nan])) == {"min": None, "median": None, "max": None}
