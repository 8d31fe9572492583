"""DHJ stage, evaluation: the names of the first releases, re-exported.

The code lives in :mod:`pm_dhj.dhj.results` (the records), :mod:`pm_dhj.dhj.pipeline`
(validation, then ``G^T`` -> ``J_a`` -> ``S V_p`` -> ``J_dh`` -> indices -> statuses) and
:mod:`pm_dhj.dhj.api` (the one front door: :func:`evaluate`, :func:`query`).
"""

from pm_dhj.core.validate import check_poses
from pm_dhj.dhj.api import evaluate, evaluate_arm, evaluate_checked, query
from pm_dhj.dhj.pipeline import (
    CONSTRAINT_SINGULAR_PROBLEM,
    GIMBAL_LOCK_POSE_COS,
    GIMBAL_LOCK_PROBLEM,
    _mark_gimbal_lock,
    _mark_non_finite,
    _pose_and_given,
    _status,
    check_dependent_coordinates,
    evaluate_joint_state,
    evaluate_state,
    pose_and_given,
    project,
    require_task,
    require_valid_selection,
    selection_of,
    wrench_arm,
)
from pm_dhj.dhj.results import (
    FORM_DIRECT,
    FORM_INVERSE,
    STATUS_BAD_SELECTION,
    STATUS_CONSTRAINT_SINGULAR,
    STATUS_LIMIT,
    STATUS_OK,
    STATUS_SINGULAR,
    STATUS_UNREACHABLE,
    STATUSES,
    Conventional,
    Evaluation,
    PoseJacobians,
    inverse_form,
    jdh_form,
)

__all__ = [
    "CONSTRAINT_SINGULAR_PROBLEM",
    "Conventional",
    "Evaluation",
    "FORM_DIRECT",
    "FORM_INVERSE",
    "GIMBAL_LOCK_POSE_COS",
    "GIMBAL_LOCK_PROBLEM",
    "PoseJacobians",
    "STATUSES",
    "STATUS_BAD_SELECTION",
    "STATUS_CONSTRAINT_SINGULAR",
    "STATUS_LIMIT",
    "STATUS_OK",
    "STATUS_SINGULAR",
    "STATUS_UNREACHABLE",
    "_mark_gimbal_lock",
    "_mark_non_finite",
    "_pose_and_given",
    "_status",
    "check_dependent_coordinates",
    "check_poses",
    "evaluate",
    "evaluate_arm",
    "evaluate_checked",
    "evaluate_joint_state",
    "evaluate_state",
    "inverse_form",
    "jdh_form",
    "pose_and_given",
    "project",
    "query",
    "require_task",
    "require_valid_selection",
    "selection_of",
    "wrench_arm",
]
