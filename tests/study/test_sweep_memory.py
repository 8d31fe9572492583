"""A sweep states the memory it needs before allocating it, and refuses what would not fit
(issue 34, item 16); the selection study streams its selections (no selections x poses array)."""

import sys
import time
import tracemalloc

import numpy as np
import pytest

import pm_dhj.study.sweep  # noqa: F401 - the module, shadowed by the function of that name
from pm_dhj.core.errors import InputError
from pm_dhj.model.registry import make_engine
from pm_dhj.study.sweep import add_selection_study, sweep
from tests.helpers import run_cli

SWEEP = sys.modules["pm_dhj.study.sweep"]


def _grid(n_rx):
    return {
        "y": [0.0],
        "z": [0.15],
        "rx": np.radians(np.linspace(-50, 50, n_rx)),
        "ry": np.radians(np.linspace(-50, 50, 41)),
    }


def test_the_estimate_of_the_result_arrays_is_what_they_take():
    result = sweep(None, _grid(11), units=("m", "mm"), engine="analytic", progress=False)
    held = sum(v.nbytes for d in result.data.values() for v in d.values())
    estimate = SWEEP.memory_estimate(make_engine("analytic"), result.grid.size, 2, False)
    rows = 6 * 8 * result.grid.size  # the grid's poses, row by row, while the sweep runs
    assert estimate["sweep"] == held + rows and estimate["study"] == 0


def _study_peak(n_rx):
    result = sweep(None, _grid(n_rx), units=("m", "mm"), engine="analytic", progress=False)
    tracemalloc.start()
    try:
        add_selection_study(result, False)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert result.selection_study
    return result.grid.size, peak


def test_the_selection_study_holds_what_the_estimate_says_per_pose():
    _study_peak(3)  # the first study in a process also allocates what is cached: not per pose
    # 287 and 861 poses (were 451 and 1681, twice the time): the slope is the same to 6 %
    (n1, p1), (n2, p2) = _study_peak(7), _study_peak(21)
    measured = (p2 - p1) / (n2 - n1)  # per pose: the fixed costs cancel
    estimate = SWEEP.memory_estimate(make_engine("analytic"), 1, 2, True)["study"]
    # 321 selections: keeping every selection's cond(J_dh) took 8.7 kB a pose, 5.3x this
    assert 0.75 * estimate <= measured <= 1.25 * estimate, (measured, estimate)


def test_the_two_million_pose_study_is_refused_at_once_with_its_estimate(monkeypatch):
    monkeypatch.setattr(SWEEP, "available_memory", lambda: 4 * 2**30)
    args = ("sweep", "--selection", "all", "--z", "100mm:200mm:2")
    args += ("--rx", "-50deg:50deg:1000", "--ry", "-50deg:50deg:1000", "--no-progress")
    start = time.monotonic()
    proc = run_cli(*args)
    assert time.monotonic() - start < 30
    assert proc.returncode == 2, proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert "2,000,000 poses" in line and "GiB" in line and "selection study" in line
    assert "coarser grid" in line and "one unit" in line and "4.00 GiB available" in line
    estimate = SWEEP.memory_estimate(make_engine("generic"), 2_000_000, 2, True)
    assert f"{(estimate['sweep'] + estimate['study']) / 2**30:.2f} GiB" in line


def test_the_library_names_the_estimate_and_the_parameters(monkeypatch):
    monkeypatch.setattr(SWEEP, "available_memory", lambda: 2**18)
    with pytest.raises(InputError, match="the sweep's 451 poses in 2 units need") as info:
        sweep(None, _grid(11), engine="analytic", progress=False)
    assert "selection study" not in str(info.value)
    assert info.value.param == ("grid", "units", "selection")
    monkeypatch.setattr(SWEEP, "available_memory", lambda: None)  # unknown: no refusal
    assert sweep(None, _grid(3), engine="analytic", progress=False).grid.size == 123
