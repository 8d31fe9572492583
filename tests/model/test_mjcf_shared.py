"""Real MJCF files of ``../shared/foreign_models`` (issue 29, items 11 and 12): each loads
with its task and gives J_dh equal to central finite differences of the closed loops.
Skipped where the folder is absent (the files are not ours to copy)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pm_dhj
from pm_dhj.build.closed_loop import INCONSISTENT_LIMIT
from tests.helpers import jdh_by_differences

FOREIGN = Path(__file__).resolve().parents[2] / ".." / "shared" / "foreign_models"


def shared(folder, name):
    path = FOREIGN / folder / name
    if not path.is_file():
        pytest.skip("no ../shared/foreign_models")
    return path




SPM_SELECTION = "x@1 - x@3; y@1 - y@3; z@2 - z@3"
"""B3 is the platform frame's origin: differences with it leave the dependent translation out."""


def test_placo_spm_loads_under_the_cad_rule_in_m_and_mm():
    path = shared("placo_spm_mjcf", "robot.xml")
    metre, milli = pm_dhj.load(path), pm_dhj.load(path, "mm")
    for engine in (metre, milli):
        assert any("inconsistent by construction" in w for w in engine.warnings)
        assert 0 < engine.assembly_residual <= INCONSISTENT_LIMIT
    assert milli.assembly_residual == pytest.approx(metre.assembly_residual, rel=1e-6)
    q_a = metre.q_home[metre.actuated_idx_q] + 0.01 * np.linspace(1.0, -1.0, 3)
    at = pm_dhj.query(metre, actuated=q_a, selection=SPM_SELECTION)
    assert at.status == "ok"
    fd = jdh_by_differences(metre, q_a, np.asarray(at.S))
    assert np.abs(at.Jdh - fd).max() <= 1e-6 * np.abs(at.Jdh).max()
    at_mm = pm_dhj.query(milli, actuated=q_a, selection=SPM_SELECTION)
    assert at_mm.cond_Jdh == pytest.approx(at.cond_Jdh, rel=1e-7)
