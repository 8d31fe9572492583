"""Sensitivity stage: exact derivatives of ``J_dh`` and its indices through the loops.

First derivatives by implicit differentiation of the loop closure (:func:`sensitivity`,
:func:`sensitivities`), and the
workspace-level gradients of GCI, the worst LCI and the GTI (:func:`workspace_gradient`).

The package is named for what it does, so that ``pm_dhj.sensitivity`` stays the function
(re-exported by ``pm_dhj``).
"""

from pm_dhj.differentiation.api import Sensitivity, sensitivities, sensitivity
from pm_dhj.differentiation.budget import AccuracyBudget, accuracy
from pm_dhj.differentiation.workspace import WorkspaceGradient, workspace_gradient

__all__ = ["AccuracyBudget", "Sensitivity", "WorkspaceGradient", "accuracy", "sensitivities",
           "sensitivity", "workspace_gradient"]
